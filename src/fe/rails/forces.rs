//! The two-rail track's internal forces: each part's recovery ([`InternalForces`], the
//! one-rail track's from the elements' end forces) combined across the section.
//!
//! The recovery is linear in a part's fields and loads, so the two parts' results add as
//! their unknowns do (s = +1 for the left rail, −1 for the right; a the half rail spacing,
//! b_s and b_h the half widths `slab.width` and `base.width` of the full section):
//!
//! ```text
//! rail r        M_r = M_s + s M_a                    (the rail deflects by u_s ± u_a)
//! fastener      F_r = F_s + s F_a                    (K_rs (u_a − φ_s) in the antisymmetric part)
//! slab, base    M = 2 M_s                            (each part carries half the full section
//!                                                     per rail; the stress |M| / (2 b h² / 6)
//!                                                     equals the one-rail track's |M_s| / W)
//! torque        T = G J θ′ = 2 a N_a                 (N_a the antisymmetric part's torsion)
//! mortar edge   p(±b_s) = p_s ± (k_sh Δφ + c_sh Δφ̇) / a   (k' (Δw ± Δθ b_s), k' = k_sh / b_s)
//! base edge     u_h(±b_h) = w_h ± φ_h b_h / a,  s(±b_h) = s (1 ± ρ)
//! ```
//!
//! with Δ the slab's less the base's value. The slab and the base are beams that bend and
//! twist (St Venant, no warping): the section is rigid across its width, so the mortar's
//! pressure and the base's gap vary linearly across and are largest at an edge. The torque's
//! largest shear stress is T / (J / t) ([`crate::params::TrackParams::slab_torsion_modulus`]).

use super::{LEFT, RIGHT, TwoRailTrack};
use crate::fe::InternalForces;
use crate::fe::chain::{Slot, nodes};

/// The internal forces of the two-rail track at one instant, per node (see the module docs).
#[derive(Clone, Debug)]
pub struct TwoRailForces {
    /// The symmetric part's recovery (per rail, half the full section).
    pub symmetric: InternalForces,
    /// The antisymmetric part's recovery (the rails' u_a, the beams' roll as φ = θ a).
    pub antisymmetric: InternalForces,
    /// Each rail's bending moment at each node, N·m (sagging positive), [`LEFT`] then
    /// [`RIGHT`].
    pub rail: [Vec<f64>; 2],
    /// The moment of each wheel's rail under the wheel, N·m.
    pub rail_wheel: Vec<f64>,
    /// Each rail's fastener forces, N (compression positive), fastener by fastener.
    pub fastener: [Vec<f64>; 2],
    /// The full section's slab bending moment at each node, N·m (NaN off the slabs).
    pub slab: Vec<f64>,
    /// The full section's base bending moment at each node, N·m.
    pub base: Vec<f64>,
    /// The full slab's torque G J θ′ at each element's ends (element e's left end at 2e, its
    /// right end at 2e + 1; NaN off the slabs), N·m.
    pub slab_torque: Vec<f64>,
    /// The full base's torque at each element's ends, N·m.
    pub base_torque: Vec<f64>,
    /// The CA mortar pressure at the slab's left and right edge at each node, Pa
    /// (compression positive; NaN off the slabs).
    pub mortar: [Vec<f64>; 2],
    /// The gap s − u_h under the base's left and right edge at each zone point, m.
    pub zone_gap: [Vec<f64>; 2],
    /// The zone points' positions, m, the length each stands for, m, and the settled
    /// surface on the track's centreline, m.
    pub zone_x: Vec<f64>,
    pub(crate) zone_weight: Vec<f64>,
    pub(crate) zone_surface: Vec<f64>,
    loads_s: Vec<f64>,
    loads_a: Vec<f64>,
    zone_w: Vec<f64>,
    zone_phi: Vec<f64>,
    half_spacing: f64,
    base_half_width: f64,
    cross_ratio: f64,
    mortar_k: f64,
    mortar_c: f64,
}

impl TwoRailForces {
    /// Workspaces for `track` (sized once).
    pub fn new(track: &TwoRailTrack) -> Self {
        let (sym, anti) = (&track.sym, &track.anti);
        let n = sym.mesh.nodes();
        let nf = sym.mesh.fastener_node.len();
        let nz = sym.zone.x.len();
        let nw = track.n_wheels();
        let p = &sym.params;
        Self {
            symmetric: InternalForces::new(sym),
            antisymmetric: InternalForces::new(anti),
            rail: [vec![0.0; n], vec![0.0; n]],
            rail_wheel: vec![0.0; nw],
            fastener: [vec![0.0; nf], vec![0.0; nf]],
            slab: vec![f64::NAN; n],
            base: vec![0.0; n],
            slab_torque: vec![f64::NAN; 2 * (n - 1)],
            base_torque: vec![0.0; 2 * (n - 1)],
            mortar: [vec![f64::NAN; n], vec![f64::NAN; n]],
            zone_gap: [vec![0.0; nz], vec![0.0; nz]],
            zone_x: sym.zone.x.clone(),
            zone_weight: sym.zone.weight.clone(),
            zone_surface: sym.zone.surface.clone(),
            loads_s: vec![0.0; nw],
            loads_a: vec![0.0; nw],
            zone_w: vec![0.0; nz],
            zone_phi: vec![0.0; nz],
            half_spacing: track.half_spacing,
            base_half_width: p.base_width,
            cross_ratio: track.sym.settlement.cross_ratio,
            mortar_k: p.mortar_stiffness,
            mortar_c: p.mortar_damping,
        }
    }

    /// Node positions, m.
    pub fn x(&self) -> &[f64] {
        &self.symmetric.x
    }

    /// Fastener positions (the same on both rails), m.
    pub fn fastener_x(&self) -> &[f64] {
        &self.symmetric.fastener_x
    }

    /// The reactions of rail `rail`'s end supports (left end, right end), N (upward positive).
    pub fn rail_supports(&self, rail: usize) -> [f64; 2] {
        let s = if rail == LEFT { 1.0 } else { -1.0 };
        let (a, b) = (self.symmetric.supports[0], self.antisymmetric.supports[0]);
        [a[0] + s * b[0], a[1] + s * b[1]]
    }

    /// The reactions of the full base's end supports (left end, right end), N.
    pub fn base_supports(&self) -> [f64; 2] {
        let a = self.symmetric.supports[1];
        [2.0 * a[0], 2.0 * a[1]]
    }

    /// The subgrade's total reaction on the full base, N.
    pub fn subgrade(&self) -> f64 {
        2.0 * self.symmetric.subgrade
    }
}

impl TwoRailTrack {
    /// The internal forces of the current state with wheel w at `x[w]` bearing `loads[w]` (N)
    /// on its rail (into `out`, sized by [`TwoRailForces::new`]; nothing allocates).
    pub fn internal_forces(&self, x: &[f64], loads: &[f64], out: &mut TwoRailForces) {
        assert_eq!(loads.len(), self.sign.len(), "one load per wheel");
        for (((s, a), &p), &sg) in out
            .loads_s
            .iter_mut()
            .zip(out.loads_a.iter_mut())
            .zip(loads)
            .zip(&self.sign)
        {
            *s = 0.5 * p;
            *a = 0.5 * sg * p;
        }
        self.combine(x, out);
    }

    /// [`TwoRailTrack::internal_forces`] under the wheel loads of the state's last solve under
    /// given loads ([`TwoRailTrack::equilibrate_loads`], [`TwoRailTrack::step_loads`]: each
    /// part's state keeps its share, restored with it).
    pub fn internal_forces_given(&self, x: &[f64], out: &mut TwoRailForces) {
        out.loads_s.copy_from_slice(&self.sym.state.wheel_force);
        out.loads_a.copy_from_slice(&self.anti.state.wheel_force);
        self.combine(x, out);
    }

    fn combine(&self, x: &[f64], out: &mut TwoRailForces) {
        let (sym, anti) = (&self.sym, &self.anti);
        sym.internal_forces_under(x, &out.loads_s, &mut out.symmetric);
        anti.internal_forces_under(x, &out.loads_a, &mut out.antisymmetric);
        let (s, a) = (&out.symmetric, &out.antisymmetric);
        for (r, sg) in [(LEFT, 1.0), (RIGHT, -1.0)] {
            for (m, (ms, ma)) in out.rail[r].iter_mut().zip(s.rail.iter().zip(&a.rail)) {
                *m = ms + sg * ma;
            }
            for (f, (fs, fa)) in out.fastener[r]
                .iter_mut()
                .zip(s.fastener.iter().zip(&a.fastener))
            {
                *f = fs + sg * fa;
            }
        }
        for (w, m) in out.rail_wheel.iter_mut().enumerate() {
            *m = s.rail_wheel[w] + self.sign[w] * a.rail_wheel[w];
        }
        for (full, part) in [(&mut out.slab, &s.slab), (&mut out.base, &s.base)] {
            for (m, ms) in full.iter_mut().zip(part) {
                *m = 2.0 * ms;
            }
        }
        let two_a = 2.0 * out.half_spacing;
        for (full, part) in [
            (&mut out.slab_torque, &a.slab_torque),
            (&mut out.base_torque, &a.base_torque),
        ] {
            for (t, n) in full.iter_mut().zip(part) {
                *t = two_a * n;
            }
        }
        // The mortar at the slab's edges: the symmetric part's pressure ± the roll's.
        let st = &anti.state;
        let (q, v) = (nodes(&st.q[anti.nv..]), nodes(&st.v[anti.nv..]));
        let (sw, hw) = (Slot::SlabW as usize, Slot::BaseW as usize);
        for i in 0..s.mortar.len() {
            let ps = s.mortar[i];
            let roll = if ps.is_nan() {
                f64::NAN
            } else {
                (out.mortar_k * (q[i][sw] - q[i][hw]) + out.mortar_c * (v[i][sw] - v[i][hw]))
                    / out.half_spacing
            };
            out.mortar[LEFT][i] = ps + roll;
            out.mortar[RIGHT][i] = ps - roll;
        }
        // The gap under the base's edges.
        sym.zone_displacements(&mut out.zone_w);
        anti.zone_displacements(&mut out.zone_phi);
        let edge = out.base_half_width / out.half_spacing;
        for j in 0..out.zone_w.len() {
            let (w, phi, surface) = (out.zone_w[j], out.zone_phi[j], out.zone_surface[j]);
            out.zone_gap[LEFT][j] = surface * (1.0 + out.cross_ratio) - (w + edge * phi);
            out.zone_gap[RIGHT][j] = surface * (1.0 - out.cross_ratio) - (w - edge * phi);
        }
    }
}
