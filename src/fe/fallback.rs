//! The semismooth Newton solve of a step's contact problem, for when the trial-iterate rule
//! does not settle ([`FeSystem::robust`]).

use faer::Mat;

use super::chain::{Slot, node};
use super::{Effective, FeSystem};
use crate::SolveError;
use crate::contact::ZoneRule;
use crate::state::Wheels;
use crate::vehicle;

/// Most iterations of the semismooth Newton fallback in one solve ([`FeSystem::robust`]); it
/// usually needs a handful.
const FALLBACK_ITERATIONS: usize = 100;

/// Workspace of [`FeSystem::robust`].
pub(super) struct Fallback {
    uz: Vec<f64>,
    uw: Vec<f64>,
    uhz: Vec<f64>,
    uhw: Vec<f64>,
    zk: Vec<f64>,
    active: Vec<bool>,
    qh: Vec<f64>,
    qhv: Mat<f64>,
}

impl Fallback {
    /// Room for `nz` zone points, `nw` wheels, `n` track and `nv` vehicle unknowns.
    pub(super) fn new(nz: usize, nw: usize, n: usize, nv: usize) -> Self {
        Self {
            uz: vec![0.0; nz],
            uw: vec![0.0; nw],
            uhz: vec![0.0; nz],
            uhw: vec![0.0; nw],
            zk: vec![0.0; nz],
            active: vec![false; nw],
            qh: vec![0.0; n],
            qhv: Mat::zeros(nv, 1),
        }
    }
}

impl Default for Fallback {
    fn default() -> Self {
        Self {
            uz: Vec::new(),
            uw: Vec::new(),
            uhz: Vec::new(),
            uhw: Vec::new(),
            zk: Vec::new(),
            active: Vec::new(),
            qh: Vec::new(),
            qhv: Mat::zeros(0, 0),
        }
    }
}

impl FeSystem {
    /// The contact problem of one solve by a semismooth Newton method with an exact line
    /// search, when the trial-iterate rule does not settle.
    ///
    /// With the Newmark step's Kelvin element a zone point's force is f = κ u − d where the
    /// base reaches the settled surface and the force is compressive, and nothing elsewhere: a
    /// nondecreasing law of u, so the step's solution minimises the strictly convex energy
    /// Φ(q) = ½ qᵀAq − rᵀq + Σ ψ_i(b_iᵀq) with ψ_i' the force law — it exists and is unique.
    /// Where the dashpot is compressing at the surface (κ s − d > 0) the law jumps there, and a
    /// point striking the surface has no consistent on/off state: the set alternates. The law
    /// is therefore taken continuous over a ramp of width e above the surface,
    /// f = max(0, min(κ u − d, κ_r (u − s))) with κ_r = (κ (s + e) − d)/e, which moves no
    /// displacement by more than the tolerance e. Each iteration solves the linear problem of
    /// the law's pieces at the present displacements (off, ramp or Kelvin for each point, off
    /// or Hertz for each wheel) and moves towards that solution by the step t ∈ (0, 1] that
    /// minimises Φ along the way (Φ' is nondecreasing along the line, so bisection finds it).
    /// Φ falls at every iteration, so the method converges; it stops when the pieces of the
    /// full Newton step agree with its own displacements (an exact solution of the regularised
    /// law) or when no interface displacement moves by more than e.
    pub(super) fn robust(
        &mut self,
        eff: &mut Effective,
        wheels: Wheels<'_>,
    ) -> Result<u32, SolveError> {
        let nz = self.zone.x.len();
        let nw = self.nw;
        let nv = self.nv;
        let tol = self.numerics.tolerance;
        let with_wheels = !matches!(wheels, Wheels::Loads(_));
        let with_vehicle = matches!(wheels, Wheels::Vehicle);
        for j in 0..nz {
            let (kz, d, s) = (
                self.zone.weight[j] * eff.kz,
                self.work.dz[j],
                self.zone.surface[j],
            );
            self.work.zramp[j] = (kz * (s + tol) - d).max(kz * tol) / tol;
        }
        // The right-hand side before forward substitution, for the energy of the line search.
        std::mem::swap(&mut self.work.r, &mut self.work.rhs_t);
        match eff.nm {
            Some(_) => {
                let nv = self.nv;
                self.inertia.apply(
                    &self.gravity,
                    &self.work.wm[nv..],
                    &self.work.wc[nv..],
                    &mut self.work.r,
                );
                if let Wheels::Loads(p) = wheels {
                    for (w, &pw) in p.iter().enumerate() {
                        self.add_rail_load(w, pw);
                    }
                }
            }
            None => self.static_rhs(wheels),
        }
        std::mem::swap(&mut self.work.r, &mut self.work.rhs_t);
        // Start: the solution for the last trial set of the iteration before.
        self.trial_springs(eff.kz);
        self.prepare_tail(eff)?;
        if with_wheels {
            self.wheel_columns(eff, false);
            self.solve_wheels(eff, with_vehicle, false);
        }
        let mut qk = std::mem::take(&mut self.work.q_t);
        let mut qkv = std::mem::replace(&mut self.work.q_v, Mat::zeros(0, 0));
        self.full_solution(eff, wheels, &mut qk, &mut qkv);
        let mut fb = std::mem::take(&mut self.work.fallback);
        self.interface_values(&qk, &qkv, with_vehicle, &mut fb.uz, &mut fb.uw);
        let mut result = Err(SolveError::ContactNotConverged {
            iterations: FALLBACK_ITERATIONS as u32,
            residual: f64::INFINITY,
        });
        for k in 1..=FALLBACK_ITERATIONS {
            self.pieces(eff.kz, &fb.uz, &fb.uw);
            let refactored = self.prepare_tail(eff)?;
            if with_wheels {
                if refactored || k == 1 {
                    self.wheel_columns(eff, false);
                }
                self.solve_wheels(eff, with_vehicle, false);
            }
            self.full_solution(eff, wheels, &mut fb.qh, &mut fb.qhv);
            self.interface_values(&fb.qh, &fb.qhv, with_vehicle, &mut fb.uhz, &mut fb.uhw);
            // The Newton step is exact when its displacements keep its own pieces.
            fb.zk.copy_from_slice(&self.work.zk);
            fb.active.copy_from_slice(&self.work.wheel.active);
            self.pieces(eff.kz, &fb.uhz, &fb.uhw);
            let consistent = self.work.zk == fb.zk && self.work.wheel.active == fb.active;
            self.work.zk.copy_from_slice(&fb.zk);
            self.work.wheel.active.copy_from_slice(&fb.active);
            if consistent {
                std::mem::swap(&mut qk, &mut fb.qh);
                std::mem::swap(&mut qkv, &mut fb.qhv);
                std::mem::swap(&mut fb.uz, &mut fb.uhz);
                std::mem::swap(&mut fb.uw, &mut fb.uhw);
                result = Ok(k as u32);
                break;
            }
            let t = self.line_search(eff, wheels, &qk, &qkv, &fb);
            let mut moved = 0.0f64;
            for (a, b) in fb.uz.iter_mut().zip(&fb.uhz) {
                let d = t * (b - *a);
                moved = moved.max(d.abs());
                *a += d;
            }
            for (a, b) in fb.uw.iter_mut().zip(&fb.uhw) {
                let d = t * (b - *a);
                moved = moved.max(d.abs());
                *a += d;
            }
            for (a, b) in qk.iter_mut().zip(&fb.qh) {
                *a += t * (b - *a);
            }
            for i in 0..nv.min(qkv.nrows()) {
                qkv[(i, 0)] += t * (fb.qhv[(i, 0)] - qkv[(i, 0)]);
            }
            if moved < tol {
                result = Ok(k as u32);
                break;
            }
            result = Err(SolveError::ContactNotConverged {
                iterations: k as u32,
                residual: moved,
            });
        }
        // The forces of the law at the final displacements.
        for j in 0..nz {
            let u = fb.uz[j];
            self.work.fz[j] = self.zone_law(eff.kz, j, u);
            self.work.set[j] = match self.rule {
                ZoneRule::Bilateral => true,
                _ => self.work.fz[j] > 0.0,
            };
            self.work.uz[j] = u;
        }
        if with_wheels {
            for w in 0..nw {
                let f = (self.work.wheel.kappa[w] * fb.uw[w] - self.work.wheel.d[w]).max(0.0);
                self.work.wheel.f[w] = f;
                self.work.wheel.active[w] = f > 0.0;
                self.work.wheel.u[w] = fb.uw[w];
            }
        }
        self.work.q_t = qk;
        self.work.q_v = qkv;
        self.work.fallback = fb;
        result
    }

    /// The regularised force law of zone point `j` at displacement `u` ([`FeSystem::robust`]),
    /// `kz` the zone's stiffness per metre.
    pub(super) fn zone_law(&self, kz: f64, j: usize, u: f64) -> f64 {
        let (s, d) = (self.zone.surface[j], self.work.dz[j]);
        let kz = kz * self.zone.weight[j];
        match self.rule {
            ZoneRule::Bilateral => kz * u - d,
            ZoneRule::Off => 0.0,
            ZoneRule::Unilateral => (kz * u - d).min(self.work.zramp[j] * (u - s)).max(0.0),
        }
    }

    /// The pieces of the regularised laws at the displacements `uz`, `uw`: each zone point's
    /// spring and offset (`zk`, `zd`; zero stiffness where it is off), each wheel bearing or not.
    pub(super) fn pieces(&mut self, kz: f64, uz: &[f64], uw: &[f64]) {
        for j in 0..uz.len() {
            let (u, s, d) = (uz[j], self.zone.surface[j], self.work.dz[j]);
            let kz = kz * self.zone.weight[j];
            let (k, off) = match self.rule {
                ZoneRule::Bilateral => (kz, d),
                ZoneRule::Off => (0.0, 0.0),
                ZoneRule::Unilateral => {
                    let kelvin = kz * u - d;
                    let ramp = self.work.zramp[j] * (u - s);
                    if u <= s || kelvin <= 0.0 {
                        (0.0, 0.0)
                    } else if ramp < kelvin {
                        (self.work.zramp[j], self.work.zramp[j] * s)
                    } else {
                        (kz, d)
                    }
                }
            };
            self.work.zk[j] = k;
            self.work.zd[j] = off;
        }
        for w in 0..uw.len() {
            self.work.wheel.active[w] =
                self.work.wheel.kappa[w] * uw[w] - self.work.wheel.d[w] > 0.0;
        }
    }

    /// Zone and wheel interface displacements b_iᵀ q of a whole solution.
    pub(super) fn interface_values(
        &self,
        qt: &[f64],
        qv: &Mat<f64>,
        with_vehicle: bool,
        uz: &mut [f64],
        uw: &mut [f64],
    ) {
        for (j, u) in uz.iter_mut().enumerate() {
            *u = self.zone.value(j, qt);
        }
        let r = Slot::RailW as usize;
        for (w, u) in uw.iter_mut().enumerate() {
            let (e, n) = (self.work.wheel.elem[w], self.work.wheel.shape[w]);
            let (a, b) = (node(qt, e), node(qt, e + 1));
            let rail = n[0] * a[r] + n[1] * a[r + 1] + n[2] * b[r] + n[3] * b[r + 1];
            *u = if let (true, Some(v)) = (with_vehicle, &self.vehicle) {
                vehicle::wheel_value(vehicle::wheel_dofs(v, w), |i| qv[(i, 0)]) - rail
            } else {
                -rail
            };
        }
    }

    /// The step t ∈ [0, 1] from q_k towards the Newton solution q̂ that minimises the energy
    /// Φ along the line: Φ'(t) = c₁ + 2 c₂ t + Σ f_i(u_i + t Δu_i) Δu_i is nondecreasing, with
    /// c₁ = (A q_k − r)ᵀΔq and c₂ = ½ ΔqᵀAΔq for A without the contact springs.
    pub(super) fn line_search(
        &mut self,
        eff: &Effective,
        wheels: Wheels<'_>,
        qk: &[f64],
        qkv: &Mat<f64>,
        fb: &Fallback,
    ) -> f64 {
        let nv = self.nv;
        // Δq and A Δq on the track.
        for ((d, a), b) in self.work.scratch.iter_mut().zip(&fb.qh).zip(qk) {
            *d = a - b;
        }
        self.work.adq.fill(0.0);
        eff.a.mul_add(&self.work.scratch, &mut self.work.adq);
        let mut c1 = 0.0;
        let mut c2 = 0.0;
        for i in 0..self.work.scratch.len() {
            c1 += qk[i] * self.work.adq[i] - self.work.rhs_t[i] * self.work.scratch[i];
            c2 += 0.5 * self.work.scratch[i] * self.work.adq[i];
        }
        if matches!(wheels, Wheels::Vehicle) && nv > 0 {
            let nm = eff.nm.expect("a vehicle takes part in time steps only");
            for i in 0..nv {
                let di = fb.qhv[(i, 0)] - qkv[(i, 0)];
                let mut adv = nm.a0 * self.mv[i] * di;
                for j in 0..nv {
                    let dj = fb.qhv[(j, 0)] - qkv[(j, 0)];
                    adv += (self.kv[(i, j)] + nm.a1 * self.cv[(i, j)]) * dj;
                }
                c1 += qkv[(i, 0)] * adv - self.work.rhs_v[i] * di;
                c2 += 0.5 * di * adv;
            }
        }
        let with_wheels = !matches!(wheels, Wheels::Loads(_));
        let dphi = |t: f64| {
            let mut g = c1 + 2.0 * c2 * t;
            for j in 0..fb.uz.len() {
                let du = fb.uhz[j] - fb.uz[j];
                g += self.zone_law(eff.kz, j, fb.uz[j] + t * du) * du;
            }
            if with_wheels {
                for w in 0..fb.uw.len() {
                    let du = fb.uhw[w] - fb.uw[w];
                    let u = fb.uw[w] + t * du;
                    g += (self.work.wheel.kappa[w] * u - self.work.wheel.d[w]).max(0.0) * du;
                }
            }
            g
        };
        if dphi(1.0) <= 0.0 {
            return 1.0;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if dphi(mid) <= 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }
}
