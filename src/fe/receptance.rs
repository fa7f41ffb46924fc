//! The track's steady harmonic response to a force on the rail: its receptance.
//!
//! A force F̂ e^{iωt} on the rail at x_F drives the linear track (the zone's contact set held)
//! to the steady response û e^{iωt} with
//!
//! ```text
//! (K + iω C − ω² M) û = F̂ N_r(x_F)
//! ```
//!
//! K, C and M the track's own assembled matrices (`assembly`: the damping is the fasteners'
//! dashpots, the mortar's and the subgrade's consistent dashpot layers, the same C the time
//! step's mass–damping operator applies element by element), with the springs and dashpots of
//! the zone's bearing contact points added (stiffness w k_g, damping w c_g each, as in a time
//! step). The receptance at x is α(x; ω) = N_r(x)ᵀ û for F̂ = 1 N. The complex symmetric block
//! tridiagonal system is solved by block elimination from the left end, each 6 × 6 pivot block
//! by faer's partially pivoted LU; slots without an unknown keep a unit diagonal.

/// The complex scalar of the harmonic solve (faer's `c64`).
pub use faer::c64;
use faer::linalg::solvers::Solve;
use faer::{Mat, MatRef};

use super::chain::{B, BlockTridiagonal, Mat6, Slot};
use super::{FePoint, FeSystem};
use crate::SolveError;

/// A complex 6 × 6 block.
type CMat6 = [[c64; B]; B];

/// The track's matrices for the harmonic solve ([`FeSystem::harmonic`]) and its workspaces.
pub struct Harmonic {
    k: BlockTridiagonal,
    c: BlockTridiagonal,
    m: BlockTridiagonal,
    unused: Vec<(usize, usize)>,
    /// Per node: D_i⁻¹ U_i (the eliminated coupling to the next node) and D_i⁻¹ b_i.
    x: Vec<CMat6>,
    y: Vec<[c64; B]>,
}

impl FeSystem {
    /// The harmonic problem of the track with the zone's contact set of the state (the bearing
    /// points' springs and dashpots in K and C).
    pub fn harmonic(&self) -> Harmonic {
        self.harmonic_with(&self.state.zone_active)
    }

    /// The harmonic problem with zone point j bearing where `bears[j]`: its spring and dashpot
    /// the chain's subgrade layer's (k_g and c_g on the one-rail track and the symmetric chain,
    /// their roll terms on the antisymmetric chain) times the point's weight.
    pub(super) fn harmonic_with(&self, bears: &[bool]) -> Harmonic {
        assert_eq!(bears.len(), self.zone.x.len(), "one flag per zone point");
        let (mut k, mut c) = (self.k.clone(), self.c.clone());
        let hw = Slot::BaseW as usize;
        let p = &self.layers;
        for j in 0..self.zone.x.len() {
            if bears[j] {
                let (e, n) = (self.zone.elem[j], &self.zone.shape[j]);
                let outer: [[f64; 4]; 4] =
                    std::array::from_fn(|a| std::array::from_fn(|b| n[a] * n[b]));
                let w = self.zone.weight[j];
                k.add_element(e, hw, hw, &outer, w * p.subgrade_k);
                c.add_element(e, hw, hw, &outer, w * p.subgrade_c);
            }
        }
        let nodes = self.mesh.nodes();
        let zero = [[c64::new(0.0, 0.0); B]; B];
        Harmonic {
            k,
            c,
            m: self.m.clone(),
            unused: self
                .inertia
                .unused
                .iter()
                .map(|&(i, s)| (i as usize, s as usize))
                .collect(),
            x: vec![zero; nodes],
            y: vec![[c64::new(0.0, 0.0); B]; nodes],
        }
    }
}

impl Harmonic {
    /// The block (K + iω C − ω² M) from the real blocks at the same place.
    fn block(&self, omega: f64, k: &Mat6, c: &Mat6, m: &Mat6) -> CMat6 {
        std::array::from_fn(|r| {
            std::array::from_fn(|s| c64::new(k[r][s] - omega * omega * m[r][s], omega * c[r][s]))
        })
    }

    /// The rail's steady deflection amplitude at each of `at` (into `out`, m per N) under a unit
    /// harmonic force of circular frequency `omega` (rad/s, ≥ 0) on the rail at `load`.
    pub fn rail_response(
        &mut self,
        omega: f64,
        load: &FePoint,
        at: &[FePoint],
        out: &mut [c64],
    ) -> Result<(), SolveError> {
        assert_eq!(at.len(), out.len(), "one response per point");
        let n = self.k.nodes();
        let zero = c64::new(0.0, 0.0);
        let r = Slot::RailW as usize;
        // The load vector: N_r(x_F) on the rail's slots of its element's nodes.
        let rhs = |i: usize| -> [c64; B] {
            let mut b = [zero; B];
            if i == load.elem {
                b[r] = c64::new(load.rail_shape[0], 0.0);
                b[r + 1] = c64::new(load.rail_shape[1], 0.0);
            } else if i == load.elem + 1 {
                b[r] = c64::new(load.rail_shape[2], 0.0);
                b[r + 1] = c64::new(load.rail_shape[3], 0.0);
            }
            b
        };
        for i in 0..n {
            let mut d = self.block(omega, &self.k.diag[i], &self.c.diag[i], &self.m.diag[i]);
            for &(ui, s) in &self.unused {
                if ui == i {
                    d[s][s] = c64::new(1.0, 0.0);
                }
            }
            let mut b = rhs(i);
            if i > 0 {
                // Lower block (i, i − 1) = U_{i−1}ᵀ (the matrix is symmetric, not Hermitian).
                let u = self.block(
                    omega,
                    &self.k.upper[i - 1],
                    &self.c.upper[i - 1],
                    &self.m.upper[i - 1],
                );
                let (xp, yp) = (&self.x[i - 1], &self.y[i - 1]);
                for a in 0..B {
                    for t in 0..B {
                        let lt = u[t][a];
                        if lt != zero {
                            for s in 0..B {
                                d[a][s] -= lt * xp[t][s];
                            }
                            b[a] -= lt * yp[t];
                        }
                    }
                }
            }
            let dm = Mat::from_fn(B, B, |a, s| d[a][s]);
            let lu = dm.partial_piv_lu();
            let cols = if i + 1 < n { B + 1 } else { 1 };
            let mut rhs_m = Mat::from_fn(B, cols, |a, col| {
                if col == 0 {
                    b[a]
                } else {
                    let u = &self.k.upper[i];
                    let (c, m) = (&self.c.upper[i], &self.m.upper[i]);
                    c64::new(
                        u[a][col - 1] - omega * omega * m[a][col - 1],
                        omega * c[a][col - 1],
                    )
                }
            });
            lu.solve_in_place(rhs_m.as_mut());
            let sol: MatRef<'_, c64> = rhs_m.as_ref();
            for a in 0..B {
                self.y[i][a] = sol[(a, 0)];
                if cols > 1 {
                    for s in 0..B {
                        self.x[i][a][s] = sol[(a, s + 1)];
                    }
                }
            }
        }
        // Back substitution: u_i = y_i − X_i u_{i+1} (y holds u afterwards).
        for i in (0..n.saturating_sub(1)).rev() {
            let next = self.y[i + 1];
            for a in 0..B {
                let mut v = self.y[i][a];
                for s in 0..B {
                    v -= self.x[i][a][s] * next[s];
                }
                self.y[i][a] = v;
            }
        }
        for (o, p) in out.iter_mut().zip(at) {
            let (ua, ub) = (&self.y[p.elem], &self.y[p.elem + 1]);
            let v = ua[r] * p.rail_shape[0]
                + ua[r + 1] * p.rail_shape[1]
                + ub[r] * p.rail_shape[2]
                + ub[r + 1] * p.rail_shape[3];
            if !(v.re.is_finite() && v.im.is_finite()) {
                return Err(SolveError::Unsupported(
                    "the harmonic system is singular at this frequency (a mode without damping)",
                ));
            }
            *o = v;
        }
        Ok(())
    }
}
