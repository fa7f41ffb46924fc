//! The Newmark step: right-hand side, forward substitution up to the zone, the contact
//! iteration, the update.

use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Accum, MatRef, Par};

use super::chain::B;
use super::{Effective, FeSystem, Wheels};
use crate::{SolveError, StepInfo};

impl FeSystem {
    /// One Newmark step of `dt` to wheel positions `x` at the end of the step, with the wheel
    /// displacements `z` prescribed at the end of the step when the system has no vehicle.
    pub fn step(&mut self, dt: f64, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError> {
        let fi = self.factor_index(dt)?;
        let mut eff = self.factors.swap_remove(fi);
        let out = self.step_with(&mut eff, x, z, None);
        self.factors.push(eff);
        out
    }

    /// One Newmark step of `dt` under the wheel forces `loads` on the rail (N, compression
    /// positive), held over the step, the wheels at `x` at its end: the loads enter the
    /// right-hand side through the rail's shape functions at the wheels, the zone keeps its
    /// contact iteration. For a track without a vehicle.
    pub fn step_loads(
        &mut self,
        dt: f64,
        x: &[f64],
        loads: &[f64],
    ) -> Result<StepInfo, SolveError> {
        assert_eq!(
            self.nv, 0,
            "given wheel loads drive a track without a vehicle"
        );
        assert_eq!(loads.len(), self.nw, "one load per wheel");
        let fi = self.factor_index(dt)?;
        let mut eff = self.factors.swap_remove(fi);
        let out = self.step_with(&mut eff, x, None, Some(loads));
        self.factors.push(eff);
        out
    }

    pub(super) fn step_with(
        &mut self,
        eff: &mut Effective,
        x: &[f64],
        z: Option<&[f64]>,
        loads: Option<&[f64]>,
    ) -> Result<StepInfo, SolveError> {
        let wheels = self.step_begin(eff, x, z, loads);
        let cold = self.numerics.warm_start == 0;
        let (iterations, residual, fallback) = self.iterate(eff, wheels, cold)?;
        Ok(self.step_end(eff, wheels, iterations, residual, fallback))
    }

    /// A step's right-hand side, its forward substitution up to the zone and the wheels'
    /// location and offsets: everything before the contact iteration.
    pub(super) fn step_begin<'a>(
        &mut self,
        eff: &mut Effective,
        x: &[f64],
        z: Option<&'a [f64]>,
        loads: Option<&'a [f64]>,
    ) -> Wheels<'a> {
        let nm = eff.nm.expect("a time step has its Newmark constants");
        let (nv, nz) = (self.nv, self.zone.x.len());
        if self.work.history_dt != nm.dt {
            let s = &self.state;
            for ((((q, v), a), wm), wc) in
                s.q.iter()
                    .zip(&s.v)
                    .zip(&s.a)
                    .zip(self.work.wm.iter_mut())
                    .zip(self.work.wc.iter_mut())
            {
                *wm = nm.a0 * q + nm.a2 * v + nm.a3 * a;
                *wc = nm.a1 * q + nm.a4 * v + nm.a5 * a;
            }
        }
        // Track right-hand side r = g + M wm + C wc, forward substitution up to the tail.
        self.inertia.apply(
            &self.gravity,
            &self.work.wm[nv..],
            &self.work.wc[nv..],
            &mut self.work.r,
        );
        if let Some(p) = loads {
            self.locate_wheels(x);
            for (w, &pw) in p.iter().enumerate() {
                self.add_rail_load(w, pw);
            }
        }
        let tail = eff.tree.tail_position();
        eff.tree.forward(&mut self.work.r, 0, tail);
        let (t0, t1) = eff.tree.tail();
        self.work.tail_rhs[t0 * B..(t1 + 1) * B]
            .copy_from_slice(&self.work.r[t0 * B..(t1 + 1) * B]);
        // Zone offsets d_j = w [k_g s_j + c_g b_jᵀ wc].
        let p = &self.layers;
        for j in 0..nz {
            self.work.dz[j] = self.zone.weight[j]
                * (p.subgrade_k * self.zone.surface[j]
                    + p.subgrade_c * self.zone.value(j, &self.work.wc[nv..]));
        }
        // Vehicle: r_v = g + M wm + C wc, z_v = L_v⁻¹ r_v.
        let wheels = if let Some(p) = loads {
            Wheels::Loads(p)
        } else if self.nv > 0 && z.is_none() {
            for i in 0..nv {
                self.work.rv[(i, 0)] = self.gv[i] + self.mv[i] * self.work.wm[i];
            }
            matmul(
                self.work.rv.as_mut(),
                Accum::Add,
                self.cv.as_ref(),
                MatRef::from_column_major_slice(&self.work.wc[..nv], nv, 1),
                1.0,
                Par::Seq,
            );
            for i in 0..nv {
                self.work.rhs_v[i] = self.work.rv[(i, 0)];
            }
            solve_lower_triangular_in_place(eff.lv.as_ref(), self.work.rv.as_mut(), Par::Seq);
            Wheels::Vehicle
        } else {
            let z = z.expect("wheel displacements are prescribed without a vehicle");
            Wheels::Pressed(z)
        };
        if loads.is_none() {
            self.locate_wheels(x);
            self.wheel_offsets(wheels);
        }
        wheels
    }

    /// The end of a step after its contact iteration: the solution into the state, the
    /// Newmark update and the history terms of the next step.
    pub(super) fn step_end(
        &mut self,
        eff: &Effective,
        wheels: Wheels<'_>,
        iterations: u32,
        residual: f64,
        fallback: bool,
    ) -> StepInfo {
        let nm = eff.nm.expect("a time step has its Newmark constants");
        let nv = self.nv;
        let s = &mut self.state;
        std::mem::swap(&mut self.work.q_old, &mut s.q);
        s.q[nv..].copy_from_slice(if self.work.solution_in_r {
            &self.work.r
        } else {
            &self.work.q_t
        });
        for i in 0..nv {
            s.q[i] = match wheels {
                Wheels::Vehicle => self.work.q_v[(i, 0)],
                _ => self.work.q_old[i],
            };
        }
        // The Newmark update and, in the same pass, the history terms of the next step (for
        // the same step size; another one recomputes them).
        for (((((qn, qo), v), a), wm), wc) in
            s.q.iter()
                .zip(&self.work.q_old)
                .zip(s.v.iter_mut())
                .zip(s.a.iter_mut())
                .zip(self.work.wm.iter_mut())
                .zip(self.work.wc.iter_mut())
        {
            let a_new = nm.a0 * (qn - qo) - nm.a2 * *v - nm.a3 * *a;
            *v += nm.a6 * *a + nm.a7 * a_new;
            *a = a_new;
            *wm = nm.a0 * qn + nm.a2 * *v + nm.a3 * a_new;
            *wc = nm.a1 * qn + nm.a4 * *v + nm.a5 * a_new;
        }
        self.work.history_dt = nm.dt;
        s.time += nm.dt;
        s.zone_active.copy_from_slice(&self.work.set);
        s.zone_force.copy_from_slice(&self.work.fz);
        match wheels {
            Wheels::Loads(p) => {
                s.wheel_force.copy_from_slice(p);
                for (a, &pw) in s.wheel_active.iter_mut().zip(p) {
                    *a = pw > 0.0;
                }
            }
            _ => {
                s.wheel_active.copy_from_slice(&self.work.wheel.active);
                s.wheel_force.copy_from_slice(&self.work.wheel.f);
            }
        }
        StepInfo {
            iterations,
            residual,
            contact_points: s.zone_active.iter().filter(|&&a| a).count(),
            substeps: 1,
            fallbacks: fallback as u32,
        }
    }

    /// The track's compliance at the wheels at `x` (row-major n × n, m/N): `out[i n + j]` =
    /// ∂w_i/∂P_j, w_i the running surface under wheel i (the nodes' interpolation and the
    /// element interior under the wheel's own load) at the end of a step of `dt` under loads P
    /// held over it (`None`: the static problem), the zone's contact set of the state held.
    /// With A the step's effective matrix, P_j enters the right-hand side as P_j N_r(x_j), so
    /// ∂w_i/∂P_j = N_r(x_i)ᵀ A⁻¹ N_r(x_j) + δ_ij c_i: the wheels' Schur complement G (from
    /// their columns L⁻¹ b) plus the interior compliance c_i.
    pub fn load_compliance(
        &mut self,
        dt: Option<f64>,
        x: &[f64],
        out: &mut [f64],
    ) -> Result<(), SolveError> {
        self.load_compliance_with(dt, x, out, None)
    }

    /// [`FeSystem::load_compliance`] with the zone point j's spring `fraction[j]` of its full
    /// spring instead of the state's contact set, when given.
    pub(super) fn load_compliance_with(
        &mut self,
        dt: Option<f64>,
        x: &[f64],
        out: &mut [f64],
        fraction: Option<&[f64]>,
    ) -> Result<(), SolveError> {
        let nw = self.nw;
        assert!(x.len() == nw && out.len() == nw * nw, "n × n compliance");
        let (mut eff, slot) = match dt {
            Some(dt) => {
                let fi = self.factor_index(dt)?;
                (self.factors.swap_remove(fi), true)
            }
            None => match self.statics.take() {
                Some(e) => (e, false),
                None => (self.effective(None)?, false),
            },
        };
        for j in 0..self.zone.x.len() {
            self.work.zk[j] = match fraction {
                Some(f) => self.zone.weight[j] * eff.kz * f[j],
                None if self.state.zone_active[j] => self.zone.weight[j] * eff.kz,
                None => 0.0,
            };
        }
        let result = self.factor_tail(&mut eff).map(|_| {
            self.locate_wheels(x);
            self.wheel_columns(&eff, false);
            for i in 0..nw {
                for j in 0..=i {
                    let g = if self.work.paths[i].overlaps(&self.work.paths[j]) {
                        self.work.paths[i].dot_path(&self.work.paths[j])
                    } else {
                        0.0
                    };
                    out[i * nw + j] = g;
                    out[j * nw + i] = g;
                }
                out[i * nw + i] += self.work.wheel.interior[i];
            }
        });
        if slot {
            self.factors.push(eff);
        } else {
            self.statics = Some(eff);
        }
        result
    }
}
