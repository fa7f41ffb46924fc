//! An FMI 2.0 / 3.0 co-simulation importer: an FMU file in, an [`FmuInstance`] out that sets and
//! gets values, steps, saves and restores its state, with every raw pointer and status of the C
//! interface kept inside this crate.
//!
//! ```no_run
//! use std::path::Path;
//! use std::sync::Arc;
//! use slabtrack_fmi_import::{FmuInstance, LoadOptions, StderrHooks};
//!
//! let mut fmu = FmuInstance::load(
//!     "Track",
//!     Path::new("target/fmu/SlabTrack-fmi3.fmu"),
//!     &LoadOptions::default(),
//!     Arc::new(StderrHooks),
//! )?;
//! fmu.enter_initialization_mode(None, 0.0, Some(1.0))?;
//! fmu.exit_initialization_mode()?;
//! fmu.do_step(0.0, 1e-3, false)?;
//! let vr = fmu.model_description().variables[fmu.model_description().find("wheel[1].F").unwrap()].vr;
//! let mut force = [0.0];
//! fmu.get_real(&[vr], &mut force)?;
//! # Ok::<(), slabtrack_fmi_import::ImportError>(())
//! ```
//!
//! # Modules
//!
//! - [`archive`]: unpacking within bounds (entries, bytes, names, file kinds).
//! - [`library_check`]: the shared library is a whole ELF object for this machine before
//!   `dlopen`.
//! - [`model_description`] on [`xml_tree`]: the parts of modelDescription.xml a master needs,
//!   checked against the schemas' types.
//! - `api`: the function tables, typed with the standard's signatures from
//!   `slabtrack-fmi-types`; `logger` (with `logger.c`): the per-instance logger environment.
//! - [`terminals`]: an FMI 3.0 FMU's terminals, checked against its model description.
//! - [`instance`]: [`FmuInstance`], the calls and their statuses; [`hooks`]: what the instance
//!   tells its host ([`InstanceHooks`]: logged messages, calls for a watchdog, the folder it is
//!   unpacked into).
//!
//! # Where the `unsafe` is
//!
//! In `api` (looking up symbols with their FMI types), `logger` (the callbacks the FMU calls,
//! reading the environment pointer and C strings), and [`instance`] (`dlopen` and every call
//! through a function pointer of the FMU). Each block says why it is sound; the workspace denies
//! undocumented unsafe blocks.
//!
//! # Why not `fmi-rs` 0.3.4
//!
//! It is the closest fit (hand-written C types, an importer on libloading), but three things rule
//! out its importer for a long-running master: its FMI 2 importer passes a stack-local
//! `fmi2CallbackFunctions` to `fmi2Instantiate`, which dangles for FMUs that keep the pointer (the
//! FMU SDK template does) — here the struct is boxed and lives as long as the instance; its C
//! logger proxy keeps the user's logger in one global `static` shared by every instance; and its
//! FMI 3 importer writes the instance handle through a pointer obtained from `Arc::as_ptr` (a
//! write through a shared borrow). It would also bring a template engine, a CSV writer and a
//! flex/bison name validator. Its model description reader is fine but adds nothing
//! [`model_description`] does not.

mod api;
pub mod archive;
mod error;
pub mod hooks;
pub mod instance;
pub mod library_check;
mod logger;
pub mod model_description;
mod status;
pub mod terminals;
pub mod xml_tree;

pub use error::ImportError;
pub use hooks::{InstanceHooks, StderrHooks, format_message};
pub use instance::{FmuInstance, LoadOptions, Value};
pub use model_description::{Causality, DataType, FmiVersion, ModelDescription, ModelVariable};
pub use status::FmiStatus;
