//! Vehicle – CRTS I slab track – subgrade dynamics under uneven subgrade settlement.
//!
//! A vertical (x–z) model after Duan, Hu, Bian and Jiang: a train of multi-rigid-body cars at
//! constant speed on a rail, discrete fasteners, slabs, a CA mortar layer, a concrete base and a
//! Kelvin subgrade, integrated by Newmark-β from the static equilibrium under gravity. A cosine
//! settlement trough is supported by one of three patterns ([`Pattern`]); the partial-contact
//! one is solved by the trial-iterate contact algorithm in every time step. The beams are
//! discretized by finite elements ([`fe`], the default: cost linear in the track's length) or by
//! the paper's modal superposition ([`modal`], the reference), behind one [`system::System`].
//!
//! Sign convention: displacements positive downward, forces positive in compression, SI units,
//! x along the track in the direction of travel.
//!
//! - [`Coupled`]: vehicle and track solved together (the monolithic solver).
//! - [`TrackSim`]: the track alone, driven by prescribed wheel kinematics (the SlabTrack FMU).
//! - [`VehicleSim`]: the vehicle alone, driven by wheel–rail forces (the RailVehicle FMU).
//! - [`Scenario`]: every parameter, with one registry of names, units, ranges and sources
//!   ([`params`]).
//!
//! Where things are: [`params`] (parameters and scenario files), [`system`] (the discretization
//! facade and the start of a passage), [`fe`] and [`modal`] (the two discretizations),
//! [`contact`] (the contact rules and the interface solver of the modal system), [`vehicle`],
//! [`newmark`], [`track_sim`], [`coupled`].

#![forbid(unsafe_code)]
// Index loops mirror the matrix notation of the equations (q_i, G_ij) and walk several
// arrays in step; iterator chains would hide that.
#![allow(clippy::needless_range_loop)]

pub mod contact;
pub mod coupled;
pub mod excitation;
pub mod fe;
pub mod modal;
pub mod newmark;
pub mod outputs;
pub mod params;
pub mod state;
pub mod structure;
pub mod summary;
pub mod system;
pub mod track;
pub mod track_sim;
pub mod vehicle;

pub use coupled::{Coupled, RunResult};
pub use params::{
    ContactLaw, Discretization, ParamError, ParamKind, ParamSpec, Pattern, RailTheory, Scenario,
    ScenarioError, Spectrum, VehicleModel,
};
pub use summary::Summary;
pub use track_sim::{Probe, TrackOutputs, TrackSim, TrackState};
pub use vehicle::{RailMotion, VehicleOutputs, VehicleSim, VehicleState};

use serde::{Deserialize, Serialize};

/// Nominal magnitudes of the wheel–rail interface quantities, declared by the FMUs so that an
/// importer scaling its residuals by them asks for a sensible absolute accuracy.
pub mod nominal {
    /// Wheel position along the track, m.
    pub const POSITION: f64 = 10.0;
    /// Wheel and rail vertical displacement, m.
    pub const DISPLACEMENT: f64 = 1e-3;
    /// Wheel vertical velocity, m/s.
    pub const VELOCITY: f64 = 1e-2;
    /// Wheel–rail force, N.
    pub const FORCE: f64 = 1e5;
}

/// Kinematics of one wheel on the rail.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WheelInput {
    /// Longitudinal position, m.
    pub x: f64,
    /// Vertical displacement, m (downward).
    pub z: f64,
    /// Vertical velocity, m/s.
    pub vz: f64,
}

/// What a solve did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StepInfo {
    /// Contact iterations (interface solves) of the step, the most of any substep.
    pub iterations: u32,
    /// Last change of the interface displacements between iterations, m (the paper's e).
    pub residual: f64,
    /// Zone points in contact at the end.
    pub contact_points: usize,
    /// Time steps taken.
    pub substeps: u32,
    /// Solves whose contact problem needed the semismooth Newton fallback after the paper's
    /// trial-iterate rule did not settle.
    #[serde(default)]
    pub fallbacks: u32,
}

impl StepInfo {
    /// Combines the information of consecutive steps: the worst of each.
    pub fn merge(&mut self, other: &StepInfo) {
        self.iterations = self.iterations.max(other.iterations);
        self.residual = self.residual.max(other.residual);
        self.contact_points = other.contact_points;
        self.substeps += other.substeps;
        self.fallbacks += other.fallbacks;
    }
}

/// A model that cannot be built or restored.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// A parameter is out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A saved state does not fit this model.
    #[error("the state holds {found} unknowns, this model has {expected}")]
    StateShape {
        /// Unknowns of the model.
        expected: usize,
        /// Unknowns in the state.
        found: usize,
    },
    /// The assembled matrices are not positive definite (parameters far outside their use).
    #[error("the track's matrices are not positive definite: {0}")]
    Singular(SolveError),
}

/// A time step or an equilibrium that failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The contact iteration hit its cap.
    #[error(
        "contact iteration did not converge in {iterations} iterations (last displacement change {residual:e} m)"
    )]
    ContactNotConverged {
        /// Iterations done.
        iterations: u32,
        /// Last change of the interface displacements, m.
        residual: f64,
    },
    /// A step size that is not positive and finite.
    #[error("step size {0} s: must be positive and finite")]
    BadStep(f64),
    /// An input that is not finite.
    #[error("{what} = {value}: must be finite")]
    BadInput {
        /// The input's name.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A wheel–rail force that is not finite.
    #[error("wheel {wheel}: force F = {value} N: must be finite")]
    WheelForce {
        /// Wheel number, 1-based.
        wheel: usize,
        /// The force given, N.
        value: f64,
    },
    /// What the chosen discretization does not do.
    #[error("{0}")]
    Unsupported(&'static str),
    /// A wheel outside the modelled track.
    #[error("wheel {wheel} at x = {x} m: must be on the track, 0 to {length} m")]
    OffTrack {
        /// Wheel number, 1-based.
        wheel: usize,
        /// Its position, m.
        x: f64,
        /// Track length, m.
        length: f64,
    },
    /// A wheel that does not bear on the rail in static equilibrium.
    #[error("wheel {wheel} does not bear on the rail in static equilibrium (force {force} N)")]
    WheelLiftOff {
        /// Wheel number, 1-based.
        wheel: usize,
        /// The force it would carry, N.
        force: f64,
    },
    /// A matrix that should be positive definite is not.
    #[error("the effective matrix is not positive definite")]
    NotPositiveDefinite,
    /// A failure in one step of a run, with where it happened.
    #[error("step {step} (t = {time} s): {cause}")]
    InStep {
        /// The step, 1-based.
        step: usize,
        /// Time at the end of the step, s.
        time: f64,
        /// What failed.
        cause: Box<SolveError>,
    },
}
