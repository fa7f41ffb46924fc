//! The SlabTrack co-simulation FMU (FMI 2.0 and FMI 3.0 from one shared library).
//!
//! Displacements are positive downward, forces positive in compression, SI units, x along the
//! track. Wheel k = 1…N exchanges `wheel[k].x`, `wheel[k].z`, `wheel[k].vz` (inputs) for
//! `wheel[k].F` and `wheel[k].rail_z` (outputs); N is fixed when the FMU is packaged
//! (`slabtrack fmu build --wheels N`) and read from `resources/config.toml` at instantiation.
//!
//! # Semantics of a communication step [t_n, t_n + h]
//!
//! Inside `doStep` the track integrates with its own Δt (`numerics.dt`): `TrackSim::advance`
//! takes uniform substeps ≤ Δt, so communication steps that are not multiples of Δt are exact.
//! The wheels move as
//!
//! ```text
//! x_k(τ) = x_k,n + v_x,k τ        v_x,k = (x_k,n − x_k,n−1) / (t_n − t_n−1)   (secant of the inputs;
//! z_k(τ) = z_k,n + vz_k,n τ                                                  before the first step:
//!                                                                             vehicle.speed)
//! ```
//!
//! After the step the *current wheel kinematics* are the extrapolated end values
//! (x_k,n + v_x,k h, z_k,n + vz_k,n h) until the importer sets new inputs. The outputs are
//! evaluated lazily from the current kinematics on the current track state:
//! `wheel[k].rail_z = u_r(x_k) + r(x_k)` (the rail's deflection plus the irregularity) and
//! `wheel[k].F = F_c(z_k − δ_k − rail_z)` (δ_k the wheel's start offset, below; F_c the contact
//! law of `track.contact_law`: K_H max(0, d) or Hertz's C_H max(0, d)^(3/2)), so `wheel[k].F`
//! follows a newly set `wheel[k].z` immediately (direct feedthrough, declared in the model
//! structure: `wheel[k].F` depends on `wheel[k].z` and `wheel[k].x`, `wheel[k].rail_z` on
//! `wheel[k].x`). An importer that samples outputs *after* setting the inputs of the same
//! communication point (fmpy's container, ecos) sees F consistent with the new z; one that
//! samples *before* (libcosim) sees F at the extrapolated kinematics.
//!
//! # Start state (`initialization`)
//!
//! * `static_load` (default): in Initialization Mode the first output request after the wheel
//!   x or a parameter changed (or ExitInitializationMode) solves the static equilibrium under
//!   gravity with wheel k pressing on the rail at `wheel[k].x` with `wheel[k].static_load`
//!   (`TrackSim::equilibrate_loads`); `wheel[k].z` is not used. The outputs are then
//!   `wheel[k].rail_z` = u_r(x_k) + r(x_k) of that equilibrium and `wheel[k].F` =
//!   `wheel[k].static_load`, and `wheel[k].F` stays the static load until the first step. At
//!   the first `doStep` each wheel's offset δ_k = z_k − (rail_z + d(P_k)) (d(P) the law's
//!   compression under P) is fixed from the z the step starts from, and from then on the contact law is F = F_c(z − δ_k − rail_z). So F(0) = P_k
//!   whatever was exchanged in which order before the first step: the outputs in
//!   Initialization Mode depend on no z, and the offset is taken from the z actually held. A
//!   rigid vertical offset of a wheel changes nothing else, so a vehicle seated on a rigid rail
//!   (as multibody vehicles are equilibrated, and as RailVehicle seats itself under its own
//!   `initialization = static_load`) is then in static equilibrium with the track, provided its
//!   static wheel loads are the `wheel[k].static_load` (default: the default vehicle's,
//!   76 027.5 N).
//! * `coupled`: the first output request in Initialization Mode after inputs were set (or
//!   ExitInitializationMode) solves the static equilibrium with each wheel a Hertz spring
//!   pressed to its `wheel[k].z` (`TrackSim::equilibrate`), re-solved only when inputs or
//!   parameters changed; no offsets. A master that iterates the coupled initialization (as
//!   `slabtrack cosim` does, which sets this) reaches the coupled static equilibrium with it; an
//!   importer that makes one pass does not.
//!
//! # Force coupling (`coupling = force`: SlabTrackForce)
//!
//! The same library packaged with `coupling = force` in `resources/config.toml` is the track of
//! a vehicle that owns the contact: inputs `wheel[k].x` and the contact force `wheel[k].F` (held
//! over a step, `TrackSim::advance_forces`), outputs the running surface `wheel[k].rail_z` and
//! its velocity `wheel[k].rail_vz` where the last step ended (of the state) and the compliance
//! `wheel[i].compliance[j]` = ∂rail_z_i/∂F_j of the last step (`TrackSim::compliance`), also the
//! directional derivatives. Its start is the static equilibrium under the forces given in
//! Initialization Mode; `rail_z.reference = start` (default) subtracts each wheel's surface
//! there. A tensile force is applied and reported once per wheel as a Warning.
//!
//! The FMU state is the core's `TrackState` plus the boundary's own (time, current wheel
//! kinematics, the previous communication point for the secant speed, parameters, mode, the
//! wheel offsets and whether they are fixed), so a
//! restored step repeats bit for bit, also in a fresh instance after (de)serialization.

use serde::{Deserialize, Serialize};
use slabtrack::outputs;
use slabtrack::params::interface::{DISPLACEMENT_MAX, FORCE_MAX, VELOCITY_MAX};
use slabtrack::{
    ContactLaw, Discretization, ParamKind, Pattern, RailTheory, Scenario, Spectrum, TrackOutputs,
    TrackSim, TrackState, WheelInput, nominal,
};
use slabtrack_fmi_export::wheels::{Coupling, compliance_vr, split_compliance};
use slabtrack_fmi_export::{
    Causality, Failure, FmiResult, Initial, Model, ModelInfo, Outcome, VarType, Variability,
    Variable, VariableTable,
};

/// Value reference of `settlement.pattern`.
pub const VR_PATTERN: u32 = 99;
/// Value reference of `input.timing`.
pub const VR_TIMING: u32 = 98;
/// Value reference of `initialization`.
pub const VR_INITIALIZATION: u32 = 97;
/// Value reference of `numerics.discretization`.
pub const VR_DISCRETIZATION: u32 = 96;
/// Value reference of `irregularity.spectrum`.
pub const VR_SPECTRUM: u32 = 95;
/// Value reference of `contact.law`.
pub const VR_CONTACT_LAW: u32 = 94;
/// Value reference of `rail.theory`.
pub const VR_RAIL_THEORY: u32 = 92;
/// Value reference of `rail_z.reference` (force coupling).
pub const VR_RAIL_REFERENCE: u32 = 93;

/// The spectra an importer chooses by number (1, 2, …); the last, a measured profile, is the
/// one the FMU was packaged with ([`Config::irregularity`]).
const FMU_SPECTRA: [Spectrum; 5] = [
    Spectrum::None,
    Spectrum::ChineseHsr,
    Spectrum::GermanLow,
    Spectrum::GermanHigh,
    Spectrum::Measured,
];

/// Where the packaged profile comes from, as error messages and the scenario name it.
const PACKAGED_PROFILE: &str = "resources/config.toml";

/// How the start state is found (the `initialization` parameter).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Initialization {
    /// The static equilibrium under the declared static wheel loads at the given wheel x; the
    /// offset between each given wheel z and the one that equilibrium needs is taken at the
    /// first step, so F(0) = `wheel[k].static_load` in one pass whatever the importer does.
    StaticLoad = 1,
    /// The static equilibrium with each wheel a Hertz spring pressed to its given z (for a
    /// master that iterates the coupled initialization).
    Coupled = 2,
}

/// When the wheel inputs set before a `doStep(t, h)` hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Timing {
    /// At the communication point t (the FMI reading): z is extrapolated with vz over the step,
    /// x with the secant speed of the last two communication points.
    Start = 1,
    /// At the end of the step t + h (what a Gauss–Seidel or iterative master hands a component
    /// that comes after the vehicle): x and z move linearly from where the last step ended to
    /// the inputs; vz is not used.
    End = 2,
}
/// Value reference of the first registry parameter (`100 + index into Scenario::specs()`).
pub const VR_PARAM0: u32 = 100;

/// The shortest communication step, s: a thousandth of the shortest internal step
/// (`numerics.dt` ≥ 1e-6 s). Shorter steps resolve nothing the model represents and drive the
/// Newmark coefficient 1/(β h²) toward overflow.
pub const MIN_STEP: f64 = 1e-9;
/// Value reference of `solver.iterations`.
pub const VR_ITERATIONS: u32 = 13;

/// Per-wheel quantities, in value-reference order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WheelVar {
    /// `wheel[k].x` (input).
    X = 0,
    /// `wheel[k].z` (input).
    Z = 1,
    /// `wheel[k].vz` (input).
    Vz = 2,
    /// `wheel[k].F` (output).
    F = 3,
    /// `wheel[k].rail_z` (output).
    RailZ = 4,
    /// `wheel[k].static_load` (parameter).
    StaticLoad = 5,
    /// `wheel[k].rail_vz` (output of the force coupling).
    RailVz = 6,
    /// `wheel[k].rail` (parameter of the force coupling on two rails): the rail wheel k runs
    /// on, an Integer (0 left, 1 right).
    Rail = 7,
}

/// The value reference of quantity `q` of wheel `k` (0-based).
pub fn wheel_vr(k: usize, q: WheelVar) -> u32 {
    slabtrack_fmi_export::wheels::vr(k, q as u32)
}

fn decode_wheel(vr: u32) -> Option<(usize, WheelVar)> {
    let (k, j) = slabtrack_fmi_export::wheels::split(vr)?;
    let q = [
        WheelVar::X,
        WheelVar::Z,
        WheelVar::Vz,
        WheelVar::F,
        WheelVar::RailZ,
        WheelVar::StaticLoad,
        WheelVar::RailVz,
        WheelVar::Rail,
    ]
    .get(j as usize)
    .copied()?;
    Some((k, q))
}

/// Scalar outputs: value reference, name, unit, description (the quantities of
/// [`slabtrack::outputs`], named and described there).
const SCALAR_OUTPUTS: [(u32, &str, &str, &str); 49] = [
    scalar(1, outputs::ZONE[0]),
    scalar(2, outputs::ZONE[1]),
    scalar(3, outputs::ZONE[2]),
    scalar(4, outputs::PROBE[0]),
    scalar(5, outputs::PROBE[1]),
    scalar(6, outputs::PROBE[2]),
    scalar(7, outputs::PROBE[3]),
    scalar(8, outputs::PROBE[4]),
    scalar(9, outputs::PROBE[5]),
    scalar(10, outputs::PROBE[6]),
    scalar(11, outputs::PROBE[7]),
    scalar(12, outputs::PROBE[8]),
    scalar(14, outputs::ASSESSMENT[0]),
    scalar(15, outputs::ASSESSMENT[1]),
    scalar(16, outputs::ASSESSMENT[2]),
    scalar(17, outputs::ASSESSMENT[3]),
    scalar(18, outputs::ASSESSMENT[4]),
    scalar(19, outputs::STRUCTURE[0]),
    scalar(20, outputs::STRUCTURE[1]),
    scalar(21, outputs::STRUCTURE[2]),
    scalar(22, outputs::STRUCTURE[3]),
    scalar(23, outputs::STRUCTURE[4]),
    scalar(24, outputs::STRUCTURE[5]),
    scalar(25, outputs::STRUCTURE[6]),
    scalar(26, outputs::STRUCTURE[7]),
    scalar(27, outputs::STRUCTURE[8]),
    scalar(28, outputs::STRUCTURE[9]),
    scalar(29, outputs::STRUCTURE[10]),
    scalar(30, outputs::STRUCTURE[11]),
    scalar(31, outputs::STRUCTURE[12]),
    scalar(32, outputs::STRUCTURE[13]),
    scalar(33, outputs::STRUCTURE[14]),
    scalar(34, outputs::STRUCTURE[15]),
    scalar(35, outputs::STRUCTURE_STATIC[0]),
    scalar(36, outputs::STRUCTURE_STATIC[1]),
    scalar(37, outputs::STRUCTURE_STATIC[2]),
    scalar(38, outputs::STRUCTURE_STATIC[3]),
    scalar(39, outputs::STRUCTURE_STATIC[4]),
    scalar(40, outputs::STRUCTURE_STATIC[5]),
    scalar(41, outputs::STRUCTURE_STATIC[6]),
    scalar(42, outputs::STRUCTURE_STATIC[7]),
    scalar(43, outputs::STRUCTURE_STATIC[8]),
    scalar(44, outputs::STRUCTURE_STATIC[9]),
    scalar(45, outputs::STRUCTURE_STATIC[10]),
    scalar(46, outputs::STRUCTURE_STATIC[11]),
    scalar(47, outputs::STRUCTURE_STATIC[12]),
    scalar(48, outputs::STRUCTURE_STATIC[13]),
    scalar(49, outputs::STRUCTURE_STATIC[14]),
    scalar(50, outputs::STRUCTURE_STATIC[15]),
];

/// Value reference of the first of the structure's outputs ([`outputs::STRUCTURE`]).
pub const VR_STRUCTURE0: u32 = 19;
/// Value reference of the last of the structure's outputs.
const VR_STRUCTURE_LAST: u32 = 34;
/// Value reference of `probe.slab.roll` (two rails).
pub const VR_SLAB_ROLL: u32 = 51;
/// Value reference of `probe.base.roll` (two rails).
pub const VR_BASE_ROLL: u32 = 52;

/// The outputs of the two-rail track only: value reference, name, unit, description.
const TWO_RAIL_OUTPUTS: [(u32, &str, &str, &str); 2] = [
    (
        VR_SLAB_ROLL,
        "probe.slab.roll",
        "rad",
        "Roll angle of the slab at probe.x (positive with the left side down)",
    ),
    (
        VR_BASE_ROLL,
        "probe.base.roll",
        "rad",
        "Roll angle of the concrete base at probe.x (positive with the left side down)",
    ),
];

/// Whether the scalar output `vr` is declared by a track with `rails` rails: the structure's
/// assessment (during the passage and at rest) is of the one-rail track only, the roll angles of the two-rail one only.
fn declares_output(vr: u32, rails: usize) -> bool {
    match vr {
        VR_STRUCTURE0..=VR_STRUCTURE_LAST | VR_STRUCTURE_STATIC0..=VR_STRUCTURE_STATIC_LAST => {
            rails == 1
        }
        VR_SLAB_ROLL | VR_BASE_ROLL => rails == 2,
        _ => true,
    }
}

/// The description of scalar output `vr` on two rails, where it is read on the whole
/// cross-section (`TrackSim::outputs`); `None` where the one-rail description holds.
fn two_rail_description(vr: u32) -> Option<&'static str> {
    Some(match vr {
        1 => {
            "Share of the settlement zone's subgrade points, along the track and across the width, where the base bears"
        }
        2 => "Subgrade reaction inside the settlement zone, over the full width (both rails)",
        3 => {
            "Largest gap between base and settled subgrade over the zone's points along and across the width"
        }
        4 => "Left rail's displacement at probe.x",
        5 => "Left rail's velocity at probe.x",
        6 => "Left rail's acceleration at probe.x",
        7 => "Slab displacement at probe.x under the left rail's fastener row",
        8 => "Slab velocity at probe.x under the left rail's fastener row",
        9 => "Slab acceleration at probe.x under the left rail's fastener row",
        10 => "Concrete base displacement at probe.x under the left rail's fastener row",
        11 => "Concrete base velocity at probe.x under the left rail's fastener row",
        12 => "Concrete base acceleration at probe.x under the left rail's fastener row",
        14 => {
            "Stress at the base-subgrade interface at probe.x under the left rail (compression positive; \
               the Kelvin law over the base width, switched by the pattern inside the zone)"
        }
        15 => {
            "Largest stress at the base-subgrade interface over the settlement zone's points along and \
               across the width"
        }
        16 => "Largest displacement of either rail over the settlement zone's points",
        17 => {
            "Largest slab displacement under either rail's fastener row over the settlement zone's points"
        }
        18 => {
            "Largest base displacement over the settlement zone's points along and across the width \
               (the edges included)"
        }
        _ => return None,
    })
}

/// Value reference of the first of the structure's outputs at rest under gravity alone
/// ([`outputs::STRUCTURE_STATIC`]).
pub const VR_STRUCTURE_STATIC0: u32 = 35;
/// Value reference of the last of the structure's outputs at rest.
const VR_STRUCTURE_STATIC_LAST: u32 = 50;

const fn scalar(vr: u32, o: outputs::Output) -> (u32, &'static str, &'static str, &'static str) {
    (vr, o.name, o.unit, o.description)
}

/// The structural configuration: how many wheels the interface has, and a measured rail
/// irregularity packaged with the FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Number of wheels N (4 per car).
    pub wheels: usize,
    /// A measured irregularity (x, z in m, x increasing) for `irregularity.spectrum = file`
    /// (`slabtrack fmu build --irregularity FILE.csv`).
    pub irregularity: Option<Vec<(f64, f64)>>,
    /// Which side owns the wheel–rail contact: the track (`kinematics`, SlabTrack) or the
    /// vehicle (`force`, SlabTrackForce).
    pub coupling: Coupling,
    /// The rails of the packaged track, the start value of `track.rails`: 1, or 2 for the
    /// force coupling on the two-rail track (`rails = 2`, SlabTrackForceTwoRail; wheel k on
    /// the rail `wheel[k].rail` names, by default the left rail for even 0-based k, the right
    /// for odd k).
    pub rails: usize,
}

impl Config {
    /// `wheels` wheels, no packaged irregularity, kinematic coupling.
    pub fn with_wheels(wheels: usize) -> Self {
        Self {
            wheels,
            irregularity: None,
            coupling: Coupling::Kinematics,
            rails: 1,
        }
    }

    /// `wheels` wheels, force coupling on the two-rail track.
    pub fn force_two_rails(wheels: usize) -> Self {
        Self {
            rails: 2,
            ..Self::force(wheels)
        }
    }

    /// The scenario the FMU starts from: the default one with this configuration's rails.
    fn scenario(&self) -> Scenario {
        scenario_with_rails(self.rails)
    }

    /// `wheels` wheels, no packaged irregularity, force coupling.
    pub fn force(wheels: usize) -> Self {
        Self {
            coupling: Coupling::Force,
            ..Self::with_wheels(wheels)
        }
    }
}

/// The default scenario with `rails` rails.
fn scenario_with_rails(rails: usize) -> Scenario {
    let mut s = Scenario::default();
    s.track.rails = rails;
    s
}

/// The rail wheel k (0-based) runs on by default, as the model description names it.
fn rail_name(k: usize) -> &'static str {
    if TrackSim::rail_of(k) == 0 {
        "left rail (track rail 0)"
    } else {
        "right rail (track rail 1)"
    }
}

/// The default rails of `n` wheels: by wheel order, left then right per wheelset
/// ([`TrackSim::rail_of`]).
fn default_rails(n: usize) -> Vec<usize> {
    (0..n).map(TrackSim::rail_of).collect()
}

/// Registry parameters the track uses (plus `vehicle.speed`, the fallback wheel speed).
fn track_params() -> impl Iterator<Item = usize> {
    Scenario::specs()
        .iter()
        .enumerate()
        .filter(|(_, s)| s.track || s.name == "vehicle.speed")
        .map(|(i, _)| i)
}

/// Start value of `wheel[k].x` (0-based k of n): the default train of ⌈n/4⌉ cars behind
/// `vehicle.x0`, moved forward where its last wheel would stand behind the track.
fn default_wheel_x(k: usize, n: usize) -> f64 {
    let d = Scenario::with_cars(n.div_ceil(4));
    d.vehicle.x0 - d.vehicle.wheel_offset(k)
}

/// Start value of `wheel[k].x` on `rails` rails: on two, wheel k is of wheelset k / 2 (left
/// then right), the wheelsets standing as [`default_wheel_x`]'s wheels of ⌈n/2⌉.
fn start_wheel_x(k: usize, n: usize, rails: usize) -> f64 {
    if rails == 2 {
        default_wheel_x(k / 2, n.div_ceil(2))
    } else {
        default_wheel_x(k, n)
    }
}

/// Start value of `wheel[k].z`: the static wheel load pressed into the Hertz spring and into
/// the rail on its fasteners smeared as a Winkler bed (docs/model.md), P/K_H + Pβ/(2k). It
/// underestimates the sag of the whole track a little, so a wheel at its start values bears on
/// the rail with roughly its static load; a coupled initialization replaces it.
fn default_wheel_z() -> f64 {
    let d = Scenario::default();
    let p = d.vehicle.static_wheel_load();
    let k = d.track.fastener_stiffness / d.track.fastener_spacing;
    let beta = (k / (4.0 * d.track.rail_ei)).powf(0.25);
    p / d.track.contact_stiffness + p * beta / (2.0 * k)
}

fn real_var(
    name: String,
    vr: u32,
    unit: &str,
    causality: Causality,
    description: String,
    start: Option<f64>,
) -> Variable {
    let (variability, initial) = match causality {
        Causality::Input => (Variability::Continuous, None),
        Causality::Output => (Variability::Continuous, Some(Initial::Calculated)),
        _ => (Variability::Fixed, Some(Initial::Exact)),
    };
    Variable {
        name,
        vr,
        ty: VarType::Real {
            unit: unit.to_string(),
            start,
            min: None,
            max: None,
            nominal: None,
        },
        causality,
        variability,
        initial,
        description,
    }
}

/// The variable table for `config` (the one source of truth for both model descriptions).
pub fn variables(config: &Config) -> VariableTable {
    let mut t = VariableTable::default();
    t.push(Variable {
        name: "time".into(),
        vr: 0,
        ty: VarType::Real {
            unit: "s".into(),
            start: None,
            min: None,
            max: None,
            nominal: None,
        },
        causality: Causality::Independent,
        variability: Variability::Continuous,
        initial: None,
        description: "Simulation time".into(),
    });
    let two_rails = config.rails == 2;
    let scalars = SCALAR_OUTPUTS.iter().chain(&TWO_RAIL_OUTPUTS);
    for &(vr, name, unit, description) in scalars.filter(|o| declares_output(o.0, config.rails)) {
        let description = two_rail_description(vr)
            .filter(|_| two_rails)
            .unwrap_or(description);
        t.push(real_var(
            name.into(),
            vr,
            unit,
            Causality::Output,
            description.into(),
            None,
        ));
    }
    t.push(Variable {
        name: outputs::SOLVER_ITERATIONS.into(),
        vr: VR_ITERATIONS,
        ty: VarType::Integer {
            start: None,
            min: None,
            max: None,
        },
        causality: Causality::Output,
        variability: Variability::Discrete,
        initial: Some(Initial::Calculated),
        description:
            "Contact iterations used in the last communication step (most of any internal step)"
                .into(),
    });
    let defaults = config.scenario();
    t.push(Variable {
        name: "input.timing".into(),
        vr: VR_TIMING,
        ty: VarType::Enumeration {
            type_name: "InputTiming".into(),
            items: vec![
                (
                    "start".into(),
                    "Inputs hold at the communication point; z is extrapolated with vz".into(),
                ),
                (
                    "end".into(),
                    "Inputs are the wheel kinematics at the end of the step".into(),
                ),
            ],
            start: Timing::Start as i32,
        },
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        description: "When the wheel inputs set before a step hold: start (the FMI reading, \
            default; for Jacobi coupling) or end (end-of-step values, as a Gauss-Seidel or \
            iterative master passes them after stepping the vehicle)"
            .into(),
    });
    let kinematic = config.coupling == Coupling::Kinematics;
    if kinematic {
        t.push(Variable {
            name: "initialization".into(),
            vr: VR_INITIALIZATION,
            ty: VarType::Enumeration {
                type_name: "Initialization".into(),
                items: vec![
                    (
                        "static_load".into(),
                        "Static equilibrium under wheel[k].static_load; F(0) = static load in one pass"
                            .into(),
                    ),
                    (
                        "coupled".into(),
                        "Static equilibrium with the wheels pressed to their z (iterating masters)"
                            .into(),
                    ),
                ],
                start: Initialization::StaticLoad as i32,
            },
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            description: "Start state: static_load (default; the static equilibrium under \
                wheel[k].static_load at the given wheel x, each wheel's z offset taken at the first \
                step so that F(0) is the static load in any importer) or coupled (the equilibrium \
                with the wheels pressed to their z inputs, for a master that iterates the coupled \
                initialization; slabtrack cosim sets it)"
                .into(),
        });
    }
    t.push(Variable {
        name: "settlement.pattern".into(),
        vr: VR_PATTERN,
        ty: VarType::Enumeration {
            type_name: "Pattern".into(),
            items: vec![
                (
                    "contact".into(),
                    "Bilateral support measured from the settled surface".into(),
                ),
                (
                    "gapped".into(),
                    "No support over the settlement zone".into(),
                ),
                (
                    "partial".into(),
                    "Unilateral support, the trial-iterate contact algorithm".into(),
                ),
            ],
            start: pattern_number(defaults.pattern()),
        },
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        description: format!(
            "Support pattern in the settlement zone: contact / gapped / partial (default {})",
            defaults.pattern().as_str()
        ),
    });
    t.push(Variable {
        name: "numerics.discretization".into(),
        vr: VR_DISCRETIZATION,
        ty: VarType::Enumeration {
            type_name: "Discretization".into(),
            items: vec![
                (
                    "fe".into(),
                    "Hermite finite elements: cost per step linear in the track's length".into(),
                ),
                (
                    "modal".into(),
                    "The paper's modal superposition, the reference".into(),
                ),
            ],
            start: discretization_number(defaults.numerics.discretization),
        },
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        description: format!(
            "How rail, slabs and base are discretized: fe / modal (default {})",
            defaults.numerics.discretization.as_str()
        ),
    });
    t.push(Variable {
        name: "irregularity.spectrum".into(),
        vr: VR_SPECTRUM,
        ty: VarType::Enumeration {
            type_name: "Spectrum".into(),
            items: vec![
                ("none".into(), "A smooth rail".into()),
                (
                    "cn-hsr".into(),
                    "Chinese high-speed ballastless track spectrum, vertical profile".into(),
                ),
                (
                    "de-low".into(),
                    "German high-speed spectrum, low interference".into(),
                ),
                (
                    "de-high".into(),
                    "German high-speed spectrum, high interference".into(),
                ),
                (
                    "file".into(),
                    "The measured profile packaged with this FMU (slabtrack fmu build \
                     --irregularity FILE.csv); refused by an FMU packaged without one"
                        .into(),
                ),
            ],
            start: spectrum_number(defaults.irregularity.spectrum),
        },
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        description: "The rail's vertical irregularity, sampled with irregularity.seed over \
            irregularity.lambda_min to lambda_max: none / cn-hsr / de-low / de-high"
            .into(),
    });
    t.push(Variable::enumeration_parameter(
        "contact.law",
        VR_CONTACT_LAW,
        "ContactLaw",
        ContactLaw::items(),
        defaults.track.contact_law.position() as i32 + 1,
        "Wheel-rail contact law: linear / hertz-conical / hertz-worn (R = \
         contact.wheel_radius)",
    ));
    t.push(Variable::enumeration_parameter(
        "rail.theory",
        VR_RAIL_THEORY,
        "RailTheory",
        RailTheory::items(),
        defaults.track.rail_theory.position() as i32 + 1,
        "The rail's beam theory: euler / timoshenko (numerics.discretization = fe)",
    ));
    for i in track_params() {
        let s = &Scenario::specs()[i];
        let bound = |x: f64| x.is_finite().then_some(x);
        let ty = match s.kind {
            ParamKind::Real => VarType::Real {
                unit: s.unit.to_string(),
                start: Some(defaults.get(i)),
                min: bound(s.min),
                max: bound(s.max),
                nominal: None,
            },
            ParamKind::Integer => VarType::Integer {
                start: Some(defaults.get(i) as i32),
                min: bound(s.min).map(|m| m as i32),
                max: bound(s.max).map(|m| m as i32),
            },
        };
        t.push(Variable {
            name: s.name.to_string(),
            vr: VR_PARAM0 + i as u32,
            ty,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            description: s.description.to_string(),
        });
    }
    if !kinematic {
        t.push(Variable::enumeration_parameter(
            "rail_z.reference",
            VR_RAIL_REFERENCE,
            "RailReference",
            vec![
                (
                    "start".into(),
                    "rail_z less each wheel's running surface in the static start: 0 at t = 0"
                        .into(),
                ),
                (
                    "absolute".into(),
                    "rail_z the running surface's height itself".into(),
                ),
            ],
            1,
            "What wheel[k].rail_z is measured from: start (default; the running surface less its \
             height under wheel k in the static equilibrium the run starts from, so a vehicle \
             seated on a rigid rail with its static loads is in equilibrium with the track in \
             one pass of any importer) or absolute (the height itself, for a vehicle that seats \
             itself on rail_z in an iterated initialization)",
        ));
        force_wheels(&mut t, config.wheels, config.rails);
        if config.rails == 2 {
            // Each FMI 3 terminal names its wheel's rail.
            t.wheel_rails = (0..config.wheels).map(TrackSim::rail_of).collect();
        }
    }
    for k in (0..config.wheels).filter(|_| kinematic) {
        let n = k + 1;
        let inputs = [
            (
                WheelVar::X,
                "x",
                "m",
                "Longitudinal position of wheel {n} on the track (0 to its length, \
                 slab.count x (slab.length + slab.joint))",
                default_wheel_x(k, config.wheels),
                (Some(0.0), None),
            ),
            (
                WheelVar::Z,
                "z",
                "m",
                "Vertical displacement of wheel {n} (positive downward, at most 1 m either way)",
                default_wheel_z(),
                (Some(-DISPLACEMENT_MAX), Some(DISPLACEMENT_MAX)),
            ),
            (
                WheelVar::Vz,
                "vz",
                "m/s",
                "Vertical velocity of wheel {n} (extrapolates z inside a step; at most 150 m/s \
                 either way)",
                0.0,
                (Some(-VELOCITY_MAX), Some(VELOCITY_MAX)),
            ),
        ];
        for (q, suffix, unit, description, start, (lo, hi)) in inputs {
            let description = description.replace("{n}", &n.to_string());
            let scale = match q {
                WheelVar::X => nominal::POSITION,
                WheelVar::Vz => nominal::VELOCITY,
                _ => nominal::DISPLACEMENT,
            };
            t.push(
                real_var(
                    format!("wheel[{n}].{suffix}"),
                    wheel_vr(k, q),
                    unit,
                    Causality::Input,
                    description,
                    Some(start),
                )
                .with_nominal(scale)
                .with_bounds(lo, hi),
            );
        }
        t.push(
            real_var(
                format!("wheel[{n}].F"),
                wheel_vr(k, WheelVar::F),
                "N",
                Causality::Output,
                format!("Wheel-rail contact force of wheel {n} (positive in compression)"),
                None,
            )
            .with_nominal(nominal::FORCE),
        );
        t.push(Variable {
            name: format!("wheel[{n}].static_load"),
            vr: wheel_vr(k, WheelVar::StaticLoad),
            ty: VarType::Real {
                unit: "N".into(),
                start: Some(defaults.vehicle.static_wheel_load()),
                min: Some(0.0),
                max: Some(FORCE_MAX),
                nominal: Some(nominal::FORCE),
            },
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            description: format!(
                "Static load of wheel {n} (initialization = static_load): the default vehicle's, \
                 RailVehicle's output vehicle.static_wheel_load for its parameters"
            ),
        });
        t.push(
            real_var(
                format!("wheel[{n}].rail_z"),
                wheel_vr(k, WheelVar::RailZ),
                "m",
                Causality::Output,
                format!("Rail displacement under wheel {n} (positive downward)"),
                None,
            )
            .with_nominal(nominal::DISPLACEMENT),
        );
        t.depends(
            wheel_vr(k, WheelVar::F),
            vec![wheel_vr(k, WheelVar::X), wheel_vr(k, WheelVar::Z)],
        );
        t.depends(wheel_vr(k, WheelVar::RailZ), vec![wheel_vr(k, WheelVar::X)]);
    }
    let scalars = SCALAR_OUTPUTS.iter().chain(&TWO_RAIL_OUTPUTS);
    for &(vr, ..) in scalars.filter(|o| declares_output(o.0, config.rails)) {
        t.depends(vr, Vec::new());
    }
    t.depends(VR_ITERATIONS, Vec::new());
    t.finish()
}

/// The wheel interface of the force coupling: wheel k's position and the contact force it puts
/// on the rail in, the running surface's height and vertical velocity under it and the
/// track's compliance at the contacts out.
fn force_wheels(t: &mut VariableTable, wheels: usize, rails: usize) {
    let p = Scenario::default().vehicle.static_wheel_load();
    for k in 0..wheels {
        let n = k + 1;
        let on = if rails == 2 {
            format!(
                "; wheel {n} runs on the rail wheel[{n}].rail names, by default the {}",
                rail_name(k)
            )
        } else {
            String::new()
        };
        if rails == 2 {
            let default = TrackSim::rail_of(k);
            t.push(Variable {
                name: format!("wheel[{n}].rail"),
                vr: wheel_vr(k, WheelVar::Rail),
                ty: VarType::Integer {
                    start: Some(default as i32),
                    min: Some(0),
                    max: Some(1),
                },
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                initial: Some(Initial::Exact),
                description: format!(
                    "The rail wheel {n} runs on: 0 the left rail (+y), 1 the right rail (default \
                     by wheel order, {default} for wheel {n}: odd wheels left, even wheels right, \
                     as a vehicle numbering each wheelset left then right). A structural \
                     parameter: the track is assembled for the wheels' rails, so it is fixed once \
                     Initialization Mode is left"
                ),
            });
        }
        t.push(
            real_var(
                format!("wheel[{n}].x"),
                wheel_vr(k, WheelVar::X),
                "m",
                Causality::Input,
                format!(
                    "Longitudinal position of wheel {n} on the track (0 to its length, \
                     slab.count x (slab.length + slab.joint))"
                ),
                Some(start_wheel_x(k, wheels, rails)),
            )
            .with_nominal(nominal::POSITION)
            .with_bounds(Some(0.0), None),
        );
        t.push(
            real_var(
                format!("wheel[{n}].F"),
                wheel_vr(k, WheelVar::F),
                "N",
                Causality::Input,
                format!(
                    "Contact force wheel {n} puts on the rail (positive in compression; \
                     computed by the vehicle's own contact law, 0 off the rail), held over a \
                     communication step; in Initialization Mode the static load of the static \
                     equilibrium{on}"
                ),
                Some(p),
            )
            .with_nominal(nominal::FORCE)
            .with_bounds(Some(-FORCE_MAX), Some(FORCE_MAX)),
        );
        t.push(
            real_var(
                format!("wheel[{n}].rail_z"),
                wheel_vr(k, WheelVar::RailZ),
                "m",
                Causality::Output,
                format!(
                    "Height of the running surface under wheel {n} (positive downward) where the \
                     last step ended: rail deflection under the force held over the step, plus \
                     the irregularity (in Initialization Mode: of the static equilibrium at \
                     wheel[{n}].x){on}"
                ),
                None,
            )
            .with_nominal(nominal::DISPLACEMENT),
        );
        t.push(
            real_var(
                format!("wheel[{n}].rail_vz"),
                wheel_vr(k, WheelVar::RailVz),
                "m/s",
                Causality::Output,
                format!(
                    "Vertical velocity of the running surface under wheel {n} as the wheel \
                     moves (positive downward): rail_z + rail_vz t is its height t later to \
                     first order"
                ),
                None,
            )
            .with_nominal(nominal::VELOCITY),
        );
        // Outputs of the state: the surface where the last step ended (no direct feedthrough,
        // so the pair's exchange has no loop: track, then the vehicle's force from rail_z).
        t.depends(wheel_vr(k, WheelVar::RailZ), Vec::new());
        t.depends(wheel_vr(k, WheelVar::RailVz), Vec::new());
    }
    for i in 0..wheels {
        for j in 0..wheels {
            let vr = compliance_vr(i, j);
            t.push(real_var(
                format!("wheel[{}].compliance[{}]", i + 1, j + 1),
                vr,
                "m/N",
                Causality::Output,
                format!(
                    "Track compliance d wheel[{}].rail_z / d wheel[{}].F: the running surface \
                     under wheel {} at the end of the last communication step per newton of \
                     wheel {}'s force held over it (in Initialization Mode the static \
                     compliance); exact for a step of one internal step (h <= numerics.dt)",
                    i + 1,
                    j + 1,
                    i + 1,
                    j + 1
                ),
                None,
            ));
            t.depends(vr, Vec::new());
        }
    }
}

fn discretization_number(d: Discretization) -> i32 {
    Discretization::ALL
        .iter()
        .position(|q| *q == d)
        .expect("in ALL") as i32
        + 1
}

fn spectrum_number(s: Spectrum) -> i32 {
    FMU_SPECTRA.iter().position(|q| *q == s).unwrap_or(0) as i32 + 1
}

fn pattern_number(p: Pattern) -> i32 {
    Pattern::ALL.iter().position(|q| *q == p).expect("in ALL") as i32 + 1
}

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
            model_name: "SlabTrack",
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
                model_name: "SlabTrackForceTwoRail",
                description: "CRTS I slab track with two rails on a Kelvin subgrade with an uneven settlement (contact / \
                              gapped / partial), taking the wheel-rail forces of a vehicle that owns the contact (wheel k on \
                              the rail wheel[k].rail names, by default the left rail for odd k and the right for even k) and returning the running surface's height, \
                              velocity and compliance under each wheel",
                ..Self::info()
            },
            Coupling::Force => ModelInfo {
                model_name: "SlabTrackForce",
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
        let mut config = None;
        let mut coupling = None;
        let mut rails = 1;
        let mut points = Vec::new();
        for line in text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
        {
            match line.split_once('=').map(|(k, v)| (k.trim(), v.trim())) {
                Some(("wheels", v)) => {
                    let n: usize = v.parse().map_err(|_| {
                        Failure::error(format!("wheels = {v}: expected a positive integer"))
                    })?;
                    if !(1..=400).contains(&n) {
                        return Err(Failure::error(format!("wheels = {n}: must be in [1, 400]")));
                    }
                    config = Some(Config::with_wheels(n));
                }
                Some(("coupling", v)) => {
                    coupling = Some(Coupling::parse(v).ok_or_else(|| {
                        Failure::error(format!("coupling = {v}: expected `kinematics` or `force`"))
                    })?);
                }
                Some(("rails", v)) => {
                    rails = match v {
                        "1" => 1,
                        "2" => 2,
                        _ => {
                            return Err(Failure::error(format!("rails = {v}: expected 1 or 2")));
                        }
                    };
                }
                Some(("irregularity", v)) => {
                    let point = v.split_once(',').and_then(|(x, z)| {
                        Some((x.trim().parse::<f64>().ok()?, z.trim().parse::<f64>().ok()?))
                    });
                    points.push(point.ok_or_else(|| {
                        Failure::error(format!(
                            "irregularity = {v}: expected `x, z` (two numbers, metres)"
                        ))
                    })?);
                }
                _ => {
                    return Err(Failure::error(format!(
                        "unexpected line `{line}`, expected `wheels = N`, `coupling = kinematics|force` \
                         or `irregularity = x, z`"
                    )));
                }
            }
        }
        let mut config: Config = config.ok_or_else(|| Failure::error("no `wheels = N` line"))?;
        config.coupling = coupling.unwrap_or_default();
        if rails == 2 && config.coupling != Coupling::Force {
            return Err(Failure::error(
                "rails = 2 needs coupling = force (the wheels as contact springs on two rails \
                 are not built)",
            ));
        }
        config.rails = rails;
        if !points.is_empty() {
            slabtrack::params::MeasuredProfile::from_points(PACKAGED_PROFILE, points.clone())
                .map_err(Failure::error)?;
            config.irregularity = Some(points);
        }
        Ok(config)
    }

    fn config_text(config: &Config) -> String {
        let mut text = format!(
            "# Structural configuration of this FMU (fixed when packaged).\nwheels = {}\n",
            config.wheels
        );
        if config.coupling != Coupling::Kinematics {
            text.push_str(&format!("coupling = {}\n", config.coupling.as_str()));
        }
        if config.rails != 1 {
            text.push_str(&format!("rails = {}\n", config.rails));
        }
        if let Some(points) = &config.irregularity {
            text.push_str(
                "# The measured rail irregularity of irregularity.spectrum = file: x, z in m.\n",
            );
            for (x, z) in points {
                text.push_str(&format!("irregularity = {x}, {z}\n"));
            }
        }
        text
    }

    fn variables(config: &Config) -> VariableTable {
        variables(config)
    }

    fn resource_files(_: &Config) -> Vec<(String, String)> {
        vec![("scenario.toml".into(), Scenario::default().to_toml_string())]
    }

    fn documentation(config: &Config) -> String {
        if config.coupling == Coupling::Force {
            return format!(
                "<h2>Conventions</h2>\n<p>Displacements and velocities positive downward, forces positive in compression, SI \
                 units, x along the track. N = {} wheels. This is the force coupling: the vehicle owns the wheel-rail contact. \
                 <code>wheel[k].F</code> (input) is the force wheel k puts on the rail, held over a communication step; the \
                 outputs <code>wheel[k].rail_z</code> and <code>wheel[k].rail_vz</code> are the running surface's height and \
                 velocity under the wheel where the last step ended (of the state: no direct feedthrough), measured from the \
                 static start under <code>rail_z.reference = start</code> (default). <code>wheel[i].compliance[j]</code> is \
                 d rail_z<sub>i</sub> / d F<sub>j</sub> of the last step (exact for a step of one internal step), also given by \
                 the directional derivatives; in Initialization Mode the static compliance.</p>\n\
                 <h2>Start state</h2>\n<p>In Initialization Mode the track solves its static equilibrium under the forces it \
                 is given at the wheel positions it is given and sets it moving at <code>vehicle.speed</code>. A tensile force \
                 is applied as given and reported once per wheel as a Warning. <code>numerics.discretization = modal</code> is \
                 refused.</p>\n{}",
                config.wheels,
                if config.rails == 2 {
                    "<h2>Two rails</h2>\n<p>Wheel k runs on the rail <code>wheel[k].rail</code> names (0 left, 1 right; \
                     by default by wheel order, the left rail for odd k and the right for even k), a fixed parameter: a \
                     vehicle that numbers its wheels otherwise sets each wheel's rail.</p>\n"
                } else {
                    ""
                }
            );
        }
        format!(
            "<h2>Conventions</h2>\n<p>Displacements positive downward, forces positive in compression, SI units, x along \
             the track. This FMU has N = {} wheels (<code>slabtrack fmu build --wheels N</code>).</p>\n\
             <p>Inside a communication step the track substeps uniformly with Δt ≤ <code>numerics.dt</code>; wheel k \
             moves as x(τ) = x<sub>n</sub> + v<sub>x</sub> τ (v<sub>x</sub>: secant of the x inputs between the last two \
             communication points, <code>vehicle.speed</code> before the first step) and z(τ) = z<sub>n</sub> + vz<sub>n</sub> τ. \
             After the step the current kinematics are the extrapolated end values until new inputs are set.</p>\n\
             <p><code>wheel[k].rail_z</code> = u<sub>r</sub>(x) + r(x) (the rail's deflection plus the irregularity) and \
             <code>wheel[k].F</code> = F<sub>c</sub>(z − δ<sub>k</sub> − rail_z) (the contact law of <code>track.contact_law</code>: \
             K<sub>H</sub> max(0, d) or Hertz's C<sub>H</sub> max(0, d)<sup>3/2</sup>) are evaluated from the current kinematics on the current track state: F depends directly on \
             <code>wheel[k].z</code> and <code>wheel[k].x</code>. Sample outputs after setting the inputs of the same \
             communication point to see F consistent with the new z.</p>\n\
             <h2>Start state</h2>\n<p><code>initialization = static_load</code> (default): in Initialization Mode the track \
             solves its static equilibrium under gravity with wheel k pressing on the rail at <code>wheel[k].x</code> with the \
             load P<sub>k</sub> = <code>wheel[k].static_load</code> (default 76 027.5 N, the default RailVehicle's \
             <code>vehicle.static_wheel_load</code>); <code>wheel[k].z</code> is not used, <code>wheel[k].rail_z</code> is the rail \
             displacement of that equilibrium and <code>wheel[k].F</code> = P<sub>k</sub> until the first step. At the first \
             doStep each wheel's offset δ<sub>k</sub> = z<sub>k</sub> − (rail_z + d(P<sub>k</sub>)) (d(P) the law's compression under P) \
             is fixed from the z the step starts from, and the contact law is F = F<sub>c</sub>(z − δ<sub>k</sub> − \
             rail_z) from then on. The start is therefore the static equilibrium in one pass, whatever order an \
             importer exchanges values in, for any vehicle equilibrated on a rigid rail with these wheel loads (RailVehicle \
             does so with its own <code>initialization = static_load</code>). <code>initialization = coupled</code>: the \
             equilibrium with each wheel a Hertz spring pressed to its <code>wheel[k].z</code>, for a master that iterates the \
             coupled initialization (<code>slabtrack cosim</code> sets it on both FMUs).</p>\n\
             <p>FMU states (get/set/serialize) repeat a step bit for \
             bit. <code>resources/scenario.toml</code> holds the default scenario (the parameters' start values).</p>\n",
            config.wheels
        )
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
        Ok(Outcome::Ok)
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

slabtrack_fmi_export::export_fmi2!(SlabTrackModel);
slabtrack_fmi_export::export_fmi3!(SlabTrackModel);
slabtrack_fmi_export::export_artifacts!(SlabTrackModel);
