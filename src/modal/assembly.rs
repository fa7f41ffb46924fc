//! The slab track on its subgrade: rail, fasteners, slabs, CA mortar, concrete base, subgrade.
//!
//! Displacements positive downward (the paper's Eqs. 1–7):
//!
//! ```text
//! E_r I_r u_r'''' + m_r ü_r = Σ_j R_j δ(x − x_j) − Σ_i A_i δ(x − x_i) + m_r g
//! E_s I_s u_s'''' + m_s ü_s + f_sh = Σ_(i on slab) A_i δ(x − x_i) + m_s g        (each slab)
//! E_h I_h u_h'''' + m_h ü_h + f_g − Σ_slabs f_sh = m_h g
//! A_i  = K_rs (u_r − u_s)(x_i) + C_rs (u̇_r − u̇_s)(x_i)                          (fasteners)
//! f_sh = k_sh (u_s − u_h) + c_sh (u̇_s − u̇_h)                                    (under each slab)
//! f_g  = k_g (u_h − s(x)) + c_g u̇_h                                             (subgrade)
//! ```
//!
//! The rail and the base are simply supported beams over the whole track, each slab a free–free
//! beam; all are expanded in their mass-normalised modes ([`crate::modal::beams`]). Outside the
//! settlement zone the subgrade is a bilateral Kelvin foundation integrated exactly into K and C.
//! Inside the zone it is sampled at contact points x_j, j = 1…n_z, a spacing apart (midpoint
//! rule, weight w = L/n_z): each point is a spring–dashpot w k_g, w c_g acting on u_h(x_j) − s(x_j)
//! that the solver switches on or off by the pattern (always, never, or where the base bears on
//! the settled surface). Using the same points for all three patterns makes them agree exactly
//! where their contact sets agree.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, Par};

use crate::modal::beams::{FreeFreeBeam, SimplySupportedBeam, gauss_legendre};
use crate::params::{GRAVITY, Numerics, Settlement, TrackParams};

/// Longest Gauss panel for the mortar and subgrade integrals, m. Four points per 0.1 m integrate
/// the base's shortest modal half-wavelength (> 0.2 m for up to 600 base modes) to round-off.
const PANEL: f64 = 0.1;

/// Where each block of unknowns sits in the system vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Vehicle degrees of freedom (0 for the track alone), first.
    pub nv: usize,
    /// Slab modes, all slabs, next.
    pub ns: usize,
    /// Modes per slab.
    pub per_slab: usize,
    /// Base modes, next.
    pub nh: usize,
    /// Rail modes, last (so that a load on the rail only touches the last block of L⁻¹).
    pub nr: usize,
}

impl Layout {
    /// First slab unknown.
    pub fn slab0(&self) -> usize {
        self.nv
    }
    /// First unknown of slab `i`.
    pub fn slab(&self, i: usize) -> usize {
        self.nv + i * self.per_slab
    }
    /// First base unknown.
    pub fn base0(&self) -> usize {
        self.nv + self.ns
    }
    /// First rail unknown.
    pub fn rail0(&self) -> usize {
        self.nv + self.ns + self.nh
    }
    /// Total number of unknowns.
    pub fn n(&self) -> usize {
        self.nv + self.ns + self.nh + self.nr
    }

    /// Where the Cholesky factor of a matrix that couples only what the track couples is zero:
    /// the vehicle's columns below its own block (the vehicle meets the track only through the
    /// wheels, which stay outside the matrix), each slab's columns between its own block and the
    /// base (slabs meet each other only through the base and the rail); base and rail columns
    /// are dense.
    pub fn factor_pattern(&self) -> Vec<crate::modal::kernels::ColumnPattern> {
        use crate::modal::kernels::ColumnPattern;
        let n = self.n();
        let mut p = vec![ColumnPattern {
            c0: 0,
            c1: self.nv,
            dense_end: self.nv,
            tail0: n,
        }];
        for i in 0..self.ns / self.per_slab.max(1) {
            let c0 = self.slab(i);
            p.push(ColumnPattern {
                c0,
                c1: c0 + self.per_slab,
                dense_end: c0 + self.per_slab,
                tail0: self.base0(),
            });
        }
        for (c0, c1) in [(self.base0(), self.rail0()), (self.rail0(), n)] {
            p.push(ColumnPattern {
                c0,
                c1,
                dense_end: n,
                tail0: n,
            });
        }
        p
    }
}

/// The contact points that sample the subgrade inside the settlement zone.
#[derive(Clone, Debug)]
pub struct Zone {
    /// Positions, m.
    pub x: Vec<f64>,
    /// Length each point stands for, m.
    pub weight: Vec<f64>,
    /// Settled surface s(x_j), m.
    pub surface: Vec<f64>,
    /// Base mode shapes at the points (n_h × n_z, column j at x_j).
    pub phi: Mat<f64>,
}

/// The assembled track model (no vehicle).
#[derive(Clone, Debug)]
pub struct TrackModel {
    /// Track parameters.
    pub params: TrackParams,
    /// The settlement trough.
    pub settlement: Settlement,
    /// Rail.
    pub rail: SimplySupportedBeam,
    /// Concrete base.
    pub base: SimplySupportedBeam,
    /// One slab (all slabs are alike).
    pub slab: FreeFreeBeam,
    /// Contact points in the settlement zone.
    pub zone: Zone,
}

impl TrackModel {
    /// Builds the beams and the zone's contact points.
    pub fn new(params: &TrackParams, settlement: &Settlement, numerics: &Numerics) -> Self {
        let numerics = &numerics.resolved(params);
        let length = params.length();
        let rail = SimplySupportedBeam {
            length,
            ei: params.rail_ei,
            mass: params.rail_mass,
            modes: numerics.rail_modes,
        };
        let base = SimplySupportedBeam {
            length,
            ei: params.base_ei(),
            mass: params.base_mass(),
            modes: numerics.base_modes,
        };
        let slab = FreeFreeBeam::new(
            params.slab_length,
            params.slab_ei(),
            params.slab_mass(),
            numerics.slab_modes,
        );
        let (x, weight) = crate::contact::zone_points(settlement, numerics.zone_spacing);
        let nz = x.len();
        let surface = x.iter().map(|&x| settlement.surface(x)).collect();
        let mut phi = Mat::zeros(base.modes, nz);
        for (j, &xj) in x.iter().enumerate() {
            base.shapes(xj, phi.col_as_slice_mut(j));
        }
        Self {
            params: params.clone(),
            settlement: settlement.clone(),
            rail,
            base,
            slab,
            zone: Zone {
                x,
                weight,
                surface,
                phi,
            },
        }
    }

    /// The layout of the track's unknowns after `nv` vehicle unknowns.
    pub fn layout(&self, nv: usize) -> Layout {
        let per_slab = self.slab.modes();
        Layout {
            nv,
            ns: per_slab * self.params.slabs,
            per_slab,
            nh: self.base.modes,
            nr: self.rail.modes,
        }
    }

    /// The slab under position `x` and the local coordinate on it; a point in a joint belongs to
    /// the nearer slab end.
    pub fn slab_at(&self, x: f64) -> (usize, f64) {
        let p = &self.params;
        let i = ((x / p.slab_pitch()).floor().max(0.0) as usize).min(p.slabs - 1);
        let xi = (x - p.slab_start(i)).clamp(0.0, p.slab_length);
        (i, xi)
    }

    /// Adds the track's mass (diagonal), stiffness, damping and gravity load into a system with
    /// layout `lay`.
    pub fn assemble(
        &self,
        lay: &Layout,
        mass: &mut [f64],
        mut k: MatMut<'_, f64>,
        mut c: MatMut<'_, f64>,
        gravity: &mut [f64],
    ) {
        let p = &self.params;
        let (r0, h0) = (lay.rail0(), lay.base0());
        let (nr, nh, per) = (lay.nr, lay.nh, lay.per_slab);

        // Beams: identity mass, diag(ω²) stiffness, own weight.
        let mut buf = vec![0.0; nr.max(nh)];
        self.rail.mass_integrals(&mut buf[..nr]);
        for i in 0..nr {
            mass[r0 + i] = 1.0;
            k[(r0 + i, r0 + i)] += self.rail.omega(i + 1).powi(2);
            gravity[r0 + i] += GRAVITY * buf[i];
        }
        self.base.mass_integrals(&mut buf[..nh]);
        for i in 0..nh {
            mass[h0 + i] = 1.0;
            k[(h0 + i, h0 + i)] += self.base.omega(i + 1).powi(2);
            gravity[h0 + i] += GRAVITY * buf[i];
        }
        let slab_points = gauss_legendre(0.0, p.slab_length, PANEL);
        let mut phi_s = vec![0.0; per];
        let mut slab_weight = vec![0.0; per];
        for &(xi, w) in &slab_points {
            self.slab.shapes(xi, &mut phi_s);
            for j in 0..per {
                slab_weight[j] += self.slab.mass * w * phi_s[j];
            }
        }
        for s in 0..p.slabs {
            let o = lay.slab(s);
            for j in 0..per {
                mass[o + j] = 1.0;
                k[(o + j, o + j)] += self.slab.omega(j).powi(2);
                gravity[o + j] += GRAVITY * slab_weight[j];
            }
        }

        // Subgrade outside the zone: k_g (∫_0^L φφᵀ − ∫_zone φφᵀ) = k_g (I/m_h − Q_zone).
        let zone_points: Vec<(f64, f64)> = self
            .settlement
            .intervals()
            .into_iter()
            .flat_map(|(a, b)| gauss_legendre(a, b, PANEL / 2.0))
            .collect();
        let q_zone = gram(&self.base, &zone_points);
        for i in 0..nh {
            for j in 0..nh {
                let full = if i == j { 1.0 / self.base.mass } else { 0.0 };
                let g = full - q_zone[(i, j)];
                k[(h0 + i, h0 + j)] += p.subgrade_stiffness * g;
                c[(h0 + i, h0 + j)] += p.subgrade_damping * g;
            }
        }

        // CA mortar under each slab: ∫ (φ_s − φ_h)(φ_s − φ_h)ᵀ, slab by slab.
        let np = slab_points.len();
        let mut phi_h = Mat::<f64>::zeros(nh, np);
        let mut phi_sw = Mat::<f64>::zeros(per, np);
        let mut ss = Mat::<f64>::zeros(per, per);
        for (col, &(xi, w)) in slab_points.iter().enumerate() {
            self.slab.shapes(xi, &mut phi_s);
            for j in 0..per {
                phi_sw[(j, col)] = w * phi_s[j];
            }
        }
        // Slab–slab block is the same for every slab (orthogonal modes: δ_jk / m_s).
        let mut phi_s_mat = Mat::<f64>::zeros(per, np);
        for (col, &(xi, _)) in slab_points.iter().enumerate() {
            self.slab.shapes(xi, &mut phi_s);
            for j in 0..per {
                phi_s_mat[(j, col)] = phi_s[j];
            }
        }
        matmul(
            ss.as_mut(),
            Accum::Replace,
            phi_sw.as_ref(),
            phi_s_mat.transpose(),
            1.0,
            Par::Seq,
        );
        let mut sh = Mat::<f64>::zeros(per, nh);
        let mut hh = Mat::<f64>::zeros(nh, nh);
        let mut phi_hw = Mat::<f64>::zeros(nh, np);
        for s in 0..p.slabs {
            let x0 = p.slab_start(s);
            for (col, &(xi, w)) in slab_points.iter().enumerate() {
                self.base.shapes(x0 + xi, phi_h.col_as_slice_mut(col));
                for i in 0..nh {
                    phi_hw[(i, col)] = w * phi_h[(i, col)];
                }
            }
            matmul(
                sh.as_mut(),
                Accum::Replace,
                phi_sw.as_ref(),
                phi_h.transpose(),
                1.0,
                Par::Seq,
            );
            matmul(
                hh.as_mut(),
                Accum::Replace,
                phi_hw.as_ref(),
                phi_h.transpose(),
                1.0,
                Par::Seq,
            );
            let o = lay.slab(s);
            for (kc, cc) in [(p.mortar_stiffness, p.mortar_damping)] {
                for i in 0..per {
                    for j in 0..per {
                        k[(o + i, o + j)] += kc * ss[(i, j)];
                        c[(o + i, o + j)] += cc * ss[(i, j)];
                    }
                    for j in 0..nh {
                        k[(o + i, h0 + j)] -= kc * sh[(i, j)];
                        k[(h0 + j, o + i)] -= kc * sh[(i, j)];
                        c[(o + i, h0 + j)] -= cc * sh[(i, j)];
                        c[(h0 + j, o + i)] -= cc * sh[(i, j)];
                    }
                }
                for i in 0..nh {
                    for j in 0..nh {
                        k[(h0 + i, h0 + j)] += kc * hh[(i, j)];
                        c[(h0 + i, h0 + j)] += cc * hh[(i, j)];
                    }
                }
            }
        }

        // Fasteners: K_rs b bᵀ with b = φ_r(x_f) on the rail, −φ_s(ξ_f) on its slab. The
        // rail–rail part of all of them at once: Φ Φᵀ with Φ the rail shapes at the fasteners.
        let (kf, cf) = (p.fastener_stiffness, p.fastener_damping);
        let nf = p.slabs * p.fasteners_per_slab;
        let mut phi_r = Mat::<f64>::zeros(nr, nf);
        for s in 0..p.slabs {
            let o = lay.slab(s);
            for f in 0..p.fasteners_per_slab {
                let xf = p.fastener_x(s, f);
                let col = phi_r.col_as_slice_mut(s * p.fasteners_per_slab + f);
                self.rail.shapes(xf, col);
                self.slab.shapes(xf - p.slab_start(s), &mut phi_s);
                for i in 0..nr {
                    for j in 0..per {
                        let g = col[i] * phi_s[j];
                        k[(r0 + i, o + j)] -= kf * g;
                        k[(o + j, r0 + i)] -= kf * g;
                        c[(r0 + i, o + j)] -= cf * g;
                        c[(o + j, r0 + i)] -= cf * g;
                    }
                }
                for i in 0..per {
                    for j in 0..per {
                        let g = phi_s[i] * phi_s[j];
                        k[(o + i, o + j)] += kf * g;
                        c[(o + i, o + j)] += cf * g;
                    }
                }
            }
        }
        let mut g = Mat::<f64>::zeros(nr, nr);
        matmul(
            g.as_mut(),
            Accum::Replace,
            phi_r.as_ref(),
            phi_r.transpose(),
            1.0,
            Par::Seq,
        );
        for j in 0..nr {
            for i in 0..nr {
                k[(r0 + i, r0 + j)] += kf * g[(i, j)];
                c[(r0 + i, r0 + j)] += cf * g[(i, j)];
            }
        }
    }
}

/// ∫ φ φᵀ dx of a beam's modes over the quadrature `points`.
fn gram(beam: &SimplySupportedBeam, points: &[(f64, f64)]) -> Mat<f64> {
    let n = beam.modes;
    let mut phi = Mat::<f64>::zeros(n, points.len());
    let mut phi_w = Mat::<f64>::zeros(n, points.len());
    for (col, &(x, w)) in points.iter().enumerate() {
        beam.shapes(x, phi.col_as_slice_mut(col));
        for i in 0..n {
            phi_w[(i, col)] = w * phi[(i, col)];
        }
    }
    let mut g = Mat::zeros(n, n);
    matmul(
        g.as_mut(),
        Accum::Replace,
        phi_w.as_ref(),
        phi.transpose(),
        1.0,
        Par::Seq,
    );
    g
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Scenario;
    use faer::Side;

    /// The assembled stiffness of the base on a uniform subgrade, with nothing else attached: its
    /// eigenvalues are those of a simply supported beam on a Winkler bed, ω_n² = (nπ/L)⁴ EI/m + k/m.
    /// The zone's subgrade is sampled by the midpoint rule (0.05 m points, all active under the
    /// contact pattern): over the 5 m of 120.8 m it perturbs the k/m term by at most
    /// (5/120.8)·h²(2nπ/L)²/24 ≈ 5e-6 for the lowest 20 modes checked; tolerance 1e-5.
    #[test]
    fn base_on_subgrade_frequencies() {
        let track = TrackParams {
            mortar_stiffness: 0.0,
            mortar_damping: 0.0,
            ..TrackParams::default()
        };
        let numerics = Numerics {
            base_modes: 40,
            ..Numerics::default()
        };
        let mut settlement = Scenario::default().settlement;
        settlement.pattern = crate::Pattern::Contact;
        settlement.depth = 0.0;
        let model = TrackModel::new(&track, &settlement, &numerics);
        let lay = model.layout(0);
        let n = lay.n();
        let mut mass = vec![0.0; n];
        let mut k = Mat::zeros(n, n);
        let mut c = Mat::zeros(n, n);
        let mut g = vec![0.0; n];
        model.assemble(&lay, &mut mass, k.as_mut(), c.as_mut(), &mut g);
        let (h0, nh) = (lay.base0(), lay.nh);
        // Add the zone points (always active under the contact pattern).
        let mut kb = Mat::from_fn(nh, nh, |i, j| k[(h0 + i, h0 + j)]);
        for j in 0..model.zone.x.len() {
            let w = model.zone.weight[j] * track.subgrade_stiffness;
            let phi = model.zone.phi.col_as_slice(j);
            for a in 0..nh {
                for b in 0..nh {
                    kb[(a, b)] += w * phi[a] * phi[b];
                }
            }
        }
        let mut ev: Vec<f64> = kb.self_adjoint_eigenvalues(Side::Lower).unwrap();
        ev.sort_by(f64::total_cmp);
        let base = &model.base;
        for (i, got) in ev.iter().take(20).enumerate() {
            let want = base.omega(i + 1).powi(2) + track.subgrade_stiffness / base.mass;
            assert!(
                (got / want - 1.0).abs() < 1e-5,
                "mode {}: {got} vs {want}",
                i + 1
            );
        }
    }
}
