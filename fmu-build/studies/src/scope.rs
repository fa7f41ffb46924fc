//! The settlement scope map over wavelength, depth and speed.
//!
//! A case's *scope* follows from the contact state of the partial-contact pattern during the
//! passage (docs/model.md): *contact* when the whole zone is in contact at every step including the
//! static start (smallest zone contact ratio = 1), *gapped* when the central half of the zone is
//! never touched (touched share = 0), *partial* otherwise. Along the depth H at a fixed wavelength
//! and speed the scopes come in the order contact, partial, gapped, so each of the two boundaries
//! is where a yes/no predicate on the scope ([`Boundary::beyond`]) turns from no to yes: it is
//! first bracketed by two grid depths ([`bracket`]), then located by the k-section search of
//! [`crate::search`].
//!
//! Every grid case (L, H, v) runs the partial-contact pattern and is classified by its scope; it
//! also runs the conventional contact pattern, and in the gapped scope the gapped one, for the
//! overestimate ratios F_contact / F_partial, a_contact / a_partial (and against the gapped
//! pattern in the gapped scope). A case whose scenario is refused or whose run fails is reported
//! with its message and left out of the brackets. A sensitivity study runs the same search for
//! variants of the scenario, one parameter scaled by a factor at a time.
//!
//! The study runs in two stages on any [`Scheduler`]: [`grid`] runs the grid cases, [`search()`]
//! brackets and locates both boundaries of every series. Every case's scenario is the one
//! `slabtrack solve --pattern P --wavelength L --depth H --speed V --set …` builds
//! ([`crate::case`]).

use std::fmt;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use slabtrack::{Pattern, Scenario};

use crate::axes;
use crate::case::{self, Flags, Stop};
use crate::indices::Values;
use crate::schedule::Scheduler;
use crate::search::{self, Located, SearchStatus};

/// The contact scope of one case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// The whole zone in contact at every step, the static start included.
    Contact,
    /// Neither contact nor gapped.
    Partial,
    /// The central half of the zone never touched.
    Gapped,
}

impl Scope {
    /// The scope from the smallest zone contact ratio over the run (static start included) and
    /// the share of the zone's central half that was touched at some step.
    pub fn classify(contact_ratio_min: f64, centre_touched: f64) -> Scope {
        if contact_ratio_min >= 1.0 {
            Scope::Contact
        } else if centre_touched <= 0.0 {
            Scope::Gapped
        } else {
            Scope::Partial
        }
    }

    /// The lower-case name used in the output files.
    pub fn as_str(self) -> &'static str {
        match self {
            Scope::Contact => "contact",
            Scope::Partial => "partial",
            Scope::Gapped => "gapped",
        }
    }
}

impl fmt::Display for Scope {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One of the two boundaries between scopes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Boundary {
    /// Between the contact and the partial scope.
    ContactPartial,
    /// Between the partial and the gapped scope.
    PartialGapped,
}

impl Boundary {
    /// Both boundaries, shallow one first.
    pub const BOTH: [Boundary; 2] = [Boundary::ContactPartial, Boundary::PartialGapped];

    /// Whether a case of scope `s` lies on the deep side of this boundary.
    pub fn beyond(self, s: Scope) -> bool {
        match self {
            Boundary::ContactPartial => s != Scope::Contact,
            Boundary::PartialGapped => s == Scope::Gapped,
        }
    }

    /// The name used in the output files.
    pub fn as_str(self) -> &'static str {
        match self {
            Boundary::ContactPartial => "contact|partial",
            Boundary::PartialGapped => "partial|gapped",
        }
    }
}

/// Where a boundary lies relative to the depth grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bracket {
    /// Between two successive successful grid depths, `lo` on the near side.
    Between {
        /// Deepest grid depth on the shallow side, m.
        lo: f64,
        /// Shallowest grid depth on the deep side, m.
        hi: f64,
    },
    /// Every successful grid depth is beyond the boundary: it is below `lowest`.
    BelowGrid {
        /// The shallowest successful depth, m.
        lowest: f64,
    },
    /// No successful grid depth is beyond the boundary: it is above `highest`.
    AboveGrid {
        /// The deepest successful depth, m.
        highest: f64,
    },
    /// No grid case succeeded.
    Unknown,
}

/// The bracket of boundary `b` on a grid (`depths` ascending, `scopes[i]` `None` where the run
/// failed), and whether the grid's scopes were monotone for this boundary (once beyond, always
/// beyond).
///
/// The contact|partial boundary is bracketed below the first case beyond it; the partial|gapped
/// boundary above the last case short of it, so that an isolated gapped case inside the partial
/// scope (a closure missed between two impacts) does not end the partial scope early.
pub fn bracket(depths: &[f64], scopes: &[Option<Scope>], b: Boundary) -> (Bracket, bool) {
    assert_eq!(depths.len(), scopes.len(), "bracket: one scope per depth");
    assert!(
        depths.windows(2).all(|w| w[0] < w[1]),
        "bracket: depths must be strictly ascending"
    );
    let ok: Vec<(f64, bool)> = depths
        .iter()
        .zip(scopes)
        .filter_map(|(&d, s)| s.map(|s| (d, b.beyond(s))))
        .collect();
    if ok.is_empty() {
        return (Bracket::Unknown, true);
    }
    let monotone = ok.windows(2).all(|w| w[1].1 || !w[0].1);
    let at = match b {
        // First index beyond.
        Boundary::ContactPartial => ok.iter().position(|&(_, x)| x),
        // One past the last index short of the boundary.
        Boundary::PartialGapped => match ok.iter().rposition(|&(_, x)| !x) {
            Some(i) if i + 1 < ok.len() => Some(i + 1),
            Some(_) => None,
            None => Some(0),
        },
    };
    let bracket = match at {
        None => Bracket::AboveGrid {
            highest: ok[ok.len() - 1].0,
        },
        Some(0) => Bracket::BelowGrid { lowest: ok[0].0 },
        Some(i) => Bracket::Between {
            lo: ok[i - 1].0,
            hi: ok[i].0,
        },
    };
    (bracket, monotone)
}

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
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PatternRun {
    /// Largest wheel–rail force, N.
    pub wheel_force_max: f64,
    /// Largest carbody acceleration magnitude, m/s².
    pub carbody_acc_max: f64,
    /// Smallest zone contact ratio over the run, the static start included.
    pub contact_ratio_min: f64,
    /// Share of the zone's central half touched at some step.
    pub centre_touched: f64,
    /// Most contact iterations in one time step.
    pub iterations_max: Option<u32>,
    /// Contact iterations of the static equilibrium.
    pub static_iterations: Option<u32>,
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

impl BoundaryResult {
    /// The located depth √(lo·hi), m, when the search found it.
    pub fn depth(&self) -> Option<f64> {
        match &self.located {
            Some(l) if l.status == SearchStatus::Found => Some(l.depth()),
            _ => None,
        }
    }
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

/// What the cases need to build and run their scenarios: the scenario file and the stop
/// request.
pub struct Runner<'a> {
    /// The scenario file; the default case when `None`.
    pub file: Option<&'a PathBuf>,
    /// Asked between rows; a reason ends the passage in hand with it as its error.
    pub stop: &'a Stop<'a>,
}

impl Runner<'_> {
    /// The scenario of a case: `slabtrack solve`'s own building, so that a case reproduces with
    /// `slabtrack solve --pattern P --wavelength L --depth H --speed V --set …`.
    pub fn scenario(
        &self,
        series: &Series,
        depth: Option<f64>,
        pattern: Option<Pattern>,
    ) -> Result<Scenario, String> {
        let flags = Flags {
            wavelength: Some(series.wavelength),
            depth,
            speed_kmh: series.speed_kmh,
            set: &series.set,
            ..Default::default()
        };
        case::scenario(self.file, pattern, &flags)
    }

    /// One passage of a case.
    pub fn run(&self, series: &Series, depth: f64, pattern: Pattern) -> Result<PatternRun, String> {
        let start = Instant::now();
        if let Some(reason) = (self.stop)() {
            return Err(reason);
        }
        let s = self.scenario(series, Some(depth), Some(pattern))?;
        let case::Assessed {
            summary: m,
            values: indices,
            ..
        } = case::assessed_passage(&s, self.stop, None)?;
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

    /// A grid case: the partial pattern, then (with `overestimate`) the contact one and, in
    /// the gapped scope, the gapped one.
    pub fn grid_case(&self, si: usize, series: &Series, depth: f64, overestimate: bool) -> Case {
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

/// Parameters the sweep sets itself, refused in `set`.
pub const SWEPT: [&str; 5] = [
    "settlement.wavelength",
    "settlement.depth",
    "settlement.start",
    "settlement.pattern",
    "vehicle.speed",
];

/// What a scope study is asked for, as the command line writes it (the messages name the
/// options: `--wavelength`, `--depth`, …).
#[derive(Clone, Debug, Default)]
pub struct Request {
    /// Scenario file (TOML); the default case when absent.
    pub scenario: Option<PathBuf>,
    /// Wavelengths L, m, comma-separated.
    pub wavelength: String,
    /// Depths H, m: a range LO..HI (with `points`) or a comma-separated list.
    pub depth: String,
    /// Depths of a range, ends included.
    pub points: usize,
    /// Space the depths of a range evenly instead of logarithmically.
    pub linear: bool,
    /// Speeds, km/h, comma-separated; the scenario's speed when absent.
    pub speed: Option<String>,
    /// Relative depth resolution of the boundaries.
    pub resolution: f64,
    /// `NAME=VALUE` items, except the swept parameters.
    pub set: Vec<String>,
    /// Worker threads (`None`: all cores); sets the sections per search round.
    pub threads: Option<usize>,
    /// Skip the contact (and gapped) runs.
    pub no_overestimate: bool,
    /// Sensitivity study: scale each `vary` parameter by each of `factors`.
    pub sensitivity: bool,
    /// Parameters of the sensitivity study (`NAME` or `NAME=F1/F2/…`), comma-separated.
    pub vary: String,
    /// Factors of the sensitivity study, comma-separated.
    pub factors: String,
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
    /// Whether this is a sensitivity study.
    pub sensitivity: bool,
}

/// Refuses `--set` items that name a swept parameter.
pub fn check_set(set: &[String]) -> Result<(), String> {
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

/// A sweep over the cosine trough's wavelength and depth has nothing to sweep on a measured
/// settlement profile: refused by name (`what` is the sweep).
pub fn refuse_measured_settlement(s: &Scenario, what: &str) -> Result<(), String> {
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

/// Builds the plan of a request (nothing runs yet): the axes, the variants and every series'
/// run length checked; also the base scenario.
pub fn plan(args: &Request) -> Result<(Plan, Scenario), String> {
    check_set(&args.set)?;
    let flags = case::Flags {
        set: &args.set,
        ..Default::default()
    };
    let base = case::scenario(args.scenario.as_ref(), None, &flags)?;
    refuse_measured_settlement(&base, "the scope map")?;
    let wavelengths = axes::list(
        "--wavelength",
        &args.wavelength,
        "settlement.wavelength",
        false,
    )?;
    let spacing = if args.linear {
        axes::Spacing::Linear
    } else {
        axes::Spacing::Log
    };
    let depths = axes::depths(&args.depth, args.points, spacing)?;
    let speeds: Vec<Option<f64>> = match &args.speed {
        Some(text) => axes::list("--speed", text, "vehicle.speed", true)?
            .into_iter()
            .map(Some)
            .collect(),
        None => vec![None],
    };
    let resolution = axes::resolution(args.resolution)?;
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
                    axes::list("--vary vehicle.speed", &format!("{v}"), name, true)?;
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
        let flags = case::Flags {
            wavelength: Some(sr.wavelength),
            depth: None,
            speed_kmh: sr.speed_kmh,
            set: &sr.set,
            ..Default::default()
        };
        let s = case::build(args.scenario.as_ref(), None, &flags)?;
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
            sensitivity: args.sensitivity,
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

/// One task of a sweep: a case to run ([`Runner::task`]). Tasks are plain values, so that a
/// scheduler may send them elsewhere (a cluster's worker) and run them in any order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Task {
    /// Index into the series.
    pub series: usize,
    /// Depth H, m.
    pub depth: f64,
    /// A grid case (all patterns) or a search case (the partial pattern).
    pub kind: Kind,
}

impl Runner<'_> {
    /// The passages of one task of `plan`.
    pub fn task(&self, plan: &Plan, t: &Task) -> Case {
        let series = &plan.series[t.series];
        match t.kind {
            Kind::Grid => self.grid_case(t.series, series, t.depth, plan.overestimate),
            Kind::Search(_) => Case {
                series: t.series,
                depth: t.depth,
                kind: t.kind,
                partial: self.run(series, t.depth, Pattern::Partial),
                contact: None,
                gapped: None,
            },
        }
    }
}

/// One search of a sweep: the boundary it locates, its k-section and the cases it ran.
#[derive(Clone, Debug)]
struct Chain {
    boundary: usize,
    section: search::Section,
    found: Vec<Case>,
}

/// A sweep as a plan the caller feeds: [`Study::pending`] gives the tasks to run next (the
/// grid, then the searches' rounds, all searches at once), and [`Study::feed`] takes their
/// cases in the order of the batch, until nothing is pending; [`Study::sweep`] then gives the
/// sweep. The tasks of a batch are independent, so any scheduler — [`Scheduler::map`] here
/// ([`grid`], [`search()`]), a cluster elsewhere — runs the same sweep.
#[derive(Clone, Debug)]
pub struct Study {
    /// The searches' rounds are pending (else the grid, or nothing once `batch` is empty).
    searching: bool,
    batch: Vec<Task>,
    /// The chain of each task of the batch, in the search stage.
    owners: Vec<usize>,
    cases: Vec<Case>,
    boundaries: Vec<BoundaryResult>,
    chains: Vec<Chain>,
    sections: usize,
    /// The search cases the rounds need at most, for the progress.
    search_total: usize,
    search_done: usize,
    start: Instant,
}

impl Study {
    /// The sweep of `plan`: its grid cases pending.
    pub fn new(plan: &Plan) -> Study {
        let batch = (0..plan.series.len())
            .flat_map(|s| {
                plan.depths.iter().map(move |&depth| Task {
                    series: s,
                    depth,
                    kind: Kind::Grid,
                })
            })
            .collect();
        Study {
            searching: false,
            batch,
            owners: Vec::new(),
            cases: Vec::new(),
            boundaries: Vec::new(),
            chains: Vec::new(),
            sections: 1,
            search_total: 0,
            search_done: 0,
            start: Instant::now(),
        }
    }

    /// The tasks to run next; `None` once the sweep is complete.
    pub fn pending(&self) -> Option<&[Task]> {
        (!self.batch.is_empty()).then_some(&self.batch[..])
    }

    /// The share of the searches' cases run so far.
    pub fn search_progress(&self) -> f64 {
        self.search_done as f64 / self.search_total.max(1) as f64
    }

    /// Takes the cases of the tasks of [`Study::pending`], in their order.
    pub fn feed(&mut self, plan: &Plan, cases: Vec<Case>) {
        assert_eq!(
            cases.len(),
            self.batch.len(),
            "Study::feed: one case per task"
        );
        assert!(!self.batch.is_empty(), "Study::feed: the sweep is complete");
        if !self.searching {
            self.cases = cases;
            self.boundaries = brackets(plan, &self.cases);
            let bracketed: Vec<usize> = (0..self.boundaries.len())
                .filter(|&i| matches!(self.boundaries[i].bracket, Bracket::Between { .. }))
                .collect();
            self.sections = sections(plan.threads, bracketed.len());
            let k = self.sections;
            self.chains = bracketed
                .into_iter()
                .filter_map(|boundary| match self.boundaries[boundary].bracket {
                    Bracket::Between { lo, hi } => Some(Chain {
                        boundary,
                        section: search::Section::new(lo, hi, plan.resolution, k),
                        found: Vec::new(),
                    }),
                    _ => None,
                })
                .collect();
            self.search_total =
                search::cases_needed(self.chains.iter().map(|c| &c.section), plan.resolution, k);
            self.searching = true;
        } else {
            self.search_done += cases.len();
            let mut answers: Vec<Vec<Option<bool>>> = vec![Vec::new(); self.chains.len()];
            for (case, &c) in cases.into_iter().zip(&self.owners) {
                let b = self.boundaries[self.chains[c].boundary].boundary;
                answers[c].push(case.scope().map(|s| b.beyond(s)));
                self.chains[c].found.push(case);
            }
            for (chain, a) in self.chains.iter_mut().zip(answers) {
                if !a.is_empty() {
                    chain.section.feed(&a);
                }
            }
        }
        self.next_round();
    }

    /// The next round of every search still running; once all have ended, their results.
    fn next_round(&mut self) {
        self.batch.clear();
        self.owners.clear();
        for (c, chain) in self.chains.iter().enumerate() {
            let b = &self.boundaries[chain.boundary];
            for &depth in chain.section.pending().unwrap_or(&[]) {
                self.batch.push(Task {
                    series: b.series,
                    depth,
                    kind: Kind::Search(b.boundary),
                });
                self.owners.push(c);
            }
        }
        if self.batch.is_empty() {
            for chain in std::mem::take(&mut self.chains) {
                self.boundaries[chain.boundary].located = Some(chain.section.located());
                self.cases.extend(chain.found);
            }
        }
    }

    /// The sweep, once nothing is pending.
    pub fn sweep(self, plan: &Plan) -> Sweep {
        assert!(
            self.searching && self.batch.is_empty(),
            "Study::sweep: tasks are pending"
        );
        Sweep {
            series: plan.series.clone(),
            depths: plan.depths.clone(),
            cases: self.cases,
            boundaries: self.boundaries,
            resolution: plan.resolution,
            sections: self.sections,
            threads: plan.threads,
            wall_s: self.start.elapsed().as_secs_f64(),
        }
    }
}

/// The sweep after its grid stage ([`grid`]), the searches to come.
pub struct Grid {
    study: Study,
}

/// Runs the grid cases of `plan` on `scheduler`; `progress` is told the share done.
pub fn grid(
    plan: &Plan,
    runner: &Runner<'_>,
    scheduler: &impl Scheduler,
    progress: &(dyn Fn(f64) + Sync),
) -> Grid {
    let mut study = Study::new(plan);
    let jobs = study.pending().unwrap_or(&[]).to_vec();
    let per_case = if plan.overestimate { 2 } else { 1 };
    let done = AtomicUsize::new(0);
    let total = (jobs.len() * per_case).max(1);
    let cases = scheduler.map(&jobs, &|t| {
        let case = runner.task(plan, t);
        let n = done.fetch_add(case.passages(), Ordering::Relaxed) + case.passages();
        progress(n as f64 / total as f64);
        case
    });
    study.feed(plan, cases);
    Grid { study }
}

/// The brackets of both boundaries of every series on the grid (the searches not yet run).
pub fn brackets(plan: &Plan, cases: &[Case]) -> Vec<BoundaryResult> {
    let mut boundaries = Vec::new();
    for si in 0..plan.series.len() {
        let grid: Vec<&Case> = cases.iter().filter(|c| c.series == si).collect();
        let depths: Vec<f64> = grid.iter().map(|c| c.depth).collect();
        let scopes: Vec<Option<Scope>> = grid.iter().map(|c| c.scope()).collect();
        for b in Boundary::BOTH {
            let (bracket, grid_monotone) = bracket(&depths, &scopes, b);
            boundaries.push(BoundaryResult {
                series: si,
                boundary: b,
                bracket,
                grid_monotone,
                located: None,
            });
        }
    }
    boundaries
}

/// The sections per search round: the threads shared among the searches (1: bisection).
pub fn sections(threads: usize, searches: usize) -> usize {
    (threads / searches.max(1)).max(1)
}

/// Brackets both boundaries of every series on the grid, then locates each bracketed one by
/// the k-section search (the searches' rounds together, the k depths of a round too), on
/// `scheduler`; `progress` is told the share of the searches done.
pub fn search(
    plan: &Plan,
    grid: Grid,
    runner: &Runner<'_>,
    scheduler: &impl Scheduler,
    progress: &(dyn Fn(f64) + Sync),
) -> Sweep {
    let Grid { mut study } = grid;
    while let Some(tasks) = study.pending() {
        let tasks = tasks.to_vec();
        let cases = scheduler.map(&tasks, &|t| runner.task(plan, t));
        study.feed(plan, cases);
        progress(study.search_progress().min(1.0));
    }
    study.sweep(plan)
}

/// The columns of the scope study's `cases.csv` (`slabtrack scope --columns`).
pub const CASE_COLUMNS: [&str; 49] = [
    "variant",
    "kind",
    "wavelength_m",
    "depth_m",
    "speed_kmh",
    "H_over_L",
    "scope",
    "error",
    "partial_F_max_N",
    "partial_acc_max_ms2",
    "contact_F_max_N",
    "contact_acc_max_ms2",
    "gapped_F_max_N",
    "gapped_acc_max_ms2",
    "ratio_F_contact_partial",
    "ratio_acc_contact_partial",
    "ratio_F_contact_gapped",
    "ratio_acc_contact_gapped",
    "partial_wheel_load_reduction_max",
    "partial_sperling_vertical",
    "partial_subgrade_stress_max_Pa",
    "contact_wheel_load_reduction_max",
    "contact_sperling_vertical",
    "contact_subgrade_stress_max_Pa",
    "gapped_wheel_load_reduction_max",
    "gapped_sperling_vertical",
    "gapped_subgrade_stress_max_Pa",
    "contact_ratio_min",
    "centre_touched",
    "iterations_max",
    "static_iterations",
    "steps",
    "passages",
    "wall_s",
    "partial_rail_stress_max_Pa",
    "partial_slab_stress_max_Pa",
    "partial_base_stress_max_Pa",
    "partial_fastener_tension_max_N",
    "partial_mortar_tension_max_Pa",
    "contact_rail_stress_max_Pa",
    "contact_slab_stress_max_Pa",
    "contact_base_stress_max_Pa",
    "contact_fastener_tension_max_N",
    "contact_mortar_tension_max_Pa",
    "gapped_rail_stress_max_Pa",
    "gapped_slab_stress_max_Pa",
    "gapped_base_stress_max_Pa",
    "gapped_fastener_tension_max_N",
    "gapped_mortar_tension_max_Pa",
];

/// The structure's peaks `cases.csv` carries for each pattern, after the run's facts.
pub const STRUCTURE_PEAKS: [&str; 5] = [
    "rail_stress_max_Pa",
    "slab_stress_max_Pa",
    "base_stress_max_Pa",
    "fastener_tension_max_N",
    "mortar_tension_max_Pa",
];
