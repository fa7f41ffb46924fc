//! `slabtrack receptance`: the rail's receptance of the finite-element track, solved in the
//! frequency domain.
//!
//! A unit harmonic vertical force on the rail above a fastener, and one at the middle of the
//! bay beside it; for each frequency of a log-spaced band the steady response
//! (K + iωC − ω²M) û = f̂ ([`slabtrack::fe::Harmonic`]) gives the point receptance at both and
//! the transfer receptances at fasteners 1, 4 and 16 bays along the rail from the first. The
//! track is the scenario's, its zone in the gravity equilibrium's contact set (the supports
//! bearing there), or flat (`--flat`). The scenario and the options are checked before any
//! work; rows are streamed to `receptance.csv`, the curves drawn into `receptance.png`. The
//! track decay rate per one-third-octave band, from the receptances at EN 15461's positions
//! under the force at mid-span, goes to `decay_rate.csv` and `decay_rate.png`.

use std::f64::consts::PI;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use clap::Args;

use slabtrack::fe::rails::{LEFT, RIGHT};
use slabtrack::fe::{FePoint, FeSystem, Harmonic, TwoRailHarmonic, TwoRailTrack, c64};
use slabtrack::{Discretization, Pattern, RailTheory};
use slabtrack_studies::case::{Flags, build};

use crate::calibrate::{self, FitAt};
use crate::loaded_point::{TRANSFER_BAYS, loaded_fastener};
use crate::report::font_available;

/// Arguments of `slabtrack receptance`.
#[derive(Args, Debug)]
pub struct ReceptanceArgs {
    /// Scenario file (TOML, the parameters' dotted names as tables); the default case
    /// (`slabtrack params`) when absent.
    pub scenario: Option<PathBuf>,
    /// Settlement pattern.
    #[arg(long, value_parser = parse_pattern)]
    pub pattern: Option<Pattern>,
    /// Settlement wavelength L, m.
    #[arg(long)]
    pub wavelength: Option<f64>,
    /// Settlement depth H, m.
    #[arg(long)]
    pub depth: Option<f64>,
    /// A measured settlement profile: a CSV file of (x, s) in m, s the settlement (downward).
    #[arg(long, value_name = "FILE.csv")]
    pub settlement: Option<PathBuf>,
    /// Any parameter by its dotted name, e.g. `--set track.fastener_stiffness=6e7` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// A flat track: no settlement, the subgrade bearing everywhere.
    #[arg(long)]
    pub flat: bool,
    /// Lowest frequency, Hz.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub fmin: f64,
    /// Highest frequency, Hz.
    #[arg(long, default_value_t = 3000.0, allow_negative_numbers = true)]
    pub fmax: f64,
    /// Frequencies, log-spaced from `--fmin` to `--fmax`.
    #[arg(long, default_value_t = 400)]
    pub points: usize,
    /// Finite elements per fastener bay of the receptance's mesh, in place of
    /// `numerics.elements_per_bay` (the time solver's default 2 does not resolve the rail's
    /// bending waves above about 1 kHz); default 8 for the Euler rail, 64 for the Timoshenko
    /// rail (whose elements converge more slowly, docs/model.md).
    #[arg(long)]
    pub elements_per_bay: Option<usize>,
    /// A measured point receptance to fit the parameters of `--fit` to: CSV rows of
    /// frequency (Hz), magnitude (m/N) and optionally phase (degrees), a header line allowed.
    #[arg(long, value_name = "FILE.csv", requires = "fit")]
    pub measured: Option<PathBuf>,
    /// The track parameters to fit to `--measured`, by dotted name, comma-separated (each
    /// bounded by its range of `slabtrack params`).
    #[arg(long, value_name = "NAME[,NAME...]", requires = "measured")]
    pub fit: Option<String>,
    /// The band of the fit, Hz (default: every measured frequency).
    #[arg(long, value_name = "FMIN,FMAX", requires = "measured")]
    pub band: Option<String>,
    /// Where the measured receptance was taken: `fastener` (above the loaded fastener) or
    /// `mid-span` (the middle of the bay beside it).
    #[arg(long, default_value = "fastener", value_parser = parse_fit_at)]
    pub fit_at: FitAt,
    /// Output folder.
    #[arg(long, default_value = "out/receptance")]
    pub out: PathBuf,
}

fn parse_fit_at(s: &str) -> Result<FitAt, String> {
    match s {
        "fastener" => Ok(FitAt::Fastener),
        "mid-span" => Ok(FitAt::MidSpan),
        _ => Err(format!("'{s}': expected fastener or mid-span")),
    }
}

fn parse_pattern(s: &str) -> Result<Pattern, String> {
    s.parse()
}

/// Highest frequency the command takes, Hz.
pub const F_LIMIT: f64 = 20_000.0;
/// Most frequencies the command takes.
pub const POINTS_LIMIT: usize = 100_000;
/// Most elements per fastener bay the command takes.
pub const ELEMENTS_LIMIT: usize = 128;
/// Elements per fastener bay by default for the Euler rail (converged to 1 % up to 3 kHz).
pub const EULER_ELEMENTS: usize = 8;
/// Elements per fastener bay by default for the Timoshenko rail (converged to 1 % up to
/// 3 kHz outside ±2 % of its two pinned–pinned frequencies in the band).
pub const TIMOSHENKO_ELEMENTS: usize = 64;

/// The decay rate's measurement positions from the excitation at mid-span, in fastener bays:
/// the 29 positions of EN 15461 (out to 66 bays).
pub const DECAY_POSITIONS: [f64; 29] = [
    0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0,
    12.0, 16.0, 20.0, 24.0, 30.0, 36.0, 42.0, 48.0, 54.0, 60.0, 66.0,
];

/// The decay rate, dB/m, from the band-averaged squared transfer receptances `a2[n]` at
/// positions `x[n]` (m, increasing, `x[0]` the excitation): DR = 10 lg(e) / Σ (a2ₙ/a2₀) Δxₙ,
/// Δxₙ half the distance between position n's neighbours (half the first and the last
/// interval at the ends, the weights as read here). For a single wave decaying as e^{−βx} in amplitude it tends to
/// 20 lg(e) β as the positions grow dense and far.
pub fn decay_rate(x: &[f64], a2: &[f64]) -> f64 {
    let n = x.len();
    let sum: f64 = (0..n)
        .map(|i| {
            let lo = if i == 0 {
                x[0]
            } else {
                0.5 * (x[i - 1] + x[i])
            };
            let hi = if i + 1 == n {
                x[n - 1]
            } else {
                0.5 * (x[i] + x[i + 1])
            };
            a2[i] / a2[0] * (hi - lo)
        })
        .sum();
    10.0 * std::f64::consts::LOG10_E / sum
}

/// The one-third-octave bands (centre 1000 · 2^{k/3} Hz, edges at 2^{±1/6} of it) wholly inside
/// [f0, f1]: (centre, lower edge, upper edge).
pub fn third_octaves(f0: f64, f1: f64) -> Vec<(f64, f64, f64)> {
    let k0 = (3.0 * (f0 / 1000.0).log2()).floor() as i32 - 1;
    let k1 = (3.0 * (f1 / 1000.0).log2()).ceil() as i32 + 1;
    (k0..=k1)
        .map(|k| {
            let c = 1000.0 * 2f64.powf(f64::from(k) / 3.0);
            (c, c * 2f64.powf(-1.0 / 6.0), c * 2f64.powf(1.0 / 6.0))
        })
        .filter(|&(_, lo, hi)| lo >= f0 && hi <= f1)
        .collect()
}

/// The checked band: `points` frequencies log-spaced over [fmin, fmax], Hz.
pub fn band(fmin: f64, fmax: f64, points: usize) -> Result<Vec<f64>, String> {
    if !(fmin.is_finite() && fmin > 0.0 && fmin < F_LIMIT) {
        return Err(format!("--fmin {fmin}: must be in (0, {F_LIMIT}) Hz"));
    }
    if !(fmax.is_finite() && fmax > fmin && fmax <= F_LIMIT) {
        return Err(format!(
            "--fmax {fmax}: must be in (--fmin, {F_LIMIT}] Hz, here ({fmin}, {F_LIMIT}]"
        ));
    }
    if !(2..=POINTS_LIMIT).contains(&points) {
        return Err(format!("--points {points}: must be in [2, {POINTS_LIMIT}]"));
    }
    let r = fmax / fmin;
    Ok((0..points)
        .map(|j| {
            if j + 1 == points {
                fmax
            } else {
                fmin * r.powf(j as f64 / (points - 1) as f64)
            }
        })
        .collect())
}

/// One curve: its name (the CSV's column stem and the legend's text) and its values.
struct Curve {
    name: String,
    values: Vec<c64>,
    /// Whether its phase is known (drawn).
    phase: bool,
}

/// `--measured … --fit …`: fits, prints the values with their uncertainty, writes `fit.toml`
/// (the scenario with the fitted values, which `solve` takes), `fit.csv` and `fit.png`.
fn run_fit(
    model: &calibrate::Model,
    params: &[calibrate::FitParam],
    measured: &calibrate::Measured,
    band: (f64, f64),
    out: &Path,
) -> Result<(), String> {
    let start: Vec<f64> = params.iter().map(|p| model.scenario.get(p.index)).collect();
    let fit = calibrate::fit(model, params, measured, band)?;
    let before = model.receptance(params, &start, &measured.f)?;
    let after = model.receptance(params, &fit.values, &measured.f)?;
    let mut fitted = model.scenario.clone();
    let mut head = format!(
        "# Fitted by slabtrack receptance to a measured receptance over {} to {} Hz \
         (rms of the log-magnitude residual {:.4}, from {:.4} at the start).\n",
        band.0, band.1, fit.rms, fit.rms_start
    );
    for (k, p) in params.iter().enumerate() {
        fitted.set(p.index, fit.values[k]);
        let note = if fit.identifiable[k] {
            String::new()
        } else {
            " (not identifiable from this band)".into()
        };
        let line = format!(
            "{} = {:.6e} ± {:.2} % (one standard uncertainty){note}",
            p.name,
            fit.values[k],
            100.0 * fit.sigma_rel[k]
        );
        println!("{line}");
        head.push_str(&format!("# {line}\n"));
    }
    println!(
        "rms residual of ln|α| (and phase, rad): {:.4} at the start, {:.4} fitted; {} model \
         evaluations; {}",
        fit.rms_start, fit.rms, fit.evaluations, fit.termination
    );
    let toml = out.join("fit.toml");
    std::fs::write(&toml, head + &fitted.to_toml_string())
        .map_err(|e| format!("{}: {e}", toml.display()))?;
    let path = out.join("fit.csv");
    let io = |e: std::io::Error| format!("{}: {e}", path.display());
    let mut w = BufWriter::new(File::create(&path).map_err(io)?);
    writeln!(
        w,
        "f_Hz,measured_mag_m_per_N,measured_phase_deg,start_mag_m_per_N,start_phase_deg,\
         fitted_mag_m_per_N,fitted_phase_deg,in_band"
    )
    .map_err(io)?;
    for (i, &f) in measured.f.iter().enumerate() {
        let ph = measured
            .phase_deg
            .as_ref()
            .map_or(String::new(), |p| p[i].to_string());
        writeln!(
            w,
            "{f},{},{ph},{},{},{},{},{}",
            measured.mag[i],
            before[i].norm(),
            before[i].arg().to_degrees(),
            after[i].norm(),
            after[i].arg().to_degrees(),
            u8::from(f >= band.0 && f <= band.1)
        )
        .map_err(io)?;
    }
    w.flush().map_err(io)?;
    let meas: Vec<c64> = (0..measured.f.len())
        .map(|i| {
            let ph = measured
                .phase_deg
                .as_ref()
                .map_or(0.0, |p| p[i].to_radians());
            c64::from_polar(measured.mag[i], ph)
        })
        .collect();
    let curves = [
        Curve {
            name: "measured".into(),
            values: meas,
            phase: measured.phase_deg.is_some(),
        },
        Curve {
            name: "model, start".into(),
            values: before,
            phase: true,
        },
        Curve {
            name: "model, fitted".into(),
            values: after,
            phase: true,
        },
    ];
    let png = out.join("fit.png");
    draw(&measured.f, &curves, &png).map_err(|e| format!("{}: {e}", png.display()))?;
    println!(
        "wrote {}, {} and {}",
        toml.display(),
        path.display(),
        png.display()
    );
    Ok(())
}

/// Runs `slabtrack receptance`.
pub fn run(args: &ReceptanceArgs) -> Result<(), String> {
    let flags = Flags {
        wavelength: args.wavelength,
        depth: args.depth,
        speed_kmh: None,
        irregularity: None,
        seed: None,
        settlement: args.settlement.as_deref(),
        set: &args.set,
        set_option: None,
    };
    // A track property: the scenario's conditions on the vehicle and its passage do not apply.
    let s = build(args.scenario.as_ref(), args.pattern, &flags)?;
    s.validate().map_err(|e| flags.name(&e))?;
    let two = s.track.rails == 2;
    if s.numerics.discretization != Discretization::Fe {
        return Err(format!(
            "numerics.discretization = {}: the receptance is solved on the finite-element track \
             (fe); the modal track has no frequency-domain solve",
            s.numerics.discretization
        ));
    }
    let freqs = band(args.fmin, args.fmax, args.points)?;
    let elements_per_bay = args.elements_per_bay.unwrap_or(match s.track.rail_theory {
        RailTheory::Euler => EULER_ELEMENTS,
        RailTheory::Timoshenko => TIMOSHENKO_ELEMENTS,
    });
    if !(1..=ELEMENTS_LIMIT).contains(&elements_per_bay) {
        return Err(format!(
            "--elements-per-bay {elements_per_bay}: must be in [1, {ELEMENTS_LIMIT}]"
        ));
    }
    let mut numerics = s.numerics.clone();
    numerics.elements_per_bay = elements_per_bay;
    let calibration = match (&args.measured, &args.fit) {
        (Some(_), Some(_)) if two => {
            return Err(
                "--fit on track.rails = 2: the calibration fits the one-rail track's \
                        point receptance; set track.rails = 1"
                    .into(),
            );
        }
        (Some(file), Some(names)) => {
            let measured = calibrate::read_measured(file)?;
            let params = calibrate::parse_fit(names)?;
            let band = match &args.band {
                Some(b) => calibrate::parse_band(b, &measured)?,
                None => (measured.f[0], measured.f[measured.f.len() - 1]),
            };
            Some((measured, params, band))
        }
        _ => None,
    };
    crate::report::check_out_dir(&args.out).map_err(|e| e.to_string())?;
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let mut settlement = s.settlement.clone();
    if args.flat {
        settlement.pattern = Pattern::Contact;
        settlement.depth = 0.0;
        settlement.troughs.clear();
        settlement.measured = None;
    }
    if let Some((measured, params, band)) = calibration {
        let model = calibrate::Model {
            scenario: s.clone(),
            settlement,
            numerics,
            flat: args.flat,
            at: args.fit_at,
        };
        return run_fit(&model, &params, &measured, band, &args.out);
    }
    // One rail: the track itself. Two rails: its symmetric chain is the one-rail track's
    // layout and gives the mesh and the loaded fastener; the force is on the left rail.
    let (track, mut solver) = if two {
        let mut t =
            TwoRailTrack::new(&s.track, &settlement, &numerics, &[]).map_err(|e| e.to_string())?;
        t.equilibrate_loads(&[], &[]).map_err(|e| e.to_string())?;
        let h = t.harmonic().map_err(|e| e.to_string())?;
        (
            Track::Two(Box::new(t)),
            Solver::Two(Box::new(h), Vec::new()),
        )
    } else {
        let mut sys = FeSystem::new(&s.track, &settlement, None, &numerics, 0);
        sys.equilibrate_loads(&[], &[]).map_err(|e| e.to_string())?;
        let h = sys.harmonic();
        (Track::One(Box::new(sys)), Solver::One(h))
    };
    let sys = track.system();
    let k = loaded_fastener(sys, &s, &settlement, args.flat)?;
    let fx: Vec<f64> = sys.mesh.fastener_x();
    let x_f = fx[k];
    let x_m = 0.5 * (fx[k] + fx[k + 1]);
    // Two rails: the loaded (left) rail's curves named by it, the other's "cross".
    let (rail, other) = if two {
        ("left rail, ", "right rail, cross, ")
    } else {
        ("", "")
    };
    let (stem, other_stem) = if two {
        ("left_", "right_cross_")
    } else {
        ("", "")
    };
    let mut names = vec![
        format!("{rail}point, fastener (x = {x_f:.3} m)"),
        format!("{rail}point, mid-span (x = {x_m:.3} m)"),
    ];
    let mut stems = vec![
        format!("{stem}point_fastener"),
        format!("{stem}point_midspan"),
    ];
    if two {
        names.push(format!("{other}fastener (x = {x_f:.3} m)"));
        names.push(format!("{other}mid-span (x = {x_m:.3} m)"));
        stems.push(format!("{other_stem}fastener"));
        stems.push(format!("{other_stem}midspan"));
    }
    for &b in &TRANSFER_BAYS {
        names.push(format!(
            "{rail}transfer, {b} bay(s), {:.3} m",
            fx[k + b] - x_f
        ));
        stems.push(format!("{stem}transfer_{b}bay"));
    }
    let at_f: Vec<_> = std::iter::once(x_f)
        .chain(TRANSFER_BAYS.iter().map(|&b| fx[k + b]))
        .map(|x| sys.point(x))
        .collect();
    let d = s.track.fastener_spacing;
    let decay_x: Vec<f64> = DECAY_POSITIONS.iter().map(|q| x_m + q * d).collect();
    let decay = decay_x[decay_x.len() - 1] <= s.track.length();
    let at_m: Vec<_> = if decay {
        decay_x.iter().map(|&x| sys.point(x)).collect()
    } else {
        vec![sys.point(x_m)]
    };
    let (load_f, load_m) = (sys.point(x_f), sys.point(x_m));
    let path = args.out.join("receptance.csv");
    let mut csv =
        BufWriter::new(File::create(&path).map_err(|e| format!("{}: {e}", path.display()))?);
    let mut header = vec!["f_Hz".to_owned()];
    for stem in &stems {
        header.push(format!("{stem}_mag_m_per_N"));
        header.push(format!("{stem}_phase_deg"));
    }
    let io = |e: std::io::Error| format!("{}: {e}", path.display());
    writeln!(csv, "{}", header.join(",")).map_err(io)?;
    let mut curves: Vec<Curve> = names
        .into_iter()
        .map(|name| Curve {
            name,
            values: Vec::with_capacity(freqs.len()),
            phase: true,
        })
        .collect();
    let zero = c64::new(0.0, 0.0);
    let mut out_f = vec![zero; at_f.len()];
    let mut out_m = vec![zero; at_m.len()];
    let mut cross_f = vec![zero; at_f.len()];
    let mut cross_m = vec![zero; at_m.len()];
    // |α(x_n)|² of the decay rate's positions, per frequency.
    let mut decay_a2: Vec<Vec<f64>> = Vec::with_capacity(if decay { freqs.len() } else { 0 });
    for &f in &freqs {
        let w = 2.0 * PI * f;
        solver
            .response(w, &load_f, &at_f, &mut out_f, &mut cross_f)
            .map_err(|e| format!("f = {f} Hz: {e}"))?;
        solver
            .response(w, &load_m, &at_m, &mut out_m, &mut cross_m)
            .map_err(|e| format!("f = {f} Hz: {e}"))?;
        if decay {
            decay_a2.push(out_m.iter().map(|v| v.norm_sqr()).collect());
        }
        let row: &[c64] = if two {
            &[
                out_f[0], out_m[0], cross_f[0], cross_m[0], out_f[1], out_f[2], out_f[3],
            ]
        } else {
            &[out_f[0], out_m[0], out_f[1], out_f[2], out_f[3]]
        };
        let mut line = format!("{f}");
        for (c, &v) in curves.iter_mut().zip(row) {
            c.values.push(v);
            line.push_str(&format!(",{},{}", v.norm(), v.arg().to_degrees()));
        }
        writeln!(csv, "{line}").map_err(io)?;
    }
    csv.flush().map_err(io)?;
    let png = args.out.join("receptance.png");
    draw(&freqs, &curves, &png).map_err(|e| format!("{}: {e}", png.display()))?;
    if decay {
        let rates = band_decay_rates(&freqs, &decay_a2, &decay_x);
        let path = args.out.join("decay_rate.csv");
        let io = |e: std::io::Error| format!("{}: {e}", path.display());
        let mut w = BufWriter::new(File::create(&path).map_err(io)?);
        writeln!(w, "band_Hz,decay_rate_dB_per_m,frequencies").map_err(io)?;
        for &(c, dr, n) in &rates {
            writeln!(w, "{c},{dr},{n}").map_err(io)?;
        }
        w.flush().map_err(io)?;
        let png = args.out.join("decay_rate.png");
        draw_decay(&rates, &png).map_err(|e| format!("{}: {e}", png.display()))?;
        println!("wrote {} and {}", path.display(), png.display());
    } else {
        println!(
            "no decay rate: its farthest position, 66 bays from x = {x_m:.3} m, is off the track"
        );
    }
    for c in &curves[..if two { 4 } else { 2 }] {
        let peaks = local_maxima(&freqs, &c.values);
        let list: Vec<String> = peaks
            .iter()
            .map(|&(f, a)| format!("{f:.0} Hz ({a:.3e} m/N)"))
            .collect();
        println!("{}: peaks at {}", c.name, list.join(", "));
    }
    println!("wrote {} and {}", path.display(), png.display());
    Ok(())
}

/// The track of the command: one rail, or two.
enum Track {
    One(Box<FeSystem>),
    Two(Box<TwoRailTrack>),
}

impl Track {
    /// The chain that gives the mesh: the track, or the two-rail track's symmetric chain.
    fn system(&self) -> &FeSystem {
        match self {
            Track::One(s) => s,
            Track::Two(t) => t.symmetric(),
        }
    }
}

/// The harmonic solve of the command's track, with the two-rail one's workspace.
enum Solver {
    One(Harmonic),
    Two(Box<TwoRailHarmonic>, Vec<[c64; 2]>),
}

impl Solver {
    /// The responses at `at` to a unit force at `load` on the (left) rail: the loaded rail's
    /// into `loaded`, on two rails the other rail's into `other` (untouched on one rail).
    fn response(
        &mut self,
        omega: f64,
        load: &FePoint,
        at: &[FePoint],
        loaded: &mut [c64],
        other: &mut [c64],
    ) -> Result<(), slabtrack::SolveError> {
        match self {
            Solver::One(h) => h.rail_response(omega, load, at, loaded),
            Solver::Two(h, work) => {
                work.resize(at.len(), [c64::new(0.0, 0.0); 2]);
                h.rail_response(omega, LEFT, load, at, work)?;
                for ((l, o), w) in loaded.iter_mut().zip(other.iter_mut()).zip(work.iter()) {
                    (*l, *o) = (w[LEFT], w[RIGHT]);
                }
                Ok(())
            }
        }
    }
}

/// Fewest frequencies of the band a band's decay rate takes.
pub const BAND_SAMPLES: usize = 3;

/// The decay rate per one-third-octave band inside the frequencies `freqs` (log-spaced): each
/// position's |α|² averaged over the band's frequencies weighted by f (the share of the band
/// each log-spaced sample stands for), then [`decay_rate`]; (centre, dB/m, frequencies used),
/// for the bands with at least [`BAND_SAMPLES`] frequencies.
pub fn band_decay_rates(freqs: &[f64], a2: &[Vec<f64>], x: &[f64]) -> Vec<(f64, f64, usize)> {
    let (f0, f1) = (freqs[0], freqs[freqs.len() - 1]);
    third_octaves(f0, f1)
        .into_iter()
        .filter_map(|(c, lo, hi)| {
            let inside: Vec<usize> = (0..freqs.len())
                .filter(|&j| freqs[j] >= lo && freqs[j] < hi)
                .collect();
            if inside.len() < BAND_SAMPLES {
                return None;
            }
            let avg: Vec<f64> = (0..x.len())
                .map(|n| inside.iter().map(|&j| freqs[j] * a2[j][n]).sum::<f64>())
                .collect();
            Some((c, decay_rate(x, &avg), inside.len()))
        })
        .collect()
}

/// The decay rate per band against frequency (log axis).
fn draw_decay(rates: &[(f64, f64, usize)], path: &Path) -> Result<(), String> {
    use plotters::prelude::*;
    let labels = font_available();
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let root = BitMapBackend::new(path, (1000, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let (f0, f1) = match (rates.first(), rates.last()) {
        (Some(a), Some(b)) if b.0 > a.0 => (a.0 / 1.2, b.0 * 1.2),
        _ => (10.0, 3000.0),
    };
    let top = rates.iter().fold(0.0f64, |m, r| m.max(r.1)) * 1.1;
    let top = if top > 0.0 { top } else { 1.0 };
    let mut b = ChartBuilder::on(&root);
    b.margin(10);
    if labels {
        b.caption(
            "Track decay rate (EN 15461 positions, one-third octaves)",
            ("sans-serif", 18),
        )
        .x_label_area_size(40)
        .y_label_area_size(60);
    }
    let mut chart = b
        .build_cartesian_2d((f0..f1).log_scale(), 0.0..top)
        .map_err(e)?;
    let mut mesh = chart.configure_mesh();
    mesh.max_light_lines(0);
    if labels {
        mesh.x_desc("band centre [Hz]").y_desc("decay rate [dB/m]");
    } else {
        mesh.disable_x_mesh().disable_y_mesh();
    }
    mesh.draw().map_err(e)?;
    let colour = Palette99::pick(0).to_rgba();
    chart
        .draw_series(LineSeries::new(
            rates.iter().map(|r| (r.0, r.1)),
            colour.stroke_width(2),
        ))
        .map_err(e)?;
    chart
        .draw_series(
            rates
                .iter()
                .map(|r| Circle::new((r.0, r.1), 4, colour.filled())),
        )
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// The interior local maxima of |α| over the band: (frequency, magnitude).
pub fn local_maxima(freqs: &[f64], values: &[c64]) -> Vec<(f64, f64)> {
    let a: Vec<f64> = values.iter().map(|v| v.norm()).collect();
    (1..a.len().saturating_sub(1))
        .filter(|&j| a[j] > a[j - 1] && a[j] >= a[j + 1])
        .map(|j| (freqs[j], a[j]))
        .collect()
}

/// The magnitudes (log–log) and the phases of the curves over the band, each named in a
/// legend.
fn draw(freqs: &[f64], curves: &[Curve], path: &Path) -> Result<(), String> {
    use plotters::prelude::*;
    let labels = font_available();
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    let root = BitMapBackend::new(path, (1200, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let (top, bottom) = root.split_vertically(600);
    let (f0, f1) = (freqs[0], freqs[freqs.len() - 1]);
    let mags = curves
        .iter()
        .flat_map(|c| c.values.iter().map(|v| v.norm()));
    let (lo, hi) = mags
        .filter(|a| *a > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(l, h), a| (l.min(a), h.max(a)));
    let (lo, hi) = if lo < hi {
        (lo / 1.5, hi * 1.5)
    } else {
        (1e-12, 1e-6)
    };
    let colour = |k: usize| Palette99::pick(k).to_rgba();
    {
        let mut b = ChartBuilder::on(&top);
        b.margin(10);
        if labels {
            b.caption("Rail receptance |α|", ("sans-serif", 20))
                .x_label_area_size(40)
                .y_label_area_size(80);
        }
        let mut chart = b
            .build_cartesian_2d((f0..f1).log_scale(), (lo..hi).log_scale())
            .map_err(e)?;
        let mut mesh = chart.configure_mesh();
        mesh.max_light_lines(0);
        if labels {
            mesh.x_desc("f [Hz]")
                .y_desc("|α| [m/N]")
                .y_label_formatter(&|v| format!("{v:.0e}"));
        } else {
            mesh.disable_x_mesh().disable_y_mesh();
        }
        mesh.draw().map_err(e)?;
        for (k, c) in curves.iter().enumerate() {
            let s = chart
                .draw_series(LineSeries::new(
                    freqs.iter().zip(&c.values).map(|(&f, v)| (f, v.norm())),
                    colour(k).stroke_width(2),
                ))
                .map_err(e)?;
            if labels {
                let col = colour(k);
                s.label(c.name.clone()).legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], col.stroke_width(2))
                });
            }
        }
        if labels {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerLeft)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(e)?;
        }
    }
    let mut b = ChartBuilder::on(&bottom);
    b.margin(10);
    if labels {
        b.caption("Phase", ("sans-serif", 18))
            .x_label_area_size(40)
            .y_label_area_size(80);
    }
    let mut chart = b
        .build_cartesian_2d((f0..f1).log_scale(), -180.0..180.0)
        .map_err(e)?;
    let mut mesh = chart.configure_mesh();
    mesh.max_light_lines(0);
    if labels {
        mesh.x_desc("f [Hz]").y_desc("phase [°]");
    } else {
        mesh.disable_x_mesh().disable_y_mesh();
    }
    mesh.draw().map_err(e)?;
    for (k, c) in curves.iter().enumerate().filter(|(_, c)| c.phase) {
        chart
            .draw_series(LineSeries::new(
                freqs
                    .iter()
                    .zip(&c.values)
                    .map(|(&f, v)| (f, v.arg().to_degrees())),
                colour(k).stroke_width(1),
            ))
            .map_err(e)?;
    }
    root.present().map_err(e)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The band is log-spaced and ends exactly at its limits; a bad option is refused by its
    /// name with its valid range.
    #[test]
    fn the_band_and_its_checks() {
        let f = band(10.0, 1000.0, 3).expect("a valid band");
        assert_eq!(f[0], 10.0);
        assert!((f[1] - 100.0).abs() < 1e-12);
        assert_eq!(f[2], 1000.0);
        let e = band(0.0, 1000.0, 3).unwrap_err();
        assert!(
            e.starts_with("--fmin 0:") && e.contains("(0, 20000)"),
            "{e}"
        );
        let e = band(10.0, 5.0, 3).unwrap_err();
        assert!(
            e.starts_with("--fmax 5:") && e.contains("(10, 20000]"),
            "{e}"
        );
        let e = band(10.0, f64::NAN, 3).unwrap_err();
        assert!(e.starts_with("--fmax NaN:"), "{e}");
        let e = band(10.0, 1000.0, 1).unwrap_err();
        assert!(e.starts_with("--points 1:"), "{e}");
        let e = band(-3.0, 1000.0, 3).unwrap_err();
        assert!(e.starts_with("--fmin -3:"), "{e}");
        let e = band(10.0, 1000.0, 1).unwrap_err();
        assert!(
            e.starts_with("--points 1:") && e.contains("[2, 100000]"),
            "{e}"
        );
    }

    /// A single wave decaying as e^{−βx} in amplitude has the decay rate 20 lg(e) β: on the
    /// standard's positions (0.629 m bays, out to 41.5 m) for β = 0.1/m (0.87 dB/m, the wave
    /// down 36 dB at the last position, so the truncated tail is 2.5e-4 of the sum) within 1 %
    /// (the rectangles' error on e^{−2βx} over the far positions, 3.8 m apart, is of order
    /// (2β Δx)²/12 = 0.5 % there and less nearer). Measured 0.68 % low.
    #[test]
    fn decay_rate_of_a_single_wave() {
        let beta = 0.1;
        let x: Vec<f64> = DECAY_POSITIONS.iter().map(|q| q * 0.629).collect();
        let a2: Vec<f64> = x.iter().map(|x| (-2.0 * beta * x).exp()).collect();
        let dr = decay_rate(&x, &a2);
        let want = 20.0 * std::f64::consts::LOG10_E * beta;
        let err = (dr - want).abs() / want;
        println!("{dr} dB/m against {want} dB/m ({err:.2e})");
        assert!(err < 0.01, "{dr} dB/m against {want} dB/m ({err:.2e})");
    }

    /// The one-third-octave bands (base 2) of 10 Hz – 3 kHz: the nominal 12.5 Hz band (centre
    /// 12.402 Hz, lower edge 11.05 Hz ≥ 10) to the 2.5 kHz band (2519.84 Hz, upper edge
    /// 2.83 kHz ≤ 3 kHz), 24 bands, each upper edge the next one's lower.
    #[test]
    fn third_octave_bands() {
        let b = third_octaves(10.0, 3000.0);
        assert_eq!(b.len(), 24);
        assert!(
            (b[0].0 - 12.402).abs() < 1e-3 && (b[23].0 - 2519.84).abs() < 1e-2,
            "{b:?}"
        );
        for w in b.windows(2) {
            assert!((w[0].2 - w[1].1).abs() < 1e-9 * w[1].1);
        }
    }
}
