//! The figures of a run, computed once from its rows by column name, so that a monolithic
//! passage, a co-simulation and every case of a study get them the same way.
//!
//! The first row is the run's start (the static equilibrium of a passage, the initialized state
//! of a co-simulation), the others are its time steps. A state's extreme counts every row, the
//! start included; the work of a step counts the time steps only (the start's contact iterations
//! are `static_iterations` of their own):
//!
//! | field (key) | columns | rows | reduction |
//! |---|---|---|---|
//! | `wheel_force_max_N`, `wheel_force_min_N` | `wheel[k].F` | every | max / min over all wheels |
//! | `wheel_force_max_N_left`, `_right`, `wheel_force_min_N_left`, `_right` | `wheel[k].F`, k odd (left) or even (right), on two rails only | every | max / min over the rail's wheels |
//! | `wheel_force_initial_N` | `wheel[1].F` | the first | |
//! | `carbody_acc_max_ms2` | `carbody.a`, `carbody[k].a` | every | max of the absolute value |
//! | `base_velocity_max_ms` | `probe.base.v` | every | max of the absolute value |
//! | `zone_contact_ratio_min`, `_max` | `zone.contact_ratio` | every | min / max |
//! | `contact_iterations_max` | `solver.iterations` | the time steps | max |
//! | `static_iterations` | `solver.iterations` | the first | |
//! | `steps`, `simulated_s` | `time` | | rows − 1, last − first time |
//!
//! | `rail_stress_max_Pa`, … (`outputs::STRUCTURE_PEAKS`) | `track.*_max`, `zone.void_*` | every | max, with the row's `…_x` column and time |
//! | `static_rail_stress_max_Pa`, … | `static.track.*_max`, `static.zone.void_*` | the first | its value and `…_x` |
//!
//! The static state is the settled track at rest under gravity alone, before the train
//! arrives ([`crate::structure::StructureFields::at_rest`]), not the run's first row
//! (where the vehicle already stands on the track): a co-simulation's rows carry it in the
//! SlabTrack FMU's `static.…` outputs; the monolithic solver, whose rows do not, hands it over
//! with [`Figures::set_static`]. Without either it is NaN.
//!
//! A column may carry a `Component.` prefix (a co-simulation's columns); non-finite values are
//! left out; a figure whose column is absent (or never finite) is NaN (`null` in JSON) or
//! `None`. What only the monolithic solver knows — the zone's central half touched, the steps of
//! the contact fallback — and the run's facts (pattern, static load, wall time) are set by the
//! run itself ([`crate::Coupled::run_into`]).

use serde::{Deserialize, Serialize};

use crate::outputs::{self, names};

/// Figures of a run (the keys of `summary.json` the solver computes; see the module docs).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Settlement pattern.
    pub pattern: String,
    /// Largest wheel–rail force of any wheel, N.
    #[serde(rename = "wheel_force_max_N")]
    pub wheel_force_max_n: f64,
    /// Smallest wheel–rail force of any wheel, N.
    #[serde(rename = "wheel_force_min_N")]
    pub wheel_force_min_n: f64,
    /// On two rails: largest wheel–rail force of a wheel on the left rail, N.
    #[serde(
        rename = "wheel_force_max_N_left",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub wheel_force_max_n_left: Option<f64>,
    /// On two rails: largest wheel–rail force of a wheel on the right rail, N.
    #[serde(
        rename = "wheel_force_max_N_right",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub wheel_force_max_n_right: Option<f64>,
    /// On two rails: smallest wheel–rail force of a wheel on the left rail, N.
    #[serde(
        rename = "wheel_force_min_N_left",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub wheel_force_min_n_left: Option<f64>,
    /// On two rails: smallest wheel–rail force of a wheel on the right rail, N.
    #[serde(
        rename = "wheel_force_min_N_right",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub wheel_force_min_n_right: Option<f64>,
    /// Static wheel load, N.
    #[serde(rename = "static_wheel_load_N")]
    pub static_wheel_load_n: f64,
    /// Wheel force of the leading wheel in the first row (the static equilibrium), N.
    #[serde(rename = "wheel_force_initial_N")]
    pub wheel_force_initial_n: f64,
    /// Largest carbody acceleration magnitude, m/s².
    pub carbody_acc_max_ms2: f64,
    /// Largest base velocity magnitude at the probe, m/s.
    pub base_velocity_max_ms: f64,
    /// Smallest zone contact ratio.
    pub zone_contact_ratio_min: f64,
    /// Largest zone contact ratio.
    pub zone_contact_ratio_max: f64,
    /// Share of the central half of the zone that was touched at some step.
    pub zone_centre_touched: f64,
    /// Most contact iterations in one time step.
    pub contact_iterations_max: Option<u32>,
    /// Steps whose contact problem the trial-iterate rule did not settle and the semismooth
    /// Newton fallback solved.
    pub contact_fallback_steps: u32,
    /// Contact iterations of the static equilibrium.
    pub static_iterations: Option<u32>,
    /// Time steps.
    pub steps: usize,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// Wall time of the time loop, s.
    pub wall_s: f64,
    /// Simulated over wall time.
    pub realtime_factor: f64,
    /// The structure's peaks over the run and in the static state ([`StructurePeaks`]).
    #[serde(flatten)]
    pub structure: StructurePeaks,
}

/// One structural peak: its largest value over the rows, where and when; its value in the
/// static state under gravity alone and where (NaN when the columns are absent).
#[derive(Clone, Copy, Debug)]
pub struct Peak {
    /// The largest value.
    pub value: f64,
    /// Where, m.
    pub x: f64,
    /// When, s.
    pub t: f64,
    /// The value in the static state under gravity alone.
    pub static_value: f64,
    /// Where the static value was, m.
    pub static_x: f64,
}

/// Equal field by field, NaN equal to NaN (an absent peak is the same absent peak).
impl PartialEq for Peak {
    fn eq(&self, other: &Self) -> bool {
        let same = |a: f64, b: f64| a == b || (a.is_nan() && b.is_nan());
        same(self.value, other.value)
            && same(self.x, other.x)
            && same(self.t, other.t)
            && same(self.static_value, other.static_value)
            && same(self.static_x, other.static_x)
    }
}

impl Default for Peak {
    fn default() -> Self {
        Peak {
            value: f64::NAN,
            x: f64::NAN,
            t: f64::NAN,
            static_value: f64::NAN,
            static_x: f64::NAN,
        }
    }
}

/// The structure's peaks, one per [`outputs::STRUCTURE_PEAKS`] entry, in its order; in JSON
/// flat keys (`rail_stress_max_Pa`, `rail_stress_max_x_m`, `rail_stress_max_t_s`,
/// `static_rail_stress_max_Pa`, `static_rail_stress_max_x_m`, …).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StructurePeaks(pub [Peak; outputs::STRUCTURE_PEAKS.len()]);

impl StructurePeaks {
    /// The peak whose value key is `key` (`rail_stress_max_Pa`, …).
    pub fn get(&self, key: &str) -> Option<&Peak> {
        outputs::STRUCTURE_PEAKS
            .iter()
            .position(|k| k.value == key)
            .map(|i| &self.0[i])
    }
}

impl Serialize for StructurePeaks {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(None)?;
        // NaN (no such column) is `null` in JSON, as the other figures' NaN.
        for (k, p) in outputs::STRUCTURE_PEAKS.iter().zip(&self.0) {
            map.serialize_entry(k.value, &p.value)?;
            if let Some(x) = k.x {
                map.serialize_entry(x, &p.x)?;
            }
            map.serialize_entry(k.t, &p.t)?;
            map.serialize_entry(k.static_value, &p.static_value)?;
            if let Some(x) = k.static_x {
                map.serialize_entry(x, &p.static_x)?;
            }
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for StructurePeaks {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = StructurePeaks;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("the structure's peaks")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<StructurePeaks, A::Error> {
                let mut out = StructurePeaks::default();
                while let Some(key) = map.next_key::<String>()? {
                    let slot = outputs::STRUCTURE_PEAKS
                        .iter()
                        .zip(out.0.iter_mut())
                        .find_map(|(k, p)| {
                            let key = key.as_str();
                            if key == k.value {
                                Some(&mut p.value)
                            } else if Some(key) == k.x {
                                Some(&mut p.x)
                            } else if key == k.t {
                                Some(&mut p.t)
                            } else if key == k.static_value {
                                Some(&mut p.static_value)
                            } else if Some(key) == k.static_x {
                                Some(&mut p.static_x)
                            } else {
                                None
                            }
                        });
                    match slot {
                        Some(v) => *v = map.next_value::<Option<f64>>()?.unwrap_or(f64::NAN),
                        None => {
                            map.next_value::<serde::de::IgnoredAny>()?;
                        }
                    }
                }
                Ok(out)
            }
        }
        deserializer.deserialize_map(Visit)
    }
}

/// A running peak of one column with its position column and the row's time, and the columns
/// of its static value and position.
#[derive(Clone, Debug)]
struct PeakReduction {
    col: Option<usize>,
    col_x: Option<usize>,
    static_col: Option<usize>,
    static_col_x: Option<usize>,
    peak: Peak,
}

impl PeakReduction {
    fn push(&mut self, row: &[f64], first: bool) {
        if first && let Some(c) = self.static_col {
            self.peak.static_value = row[c];
            self.peak.static_x = self.static_col_x.map_or(f64::NAN, |i| row[i]);
        }
        let Some(c) = self.col else { return };
        let v = row[c];
        let x = self.col_x.map_or(f64::NAN, |i| row[i]);
        if v.is_finite() && (self.peak.value.is_nan() || v > self.peak.value) {
            self.peak.value = v;
            self.peak.x = x;
            self.peak.t = row[0];
        }
    }
}

/// A running reduction of some columns over the rows.
#[derive(Clone, Debug)]
struct Reduction {
    cols: Vec<usize>,
    value: Option<f64>,
    kind: Reduce,
}

#[derive(Clone, Copy, Debug)]
enum Reduce {
    Max,
    Min,
    MaxAbs,
}

impl Reduction {
    fn new(cols: Vec<usize>, kind: Reduce) -> Self {
        Reduction {
            cols,
            value: None,
            kind,
        }
    }

    fn push(&mut self, row: &[f64]) {
        for &c in &self.cols {
            let x = row[c];
            if !x.is_finite() {
                continue;
            }
            let x = match self.kind {
                Reduce::MaxAbs => x.abs(),
                _ => x,
            };
            self.value = Some(match (self.value, self.kind) {
                (None, _) => x,
                (Some(v), Reduce::Min) => v.min(x),
                (Some(v), _) => v.max(x),
            });
        }
    }
}

/// The figures of [`Summary`] that the rows give, computed as the rows come (nothing allocates
/// per row).
#[derive(Clone, Debug)]
pub struct Figures {
    force_max: Reduction,
    force_min: Reduction,
    /// On two rails: the left and the right rail's wheels' extremes (max left, max right,
    /// min left, min right).
    per_rail: Option<[Reduction; 4]>,
    carbody: Reduction,
    base_v: Reduction,
    ratio_min: Reduction,
    ratio_max: Reduction,
    iterations: Reduction,
    structure: Vec<PeakReduction>,
    first_force: Option<usize>,
    iterations_col: Option<usize>,
    initial_force: Option<f64>,
    static_iterations: Option<f64>,
    rows: usize,
    first_time: f64,
    last_time: f64,
}

impl Figures {
    /// The keys of [`Summary`] that [`Figures::fill`] writes.
    pub const KEYS: [&'static str; 11] = [
        "wheel_force_max_N",
        "wheel_force_min_N",
        "wheel_force_initial_N",
        "carbody_acc_max_ms2",
        "base_velocity_max_ms",
        "zone_contact_ratio_min",
        "zone_contact_ratio_max",
        "contact_iterations_max",
        "static_iterations",
        "steps",
        "simulated_s",
    ];

    /// The keys of [`Summary`] that [`Figures::fill`] writes on two rails only (the wheels'
    /// extremes per rail).
    pub const RAIL_KEYS: [&'static str; 4] = [
        "wheel_force_max_N_left",
        "wheel_force_max_N_right",
        "wheel_force_min_N_left",
        "wheel_force_min_N_right",
    ];

    /// The figures of a run with `columns` (`columns[0]` is the time).
    pub fn new(columns: &[String]) -> Self {
        let find = |want: &dyn Fn(&str) -> bool| -> Vec<usize> {
            columns
                .iter()
                .enumerate()
                .filter(|(_, c)| names(c, want))
                .map(|(i, _)| i)
                .collect()
        };
        let forces = find(&outputs::is_wheel_force);
        // Wheel k (1-based) runs on the left rail when k is odd.
        let per_rail = outputs::two_rails(columns).then(|| {
            let odd = |c: usize| -> bool {
                let name = &columns[c];
                let name = name
                    .find("wheel[")
                    .map_or(name.as_str(), |i| &name[i + "wheel[".len()..]);
                name.split(']')
                    .next()
                    .and_then(|k| k.parse::<usize>().ok())
                    .is_some_and(|k| k % 2 == 1)
            };
            let side = |left: bool| -> Vec<usize> {
                forces.iter().copied().filter(|&c| odd(c) == left).collect()
            };
            [
                Reduction::new(side(true), Reduce::Max),
                Reduction::new(side(false), Reduce::Max),
                Reduction::new(side(true), Reduce::Min),
                Reduction::new(side(false), Reduce::Min),
            ]
        });
        let carbody = find(&outputs::is_carbody_acceleration);
        let ratio = find(&|n| n == outputs::ZONE_CONTACT_RATIO);
        let iterations = find(&|n| n == outputs::SOLVER_ITERATIONS);
        let first_wheel = outputs::wheel(1, "F");
        let at_rest = |c: &str| {
            find(&|n| n.strip_prefix("static.") == Some(c))
                .first()
                .copied()
        };
        let structure = outputs::STRUCTURE_PEAKS
            .iter()
            .map(|k| PeakReduction {
                col: find(&|n| n == k.column).first().copied(),
                col_x: k
                    .column_x
                    .and_then(|cx| find(&|n| n == cx).first().copied()),
                static_col: at_rest(k.column),
                static_col_x: k.column_x.and_then(at_rest),
                peak: Peak::default(),
            })
            .collect();
        Figures {
            structure,
            first_force: find(&|n| n == first_wheel).first().copied(),
            iterations_col: iterations.first().copied(),
            force_max: Reduction::new(forces.clone(), Reduce::Max),
            force_min: Reduction::new(forces, Reduce::Min),
            per_rail,
            carbody: Reduction::new(carbody, Reduce::MaxAbs),
            base_v: Reduction::new(find(&|n| n == outputs::PROBE_BASE_V), Reduce::MaxAbs),
            ratio_min: Reduction::new(ratio.clone(), Reduce::Min),
            ratio_max: Reduction::new(ratio, Reduce::Max),
            iterations: Reduction::new(iterations, Reduce::Max),
            initial_force: None,
            static_iterations: None,
            rows: 0,
            first_time: 0.0,
            last_time: 0.0,
        }
    }

    /// Takes one row (one value per column).
    pub fn push(&mut self, row: &[f64]) {
        let finite = |c: Option<usize>| c.map(|c| row[c]).filter(|x| x.is_finite());
        if self.rows == 0 {
            self.first_time = row[0];
            self.initial_force = finite(self.first_force);
            self.static_iterations = finite(self.iterations_col);
        } else {
            self.iterations.push(row);
        }
        for p in &mut self.structure {
            p.push(row, self.rows == 0);
        }
        self.last_time = row[0];
        self.rows += 1;
        for r in [
            &mut self.force_max,
            &mut self.force_min,
            &mut self.carbody,
            &mut self.base_v,
            &mut self.ratio_min,
            &mut self.ratio_max,
        ] {
            r.push(row);
        }
        for r in self.per_rail.iter_mut().flatten() {
            r.push(row);
        }
    }

    /// Takes the static state under gravity alone, the values of [`outputs::STRUCTURE`]
    /// ([`crate::structure::StructureFields::at_rest`]), for rows that do not carry it.
    pub fn set_static(&mut self, values: &[f64; outputs::STRUCTURE.len()]) {
        let at = |c: &str| {
            outputs::STRUCTURE
                .iter()
                .position(|o| o.name == c)
                .map_or(f64::NAN, |i| values[i])
        };
        for (p, k) in self.structure.iter_mut().zip(&outputs::STRUCTURE_PEAKS) {
            p.peak.static_value = at(k.column);
            p.peak.static_x = k.column_x.map_or(f64::NAN, at);
        }
    }

    /// Rows taken.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Writes the figures of the rows so far into `s` (its other fields are left alone).
    pub fn fill(&self, s: &mut Summary) {
        let v = |r: &Reduction| r.value.unwrap_or(f64::NAN);
        let count = |x: Option<f64>| x.map(|x| x as u32);
        s.wheel_force_max_n = v(&self.force_max);
        s.wheel_force_min_n = v(&self.force_min);
        if let Some([max_l, max_r, min_l, min_r]) = &self.per_rail {
            s.wheel_force_max_n_left = Some(v(max_l));
            s.wheel_force_max_n_right = Some(v(max_r));
            s.wheel_force_min_n_left = Some(v(min_l));
            s.wheel_force_min_n_right = Some(v(min_r));
        }
        s.wheel_force_initial_n = self.initial_force.unwrap_or(f64::NAN);
        s.carbody_acc_max_ms2 = v(&self.carbody);
        s.base_velocity_max_ms = v(&self.base_v);
        s.zone_contact_ratio_min = v(&self.ratio_min);
        s.zone_contact_ratio_max = v(&self.ratio_max);
        s.contact_iterations_max = count(self.iterations.value);
        s.static_iterations = count(self.static_iterations);
        for (out, p) in s.structure.0.iter_mut().zip(&self.structure) {
            *out = p.peak;
        }
        s.steps = self.rows.saturating_sub(1);
        s.simulated_s = if self.rows > 0 {
            self.last_time - self.first_time
        } else {
            0.0
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn columns(names: &[&str]) -> Vec<String> {
        names.iter().map(|s| s.to_string()).collect()
    }

    /// The figures by their definitions on three hand-made rows: extremes over every row, the
    /// iterations over the rows after the first, the first row's own values.
    #[test]
    fn figures_by_column_name() {
        let cols = columns(&[
            "time",
            "wheel[1].F",
            "wheel[2].F",
            "carbody.a",
            "zone.contact_ratio",
            "solver.iterations",
            "probe.base.v",
        ]);
        let mut f = Figures::new(&cols);
        f.push(&[0.0, 70e3, 71e3, -0.1, 1.0, 9.0, -0.003]);
        f.push(&[0.1, 90e3, 60e3, 0.3, 0.4, 5.0, -0.002]);
        f.push(&[0.2, 75e3, 72e3, -0.5, 0.8, 3.0, 0.001]);
        let mut s = Summary::default();
        f.fill(&mut s);
        assert_eq!(s.wheel_force_max_n, 90e3);
        assert_eq!(s.wheel_force_min_n, 60e3);
        assert_eq!(s.wheel_force_initial_n, 70e3);
        assert_eq!(s.carbody_acc_max_ms2, 0.5);
        assert_eq!(s.zone_contact_ratio_min, 0.4);
        assert_eq!(s.zone_contact_ratio_max, 1.0);
        assert_eq!(s.contact_iterations_max, Some(5));
        assert_eq!(s.static_iterations, Some(9));
        assert_eq!(s.base_velocity_max_ms, 0.003);
        assert_eq!(s.steps, 2);
        assert_eq!(s.simulated_s, 0.2);
    }

    /// A prefixed column counts; an absent one gives NaN or `None`.
    #[test]
    fn prefixed_and_missing_columns() {
        let mut f = Figures::new(&columns(&["time", "SlabTrack.wheel[3].F"]));
        f.push(&[0.0, 5.0]);
        let mut s = Summary::default();
        f.fill(&mut s);
        assert_eq!(s.wheel_force_max_n, 5.0);
        assert!(s.carbody_acc_max_ms2.is_nan());
        assert_eq!(s.contact_iterations_max, None);
    }

    /// A structural peak is the largest value over every row with its row's position and time;
    /// its static value is the `static.` columns' of the first row (a co-simulation's, here
    /// prefixed), not the first row's own, or the one [`Figures::set_static`] hands over; the
    /// serialized summary carries them under their keys and reads them back.
    #[test]
    fn structural_peaks_with_position_and_time() {
        let cols = columns(&[
            "time",
            "track.base_stress_max",
            "track.base_stress_max_x",
            "SlabTrack.static.track.base_stress_max",
            "SlabTrack.static.track.base_stress_max_x",
        ]);
        let mut f = Figures::new(&cols);
        f.push(&[0.0, 1.5e6, 60.3, 1.2e6, 60.1]);
        f.push(&[0.1, 4.0e6, 60.4, 1.2e6, 60.1]);
        f.push(&[0.2, 3.0e6, 61.0, 7.0e6, 10.0]);
        let mut s = Summary::default();
        f.fill(&mut s);
        let p = s.structure.get("base_stress_max_Pa").unwrap();
        assert_eq!((p.value, p.x, p.t), (4.0e6, 60.4, 0.1));
        assert_eq!((p.static_value, p.static_x), (1.2e6, 60.1));
        assert!(
            s.structure
                .get("rail_stress_max_Pa")
                .unwrap()
                .value
                .is_nan()
        );
        let mut g = Figures::new(&cols[..3]);
        g.push(&[0.0, 1.5e6, 60.3]);
        let mut values = [f64::NAN; crate::outputs::STRUCTURE.len()];
        values[8] = 0.9e6;
        values[9] = 59.0;
        g.set_static(&values);
        let mut s2 = Summary::default();
        g.fill(&mut s2);
        let p = s2.structure.get("base_stress_max_Pa").unwrap();
        assert_eq!((p.static_value, p.static_x), (0.9e6, 59.0));
        assert_eq!(crate::outputs::STRUCTURE[8].name, "track.base_stress_max");
        let value = toml::Value::try_from(&s).unwrap();
        assert_eq!(value["base_stress_max_x_m"].as_float(), Some(60.4));
        assert_eq!(value["static_base_stress_max_Pa"].as_float(), Some(1.2e6));
        assert!(value["rail_stress_max_Pa"].as_float().unwrap().is_nan());
        let back: Summary = value.try_into().unwrap();
        assert_eq!(back.structure, s.structure);
    }

    /// Every key the summary serializes is in the one table of names.
    #[test]
    fn keys_are_in_the_table() {
        let Ok(toml::Value::Table(t)) = toml::Value::try_from(Summary {
            contact_iterations_max: Some(1),
            static_iterations: Some(1),
            wheel_force_max_n_left: Some(1.0),
            wheel_force_max_n_right: Some(1.0),
            wheel_force_min_n_left: Some(1.0),
            wheel_force_min_n_right: Some(1.0),
            ..Summary::default()
        }) else {
            panic!("a table")
        };
        for key in t.keys() {
            outputs::summary_key(key);
        }
        for key in Figures::KEYS.iter().chain(&Figures::RAIL_KEYS) {
            assert!(t.contains_key(*key), "{key} is not a field of Summary");
        }
    }
}
