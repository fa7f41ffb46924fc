//! The library behind the `slabtrack` command: the subcommands (solve, fmu, cosim, scope,
//! allowable, bench) and the report writer. The co-simulation master and the FMU importer are
//! the `slabtrack-cosim` and `slabtrack-fmi-import` crates, the studies the `slabtrack-studies`
//! crate; this crate is their command-line front end: it parses the arguments, runs them and
//! writes the files.
//!
//! It is a library so that its integration tests reach the code they test by its path, as
//! `main.rs` does.

pub mod allowable;
pub mod bench;
pub mod calibrate;
pub mod compatibility;
pub mod cosim;
pub mod fmu_package;
pub mod interrupt;
pub mod loaded_point;
pub mod receptance;
pub mod report;
pub mod scope;
pub mod solve;
