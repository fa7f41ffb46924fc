//! `slabtrack solve`: one passage with the monolithic solver.
//!
//! The scenario (file, flags, `--set` items) is checked completely before any work, each refusal
//! naming the value as the user wrote it (`--speed 0.01 km/h: vehicle.speed = …`,
//! `numerics.rail_modes = 10.5: must be a whole number in [10, 2000]`) and `--out` is checked
//! and the CSV started before the assembly. Rows are streamed to `timeseries.csv` as the steps
//! are computed; on an error or Ctrl-C / SIGTERM the rows so far stay there and `summary.json`
//! says why the run stopped (`error`, `stopped`).

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use serde_json::Value;
use slabtrack::{Coupled, ParamError, Pattern, Scenario, Summary};
use slabtrack_cosim::StepTimes;

use crate::interrupt::Interrupt;
use crate::report::indices::Limits;
use crate::report::{Progress, ReportWriter};

/// Arguments of `slabtrack solve`.
#[derive(Args, Debug)]
pub struct SolveArgs {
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
    /// Running speed, km/h.
    #[arg(long)]
    pub speed: Option<f64>,
    /// The rail's vertical irregularity: a spectrum (none, cn-hsr, de-low, de-high) or the CSV
    /// file of a measured profile (x, z in m).
    #[arg(long, value_name = "SPECTRUM|FILE.csv")]
    pub irregularity: Option<String>,
    /// Seed of the sampled irregularity's random phases.
    #[arg(long, allow_hyphen_values = true)]
    pub seed: Option<String>,
    /// A measured settlement profile: a CSV file of (x, s) in m, s the settlement (downward).
    #[arg(long, value_name = "FILE.csv")]
    pub settlement: Option<PathBuf>,
    /// Any parameter by its dotted name, e.g. `--set numerics.dt=5e-5` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Output folder.
    #[arg(long, default_value = "out/solve")]
    pub out: PathBuf,
}

fn parse_pattern(s: &str) -> Result<Pattern, String> {
    s.parse()
}

/// The command-line flags that set a parameter, to name a refused value as the user wrote it.
#[derive(Clone, Copy, Debug, Default)]
pub struct Flags<'a> {
    /// `--wavelength`, m.
    pub wavelength: Option<f64>,
    /// `--depth`, m.
    pub depth: Option<f64>,
    /// `--speed`, km/h.
    pub speed_kmh: Option<f64>,
    /// `--irregularity`: a spectrum or a file.
    pub irregularity: Option<&'a str>,
    /// `--seed`, as written.
    pub seed: Option<&'a str>,
    /// `--settlement`: a measured settlement profile.
    pub settlement: Option<&'a std::path::Path>,
    /// The `--set` items (a parameter they name is written as `--set` wrote it).
    pub set: &'a [String],
}

impl Flags<'_> {
    /// `e` with the flag that set the parameter in front, where a flag did (and no later
    /// `--set` item overrode it): `--speed 0.01 km/h: vehicle.speed = 0.002778 m/s: …`.
    pub fn name(&self, e: &ParamError) -> String {
        let by_set = self
            .set
            .iter()
            .any(|item| item.split_once('=').is_some_and(|(n, _)| n == e.name));
        let flag = match e.name {
            _ if by_set => None,
            "vehicle.speed" => self.speed_kmh.map(|v| format!("--speed {v} km/h")),
            "settlement.wavelength" => self.wavelength.map(|l| format!("--wavelength {l}")),
            "settlement.start" => self.wavelength.map(|l| {
                format!(
                    "--wavelength {l} (which moves settlement.start to keep the trough centred)"
                )
            }),
            "settlement.depth" => self.depth.map(|h| format!("--depth {h}")),
            "irregularity.seed" => self.seed.map(|v| format!("--seed {v}")),
            _ => None,
        };
        match flag {
            Some(f) => format!("{f}: {e}"),
            None => e.to_string(),
        }
    }
}

/// Builds the scenario from a file and the command-line overrides, each `--set` value checked
/// on its own (a number, a whole number for an integer parameter, within its range); the
/// conditions that tie parameters together are left to [`Scenario::validate_passage`]. Where
/// neither the file nor a `--set` item gives `slab.count` or `settlement.start`, the track
/// grows to hold the passage when the default 24 slabs do not ([`Scenario::fit_track`]).
pub fn build(
    file: Option<&PathBuf>,
    pattern: Option<Pattern>,
    flags: &Flags<'_>,
) -> Result<Scenario, String> {
    let (mut s, mut fit_track) = match file {
        Some(path) => {
            let file = Scenario::read_file(path).map_err(|e| e.to_string())?;
            let fit = file.leaves_track_length();
            (file.scenario, fit)
        }
        None => (Scenario::default(), true),
    };
    fit_track &= !flags.set.iter().any(|item| {
        item.split_once('=').is_some_and(|(n, _)| {
            [
                slabtrack::params::SLAB_COUNT,
                slabtrack::params::SETTLEMENT_START,
            ]
            .contains(&n)
        })
    });
    if let Some(p) = pattern {
        s.set_pattern(p);
    }
    if let Some(l) = flags.wavelength {
        // Keep the trough centred where it was.
        let centre = s.settlement.centre();
        s.settlement.wavelength = l;
        s.settlement.start = centre - 0.5 * l;
    }
    if let Some(h) = flags.depth {
        s.settlement.depth = h;
    }
    if let Some(v) = flags.speed_kmh {
        s.vehicle.speed = v / 3.6;
    }
    let here = std::path::Path::new(".");
    if let Some(i) = flags.irregularity {
        s.set_text(slabtrack::params::SPECTRUM, i, here)
            .map_err(|e| format!("--irregularity {i}: {e}"))?;
    }
    if let Some(seed) = flags.seed {
        let index = Scenario::index_of("irregularity.seed").expect("a registered parameter");
        let v: f64 = seed
            .trim()
            .parse()
            .map_err(|_| format!("--seed {seed}: not a whole number"))?;
        s.set_checked(index, v)
            .map_err(|e| format!("--seed {seed}: {e}"))?;
    }
    if let Some(file) = flags.settlement {
        let shown = file.display().to_string();
        s.set_text(slabtrack::params::SETTLEMENT_FILE, &shown, here)
            .map_err(|e| format!("--settlement {shown}: {e}"))?;
    }
    for item in flags.set {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| format!("--set {item}: expected NAME=VALUE"))?;
        if s.set_text(name, value, here)
            .map_err(|e| format!("--set {item}: {e}"))?
        {
            continue;
        }
        let index = Scenario::index_of(name).ok_or_else(|| {
            format!(
                "--set {item}: no parameter named '{name}' (did you mean `{}`? `slabtrack params` \
                 lists every parameter with its unit, default and range, as docs/parameters.md does)",
                Scenario::nearest_name(name)
            )
        })?;
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| format!("--set {item}: '{value}' is not a number"))?;
        s.set_checked(index, v).map_err(|e| e.to_string())?;
    }
    if fit_track {
        s.fit_track();
    }
    Ok(s)
}

/// Builds the scenario from a file and the command-line overrides, validated for a passage.
pub fn scenario(
    file: Option<&PathBuf>,
    pattern: Option<Pattern>,
    flags: &Flags<'_>,
) -> Result<Scenario, String> {
    let s = build(file, pattern, flags)?;
    s.validate_passage().map_err(|e| flags.name(&e))?;
    Ok(s)
}

/// Runs `slabtrack solve`.
pub fn run(args: &SolveArgs, interrupt: &Interrupt) -> Result<(), String> {
    let flags = Flags {
        wavelength: args.wavelength,
        depth: args.depth,
        speed_kmh: args.speed,
        irregularity: args.irregularity.as_deref(),
        seed: args.seed.as_deref(),
        settlement: args.settlement.as_deref(),
        set: &args.set,
    };
    let s = scenario(args.scenario.as_ref(), args.pattern, &flags)?;
    crate::report::check_out_dir(&args.out).map_err(|e| e.to_string())?;
    let mut model = Coupled::new(&s).map_err(|e| e.to_string())?;
    let mut writer = ReportWriter::create(&args.out, model.columns())
        .map_err(|e| e.to_string())?
        .with_assessment(
            Limits::from(&s.assessment),
            Some(s.vehicle.static_wheel_load()),
        )
        .with_zone(&s.settlement.intervals());
    write_irregularity(&args.out.join("irregularity.csv"), &model, s.track.length())
        .map_err(|e| format!("irregularity.csv: {e}"))?;
    let progress = Progress::new("solve");
    let mut summary = Summary::default();
    let mut write_error = None;
    // The wall time of each step with its row written: from one row to the next (the first
    // row is the start's).
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a whole step count in [1, MAX_STEPS]"
    )]
    let mut step_times = StepTimes::for_steps(s.passage_steps() as usize);
    let mut last_row: Option<Instant> = None;
    let result = model.run_into(
        &mut summary,
        |row| {
            if let Err(e) = writer.push_row(row) {
                write_error = Some(e);
                return ControlFlow::Break(());
            }
            let now = Instant::now();
            if let Some(last) = last_row.replace(now) {
                step_times.push(now.duration_since(last).as_secs_f64());
            }
            if interrupt.requested().is_some() {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        },
        |f| progress.set(f),
    );
    progress.finish();
    let m = summary;
    let mut extra = match serde_json::to_value(&m) {
        Ok(Value::Object(map)) => map,
        _ => serde_json::Map::new(),
    };
    crate::report::insert_step_times(&mut extra, &step_times);
    let reason = interrupt.reason();
    if let Some(r) = &reason {
        extra.insert("stopped".into(), r.clone().into());
    }
    if let Err(e) = &result {
        extra.insert("error".into(), e.to_string().into());
    }
    if let Some(e) = write_error {
        return Err(e.to_string());
    }
    writer.finish(extra).map_err(|e| e.to_string())?;
    if let Err(e) = result {
        return Err(format!(
            "{e} (at t = {} s after {} steps; the rows so far are in {})",
            m.simulated_s,
            m.steps,
            args.out.display()
        ));
    }
    if let Some(r) = reason {
        return Err(format!(
            "{r} at t = {} s after {} steps; wrote {}",
            m.simulated_s,
            m.steps,
            args.out.display()
        ));
    }
    println!(
        "{}: {} steps, peak wheel force {:.1} kN (static {:.1} kN), carbody {:.3} m/s², zone contact {:.2}-{:.2}, wall {:.2} s ({:.2}x real time) -> {}",
        m.pattern,
        m.steps,
        m.wheel_force_max_n / 1e3,
        m.static_wheel_load_n / 1e3,
        m.carbody_acc_max_ms2,
        m.zone_contact_ratio_min,
        m.zone_contact_ratio_max,
        m.wall_s,
        m.realtime_factor,
        args.out.display()
    );
    Ok(())
}

/// Spacing of the rows of `irregularity.csv`, m (the sampled profile's own grid is finer, 0.05 m
/// at most; a row every 0.05 m keeps wavelengths of 2 m to 1e-3 of their amplitude).
const IRREGULARITY_DX: f64 = 0.05;

/// Writes the rail irregularity the passage runs on, `x,z` in metres, over the whole track.
fn write_irregularity(path: &std::path::Path, model: &Coupled, length: f64) -> std::io::Result<()> {
    use std::io::Write;
    let surface = model.rail_surface();
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "x,z")?;
    let n = (length / IRREGULARITY_DX).round() as usize;
    for i in 0..=n {
        let x = length * i as f64 / n as f64;
        writeln!(out, "{x},{:e}", surface.value(x))?;
    }
    out.flush()
}
