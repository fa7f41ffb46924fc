//! `slabtrack bench`: speed and memory of the solvers, against real time and track length.
//!
//! Every case runs as its own `slabtrack` process, so the figures are what a user sees:
//! wall-clock time of the whole process (assembly, static equilibrium, time loop, writing the
//! results) or of its time loop (`wall_s` of summary.json), and the process's peak resident
//! memory (`peak_rss_mb`). Timings vary with the machine's load; each figure is the median of
//! `--repeat` runs.
//!
//! - The default case: real-time factor of the whole `slabtrack solve` process.
//! - The scale table: the default passage on tracks of 24, 48, 96 and 199 slabs (120.8 m to
//!   1 km): time per step and peak memory, per metre of track, and their ratio to the 24-slab
//!   track's (a discretization that grows linearly with the track keeps both near 1).
//! - The eight-car train on 84 slabs (422.7 m), monolithic and co-simulated through the
//!   bundled master (`examples/train8.ssd`, the 32-wheel FMUs built by `fmu build --wheels 32`).
//! - The co-simulation of the default case at a communication step of Δt against the
//!   monolithic run (the master's overhead), and the eight-car train's against its monolithic
//!   run: the ratios of their wall times.
//! - The main job of the README (`slabtrack cosim`, `examples/default.ssd` at its own step)
//!   against real time, recording every output and without SlabTrack's structure outputs
//!   (`--record`).
//! - The distribution of the wall time per step (median, 99th percentile, maximum; the step
//!   with its row written, summary.json's `step_wall_*`) of the monolithic default case, the
//!   train and the co-simulations, against the step: the margin a real-time
//!   (hardware-in-the-loop) user has.
//! - The two-rail track against the one-rail track, in this process: the default vehicle's
//!   wheels at their static loads running over the default track and its trough, each wheel on
//!   both rails of the two-rail track, the time per step of each and their ratio.
//! - The monolithic passage on two rails (the roll car, `track.rails = 2`,
//!   `vehicle.model = roll`): the default case's time loop per step against the one-rail
//!   passage's, and the eight-car roll train on two rails (64 wheels on 84 slabs) against real
//!   time.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use clap::Args;
use slabtrack::Scenario;

/// Arguments of `slabtrack bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Runs of each case; the median is reported.
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// Slab counts of the scale table (the default passage on each track).
    #[arg(long, value_delimiter = ',', default_value = "24,48,96,199")]
    pub slabs: Vec<usize>,
    /// Skip the co-simulations (they need the FMUs: `slabtrack fmu build`).
    #[arg(long)]
    pub no_cosim: bool,
    /// Skip the eight-car train.
    #[arg(long)]
    pub no_train: bool,
    /// Scratch folder for the runs' results.
    #[arg(long, default_value = "out/bench")]
    pub out: PathBuf,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// One run of a `slabtrack` command: wall time of the whole process, and its summary.json.
struct Run {
    wall: f64,
    summary: serde_json::Value,
}

fn run_process(exe: &Path, args: &[&str], out: &Path) -> Result<Run, String> {
    let start = Instant::now();
    let result = Command::new(exe)
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .map_err(|e| format!("{}: {e}", exe.display()))?;
    let wall = start.elapsed().as_secs_f64();
    if !result.status.success() {
        return Err(format!(
            "`slabtrack {}` failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&result.stderr).trim()
        ));
    }
    let path = out.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let summary = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(Run { wall, summary })
}

/// The distribution of the wall time per step of a run (summary.json's `step_wall_*`), s:
/// median, 99th percentile, maximum; each the median over the repeats.
#[derive(Clone, Copy)]
struct PerStep {
    median: f64,
    p99: f64,
    max: f64,
}

impl PerStep {
    /// "median a ms, 99th percentile b ms, maximum c ms (c / dt x the step)".
    fn describe(&self, dt: f64) -> String {
        format!(
            "median {:.4} ms, 99th percentile {:.4} ms, maximum {:.4} ms ({:.2} x the step of {dt} s)",
            self.median * 1e3,
            self.p99 * 1e3,
            self.max * 1e3,
            self.max / dt
        )
    }
}

/// The median of `repeat` runs: whole-process wall, loop wall per step, peak memory (MB), the
/// per-step distribution, the last run's summary.
fn measure(
    exe: &Path,
    args: &[&str],
    out: &Path,
    repeat: usize,
) -> Result<(f64, f64, f64, PerStep, serde_json::Value), String> {
    let mut walls = Vec::new();
    let mut per_step = Vec::new();
    let mut memory = Vec::new();
    let (mut med, mut p99, mut max) = (Vec::new(), Vec::new(), Vec::new());
    let mut last = serde_json::Value::Null;
    for _ in 0..repeat {
        let run = run_process(exe, args, out)?;
        let s = &run.summary;
        let steps = s["steps"].as_f64().unwrap_or(f64::NAN);
        per_step.push(s["wall_s"].as_f64().unwrap_or(f64::NAN) / steps);
        memory.push(s["peak_rss_mb"].as_f64().unwrap_or(f64::NAN));
        med.push(s["step_wall_median_s"].as_f64().unwrap_or(f64::NAN));
        p99.push(s["step_wall_p99_s"].as_f64().unwrap_or(f64::NAN));
        max.push(s["step_wall_max_s"].as_f64().unwrap_or(f64::NAN));
        walls.push(run.wall);
        last = run.summary;
    }
    let dist = PerStep {
        median: median(med),
        p99: median(p99),
        max: median(max),
    };
    Ok((median(walls), median(per_step), median(memory), dist, last))
}

/// Runs `slabtrack bench`.
pub fn run(args: &BenchArgs) -> Result<(), String> {
    if args.repeat == 0 {
        return Err("--repeat 0: must be at least 1".into());
    }
    if let Some(&n) = args.slabs.iter().find(|&&n| !(3..=200).contains(&n)) {
        return Err(format!(
            "--slabs {n}: slab.count must be in [3, 200] (the scale table's tracks)"
        ));
    }
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let s = Scenario::default();
    let dt = s.numerics.dt;
    let simulated = (s.stop_time() / dt).round() * dt;
    let out = args.out.clone();

    let (solve, loop_step, solve_mb, solve_steps, _) =
        measure(&exe, &["solve"], &out.join("solve"), args.repeat)?;
    println!(
        "monolithic default case: {simulated:.4} s simulated in {solve:.3} s wall (whole process): \
         real-time factor {:.2} (time loop {:.2}; {:.4} ms per step of {dt} s; {solve_mb:.1} MB)",
        simulated / solve,
        dt / loop_step,
        loop_step * 1e3
    );
    println!(
        "  wall time per step (the step and its row written): {}; the worst step {} a quarter of the step",
        solve_steps.describe(dt),
        if solve_steps.max < dt / 4.0 {
            "is below"
        } else {
            "EXCEEDS"
        }
    );

    println!(
        "\nscale: the default passage on longer tracks (time loop per step, peak memory of the process; median of {})",
        args.repeat
    );
    println!(
        "  slabs | track (m) | ms per step | µs per step and metre | ratio | MB  | kB per metre | ratio"
    );
    let mut first: Option<(f64, f64)> = None;
    for &n in &args.slabs {
        let count = format!("slab.count={n}");
        let (_, per_step, mb, _, _) = measure(
            &exe,
            &["solve", "--set", &count],
            &out.join(format!("scale-{n}")),
            args.repeat,
        )?;
        let mut sc = s.clone();
        sc.track.slabs = n;
        let length = sc.track.length();
        let (t_m, mem_m) = (per_step / length, mb / length);
        let (t0, m0) = *first.get_or_insert((t_m, mem_m));
        println!(
            "  {n:>5} | {length:>9.1} | {:>11.4} | {:>21.4} | {:>5.2} | {mb:>4.1} | {:>12.1} | {:>5.2}",
            per_step * 1e3,
            t_m * 1e6,
            t_m / t0,
            mem_m * 1024.0,
            mem_m / m0
        );
    }

    let (one, two) = rails_per_step(&s, args.repeat)?;
    println!(
        "\ntwo-rail track (finite elements, under given wheel loads): {:.4} ms per step, \
         the one-rail track {:.4} ms: {:.2} x (median of {})",
        two * 1e3,
        one * 1e3,
        two / one,
        args.repeat
    );

    two_rail_passages(&exe, &out, args.repeat, loop_step, dt, !args.no_train)?;

    let train = [
        "--set",
        "vehicle.cars=8",
        "--set",
        "vehicle.x0=200",
        "--set",
        "settlement.start=207.5",
        "--set",
        "slab.count=84",
    ];
    let mut train_solve = f64::NAN;
    if !args.no_train {
        let mut args_solve = vec!["solve"];
        args_solve.extend_from_slice(&train);
        let (wall, per_step, mb, steps, summary) =
            measure(&exe, &args_solve, &out.join("train8-solve"), args.repeat)?;
        train_solve = wall;
        let sim = summary["simulated_s"].as_f64().unwrap_or(f64::NAN);
        println!(
            "\neight-car train, 84 slabs (422.7 m), monolithic: {sim:.4} s simulated in {wall:.3} s wall \
             (whole process): real-time factor {:.2} ({:.4} ms per step; {mb:.1} MB)",
            sim / wall,
            per_step * 1e3
        );
        println!("  wall time per step: {}", steps.describe(dt));
    }

    if !args.no_cosim {
        let step = format!("{dt}");
        let (cosim, cosim_step, _, cosim_steps, cosim_summary) = measure(
            &exe,
            &["cosim", "--step", &step, "--algorithm", "gauss-seidel"],
            &out.join("cosim"),
            args.repeat,
        )?;
        println!(
            "\nco-simulation of the default case (SlabTrack + RailVehicle FMUs, Gauss-Seidel, {} extrapolation, \
             step = dt = {dt} s): {cosim:.3} s wall (whole process), {:.2} x the monolithic run (time loop {:.4} ms \
             per step, {:.2} x)",
            cosim_summary["extrapolation"].as_str().unwrap_or("?"),
            cosim / solve,
            cosim_step * 1e3,
            cosim_step / loop_step
        );
        println!("  wall time per step: {}", cosim_steps.describe(dt));
        // The README's main job: examples/default.ssd at its own step, every output recorded,
        // and the same without SlabTrack's structure outputs (whose recovery is then skipped).
        let (main, _, _, _, summary) =
            measure(&exe, &["cosim"], &out.join("cosim-main"), args.repeat)?;
        let lean_arg = format!("--record={LEAN}");
        let (lean, _, _, _, _) = measure(
            &exe,
            &["cosim", &lean_arg],
            &out.join("cosim-lean"),
            args.repeat,
        )?;
        let sim = summary["simulated_s"].as_f64().unwrap_or(f64::NAN);
        let h = summary["step"].as_f64().unwrap_or(f64::NAN);
        println!(
            "the main job (`slabtrack cosim`: examples/default.ssd, {} with {} extrapolation at {h} s): {main:.3} s \
             wall (whole process), real-time factor {:.2}; `--record={LEAN}`: {lean:.3} s, real-time factor {:.2}",
            summary["algorithm"].as_str().unwrap_or("?"),
            summary["extrapolation"].as_str().unwrap_or("?"),
            sim / main,
            sim / lean
        );
        if !args.no_train {
            let fmus = train_fmus(&exe)?;
            let system = examples_dir()?.join("train8.ssd");
            let system = system.to_string_lossy().to_string();
            let (wall, _, mb, steps, summary) = measure(
                &exe,
                &["cosim", &system],
                &out.join("train8-cosim"),
                args.repeat,
            )?;
            let sim = summary["simulated_s"].as_f64().unwrap_or(f64::NAN);
            println!(
                "eight-car train co-simulated ({}, Gauss-Seidel at 5e-4 s): {sim:.4} s simulated in {wall:.3} s wall \
                 (whole process): real-time factor {:.2}, {:.2} x the monolithic run ({mb:.1} MB)",
                fmus.display(),
                sim / wall,
                wall / train_solve
            );
            println!("  wall time per step: {}", steps.describe(dt));
        }
    }
    Ok(())
}

/// `slabtrack cosim --record`'s outputs left out of the main job's lean run: SlabTrack's
/// structure outputs.
const LEAN: &str = "-track.*,-zone.void_*";

/// The scenario switches of the monolithic passage on two rails: the roll car on the two-rail
/// track.
const TWO_RAILS: [&str; 4] = ["--set", "track.rails=2", "--set", "vehicle.model=roll"];

/// The monolithic passage on two rails: the default case's time loop per step against the
/// one-rail passage's `one_step` (s), and with `train` the eight-car roll train on 84 slabs
/// against real time.
fn two_rail_passages(
    exe: &Path,
    out: &Path,
    repeat: usize,
    one_step: f64,
    dt: f64,
    train: bool,
) -> Result<(), String> {
    let mut args = vec!["solve"];
    args.extend_from_slice(&TWO_RAILS);
    let (wall, per_step, mb, steps, summary) =
        measure(exe, &args, &out.join("roll-solve"), repeat)?;
    let sim = summary["simulated_s"].as_f64().unwrap_or(f64::NAN);
    println!(
        "
monolithic passage on two rails (the roll car, default case): {sim:.4} s simulated in \
         {wall:.3} s wall (whole process): real-time factor {:.2} (time loop {:.4} ms per step, \
         {:.2} x the one-rail passage's {:.4} ms; {mb:.1} MB)",
        sim / wall,
        per_step * 1e3,
        per_step / one_step,
        one_step * 1e3
    );
    println!("  wall time per step: {}", steps.describe(dt));
    if !train {
        return Ok(());
    }
    let mut args = vec![
        "solve",
        "--set",
        "vehicle.cars=8",
        "--set",
        "vehicle.x0=200",
        "--set",
        "settlement.start=207.5",
        "--set",
        "slab.count=84",
    ];
    args.extend_from_slice(&TWO_RAILS);
    let (wall, per_step, mb, steps, summary) =
        measure(exe, &args, &out.join("roll-train8-solve"), repeat)?;
    let sim = summary["simulated_s"].as_f64().unwrap_or(f64::NAN);
    println!(
        "eight-car roll train on two rails, 84 slabs (422.7 m, 64 wheels), monolithic: {sim:.4} s \
         simulated in {wall:.3} s wall (whole process): real-time factor {:.2} (time loop {:.2}; \
         {:.4} ms per step; {mb:.1} MB)",
        sim / wall,
        dt / per_step,
        per_step * 1e3
    );
    println!("  wall time per step: {}", steps.describe(dt));
    Ok(())
}

/// Time per step of the one-rail and of the two-rail finite-element track under the default
/// vehicle's static wheel loads moving at its speed over the default track and its trough,
/// 2000 steps after the static equilibrium (through the zone), the median of `repeat` runs, s.
fn rails_per_step(s: &Scenario, repeat: usize) -> Result<(f64, f64), String> {
    use slabtrack::fe::{FeSystem, TwoRailTrack};
    const STEPS: usize = 2000;
    let numerics = s.numerics.resolved(&s.track);
    let mut two_rails = s.track.clone();
    two_rails.rails = 2;
    let (dt, v) = (s.numerics.dt, s.vehicle.speed);
    let nw = s.vehicle.n_wheels();
    let p0 = s.vehicle.static_wheel_load();
    let x0: Vec<f64> = (0..nw)
        .map(|k| s.vehicle.x0 - s.vehicle.wheel_offset(k))
        .collect();
    let both = |v: &[f64]| -> Vec<f64> { v.iter().flat_map(|&a| [a, a]).collect() };
    let rails: Vec<usize> = (0..2 * nw).map(|k| k % 2).collect();
    let (mut ones, mut twos) = (Vec::new(), Vec::new());
    for _ in 0..repeat {
        let mut one = FeSystem::new(&s.track, &s.settlement, None, &numerics, nw);
        let mut two = TwoRailTrack::new(&two_rails, &s.settlement, &numerics, &rails)
            .map_err(|e| e.to_string())?;
        let (p1, p2) = (vec![p0; nw], vec![p0; 2 * nw]);
        one.equilibrate_loads(&x0, &p1).map_err(|e| e.to_string())?;
        two.equilibrate_loads(&both(&x0), &p2)
            .map_err(|e| e.to_string())?;
        let mut x1 = x0.clone();
        let mut x2 = both(&x0);
        let start = Instant::now();
        for i in 1..=STEPS {
            for (x, &a) in x1.iter_mut().zip(&x0) {
                *x = a + v * dt * i as f64;
            }
            one.step_loads(dt, &x1, &p1).map_err(|e| e.to_string())?;
        }
        ones.push(start.elapsed().as_secs_f64() / STEPS as f64);
        let start = Instant::now();
        for i in 1..=STEPS {
            for (k, x) in x2.iter_mut().enumerate() {
                *x = x0[k / 2] + v * dt * i as f64;
            }
            two.step_loads(dt, &x2, &p2).map_err(|e| e.to_string())?;
        }
        twos.push(start.elapsed().as_secs_f64() / STEPS as f64);
    }
    Ok((median(ones), median(twos)))
}

/// The repository's examples/ folder (next to target/, where the program was built).
fn examples_dir() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    exe.ancestors()
        .map(|a| a.join("examples"))
        .find(|p| p.join("train8.ssd").is_file())
        .ok_or_else(|| {
            format!(
                "{}: no examples/train8.ssd above the program (run it from the repository's target/)",
                exe.display()
            )
        })
}

/// Builds the 32-wheel FMUs that examples/train8.ssd names (target/fmu/train8).
fn train_fmus(exe: &Path) -> Result<PathBuf, String> {
    let dir = examples_dir()?
        .parent()
        .map(|root| root.join("target").join("fmu").join("train8"))
        .ok_or("the repository has no parent folder")?;
    let out = Command::new(exe)
        .args(["fmu", "build", "--wheels", "32", "--out"])
        .arg(&dir)
        .output()
        .map_err(|e| format!("{}: {e}", exe.display()))?;
    if !out.status.success() {
        return Err(format!(
            "`slabtrack fmu build --wheels 32`: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(dir)
}
