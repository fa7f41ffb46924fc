//! The exporting side of the FMI boundary: the panic boundary, the call-sequence table, the
//! checks every FMU needs and the model description writer.
//!
//! Both FMUs of the workspace (SlabTrack, RailVehicle) are a [`Model`] implementation plus three
//! macro calls in their own cdylib:
//!
//! ```ignore
//! slabtrack_fmi_export::export_fmi2!(SlabTrackModel);
//! slabtrack_fmi_export::export_fmi3!(SlabTrackModel);
//! slabtrack_fmi_export::export_artifacts!(SlabTrackModel);
//! ```
//!
//! so each shared library carries exactly its own `fmi2*` / `fmi3*` symbols (every function of
//! both standards, Model Exchange and Scheduled Execution ones answering Error) and two FMUs built
//! in one workspace never carry each other's. The symbols are generated from the function lists
//! of `slabtrack-fmi-types` (re-exported as [`types`]), whose ABI test checks them against the
//! standard's headers.
//!
//! # Layers
//!
//! - [`types`]: the C types (the `slabtrack-fmi-types` crate). [`ffi`]: every dereference of a
//!   pointer from the importer (null checks, slices from raw parts, C strings, the importer's
//!   logger). [`handle`]: our instances and FMU states as the importer's pointers, and the
//!   panic boundary. From the top down: `fmi2`/`fmi3` → `handle` → `instance` → `ffi`.
//! - [`fmi2`], [`fmi3`]: the exported bodies, a few lines each, generic over the model; each is an
//!   `unsafe fn` whose `# Safety` is the FMI calling contract (the modules' docs), and each
//!   `unsafe` block says why it is sound (`clippy::undocumented_unsafe_blocks`,
//!   `clippy::missing_safety_doc` and `unsafe_op_in_unsafe_fn` are denied in the workspace).
//! - [`instance`]: one instance in safe Rust; the checks every FMU needs (call sequence via
//!   [`fsm`], value references, types, causality, NaN/inf, min/max, step size, communication
//!   point, guid / instantiationToken) driven by the variable table.
//! - [`model`]: the [`Model`] trait an FMU implements; [`variables`]: its variable table, the one
//!   source of truth from which [`description`] generates both model descriptions and the documentation.
//! - [`config`]: reading and writing `resources/config.toml`, the structural configuration an
//!   FMU is packaged with (one TOML table per FMU, read with serde).
//! - [`terminals`]: the FMI 3.0 `terminalsAndIcons.xml`, one wheel–rail terminal per wheel.
//! - [`status`]: [`Outcome`] (OK/Warning) and [`Failure`] (Discard/Error/Fatal), so `?` works
//!   through the layer and the most severe status wins.
//!
//! # Why our own C types (and not `fmi-rs` / `fmi-sys`)
//!
//! The FMI 2/3 C types are about forty typedefs and two structs, fixed by the standard.
//! `fmi-rs` 0.3.4 is an *importer* toolkit: depending on it would put its dependency tree
//! (askama, csv, libloading, quick-xml, url, zip, and C sources compiled by `cc`) into the build
//! of every FMU for a handful of typedefs, and its enums (`fmi2Status`, `fmi2Type`) are Rust
//! `#[repr(i32)]` enums: an importer passing an out-of-range `fmuType` or an `fmi3Boolean` other
//! than 0/1 into a Rust `enum`/`bool` parameter is undefined behaviour. Here everything that
//! comes *from* the importer is a plain integer (`fmi2Type = c_int`, `fmi3Boolean = u8`) and is
//! checked. `fmi-sys` generates its bindings with bindgen, which needs libclang at build time;
//! its headers are used instead, by the ABI test of `slabtrack-fmi-types`.
//!
//! # Conventions the boundary guarantees
//!
//! - Errors are logged as `"<function>: <what was expected>"` through the importer's logger (FMI 2
//!   with format `"%s"`; a null FMI 3 logger is allowed); nothing is printed to stderr by us.
//!   (A panic still goes through the process's panic hook, which belongs to the host.)
//! - Error returns leave the instance as it was (a bad argument loses nothing); Discard from a
//!   step puts it in StepFailed (FMI 3: StepDiscarded) until a state is restored or it is reset;
//!   Fatal and panics make it unusable (only FreeInstance is accepted).
//! - No global mutable state: every instance owns its logger, model, table and returned strings.

pub mod config;
pub mod description;
pub mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod fsm;
pub mod handle;
pub mod instance;
pub mod model;
pub mod status;
pub mod terminals;
pub mod variables;

/// The FMI C types (the workspace's one definition, shared with the importer).
pub use slabtrack_fmi_types as types;

pub use description::FmiVersion;
pub use instance::Instance;
pub use model::{Model, ModelInfo};
pub use status::{Failure, FmiResult, Outcome, Severity};
pub use variables::{Causality, Initial, VarType, Variability, Variable, VariableTable, wheels};
