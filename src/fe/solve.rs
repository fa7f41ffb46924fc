//! One solve's contact problem on the tree factor: the paper's trial-iterate rule.
//!
//! Each trial set of zone points is a set of springs in the factor's tail (refactored when the
//! set changes, [`FeSystem::prepare_tail`]); the wheels enter through their columns L⁻¹b
//! ([`FeSystem::wheel_columns`]) and a small dense Schur complement ([`FeSystem::solve_wheels`]).
//! The iteration stops as the paper's does; when it does not settle, [`FeSystem::robust`] solves
//! the same problem.

use faer::Mat;
use faer::Par;
use faer::linalg::triangular_solve::solve_upper_triangular_in_place;

use super::chain::{B, Slot};
use super::{Effective, FeSystem, PATH_TOLERANCE};
use crate::SolveError;
use crate::contact::{CYCLE_FACTOR, WheelSpring, ZoneRule};
use crate::state::Wheels;

impl FeSystem {
    /// The wheels' columns L⁻¹ b_w on the track (b_w = −N_r(x_w) there) with factor `eff`;
    /// only those reaching the factor's tail when `tail_only`.
    pub(super) fn wheel_columns(&mut self, eff: &Effective, tail_only: bool) {
        self.wheel_columns_every(eff, tail_only, 1);
    }

    /// [`FeSystem::wheel_columns`] of every `step`-th wheel only (the first of each group of
    /// wheels that stand at one position).
    pub(super) fn wheel_columns_every(&mut self, eff: &Effective, tail_only: bool, step: usize) {
        let tail = eff.tree.tail_position();
        let r = Slot::RailW as usize;
        for w in (0..self.nw).step_by(step) {
            if tail_only && !self.work.paths[w].reaches(tail) {
                continue;
            }
            let (e, n) = (self.work.wheel.elem[w], self.work.wheel.shape[w]);
            let mut bi = [0.0; B];
            let mut bj = [0.0; B];
            bi[r] = -n[0];
            bi[r + 1] = -n[1];
            bj[r] = -n[2];
            bj[r + 1] = -n[3];
            let (child, b0, b1) = if eff.tree.position(e) < eff.tree.position(e + 1) {
                (e, bi, bj)
            } else {
                (e + 1, bj, bi)
            };
            eff.tree
                .column(child, &b0, &b1, PATH_TOLERANCE, &mut self.work.paths[w]);
        }
    }

    /// The tail factored for the zone springs `zk` (0 where a point is off) and its forward
    /// substitution with their offsets `zd`; whether it was refactored.
    pub(super) fn prepare_tail(&mut self, eff: &mut Effective) -> Result<bool, SolveError> {
        let nz = self.zone.x.len();
        let refactor = self.factor_tail(eff)?;
        let (t0, t1) = eff.tree.tail();
        self.work.r[t0 * B..(t1 + 1) * B]
            .copy_from_slice(&self.work.tail_rhs[t0 * B..(t1 + 1) * B]);
        for j in 0..nz {
            if self.work.zk[j] > 0.0 {
                self.zone.add(j, self.work.zd[j], &mut self.work.r);
            }
        }
        eff.tree.forward(
            &mut self.work.r,
            eff.tree.tail_position(),
            self.mesh.nodes(),
        );
        Ok(refactor)
    }

    /// The zone springs and offsets of the trial set `set`: each active point's spring, its
    /// weight times `kz` (the subgrade's per metre), 0 where a point is off.
    pub(super) fn trial_springs(&mut self, kz: f64) {
        for j in 0..self.zone.x.len() {
            self.work.zk[j] = if self.work.set[j] {
                self.zone.weight[j] * kz
            } else {
                0.0
            };
            self.work.zd[j] = self.work.dz[j];
        }
    }

    /// The tail factored for the zone springs `zk`; whether it had to be refactored.
    pub(super) fn factor_tail(&mut self, eff: &mut Effective) -> Result<bool, SolveError> {
        let nz = self.zone.x.len();
        let refactor = eff.kappa != self.work.zk;
        if refactor {
            eff.delta.clear();
            for j in 0..nz {
                if self.work.zk[j] > 0.0 {
                    let (e, n) = (self.zone.elem[j], &self.zone.shape[j]);
                    eff.delta.add_point(
                        e,
                        Slot::BaseW as usize,
                        [n[0], n[1]],
                        [n[2], n[3]],
                        self.work.zk[j],
                    );
                }
            }
            eff.tree.refactor_tail(&eff.a, &eff.delta)?;
            eff.kappa.copy_from_slice(&self.work.zk);
        }
        Ok(refactor)
    }

    /// Zone displacements `uz` of z₀ − Σ f_w y_w by backward substitution over the tail.
    pub(super) fn tail_displacements(&mut self, eff: &Effective, with_wheels: bool) {
        let (t0, t1) = eff.tree.tail();
        let tail = eff.tree.tail_position();
        self.work.scratch[t0 * B..(t1 + 1) * B].copy_from_slice(&self.work.r[t0 * B..(t1 + 1) * B]);
        if with_wheels {
            for w in 0..self.nw {
                if self.work.wheel.f[w] != 0.0 && self.work.paths[w].reaches(tail) {
                    self.work.paths[w].sub_from(self.work.wheel.f[w], &mut self.work.scratch, tail);
                }
            }
        }
        eff.tree
            .backward(&mut self.work.scratch, tail, self.mesh.nodes());
        for j in 0..self.zone.x.len() {
            self.work.uz[j] = self.zone.value(j, &self.work.scratch);
        }
    }

    /// The whole solution for the present forces in place: `r` = L⁻ᵀ (z₀ − Σ f_w y_w) on the
    /// track, `q_v` the vehicle's; the solution is then `r`.
    pub(super) fn solution_in_place(&mut self, eff: &Effective, wheels: Wheels<'_>) {
        if !matches!(wheels, Wheels::Loads(_)) {
            for w in 0..self.nw {
                let f = self.work.wheel.f[w];
                if f != 0.0 {
                    self.work.paths[w].sub_from(f, &mut self.work.r, 0);
                }
            }
        }
        eff.tree.backward(&mut self.work.r, 0, self.mesh.nodes());
        if matches!(wheels, Wheels::Vehicle) && self.nv > 0 {
            self.work.q_v.copy_from(&self.work.rv);
            for w in 0..self.nw {
                let f = self.work.wheel.f[w];
                for i in 0..self.nv {
                    self.work.q_v[(i, 0)] -= f * eff.yvw[(i, w)];
                }
            }
            solve_upper_triangular_in_place(eff.lv.transpose(), self.work.q_v.as_mut(), Par::Seq);
        }
        self.work.solution_in_r = true;
    }

    /// The whole solution for the present forces: `out_t` = L⁻ᵀ (z₀ − Σ f_w y_w) on the track,
    /// `out_v` the vehicle's likewise (when it takes part).
    pub(super) fn full_solution(
        &self,
        eff: &Effective,
        wheels: Wheels<'_>,
        out_t: &mut [f64],
        out_v: &mut Mat<f64>,
    ) {
        out_t.copy_from_slice(&self.work.r);
        if !matches!(wheels, Wheels::Loads(_)) {
            for w in 0..self.nw {
                let f = self.work.wheel.f[w];
                if f != 0.0 {
                    self.work.paths[w].sub_from(f, out_t, 0);
                }
            }
        }
        eff.tree.backward(out_t, 0, self.mesh.nodes());
        if matches!(wheels, Wheels::Vehicle) && self.nv > 0 {
            out_v.copy_from(&self.work.rv);
            for w in 0..self.nw {
                let f = self.work.wheel.f[w];
                for i in 0..self.nv {
                    out_v[(i, 0)] -= f * eff.yvw[(i, w)];
                }
            }
            solve_upper_triangular_in_place(eff.lv.transpose(), out_v.as_mut(), Par::Seq);
        }
    }

    /// The contact iteration of one solve. On entry `r` holds L⁻¹ of the right-hand side on
    /// every position before the factor's tail and the tail's right-hand side with the pushes
    /// of the rest (also in `tail_rhs`); `dz` the zone offsets; for wheels, their location,
    /// offsets `wheel.d` and (vehicle) `rv` = L_v⁻¹ r_v. On return `q_t`, `q_v` hold the
    /// solution, `fz`, `wheel.f` the forces and `set`, `wheel.active` the sets; the iterations
    /// and the last displacement change, and whether [`FeSystem::robust`] was needed.
    ///
    /// The paper's trial-iterate rule comes first: a trial set, a solve, a new set from the
    /// displacements, until the set holds or no displacement changes by more than the
    /// tolerance e (a two-set alternation within [`CYCLE_FACTOR`] e counts as converged). When
    /// the sets still alternate, or the iteration reaches its cap, the same contact problem is
    /// solved by [`FeSystem::robust`].
    pub(super) fn iterate(
        &mut self,
        eff: &mut Effective,
        wheels: Wheels<'_>,
        cold: bool,
    ) -> Result<(u32, f64, bool), SolveError> {
        let nz = self.zone.x.len();
        let with_wheels = !matches!(wheels, Wheels::Loads(_));
        let with_vehicle = matches!(wheels, Wheels::Vehicle);
        match self.rule {
            ZoneRule::Bilateral => self.work.set.fill(true),
            ZoneRule::Off => self.work.set.fill(false),
            ZoneRule::Unilateral if cold => self.work.set.fill(false),
            ZoneRule::Unilateral => self.work.set.copy_from_slice(&self.state.zone_active),
        }
        if with_wheels {
            self.work
                .wheel
                .active
                .copy_from_slice(&self.state.wheel_active);
        }
        let tol = self.numerics.tolerance;
        let mut residual = 0.0;
        let mut columns_done = false;
        let cap = self.numerics.max_iterations;
        let mut it = 0;
        while it < cap {
            it += 1;
            self.trial_springs(eff.kz);
            let refactored = self.prepare_tail(eff)?;
            if with_wheels && (!columns_done || refactored) {
                self.wheel_columns(eff, columns_done);
                columns_done = true;
            }
            if with_wheels {
                self.solve_wheels_law(eff, with_vehicle)?;
            }
            self.tail_displacements(eff, with_wheels);
            if it > 1 {
                residual = max_change(&self.work.uz, &self.work.uz_prev)
                    .max(max_change(&self.work.wheel.u, &self.work.wheel.u_prev));
            }
            for j in 0..nz {
                self.work.new_set[j] = match self.rule {
                    ZoneRule::Bilateral => true,
                    ZoneRule::Off => false,
                    ZoneRule::Unilateral => {
                        self.work.uz[j] - self.zone.surface[j] > 0.0
                            && self.zone.weight[j] * eff.kz * self.work.uz[j] - self.work.dz[j]
                                > 0.0
                    }
                };
            }
            let same = self.work.new_set == self.work.set;
            let cycling = it > 2
                && self.work.new_set == self.work.set_before
                && self.work.wheel.active == self.work.wheel_before;
            if same || (it > 1 && residual < tol) || (cycling && residual < CYCLE_FACTOR * tol) {
                self.solution_in_place(eff, wheels);
                for j in 0..nz {
                    self.work.fz[j] = if self.work.set[j] {
                        self.zone.weight[j] * eff.kz * self.work.uz[j] - self.work.dz[j]
                    } else {
                        0.0
                    };
                }
                return Ok((it as u32, residual, false));
            }
            if cycling {
                break;
            }
            self.work.set_before.copy_from_slice(&self.work.set);
            self.work
                .wheel_before
                .copy_from_slice(&self.work.wheel.active);
            self.work.set.copy_from_slice(&self.work.new_set);
            self.work.uz_prev.copy_from_slice(&self.work.uz);
            self.work.wheel.u_prev.copy_from_slice(&self.work.wheel.u);
        }
        let more = self.robust(eff, wheels)?;
        self.work.solution_in_r = false;
        Ok((it as u32 + more, self.numerics.tolerance, true))
    }

    /// The wheel forces under the contact law for the present columns and offsets, the bearing
    /// set updated: the linear spring's problem directly ([`FeSystem::solve_wheels`]); Hertz's
    /// by Newton on the compressions, each iteration the linear problem of the law's tangent at
    /// the iterate, F ≈ k_t Δ − (k_t Δ_k − F(Δ_k)), until no compression changes by more than
    /// [`HERTZ_TOLERANCE`]. The law F = (Δ/G)^{3/2} (in series with the rail's interior
    /// compliance) is convex in Δ, so Newton approaches its root from above once it has
    /// overshot, without oscillating; the forces returned are the law's at the last iterate.
    pub(super) fn solve_wheels_law(
        &mut self,
        eff: &Effective,
        with_vehicle: bool,
    ) -> Result<(), SolveError> {
        if self.spring.is_linear() {
            self.solve_wheels(eff, with_vehicle, true);
            return Ok(());
        }
        self.wheel_interface(eff, with_vehicle);
        self.work.wheel.law(&self.spring, &self.state.wheel_force)
    }

    /// The wheel forces for the present columns and offsets: u₀, G over all wheels, then the
    /// small dense problem on the bearing set, updated until it holds when `update_set` (at
    /// most one pass per wheel besides the first), or for the given set only.
    pub(super) fn solve_wheels(&mut self, eff: &Effective, with_vehicle: bool, update_set: bool) {
        self.wheel_interface(eff, with_vehicle);
        self.wheel_forces(update_set);
    }

    /// The wheels' free displacements u₀ and their coupling G for the present columns.
    fn wheel_interface(&mut self, eff: &Effective, with_vehicle: bool) {
        let nw = self.nw;
        let ww = &mut self.work.wheel;
        for a in 0..nw {
            let mut u = self.work.paths[a].dot(&self.work.r);
            if with_vehicle {
                u += (0..self.nv)
                    .map(|i| eff.yvw[(i, a)] * self.work.rv[(i, 0)])
                    .sum::<f64>();
            }
            ww.u0[a] = u;
            for b in 0..=a {
                let mut g = if self.work.paths[a].overlaps(&self.work.paths[b]) {
                    self.work.paths[a].dot_path(&self.work.paths[b])
                } else {
                    0.0
                };
                if with_vehicle {
                    g += eff.gvw[a * nw + b];
                }
                ww.g[a * nw + b] = g;
                ww.g[b * nw + a] = g;
            }
        }
    }

    /// The small dense problem of [`FeSystem::solve_wheels`] for the present u₀ and G.
    fn wheel_forces(&mut self, update_set: bool) {
        self.work.wheel.forces(update_set);
    }
}

impl super::WheelWork {
    /// Hertz's law on the wheels for the present u₀ and G (see [`FeSystem::solve_wheels_law`]),
    /// the first linearisation at the forces `state_force` (the last step's).
    pub(super) fn law(
        &mut self,
        spring: &WheelSpring,
        state_force: &[f64],
    ) -> Result<(), SolveError> {
        let nw = self.f.len();
        let spring = *spring;
        let ww = self;
        // The first linearisation at the forces of the state (the last step's).
        for w in 0..nw {
            let (f, c) = (state_force[w].max(0.0), ww.interior[w]);
            ww.delta[w] = if f > 0.0 {
                spring.compression(f) + c * f
            } else {
                0.0
            };
            linearise(ww, &spring, w, f);
        }
        for _ in 0..HERTZ_ITERATIONS {
            ww.forces(true);
            let mut change = 0.0f64;
            for w in 0..nw {
                let delta = ww.u[w] - ww.e[w];
                change = change.max((delta - ww.delta[w]).abs());
                ww.delta[w] = delta;
                let f = spring.force(delta, ww.interior[w]);
                linearise(ww, &spring, w, f);
            }
            if change <= HERTZ_TOLERANCE {
                for w in 0..nw {
                    ww.f[w] = spring.force(ww.delta[w], ww.interior[w]);
                    ww.active[w] = ww.f[w] > 0.0;
                }
                return Ok(());
            }
        }
        Err(SolveError::ContactNotConverged {
            iterations: HERTZ_ITERATIONS,
            residual: f64::NAN,
        })
    }

    /// The small dense problem on the bearing set for the present u₀ and G, updated until it
    /// holds when `update_set` (at most one pass per wheel besides the first), or for the
    /// given set only.
    pub(super) fn forces(&mut self, update_set: bool) {
        let nw = self.f.len();
        let ww = self;
        for _ in 0..=nw {
            ww.idx.clear();
            ww.idx.extend((0..nw).filter(|&w| ww.active[w]));
            let m = ww.idx.len();
            for (a, &wa) in ww.idx.iter().enumerate() {
                ww.rhs[a] = ww.u0[wa] - ww.d[wa] / ww.kappa[wa];
                for (b, &wb) in ww.idx.iter().enumerate() {
                    ww.h[a * m + b] =
                        ww.g[wa * nw + wb] + if a == b { 1.0 / ww.kappa[wa] } else { 0.0 };
                }
            }
            dense_spd_solve(&mut ww.h[..m * m], m, &mut ww.rhs[..m]);
            ww.f.fill(0.0);
            for (a, &wa) in ww.idx.iter().enumerate() {
                ww.f[wa] = ww.rhs[a];
            }
            let mut changed = false;
            for a in 0..nw {
                if !update_set {
                    let u = ww.u0[a] - (0..nw).map(|b| ww.g[a * nw + b] * ww.f[b]).sum::<f64>();
                    ww.u[a] = u;
                    continue;
                }
                let u = ww.u0[a] - (0..nw).map(|b| ww.g[a * nw + b] * ww.f[b]).sum::<f64>();
                ww.u[a] = u;
                let bears = ww.kappa[a] * u - ww.d[a] > 0.0;
                ww.new_active[a] = bears;
                changed |= bears != ww.active[a];
            }
            if !changed {
                break;
            }
            ww.active.copy_from_slice(&ww.new_active);
        }
    }
}

/// Newton iterations of Hertz's law on the wheels, at most.
const HERTZ_ITERATIONS: u32 = 50;

/// Hertz's Newton iteration stops when no wheel's compression changes by more than this, m:
/// 1e-9 of the static compression (about 9e-5 m), a force change of about 1e-4 N.
const HERTZ_TOLERANCE: f64 = 1e-13;

/// Wheel `w`'s spring linearised at the force `f` and the compression `ww.delta[w]`:
/// κ = k_t and d = k_t (e + Δ_k) − f in f = κ u − d (at Δ_k = 0 for a wheel off the rail, so
/// that it bears again where its compression turns positive).
fn linearise(ww: &mut super::WheelWork, spring: &WheelSpring, w: usize, f: f64) {
    let k = spring.tangent(f, ww.interior[w], super::HERTZ_FLOOR);
    ww.kappa[w] = k;
    ww.d[w] = k * (ww.e[w] + ww.delta[w].max(0.0)) - f;
}

/// Solves the small SPD system `a x = b` in place (`a` n × n row-major, overwritten).
pub(super) fn dense_spd_solve(a: &mut [f64], n: usize, b: &mut [f64]) {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        let d = d.max(f64::MIN_POSITIVE).sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut v = a[i * n + j];
            for k in 0..j {
                v -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = v / d;
        }
    }
    for i in 0..n {
        let mut v = b[i];
        for k in 0..i {
            v -= a[i * n + k] * b[k];
        }
        b[i] = v / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut v = b[i];
        for k in i + 1..n {
            v -= a[k * n + i] * b[k];
        }
        b[i] = v / a[i * n + i];
    }
}

pub(super) fn max_change(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}
