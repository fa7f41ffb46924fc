//! The RailVehicle model behind the FMI boundary: the core's [`VehicleSim`] with the
//! boundary's own state (the forces or the rail it is given, the seating, the start check),
//! answering the [`Model`] calls in physics terms.

use serde::{Deserialize, Serialize};
use slabtrack::contact::WheelSpring;
use slabtrack::{
    ContactLaw, RailMotion, Scenario, VehicleModel, VehicleOutputs, VehicleSim, VehicleState,
};
use slabtrack_fmi_export::wheels::Coupling;
use slabtrack_fmi_export::{Failure, FmiResult, Model, ModelInfo, Outcome, VariableTable};

use crate::config::{Config, Variant};
use crate::variables::*;

/// The shortest communication step, s: a thousandth of the shortest internal step
/// (`numerics.dt` ≥ 1e-6 s). Shorter steps resolve nothing the vehicle represents and drive the
/// Newmark coefficient 1/(β h²) of its effective matrix toward overflow (at 1e-300 s it was no
/// longer positive definite).
pub const MIN_STEP: f64 = 1e-9;

/// Relative difference between a wheel's force at the first step and its static load above
/// which the start is reported as out of static equilibrium. SlabTrack's `static_load` start
/// gives the load to round-off and `slabtrack cosim`'s coupled start to 1.1e-14; a master's
/// interface tolerance of 1e-8 on a 1 mm displacement nominal allows 1e-11 m through
/// K_H = 1.2e9 N/m, 1.6e-7 of the load. Above 1e-6 the start is off by more than any
/// converged initialization.
const START_MISMATCH: f64 = 1e-6;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
enum Phase {
    Configuring,
    Initializing,
    Stepping,
}

/// Everything a rollback needs (the FMU state).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RailVehicleState {
    params: Vec<f64>,
    phase: Phase,
    start_time: f64,
    forces: Vec<f64>,
    rail_z: Vec<f64>,
    seated_on: Option<Vec<f64>>,
    vehicle: Option<VehicleState>,
    initialization: Initialization,
    contact_law: i32,
    started: bool,
    #[serde(default)]
    rail_vz: Vec<f64>,
    #[serde(default)]
    rail_from: Vec<f64>,
    #[serde(default = "start_timing")]
    timing: Timing,
}

fn start_timing() -> Timing {
    Timing::Start
}

/// The RailVehicle model behind the FMI boundary.
pub struct RailVehicleModel {
    config: Config,
    scenario: Scenario,
    built: Option<(VehicleSim, Scenario)>,
    phase: Phase,
    start_time: f64,
    forces: Vec<f64>,
    rail_z: Vec<f64>,
    seated_on: Option<Vec<f64>>,
    outputs: VehicleOutputs,
    initialization: Initialization,
    /// Whether the first step was taken (the start check is made once).
    started: bool,
    /// `wheel[k].rail_vz` (force coupling), m/s.
    rail_vz: Vec<f64>,
    /// The rail under each wheel where the last step ended (force coupling,
    /// `input.timing = end`), m.
    rail_from: Vec<f64>,
    /// When the rail inputs hold (force coupling).
    timing: Timing,
    /// The rail's height at the start of a step and its rate over it (force coupling).
    rail_z0: Vec<f64>,
    rail_rate: Vec<f64>,
    /// Forces at the end of the last substep (force coupling), N.
    inner: Vec<f64>,
}

fn scenario_values(s: &Scenario) -> Vec<f64> {
    (0..Scenario::specs().len()).map(|i| s.get(i)).collect()
}

impl RailVehicleModel {
    fn ensure_built(&mut self) -> FmiResult<()> {
        if self.built.as_ref().is_some_and(|b| b.1 == self.scenario) {
            return Ok(());
        }
        let sim = VehicleSim::new(&self.scenario)?;
        self.built = Some((sim, self.scenario.clone()));
        self.seated_on = None;
        Ok(())
    }

    /// The rail the wheels are seated on: rigid under `static_load`, `wheel[k].rail_z` under
    /// `coupled`.
    fn seat(&self) -> Vec<f64> {
        match self.initialization {
            Initialization::StaticLoad => vec![0.0; self.rail_z.len()],
            Initialization::Coupled => self.rail_z.clone(),
        }
    }

    fn ensure_seated(&mut self) -> FmiResult<()> {
        self.ensure_built()?;
        let rail = self.seat();
        if self.seated_on.as_ref() == Some(&rail) {
            return Ok(());
        }
        let sim = &mut self.built.as_mut().expect("built").0;
        sim.equilibrate(&rail);
        self.outputs = sim.outputs();
        self.seated_on = Some(rail);
        Ok(())
    }

    /// The start check: the forces of the first step against the static wheel load.
    fn check_start(&self) -> Outcome {
        let p = self.scenario.vehicle.static_wheel_load();
        let off: Vec<String> = self
            .forces
            .iter()
            .enumerate()
            // The boundary refuses NaN forces, so the comparison is total.
            .filter(|(_, f)| (*f - p).abs() > START_MISMATCH * p)
            .map(|(k, f)| format!("wheel[{}].F = {f} N", k + 1))
            .collect();
        if off.is_empty() {
            return Outcome::Ok;
        }
        Outcome::Warning(format!(
            "the start is not in static equilibrium: {} at the first step, but this vehicle's \
             static wheel load (vehicle.static_wheel_load, from its masses) is {p} N; with \
             SlabTrack's initialization = static_load set its wheel[k].static_load to {p} N, \
             with initialization = coupled iterate the initialization",
            off.join(", ")
        ))
    }

    fn sim(&self) -> Option<&VehicleSim> {
        self.built.as_ref().map(|b| &b.0)
    }

    /// The vehicle's own contact law (force coupling).
    fn spring(&self) -> WheelSpring {
        let t = &self.scenario.track;
        WheelSpring::new(t.contact_law, t.contact_stiffness, t.wheel_radius)
    }

    /// `wheel[k].F` of the force coupling: the static wheel load until the first step (the
    /// wheels are seated then), the contact law's force for z − rail_z after it.
    fn contact_force(&self, k: usize) -> f64 {
        match self.sim() {
            Some(sim) if self.started => self.spring().force(sim.wheel(k).z - self.rail_z[k], 0.0),
            _ => self.scenario.vehicle.static_wheel_load(),
        }
    }

    /// A step of the force coupling: at the first, the wheels are seated on the rail the step
    /// starts from (each bearing its static load); the vehicle then steps on its contact law
    /// over the rail moving as `input.timing` says.
    fn do_force_step(&mut self, t: f64, h: f64) -> FmiResult {
        let spring = self.spring();
        let n = self.config.wheels;
        for k in 0..n {
            match self.timing {
                Timing::Start => {
                    self.rail_z0[k] = self.rail_z[k];
                    self.rail_rate[k] = self.rail_vz[k];
                }
                Timing::End => {
                    self.rail_z0[k] = self.rail_from[k];
                    self.rail_rate[k] = (self.rail_z[k] - self.rail_from[k]) / h;
                }
            }
        }
        let sim = &mut self
            .built
            .as_mut()
            .ok_or_else(|| Failure::error("the vehicle is not assembled"))?
            .0;
        if !self.started {
            sim.equilibrate(&self.rail_z0);
        }
        let motion = RailMotion {
            z0: &self.rail_z0,
            rate: &self.rail_rate,
        };
        sim.advance_on_rail(motion, &spring, h, &mut self.inner)
            .map_err(|e| Failure::discard(format!("t = {t}: {e}")))?;
        sim.outputs_into(&mut self.outputs);
        self.started = true;
        self.rail_from.copy_from_slice(&self.rail_z);
        Ok(Outcome::Ok)
    }
}

impl Model for RailVehicleModel {
    type Config = Config;
    type State = RailVehicleState;

    fn info() -> ModelInfo {
        let passage = Scenario::default();
        let dt = passage.numerics.dt;
        ModelInfo {
            model_name: Variant::Vertical.model_name(),
            model_identifier: "RailVehicle",
            description: "Vertical multi-rigid-body train (carbody, bogies, wheelsets; 10 DOF per car) at constant speed, \
                          exchanging wheel-rail forces for wheel kinematics",
            version: env!("CARGO_PKG_VERSION"),
            // The default passage: the trailing wheel run 10 m past the settlement zone.
            default_experiment: Some((0.0, passage.passage_steps() * dt, dt)),
        }
    }

    fn info_for(config: &Config) -> ModelInfo {
        match (config.coupling, config.model) {
            (Coupling::Kinematics, VehicleModel::Vertical) => Self::info(),
            (Coupling::Force, VehicleModel::Vertical) => ModelInfo {
                model_name: Variant::Force.model_name(),
                description: "Vertical multi-rigid-body train (carbody, bogies, wheelsets; 10 DOF per car) at constant speed \
                              that computes its own wheel-rail contact force from the rail's height and velocity",
                ..Self::info()
            },
            (Coupling::Kinematics, VehicleModel::Roll) => ModelInfo {
                model_name: Variant::Roll.model_name(),
                description: "Multi-rigid-body train with roll on two rails (carbody, bogies, wheelsets; 17 DOF and 8 wheels \
                              per car) at constant speed, exchanging wheel-rail forces for wheel kinematics",
                ..Self::info()
            },
            (Coupling::Force, VehicleModel::Roll) => ModelInfo {
                model_name: Variant::RollForce.model_name(),
                description: "Multi-rigid-body train with roll on two rails (carbody, bogies, wheelsets; 17 DOF and 8 wheels \
                              per car) at constant speed that computes its own wheel-rail contact force from the rail's \
                              height and velocity",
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

    fn resource_files(config: &Config) -> Vec<(String, String)> {
        vec![(
            "scenario.toml".into(),
            default_scenario(config).to_toml_string(),
        )]
    }

    fn documentation(config: &Config) -> String {
        crate::documentation::page(config)
    }

    fn new(config: Config) -> FmiResult<RailVehicleModel> {
        let n = config.wheels;
        let scenario = default_scenario(&config);
        let p = scenario.vehicle.static_wheel_load();
        Ok(RailVehicleModel {
            config,
            scenario,
            built: None,
            phase: Phase::Configuring,
            start_time: 0.0,
            forces: vec![p; n],
            rail_z: vec![0.0; n],
            seated_on: None,
            outputs: VehicleOutputs::default(),
            initialization: Initialization::StaticLoad,
            started: false,
            rail_vz: vec![0.0; n],
            rail_from: vec![0.0; n],
            timing: Timing::Start,
            rail_z0: vec![0.0; n],
            rail_rate: vec![0.0; n],
            inner: vec![0.0; n],
        })
    }

    fn reset(&mut self) -> FmiResult {
        let built = self.built.take();
        *self = RailVehicleModel::new(self.config)?;
        self.built = built;
        Ok(Outcome::Ok)
    }

    fn enter_initialization(&mut self, start_time: f64, _: Option<f64>) -> FmiResult {
        self.start_time = start_time;
        self.phase = Phase::Initializing;
        Ok(Outcome::Ok)
    }

    fn exit_initialization(&mut self) -> FmiResult {
        self.ensure_seated()?;
        self.rail_from.copy_from_slice(&self.rail_z);
        self.phase = Phase::Stepping;
        self.started = false;
        Ok(Outcome::Ok)
    }

    fn refresh(&mut self) -> FmiResult {
        if self.phase == Phase::Initializing {
            self.ensure_seated()?;
        }
        Ok(Outcome::Ok)
    }

    fn get_real(&self, vr: u32) -> f64 {
        let o = &self.outputs;
        let pick = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(f64::NAN);
        match vr {
            0 => self.start_time + self.sim().map_or(0.0, |s| s.time()),
            VR_STATIC_LOAD => self.scenario.vehicle.static_wheel_load(),
            VR_CARBODY0..VR_BOGIE0 => {
                let (c, j) = (((vr - VR_CARBODY0) / 10) as usize, (vr - VR_CARBODY0) % 10);
                pick(
                    [
                        &o.carbody_z,
                        &o.carbody_a,
                        &o.carbody_pitch,
                        &o.carbody_roll,
                    ][j as usize],
                    c,
                )
            }
            VR_BOGIE0..slabtrack_fmi_export::wheels::VR0 => {
                let (i, j) = (((vr - VR_BOGIE0) / 10) as usize, (vr - VR_BOGIE0) % 10);
                pick([&o.bogie_z, &o.bogie_a, &o.bogie_roll][j as usize], i)
            }
            VR_FORCE_KINEMATICS0.. => {
                let (k, q) = decode_force_kinematics(vr).expect("checked by the boundary");
                let w = self.sim().map(|s| s.wheel(k));
                match q {
                    WheelVar::Z => w.map_or(f64::NAN, |w| w.z),
                    _ => w.map_or(f64::NAN, |w| w.vz),
                }
            }
            slabtrack_fmi_export::wheels::VR0.. => {
                let (k, q) = decode_wheel(vr).expect("checked by the boundary");
                let w = self.sim().map(|s| s.wheel(k));
                match q {
                    WheelVar::F if self.config.coupling == Coupling::Force => self.contact_force(k),
                    WheelVar::RailVz => self.rail_vz[k],
                    WheelVar::F => self.forces[k],
                    WheelVar::RailZ => self.rail_z[k],
                    WheelVar::X => w.map_or(f64::NAN, |w| w.x),
                    WheelVar::Z => w.map_or(f64::NAN, |w| w.z),
                    WheelVar::Vz => w.map_or(f64::NAN, |w| w.vz),
                }
            }
            _ => self.scenario.get((vr - VR_PARAM0) as usize),
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) -> FmiResult {
        match decode_wheel(vr) {
            Some((k, WheelVar::F)) => self.forces[k] = value,
            Some((k, WheelVar::RailZ)) => self.rail_z[k] = value,
            Some((k, WheelVar::RailVz)) => self.rail_vz[k] = value,
            Some(_) => unreachable!("outputs are rejected by the boundary"),
            None => {
                self.scenario.set((vr - VR_PARAM0) as usize, value);
                self.seated_on = None;
            }
        }
        Ok(Outcome::Ok)
    }

    fn get_integer(&self, vr: u32) -> i32 {
        if vr == VR_TIMING {
            return self.timing as i32;
        }
        if vr == VR_INITIALIZATION {
            return self.initialization as i32;
        }
        if vr == VR_CONTACT_LAW {
            return self.scenario.track.contact_law.position() as i32 + 1;
        }
        self.scenario.get((vr - VR_PARAM0) as usize) as i32
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> FmiResult {
        if vr == VR_TIMING {
            self.timing = if value == 2 {
                Timing::End
            } else {
                Timing::Start
            };
            return Ok(Outcome::Ok);
        }
        if vr == VR_INITIALIZATION {
            self.initialization = if value == 2 {
                Initialization::Coupled
            } else {
                Initialization::StaticLoad
            };
        } else if vr == VR_CONTACT_LAW {
            self.scenario.track.contact_law = ContactLaw::ALL[(value - 1) as usize];
        } else {
            self.scenario
                .set((vr - VR_PARAM0) as usize, f64::from(value));
        }
        self.seated_on = None;
        Ok(Outcome::Ok)
    }

    fn min_step() -> f64 {
        MIN_STEP
    }

    fn time(&self) -> f64 {
        self.start_time + self.sim().map_or(0.0, |s| s.time())
    }

    fn do_step(&mut self, t: f64, h: f64) -> FmiResult {
        if self.config.coupling == Coupling::Force {
            return self.do_force_step(t, h);
        }
        let sim = &mut self
            .built
            .as_mut()
            .ok_or_else(|| Failure::error("the vehicle is not assembled"))?
            .0;
        sim.advance(&self.forces, h)
            .map_err(|e| Failure::discard(format!("t = {t}: {e}")))?;
        sim.outputs_into(&mut self.outputs);
        if self.started {
            return Ok(Outcome::Ok);
        }
        self.started = true;
        Ok(self.check_start())
    }

    fn save(&self) -> FmiResult<RailVehicleState> {
        Ok(RailVehicleState {
            params: scenario_values(&self.scenario),
            phase: self.phase,
            start_time: self.start_time,
            forces: self.forces.clone(),
            rail_z: self.rail_z.clone(),
            seated_on: self.seated_on.clone(),
            vehicle: self.sim().map(VehicleSim::state),
            initialization: self.initialization,
            contact_law: self.scenario.track.contact_law.position() as i32 + 1,
            started: self.started,
            rail_vz: self.rail_vz.clone(),
            rail_from: self.rail_from.clone(),
            timing: self.timing,
        })
    }

    fn restore(&mut self, s: &RailVehicleState) -> FmiResult {
        let force = self.config.coupling == Coupling::Force;
        if s.forces.len() != self.config.wheels
            || s.params.len() != Scenario::specs().len()
            || (force
                && (s.rail_vz.len() != self.config.wheels
                    || s.rail_from.len() != self.config.wheels))
        {
            return Err(Failure::error(format!(
                "the state is of an FMU with {} wheels, this one has {}",
                s.forces.len(),
                self.config.wheels
            )));
        }
        let mut scenario = default_scenario(&self.config);
        for (i, v) in s.params.iter().enumerate() {
            scenario.set(i, *v);
        }
        scenario.track.contact_law = usize::try_from(s.contact_law - 1)
            .ok()
            .and_then(|i| ContactLaw::ALL.get(i).copied())
            .ok_or_else(|| {
                Failure::error(format!(
                    "the state holds an unknown contact law {}",
                    s.contact_law
                ))
            })?;
        if let Some(vehicle) = &s.vehicle {
            if !self.built.as_ref().is_some_and(|b| b.1 == scenario) {
                self.built = Some((VehicleSim::new(&scenario)?, scenario.clone()));
            }
            let sim = &mut self.built.as_mut().expect("built").0;
            sim.restore(vehicle)?;
            self.outputs = sim.outputs();
        }
        self.scenario = scenario;
        self.phase = s.phase;
        self.start_time = s.start_time;
        self.forces = s.forces.clone();
        self.rail_z = s.rail_z.clone();
        self.seated_on = s.seated_on.clone();
        self.initialization = s.initialization;
        self.started = s.started;
        if force {
            self.rail_vz.clone_from(&s.rail_vz);
            self.rail_from.clone_from(&s.rail_from);
            self.timing = s.timing;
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
        // At a communication point no output depends directly on an input (see the model
        // structure): the partial derivatives are zero. In Initialization Mode the wheels are
        // seated on the rail displacements, so ∂wheel[k].z/∂wheel[j].rail_z is the seating
        // sensitivity of the vehicle.
        out.fill(0.0);
        if self.config.coupling == Coupling::Force {
            // ∂F_k/∂rail_z_k = −dF/dδ, the law's tangent at the force (after the first step;
            // before it F is the static load whatever the rail).
            if !self.started {
                return Ok(Outcome::Ok);
            }
            let spring = self.spring();
            for (i, &u) in unknowns.iter().enumerate() {
                let Some((k, WheelVar::F)) = decode_wheel(u) else {
                    continue;
                };
                let f = self.contact_force(k);
                let tangent = if f > 0.0 {
                    spring.contact_tangent(f)
                } else {
                    0.0
                };
                for (j, &kn) in knowns.iter().enumerate() {
                    if decode_wheel(kn) == Some((k, WheelVar::RailZ)) {
                        out[i] -= tangent * seed[j];
                    }
                }
            }
            return Ok(Outcome::Ok);
        }
        if self.phase != Phase::Initializing || self.initialization == Initialization::StaticLoad {
            return Ok(Outcome::Ok);
        }
        self.ensure_seated()?;
        let sim = self.sim().expect("seated above");
        let nw = sim.n_wheels();
        let mut dzdr = vec![0.0; nw * nw];
        sim.seat_sensitivity(&mut dzdr);
        for (i, &u) in unknowns.iter().enumerate() {
            let Some((k, WheelVar::Z)) = decode_wheel(u) else {
                continue;
            };
            for (j, &kn) in knowns.iter().enumerate() {
                if let Some((r, WheelVar::RailZ)) = decode_wheel(kn) {
                    out[i] += dzdr[k * nw + r] * seed[j];
                }
            }
        }
        Ok(Outcome::Ok)
    }
}
