//! [`Track`]: what a discretization of the track on its subgrade offers the solvers above it
//! — the finite-element track ([`crate::fe::FeSystem`]) and the modal one
//! ([`crate::modal::ModalSystem`]) implement it, and [`crate::system::System`] holds either.
//!
//! One method per method of [`crate::system::System`] that the two discretizations answer
//! each in their own way; the start of a passage, which both share, is written once in
//! `System` on top of them. Displacements positive downward, forces positive in compression.

use crate::contact::WheelSpring;
use crate::excitation::irregularity::RailSurface;
use crate::state::SystemState;
use crate::{SolveError, StepInfo};

/// A discretized track (with the vehicle when it is part of the solve).
pub trait Track {
    /// The rail's running surface.
    fn surface(&self) -> &RailSurface;

    /// The rail's running surface, mutable.
    fn surface_mut(&mut self) -> &mut RailSurface;

    /// The state.
    fn state(&self) -> &SystemState;

    /// The state, mutable.
    fn state_mut(&mut self) -> &mut SystemState;

    /// Number of wheels.
    fn n_wheels(&self) -> usize;

    /// Number of unknowns.
    fn n_unknowns(&self) -> usize;

    /// Unknowns of the vehicle (first in the state; 0 without a vehicle).
    fn vehicle_unknowns(&self) -> usize;

    /// The wheel–rail contact stiffness K_H, N/m.
    fn contact_stiffness(&self) -> f64;

    /// Track length, m.
    fn length(&self) -> f64;

    /// Positions of the zone's contact points, m.
    fn zone_x(&self) -> &[f64];

    /// Length of the base each of the zone's contact points stands for, m.
    fn zone_weight(&self) -> &[f64];

    /// Settled surface at the zone's contact points, m.
    fn zone_surface(&self) -> &[f64];

    /// Static equilibrium under gravity with the wheels at `x`: on the vehicle when the system
    /// has one and `z` is `None`, pressed by Hertz springs to the displacements `z` otherwise.
    fn equilibrate(&mut self, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError>;

    /// The static equilibrium under gravity with the given wheel loads (N, ≥ 0) on the rail at
    /// `x` instead of Hertz springs; a vehicle in the system is held where it is.
    fn equilibrate_loads(&mut self, x: &[f64], loads: &[f64]) -> Result<StepInfo, SolveError>;

    /// A further static load on the unknowns for the next equilibria (the start's moving-frame
    /// correction); `None` removes it.
    fn set_extra_load(&mut self, extra: Option<Vec<f64>>);

    /// `out` = M `a` + C `v` (the inertia and damping of the moving frame).
    fn mass_damping(&self, a: &[f64], v: &[f64], out: &mut [f64]);

    /// The accelerations the equations of motion give in the current state, the wheels on the
    /// vehicle or (with `z`) pressed to `z`.
    fn consistent_acceleration(&mut self, x: &[f64], z: Option<&[f64]>) -> Result<(), SolveError>;

    /// One Newmark step of `dt` to wheel positions `x` at its end (and the prescribed wheel
    /// displacements `z` at its end when the system has no vehicle).
    fn step(&mut self, dt: f64, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError>;

    /// Forms and factors the effective matrix of a step of `dt` now rather than in the first
    /// step of that size (the same matrix and factor that step would form): a caller stepping
    /// in real time takes the factorization out of its step loop.
    fn prepare(&mut self, dt: f64) -> Result<(), SolveError>;

    /// ∂u_r(x_i)/∂z_j (row-major n × n) in the static state with the bearing wheels as springs.
    fn static_rail_sensitivity(&mut self, x: &[f64], out: &mut [f64]) -> Result<(), SolveError>;

    /// Restores a state of the same shape; false when the shape differs.
    fn restore(&mut self, state: &SystemState) -> bool;

    /// Rail displacement at `x`, m.
    fn rail_displacement(&self, x: f64) -> f64;

    /// Rail displacement under wheel `w` at `x` with its force of the last solve, m.
    fn wheel_rail_displacement(&self, w: usize, x: f64) -> f64;

    /// ∂F/∂z and ∂rail_z/∂z of a wheel at (x, z) with the track's unknowns held.
    fn wheel_tangent(&self, x: f64, z: f64) -> (f64, f64);

    /// The wheel–rail contact law.
    fn spring(&self) -> WheelSpring;

    /// The running surface under a wheel at `x` pressing with `load`, m.
    fn loaded_rail_displacement(&self, x: f64, load: f64) -> f64;

    /// Contact force of a wheel at (x, z) on the current rail, N, and the rail's displacement
    /// under it, m; `wheel` is the system's wheel standing there, `None` for a wheel that is
    /// not one of the system's.
    fn wheel_contact(&self, wheel: Option<usize>, x: f64, z: f64) -> (f64, f64);

    /// Base displacement at the zone points (into `out`), m.
    fn zone_displacements(&self, out: &mut [f64]);
}
