//! `slabtrack allowable`: the allowable-settlement map ([`slabtrack_studies::allowable`]) —
//! for each wavelength, speed and settlement pattern, the deepest trough at which every
//! engineering index stays within its limit (docs/assessment.md) — run on the threads of a
//! rayon pool, one single-threaded passage per thread, and written to `allowable.json`,
//! `allowable.csv`, `cases.csv` and `allowable.png`.

mod plot;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;
use serde_json::{Value, json};
use slabtrack_studies::allowable::{
    self, CASE_COLUMNS, Case, ENTRY_COLUMNS, Entry, Map, Plan, Request, Runner, Status,
};
use slabtrack_studies::indices::ASSESSED;
use slabtrack_studies::search::Located;

use crate::interrupt::Interrupt;
use crate::report::{Progress, ReportError};
use crate::scope::Pool;

/// Arguments of `slabtrack allowable`.
#[derive(Args, Debug)]
pub struct AllowableArgs {
    /// Scenario file (TOML); the default case (`slabtrack params`) when absent. Its
    /// `assessment.*` parameters are the limits.
    pub scenario: Option<PathBuf>,
    /// Wavelengths L, m, comma-separated.
    #[arg(long, default_value = "5,10,20")]
    pub wavelength: String,
    /// Speeds, km/h, comma-separated; the scenario's speed when absent.
    #[arg(long)]
    pub speed: Option<String>,
    /// Settlement patterns, comma-separated: `partial` (the appropriate pattern), `contact`
    /// (the conventional model), `gapped`.
    #[arg(long, default_value = "partial,contact")]
    pub pattern: String,
    /// The depth grid the search starts from, m: a range LO..HI (log-spaced, --points) or a list.
    #[arg(long, default_value = "0.5e-3..300e-3")]
    pub depth: String,
    /// Depths of a --depth range, ends included (the default grid steps by a factor 1.067, so
    /// that a depth window of exceedance wider than that is found).
    #[arg(long, default_value_t = 100)]
    pub points: usize,
    /// Relative resolution of the allowable depth (hi/lo − 1 of the final bracket).
    #[arg(long, default_value_t = 0.01)]
    pub resolution: f64,
    /// Any parameter by its dotted name (repeatable), except the swept ones; `assessment.*`
    /// sets a limit.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Rails per case: the scenario's irregularity sampled with `irregularity.seed`, the next
    /// seed, …; each index is taken at --percentile over them. More than one needs a sampled
    /// irregularity (`--set irregularity.spectrum=cn-hsr`).
    #[arg(long, default_value_t = 1)]
    pub seeds: usize,
    /// The percentile of each index over the seeds, 0 to 100.
    #[arg(long, default_value_t = 95.0)]
    pub percentile: f64,
    /// Worker threads; all cores when absent.
    #[arg(long)]
    pub threads: Option<usize>,
    /// The criteria the allowable depth meets: `vehicle` (ΔP/P, carbody acceleration,
    /// Sperling), `structure` (the interface stress and the track's stresses and forces) or
    /// both, comma-separated.
    #[arg(long, default_value = "vehicle,structure")]
    pub criteria: String,
    /// Run every passage to its end: a failing case's indices in cases.csv are then the whole
    /// passage's (by default a failing passage ends where an index broke its limit; the map is
    /// the same)
    #[arg(long)]
    pub whole_passages: bool,
    /// On a smooth rail, where each case starts: its leading wheel this many metres before the
    /// settlement zone (never further back than the scenario's vehicle.x0), or `scenario` for
    /// the scenario's vehicle.x0, as `slabtrack solve` starts; the flat approach before it
    /// changes an index only by the moving start's transient (docs/assessment.md)
    #[arg(long, default_value = "10")]
    pub lead_in: String,
    /// Print the columns of cases.csv (one line, comma-separated) and exit: the layout the dask
    /// sweep writes too.
    #[arg(long)]
    pub columns: bool,
    /// Output folder.
    #[arg(long, default_value = "out/allowable")]
    pub out: PathBuf,
}

impl AllowableArgs {
    /// The study's request.
    pub fn request(&self) -> Request {
        Request {
            scenario: self.scenario.clone(),
            wavelength: self.wavelength.clone(),
            speed: self.speed.clone(),
            pattern: self.pattern.clone(),
            depth: self.depth.clone(),
            points: self.points,
            resolution: self.resolution,
            set: self.set.clone(),
            seeds: self.seeds,
            percentile: self.percentile,
            threads: self.threads,
            criteria: self.criteria.clone(),
            whole_passages: self.whole_passages,
            lead_in: self.lead_in.clone(),
        }
    }
}

/// Runs a plan on `plan.threads` threads: the grid, then the searches.
pub fn execute(plan: &Plan, interrupt: &Interrupt) -> Result<Map, String> {
    let pool = Pool::new(plan.threads)?;
    let stop = || interrupt.reason();
    let runner = Runner { plan, stop: &stop };
    let progress = Progress::new("allowable grid");
    let grid = allowable::grid(&runner, &pool, &|f| progress.set(f));
    progress.finish();
    let progress = Progress::new("allowable search");
    let map = allowable::search(&runner, grid, &pool, &|f| progress.set(f));
    progress.finish();
    Ok(map)
}

fn num(v: Option<f64>) -> String {
    v.map(|v| format!("{v}")).unwrap_or_default()
}

fn field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\"").replace('\n', " "))
    } else {
        s.to_owned()
    }
}

fn case_row(map: &Map, c: &Case) -> String {
    let s = &map.series[c.series];
    let mut cells = vec![
        num(Some(s.wavelength)),
        num(Some(s.speed_run_kmh)),
        s.pattern.to_string(),
        if c.grid { "grid" } else { "search" }.to_string(),
        num(Some(c.depth)),
    ];
    match &c.run {
        Err(e) => {
            cells.push(field(e));
            cells.extend(std::iter::repeat_n(String::new(), CASE_COLUMNS.len() - 7));
        }
        Ok(o) => {
            let v = &o.values;
            cells.push(String::new());
            cells.push(o.verdict.pass.to_string());
            cells.push(o.verdict.governing.unwrap_or_default().to_string());
            cells.push(field(&o.verdict.exceeded().join(" ")));
            for k in ASSESSED {
                cells.push(num(v.get(k)));
            }
            cells.push(num(v.subgrade_stress_probe_max));
            cells.push(num(v.rail_displacement_max));
            cells.push(num(v.slab_displacement_max));
            cells.push(num(v.base_displacement_max));
            cells.push(o.steps.to_string());
            cells.push(num(Some(o.wall_s)));
        }
    }
    cells.push(map.series[c.from.unwrap_or(c.series)].pattern.to_string());
    cells.join(",")
}

fn entry_json(map: &Map, e: &Entry) -> Value {
    let s = &map.series[e.series];
    let (lo, hi) = e.bracket();
    let mm = |v: Option<f64>| v.map(|v| v * 1e3);
    let indices_at = |d: Option<f64>| -> Value {
        let Some(o) = d
            .and_then(|d| map.case_at(e.series, d))
            .and_then(|c| c.run.as_ref().ok())
        else {
            return Value::Null;
        };
        let mut m = o.values.json();
        m.insert("exceeded".into(), Value::from(o.verdict.exceeded()));
        Value::Object(m)
    };
    let failed: Vec<Value> = map
        .cases
        .iter()
        .filter(|c| c.series == e.series)
        .filter_map(|c| {
            c.run
                .as_ref()
                .err()
                .map(|m| json!({"depth_m": c.depth, "error": m}))
        })
        .collect();
    let located = e.located.as_ref();
    json!({
        "wavelength_m": s.wavelength,
        "speed_kmh": s.speed_run_kmh,
        "pattern": s.pattern.to_string(),
        "status": e.status.as_str(),
        "depth_mm": mm(e.depth()),
        "governing": map.governing(e),
        "bracket_mm": [mm(lo), mm(hi)],
        "grid_bracket_mm": [mm(e.grid_bracket.0), mm(e.grid_bracket.1)],
        "resolution": located.map(Located::resolution),
        "grid_monotone": e.grid_monotone,
        "passes_again_from_mm": mm(e.passes_again_from),
        "search_monotone": located.map(|l| l.monotone),
        "rounds": located.map(|l| l.rounds),
        "evaluations": located.map(|l| l.evaluations),
        "retries": located.map(|l| l.retries),
        "seeds": map.seeds,
        "percentile": map.percentile,
        "indices_at_depth": indices_at(lo),
        "indices_beyond": indices_at(hi),
        "failed_cases": failed,
    })
}

fn entry_row(map: &Map, e: &Entry) -> String {
    let s = &map.series[e.series];
    let (lo, hi) = e.bracket();
    let mm = |v: Option<f64>| num(v.map(|v| v * 1e3));
    let failed = map
        .cases
        .iter()
        .filter(|c| c.series == e.series && c.run.is_err())
        .count();
    [
        num(Some(s.wavelength)),
        num(Some(s.speed_run_kmh)),
        s.pattern.to_string(),
        e.status.as_str().to_string(),
        mm(e.depth()),
        mm(lo),
        mm(hi),
        map.governing(e).unwrap_or_default().to_string(),
        e.grid_monotone.to_string(),
        mm(e.passes_again_from),
        e.located
            .as_ref()
            .map_or(String::new(), |l| l.evaluations.to_string()),
        failed.to_string(),
    ]
    .join(",")
}

fn write_file(path: &Path, text: &str) -> Result<(), ReportError> {
    std::fs::write(path, text).map_err(|source| ReportError::Io {
        path: path.to_owned(),
        source,
    })
}

/// Writes `allowable.json`, `allowable.csv`, `cases.csv` and `allowable.png` into `dir`.
pub fn write(map: &Map, dir: &Path) -> Result<(), ReportError> {
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
        path: dir.to_owned(),
        source,
    })?;
    let mut cases = CASE_COLUMNS.join(",");
    cases.push('\n');
    for c in &map.cases {
        let _ = writeln!(cases, "{}", case_row(map, c));
    }
    write_file(&dir.join("cases.csv"), &cases)?;
    let mut csv = ENTRY_COLUMNS.join(",");
    csv.push('\n');
    for e in &map.entries {
        let _ = writeln!(csv, "{}", entry_row(map, e));
    }
    write_file(&dir.join("allowable.csv"), &csv)?;
    let failed = map.cases.iter().filter(|c| c.run.is_err()).count();
    let doc = json!({
        "limits": map.limits.json(),
        "resolution_requested": map.resolution,
        "sections_per_round": map.sections,
        "threads": map.threads,
        "grid_depths_m": map.depths,
        "lead_in_m": map.lead_in,
        "cases": map.cases.len(),
        "failed_cases": failed,
        "wall_s": map.wall_s,
        "entries": map.entries.iter().map(|e| entry_json(map, e)).collect::<Vec<_>>(),
    });
    let text = serde_json::to_string_pretty(&doc).unwrap_or_else(|_| "{}".into());
    write_file(&dir.join("allowable.json"), &(text + "\n"))?;
    let png = dir.join("allowable.png");
    plot::chart(map, &png).map_err(|message| ReportError::Plot { path: png, message })
}

/// The table on stdout.
pub fn print(map: &Map, dir: &Path) {
    println!(
        "{:>6} {:>8} {:>8} {:>11} {:>12}  governing",
        "L (m)", "km/h", "pattern", "status", "depth (mm)"
    );
    for e in &map.entries {
        let s = &map.series[e.series];
        let depth = match (e.status, e.bracket()) {
            (Status::Found, (Some(lo), _)) => format!("{:.3}", lo * 1e3),
            (Status::AboveGrid, (Some(lo), _)) => format!(">= {:.1}", lo * 1e3),
            (Status::BelowGrid, (_, Some(hi))) => format!("< {:.3}", hi * 1e3),
            _ => "-".into(),
        };
        let again = e
            .passes_again_from
            .map(|d| format!(" (passes again from {:.2} mm)", d * 1e3))
            .unwrap_or_default();
        println!(
            "{:>6} {:>8} {:>8} {:>11} {:>12}  {}{again}",
            s.wavelength,
            s.speed_run_kmh,
            s.pattern.to_string(),
            e.status.as_str(),
            depth,
            map.governing(e).unwrap_or("-"),
        );
    }
    let failed = map.cases.iter().filter(|c| c.run.is_err()).count();
    for c in map.cases.iter().filter(|c| c.run.is_err()) {
        let s = &map.series[c.series];
        if let Err(m) = &c.run {
            println!(
                "failed: L = {} m, {} km/h, {}, H = {} m: {m}",
                s.wavelength, s.speed_run_kmh, s.pattern, c.depth
            );
        }
    }
    println!(
        "{} cases ({failed} failed) on {} threads in {:.1} s -> {}",
        map.cases.len(),
        map.threads,
        map.wall_s,
        dir.display()
    );
}

/// Runs `slabtrack allowable`.
pub fn run(args: &AllowableArgs, interrupt: &Interrupt) -> Result<(), String> {
    if args.columns {
        println!("{}", CASE_COLUMNS.join(","));
        return Ok(());
    }
    let plan = allowable::plan(&args.request())?;
    crate::report::check_out_dir(&args.out).map_err(|e| e.to_string())?;
    let map = execute(&plan, interrupt)?;
    write(&map, &args.out).map_err(|e| e.to_string())?;
    print(&map, &args.out);
    if let Some(reason) = interrupt.reason() {
        return Err(format!(
            "{reason}: the cases not run are marked so; wrote {}",
            args.out.display()
        ));
    }
    Ok(())
}
