//! A fixed-step co-simulation master for FMI 2.0 and FMI 3.0 co-simulation FMUs described by an
//! SSP 1.0 or 2.0 system structure (`.ssd`, `.ssp`): the master of `slabtrack cosim`, usable from any Rust
//! program.
//!
//! ```no_run
//! use std::path::Path;
//! use slabtrack_cosim::{Algorithm, Master, Settings, SystemStructure, TableRecorder};
//!
//! let system = SystemStructure::load(Path::new("examples/default.ssd"))?;
//! let settings = Settings::new(0.0, 0.05, 1e-4, Algorithm::GaussSeidel);
//! let mut master = Master::build(&system, settings)?;
//! let mut table = TableRecorder::default();
//! let info = master.run(&mut table)?;
//! println!("{} steps, columns {:?}", info.steps, master.columns());
//! # Ok::<(), slabtrack_cosim::CosimError>(())
//! ```
//!
//! # Modules
//!
//! - [`system_structure`]: the SSP 1.0 / 2.0 reader of `.ssd` files and `.ssp` archives
//!   ([`SystemStructure`]).
//! - `ssd_writer`: [`Master::system_description`], the system run as an SSP 2.0 `.ssd`.
//! - `terminal_coupling`: connections by FMI 3.0 terminals (this master's `TerminalConnection`
//!   annotation) expanded into variable connections ([`Master::connections`]).
//! - [`Master::build`] (`assembly`, with `checks`, `conventions` and `order`): loads the
//!   components with `slabtrack-fmi-import`, checks the system as a whole and lays out the
//!   exchange buffers (`exchange`: each component's buffers and each connection's slots).
//!   [`Settings`] (`settings`) are what it is built with.
//! - [`master`]: [`Master::run`], the initialization and the three algorithms;
//!   [`interface_solver`]: the fixed-point / Newton / IQN-ILS solver of the coupled
//!   initialization and of the iterative algorithm.
//! - [`Recorder`]: where the rows go (the CLI writes CSV, summary and plot; [`TableRecorder`]
//!   keeps them in memory); [`MasterHooks`]: messages, warnings, the watchdog's view of every
//!   FMU call, and stop requests.
//!
//! The caller checks its own settings (the CLI refuses a run of more than
//! `slabtrack::params::MAX_STEPS` steps or a step that does not advance the time before it
//! builds the master); [`Master::build`] checks the system.
//!
//! # Initialization
//!
//! Every FMU is instantiated, its SSD parameters are set, FMI 2 `SetupExperiment` is called and
//! all enter Initialization Mode. The connected values are then solved *inside* Initialization
//! Mode: with `u` the value of every connection and `G(u)` what the connected outputs give for
//! inputs `u`, the fixed point `u = G(u)` is iterated until the largest relative change of any
//! connected value is below [`Settings::tolerance`] (default 10⁻⁸, relative to the larger of the value
//! and its nominal), at most [`Settings::max_iterations`] (`max_iterations`) times. If the FMUs provide directional
//! derivatives, every update is a Newton step with `J = ∂G/∂u` assembled from them at the
//! current iterate (contact makes `G` piecewise linear); otherwise secant (IQN-ILS) updates
//! ([`interface_solver`]). The Newton system is scaled by the magnitudes of the values, since forces
//! (1e5 N) and displacements (1e-4 m) meet in one Jacobian. For the default system this seats the vehicle on the statically deflected
//! track (the vehicle's `wheel[k].z` depends on `wheel[k].rail_z`, the track's `rail_z` and
//! `F` on `wheel[k].z`), so the run starts from the coupled static equilibrium. A component that
//! declares the enumeration parameter `initialization` with an item `coupled` (SlabTrack and
//! RailVehicle do; their default `static_load` is for importers that make one pass) is set to
//! `coupled` before the system file's parameters are bound, provided every component it is
//! connected to declares it too (with a partner that does not, such as a third-party vehicle,
//! the one-pass start is kept: it does not rely on the partner seating itself on the rail).
//!
//! # Stepping ([`Algorithm`])
//!
//! The components are ordered by direct feedthrough: A before B when A feeds B and B's connected
//! outputs depend directly on that input (ModelStructure `dependencies`; undeclared means
//! dependent). For the default system that is RailVehicle, then SlabTrack (`wheel[k].F` depends
//! on `wheel[k].z`).
//!
//! * `jacobi`: all FMUs step from `t` to `t + h` with the inputs they hold from `t`; then the
//!   exchange at `t + h` (below).
//! * `gauss-seidel` (default): in order, each FMU receives the newest outputs of those before it
//!   and steps, and its outputs are read. RailVehicle steps first; its new `wheel[k].x/z/vz`
//!   are set on SlabTrack before SlabTrack steps; SlabTrack's new `wheel[k].F` is what
//!   RailVehicle holds for the next step.
//! * `iterative`: the FMU states at `t` are saved (`Get/SetFMUstate`), the interface values at
//!   `t + h` are guessed by linear extrapolation, and the step is repeated with rollback until
//!   `u(t+h) = G(u(t+h))` to the tolerance by IQN-ILS secant updates on values scaled by their
//!   magnitudes (the directional derivatives at a communication point are not those of the
//!   step map and would mislead the iteration). Inputs held during a step are then the
//!   end-of-step values (an implicit coupling). A step that does not converge within
//!   [`Settings::max_iterations`], or that a component discards, is rolled back and taken by
//!   Gauss–Seidel, and counted in `unconverged_steps`. The iterations per step are the
//!   `cosim.iterations` column; the most is `coupling_iterations_max`.
//!
//! Under `jacobi` and `gauss-seidel`, [`Settings::extrapolation`] says what a component is
//! given for an input whose source has not yet stepped to the step's end (every input under
//! `jacobi`; RailVehicle's `wheel[k].F` under `gauss-seidel`): its value at the communication
//! point, held ([`Extrapolation::None`], first order in h), or that value extrapolated linearly
//! to the step's end from the last two communication points and kept within the declared
//! `min` / `max` of the source output and the destination input ([`Extrapolation::Linear`];
//! second order under `gauss-seidel` for a component such as RailVehicle, whose Newmark step
//! uses its input as the end-of-step value).
//!
//! Under `gauss-seidel` and `iterative`, and `jacobi` with linear extrapolation, a component
//! receives inputs that belong to the end of the step it is about to take. A component that
//! declares the enumeration parameter `input.timing` (SlabTrack does) is set to `end` for these
//! and to `start` for `jacobi` with the inputs held, unless the system file sets it.
//!
//! # Output sampling convention
//!
//! Outputs are sampled **after the exchange**, like fmpy's container and ecos (libcosim samples
//! before it). At each communication point the components are visited in the order above: the
//! inputs from the components before it are set, *then* its outputs are read. So the recorded
//! `wheel[k].F(t)` is the force for the recorded `wheel[k].z(t)` — with the direct feedthrough
//! `wheel[k].z → wheel[k].F` a before-exchange master would record the force of the previous
//! wheel position instead, one step behind. Inputs fed from later components (RailVehicle's
//! `wheel[k].F`) are set after that pass; by construction of the order they do not feed through.
//!
//! # What is recorded
//!
//! One row per communication point ([`Master::columns`]): `time`, every numeric scalar output of
//! every component, named `<variable>` or `<component>.<variable>` where names clash, and
//! `cosim.iterations`. On an FMU error the run stops and the error names the component, the
//! function, the time and the FMU's logged message (the rows so far have been recorded).
//!
//! # Logging
//!
//! Without [`Settings::logging_on`] the FMUs are instantiated with `loggingOn = false` and only
//! their declared log categories that name problems (`…Error`, `…Warning`, `…Fatal`,
//! `…Discard`) are enabled with `SetDebugLogging`, so that a failing call comes with the FMU's
//! own explanation; with it, `loggingOn = true`. Messages go to the component's
//! [`InstanceHooks`](slabtrack_fmi_import::InstanceHooks).

mod algorithm;
mod assembly;
mod checks;
mod conventions;
mod error;
mod exchange;
mod hooks;
pub mod interface_solver;
pub mod master;
mod order;
mod recorder;
mod settings;
mod ssd_writer;
pub mod step_times;
pub mod system_structure;
mod terminal_coupling;

pub use algorithm::{Algorithm, Extrapolation};
pub use error::{CosimError, RecordError};
pub use hooks::{MasterHooks, StderrMasterHooks};
pub use master::{
    DEFAULT_MAX_ITERATIONS, DEFAULT_TOLERANCE, Master, RunInfo, Settings, steps_between,
};
pub use recorder::{Recorder, TableRecorder};
pub use step_times::{StepDistribution, StepTimes};
pub use system_structure::SystemStructure;

/// The FMU importer the master loads components with.
pub use slabtrack_fmi_import as import;
