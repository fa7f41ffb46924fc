//! The variable table of the SlabTrack FMUs: every variable once, with its value reference,
//! name, causality, variability, type, unit, start, description and the variants that declare
//! it ([`Variants`], a property of each row). The model descriptions (FMI 2 and 3), the page's
//! table in `documentation/index.html` and the tables of docs/fmi.md ([`markdown`]) are
//! generated from these rows.
//!
//! Value references: `time` 0; the scalar outputs 1–52 ([`SCALAR_OUTPUTS`]); the enumerations
//! 92–99; `envelope.file` 91; registry parameter i at `100 + i`; quantity j of wheel k (0-based) at
//! `10 000 + 10 k + j` ([`WheelVar`], [`slabtrack_fmi_export::wheels`]); the compliance entry
//! (i, j) at `100 000 + 400 i + j`.

use serde::{Deserialize, Serialize};
use slabtrack::outputs::{self, Output};
use slabtrack::params::interface::{DISPLACEMENT_MAX, FORCE_MAX, VELOCITY_MAX};
use slabtrack::{
    ContactLaw, Discretization, ParamKind, Pattern, RailTheory, Scenario, Spectrum, TrackSim,
    nominal,
};
use slabtrack_fmi_export::description::DocRow;
use slabtrack_fmi_export::wheels::compliance_vr;
use slabtrack_fmi_export::{Causality, Initial, VarType, Variability, Variable, VariableTable};

use crate::config::{Config, Variant};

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
/// Value reference of `envelope.file` (one rail).
pub const VR_ENVELOPE_FILE: u32 = 91;
/// Value reference of the first registry parameter (`100 + index into Scenario::specs()`).
pub const VR_PARAM0: u32 = 100;
/// Value reference of `solver.iterations`.
pub const VR_ITERATIONS: u32 = 13;
/// Value reference of the first of the structure's outputs ([`outputs::STRUCTURE`]).
pub const VR_STRUCTURE0: u32 = 19;
/// Value reference of the last of the structure's outputs.
pub const VR_STRUCTURE_LAST: u32 = 34;
/// Value reference of the first of the structure's outputs at rest under gravity alone
/// ([`outputs::STRUCTURE_STATIC`]).
pub const VR_STRUCTURE_STATIC0: u32 = 35;
/// Value reference of the last of the structure's outputs at rest.
pub const VR_STRUCTURE_STATIC_LAST: u32 = 50;
/// Value reference of `probe.slab.roll` (two rails).
pub const VR_SLAB_ROLL: u32 = 51;
/// Value reference of `probe.base.roll` (two rails).
pub const VR_BASE_ROLL: u32 = 52;

/// The spectra an importer chooses by number (1, 2, …); the last, a measured profile, is the
/// one the FMU was packaged with ([`Config::irregularity`]).
pub const FMU_SPECTRA: [Spectrum; 5] = [
    Spectrum::None,
    Spectrum::ChineseHsr,
    Spectrum::GermanLow,
    Spectrum::GermanHigh,
    Spectrum::Measured,
];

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

impl WheelVar {
    /// Every quantity, in value-reference order.
    pub const ALL: [WheelVar; 8] = [
        WheelVar::X,
        WheelVar::Z,
        WheelVar::Vz,
        WheelVar::F,
        WheelVar::RailZ,
        WheelVar::StaticLoad,
        WheelVar::RailVz,
        WheelVar::Rail,
    ];
}

/// The value reference of quantity `q` of wheel `k` (0-based).
pub fn wheel_vr(k: usize, q: WheelVar) -> u32 {
    slabtrack_fmi_export::wheels::vr(k, q as u32)
}

/// Wheel (0-based) and quantity of a per-wheel value reference.
pub fn decode_wheel(vr: u32) -> Option<(usize, WheelVar)> {
    let (k, j) = slabtrack_fmi_export::wheels::split(vr)?;
    Some((k, *WheelVar::ALL.get(j as usize)?))
}

/// A set of [`Variant`]s: those that declare a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Variants(u8);

impl Variants {
    /// Every variant.
    pub const ALL: Variants = Variants(0b111);
    /// SlabTrack only (the track owns the contact).
    pub const KINEMATIC: Variants = Variants(0b001);
    /// The force coupling, on one rail or two.
    pub const FORCE: Variants = Variants(0b110);
    /// The one-rail track (SlabTrack and SlabTrackForce).
    pub const ONE_RAIL: Variants = Variants(0b011);
    /// The two-rail track (SlabTrackForceTwoRail).
    pub const TWO_RAIL: Variants = Variants(0b100);

    /// Whether `v` is in the set.
    pub const fn contains(self, v: Variant) -> bool {
        let bit = match v {
            Variant::Kinematic => 0b001,
            Variant::Force => 0b010,
            Variant::ForceTwoRail => 0b100,
        };
        self.0 & bit != 0
    }
}

/// A scalar output: a quantity of [`slabtrack::outputs`] (named and described there, or
/// described as read on the two-rail track's whole cross-section).
#[derive(Debug, Clone, Copy)]
pub struct ScalarOutput {
    /// Value reference.
    pub vr: u32,
    /// Name, unit and description.
    pub output: Output,
    /// The variants that declare it.
    pub declared: Variants,
}

const fn one_rail(vr: u32, output: Output) -> ScalarOutput {
    ScalarOutput {
        vr,
        output,
        declared: Variants::ONE_RAIL,
    }
}

/// The output `output` declared by every variant, described alike.
const fn every(vr: u32, output: Output) -> ScalarOutput {
    ScalarOutput {
        vr,
        output,
        declared: Variants::ALL,
    }
}

/// The output `o` read on the two-rail track, described as `description`.
const fn two_rail(vr: u32, o: Output, description: &'static str) -> ScalarOutput {
    ScalarOutput {
        vr,
        output: Output { description, ..o },
        declared: Variants::TWO_RAIL,
    }
}

/// Every real scalar output, one row per description: the structure's assessment (during the
/// passage and at rest) on either track (on two rails the largest over both rails or both
/// edges), the roll angles of the two-rail one only, and the rest is read on the two-rail
/// track's whole cross-section.
pub const SCALAR_OUTPUTS: [ScalarOutput; 68] = {
    use outputs::{ASSESSMENT as A, PROBE as P, STRUCTURE as S, STRUCTURE_STATIC as T, ZONE as Z};
    [
        one_rail(1, Z[0]),
        two_rail(
            1,
            Z[0],
            "Share of the settlement zone's subgrade points, along the track and across the width, where the base bears",
        ),
        one_rail(2, Z[1]),
        two_rail(
            2,
            Z[1],
            "Subgrade reaction inside the settlement zone, over the full width (both rails)",
        ),
        one_rail(3, Z[2]),
        two_rail(
            3,
            Z[2],
            "Largest gap between base and settled subgrade over the zone's points along and across the width",
        ),
        one_rail(4, P[0]),
        two_rail(4, P[0], "Left rail's displacement at probe.x"),
        one_rail(5, P[1]),
        two_rail(5, P[1], "Left rail's velocity at probe.x"),
        one_rail(6, P[2]),
        two_rail(6, P[2], "Left rail's acceleration at probe.x"),
        one_rail(7, P[3]),
        two_rail(
            7,
            P[3],
            "Slab displacement at probe.x under the left rail's fastener row",
        ),
        one_rail(8, P[4]),
        two_rail(
            8,
            P[4],
            "Slab velocity at probe.x under the left rail's fastener row",
        ),
        one_rail(9, P[5]),
        two_rail(
            9,
            P[5],
            "Slab acceleration at probe.x under the left rail's fastener row",
        ),
        one_rail(10, P[6]),
        two_rail(
            10,
            P[6],
            "Concrete base displacement at probe.x under the left rail's fastener row",
        ),
        one_rail(11, P[7]),
        two_rail(
            11,
            P[7],
            "Concrete base velocity at probe.x under the left rail's fastener row",
        ),
        one_rail(12, P[8]),
        two_rail(
            12,
            P[8],
            "Concrete base acceleration at probe.x under the left rail's fastener row",
        ),
        one_rail(14, A[0]),
        two_rail(
            14,
            A[0],
            "Stress at the base-subgrade interface at probe.x under the left rail (compression positive; \
               the Kelvin law over the base width, switched by the pattern inside the zone)",
        ),
        one_rail(15, A[1]),
        two_rail(
            15,
            A[1],
            "Largest stress at the base-subgrade interface over the settlement zone's points along and \
               across the width",
        ),
        one_rail(16, A[2]),
        two_rail(
            16,
            A[2],
            "Largest displacement of either rail over the settlement zone's points",
        ),
        one_rail(17, A[3]),
        two_rail(
            17,
            A[3],
            "Largest slab displacement under either rail's fastener row over the settlement zone's points",
        ),
        one_rail(18, A[4]),
        two_rail(
            18,
            A[4],
            "Largest base displacement over the settlement zone's points along and across the width \
               (the edges included)",
        ),
        every(19, S[0]),
        every(20, S[1]),
        every(21, S[2]),
        every(22, S[3]),
        every(23, S[4]),
        every(24, S[5]),
        every(25, S[6]),
        every(26, S[7]),
        every(27, S[8]),
        every(28, S[9]),
        every(29, S[10]),
        every(30, S[11]),
        every(31, S[12]),
        every(32, S[13]),
        every(33, S[14]),
        every(34, S[15]),
        every(35, T[0]),
        every(36, T[1]),
        every(37, T[2]),
        every(38, T[3]),
        every(39, T[4]),
        every(40, T[5]),
        every(41, T[6]),
        every(42, T[7]),
        every(43, T[8]),
        every(44, T[9]),
        every(45, T[10]),
        every(46, T[11]),
        every(47, T[12]),
        every(48, T[13]),
        every(49, T[14]),
        every(50, T[15]),
        ScalarOutput {
            vr: VR_SLAB_ROLL,
            output: Output {
                name: "probe.slab.roll",
                unit: "rad",
                description: "Roll angle of the slab at probe.x (positive with the left side down)",
            },
            declared: Variants::TWO_RAIL,
        },
        ScalarOutput {
            vr: VR_BASE_ROLL,
            output: Output {
                name: "probe.base.roll",
                unit: "rad",
                description: "Roll angle of the concrete base at probe.x (positive with the left side down)",
            },
            declared: Variants::TWO_RAIL,
        },
    ]
};

/// Where a wheel variable's start value comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum WheelStart {
    /// None (an output).
    None,
    /// The default train's wheel positions ([`start_wheel_x`]).
    Position,
    /// The static wheel load pressed into the contact and the rail ([`default_wheel_z`]).
    Seated,
    /// Zero.
    Zero,
    /// The default vehicle's static wheel load.
    StaticLoad,
    /// The rail by wheel order ([`TrackSim::rail_of`]).
    RailByOrder,
}

/// One variable of every wheel. `{n}` in the description is the wheel's number (from 1),
/// `{on}` the two-rail track's note of the wheel's rail, `{rail}` its default rail.
#[derive(Debug, Clone, Copy)]
struct WheelRow {
    q: WheelVar,
    causality: Causality,
    /// A real variable with this unit, or (`None`) an Integer.
    unit: Option<&'static str>,
    description: &'static str,
    start: WheelStart,
    nominal: Option<f64>,
    bounds: (Option<f64>, Option<f64>),
    /// The wheel's inputs the output depends on directly.
    depends: &'static [WheelVar],
    declared: Variants,
}

/// Every wheel variable of every variant.
const WHEEL_ROWS: [WheelRow; 10] = [
    WheelRow {
        q: WheelVar::X,
        causality: Causality::Input,
        unit: Some("m"),
        description: "Longitudinal position of wheel {n} on the track (0 to its length, \
                      slab.count x (slab.length + slab.joint))",
        start: WheelStart::Position,
        nominal: Some(nominal::POSITION),
        bounds: (Some(0.0), None),
        depends: &[],
        declared: Variants::ALL,
    },
    WheelRow {
        q: WheelVar::Z,
        causality: Causality::Input,
        unit: Some("m"),
        description: "Vertical displacement of wheel {n} (positive downward, at most 1 m either way)",
        start: WheelStart::Seated,
        nominal: Some(nominal::DISPLACEMENT),
        bounds: (Some(-DISPLACEMENT_MAX), Some(DISPLACEMENT_MAX)),
        depends: &[],
        declared: Variants::KINEMATIC,
    },
    WheelRow {
        q: WheelVar::Vz,
        causality: Causality::Input,
        unit: Some("m/s"),
        description: "Vertical velocity of wheel {n} (extrapolates z inside a step; at most 150 m/s \
                      either way)",
        start: WheelStart::Zero,
        nominal: Some(nominal::VELOCITY),
        bounds: (Some(-VELOCITY_MAX), Some(VELOCITY_MAX)),
        depends: &[],
        declared: Variants::KINEMATIC,
    },
    WheelRow {
        q: WheelVar::F,
        causality: Causality::Output,
        unit: Some("N"),
        description: "Wheel-rail contact force of wheel {n} (positive in compression; the contact \
                      pushes only, so never below 0)",
        start: WheelStart::None,
        nominal: Some(nominal::FORCE),
        bounds: (Some(0.0), None),
        depends: &[WheelVar::X, WheelVar::Z],
        declared: Variants::KINEMATIC,
    },
    WheelRow {
        q: WheelVar::StaticLoad,
        causality: Causality::Parameter,
        unit: Some("N"),
        description: "Static load of wheel {n} (initialization = static_load): the default vehicle's, \
                      RailVehicle's output vehicle.static_wheel_load for its parameters",
        start: WheelStart::StaticLoad,
        nominal: Some(nominal::FORCE),
        bounds: (Some(0.0), Some(FORCE_MAX)),
        depends: &[],
        declared: Variants::KINEMATIC,
    },
    WheelRow {
        q: WheelVar::RailZ,
        causality: Causality::Output,
        unit: Some("m"),
        description: "Rail displacement under wheel {n} (positive downward)",
        start: WheelStart::None,
        nominal: Some(nominal::DISPLACEMENT),
        bounds: (None, None),
        depends: &[WheelVar::X],
        declared: Variants::KINEMATIC,
    },
    WheelRow {
        q: WheelVar::Rail,
        causality: Causality::Parameter,
        unit: None,
        description: "The rail wheel {n} runs on: 0 the left rail (+y), 1 the right rail (default \
                      by wheel order, {rail} for wheel {n}: odd wheels left, even wheels right, \
                      as a vehicle numbering each wheelset left then right). A structural \
                      parameter: the track is assembled for the wheels' rails, so it is fixed once \
                      Initialization Mode is left",
        start: WheelStart::RailByOrder,
        nominal: None,
        bounds: (Some(0.0), Some(1.0)),
        depends: &[],
        declared: Variants::TWO_RAIL,
    },
    WheelRow {
        q: WheelVar::F,
        causality: Causality::Input,
        unit: Some("N"),
        description: "Contact force wheel {n} puts on the rail (positive in compression; \
                      computed by the vehicle's own contact law, 0 off the rail), held over a \
                      communication step; in Initialization Mode the static load of the static \
                      equilibrium{on}",
        start: WheelStart::StaticLoad,
        nominal: Some(nominal::FORCE),
        bounds: (Some(-FORCE_MAX), Some(FORCE_MAX)),
        depends: &[],
        declared: Variants::FORCE,
    },
    WheelRow {
        q: WheelVar::RailZ,
        causality: Causality::Output,
        unit: Some("m"),
        description: "Height of the running surface under wheel {n} (positive downward) where the \
                      last step ended: rail deflection under the force held over the step, plus \
                      the irregularity (in Initialization Mode: of the static equilibrium at \
                      wheel[{n}].x){on}",
        start: WheelStart::None,
        nominal: Some(nominal::DISPLACEMENT),
        bounds: (None, None),
        // Of the state: the surface where the last step ended (no direct feedthrough, so the
        // pair's exchange has no loop: track, then the vehicle's force from rail_z).
        depends: &[],
        declared: Variants::FORCE,
    },
    WheelRow {
        q: WheelVar::RailVz,
        causality: Causality::Output,
        unit: Some("m/s"),
        description: "Vertical velocity of the running surface under wheel {n} as the wheel \
                      moves (positive downward): rail_z + rail_vz t is its height t later to \
                      first order",
        start: WheelStart::None,
        nominal: Some(nominal::VELOCITY),
        bounds: (None, None),
        depends: &[],
        declared: Variants::FORCE,
    },
];

/// The force coupling's compliance entry (i, j), `{i}` and `{j}` its wheels' numbers.
const COMPLIANCE_DESCRIPTION: &str = "Track compliance d wheel[{i}].rail_z / d wheel[{j}].F: the \
     running surface under wheel {i} at the end of the last communication step per newton of \
     wheel {j}'s force held over it (in Initialization Mode the static compliance); exact for a \
     step of one internal step (h <= numerics.dt)";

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
pub(crate) fn default_rails(n: usize) -> Vec<usize> {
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
pub(crate) fn start_wheel_x(k: usize, n: usize, rails: usize) -> f64 {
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
pub(crate) fn default_wheel_z() -> f64 {
    let d = Scenario::default();
    let p = d.vehicle.static_wheel_load();
    let k = d.track.fastener_stiffness / d.track.fastener_spacing;
    let beta = (k / (4.0 * d.track.rail_ei)).powf(0.25);
    p / d.track.contact_stiffness + p * beta / (2.0 * k)
}

/// The FMI number (from 1) of a discretization.
pub fn discretization_number(d: Discretization) -> i32 {
    Discretization::ALL
        .iter()
        .position(|q| *q == d)
        .expect("in ALL") as i32
        + 1
}

/// The FMI number (from 1) of a spectrum ([`FMU_SPECTRA`]).
pub fn spectrum_number(s: Spectrum) -> i32 {
    FMU_SPECTRA.iter().position(|q| *q == s).unwrap_or(0) as i32 + 1
}

/// The FMI number (from 1) of a support pattern.
pub fn pattern_number(p: Pattern) -> i32 {
    Pattern::ALL.iter().position(|q| *q == p).expect("in ALL") as i32 + 1
}

fn items(list: &[(&str, &str)]) -> Vec<(String, String)> {
    list.iter()
        .map(|(n, d)| (n.to_string(), d.to_string()))
        .collect()
}

/// The parameters that are not of the registry, with the variants that declare each: the
/// enumerations.
fn enumerations(defaults: &Scenario) -> [(Variable, Variants); 8] {
    [
        (
            Variable::enumeration_parameter(
                "input.timing",
                VR_TIMING,
                "InputTiming",
                items(&[
                    (
                        "start",
                        "Inputs hold at the communication point; z is extrapolated with vz",
                    ),
                    (
                        "end",
                        "Inputs are the wheel kinematics at the end of the step",
                    ),
                ]),
                Timing::Start as i32,
                "When the wheel inputs set before a step hold: start (the FMI reading, \
                 default; for Jacobi coupling) or end (end-of-step values, as a Gauss-Seidel or \
                 iterative master passes them after stepping the vehicle)",
            ),
            Variants::ALL,
        ),
        (
            Variable::enumeration_parameter(
                "initialization",
                VR_INITIALIZATION,
                "Initialization",
                items(&[
                    (
                        "static_load",
                        "Static equilibrium under wheel[k].static_load; F(0) = static load in one pass",
                    ),
                    (
                        "coupled",
                        "Static equilibrium with the wheels pressed to their z (iterating masters)",
                    ),
                ]),
                Initialization::StaticLoad as i32,
                "Start state: static_load (default; the static equilibrium under \
                 wheel[k].static_load at the given wheel x, each wheel's z offset taken at the first \
                 step so that F(0) is the static load in any importer) or coupled (the equilibrium \
                 with the wheels pressed to their z inputs, for a master that iterates the coupled \
                 initialization; slabtrack cosim sets it)",
            ),
            Variants::KINEMATIC,
        ),
        (
            Variable::enumeration_parameter(
                "settlement.pattern",
                VR_PATTERN,
                "Pattern",
                items(&[
                    (
                        "contact",
                        "Bilateral support measured from the settled surface",
                    ),
                    ("gapped", "No support over the settlement zone"),
                    (
                        "partial",
                        "Unilateral support, the trial-iterate contact algorithm",
                    ),
                ]),
                pattern_number(defaults.pattern()),
                format!(
                    "Support pattern in the settlement zone: contact / gapped / partial (default {})",
                    defaults.pattern().as_str()
                ),
            ),
            Variants::ALL,
        ),
        (
            Variable::enumeration_parameter(
                "numerics.discretization",
                VR_DISCRETIZATION,
                "Discretization",
                items(&[
                    (
                        "fe",
                        "Hermite finite elements: cost per step linear in the track's length",
                    ),
                    ("modal", "The paper's modal superposition, the reference"),
                ]),
                discretization_number(defaults.numerics.discretization),
                format!(
                    "How rail, slabs and base are discretized: fe / modal (default {})",
                    defaults.numerics.discretization.as_str()
                ),
            ),
            Variants::ALL,
        ),
        (
            Variable::enumeration_parameter(
                "irregularity.spectrum",
                VR_SPECTRUM,
                "Spectrum",
                items(&[
                    ("none", "A smooth rail"),
                    (
                        "cn-hsr",
                        "Chinese high-speed ballastless track spectrum, vertical profile",
                    ),
                    ("de-low", "German high-speed spectrum, low interference"),
                    ("de-high", "German high-speed spectrum, high interference"),
                    (
                        "file",
                        "The measured profile packaged with this FMU (slabtrack fmu build \
                         --irregularity FILE.csv); refused by an FMU packaged without one",
                    ),
                ]),
                spectrum_number(defaults.irregularity.spectrum),
                "The rail's vertical irregularity, sampled with irregularity.seed over \
                 irregularity.lambda_min to lambda_max: none / cn-hsr / de-low / de-high",
            ),
            Variants::ALL,
        ),
        (
            Variable::enumeration_parameter(
                "contact.law",
                VR_CONTACT_LAW,
                "ContactLaw",
                ContactLaw::items(),
                defaults.track.contact_law.position() as i32 + 1,
                "Wheel-rail contact law: linear / hertz-conical / hertz-worn (R = \
                 contact.wheel_radius)",
            ),
            Variants::ALL,
        ),
        (
            Variable::enumeration_parameter(
                "rail.theory",
                VR_RAIL_THEORY,
                "RailTheory",
                RailTheory::items(),
                defaults.track.rail_theory.position() as i32 + 1,
                "The rail's beam theory: euler / timoshenko (numerics.discretization = fe)",
            ),
            Variants::ALL,
        ),
        (
            Variable::enumeration_parameter(
                "rail_z.reference",
                VR_RAIL_REFERENCE,
                "RailReference",
                items(&[
                    (
                        "start",
                        "rail_z less each wheel's running surface in the static start: 0 at t = 0",
                    ),
                    ("absolute", "rail_z the running surface's height itself"),
                ]),
                1,
                "What wheel[k].rail_z is measured from: start (default; the running surface less its \
                 height under wheel k in the static equilibrium the run starts from, so a vehicle \
                 seated on a rigid rail with its static loads is in equilibrium with the track in \
                 one pass of any importer) or absolute (the height itself, for a vehicle that seats \
                 itself on rail_z in an iterated initialization)",
            ),
            Variants::FORCE,
        ),
    ]
}

/// `envelope.file`: where the envelopes along the track are written at terminate.
fn envelope_file() -> Variable {
    Variable {
        name: "envelope.file".into(),
        vr: VR_ENVELOPE_FILE,
        ty: VarType::String {
            start: String::new(),
        },
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        description: "Where to write envelope.csv, the envelopes along the track over the run \
                      (each moment, the mortar pressure, the fastener forces and the gap at \
                      every node or zone point, least, largest and static), at terminate: a \
                      path, relative to the importer's working directory; empty (default): \
                      none. Finite elements only (numerics.discretization = fe); on two rails each \
                      band over both rails or both edges, the slab's and the base's moments the \
                      full section's"
            .into(),
    }
}

fn time() -> Variable {
    Variable {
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
    }
}

fn iterations() -> Variable {
    Variable {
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
    }
}

/// A real variable of `causality` with the variability and initial FMI gives it.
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

/// The registry parameter `i` as a variable, its start the default's.
fn registry_param(i: usize, defaults: &Scenario) -> Variable {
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
    Variable {
        name: s.name.to_string(),
        vr: VR_PARAM0 + i as u32,
        ty,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        description: s.description.to_string(),
    }
}

impl WheelRow {
    /// The row's variable for wheel `k` (0-based) of `config`.
    fn variable(&self, k: usize, config: &Config) -> Variable {
        let n = (k + 1).to_string();
        let on = if config.rails == 2 {
            format!(
                "; wheel {n} runs on the rail wheel[{n}].rail names, by default the {}",
                rail_name(k)
            )
        } else {
            String::new()
        };
        let description = self
            .description
            .replace("{n}", &n)
            .replace("{on}", &on)
            .replace("{rail}", &TrackSim::rail_of(k).to_string());
        let name = format!("wheel[{n}].{}", self.suffix());
        let vr = wheel_vr(k, self.q);
        let start = match self.start {
            WheelStart::None => None,
            WheelStart::Position => Some(start_wheel_x(k, config.wheels, config.rails)),
            WheelStart::Seated => Some(default_wheel_z()),
            WheelStart::Zero => Some(0.0),
            WheelStart::StaticLoad => Some(Scenario::default().vehicle.static_wheel_load()),
            WheelStart::RailByOrder => Some(TrackSim::rail_of(k) as f64),
        };
        let Some(unit) = self.unit else {
            return Variable {
                name,
                vr,
                ty: VarType::Integer {
                    start: start.map(|s| s as i32),
                    min: self.bounds.0.map(|b| b as i32),
                    max: self.bounds.1.map(|b| b as i32),
                },
                causality: self.causality,
                variability: Variability::Fixed,
                initial: Some(Initial::Exact),
                description,
            };
        };
        let mut v = real_var(name, vr, unit, self.causality, description, start);
        if let Some(scale) = self.nominal {
            v = v.with_nominal(scale);
        }
        if self.bounds != (None, None) {
            v = v.with_bounds(self.bounds.0, self.bounds.1);
        }
        v
    }

    /// The part of the name after `wheel[k].`.
    fn suffix(&self) -> &'static str {
        match self.q {
            WheelVar::X => "x",
            WheelVar::Z => "z",
            WheelVar::Vz => "vz",
            WheelVar::F => "F",
            WheelVar::RailZ => "rail_z",
            WheelVar::StaticLoad => "static_load",
            WheelVar::RailVz => "rail_vz",
            WheelVar::Rail => "rail",
        }
    }
}

/// The variable table for `config` (the one source of truth for both model descriptions):
/// the rows its variant declares.
pub fn variables(config: &Config) -> VariableTable {
    let variant = config.variant();
    let defaults = config.scenario();
    let mut t = VariableTable::default();
    t.push(time());
    for o in SCALAR_OUTPUTS
        .iter()
        .filter(|o| o.declared.contains(variant))
    {
        t.push(real_var(
            o.output.name.into(),
            o.vr,
            o.output.unit,
            Causality::Output,
            o.output.description.into(),
            None,
        ));
        t.depends(o.vr, Vec::new());
    }
    t.push(iterations());
    t.depends(VR_ITERATIONS, Vec::new());
    for (v, declared) in enumerations(&defaults) {
        if declared.contains(variant) {
            t.push(v);
        }
    }
    t.push(envelope_file());
    for i in track_params() {
        t.push(registry_param(i, &defaults));
    }
    for k in 0..config.wheels {
        for row in WHEEL_ROWS.iter().filter(|r| r.declared.contains(variant)) {
            t.push(row.variable(k, config));
            if row.causality == Causality::Output {
                let depends = row.depends.iter().map(|&q| wheel_vr(k, q)).collect();
                t.depends(wheel_vr(k, row.q), depends);
            }
        }
    }
    if variant != Variant::Kinematic {
        for i in 0..config.wheels {
            for j in 0..config.wheels {
                let vr = compliance_vr(i, j);
                let description = COMPLIANCE_DESCRIPTION
                    .replace("{i}", &(i + 1).to_string())
                    .replace("{j}", &(j + 1).to_string());
                t.push(real_var(
                    format!("wheel[{}].compliance[{}]", i + 1, j + 1),
                    vr,
                    "m/N",
                    Causality::Output,
                    description,
                    None,
                ));
                t.depends(vr, Vec::new());
            }
        }
    }
    if variant == Variant::ForceTwoRail {
        // Each FMI 3 terminal names its wheel's rail.
        t.wheel_rails = default_rails(config.wheels);
    }
    t.finish()
}

/// The variables of `variant` as rows of docs/fmi.md's table: one row per wheel variable
/// (wheel k), the registry's parameters in one row.
pub fn markdown(variant: Variant) -> String {
    let config = match variant {
        Variant::Kinematic => Config::with_wheels(4),
        Variant::Force => Config::force(4),
        Variant::ForceTwoRail => Config::force_two_rails(8),
    };
    let table = variables(&config);
    let mut rows = Vec::new();
    let mut wheel_rows = Vec::new();
    let mut grouped = false;
    for v in &table.variables {
        if v.vr >= slabtrack_fmi_export::wheels::VR0 {
            continue;
        }
        if v.vr >= VR_PARAM0 && !grouped {
            grouped = true;
            let count = track_params().count();
            rows.push(DocRow::group(
                &format!("the track's {count} parameters of [parameters.md](parameters.md)"),
                "100 + registry index",
                v,
                "their own, with their units, ranges and defaults",
            ));
        } else if v.vr < VR_PARAM0 {
            rows.push(DocRow::of(v, &table));
        }
    }
    let mut declared: Vec<&WheelRow> = WHEEL_ROWS
        .iter()
        .filter(|r| r.declared.contains(variant))
        .collect();
    declared.sort_by_key(|r| r.q as u32);
    for row in declared {
        let v = row.variable(0, &config);
        let description = row
            .description
            .replace("wheel[{n}]", "wheel[k]")
            .replace("{n}", "k")
            .replace(
                "{on}",
                "; wheel k runs on the rail wheel[k].rail names, by default the left rail \
                 (track rail 0) for odd k and the right (track rail 1) for even k",
            )
            .replace("{rail}", "0 or 1");
        let start = match row.start {
            WheelStart::Position => "the default train's position".to_string(),
            WheelStart::RailByOrder => "by wheel order".to_string(),
            _ => String::new(),
        };
        let mut r = DocRow::of(&v, &table);
        r.name = format!("wheel[k].{}", row.suffix());
        r.vr = format!("10000 + 10 (k − 1) + {}", row.q as u32);
        if !start.is_empty() {
            r.start = start;
        }
        r.description = description;
        r.depends = row
            .depends
            .iter()
            .map(|&q| {
                format!(
                    "wheel[k].{}",
                    WHEEL_ROWS
                        .iter()
                        .find(|w| w.q == q)
                        .expect("a row")
                        .suffix()
                )
            })
            .collect::<Vec<_>>()
            .join(", ");
        wheel_rows.push(r);
    }
    if variant != Variant::Kinematic {
        let v = table
            .get(compliance_vr(0, 0))
            .expect("the force coupling declares the compliance");
        let mut r = DocRow::of(v, &table);
        r.name = "wheel[i].compliance[j]".into();
        r.vr = "100000 + 400 (i − 1) + (j − 1)".into();
        r.description = COMPLIANCE_DESCRIPTION
            .replace("{i}", "i")
            .replace("{j}", "j");
        wheel_rows.push(r);
    }
    rows.extend(wheel_rows);
    slabtrack_fmi_export::description::markdown_table(&rows)
}
