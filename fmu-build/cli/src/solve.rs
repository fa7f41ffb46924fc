//! `slabtrack solve`: one passage with the monolithic solver.
//!
//! The scenario (file, flags, `--set` items; built by [`slabtrack_studies::case`], as every case
//! of a study is) is checked completely before any work, each refusal naming the value as the
//! user wrote it (`--speed 0.01 km/h: vehicle.speed = …`,
//! `numerics.rail_modes = 10.5: must be a whole number in [10, 2000]`) and `--out` is checked
//! and the CSV started before the assembly. Rows are streamed to `timeseries.csv` as the steps
//! are computed; on an error or Ctrl-C / SIGTERM the rows so far stay there and `summary.json`
//! says why the run stopped (`error`, `stopped`).

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use serde_json::Value;
use slabtrack::{Coupled, Pattern, Summary};
use slabtrack_cosim::StepTimes;
use slabtrack_studies::case::{Flags, scenario};
use slabtrack_studies::indices::Limits;

use crate::interrupt::Interrupt;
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
        set_option: None,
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
    if let Some(e) = model.envelope() {
        let zone = (s.settlement.begin(), s.settlement.end());
        crate::report::envelope::write(&args.out, e, &s.track, zone)?;
    }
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

/// Writes the rail irregularity the passage runs on over the whole track, in metres: `x,z` on
/// one rail, `x,z_left,z_right` where the two rails differ (a cross-level).
fn write_irregularity(path: &std::path::Path, model: &Coupled, length: f64) -> std::io::Result<()> {
    use std::io::Write;
    let surface = model.rail_surface();
    let two = surface.has_cross_level();
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "{}", if two { "x,z_left,z_right" } else { "x,z" })?;
    let n = (length / IRREGULARITY_DX).round() as usize;
    for i in 0..=n {
        let x = length * i as f64 / n as f64;
        if two {
            writeln!(
                out,
                "{x},{:e},{:e}",
                surface.height(0, x),
                surface.height(1, x)
            )?;
        } else {
            writeln!(out, "{x},{:e}", surface.value(x))?;
        }
    }
    out.flush()
}
