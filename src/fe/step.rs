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
        let out = self.step_with(&mut eff, x, z);
        self.factors.push(eff);
        out
    }

    pub(super) fn step_with(
        &mut self,
        eff: &mut Effective,
        x: &[f64],
        z: Option<&[f64]>,
    ) -> Result<StepInfo, SolveError> {
        let nm = eff.nm.expect("a time step has its Newmark constants");
        let (nv, nz) = (self.nv, self.zone.x.len());
        let nodes = self.mesh.nodes();
        if self.history_dt != nm.dt {
            let s = &self.state;
            for ((((q, v), a), wm), wc) in
                s.q.iter()
                    .zip(&s.v)
                    .zip(&s.a)
                    .zip(self.wm.iter_mut())
                    .zip(self.wc.iter_mut())
            {
                *wm = nm.a0 * q + nm.a2 * v + nm.a3 * a;
                *wc = nm.a1 * q + nm.a4 * v + nm.a5 * a;
            }
        }
        // Track right-hand side r = g + M wm + C wc, forward substitution up to the tail.
        self.inertia
            .apply(&self.gravity, &self.wm[nv..], &self.wc[nv..], &mut self.r);
        let tail = eff.tree.tail_position();
        eff.tree.forward(&mut self.r, 0, tail);
        let (t0, t1) = eff.tree.tail();
        self.tail_rhs[t0 * B..(t1 + 1) * B].copy_from_slice(&self.r[t0 * B..(t1 + 1) * B]);
        // Zone offsets d_j = w [k_g s_j + c_g b_jᵀ wc].
        let p = &self.params;
        for j in 0..nz {
            self.dz[j] = self.zone.weight[j]
                * (p.subgrade_stiffness * self.zone.surface[j]
                    + p.subgrade_damping * self.zone.value(j, &self.wc[nv..]));
        }
        // Vehicle: r_v = g + M wm + C wc, z_v = L_v⁻¹ r_v.
        let wheels = if self.nv > 0 && z.is_none() {
            for i in 0..nv {
                self.rv[(i, 0)] = self.gv[i] + self.mv[i] * self.wm[i];
            }
            matmul(
                self.rv.as_mut(),
                Accum::Add,
                self.cv.as_ref(),
                MatRef::from_column_major_slice(&self.wc[..nv], nv, 1),
                1.0,
                Par::Seq,
            );
            for i in 0..nv {
                self.rhs_v[i] = self.rv[(i, 0)];
            }
            solve_lower_triangular_in_place(eff.lv.as_ref(), self.rv.as_mut(), Par::Seq);
            Wheels::Vehicle
        } else {
            let z = z.expect("wheel displacements are prescribed without a vehicle");
            Wheels::Pressed(z)
        };
        self.locate_wheels(x);
        self.wheel_offsets(wheels);
        let cold = self.numerics.warm_start == 0;
        let (iterations, residual, fallback) = self.iterate(eff, wheels, cold)?;

        let s = &mut self.state;
        std::mem::swap(&mut self.q_old, &mut s.q);
        s.q[nv..].copy_from_slice(if self.solution_in_r {
            &self.r
        } else {
            &self.q_t
        });
        for i in 0..nv {
            s.q[i] = match wheels {
                Wheels::Vehicle => self.q_v[(i, 0)],
                _ => self.q_old[i],
            };
        }
        // The Newmark update and, in the same pass, the history terms of the next step (for
        // the same step size; another one recomputes them).
        for (((((qn, qo), v), a), wm), wc) in
            s.q.iter()
                .zip(&self.q_old)
                .zip(s.v.iter_mut())
                .zip(s.a.iter_mut())
                .zip(self.wm.iter_mut())
                .zip(self.wc.iter_mut())
        {
            let a_new = nm.a0 * (qn - qo) - nm.a2 * *v - nm.a3 * *a;
            *v += nm.a6 * *a + nm.a7 * a_new;
            *a = a_new;
            *wm = nm.a0 * qn + nm.a2 * *v + nm.a3 * a_new;
            *wc = nm.a1 * qn + nm.a4 * *v + nm.a5 * a_new;
        }
        self.history_dt = nm.dt;
        s.time += nm.dt;
        s.zone_active.copy_from_slice(&self.set);
        s.wheel_active.copy_from_slice(&self.wheel.active);
        s.zone_force.copy_from_slice(&self.fz);
        s.wheel_force.copy_from_slice(&self.wheel.f);
        let _ = nodes;
        Ok(StepInfo {
            iterations,
            residual,
            contact_points: s.zone_active.iter().filter(|&&a| a).count(),
            substeps: 1,
            fallbacks: fallback as u32,
        })
    }
}
