//! `slabtrack scope`: the settlement scope map over wavelength, depth and speed.
//!
//! Every grid case (L, H, v) runs the partial-contact pattern and is classified by its contact
//! state ([`bisect::Scope`]); it also runs the conventional contact pattern, and in the gapped
//! scope the gapped one, for the overestimate ratios F_contact / F_partial, a_contact /
//! a_partial (and against the gapped pattern in the gapped scope). Then for each wavelength and
//! speed both boundaries (contact|partial, partial|gapped) are located between the grid depths
//! that bracket them, by k-section on ln H to the stated relative resolution. Cases run in
//! parallel with rayon, one passage per thread (each passage is single-threaded). A case whose
//! scenario is refused or whose run fails is reported with its message and left out of the
//! brackets.
//!
//! `--sensitivity` runs the same search for variants of the scenario, one parameter scaled by a
//! factor at a time, and tabulates both boundary depths against the factor.
//!
//! Every series' run length is checked before anything runs (a speed near zero is refused with
//! `--speed`, not found case by case). On Ctrl-C / SIGTERM the passages in hand stop, the cases
//! not yet run are recorded as interrupted, and the outputs are written with what was computed.

pub mod bisect;
pub(crate) mod grid;
mod output;
mod plot;

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use clap::Args;
use rayon::prelude::*;
use slabtrack::{Coupled, Pattern, Scenario, Summary};

use crate::interrupt::Interrupt;
use crate::report::Progress;
use crate::report::indices::{Indices, Values};
use crate::solve;
pub use bisect::{Boundary, Bracket, Located, Scope, SearchStatus};

/// Arguments of `slabtrack scope`.
#[derive(Args, Debug)]
pub struct ScopeArgs {
    /// Scenario file (TOML); the default case (`slabtrack params`) when absent.
    pub scenario: Option<PathBuf>,
    /// Wavelengths L, m, comma-separated.
    #[arg(long, default_value = "5,10,20")]
    pub wavelength: String,
    /// Depths H, m: a range LO..HI (with --points) or a comma-separated list.
    #[arg(long, default_value = "0.05e-3..150e-3")]
    pub depth: String,
    /// Depths of a --depth range, ends included.
    #[arg(long, default_value_t = 8)]
    pub points: usize,
    /// Space the depths of a range evenly instead of logarithmically.
    #[arg(long)]
    pub linear: bool,
    /// Speeds, km/h, comma-separated; the scenario's speed when absent.
    #[arg(long)]
    pub speed: Option<String>,
    /// Relative depth resolution of the boundaries (hi/lo − 1 of the final bracket).
    #[arg(long, default_value_t = 0.02)]
    pub resolution: f64,
    /// Any parameter by its dotted name (repeatable), except the swept ones.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Worker threads; all cores when absent.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Skip the contact (and gapped) runs: scopes and boundaries only.
    #[arg(long)]
    pub no_overestimate: bool,
    /// Print the columns of cases.csv (one line, comma-separated) and exit: the layout other
    /// programs writing the same table take from here.
    #[arg(long)]
    pub columns: bool,
    /// Sensitivity study: scale each --vary parameter by each --factors value and locate both
    /// boundaries at the shortest --wavelength and the first --speed (partial pattern only).
    #[arg(long)]
    pub sensitivity: bool,
    /// Parameters of the sensitivity study, comma-separated dotted names (`vehicle.speed` too);
    /// `NAME=F1/F2/…` gives a parameter factors of its own.
    #[arg(
        long,
        default_value = "base.E,base.thickness,slab.E,slab.thickness,subgrade.stiffness,mortar.stiffness,slab.joint,vehicle.speed=0.6666666666666666/0.8333333333333334/1.1666666666666667"
    )]
    pub vary: String,
    /// Factors of the sensitivity study, comma-separated.
    #[arg(long, default_value = "0.25,0.5,2,4")]
    pub factors: String,
    /// Output folder.
    #[arg(long, default_value = "out/scope")]
    pub out: PathBuf,
}

/// Parameters the sweep sets itself, refused in `--set`.
const SWEPT: [&str; 5] = [
    "settlement.wavelength",
    "settlement.depth",
    "settlement.start",
    "settlement.pattern",
    "vehicle.speed",
];

/// One curve of the map: a wavelength and a speed on one variant of the scenario.
#[derive(Clone, Debug)]
pub struct Series {
    /// The variant ("base" or "PARAM xFACTOR").
    pub variant: String,
    /// The scaled parameter and its factor, for a sensitivity variant.
    pub scaled: Option<(String, f64)>,
    /// `--set` items of the variant.
    pub set: Vec<String>,
    /// Wavelength L, m.
    pub wavelength: f64,
    /// Speed, km/h; the scenario's when `None`.
    pub speed_kmh: Option<f64>,
    /// The speed actually run, km/h.
    pub speed_run_kmh: f64,
}

/// Figures of one passage.
#[derive(Clone, Debug, PartialEq)]
pub struct PatternRun {
    /// Largest wheel–rail force, N.
    pub wheel_force_max: f64,
    /// Largest carbody acceleration magnitude, m/s².
    pub carbody_acc_max: f64,
    /// Smallest zone contact ratio over the run, the static start included.
    pub contact_ratio_min: f64,
    /// Share of the zone's central half touched at some step.
    pub centre_touched: f64,
    /// Most contact iterations in one step.
    pub iterations_max: u32,
    /// Contact iterations of the static equilibrium.
    pub static_iterations: u32,
    /// Time steps.
    pub steps: usize,
    /// Wall time of the passage (assembly included), s.
    pub wall_s: f64,
    /// The engineering indices of the passage, as `slabtrack solve`'s summary has them.
    pub indices: Values,
}

/// Kind of a case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A grid case (all patterns).
    Grid,
    /// A case of the search for a boundary (partial pattern only).
    Search(Boundary),
}

/// One case: a depth on a series, with the passages run.
#[derive(Clone, Debug)]
pub struct Case {
    /// Index into the series.
    pub series: usize,
    /// Depth H, m.
    pub depth: f64,
    /// Grid or search case.
    pub kind: Kind,
    /// The partial-contact passage.
    pub partial: Result<PatternRun, String>,
    /// The contact passage (grid cases).
    pub contact: Option<Result<PatternRun, String>>,
    /// The gapped passage (grid cases in the gapped scope).
    pub gapped: Option<Result<PatternRun, String>>,
}

impl Case {
    /// The scope, `None` when the partial run failed.
    pub fn scope(&self) -> Option<Scope> {
        self.partial
            .as_ref()
            .ok()
            .map(|p| Scope::classify(p.contact_ratio_min, p.centre_touched))
    }

    /// Wall time of all passages of the case, s.
    pub fn wall_s(&self) -> f64 {
        [
            Some(&self.partial),
            self.contact.as_ref(),
            self.gapped.as_ref(),
        ]
        .into_iter()
        .flatten()
        .filter_map(|r| r.as_ref().ok())
        .map(|p| p.wall_s)
        .sum()
    }

    /// Passages run.
    pub fn passages(&self) -> usize {
        1 + usize::from(self.contact.is_some()) + usize::from(self.gapped.is_some())
    }
}

/// A boundary of one series.
#[derive(Clone, Debug)]
pub struct BoundaryResult {
    /// Index into the series.
    pub series: usize,
    /// Which boundary.
    pub boundary: Boundary,
    /// Its bracket on the grid.
    pub bracket: Bracket,
    /// Whether the grid's scopes were monotone for it.
    pub grid_monotone: bool,
    /// The search inside the bracket, when there was one.
    pub located: Option<Located>,
}

/// Everything a sweep produced.
pub struct Sweep {
    /// The series.
    pub series: Vec<Series>,
    /// Grid depths, m.
    pub depths: Vec<f64>,
    /// Every case, grid cases first.
    pub cases: Vec<Case>,
    /// Both boundaries of every series.
    pub boundaries: Vec<BoundaryResult>,
    /// Requested relative resolution.
    pub resolution: f64,
    /// Sections per search round (1: bisection).
    pub sections: usize,
    /// Threads.
    pub threads: usize,
    /// Wall time of the sweep, s.
    pub wall_s: f64,
}

impl Sweep {
    /// Passages run.
    pub fn passages(&self) -> usize {
        self.cases.iter().map(Case::passages).sum()
    }
}

/// What the sweep needs to build a case's scenario.
struct Context {
    file: Option<PathBuf>,
    interrupt: Interrupt,
}

impl Context {
    /// The scenario of a case: `slabtrack solve`'s own building, so that a case reproduces with
    /// `slabtrack solve --pattern P --wavelength L --depth H --speed V --set …`.
    fn scenario(
        &self,
        series: &Series,
        depth: Option<f64>,
        pattern: Option<Pattern>,
    ) -> Result<Scenario, String> {
        let flags = solve::Flags {
            wavelength: Some(series.wavelength),
            depth,
            speed_kmh: series.speed_kmh,
            set: &series.set,
            ..Default::default()
        };
        solve::scenario(self.file.as_ref(), pattern, &flags)
    }

    fn run(&self, series: &Series, depth: f64, pattern: Pattern) -> Result<PatternRun, String> {
        let start = Instant::now();
        let stopped = || self.interrupt.reason().unwrap_or_default();
        if self.interrupt.requested().is_some() {
            return Err(stopped());
        }
        let s = self.scenario(series, Some(depth), Some(pattern))?;
        let (m, indices) = assessed_passage(&s, &self.interrupt)?;
        Ok(PatternRun {
            wheel_force_max: m.wheel_force_max_n,
            carbody_acc_max: m.carbody_acc_max_ms2,
            contact_ratio_min: m.zone_contact_ratio_min,
            centre_touched: m.zone_centre_touched,
            iterations_max: m.contact_iterations_max,
            static_iterations: m.static_iterations,
            steps: m.steps,
            wall_s: start.elapsed().as_secs_f64(),
            indices,
        })
    }

    fn grid_case(&self, si: usize, series: &Series, depth: f64, overestimate: bool) -> Case {
        let partial = self.run(series, depth, Pattern::Partial);
        let scope = partial
            .as_ref()
            .ok()
            .map(|p| Scope::classify(p.contact_ratio_min, p.centre_touched));
        let contact = overestimate.then(|| self.run(series, depth, Pattern::Contact));
        let gapped = (overestimate && scope == Some(Scope::Gapped))
            .then(|| self.run(series, depth, Pattern::Gapped));
        Case {
            series: si,
            depth,
            kind: Kind::Grid,
            partial,
            contact,
            gapped,
        }
    }
}

/// The plan of a sweep.
pub struct Plan {
    /// The series.
    pub series: Vec<Series>,
    /// Grid depths, m.
    pub depths: Vec<f64>,
    /// Relative resolution.
    pub resolution: f64,
    /// Run the contact and gapped patterns on the grid.
    pub overestimate: bool,
    /// Threads.
    pub threads: usize,
}

/// Refuses `--set` items that name a swept parameter.
pub(crate) fn check_set(set: &[String]) -> Result<(), String> {
    for item in set {
        let name = item.split_once('=').map_or(item.as_str(), |(n, _)| n);
        if SWEPT.contains(&name) {
            return Err(format!(
                "--set {item}: {name} is set by the sweep (use --wavelength, --depth, --speed; \
                 move the trough's centre in the scenario file)"
            ));
        }
    }
    Ok(())
}

/// One passage of `s` of which only the summary and the engineering indices are kept (they
/// cover the static start and every step); a stop requested on `interrupt` ends it with the
/// reason as its error.
pub(crate) fn assessed_passage(
    s: &Scenario,
    interrupt: &Interrupt,
) -> Result<(Summary, Values), String> {
    let stopped = || interrupt.reason().unwrap_or_default();
    let mut model = Coupled::new(s).map_err(|e| e.to_string())?;
    let mut m = Summary::default();
    let mut indices = Indices::new(&model.columns(), Some(s.vehicle.static_wheel_load()));
    model
        .run_into(
            &mut m,
            |row| {
                indices.push(row);
                if interrupt.requested().is_some() {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            },
            |_| {},
        )
        .map_err(|e| e.to_string())?;
    if interrupt.requested().is_some() {
        return Err(stopped());
    }
    Ok((m, indices.values()))
}

/// A sweep over the cosine trough's wavelength and depth has nothing to sweep on a measured
/// settlement profile: refused by name (`what` is the sweep).
pub(crate) fn refuse_measured_settlement(s: &Scenario, what: &str) -> Result<(), String> {
    match &s.settlement.measured {
        Some(m) => Err(format!(
            "settlement.file = {}: {what} sweeps the cosine trough's wavelength and depth; run \
             a measured settlement profile with slabtrack solve --settlement",
            m.file
        )),
        None => Ok(()),
    }
}

fn speed_kmh(s: &Scenario) -> f64 {
    s.vehicle.speed * 3.6
}

/// Builds the plan from the arguments (nothing runs yet).
pub fn plan(args: &ScopeArgs) -> Result<(Plan, Scenario), String> {
    check_set(&args.set)?;
    let flags = solve::Flags {
        set: &args.set,
        ..Default::default()
    };
    let base = solve::scenario(args.scenario.as_ref(), None, &flags)?;
    refuse_measured_settlement(&base, "the scope map")?;
    let wavelengths = grid::list(
        "--wavelength",
        &args.wavelength,
        "settlement.wavelength",
        false,
    )?;
    let spacing = if args.linear {
        grid::Spacing::Linear
    } else {
        grid::Spacing::Log
    };
    let depths = grid::depths(&args.depth, args.points, spacing)?;
    let speeds: Vec<Option<f64>> = match &args.speed {
        Some(text) => grid::list("--speed", text, "vehicle.speed", true)?
            .into_iter()
            .map(Some)
            .collect(),
        None => vec![None],
    };
    let resolution = grid::resolution(args.resolution)?;
    let threads = match args.threads {
        Some(0) => return Err("--threads 0: at least one thread".into()),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let mut series = Vec::new();
    let push = |series: &mut Vec<Series>, variant: &str, scaled, set: &[String], l, v| {
        let speed_run_kmh = match v {
            Some(v) => v,
            None => speed_kmh(&base),
        };
        series.push(Series {
            variant: variant.to_string(),
            scaled,
            set: set.to_vec(),
            wavelength: l,
            speed_kmh: v,
            speed_run_kmh,
        });
    };
    if !args.sensitivity {
        for &v in &speeds {
            for &l in &wavelengths {
                push(&mut series, "base", None, &args.set, l, v);
            }
        }
    } else {
        let factors = parse_factors(&args.factors)?;
        let l = wavelengths[0];
        let v0 = speeds[0];
        push(&mut series, "base", None, &args.set, l, v0);
        for item in args
            .vary
            .split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
        {
            let (name, own) = match item.split_once('=') {
                Some((n, f)) => (n, Some(parse_factors(&f.replace('/', ","))?)),
                None => (item, None),
            };
            let index = Scenario::index_of(name).ok_or_else(|| {
                format!(
                    "--vary {name}: no parameter of that name (did you mean `{}`? `slabtrack \
                     params` lists every parameter, as docs/parameters.md does)",
                    Scenario::nearest_name(name)
                )
            })?;
            if name != "vehicle.speed" && SWEPT.contains(&name) {
                return Err(format!("--vary {name}: swept by scope itself"));
            }
            for &f in own.as_ref().unwrap_or(&factors) {
                let mut label = format!("{name} x{f:.4}");
                if name == "vehicle.speed" {
                    let v = v0.unwrap_or_else(|| speed_kmh(&base)) * f;
                    label = format!("{name} x{f:.4} ({v:.0} km/h)");
                    grid::list("--vary vehicle.speed", &format!("{v}"), name, true)?;
                    push(
                        &mut series,
                        &label,
                        Some((name.to_string(), f)),
                        &args.set,
                        l,
                        Some(v),
                    );
                } else {
                    let mut set = args.set.clone();
                    set.push(format!("{name}={}", base.get(index) * f));
                    push(
                        &mut series,
                        &label,
                        Some((name.to_string(), f)),
                        &set,
                        l,
                        v0,
                    );
                }
            }
        }
    }
    // A passage's length does not depend on the depth or the pattern: one check per series
    // refuses a speed that would make any case run too long, before anything runs.
    for sr in &series {
        let flags = solve::Flags {
            wavelength: Some(sr.wavelength),
            depth: None,
            speed_kmh: sr.speed_kmh,
            set: &sr.set,
            ..Default::default()
        };
        let s = solve::build(args.scenario.as_ref(), None, &flags)?;
        if let Err(e) = s.check_run_length() {
            let e = flags.name(&e);
            return Err(match &sr.scaled {
                Some((name, f)) => format!("--vary {name} x{f}: {e}"),
                None => e,
            });
        }
    }
    Ok((
        Plan {
            series,
            depths,
            resolution,
            overestimate: !args.no_overestimate && !args.sensitivity,
            threads,
        },
        base,
    ))
}

fn parse_factors(text: &str) -> Result<Vec<f64>, String> {
    let mut out = Vec::new();
    for item in text.split(',').filter(|s| !s.trim().is_empty()) {
        let f: f64 = item
            .trim()
            .parse()
            .map_err(|_| format!("--factors: '{}' is not a number", item.trim()))?;
        if !(f.is_finite() && f > 0.0) || f == 1.0 {
            return Err(format!(
                "--factors {f}: a factor must be positive and not 1 (the base runs anyway)"
            ));
        }
        out.push(f);
    }
    if out.is_empty() {
        return Err("--factors: no value given".into());
    }
    out.sort_by(f64::total_cmp);
    out.dedup();
    Ok(out)
}

/// Runs a plan: the grid, then the boundary searches.
pub fn execute(plan: &Plan, file: Option<PathBuf>, interrupt: &Interrupt) -> Result<Sweep, String> {
    let ctx = Context {
        file,
        interrupt: interrupt.clone(),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(plan.threads)
        .build()
        .map_err(|e| e.to_string())?;
    let start = Instant::now();
    let jobs: Vec<(usize, f64)> = (0..plan.series.len())
        .flat_map(|s| plan.depths.iter().map(move |&d| (s, d)))
        .collect();

    let per_case = if plan.overestimate { 2 } else { 1 };
    let progress = Progress::new("scope grid");
    let done = AtomicUsize::new(0);
    let total = (jobs.len() * per_case).max(1);
    let mut cases: Vec<Case> = pool.install(|| {
        jobs.par_iter()
            .map(|&(s, d)| {
                let case = ctx.grid_case(s, &plan.series[s], d, plan.overestimate);
                let n = done.fetch_add(case.passages(), Ordering::Relaxed) + case.passages();
                progress.set(n as f64 / total as f64);
                case
            })
            .collect()
    });
    progress.finish();

    // Brackets on the grid, then the searches.
    let mut boundaries = Vec::new();
    for si in 0..plan.series.len() {
        let grid: Vec<&Case> = cases.iter().filter(|c| c.series == si).collect();
        let depths: Vec<f64> = grid.iter().map(|c| c.depth).collect();
        let scopes: Vec<Option<Scope>> = grid.iter().map(|c| c.scope()).collect();
        for b in Boundary::BOTH {
            let (bracket, grid_monotone) = bisect::bracket(&depths, &scopes, b);
            boundaries.push(BoundaryResult {
                series: si,
                boundary: b,
                bracket,
                grid_monotone,
                located: None,
            });
        }
    }
    let chains: Vec<usize> = (0..boundaries.len())
        .filter(|&i| matches!(boundaries[i].bracket, Bracket::Between { .. }))
        .collect();
    let sections = (plan.threads / chains.len().max(1)).max(1);
    let total: usize = chains
        .iter()
        .map(|&i| match boundaries[i].bracket {
            Bracket::Between { lo, hi } => {
                bisect::rounds_needed(lo, hi, plan.resolution, sections) * sections
            }
            _ => 0,
        })
        .sum();
    let progress = Progress::new("scope boundaries");
    let done = AtomicUsize::new(0);
    let searched: Vec<(usize, Located, Vec<Case>)> = pool.install(|| {
        chains
            .par_iter()
            .map(|&i| {
                let br = &boundaries[i];
                let Bracket::Between { lo, hi } = br.bracket else {
                    unreachable!("chains are bracketed")
                };
                let series = &plan.series[br.series];
                let mut found = Vec::new();
                let located = bisect::locate(lo, hi, plan.resolution, sections, |points| {
                    let round: Vec<Case> = points
                        .par_iter()
                        .map(|&d| Case {
                            series: br.series,
                            depth: d,
                            kind: Kind::Search(br.boundary),
                            partial: ctx.run(series, d, Pattern::Partial),
                            contact: None,
                            gapped: None,
                        })
                        .collect();
                    let n = done.fetch_add(round.len(), Ordering::Relaxed) + round.len();
                    progress.set(n as f64 / total.max(1) as f64);
                    let flags = round
                        .iter()
                        .map(|c| c.scope().map(|s| br.boundary.beyond(s)))
                        .collect();
                    found.extend(round);
                    flags
                });
                (i, located, found)
            })
            .collect()
    });
    progress.finish();
    for (i, located, found) in searched {
        boundaries[i].located = Some(located);
        cases.extend(found);
    }
    Ok(Sweep {
        series: plan.series.clone(),
        depths: plan.depths.clone(),
        cases,
        boundaries,
        resolution: plan.resolution,
        sections,
        threads: plan.threads,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// Runs `slabtrack scope`.
pub fn run(args: &ScopeArgs, interrupt: &Interrupt) -> Result<(), String> {
    if args.columns {
        println!("{}", output::CASE_COLUMNS.join(","));
        return Ok(());
    }
    let (plan, _base) = plan(args)?;
    crate::report::check_out_dir(&args.out).map_err(|e| e.to_string())?;
    let sweep = execute(&plan, args.scenario.clone(), interrupt)?;
    output::write(&sweep, &args.out, args.sensitivity).map_err(|e| e.to_string())?;
    output::print(&sweep, &args.out, args.sensitivity);
    if let Some(reason) = interrupt.reason() {
        return Err(format!(
            "{reason}: the cases not run are marked so; wrote {}",
            args.out.display()
        ));
    }
    Ok(())
}
