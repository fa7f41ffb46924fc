//! The two-rail track's receptance: its steady harmonic response to a force on one rail.
//!
//! A force F̂ e^{iωt} on rail r (sign s_r: +1 left, −1 right) loads the symmetric chain with
//! F̂/2 and the antisymmetric chain with s_r F̂/2, and rail q moves by u_s + s_q u_a. With S and
//! A the chains' receptances under a unit force ([`Harmonic`]: each chain's
//! (K + iωC − ω²M) û = N_r(x_F) with its own K, C and M), the two-rail receptance from rail r
//! at x_F to rail q at x is
//!
//! ```text
//! α_qr(x, x_F; ω) = (S(x, x_F; ω) + s_q s_r A(x, x_F; ω)) / 2
//! ```
//!
//! so the point receptance of the loaded rail is (S + A)/2 and the cross receptance to the
//! other rail (S − A)/2. Equal forces on both rails leave the antisymmetric chain at rest: each
//! rail then moves by S, the one-rail track's receptance.
//!
//! The chains are independent where each zone point along the track bears at all its points
//! across the width or at none (a flat track, the contact and the gapped patterns, and the
//! partial pattern wherever the settlement is the same under both edges). A point that bears
//! has the symmetric chain's spring and dashpot w k_g, w c_g on w and the antisymmetric chain's
//! w k_g b²/(12 a²), w c_g b²/(12 a²) on φ (b the base's full width: the subgrade layer's roll
//! terms, which the time step's K Σ ω_i β_i² equals to round-off for Gauss points). Where some
//! points across bear and others do not (one edge lifted under the partial pattern, with
//! `settlement.cross_ratio` ≠ 0), the spring K Σ A_i ω_i β_i couples the chains' w and φ there;
//! that case is refused ([`CoupledZone`]) rather than solved: its exact solve interleaves the
//! two chains per node (12 × 12 blocks), which is not built.

use super::{LEFT, RIGHT, TwoRailTrack};
use crate::SolveError;
use crate::fe::{FePoint, Harmonic, c64};

/// The two-rail track's harmonic problem ([`TwoRailTrack::harmonic`]) and its workspaces.
pub struct TwoRailHarmonic {
    sym: Harmonic,
    anti: Harmonic,
    /// Each chain's response under a unit force at the points asked for.
    s: Vec<c64>,
    a: Vec<c64>,
}

/// Why the two-rail track's harmonic problem is not built: a zone point couples the chains.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "the zone point at x = {x:.3} m bears at {bearing} of its {across} points across the width: \
     with one edge lifted the symmetric and the antisymmetric parts are coupled there, and the \
     two-rail receptance is solved only where every zone point bears across the whole width or \
     not at all (a flat track, settlement.cross_ratio = 0, or the contact or gapped pattern)"
)]
pub struct CoupledZone {
    /// Where the zone point is, m.
    pub x: f64,
    /// How many of its points across bear.
    pub bearing: usize,
    /// Its points across the width.
    pub across: usize,
}

impl TwoRailTrack {
    /// The harmonic problem of both chains with the zone's contact set of the last solve (the
    /// bearing points' springs and dashpots in each chain's K and C); refused where a zone
    /// point bears on one part of the width only.
    pub fn harmonic(&self) -> Result<TwoRailHarmonic, CoupledZone> {
        let n = self.beta.len();
        let bears: Vec<bool> = self
            .edge_active
            .chunks(n)
            .map(|row| row.iter().any(|&b| b))
            .collect();
        for (j, row) in self.edge_active.chunks(n).enumerate() {
            let bearing = row.iter().filter(|&&b| b).count();
            if bearing != 0 && bearing != n {
                return Err(CoupledZone {
                    x: self.sym.zone.x[j],
                    bearing,
                    across: n,
                });
            }
        }
        Ok(TwoRailHarmonic {
            sym: self.sym.harmonic_with(&bears),
            anti: self.anti.harmonic_with(&bears),
            s: Vec::new(),
            a: Vec::new(),
        })
    }
}

impl TwoRailHarmonic {
    /// Both rails' steady deflection amplitudes at each of `at` (m per N; `out[k][q]` rail q's
    /// at `at[k]`, [`LEFT`] or [`RIGHT`]) under a unit harmonic force of circular frequency
    /// `omega` (rad/s, ≥ 0) on rail `rail` at `load`.
    ///
    /// # Panics
    /// If `rail` is neither [`LEFT`] nor [`RIGHT`], or `out` and `at` differ in length.
    pub fn rail_response(
        &mut self,
        omega: f64,
        rail: usize,
        load: &FePoint,
        at: &[FePoint],
        out: &mut [[c64; 2]],
    ) -> Result<(), SolveError> {
        assert_eq!(at.len(), out.len(), "one response per point");
        let s_r = match rail {
            LEFT => 1.0,
            RIGHT => -1.0,
            _ => panic!("rail {rail}: 0 (left) or 1 (right)"),
        };
        let zero = c64::new(0.0, 0.0);
        // Grown once to the most points asked for; no allocation after that.
        if self.s.len() < at.len() {
            self.s.resize(at.len(), zero);
            self.a.resize(at.len(), zero);
        }
        let (s, a) = (&mut self.s[..at.len()], &mut self.a[..at.len()]);
        self.sym.rail_response(omega, load, at, s)?;
        self.anti.rail_response(omega, load, at, a)?;
        for ((o, &s), &a) in out.iter_mut().zip(s.iter()).zip(a.iter()) {
            o[LEFT] = 0.5 * (s + s_r * a);
            o[RIGHT] = 0.5 * (s - s_r * a);
        }
        Ok(())
    }
}
