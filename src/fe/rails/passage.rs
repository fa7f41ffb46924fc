//! The roll car on the two-rail track, solved together in each Newmark step (the monolithic
//! passage on two rails).
//!
//! The two chains of [`TwoRailTrack`] and the roll car's dense block meet only through the
//! wheels, Hertz springs between a wheel's displacement z_k (a combination of its wheelset's
//! bounce and roll, [`crate::vehicle::wheel_dofs`]) and the running surface of its rail,
//! u_s ± u_a + η_r (rail 0 left for wheel 2j, rail 1 right for 2j + 1). A wheel force f_k loads
//! the symmetric chain with f_k/2 and the antisymmetric one with s_k f_k/2 (s = +1 left, −1
//! right), so the wheels' interface problem is the one-rail track's,
//!
//! ```text
//! (diag(1/κ) + G) f = u₀ − d/κ,   G_ij = ½ (G_s,ij + s_i s_j G_a,ij) + G_v,ij
//! u₀_i = y_s,i · L_s⁻¹ r_s + s_i y_a,i · L_a⁻¹ r_a + y_v,i · L_v⁻¹ r_v
//! ```
//!
//! with G_s, G_a the chains' wheel columns' products (each chain's Schur complement of its own
//! wheel loads) and G_v the vehicle's. A wheelset's two wheels stand at one x, so each chain
//! needs one column per wheelset (loaded with ½ (f_L + f_R) and ½ (f_L − f_R)) and its
//! products once per pair of wheelsets: the chains' work at the wheels is twice the one-rail
//! track's, not four times. This design keeps each chain the one-rail solver it is:
//! its factor, its wheel columns and its zone tail, and adds only a dense interface of twice
//! the one-rail track's wheels; the cross-rail terms ½ (G_s − G_a) join a wheelset's two
//! wheels. (A single factor of the two chains and the vehicle together would couple the
//! chains' node blocks and lose the split that keeps the two-rail track at twice the one-rail
//! cost.) Equal forces on both rails leave the antisymmetric chain at rest and give the
//! symmetric chain, per rail, the one-rail track's loads: the one-rail passage with the
//! vertical car is this passage's symmetric case.
//!
//! The zone's points across the width follow [`TwoRailTrack`]'s rule; where a point bears on
//! one side only, its coupling between the chains enters each chain's zone offsets from the
//! other chain's last iterate, and the passes repeat, each with the joint wheel solve, until
//! neither w nor φ at a zone point changes by more than 1 % of the contact tolerance. The
//! splitting converges: the chains' matrices without the coupling, M, are positive definite and
//! M ± C are both the zone's springs Σ k_i (w ± β_i φ)² added to the rest, so ρ(M⁻¹ C) < 1. The
//! contact iteration is otherwise the one-rail track's (the paper's trial-iterate rule with the
//! wheels' bearing sets); a solve whose trial sets do not settle within the iteration cap is an
//! error ([`SolveError::ContactNotConverged`]): the one-rail track's energy-minimising fallback is
//! not built for two rails.
//!
//! The state ([`SystemState`]) holds the vehicle's unknowns, then the symmetric chain's and the
//! antisymmetric chain's; a zone point along counts as bearing when any point across it bears,
//! and its force is the sum across (per rail).

use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Accum, Mat, MatRef, Par, Side};

use super::super::chain::{B, BlockTridiagonal, Slot, TailDelta, TreeFactor, node_mut};
use super::super::solve::max_change;
use super::super::{Effective, FeSystem, HERTZ_FLOOR, WheelWork};
use super::{TWO_RAIL_FORCES, TwoRailError, TwoRailTrack};
use crate::SolveError;
use crate::StepInfo;
use crate::contact::{CYCLE_FACTOR, WheelSpring};
use crate::excitation::irregularity::RailSurface;
use crate::newmark::{FACTOR_CACHE, Newmark};
use crate::params::{Numerics, Settlement, TrackParams, VehicleParams};
use crate::state::{Beam, SystemState, Wheels};
use crate::track::Track;
use crate::vehicle;

/// Says that a two-rail system without a vehicle takes its wheels' displacements.
const NO_VEHICLE: &str = "the two-rail track without a vehicle presses its wheels to given \
    displacements";

/// The vehicle's effective matrix for one step size: its lower Cholesky factor, L_v⁻¹ e_w and
/// the wheels' vehicle part of G.
struct VehicleFactor {
    dt: f64,
    lv: Mat<f64>,
    yvw: Mat<f64>,
    gvw: Vec<f64>,
}

/// What a solve is: a time step (the damping's history terms in the zone's offsets) or a
/// static one, from no zone contact (`cold`) or the last set, with the vehicle's block or
/// the wheels pressed to given displacements.
#[derive(Clone, Copy)]
struct How {
    dynamic: bool,
    cold: bool,
    with_vehicle: bool,
}

/// The roll car on the two-rail finite-element track, ready to step.
pub struct TwoRailSystem {
    track: TwoRailTrack,
    /// The vehicle; `None` when the wheels are only pressed to given displacements
    /// ([`TwoRailSystem::pressed`]).
    pub vehicle: Option<VehicleParams>,
    /// The rails' running surface (both rails' irregularity).
    surface: RailSurface,
    state: SystemState,
    /// Whether the state was handed out mutably since the chains last agreed with it.
    dirty: bool,
    numerics: Numerics,
    spring: WheelSpring,
    /// The contact stiffness K_H, N/m.
    kh: f64,
    nv: usize,
    nt: usize,
    nw: usize,
    rail: Vec<usize>,
    sign: Vec<f64>,
    mv: Vec<f64>,
    kv: Mat<f64>,
    cv: Mat<f64>,
    gv: Vec<f64>,
    factors: Vec<VehicleFactor>,
    // Workspaces, sized once.
    joint: WheelWork,
    /// Per pair of wheelsets (row-major): the chains' G_s and G_a, and per wheelset the chains'
    /// u₀ (a wheelset's two wheels stand at one x and share their columns).
    gs: Vec<f64>,
    ga: Vec<f64>,
    us: Vec<f64>,
    ua: Vec<f64>,
    wheel_before: Vec<bool>,
    zeros: Vec<f64>,
    wm: Vec<f64>,
    wc: Vec<f64>,
    rv: Mat<f64>,
    qv: Mat<f64>,
    q_old: Vec<f64>,
}

impl TwoRailSystem {
    /// The track `params` (with `track.rails = 2`) on `settlement` under the roll car `vehicle`.
    pub fn new(
        params: &TrackParams,
        settlement: &Settlement,
        vehicle: VehicleParams,
        numerics: &Numerics,
    ) -> Result<Self, TwoRailError> {
        let nw = vehicle.n_wheels();
        Self::build(params, settlement, Some(vehicle), numerics, nw)
    }

    /// The track `params` (with `track.rails = 2`) on `settlement` with `nw` wheels (an even
    /// number) and no vehicle: the wheels are Hertz springs pressed to given displacements,
    /// wheel 2j on the left rail and 2j + 1 on the right, each pair at one x.
    pub fn pressed(
        params: &TrackParams,
        settlement: &Settlement,
        numerics: &Numerics,
        nw: usize,
    ) -> Result<Self, TwoRailError> {
        Self::build(params, settlement, None, numerics, nw)
    }

    fn build(
        params: &TrackParams,
        settlement: &Settlement,
        vehicle: Option<VehicleParams>,
        numerics: &Numerics,
        nw: usize,
    ) -> Result<Self, TwoRailError> {
        let rail: Vec<usize> = (0..nw).map(|k| k % 2).collect();
        let track = TwoRailTrack::new(params, settlement, numerics, &rail)?;
        let nv = vehicle
            .as_ref()
            .map_or(0, |v| vehicle::dof_per_car(v) * v.cars);
        let mut mv = vec![0.0; nv];
        let mut kv = Mat::zeros(nv, nv);
        let mut cv = Mat::zeros(nv, nv);
        let mut gv = vec![0.0; nv];
        if let Some(v) = &vehicle {
            vehicle::assemble(v, 0, &mut mv, kv.as_mut(), cv.as_mut(), &mut gv);
        }
        let nt = track.sym.mesh.nodes() * B;
        let nz = track.sym.zone.x.len();
        let n = nv + 2 * nt;
        let sign = rail
            .iter()
            .map(|&r| if r == 0 { 1.0 } else { -1.0 })
            .collect();
        Ok(Self {
            spring: *track.sym.spring(),
            kh: track.sym.contact_stiffness(),
            track,
            vehicle,
            surface: RailSurface::smooth(),
            state: SystemState::zeroed(n, nz, nw),
            dirty: false,
            numerics: numerics.clone(),
            nv,
            nt,
            nw,
            rail,
            sign,
            mv,
            kv,
            cv,
            gv,
            factors: Vec::new(),
            joint: WheelWork::new(nw),
            gs: vec![0.0; nw * nw / 4],
            ga: vec![0.0; nw * nw / 4],
            us: vec![0.0; nw / 2],
            ua: vec![0.0; nw / 2],
            wheel_before: vec![false; nw],
            zeros: vec![0.0; nw],
            wm: vec![0.0; nv],
            wc: vec![0.0; nv],
            rv: Mat::zeros(nv, 1),
            qv: Mat::zeros(nv, 1),
            q_old: vec![0.0; nv],
        })
    }

    /// The vehicle, on the paths that solve it (the wheels not pressed: checked by
    /// [`TwoRailSystem::wheels_given`]).
    fn car(&self) -> &VehicleParams {
        self.vehicle
            .as_ref()
            .expect("the vehicle's paths run with a vehicle")
    }

    /// Refuses a solve of the vehicle's wheels (`z` not given) without a vehicle.
    fn wheels_given(&self, z: Option<&[f64]>) -> Result<(), SolveError> {
        if z.is_none() && self.vehicle.is_none() {
            Err(SolveError::Unsupported(NO_VEHICLE))
        } else {
            Ok(())
        }
    }

    /// The two-rail track.
    pub fn track(&self) -> &TwoRailTrack {
        &self.track
    }

    /// The rail wheel `w` runs on (0 left, 1 right).
    pub fn rail_of(&self, w: usize) -> usize {
        self.rail[w]
    }

    /// The slab's roll angle at `x`, rad (positive with the left side down).
    pub fn slab_roll(&self, x: f64) -> f64 {
        self.track.slab_roll(x)
    }

    /// The base's roll angle at `x`, rad (positive with the left side down).
    pub fn base_roll(&self, x: f64) -> f64 {
        self.track.base_roll(x)
    }

    /// Rail `rail`'s displacement at `x` interpolated from the nodes, m.
    pub fn rail_displacement_of(&self, rail: usize, x: f64) -> f64 {
        self.track.rail_displacement(rail, x)
    }

    /// The chains' states into the system's state.
    fn pull(&mut self) {
        let (nv, nt) = (self.nv, self.nt);
        let (s, a) = (&self.track.sym.state, &self.track.anti.state);
        let st = &mut self.state;
        st.time = s.time;
        for (dst, (ss, aa)) in [
            (&mut st.q, (&s.q, &a.q)),
            (&mut st.v, (&s.v, &a.v)),
            (&mut st.a, (&s.a, &a.a)),
        ] {
            dst[nv..nv + nt].copy_from_slice(ss);
            dst[nv + nt..].copy_from_slice(aa);
        }
        st.zone_active.copy_from_slice(&s.zone_active);
        st.zone_force.copy_from_slice(&s.zone_force);
    }

    /// The system's state into the chains, when it may have changed.
    fn push(&mut self) {
        if !self.dirty {
            return;
        }
        self.dirty = false;
        let (nv, nt) = (self.nv, self.nt);
        let st = &self.state;
        for chain in [&mut self.track.sym, &mut self.track.anti] {
            chain.work.history_dt = f64::NAN;
        }
        let (s, a) = (&mut self.track.sym.state, &mut self.track.anti.state);
        for (src, (ss, aa)) in [
            (&st.q, (&mut s.q, &mut a.q)),
            (&st.v, (&mut s.v, &mut a.v)),
            (&st.a, (&mut s.a, &mut a.a)),
        ] {
            ss.copy_from_slice(&src[nv..nv + nt]);
            aa.copy_from_slice(&src[nv + nt..]);
        }
        s.time = st.time;
        a.time = st.time;
        s.zone_active.copy_from_slice(&st.zone_active);
        a.zone_active.copy_from_slice(&st.zone_active);
    }

    fn vehicle_factor(&mut self, dt: f64) -> Result<usize, SolveError> {
        if let Some(i) = self.factors.iter().position(|f| f.dt == dt) {
            return Ok(i);
        }
        let (nv, nw) = (self.nv, self.nw);
        let Some(car) = &self.vehicle else {
            if self.factors.len() == FACTOR_CACHE {
                self.factors.remove(0);
            }
            self.factors.push(VehicleFactor {
                dt,
                lv: Mat::zeros(0, 0),
                yvw: Mat::zeros(0, nw),
                gvw: vec![0.0; nw * nw],
            });
            return Ok(self.factors.len() - 1);
        };
        let nm = Newmark::new(dt, self.numerics.beta, self.numerics.gamma);
        let av = nm.effective_dense(self.kv.as_ref(), self.cv.as_ref(), &self.mv);
        let llt = av
            .llt(Side::Lower)
            .map_err(|_| SolveError::NotPositiveDefinite)?;
        let lv = llt.L().to_owned();
        let mut yvw = Mat::zeros(nv, nw);
        for w in 0..nw {
            for (i, c) in vehicle::wheel_terms(vehicle::wheel_dofs(car, w)) {
                yvw[(i, w)] += c;
            }
        }
        solve_lower_triangular_in_place(lv.as_ref(), yvw.as_mut(), Par::Seq);
        let mut gvw = vec![0.0; nw * nw];
        for a in 0..nw {
            for b in 0..nw {
                gvw[a * nw + b] = (0..nv).map(|i| yvw[(i, a)] * yvw[(i, b)]).sum();
            }
        }
        if self.factors.len() == FACTOR_CACHE {
            self.factors.remove(0);
        }
        self.factors.push(VehicleFactor { dt, lv, yvw, gvw });
        Ok(self.factors.len() - 1)
    }

    /// The joint wheel data at `x` from the symmetric chain's location (both chains share the
    /// mesh): series stiffness, the rails' irregularity and the offsets, less the prescribed
    /// displacements `z` when given.
    fn locate_joint(&mut self, x: &[f64], z: Option<&[f64]>) {
        let sym = &self.track.sym;
        let kh = self.kh;
        for p in x.chunks_exact(2) {
            assert_eq!(p[0], p[1], "a wheelset's two wheels stand at one x");
        }
        for (w, &xw) in x.iter().enumerate() {
            let c = sym.work.wheel.interior[w];
            let j = &mut self.joint;
            j.elem[w] = sym.work.wheel.elem[w];
            j.shape[w] = sym.work.wheel.shape[w];
            j.interior[w] = c;
            j.kappa[w] = if self.spring.is_linear() {
                1.0 / (1.0 / kh + c)
            } else {
                self.spring
                    .tangent(self.state.wheel_force[w], c, HERTZ_FLOOR)
            };
            j.eta[w] = self.surface.height(self.rail[w], xw);
            j.e[w] = j.eta[w] - z.map_or(0.0, |z| z[w]);
            j.d[w] = j.kappa[w] * j.e[w];
        }
    }

    /// One Newmark step of `dt` to wheel positions `x` at its end, the wheels on the vehicle
    /// or (with `z`) pressed to the displacements `z`.
    pub fn step(&mut self, dt: f64, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError> {
        self.wheels_given(z)?;
        self.push();
        let vi = self.vehicle_factor(dt)?;
        let vf = self.factors.swap_remove(vi);
        let t = &mut self.track;
        let fs = match t.sym.factor_index(dt) {
            Ok(i) => i,
            Err(e) => {
                self.factors.push(vf);
                return Err(e);
            }
        };
        let mut es = t.sym.factors.swap_remove(fs);
        let fa = match t.anti.factor_index(dt) {
            Ok(i) => i,
            Err(e) => {
                t.sym.factors.push(es);
                self.factors.push(vf);
                return Err(e);
            }
        };
        let mut ea = t.anti.factors.swap_remove(fa);
        let out = self.step_with(&mut es, &mut ea, &vf, x, z);
        self.track.sym.factors.push(es);
        self.track.anti.factors.push(ea);
        self.factors.push(vf);
        out
    }

    fn step_with(
        &mut self,
        es: &mut Effective,
        ea: &mut Effective,
        vf: &VehicleFactor,
        x: &[f64],
        z: Option<&[f64]>,
    ) -> Result<StepInfo, SolveError> {
        let nm = es.nm.expect("a time step has its Newmark constants");
        let zero_loads = std::mem::take(&mut self.zeros);
        self.track.sym.step_begin(es, x, None, Some(&zero_loads));
        self.track.anti.step_begin(ea, x, None, Some(&zero_loads));
        // step_begin took the zeros as given loads: it located the wheels and added nothing;
        // the wheels act through their columns here.
        self.locate_joint(x, z);
        let with_vehicle = z.is_none();
        let nv = self.nv;
        if with_vehicle {
            let s = &self.state;
            for i in 0..nv {
                self.wm[i] = nm.a0 * s.q[i] + nm.a2 * s.v[i] + nm.a3 * s.a[i];
                self.wc[i] = nm.a1 * s.q[i] + nm.a4 * s.v[i] + nm.a5 * s.a[i];
                self.rv[(i, 0)] = self.gv[i] + self.mv[i] * self.wm[i];
            }
            matmul(
                self.rv.as_mut(),
                Accum::Add,
                self.cv.as_ref(),
                MatRef::from_column_major_slice(&self.wc, nv, 1),
                1.0,
                Par::Seq,
            );
            solve_lower_triangular_in_place(vf.lv.as_ref(), self.rv.as_mut(), Par::Seq);
        }
        let cold = self.numerics.warm_start == 0;
        let solved = self.iterate(
            es,
            ea,
            vf,
            How {
                dynamic: true,
                cold,
                with_vehicle,
            },
            &zero_loads,
        );
        let (it, residual) = match solved {
            Ok(r) => r,
            Err(e) => {
                self.zeros = zero_loads;
                return Err(e);
            }
        };
        let zeros = Wheels::Pressed(&zero_loads);
        let s = self.track.sym.step_end(es, zeros, it, residual, false);
        let a = self.track.anti.step_end(ea, zeros, it, residual, false);
        self.zeros = zero_loads;
        self.pull();
        let st = &mut self.state;
        st.wheel_force.copy_from_slice(&self.joint.f);
        st.wheel_active.copy_from_slice(&self.joint.active);
        for i in 0..nv {
            self.q_old[i] = st.q[i];
            st.q[i] = if with_vehicle {
                self.qv[(i, 0)]
            } else {
                st.q[i]
            };
            let a_new = nm.a0 * (st.q[i] - self.q_old[i]) - nm.a2 * st.v[i] - nm.a3 * st.a[i];
            st.v[i] += nm.a6 * st.a[i] + nm.a7 * a_new;
            st.a[i] = a_new;
        }
        Ok(super::both(s, a))
    }

    /// The joint wheel interface of the present columns: u₀ and G of the module docs, each
    /// chain's products once per pair of wheelsets (wheel 2j's column is its wheelset's).
    fn interface(&mut self, vf: &VehicleFactor, with_vehicle: bool) {
        let (sym, anti) = (&self.track.sym, &self.track.anti);
        let (nw, nv) = (self.nw, self.nv);
        let np = nw / 2;
        for p in 0..np {
            let a = 2 * p;
            self.us[p] = sym.work.paths[a].dot(&sym.work.r);
            self.ua[p] = anti.work.paths[a].dot(&anti.work.r);
            for q in 0..=p {
                let b = 2 * q;
                let gs = if sym.work.paths[a].overlaps(&sym.work.paths[b]) {
                    sym.work.paths[a].dot_path(&sym.work.paths[b])
                } else {
                    0.0
                };
                let ga = if anti.work.paths[a].overlaps(&anti.work.paths[b]) {
                    anti.work.paths[a].dot_path(&anti.work.paths[b])
                } else {
                    0.0
                };
                self.gs[p * np + q] = gs;
                self.gs[q * np + p] = gs;
                self.ga[p * np + q] = ga;
                self.ga[q * np + p] = ga;
            }
        }
        let j = &mut self.joint;
        for a in 0..nw {
            let (sa, pa) = (self.sign[a], a / 2);
            let mut u = self.us[pa] + sa * self.ua[pa];
            if with_vehicle {
                u += (0..nv)
                    .map(|i| vf.yvw[(i, a)] * self.rv[(i, 0)])
                    .sum::<f64>();
            }
            j.u0[a] = u;
            for b in 0..=a {
                let k = pa * np + b / 2;
                let mut g = 0.5 * (self.gs[k] + sa * self.sign[b] * self.ga[k]);
                if with_vehicle {
                    g += vf.gvw[a * nw + b];
                }
                j.g[a * nw + b] = g;
                j.g[b * nw + a] = g;
            }
        }
    }

    /// The wheel forces of the present interface under the contact law, and each chain's
    /// share of them on its wheelset's column: ½ (f_L + f_R) and ½ (f_L − f_R).
    fn wheel_law(&mut self) -> Result<(), SolveError> {
        if self.spring.is_linear() {
            self.joint.forces(true);
        } else {
            self.joint.law(&self.spring, &self.state.wheel_force)?;
        }
        for p in 0..self.nw / 2 {
            let (fl, fr) = (self.joint.f[2 * p], self.joint.f[2 * p + 1]);
            self.track.sym.work.wheel.f[2 * p] = 0.5 * (fl + fr);
            self.track.sym.work.wheel.f[2 * p + 1] = 0.0;
            self.track.anti.work.wheel.f[2 * p] = 0.5 * (fl - fr);
            self.track.anti.work.wheel.f[2 * p + 1] = 0.0;
        }
        Ok(())
    }

    /// The contact iteration of one solve of both chains and the wheels (the one-rail track's
    /// `FeSystem::iterate` with [`TwoRailTrack`]'s points across): each chain's right-hand side
    /// forward-substituted up to its tail, the joint wheels located, the vehicle's `rv` when
    /// `with_vehicle`. On return each chain holds its solution in place, its zone forces and
    /// bearing set, the wheels their forces and bearing set, `qv` the vehicle's solution.
    fn iterate(
        &mut self,
        es: &mut Effective,
        ea: &mut Effective,
        vf: &VehicleFactor,
        how: How,
        zero_loads: &[f64],
    ) -> Result<(u32, f64), SolveError> {
        let How {
            dynamic,
            cold,
            with_vehicle,
        } = how;
        let t = &mut self.track;
        let nz = t.sym.zone.x.len();
        t.first_trial_set(cold);
        self.joint.active.copy_from_slice(&self.state.wheel_active);
        t.zone_offsets(dynamic);
        for j in 0..nz {
            t.w_prev[j] = t.sym.zone.value(j, &t.sym.state.q[t.sym.nv..]);
        }
        let tol = self.numerics.tolerance;
        let cap = self.numerics.max_iterations;
        t.passes = 0;
        let mut residual = 0.0;
        let mut columns_done = false;
        let mut it = 0;
        let mut settled = false;
        while it < cap {
            it += 1;
            let t = &mut self.track;
            t.trial_springs(es.kz);
            let coupled = t.sum_springs();
            let mut passes = 0;
            loop {
                passes += 1;
                let t = &mut self.track;
                t.sym_coupling_offsets();
                for j in 0..nz {
                    t.anti.work.zd[j] = t.anti_offset[j] - t.coupling[j] * t.w_prev[j];
                }
                let rs = t.sym.prepare_tail(es)?;
                let ra = t.anti.prepare_tail(ea)?;
                if !columns_done || rs {
                    t.sym.wheel_columns_every(es, columns_done, 2);
                }
                if !columns_done || ra {
                    t.anti.wheel_columns_every(ea, columns_done, 2);
                }
                columns_done = true;
                self.interface(vf, with_vehicle);
                self.wheel_law()?;
                let t = &mut self.track;
                t.sym.tail_displacements(es, true);
                t.anti.tail_displacements(ea, true);
                let change = t.pass_change();
                if TwoRailTrack::pass_done(coupled, passes, change, tol, it)? {
                    break;
                }
            }
            let t = &mut self.track;
            t.passes += passes;
            t.next_trial_set(es.kz);
            let jw = &self.joint;
            if it > 1 {
                residual = t.zone_change().max(max_change(&jw.u, &jw.u_prev));
            }
            let same = t.new_active == t.edge_active;
            let cycling =
                it > 2 && t.new_active == t.before_active && jw.active == self.wheel_before;
            if same || (it > 1 && residual < tol) || (cycling && residual < CYCLE_FACTOR * tol) {
                settled = true;
                break;
            }
            if cycling {
                break;
            }
            t.advance_trial_set();
            self.wheel_before.copy_from_slice(&self.joint.active);
            self.joint.u_prev.copy_from_slice(&self.joint.u);
        }
        if !settled {
            return Err(SolveError::ContactNotConverged {
                iterations: it as u32,
                residual,
            });
        }
        let zeros = Wheels::Pressed(zero_loads);
        let t = &mut self.track;
        t.sym.solution_in_place(es, zeros);
        t.anti.solution_in_place(ea, zeros);
        if with_vehicle {
            self.qv.copy_from(&self.rv);
            for w in 0..self.nw {
                let f = self.joint.f[w];
                for i in 0..self.nv {
                    self.qv[(i, 0)] -= f * vf.yvw[(i, w)];
                }
            }
            solve_upper_triangular_in_place(vf.lv.transpose(), self.qv.as_mut(), Par::Seq);
        }
        t.zone_forces();
        Ok((it as u32, residual))
    }

    /// The static equilibrium with the wheels pressed by their springs to `z` (no vehicle
    /// motion): the joint static solve.
    fn equilibrate_pressed(&mut self, x: &[f64], z: &[f64]) -> Result<StepInfo, SolveError> {
        let t = &mut self.track;
        let mut es = match t.sym.statics.take() {
            Some(e) => e,
            None => t.sym.effective(None)?,
        };
        let mut ea = match t.anti.statics.take() {
            Some(e) => e,
            None => match t.anti.effective(None) {
                Ok(e) => e,
                Err(e) => {
                    t.sym.statics = Some(es);
                    return Err(e);
                }
            },
        };
        let out = self.pressed_with(&mut es, &mut ea, x, z);
        self.track.sym.statics = Some(es);
        self.track.anti.statics = Some(ea);
        out
    }

    fn pressed_with(
        &mut self,
        es: &mut Effective,
        ea: &mut Effective,
        x: &[f64],
        z: &[f64],
    ) -> Result<StepInfo, SolveError> {
        let zero_loads = std::mem::take(&mut self.zeros);
        let out = self.pressed_solve(es, ea, x, z, &zero_loads);
        self.zeros = zero_loads;
        out
    }

    fn pressed_solve(
        &mut self,
        es: &mut Effective,
        ea: &mut Effective,
        x: &[f64],
        z: &[f64],
        zero_loads: &[f64],
    ) -> Result<StepInfo, SolveError> {
        let zeros = Wheels::Pressed(zero_loads);
        for (chain, eff) in [
            (&mut self.track.sym, &mut *es),
            (&mut self.track.anti, &mut *ea),
        ] {
            chain.locate_wheels(x);
            chain.statics_begin(eff, zeros);
        }
        self.locate_joint(x, Some(z));
        self.state.wheel_active.fill(true);
        let none = VehicleFactor {
            dt: f64::NAN,
            lv: Mat::zeros(0, 0),
            yvw: Mat::zeros(0, self.nw),
            gvw: Vec::new(),
        };
        let (it, residual) = self.iterate(
            es,
            ea,
            &none,
            How {
                dynamic: false,
                cold: true,
                with_vehicle: false,
            },
            zero_loads,
        )?;
        let s = self
            .track
            .sym
            .statics_end(x, zeros, false, it, residual, false)?;
        let a = self
            .track
            .anti
            .statics_end(x, zeros, false, it, residual, false)?;
        self.pull();
        self.state.wheel_force.copy_from_slice(&self.joint.f);
        self.state.wheel_active.copy_from_slice(&self.joint.active);
        let nv = self.nv;
        self.state.v[..nv].fill(0.0);
        self.state.a[..nv].fill(0.0);
        Ok(super::both(s, a))
    }

    /// The static equilibrium under gravity with the vehicle's statically determinate wheel
    /// loads on the rails, the vehicle seated on them.
    fn equilibrate_vehicle(&mut self, x: &[f64]) -> Result<StepInfo, SolveError> {
        let p = vec![self.car().static_wheel_load(); self.nw];
        let info = self.track.equilibrate_loads(x, &p)?;
        self.pull();
        self.state.wheel_force.copy_from_slice(&p);
        for (a, &pw) in self.state.wheel_active.iter_mut().zip(&p) {
            *a = pw > 0.0;
        }
        self.seat(x, &p)?;
        Ok(info)
    }

    /// The vehicle standing on its wheels with load `p` each on the track of the state (as the
    /// one-rail track seats its vehicle): each wheel at its rail's running surface plus the
    /// contact's compression, the bodies in static equilibrium on their suspensions.
    fn seat(&mut self, x: &[f64], p: &[f64]) -> Result<(), SolveError> {
        let nv = self.nv;
        let sym = &self.track.sym;
        let mut fixed = vec![f64::NAN; nv];
        for (w, &xw) in x.iter().enumerate() {
            let c = sym.interior_compliance(xw);
            let rail = self.track.rail_displacement(self.rail[w], xw)
                + c * p[w]
                + self.surface.height(self.rail[w], xw);
            let target = rail + self.spring.compression(p[w]);
            match vehicle::wheel_dofs(self.car(), w) {
                [(d, _), (_, 0.0)] => fixed[d] = target,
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
        let st = &mut self.state;
        st.q[..nv].copy_from_slice(&fixed);
        for (a, &i) in free.iter().enumerate() {
            st.q[i] = sol[(a, 0)];
        }
        st.v[..nv].fill(0.0);
        st.a[..nv].fill(0.0);
        Ok(())
    }

    /// The accelerations the equations of motion give in the state: each chain's
    /// a = M⁻¹ (g − K q − C q̇ + its share of the wheel forces − its zone forces), the vehicle's
    /// from its suspensions and the wheel forces.
    fn acceleration(&mut self, x: &[f64], z: Option<&[f64]>) -> Result<(), SolveError> {
        self.wheels_given(z)?;
        self.push();
        let (nv, nt, nw) = (self.nv, self.nt, self.nw);
        // The wheel forces of the state's displacements.
        let mut wheel_f = vec![0.0; nw];
        self.track.sym.locate_wheels(x);
        for (w, &xw) in x.iter().enumerate() {
            let zw = match z {
                Some(z) => z[w],
                None => {
                    vehicle::wheel_value(vehicle::wheel_dofs(self.car(), w), |i| self.state.q[i])
                }
            };
            let c = self.track.sym.work.wheel.interior[w];
            let u = self.track.rail_displacement(self.rail[w], xw)
                + self.surface.height(self.rail[w], xw);
            wheel_f[w] = if self.spring.is_linear() {
                let kappa = 1.0 / (1.0 / self.kh + c);
                (kappa * (zw - u)).max(0.0)
            } else {
                self.spring.force(zw - u, c)
            };
        }
        // The zone points' forces of the state, per chain.
        let t = &self.track;
        let n = t.beta.len();
        let nz = t.sym.zone.x.len();
        let (kg, cg) = (t.sym.layers.subgrade_k, t.sym.layers.subgrade_c);
        let (qs, qa) = (&t.sym.state.q, &t.anti.state.q);
        let (vs, va) = (&t.sym.state.v, &t.anti.state.v);
        let mut zf = vec![(0.0, 0.0); nz];
        for (j, zf) in zf.iter_mut().enumerate() {
            let (w, phi) = (t.sym.zone.value(j, qs), t.anti.zone.value(j, qa));
            let (wd, phid) = (t.sym.zone.value(j, vs), t.anti.zone.value(j, va));
            for i in 0..n {
                let k = j * n + i;
                if t.edge_active[k] {
                    let u = w + t.beta[i] * phi;
                    let ud = wd + t.beta[i] * phid;
                    let f = t.omega[i]
                        * t.sym.zone.weight[j]
                        * (kg * (u - t.edge_surface[k]) + cg * ud);
                    zf.0 += f;
                    zf.1 += t.beta[i] * f;
                }
            }
        }
        let sign = &self.sign;
        for (c, chain) in [&mut self.track.sym, &mut self.track.anti]
            .into_iter()
            .enumerate()
        {
            chain.work.history_dt = f64::NAN;
            if chain.mass_factor.is_none() {
                let nodes = chain.mesh.nodes();
                let mut f = TreeFactor::new(nodes, 0, 0);
                f.factor(&chain.m, &TailDelta::zeros(0, 0))?;
                chain.mass_factor = Some(f);
            }
            let mut r = vec![0.0; nt];
            let neg_q: Vec<f64> = chain.state.q.iter().map(|v| -v).collect();
            let neg_v: Vec<f64> = chain.state.v.iter().map(|v| -v).collect();
            BlockTridiagonal::set_pair(&chain.gravity, &chain.k, &neg_q, &chain.c, &neg_v, &mut r);
            chain.locate_wheels(x);
            for (w, &f) in wheel_f.iter().enumerate() {
                let share = if c == 0 { 0.5 * f } else { 0.5 * sign[w] * f };
                let (e, nsh) = (chain.work.wheel.elem[w], chain.work.wheel.shape[w]);
                let s = Slot::RailW as usize;
                node_mut(&mut r, e)[s] += share * nsh[0];
                node_mut(&mut r, e)[s + 1] += share * nsh[1];
                node_mut(&mut r, e + 1)[s] += share * nsh[2];
                node_mut(&mut r, e + 1)[s + 1] += share * nsh[3];
            }
            for (j, &(fs, fa)) in zf.iter().enumerate() {
                let f = if c == 0 { fs } else { fa };
                if f != 0.0 {
                    chain.zone.add(j, -f, &mut r);
                }
            }
            chain
                .mass_factor
                .as_ref()
                .expect("factored above")
                .solve(&mut r);
            chain.state.a.copy_from_slice(&r);
        }
        self.pull();
        if nv > 0 && z.is_none() {
            let q = MatRef::from_column_major_slice(&self.state.q[..nv], nv, 1);
            let v = MatRef::from_column_major_slice(&self.state.v[..nv], nv, 1);
            let mut rv = Mat::from_fn(nv, 1, |i, _| self.gv[i]);
            matmul(rv.as_mut(), Accum::Add, self.kv.as_ref(), q, -1.0, Par::Seq);
            matmul(rv.as_mut(), Accum::Add, self.cv.as_ref(), v, -1.0, Par::Seq);
            for (w, &f) in wheel_f.iter().enumerate() {
                for (i, c) in vehicle::wheel_terms(vehicle::wheel_dofs(self.car(), w)) {
                    rv[(i, 0)] -= f * c;
                }
            }
            for i in 0..nv {
                self.state.a[i] = rv[(i, 0)] / self.mv[i];
            }
        }
        Ok(())
    }
}

impl Track for TwoRailSystem {
    fn surface(&self) -> &RailSurface {
        &self.surface
    }

    fn surface_mut(&mut self) -> &mut RailSurface {
        &mut self.surface
    }

    fn state(&self) -> &SystemState {
        &self.state
    }

    fn state_mut(&mut self) -> &mut SystemState {
        self.dirty = true;
        &mut self.state
    }

    fn n_wheels(&self) -> usize {
        self.nw
    }

    fn n_unknowns(&self) -> usize {
        self.nv + 2 * self.nt
    }

    fn vehicle_unknowns(&self) -> usize {
        self.nv
    }

    fn contact_stiffness(&self) -> f64 {
        self.kh
    }

    fn length(&self) -> f64 {
        self.track.sym.length()
    }

    fn zone_x(&self) -> &[f64] {
        &self.track.sym.zone.x
    }

    fn zone_weight(&self) -> &[f64] {
        &self.track.sym.zone.weight
    }

    fn zone_surface(&self) -> &[f64] {
        &self.track.sym.zone.surface
    }

    fn equilibrate(&mut self, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError> {
        self.wheels_given(z)?;
        self.push();
        match z {
            Some(z) => self.equilibrate_pressed(x, z),
            None => self.equilibrate_vehicle(x),
        }
    }

    fn equilibrate_loads(&mut self, x: &[f64], loads: &[f64]) -> Result<StepInfo, SolveError> {
        self.push();
        let info = self.track.equilibrate_loads(x, loads)?;
        self.pull();
        self.state.wheel_force.copy_from_slice(loads);
        Ok(info)
    }

    fn set_extra_load(&mut self, extra: Option<Vec<f64>>) {
        let (nv, nt) = (self.nv, self.nt);
        let (s, a) = match &extra {
            Some(e) => (Some(e[nv..nv + nt].to_vec()), Some(e[nv + nt..].to_vec())),
            None => (None, None),
        };
        self.track.sym.extra_load = s;
        self.track.anti.extra_load = a;
    }

    fn mass_damping(&self, a: &[f64], v: &[f64], out: &mut [f64]) {
        let (nv, nt) = (self.nv, self.nt);
        for i in 0..nv {
            out[i] = self.mv[i] * a[i] + (0..nv).map(|j| self.cv[(i, j)] * v[j]).sum::<f64>();
        }
        let (os, oa) = out[nv..].split_at_mut(nt);
        self.track
            .sym
            .mass_damping(&a[nv..nv + nt], &v[nv..nv + nt], os);
        self.track
            .anti
            .mass_damping(&a[nv + nt..], &v[nv + nt..], oa);
    }

    fn consistent_acceleration(&mut self, x: &[f64], z: Option<&[f64]>) -> Result<(), SolveError> {
        self.acceleration(x, z)
    }

    fn step(&mut self, dt: f64, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError> {
        TwoRailSystem::step(self, dt, x, z)
    }

    fn prepare(&mut self, dt: f64) -> Result<(), SolveError> {
        self.vehicle_factor(dt)?;
        self.track.sym.factor_index(dt)?;
        self.track.anti.factor_index(dt).map(|_| ())
    }

    fn static_rail_sensitivity(&mut self, _x: &[f64], _out: &mut [f64]) -> Result<(), SolveError> {
        Err(SolveError::Unsupported(TWO_RAIL_FORCES))
    }

    fn restore(&mut self, state: &SystemState) -> bool {
        if !self.state.same_shape(state) {
            return false;
        }
        self.state.clone_from(state);
        self.surface.start_at(state.lead_in);
        self.dirty = true;
        self.push();
        true
    }

    /// The track's centreline: the mean of the two rails.
    fn rail_displacement(&self, x: f64) -> f64 {
        self.track.sym.rail_displacement(x)
    }

    fn wheel_rail_displacement(&self, w: usize, x: f64) -> f64 {
        let c = self.track.sym.interior_compliance(x);
        self.track.rail_displacement(self.rail[w], x)
            + c * self.state.wheel_force[w]
            + self.surface.height(self.rail[w], x)
    }

    fn wheel_tangent(&self, _x: f64, _z: f64) -> (f64, f64) {
        (f64::NAN, f64::NAN)
    }

    fn spring(&self) -> WheelSpring {
        self.spring
    }

    /// On the track's centreline with the vertical profile.
    fn loaded_rail_displacement(&self, x: f64, load: f64) -> f64 {
        let c = self.track.sym.interior_compliance(x);
        self.track.sym.rail_displacement(x) + c * load + self.surface.vertical(x)
    }

    fn wheel_contact(&self, wheel: Option<usize>, x: f64, z: f64) -> (f64, f64) {
        let rail = wheel.map_or(0, |w| self.rail[w]);
        let c = self.track.sym.interior_compliance(x);
        let u = self.track.rail_displacement(rail, x) + self.surface.height(rail, x);
        let f = self.spring.force(z - u, c);
        (f, u + c * f)
    }

    /// The base on the track's centreline.
    fn zone_displacements(&self, out: &mut [f64]) {
        self.track.sym.zone_displacements(out);
    }
}

impl TwoRailSystem {
    /// Value of a beam's field on the track's centreline at `p` from the system's vector `v`.
    pub fn centre_field(&self, p: &super::super::FePoint, block: Beam, v: &[f64]) -> f64 {
        self.track.sym.field_at(p, block, &v[self.nv..])
    }

    /// Where `x` sits in the mesh.
    pub fn point(&self, x: f64) -> super::super::FePoint {
        self.track.sym.point(x)
    }

    /// The symmetric chain (the track's centreline).
    pub fn symmetric(&self) -> &FeSystem {
        &self.track.sym
    }
}
