//! The engineering indices of a run and their assessment against limits (docs/assessment.md).
//!
//! Computed from the rows of a run by column name, so that a monolithic passage, a
//! co-simulation and every case of `scope` and `allowable` get them the same way:
//!
//! | index | columns | definition |
//! |---|---|---|
//! | `wheel_load_reduction` (per wheel), `wheel_load_reduction_max` | `wheel[k].F` | ΔP/P = (P₀ − P_min)/P₀, P₀ the static wheel load (or, when the run does not say it, the wheel's force in the first row, its static start) |
//! | `carbody_acc_max_ms2` | `carbody.a`, `carbody[k].a` | max of the absolute value |
//! | `sperling_vertical` | the same | W = 0.896 â_w^0.3, â_w (cm/s²) the largest \|a_w\| over the run of the acceleration weighted by (F(f)/f)^(1/3) below 40 Hz, the Sperling index of the steady oscillation with that weighted amplitude ([`sperling_weighted_peak`]); with `assessment.sperling_record` = T > 0 the spectrum's W = (Σ W_i¹⁰)^(1/10), W_i = 0.896 (A_i³ F(f_i)/f_i)^(1/10) over its lines in [0.5, 40] Hz, of the record zero-padded to T ([`sperling_padded`]); the largest over the cars |
//! | `subgrade_stress_max_Pa` | `zone.subgrade_stress_max` | max |
//! | `subgrade_stress_probe_max_Pa` | `probe.subgrade.stress` | max |
//! | `rail_displacement_max_m`, `slab_displacement_max_m`, `base_displacement_max_m` | `zone.rail_z_max`, `zone.slab_z_max`, `zone.base_z_max` | max (downward) |
//!
//! The carbody acceleration is kept for the spectrum, one value per row and car; past
//! [`SERIES_CAP`] values a series is halved by averaging pairs (and later values are averaged in
//! pairs, fours, … as they come), so memory stays bounded in any run.

use std::cell::RefCell;

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use serde_json::{Map, Value};
use slabtrack::outputs;
use slabtrack::params::AssessmentLimits;

/// Most values kept of one carbody acceleration series (2^20: 524 s at Δt = 5e-4 s).
pub const SERIES_CAP: usize = 1 << 20;

/// Frequency band of the Sperling index, Hz (GB 5599, UIC 513).
pub const SPERLING_BAND_HZ: (f64, f64) = (0.5, 40.0);

/// Zeros appended to a record before the weighted peak's transform, s. The weighting's impulse
/// response reaches over seconds (its weight has a cusp at 0 Hz), and the circular transform
/// wraps it round: with 60 s the index of the default passage moves by less than 2e-4 when the
/// padding is doubled.
pub const SPERLING_PAD_S: f64 = 60.0;

thread_local! {
    /// Each thread's planner: it keeps the plans it made, so the cases of a study that a
    /// thread runs one after another plan each transform length once (the plan for a length
    /// is the same however often it is made, so are the transforms).
    static PLANNER: RefCell<FftPlanner<f64>> = RefCell::new(FftPlanner::new());
    /// Each thread's transform buffer, reused from case to case.
    static BUFFER: RefCell<Vec<Complex<f64>>> = const { RefCell::new(Vec::new()) };
}

/// The indices assessed against a limit, in the order they are reported: the vehicle's
/// ([`VEHICLE`]), then the structure's ([`STRUCTURE`]).
pub const ASSESSED: [&str; 10] = [
    "wheel_load_reduction_max",
    "carbody_acc_max_ms2",
    "sperling_vertical",
    "subgrade_stress_max_Pa",
    "rail_stress_max_Pa",
    "fastener_tension_max_N",
    "slab_stress_max_Pa",
    "base_stress_max_Pa",
    "mortar_pressure_max_Pa",
    "mortar_tension_max_Pa",
];

/// The vehicle's criteria (`--criteria vehicle`).
pub const VEHICLE: [&str; 3] = [
    "wheel_load_reduction_max",
    "carbody_acc_max_ms2",
    "sperling_vertical",
];

/// The structure's criteria (`--criteria structure`): the interface stress and the peaks of
/// the track's internal forces, each the largest of its column over the run.
pub const STRUCTURE: [&str; 7] = [
    "subgrade_stress_max_Pa",
    "rail_stress_max_Pa",
    "fastener_tension_max_N",
    "slab_stress_max_Pa",
    "base_stress_max_Pa",
    "mortar_pressure_max_Pa",
    "mortar_tension_max_Pa",
];

/// The row columns of the structure's criteria after the interface stress, in [`STRUCTURE`]'s
/// order.
const STRUCTURE_COLUMNS: [&str; 6] = [
    "track.rail_stress_max",
    "track.fastener_tension_max",
    "track.slab_stress_max",
    "track.base_stress_max",
    "track.mortar_pressure_max",
    "track.mortar_tension_max",
];

/// Which criteria an assessment applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Criteria {
    /// The vehicle's ([`VEHICLE`]).
    pub vehicle: bool,
    /// The structure's ([`STRUCTURE`]).
    pub structure: bool,
}

impl Default for Criteria {
    fn default() -> Self {
        Criteria {
            vehicle: true,
            structure: true,
        }
    }
}

impl Criteria {
    /// Parses `vehicle`, `structure` or both, comma separated.
    pub fn parse(s: &str) -> Result<Self, String> {
        let mut c = Criteria {
            vehicle: false,
            structure: false,
        };
        for part in s.split(',').map(str::trim) {
            match part {
                "vehicle" => c.vehicle = true,
                "structure" => c.structure = true,
                _ => {
                    return Err(format!(
                        "--criteria {s}: unknown criterion '{part}', expected vehicle, structure or vehicle,structure"
                    ));
                }
            }
        }
        Ok(c)
    }

    /// Whether index `k` belongs to a selected criterion.
    pub fn selects(&self, k: &str) -> bool {
        (self.vehicle && VEHICLE.contains(&k)) || (self.structure && STRUCTURE.contains(&k))
    }

    /// `vehicle`, `structure` or `vehicle,structure`.
    pub fn name(&self) -> &'static str {
        match (self.vehicle, self.structure) {
            (true, true) => "vehicle,structure",
            (true, false) => "vehicle",
            (false, true) => "structure",
            (false, false) => "none",
        }
    }
}

/// The vertical frequency weighting F(f) of the Sperling index (GB 5599, UIC 513):
/// 0.325 f² below 5.9 Hz, 400/f² from 5.9 to 20 Hz, 1 above.
pub fn sperling_weight(f: f64) -> f64 {
    if f < 5.9 {
        0.325 * f * f
    } else if f < 20.0 {
        400.0 / (f * f)
    } else {
        1.0
    }
}

/// The Sperling index of one harmonic component: amplitude `a` (m/s², peak), frequency `f` (Hz).
pub fn sperling_component(a: f64, f: f64) -> f64 {
    let a_cm = 100.0 * a;
    0.896 * (a_cm.powi(3) * sperling_weight(f) / f).powf(0.1)
}

/// The vertical Sperling index of an acceleration series sampled every `dt` seconds, the record
/// as it stands: the mean removed, the amplitude of each line of its discrete Fourier spectrum
/// (2|X_k|/N) inside [`SPERLING_BAND_HZ`] weighted by [`sperling_component`], combined as
/// (Σ W_i¹⁰)^(1/10). `None` when no line falls in the band (a record shorter than 1/40 s, or
/// fewer than 3 values).
pub fn sperling(series: &[f64], dt: f64) -> Option<f64> {
    sperling_padded(series, dt, series.len())
}

/// [`sperling`] of the record zero-padded to `len` values (the record as it stands when it is
/// longer): the mean of the record is removed, then zeros appended, so the lines are
/// 1/(len Δt) apart and each amplitude is 2|X_k|/len — the spectrum of a record of fixed length
/// in which the run is all the motion there is.
pub fn sperling_padded(series: &[f64], dt: f64, len: usize) -> Option<f64> {
    let n = series.len();
    if n < 3 || dt.is_nan() || dt <= 0.0 {
        return None;
    }
    let len = len.max(n);
    let mean = series.iter().sum::<f64>() / n as f64;
    let mut x: Vec<Complex<f64>> = series
        .iter()
        .map(|&a| Complex::new(a - mean, 0.0))
        .chain(std::iter::repeat_n(Complex::new(0.0, 0.0), len - n))
        .collect();
    PLANNER
        .with(|p| p.borrow_mut().plan_fft_forward(len))
        .process(&mut x);
    let df = 1.0 / (len as f64 * dt);
    let mut sum = 0.0;
    let mut lines = 0;
    // Lines below the Nyquist frequency only, each standing for its conjugate too.
    for (k, xk) in x.iter().enumerate().take(len.div_ceil(2)).skip(1) {
        let f = k as f64 * df;
        if f < SPERLING_BAND_HZ.0 || f > SPERLING_BAND_HZ.1 {
            continue;
        }
        let a = 2.0 * xk.norm() / len as f64;
        sum += sperling_component(a, f).powi(10);
        lines += 1;
    }
    (lines > 0).then(|| sum.powf(0.1))
}

/// The amplitude weighting of the time-domain Sperling index: (F(f)/f)^(1/3) up to
/// [`SPERLING_BAND_HZ`]'s 40 Hz, 0 above, so that a sinusoid of amplitude A at f, weighted,
/// has the amplitude A_w with 0.896 A_w^0.3 = [`sperling_component`]`(A, f)`. Below 5.9 Hz it
/// is (0.325 f)^(1/3), which falls to zero at 0 Hz by itself: no lower cut-off, whose sharp
/// edge would ring for seconds and tie the peak to the record's end.
pub fn sperling_amplitude_weight(f: f64) -> f64 {
    if f <= 0.0 || f > SPERLING_BAND_HZ.1 {
        0.0
    } else {
        (sperling_weight(f) / f).cbrt()
    }
}

/// The vertical Sperling index of a transient, independent of the record's length: the
/// acceleration (zero before the record and after it: the run starts at rest and the car runs
/// on smooth track after it) weighted by [`sperling_amplitude_weight`] in the frequency domain
/// and transformed back, W = 0.896 â_w^0.3 with â_w (cm/s²) the largest |a_w| over the
/// record — the Sperling index of the steady oscillation whose weighted amplitude equals the
/// run's largest. For a steady sinusoid it is the standard's index; for several it is at most
/// the sum of their weighted amplitudes where the spectral index combines their W¹⁰. `None` for
/// fewer than 3 values.
pub fn sperling_weighted_peak(series: &[f64], dt: f64) -> Option<f64> {
    let n = series.len();
    if n < 3 || dt.is_nan() || dt <= 0.0 {
        return None;
    }
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a positive number of samples, far below usize::MAX"
    )]
    let pad = (SPERLING_PAD_S / dt).ceil() as usize;
    let len = (n + pad).next_power_of_two();
    let (forward, inverse) = PLANNER.with(|p| {
        let mut p = p.borrow_mut();
        (p.plan_fft_forward(len), p.plan_fft_inverse(len))
    });
    let peak = BUFFER.with(|b| {
        let mut x = b.borrow_mut();
        x.clear();
        x.extend(series.iter().map(|&a| Complex::new(a, 0.0)));
        x.resize(len, Complex::new(0.0, 0.0));
        forward.process(&mut x);
        let df = 1.0 / (len as f64 * dt);
        for (k, xk) in x.iter_mut().enumerate() {
            // Line k and its conjugate len − k carry the same frequency.
            let f = k.min(len - k) as f64 * df;
            *xk *= sperling_amplitude_weight(f) / len as f64;
        }
        inverse.process(&mut x);
        x[..n].iter().fold(0.0_f64, |m, z| m.max(z.re.abs()))
    });
    Some(0.896 * (100.0 * peak).powf(0.3))
}

/// The Sperling index on the record `assessment.sperling_record` defines: `record_s` = 0 the
/// weighted peak ([`sperling_weighted_peak`]); `record_s` > 0 the spectrum of the record
/// zero-padded to `record_s` seconds ([`sperling_padded`]).
pub fn sperling_of_record(series: &[f64], dt: f64, record_s: f64) -> Option<f64> {
    if record_s > 0.0 {
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "a positive number of samples, far below usize::MAX"
        )]
        let len = (record_s / dt).round() as usize;
        sperling_padded(series, dt, len)
    } else {
        sperling_weighted_peak(series, dt)
    }
}

/// A series kept within [`SERIES_CAP`] values by averaging in pairs.
#[derive(Clone, Debug, Default)]
struct Series {
    data: Vec<f64>,
    /// Rows per kept value.
    stride: usize,
    acc: f64,
    pending: usize,
}

impl Series {
    fn new() -> Self {
        Series {
            stride: 1,
            ..Series::default()
        }
    }

    fn push(&mut self, x: f64) {
        self.acc += x;
        self.pending += 1;
        if self.pending < self.stride {
            return;
        }
        self.data.push(self.acc / self.stride as f64);
        self.acc = 0.0;
        self.pending = 0;
        if self.data.len() >= SERIES_CAP {
            let halved: Vec<f64> = self
                .data
                .chunks_exact(2)
                .map(|p| 0.5 * (p[0] + p[1]))
                .collect();
            self.data = halved;
            self.stride *= 2;
        }
    }
}

/// The limits of the assessed indices.
#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// ΔP/P.
    pub wheel_load_reduction: f64,
    /// Carbody acceleration, m/s².
    pub carbody_acceleration: f64,
    /// Sperling index.
    pub sperling: f64,
    /// The record the Sperling index is computed on, s (`assessment.sperling_record`): 0 the
    /// weighted peak, T > 0 the spectrum of the record zero-padded to T.
    pub sperling_record: f64,
    /// Interface stress, Pa; `None`: not assessed.
    pub subgrade_stress: Option<f64>,
    /// The structure's limits after the interface stress, in [`STRUCTURE`]'s order (Pa, N);
    /// `None`: not assessed.
    pub structure: [Option<f64>; 6],
    /// The criteria applied.
    pub criteria: Criteria,
}

impl From<&AssessmentLimits> for Limits {
    fn from(a: &AssessmentLimits) -> Self {
        let set = |v: f64| (v > 0.0).then_some(v);
        Limits {
            wheel_load_reduction: a.wheel_load_reduction,
            carbody_acceleration: a.carbody_acceleration,
            sperling: a.sperling,
            sperling_record: a.sperling_record,
            subgrade_stress: set(a.subgrade_stress),
            structure: [
                a.rail_stress,
                a.fastener_tension,
                a.slab_stress,
                a.base_stress,
                a.mortar_pressure,
                a.mortar_tension,
            ]
            .map(set),
            criteria: Criteria::default(),
        }
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits::from(&AssessmentLimits::default())
    }
}

impl Limits {
    /// The limit of an assessed index by its summary key, `None` when it is not assessed.
    pub fn of(&self, index: &str) -> Option<f64> {
        if !self.criteria.selects(index) {
            return None;
        }
        match index {
            "wheel_load_reduction_max" => Some(self.wheel_load_reduction),
            "carbody_acc_max_ms2" => Some(self.carbody_acceleration),
            "sperling_vertical" => Some(self.sperling),
            "subgrade_stress_max_Pa" => self.subgrade_stress,
            _ => STRUCTURE[1..]
                .iter()
                .position(|&k| k == index)
                .and_then(|i| self.structure[i]),
        }
    }

    /// The limits as the summary writes them (`null`: not assessed).
    pub fn json(&self) -> Value {
        let mut m = Map::new();
        for k in ASSESSED {
            m.insert(k.into(), self.of(k).map_or(Value::Null, Value::from));
        }
        Value::Object(m)
    }
}

/// The `p`-th percentile (0–100) of `v` (sorted in place), linear between the order
/// statistics; `None` for no values.
pub fn percentile_of(v: &mut [f64], p: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let rank = (p / 100.0).clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let (i, t) = (rank.floor() as usize, rank.fract());
    Some(if i + 1 < v.len() {
        v[i] + t * (v[i + 1] - v[i])
    } else {
        v[i]
    })
}

/// The indices of a run.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Values {
    /// ΔP/P of each wheel.
    pub wheel_load_reduction: Vec<f64>,
    /// The largest ΔP/P.
    pub wheel_load_reduction_max: Option<f64>,
    /// Peak carbody acceleration magnitude, m/s².
    pub carbody_acc_max: Option<f64>,
    /// Vertical Sperling index (largest over the cars).
    pub sperling_vertical: Option<f64>,
    /// Peak stress at the base–subgrade interface in the zone, Pa.
    pub subgrade_stress_max: Option<f64>,
    /// Peak of that stress at the probe, Pa.
    pub subgrade_stress_probe_max: Option<f64>,
    /// Peak rail displacement in the zone, m (downward).
    pub rail_displacement_max: Option<f64>,
    /// Peak slab displacement in the zone, m.
    pub slab_displacement_max: Option<f64>,
    /// Peak base displacement in the zone, m.
    pub base_displacement_max: Option<f64>,
    /// The structure's peaks after the interface stress, in [`STRUCTURE`]'s order (Pa, N).
    pub structure: [Option<f64>; 6],
}

impl Values {
    /// Each index at the `p`-th percentile (0–100) over `runs` (passages of the same case on
    /// different rails), by linear interpolation between the order statistics (numpy's
    /// default); an index some run lacks is absent. The runs must have the same wheels.
    pub fn percentile(runs: &[Values], p: f64) -> Values {
        let at = |pick: &dyn Fn(&Values) -> Option<f64>| -> Option<f64> {
            let mut v: Vec<f64> = runs.iter().map(pick).collect::<Option<_>>()?;
            percentile_of(&mut v, p)
        };
        let wheels = runs.first().map_or(0, |r| r.wheel_load_reduction.len());
        Values {
            wheel_load_reduction: (0..wheels)
                .map(|k| at(&|r| r.wheel_load_reduction.get(k).copied()).unwrap_or(f64::NAN))
                .collect(),
            wheel_load_reduction_max: at(&|r| r.wheel_load_reduction_max),
            carbody_acc_max: at(&|r| r.carbody_acc_max),
            sperling_vertical: at(&|r| r.sperling_vertical),
            subgrade_stress_max: at(&|r| r.subgrade_stress_max),
            subgrade_stress_probe_max: at(&|r| r.subgrade_stress_probe_max),
            rail_displacement_max: at(&|r| r.rail_displacement_max),
            slab_displacement_max: at(&|r| r.slab_displacement_max),
            base_displacement_max: at(&|r| r.base_displacement_max),
            structure: std::array::from_fn(|i| at(&|r| r.structure[i])),
        }
    }

    /// An assessed index by its summary key.
    pub fn get(&self, index: &str) -> Option<f64> {
        match index {
            "wheel_load_reduction_max" => self.wheel_load_reduction_max,
            "carbody_acc_max_ms2" => self.carbody_acc_max,
            "sperling_vertical" => self.sperling_vertical,
            "subgrade_stress_max_Pa" => self.subgrade_stress_max,
            _ => STRUCTURE[1..]
                .iter()
                .position(|&k| k == index)
                .and_then(|i| self.structure[i]),
        }
    }

    /// The indices against `limits`.
    pub fn assess(&self, limits: &Limits) -> Verdict {
        let mut utilisation = Vec::new();
        let mut missing = Vec::new();
        for k in ASSESSED {
            let Some(limit) = limits.of(k) else { continue };
            match self.get(k) {
                Some(v) => utilisation.push((k, v / limit)),
                None => missing.push(k),
            }
        }
        let governing = utilisation
            .iter()
            .copied()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k);
        let pass = utilisation.iter().all(|&(_, u)| u <= 1.0);
        Verdict {
            pass,
            governing,
            utilisation,
            missing,
        }
    }

    /// The summary's keys of the indices.
    pub fn json(&self) -> Map<String, Value> {
        let v = |x: Option<f64>| x.map_or(Value::Null, Value::from);
        let mut m = Map::new();
        m.insert(
            "wheel_load_reduction".into(),
            Value::from(self.wheel_load_reduction.clone()),
        );
        m.insert(
            "wheel_load_reduction_max".into(),
            v(self.wheel_load_reduction_max),
        );
        m.insert("carbody_acc_max_ms2".into(), v(self.carbody_acc_max));
        m.insert("sperling_vertical".into(), v(self.sperling_vertical));
        m.insert("subgrade_stress_max_Pa".into(), v(self.subgrade_stress_max));
        m.insert(
            "subgrade_stress_probe_max_Pa".into(),
            v(self.subgrade_stress_probe_max),
        );
        m.insert(
            "rail_displacement_max_m".into(),
            v(self.rail_displacement_max),
        );
        m.insert(
            "slab_displacement_max_m".into(),
            v(self.slab_displacement_max),
        );
        m.insert(
            "base_displacement_max_m".into(),
            v(self.base_displacement_max),
        );
        m
    }
}

/// The indices of a run against their limits.
#[derive(Clone, Debug, PartialEq)]
pub struct Verdict {
    /// Every assessed index within its limit (an index equal to its limit passes).
    pub pass: bool,
    /// The index nearest to (or furthest beyond) its limit.
    pub governing: Option<&'static str>,
    /// Value over limit of every assessed index that has a value.
    pub utilisation: Vec<(&'static str, f64)>,
    /// Assessed indices the run has no value for (their columns are absent).
    pub missing: Vec<&'static str>,
}

impl Verdict {
    /// The indices beyond their limits.
    pub fn exceeded(&self) -> Vec<&'static str> {
        self.utilisation
            .iter()
            .filter(|&&(_, u)| u > 1.0)
            .map(|&(k, _)| k)
            .collect()
    }

    /// `assessment` of the summary.
    pub fn json(&self) -> Value {
        let mut u = Map::new();
        for &(k, x) in &self.utilisation {
            u.insert(k.into(), Value::from(x));
        }
        let mut m = Map::new();
        m.insert("pass".into(), Value::from(self.pass));
        m.insert(
            "governing".into(),
            self.governing.map_or(Value::Null, Value::from),
        );
        m.insert("exceeded".into(), Value::from(self.exceeded()));
        m.insert("utilisation".into(), Value::Object(u));
        m.insert("not_assessed".into(), Value::from(self.missing.clone()));
        Value::Object(m)
    }
}

/// Running computation of the indices from the rows of a run.
#[derive(Clone, Debug)]
pub struct Indices {
    wheels: Vec<usize>,
    /// P₀ of every wheel; `None` until the first row when the run did not give it.
    p0: Option<Vec<f64>>,
    force_min: Vec<f64>,
    carbody: Vec<usize>,
    acc_max: Option<f64>,
    series: Vec<Series>,
    maxima: [(Option<usize>, Option<f64>); 11],
    rows: usize,
    first_time: f64,
    last_time: f64,
    sperling_record: f64,
}

impl Indices {
    /// The indices of a run with `columns` (`columns[0]` is the time); `static_wheel_load` is
    /// P₀, or `None` to take each wheel's force in the first row.
    pub fn new(columns: &[String], static_wheel_load: Option<f64>) -> Self {
        let find = |want: &dyn Fn(&str) -> bool| -> Vec<usize> {
            columns
                .iter()
                .enumerate()
                .filter(|(_, c)| outputs::names(c, want))
                .map(|(i, _)| i)
                .collect()
        };
        let wheels = find(&outputs::is_wheel_force);
        let carbody = find(&outputs::is_carbody_acceleration);
        let one = |n: &'static str| find(&move |c: &str| c == n).first().copied();
        let maxima = [
            outputs::ZONE_SUBGRADE_STRESS_MAX,
            outputs::PROBE_SUBGRADE_STRESS,
            outputs::ZONE_RAIL_Z_MAX,
            outputs::ZONE_SLAB_Z_MAX,
            outputs::ZONE_BASE_Z_MAX,
            STRUCTURE_COLUMNS[0],
            STRUCTURE_COLUMNS[1],
            STRUCTURE_COLUMNS[2],
            STRUCTURE_COLUMNS[3],
            STRUCTURE_COLUMNS[4],
            STRUCTURE_COLUMNS[5],
        ]
        .map(|n| (one(n), None));
        Indices {
            p0: static_wheel_load.map(|p| vec![p; wheels.len()]),
            force_min: vec![f64::INFINITY; wheels.len()],
            series: carbody.iter().map(|_| Series::new()).collect(),
            wheels,
            carbody,
            acc_max: None,
            maxima,
            rows: 0,
            first_time: 0.0,
            last_time: 0.0,
            sperling_record: 0.0,
        }
    }

    /// The Sperling index on the record `record_s` defines ([`sperling_of_record`]; the
    /// default, 0, is the weighted peak); before the first row.
    pub fn with_sperling_record(mut self, record_s: f64) -> Self {
        self.sperling_record = record_s;
        self
    }

    /// Takes one row.
    pub fn push(&mut self, row: &[f64]) {
        if self.rows == 0 {
            self.first_time = row[0];
            if self.p0.is_none() {
                self.p0 = Some(self.wheels.iter().map(|&c| row[c]).collect());
            }
        }
        self.last_time = row[0];
        self.rows += 1;
        for (m, &c) in self.force_min.iter_mut().zip(&self.wheels) {
            if row[c].is_finite() {
                *m = m.min(row[c]);
            }
        }
        for (s, &c) in self.series.iter_mut().zip(&self.carbody) {
            let a = row[c];
            if a.is_finite() {
                self.acc_max = Some(self.acc_max.map_or(a.abs(), |m: f64| m.max(a.abs())));
            }
            s.push(if a.is_finite() { a } else { 0.0 });
        }
        for (col, max) in &mut self.maxima {
            if let Some(c) = *col
                && row[c].is_finite()
            {
                *max = Some(max.map_or(row[c], |m: f64| m.max(row[c])));
            }
        }
    }

    /// Whether an index that can only grow over a run (each assessed index but Sperling's,
    /// which is a spectrum's) already breaks its limit in `limits`: the run then fails
    /// whatever its remaining rows (nothing allocates).
    pub fn breaks(&self, limits: &Limits) -> bool {
        ASSESSED.iter().any(|&k| {
            let Some(limit) = limits.of(k) else {
                return false;
            };
            let v = match k {
                "wheel_load_reduction_max" => match &self.p0 {
                    Some(p0) if self.rows > 0 => p0
                        .iter()
                        .zip(&self.force_min)
                        .map(|(&p, &f)| (p - f) / p)
                        .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x)))),
                    _ => None,
                },
                "carbody_acc_max_ms2" => self.acc_max,
                "sperling_vertical" => None,
                "subgrade_stress_max_Pa" => self.maxima[0].1,
                _ => STRUCTURE[1..]
                    .iter()
                    .position(|&s| s == k)
                    .and_then(|i| self.maxima[5 + i].1),
            };
            v.is_some_and(|v| v / limit > 1.0)
        })
    }

    /// The indices of the rows so far.
    pub fn values(&self) -> Values {
        let reduction: Vec<f64> = match &self.p0 {
            Some(p0) if self.rows > 0 => p0
                .iter()
                .zip(&self.force_min)
                .map(|(&p, &f)| (p - f) / p)
                .collect(),
            _ => Vec::new(),
        };
        let max = reduction
            .iter()
            .copied()
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
        // Fixed-step runs: the row interval is the run's length over its intervals.
        let dt = if self.rows > 1 {
            (self.last_time - self.first_time) / (self.rows - 1) as f64
        } else {
            0.0
        };
        let sperling_vertical = self
            .series
            .iter()
            .filter_map(|s| sperling_of_record(&s.data, dt * s.stride as f64, self.sperling_record))
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
        let [stress, probe, rail, slab, base, s0, s1, s2, s3, s4, s5] = self.maxima.map(|(_, m)| m);
        Values {
            wheel_load_reduction: reduction,
            wheel_load_reduction_max: max,
            carbody_acc_max: self.acc_max,
            sperling_vertical,
            subgrade_stress_max: stress,
            subgrade_stress_probe_max: probe,
            rail_displacement_max: rail,
            slab_displacement_max: slab,
            base_displacement_max: base,
            structure: [s0, s1, s2, s3, s4, s5],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A run stops being able to pass at the first row after which a growing index is beyond
    /// its limit: `breaks` turns true there, stays true, and the whole run's verdict is a
    /// failure however the later rows go; below the limit it is false.
    #[test]
    fn breaks_at_the_first_row_beyond_a_limit() {
        let columns = outputs::passage_columns(4, 1);
        let rail = columns
            .iter()
            .position(|c| c == STRUCTURE_COLUMNS[0])
            .expect("rail stress column");
        let p = 70e3;
        let limits = Limits {
            structure: [Some(100e6), None, None, None, None, None],
            ..Limits::from(&AssessmentLimits::default())
        };
        let mut ind = Indices::new(&columns, Some(p));
        let stress = [10e6, 60e6, 100e6, 101e6, 20e6, 5e6];
        for (i, &sigma) in stress.iter().enumerate() {
            let mut row = vec![f64::NAN; columns.len()];
            row[0] = i as f64 * 1e-3;
            for &c in &ind.wheels.clone() {
                row[c] = p;
            }
            row[rail] = sigma;
            ind.push(&row);
            assert_eq!(ind.breaks(&limits), i >= 3, "row {i}");
        }
        assert!(!ind.values().assess(&limits).pass);
    }

    /// The percentile over seeds is numpy's default (linear between order statistics):
    /// np.percentile([4, 1, 3, 2], 95) = 3.85, the 0th and 100th the extremes, one value itself.
    #[test]
    fn percentile_is_numpys_linear_one() {
        let mut v = [4.0, 1.0, 3.0, 2.0];
        assert!((percentile_of(&mut v, 95.0).unwrap() - 3.85).abs() < 1e-12);
        assert_eq!(percentile_of(&mut v, 0.0), Some(1.0));
        assert_eq!(percentile_of(&mut v, 100.0), Some(4.0));
        assert_eq!(percentile_of(&mut [0.7], 95.0), Some(0.7));
        assert_eq!(percentile_of(&mut [], 95.0), None);
        let run = |x: f64| Values {
            wheel_load_reduction: vec![x, 2.0 * x],
            wheel_load_reduction_max: Some(2.0 * x),
            carbody_acc_max: Some(x),
            ..Default::default()
        };
        let p = Values::percentile(&[run(0.1), run(0.3), run(0.2)], 50.0);
        assert!((p.wheel_load_reduction_max.unwrap() - 0.4).abs() < 1e-12);
        assert!((p.wheel_load_reduction[0] - 0.2).abs() < 1e-12);
        assert_eq!(p.sperling_vertical, None);
    }

    /// A pure sinusoid of amplitude A at a line of the spectrum (f₀ = m/(N Δt)) has one line,
    /// of amplitude A, so the index is the single component's W = 0.896 (A³ F(f₀)/f₀)^(1/10),
    /// A in cm/s², computed here by hand from the weighting's three ranges. Tolerance 1e-6
    /// relative: the FFT's round-off on 4 000 values is ~1e-13 of A, and W goes as A^0.3.
    #[test]
    fn sperling_of_a_pure_sinusoid() {
        let dt = 1e-3;
        let n = 4000; // 4 s: lines every 0.25 Hz
        for (m, amplitude) in [(8, 0.3), (40, 0.5), (100, 0.05), (120, 1.2)] {
            let f0 = m as f64 / (n as f64 * dt);
            let a: Vec<f64> = (0..n)
                .map(|i| amplitude * (2.0 * PI * f0 * i as f64 * dt).sin() + 0.01)
                .collect();
            let weight = match f0 {
                f if f < 5.9 => 0.325 * f * f,
                f if f < 20.0 => 400.0 / (f * f),
                _ => 1.0,
            };
            let by_hand = 0.896 * ((100.0 * amplitude).powi(3) * weight / f0).powf(0.1);
            let w = sperling(&a, dt).expect("lines in the band");
            assert!(
                (w / by_hand - 1.0).abs() < 1e-6,
                "f0 = {f0} Hz: {w} against {by_hand}"
            );
        }
    }

    /// Two sinusoids on two lines combine as (W₁¹⁰ + W₂¹⁰)^(1/10), and a line outside
    /// [0.5, 40] Hz does not count (tolerance as above).
    #[test]
    fn sperling_combines_lines_and_keeps_to_its_band() {
        let dt = 1e-3;
        let n = 4000;
        let f = |m: usize| m as f64 / (n as f64 * dt);
        let (f1, f2, f_out) = (f(6), f(36), f(200));
        let a: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                0.4 * (2.0 * PI * f1 * t).cos()
                    + 0.2 * (2.0 * PI * f2 * t).sin()
                    + 3.0 * (2.0 * PI * f_out * t).sin()
            })
            .collect();
        let (w1, w2) = (sperling_component(0.4, f1), sperling_component(0.2, f2));
        let expected = (w1.powi(10) + w2.powi(10)).powf(0.1);
        let w = sperling(&a, dt).unwrap();
        assert!((w / expected - 1.0).abs() < 1e-6, "{w} against {expected}");
    }

    /// The acceleration form W = 0.896 (A³ F/f)^(1/10) against the displacement form that GB 5599
    /// and the Sperling literature also publish, W = 2.7 (z³ f⁵ F)^(1/10) with z the displacement
    /// amplitude in cm (A = (2πf)² z): the two agree to the rounding of the published constant
    /// 2.7 (0.896 (2π)^0.6 = 2.6985, so within 0.06 %), for any amplitude and frequency.
    #[test]
    fn sperling_forms_agree_within_the_published_rounding() {
        for (z_cm, f) in [(0.5, 1.0), (0.1, 3.0), (0.01, 8.0), (0.001, 30.0)] {
            let a = (2.0 * PI * f).powi(2) * z_cm / 100.0; // m/s²
            let displacement_form =
                2.7 * (f64::powi(z_cm, 3) * f.powi(5) * sperling_weight(f)).powf(0.1);
            let w = sperling_component(a, f);
            assert!(
                (w / displacement_form - 1.0).abs() < 0.6e-3,
                "z = {z_cm} cm, f = {f} Hz: {w} against {displacement_form}"
            );
        }
    }

    /// A steady sinusoid of amplitude A at f, weighted in the time domain, peaks at
    /// A (F(f)/f)^(1/3), so the weighted peak's index is the standard's single component
    /// 0.896 (A³ F/f)^(1/10) in each of the weighting's three ranges. The sinusoid runs 20 s
    /// between 2 s cosine ramps (a record that starts and ends at rest, as a passage does);
    /// the ramps spread its line over ±0.5 Hz, across which the weight varies: 1.6e-4 of W at
    /// 1 Hz, below 3e-5 at the others (the same computation in numpy), so the tolerance is 1e-3.
    #[test]
    fn sperling_weighted_peak_of_a_sinusoid_is_the_component() {
        let dt = 1e-3;
        let (ramp, steady) = (2.0, 20.0);
        let n = ((2.0 * ramp + steady) / dt) as usize;
        for (f0, amplitude) in [(1.0, 0.3), (4.0, 0.5), (10.0, 0.05), (30.0, 1.2)] {
            let a: Vec<f64> = (0..n)
                .map(|i| {
                    let t = i as f64 * dt;
                    let edge = (t.min(2.0 * ramp + steady - t) / ramp).min(1.0);
                    let window = 0.5 - 0.5 * (PI * edge).cos();
                    window * amplitude * (2.0 * PI * f0 * t).sin()
                })
                .collect();
            let w = sperling_weighted_peak(&a, dt).unwrap();
            let component = sperling_component(amplitude, f0);
            assert!(
                (w / component - 1.0).abs() < 1e-3,
                "f0 = {f0} Hz: {w} against {component}"
            );
        }
        assert!(sperling_amplitude_weight(0.0) == 0.0 && sperling_amplitude_weight(50.0) == 0.0);
    }

    /// The reason for the weighted peak: a transient (a decaying 1.2 Hz bounce with a 6 Hz
    /// ripple) followed by rest gives the same weighted peak whatever the length of the rest
    /// recorded after it (to round-off, 1e-9), while the spectrum of the record as it stands
    /// falls as its length grows (about T^(−0.2)); the spectrum padded to a fixed 40 s record
    /// moves only through the record's mean, removed before the padding (the transient's mean
    /// over 8 s or over 32 s, a change of the index of 1.5e-3: tolerance 2e-3).
    #[test]
    fn sperling_weighted_peak_does_not_depend_on_the_record_length() {
        let dt = 1e-3;
        let transient = |t: f64| {
            (-1.5 * t).exp() * (0.4 * (2.0 * PI * 1.2 * t).sin() + 0.1 * (2.0 * PI * 6.0 * t).sin())
        };
        let record = |seconds: f64| -> Vec<f64> {
            (0..(seconds / dt) as usize)
                .map(|i| {
                    let t = i as f64 * dt;
                    // The transient rings down over 8 s (e^-12), then rest.
                    if t < 8.0 { transient(t) } else { 0.0 }
                })
                .collect()
        };
        let (short, long) = (record(8.0), record(32.0));
        let peak = (
            sperling_weighted_peak(&short, dt).unwrap(),
            sperling_weighted_peak(&long, dt).unwrap(),
        );
        assert!((peak.0 / peak.1 - 1.0).abs() < 1e-9, "{peak:?}");
        let spectrum = (sperling(&short, dt).unwrap(), sperling(&long, dt).unwrap());
        let ratio = spectrum.1 / spectrum.0;
        assert!(
            (ratio / 4.0_f64.powf(-0.2) - 1.0).abs() < 0.05,
            "{spectrum:?}: ratio {ratio}"
        );
        let padded = (
            sperling_of_record(&short, dt, 40.0).unwrap(),
            sperling_of_record(&long, dt, 40.0).unwrap(),
        );
        assert!((padded.0 / padded.1 - 1.0).abs() < 2e-3, "{padded:?}");
        assert_eq!(sperling_of_record(&long, dt, 1.0), sperling(&long, dt));
    }

    /// The weighting is continuous to its two-digit rounding at 5.9 Hz (0.325·5.9² = 11.31
    /// against 400/5.9² = 11.49) and exactly at 20 Hz.
    #[test]
    fn sperling_weighting_joins_its_ranges() {
        let below = sperling_weight(5.9 - 1e-12);
        let above = sperling_weight(5.9);
        assert!((below / above - 1.0).abs() < 0.02, "{below} {above}");
        assert!((sperling_weight(20.0 - 1e-12) - 1.0).abs() < 1e-9);
    }

    /// ΔP/P per wheel from the smallest force and P₀, given or from the first row; the verdict
    /// names the index furthest beyond its limit; rows without the structure's columns leave
    /// its assessed indices missing, and `--criteria vehicle` does not ask for them.
    #[test]
    fn wheel_load_reduction_and_verdict() {
        let cols: Vec<String> = ["time", "wheel[1].F", "wheel[2].F", "carbody.a"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let rows = [
            [0.0, 80e3, 76e3, 0.0],
            [0.1, 20e3, 70e3, 0.5],
            [0.2, 90e3, 60e3, -1.5],
        ];
        let mut given = Indices::new(&cols, Some(76e3));
        let mut first = Indices::new(&cols, None);
        for r in &rows {
            given.push(r);
            first.push(r);
        }
        let v = given.values();
        assert_eq!(v.wheel_load_reduction, vec![56.0 / 76.0, 16.0 / 76.0]);
        assert_eq!(v.wheel_load_reduction_max, Some(56.0 / 76.0));
        assert_eq!(v.carbody_acc_max, Some(1.5));
        assert_eq!(
            first.values().wheel_load_reduction,
            vec![60.0 / 80.0, 16.0 / 76.0]
        );
        assert_eq!(v.subgrade_stress_max, None);
        let verdict = v.assess(&Limits::default());
        assert!(!verdict.pass);
        let exceeded = verdict.exceeded();
        assert!(exceeded.starts_with(&["wheel_load_reduction_max", "carbody_acc_max_ms2"]));
        let (top, _) = verdict
            .utilisation
            .iter()
            .copied()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert_eq!(verdict.governing, Some(top));
        assert_eq!(
            verdict.missing,
            vec![
                "rail_stress_max_Pa",
                "fastener_tension_max_N",
                "slab_stress_max_Pa",
                "base_stress_max_Pa",
                "mortar_pressure_max_Pa",
            ]
        );
        let vehicle = Limits {
            criteria: Criteria::parse("vehicle").unwrap(),
            ..Limits::default()
        };
        let only = v.assess(&vehicle);
        assert!(only.missing.is_empty());
        assert_eq!(only.governing, verdict.governing);
        assert_eq!(
            Criteria::parse("structure, vehicle").unwrap(),
            Criteria::default()
        );
        assert!(Criteria::parse("ride").unwrap_err().contains("'ride'"));
        let with_stress = Limits {
            subgrade_stress: Some(1e5),
            criteria: Criteria::parse("structure").unwrap(),
            ..Limits::default()
        };
        assert_eq!(
            v.assess(&with_stress).missing[..2],
            ["subgrade_stress_max_Pa", "rail_stress_max_Pa"]
        );
    }

    /// A series past the cap is halved by averaging pairs and keeps its length bounded.
    #[test]
    fn series_stay_bounded() {
        let mut s = Series::new();
        for i in 0..(3 * SERIES_CAP) {
            s.push(i as f64);
        }
        assert!(s.data.len() < SERIES_CAP);
        assert_eq!(s.stride, 4);
        assert_eq!(s.data[0], 1.5);
    }
}
