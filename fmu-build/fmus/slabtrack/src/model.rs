//! The SlabTrack model behind the FMI boundary: the core's [`TrackSim`] with the boundary's
//! own state (time, the current wheel kinematics, the start offsets, the force coupling's
//! forces and compliance), answering the [`Model`] calls in physics terms.

use serde::{Deserialize, Serialize};
use slabtrack::params::interface::DISPLACEMENT_MAX;
use slabtrack::{
    ContactLaw, Discretization, Pattern, RailTheory, Scenario, Spectrum, TrackOutputs, TrackSim,
    TrackState, WheelInput,
};
use slabtrack_fmi_export::wheels::{Coupling, split_compliance};
use slabtrack_fmi_export::{Failure, FmiResult, Model, ModelInfo, Outcome, VariableTable};

use crate::config::{Config, PACKAGED_PROFILE, Variant, scenario_with_rails};
use crate::variables::*;

/// The shortest communication step, s: a thousandth of the shortest internal step
/// (`numerics.dt` ≥ 1e-6 s). Shorter steps resolve nothing the model represents and drive the
/// Newmark coefficient 1/(β h²) toward overflow.
pub const MIN_STEP: f64 = 1e-9;

/// Where the instance is in its life (mirrors the boundary's state, as the model sees it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
enum Phase {
    Configuring,
    Initializing,
    Stepping,
}

/// The track, built for one set of parameters, and its state right after assembly.
struct Built {
    sim: TrackSim,
    scenario: Scenario,
    /// The rail of each wheel the track was assembled for.
    wheel_rails: Vec<usize>,
    pristine: TrackState,
}

/// Everything a rollback needs (the FMU state).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlabTrackState {
    params: Vec<f64>,
    pattern: Pattern,
    discretization: Discretization,
    spectrum: i32,
    contact_law: i32,
    rail_theory: i32,
    phase: Phase,
    time: f64,
    wheels: Vec<[f64; 3]>,
    previous: Option<(f64, Vec<f64>)>,
    equilibrium_for: Option<Vec<[f64; 3]>>,
    iterations: u32,
    track: Option<TrackState>,
    timing: Timing,
    reached: Vec<[f64; 3]>,
    initialization: Initialization,
    static_load: Vec<f64>,
    z_eq: Vec<f64>,
    offsets: Vec<f64>,
    started: bool,
    #[serde(default)]
    forces: Vec<f64>,
    #[serde(default)]
    force_key: Option<Vec<f64>>,
    #[serde(default)]
    compliance: Vec<f64>,
    #[serde(default)]
    warned: Vec<bool>,
    #[serde(default)]
    relative: bool,
    #[serde(default)]
    vx: Vec<f64>,
    #[serde(default)]
    wheel_rails: Vec<usize>,
}

/// The SlabTrack model behind the FMI boundary.
pub struct SlabTrackModel {
    n: usize,
    /// The measured irregularity packaged with the FMU, if any.
    packaged: Option<slabtrack::params::MeasuredProfile>,
    scenario: Scenario,
    built: Option<Built>,
    phase: Phase,
    time: f64,
    wheels: Vec<WheelInput>,
    /// Communication point and wheel x at the start of the previous step (for the secant speed).
    previous: Option<(f64, Vec<f64>)>,
    vx: Vec<f64>,
    equilibrium_for: Option<Vec<WheelInput>>,
    iterations: u32,
    outputs: TrackOutputs,
    /// `outputs.structure` is still the track's to compute ([`TrackSim::deferred_structure`]):
    /// only when an importer reads one of them.
    structure_deferred: bool,
    jac_f: Vec<f64>,
    jac_rail: Vec<f64>,
    /// The wheel inputs and the equilibrium `jac_f` / `jac_rail` hold the static Jacobian of:
    /// a master asks for it column by column, and each column would otherwise solve the whole
    /// n × n sensitivity again (the 32-wheel train's initialization spent 93 % of its time
    /// there).
    static_jacobian_for: Option<(Vec<WheelInput>, Option<Vec<WheelInput>>)>,
    timing: Timing,
    /// Wheel kinematics at the current time (where the last step ended).
    reached: Vec<WheelInput>,
    /// Kinematics at the start of the step (`input.timing = end`).
    start: Vec<WheelInput>,
    initialization: Initialization,
    /// `wheel[k].static_load`, N.
    static_load: Vec<f64>,
    /// The wheel z the static equilibrium under the static loads needs (`static_load`).
    z_eq: Vec<f64>,
    /// δ_k: the contact law sees `wheel[k].z − δ_k` (zero under `coupled`).
    offsets: Vec<f64>,
    /// Whether the first step was taken (the offsets are fixed from then on).
    started: bool,
    /// The wheel kinematics with the offsets taken off, handed to the track.
    shifted: Vec<WheelInput>,
    /// Wheel positions of the static solve.
    xs: Vec<f64>,
    /// Which side owns the contact (fixed when packaged).
    coupling: Coupling,
    /// `wheel[k].F` of the force coupling, N.
    forces: Vec<f64>,
    /// The wheel x and forces the static equilibrium of the force coupling was solved for.
    force_key: Option<Vec<f64>>,
    /// The compliance at the contacts (row-major n × n, m/N) of the last step or the static
    /// equilibrium.
    compliance: Vec<f64>,
    /// Whether a tensile force of each wheel has been reported.
    warned: Vec<bool>,
    /// Whether `wheel[k].rail_z` is measured from the static start (`offsets` then hold each
    /// wheel's running surface there).
    relative: bool,
    /// The packaged rails (the start value of `track.rails`).
    rails: usize,
    /// `wheel[k].rail`: the rail each wheel runs on (two rails; the default order
    /// otherwise, unused).
    wheel_rails: Vec<usize>,
    /// `envelope.file`: where the envelopes along the track are written at terminate (empty:
    /// none are kept).
    envelope_file: String,
}

fn start_wheels(n: usize, rails: usize) -> Vec<WheelInput> {
    (0..n)
        .map(|k| WheelInput {
            x: start_wheel_x(k, n, rails),
            z: default_wheel_z(),
            vz: 0.0,
        })
        .collect()
}

fn wheel_array(w: &[WheelInput]) -> Vec<[f64; 3]> {
    w.iter().map(|w| [w.x, w.z, w.vz]).collect()
}

fn wheel_inputs(a: &[[f64; 3]]) -> Vec<WheelInput> {
    a.iter()
        .map(|w| WheelInput {
            x: w[0],
            z: w[1],
            vz: w[2],
        })
        .collect()
}

fn scenario_values(s: &Scenario) -> Vec<f64> {
    (0..Scenario::specs().len()).map(|i| s.get(i)).collect()
}

impl SlabTrackModel {
    /// The measured profile `irregularity.spectrum = spectrum` runs on: the packaged one for
    /// `file` (refused by an FMU packaged without one), none otherwise.
    fn measured_for(
        &self,
        spectrum: Spectrum,
    ) -> FmiResult<Option<slabtrack::params::MeasuredProfile>> {
        if spectrum != Spectrum::Measured {
            return Ok(None);
        }
        self.packaged.clone().map(Some).ok_or_else(|| {
            Failure::error(
                "irregularity.spectrum = file: this FMU carries no measured profile; package \
                 one with slabtrack fmu build --irregularity FILE.csv",
            )
        })
    }

    /// A step with `input.timing = end`: the wheels move linearly from where the last step
    /// ended to the inputs, which then are the current kinematics.
    fn do_step_to_inputs(&mut self, t: f64, h: f64) -> FmiResult {
        for k in 0..self.n {
            let (from, to) = (self.reached[k], self.wheels[k]);
            self.vx[k] = (to.x - from.x) / h;
            self.start[k] = WheelInput {
                x: from.x,
                z: from.z - self.offsets[k],
                vz: (to.z - from.z) / h,
            };
        }
        let b = self
            .built
            .as_mut()
            .ok_or_else(|| Failure::error("the track is not assembled"))?;
        let info = b
            .sim
            .advance(&self.start, &self.vx, h)
            .map_err(|e| Failure::discard(format!("t = {t}: {e}")))?;
        self.time = t + h;
        self.iterations = info.iterations;
        self.outputs = b.sim.outputs_deferred();
        self.structure_deferred = true;
        self.reached.clone_from(&self.wheels);
        Ok(Outcome::Ok)
    }

    /// A track for `scenario`: the force coupling's on one rail or two, the kinematic
    /// coupling's on one rail only.
    fn new_sim(&self, scenario: &Scenario, wheel_rails: &[usize]) -> FmiResult<TrackSim> {
        Ok(match self.coupling {
            Coupling::Force => TrackSim::new_forces_on(scenario, wheel_rails)?,
            Coupling::Kinematics => {
                // The one-rail FMU declares one rail's wheels and outputs.
                scenario
                    .validate_one_rail()
                    .map_err(slabtrack::ModelError::from)?;
                TrackSim::new(scenario, self.n)?
            }
        })
    }

    fn sim(&self) -> FmiResult<&TrackSim> {
        self.built
            .as_ref()
            .map(|b| &b.sim)
            .ok_or_else(|| Failure::error("the track is not assembled yet"))
    }

    /// Takes the structure outputs the track deferred ([`TrackSim::outputs_deferred`]).
    fn settle_structure(&mut self) {
        if std::mem::take(&mut self.structure_deferred)
            && let Some(b) = self.built.as_mut()
        {
            self.outputs.structure = *b.sim.deferred_structure();
        }
    }

    /// Assembles the track if there is none for the current parameters.
    fn ensure_built(&mut self) -> FmiResult<()> {
        if self
            .built
            .as_ref()
            .is_some_and(|b| b.scenario == self.scenario && b.wheel_rails == self.wheel_rails)
        {
            return Ok(());
        }
        self.scenario.validate()?;
        if self.coupling == Coupling::Force
            && self.scenario.numerics.discretization == Discretization::Modal
        {
            return Err(Failure::error(slabtrack::system::MODAL_FORCES));
        }
        let sim = self.new_sim(&self.scenario, &self.wheel_rails)?;
        let pristine = sim.state();
        self.settle_structure();
        self.built = Some(Built {
            sim,
            scenario: self.scenario.clone(),
            wheel_rails: self.wheel_rails.clone(),
            pristine,
        });
        self.equilibrium_for = None;
        self.static_jacobian_for = None;
        self.force_key = None;
        Ok(())
    }

    /// What the static equilibrium depends on: the wheel inputs under `coupled`, only the
    /// wheel positions under `static_load`.
    fn equilibrium_key(&self) -> Vec<WheelInput> {
        match self.initialization {
            Initialization::Coupled => self.wheels.clone(),
            Initialization::StaticLoad => self
                .wheels
                .iter()
                .map(|w| WheelInput {
                    x: w.x,
                    z: 0.0,
                    vz: 0.0,
                })
                .collect(),
        }
    }

    /// Whether the cached equilibrium is the one for the current inputs (no allocation: the
    /// first step asks).
    fn equilibrium_current(&self) -> bool {
        let Some(e) = &self.equilibrium_for else {
            return false;
        };
        match self.initialization {
            Initialization::Coupled => *e == self.wheels,
            Initialization::StaticLoad => {
                e.len() == self.wheels.len() && e.iter().zip(&self.wheels).all(|(a, b)| a.x == b.x)
            }
        }
    }

    /// Static equilibrium for the current wheel inputs (cached).
    /// Keeps the envelopes along the track when `envelope.file` names a file, and folds the
    /// start state in: at exitInitializationMode, the track assembled and in its static
    /// equilibrium. The modal track keeps none: a warning says so.
    fn keep_envelope(&mut self) -> FmiResult {
        if self.envelope_file.is_empty() {
            return Ok(Outcome::Ok);
        }
        let b = self
            .built
            .as_mut()
            .ok_or_else(|| Failure::error("the track is not assembled"))?;
        if !b.sim.keep_envelope() {
            return Ok(Outcome::Warning(format!(
                "envelope.file = {:?}: only the finite-element track keeps the envelopes \
                 (numerics.discretization = fe); none is written",
                self.envelope_file
            )));
        }
        b.sim.fold_envelope();
        Ok(Outcome::Ok)
    }

    /// `doStep` itself (the envelopes folded after it by the caller).
    fn step(&mut self, t: f64, h: f64) -> FmiResult {
        if self.coupling == Coupling::Force {
            return self.do_force_step(t, h);
        }

        if !self.started {
            self.start_run()?;
        }
        if self.timing == Timing::End {
            return self.do_step_to_inputs(t, h);
        }
        for (k, w) in self.wheels.iter().enumerate() {
            let z_end = w.z + w.vz * h;
            if z_end.abs() > DISPLACEMENT_MAX {
                return Err(Failure::discard(format!(
                    "t = {t}: wheel {} would reach z = {z_end} m by the end of the step \
                     (z = {} m, vz = {} m/s, h = {h} s), beyond the {DISPLACEMENT_MAX} m the \
                     track model represents",
                    k + 1,
                    w.z,
                    w.vz
                )));
            }
        }
        let speed = self.scenario.vehicle.speed;
        match &self.previous {
            Some((tp, xp)) if t > *tp => {
                for ((v, w), x) in self.vx.iter_mut().zip(&self.wheels).zip(xp) {
                    *v = (w.x - x) / (t - tp);
                }
            }
            _ => self.vx.iter_mut().for_each(|v| *v = speed),
        }
        let b = self
            .built
            .as_mut()
            .ok_or_else(|| Failure::error("the track is not assembled"))?;
        for ((s, w), d) in self.shifted.iter_mut().zip(&self.wheels).zip(&self.offsets) {
            *s = WheelInput {
                x: w.x,
                z: w.z - d,
                vz: w.vz,
            };
        }
        let info = b
            .sim
            .advance(&self.shifted, &self.vx, h)
            .map_err(|e| Failure::discard(format!("t = {t}: {e}")))?;
        let previous_x = self.previous.get_or_insert_with(|| (t, Vec::new()));
        previous_x.0 = t;
        previous_x.1.clear();
        previous_x.1.extend(self.wheels.iter().map(|w| w.x));
        for (w, v) in self.wheels.iter_mut().zip(&self.vx) {
            w.x += v * h;
            w.z += w.vz * h;
        }
        self.time = t + h;
        self.iterations = info.iterations;
        self.outputs = b.sim.outputs_deferred();
        self.structure_deferred = true;
        self.reached.clone_from(&self.wheels);
        Ok(Outcome::Ok)
    }

    fn ensure_equilibrium(&mut self) -> FmiResult<()> {
        if self.coupling == Coupling::Force {
            return self.ensure_force_equilibrium();
        }
        self.ensure_built()?;
        if self.equilibrium_current() {
            return Ok(());
        }
        let key = self.equilibrium_key();
        let b = self.built.as_mut().expect("just built");
        b.sim.restore(&b.pristine)?;
        let info = match self.initialization {
            Initialization::Coupled => b.sim.equilibrate(&self.wheels),
            Initialization::StaticLoad => {
                self.xs.clear();
                self.xs.extend(self.wheels.iter().map(|w| w.x));
                b.sim
                    .equilibrate_loads(&self.xs, &self.static_load, &mut self.z_eq)
            }
        }
        .map_err(|e| Failure::error(format!("static equilibrium: {e}")))?;
        self.iterations = info.iterations;
        self.outputs = b.sim.outputs();
        self.structure_deferred = false;
        self.equilibrium_for = Some(key);
        Ok(())
    }

    /// The force coupling's start: the static equilibrium under gravity with wheel k pressing
    /// on the rail at `wheel[k].x` with `wheel[k].F` (cached on both), set moving at
    /// `vehicle.speed`, and its static compliance.
    fn ensure_force_equilibrium(&mut self) -> FmiResult<()> {
        self.ensure_built()?;
        let current = self.force_key.as_ref().is_some_and(|key| {
            key.len() == 2 * self.n
                && key[..self.n]
                    .iter()
                    .zip(&self.wheels)
                    .all(|(x, w)| *x == w.x)
                && key[self.n..] == self.forces[..]
        });
        if current {
            return Ok(());
        }
        let b = self.built.as_mut().expect("just built");
        b.sim.restore(&b.pristine)?;
        self.xs.clear();
        self.xs.extend(self.wheels.iter().map(|w| w.x));
        let info = b
            .sim
            .equilibrate_loads(&self.xs, &self.forces, &mut self.z_eq)
            .map_err(|e| Failure::error(format!("static equilibrium: {e}")))?;
        b.sim
            .compliance(&self.xs, &mut self.compliance)
            .map_err(|e| Failure::error(format!("static compliance: {e}")))?;
        self.iterations = info.iterations;
        self.outputs = b.sim.outputs();
        self.structure_deferred = false;
        let mut key = self.xs.clone();
        key.extend_from_slice(&self.forces);
        self.force_key = Some(key);
        self.reached.clone_from(&self.wheels);
        for k in 0..self.n {
            self.offsets[k] = if self.relative {
                b.sim.surface_under(k, self.xs[k])
            } else {
                0.0
            };
        }
        self.vx.fill(self.scenario.vehicle.speed);
        Ok(())
    }

    /// A step of the force coupling: the track under `wheel[k].F` held over the step, the
    /// wheels moving as the kinematic coupling moves them (`input.timing`). A tensile force is
    /// applied as given and reported once per wheel.
    fn do_force_step(&mut self, t: f64, h: f64) -> FmiResult {
        let speed = self.scenario.vehicle.speed;
        self.xs.clear();
        match self.timing {
            Timing::End => {
                for k in 0..self.n {
                    self.vx[k] = (self.wheels[k].x - self.reached[k].x) / h;
                }
                self.xs.extend(self.reached.iter().map(|w| w.x));
            }
            Timing::Start => {
                match &self.previous {
                    Some((tp, xp)) if t > *tp => {
                        for ((v, w), x) in self.vx.iter_mut().zip(&self.wheels).zip(xp) {
                            *v = (w.x - x) / (t - tp);
                        }
                    }
                    _ => self.vx.iter_mut().for_each(|v| *v = speed),
                }
                self.xs.extend(self.wheels.iter().map(|w| w.x));
            }
        }
        let b = self
            .built
            .as_mut()
            .ok_or_else(|| Failure::error("the track is not assembled"))?;
        let info = b
            .sim
            .advance_forces(&self.xs, &self.vx, &self.forces, h)
            .map_err(|e| Failure::discard(format!("t = {t}: {e}")))?;
        if self.timing == Timing::Start {
            let previous_x = self.previous.get_or_insert_with(|| (t, Vec::new()));
            previous_x.0 = t;
            previous_x.1.clear();
            previous_x.1.extend(self.wheels.iter().map(|w| w.x));
            for (w, v) in self.wheels.iter_mut().zip(&self.vx) {
                w.x += v * h;
            }
        }
        for k in 0..self.n {
            self.xs[k] = self.wheels[k].x;
        }
        b.sim
            .compliance(&self.xs, &mut self.compliance)
            .map_err(|e| Failure::discard(format!("t = {t}: compliance: {e}")))?;
        self.time = t + h;
        self.iterations = info.iterations;
        self.outputs = b.sim.outputs();
        self.structure_deferred = false;
        self.reached.clone_from(&self.wheels);
        let mut outcome = Outcome::Ok;
        for k in 0..self.n {
            if self.forces[k] < 0.0 && !self.warned[k] {
                self.warned[k] = true;
                outcome = Outcome::Warning(format!(
                    "t = {t}: wheel[{}].F = {} N is tensile (the wheel pulls the rail up); \
                     applied as given (reported once per wheel)",
                    k + 1,
                    self.forces[k]
                ));
            }
        }
        Ok(outcome)
    }

    /// The force coupling's directional derivatives: ∂rail_z_i/∂F_j is the compliance (of the
    /// last step: the derivative of the step map; in Initialization Mode the static one), the
    /// rest zero (the outputs are the state's where the last step ended).
    fn force_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> FmiResult {
        if self.phase == Phase::Initializing {
            self.ensure_force_equilibrium()?;
        }
        let n = self.n;
        self.sim()?;
        for (o, u) in out.iter_mut().zip(unknowns) {
            *o = 0.0;
            let Some((i, WheelVar::RailZ)) = decode_wheel(*u) else {
                continue;
            };
            for (kn, sd) in knowns.iter().zip(seed) {
                if let Some((j, WheelVar::F)) = decode_wheel(*kn) {
                    *o += self.compliance[i * n + j] * sd;
                }
            }
        }
        Ok(Outcome::Ok)
    }

    /// A force-coupling value of wheel `k`: the surface outputs where the last step ended
    /// (or where the static equilibrium was solved).
    fn force_wheel_value(&self, k: usize, q: WheelVar) -> f64 {
        let at = self.reached[k].x;
        match q {
            WheelVar::X => self.wheels[k].x,
            WheelVar::F => self.forces[k],
            WheelVar::RailZ => self
                .sim()
                .map_or(f64::NAN, |s| s.surface_under(k, at) - self.offsets[k]),
            WheelVar::RailVz => self
                .sim()
                .map_or(f64::NAN, |s| s.surface_velocity(k, at, self.vx[k])),
            _ => f64::NAN,
        }
    }

    /// Fixes the wheel offsets at the first step. Under `static_load` δ_k = z_k − z_eq,k with
    /// z_k the wheel z the first step starts from (the inputs with `input.timing = start`, the
    /// kinematics at ExitInitializationMode with `end`), so the force at the start is the
    /// static load; the equilibrium is re-solved first if the wheel x changed since it was
    /// solved (with `start`: the track is still static). Under `coupled` the offsets stay 0.
    fn start_run(&mut self) -> FmiResult<()> {
        if self.initialization == Initialization::StaticLoad {
            let from = match self.timing {
                Timing::Start => {
                    self.ensure_equilibrium()?;
                    &self.wheels
                }
                Timing::End => &self.reached,
            };
            for ((d, w), z) in self.offsets.iter_mut().zip(from).zip(&self.z_eq) {
                *d = w.z - z;
            }
        }
        self.started = true;
        Ok(())
    }

    /// Whether `wheel[k].F` is the static load regardless of z (`static_load`, before the
    /// first step).
    fn holds_static_loads(&self) -> bool {
        self.initialization == Initialization::StaticLoad && !self.started
    }

    fn param_index(vr: u32) -> usize {
        (vr - VR_PARAM0) as usize
    }

    fn wheel_value(&self, k: usize, q: WheelVar) -> f64 {
        let w = self.wheels[k];
        match q {
            WheelVar::X => w.x,
            WheelVar::Z => w.z,
            WheelVar::Vz => w.vz,
            WheelVar::F if self.holds_static_loads() => {
                self.sim().map_or(f64::NAN, |_| self.static_load[k])
            }
            WheelVar::F => self.sim().map_or(f64::NAN, |s| {
                s.wheel_contact_force(k, w.x, w.z - self.offsets[k])
            }),
            WheelVar::RailZ if self.holds_static_loads() => self.sim().map_or(f64::NAN, |s| {
                s.loaded_rail_displacement(w.x, self.static_load[k])
            }),
            WheelVar::RailZ => self.sim().map_or(f64::NAN, |s| {
                s.wheel_contact(k, w.x, w.z - self.offsets[k]).1
            }),
            WheelVar::StaticLoad => self.static_load[k],
            WheelVar::RailVz | WheelVar::Rail => f64::NAN,
        }
    }
}

impl Model for SlabTrackModel {
    type Config = Config;
    type State = SlabTrackState;

    fn info() -> ModelInfo {
        let passage = Scenario::default();
        let dt = passage.numerics.dt;
        ModelInfo {
            model_name: Variant::Kinematic.model_name(),
            model_identifier: "SlabTrack",
            description: "CRTS I slab track on a Kelvin subgrade with an uneven settlement (contact / gapped / partial), \
                          exchanging wheel kinematics for wheel-rail forces",
            version: env!("CARGO_PKG_VERSION"),
            // The default passage: the trailing wheel run 10 m past the settlement zone.
            default_experiment: Some((0.0, passage.passage_steps() * dt, dt)),
        }
    }

    fn info_for(config: &Config) -> ModelInfo {
        match config.coupling {
            Coupling::Kinematics => Self::info(),
            Coupling::Force if config.rails == 2 => ModelInfo {
                model_name: Variant::ForceTwoRail.model_name(),
                description: "CRTS I slab track with two rails on a Kelvin subgrade with an uneven settlement (contact / \
                              gapped / partial), taking the wheel-rail forces of a vehicle that owns the contact (wheel k on \
                              the rail wheel[k].rail names, by default the left rail for odd k and the right for even k) and returning the running surface's height, \
                              velocity and compliance under each wheel",
                ..Self::info()
            },
            Coupling::Force => ModelInfo {
                model_name: Variant::Force.model_name(),
                description: "CRTS I slab track on a Kelvin subgrade with an uneven settlement (contact / gapped / partial), \
                              taking the wheel-rail forces of a vehicle that owns the contact and returning the running \
                              surface's height, velocity and compliance under each wheel",
                ..Self::info()
            },
        }
    }

    fn default_config() -> Config {
        Config::with_wheels(4)
    }

    fn parse_config(text: &str) -> FmiResult<Config> {
        Config::parse(text)
    }

    fn config_text(config: &Config) -> String {
        config.text()
    }

    fn variables(config: &Config) -> VariableTable {
        variables(config)
    }

    fn variables_markdown(config: &Config) -> String {
        crate::variables::markdown(config.variant())
    }

    fn resource_files(_: &Config) -> Vec<(String, String)> {
        vec![("scenario.toml".into(), Scenario::default().to_toml_string())]
    }

    fn documentation(config: &Config) -> String {
        crate::documentation::conventions(config)
    }

    fn new(config: Config) -> FmiResult<SlabTrackModel> {
        let n = config.wheels;
        Ok(SlabTrackModel {
            n,
            packaged: config
                .irregularity
                .map(|p| slabtrack::params::MeasuredProfile::from_points(PACKAGED_PROFILE, p))
                .transpose()
                .map_err(Failure::error)?,
            scenario: scenario_with_rails(config.rails),
            built: None,
            phase: Phase::Configuring,
            time: 0.0,
            wheels: start_wheels(n, config.rails),
            previous: None,
            vx: vec![0.0; n],
            equilibrium_for: None,
            iterations: 0,
            outputs: TrackOutputs::default(),
            structure_deferred: false,
            jac_f: vec![0.0; n * n],
            jac_rail: vec![0.0; n * n],
            static_jacobian_for: None,
            timing: Timing::Start,
            reached: start_wheels(n, config.rails),
            start: start_wheels(n, config.rails),
            initialization: Initialization::StaticLoad,
            static_load: vec![Scenario::default().vehicle.static_wheel_load(); n],
            z_eq: vec![0.0; n],
            offsets: vec![0.0; n],
            started: false,
            shifted: start_wheels(n, config.rails),
            xs: Vec::with_capacity(n),
            coupling: config.coupling,
            forces: vec![Scenario::default().vehicle.static_wheel_load(); n],
            force_key: None,
            compliance: vec![0.0; n * n],
            warned: vec![false; n],
            relative: true,
            rails: config.rails,
            wheel_rails: default_rails(n),
            envelope_file: String::new(),
        })
    }

    fn reset(&mut self) -> FmiResult {
        // The assembled track is kept: it is reused if the parameters come back the same.
        self.scenario = scenario_with_rails(self.rails);
        self.phase = Phase::Configuring;
        self.time = 0.0;
        self.wheels = start_wheels(self.n, self.rails);
        self.previous = None;
        self.equilibrium_for = None;
        self.iterations = 0;
        self.timing = Timing::Start;
        self.initialization = Initialization::StaticLoad;
        self.static_load
            .fill(Scenario::default().vehicle.static_wheel_load());
        self.offsets.fill(0.0);
        self.started = false;
        self.forces
            .fill(Scenario::default().vehicle.static_wheel_load());
        self.force_key = None;
        self.warned.fill(false);
        self.relative = true;
        self.wheel_rails = default_rails(self.n);
        self.envelope_file.clear();
        if let Some(b) = self.built.as_mut() {
            b.sim.drop_envelope();
        }
        Ok(Outcome::Ok)
    }

    fn enter_initialization(&mut self, start_time: f64, _stop_time: Option<f64>) -> FmiResult {
        self.time = start_time;
        self.phase = Phase::Initializing;
        Ok(Outcome::Ok)
    }

    fn exit_initialization(&mut self) -> FmiResult {
        self.ensure_equilibrium()?;
        self.phase = Phase::Stepping;
        self.previous = None;
        self.reached.clone_from(&self.wheels);
        if self.coupling == Coupling::Kinematics {
            self.offsets.fill(0.0);
        }
        self.started = false;
        self.keep_envelope()
    }

    fn refresh(&mut self) -> FmiResult {
        if self.phase == Phase::Initializing {
            self.ensure_equilibrium()?;
        }
        Ok(Outcome::Ok)
    }

    fn evaluate_reals(&mut self, vrs: &[u32]) {
        if self.structure_deferred && vrs.iter().any(|vr| (VR_STRUCTURE0..=34).contains(vr)) {
            self.settle_structure();
        }
    }

    fn get_real(&self, vr: u32) -> f64 {
        let o = &self.outputs;
        match vr {
            0 => self.time,
            1 => o.contact_ratio,
            2 => o.support_force,
            3 => o.max_gap,
            4 => o.rail.z,
            5 => o.rail.v,
            6 => o.rail.a,
            7 => o.slab.z,
            8 => o.slab.v,
            9 => o.slab.a,
            10 => o.base.z,
            11 => o.base.v,
            12 => o.base.a,
            14 => o.subgrade_stress_probe,
            15 => o.subgrade_stress_max,
            16 => o.rail_z_max,
            17 => o.slab_z_max,
            18 => o.base_z_max,
            VR_STRUCTURE0..=VR_STRUCTURE_LAST => o.structure[(vr - VR_STRUCTURE0) as usize],
            VR_STRUCTURE_STATIC0..=VR_STRUCTURE_STATIC_LAST => {
                o.structure_static[(vr - VR_STRUCTURE_STATIC0) as usize]
            }
            VR_SLAB_ROLL => o.slab_roll,
            VR_BASE_ROLL => o.base_roll,
            _ if split_compliance(vr).is_some() => {
                let (i, j) = split_compliance(vr).expect("matched");
                self.compliance[i * self.n + j]
            }
            slabtrack_fmi_export::wheels::VR0.. => {
                let (k, q) = decode_wheel(vr).expect("checked by the boundary");
                if self.coupling == Coupling::Force {
                    self.force_wheel_value(k, q)
                } else {
                    self.wheel_value(k, q)
                }
            }
            _ => self.scenario.get(Self::param_index(vr)),
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) -> FmiResult {
        if let Some((k, q)) = decode_wheel(vr) {
            let w = &mut self.wheels[k];
            match q {
                WheelVar::X => w.x = value,
                WheelVar::Z => w.z = value,
                WheelVar::Vz => w.vz = value,
                WheelVar::StaticLoad => {
                    self.static_load[k] = value;
                    self.equilibrium_for = None;
                }
                WheelVar::F if self.coupling == Coupling::Force => self.forces[k] = value,
                WheelVar::F | WheelVar::RailZ | WheelVar::RailVz | WheelVar::Rail => {
                    unreachable!("outputs and integers are rejected by the boundary")
                }
            }
        } else {
            self.scenario.set(Self::param_index(vr), value);
            self.equilibrium_for = None;
        }
        Ok(Outcome::Ok)
    }

    fn get_integer(&self, vr: u32) -> i32 {
        match vr {
            VR_ITERATIONS => self.iterations as i32,
            VR_PATTERN => pattern_number(self.scenario.pattern()),
            VR_TIMING => self.timing as i32,
            VR_INITIALIZATION => self.initialization as i32,
            VR_DISCRETIZATION => discretization_number(self.scenario.numerics.discretization),
            VR_SPECTRUM => spectrum_number(self.scenario.irregularity.spectrum),
            VR_CONTACT_LAW => self.scenario.track.contact_law.position() as i32 + 1,
            VR_RAIL_THEORY => self.scenario.track.rail_theory.position() as i32 + 1,
            VR_RAIL_REFERENCE => {
                if self.relative {
                    1
                } else {
                    2
                }
            }
            slabtrack_fmi_export::wheels::VR0.. => match decode_wheel(vr) {
                Some((k, WheelVar::Rail)) => self.wheel_rails[k] as i32,
                _ => unreachable!("checked by the boundary"),
            },
            _ => self.scenario.get(Self::param_index(vr)) as i32,
        }
    }

    /// In Step Mode the parameters are fixed, so a wheel position off the track is refused
    /// when it is set (before, the static equilibrium refuses it, since the track's length may
    /// still change).
    fn check_real(&self, vr: u32, value: f64) -> FmiResult<()> {
        if self.phase != Phase::Stepping {
            return Ok(());
        }
        if let Some((k, WheelVar::X)) = decode_wheel(vr) {
            let length = self.scenario.track.length();
            if !(0.0..=length).contains(&value) {
                return Err(Failure::error(format!(
                    "wheel[{}].x = {value} m: must be on the track, 0 to {length} m",
                    k + 1
                )));
            }
        }
        Ok(())
    }

    fn min_step() -> f64 {
        MIN_STEP
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> FmiResult {
        if let Some((k, WheelVar::Rail)) = decode_wheel(vr) {
            // In range (0 or 1): checked by the boundary against the variable's min and max.
            self.wheel_rails[k] = value as usize;
            return Ok(Outcome::Ok);
        }
        if vr == VR_PATTERN {
            self.scenario
                .set_pattern(Pattern::ALL[(value - 1) as usize]);
        } else if vr == VR_DISCRETIZATION {
            self.scenario.numerics.discretization = Discretization::ALL[(value - 1) as usize];
        } else if vr == VR_SPECTRUM {
            let spectrum = FMU_SPECTRA[(value - 1) as usize];
            self.scenario.irregularity.measured = self.measured_for(spectrum)?;
            self.scenario.irregularity.spectrum = spectrum;
        } else if vr == VR_RAIL_REFERENCE {
            self.relative = value == 1;
            self.force_key = None;
            return Ok(Outcome::Ok);
        } else if vr == VR_CONTACT_LAW {
            self.scenario.track.contact_law = ContactLaw::ALL[(value - 1) as usize];
        } else if vr == VR_RAIL_THEORY {
            self.scenario.track.rail_theory = RailTheory::ALL[(value - 1) as usize];
        } else if vr == VR_TIMING {
            self.timing = if value == 2 {
                Timing::End
            } else {
                Timing::Start
            };
            return Ok(Outcome::Ok);
        } else if vr == VR_INITIALIZATION {
            self.initialization = if value == 2 {
                Initialization::Coupled
            } else {
                Initialization::StaticLoad
            };
        } else {
            self.scenario.set(Self::param_index(vr), f64::from(value));
        }
        self.equilibrium_for = None;
        Ok(Outcome::Ok)
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn do_step(&mut self, t: f64, h: f64) -> FmiResult {
        let outcome = self.step(t, h)?;
        if !self.envelope_file.is_empty()
            && let Some(b) = self.built.as_mut()
        {
            b.sim.fold_envelope();
        }
        Ok(outcome)
    }

    fn terminate(&mut self) -> FmiResult {
        if self.envelope_file.is_empty() {
            return Ok(Outcome::Ok);
        }
        let Some(e) = self.built.as_ref().and_then(|b| b.sim.envelope()) else {
            return Ok(Outcome::Ok);
        };
        e.write_csv(
            std::path::Path::new(&self.envelope_file),
            &self.scenario.track,
        )
        .map_err(|err| {
            Failure::error(format!("envelope.file = {:?}: {err}", self.envelope_file))
        })?;
        Ok(Outcome::Ok)
    }

    fn get_string(&self, vr: u32) -> FmiResult<String> {
        match vr {
            VR_ENVELOPE_FILE => Ok(self.envelope_file.clone()),
            _ => Err(Failure::error(format!(
                "value reference {vr} is not a String variable"
            ))),
        }
    }

    fn set_string(&mut self, vr: u32, value: &str) -> FmiResult {
        match vr {
            VR_ENVELOPE_FILE if self.phase == Phase::Stepping => Err(Failure::error(
                "envelope.file: a fixed parameter, set before exitInitializationMode",
            )),
            VR_ENVELOPE_FILE => {
                value.clone_into(&mut self.envelope_file);
                Ok(Outcome::Ok)
            }
            _ => Err(Failure::error(format!(
                "value reference {vr} is not a String variable"
            ))),
        }
    }

    fn save(&self) -> FmiResult<SlabTrackState> {
        Ok(SlabTrackState {
            params: scenario_values(&self.scenario),
            pattern: self.scenario.pattern(),
            discretization: self.scenario.numerics.discretization,
            spectrum: spectrum_number(self.scenario.irregularity.spectrum),
            contact_law: self.scenario.track.contact_law.position() as i32 + 1,
            rail_theory: self.scenario.track.rail_theory.position() as i32 + 1,
            phase: self.phase,
            time: self.time,
            wheels: wheel_array(&self.wheels),
            previous: self.previous.clone(),
            equilibrium_for: self.equilibrium_for.as_deref().map(wheel_array),
            iterations: self.iterations,
            track: self.built.as_ref().map(|b| b.sim.state()),
            timing: self.timing,
            reached: wheel_array(&self.reached),
            initialization: self.initialization,
            static_load: self.static_load.clone(),
            z_eq: self.z_eq.clone(),
            offsets: self.offsets.clone(),
            started: self.started,
            forces: self.forces.clone(),
            force_key: self.force_key.clone(),
            compliance: self.compliance.clone(),
            warned: self.warned.clone(),
            relative: self.relative,
            vx: self.vx.clone(),
            wheel_rails: self.wheel_rails.clone(),
        })
    }

    fn restore(&mut self, s: &SlabTrackState) -> FmiResult {
        self.static_jacobian_for = None;
        if s.wheels.len() != self.n
            || s.reached.len() != self.n
            || s.static_load.len() != self.n
            || s.z_eq.len() != self.n
            || s.offsets.len() != self.n
            || s.params.len() != Scenario::specs().len()
            || (self.coupling == Coupling::Force
                && (s.forces.len() != self.n
                    || s.compliance.len() != self.n * self.n
                    || s.warned.len() != self.n))
        {
            return Err(Failure::error(format!(
                "the state is of an FMU with {} wheels and {} parameters, this one has {} and {}",
                s.wheels.len(),
                s.params.len(),
                self.n,
                Scenario::specs().len()
            )));
        }
        let mut scenario = Scenario::default();
        for (i, v) in s.params.iter().enumerate() {
            scenario.set(i, *v);
        }
        scenario.set_pattern(s.pattern);
        scenario.numerics.discretization = s.discretization;
        let index = |v: i32, n: usize| {
            usize::try_from(v - 1)
                .ok()
                .filter(|&i| i < n)
                .ok_or_else(|| Failure::error(format!("the state holds an unknown choice {v}")))
        };
        scenario.irregularity.spectrum = FMU_SPECTRA[index(s.spectrum, FMU_SPECTRA.len())?];
        scenario.irregularity.measured = self.measured_for(scenario.irregularity.spectrum)?;
        scenario.track.contact_law = ContactLaw::ALL[index(s.contact_law, ContactLaw::ALL.len())?];
        scenario.track.rail_theory = RailTheory::ALL[index(s.rail_theory, RailTheory::ALL.len())?];
        // A state saved before the rails were a parameter holds the default order.
        let wheel_rails = if s.wheel_rails.is_empty() {
            default_rails(self.n)
        } else if s.wheel_rails.len() == self.n && s.wheel_rails.iter().all(|&r| r < 2) {
            s.wheel_rails.clone()
        } else {
            return Err(Failure::error(format!(
                "the state holds {} wheel rails {:?}, this FMU has {} wheels on rails 0 or 1",
                s.wheel_rails.len(),
                s.wheel_rails,
                self.n
            )));
        };
        if let Some(track) = &s.track {
            // Assemble first (the only step that can fail), then change nothing else on failure.
            if !self
                .built
                .as_ref()
                .is_some_and(|b| b.scenario == scenario && b.wheel_rails == wheel_rails)
            {
                scenario.validate()?;
                let sim = self.new_sim(&scenario, &wheel_rails)?;
                let pristine = sim.state();
                self.settle_structure();
                self.built = Some(Built {
                    sim,
                    scenario: scenario.clone(),
                    wheel_rails: wheel_rails.clone(),
                    pristine,
                });
            }
            let b = self.built.as_mut().expect("assembled");
            b.sim.restore(track)?;
            self.outputs = b.sim.outputs();
            self.structure_deferred = false;
        }
        self.scenario = scenario;
        self.wheel_rails = wheel_rails;
        self.phase = s.phase;
        self.time = s.time;
        self.wheels = wheel_inputs(&s.wheels);
        self.previous = s.previous.clone();
        self.equilibrium_for = s.equilibrium_for.as_deref().map(wheel_inputs);
        self.iterations = s.iterations;
        self.timing = s.timing;
        self.reached = wheel_inputs(&s.reached);
        self.initialization = s.initialization;
        self.static_load.clone_from(&s.static_load);
        self.z_eq.clone_from(&s.z_eq);
        self.offsets.clone_from(&s.offsets);
        self.started = s.started;
        if self.coupling == Coupling::Force {
            self.forces.clone_from(&s.forces);
            self.force_key.clone_from(&s.force_key);
            self.compliance.clone_from(&s.compliance);
            self.warned.clone_from(&s.warned);
            self.relative = s.relative;
        }
        if s.vx.len() == self.n {
            self.vx.clone_from(&s.vx);
        }
        Ok(Outcome::Ok)
    }

    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> FmiResult {
        if self.coupling == Coupling::Force {
            return self.force_derivative(unknowns, knowns, seed, out);
        }
        let n = self.n;
        let fixed_loads = self.holds_static_loads();
        let sim = self
            .built
            .as_mut()
            .map(|b| &mut b.sim)
            .ok_or_else(|| Failure::error("the track is not assembled yet"))?;
        if fixed_loads {
            // F is the static load and the rail the equilibrium under it: neither responds to z.
            self.static_jacobian_for = None;
            self.jac_f.fill(0.0);
            self.jac_rail.fill(0.0);
        } else if self.phase == Phase::Initializing {
            // The outputs are the static equilibrium for the inputs: F responds through the
            // track's static compliance (computed once per inputs and equilibrium).
            let current = self
                .static_jacobian_for
                .as_ref()
                .is_some_and(|(w, e)| *w == self.wheels && *e == self.equilibrium_for);
            if !current {
                self.static_jacobian_for = None;
                sim.force_jacobian(&self.wheels, &mut self.jac_f, &mut self.jac_rail)
                    .map_err(|e| Failure::error(format!("force Jacobian: {e}")))?;
                self.static_jacobian_for =
                    Some((self.wheels.clone(), self.equilibrium_for.clone()));
            }
        } else {
            // At a communication point the rail is a state: F = κ max(0, z − u_r(x)) responds
            // to z directly (κ the Hertz spring, in series with the rail's element interior
            // under finite elements), the rail's nodes not at all (what the lazily evaluated
            // outputs do).
            self.static_jacobian_for = None;
            self.jac_f.fill(0.0);
            self.jac_rail.fill(0.0);
            for (k, w) in self.wheels.iter().enumerate() {
                let (df, drail) = sim.wheel_tangent(w.x, w.z - self.offsets[k]);
                self.jac_f[k * n + k] = df;
                self.jac_rail[k * n + k] = drail;
            }
        }
        for (o, u) in out.iter_mut().zip(unknowns) {
            *o = 0.0;
            let Some((k, uq)) = decode_wheel(*u) else {
                continue;
            };
            for (kn, s) in knowns.iter().zip(seed) {
                let (m, kq) = decode_wheel(*kn).expect("knowns are wheel inputs");
                let d = match (uq, kq) {
                    (WheelVar::F, WheelVar::Z) => self.jac_f[k * n + m],
                    (WheelVar::RailZ, WheelVar::Z) => self.jac_rail[k * n + m],
                    (WheelVar::F, WheelVar::X) if fixed_loads => 0.0,
                    (WheelVar::F | WheelVar::RailZ, WheelVar::X) if k == m => {
                        // ∂/∂x along the deflected rail, central difference over ±1 mm.
                        let (w, dx) = (self.wheels[k], 1e-3);
                        let f = |x: f64| match uq {
                            WheelVar::F => sim.contact_force(x, w.z - self.offsets[k]),
                            _ => sim.wheel_contact(k, x, w.z - self.offsets[k]).1,
                        };
                        (f(w.x + dx) - f(w.x - dx)) / (2.0 * dx)
                    }
                    _ => 0.0,
                };
                *o += d * s;
            }
        }
        Ok(Outcome::Ok)
    }
}
