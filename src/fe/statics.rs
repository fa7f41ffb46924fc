//! Static equilibria: under the vehicle's statically determinate loads, with the wheels pressed
//! to given displacements, or under given wheel loads; the vehicle seated on the loaded rail;
//! the accelerations of a state; the rail's static compliance under the wheels.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par, Side};

use super::chain::{B, BlockTridiagonal, Slot, TailDelta, TreeFactor, node_mut};
use super::solve::dense_spd_solve;
use super::{Effective, FeSystem};
use crate::state::Wheels;
use crate::vehicle;
use crate::{SolveError, StepInfo};

impl FeSystem {
    /// The static equilibrium under gravity with the wheels at `x` — carrying the vehicle's
    /// static wheel loads when the system has a vehicle (it is statically determinate), or
    /// pressed by Hertz springs to the prescribed wheel displacements `z` otherwise — and the
    /// zone under the pattern's contact rule (a cold start from no contact). Velocities and
    /// accelerations are zero.
    pub fn equilibrate(&mut self, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError> {
        let mut eff = match self.statics.take() {
            Some(e) => e,
            None => self.effective(None)?,
        };
        let out = self.equilibrate_with(&mut eff, x, z);
        self.statics = Some(eff);
        out
    }

    pub(super) fn equilibrate_with(
        &mut self,
        eff: &mut Effective,
        x: &[f64],
        z: Option<&[f64]>,
    ) -> Result<StepInfo, SolveError> {
        self.locate_wheels(x);
        let vehicle_loads;
        let wheels = match (z, &self.vehicle) {
            (Some(z), _) => Wheels::Pressed(z),
            (None, Some(v)) => {
                vehicle_loads = vec![v.static_wheel_load(); self.nw];
                Wheels::Loads(&vehicle_loads)
            }
            (None, None) => panic!("wheel displacements are prescribed without a vehicle"),
        };
        self.equilibrate_as(eff, x, wheels, true)
    }

    /// The static equilibrium under gravity with wheel w pressing on the rail at `x[w]` with
    /// `loads[w]` (N, ≥ 0) instead of a Hertz spring; the zone under the pattern's rule. A
    /// vehicle in the system is held where it is. Velocities and accelerations are zero.
    pub fn equilibrate_loads(&mut self, x: &[f64], loads: &[f64]) -> Result<StepInfo, SolveError> {
        assert_eq!(x.len(), loads.len(), "one load per wheel");
        let mut eff = match self.statics.take() {
            Some(e) => e,
            None => self.effective(None)?,
        };
        self.locate_wheels(x);
        let out = self.equilibrate_as(&mut eff, x, Wheels::Loads(loads), false);
        self.statics = Some(eff);
        out
    }

    /// The static solve of [`FeSystem::equilibrate`] and [`FeSystem::equilibrate_loads`];
    /// `seat` puts the vehicle on the loaded track (when the loads are the vehicle's).
    pub(super) fn equilibrate_as(
        &mut self,
        eff: &mut Effective,
        x: &[f64],
        wheels: Wheels<'_>,
        seat: bool,
    ) -> Result<StepInfo, SolveError> {
        self.statics_begin(eff, wheels);
        let (iterations, residual, fallback) = self.iterate(eff, wheels, true)?;
        self.statics_end(x, wheels, seat, iterations, residual, fallback)
    }

    /// The static right-hand side, the zone offsets and the forward substitution up to the
    /// zone: everything before the contact iteration.
    pub(super) fn statics_begin(&mut self, eff: &mut Effective, wheels: Wheels<'_>) {
        self.work.history_dt = f64::NAN;
        let nz = self.zone.x.len();
        // r = g (+ the wheel loads); zone offsets d = w k_g s.
        self.static_rhs(wheels);
        let kg = self.layers.subgrade_k;
        for j in 0..nz {
            self.work.dz[j] = self.zone.weight[j] * kg * self.zone.surface[j];
        }
        if let Wheels::Pressed(_) = wheels {
            self.wheel_offsets(wheels);
            self.state.wheel_active.fill(true);
        }
        let tail = eff.tree.tail_position();
        eff.tree.forward(&mut self.work.r, 0, tail);
        let (t0, t1) = eff.tree.tail();
        self.work.tail_rhs[t0 * B..(t1 + 1) * B]
            .copy_from_slice(&self.work.r[t0 * B..(t1 + 1) * B]);
    }

    /// The end of a static solve after its contact iteration: the solution into the state
    /// (at rest), the vehicle seated when `seat`.
    pub(super) fn statics_end(
        &mut self,
        x: &[f64],
        wheels: Wheels<'_>,
        seat: bool,
        iterations: u32,
        residual: f64,
        fallback: bool,
    ) -> Result<StepInfo, SolveError> {
        let nv = self.nv;
        let sol = if self.work.solution_in_r {
            &self.work.r
        } else {
            &self.work.q_t
        };
        let s = &mut self.state;
        s.q[nv..].copy_from_slice(sol);
        s.v.fill(0.0);
        s.a.fill(0.0);
        s.zone_active.copy_from_slice(&self.work.set);
        s.zone_force.copy_from_slice(&self.work.fz);
        match wheels {
            Wheels::Loads(p) => {
                s.wheel_force.copy_from_slice(p);
                for (a, &pw) in s.wheel_active.iter_mut().zip(p) {
                    *a = pw > 0.0;
                }
                if seat {
                    self.seat_vehicle(x, p)?;
                }
            }
            Wheels::Pressed(_) => {
                s.wheel_force.copy_from_slice(&self.work.wheel.f);
                s.wheel_active.copy_from_slice(&self.work.wheel.active);
            }
            Wheels::Vehicle => unreachable!("statics take the vehicle's loads"),
        }
        Ok(StepInfo {
            iterations,
            residual,
            contact_points: self.work.set.iter().filter(|&&a| a).count(),
            substeps: 0,
            fallbacks: fallback as u32,
        })
    }

    /// The static right-hand side into `r`: gravity, and the wheel loads when they are given.
    pub(super) fn static_rhs(&mut self, wheels: Wheels<'_>) {
        self.work.r.copy_from_slice(&self.gravity);
        if let Some(extra) = &self.extra_load {
            for (r, e) in self.work.r.iter_mut().zip(&extra[self.nv..]) {
                *r += e;
            }
        }
        if let Wheels::Loads(p) = wheels {
            for (w, &pw) in p.iter().enumerate() {
                self.add_rail_load(w, pw);
            }
        }
    }

    /// The wheels' offsets d in f = κ u − d (u the wheel's displacement less the rail's): the
    /// irregularity's κ η, less κ z for a prescribed wheel displacement z.
    pub(super) fn wheel_offsets(&mut self, wheels: Wheels<'_>) {
        let ww = &mut self.work.wheel;
        for w in 0..self.nw {
            ww.e[w] = ww.eta[w];
            if let Wheels::Pressed(z) = wheels {
                ww.e[w] -= z[w];
            }
            ww.d[w] = ww.kappa[w] * ww.e[w];
        }
    }

    /// r += p N_r(x_w) on the rail: a downward load p at wheel `w`.
    pub(super) fn add_rail_load(&mut self, w: usize, p: f64) {
        let (e, n) = (self.work.wheel.elem[w], self.work.wheel.shape[w]);
        let s = Slot::RailW as usize;
        let a = node_mut(&mut self.work.r, e);
        a[s] += p * n[0];
        a[s + 1] += p * n[1];
        let b = node_mut(&mut self.work.r, e + 1);
        b[s] += p * n[2];
        b[s + 1] += p * n[3];
    }

    /// The vehicle standing on its wheels with load `p` each on the track of the state: each
    /// wheelset at the running surface under it plus the contact's compression under p, the bodies in static
    /// equilibrium on their suspensions.
    pub(super) fn seat_vehicle(&mut self, x: &[f64], p: &[f64]) -> Result<(), SolveError> {
        let nv = self.nv;
        let v = self.vehicle.as_ref().expect("a vehicle to seat");
        let mut fixed = vec![f64::NAN; nv];
        for (w, &xw) in x.iter().enumerate() {
            let rail = self.rail_displacement(xw)
                + self.work.wheel.interior[w] * p[w]
                + self.work.wheel.eta[w];
            let target = rail + self.spring.compression(p[w]);
            match vehicle::wheel_dofs(v, w) {
                [(d, _), (_, 0.0)] => fixed[d] = target,
                // A wheelset's two wheels: bounce (t_L + t_R)/2 and roll (t_L − t_R)/(2b)
                // from their coefficients 1 and ±b.
                [(d, _), (r, c)] => {
                    for (i, share) in [(d, 0.5 * target), (r, 0.5 * target / c)] {
                        fixed[i] = if fixed[i].is_nan() {
                            share
                        } else {
                            fixed[i] + share
                        };
                    }
                }
            }
        }
        let free: Vec<usize> = (0..nv).filter(|&i| fixed[i].is_nan()).collect();
        let m = free.len();
        let kff = Mat::from_fn(m, m, |a, b| self.kv[(free[a], free[b])]);
        let rhs = Mat::from_fn(m, 1, |a, _| {
            let i = free[a];
            self.gv[i]
                - (0..nv)
                    .filter(|&j| !fixed[j].is_nan())
                    .map(|j| self.kv[(i, j)] * fixed[j])
                    .sum::<f64>()
        });
        let llt = kff
            .llt(Side::Lower)
            .map_err(|_| SolveError::NotPositiveDefinite)?;
        let sol = faer::linalg::solvers::Solve::solve(&llt, &rhs);
        self.state.q[..nv].copy_from_slice(&fixed);
        for (a, &i) in free.iter().enumerate() {
            self.state.q[i] = sol[(a, 0)];
        }
        Ok(())
    }

    /// out = M a + C b over all unknowns (the start's moving-frame terms).
    pub(crate) fn mass_damping(&self, a: &[f64], b: &[f64], out: &mut [f64]) {
        let nv = self.nv;
        for i in 0..nv {
            out[i] = self.mv[i] * a[i] + (0..nv).map(|j| self.cv[(i, j)] * b[j]).sum::<f64>();
        }
        let zero = vec![0.0; self.gravity.len()];
        BlockTridiagonal::set_pair(&zero, &self.m, &a[nv..], &self.c, &b[nv..], &mut out[nv..]);
        for &(i, k) in &self.inertia.unused {
            out[nv + i as usize * B + k as usize] = 0.0;
        }
    }

    /// a = M⁻¹ (F − K q − C q̇ − Σ f_i b_i) with the wheel and active zone forces of the state.
    pub(crate) fn consistent_acceleration(
        &mut self,
        x: &[f64],
        z: Option<&[f64]>,
    ) -> Result<(), SolveError> {
        self.work.history_dt = f64::NAN;
        let (nv, n) = (self.nv, self.n());
        if self.mass_factor.is_none() {
            let nodes = self.mesh.nodes();
            let mut f = TreeFactor::new(nodes, 0, 0);
            f.factor(&self.m, &TailDelta::zeros(0, 0))?;
            self.mass_factor = Some(f);
        }
        // Track: r = g − K q − C v − Σ wheel and zone forces.
        let mut r = vec![0.0; self.gravity.len()];
        let neg_q: Vec<f64> = self.state.q[nv..].iter().map(|v| -v).collect();
        let neg_v: Vec<f64> = self.state.v[nv..].iter().map(|v| -v).collect();
        BlockTridiagonal::set_pair(&self.gravity, &self.k, &neg_q, &self.c, &neg_v, &mut r);
        self.locate_wheels(x);
        let kh = self.contact_stiffness;
        let mut wheel_f = vec![0.0; self.nw];
        for (w, &xw) in x.iter().enumerate() {
            let zw = match (z, &self.vehicle) {
                (Some(z), _) => z[w],
                (None, Some(v)) => {
                    vehicle::wheel_value(vehicle::wheel_dofs(v, w), |i| self.state.q[i])
                }
                (None, None) => panic!("wheel displacements are prescribed without a vehicle"),
            };
            let u = self.rail_displacement(xw) + self.work.wheel.eta[w];
            let f = if self.spring.is_linear() {
                (self.work.wheel.kappa[w] * (zw - u)).max(0.0)
            } else {
                self.spring.force(zw - u, self.work.wheel.interior[w])
            };
            let _ = kh;
            wheel_f[w] = f;
            let (e, nsh) = (self.work.wheel.elem[w], self.work.wheel.shape[w]);
            let s = Slot::RailW as usize;
            node_mut(&mut r, e)[s] += f * nsh[0];
            node_mut(&mut r, e)[s + 1] += f * nsh[1];
            node_mut(&mut r, e + 1)[s] += f * nsh[2];
            node_mut(&mut r, e + 1)[s + 1] += f * nsh[3];
        }
        let p = &self.layers;
        for j in 0..self.zone.x.len() {
            let w = self.zone.weight[j];
            if self.state.zone_active[j] {
                let u = self.zone.value(j, &self.state.q[nv..]);
                let ud = self.zone.value(j, &self.state.v[nv..]);
                let f = w * (p.subgrade_k * (u - self.zone.surface[j]) + p.subgrade_c * ud);
                self.zone.add(j, -f, &mut r);
            }
        }
        self.mass_factor
            .as_ref()
            .expect("factored above")
            .solve(&mut r);
        self.state.a[nv..].copy_from_slice(&r);
        // Vehicle: diagonal mass.
        if nv > 0 {
            let q = MatRef::from_column_major_slice(&self.state.q[..nv], nv, 1);
            let v = MatRef::from_column_major_slice(&self.state.v[..nv], nv, 1);
            let mut rv = Mat::from_fn(nv, 1, |i, _| self.gv[i]);
            matmul(rv.as_mut(), Accum::Add, self.kv.as_ref(), q, -1.0, Par::Seq);
            matmul(rv.as_mut(), Accum::Add, self.cv.as_ref(), v, -1.0, Par::Seq);
            if let (None, Some(v)) = (z, &self.vehicle) {
                for (w, &f) in wheel_f.iter().enumerate() {
                    for (i, c) in vehicle::wheel_terms(vehicle::wheel_dofs(v, w)) {
                        rv[(i, 0)] -= f * c;
                    }
                }
            }
            for i in 0..nv {
                self.state.a[i] = rv[(i, 0)] / self.mv[i];
            }
        }
        let _ = n;
        Ok(())
    }

    /// Static compliance of the rail at the wheel positions `x` with the bearing wheels as Hertz
    /// springs and the current zone contact set: `out[i n + j]` = ∂u_r(x_i)/∂z_j (prescribed wheel
    /// displacements, no vehicle), u_r the rail under the wheel with its own load's interior
    /// deflection.
    pub fn static_rail_sensitivity(
        &mut self,
        x: &[f64],
        out: &mut [f64],
    ) -> Result<(), SolveError> {
        let nw = x.len();
        assert_eq!(out.len(), nw * nw, "n × n sensitivity");
        let mut eff = match self.statics.take() {
            Some(e) => e,
            None => self.effective(None)?,
        };
        // The tail for the state's zone set.
        for j in 0..self.zone.x.len() {
            self.work.zk[j] = if self.state.zone_active[j] {
                self.zone.weight[j] * eff.kz
            } else {
                0.0
            };
        }
        let result = (|| {
            self.factor_tail(&mut eff)?;
            self.locate_wheels(x);
            self.wheel_columns(&eff, false);
            let active: Vec<usize> = (0..nw).filter(|&w| self.state.wheel_active[w]).collect();
            let m = active.len();
            let g = |a: usize, b: usize| self.work.paths[a].dot_path(&self.work.paths[b]);
            // S = diag(1/κ) + G on the bearing wheels; ∂f/∂z = S⁻¹.
            let mut s = vec![0.0; m * m];
            for (a, &wa) in active.iter().enumerate() {
                for (b, &wb) in active.iter().enumerate() {
                    s[a * m + b] = g(wa, wb)
                        + if a == b {
                            1.0 / self.work.wheel.kappa[wa]
                        } else {
                            0.0
                        };
                }
            }
            // The contact's own tangent (K_H for the linear law) under each bearing wheel.
            let kh: Vec<f64> = (0..nw)
                .map(|w| {
                    let f = self.state.wheel_force[w].max(super::HERTZ_FLOOR);
                    self.spring.contact_tangent(f)
                })
                .collect();
            out.fill(0.0);
            for (b, &wb) in active.iter().enumerate() {
                let mut col = vec![0.0; m];
                col[b] = 1.0;
                let mut sc = s.clone();
                dense_spd_solve(&mut sc, m, &mut col);
                // Bearing wheel i: rail = z − f/K_H. Lifted wheel i: rail = Σ_k G_ik f_k.
                for i in 0..nw {
                    out[i * nw + wb] = if let Some(a) = active.iter().position(|&w| w == i) {
                        (if a == b { 1.0 } else { 0.0 }) - col[a] / kh[i]
                    } else {
                        active.iter().zip(&col).map(|(&k, c)| g(i, k) * c).sum()
                    };
                }
            }
            Ok(())
        })();
        self.statics = Some(eff);
        result
    }
}
