//! The names of the model's outputs, in one table: the columns of a passage's rows (and of
//! `timeseries.csv`), the FMUs' outputs where they are the same quantity, and the keys of a run's
//! summary ([`crate::summary`]).
//!
//! Per-wheel and per-car quantities are named with a 1-based index, `wheel[k].F`,
//! `carbody[k].a` (`carbody.a` for a single car), `bogie[b].z`; the track's quantities are
//! plain names (`probe.rail.z`, `zone.contact_ratio`). Units are SI, displacements positive
//! downward, forces and stresses positive in compression.

/// One output quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Output {
    /// The name (for a per-wheel or per-car quantity, the part after `wheel[k].`, …).
    pub name: &'static str,
    /// The unit, as the model descriptions write it (`1` for a ratio).
    pub unit: &'static str,
    /// What it is.
    pub description: &'static str,
}

const fn out(name: &'static str, unit: &'static str, description: &'static str) -> Output {
    Output {
        name,
        unit,
        description,
    }
}

/// The time column, s.
pub const TIME: &str = "time";

/// The quantities of each wheel, `wheel[k].{name}`, in the order of a row.
pub const WHEEL: [Output; 5] = [
    out("x", "m", "Wheel position along the track"),
    out("z", "m", "Wheel vertical displacement"),
    out("vz", "m/s", "Wheel vertical velocity"),
    out("F", "N", "Wheel-rail contact force (compression positive)"),
    out(
        "rail_z",
        "m",
        "Rail running surface displacement under the wheel",
    ),
];

/// The quantities of each carbody, `carbody[k].{name}` (`carbody.{name}` for one car).
pub const CARBODY: [Output; 3] = [
    out("z", "m", "Carbody bounce displacement"),
    out("a", "m/s2", "Carbody bounce acceleration"),
    out("pitch", "rad", "Carbody pitch angle"),
];

/// The quantities of each bogie, `bogie[b].{name}`.
pub const BOGIE: [Output; 2] = [
    out("z", "m", "Bogie bounce displacement"),
    out("a", "m/s2", "Bogie bounce acceleration"),
];

/// The quantities of each wheelset of a passage on two rails, `wheelset[j].{name}` (1-based,
/// per car front to rear, the cars in order), after the one-rail columns.
pub const WHEELSET: [Output; 2] = [
    out(
        "slab_roll",
        "rad",
        "Slab roll angle under the wheelset (left side down positive)",
    ),
    out(
        "base_roll",
        "rad",
        "Concrete base roll angle under the wheelset (left side down positive)",
    ),
];

/// The carbody's roll of a passage on two rails, `carbody[k].roll` (`carbody.roll` for one
/// car), after the wheelsets' columns.
pub const CARBODY_ROLL: Output = out(
    "roll",
    "rad",
    "Carbody roll angle (left side down positive)",
);

/// Share of the settlement length where the base bears on the subgrade.
pub const ZONE_CONTACT_RATIO: &str = "zone.contact_ratio";
/// Subgrade reaction inside the settlement zone, N.
pub const ZONE_SUPPORT_FORCE: &str = "zone.support_force";
/// Largest gap between base and settled subgrade, m.
pub const ZONE_MAX_GAP: &str = "zone.max_gap";
/// The concrete base's velocity at the probe, m/s.
pub const PROBE_BASE_V: &str = "probe.base.v";
/// The contact iterations of a step.
pub const SOLVER_ITERATIONS: &str = "solver.iterations";
/// The residual of a step's contact problem.
pub const SOLVER_RESIDUAL: &str = "solver.residual";
/// The interface stress at the probe, Pa.
pub const PROBE_SUBGRADE_STRESS: &str = "probe.subgrade.stress";
/// The largest interface stress over the zone's contact points, Pa.
pub const ZONE_SUBGRADE_STRESS_MAX: &str = "zone.subgrade_stress_max";
/// The largest rail displacement over the zone's contact points, m.
pub const ZONE_RAIL_Z_MAX: &str = "zone.rail_z_max";
/// The largest slab displacement over the zone's contact points, m.
pub const ZONE_SLAB_Z_MAX: &str = "zone.slab_z_max";
/// The largest base displacement over the zone's contact points, m.
pub const ZONE_BASE_Z_MAX: &str = "zone.base_z_max";

/// The track's quantities at the probe (in the order of a row).
pub const PROBE: [Output; 9] = [
    out("probe.rail.z", "m", "Rail displacement at probe.x"),
    out("probe.rail.v", "m/s", "Rail velocity at probe.x"),
    out("probe.rail.a", "m/s2", "Rail acceleration at probe.x"),
    out("probe.slab.z", "m", "Slab displacement at probe.x"),
    out("probe.slab.v", "m/s", "Slab velocity at probe.x"),
    out("probe.slab.a", "m/s2", "Slab acceleration at probe.x"),
    out("probe.base.z", "m", "Concrete base displacement at probe.x"),
    out(PROBE_BASE_V, "m/s", "Concrete base velocity at probe.x"),
    out(
        "probe.base.a",
        "m/s2",
        "Concrete base acceleration at probe.x",
    ),
];

/// The zone's state (in the order of a row).
pub const ZONE: [Output; 3] = [
    out(
        ZONE_CONTACT_RATIO,
        "1",
        "Share of the settlement length where the base bears on the subgrade",
    ),
    out(
        ZONE_SUPPORT_FORCE,
        "N",
        "Subgrade reaction inside the settlement zone",
    ),
    out(
        ZONE_MAX_GAP,
        "m",
        "Largest gap between base and settled subgrade",
    ),
];

/// The step's contact solve (in the order of a row).
pub const SOLVER: [Output; 2] = [
    out(SOLVER_ITERATIONS, "1", "Contact iterations of the step"),
    out(
        SOLVER_RESIDUAL,
        "1",
        "Relative residual of the step's contact problem",
    ),
];

/// What the assessment needs of the track (in the order of a row).
pub const ASSESSMENT: [Output; 5] = [
    out(
        PROBE_SUBGRADE_STRESS,
        "Pa",
        "Stress at the base-subgrade interface at probe.x (compression positive; the Kelvin \
         law over the base width, switched by the pattern inside the zone)",
    ),
    out(
        ZONE_SUBGRADE_STRESS_MAX,
        "Pa",
        "Largest stress at the base-subgrade interface over the settlement zone's contact points",
    ),
    out(
        ZONE_RAIL_Z_MAX,
        "m",
        "Largest rail displacement over the settlement zone's contact points",
    ),
    out(
        ZONE_SLAB_Z_MAX,
        "m",
        "Largest slab displacement over the settlement zone's contact points",
    ),
    out(
        ZONE_BASE_Z_MAX,
        "m",
        "Largest base displacement over the settlement zone's contact points",
    ),
];

/// The track structure's internal forces and the void (in the order of a row): each peak over
/// the whole track at the row's instant and where it is, and the settlement zone's void.
/// Bending stresses are the extreme-fibre stresses |M| / W (the rail's larger of head and foot,
/// the slab's and the base's at either face: tension on one, compression on the other);
/// fastener and mortar forces are positive in compression.
pub const STRUCTURE: [Output; 16] = [
    out(
        "track.rail_stress_max",
        "Pa",
        "Largest extreme-fibre bending stress of the rail, |M| over the head's or the foot's section modulus",
    ),
    out(
        "track.rail_stress_max_x",
        "m",
        "Where track.rail_stress_max is",
    ),
    out(
        "track.fastener_force_max",
        "N",
        "Largest fastener (pad) force in compression",
    ),
    out(
        "track.fastener_force_max_x",
        "m",
        "Where track.fastener_force_max is",
    ),
    out(
        "track.fastener_tension_max",
        "N",
        "Largest fastener force in tension (pulling the rail up against the clips), 0 when none",
    ),
    out(
        "track.fastener_tension_max_x",
        "m",
        "Where track.fastener_tension_max is",
    ),
    out(
        "track.slab_stress_max",
        "Pa",
        "Largest extreme-fibre bending stress of the slabs, |M| b h2 / 6",
    ),
    out(
        "track.slab_stress_max_x",
        "m",
        "Where track.slab_stress_max is",
    ),
    out(
        "track.base_stress_max",
        "Pa",
        "Largest extreme-fibre bending stress of the concrete base, |M| b h2 / 6",
    ),
    out(
        "track.base_stress_max_x",
        "m",
        "Where track.base_stress_max is",
    ),
    out(
        "track.mortar_pressure_max",
        "Pa",
        "Largest CA mortar pressure in compression",
    ),
    out(
        "track.mortar_pressure_max_x",
        "m",
        "Where track.mortar_pressure_max is",
    ),
    out(
        "track.mortar_tension_max",
        "Pa",
        "Largest CA mortar stress in tension (the layers bonded), 0 when none",
    ),
    out(
        "track.mortar_tension_max_x",
        "m",
        "Where track.mortar_tension_max is",
    ),
    out(
        ZONE_VOID_LENGTH,
        "m",
        "Longest stretch of the settlement zone where the base hangs above the settled surface unsupported",
    ),
    out(
        ZONE_VOID_GAP,
        "m",
        "Largest gap between the unsupported base and the settled surface",
    ),
];

/// The [`STRUCTURE`] quantities of the settled track at rest under gravity alone, before the
/// train arrives (no wheel loads; [`crate::structure::StructureFields::at_rest`]),
/// named `static.` and the quantity's name: constant over a run. The SlabTrack FMU outputs
/// them from its initialization on, so a co-simulation's summary has the static state too.
pub const STRUCTURE_STATIC: [Output; 16] = [
    out(
        "static.track.rail_stress_max",
        "Pa",
        "Largest extreme-fibre bending stress of the rail, at rest under gravity alone",
    ),
    out(
        "static.track.rail_stress_max_x",
        "m",
        "Where static.track.rail_stress_max is, at rest under gravity alone",
    ),
    out(
        "static.track.fastener_force_max",
        "N",
        "Largest fastener force in compression, at rest under gravity alone",
    ),
    out(
        "static.track.fastener_force_max_x",
        "m",
        "Where static.track.fastener_force_max is, at rest under gravity alone",
    ),
    out(
        "static.track.fastener_tension_max",
        "N",
        "Largest fastener force in tension, 0 when none, at rest under gravity alone",
    ),
    out(
        "static.track.fastener_tension_max_x",
        "m",
        "Where static.track.fastener_tension_max is, at rest under gravity alone",
    ),
    out(
        "static.track.slab_stress_max",
        "Pa",
        "Largest extreme-fibre bending stress of the slabs, at rest under gravity alone",
    ),
    out(
        "static.track.slab_stress_max_x",
        "m",
        "Where static.track.slab_stress_max is, at rest under gravity alone",
    ),
    out(
        "static.track.base_stress_max",
        "Pa",
        "Largest extreme-fibre bending stress of the concrete base, at rest under gravity alone",
    ),
    out(
        "static.track.base_stress_max_x",
        "m",
        "Where static.track.base_stress_max is, at rest under gravity alone",
    ),
    out(
        "static.track.mortar_pressure_max",
        "Pa",
        "Largest CA mortar pressure in compression, at rest under gravity alone",
    ),
    out(
        "static.track.mortar_pressure_max_x",
        "m",
        "Where static.track.mortar_pressure_max is, at rest under gravity alone",
    ),
    out(
        "static.track.mortar_tension_max",
        "Pa",
        "Largest CA mortar stress in tension, 0 when none, at rest under gravity alone",
    ),
    out(
        "static.track.mortar_tension_max_x",
        "m",
        "Where static.track.mortar_tension_max is, at rest under gravity alone",
    ),
    out(
        "static.zone.void_length",
        "m",
        "Longest unsupported stretch of the settlement zone, at rest under gravity alone",
    ),
    out(
        "static.zone.void_gap",
        "m",
        "Largest gap under the unsupported base, at rest under gravity alone",
    ),
];

/// The longest unsupported stretch of the settlement zone, m.
pub const ZONE_VOID_LENGTH: &str = "zone.void_length";
/// The largest gap under the unsupported base, m.
pub const ZONE_VOID_GAP: &str = "zone.void_gap";

/// `wheel[k].{q}`, k 1-based.
pub fn wheel(k: usize, q: &str) -> String {
    format!("wheel[{k}].{q}")
}

/// The prefix of car `car` (1-based) of `cars`: `carbody` for one car, `carbody[k]` otherwise.
pub fn carbody(car: usize, cars: usize) -> String {
    if cars == 1 {
        "carbody".to_string()
    } else {
        format!("carbody[{car}]")
    }
}

/// The columns of a passage's rows for `wheels` wheels and `cars` cars: the time, each wheel's
/// [`WHEEL`], each car's [`CARBODY`], each bogie's [`BOGIE`], then [`PROBE`], [`ZONE`],
/// [`SOLVER`], [`ASSESSMENT`] and [`STRUCTURE`].
pub fn passage_columns(wheels: usize, cars: usize) -> Vec<String> {
    let mut c = vec![TIME.to_string()];
    for k in 1..=wheels {
        c.extend(WHEEL.iter().map(|q| wheel(k, q.name)));
    }
    for car in 1..=cars {
        let prefix = carbody(car, cars);
        c.extend(CARBODY.iter().map(|q| format!("{prefix}.{}", q.name)));
    }
    for b in 1..=2 * cars {
        c.extend(BOGIE.iter().map(|q| format!("bogie[{b}].{}", q.name)));
    }
    for group in [&PROBE[..], &ZONE, &SOLVER] {
        c.extend(group.iter().map(|q| q.name.to_string()));
    }
    c.extend(ASSESSMENT.iter().map(|q| q.name.to_string()));
    c.extend(STRUCTURE.iter().map(|q| q.name.to_string()));
    c
}

/// The columns a passage on two rails adds after [`passage_columns`]: each wheelset's slab
/// and base roll ([`WHEELSET`]), then each car's carbody roll ([`CARBODY_ROLL`]).
pub fn two_rail_columns(wheelsets: usize, cars: usize) -> Vec<String> {
    let mut c = Vec::new();
    for j in 1..=wheelsets {
        c.extend(WHEELSET.iter().map(|q| format!("wheelset[{j}].{}", q.name)));
    }
    for car in 1..=cars {
        c.push(format!("{}.{}", carbody(car, cars), CARBODY_ROLL.name));
    }
    c
}

/// Whether `columns` are a passage's on two rails (they have [`WHEELSET`]'s columns).
pub fn two_rails(columns: &[String]) -> bool {
    let first = format!("wheelset[1].{}", WHEELSET[0].name);
    columns.iter().any(|c| names(c, &|n| n == first))
}

/// Whether column `name` is `want`, or `want` after a `Component.` prefix (a co-simulation's
/// columns are named `SlabTrack.zone.contact_ratio`, …).
pub fn names(name: &str, want: &dyn Fn(&str) -> bool) -> bool {
    want(name) || name.split_once('.').is_some_and(|(_, rest)| want(rest))
}

/// A wheel–rail force column, `wheel[k].F`.
pub fn is_wheel_force(name: &str) -> bool {
    name.strip_prefix("wheel[")
        .and_then(|r| r.strip_suffix("].F"))
        .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
}

/// The carbody acceleration column of one car (`carbody.a`) or of each car of a train
/// (`carbody[k].a`).
pub fn is_carbody_acceleration(name: &str) -> bool {
    name == "carbody.a" || (name.starts_with("carbody[") && name.ends_with("].a"))
}

/// The keys of a run's summary (`summary.json`): the figures of [`crate::summary::Summary`],
/// the engineering indices, the limits and the assessment (a front end adds facts of its own:
/// `peak_rss_mb`, `stopped`, `error`, a co-simulation's algorithm and step, …).
pub const SUMMARY: [Output; 31] = [
    out("pattern", "", "Settlement pattern of the passage"),
    out(
        "wheel_force_max_N",
        "N",
        "Largest wheel-rail force of any wheel, every row",
    ),
    out(
        "wheel_force_min_N",
        "N",
        "Smallest wheel-rail force of any wheel, every row",
    ),
    out(
        "wheel_force_max_N_left",
        "N",
        "On two rails: largest wheel-rail force of a wheel on the left rail, every row",
    ),
    out(
        "wheel_force_max_N_right",
        "N",
        "On two rails: largest wheel-rail force of a wheel on the right rail, every row",
    ),
    out(
        "wheel_force_min_N_left",
        "N",
        "On two rails: smallest wheel-rail force of a wheel on the left rail, every row",
    ),
    out(
        "wheel_force_min_N_right",
        "N",
        "On two rails: smallest wheel-rail force of a wheel on the right rail, every row",
    ),
    out(
        "static_wheel_load_N",
        "N",
        "Static wheel load of the vehicle",
    ),
    out(
        "wheel_force_initial_N",
        "N",
        "Force of the leading wheel in the first row (the static start)",
    ),
    out(
        "carbody_acc_max_ms2",
        "m/s2",
        "Largest carbody acceleration magnitude of any car, every row",
    ),
    out(
        "base_velocity_max_ms",
        "m/s",
        "Largest magnitude of probe.base.v, every row",
    ),
    out(
        "zone_contact_ratio_min",
        "1",
        "Smallest zone.contact_ratio, every row",
    ),
    out(
        "zone_contact_ratio_max",
        "1",
        "Largest zone.contact_ratio, every row",
    ),
    out(
        "zone_centre_touched",
        "1",
        "Share of the central half of the zone touched at some row (monolithic solver)",
    ),
    out(
        "contact_iterations_max",
        "1",
        "Most solver.iterations of one time step (the rows after the first)",
    ),
    out(
        "contact_fallback_steps",
        "1",
        "Steps the semismooth Newton fallback solved (monolithic solver)",
    ),
    out(
        "static_iterations",
        "1",
        "solver.iterations of the first row (the static equilibrium)",
    ),
    out("steps", "1", "Time steps: the rows after the first"),
    out(
        "simulated_s",
        "s",
        "Simulated time: last row's time less the first's",
    ),
    out("wall_s", "s", "Wall time of the run"),
    out("realtime_factor", "1", "Simulated over wall time"),
    out("wheel_load_reduction", "1", "ΔP/P of each wheel"),
    out("wheel_load_reduction_max", "1", "The largest ΔP/P"),
    out(
        "sperling_vertical",
        "1",
        "Vertical Sperling index, the largest over the cars",
    ),
    out(
        "subgrade_stress_max_Pa",
        "Pa",
        "Largest zone.subgrade_stress_max",
    ),
    out(
        "subgrade_stress_probe_max_Pa",
        "Pa",
        "Largest probe.subgrade.stress",
    ),
    out("rail_displacement_max_m", "m", "Largest zone.rail_z_max"),
    out("slab_displacement_max_m", "m", "Largest zone.slab_z_max"),
    out("base_displacement_max_m", "m", "Largest zone.base_z_max"),
    out("limits", "", "The limits the indices are assessed against"),
    out(
        "assessment",
        "",
        "Pass, governing index, exceeded indices and value over limit of each",
    ),
];

/// The summary keys of one structural peak: its largest value over the rows, where and when,
/// and its value in the static state under gravity alone and where.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PeakKeys {
    /// The row column the peak is taken of.
    pub column: &'static str,
    /// The row column of its position, if any.
    pub column_x: Option<&'static str>,
    /// The largest value over every row.
    pub value: &'static str,
    /// Where it was, m.
    pub x: Option<&'static str>,
    /// When it was, s.
    pub t: &'static str,
    /// The value in the static state under gravity alone, before the train arrives.
    pub static_value: &'static str,
    /// Where the static value was, m.
    pub static_x: Option<&'static str>,
}

const fn peak_keys(
    column: &'static str,
    column_x: Option<&'static str>,
    value: &'static str,
    x: Option<&'static str>,
    t: &'static str,
    static_value: &'static str,
    static_x: Option<&'static str>,
) -> PeakKeys {
    PeakKeys {
        column,
        column_x,
        value,
        x,
        t,
        static_value,
        static_x,
    }
}

/// The structure's peaks in `summary.json`, one per [`STRUCTURE`] quantity (the units in the
/// value keys' suffixes: `_Pa`, `_N`, `_m`; positions `_x_m`, times `_t_s`).
pub const STRUCTURE_PEAKS: [PeakKeys; 9] = [
    peak_keys(
        "track.rail_stress_max",
        Some("track.rail_stress_max_x"),
        "rail_stress_max_Pa",
        Some("rail_stress_max_x_m"),
        "rail_stress_max_t_s",
        "static_rail_stress_max_Pa",
        Some("static_rail_stress_max_x_m"),
    ),
    peak_keys(
        "track.fastener_force_max",
        Some("track.fastener_force_max_x"),
        "fastener_force_max_N",
        Some("fastener_force_max_x_m"),
        "fastener_force_max_t_s",
        "static_fastener_force_max_N",
        Some("static_fastener_force_max_x_m"),
    ),
    peak_keys(
        "track.fastener_tension_max",
        Some("track.fastener_tension_max_x"),
        "fastener_tension_max_N",
        Some("fastener_tension_max_x_m"),
        "fastener_tension_max_t_s",
        "static_fastener_tension_max_N",
        Some("static_fastener_tension_max_x_m"),
    ),
    peak_keys(
        "track.slab_stress_max",
        Some("track.slab_stress_max_x"),
        "slab_stress_max_Pa",
        Some("slab_stress_max_x_m"),
        "slab_stress_max_t_s",
        "static_slab_stress_max_Pa",
        Some("static_slab_stress_max_x_m"),
    ),
    peak_keys(
        "track.base_stress_max",
        Some("track.base_stress_max_x"),
        "base_stress_max_Pa",
        Some("base_stress_max_x_m"),
        "base_stress_max_t_s",
        "static_base_stress_max_Pa",
        Some("static_base_stress_max_x_m"),
    ),
    peak_keys(
        "track.mortar_pressure_max",
        Some("track.mortar_pressure_max_x"),
        "mortar_pressure_max_Pa",
        Some("mortar_pressure_max_x_m"),
        "mortar_pressure_max_t_s",
        "static_mortar_pressure_max_Pa",
        Some("static_mortar_pressure_max_x_m"),
    ),
    peak_keys(
        "track.mortar_tension_max",
        Some("track.mortar_tension_max_x"),
        "mortar_tension_max_Pa",
        Some("mortar_tension_max_x_m"),
        "mortar_tension_max_t_s",
        "static_mortar_tension_max_Pa",
        Some("static_mortar_tension_max_x_m"),
    ),
    peak_keys(
        ZONE_VOID_LENGTH,
        None,
        "void_length_max_m",
        None,
        "void_length_max_t_s",
        "static_void_length_max_m",
        None,
    ),
    peak_keys(
        ZONE_VOID_GAP,
        None,
        "void_gap_max_m",
        None,
        "void_gap_max_t_s",
        "static_void_gap_max_m",
        None,
    ),
];

/// Every summary key of [`STRUCTURE_PEAKS`].
pub fn structure_keys() -> impl Iterator<Item = &'static str> {
    STRUCTURE_PEAKS.iter().flat_map(|k| {
        [
            Some(k.value),
            k.x,
            Some(k.t),
            Some(k.static_value),
            k.static_x,
        ]
        .into_iter()
        .flatten()
    })
}

/// The summary key of a [`SUMMARY`] entry by name (panics on an unknown key: a caller error,
/// caught by the tests).
pub fn summary_key(name: &str) -> &'static str {
    SUMMARY
        .iter()
        .map(|o| o.name)
        .chain(structure_keys())
        .find(|&n| n == name)
        .unwrap_or_else(|| {
            panic!("summary_key: {name} is not in outputs::SUMMARY or outputs::STRUCTURE_PEAKS")
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every name of the table once: two quantities under one name would be read for each other.
    #[test]
    fn names_are_unique() {
        let mut seen = std::collections::HashSet::new();
        for name in passage_columns(8, 2) {
            assert!(seen.insert(name.clone()), "{name} twice in a row's columns");
        }
        let mut keys = std::collections::HashSet::new();
        for o in SUMMARY {
            assert!(keys.insert(o.name), "{} twice in SUMMARY", o.name);
        }
        for k in structure_keys() {
            assert!(keys.insert(k), "{k} twice in the summary's keys");
        }
        let columns = passage_columns(1, 1);
        for k in STRUCTURE_PEAKS {
            for c in [Some(k.column), k.column_x].into_iter().flatten() {
                assert!(columns.iter().any(|n| n == c), "{c} is not a column");
            }
        }
    }

    /// Each static quantity is its passage quantity's, named `static.` and that name, in the
    /// same order and unit.
    #[test]
    fn static_structure_mirrors_the_structure() {
        for (a, b) in STRUCTURE_STATIC.iter().zip(&STRUCTURE) {
            assert_eq!(a.name.strip_prefix("static."), Some(b.name));
            assert_eq!(a.unit, b.unit, "{}", a.name);
        }
    }

    #[test]
    fn column_predicates() {
        assert!(is_wheel_force("wheel[12].F"));
        assert!(!is_wheel_force("wheel[].F"));
        assert!(!is_wheel_force("wheel[1].Fz"));
        assert!(is_carbody_acceleration("carbody[2].a"));
        assert!(names("SlabTrack.zone.contact_ratio", &|n| n == ZONE_CONTACT_RATIO));
    }
}
