//! `slabtrack cosim`: the command-line front end of the co-simulation master
//! (`slabtrack-cosim`).
//!
//! Couples the FMUs of an SSP 1.0 `.ssd` (default `examples/default.ssd`: RailVehicle ↔
//! SlabTrack) with a fixed communication step; the master, its algorithms and conventions are
//! documented in the `slabtrack-cosim` crate. This module merges the command line with the
//! system file's annotation, checks the run before anything is loaded, and records the run.
//!
//! # What is checked before anything runs
//!
//! The run's length: at most [`slabtrack::params::MAX_STEPS`] communication steps, each step at
//! least a 10⁻¹⁰ part of the largest time (so that t + h ≠ t); the stop time after the start;
//! `--tolerance`, `--max-iterations`, `--step-timeout`; `--out` not a file; every component's
//! FMU file there (a missing one of ours named with the command that builds it). Then the
//! system file, every FMU archive, library and model description, and the system as a whole (by
//! the master).
//!
//! # Outputs
//!
//! `DIR/timeseries.csv` (the master's columns), `DIR/summary.json` and `DIR/plot.png`
//! ([`crate::report`]), written as the run goes by [`recorder`]. On an FMU error the run stops
//! and the summary is written with `"error"`; on Ctrl-C or SIGTERM the step in hand is finished
//! and the summary says `"stopped"`. A component that does not return from a call within
//! `--step-timeout` seconds ends the run the same way from the watchdog ([`watchdog`]). Every
//! way out removes the temporary folders the FMUs were unpacked into.
//!
//! # Logging
//!
//! FMU messages go to stderr as `[component] status: [category] message`, above the progress
//! bar when one is shown ([`hooks`]). `--log` instantiates the FMUs with `loggingOn = true`.

pub mod hooks;
pub mod recorder;
pub mod watchdog;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use serde_json::{Map, Value};
use slabtrack::params::{MAX_STEPS, number, sig_down, sig_up};
use slabtrack_cosim::{
    Algorithm, CosimError, DEFAULT_MAX_ITERATIONS, DEFAULT_TOLERANCE, Extrapolation, Master,
    Settings, SystemStructure,
};

use crate::interrupt::Interrupt;
use crate::report::{ReportError, ReportWriter};
use hooks::{CliHooks, Console};
use recorder::ReportRecorder;
use watchdog::Supervisor;

/// `--algorithm` (the master's [`Algorithm`], spelt as on the command line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AlgorithmArg {
    /// All FMUs step in parallel from the values at t.
    Jacobi,
    /// FMUs step one after the other in dependency order, each using the newest values.
    GaussSeidel,
    /// Each step is repeated with rollback until the interface converges.
    Iterative,
}

impl From<AlgorithmArg> for Algorithm {
    fn from(a: AlgorithmArg) -> Algorithm {
        match a {
            AlgorithmArg::Jacobi => Algorithm::Jacobi,
            AlgorithmArg::GaussSeidel => Algorithm::GaussSeidel,
            AlgorithmArg::Iterative => Algorithm::Iterative,
        }
    }
}

/// `--extrapolation` (the master's [`Extrapolation`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExtrapolationArg {
    /// A component holds an input from a component not yet stepped at its value at the
    /// communication point.
    None,
    /// It gets that input extrapolated linearly to the step's end from the last two
    /// communication points (within the declared ranges).
    Linear,
}

impl From<ExtrapolationArg> for Extrapolation {
    fn from(e: ExtrapolationArg) -> Extrapolation {
        match e {
            ExtrapolationArg::None => Extrapolation::None,
            ExtrapolationArg::Linear => Extrapolation::Linear,
        }
    }
}

/// Why `slabtrack cosim` stopped: the master's errors, and the results that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The co-simulation could not be built or run.
    #[error(transparent)]
    Cosim(#[from] CosimError),
    /// The results could not be written.
    #[error(transparent)]
    Report(#[from] ReportError),
}

/// `slabtrack cosim` arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct CosimArgs {
    /// System Structure Description (.ssd, SSP 1.0 or 2.0) or SSP archive (.ssp)
    /// [default: examples/default.ssd]
    pub system: Option<PathBuf>,
    /// Communication step (s) [default: from the .ssd annotation, else 1e-4]
    #[arg(long)]
    pub step: Option<f64>,
    /// Coupling algorithm [default: from the .ssd annotation, else gauss-seidel]
    #[arg(long, value_enum)]
    pub algorithm: Option<AlgorithmArg>,
    /// Under jacobi and gauss-seidel, what a component is given for an input whose source has
    /// not yet stepped: its value at the communication point (none) or that value extrapolated
    /// linearly to the step's end (linear) [default: from the .ssd annotation extrapolation,
    /// else none]
    #[arg(long, value_enum)]
    pub extrapolation: Option<ExtrapolationArg>,
    /// Stop time (s) [default: the .ssd DefaultExperiment stopTime]
    #[arg(long)]
    pub stop: Option<f64>,
    /// Output directory
    #[arg(long, default_value = "out/cosim")]
    pub out: PathBuf,
    /// Use the FMI 2 or FMI 3 FMUs: rewrites component sources ending in -fmi2.fmu / -fmi3.fmu
    #[arg(long, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub fmi: Option<u8>,
    /// Interface residual tolerance (max change of a connected value relative to the larger of
    /// the value and its nominal)
    #[arg(long, default_value_t = DEFAULT_TOLERANCE)]
    pub tolerance: f64,
    /// Iteration cap for the coupled initialization and each iterative step
    #[arg(long, default_value_t = DEFAULT_MAX_ITERATIONS)]
    pub max_iterations: usize,
    /// Instantiate the FMUs with loggingOn = true (default: only their error and warning categories)
    #[arg(long)]
    pub log: bool,
    /// Under --algorithm iterative, start each step's interface iteration with a Newton step
    /// from the FMUs' directional derivatives (for step-map derivatives such as the
    /// force-coupled track's compliance) [default: from the .ssd annotation interfaceJacobian,
    /// else false]
    #[arg(long, value_name = "true|false")]
    pub interface_jacobian: Option<bool>,
    /// Longest an FMU call may take, s; a component that does not return in time ends the run
    /// with an error naming it and the time (results written) [default: wait]
    #[arg(long, value_name = "SECONDS")]
    pub step_timeout: Option<f64>,
    /// Record only these outputs (comma-separated column names, `*` standing for any
    /// characters: `wheel[*].F,carbody.*`; a name after `-` is left out: `-track.*`), besides
    /// time and cosim.iterations; outputs not recorded are not computed by an FMU that computes
    /// them only when read, such as SlabTrack's structure outputs [default: every output]
    #[arg(
        long,
        value_name = "NAMES",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub record: Vec<String>,
    /// Also write the system as run (its connections, terminal connections expanded, its
    /// parameters, the step, stop time and algorithm) as an SSP 2.0 .ssd to this file
    #[arg(long, value_name = "FILE")]
    pub write_ssd: Option<PathBuf>,
}

/// Finds the default system: `examples/default.ssd` in the working directory, else in the
/// source tree this binary was built from.
fn default_system() -> PathBuf {
    let local = PathBuf::from("examples/default.ssd");
    if local.is_file() {
        return local;
    }
    let tree = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/default.ssd");
    if tree.is_file() { tree } else { local }
}

/// Runs the subcommand; returns the process exit code (0 on success, 1 on any error, with the
/// message on stderr, 128 + the signal number after SIGINT / SIGTERM).
pub fn main(args: CosimArgs, interrupt: &Interrupt) -> u8 {
    match run(&args, interrupt) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("slabtrack cosim: {e}");
            if interrupt.requested().is_some() {
                interrupt.exit_code()
            } else {
                1
            }
        }
    }
}

/// Checks the run's times before anything is loaded: finite, the stop after the start, at most
/// [`MAX_STEPS`] steps, each step a visible increment of the time. `step_from` / `stop_from`
/// say where each came from (`--step` or the system file), to name it in the message.
pub fn check_times(
    start: f64,
    stop: f64,
    step: f64,
    step_from: &str,
    stop_from: &str,
) -> Result<(), CosimError> {
    let settings = |m: String| Err(CosimError::Settings(m));
    let (start_s, stop_s, step_s) = (number(start), number(stop), number(step));
    if !start.is_finite() {
        return settings(format!("start time {start_s} s: must be finite"));
    }
    if !(step > 0.0 && step.is_finite()) {
        return settings(format!(
            "{step_from} {step_s}: must be a positive number of seconds"
        ));
    }
    if !(stop > start && stop.is_finite()) {
        return settings(format!(
            "{stop_from} {stop_s}: the stop time must be finite and after the start time \
             {start_s} s"
        ));
    }
    let span = stop - start;
    let smallest = (span / MAX_STEPS).max(start.abs().max(stop.abs()) * 1e-10);
    if step < smallest {
        // Name the value the user gave: the step if it was given, else the stop time.
        if step_from != "--step" && stop_from == "--stop" {
            let largest = start + step * MAX_STEPS;
            return settings(format!(
                "--stop {stop_s} s: must be at most {} s with a step of {step_s} s ({step_from}), \
                 so that the run from {start_s} s takes at most {MAX_STEPS:e} steps",
                sig_down(largest)
            ));
        }
        return settings(format!(
            "{step_from} {step_s} s: must be at least {} s, so that the run from {start_s} to \
             {stop_s} s takes at most {MAX_STEPS:e} steps and each step advances the time",
            sig_up(smallest)
        ));
    }
    Ok(())
}

/// `--write-ssd FILE`: not a folder, in a folder that exists.
fn check_ssd_target(file: &Path) -> Result<(), CosimError> {
    let refuse = |m: &str| {
        Err(CosimError::Settings(format!(
            "--write-ssd {}: {m}",
            file.display()
        )))
    };
    if file.is_dir() {
        return refuse("is a folder; give the file to write");
    }
    match file.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) if !dir.is_dir() => refuse("its folder does not exist"),
        _ => Ok(()),
    }
}

/// The FMU builds of this workspace, as `slabtrack fmu build` names them.
const OUR_FMUS: [&str; 8] = [
    "SlabTrack-fmi2.fmu",
    "SlabTrack-fmi3.fmu",
    "RailVehicle-fmi2.fmu",
    "RailVehicle-fmi3.fmu",
    "SlabTrackForce-fmi2.fmu",
    "SlabTrackForce-fmi3.fmu",
    "RailVehicleForce-fmi2.fmu",
    "RailVehicleForce-fmi3.fmu",
];

/// Every component's FMU file can be opened, checked before any is loaded; the message for
/// one that cannot says how to get it: a dangling link names its target, one of our FMUs the
/// command that builds it, a missing file inside an `.ssp` archive the archive.
fn check_sources(system: &SystemStructure) -> Result<(), CosimError> {
    for c in &system.components {
        let Err(e) = std::fs::metadata(&c.source) else {
            continue;
        };
        let mut message = format!(
            "component {}: FMU {}: cannot open: {e}",
            c.name,
            c.source.display()
        );
        if let Ok(target) = std::fs::read_link(&c.source) {
            message += &format!(" (a link to {}, which does not exist)", target.display());
        }
        let ours = c
            .source
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| OUR_FMUS.contains(&n));
        if system.package.is_some() {
            message += "; the .ssp archive does not hold it";
        } else if ours {
            message += "; build it with `cargo build --release --workspace && target/release/\
                        slabtrack fmu build`, which packages SlabTrack and RailVehicle (both \
                        couplings) into target/fmu/ (`--wheels N --out DIR` for N wheels into \
                        DIR)";
        }
        return Err(CosimError::Settings(message));
    }
    Ok(())
}

/// The settlement zone of the system's SlabTrack components, for the plot to shade the time
/// each wheel spends over it: SlabTrack's defaults (the registry's, its start values) with the
/// parameters the system binds. Empty when no component is one of our SlabTrack builds, or when
/// one takes a measured settlement (its profile is not in the system).
fn settlement_zone(system: &SystemStructure) -> Vec<(f64, f64)> {
    use slabtrack::Scenario;
    use slabtrack_cosim::import::Value;
    use slabtrack_cosim::system_structure::ParameterValue;
    let mut zone = Vec::new();
    for c in &system.components {
        let track = c
            .source
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.starts_with("SlabTrack"));
        if !track {
            continue;
        }
        let mut s = Scenario::default();
        for p in &c.parameters {
            if p.name == slabtrack::params::SETTLEMENT_FILE {
                return Vec::new();
            }
            let x = match (&p.value, p.unit.as_deref()) {
                (ParameterValue::Plain(Value::Real(x)), None | Some("m")) => *x,
                (ParameterValue::Plain(Value::Integer(n)), None) => *n as f64,
                _ => continue,
            };
            if let Some(i) = Scenario::index_of(&p.name) {
                s.set(i, x);
            }
        }
        zone.extend(s.settlement.intervals());
    }
    zone
}

/// The name of SlabTrack's string parameter that asks it for its envelopes.
const ENVELOPE_FILE: &str = "envelope.file";

/// Asks every SlabTrack component (SlabTrack, SlabTrackForce, SlabTrackForceTwoRail) that the
/// system does not already ask for its envelopes along the track to write them into `out` at
/// terminate:
/// `envelope.csv` when there is one such component, `envelope-NAME.csv` for each when there
/// are more. Returns the files with each component's name.
fn ask_for_envelopes(system: &mut SystemStructure, out: &Path) -> Vec<(String, PathBuf)> {
    use slabtrack_cosim::import::Value;
    use slabtrack_cosim::system_structure::{Parameter, ParameterValue};
    let slab_track = |c: &slabtrack_cosim::system_structure::Component| {
        c.source
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| {
                ["SlabTrack-", "SlabTrackForce-", "SlabTrackForceTwoRail-"]
                    .iter()
                    .any(|p| n.starts_with(p))
            })
            && !c.parameters.iter().any(|p| p.name == ENVELOPE_FILE)
    };
    let count = system.components.iter().filter(|c| slab_track(c)).count();
    let mut files = Vec::new();
    for c in system.components.iter_mut().filter(|c| slab_track(c)) {
        let file = out.join(if count == 1 {
            "envelope.csv".to_owned()
        } else {
            format!("envelope-{}.csv", c.name)
        });
        c.parameters.push(Parameter {
            name: ENVELOPE_FILE.into(),
            value: ParameterValue::Plain(Value::String(file.to_string_lossy().into_owned())),
            unit: None,
        });
        files.push((c.name.clone(), file));
    }
    files
}

/// Draws the PNG beside each envelope file the components wrote (`envelope.csv` →
/// `envelope.png`); a component that wrote none (a modal track, a run that stopped before
/// its end) is skipped.
fn draw_envelopes(files: &[(String, PathBuf)], zone: &[(f64, f64)]) -> Result<(), CliError> {
    let Some(&(begin, _)) = zone.first() else {
        return Ok(());
    };
    let end = zone.iter().map(|z| z.1).fold(begin, f64::max);
    for (_, file) in files.iter().filter(|(_, f)| f.is_file()) {
        crate::report::envelope::draw_from_csv(file, &file.with_extension("png"), (begin, end))
            .map_err(CosimError::Settings)?;
    }
    Ok(())
}

/// Whether the column `name` matches `pattern`, in which `*` stands for any run of characters
/// (none included) and every other character for itself.
fn matches(pattern: &str, name: &str) -> bool {
    let mut parts = pattern.split('*');
    let first = parts.next().unwrap_or("");
    let Some(mut rest) = name.strip_prefix(first) else {
        return false;
    };
    let mut parts: Vec<&str> = parts.collect();
    let Some(last) = parts.pop() else {
        return rest.is_empty();
    };
    for part in parts {
        match rest.find(part) {
            Some(i) => rest = &rest[i + part.len()..],
            None => return false,
        }
    }
    rest.len() >= last.len() && rest.ends_with(last)
}

/// Whether `--record`'s `patterns` keep the column `name`: it matches one of the patterns not
/// starting with `-` (every name does when all start with it) and none of those that do.
fn recorded(patterns: &[String], name: &str) -> bool {
    let mut included = None;
    for p in patterns.iter().map(|p| p.trim()) {
        if let Some(out) = p.strip_prefix('-') {
            if matches(out, name) {
                return false;
            }
        } else {
            included = Some(included.unwrap_or(false) || matches(p, name));
        }
    }
    included.unwrap_or(true)
}

/// `--record`: the master records only the outputs `patterns` keep ([`recorded`]); each
/// pattern must match an output of the system.
fn record_only(master: &mut Master, patterns: &[String]) -> Result<(), CosimError> {
    let columns = master.columns();
    let outputs = &columns[1..columns.len() - 1];
    for p in patterns {
        let p = p.trim();
        let name = p.strip_prefix('-').unwrap_or(p);
        if !outputs.iter().any(|c| matches(name, c)) {
            let some: Vec<&str> = outputs.iter().take(4).map(String::as_str).collect();
            return Err(CosimError::Settings(format!(
                "--record {p}: no output of the system has that name (its {} outputs are named \
                 like {}; `*` stands for any characters)",
                outputs.len(),
                some.join(", ")
            )));
        }
    }
    master.record_only(|c| recorded(patterns, c));
    Ok(())
}

/// Runs a co-simulation as the CLI describes.
pub fn run(args: &CosimArgs, interrupt: &Interrupt) -> Result<(), CliError> {
    let path = args.system.clone().unwrap_or_else(default_system);
    let mut system = SystemStructure::load(&path)?;
    if let Some(version) = args.fmi {
        let (from, to) = if version == 3 {
            ("-fmi2.fmu", "-fmi3.fmu")
        } else {
            ("-fmi3.fmu", "-fmi2.fmu")
        };
        for c in &mut system.components {
            let s = c.source.to_string_lossy().into_owned();
            if let Some(stem) = s.strip_suffix(from) {
                c.source = PathBuf::from(format!("{stem}{to}"));
            }
        }
    }
    let algorithm = match (&args.algorithm, &system.algorithm) {
        (Some(a), _) => Algorithm::from(*a),
        (None, Some(name)) => Algorithm::parse(name).ok_or_else(|| CosimError::Ssd {
            path: path.clone(),
            message: format!("unknown algorithm \"{name}\" in the annotation"),
        })?,
        (None, None) => Algorithm::GaussSeidel,
    };
    let extrapolation = match (&args.extrapolation, &system.extrapolation) {
        (Some(e), _) => Extrapolation::from(*e),
        (None, Some(name)) => Extrapolation::parse(name).ok_or_else(|| CosimError::Ssd {
            path: path.clone(),
            message: format!("annotation extrapolation=\"{name}\": expected none or linear"),
        })?,
        (None, None) => Extrapolation::None,
    };
    if args.extrapolation == Some(ExtrapolationArg::Linear) && algorithm == Algorithm::Iterative {
        return Err(CosimError::Settings(
            "--extrapolation linear: for --algorithm jacobi or gauss-seidel; the iterative \
             algorithm already starts each step from the linear extrapolation and iterates to \
             the step's end"
                .into(),
        )
        .into());
    }
    let start = system.start_time.unwrap_or(0.0);
    let step = args.step.or(system.step).unwrap_or(1e-4);
    let stop = args.stop.or(system.stop_time).ok_or_else(|| {
        CosimError::Settings(format!(
            "{}: no stop time (give --stop or DefaultExperiment stopTime)",
            path.display()
        ))
    })?;
    let step_from = if args.step.is_some() {
        "--step".to_owned()
    } else if system.step.is_some() {
        format!("annotation stepSize of {}", path.display())
    } else {
        "the default step".to_owned()
    };
    let stop_from = if args.stop.is_some() {
        "--stop".to_owned()
    } else {
        format!("{}: DefaultExperiment stopTime", path.display())
    };
    check_times(start, stop, step, &step_from, &stop_from)?;
    if !(args.tolerance > 0.0 && args.tolerance.is_finite()) {
        return Err(CosimError::Settings(format!(
            "--tolerance {}: must be positive",
            args.tolerance
        ))
        .into());
    }
    if args.max_iterations == 0 {
        return Err(
            CosimError::Settings("--max-iterations 0: at least one iteration".into()).into(),
        );
    }
    let step_timeout = match args.step_timeout {
        None => None,
        Some(t) if t > 0.0 && t <= 1e6 => Some(Duration::from_secs_f64(t)),
        Some(t) => {
            return Err(CosimError::Settings(format!(
                "--step-timeout {t}: must be in (0, 1e6] seconds"
            ))
            .into());
        }
    };
    if args.record.iter().any(|p| p.trim().is_empty()) {
        return Err(CosimError::Settings(format!(
            "--record {}: an empty name; give output names or patterns separated by commas",
            args.record.join(",")
        ))
        .into());
    }
    crate::report::check_out_dir(&args.out)?;
    let out = std::path::absolute(&args.out).map_err(|source| CosimError::Io {
        path: args.out.clone(),
        source,
    })?;
    // The system as given, for --write-ssd: the envelope files are this run's.
    let given = system.clone();
    let envelopes = ask_for_envelopes(&mut system, &out);
    for (_, file) in &envelopes {
        // A file of an earlier run is not this run's.
        let _ = std::fs::remove_file(file);
        let _ = std::fs::remove_file(file.with_extension("png"));
    }
    if let Some(file) = &args.write_ssd {
        check_ssd_target(file)?;
    }
    check_sources(&system)?;
    let interface_jacobian = match (
        args.interface_jacobian,
        system.interface_jacobian.as_deref(),
    ) {
        (Some(on), _) => on,
        (None, None | Some("false")) => false,
        (None, Some("true")) => true,
        (None, Some(other)) => {
            return Err(CosimError::Ssd {
                path: path.clone(),
                message: format!(
                    "annotation interfaceJacobian=\"{other}\": expected true or false"
                ),
            }
            .into());
        }
    };
    let settings = Settings {
        start,
        stop,
        step,
        algorithm,
        tolerance: args.tolerance,
        max_iterations: args.max_iterations,
        logging_on: args.log,
        interface_jacobian,
        extrapolation,
    };
    let sup = Supervisor::new(interrupt.clone(), step_timeout);
    if let Some(package) = &system.package {
        // Removed by the watchdog too when it has to end the process.
        sup.register_temp_dir(package.path().to_owned());
    }
    let watchdog = sup.watch();
    let result = run_with(&sup, &system, &given, &path, settings, args);
    sup.finish();
    let _ = watchdog.join();
    result?;
    draw_envelopes(&envelopes, &settlement_zone(&system))
}

/// Loads, runs and records the system under the supervisor (`given`: the system as the user
/// gave it, for `--write-ssd`); the instances (and their temporary folders) are dropped before
/// this returns.
fn run_with(
    sup: &Arc<Supervisor>,
    system: &SystemStructure,
    given: &SystemStructure,
    path: &Path,
    settings: Settings,
    args: &CosimArgs,
) -> Result<(), CliError> {
    let (algorithm, extrapolation, step, start, stop) = (
        settings.algorithm,
        settings.extrapolation,
        settings.step,
        settings.start,
        settings.stop,
    );
    let console = Console::default();
    let hooks = Arc::new(CliHooks::new(Arc::clone(sup), console.clone()));
    let mut master = Master::build_with(system, settings, hooks)?;
    if !args.record.is_empty() {
        record_only(&mut master, &args.record)?;
    }
    if let Some(file) = &args.write_ssd {
        let dir = file.parent().filter(|d| !d.as_os_str().is_empty());
        let text = master.system_description(given, dir.unwrap_or(Path::new(".")));
        std::fs::write(file, text).map_err(|source| CosimError::Io {
            path: file.clone(),
            source,
        })?;
    }
    sup.set_report(
        ReportWriter::create(&args.out, master.columns().to_vec())?
            .with_zone(&settlement_zone(system)),
    );
    let mut extra = Map::new();
    extra.insert("algorithm".into(), algorithm.as_str().into());
    extra.insert(
        "extrapolation".into(),
        if algorithm == Algorithm::Iterative {
            Value::Null
        } else {
            extrapolation.as_str().into()
        },
    );
    extra.insert("step".into(), step.into());
    extra.insert("system".into(), path.display().to_string().into());
    extra.insert("system_name".into(), system.name.clone().into());
    sup.set_extra(extra.clone());
    let mut recorder =
        ReportRecorder::new(Arc::clone(sup), console, std::io::stderr().is_terminal());
    let outcome = master.run(&mut recorder);
    recorder.finish_progress();
    drop(master);

    match &outcome {
        Ok(info) => {
            let simulated = stop - start;
            extra.insert("wall_s".into(), info.wall_s.into());
            crate::report::insert_step_times(&mut extra, &info.step_times);
            extra.insert(
                "realtime_factor".into(),
                if info.wall_s > 0.0 {
                    (simulated / info.wall_s).into()
                } else {
                    Value::Null
                },
            );
            extra.insert(
                "coupling_iterations_max".into(),
                info.coupling_iterations_max.into(),
            );
            extra.insert("init_iterations".into(), info.init_iterations.into());
            extra.insert("init_residual".into(), info.init_residual.into());
            extra.insert("unconverged_steps".into(), info.unconverged_steps.into());
            extra.insert("order".into(), info.order.clone().into());
            if let Some(reason) = &info.stopped {
                extra.insert("stopped".into(), reason.clone().into());
            }
        }
        Err(e) => {
            extra.insert("error".into(), e.to_string().into());
        }
    }
    // Write whatever was computed, also after an error (the error is reported first).
    let summary = match sup.report().as_mut() {
        Some(writer) => writer.finish(extra)?,
        None => Map::new(),
    };
    let info = outcome?;
    let steps = summary.get("steps").cloned().unwrap_or(Value::Null);
    if let Some(reason) = info.stopped {
        return Err(CosimError::Interrupted(format!(
            "{reason} at t = {} s after {steps} steps; wrote {}",
            summary
                .get("simulated_s")
                .and_then(Value::as_f64)
                .map_or(f64::NAN, |s| s + start),
            args.out.display()
        ))
        .into());
    }
    eprintln!(
        "slabtrack cosim: {steps} steps of {step} s ({}) in {:.2} s wall; wrote {}",
        algorithm.as_str(),
        summary
            .get("wall_s")
            .and_then(Value::as_f64)
            .unwrap_or(f64::NAN),
        args.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{matches, recorded};

    #[test]
    fn record_patterns_match_whole_names() {
        assert!(matches("wheel[1].F", "wheel[1].F"));
        assert!(!matches("wheel[1].F", "wheel[1].Fx"));
        assert!(!matches("wheel[1]", "wheel[1].F"));
        assert!(matches("wheel[*].F", "wheel[12].F"));
        assert!(!matches("wheel[*].F", "wheel[1].rail_z"));
        assert!(matches("track.*", "track.rail_stress_max_x"));
        assert!(!matches("track.*", "zone.max_gap"));
        assert!(matches("*", "carbody.z"));
        assert!(matches("*_max", "track.base_stress_max"));
        assert!(!matches("*_max", "track.base_stress_max_x"));
        assert!(matches("a*b*c", "abc"));
        assert!(matches("a*b*c", "axxbyybc"));
        assert!(!matches("a*b*c", "acb"));
        // The suffix is not taken from what a middle part already used.
        assert!(!matches("ab*b", "ab"));
    }

    #[test]
    fn record_keeps_the_included_names_less_the_excluded() {
        let p = |s: &str| s.split(',').map(str::to_owned).collect::<Vec<_>>();
        assert!(recorded(&p("-track.*"), "wheel[1].F"));
        assert!(!recorded(&p("-track.*"), "track.base_stress_max"));
        assert!(recorded(&p("wheel[*].F,zone.*"), "zone.max_gap"));
        assert!(!recorded(&p("wheel[*].F,zone.*"), "carbody.a"));
        assert!(!recorded(&p("zone.*,-zone.void_*"), "zone.void_gap"));
        assert!(recorded(&p("zone.*,-zone.void_*"), "zone.max_gap"));
    }
}
