//! The track alone, driven by prescribed wheel kinematics: the model inside the SlabTrack FMU.
//!
//! Each wheel presses on the rail through its Hertz spring, R_k = K_H (z_k − u_r(x_k)) while
//! positive. Within an advance of h the wheels move linearly, x(τ) = x + v_x τ and
//! z(τ) = z + v_z τ, and the track takes uniform substeps no longer than Δt, each with the same
//! contact iteration as the monolithic solver. With the same wheel displacements at the end of
//! each step, the rail sees exactly the equations of the coupled solve.
//!
//! In the force coupling ([`TrackSim::advance_forces`]) the vehicle owns the contact: the wheel
//! forces F_k (compression positive) are given and held over the advance, entering each
//! substep's right-hand side as F_k N_r(x_k(τ)) on the rail. The track reports the running
//! surface under each wheel, w_k = N_r(x_k)ᵀ q + c_k F_k + η(x_k) (c_k the rail element's
//! interior compliance there, η the irregularity), its velocity along the wheel's path
//! ẇ_k = N_r(x_k)ᵀ q̇ + v_x ∂w_k/∂x, and its compliance ∂w_i/∂F_j = N_r(x_i)ᵀ A⁻¹ N_r(x_j) + δ_ij c_i
//! (A the Newmark effective matrix of the last internal step, the zone's contact set held;
//! the stiffness K in a static state).
//!
//! With `track.rails = 2` ([`TrackSim::new_forces`]) the force coupling runs on the two-rail
//! track ([`crate::fe::TwoRailTrack`]): wheel k runs on rail [`TrackSim::rail_of`]`(k)`, the
//! left rail (0) for even k and the right rail (1) for odd k (the roll car's order, per
//! wheelset left then right), or on the rails [`TrackSim::new_forces_on`] is given, in any
//! order (a 3-D vehicle that numbers its left wheels first). Its running surface is its rail's deflection with the interior
//! deflection under its force and its rail's irregularity η_r(x) (the vertical profile ± half
//! the cross-level), and the compliance has the cross-rail terms of
//! [`crate::fe::TwoRailTrack::load_compliance`].
//!
//! The wheels as contact springs ([`TrackSim::new`]) on two rails press the two-rail track of
//! the monolithic passage without its vehicle ([`crate::fe::TwoRailSystem::pressed`]): wheel k
//! on rail [`TrackSim::rail_of`]`(k)`, each wheelset's two wheels at one x.

use serde::{Deserialize, Serialize};

use crate::excitation::irregularity::RailSurface;
use crate::fe::{TwoRailState, TwoRailTrack, rails};
use crate::params::{Discretization, Pattern, Scenario};
use crate::state::{Beam, SystemState};
use crate::structure::{self, Envelope, EnvelopeExtremes, StructureFields};
use crate::system::{Point, System};
use crate::{ModelError, SolveError, StepInfo, WheelInput};

/// Displacement, velocity and acceleration at a point.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    /// Displacement, m.
    pub z: f64,
    /// Velocity, m/s.
    pub v: f64,
    /// Acceleration, m/s².
    pub a: f64,
}

/// Zone and probe outputs of the track.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrackOutputs {
    /// Share of the zone's contact points where the base bears on the subgrade.
    pub contact_ratio: f64,
    /// Subgrade reaction inside the zone, N.
    pub support_force: f64,
    /// Largest gap between the base and the settled surface, m.
    pub max_gap: f64,
    /// Rail at the probe.
    pub rail: Probe,
    /// Slab at the probe.
    pub slab: Probe,
    /// Base at the probe.
    pub base: Probe,
    /// Stress at the base–subgrade interface under the probe, Pa (compression positive).
    pub subgrade_stress_probe: f64,
    /// Largest stress at the interface over the zone's contact points, Pa.
    pub subgrade_stress_max: f64,
    /// Largest rail displacement over the zone's contact points, m.
    pub rail_z_max: f64,
    /// Largest slab displacement there, m.
    pub slab_z_max: f64,
    /// Largest base displacement there, m.
    pub base_z_max: f64,
    /// The structure's peaks and the void, the values of [`crate::outputs::STRUCTURE`].
    pub structure: [f64; structure::COLUMNS],
    /// The same of the settled track at rest under gravity alone, before the train arrives
    /// ([`crate::outputs::STRUCTURE_STATIC`]; NaN before the first static equilibrium).
    pub structure_static: [f64; structure::COLUMNS],
    /// The slab's roll angle at the probe, rad, positive with the left side down (two rails;
    /// NaN on one).
    #[serde(default)]
    pub slab_roll: f64,
    /// The base's roll angle at the probe, rad (two rails; NaN on one).
    #[serde(default)]
    pub base_roll: f64,
}

/// Everything a restart of [`TrackSim`] needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackState {
    /// The system's state.
    pub system: SystemState,
    /// Whether the state is a static equilibrium (no step taken since).
    pub is_static: bool,
    /// What the last solve did.
    pub last: StepInfo,
    /// The internal step of the last advance, s (0 before the first).
    #[serde(default)]
    pub substep: f64,
    /// The two-rail track's state (`track.rails = 2`).
    #[serde(default)]
    pub two_rails: Option<TwoRailState>,
    /// The envelopes' least and largest values so far, when they are kept
    /// ([`TrackSim::keep_envelope`]).
    #[serde(default)]
    pub envelope: Option<EnvelopeExtremes>,
}

/// The two-rail track of the force coupling, its rails' running surface, and where the
/// outputs are read.
struct TwoRails {
    track: TwoRailTrack,
    surface: RailSurface,
    probe_x: f64,
    saved: TwoRailState,
    /// The lateral positions y_i of the zone's points across the width, m (left positive).
    across_y: Vec<f64>,
    /// The settlement's variation across the width: s(x, y) = s(x) (1 + ρ y / b), b the
    /// base's width (`settlement.cross_ratio`, `base.width`).
    cross_ratio: f64,
    /// b, m.
    base_width: f64,
    /// a, half the rail spacing, m.
    half_spacing: f64,
    /// The structure's internal forces on both rails.
    structure: StructureFields,
}

/// Says that a two-rail track built for the force coupling is driven by forces.
const TWO_RAILS_FORCES: &str = "this two-rail track is built for the force coupling (the vehicle \
    owns the contact): the wheels as contact springs on two rails are a track of TrackSim::new";

/// The track on its subgrade with `n` wheels whose kinematics are given.
pub struct TrackSim {
    system: System,
    /// Where the outputs are read.
    fields: ZoneFields,
    structure: StructureFields,
    /// The structure at rest under gravity alone (computed with the first static equilibrium:
    /// it depends on the track only), and the scenario it is computed for until then.
    at_rest: Option<[f64; structure::COLUMNS]>,
    rest_scenario: Option<Box<Scenario>>,
    /// The fields of the structure at rest (for the envelope's static state).
    rest_fields: Option<Box<StructureFields>>,
    /// The envelopes along the track ([`TrackSim::keep_envelope`]) and whether their static
    /// state is in.
    envelope: Option<Box<Envelope>>,
    envelope_static: bool,
    /// The wheel positions of the last [`TrackSim::outputs_deferred`], while its structure
    /// outputs are still to be computed (`structure_pending`), and those outputs.
    structure_x: Vec<f64>,
    structure_pending: bool,
    structure_row: [f64; structure::COLUMNS],
    dt: f64,
    is_static: bool,
    last: StepInfo,
    x: Vec<f64>,
    z: Vec<f64>,
    speed: f64,
    /// The internal step of the last advance, s (0 before the first).
    substep: f64,
    /// The state at the start of the current advance, restored when it fails.
    saved: SystemState,
    /// Where the probe outputs are read, m.
    probe_x: f64,
    /// The two-rail track, which then carries the wheels in place of `system`.
    two: Option<Box<TwoRails>>,
}

impl TrackSim {
    /// Assembles the track of `scenario` for `n_wheels` wheels (rest state: all zero).
    ///
    /// With `track.rails = 2` the two-rail track (finite elements only) with the wheels pressed
    /// to their displacements and no vehicle: wheel k on rail [`TrackSim::rail_of`]`(k)`, an
    /// even number of wheels, each pair 2j, 2j + 1 (a wheelset) at one x.
    pub fn new(scenario: &Scenario, n_wheels: usize) -> Result<Self, ModelError> {
        if scenario.track.rails != 2 {
            return Self::new_forces(scenario, n_wheels);
        }
        // The validation refuses the modal track on two rails.
        scenario.validate()?;
        let numerics = scenario.numerics.resolved(&scenario.track);
        if !n_wheels.is_multiple_of(2) {
            return Err(crate::params::ParamError::text(
                "number of wheels",
                &n_wheels.to_string(),
                "must be even with track.rails = 2 (per wheelset a left and a right wheel)",
            )
            .into());
        }
        let system = System::two_rail_pressed(scenario, n_wheels).map_err(|e| {
            crate::params::ParamError::text(
                "numerics.zone_points_across",
                &numerics.zone_points_across.to_string(),
                &format!("{e}"),
            )
        })?;
        Ok(Self::with_system(system, scenario, n_wheels, None))
    }

    /// Assembles the track of `scenario` for `n_wheels` wheels driven by forces
    /// ([`TrackSim::advance_forces`]): with `track.rails = 2` the two-rail track (finite
    /// elements only), wheel k on rail [`TrackSim::rail_of`]`(k)`.
    pub fn new_forces(scenario: &Scenario, n_wheels: usize) -> Result<Self, ModelError> {
        let wheel_rails: Vec<usize> = (0..n_wheels).map(Self::rail_of).collect();
        Self::new_forces_on(scenario, &wheel_rails)
    }

    /// As [`TrackSim::new_forces`] with one wheel per entry of `wheel_rails`, the rail it runs
    /// on when the track has two ([`rails::LEFT`] or [`rails::RIGHT`]; any order, as a 3-D
    /// vehicle numbers its wheels); on one rail the entries are not used.
    pub fn new_forces_on(scenario: &Scenario, wheel_rails: &[usize]) -> Result<Self, ModelError> {
        scenario.validate()?;
        let n_wheels = wheel_rails.len();
        let system = System::new(scenario, false, n_wheels);
        let two = if scenario.track.rails == 2 {
            let numerics = scenario.numerics.resolved(&scenario.track);
            if numerics.discretization != Discretization::Fe {
                return Err(crate::params::ParamError::text(
                    "numerics.discretization",
                    "modal",
                    "must be fe with track.rails = 2 (the two-rail track is built in finite \
                     elements)",
                )
                .into());
            }
            if let Some(k) = wheel_rails.iter().position(|&r| r > rails::RIGHT) {
                return Err(crate::params::ParamError::text(
                    "wheel rail",
                    &wheel_rails[k].to_string(),
                    &format!(
                        "wheel {}: must be 0 (left) or 1 (right) with track.rails = 2",
                        k + 1
                    ),
                )
                .into());
            }
            let track = TwoRailTrack::new(
                &scenario.track,
                &scenario.settlement,
                &numerics,
                wheel_rails,
            )
            .map_err(|e| {
                crate::params::ParamError::text(
                    "numerics.zone_points_across",
                    &numerics.zone_points_across.to_string(),
                    &format!("{e}"),
                )
            })?;
            let saved = track.state();
            let structure = StructureFields::two_rails(&track, scenario);
            Some(Box::new(TwoRails {
                structure,
                across_y: track.across_y(),
                track,
                surface: scenario
                    .irregularity
                    .rail_surface(scenario.track.length(), 2),
                probe_x: scenario.run.probe_x,
                saved,
                cross_ratio: scenario.settlement.cross_ratio,
                base_width: scenario.track.base_width,
                half_spacing: 0.5 * scenario.track.rail_spacing,
            }))
        } else {
            None
        };
        Ok(Self::with_system(system, scenario, n_wheels, two))
    }

    fn with_system(
        system: System,
        scenario: &Scenario,
        n_wheels: usize,
        two: Option<Box<TwoRails>>,
    ) -> Self {
        let system_state = system.state().clone();
        let fields = ZoneFields::new(&system, scenario);
        let structure = StructureFields::new(&system, scenario);
        Self {
            system,
            fields,
            structure,
            at_rest: None,
            rest_scenario: Some(Box::new(scenario.clone())),
            rest_fields: None,
            envelope: None,
            envelope_static: false,
            structure_x: vec![0.0; n_wheels],
            structure_pending: false,
            structure_row: [f64::NAN; structure::COLUMNS],
            dt: scenario.numerics.dt,
            is_static: true,
            last: StepInfo::default(),
            x: vec![0.0; n_wheels],
            z: vec![0.0; n_wheels],
            speed: scenario.vehicle.speed,
            substep: 0.0,
            saved: system_state,
            probe_x: scenario.run.probe_x,
            two,
        }
    }

    /// The rail wheel `k` runs on by default when the track has two: 0 (left) for even k, 1
    /// (right) for odd k ([`TrackSim::new_forces_on`] takes any other order).
    pub fn rail_of(k: usize) -> usize {
        if k.is_multiple_of(2) {
            rails::LEFT
        } else {
            rails::RIGHT
        }
    }

    /// The rail wheel `k` runs on: that of the two-rail track, 0 on one rail.
    pub fn wheel_rail(&self, k: usize) -> usize {
        self.two
            .as_ref()
            .map_or(rails::LEFT, |t| t.track.rail_of(k))
    }

    /// Whether the track has two rails.
    pub fn two_rails(&self) -> bool {
        self.two.is_some() || matches!(self.system, System::TwoRail(_))
    }

    fn one_rail(&self) -> Result<(), SolveError> {
        if self.two.is_some() {
            Err(SolveError::Unsupported(TWO_RAILS_FORCES))
        } else {
            Ok(())
        }
    }

    /// Number of wheels.
    pub fn n_wheels(&self) -> usize {
        self.system.n_wheels()
    }

    /// Time, s.
    pub fn time(&self) -> f64 {
        match &self.two {
            Some(t) => t.track.time(),
            None => self.system.state().time,
        }
    }

    /// Sets the time (at the start of a simulation).
    pub fn set_time(&mut self, time: f64) {
        self.settle_structure();
        self.system.state_mut().time = time;
        if let Some(t) = &mut self.two {
            t.track.symmetric_mut().state.time = time;
            t.track.antisymmetric_mut().state.time = time;
        }
    }

    /// What the last solve did.
    pub fn last_step(&self) -> StepInfo {
        self.last
    }

    fn check(&self, wheels: &[WheelInput]) -> Result<(), SolveError> {
        for w in wheels {
            for (what, value) in [("wheel x", w.x), ("wheel z", w.z), ("wheel vz", w.vz)] {
                if !value.is_finite() {
                    return Err(SolveError::BadInput { what, value });
                }
            }
        }
        for (k, w) in wheels.iter().enumerate() {
            self.on_track(k, w.x)?;
        }
        self.paired(|k| wheels[k].x)
    }

    /// On the two-rail track of the kinematic coupling, each wheelset's right wheel 2j + 1
    /// stands at its left wheel's x.
    fn paired(&self, x: impl Fn(usize) -> f64) -> Result<(), SolveError> {
        if !matches!(self.system, System::TwoRail(_)) {
            return Ok(());
        }
        match (1..self.n_wheels()).step_by(2).find(|&k| x(k) != x(k - 1)) {
            Some(k) => Err(SolveError::BadInput {
                what: "wheel x (a wheelset's right wheel at its left wheel's x on two rails)",
                value: x(k),
            }),
            None => Ok(()),
        }
    }

    /// The track's modes describe it between its supports only: a wheel must stand there.
    fn on_track(&self, k: usize, x: f64) -> Result<(), SolveError> {
        let length = self.system.length();
        if (0.0..=length).contains(&x) {
            Ok(())
        } else {
            Err(SolveError::OffTrack {
                wheel: k + 1,
                x,
                length,
            })
        }
    }

    /// Static equilibrium under gravity with each wheel a Hertz spring pressed to its `z` at its
    /// `x` (a wheel above the rail carries nothing), set in steady motion with the wheels at
    /// `vehicle.speed` ([`System::start_moving`]: the wheels' `vz` is not used, as the
    /// vehicle starts at rest); the time is unchanged.
    pub fn equilibrate(&mut self, wheels: &[WheelInput]) -> Result<StepInfo, SolveError> {
        self.settle_structure();
        assert_eq!(wheels.len(), self.n_wheels(), "one input per wheel");
        self.one_rail()?;
        self.check(wheels)?;
        for (k, w) in wheels.iter().enumerate() {
            self.x[k] = w.x;
            self.z[k] = w.z;
        }
        self.settle_at_rest()?;
        let info = self
            .system
            .start_moving(&self.x, Some(&self.z), self.speed)?;
        self.is_static = true;
        self.last = info;
        Ok(info)
    }

    /// Static equilibrium under gravity with wheel k pressing on the rail at `x[k]` with its
    /// static load `loads[k]` (N, ≥ 0), set in steady motion as [`TrackSim::equilibrate`] does
    /// with each wheel held at the displacement this equilibrium needs, which is written to
    /// `z_eq`: `z_eq[k] = u_r(x[k]) + loads[k] / K_H`, so a wheel at `z_eq[k]` bears exactly its
    /// load. No wheel displacement is given: the result depends on the wheel positions and
    /// loads only. The time is unchanged.
    pub fn equilibrate_loads(
        &mut self,
        x: &[f64],
        loads: &[f64],
        z_eq: &mut [f64],
    ) -> Result<StepInfo, SolveError> {
        self.settle_structure();
        let n = self.n_wheels();
        assert!(
            x.len() == n && loads.len() == n && z_eq.len() == n,
            "one position, load and displacement per wheel"
        );
        if let Some(&value) = x.iter().find(|v| !v.is_finite()) {
            return Err(SolveError::BadInput {
                what: "wheel x",
                value,
            });
        }
        if let Some(&value) = loads.iter().find(|p| !(p.is_finite() && **p >= 0.0)) {
            return Err(SolveError::BadInput {
                what: "wheel static load",
                value,
            });
        }
        for (k, &xk) in x.iter().enumerate() {
            self.on_track(k, xk)?;
        }
        self.paired(|k| x[k])?;
        if let Some(t) = &mut self.two {
            let info = start_moving_two(t, x, loads, self.speed)?;
            let spring = self.system.spring();
            for k in 0..n {
                self.x[k] = x[k];
                self.z[k] = self.surface_under(k, x[k]) + spring.compression(loads[k]);
            }
            z_eq.copy_from_slice(&self.z);
            self.is_static = true;
            self.last = info;
            return Ok(info);
        }
        self.settle_at_rest()?;
        let info = self.system.start_moving_loads(x, loads, self.speed)?;
        let spring = self.system.spring();
        for k in 0..n {
            self.x[k] = x[k];
            self.z[k] =
                self.loaded_rail_displacement(x[k], loads[k]) + spring.compression(loads[k]);
        }
        z_eq.copy_from_slice(&self.z);
        self.is_static = true;
        self.last = info;
        Ok(info)
    }

    /// Advances by `h` from the wheel kinematics at the start of the step, `vx` being each
    /// wheel's longitudinal speed. On an error the state is left as it was.
    pub fn advance(
        &mut self,
        wheels: &[WheelInput],
        vx: &[f64],
        h: f64,
    ) -> Result<StepInfo, SolveError> {
        assert_eq!(wheels.len(), self.n_wheels(), "one input per wheel");
        assert_eq!(vx.len(), self.n_wheels(), "one speed per wheel");
        if !(h > 0.0 && h.is_finite()) {
            return Err(SolveError::BadStep(h));
        }
        self.one_rail()?;
        self.check(wheels)?;
        for &value in vx {
            if !value.is_finite() {
                return Err(SolveError::BadInput {
                    what: "wheel vx",
                    value,
                });
            }
        }
        for (k, (w, v)) in wheels.iter().zip(vx).enumerate() {
            self.on_track(k, w.x + v * h)?;
        }
        let t0 = self.time();
        let substeps = (h / self.dt - 1e-9).ceil().max(1.0) as u32;
        let dt = h / substeps as f64;
        let mut info = StepInfo::default();
        self.save(substeps);
        for i in 1..=substeps {
            let tau = dt * i as f64;
            for (k, w) in wheels.iter().enumerate() {
                self.x[k] = w.x + vx[k] * tau;
                self.z[k] = w.z + w.vz * tau;
            }
            match self.system.step(dt, &self.x, Some(&self.z)) {
                Ok(s) => info.merge(&s),
                Err(e) => {
                    self.roll_back(substeps);
                    return Err(e);
                }
            }
        }
        self.system.state_mut().time = t0 + h;
        self.is_static = false;
        self.substep = dt;
        self.last = info;
        // The deferred structure outputs were the state's before this advance.
        self.structure_pending = false;
        self.structure_row.fill(f64::NAN);
        Ok(info)
    }

    /// Advances by `h` under the wheel–rail forces `forces` (N, compression positive; a
    /// tensile force is applied as given) held over the step, wheel k moving from `x[k]` at
    /// `vx[k]`: the force coupling, in which the wheel's own contact law is the vehicle's. The
    /// track takes uniform substeps no longer than Δt, each a Newmark step with the forces in
    /// its right-hand side and the zone's contact iteration. A force that is not finite is
    /// refused with the wheel's number; on any error the state is left as it was.
    pub fn advance_forces(
        &mut self,
        x: &[f64],
        vx: &[f64],
        forces: &[f64],
        h: f64,
    ) -> Result<StepInfo, SolveError> {
        self.settle_structure();
        let n = self.n_wheels();
        assert!(
            x.len() == n && vx.len() == n && forces.len() == n,
            "one position, speed and force per wheel"
        );
        if !(h > 0.0 && h.is_finite()) {
            return Err(SolveError::BadStep(h));
        }
        for (what, values) in [("wheel x", x), ("wheel vx", vx)] {
            if let Some(&value) = values.iter().find(|v| !v.is_finite()) {
                return Err(SolveError::BadInput { what, value });
            }
        }
        if let Some(k) = forces.iter().position(|f| !f.is_finite()) {
            return Err(SolveError::WheelForce {
                wheel: k + 1,
                value: forces[k],
            });
        }
        for k in 0..n {
            self.on_track(k, x[k])?;
            self.on_track(k, x[k] + vx[k] * h)?;
        }
        let t0 = self.time();
        let substeps = (h / self.dt - 1e-9).ceil().max(1.0) as u32;
        let dt = h / substeps as f64;
        let mut info = StepInfo::default();
        self.save(substeps);
        for i in 1..=substeps {
            let tau = dt * i as f64;
            for k in 0..n {
                self.x[k] = x[k] + vx[k] * tau;
            }
            let step = match &mut self.two {
                Some(t) => t.track.step_loads(dt, &self.x, forces),
                None => self.system.step_loads(dt, &self.x, forces),
            };
            match step {
                Ok(s) => info.merge(&s),
                Err(e) => {
                    self.roll_back(substeps);
                    return Err(e);
                }
            }
        }
        self.set_time(t0 + h);
        self.is_static = false;
        self.substep = dt;
        self.last = info;
        Ok(info)
    }

    /// Keeps the state at the start of an advance of `substeps` internal steps. A step that
    /// fails leaves the system's state as it was (it is written only once the step's solve has
    /// converged), so an advance of one step needs no copy: copying the whole state at every
    /// communication step was a tenth of a co-simulation step's cost.
    fn save(&mut self, substeps: u32) {
        if substeps > 1 {
            match &mut self.two {
                Some(t) => save_two(t),
                None => self.saved.clone_from(self.system.state()),
            }
        }
    }

    /// Returns to the state at the start of a failed advance of `substeps` internal steps
    /// (what [`TrackSim::save`] kept, or the untouched state of a single step), restored
    /// through [`System::restore`] either way.
    fn roll_back(&mut self, substeps: u32) {
        if let Some(t) = &mut self.two {
            if substeps == 1 {
                save_two(t);
            }
            let saved = std::mem::replace(&mut t.saved, t.track.state());
            t.track.restore(&saved);
            t.saved = saved;
            return;
        }
        if substeps == 1 {
            self.saved.clone_from(self.system.state());
        }
        let saved = std::mem::replace(&mut self.saved, self.system.state().clone());
        self.system.restore(&saved);
        self.saved = saved;
    }

    /// Height of the running surface under wheel `k` at `x`, m (positive downward): the rail
    /// there, the deflection of its element interior under the wheel's force of the last solve
    /// (the one held over the last step, or the static load) and the irregularity.
    pub fn surface_under(&self, k: usize, x: f64) -> f64 {
        match &self.two {
            Some(t) => {
                t.track.wheel_rail_displacement(k, x) + t.surface.height(t.track.rail_of(k), x)
            }
            None => self.system.wheel_rail_displacement(k, x),
        }
    }

    /// Vertical velocity of the running surface under wheel `k` moving at `vx` through `x`,
    /// m/s: the rail's velocity there and the convected slope of the surface under the wheel's
    /// force, vx ∂(surface)/∂x, by a central difference over ±1 mm (one-sided at a track end),
    /// so that the surface under a wheel at time t + τ is surface + velocity τ to first order.
    pub fn surface_velocity(&self, k: usize, x: f64, vx: f64) -> f64 {
        const DX: f64 = 1e-3;
        let rail_v = match &self.two {
            Some(t) => {
                let (sym, anti) = (t.track.symmetric(), t.track.antisymmetric());
                let sign = if t.track.rail_of(k) == rails::LEFT {
                    1.0
                } else {
                    -1.0
                };
                sym.beam_value(x, Beam::Rail, &sym.state.v)
                    + sign * anti.beam_value(x, Beam::Rail, &anti.state.v)
            }
            None => {
                let p = self.system.point(x);
                self.system.field_at(&p, Beam::Rail, &self.system.state().v)
            }
        };
        if vx == 0.0 {
            return rail_v;
        }
        let length = self.system.length();
        let (a, b) = ((x - DX).max(0.0), (x + DX).min(length));
        let slope = (self.surface_under(k, b) - self.surface_under(k, a)) / (b - a);
        rail_v + vx * slope
    }

    /// The track's compliance at the wheels at `x` (row-major n × n, m/N): `out[i n + j]` =
    /// ∂surface_i/∂F_j, the running surface under wheel i at the end of an internal step under
    /// the force of wheel j held over it, in the state's zone contact set; after an advance of
    /// one internal step (h ≤ Δt) the derivative of that advance, in a static state the static
    /// compliance ([`crate::fe::FeSystem::load_compliance`]).
    pub fn compliance(&mut self, x: &[f64], out: &mut [f64]) -> Result<(), SolveError> {
        self.settle_structure();
        let dt = (!self.is_static && self.substep > 0.0).then_some(self.substep);
        match &mut self.two {
            Some(t) => t.track.load_compliance(dt, x, out),
            None => self.system.load_compliance(dt, x, out),
        }
    }

    /// Contact force of a wheel at (x, z) on the current rail, N: K_H (z − rail) while
    /// positive, the rail's displacement under the wheel including its own load's.
    pub fn contact_force(&self, x: f64, z: f64) -> f64 {
        self.system.wheel_contact(None, x, z).0
    }

    /// ∂F/∂z (N/m) and ∂rail_z/∂z of a wheel at (x, z) with the track's unknowns held
    /// ([`System::wheel_tangent`]).
    pub fn wheel_tangent(&self, x: f64, z: f64) -> (f64, f64) {
        self.system.wheel_tangent(x, z)
    }

    /// Rail displacement under a wheel at `x` that presses on it with `load`, m: the rail
    /// there plus, with finite elements, the deflection of the rail's element interior under
    /// that load.
    pub fn loaded_rail_displacement(&self, x: f64, load: f64) -> f64 {
        self.system.loaded_rail_displacement(x, load)
    }

    /// Rail displacement at `x`, m.
    pub fn rail_displacement(&self, x: f64) -> f64 {
        self.system.rail_displacement(x)
    }

    /// Contact force of wheel `k` at (x, z), N, and the rail's displacement under it, m, as
    /// [`TrackSim::contact_force`] (quicker when the last step ended at `x`).
    pub fn wheel_contact(&self, k: usize, x: f64, z: f64) -> (f64, f64) {
        self.system.wheel_contact(Some(k), x, z)
    }

    /// Contact force of wheel `k` at (x, z), as [`TrackSim::contact_force`], N.
    pub fn wheel_contact_force(&self, k: usize, x: f64, z: f64) -> f64 {
        self.system.wheel_contact(Some(k), x, z).0
    }

    /// The structure at rest under gravity alone, once ([`StructureFields::at_rest`]: a track
    /// of its own, the system is left as it is).
    fn settle_at_rest(&mut self) -> Result<(), SolveError> {
        if let Some(scenario) = self.rest_scenario.take() {
            let rest = StructureFields::at_rest(&scenario)?;
            self.at_rest = Some(rest.row);
            self.rest_fields = Some(Box::new(rest.fields));
        }
        Ok(())
    }

    /// Keeps the envelopes along the track from now on, as [`crate::Coupled`] does: each
    /// [`TrackSim::fold_envelope`] folds the current state in, and the static state under
    /// gravity alone is taken with the first fold after the static equilibrium. Returns whether
    /// they are kept: the finite-element track on one or two rails has them, the modal track
    /// does not. Allocates (the envelopes): once, before a run.
    pub fn keep_envelope(&mut self) -> bool {
        if self.envelope.is_none() {
            let fields = self.two.as_ref().map_or(&self.structure, |t| &t.structure);
            self.envelope = Envelope::new(fields, &self.system).map(Box::new);
        }
        self.envelope.is_some()
    }

    /// Folds the structure of the current state (the wheels where the last solve put them)
    /// into the envelopes ([`TrackSim::keep_envelope`]; nothing without them). Nothing here
    /// allocates: a communication step's cost is one recovery of the internal forces, shared
    /// with the deferred structure outputs ([`TrackSim::outputs_deferred`]) when they are due.
    pub fn fold_envelope(&mut self) {
        if self.envelope.is_none() {
            return;
        }
        if self.two.is_some() {
            // The force coupling's start does not build the structure at rest: the first fold
            // does (once, before the run).
            if self.settle_at_rest().is_err() {
                self.at_rest = None;
            }
            if self.structure_pending {
                self.settle_structure();
            } else if let Some(t) = self.two.as_deref_mut() {
                let mut row = [f64::NAN; structure::COLUMNS];
                t.structure.update_given(&t.track, &self.x, &mut row);
            }
            let (Some(t), Some(e)) = (self.two.as_deref(), self.envelope.as_deref_mut()) else {
                return;
            };
            if !self.envelope_static
                && let Some(rest) = self.rest_fields.as_deref()
            {
                e.push_static(rest);
                self.envelope_static = true;
            }
            e.push(&t.structure);
            return;
        }
        if self.structure_pending {
            self.settle_structure();
        } else {
            let mut row = [f64::NAN; structure::COLUMNS];
            self.structure.update(&self.system, &self.x, &mut row);
        }
        let Some(e) = self.envelope.as_deref_mut() else {
            return;
        };
        if !self.envelope_static
            && let Some(rest) = self.rest_fields.as_deref()
        {
            e.push_static(rest);
            self.envelope_static = true;
        }
        e.push(&self.structure);
    }

    /// Keeps no envelopes from now on (those taken are dropped).
    pub fn drop_envelope(&mut self) {
        self.envelope = None;
        self.envelope_static = false;
    }

    /// The envelopes over the states folded in, with the static state under gravity alone
    /// (`None` unless kept: [`TrackSim::keep_envelope`]).
    pub fn envelope(&self) -> Option<&Envelope> {
        self.envelope.as_deref()
    }

    /// Zone, probe and structure outputs (the structure's with the wheels where the last
    /// solve put them, and at rest under gravity alone).
    pub fn outputs(&mut self) -> TrackOutputs {
        if self.two.is_some() && self.settle_at_rest().is_err() {
            self.at_rest = None;
        }
        if let Some(t) = self.two.as_deref_mut() {
            let at_rest = self.at_rest.unwrap_or([f64::NAN; structure::COLUMNS]);
            let mut out = two_rail_outputs(t, &self.fields);
            t.structure
                .update_given(&t.track, &self.x, &mut out.structure);
            out.structure_static = at_rest;
            return out;
        }
        // A restored state may precede any static equilibrium of this track; a failure is left
        // to the static equilibrium to report (the outputs are then NaN).
        if self.settle_at_rest().is_err() {
            self.at_rest = None;
        }
        let mut out = self.fields.outputs(&self.system);
        self.structure
            .update(&self.system, &self.x, &mut out.structure);
        out.structure_static = self.at_rest.unwrap_or([f64::NAN; structure::COLUMNS]);
        self.rolls(&mut out);
        out
    }

    /// The slab's and the base's roll at the probe on the two-rail track of the kinematic
    /// coupling (NaN on one rail).
    fn rolls(&self, out: &mut TrackOutputs) {
        (out.slab_roll, out.base_roll) = match &self.system {
            System::TwoRail(t) => (t.slab_roll(self.probe_x), t.base_roll(self.probe_x)),
            _ => (f64::NAN, f64::NAN),
        };
    }

    /// [`TrackSim::outputs`] with the structure's left NaN: [`TrackSim::deferred_structure`]
    /// computes them only if they are asked for (the recovery of the internal forces costs
    /// about as much as a step). They are the values `outputs` gives here: a method that
    /// changes the state computes them first, except an advance, which keeps them when it
    /// fails (it rolls the state back) and drops them when it succeeds (call this again).
    pub fn outputs_deferred(&mut self) -> TrackOutputs {
        if self.settle_at_rest().is_err() {
            self.at_rest = None;
        }
        let mut out = match self.two.as_deref() {
            Some(t) => two_rail_outputs(t, &self.fields),
            None => {
                let mut out = self.fields.outputs(&self.system);
                self.rolls(&mut out);
                out
            }
        };
        out.structure.fill(f64::NAN);
        out.structure_static = self.at_rest.unwrap_or([f64::NAN; structure::COLUMNS]);
        self.structure_x.copy_from_slice(&self.x);
        self.structure_pending = true;
        self.structure_row.fill(f64::NAN);
        out
    }

    /// The structure's outputs of the last [`TrackSim::outputs_deferred`] (NaN after a
    /// successful advance since; nothing allocates).
    pub fn deferred_structure(&mut self) -> &[f64; structure::COLUMNS] {
        self.settle_structure();
        &self.structure_row
    }

    /// Computes the deferred structure outputs before the state changes.
    fn settle_structure(&mut self) {
        if self.structure_pending {
            self.structure_pending = false;
            match self.two.as_deref_mut() {
                Some(t) => {
                    t.structure
                        .update_given(&t.track, &self.structure_x, &mut self.structure_row)
                }
                None => {
                    self.structure
                        .update(&self.system, &self.structure_x, &mut self.structure_row)
                }
            }
        }
    }

    /// ∂F_i/∂z_j and ∂u_r(x_i)/∂z_j (row-major n × n) for wheels at `wheels`: in a static
    /// state through the track's static compliance, after a step for the current state (the
    /// rail is then a state: ∂F/∂z = K_H where the wheel is in contact, ∂u_r/∂z = 0).
    pub fn force_jacobian(
        &mut self,
        wheels: &[WheelInput],
        dfdz: &mut [f64],
        drail_dz: &mut [f64],
    ) -> Result<(), SolveError> {
        self.settle_structure();
        let n = self.n_wheels();
        assert_eq!(wheels.len(), n, "one input per wheel");
        self.one_rail()?;
        let spring = self.system.spring();
        if self.is_static {
            let x: Vec<f64> = wheels.iter().map(|w| w.x).collect();
            self.system.static_rail_sensitivity(&x, drail_dz)?;
        } else {
            drail_dz.fill(0.0);
        }
        for i in 0..n {
            let force = self.contact_force(wheels[i].x, wheels[i].z);
            let contact = force > 0.0;
            // The contact's own tangent: K_H for the linear law.
            let kh = spring.contact_tangent(force);
            for j in 0..n {
                let direct = if i == j { 1.0 } else { 0.0 };
                dfdz[i * n + j] = if contact {
                    kh * (direct - drail_dz[i * n + j])
                } else {
                    0.0
                };
            }
        }
        Ok(())
    }

    /// A copy of the whole state.
    pub fn state(&self) -> TrackState {
        TrackState {
            system: self.system.state().clone(),
            is_static: self.is_static,
            last: self.last,
            substep: self.substep,
            two_rails: self.two.as_ref().map(|t| t.track.state()),
            envelope: self.envelope.as_ref().map(|e| e.extremes()),
        }
    }

    /// Restores a state taken from a track of the same shape.
    pub fn restore(&mut self, state: &TrackState) -> Result<(), ModelError> {
        if let (Some(e), Some(saved)) = (self.envelope.as_deref(), &state.envelope)
            && !e.fits(saved)
        {
            return Err(ModelError::StateShape {
                expected: e.values(),
                found: saved.min.len(),
            });
        }
        self.settle_structure();
        if !self.system.restore(&state.system) {
            return Err(ModelError::StateShape {
                expected: self.system.state().q.len(),
                found: state.system.q.len(),
            });
        }
        let restored = match (self.two.as_deref_mut(), &state.two_rails) {
            (None, None) => true,
            (Some(t), Some(s)) => t.track.restore(s),
            _ => false,
        };
        if !restored {
            return Err(ModelError::StateShape {
                expected: self.two.as_ref().map_or(0, |t| t.saved.bears.len()),
                found: state.two_rails.as_ref().map_or(0, |s| s.bears.len()),
            });
        }
        // The envelopes go back with the state: a step taken after it and undone no longer
        // counts in them (their shape was checked first).
        if let Some(e) = self.envelope.as_deref_mut() {
            e.restore(state.envelope.as_ref());
        }
        self.is_static = state.is_static;
        self.last = state.last;
        self.substep = state.substep;
        Ok(())
    }
}

/// The start of the two-rail track under wheel loads at `speed`: its static equilibrium
/// brought to the state in which it moves with the wheels, as [`System::start`] brings the
/// one-rail track's. Each of the two parts (symmetric and antisymmetric) carries a moving
/// deflection Q(x − v t); from the static solution Q₀ the derivatives by central differences
/// over ±1 mm of static solves (one-sided ones of the same order within 1 mm of a track end)
/// give q̇ = −v ∂Q₀/∂x_w and q̈ = v² ∂²Q₀/∂x_w²; the static solve under the moving frame's
/// further load −M q̈ − C q̇ on each part (the zone's points across the width coupling the
/// two, as in every solve) gives Q₁, and the state is Q₁ with those velocities and
/// accelerations, which satisfy M q̈ + C q̇ + K Q₁ = F but for the zone's dampers. Under
/// symmetric loading the antisymmetric part stays at rest and the symmetric one, the one-rail
/// track, starts as the one-rail track does but for its accelerations, which the one-rail start
/// takes from the equations of motion instead. At `speed = 0` the start is the static
/// equilibrium.
fn start_moving_two(
    t: &mut TwoRails,
    x: &[f64],
    loads: &[f64],
    speed: f64,
) -> Result<StepInfo, SolveError> {
    let info = t.track.equilibrate_loads(x, loads)?;
    if speed == 0.0 {
        return Ok(info);
    }
    const DELTA: f64 = 1e-3;
    let q0 = t.track.state();
    let length = t.track.symmetric().length();
    let first = x.iter().copied().fold(f64::INFINITY, f64::min);
    let last = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let side = if first - DELTA < 0.0 {
        1.0
    } else if last + DELTA > length {
        -1.0
    } else {
        0.0
    };
    let shifted = |t: &mut TwoRails, dx: f64| -> Result<(Vec<f64>, Vec<f64>), SolveError> {
        let xs: Vec<f64> = x.iter().map(|&xi| xi + dx).collect();
        t.track.restore(&q0);
        t.track.equilibrate_loads(&xs, loads)?;
        Ok((
            t.track.symmetric().state.q.clone(),
            t.track.antisymmetric().state.q.clone(),
        ))
    };
    let (n_s, n_a) = (q0.symmetric.q.len(), q0.antisymmetric.q.len());
    let (mut d1s, mut d2s) = (vec![0.0; n_s], vec![0.0; n_s]);
    let (mut d1a, mut d2a) = (vec![0.0; n_a], vec![0.0; n_a]);
    // d1 = −q̇ = v Q', d2 = −q̈ = −v² Q'' (the signs of System::start).
    let derivatives = |q: &[f64], qa: &[f64], qb: &[f64], d1: &mut [f64], d2: &mut [f64]| {
        for i in 0..q.len() {
            if side == 0.0 {
                d1[i] = -speed * (qa[i] - qb[i]) / (2.0 * DELTA);
                d2[i] = -speed * speed * (qa[i] - 2.0 * q[i] + qb[i]) / (DELTA * DELTA);
            } else {
                let h = side * DELTA;
                d1[i] = -speed * (-3.0 * q[i] + 4.0 * qa[i] - qb[i]) / (2.0 * h);
                d2[i] = -speed * speed * (q[i] - 2.0 * qa[i] + qb[i]) / (h * h);
            }
        }
    };
    let (a, b) = if side == 0.0 {
        (DELTA, -DELTA)
    } else {
        (side * DELTA, 2.0 * side * DELTA)
    };
    let (sa, aa) = shifted(t, a)?;
    let (sb, ab) = shifted(t, b)?;
    derivatives(&q0.symmetric.q, &sa, &sb, &mut d1s, &mut d2s);
    derivatives(&q0.antisymmetric.q, &aa, &ab, &mut d1a, &mut d2a);
    t.track.restore(&q0);
    let mut extra_s = vec![0.0; n_s];
    let mut extra_a = vec![0.0; n_a];
    t.track.symmetric().mass_damping(&d2s, &d1s, &mut extra_s);
    t.track
        .antisymmetric()
        .mass_damping(&d2a, &d1a, &mut extra_a);
    t.track.symmetric_mut().extra_load = Some(extra_s);
    t.track.antisymmetric_mut().extra_load = Some(extra_a);
    let corrected = t.track.equilibrate_loads(x, loads);
    t.track.symmetric_mut().extra_load = None;
    t.track.antisymmetric_mut().extra_load = None;
    corrected?;
    let moving = |state: &mut crate::state::SystemState, d1: &[f64], d2: &[f64]| {
        for i in 0..d1.len() {
            state.v[i] = -d1[i];
            state.a[i] = -d2[i];
        }
    };
    moving(&mut t.track.symmetric_mut().state, &d1s, &d2s);
    moving(&mut t.track.antisymmetric_mut().state, &d1a, &d2a);
    Ok(info)
}

/// Keeps the two-rail track's state at the start of an advance (in place: no allocation once
/// the copy has its size).
fn save_two(t: &mut TwoRails) {
    let TwoRailState {
        symmetric,
        antisymmetric,
        bears,
        forces,
    } = &mut t.saved;
    let (sym, anti) = (t.track.symmetric(), t.track.antisymmetric());
    symmetric.clone_from(&sym.state);
    antisymmetric.clone_from(&anti.state);
    t.track.copy_zone(bears, forces);
}

/// The outputs of the two-rail track, read on the whole cross-section.
///
/// * The probe: the left rail, and the slab's and the base's deflection under its fastener row
///   (y = a, a half the rail spacing); the slab's and the base's roll angle there.
/// * The zone's points along (x_j) and across (y_i): the base there is
///   u(x_j, y_i) = u_s(x_j) + (y_i / a) u_a(x_j) (u_s, u_a the symmetric and the antisymmetric
///   part's base under the rail row), the settled surface s(x_j) (1 + ρ y_i / b). The contact
///   ratio is the share of the points that bear, the support force the points' forces over the
///   full width, the largest gap max(s − u) over the points, the base's largest displacement
///   max u over them (the edges included), the rail's and the slab's largest displacement the
///   larger of the two rails' (and of the slab under them) at the x_j.
/// * The interface stress: at a point that bears, the Kelvin law (k_g (u − s) + c_g u̇) / b of
///   the one-rail track per rail (each rail's half of the layer is b wide), which is the
///   point's force of the last solve over the area it stands for (0 where it does not bear);
///   at the probe the same law under the left rail, switched by the pattern inside the zone.
///
/// The structure's assessment ([`crate::outputs::STRUCTURE`]) is of the one-rail track: NaN.
fn two_rail_outputs(t: &TwoRails, fields: &ZoneFields) -> TrackOutputs {
    let tr = &t.track;
    let (sym, anti) = (tr.symmetric(), tr.antisymmetric());
    let x = t.probe_x;
    let probe = |b: Beam| Probe {
        z: tr.deflection(b, rails::LEFT, x),
        v: sym.beam_value(x, b, &sym.state.v) + anti.beam_value(x, b, &anti.state.v),
        a: sym.beam_value(x, b, &sym.state.a) + anti.beam_value(x, b, &anti.state.a),
    };
    let zone = &sym.zone;
    let nz = zone.x.len();
    let across = tr.points_across();
    let a = t.half_spacing;
    let (mut bearing, mut force) = (0usize, 0.0);
    let (mut max_gap, mut stress_max) = (0.0f64, f64::NEG_INFINITY);
    let (mut rail_max, mut slab_max, mut base_max) =
        (f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for j in 0..nz {
        let xj = zone.x[j];
        let (us, ua) = (
            sym.beam_value(xj, Beam::Base, &sym.state.q),
            anti.beam_value(xj, Beam::Base, &anti.state.q),
        );
        let (vs, va) = (
            sym.beam_value(xj, Beam::Base, &sym.state.v),
            anti.beam_value(xj, Beam::Base, &anti.state.v),
        );
        for rail in [rails::LEFT, rails::RIGHT] {
            rail_max = rail_max.max(tr.deflection(Beam::Rail, rail, xj));
            slab_max = slab_max.max(tr.deflection(Beam::Slab, rail, xj));
        }
        for (i, &y) in t.across_y.iter().enumerate() {
            let u = us + y / a * ua;
            let surface = zone.surface[j] * (1.0 + t.cross_ratio * y / t.base_width);
            max_gap = max_gap.max(surface - u);
            base_max = base_max.max(u);
            let bears = tr.zone_bears(j, i);
            bearing += usize::from(bears);
            force += 2.0 * tr.zone_force(j, i);
            let stress = if bears {
                (fields.stiffness * (u - surface) + fields.damping * (vs + y / a * va))
                    / fields.width
            } else {
                0.0
            };
            stress_max = stress_max.max(stress);
        }
    }
    let nan_if_empty = |v: f64| if v.is_finite() { v } else { f64::NAN };
    let base = probe(Beam::Base);
    let scale = 1.0 + t.cross_ratio * a / t.base_width;
    TrackOutputs {
        contact_ratio: if nz > 0 {
            bearing as f64 / (nz * across) as f64
        } else {
            1.0
        },
        support_force: force,
        max_gap,
        rail: probe(Beam::Rail),
        slab: probe(Beam::Slab),
        subgrade_stress_probe: fields.probe_stress(base.z, base.v, scale),
        base,
        subgrade_stress_max: nan_if_empty(stress_max),
        rail_z_max: nan_if_empty(rail_max),
        slab_z_max: nan_if_empty(slab_max),
        base_z_max: nan_if_empty(base_max),
        // The caller recovers the structure.
        structure: [f64::NAN; structure::COLUMNS],
        structure_static: [f64::NAN; structure::COLUMNS],
        slab_roll: tr.slab_roll(x),
        base_roll: tr.base_roll(x),
    }
}

/// Where the track's outputs are read: the probe, the zone's contact points, and what the
/// stress at the base–subgrade interface needs (the Kelvin layer per metre, the base's width,
/// the length of base each zone point stands for, whether the probe is inside the zone).
#[derive(Clone, Debug)]
pub(crate) struct ZoneFields {
    probe: Point,
    zone_points: Vec<Point>,
    zone_u: Vec<f64>,
    stiffness: f64,
    damping: f64,
    width: f64,
    point_length: Vec<f64>,
    pattern: Pattern,
    /// Settled surface under the probe when the probe is inside the zone.
    probe_surface: Option<f64>,
}

impl ZoneFields {
    /// The fields of `system` assembled for `scenario`.
    pub(crate) fn new(system: &System, scenario: &Scenario) -> Self {
        let settlement = &scenario.settlement;
        let px = scenario.run.probe_x;
        Self {
            probe: system.point(px),
            zone_points: system.zone_x().iter().map(|&x| system.point(x)).collect(),
            zone_u: vec![0.0; system.zone_x().len()],
            stiffness: scenario.track.subgrade_stiffness,
            damping: scenario.track.subgrade_damping,
            width: scenario.track.base_width,
            point_length: system.zone_weight().to_vec(),
            pattern: settlement.pattern,
            probe_surface: settlement
                .intervals()
                .iter()
                .any(|&(a, b)| px >= a && px <= b)
                .then(|| settlement.surface(px)),
        }
    }

    /// Stress at the interface under the probe, Pa, compression positive: the Kelvin law
    /// k_g (u_h − s) + c_g u̇_h over the base's width, switched by the pattern inside the zone
    /// (bilateral outside it), the settled surface there `scale` times the settlement's (1 on
    /// one rail; under a rail of two, where the settlement varies across the width).
    fn probe_stress(&self, u: f64, v: f64, scale: f64) -> f64 {
        let Some(s) = self.probe_surface.map(|s| s * scale) else {
            return (self.stiffness * u + self.damping * v) / self.width;
        };
        let f = self.stiffness * (u - s) + self.damping * v;
        let carried = match self.pattern {
            Pattern::Contact => f,
            Pattern::Gapped => 0.0,
            Pattern::Partial if u - s > 0.0 && f > 0.0 => f,
            Pattern::Partial => 0.0,
        };
        carried / self.width
    }

    /// The outputs of the system's state: zone contact ratio, support force and largest gap,
    /// the probes, the interface stress under the probe and its peak over the zone (each
    /// point's force, the one the step applied, over the base it stands for), and the zone's
    /// largest rail, slab and base displacements (NaN without a zone).
    pub(crate) fn outputs(&mut self, system: &System) -> TrackOutputs {
        let s = system.state();
        let nz = self.zone_u.len();
        system.zone_displacements(&mut self.zone_u);
        let surface = system.zone_surface();
        let zone_u = &self.zone_u;
        let max_gap = (0..nz).map(|j| surface[j] - zone_u[j]).fold(0.0, f64::max);
        let active = s.zone_active.iter().filter(|&&a| a).count();
        let probe = |b: Beam| Probe {
            z: system.field_at(&self.probe, b, &s.q),
            v: system.field_at(&self.probe, b, &s.v),
            a: system.field_at(&self.probe, b, &s.a),
        };
        let base = probe(Beam::Base);
        let nan_if_empty = |v: f64| if v.is_finite() { v } else { f64::NAN };
        let stress = match system {
            // The pressure varies across the width: the largest over the points across (a
            // point that does not bear carries nothing).
            System::TwoRail(t) => {
                let t = t.track();
                let across = t.points_across();
                (0..nz)
                    .flat_map(|j| (0..across).map(move |i| (j, i)))
                    .fold(f64::NEG_INFINITY, |m, (j, i)| {
                        m.max(t.zone_force_per_share(j, i) / self.point_length[j])
                    })
            }
            _ => s
                .zone_force
                .iter()
                .zip(&self.point_length)
                .fold(f64::NEG_INFINITY, |m, (&f, &l)| m.max(f / l)),
        } / self.width;
        let peak = |block: Beam| {
            self.zone_points
                .iter()
                .map(|p| system.field_at(p, block, &s.q))
                .fold(f64::NEG_INFINITY, f64::max)
        };
        TrackOutputs {
            contact_ratio: if nz > 0 {
                active as f64 / nz as f64
            } else {
                1.0
            },
            support_force: s.zone_force.iter().sum(),
            max_gap,
            rail: probe(Beam::Rail),
            slab: probe(Beam::Slab),
            subgrade_stress_probe: self.probe_stress(base.z, base.v, 1.0),
            base,
            subgrade_stress_max: nan_if_empty(stress),
            rail_z_max: nan_if_empty(peak(Beam::Rail)),
            slab_z_max: nan_if_empty(peak(Beam::Slab)),
            base_z_max: nan_if_empty(zone_u.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
            structure: [f64::NAN; structure::COLUMNS],
            structure_static: [f64::NAN; structure::COLUMNS],
            slab_roll: f64::NAN,
            base_roll: f64::NAN,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The track under the default vehicle's static wheel loads is the coupled static
    /// equilibrium of the monolithic solver (the vehicle is statically determinate, so its
    /// wheels bear exactly these loads on any rail): the rail displacement under each wheel
    /// agrees with `Coupled::equilibrate` (a different solve: the vehicle's degrees of freedom
    /// in the system, the wheels on Hertz springs) to 1e-9 of itself, round-off of two dense
    /// factorizations. A wheel held at the returned displacement then bears its load to 1e-9.
    #[test]
    fn static_loads_give_the_coupled_static_equilibrium() {
        let s = Scenario::default();
        let mut coupled = crate::Coupled::new(&s).expect("default scenario");
        coupled.equilibrate().expect("coupled start");
        let v = &s.vehicle;
        let x: Vec<f64> = (0..4).map(|k| v.x0 - v.wheel_offset(k)).collect();
        let p = v.static_wheel_load();
        let mut sim = TrackSim::new(&s, 4).expect("default scenario");
        let mut z_eq = [0.0; 4];
        sim.equilibrate_loads(&x, &[p; 4], &mut z_eq)
            .expect("static loads");
        for (k, &xk) in x.iter().enumerate() {
            let reference = coupled.system().rail_displacement(xk);
            let u = sim.rail_displacement(xk);
            assert!(
                (u - reference).abs() < 1e-9 * reference.abs(),
                "wheel {k}: {u} vs {reference}"
            );
            let f = sim.wheel_contact_force(k, xk, z_eq[k]);
            assert!((f / p - 1.0).abs() < 1e-9, "wheel {k}: {f} vs {p}");
        }
        let e = sim
            .equilibrate_loads(&x, &[p, p, -1.0, p], &mut z_eq)
            .unwrap_err();
        assert!(
            matches!(e, SolveError::BadInput { value, .. } if value == -1.0),
            "{e}"
        );
    }

    /// The two-rail track's zone, probe and stress outputs are the one-rail track's under
    /// symmetric loading (the same forces on both rails at the same x, a settlement the same
    /// across): the symmetric part is the one-rail track and the antisymmetric one is unloaded
    /// (docs/model.md, "Two rails"), so every point across the width is where the one-rail
    /// track's zone point is (the support force, of both rails, twice the one rail's). The outputs are read another way on two rails (the zone points
    /// along and across, the Kelvin law at each), so they agree to round-off: 1e-9 of each
    /// output's scale, in the static start and after ten steps of 2e-4 s under forces that
    /// vary, a bogie over the default trough (partial contact: the base lifts off part of it),
    /// both started at rest.
    /// The structure's outputs too, and those of the static state at rest.
    /// Over a one-sided trough (`settlement.cross_ratio = 1`) the largest gap grows (the left
    /// edge's surface is twice as deep), the roll angles are not zero, and every output is
    /// finite, the structure's too.
    #[test]
    fn two_rail_outputs_under_symmetric_loading_are_the_one_rail_outputs() {
        let x = [61.25, 58.75, 43.75, 41.25];
        let p = Scenario::default().vehicle.static_wheel_load();
        // Both start static (the one-rail track would start in its steady moving state).
        let mut one_s = Scenario::default();
        one_s.vehicle.speed = 0.0;
        let mut two_s = one_s.clone();
        two_s.track.rails = 2;
        let mut one = TrackSim::new_forces(&one_s, 4).expect("one rail");
        let mut two = TrackSim::new_forces(&two_s, 8).expect("two rails");
        let x2: Vec<f64> = (0..8).map(|k| x[k / 2]).collect();
        let mut z = [0.0; 8];
        one.equilibrate_loads(&x, &[p; 4], &mut z[..4])
            .expect("one");
        two.equilibrate_loads(&x2, &[p; 8], &mut z).expect("two");
        let fields = |o: &TrackOutputs| {
            [
                o.contact_ratio,
                o.support_force,
                o.max_gap,
                o.rail.z,
                o.slab.z,
                o.base.z,
                o.base.v,
                o.subgrade_stress_probe,
                o.subgrade_stress_max,
                o.rail_z_max,
                o.slab_z_max,
                o.base_z_max,
            ]
        };
        let compare = |a: TrackOutputs, mut b: TrackOutputs, when: &str| {
            // The support force is of both rails.
            b.support_force *= 0.5;
            for (i, (u, v)) in fields(&a).iter().zip(fields(&b)).enumerate() {
                assert!(
                    u.is_finite() && v.is_finite(),
                    "{when}, output {i}: {u} {v}"
                );
                assert!(
                    (u - v).abs() <= 1e-9 * u.abs().max(1e-12),
                    "{when}, output {i}: one rail {u}, two rails {v}"
                );
            }
            assert!(b.slab_roll.abs() < 1e-12 && b.base_roll.abs() < 1e-12);
            assert!(a.max_gap > 0.0 && a.contact_ratio < 1.0, "{when}: {a:?}");
            // The structure's peaks (the full section's slab and base on two rails, their
            // stresses the half track's) and the static state's, to the recovery's round-off.
            for (u, v) in a
                .structure
                .iter()
                .zip(&b.structure)
                .chain(a.structure_static.iter().zip(&b.structure_static))
            {
                assert!(
                    u.is_finite() && (u - v).abs() <= 1e-9 * u.abs().max(1e-12),
                    "{when}, structure: one rail {u}, two rails {v}"
                );
            }
        };
        compare(one.outputs(), two.outputs(), "static start");
        let (h, v) = (2e-4, 80.0);
        let mut xs = x;
        for n in 0..10 {
            let f: Vec<f64> = (0..4)
                .map(|k| p * (1.0 + 0.1 * ((n + k) as f64).sin()))
                .collect();
            let f2: Vec<f64> = (0..8).map(|k| f[k / 2]).collect();
            let x2: Vec<f64> = (0..8).map(|k| xs[k / 2]).collect();
            one.advance_forces(&xs, &[v; 4], &f, h).expect("one");
            two.advance_forces(&x2, &[v; 8], &f2, h).expect("two");
            for xk in &mut xs {
                *xk += v * h;
            }
        }
        let symmetric = two.outputs();
        compare(one.outputs(), symmetric, "after ten steps");
        let mut sided = two_s.clone();
        sided.settlement.cross_ratio = 1.0;
        let mut two = TrackSim::new_forces(&sided, 8).expect("one-sided");
        let x2: Vec<f64> = (0..8).map(|k| x[k / 2]).collect();
        two.equilibrate_loads(&x2, &[p; 8], &mut z)
            .expect("one-sided");
        let o = two.outputs();
        let mut level = TrackSim::new_forces(&two_s, 8).expect("level");
        level
            .equilibrate_loads(&x2, &[p; 8], &mut z)
            .expect("level");
        assert!(o.max_gap > level.outputs().max_gap, "{o:?}");
        assert!(o.slab_roll != 0.0 && o.base_roll != 0.0, "{o:?}");
        assert!(fields(&o).iter().all(|v| v.is_finite()), "{o:?}");
        assert!(
            o.structure
                .iter()
                .chain(&o.structure_static)
                .all(|v| v.is_finite()),
            "{o:?}"
        );
    }

    /// The two-rail track's moving start is the steady state of loads moving at the speed:
    /// constant loads (0.9 and 1.1 of the static wheel load, left and right, so that both parts
    /// move) carried at 80 m/s for 0.01 s (100 steps of 1e-4 s) from it move the running
    /// surface under each wheel less than from the static start. The measure is the largest
    /// |w_k(t) − w_k(0)| over the wheels and the steps, against the static deflection under a
    /// wheel: from the static start the track takes up its moving deflection over the first
    /// steps and rings; from the moving one only the fastener-passage ripple and what the start
    /// leaves out (a quasi-static expansion under the loads held) remain, so the moving start's
    /// must be the smaller (measured 1.6e-5 m against 2.8e-5 m, the static deflection 8.4e-4 m;
    /// a sign or a factor wrong in the start makes it larger than the static start's).
    #[test]
    fn the_two_rail_moving_start_is_steadier_than_the_static_one() {
        let p = Scenario::default().vehicle.static_wheel_load();
        let v = 80.0;
        let x: Vec<f64> = (0..8).map(|k| [22.0, 19.5, 4.5, 2.0][k / 2]).collect();
        let loads: Vec<f64> = (0..8)
            .map(|k| if k % 2 == 0 { 0.9 * p } else { 1.1 * p })
            .collect();
        let drift = |speed: f64| {
            let mut s = Scenario::default();
            s.track.rails = 2;
            s.vehicle.speed = speed;
            let mut sim = TrackSim::new_forces(&s, 8).expect("two rails");
            let mut z = [0.0; 8];
            sim.equilibrate_loads(&x, &loads, &mut z).expect("start");
            let w0: Vec<f64> = (0..8).map(|k| sim.surface_under(k, x[k])).collect();
            let (h, mut xs, mut worst) = (1e-4, x.clone(), 0.0f64);
            for _ in 0..100 {
                sim.advance_forces(&xs, &[v; 8], &loads, h).expect("step");
                for xk in &mut xs {
                    *xk += v * h;
                }
                for k in 0..8 {
                    worst = worst.max((sim.surface_under(k, xs[k]) - w0[k]).abs());
                }
            }
            (worst, w0[0])
        };
        let (moving, w) = drift(v);
        let (fixed, _) = drift(0.0);
        eprintln!(
            "largest |w - w(0)| over 0.01 s: moving start {moving:.3e} m, static start \
             {fixed:.3e} m, static deflection {w:.3e} m"
        );
        assert!(moving < fixed, "{moving} vs {fixed}");
    }

    /// A wheel off the modelled track is refused with its number and the track's extent, at the
    /// start and when a step would carry it past the end; nothing is lost.
    #[test]
    fn wheels_off_the_track_are_refused() {
        let s = Scenario::default();
        let mut sim = TrackSim::new(&s, 1).expect("default scenario");
        let off = [WheelInput {
            x: -0.5,
            z: 1e-3,
            vz: 0.0,
        }];
        let e = sim.equilibrate(&off).unwrap_err().to_string();
        assert!(e.contains("wheel 1 at x = -0.5 m"), "{e}");
        let length = s.track.length();
        let near_end = [WheelInput {
            x: length - 1e-3,
            z: 1e-3,
            vz: 0.0,
        }];
        sim.equilibrate(&near_end).expect("on the track");
        let before = sim.state();
        let e = sim
            .advance(&near_end, &[s.vehicle.speed], s.numerics.dt)
            .unwrap_err();
        assert!(matches!(e, SolveError::OffTrack { wheel: 1, .. }), "{e}");
        assert_eq!(sim.state(), before, "a refused step changes nothing");
    }
}
