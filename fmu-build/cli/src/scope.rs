//! `slabtrack scope`: the settlement scope map over wavelength, depth and speed
//! ([`slabtrack_studies::scope`]), run on the threads of a rayon pool, one passage per thread
//! (each passage is single-threaded), and written to `cases.csv`, `boundaries.json`,
//! `scope_map.png` (and with `--sensitivity` `sensitivity.csv`, `sensitivity.png`).
//!
//! Every series' run length is checked before anything runs (a speed near zero is refused with
//! `--speed`, not found case by case). On Ctrl-C / SIGTERM the passages in hand stop, the cases
//! not yet run are recorded as interrupted, and the outputs are written with what was computed.

pub mod output;
mod plot;

use std::path::PathBuf;

use clap::Args;
use slabtrack_studies::scope::{self, Plan, Request, Runner, Sweep};

use crate::interrupt::Interrupt;
use crate::report::Progress;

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

impl ScopeArgs {
    /// The study's request.
    pub fn request(&self) -> Request {
        Request {
            scenario: self.scenario.clone(),
            wavelength: self.wavelength.clone(),
            depth: self.depth.clone(),
            points: self.points,
            linear: self.linear,
            speed: self.speed.clone(),
            resolution: self.resolution,
            set: self.set.clone(),
            threads: self.threads,
            no_overestimate: self.no_overestimate,
            sensitivity: self.sensitivity,
            vary: self.vary.clone(),
            factors: self.factors.clone(),
        }
    }
}

/// A rayon thread pool as the studies' scheduler.
pub struct Pool(rayon::ThreadPool);

impl Pool {
    /// A pool of `threads` threads.
    pub fn new(threads: usize) -> Result<Pool, String> {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map(Pool)
            .map_err(|e| e.to_string())
    }
}

impl slabtrack_studies::Scheduler for Pool {
    fn map<T: Sync, R: Send>(&self, items: &[T], f: &(dyn Fn(&T) -> R + Sync)) -> Vec<R> {
        use rayon::prelude::*;
        self.0.install(|| items.par_iter().map(f).collect())
    }
}

/// Runs a plan on `plan.threads` threads: the grid, then the boundary searches.
pub fn execute(plan: &Plan, file: Option<PathBuf>, interrupt: &Interrupt) -> Result<Sweep, String> {
    let pool = Pool::new(plan.threads)?;
    let stop = || interrupt.reason();
    let runner = Runner {
        file: file.as_ref(),
        stop: &stop,
    };
    let progress = Progress::new("scope grid");
    let grid = scope::grid(plan, &runner, &pool, &|f| progress.set(f));
    progress.finish();
    let progress = Progress::new("scope boundaries");
    let sweep = scope::search(plan, grid, &runner, &pool, &|f| progress.set(f));
    progress.finish();
    Ok(sweep)
}

/// Runs `slabtrack scope`.
pub fn run(args: &ScopeArgs, interrupt: &Interrupt) -> Result<(), String> {
    if args.columns {
        println!("{}", scope::CASE_COLUMNS.join(","));
        return Ok(());
    }
    let (plan, _base) = scope::plan(&args.request())?;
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
