//! The variable table of the RailVehicle FMUs: every variable once, with its value reference,
//! name, causality, variability, type, unit, start, description and the variants that declare
//! it ([`Variants`], a property of each row). The model descriptions (FMI 2 and 3), the page's
//! table in `documentation/index.html` and the tables of docs/fmi.md ([`markdown`]) are
//! generated from these rows.
//!
//! Value references: `time` 0; `vehicle.static_wheel_load` 90; the enumerations 94–98;
//! registry parameter i at `100 + i`; car c's body outputs at `1000 + 10 c + j`, bogie i's at
//! `2000 + 10 i + j`; quantity j of wheel k (0-based) at `10 000 + 10 k + j` ([`WheelVar`],
//! [`slabtrack_fmi_export::wheels`]); under the force coupling wheel k's z and vz at
//! `30 000 + 10 k + j`.

use serde::{Deserialize, Serialize};
use slabtrack::params::interface::{DISPLACEMENT_MAX, FORCE_MAX, VELOCITY_MAX};
use slabtrack::{ContactLaw, ParamKind, Scenario, nominal};
use slabtrack_fmi_export::description::DocRow;
use slabtrack_fmi_export::{Causality, Initial, VarType, Variability, Variable, VariableTable};

use crate::config::{Config, Variant};

/// Value reference of `input.timing` (SlabTrack's too).
pub const VR_TIMING: u32 = 98;
/// Value reference of wheel k's z (j = 3) and vz (j = 4) under the force coupling:
/// `30 000 + 10 k + j`, outside the wheel layout, so that the wheel–rail terminal of the
/// force coupling holds what the track exchanges only.
pub const VR_FORCE_KINEMATICS0: u32 = 30_000;
/// Value reference of the first registry parameter (`100 + index into Scenario::specs()`).
pub const VR_PARAM0: u32 = 100;
/// Value reference of car c's first body output: `1000 + 10 c + j` (z, a, pitch, and roll
/// with the roll car).
pub const VR_CARBODY0: u32 = 1000;
/// Value reference of bogie i's first output: `2000 + 10 i + j` (z, a, and roll with the roll
/// car).
pub const VR_BOGIE0: u32 = 2000;
/// Value reference of `vehicle.static_wheel_load`.
pub const VR_STATIC_LOAD: u32 = 90;
/// Value reference of `initialization`.
pub const VR_INITIALIZATION: u32 = 97;
/// Value reference of `contact.law` (SlabTrack's too).
pub const VR_CONTACT_LAW: u32 = 94;

/// When the rail inputs set before a `doStep(t, h)` hold (the force coupling).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Timing {
    /// At the communication point t: the rail is extrapolated with `wheel[k].rail_vz`.
    Start = 1,
    /// At the end of the step: the rail moves linearly from where the last step ended to the
    /// inputs; `wheel[k].rail_vz` is not used.
    End = 2,
}

/// Where the wheels are seated in Initialization Mode (the `initialization` parameter).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Initialization {
    /// On a rigid rail: `wheel[k].rail_z` is not used.
    StaticLoad = 1,
    /// On the rail displacements `wheel[k].rail_z`.
    Coupled = 2,
}

/// Per-wheel quantities, in value-reference order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WheelVar {
    /// `wheel[k].F` (input).
    F = 0,
    /// `wheel[k].rail_z` (input).
    RailZ = 1,
    /// `wheel[k].x` (output).
    X = 2,
    /// `wheel[k].z` (output).
    Z = 3,
    /// `wheel[k].vz` (output).
    Vz = 4,
    /// `wheel[k].rail_vz` (input of the force coupling).
    RailVz = 5,
}

impl WheelVar {
    /// Every quantity, in value-reference order.
    pub const ALL: [WheelVar; 6] = [
        WheelVar::F,
        WheelVar::RailZ,
        WheelVar::X,
        WheelVar::Z,
        WheelVar::Vz,
        WheelVar::RailVz,
    ];

    /// The part of the name after `wheel[k].`.
    pub fn suffix(self) -> &'static str {
        match self {
            WheelVar::F => "F",
            WheelVar::RailZ => "rail_z",
            WheelVar::X => "x",
            WheelVar::Z => "z",
            WheelVar::Vz => "vz",
            WheelVar::RailVz => "rail_vz",
        }
    }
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

/// Value reference of wheel k's z or vz under the force coupling.
pub fn force_kinematics_vr(k: usize, q: WheelVar) -> u32 {
    VR_FORCE_KINEMATICS0 + 10 * k as u32 + q as u32
}

/// Wheel k's z or vz of a force-coupling value reference.
pub fn decode_force_kinematics(vr: u32) -> Option<(usize, WheelVar)> {
    let rel = vr.checked_sub(VR_FORCE_KINEMATICS0)?;
    let q = match rel % 10 {
        3 => WheelVar::Z,
        4 => WheelVar::Vz,
        _ => return None,
    };
    Some(((rel / 10) as usize, q))
}

/// A set of [`Variant`]s: those that declare a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Variants(u8);

impl Variants {
    /// Every variant.
    pub const ALL: Variants = Variants(0b1111);
    /// The track owns the contact (RailVehicle, RailVehicleRoll).
    pub const KINEMATIC: Variants = Variants(0b0101);
    /// The vehicle owns the contact (RailVehicleForce, RailVehicleRollForce).
    pub const FORCE: Variants = Variants(0b1010);
    /// The roll car (RailVehicleRoll, RailVehicleRollForce).
    pub const ROLL: Variants = Variants(0b1100);

    /// Whether `v` is in the set.
    pub const fn contains(self, v: Variant) -> bool {
        let bit = match v {
            Variant::Vertical => 0b0001,
            Variant::Force => 0b0010,
            Variant::Roll => 0b0100,
            Variant::RollForce => 0b1000,
        };
        self.0 & bit != 0
    }
}

/// One output of every carbody or bogie: its quantity index j, name suffix, unit, what it is.
type BodyRow = (u32, &'static str, &'static str, &'static str, Variants);

/// The outputs of each carbody, `1000 + 10 c + j`.
const CARBODY_ROWS: [BodyRow; 4] = [
    (0, "z", "m", "bounce", Variants::ALL),
    (1, "a", "m/s2", "vertical acceleration", Variants::ALL),
    (2, "pitch", "rad", "pitch", Variants::ALL),
    (
        3,
        "roll",
        "rad",
        "roll (positive left side down)",
        Variants::ROLL,
    ),
];

/// The outputs of each bogie, `2000 + 10 i + j`.
const BOGIE_ROWS: [BodyRow; 3] = [
    (0, "z", "m", "bounce", Variants::ALL),
    (1, "a", "m/s2", "vertical acceleration", Variants::ALL),
    (
        2,
        "roll",
        "rad",
        "roll (positive left side down)",
        Variants::ROLL,
    ),
];

/// Where a wheel variable's value reference lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Layout {
    /// In the wheel's block, `10 000 + 10 k + j`.
    Wheel,
    /// Outside it, `30 000 + 10 k + j` (the force coupling's wheel z and vz).
    ForceKinematics,
}

/// One variable of every wheel. `{n}` in the description is the wheel's number (from 1),
/// `{side}` the roll car's note of its rail.
#[derive(Debug, Clone, Copy)]
struct WheelRow {
    q: WheelVar,
    layout: Layout,
    causality: Causality,
    unit: &'static str,
    description: &'static str,
    /// Start of an input: the static wheel load (`true`) or zero.
    start_static_load: bool,
    nominal: f64,
    bounds: (Option<f64>, Option<f64>),
    /// The wheel's inputs the output depends on directly.
    depends: &'static [WheelVar],
    declared: Variants,
}

/// Every wheel variable of every variant.
const WHEEL_ROWS: [WheelRow; 10] = [
    WheelRow {
        q: WheelVar::F,
        layout: Layout::Wheel,
        causality: Causality::Input,
        unit: "N",
        description: "Wheel-rail contact force on wheel {n}{side} (positive in compression, at most \
                      1e11 N either way)",
        start_static_load: true,
        nominal: nominal::FORCE,
        bounds: (Some(-FORCE_MAX), Some(FORCE_MAX)),
        depends: &[],
        declared: Variants::KINEMATIC,
    },
    WheelRow {
        q: WheelVar::RailZ,
        layout: Layout::Wheel,
        causality: Causality::Input,
        unit: "m",
        description: "Rail displacement under wheel {n}, used in Initialization Mode to seat the wheel \
                      (initialization = coupled; at most 1 m either way)",
        start_static_load: false,
        nominal: nominal::DISPLACEMENT,
        bounds: (Some(-DISPLACEMENT_MAX), Some(DISPLACEMENT_MAX)),
        depends: &[],
        declared: Variants::KINEMATIC,
    },
    WheelRow {
        q: WheelVar::X,
        layout: Layout::Wheel,
        causality: Causality::Output,
        unit: "m",
        description: "Longitudinal position of wheel {n}{side}",
        start_static_load: false,
        nominal: nominal::POSITION,
        bounds: (None, None),
        depends: &[],
        declared: Variants::ALL,
    },
    WheelRow {
        q: WheelVar::Z,
        layout: Layout::Wheel,
        causality: Causality::Output,
        unit: "m",
        description: "Vertical displacement (positive downward) of wheel {n}{side}",
        start_static_load: false,
        nominal: nominal::DISPLACEMENT,
        bounds: (None, None),
        depends: &[],
        declared: Variants::KINEMATIC,
    },
    WheelRow {
        q: WheelVar::Vz,
        layout: Layout::Wheel,
        causality: Causality::Output,
        unit: "m/s",
        description: "Vertical velocity of wheel {n}{side}",
        start_static_load: false,
        nominal: nominal::VELOCITY,
        bounds: (None, None),
        depends: &[],
        declared: Variants::KINEMATIC,
    },
    WheelRow {
        q: WheelVar::RailZ,
        layout: Layout::Wheel,
        causality: Causality::Input,
        unit: "m",
        description: "Height of the running surface under wheel {n} (positive downward, at most \
                      1 m either way); the wheel is seated on it at the first step",
        start_static_load: false,
        nominal: nominal::DISPLACEMENT,
        bounds: (Some(-DISPLACEMENT_MAX), Some(DISPLACEMENT_MAX)),
        depends: &[],
        declared: Variants::FORCE,
    },
    WheelRow {
        q: WheelVar::RailVz,
        layout: Layout::Wheel,
        causality: Causality::Input,
        unit: "m/s",
        description: "Vertical velocity of the running surface under wheel {n} (extrapolates \
                      rail_z inside a step with input.timing = start)",
        start_static_load: false,
        nominal: nominal::VELOCITY,
        bounds: (Some(-VELOCITY_MAX), Some(VELOCITY_MAX)),
        depends: &[],
        declared: Variants::FORCE,
    },
    WheelRow {
        q: WheelVar::F,
        layout: Layout::Wheel,
        causality: Causality::Output,
        unit: "N",
        description: "Contact force of wheel {n}{side} on the rail by the vehicle's contact law \
                      (contact.law) for wheel z - rail_z (positive in compression, 0 off the \
                      rail); the static wheel load until the first step",
        start_static_load: false,
        nominal: nominal::FORCE,
        bounds: (None, None),
        depends: &[WheelVar::RailZ],
        declared: Variants::FORCE,
    },
    WheelRow {
        q: WheelVar::Z,
        layout: Layout::ForceKinematics,
        causality: Causality::Output,
        unit: "m",
        description: "Vertical displacement (positive downward) of wheel {n}{side}",
        start_static_load: false,
        nominal: nominal::DISPLACEMENT,
        bounds: (None, None),
        depends: &[],
        declared: Variants::FORCE,
    },
    WheelRow {
        q: WheelVar::Vz,
        layout: Layout::ForceKinematics,
        causality: Causality::Output,
        unit: "m/s",
        description: "Vertical velocity of wheel {n}{side}",
        start_static_load: false,
        nominal: nominal::VELOCITY,
        bounds: (None, None),
        depends: &[],
        declared: Variants::FORCE,
    },
];

/// Which wheel of its wheelset wheel `k` (0-based) is, in words, for the descriptions: empty
/// for the vertical car.
fn side(config: &Config, k: usize) -> &'static str {
    match (config.roll(), k % 2) {
        (false, _) => "",
        (true, 0) => " (left rail)",
        (true, _) => " (right rail)",
    }
}

fn vehicle_params() -> impl Iterator<Item = usize> {
    Scenario::specs()
        .iter()
        .enumerate()
        .filter(|(_, s)| s.vehicle && s.name != "vehicle.cars")
        .map(|(i, _)| i)
}

/// The scenario the FMU starts from for `config`.
pub fn default_scenario(config: &Config) -> Scenario {
    let mut s = Scenario::with_cars(config.cars());
    // The roll car's wheelsets stand where the vertical car's wheels do: x0 is unchanged.
    s.vehicle.model = config.model;
    s
}

fn output(name: String, vr: u32, unit: &str, description: String) -> Variable {
    Variable {
        name,
        vr,
        ty: VarType::Real {
            unit: unit.into(),
            start: None,
            min: None,
            max: None,
            nominal: None,
        },
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Some(Initial::Calculated),
        description,
    }
}

fn items(list: &[(&str, &str)]) -> Vec<(String, String)> {
    list.iter()
        .map(|(n, d)| (n.to_string(), d.to_string()))
        .collect()
}

/// The parameters that are not of the registry, with the variants that declare each.
fn enumerations() -> [(Variable, Variants); 4] {
    let contact_law = |description: &str| {
        Variable::enumeration_parameter(
            "contact.law",
            VR_CONTACT_LAW,
            "ContactLaw",
            ContactLaw::items(),
            ContactLaw::Linear.position() as i32 + 1,
            description,
        )
    };
    [
        (
            Variable::enumeration_parameter(
                "input.timing",
                VR_TIMING,
                "InputTiming",
                items(&[
                    (
                        "start",
                        "Rail inputs hold at the communication point; extrapolated with rail_vz",
                    ),
                    (
                        "end",
                        "Rail inputs are the rail under the wheels at the end of the step",
                    ),
                ]),
                Timing::Start as i32,
                "When the rail inputs set before a step hold: start (the FMI reading, \
                 default; for Jacobi coupling) or end (end-of-step values, as a Gauss-Seidel or \
                 iterative master passes them after stepping the track)",
            ),
            Variants::FORCE,
        ),
        (
            Variable::enumeration_parameter(
                "initialization",
                VR_INITIALIZATION,
                "Initialization",
                items(&[
                    (
                        "static_load",
                        "Wheels seated on a rigid rail; wheel[k].rail_z not used",
                    ),
                    (
                        "coupled",
                        "Wheels seated on wheel[k].rail_z (iterating masters)",
                    ),
                ]),
                Initialization::StaticLoad as i32,
                "Seating in Initialization Mode: static_load (default; on a rigid rail, \
                 for SlabTrack's initialization = static_load in any importer) or coupled (on \
                 wheel[k].rail_z, for a master that iterates the coupled initialization; slabtrack \
                 cosim sets it)",
            ),
            Variants::KINEMATIC,
        ),
        (
            contact_law(
                "Wheel-rail contact law the wheels are seated with in Initialization Mode (set it as \
                 on SlabTrack): linear / hertz-conical / hertz-worn",
            ),
            Variants::KINEMATIC,
        ),
        (
            contact_law(
                "Wheel-rail contact law the vehicle computes wheel[k].F with from the wheel and rail \
                 heights: linear (contact.stiffness) / hertz-conical / hertz-worn (contact.wheel_radius)",
            ),
            Variants::FORCE,
        ),
    ]
}

/// The registry parameter `i` as a variable, its start the default's.
fn registry_param(i: usize, d: &Scenario) -> Variable {
    let s = &Scenario::specs()[i];
    let bound = |x: f64| x.is_finite().then_some(x);
    let ty = match s.kind {
        ParamKind::Real => VarType::Real {
            unit: s.unit.into(),
            start: Some(d.get(i)),
            min: bound(s.min),
            max: bound(s.max),
            nominal: None,
        },
        ParamKind::Integer => VarType::Integer {
            start: Some(d.get(i) as i32),
            min: bound(s.min).map(|m| m as i32),
            max: bound(s.max).map(|m| m as i32),
        },
    };
    Variable {
        name: s.name.into(),
        vr: VR_PARAM0 + i as u32,
        ty,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        description: s.description.into(),
    }
}

impl WheelRow {
    fn vr(&self, k: usize) -> u32 {
        match self.layout {
            Layout::Wheel => wheel_vr(k, self.q),
            Layout::ForceKinematics => force_kinematics_vr(k, self.q),
        }
    }

    /// The row's variable for wheel `k` (0-based) of `config`.
    fn variable(&self, k: usize, config: &Config, static_load: f64) -> Variable {
        let n = k + 1;
        let description = self
            .description
            .replace("{n}", &n.to_string())
            .replace("{side}", side(config, k));
        let name = format!("wheel[{n}].{}", self.q.suffix());
        let mut v = output(name, self.vr(k), self.unit, description);
        if self.causality == Causality::Input {
            v.causality = Causality::Input;
            v.initial = None;
            if let VarType::Real { start, .. } = &mut v.ty {
                *start = Some(if self.start_static_load {
                    static_load
                } else {
                    0.0
                });
            }
        }
        v = v.with_nominal(self.nominal);
        if self.bounds != (None, None) {
            v = v.with_bounds(self.bounds.0, self.bounds.1);
        }
        v
    }
}

/// The variable table for `config`: the rows its variant declares.
pub fn variables(config: &Config) -> VariableTable {
    let variant = config.variant();
    let mut t = VariableTable::default();
    let d = default_scenario(config);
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
    t.push(output(
        "vehicle.static_wheel_load".into(),
        VR_STATIC_LOAD,
        "N",
        "Static load of each wheel for the vehicle's parameters (set SlabTrack's \
         wheel[k].static_load to it)"
            .into(),
    ));
    t.depends(VR_STATIC_LOAD, Vec::new());
    for (v, declared) in enumerations() {
        if declared.contains(variant) {
            t.push(v);
        }
    }
    let cars = config.cars();
    for c in 0..cars {
        let prefix = if cars == 1 {
            "carbody".to_string()
        } else {
            format!("carbody[{}]", c + 1)
        };
        for &(j, q, unit, what, declared) in &CARBODY_ROWS {
            if declared.contains(variant) {
                let vr = VR_CARBODY0 + 10 * c as u32 + j;
                t.push(output(
                    format!("{prefix}.{q}"),
                    vr,
                    unit,
                    format!("Carbody {what} of car {}", c + 1),
                ));
                t.depends(vr, Vec::new());
            }
        }
    }
    for i in 0..2 * cars {
        for &(j, q, unit, what, declared) in &BOGIE_ROWS {
            if declared.contains(variant) {
                let vr = VR_BOGIE0 + 10 * i as u32 + j;
                t.push(output(
                    format!("bogie[{}].{q}", i + 1),
                    vr,
                    unit,
                    format!("Bogie {} {what} (front, rear per car)", i + 1),
                ));
                t.depends(vr, Vec::new());
            }
        }
    }
    for i in vehicle_params() {
        t.push(registry_param(i, &d));
    }
    if config.roll() {
        t.wheel_rails = (0..config.wheels)
            .map(|k| d.vehicle.wheel_rail(k))
            .collect();
    }
    let p = d.vehicle.static_wheel_load();
    for k in 0..config.wheels {
        for row in WHEEL_ROWS.iter().filter(|r| r.declared.contains(variant)) {
            t.push(row.variable(k, config, p));
            if row.causality == Causality::Output {
                let depends = row.depends.iter().map(|&q| wheel_vr(k, q)).collect();
                t.depends(row.vr(k), depends);
            }
        }
    }
    t.finish()
}

/// The variables of `variant` as rows of docs/fmi.md's table: one row per wheel, carbody and
/// bogie variable (wheel k, car c, bogie i), the registry's parameters in one row.
pub fn markdown(variant: Variant) -> String {
    let config = match variant {
        Variant::Vertical => Config::with_wheels(4),
        Variant::Force => Config {
            coupling: slabtrack_fmi_export::wheels::Coupling::Force,
            ..Config::with_wheels(4)
        },
        Variant::Roll => Config {
            model: slabtrack::VehicleModel::Roll,
            ..Config::with_wheels(8)
        },
        Variant::RollForce => Config {
            model: slabtrack::VehicleModel::Roll,
            coupling: slabtrack_fmi_export::wheels::Coupling::Force,
            ..Config::with_wheels(8)
        },
    };
    let table = variables(&config);
    let mut rows = Vec::new();
    let mut grouped = false;
    for v in table.variables.iter().filter(|v| v.vr < VR_CARBODY0) {
        if v.vr >= VR_PARAM0 && !grouped {
            grouped = true;
            let count = vehicle_params().count();
            rows.push(DocRow::group(
                &format!("the vehicle's {count} parameters of [parameters.md](parameters.md)"),
                "100 + registry index",
                v,
                "their own, with their units, ranges and defaults",
            ));
        } else if v.vr < VR_PARAM0 {
            rows.push(DocRow::of(v, &table));
        }
    }
    for (rows_of, first, name, number, what) in [
        (&CARBODY_ROWS[..], VR_CARBODY0, "carbody", "c", "car"),
        (&BOGIE_ROWS[..], VR_BOGIE0, "bogie", "i", "bogie"),
    ] {
        for &(j, q, ..) in rows_of.iter().filter(|r| r.4.contains(variant)) {
            let v = table.get(first + j).expect("the first car declares it");
            let mut r = DocRow::of(v, &table);
            r.name = format!("{name}[{number}].{q}");
            r.vr = format!("{first} + 10 ({number} − 1) + {j}");
            r.description = v
                .description
                .replace("car 1", &format!("car {number}"))
                .replace("Bogie 1", &format!("Bogie {number}"));
            if name == "carbody" {
                r.name = format!("carbody.{q} or carbody[c].{q}");
                r.description
                    .push_str(&format!(" (`carbody.{q}` with one {what})"));
            }
            rows.push(r);
        }
    }
    let p = default_scenario(&config).vehicle.static_wheel_load();
    let mut declared: Vec<&WheelRow> = WHEEL_ROWS
        .iter()
        .filter(|r| r.declared.contains(variant))
        .collect();
    declared.sort_by_key(|r| r.vr(0));
    for row in declared {
        let v = row.variable(0, &config, p);
        let mut r = DocRow::of(&v, &table);
        r.name = format!("wheel[k].{}", row.q.suffix());
        r.vr = match row.layout {
            Layout::Wheel => format!("10000 + 10 (k − 1) + {}", row.q as u32),
            Layout::ForceKinematics => format!("30000 + 10 (k − 1) + {}", row.q as u32),
        };
        let side = if config.roll() {
            " (odd k the left rail, even k the right)"
        } else {
            ""
        };
        r.description = row.description.replace("{n}", "k").replace("{side}", side);
        r.depends = row
            .depends
            .iter()
            .map(|q| format!("wheel[k].{}", q.suffix()))
            .collect::<Vec<_>>()
            .join(", ");
        rows.push(r);
    }
    slabtrack_fmi_export::description::markdown_table(&rows)
}
