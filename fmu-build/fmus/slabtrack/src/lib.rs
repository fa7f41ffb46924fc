//! The SlabTrack co-simulation FMU (FMI 2.0 and FMI 3.0 from one shared library).
//!
//! Displacements are positive downward, forces positive in compression, SI units, x along the
//! track. Wheel k = 1…N exchanges `wheel[k].x`, `wheel[k].z`, `wheel[k].vz` (inputs) for
//! `wheel[k].F` and `wheel[k].rail_z` (outputs); N is fixed when the FMU is packaged
//! (`slabtrack fmu build --wheels N`) and read from `resources/config.toml` at instantiation.
//!
//! # Semantics of a communication step [t_n, t_n + h]
//!
//! Inside `doStep` the track integrates with its own Δt (`numerics.dt`): `TrackSim::advance`
//! takes uniform substeps ≤ Δt, so communication steps that are not multiples of Δt are exact.
//! The wheels move as
//!
//! ```text
//! x_k(τ) = x_k,n + v_x,k τ        v_x,k = (x_k,n − x_k,n−1) / (t_n − t_n−1)   (secant of the inputs;
//! z_k(τ) = z_k,n + vz_k,n τ                                                  before the first step:
//!                                                                             vehicle.speed)
//! ```
//!
//! After the step the *current wheel kinematics* are the extrapolated end values
//! (x_k,n + v_x,k h, z_k,n + vz_k,n h) until the importer sets new inputs. The outputs are
//! evaluated lazily from the current kinematics on the current track state:
//! `wheel[k].rail_z = u_r(x_k) + r(x_k)` (the rail's deflection plus the irregularity) and
//! `wheel[k].F = F_c(z_k − δ_k − rail_z)` (δ_k the wheel's start offset, below; F_c the contact
//! law of `track.contact_law`: K_H max(0, d) or Hertz's C_H max(0, d)^(3/2)), so `wheel[k].F`
//! follows a newly set `wheel[k].z` immediately (direct feedthrough, declared in the model
//! structure: `wheel[k].F` depends on `wheel[k].z` and `wheel[k].x`, `wheel[k].rail_z` on
//! `wheel[k].x`). An importer that samples outputs *after* setting the inputs of the same
//! communication point (fmpy's container, ecos) sees F consistent with the new z; one that
//! samples *before* (libcosim) sees F at the extrapolated kinematics.
//!
//! # Start state (`initialization`)
//!
//! * `static_load` (default): in Initialization Mode the first output request after the wheel
//!   x or a parameter changed (or ExitInitializationMode) solves the static equilibrium under
//!   gravity with wheel k pressing on the rail at `wheel[k].x` with `wheel[k].static_load`
//!   (`TrackSim::equilibrate_loads`); `wheel[k].z` is not used. The outputs are then
//!   `wheel[k].rail_z` = u_r(x_k) + r(x_k) of that equilibrium and `wheel[k].F` =
//!   `wheel[k].static_load`, and `wheel[k].F` stays the static load until the first step. At
//!   the first `doStep` each wheel's offset δ_k = z_k − (rail_z + d(P_k)) (d(P) the law's
//!   compression under P) is fixed from the z the step starts from, and from then on the contact law is F = F_c(z − δ_k − rail_z). So F(0) = P_k
//!   whatever was exchanged in which order before the first step: the outputs in
//!   Initialization Mode depend on no z, and the offset is taken from the z actually held. A
//!   rigid vertical offset of a wheel changes nothing else, so a vehicle seated on a rigid rail
//!   (as multibody vehicles are equilibrated, and as RailVehicle seats itself under its own
//!   `initialization = static_load`) is then in static equilibrium with the track, provided its
//!   static wheel loads are the `wheel[k].static_load` (default: the default vehicle's,
//!   76 027.5 N).
//! * `coupled`: the first output request in Initialization Mode after inputs were set (or
//!   ExitInitializationMode) solves the static equilibrium with each wheel a Hertz spring
//!   pressed to its `wheel[k].z` (`TrackSim::equilibrate`), re-solved only when inputs or
//!   parameters changed; no offsets. A master that iterates the coupled initialization (as
//!   `slabtrack cosim` does, which sets this) reaches the coupled static equilibrium with it; an
//!   importer that makes one pass does not.
//!
//! # Force coupling (`coupling = force`: SlabTrackForce)
//!
//! The same library packaged with `coupling = force` in `resources/config.toml` is the track of
//! a vehicle that owns the contact: inputs `wheel[k].x` and the contact force `wheel[k].F` (held
//! over a step, `TrackSim::advance_forces`), outputs the running surface `wheel[k].rail_z` and
//! its velocity `wheel[k].rail_vz` where the last step ended (of the state) and the compliance
//! `wheel[i].compliance[j]` = ∂rail_z_i/∂F_j of the last step (`TrackSim::compliance`), also the
//! directional derivatives. Its start is the static equilibrium under the forces given in
//! Initialization Mode; `rail_z.reference = start` (default) subtracts each wheel's surface
//! there. A tensile force is applied and reported once per wheel as a Warning.
//!
//! The FMU state is the core's `TrackState` plus the boundary's own (time, current wheel
//! kinematics, the previous communication point for the secant speed, parameters, mode, the
//! wheel offsets and whether they are fixed), so a
//! restored step repeats bit for bit, also in a fresh instance after (de)serialization.
//!
//! # Layout
//!
//! - [`config`]: `resources/config.toml`, the structural configuration and the [`Variant`] it
//!   packages.
//! - [`variables`](mod@variables): the variable table, every variable once with the variants that declare
//!   it; the model descriptions, the documentation's table and docs/fmi.md's are generated
//!   from it.
//! - [`model`]: [`SlabTrackModel`], the core's `TrackSim` behind the [`Model`] trait.
//! - [`documentation`]: the prose of `documentation/index.html`.
//!
//! [`Model`]: slabtrack_fmi_export::Model

pub mod config;
pub mod documentation;
pub mod model;
pub mod variables;

pub use config::{Config, Variant};
pub use model::{MIN_STEP, SlabTrackModel, SlabTrackState};
pub use variables::*;

slabtrack_fmi_export::export_fmi2!(SlabTrackModel);
slabtrack_fmi_export::export_fmi3!(SlabTrackModel);
slabtrack_fmi_export::export_artifacts!(SlabTrackModel);
