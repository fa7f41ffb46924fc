//! The vehicle: a plane multi-rigid-body model running at constant speed.
//!
//! Per car, 10 degrees of freedom, all positive downward: carbody bounce z_c and pitch θ_c, the
//! bounce and pitch of the front and rear bogies (z_b1, θ_b1, z_b2, θ_b2) and the bounce of the
//! four wheelsets z_w1 … z_w4 (front to rear). Pitch is positive nose-down, so a point a metres
//! ahead of a body's centre moves by z + a θ. The secondary suspension (k_s, c_s) joins the
//! carbody at ±l_c to the bogie centres, the primary suspension (k_p, c_p) each bogie at ±l_t to
//! its wheelsets:
//!
//! ```text
//! M q̈ + C q̇ + K q = M g − Σ_k R_k e_k
//! ```
//!
//! where R_k ≥ 0 is the wheel–rail force of wheel k and e_k selects its wheelset.

use faer::linalg::solvers::Solve;
use faer::{Mat, MatMut, Side};
use serde::{Deserialize, Serialize};

use crate::newmark::Newmark;
use crate::params::{GRAVITY, Numerics, Scenario, VehicleParams};
use crate::{ModelError, SolveError, StepInfo, WheelInput};

/// Degrees of freedom per car.
pub const DOF_PER_CAR: usize = 10;

/// Index of wheel `k`'s bounce among the vehicle's degrees of freedom.
pub fn wheel_dof(k: usize) -> usize {
    (k / 4) * DOF_PER_CAR + 6 + k % 4
}

/// Writes the vehicle's mass (diagonal), stiffness, damping and gravity load into the rows and
/// columns `offset .. offset + 10 × cars` of a larger system.
pub fn assemble(
    p: &VehicleParams,
    offset: usize,
    mass: &mut [f64],
    mut k: MatMut<'_, f64>,
    mut c: MatMut<'_, f64>,
    gravity: &mut [f64],
) {
    for car in 0..p.cars {
        let o = offset + car * DOF_PER_CAR;
        let masses = [
            p.carbody_mass,
            p.carbody_inertia,
            p.bogie_mass,
            p.bogie_inertia,
            p.bogie_mass,
            p.bogie_inertia,
            p.wheelset_mass,
            p.wheelset_mass,
            p.wheelset_mass,
            p.wheelset_mass,
        ];
        for (i, m) in masses.iter().enumerate() {
            mass[o + i] = *m;
            // Rotational degrees of freedom carry no weight.
            gravity[o + i] = if i == 1 || i == 3 || i == 5 {
                0.0
            } else {
                m * GRAVITY
            };
        }
        let mut spring = |dofs: [(usize, f64); 3], stiffness: f64, damping: f64| {
            for &(i, gi) in &dofs {
                for &(j, gj) in &dofs {
                    k[(o + i, o + j)] += stiffness * gi * gj;
                    c[(o + i, o + j)] += damping * gi * gj;
                }
            }
        };
        let lc = p.bogie_half_distance;
        let lt = p.half_wheelbase;
        // Secondary: bogie minus the carbody point above it.
        for (bogie, a) in [(2usize, lc), (4, -lc)] {
            spring(
                [(0, -1.0), (1, -a), (bogie, 1.0)],
                p.secondary_stiffness,
                p.secondary_damping,
            );
        }
        // Primary: wheelset minus the bogie point above it.
        for (w, bogie, e) in [(6usize, 2usize, lt), (7, 2, -lt), (8, 4, lt), (9, 4, -lt)] {
            spring(
                [(bogie, -1.0), (bogie + 1, -e), (w, 1.0)],
                p.primary_stiffness,
                p.primary_damping,
            );
        }
    }
}

/// What the vehicle reports besides its wheels.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VehicleOutputs {
    /// Carbody bounce of each car, m.
    pub carbody_z: Vec<f64>,
    /// Carbody vertical acceleration of each car, m/s².
    pub carbody_a: Vec<f64>,
    /// Carbody pitch of each car, rad.
    pub carbody_pitch: Vec<f64>,
    /// Bogie bounce, two per car (front, rear), m.
    pub bogie_z: Vec<f64>,
    /// Bogie vertical acceleration, two per car, m/s².
    pub bogie_a: Vec<f64>,
}

/// Everything a restart of [`VehicleSim`] needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VehicleState {
    /// Time, s.
    pub time: f64,
    /// Displacements.
    pub q: Vec<f64>,
    /// Velocities.
    pub v: Vec<f64>,
    /// Accelerations.
    pub a: Vec<f64>,
}

/// The vehicle on its own, driven by given wheel–rail forces (the RailVehicle FMU).
pub struct VehicleSim {
    params: VehicleParams,
    numerics: Numerics,
    contact_stiffness: f64,
    mass: Vec<f64>,
    k: Mat<f64>,
    c: Mat<f64>,
    gravity: Vec<f64>,
    /// Effective matrix factor for the step size it was made for.
    factor: Option<(f64, faer::linalg::solvers::Llt<f64>)>,
    state: VehicleState,
    rhs: Mat<f64>,
    work: Vec<f64>,
    q_old: Vec<f64>,
    /// A⁻¹ e_w for each wheel with A the effective matrix of `factor` (n × n_w).
    wheel_cols: Mat<f64>,
    /// The wheels' Newton workspace: forces, compressions, residuals, Jacobian.
    contact: ContactWork,
}

/// Workspace of the wheels' contact problem in [`VehicleSim::advance_on_rail`].
#[derive(Debug, Clone)]
struct ContactWork {
    f: Vec<f64>,
    delta: Vec<f64>,
    g: Vec<f64>,
    kt: Vec<f64>,
    jac: Vec<f64>,
}

/// The rail under each wheel over a step: height r₀ + ṙ τ (m, positive downward) at the time
/// τ into the step.
#[derive(Debug, Clone, Copy)]
pub struct RailMotion<'a> {
    /// Height at the start of the step, m.
    pub z0: &'a [f64],
    /// Its rate over the step, m/s.
    pub rate: &'a [f64],
}

/// Newton iterations of the wheels' contact problem, at most.
const CONTACT_ITERATIONS: u32 = 50;

/// The wheels' contact problem has converged when no force changes by more than this, N
/// (1e-11 of the static wheel load, far below what the step's error leaves).
const CONTACT_TOLERANCE: f64 = 1e-6;

/// Hertz's tangent is taken no smaller than at this force, N, so that a wheel off the rail
/// can come back in a linearised iteration.
const CONTACT_FLOOR: f64 = 1e3;

impl VehicleSim {
    /// The vehicle of `scenario`, at rest with its wheels on an undeflected rail.
    pub fn new(scenario: &Scenario) -> Result<Self, ModelError> {
        scenario.validate()?;
        let p = scenario.vehicle.clone();
        let n = DOF_PER_CAR * p.cars;
        let nw = p.n_wheels();
        let mut mass = vec![0.0; n];
        let mut k = Mat::zeros(n, n);
        let mut c = Mat::zeros(n, n);
        let mut gravity = vec![0.0; n];
        assemble(&p, 0, &mut mass, k.as_mut(), c.as_mut(), &mut gravity);
        let mut sim = Self {
            params: p,
            numerics: scenario.numerics.clone(),
            // Seated on the rail, each wheel bears its static load (the vehicle is statically
            // determinate on its wheels): a spring of the contact law's secant stiffness there
            // gives the law's compression exactly (K_H for the linear law).
            contact_stiffness: crate::contact::WheelSpring::new(
                scenario.track.contact_law,
                scenario.track.contact_stiffness,
                scenario.track.wheel_radius,
            )
            .secant(scenario.vehicle.static_wheel_load()),
            mass,
            k,
            c,
            gravity,
            factor: None,
            state: VehicleState {
                time: 0.0,
                q: vec![0.0; n],
                v: vec![0.0; n],
                a: vec![0.0; n],
            },
            rhs: Mat::zeros(n, 1),
            work: vec![0.0; n],
            q_old: vec![0.0; n],
            wheel_cols: Mat::zeros(n, nw),
            contact: ContactWork {
                f: vec![0.0; nw],
                delta: vec![0.0; nw],
                g: vec![0.0; nw],
                kt: vec![0.0; nw],
                jac: vec![0.0; nw * nw],
            },
        };
        let rail = vec![0.0; sim.n_wheels()];
        sim.equilibrate(&rail);
        Ok(sim)
    }

    /// Number of wheels.
    pub fn n_wheels(&self) -> usize {
        self.params.n_wheels()
    }

    /// Time, s.
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// Static equilibrium under gravity with wheel k seated on a Hertz spring over a rail at
    /// `rail_z[k]`: `(K + K_H Σ e_k e_kᵀ) q = M g + K_H Σ e_k rail_z[k]`. Velocities and
    /// accelerations are zero; the time is unchanged.
    pub fn equilibrate(&mut self, rail_z: &[f64]) {
        assert_eq!(
            rail_z.len(),
            self.n_wheels(),
            "one rail displacement per wheel"
        );
        let n = self.mass.len();
        let mut a = self.k.clone();
        let mut rhs = Mat::from_fn(n, 1, |i, _| self.gravity[i]);
        for (w, &z) in rail_z.iter().enumerate() {
            let d = wheel_dof(w);
            a[(d, d)] += self.contact_stiffness;
            rhs[(d, 0)] += self.contact_stiffness * z;
        }
        let llt = a
            .llt(Side::Lower)
            .expect("a vehicle seated on its wheels is positive definite");
        let q = llt.solve(&rhs);
        for i in 0..n {
            self.state.q[i] = q[(i, 0)];
            self.state.v[i] = 0.0;
            self.state.a[i] = 0.0;
        }
    }

    /// ∂z_k/∂rail_z_j of [`VehicleSim::equilibrate`] (row-major n × n): K_H (A_s⁻¹)_{kj} with
    /// A_s = K + K_H Σ e_k e_kᵀ, the vehicle seated on its Hertz springs.
    pub fn seat_sensitivity(&self, dzdr: &mut [f64]) {
        let nw = self.n_wheels();
        assert_eq!(dzdr.len(), nw * nw, "n × n sensitivity");
        let n = self.mass.len();
        let mut a = self.k.clone();
        for w in 0..nw {
            let d = wheel_dof(w);
            a[(d, d)] += self.contact_stiffness;
        }
        let llt = a
            .llt(Side::Lower)
            .expect("a vehicle seated on its wheels is positive definite");
        let e = Mat::from_fn(n, nw, |i, j| if i == wheel_dof(j) { 1.0 } else { 0.0 });
        let x = llt.solve(&e);
        for k in 0..nw {
            for j in 0..nw {
                dzdr[k * nw + j] = self.contact_stiffness * x[(wheel_dof(k), j)];
            }
        }
    }

    /// The static wheel load of each wheel, N.
    pub fn static_wheel_load(&self) -> f64 {
        self.params.static_wheel_load()
    }

    /// Advances by `h` with the wheel–rail forces `forces` (N, ≥ 0 pushes the wheel up) held
    /// constant, in uniform substeps no longer than Δt.
    pub fn advance(&mut self, forces: &[f64], h: f64) -> Result<StepInfo, SolveError> {
        assert_eq!(forces.len(), self.n_wheels(), "one force per wheel");
        if !(h > 0.0 && h.is_finite()) {
            return Err(SolveError::BadStep(h));
        }
        let substeps = (h / self.numerics.dt - 1e-9).ceil().max(1.0) as u32;
        let dt = h / substeps as f64;
        let nm = Newmark::new(dt, self.numerics.beta, self.numerics.gamma);
        self.factorise(dt);
        let n = self.mass.len();
        for _ in 0..substeps {
            // rhs = F + M (a0 q + a2 v + a3 a) + C (a1 q + a4 v + a5 a)
            let s = &self.state;
            for i in 0..n {
                self.work[i] = nm.a1 * s.q[i] + nm.a4 * s.v[i] + nm.a5 * s.a[i];
                self.rhs[(i, 0)] = self.gravity[i]
                    + self.mass[i] * (nm.a0 * s.q[i] + nm.a2 * s.v[i] + nm.a3 * s.a[i]);
            }
            for j in 0..n {
                let wj = self.work[j];
                for i in 0..n {
                    self.rhs[(i, 0)] += self.c[(i, j)] * wj;
                }
            }
            for (w, f) in forces.iter().enumerate() {
                self.rhs[(wheel_dof(w), 0)] -= f;
            }
            let (_, llt) = self.factor.as_ref().expect("factorised above");
            llt.solve_in_place(self.rhs.as_mut());
            self.q_old.copy_from_slice(&self.state.q);
            for i in 0..n {
                self.state.q[i] = self.rhs[(i, 0)];
            }
            nm.update(
                &self.q_old,
                &self.state.q,
                &mut self.state.v,
                &mut self.state.a,
            );
            self.state.time += dt;
        }
        Ok(StepInfo {
            iterations: 1,
            residual: 0.0,
            contact_points: 0,
            substeps,
            fallbacks: 0,
        })
    }

    fn factorise(&mut self, dt: f64) {
        if matches!(self.factor, Some((d, _)) if d == dt) {
            return;
        }
        let nm = Newmark::new(dt, self.numerics.beta, self.numerics.gamma);
        let a = nm.effective_dense(self.k.as_ref(), self.c.as_ref(), &self.mass);
        let llt = a
            .llt(Side::Lower)
            .expect("the Newmark effective matrix of the vehicle is positive definite");
        let n = self.mass.len();
        let nw = self.n_wheels();
        let mut cols = Mat::from_fn(n, nw, |i, w| if i == wheel_dof(w) { 1.0 } else { 0.0 });
        llt.solve_in_place(cols.as_mut());
        self.wheel_cols = cols;
        self.factor = Some((dt, llt));
    }

    /// Advances by `h` with each wheel on its own contact law `spring` (no compliance in
    /// series) over a rail that moves as `rail` prescribes: the force coupling, in which the
    /// vehicle owns the contact and the track is given its force. In uniform substeps no longer
    /// than Δt, each an implicit Newmark step with the contact forces F_k = law(z_k − r_k) at its
    /// end: with q₀ the step's solution without contact forces and Y = A⁻¹ E its columns at
    /// the wheels, z = q₀_w − Y_ww F, solved for F by a semismooth Newton iteration on
    /// F − law(q₀_w − Y_ww F − r) = 0 from the uncoupled forces law(q₀_w − r) (a wheel off
    /// the rail carries nothing). `forces` receives the contact forces at the end of the
    /// last substep, N.
    pub fn advance_on_rail(
        &mut self,
        rail: RailMotion<'_>,
        spring: &crate::contact::WheelSpring,
        h: f64,
        forces: &mut [f64],
    ) -> Result<StepInfo, SolveError> {
        let nw = self.n_wheels();
        assert!(
            rail.z0.len() == nw && rail.rate.len() == nw && forces.len() == nw,
            "one rail height, rate and force per wheel"
        );
        if !(h > 0.0 && h.is_finite()) {
            return Err(SolveError::BadStep(h));
        }
        let substeps = (h / self.numerics.dt - 1e-9).ceil().max(1.0) as u32;
        let dt = h / substeps as f64;
        let nm = Newmark::new(dt, self.numerics.beta, self.numerics.gamma);
        self.factorise(dt);
        let n = self.mass.len();
        let mut iterations = 0;
        for i in 1..=substeps {
            let s = &self.state;
            for i in 0..n {
                self.work[i] = nm.a1 * s.q[i] + nm.a4 * s.v[i] + nm.a5 * s.a[i];
                self.rhs[(i, 0)] = self.gravity[i]
                    + self.mass[i] * (nm.a0 * s.q[i] + nm.a2 * s.v[i] + nm.a3 * s.a[i]);
            }
            for j in 0..n {
                let wj = self.work[j];
                for i in 0..n {
                    self.rhs[(i, 0)] += self.c[(i, j)] * wj;
                }
            }
            let (_, llt) = self.factor.as_ref().expect("factorised above");
            llt.solve_in_place(self.rhs.as_mut());
            let tau = dt * i as f64;
            iterations = iterations.max(self.wheel_forces(rail, tau, spring)?);
            for i in 0..n {
                self.q_old[i] = self.state.q[i];
                let mut q = self.rhs[(i, 0)];
                for w in 0..nw {
                    q -= self.wheel_cols[(i, w)] * self.contact.f[w];
                }
                self.state.q[i] = q;
            }
            nm.update(
                &self.q_old,
                &self.state.q,
                &mut self.state.v,
                &mut self.state.a,
            );
            self.state.time += dt;
        }
        forces.copy_from_slice(&self.contact.f);
        Ok(StepInfo {
            iterations,
            residual: 0.0,
            contact_points: 0,
            substeps,
            fallbacks: 0,
        })
    }

    /// The wheels' contact forces at the end of a substep whose contact-free solution is in
    /// `rhs`, the rail at `tau` into the step; the Newton iterations used.
    fn wheel_forces(
        &mut self,
        rail: RailMotion<'_>,
        tau: f64,
        spring: &crate::contact::WheelSpring,
    ) -> Result<u32, SolveError> {
        let nw = self.n_wheels();
        let cw = &mut self.contact;
        for k in 0..nw {
            let r = rail.z0[k] + rail.rate[k] * tau;
            cw.f[k] = spring.force(self.rhs[(wheel_dof(k), 0)] - r, 0.0);
        }
        for it in 1..=CONTACT_ITERATIONS {
            for k in 0..nw {
                let r = rail.z0[k] + rail.rate[k] * tau;
                let mut z = self.rhs[(wheel_dof(k), 0)];
                for j in 0..nw {
                    z -= self.wheel_cols[(wheel_dof(k), j)] * cw.f[j];
                }
                cw.delta[k] = z - r;
                let law = spring.force(cw.delta[k], 0.0);
                cw.g[k] = law - cw.f[k];
                cw.kt[k] = if cw.delta[k] > 0.0 {
                    spring.tangent(law, 0.0, CONTACT_FLOOR)
                } else {
                    0.0
                };
            }
            // (I + diag(k_t) Y_ww) ΔF = law − F.
            for k in 0..nw {
                for j in 0..nw {
                    cw.jac[k * nw + j] = cw.kt[k] * self.wheel_cols[(wheel_dof(k), j)]
                        + if k == j { 1.0 } else { 0.0 };
                }
            }
            gauss_solve(&mut cw.jac, nw, &mut cw.g);
            let mut change = 0.0f64;
            for k in 0..nw {
                cw.f[k] += cw.g[k];
                change = change.max(cw.g[k].abs());
            }
            if change <= CONTACT_TOLERANCE {
                return Ok(it);
            }
        }
        Err(SolveError::ContactNotConverged {
            iterations: CONTACT_ITERATIONS,
            residual: f64::NAN,
        })
    }

    /// Position, displacement and vertical velocity of wheel `k`.
    pub fn wheel(&self, k: usize) -> WheelInput {
        let d = wheel_dof(k);
        WheelInput {
            x: self.params.x0 + self.params.speed * self.state.time - self.params.wheel_offset(k),
            z: self.state.q[d],
            vz: self.state.v[d],
        }
    }

    /// Carbody and bogie responses.
    pub fn outputs(&self) -> VehicleOutputs {
        let mut out = VehicleOutputs::default();
        self.outputs_into(&mut out);
        out
    }

    /// Carbody and bogie responses written into `out` (its buffers reused: no allocation once
    /// they have the vehicle's size, as at every step of the RailVehicle FMU).
    pub fn outputs_into(&self, out: &mut VehicleOutputs) {
        let s = &self.state;
        out.carbody_z.clear();
        out.carbody_a.clear();
        out.carbody_pitch.clear();
        out.bogie_z.clear();
        out.bogie_a.clear();
        for car in 0..self.params.cars {
            let o = car * DOF_PER_CAR;
            out.carbody_z.push(s.q[o]);
            out.carbody_a.push(s.a[o]);
            out.carbody_pitch.push(s.q[o + 1]);
            for b in [o + 2, o + 4] {
                out.bogie_z.push(s.q[b]);
                out.bogie_a.push(s.a[b]);
            }
        }
    }

    /// ∂z_k/∂F_j at the end of the next step of Δt (row-major, n × n): −(A⁻¹)_{kj} with A the
    /// Newmark effective matrix.
    pub fn wheel_jacobian(&mut self, dzdf: &mut [f64]) {
        let nw = self.n_wheels();
        assert_eq!(dzdf.len(), nw * nw, "n × n Jacobian");
        self.factorise(self.numerics.dt);
        let n = self.mass.len();
        let (_, llt) = self.factor.as_ref().expect("factorised above");
        for j in 0..nw {
            let mut e = Mat::zeros(n, 1);
            e[(wheel_dof(j), 0)] = -1.0;
            llt.solve_in_place(e.as_mut());
            for k in 0..nw {
                dzdf[k * nw + j] = e[(wheel_dof(k), 0)];
            }
        }
    }

    /// A copy of the whole state.
    pub fn state(&self) -> VehicleState {
        self.state.clone()
    }

    /// Restores a state taken from a vehicle of the same shape.
    pub fn restore(&mut self, state: &VehicleState) -> Result<(), ModelError> {
        let n = self.mass.len();
        if state.q.len() != n || state.v.len() != n || state.a.len() != n {
            return Err(ModelError::StateShape {
                expected: n,
                found: state.q.len(),
            });
        }
        self.state.clone_from(state);
        Ok(())
    }
}

/// Solves `a x = b` in place by Gaussian elimination with partial pivoting (`a` n × n
/// row-major, overwritten; `b` becomes x).
fn gauss_solve(a: &mut [f64], n: usize, b: &mut [f64]) {
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i * n + c].abs().total_cmp(&a[j * n + c].abs()))
            .expect("a column below the diagonal");
        if p != c {
            for j in 0..n {
                a.swap(p * n + j, c * n + j);
            }
            b.swap(p, c);
        }
        let d = a[c * n + c];
        for i in c + 1..n {
            let m = a[i * n + c] / d;
            if m != 0.0 {
                for j in c..n {
                    a[i * n + j] -= m * a[c * n + j];
                }
                b[i] -= m * b[c];
            }
        }
    }
    for i in (0..n).rev() {
        let mut v = b[i];
        for j in i + 1..n {
            v -= a[i * n + j] * b[j];
        }
        b[i] = v / a[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A vehicle standing on its wheels with the static wheel loads applied stays at rest, and
    /// its suspension deflections are those of the statically determinate load path.
    #[test]
    fn static_loads_keep_the_vehicle_at_rest() {
        let s = Scenario::default();
        let mut v = VehicleSim::new(&s).unwrap();
        let p = v.static_wheel_load();
        let q0 = v.state().q;
        v.advance(&[p; 4], 0.05).unwrap();
        // Round-off over 500 steps, relative to the largest displacement (0.39 m, the carbody
        // on its soft suspension): 1e-10.
        let scale = q0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (a, b) in v.state().q.iter().zip(&q0) {
            assert!((a - b).abs() < 1e-10 * scale, "{a} vs {b}");
        }
        // Wheel on the Hertz spring: z_w = P / K_H on an undeflected rail.
        let zw = v.wheel(0).z;
        assert!((zw - p / s.track.contact_stiffness).abs() < 1e-10 * scale);
        // Primary deflection carries P minus the wheelset's weight.
        let o = v.outputs();
        let primary = (p - s.vehicle.wheelset_mass * GRAVITY) / s.vehicle.primary_stiffness;
        assert!((o.bogie_z[0] - (zw + primary)).abs() < 1e-10 * scale);
    }

    /// Seated with Hertz's law on an undeflected rail, each wheel stands G P^{2/3} down: the
    /// compression of its static load, to 1e-12 of it (the secant spring at P is exact there).
    #[test]
    fn hertz_seating_is_the_static_compression() {
        let mut s = Scenario::default();
        s.track.contact_law = crate::params::ContactLaw::HertzWorn;
        let mut v = VehicleSim::new(&s).unwrap();
        let p = v.static_wheel_load();
        v.equilibrate(&[0.0; 4]);
        let g = s.track.contact_law.hertz_g(s.track.wheel_radius).unwrap();
        let delta = g * p.powf(2.0 / 3.0);
        for k in 0..4 {
            assert!((v.wheel(k).z / delta - 1.0).abs() < 1e-12, "wheel {k}");
        }
    }
}
