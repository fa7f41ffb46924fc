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
        write_envelope(&args.out.join("envelope.csv"), e, &s.track)
            .map_err(|e| format!("envelope.csv: {e}"))?;
        let zone = (s.settlement.begin(), s.settlement.end());
        draw_envelope(&args.out.join("envelope.png"), e, zone)
            .map_err(|e| format!("envelope.png: {e}"))?;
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

/// The columns of `envelope.csv`: each quantity's least and largest value over the passage and
/// its static value (at rest under gravity alone, before the train arrives), and the extreme-fibre stresses of the moments' envelope.
const ENVELOPE_COLUMNS: &str = "x_m,rail_moment_min_Nm,rail_moment_max_Nm,rail_moment_static_Nm,rail_stress_max_Pa,\
slab_moment_min_Nm,slab_moment_max_Nm,slab_moment_static_Nm,slab_stress_max_Pa,\
base_moment_min_Nm,base_moment_max_Nm,base_moment_static_Nm,base_stress_max_Pa,\
mortar_pressure_min_Pa,mortar_pressure_max_Pa,mortar_pressure_static_Pa,\
fastener_force_min_N,fastener_force_max_N,fastener_force_static_N,\
gap_min_m,gap_max_m,gap_static_m,settled_surface_m";

/// Writes the envelopes along the track: a row at every node (moments, mortar pressure, the
/// fastener's force where a fastener is) and at every zone point (the gap and the settled
/// surface), in increasing x; a quantity a row does not carry is empty.
fn write_envelope(
    path: &std::path::Path,
    e: &slabtrack::structure::Envelope,
    t: &slabtrack::params::TrackParams,
) -> std::io::Result<()> {
    use std::io::Write;
    let cell = |v: f64| {
        if v.is_finite() {
            format!("{v}")
        } else {
            String::new()
        }
    };
    let stress =
        |b: &slabtrack::structure::Band, i: usize, w: f64| b.min[i].abs().max(b.max[i].abs()) / w;
    let w_rail = t.rail_section_modulus_head.min(t.rail_section_modulus_foot);
    let mut rows: Vec<(f64, String)> = Vec::with_capacity(e.x.len() + e.zone_x.len());
    for (i, &x) in e.x.iter().enumerate() {
        let f = e.fastener_x.iter().position(|&xf| (xf - x).abs() < 1e-9);
        let fastener = f.map_or(",,".to_string(), |k| {
            format!(
                "{},{},{}",
                cell(e.fastener.min[k]),
                cell(e.fastener.max[k]),
                cell(e.fastener.at_rest[k])
            )
        });
        let mut line = format!("{x}");
        for (b, w) in [
            (&e.rail, w_rail),
            (&e.slab, t.slab_section_modulus()),
            (&e.base, t.base_section_modulus()),
        ] {
            line += &format!(
                ",{},{},{},{}",
                cell(b.min[i]),
                cell(b.max[i]),
                cell(b.at_rest[i]),
                cell(stress(b, i, w))
            );
        }
        line += &format!(
            ",{},{},{},{fastener},,,,",
            cell(e.mortar.min[i]),
            cell(e.mortar.max[i]),
            cell(e.mortar.at_rest[i])
        );
        rows.push((x, line));
    }
    for (j, &x) in e.zone_x.iter().enumerate() {
        let line = format!(
            "{x}{},{},{},{},{}",
            ",".repeat(18),
            cell(e.gap.min[j]),
            cell(e.gap.max[j]),
            cell(e.gap.at_rest[j]),
            cell(e.zone_surface[j])
        );
        rows.push((x, line));
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "{ENVELOPE_COLUMNS}")?;
    for (_, line) in rows {
        writeln!(out, "{line}")?;
    }
    out.flush()
}

/// One curve of `envelope.png`: its points, colour and legend.
type Curve = (Vec<(f64, f64)>, plotters::style::RGBColor, &'static str);

/// Draws `envelope.png`: around the settlement zone (15 m either side), the base's and the
/// slab's moment envelopes over the passage with their static state, and the settled surface
/// with the base's lowest, highest and static position over it (the trough and the void, drawn
/// as elevations: down is down).
fn draw_envelope(
    path: &std::path::Path,
    e: &slabtrack::structure::Envelope,
    zone: (f64, f64),
) -> Result<(), String> {
    use plotters::prelude::*;
    let labels = crate::report::plot::font_available();
    let (x0, x1) = (zone.0 - 15.0, zone.1 + 15.0);
    let root = BitMapBackend::new(path, (1200, 1000)).into_drawing_area();
    root.fill(&WHITE).map_err(|err| err.to_string())?;
    let areas = root.split_evenly((3, 1));
    let on = |x: f64| x >= x0 && x <= x1;
    let pick = |v: &[f64], scale: f64| -> Vec<(f64, f64)> {
        e.x.iter()
            .zip(v)
            .filter(|(x, m)| on(**x) && m.is_finite())
            .map(|(&x, &m)| (x, m * scale))
            .collect()
    };
    let zone_pick = |f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
        (0..e.zone_x.len()).map(|j| (e.zone_x[j], f(j))).collect()
    };
    let panels: [(&str, &str, Vec<Curve>); 3] = [
        (
            "Concrete base: bending moment along the track",
            "M [kN·m]",
            vec![
                (pick(&e.base.max, 1e-3), RED, "largest over the passage"),
                (pick(&e.base.min, 1e-3), BLUE, "least over the passage"),
                (pick(&e.base.at_rest, 1e-3), BLACK, "static, gravity alone"),
            ],
        ),
        (
            "Slabs: bending moment along the track",
            "M [kN·m]",
            vec![
                (pick(&e.slab.max, 1e-3), RED, "largest over the passage"),
                (pick(&e.slab.min, 1e-3), BLUE, "least over the passage"),
                (pick(&e.slab.at_rest, 1e-3), BLACK, "static, gravity alone"),
            ],
        ),
        (
            "The trough and the base over it",
            "elevation [mm]",
            vec![
                (
                    zone_pick(&|j| -1e3 * e.zone_surface[j]),
                    RGBColor(120, 80, 20),
                    "settled surface",
                ),
                (
                    zone_pick(&|j| -1e3 * (e.zone_surface[j] - e.gap.min[j])),
                    RED,
                    "base, lowest",
                ),
                (
                    zone_pick(&|j| -1e3 * (e.zone_surface[j] - e.gap.max[j])),
                    BLUE,
                    "base, highest",
                ),
                (
                    zone_pick(&|j| -1e3 * (e.zone_surface[j] - e.gap.at_rest[j])),
                    BLACK,
                    "base, static",
                ),
            ],
        ),
    ];
    for (area, (title, ylabel, curves)) in areas.iter().zip(panels) {
        let (lo, hi) = curves
            .iter()
            .flat_map(|c| c.0.iter())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &(_, y)| {
                (l.min(y), h.max(y))
            });
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let pad = ((hi - lo) * 0.05).max(1e-9);
        let mut builder = ChartBuilder::on(area);
        builder
            .margin(12)
            .x_label_area_size(if labels { 32 } else { 4 })
            .y_label_area_size(if labels { 70 } else { 4 });
        if labels {
            builder.caption(title, ("sans-serif", 20));
        }
        let mut chart = builder
            .build_cartesian_2d(x0..x1, (lo - pad)..(hi + pad))
            .map_err(|err| err.to_string())?;
        let mut mesh = chart.configure_mesh();
        mesh.light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.12));
        if labels {
            mesh.x_desc("x [m]").y_desc(ylabel);
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().map_err(|err| err.to_string())?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(zone.0, lo - pad), (zone.1, hi + pad)],
                RGBColor(90, 90, 90).mix(0.08).filled(),
            )))
            .map_err(|err| err.to_string())?;
        for (points, colour, name) in curves {
            let series = chart
                .draw_series(LineSeries::new(points, colour.stroke_width(1)))
                .map_err(|err| err.to_string())?;
            if labels {
                series.label(name).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
                });
            }
        }
        if labels {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK.mix(0.3))
                .draw()
                .map_err(|err| err.to_string())?;
        }
    }
    root.present().map_err(|err| err.to_string())?;
    Ok(())
}
