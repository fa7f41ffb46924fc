//! `slabtrack receptance --measured FILE.csv --fit NAME[,NAME…]`: the named track parameters
//! fitted to a measured point receptance.
//!
//! The model's point receptance above the loaded fastener (the one `slabtrack receptance`
//! loads, or at the mid-span beside it with `--fit-at mid-span`) is fitted to the measured one
//! over the band `--band FMIN,FMAX` by least squares on the log magnitude,
//!
//! ```text
//! r_i = ln |α(f_i; p)| − ln |α_meas(f_i)|      (and, with a phase column, arg α − arg α_meas)
//! ```
//!
//! by the Levenberg–Marquardt method of the `levenberg-marquardt` crate. Each parameter p_k
//! stays inside its registry range [lo, hi] through p = lo (hi/lo)^σ(u) (σ the logistic
//! function; a zero lower bound taken as hi × 1e-6), u the unconstrained unknown; the Jacobian
//! is the forward difference in u. With J_k = ∂r/∂ ln p_k at the optimum and s² = Σ r² /
//! (m − n) the covariance of ln p is s² (JᵀJ)⁻¹, so √ of its diagonal is each parameter's
//! relative standard uncertainty; a parameter whose uncertainty exceeds 50 % (or JᵀJ
//! singular) is reported as not identifiable from the band.

use std::cell::{Cell, RefCell};
use std::f64::consts::PI;
use std::path::Path;

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};

use slabtrack::fe::{FeSystem, c64};
use slabtrack::params::{Numerics, Scenario, Settlement};

/// Largest measured-receptance file read, bytes.
pub const MAX_MEASURED_BYTES: u64 = 16 << 20;
/// A parameter whose relative standard uncertainty exceeds this is not identifiable.
pub const IDENTIFIABLE: f64 = 0.5;

/// A measured receptance: frequencies, Hz, magnitudes, m/N, and optionally phases, degrees.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// Frequencies, increasing, Hz.
    pub f: Vec<f64>,
    /// Magnitudes |α|, m/N.
    pub mag: Vec<f64>,
    /// Phases arg α, degrees, if the file has a third column.
    pub phase_deg: Option<Vec<f64>>,
}

/// Reads a measured receptance: CSV rows `f_Hz, magnitude_m_per_N[, phase_deg]`, an optional
/// header line first (a line whose first field is not a number). The message names the file,
/// the line and the column.
pub fn read_measured(path: &Path) -> Result<Measured, String> {
    let name = path.display();
    let meta = std::fs::metadata(path).map_err(|e| format!("--measured {name}: {e}"))?;
    if meta.len() > MAX_MEASURED_BYTES {
        return Err(format!(
            "--measured {name}: {} bytes, at most {MAX_MEASURED_BYTES}",
            meta.len()
        ));
    }
    let text = std::fs::read_to_string(path).map_err(|e| format!("--measured {name}: {e}"))?;
    const COLUMNS: [&str; 3] = ["frequency (Hz)", "magnitude (m/N)", "phase (deg)"];
    let (mut f, mut mag, mut phase) = (Vec::new(), Vec::new(), Vec::new());
    let mut width = None;
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.is_empty() && width.is_none() && fields[0].parse::<f64>().is_err() {
            // The header.
            width = Some(fields.len());
            continue;
        }
        if !(2..=3).contains(&fields.len()) || width.is_some_and(|w| w != fields.len()) {
            return Err(format!(
                "--measured {name} line {}: {} columns, expected frequency, magnitude and \
                 optionally phase",
                n + 1,
                fields.len()
            ));
        }
        width = Some(fields.len());
        let mut v = [0.0; 3];
        for (c, field) in fields.iter().enumerate() {
            v[c] = field
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    format!(
                        "--measured {name} line {}, column {}: '{field}' is not a number",
                        n + 1,
                        COLUMNS[c]
                    )
                })?;
        }
        if v[0] <= 0.0 || f.last().is_some_and(|&last| v[0] <= last) {
            return Err(format!(
                "--measured {name} line {}, column {}: {} must be > 0 and above the line \
                 before's",
                n + 1,
                COLUMNS[0],
                v[0]
            ));
        }
        if v[1] <= 0.0 {
            return Err(format!(
                "--measured {name} line {}, column {}: {} must be > 0",
                n + 1,
                COLUMNS[1],
                v[1]
            ));
        }
        f.push(v[0]);
        mag.push(v[1]);
        if fields.len() == 3 {
            phase.push(v[2]);
        }
    }
    if f.len() < 2 {
        return Err(format!("--measured {name}: fewer than two rows"));
    }
    Ok(Measured {
        phase_deg: (phase.len() == f.len()).then_some(phase),
        f,
        mag,
    })
}

/// A parameter to fit: its registry index, name and bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct FitParam {
    /// Index in [`Scenario::specs`].
    pub index: usize,
    /// Dotted name.
    pub name: &'static str,
    /// Lower bound of the fit (the registry's minimum, or its maximum × 1e-6 for a zero one).
    pub lo: f64,
    /// Upper bound (the registry's maximum).
    pub hi: f64,
}

/// Parses `--fit NAME[,NAME…]`: real track parameters of the registry, each once.
pub fn parse_fit(list: &str) -> Result<Vec<FitParam>, String> {
    let mut out: Vec<FitParam> = Vec::new();
    for name in list.split(',').map(str::trim) {
        let Some(index) = Scenario::index_of(name) else {
            return Err(format!(
                "--fit {name}: unknown parameter; expected real track parameters of \
                 `slabtrack params`, e.g. fastener.stiffness,fastener.damping"
            ));
        };
        let s = &Scenario::specs()[index];
        if !s.track
            || s.kind != slabtrack::ParamKind::Real
            || s.max.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
        {
            return Err(format!(
                "--fit {name}: not a real track parameter with a positive range (its range is \
                 [{}, {}] {})",
                s.min, s.max, s.unit
            ));
        }
        if out.iter().any(|p| p.index == index) {
            return Err(format!("--fit {name}: named twice"));
        }
        let lo = if s.min > 0.0 { s.min } else { s.max * 1e-6 };
        out.push(FitParam {
            index,
            name: s.name,
            lo,
            hi: s.max,
        });
    }
    Ok(out)
}

/// Parses `--band FMIN,FMAX` against the measured frequencies.
pub fn parse_band(band: &str, m: &Measured) -> Result<(f64, f64), String> {
    let (f0, f1) = (m.f[0], m.f[m.f.len() - 1]);
    let range = format!("within the measured frequencies [{f0}, {f1}] Hz");
    let parts: Vec<&str> = band.split(',').map(str::trim).collect();
    let v: Vec<f64> = parts.iter().filter_map(|p| p.parse().ok()).collect();
    if parts.len() != 2 || v.len() != 2 || v[0].partial_cmp(&v[1]) != Some(std::cmp::Ordering::Less)
    {
        return Err(format!(
            "--band {band}: expected FMIN,FMAX in Hz with FMIN < FMAX, {range}"
        ));
    }
    if v[0] < f0 || v[1] > f1 {
        return Err(format!("--band {band}: must lie {range}"));
    }
    let inside = m.f.iter().filter(|&&f| f >= v[0] && f <= v[1]).count();
    if inside < 3 {
        return Err(format!(
            "--band {band}: holds {inside} measured frequencies, at least 3 needed"
        ));
    }
    Ok((v[0], v[1]))
}

/// Where the fitted receptance is taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FitAt {
    /// Above the loaded fastener.
    Fastener,
    /// At the middle of the bay beside it.
    MidSpan,
}

/// The model whose point receptance is fitted: a scenario, its settlement as the receptance
/// takes it, the mesh, the point.
pub struct Model {
    /// The scenario the fitted values go into.
    pub scenario: Scenario,
    /// The settlement of the harmonic problem (flat or the scenario's).
    pub settlement: Settlement,
    /// The numerics (the receptance's mesh).
    pub numerics: Numerics,
    /// Whether the track is flat (where the loaded fastener is sought).
    pub flat: bool,
    /// The point.
    pub at: FitAt,
}

impl Model {
    /// The point receptance at the frequencies `f` with the parameters `p` set to `values`.
    pub fn receptance(
        &self,
        p: &[FitParam],
        values: &[f64],
        f: &[f64],
    ) -> Result<Vec<c64>, String> {
        let mut s = self.scenario.clone();
        for (q, &v) in p.iter().zip(values) {
            s.set(q.index, v);
        }
        s.validate().map_err(|e| e.to_string())?;
        let mut sys = FeSystem::new(&s.track, &self.settlement, None, &self.numerics, 0);
        sys.equilibrate_loads(&[], &[]).map_err(|e| e.to_string())?;
        let (x_f, x_m) = crate::loaded_point::loaded_bay(&sys, &s, &self.settlement, self.flat)?;
        let x = match self.at {
            FitAt::Fastener => x_f,
            FitAt::MidSpan => x_m,
        };
        let point = sys.point(x);
        let mut h = sys.harmonic();
        let mut out = [c64::new(0.0, 0.0)];
        f.iter()
            .map(|&fi| {
                h.rail_response(
                    2.0 * PI * fi,
                    &point,
                    std::slice::from_ref(&point),
                    &mut out,
                )
                .map_err(|e| format!("f = {fi} Hz: {e}"))?;
                Ok(out[0])
            })
            .collect()
    }
}

/// The result of a fit.
#[derive(Clone, Debug)]
pub struct Fit {
    /// The fitted values, in the order of the parameters.
    pub values: Vec<f64>,
    /// Their relative standard uncertainties (infinite for a parameter the receptance does not
    /// depend on, NaN where the others' JᵀJ is singular).
    pub sigma_rel: Vec<f64>,
    /// Whether each is identifiable from the band (uncertainty at most [`IDENTIFIABLE`]).
    pub identifiable: Vec<bool>,
    /// Root mean square of the residuals at the start and at the optimum.
    pub rms_start: f64,
    /// Root mean square of the residuals at the optimum.
    pub rms: f64,
    /// Model evaluations.
    pub evaluations: usize,
    /// The optimizer's termination, in words.
    pub termination: String,
}

/// The least-squares problem of the `levenberg-marquardt` crate.
struct Problem<'a> {
    model: &'a Model,
    params: &'a [FitParam],
    f: &'a [f64],
    log_mag: Vec<f64>,
    phase: Option<Vec<f64>>,
    u: DVector<f64>,
    evaluations: Cell<usize>,
    error: RefCell<Option<String>>,
}

fn logistic(u: f64) -> f64 {
    1.0 / (1.0 + (-u).exp())
}

impl Problem<'_> {
    fn values(&self, u: &DVector<f64>) -> Vec<f64> {
        self.params
            .iter()
            .zip(u.iter())
            .map(|(p, &u)| p.lo * (p.hi / p.lo).powf(logistic(u)))
            .collect()
    }

    /// The residuals at `u`; `None` (the message kept) where the model fails.
    fn residuals_at(&self, u: &DVector<f64>) -> Option<DVector<f64>> {
        self.evaluations.set(self.evaluations.get() + 1);
        let values = self.values(u);
        match self.model.receptance(self.params, &values, self.f) {
            Ok(a) => {
                let n = self.f.len();
                let m = if self.phase.is_some() { 2 * n } else { n };
                let mut r = DVector::zeros(m);
                for (i, v) in a.iter().enumerate() {
                    r[i] = v.norm().ln() - self.log_mag[i];
                    if let Some(ph) = &self.phase {
                        let d = v.arg() - ph[i];
                        r[n + i] = (d + PI).rem_euclid(2.0 * PI) - PI;
                    }
                }
                Some(r)
            }
            Err(e) => {
                *self.error.borrow_mut() = Some(e);
                None
            }
        }
    }

    /// Forward-difference Jacobian ∂r/∂u at `u` (step 1e-4 in u).
    fn jacobian_at(&self, u: &DVector<f64>) -> Option<DMatrix<f64>> {
        let r0 = self.residuals_at(u)?;
        let mut j = DMatrix::zeros(r0.len(), u.len());
        for k in 0..u.len() {
            let h = 1e-4;
            let mut uk = u.clone();
            uk[k] += h;
            let r = self.residuals_at(&uk)?;
            j.set_column(k, &((r - &r0) / h));
        }
        Some(j)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, u: &DVector<f64>) {
        self.u.copy_from(u);
    }

    fn params(&self) -> DVector<f64> {
        self.u.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.residuals_at(&self.u)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        self.jacobian_at(&self.u)
    }
}

/// Fits `params` of `model` to `measured` over `band`, from the scenario's values.
pub fn fit(
    model: &Model,
    params: &[FitParam],
    measured: &Measured,
    band: (f64, f64),
) -> Result<Fit, String> {
    let keep: Vec<usize> = (0..measured.f.len())
        .filter(|&i| measured.f[i] >= band.0 && measured.f[i] <= band.1)
        .collect();
    let f: Vec<f64> = keep.iter().map(|&i| measured.f[i]).collect();
    let start: Vec<f64> = params
        .iter()
        .map(|p| model.scenario.get(p.index).clamp(p.lo, p.hi))
        .collect();
    // u of the start: σ(u) = ln(p/lo)/ln(hi/lo), kept off the saturated ends.
    let u0 = DVector::from_iterator(
        params.len(),
        params.iter().zip(&start).map(|(p, &v)| {
            let s = ((v / p.lo).ln() / (p.hi / p.lo).ln()).clamp(1e-3, 1.0 - 1e-3);
            (s / (1.0 - s)).ln()
        }),
    );
    let pb = Problem {
        model,
        params,
        f: &f,
        log_mag: keep.iter().map(|&i| measured.mag[i].ln()).collect(),
        phase: measured
            .phase_deg
            .as_ref()
            .map(|ph| keep.iter().map(|&i| ph[i].to_radians()).collect()),
        u: u0.clone(),
        evaluations: Cell::new(0),
        error: RefCell::new(None),
    };
    let failed = |pb: &Problem<'_>| {
        pb.error
            .borrow()
            .clone()
            .unwrap_or_else(|| "the model failed".into())
    };
    let r_start = pb.residuals_at(&u0).ok_or_else(|| failed(&pb))?;
    let m = r_start.len();
    let rms_start = (r_start.norm_squared() / m as f64).sqrt();
    let (pb, report) = LevenbergMarquardt::new().minimize(pb);
    let u = pb.u.clone();
    let values = pb.values(&u);
    let r = pb.residuals_at(&u).ok_or_else(|| failed(&pb))?;
    let rms = (r.norm_squared() / m as f64).sqrt();
    // ∂r/∂ln p = ∂r/∂u / (dln p/du), dln p/du = ln(hi/lo) σ(u)(1 − σ(u)).
    let ju = pb.jacobian_at(&u).ok_or_else(|| failed(&pb))?;
    let mut jl = ju.clone();
    for (k, p) in params.iter().enumerate() {
        let s = logistic(u[k]);
        let d = (p.hi / p.lo).ln() * s * (1.0 - s);
        jl.column_mut(k).scale_mut(1.0 / d);
    }
    let n = params.len();
    let s2 = r.norm_squared() / (m.saturating_sub(n)).max(1) as f64;
    // A parameter the residuals do not feel (its column zero against the largest) has no
    // uncertainty to give; the covariance is that of the others.
    let norms: Vec<f64> = (0..n).map(|k| jl.column(k).norm()).collect();
    let top = norms.iter().fold(0.0f64, |a, &b| a.max(b));
    let felt: Vec<usize> = (0..n).filter(|&k| norms[k] > 1e-9 * top).collect();
    let mut sigma_rel = vec![f64::INFINITY; n];
    let jf = DMatrix::from_fn(m, felt.len(), |i, c| jl[(i, felt[c])]);
    match (jf.transpose() * &jf).try_inverse() {
        Some(cov) => {
            for (c, &k) in felt.iter().enumerate() {
                sigma_rel[k] = (s2 * cov[(c, c)]).max(0.0).sqrt();
            }
        }
        None => {
            for &k in &felt {
                sigma_rel[k] = f64::NAN;
            }
        }
    }
    let identifiable = sigma_rel
        .iter()
        .map(|s| s.is_finite() && *s <= IDENTIFIABLE)
        .collect();
    Ok(Fit {
        values,
        sigma_rel,
        identifiable,
        rms_start,
        rms,
        evaluations: pb.evaluations.get(),
        termination: format!("{:?}", report.termination),
    })
}
