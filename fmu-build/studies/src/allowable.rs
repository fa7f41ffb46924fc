//! The allowable-settlement map — for each wavelength, speed and
//! settlement pattern, the deepest trough at which every engineering index stays within its
//! limit (docs/assessment.md).
//!
//! For one series (L, v, pattern) every depth of a log-spaced grid runs first; the allowable
//! depth lies between the deepest passing grid depth and the first failing one above it, and is
//! then located by k-section on ln H (bisection when there are more searches than threads) until
//! the bracket's hi/lo − 1 is at most the resolution — the search of `slabtrack scope`
//! ([`crate::search`]) with "some index beyond its limit" as the predicate. The
//! reported depth is the bracket's shallow end, a depth that was run and met every limit; its
//! deep end was run and broke the governing index. The first crossing counts: where a deeper
//! grid depth passes again (the partial pattern's impacts can make the indices rise and fall
//! with depth) the entry says so (`grid_monotone`, `passes_again_from_mm`).
//!
//! Every case's scenario is the one `slabtrack solve --pattern P --wavelength L --depth H
//! --speed V --set …` builds (with a shortened lead-in, [`Plan::lead_in`], its start
//! `--set vehicle.x0=…` too), so any case is reproduced by that command, and its indices are
//! those of the summary `solve` writes ([`crate::indices`]). The cases and the searches run on
//! the caller's [`Scheduler`], in two stages: [`grid`], then [`search()`]. A case that cannot
//! run is recorded with its message and left out of the brackets; a search case that fails is tried again a quarter of a
//! section deeper, then shallower, and the entry is `failed` only when all three fail.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use slabtrack::Pattern;

use crate::axes;
use crate::case::{self, Stop};
use crate::indices::{Criteria, Limits, Values, Verdict};
use crate::schedule::Scheduler;
use crate::scope;
use crate::search::{self, Located, SearchStatus, Section};

/// One curve point of the map: a wavelength, a speed and a pattern.
#[derive(Clone, Debug)]
pub struct Series {
    /// Wavelength L, m.
    pub wavelength: f64,
    /// Speed, km/h; the scenario's when `None`.
    pub speed_kmh: Option<f64>,
    /// The speed actually run, km/h.
    pub speed_run_kmh: f64,
    /// The settlement pattern.
    pub pattern: Pattern,
}

/// The indices of one passage and their verdict.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The indices.
    pub values: Values,
    /// Against the limits.
    pub verdict: Verdict,
    /// Time steps.
    pub steps: usize,
    /// Wall time of the passage (assembly included), s.
    pub wall_s: f64,
    /// The passage ended at the row where an index broke its limit (one seed): the verdict
    /// is a failure as the whole passage's, the indices are those of the rows up to there.
    pub cut_short: bool,
    /// Every point of the zone bore on the settled surface at rest and in every row of every
    /// passage ([`case::Assessed::zone_bore`]): under the partial-contact pattern the outcome
    /// is then the contact pattern's too.
    pub zone_bore: bool,
}

/// One case: a depth on a series.
#[derive(Clone, Debug)]
pub struct Case {
    /// Index into the series.
    pub series: usize,
    /// Depth H, m.
    pub depth: f64,
    /// A grid case (else a search case).
    pub grid: bool,
    /// The passage, or why it could not run.
    pub run: Result<Outcome, String>,
    /// The series whose passage gave this outcome, when not its own: a contact-pattern grid
    /// case whose partial-contact twin's zone bore throughout ([`Task::twin`]).
    pub from: Option<usize>,
}

impl Case {
    /// The case of task `t` with the outcome of its own passage.
    fn own(t: &Task, run: Result<Outcome, String>) -> Case {
        Case {
            series: t.series,
            depth: t.depth,
            grid: t.grid,
            run,
            from: None,
        }
    }

    /// Whether some index is beyond its limit; `None` when the run failed.
    pub fn fails(&self) -> Option<bool> {
        self.run.as_ref().ok().map(|o| !o.verdict.pass)
    }
}

/// Where the allowable depth of a series lies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Status {
    /// Located between two runs.
    Found,
    /// The shallowest grid depth already breaks a limit.
    BelowGrid,
    /// No grid depth breaks a limit.
    AboveGrid,
    /// The search could not run a depth inside the bracket (nor its retries).
    Failed,
    /// No grid case ran.
    Unknown,
}

impl Status {
    /// The name in the output files.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Found => "found",
            Status::BelowGrid => "below_grid",
            Status::AboveGrid => "above_grid",
            Status::Failed => "failed",
            Status::Unknown => "unknown",
        }
    }
}

/// The allowable depth of one series.
#[derive(Clone, Debug)]
pub struct Entry {
    /// Index into the series.
    pub series: usize,
    /// How the search ended.
    pub status: Status,
    /// The grid bracket (deepest passing, first failing depth), m.
    pub grid_bracket: (Option<f64>, Option<f64>),
    /// Whether no grid depth passes again above the first failing one.
    pub grid_monotone: bool,
    /// The shallowest grid depth above the first failing one that passes again, m.
    pub passes_again_from: Option<f64>,
    /// The search inside the grid bracket.
    pub located: Option<Located>,
}

impl Entry {
    /// The final bracket (passing, failing), m.
    pub fn bracket(&self) -> (Option<f64>, Option<f64>) {
        match &self.located {
            Some(l) => (Some(l.lo), Some(l.hi)),
            None => self.grid_bracket,
        }
    }

    /// The allowable depth, m: the deepest depth run that met every limit below the first
    /// failure, when located.
    pub fn depth(&self) -> Option<f64> {
        (self.status == Status::Found)
            .then(|| self.bracket().0)
            .flatten()
    }
}

/// Everything a map produced.
pub struct Map {
    /// The series.
    pub series: Vec<Series>,
    /// Grid depths, m.
    pub depths: Vec<f64>,
    /// Every case, grid cases first.
    pub cases: Vec<Case>,
    /// One entry per series.
    pub entries: Vec<Entry>,
    /// The limits.
    pub limits: Limits,
    /// Requested relative resolution.
    pub resolution: f64,
    /// Sections per search round.
    pub sections: usize,
    /// Threads.
    pub threads: usize,
    /// The irregularity's seeds every case ran on.
    pub seeds: Vec<usize>,
    /// The percentile of the indices over the seeds.
    pub percentile: f64,
    /// Where a case on a smooth rail started ([`Plan::lead_in`]), m.
    pub lead_in: Option<f64>,
    /// Wall time, s.
    pub wall_s: f64,
}

impl Map {
    /// The case of series `si` run at `depth` (the deepest such case, a grid or search case).
    pub fn case_at(&self, si: usize, depth: f64) -> Option<&Case> {
        self.cases
            .iter()
            .find(|c| c.series == si && c.depth == depth)
    }

    /// The index that breaks its limit, furthest, at the failing end of the entry's bracket.
    pub fn governing(&self, e: &Entry) -> Option<&'static str> {
        if !matches!(e.status, Status::Found | Status::BelowGrid) {
            return None;
        }
        let hi = e.bracket().1?;
        let o = self.case_at(e.series, hi)?.run.as_ref().ok()?;
        o.verdict.governing
    }
}

/// The plan of a map.
pub struct Plan {
    /// The scenario file; the default case when `None`.
    pub file: Option<PathBuf>,
    /// The `NAME=VALUE` items every case is built with.
    pub set: Vec<String>,
    /// The series.
    pub series: Vec<Series>,
    /// Grid depths, m.
    pub depths: Vec<f64>,
    /// Relative resolution.
    pub resolution: f64,
    /// Threads.
    pub threads: usize,
    /// The limits.
    pub limits: Limits,
    /// The irregularity's seeds every case runs on.
    pub seeds: Vec<usize>,
    /// The percentile of the indices over the seeds.
    pub percentile: f64,
    /// Every passage runs to its end, also a failing one ([`Runner::run`]).
    pub whole_passages: bool,
    /// Where a case on a smooth rail starts: its leading wheel this far before the settlement
    /// zone, m ([`case::shorten_lead_in`]); `None`: where the scenario puts it.
    pub lead_in: Option<f64>,
}

/// Most seeds per case.
pub const MAX_SEEDS: usize = 1000;

/// What an allowable map is asked for, as the command line writes it (the messages name the
/// options: `--wavelength`, `--seeds`, …).
#[derive(Clone, Debug, Default)]
pub struct Request {
    /// Scenario file (TOML); the default case when absent. Its `assessment.*` parameters are
    /// the limits.
    pub scenario: Option<PathBuf>,
    /// Wavelengths L, m, comma-separated.
    pub wavelength: String,
    /// Speeds, km/h, comma-separated; the scenario's speed when absent.
    pub speed: Option<String>,
    /// Settlement patterns, comma-separated.
    pub pattern: String,
    /// The depth grid, m: a range LO..HI (log-spaced, `points`) or a list.
    pub depth: String,
    /// Depths of a range, ends included.
    pub points: usize,
    /// Relative resolution of the allowable depth.
    pub resolution: f64,
    /// `NAME=VALUE` items, except the swept parameters.
    pub set: Vec<String>,
    /// Rails per case (seeds from `irregularity.seed` on).
    pub seeds: usize,
    /// The percentile of each index over the seeds, 0 to 100.
    pub percentile: f64,
    /// Worker threads (`None`: all cores); sets the sections per search round.
    pub threads: Option<usize>,
    /// The criteria the depth must meet: `vehicle`, `structure` or both (comma-separated);
    /// both when empty.
    pub criteria: String,
    /// Every passage to its end (`--whole-passages`): a failing case's indices are then the
    /// whole passage's, as `slabtrack solve` gives them.
    pub whole_passages: bool,
    /// `--lead-in`: on a smooth rail the leading wheel starts this many metres before the
    /// settlement zone (never further back than the scenario's `vehicle.x0`); `scenario` or
    /// empty: where the scenario puts it.
    pub lead_in: String,
}

/// The lead-in of `--lead-in`, m: `None` for `scenario` (or nothing), else a number ≥ 0.
pub fn lead_in(text: &str) -> Result<Option<f64>, String> {
    let t = text.trim();
    if t.is_empty() || t == "scenario" {
        return Ok(None);
    }
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(Some(v)),
        _ => Err(format!(
            "--lead-in {text}: expected a distance in metres, at least 0, or `scenario`"
        )),
    }
}

/// Builds the plan from the arguments (nothing runs yet): the axes, the patterns, the limits
/// and every series' run length checked.
pub fn plan(args: &Request) -> Result<Plan, String> {
    scope::check_set(&args.set)?;
    let flags = case::Flags {
        set: &args.set,
        ..Default::default()
    };
    let base = case::scenario(args.scenario.as_ref(), None, &flags)?;
    scope::refuse_measured_settlement(&base, "the allowable map")?;
    let wavelengths = axes::list(
        "--wavelength",
        &args.wavelength,
        "settlement.wavelength",
        false,
    )?;
    let depths = axes::depths(&args.depth, args.points, axes::Spacing::Log)?;
    if depths[0] <= 0.0 {
        return Err(format!(
            "--depth {}: the depths must be positive (the search works on ln H)",
            args.depth
        ));
    }
    let speeds: Vec<Option<f64>> = match &args.speed {
        Some(text) => axes::list("--speed", text, "vehicle.speed", true)?
            .into_iter()
            .map(Some)
            .collect(),
        None => vec![None],
    };
    let mut patterns = Vec::new();
    for p in args
        .pattern
        .split(',')
        .map(str::trim)
        .filter(|p| !p.is_empty())
    {
        let p: Pattern = p.parse().map_err(|e| format!("--pattern {p}: {e}"))?;
        if !patterns.contains(&p) {
            patterns.push(p);
        }
    }
    if patterns.is_empty() {
        return Err("--pattern: no pattern given".into());
    }
    let resolution = axes::resolution(args.resolution)?;
    let lead_in = lead_in(&args.lead_in)?;
    if !(1..=MAX_SEEDS).contains(&args.seeds) {
        return Err(format!(
            "--seeds {}: must be in [1, {MAX_SEEDS}]",
            args.seeds
        ));
    }
    if !(0.0..=100.0).contains(&args.percentile) {
        return Err(format!(
            "--percentile {}: must be in [0, 100]",
            args.percentile
        ));
    }
    let irr = &base.irregularity;
    if args.seeds > 1
        && matches!(
            irr.spectrum,
            slabtrack::Spectrum::None | slabtrack::Spectrum::Measured
        )
    {
        return Err(format!(
            "--seeds {}: irregularity.spectrum = {} has no seed; sample a spectrum, e.g. \
             --set irregularity.spectrum=cn-hsr",
            args.seeds, irr.spectrum
        ));
    }
    let first_seed = irr.seed;
    let seeds: Vec<usize> = (0..args.seeds).map(|i| first_seed + i).collect();
    if let Some(&last) = seeds.last() {
        let spec = &slabtrack::Scenario::specs()
            [slabtrack::Scenario::index_of("irregularity.seed").expect("known")];
        if last as f64 > spec.max {
            return Err(format!(
                "--seeds {}: irregularity.seed = {first_seed} plus {} seeds passes its largest \
                 value {}",
                args.seeds,
                args.seeds - 1,
                spec.max
            ));
        }
    }
    let threads = match args.threads {
        Some(0) => return Err("--threads 0: at least one thread".into()),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let mut series = Vec::new();
    for &v in &speeds {
        for &l in &wavelengths {
            let flags = case::Flags {
                wavelength: Some(l),
                depth: None,
                speed_kmh: v,
                set: &args.set,
                ..Default::default()
            };
            let s = case::build(args.scenario.as_ref(), None, &flags)?;
            s.check_run_length().map_err(|e| flags.name(&e))?;
            for &pattern in &patterns {
                series.push(Series {
                    wavelength: l,
                    speed_kmh: v,
                    speed_run_kmh: v.unwrap_or(base.vehicle.speed * 3.6),
                    pattern,
                });
            }
        }
    }
    Ok(Plan {
        file: args.scenario.clone(),
        set: args.set.clone(),
        series,
        depths,
        resolution,
        threads,
        limits: Limits {
            criteria: if args.criteria.is_empty() {
                Criteria::default()
            } else {
                Criteria::parse(&args.criteria)?
            },
            ..Limits::from(&base.assessment)
        },
        seeds,
        percentile: args.percentile,
        whole_passages: args.whole_passages,
        lead_in,
    })
}

/// What the cases need to run: the plan and the stop request.
pub struct Runner<'a> {
    /// The plan (scenario file, `--set` items, seeds, percentile, limits).
    pub plan: &'a Plan,
    /// Asked between rows; a reason ends the passage in hand with it as its error.
    pub stop: &'a Stop<'a>,
}

impl Runner<'_> {
    /// The case on each of the seeds' rails, each index at the percentile over them (one seed:
    /// that passage's indices). With one seed a failing passage ends where an index has
    /// broken its limit ([`Outcome::cut_short`]) unless the plan asks for whole passages; over
    /// several seeds the percentile needs every passage whole.
    pub fn run(&self, series: &Series, depth: f64) -> Result<Outcome, String> {
        let cut =
            (self.plan.seeds.len() == 1 && !self.plan.whole_passages).then_some(&self.plan.limits);
        self.run_with(series, depth, cut)
    }

    /// [`Runner::run`] with every passage run to its end.
    pub fn run_whole(&self, series: &Series, depth: f64) -> Result<Outcome, String> {
        self.run_with(series, depth, None)
    }

    fn run_with(
        &self,
        series: &Series,
        depth: f64,
        cut: Option<&Limits>,
    ) -> Result<Outcome, String> {
        let start = Instant::now();
        let mut runs = Vec::with_capacity(self.plan.seeds.len());
        let mut steps = 0;
        let mut cut_short = false;
        let mut zone_bore = true;
        for &seed in &self.plan.seeds {
            let p = self.passage(series, depth, seed, cut)?;
            runs.push(p.values);
            steps += p.summary.steps;
            cut_short |= p.broke;
            zone_bore &= p.zone_bore;
        }
        let values = if runs.len() == 1 {
            runs.pop().expect("one run")
        } else {
            Values::percentile(&runs, self.plan.percentile)
        };
        let verdict = values.assess(&self.plan.limits);
        Ok(Outcome {
            values,
            verdict,
            steps,
            wall_s: start.elapsed().as_secs_f64(),
            cut_short,
            zone_bore,
        })
    }

    /// One passage on the rail of `seed`, its indices from its rows exactly as `slabtrack
    /// solve` computes them; with `cut` it ends where an index has broken its limit there
    /// ([`case::Assessed::broke`]).
    pub fn passage(
        &self,
        series: &Series,
        depth: f64,
        seed: usize,
        cut: Option<&Limits>,
    ) -> Result<case::Assessed, String> {
        if let Some(reason) = (self.stop)() {
            return Err(reason);
        }
        let flags = case::Flags {
            wavelength: Some(series.wavelength),
            depth: Some(depth),
            speed_kmh: series.speed_kmh,
            set: &self.plan.set,
            ..Default::default()
        };
        let mut s = case::scenario(self.plan.file.as_ref(), Some(series.pattern), &flags)?;
        s.irregularity.seed = seed;
        if let Some(lead_in) = self.plan.lead_in {
            case::shorten_lead_in(&mut s, lead_in);
        }
        case::assessed_passage(&s, self.stop, cut)
    }
}

/// The grid bracket of one series: (deepest passing depth below the first failing one, the
/// first failing depth), whether no depth above the first failure passes again, and the first
/// that does. Failed runs are left out.
pub fn grid_bracket(
    depths: &[f64],
    fails: &[Option<bool>],
) -> ((Option<f64>, Option<f64>), bool, Option<f64>) {
    let ok: Vec<(f64, bool)> = depths
        .iter()
        .zip(fails)
        .filter_map(|(&d, f)| f.map(|f| (d, f)))
        .collect();
    let Some(first) = ok.iter().position(|&(_, f)| f) else {
        return ((ok.last().map(|p| p.0), None), true, None);
    };
    let again = ok[first..].iter().find(|&&(_, f)| !f).map(|p| p.0);
    let lo = first.checked_sub(1).map(|i| ok[i].0);
    ((lo, Some(ok[first].0)), again.is_none(), again)
}

/// One task of a map: a case to run ([`Runner::task`]). Tasks are plain values, so that a
/// scheduler may send them elsewhere (a cluster's worker) and run them in any order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Task {
    /// Index into the series.
    pub series: usize,
    /// Depth H, m.
    pub depth: f64,
    /// A grid case (else a search case).
    pub grid: bool,
    /// Every passage to its end: the failing end of a bracket run again for its governing
    /// index ([`Runner::run_whole`]).
    pub whole: bool,
    /// The contact-pattern series of the same wavelength and speed, for a partial-contact grid
    /// case: where its zone bore on the settled surface throughout ([`Outcome::zone_bore`]) the
    /// passage is the contact pattern's too, whose case then takes this outcome instead of
    /// running ([`Study`]). Runs the same passage either way.
    pub twin: Option<usize>,
}

impl Runner<'_> {
    /// The passage(s) of one task.
    pub fn task(&self, t: &Task) -> Result<Outcome, String> {
        let series = &self.plan.series[t.series];
        if t.whole {
            self.run_whole(series, t.depth)
        } else {
            self.run(series, t.depth)
        }
    }
}

/// One search of a map: the entry it locates, its k-section and the cases it ran.
#[derive(Clone, Debug)]
struct Chain {
    entry: usize,
    section: Section,
    found: Vec<Case>,
}

/// Where a map stands.
#[derive(Clone, Debug)]
enum Stage {
    /// The grid cases are pending (a contact-pattern series with a partial-contact twin waits
    /// for its twin's cases: [`Task::twin`]).
    Grid,
    /// The contact-pattern grid cases whose partial-contact twin's zone did not bear
    /// throughout.
    GridTwins,
    /// The rounds of the searches; `owners[i]` is the chain of the batch's task `i`.
    Search { owners: Vec<usize> },
    /// The failing ends of the brackets cut short, run again whole (indices into `cases`).
    Whole(Vec<usize>),
    /// Nothing left to run.
    Done,
}

/// A map as a plan the caller feeds: [`Study::pending`] gives the tasks to run next (the grid,
/// then the searches' rounds, all searches at once, then the cases run again whole), and
/// [`Study::feed`] takes their outcomes in the order of the batch, until nothing is pending;
/// [`Study::map`] then gives the map. The tasks of a batch are independent, so any scheduler
/// — [`Scheduler::map`] here ([`grid`], [`search()`]), a cluster elsewhere — runs the same map.
#[derive(Clone, Debug)]
pub struct Study {
    stage: Stage,
    batch: Vec<Task>,
    cases: Vec<Case>,
    entries: Vec<Entry>,
    chains: Vec<Chain>,
    sections: usize,
    /// The search cases the rounds need at most, for the progress.
    search_total: usize,
    search_done: usize,
    start: Instant,
}

/// The contact-pattern series of the same wavelength and speed as each partial-contact series
/// (`None` for every other series and where there is none).
fn twins(series: &[Series]) -> Vec<Option<usize>> {
    series
        .iter()
        .map(|a| {
            (a.pattern == Pattern::Partial)
                .then(|| {
                    series.iter().position(|b| {
                        b.pattern == Pattern::Contact
                            && b.wavelength == a.wavelength
                            && b.speed_kmh == a.speed_kmh
                    })
                })
                .flatten()
        })
        .collect()
}

impl Study {
    /// The map of `plan`: its grid cases pending, those of a contact-pattern series with a
    /// partial-contact twin left to the twin's outcomes ([`Task::twin`]).
    pub fn new(plan: &Plan) -> Study {
        let twins = twins(&plan.series);
        let batch = (0..plan.series.len())
            .filter(|&s| !twins.contains(&Some(s)))
            .flat_map(|s| {
                let twin = twins[s];
                plan.depths.iter().map(move |&depth| Task {
                    series: s,
                    depth,
                    grid: true,
                    whole: false,
                    twin,
                })
            })
            .collect();
        Study {
            stage: Stage::Grid,
            batch,
            cases: Vec::new(),
            entries: Vec::new(),
            chains: Vec::new(),
            sections: 1,
            search_total: 0,
            search_done: 0,
            start: Instant::now(),
        }
    }

    /// The tasks to run next; `None` once the map is complete.
    pub fn pending(&self) -> Option<&[Task]> {
        (!matches!(self.stage, Stage::Done)).then_some(&self.batch[..])
    }

    /// Whether the grid is still pending.
    pub fn in_grid(&self) -> bool {
        matches!(self.stage, Stage::Grid | Stage::GridTwins)
    }

    /// The share of the searches' cases run so far.
    pub fn search_progress(&self) -> f64 {
        self.search_done as f64 / self.search_total.max(1) as f64
    }

    /// Takes the outcomes of the tasks of [`Study::pending`], in their order.
    pub fn feed(&mut self, plan: &Plan, outcomes: Vec<Result<Outcome, String>>) {
        assert_eq!(
            outcomes.len(),
            self.batch.len(),
            "Study::feed: one outcome per task"
        );
        match std::mem::replace(&mut self.stage, Stage::Done) {
            Stage::Done => panic!("Study::feed: the map is complete"),
            Stage::Grid => {
                let mut twins = Vec::new();
                for (t, run) in self.batch.iter().zip(outcomes) {
                    if let Some(twin) = t.twin {
                        match &run {
                            Ok(o) if o.zone_bore => self.cases.push(Case {
                                series: twin,
                                depth: t.depth,
                                grid: true,
                                run: Ok(Outcome {
                                    wall_s: 0.0,
                                    ..o.clone()
                                }),
                                from: Some(t.series),
                            }),
                            _ => twins.push(Task {
                                series: twin,
                                twin: None,
                                ..*t
                            }),
                        }
                    }
                    self.cases.push(Case::own(t, run));
                }
                if twins.is_empty() {
                    self.after_grid(plan);
                } else {
                    self.batch = twins;
                    self.stage = Stage::GridTwins;
                }
            }
            Stage::GridTwins => {
                for (t, run) in self.batch.iter().zip(outcomes) {
                    self.cases.push(Case::own(t, run));
                }
                self.after_grid(plan);
            }
            Stage::Search { owners } => {
                self.search_done += outcomes.len();
                let mut answers: Vec<Vec<Option<bool>>> = vec![Vec::new(); self.chains.len()];
                for ((t, run), &c) in self.batch.iter().zip(outcomes).zip(&owners) {
                    let case = Case::own(t, run);
                    answers[c].push(case.fails());
                    self.chains[c].found.push(case);
                }
                for (chain, a) in self.chains.iter_mut().zip(answers) {
                    if !a.is_empty() {
                        chain.section.feed(&a);
                    }
                }
                self.next_round();
            }
            Stage::Whole(at) => {
                for (k, run) in at.into_iter().zip(outcomes) {
                    self.cases[k].run = run;
                    self.cases[k].from = None;
                }
                self.batch.clear();
            }
        }
    }

    /// Every grid case in: the grid's cases in the order of the series and the depths, the
    /// entries bracketed and the searches' first round pending.
    fn after_grid(&mut self, plan: &Plan) {
        let at = |d: f64| plan.depths.iter().position(|&g| g == d);
        self.cases.sort_by_key(|c| (c.series, at(c.depth)));
        self.entries = entries(plan, &self.cases);
        let bracketed: Vec<usize> = (0..self.entries.len())
            .filter(|&i| self.entries[i].status == Status::Found)
            .collect();
        self.sections = scope::sections(plan.threads, bracketed.len());
        let k = self.sections;
        self.chains = bracketed
            .into_iter()
            .filter_map(|entry| match self.entries[entry].grid_bracket {
                (Some(lo), Some(hi)) => Some(Chain {
                    entry,
                    section: Section::new(lo, hi, plan.resolution, k),
                    found: Vec::new(),
                }),
                _ => None,
            })
            .collect();
        self.search_total =
            search::cases_needed(self.chains.iter().map(|c| &c.section), plan.resolution, k);
        self.next_round();
    }

    /// The next round of every search still running, or, once all have ended, the cases to
    /// run again whole.
    fn next_round(&mut self) {
        let mut owners = Vec::new();
        self.batch.clear();
        for (c, chain) in self.chains.iter().enumerate() {
            let series = self.entries[chain.entry].series;
            for &depth in chain.section.pending().unwrap_or(&[]) {
                self.batch.push(Task {
                    series,
                    depth,
                    grid: false,
                    whole: false,
                    twin: None,
                });
                owners.push(c);
            }
        }
        if !self.batch.is_empty() {
            self.stage = Stage::Search { owners };
            return;
        }
        for chain in std::mem::take(&mut self.chains) {
            let located = chain.section.located();
            let e = &mut self.entries[chain.entry];
            if located.status == SearchStatus::Failed {
                e.status = Status::Failed;
            }
            e.located = Some(located);
            self.cases.extend(chain.found);
        }
        // The failing end of each bracket names the governing index, the one furthest beyond
        // its limit over the whole passage: a case cut short there runs again to its end.
        let cases = &self.cases;
        let whole: Vec<usize> = self
            .entries
            .iter()
            .filter(|e| matches!(e.status, Status::Found | Status::BelowGrid))
            .filter_map(|e| {
                let hi = e.bracket().1?;
                cases
                    .iter()
                    .position(|c| c.series == e.series && c.depth == hi)
                    .filter(|&k| cases[k].run.as_ref().is_ok_and(|o| o.cut_short))
            })
            .collect();
        self.batch = whole
            .iter()
            .map(|&k| Task {
                series: cases[k].series,
                depth: cases[k].depth,
                grid: cases[k].grid,
                whole: true,
                twin: None,
            })
            .collect();
        self.stage = if whole.is_empty() {
            Stage::Done
        } else {
            Stage::Whole(whole)
        };
    }

    /// The map, once nothing is pending.
    pub fn map(self, plan: &Plan) -> Map {
        assert!(
            matches!(self.stage, Stage::Done),
            "Study::map: tasks are pending"
        );
        Map {
            series: plan.series.clone(),
            depths: plan.depths.clone(),
            cases: self.cases,
            entries: self.entries,
            limits: plan.limits.clone(),
            resolution: plan.resolution,
            sections: self.sections,
            threads: plan.threads,
            seeds: plan.seeds.clone(),
            percentile: plan.percentile,
            lead_in: plan.lead_in,
            wall_s: self.start.elapsed().as_secs_f64(),
        }
    }
}

/// The entry of every series from its grid cases (the searches not yet run).
pub fn entries(plan: &Plan, cases: &[Case]) -> Vec<Entry> {
    (0..plan.series.len())
        .map(|si| {
            let grid: Vec<&Case> = cases.iter().filter(|c| c.series == si).collect();
            let depths: Vec<f64> = grid.iter().map(|c| c.depth).collect();
            let fails: Vec<Option<bool>> = grid.iter().map(|c| c.fails()).collect();
            let (bracket, grid_monotone, passes_again_from) = grid_bracket(&depths, &fails);
            let status = match bracket {
                _ if fails.iter().all(Option::is_none) => Status::Unknown,
                (Some(_), Some(_)) => Status::Found,
                (None, Some(_)) => Status::BelowGrid,
                (_, None) => Status::AboveGrid,
            };
            Entry {
                series: si,
                status,
                grid_bracket: bracket,
                grid_monotone,
                passes_again_from,
                located: None,
            }
        })
        .collect()
}

/// The map after its grid stage ([`grid`]), the searches to come.
pub struct Grid {
    study: Study,
}

/// Runs the grid cases of the runner's plan on `scheduler`; `progress` is told the share done.
pub fn grid(
    runner: &Runner<'_>,
    scheduler: &impl Scheduler,
    progress: &(dyn Fn(f64) + Sync),
) -> Grid {
    let mut study = Study::new(runner.plan);
    let done = AtomicUsize::new(0);
    let mut total = 0;
    while study.in_grid() {
        let jobs = study.pending().unwrap_or(&[]).to_vec();
        total += jobs.len();
        let outcomes = scheduler.map(&jobs, &|t| {
            let run = runner.task(t);
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(n as f64 / total.max(1) as f64);
            run
        });
        study.feed(runner.plan, outcomes);
    }
    Grid { study }
}

/// Brackets the allowable depth of every series on the grid, then locates each bracketed one
/// by the k-section search (the searches' rounds together, the k depths of a round too), on
/// `scheduler`; `progress` is told the share of the searches done.
pub fn search(
    runner: &Runner<'_>,
    grid: Grid,
    scheduler: &impl Scheduler,
    progress: &(dyn Fn(f64) + Sync),
) -> Map {
    let Grid { mut study } = grid;
    while let Some(tasks) = study.pending() {
        let tasks = tasks.to_vec();
        let outcomes = scheduler.map(&tasks, &|t| runner.task(t));
        study.feed(runner.plan, outcomes);
        progress(study.search_progress().min(1.0));
    }
    study.map(runner.plan)
}

/// The columns of the allowable map's `cases.csv` (`slabtrack allowable --columns`).
pub const CASE_COLUMNS: [&str; 26] = [
    "wavelength_m",
    "speed_kmh",
    "pattern",
    "kind",
    "depth_m",
    "error",
    "pass",
    "governing",
    "exceeded",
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
    "subgrade_stress_probe_max_Pa",
    "rail_displacement_max_m",
    "slab_displacement_max_m",
    "base_displacement_max_m",
    "steps",
    "wall_s",
    "passage_pattern",
];

/// The columns of `allowable.csv`.
pub const ENTRY_COLUMNS: [&str; 12] = [
    "wavelength_m",
    "speed_kmh",
    "pattern",
    "status",
    "depth_mm",
    "bracket_lo_mm",
    "bracket_hi_mm",
    "governing",
    "grid_monotone",
    "passes_again_from_mm",
    "evaluations",
    "failed_cases",
];

#[cfg(test)]
mod tests {
    use super::*;

    /// The grid bracket is the first crossing from passing to failing; failed runs are left out;
    /// a depth passing again above it is reported.
    #[test]
    fn grid_brackets() {
        let d = [1.0, 2.0, 3.0, 4.0, 5.0];
        let f = |v: [Option<bool>; 5]| grid_bracket(&d, &v);
        let (p, n) = (Some(false), Some(true));
        assert_eq!(f([p, p, n, n, n]), ((Some(2.0), Some(3.0)), true, None));
        assert_eq!(
            f([p, None, n, p, n]),
            ((Some(1.0), Some(3.0)), false, Some(4.0))
        );
        assert_eq!(f([n, n, n, n, n]), ((None, Some(1.0)), true, None));
        assert_eq!(f([p, p, p, None, p]), ((Some(5.0), None), true, None));
        assert_eq!(f([None; 5]), ((None, None), true, None));
    }
}
