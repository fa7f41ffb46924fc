//! The modal track's contact iteration on the interface: wheel–rail springs and the zone's
//! subgrade points, in Schur-complement form.
//!
//! After the linear part of a Newmark step has been factored (A = L Lᵀ), every contact element
//! i (a wheel or a zone point) is a vector b_i of the system, a stiffness κ_i and an offset d_i:
//! while it is active it adds the force f_i = κ_i b_iᵀq − d_i (N, positive in compression), and
//! A q = r − Σ_i f_i b_i. With y_i = L⁻¹ b_i, z₀ = L⁻¹ r and G_ik = y_i·y_k, the interface
//! displacements are u_i = b_iᵀ q = y_i·z₀ − Σ_k G_ik f_k, so on an active set S the forces solve
//! the small symmetric positive definite system
//!
//! ```text
//! (diag(1/κ_S) + G_SS) f_S = u₀_S − d_S/κ_S
//! ```
//!
//! This is the paper's trial-iterate algorithm in Schur-complement form: a trial set (no zone
//! contact on a cold start, as in the paper, or the previous step's set), a solve for the forces
//! and displacements, a new set from the displacements (zone point: where the base reaches the
//! settled surface, u − s > 0, and the Kelvin force is compressive; wheel: where the force is
//! compressive), repeated until the set no longer changes or no interface displacement changes
//! by more than the tolerance e between two iterations. The zone block of the system is factored
//! once per set and kept while the set stays the same; the few wheels enter through a second,
//! tiny Schur complement on top of it.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::{Mat, MatMut, MatRef, Par};

use crate::SolveError;
use crate::contact::{CYCLE_FACTOR, ZoneRule};

/// The zone–wheel block G_zw of the interface matrix. Only its rows for the active zone points
/// and its product with the wheel forces are needed, which costs a fraction of the whole block
/// when few points bear.
pub trait Coupling {
    /// Rows `idx` of G_zw into `out`: idx.len() × n_w, column after column.
    fn rows(&mut self, idx: &[usize], out: &mut [f64]);
    /// `out[i] = Σ_w G_zw[i, w] f_w` for every zone point i.
    fn apply(&mut self, f: &[f64], out: &mut [f64]);
}

/// G_zw held as a matrix.
pub struct DenseCoupling<'a>(pub MatRef<'a, f64>);

impl Coupling for DenseCoupling<'_> {
    fn rows(&mut self, idx: &[usize], out: &mut [f64]) {
        let m = idx.len();
        for w in 0..self.0.ncols() {
            for (a, &i) in idx.iter().enumerate() {
                out[a + w * m] = self.0[(i, w)];
            }
        }
    }

    fn apply(&mut self, f: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = (0..self.0.ncols()).map(|w| self.0[(i, w)] * f[w]).sum();
        }
    }
}

/// One interface problem.
pub struct Interface<'a> {
    /// Zone–zone block of G, n_z × n_z.
    pub gzz: MatRef<'a, f64>,
    /// Zone–wheel block of G.
    pub gzw: &'a mut dyn Coupling,
    /// Wheel–wheel block of G, n_w × n_w.
    pub gww: MatRef<'a, f64>,
    /// Identifies `gzz`: the zone factorisation is reused while it stays the same.
    pub gzz_id: u64,
    /// Free zone displacements y·z₀.
    pub u0z: &'a [f64],
    /// Free wheel displacements.
    pub u0w: &'a [f64],
    /// Zone point stiffnesses κ_j.
    pub kz: &'a [f64],
    /// Zone point offsets d.
    pub dz: &'a [f64],
    /// Settled surface at the zone points.
    pub surface: &'a [f64],
    /// Wheel stiffness κ.
    pub kw: f64,
    /// Wheel offsets d.
    pub dw: &'a [f64],
    /// Zone rule.
    pub rule: ZoneRule,
}

/// Workspace and result of the contact iteration.
pub struct ContactSolver {
    /// Active zone points.
    pub zone_active: Vec<bool>,
    /// Active wheels.
    pub wheel_active: Vec<bool>,
    /// Zone forces, N (zero where inactive).
    pub fz: Vec<f64>,
    /// Wheel forces, N (zero where inactive).
    pub fw: Vec<f64>,
    /// Zone displacements.
    pub uz: Vec<f64>,
    /// Wheel interface displacements.
    pub uw: Vec<f64>,
    idx: Vec<usize>,
    widx: Vec<usize>,
    factored: Option<u64>,
    factored_set: Vec<bool>,
    p: Mat<f64>,
    x: Mat<f64>,
    h: Mat<f64>,
    rz: Vec<f64>,
    rw: Vec<f64>,
    t: Vec<f64>,
    uz_prev: Vec<f64>,
    uw_prev: Vec<f64>,
    /// Rows of G_zw for the active zone points (column-major, leading dimension the set size).
    gsw: Vec<f64>,
    /// G_zw f_w.
    wz: Vec<f64>,
    new_zone: Vec<bool>,
    new_wheel: Vec<bool>,
    zone_before: Vec<bool>,
    wheel_before: Vec<bool>,
    buf: MemBuffer,
}

impl ContactSolver {
    /// A solver for `nz` zone points and up to `nw` wheels.
    pub fn new(nz: usize, nw: usize) -> Self {
        let req = llt::factor::cholesky_in_place_scratch::<f64>(
            nz.max(nw).max(1),
            Par::Seq,
            Default::default(),
        );
        Self {
            zone_active: vec![false; nz],
            wheel_active: vec![true; nw],
            fz: vec![0.0; nz],
            fw: vec![0.0; nw],
            uz: vec![0.0; nz],
            uw: vec![0.0; nw],
            idx: Vec::with_capacity(nz),
            widx: Vec::with_capacity(nw),
            factored: None,
            factored_set: vec![false; nz],
            p: Mat::zeros(nz, nz),
            x: Mat::zeros(nz, nw),
            h: Mat::zeros(nw, nw),
            rz: vec![0.0; nz],
            rw: vec![0.0; nw],
            t: vec![0.0; nz],
            uz_prev: vec![0.0; nz],
            uw_prev: vec![0.0; nw],
            gsw: vec![0.0; nz * nw],
            wz: vec![0.0; nz],
            new_zone: vec![false; nz],
            new_wheel: vec![false; nw],
            zone_before: vec![false; nz],
            wheel_before: vec![false; nw],
            buf: MemBuffer::new(req),
        }
    }

    /// Solves the interface problem. `cold` starts the zone from no contact (the paper's trial);
    /// otherwise from the current [`Self::zone_active`]. Returns the iterations (solves) and the
    /// last change of the interface displacements, m (0 when the first trial set held). The
    /// iteration stops when the set no longer changes, when no interface displacement changed
    /// by more than `tolerance` (the paper's rule), or when the set alternates between two
    /// members whose displacements differ by less than [`CYCLE_FACTOR`] × `tolerance`.
    pub fn solve(
        &mut self,
        d: &mut Interface<'_>,
        tolerance: f64,
        max_iterations: usize,
        cold: bool,
    ) -> Result<(u32, f64), SolveError> {
        let nz = d.u0z.len();
        let nw = d.u0w.len();
        match d.rule {
            ZoneRule::Bilateral => self.zone_active[..nz].fill(true),
            ZoneRule::Off => self.zone_active[..nz].fill(false),
            ZoneRule::Unilateral if cold => self.zone_active[..nz].fill(false),
            ZoneRule::Unilateral => {}
        }
        let mut residual = 0.0;
        for it in 1..=max_iterations {
            self.solve_set(d);
            if it > 1 {
                residual = max_change(&self.uz[..nz], &self.uz_prev[..nz])
                    .max(max_change(&self.uw[..nw], &self.uw_prev[..nw]));
            }
            self.classify(d);
            let same = self.new_zone[..nz] == self.zone_active[..nz]
                && self.new_wheel[..nw] == self.wheel_active[..nw];
            if same || (it > 1 && residual < tolerance) {
                return Ok((it as u32, residual));
            }
            // A point that grazes the settled surface (force and gap both ~0) can make the set
            // alternate between two members with displacements that differ by about e; the
            // alternation is accepted once it is within CYCLE_FACTOR × e, with that difference
            // reported as the residual.
            let cycling = it > 2
                && self.new_zone[..nz] == self.zone_before[..nz]
                && self.new_wheel[..nw] == self.wheel_before[..nw];
            if cycling && residual < CYCLE_FACTOR * tolerance {
                return Ok((it as u32, residual));
            }
            self.zone_before[..nz].copy_from_slice(&self.zone_active[..nz]);
            self.wheel_before[..nw].copy_from_slice(&self.wheel_active[..nw]);
            self.zone_active[..nz].copy_from_slice(&self.new_zone[..nz]);
            self.wheel_active[..nw].copy_from_slice(&self.new_wheel[..nw]);
            self.uz_prev[..nz].copy_from_slice(&self.uz[..nz]);
            self.uw_prev[..nw].copy_from_slice(&self.uw[..nw]);
        }
        Err(SolveError::ContactNotConverged {
            iterations: max_iterations as u32,
            residual,
        })
    }

    /// Forgets the cached zone factorisation (the caller's G changed).
    pub fn invalidate(&mut self) {
        self.factored = None;
    }

    fn solve_set(&mut self, d: &mut Interface<'_>) {
        let nz = d.u0z.len();
        let nw = d.u0w.len();
        self.idx.clear();
        self.idx.extend((0..nz).filter(|&i| self.zone_active[i]));
        self.widx.clear();
        self.widx.extend((0..nw).filter(|&i| self.wheel_active[i]));
        let m = self.idx.len();
        let mw = self.widx.len();
        let stack = MemStack::new(&mut self.buf);

        // Zone block P = diag(1/κ) + G_SS, factored once per set.
        let cached =
            self.factored == Some(d.gzz_id) && self.factored_set[..nz] == self.zone_active[..nz];
        if !cached && m > 0 {
            for (a, &i) in self.idx.iter().enumerate() {
                for (b, &j) in self.idx.iter().enumerate() {
                    self.p[(a, b)] = d.gzz[(i, j)] + if a == b { 1.0 / d.kz[i] } else { 0.0 };
                }
            }
            llt::factor::cholesky_in_place(
                self.p.as_mut().submatrix_mut(0, 0, m, m),
                Default::default(),
                Par::Seq,
                stack,
                Default::default(),
            )
            .expect("diag(1/κ) + G is positive definite");
        }
        self.factored = Some(d.gzz_id);
        self.factored_set[..nz].copy_from_slice(&self.zone_active[..nz]);
        let pl = self.p.as_ref().submatrix(0, 0, m, m);
        // G_zw rows for the set: every wheel's, a lifted wheel's displacement needs them too.
        if nw > 0 && m > 0 {
            d.gzw.rows(&self.idx, &mut self.gsw[..m * nw]);
        }
        let gsw = &self.gsw;

        for (a, &i) in self.idx.iter().enumerate() {
            self.rz[a] = d.u0z[i] - d.dz[i] / d.kz[i];
        }
        self.fw[..nw].fill(0.0);
        if mw > 0 {
            // X = P⁻¹ G_{S,W}; H = diag(1/κ_w) + G_WW − G_WS X; H f_w = r_w − Xᵀ r_z.
            for a in 0..m {
                for (b, &w) in self.widx.iter().enumerate() {
                    self.x[(a, b)] = gsw[a + w * m];
                }
            }
            if m > 0 {
                llt::solve::solve_in_place(
                    pl,
                    self.x.as_mut().submatrix_mut(0, 0, m, mw),
                    Par::Seq,
                    stack,
                );
            }
            for (a, &wa) in self.widx.iter().enumerate() {
                let mut ra = d.u0w[wa] - d.dw[wa] / d.kw;
                for c in 0..m {
                    ra -= self.x[(c, a)] * self.rz[c];
                }
                self.rw[a] = ra;
                for (b, &wb) in self.widx.iter().enumerate() {
                    let mut hab = d.gww[(wa, wb)] + if a == b { 1.0 / d.kw } else { 0.0 };
                    for c in 0..m {
                        hab -= gsw[c + wa * m] * self.x[(c, b)];
                    }
                    self.h[(a, b)] = hab;
                }
            }
            llt::factor::cholesky_in_place(
                self.h.as_mut().submatrix_mut(0, 0, mw, mw),
                Default::default(),
                Par::Seq,
                stack,
                Default::default(),
            )
            .expect("the wheel Schur complement is positive definite");
            llt::solve::solve_in_place(
                self.h.as_ref().submatrix(0, 0, mw, mw),
                col_mut(&mut self.rw[..mw]),
                Par::Seq,
                stack,
            );
            for (a, &w) in self.widx.iter().enumerate() {
                self.fw[w] = self.rw[a];
            }
        }
        self.fz[..nz].fill(0.0);
        if m > 0 {
            for c in 0..m {
                let mut t = self.rz[c];
                for &w in &self.widx {
                    t -= gsw[c + w * m] * self.fw[w];
                }
                self.t[c] = t;
            }
            llt::solve::solve_in_place(pl, col_mut(&mut self.t[..m]), Par::Seq, stack);
            for (c, &i) in self.idx.iter().enumerate() {
                self.fz[i] = self.t[c];
            }
        }

        // Interface displacements for every element, active or not.
        if mw > 0 {
            d.gzw.apply(&self.fw[..nw], &mut self.wz[..nz]);
        } else {
            self.wz[..nz].fill(0.0);
        }
        for i in 0..nz {
            let mut u = d.u0z[i] - self.wz[i];
            for &j in &self.idx {
                u -= d.gzz[(i, j)] * self.fz[j];
            }
            self.uz[i] = u;
        }
        for a in 0..nw {
            let mut u = d.u0w[a];
            for (c, &j) in self.idx.iter().enumerate() {
                u -= self.gsw[c + a * m] * self.fz[j];
            }
            for &w in &self.widx {
                u -= d.gww[(a, w)] * self.fw[w];
            }
            self.uw[a] = u;
        }
    }

    fn classify(&mut self, d: &Interface<'_>) {
        let nz = d.u0z.len();
        for i in 0..nz {
            self.new_zone[i] = match d.rule {
                ZoneRule::Bilateral => true,
                ZoneRule::Off => false,
                ZoneRule::Unilateral => {
                    self.uz[i] - d.surface[i] > 0.0 && d.kz[i] * self.uz[i] - d.dz[i] > 0.0
                }
            };
        }
        for a in 0..d.u0w.len() {
            self.new_wheel[a] = d.kw * self.uw[a] - d.dw[a] > 0.0;
        }
    }
}

fn max_change(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn col_mut(v: &mut [f64]) -> MatMut<'_, f64> {
    let n = v.len();
    MatMut::from_column_major_slice_mut(v, n, 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal::beams::FreeFreeBeam;
    use faer::Side;

    /// Tensionless Winkler foundation, weightless beam, central point load: the contact half-length
    /// is βa = π/2 and the peak deflection and moment are coth(π/2) = 1.0903 × those of the
    /// bilateral foundation. The beam is free–free (12 m, βL/2 = 5.4), so the lifted ends are
    /// straight and unloaded as on an infinite beam; the foundation is sampled by 0.01 m contact
    /// points (βh = 0.009) and solved by the contact iteration of the track model. The central
    /// 0.5 m, certainly in contact, is held bilaterally in the factored matrix so that the rigid
    /// modes are supported. Both foundations use the same points and modes, so the ratios are free of
    /// the modal truncation. Tolerances: the half-length to one point spacing, the deflection ratio
    /// and the moment ratio to 2e-3 (the moment from the statics of the free half beam).
    #[test]
    fn tensionless_winkler_beam() {
        let (ei, k): (f64, f64) = (1.097e8, 2.85e8);
        let beta = (k / (4.0 * ei)).powf(0.25);
        let length = 12.0;
        let beam = FreeFreeBeam::new(length, ei, 1.0, 118);
        let n = beam.modes();
        let x0 = 0.5 * length;
        let h = 0.01;
        let xs: Vec<f64> = (0..1200).map(|j| (j as f64 + 0.5) * h).collect();
        let held: Vec<usize> = (0..xs.len())
            .filter(|&j| (xs[j] - x0).abs() < 0.25)
            .collect();
        let free: Vec<usize> = (0..xs.len())
            .filter(|&j| (xs[j] - x0).abs() >= 0.25)
            .collect();
        let shapes = |x: f64| {
            let mut phi = vec![0.0; n];
            beam.shapes(x, &mut phi);
            phi
        };
        let kz = k * h;
        let mut a = Mat::<f64>::zeros(n, n);
        for i in 2..n {
            a[(i, i)] = beam.omega(i).powi(2);
        }
        for &j in &held {
            let phi = shapes(xs[j]);
            for p in 0..n {
                for q in 0..n {
                    a[(p, q)] += kz * phi[p] * phi[q];
                }
            }
        }
        let llt = a.llt(Side::Lower).unwrap();
        let l = llt.L();
        let nz = free.len();
        let mut y = Mat::<f64>::zeros(n, nz);
        for (c, &j) in free.iter().enumerate() {
            let phi = shapes(xs[j]);
            for p in 0..n {
                y[(p, c)] = phi[p];
            }
        }
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(
            l,
            y.as_mut(),
            faer::Par::Seq,
        );
        let gzz = y.transpose() * &y;
        let p_load = 1.0e5;
        let mut z0 = Mat::<f64>::zeros(n, 1);
        let phi0 = shapes(x0);
        for p in 0..n {
            z0[(p, 0)] = p_load * phi0[p];
        }
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(
            l,
            z0.as_mut(),
            faer::Par::Seq,
        );
        let u0: Vec<f64> = (0..nz)
            .map(|c| (0..n).map(|p| y[(p, c)] * z0[(p, 0)]).sum())
            .collect();
        let zeros = vec![0.0; nz];
        let kzs = vec![kz; nz];
        let none: [f64; 0] = [];
        let empty = Mat::<f64>::zeros(nz, 0);
        let empty_w = Mat::<f64>::zeros(0, 0);
        let solve = |rule: ZoneRule| -> (Mat<f64>, Vec<bool>, Vec<f64>) {
            let mut solver = ContactSolver::new(nz, 0);
            let mut no_wheels = DenseCoupling(empty.as_ref());
            let mut iface = Interface {
                gzz: gzz.as_ref(),
                gzw: &mut no_wheels,
                gww: empty_w.as_ref(),
                gzz_id: 1,
                u0z: &u0,
                u0w: &none,
                kz: &kzs,
                dz: &zeros,
                surface: &zeros,
                kw: 1.0,
                dw: &none,
                rule,
            };
            solver.solve(&mut iface, 1e-12, 200, true).unwrap();
            // q = L⁻ᵀ (z₀ − Σ f_j y_j)
            let mut q = z0.clone();
            for c in 0..nz {
                for p in 0..n {
                    q[(p, 0)] -= solver.fz[c] * y[(p, c)];
                }
            }
            faer::linalg::triangular_solve::solve_upper_triangular_in_place(
                l.transpose(),
                q.as_mut(),
                faer::Par::Seq,
            );
            (q, solver.zone_active.clone(), solver.fz.clone())
        };
        let w = |q: &Mat<f64>, x: f64| -> f64 {
            let phi = shapes(x);
            (0..n).map(|p| phi[p] * q[(p, 0)]).sum()
        };
        // The moment under the load from the statics of the free right half: the foundation forces
        // times their lever arms (exact for a weightless beam, no modal truncation).
        let moment = |q: &Mat<f64>, fz: &[f64]| -> f64 {
            let held_part: f64 = held
                .iter()
                .filter(|&&j| xs[j] > x0)
                .map(|&j| kz * w(q, xs[j]) * (xs[j] - x0))
                .sum();
            let free_part: f64 = free
                .iter()
                .zip(fz)
                .filter(|(j, _)| xs[**j] > x0)
                .map(|(&j, f)| f * (xs[j] - x0))
                .sum();
            held_part + free_part
        };
        let (q_bi, _, f_bi) = solve(ZoneRule::Bilateral);
        let (q_uni, active, f_uni) = solve(ZoneRule::Unilateral);
        let w_ratio = w(&q_uni, x0) / w(&q_bi, x0);
        let m_ratio = moment(&q_uni, &f_uni) / moment(&q_bi, &f_bi);
        let m_inf = p_load / (4.0 * beta);
        assert!(
            (moment(&q_bi, &f_bi) / m_inf - 1.0).abs() < 2e-3,
            "bilateral moment"
        );
        let coth = 1.0 / std::f64::consts::FRAC_PI_2.tanh();
        assert!(
            (w_ratio - coth).abs() < 2e-3,
            "deflection ratio {w_ratio} vs {coth}"
        );
        assert!(
            (m_ratio - coth).abs() < 2e-3,
            "moment ratio {m_ratio} vs {coth}"
        );
        // Bilateral peak against the infinite beam, Pβ/2k (end effects e^(−βL) ≈ 2e-5).
        let w_inf = p_load * beta / (2.0 * k);
        assert!(
            (w(&q_bi, x0) / w_inf - 1.0).abs() < 2e-3,
            "{} vs {w_inf}",
            w(&q_bi, x0)
        );
        let a_contact = free
            .iter()
            .zip(&active)
            .filter(|(_, a)| **a)
            .map(|(&j, _)| (xs[j] - x0).abs())
            .fold(0.0, f64::max);
        let want = std::f64::consts::FRAC_PI_2 / beta;
        assert!(
            (a_contact - want).abs() < h,
            "contact half-length {a_contact} m vs {want} m"
        );
    }
}
