//! The paper's modal discretization and its time step: Newmark-β with the contact iteration on
//! the interface.
//!
//! Unknowns are ordered [vehicle | slabs | base | rail] (`Layout`). The linear part
//! A = K + a0 M + a1 C holds every bilateral element: beams, fasteners, mortar, the subgrade
//! outside the zone and the vehicle's suspension. It is factored once per step size
//! (A = L Lᵀ, Cholesky with faer), and L is kept by column panels without the blocks the layout
//! makes zero (`kernels::PanelFactor`). The wheel–rail springs (moving, unilateral) and
//! the zone's subgrade points (fixed, switched by the pattern) stay outside A and are solved on
//! the interface by `interface::ContactSolver`. Because the rail block comes last and A does not couple
//! the vehicle to the track, L⁻¹ of a load on the rail only fills the rail block: a wheel costs
//! one triangular solve of the rail block's size per step (all wheels in one pass over it).
//! Static equilibrium is the same problem with A = K plus the wheel springs at their initial
//! positions, and the zone under the same contact rule.

use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Accum, Mat, MatRef, Par, Side};

pub(crate) mod assembly;
mod beams;
mod damping;
mod interface;
mod internal_forces;
mod kernels;
mod track;

use crate::contact::ZoneRule;
use crate::excitation::irregularity::RailSurface;
use crate::newmark::{FACTOR_CACHE, Newmark};
use crate::params::{Numerics, Pattern, VehicleParams};
use crate::state::{Beam, SystemState, Wheels};
use crate::vehicle;
use crate::{SolveError, StepInfo};
use assembly::{Layout, TrackModel};
use damping::Damping;
use interface::{ContactSolver, Coupling, DenseCoupling, Interface};
use kernels::{Kernels, PanelFactor, WIDTH};

struct Factor {
    nm: Newmark,
    /// Lower Cholesky factor of the effective matrix, without its zero blocks.
    l: PanelFactor,
    /// Rows base0.. of L⁻¹ b_z for every zone point ((n_h + n_r) × n_z).
    yz: Mat<f64>,
    /// Gram matrix of the zone points.
    gzz: Mat<f64>,
    /// L⁻¹ e_w restricted to the vehicle block (n_v × n_w).
    vw: Mat<f64>,
    /// The zone points' springs w_j (k_g + a1 c_g).
    kz: Vec<f64>,
    id: u64,
}

/// The track, with or without a vehicle, ready to step.
pub struct ModalSystem {
    /// The track model.
    pub track: TrackModel,
    /// The vehicle, when it is part of the system.
    pub vehicle: Option<VehicleParams>,
    /// Where the unknowns sit.
    pub lay: Layout,
    numerics: Numerics,
    contact_stiffness: f64,
    rule: ZoneRule,
    mass: Vec<f64>,
    k: Mat<f64>,
    c: Mat<f64>,
    damping: Damping,
    gravity: Vec<f64>,
    factors: Vec<Factor>,
    next_id: u64,
    /// The state.
    pub state: SystemState,
    /// The rail's running surface (its irregularity).
    pub surface: RailSurface,
    contact: ContactSolver,
    nw: usize,
    kernels: Kernels,
    // Workspaces.
    r: Vec<f64>,
    wc: Vec<f64>,
    q_old: Vec<f64>,
    /// L_rr⁻¹ (−φ_r(x_w)), one column of n_r per wheel.
    yw: Vec<f64>,
    u0z: Vec<f64>,
    u0w: Vec<f64>,
    /// Σ_w f_w y_w on the rail block.
    yhat: Vec<f64>,
    /// Rail shapes at the wheels of the last step (n_r per wheel) and where they were taken.
    phi_w: Vec<f64>,
    phi_x: Vec<f64>,
    gww: Mat<f64>,
    dz: Vec<f64>,
    dw: Vec<f64>,
    /// A further static load on the unknowns (the start's moving-frame correction).
    pub(crate) extra_load: Option<Vec<f64>>,
}

impl ModalSystem {
    /// Assembles the track (and the vehicle, when given) with `nw` wheels.
    pub fn new(
        track: TrackModel,
        vehicle: Option<VehicleParams>,
        contact_stiffness: f64,
        numerics: &Numerics,
        nw: usize,
    ) -> Self {
        let nv = vehicle
            .as_ref()
            .map_or(0, |v| vehicle::dof_per_car(v) * v.cars);
        if let Some(v) = &vehicle {
            assert_eq!(v.n_wheels(), nw, "a vehicle brings its own wheels");
        }
        let lay = track.layout(nv);
        let n = lay.n();
        let mut mass = vec![0.0; n];
        let mut k = Mat::zeros(n, n);
        let mut c = Mat::zeros(n, n);
        let mut gravity = vec![0.0; n];
        track.assemble(&lay, &mut mass, k.as_mut(), c.as_mut(), &mut gravity);
        if let Some(v) = &vehicle {
            vehicle::assemble(v, 0, &mut mass, k.as_mut(), c.as_mut(), &mut gravity);
        }
        let nz = track.zone.x.len();
        let rule = match track.settlement.pattern {
            Pattern::Contact => ZoneRule::Bilateral,
            Pattern::Gapped => ZoneRule::Off,
            Pattern::Partial => ZoneRule::Unilateral,
        };
        let damping = Damping::new(&c, &track, &lay);
        Self {
            lay,
            damping,
            numerics: numerics.clone(),
            contact_stiffness,
            rule,
            mass,
            k,
            c,
            gravity,
            factors: Vec::new(),
            next_id: 0,
            state: SystemState::zeroed(n, nz, nw),
            contact: ContactSolver::new(nz, nw),
            surface: RailSurface::smooth(),
            nw,
            kernels: Kernels::default(),
            r: vec![0.0; n],
            wc: vec![0.0; n],
            q_old: vec![0.0; n],
            yw: vec![0.0; lay.nr * nw],
            u0z: vec![0.0; nz],
            u0w: vec![0.0; nw],
            yhat: vec![0.0; lay.nr],
            phi_w: vec![0.0; lay.nr * nw],
            phi_x: vec![f64::NAN; nw],
            gww: Mat::zeros(nw, nw),
            dz: vec![0.0; nz],
            dw: vec![0.0; nw],
            extra_load: None,
            track,
            vehicle,
        }
    }

    /// Number of wheels.
    pub fn n_wheels(&self) -> usize {
        self.nw
    }

    /// The wheel–rail contact stiffness K_H, N/m.
    pub fn contact_stiffness(&self) -> f64 {
        self.contact_stiffness
    }

    /// The static equilibrium under gravity with the wheels at `x` — resting on the vehicle's
    /// wheelsets when the system has a vehicle, or pressed by Hertz springs to the prescribed
    /// wheel displacements `z` otherwise — and the zone under the pattern's contact rule (a cold
    /// start from no contact for the partial pattern). Velocities and accelerations are zero.
    pub fn equilibrate(&mut self, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError> {
        let nw = x.len();
        let mut bearing = vec![true; nw];
        let Some(z) = z else {
            // The vehicle stands on its wheels: all of them must bear.
            let info = self.equilibrate_bearing(x, None, &bearing)?;
            for (wheel, &force) in self.state.wheel_force.iter().enumerate() {
                if force <= 0.0 {
                    return Err(SolveError::WheelLiftOff {
                        wheel: wheel + 1,
                        force,
                    });
                }
            }
            return Ok(info);
        };
        // Prescribed wheels may stand clear of the rail: an active set on the wheels, at most
        // one pass per wheel besides the first.
        let kh = self.contact_stiffness;
        let mut total = StepInfo::default();
        for _ in 0..=nw {
            let info = self.equilibrate_bearing(x, Some(z), &bearing)?;
            total.iterations += info.iterations;
            total.residual = info.residual;
            total.contact_points = info.contact_points;
            let mut changed = false;
            for w in 0..nw {
                let bears =
                    kh * (z[w] - self.rail_displacement(x[w]) - self.surface.value(x[w])) > 0.0;
                changed |= bears != bearing[w];
                bearing[w] = bears;
            }
            if !changed {
                return Ok(total);
            }
        }
        Err(SolveError::ContactNotConverged {
            iterations: total.iterations,
            residual: total.residual,
        })
    }

    /// The static equilibrium under gravity with prescribed wheel loads: wheel w presses on the
    /// rail at `x[w]` with the force `loads[w]` (N, ≥ 0) whatever the rail does, instead of a
    /// Hertz spring pressed to a given displacement; the zone under the pattern's contact rule.
    /// A vehicle in the system is held where it is. Velocities and accelerations are zero. The
    /// wheel displacement this equilibrium needs is `u_r(x_w) + loads[w] / K_H`.
    pub fn equilibrate_loads(&mut self, x: &[f64], loads: &[f64]) -> Result<StepInfo, SolveError> {
        assert_eq!(x.len(), loads.len(), "one load per wheel");
        let bearing: Vec<bool> = loads.iter().map(|&p| p > 0.0).collect();
        self.solve_static(x, Wheels::Loads(loads), &bearing)
    }

    /// The static equilibrium with the wheels in `bearing` as bilateral Hertz springs.
    fn equilibrate_bearing(
        &mut self,
        x: &[f64],
        z: Option<&[f64]>,
        bearing: &[bool],
    ) -> Result<StepInfo, SolveError> {
        let wheels = match z {
            Some(z) => Wheels::Pressed(z),
            None => Wheels::Vehicle,
        };
        self.solve_static(x, wheels, bearing)
    }

    /// The static solve behind [`ModalSystem::equilibrate`] and [`ModalSystem::equilibrate_loads`].
    fn solve_static(
        &mut self,
        x: &[f64],
        wheels: Wheels<'_>,
        bearing: &[bool],
    ) -> Result<StepInfo, SolveError> {
        let (z, loads) = match wheels {
            Wheels::Vehicle => (None, None),
            Wheels::Pressed(z) => (Some(z), None),
            Wheels::Loads(p) => (None, Some(p)),
        };
        let prescribed = z.is_some() || loads.is_some();
        let n = self.lay.n();
        let (r0, h0, nr) = (self.lay.rail0(), self.lay.base0(), self.lay.nr);
        let kh = self.contact_stiffness;
        let mut a = self.k.clone();
        let mut rhs = Mat::from_fn(n, 1, |i, _| {
            self.gravity[i] + self.extra_load.as_ref().map_or(0.0, |e| e[i])
        });
        let mut phi = vec![0.0; nr];
        for (w, &xw) in x.iter().enumerate() {
            if !bearing[w] {
                continue;
            }
            self.track.rail.shapes(xw, &mut phi);
            if let Some(p) = loads {
                // A given load: no spring, only the force on the rail.
                for i in 0..nr {
                    rhs[(r0 + i, 0)] += p[w] * phi[i];
                }
                continue;
            }
            // b = e_w − φ_r (vehicle) or −φ_r (prescribed z, offset d = −K_H z).
            let wd = match (z, &self.vehicle) {
                (None, Some(v)) => Some(vehicle::wheel_dofs(v, w)),
                _ => None,
            };
            for i in 0..nr {
                for j in 0..nr {
                    a[(r0 + i, r0 + j)] += kh * phi[i] * phi[j];
                }
            }
            if let Some(dofs) = wd {
                for (d, cd) in vehicle::wheel_terms(dofs) {
                    for (e, ce) in vehicle::wheel_terms(dofs) {
                        a[(d, e)] += kh * cd * ce;
                    }
                    for i in 0..nr {
                        a[(d, r0 + i)] -= kh * cd * phi[i];
                        a[(r0 + i, d)] -= kh * cd * phi[i];
                    }
                }
            }
            // The spring's force K_H (z_w − u_r − η): its offsets on the right-hand side.
            let eta = self.surface.value(xw);
            if let Some(z) = z {
                for i in 0..nr {
                    rhs[(r0 + i, 0)] += kh * (z[w] - eta) * phi[i];
                }
            } else if let Some(dofs) = wd {
                for (d, cd) in vehicle::wheel_terms(dofs) {
                    rhs[(d, 0)] += kh * cd * eta;
                }
                for i in 0..nr {
                    rhs[(r0 + i, 0)] -= kh * eta * phi[i];
                }
            }
        }
        if prescribed {
            // Prescribed wheels: a vehicle in the system is held where it is.
            for i in 0..self.lay.nv {
                for j in 0..self.lay.nv {
                    a[(i, j)] = if i == j { 1.0 } else { 0.0 };
                }
                rhs[(i, 0)] = self.state.q[i];
            }
        }
        let llt = a
            .llt(Side::Lower)
            .map_err(|_| SolveError::NotPositiveDefinite)?;
        let l = llt.L();
        let nz = self.track.zone.x.len();
        let (yz, gzz) = zone_columns(l, &self.track, &self.lay);
        solve_lower_triangular_in_place(l, rhs.as_mut(), Par::Seq);
        let mut u0z = Mat::zeros(nz, 1);
        matmul(
            u0z.as_mut(),
            Accum::Replace,
            yz.transpose(),
            rhs.as_ref().subrows(h0, n - h0),
            1.0,
            Par::Seq,
        );
        let id = self.fresh_id();
        let p = &self.track.params;
        let zone = &self.track.zone;
        let dz: Vec<f64> = zone
            .surface
            .iter()
            .zip(&zone.weight)
            .map(|(s, w)| w * p.subgrade_stiffness * s)
            .collect();
        let kz: Vec<f64> = zone
            .weight
            .iter()
            .map(|w| w * p.subgrade_stiffness)
            .collect();
        let none: [f64; 0] = [];
        let empty = Mat::<f64>::zeros(nz, 0);
        let empty_w = Mat::<f64>::zeros(0, 0);
        let mut no_wheels = DenseCoupling(empty.as_ref());
        let mut iface = Interface {
            gzz: gzz.as_ref(),
            gzw: &mut no_wheels,
            gww: empty_w.as_ref(),
            gzz_id: id,
            u0z: u0z.col_as_slice(0),
            u0w: &none,
            kz: &kz,
            dz: &dz,
            surface: &self.track.zone.surface,
            kw: kh,
            dw: &none,
            rule: self.rule,
        };
        let (iterations, residual) = self.contact.solve(
            &mut iface,
            self.numerics.tolerance,
            self.numerics.max_iterations,
            true,
        )?;
        let fz = Mat::from_fn(nz, 1, |i, _| self.contact.fz[i]);
        let mut sub = rhs.as_mut().subrows_mut(h0, n - h0);
        matmul(
            sub.as_mut(),
            Accum::Add,
            yz.as_ref(),
            fz.as_ref(),
            -1.0,
            Par::Seq,
        );
        solve_upper_triangular_in_place(l.transpose(), rhs.as_mut(), Par::Seq);
        let s = &mut self.state;
        for i in 0..n {
            s.q[i] = rhs[(i, 0)];
            s.v[i] = 0.0;
            s.a[i] = 0.0;
        }
        s.zone_active.copy_from_slice(&self.contact.zone_active);
        s.zone_force.copy_from_slice(&self.contact.fz);
        for (wheel, &xw) in x.iter().enumerate() {
            let force = match (z, loads) {
                (_, Some(p)) => p[wheel],
                (Some(z), None) => {
                    kh * (z[wheel] - self.rail_displacement(xw) - self.surface.value(xw))
                }
                (None, None) => {
                    let v = self
                        .vehicle
                        .as_ref()
                        .expect("wheels on the system's vehicle");
                    let q = &self.state.q;
                    kh * (vehicle::wheel_value(vehicle::wheel_dofs(v, wheel), |i| q[i])
                        - self.rail_displacement(xw)
                        - self.surface.value(xw))
                }
            };
            self.state.wheel_force[wheel] = if bearing[wheel] { force } else { 0.0 };
            self.state.wheel_active[wheel] = bearing[wheel];
        }
        self.contact.wheel_active.copy_from_slice(bearing);
        self.contact.invalidate();
        Ok(StepInfo {
            iterations,
            residual,
            contact_points: self.state.zone_active.iter().filter(|&&a| a).count(),
            substeps: 0,
            fallbacks: 0,
        })
    }

    /// out = M a + C b over all unknowns (the start's moving-frame terms).
    pub(crate) fn mass_damping(&self, a: &[f64], b: &[f64], out: &mut [f64]) {
        let n = self.lay.n();
        let mut y = Mat::from_fn(n, 1, |i, _| self.mass[i] * a[i]);
        matmul(
            y.as_mut(),
            Accum::Add,
            self.c.as_ref(),
            MatRef::from_column_major_slice(b, n, 1),
            1.0,
            Par::Seq,
        );
        for (o, i) in out.iter_mut().zip(0..n) {
            *o = y[(i, 0)];
        }
    }

    /// a = M⁻¹ (F − K q − C q̇ − Σ f_i b_i) with the wheel and active zone forces of the state.
    pub(crate) fn consistent_acceleration(&mut self, x: &[f64], z: Option<&[f64]>) {
        let n = self.lay.n();
        let (r0, h0, nr, nh) = (self.lay.rail0(), self.lay.base0(), self.lay.nr, self.lay.nh);
        let q = MatRef::from_column_major_slice(&self.state.q, n, 1);
        let v = MatRef::from_column_major_slice(&self.state.v, n, 1);
        let mut r = Mat::from_fn(n, 1, |i, _| self.gravity[i]);
        matmul(r.as_mut(), Accum::Add, self.k.as_ref(), q, -1.0, Par::Seq);
        matmul(r.as_mut(), Accum::Add, self.c.as_ref(), v, -1.0, Par::Seq);
        let kh = self.contact_stiffness;
        let mut phi = vec![0.0; nr];
        for (w, &xw) in x.iter().enumerate() {
            let dofs = match (z, &self.vehicle) {
                (None, Some(v)) => Some(vehicle::wheel_dofs(v, w)),
                _ => None,
            };
            let zw = match (z, dofs) {
                (Some(z), _) => z[w],
                (None, Some(d)) => vehicle::wheel_value(d, |i| self.state.q[i]),
                (None, None) => panic!("wheel displacements are prescribed without a vehicle"),
            };
            let f = (kh * (zw - self.rail_displacement(xw) - self.surface.value(xw))).max(0.0);
            self.track.rail.shapes(xw, &mut phi);
            for i in 0..nr {
                r[(r0 + i, 0)] += f * phi[i];
            }
            if let Some(d) = dofs {
                for (i, c) in vehicle::wheel_terms(d) {
                    r[(i, 0)] -= f * c;
                }
            }
        }
        let p = &self.track.params;
        for j in 0..self.track.zone.x.len() {
            if !self.state.zone_active[j] {
                continue;
            }
            let wz = self.track.zone.weight[j];
            let b = self.track.zone.phi.col_as_slice(j);
            let (mut u, mut ud) = (0.0, 0.0);
            for i in 0..nh {
                u += b[i] * self.state.q[h0 + i];
                ud += b[i] * self.state.v[h0 + i];
            }
            let f = wz
                * (p.subgrade_stiffness * (u - self.track.zone.surface[j])
                    + p.subgrade_damping * ud);
            for i in 0..nh {
                r[(h0 + i, 0)] -= f * b[i];
            }
        }
        for i in 0..n {
            self.state.a[i] = r[(i, 0)] / self.mass[i];
        }
    }

    fn fresh_id(&mut self) -> u64 {
        self.next_id += 1;
        self.next_id
    }

    fn factor_index(&mut self, dt: f64) -> Result<usize, SolveError> {
        if let Some(i) = self.factors.iter().position(|f| f.nm.dt == dt) {
            return Ok(i);
        }
        let nm = Newmark::new(dt, self.numerics.beta, self.numerics.gamma);
        let a = nm.effective_dense(self.k.as_ref(), self.c.as_ref(), &self.mass);
        let llt = a
            .llt(Side::Lower)
            .map_err(|_| SolveError::NotPositiveDefinite)?;
        let l = llt.L();
        let (yz, gzz) = zone_columns(l, &self.track, &self.lay);
        let nv = self.lay.nv;
        let mut vw = Mat::zeros(nv, self.nw);
        if nv > 0 {
            let mut e = Mat::zeros(nv, self.nw);
            let v = self.vehicle.as_ref().expect("a vehicle block");
            for w in 0..self.nw {
                for (i, c) in vehicle::wheel_terms(vehicle::wheel_dofs(v, w)) {
                    e[(i, w)] += c;
                }
            }
            solve_lower_triangular_in_place(l.submatrix(0, 0, nv, nv), e.as_mut(), Par::Seq);
            vw = e;
        }
        let id = self.fresh_id();
        if self.factors.len() == FACTOR_CACHE {
            self.factors.remove(0);
        }
        let l = PanelFactor::new(l, &self.lay.factor_pattern());
        let p = &self.track.params;
        let kz = self
            .track
            .zone
            .weight
            .iter()
            .map(|w| w * (p.subgrade_stiffness + nm.a1 * p.subgrade_damping))
            .collect();
        self.factors.push(Factor {
            nm,
            l,
            yz,
            gzz,
            vw,
            kz,
            id,
        });
        Ok(self.factors.len() - 1)
    }

    /// One Newmark step of `dt` to wheel positions `x` at the end of the step, with the wheel
    /// displacements `z` prescribed at the end of the step when the system has no vehicle.
    pub fn step(&mut self, dt: f64, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError> {
        let fi = self.factor_index(dt)?;
        let f = &self.factors[fi];
        let nm = f.nm;
        let lay = self.lay;
        let (h0, r0, nv, nh, nr) = (lay.base0(), lay.rail0(), lay.nv, lay.nh, lay.nr);
        let nz = self.track.zone.x.len();
        let nw = self.nw;
        let kernels = self.kernels;
        let s = &self.state;

        // r = F + M (a0 q + a2 v + a3 a) + C (a1 q + a4 v + a5 a)
        let state = s.q.iter().zip(&s.v).zip(&s.a);
        let loads = self.gravity.iter().zip(&self.mass);
        for ((((q, v), a), (g, m)), (wc, r)) in state
            .zip(loads)
            .zip(self.wc.iter_mut().zip(self.r.iter_mut()))
        {
            *wc = nm.a1 * q + nm.a4 * v + nm.a5 * a;
            *r = g + m * (nm.a0 * q + nm.a2 * v + nm.a3 * a);
        }
        self.damping.apply_add(&self.wc, &mut self.r);
        f.l.solve_lower(&mut self.r);
        let z0 = &self.r;

        // Wheels: y_w = L_rr⁻¹ (−φ_r(x_w)) on the rail block, plus the vehicle block.
        for (w, &xw) in x.iter().enumerate() {
            let phi = &mut self.phi_w[w * nr..(w + 1) * nr];
            self.track.rail.shapes(xw, phi);
            self.phi_x[w] = xw;
            for (y, p) in self.yw[w * nr..(w + 1) * nr].iter_mut().zip(phi.iter()) {
                *y = -p;
            }
        }
        f.l.solve_lower_trailing(r0, &mut self.yw, nw);
        let yw = |w: usize| &self.yw[w * nr..(w + 1) * nr];
        for w in 0..nw {
            let mut u = [0.0];
            kernels.dots(&z0[r0..], &[yw(w)], &mut u);
            for i in 0..nv {
                u[0] += f.vw[(i, w)] * z0[i];
            }
            self.u0w[w] = u[0];
            // f = K_H u − d with u the wheel's displacement less the rail's: d = K_H (η − z).
            let eta = self.surface.value(x[w]);
            self.dw[w] = match z {
                Some(z) => self.contact_stiffness * (eta - z[w]),
                None => self.contact_stiffness * eta,
            };
            for v in 0..=w {
                let mut g = [0.0];
                kernels.dots(yw(w), &[yw(v)], &mut g);
                for i in 0..nv {
                    g[0] += f.vw[(i, w)] * f.vw[(i, v)];
                }
                self.gww[(w, v)] = g[0];
                self.gww[(v, w)] = g[0];
            }
        }

        // Zone: free displacements, coupling to the wheels, offsets.
        let p = &self.track.params;
        if nz > 0 {
            kernels.gemv_t(&f.yz, 0, &z0[h0..], &mut self.u0z);
            // d_j = w_j [k_g s_j + c_g φ_h(x_j)·(a1 q + a4 v + a5 a)_h]
            kernels.gemv_t(&self.track.zone.phi, 0, &self.wc[h0..r0], &mut self.dz);
            for j in 0..nz {
                self.dz[j] = self.track.zone.weight[j]
                    * (p.subgrade_stiffness * self.track.zone.surface[j]
                        + p.subgrade_damping * self.dz[j]);
            }
        }
        let mut coupling = ZoneWheels {
            yz: &f.yz,
            nh,
            yw: &self.yw,
            yhat: &mut self.yhat,
            kernels,
        };
        let mut iface = Interface {
            gzz: f.gzz.as_ref(),
            gzw: &mut coupling,
            gww: self.gww.as_ref(),
            gzz_id: f.id,
            u0z: &self.u0z,
            u0w: &self.u0w,
            kz: &f.kz,
            dz: &self.dz,
            surface: &self.track.zone.surface,
            kw: self.contact_stiffness,
            dw: &self.dw,
            rule: self.rule,
        };
        let cold = self.numerics.warm_start == 0;
        let (iterations, residual) = self.contact.solve(
            &mut iface,
            self.numerics.tolerance,
            self.numerics.max_iterations,
            cold,
        )?;

        // z = z₀ − Σ f_i y_i, then q = L⁻ᵀ z. Only the active zone points carry a force: most of
        // the zone is clear of the subgrade under the partial pattern.
        {
            let (mut cols, mut coef, mut m) = ([&[][..]; WIDTH], [0.0; WIDTH], 0);
            for (j, &fj) in self.contact.fz.iter().enumerate() {
                if fj != 0.0 {
                    cols[m] = f.yz.col_as_slice(j);
                    coef[m] = -fj;
                    m += 1;
                }
                if m == WIDTH || (m > 0 && j + 1 == nz) {
                    kernels.axpy(&mut self.r[h0..], &cols[..m], &coef[..m]);
                    m = 0;
                }
            }
        }
        for w0 in (0..nw).step_by(WIDTH) {
            let m = WIDTH.min(nw - w0);
            let (mut cols, mut coef) = ([&[][..]; WIDTH], [0.0; WIDTH]);
            for c in 0..m {
                cols[c] = &self.yw[(w0 + c) * nr..(w0 + c + 1) * nr];
                coef[c] = -self.contact.fw[w0 + c];
            }
            kernels.axpy(&mut self.r[r0..], &cols[..m], &coef[..m]);
        }
        for w in 0..nw {
            let fw = self.contact.fw[w];
            for i in 0..nv {
                self.r[i] -= f.vw[(i, w)] * fw;
            }
        }
        f.l.solve_upper(&mut self.r);

        let s = &mut self.state;
        self.q_old.copy_from_slice(&s.q);
        s.q.copy_from_slice(&self.r);
        nm.update(&self.q_old, &s.q, &mut s.v, &mut s.a);
        s.time += dt;
        s.zone_active.copy_from_slice(&self.contact.zone_active);
        s.wheel_active.copy_from_slice(&self.contact.wheel_active);
        s.zone_force.copy_from_slice(&self.contact.fz);
        s.wheel_force.copy_from_slice(&self.contact.fw);
        Ok(StepInfo {
            iterations,
            residual,
            contact_points: s.zone_active.iter().filter(|&&a| a).count(),
            substeps: 1,
            fallbacks: 0,
        })
    }

    /// Static compliance of the rail at the wheel positions `x` with the bearing wheels as Hertz
    /// springs and the current zone contact set: `out[i n + j]` = ∂u_r(x_i)/∂z_j (prescribed wheel
    /// displacements, no vehicle). Factors a fresh matrix: meant for Initialization Mode.
    pub fn static_rail_sensitivity(&self, x: &[f64], out: &mut [f64]) -> Result<(), SolveError> {
        let nw = x.len();
        assert_eq!(out.len(), nw * nw, "n × n sensitivity");
        let (r0, h0, nr, nh) = (self.lay.rail0(), self.lay.base0(), self.lay.nr, self.lay.nh);
        let kh = self.contact_stiffness;
        let mut a = self.k.clone();
        let mut phi = Mat::<f64>::zeros(self.lay.n(), nw);
        let mut col = vec![0.0; nr];
        for (w, &xw) in x.iter().enumerate() {
            self.track.rail.shapes(xw, &mut col);
            for i in 0..nr {
                phi[(r0 + i, w)] = col[i];
            }
            // Only the wheels that bear on the rail are springs; a lifted wheel moves nothing.
            if self.state.wheel_active[w] {
                for i in 0..nr {
                    for j in 0..nr {
                        a[(r0 + i, r0 + j)] += kh * col[i] * col[j];
                    }
                }
            }
        }
        for (j, &active) in self.state.zone_active.iter().enumerate() {
            let kz = self.track.zone.weight[j] * self.track.params.subgrade_stiffness;
            if active {
                let b = self.track.zone.phi.col_as_slice(j);
                for p in 0..nh {
                    for q in 0..nh {
                        a[(h0 + p, h0 + q)] += kz * b[p] * b[q];
                    }
                }
            }
        }
        let llt = a
            .llt(Side::Lower)
            .map_err(|_| SolveError::NotPositiveDefinite)?;
        let rhs = phi.clone();
        let sol = faer::linalg::solvers::Solve::solve(&llt, &rhs);
        // u_r = Φᵀ A⁻¹ (F + K_H Φ z)  ⇒  ∂u_r/∂z = K_H Φᵀ A⁻¹ Φ.
        for i in 0..nw {
            for j in 0..nw {
                let mut g = 0.0;
                for p in 0..nr {
                    g += phi[(r0 + p, i)] * sol[(r0 + p, j)];
                }
                out[i * nw + j] = if self.state.wheel_active[j] {
                    kh * g
                } else {
                    0.0
                };
            }
        }
        Ok(())
    }

    /// Restores a state of the same shape; the contact sets seed the next iteration.
    pub fn restore(&mut self, state: &SystemState) -> bool {
        if !self.state.same_shape(state) {
            return false;
        }
        self.state.clone_from(state);
        self.surface.start_at(state.lead_in);
        self.contact.zone_active.copy_from_slice(&state.zone_active);
        self.contact
            .wheel_active
            .copy_from_slice(&state.wheel_active);
        true
    }

    /// Rail displacement at `x`, m.
    pub fn rail_displacement(&self, x: f64) -> f64 {
        self.beam_value(x, Beam::Rail, &self.state.q)
    }

    /// The running surface under wheel `w` at `x`, m: the rail's displacement from the shapes
    /// the last step took there when it stood at `x` (otherwise, and for `None`, no wheel of
    /// the system, as [`ModalSystem::rail_displacement`]) and the irregularity.
    pub fn wheel_rail_displacement(&self, w: Option<usize>, x: f64) -> f64 {
        let eta = self.surface.value(x);
        let Some(w) = w.filter(|&w| self.phi_x.get(w) == Some(&x)) else {
            return self.rail_displacement(x) + eta;
        };
        let (r0, nr) = (self.lay.rail0(), self.lay.nr);
        let mut u = [0.0];
        self.kernels.dots(
            &self.state.q[r0..r0 + nr],
            &[&self.phi_w[w * nr..(w + 1) * nr]],
            &mut u,
        );
        u[0] + eta
    }

    /// The mode shapes at `x` of the rail, the slab there and the base.
    pub fn point_shapes(&self, x: f64) -> PointShapes {
        let lay = &self.lay;
        let mut rail = vec![0.0; lay.nr];
        self.track.rail.shapes(x, &mut rail);
        let mut base = vec![0.0; lay.nh];
        self.track.base.shapes(x, &mut base);
        let (i, xi) = self.track.slab_at(x);
        let mut slab = vec![0.0; lay.per_slab];
        self.track.slab.shapes(xi, &mut slab);
        PointShapes {
            rail,
            base,
            slab0: lay.slab(i),
            slab,
        }
    }

    /// Value of a beam's field at the point of `p` from the generalised vector `v`.
    pub fn field_at(&self, p: &PointShapes, block: Beam, v: &[f64]) -> f64 {
        let (o, shape) = match block {
            Beam::Rail => (self.lay.rail0(), &p.rail),
            Beam::Base => (self.lay.base0(), &p.base),
            Beam::Slab => (p.slab0, &p.slab),
        };
        let mut u = [0.0];
        self.kernels.dots(&v[o..o + shape.len()], &[shape], &mut u);
        u[0]
    }

    /// Value of a beam's field at `x` from the generalised vector `v` (displacement, velocity or
    /// acceleration).
    pub fn beam_value(&self, x: f64, block: Beam, v: &[f64]) -> f64 {
        let lay = &self.lay;
        match block {
            Beam::Rail => sines(&self.track.rail, x, &v[lay.rail0()..lay.rail0() + lay.nr]),
            Beam::Base => sines(&self.track.base, x, &v[lay.base0()..lay.base0() + lay.nh]),
            Beam::Slab => {
                let (i, xi) = self.track.slab_at(x);
                let mut phi = [0.0; 16];
                let per = lay.per_slab;
                self.track.slab.shapes(xi, &mut phi[..per]);
                let o = lay.slab(i);
                (0..per).map(|j| phi[j] * v[o + j]).sum()
            }
        }
    }

    /// Base displacement at the zone points (into `out`), m.
    pub fn zone_displacements(&self, out: &mut [f64]) {
        let (h0, nh) = (self.lay.base0(), self.lay.nh);
        self.kernels
            .gemv_t(&self.track.zone.phi, 0, &self.state.q[h0..h0 + nh], out);
    }
}

/// Mode shapes at one point of the track, for reading fields there ([`ModalSystem::field_at`]).
#[derive(Clone, Debug)]
pub struct PointShapes {
    rail: Vec<f64>,
    base: Vec<f64>,
    slab0: usize,
    slab: Vec<f64>,
}

/// Σ φ_k(x) v_k for a simply supported beam, by the sine recurrence (no allocation).
fn sines(beam: &crate::modal::beams::SimplySupportedBeam, x: f64, v: &[f64]) -> f64 {
    let theta = std::f64::consts::PI * x / beam.length;
    let amp = (2.0 / (beam.mass * beam.length)).sqrt();
    let (s1, c1) = theta.sin_cos();
    let two_c = 2.0 * c1;
    let (mut prev, mut cur) = (0.0, s1);
    let mut sum = 0.0;
    for vk in v {
        sum += cur * vk;
        let next = two_c * cur - prev;
        prev = cur;
        cur = next;
    }
    amp * sum
}

/// Rows base0.. of Y = L⁻¹ B for the zone points (b_z is φ_h(x_z) on the base block, so the
/// forward solve only touches the base and rail rows) and their Gram matrix G = YᵀY.
fn zone_columns(l: MatRef<'_, f64>, track: &TrackModel, lay: &Layout) -> (Mat<f64>, Mat<f64>) {
    let (h0, nh) = (lay.base0(), lay.nh);
    let m = lay.n() - h0;
    let nz = track.zone.x.len();
    let mut y = Mat::zeros(m, nz);
    for j in 0..nz {
        for i in 0..nh {
            y[(i, j)] = track.zone.phi[(i, j)];
        }
    }
    solve_lower_triangular_in_place(l.submatrix(h0, h0, m, m), y.as_mut(), Par::Seq);
    let mut g = Mat::zeros(nz, nz);
    matmul(
        g.as_mut(),
        Accum::Replace,
        y.transpose(),
        y.as_ref(),
        1.0,
        Par::Seq,
    );
    (y, g)
}

/// The zone–wheel block of G = Yᵀ Y from the zone columns Y_z (base and rail rows) and the
/// wheels' rail-block columns Y_w: G_zw = Y_z,railᵀ Y_w, computed for the rows asked for, and
/// G_zw f = Y_z,railᵀ (Y_w f).
struct ZoneWheels<'a> {
    yz: &'a Mat<f64>,
    nh: usize,
    yw: &'a [f64],
    yhat: &'a mut [f64],
    kernels: Kernels,
}

impl Coupling for ZoneWheels<'_> {
    fn rows(&mut self, idx: &[usize], out: &mut [f64]) {
        self.kernels
            .dots_selected(self.yz, idx, self.nh, self.yw, out);
    }

    fn apply(&mut self, f: &[f64], out: &mut [f64]) {
        let nr = self.yhat.len();
        self.yhat.fill(0.0);
        for (w0, f) in (0..f.len()).step_by(WIDTH).zip(f.chunks(WIDTH)) {
            let cols: [&[f64]; WIDTH] = std::array::from_fn(|c| {
                let w = (w0 + c).min(self.yw.len() / nr - 1);
                &self.yw[w * nr..(w + 1) * nr]
            });
            self.kernels.axpy(self.yhat, &cols[..f.len()], f);
        }
        self.kernels.gemv_t(self.yz, self.nh, self.yhat, out);
    }
}
