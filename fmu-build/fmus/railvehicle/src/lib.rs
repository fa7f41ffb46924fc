//! The RailVehicle co-simulation FMU (FMI 2.0 and FMI 3.0 from one shared library): the
//! 10-DOF-per-car vertical vehicle of the core at constant speed, or, packaged with
//! `vehicle = roll` (RailVehicleRoll), the 17-DOF-per-car roll car on two rails: eight wheels
//! per car, per wheelset front to rear the left wheel then the right (wheel 2j + 1 on the left
//! rail, 2j + 2 on the right, counted from 1), its carbody and bogie roll among the outputs
//! (`carbody.roll`, `bogie[i].roll`, positive left side down) and each FMI 3 terminal naming
//! its wheel's rail.
//!
//! Displacements positive downward, forces positive in compression, SI units. Inputs
//! `wheel[k].F` (contact force, held constant over a communication step) and `wheel[k].rail_z`;
//! in Initialization Mode the wheels are seated on Hertz springs (`VehicleSim::equilibrate`)
//! over a rigid rail (`initialization = static_load`, the default: the outputs in
//! Initialization Mode depend on no input, so one pass of any importer hands the track the
//! final wheel z; SlabTrack's `static_load` start takes the rail's sag into its wheel offsets)
//! or over `wheel[k].rail_z` (`initialization = coupled`, re-solved when rail_z changes, for a
//! master that iterates the coupled initialization). `vehicle.static_wheel_load` is the static
//! load of each wheel for the parameters (the statically determinate load path), the value
//! SlabTrack's `wheel[k].static_load` must have; the first step compares the forces it is
//! given with it and returns a Warning naming both where they differ by more than 1e-6 of the
//! load (a start out of static equilibrium). Outputs the wheel
//! kinematics `wheel[k].x/z/vz` (x from the constant speed: x0 + v t − offset of wheel k, with t
//! the time since the start of the experiment), `carbody.z/a/pitch` and `bogie[i].z/a` (with
//! more than one car: `carbody[c].…`). The number of cars is structural: it is fixed when the
//! FMU is packaged (`slabtrack fmu build --wheels N`, N = 4 × cars) and is therefore not a
//! parameter of the FMU. The outputs depend on the inputs only through the state (no direct
//! feedthrough): a step responds to the forces held over it.
//!
//! Packaged with `coupling = force` (RailVehicleForce) the vehicle owns the contact: inputs the
//! running surface `wheel[k].rail_z` and its velocity `wheel[k].rail_vz`, output its own contact
//! force `wheel[k].F` = law(z − rail_z) (`contact.law`, the track model's `WheelSpring`; 0 off
//! the rail; direct feedthrough from rail_z), the static wheel load until the first step, where
//! the wheels are seated on the rail given; steps by `VehicleSim::advance_on_rail`.

//!
//! # Layout
//!
//! - [`config`]: `resources/config.toml`, the structural configuration and the [`Variant`] it
//!   packages.
//! - [`variables`](mod@variables): the variable table, every variable once with the variants that declare
//!   it; the model descriptions, the documentation's table and docs/fmi.md's are generated
//!   from it.
//! - [`model`]: [`RailVehicleModel`], the core's `VehicleSim` behind the [`Model`] trait.
//! - [`documentation`]: the prose of `documentation/index.html`.
//!
//! [`Model`]: slabtrack_fmi_export::Model

pub mod config;
pub mod documentation;
pub mod model;
pub mod variables;

pub use config::{Config, Variant};
pub use model::{MIN_STEP, RailVehicleModel, RailVehicleState};
pub use variables::*;

slabtrack_fmi_export::export_fmi2!(RailVehicleModel);
slabtrack_fmi_export::export_fmi3!(RailVehicleModel);
slabtrack_fmi_export::export_artifacts!(RailVehicleModel);
