//! The finite-element track as a [`Track`].

use super::FeSystem;
use super::chain::B;
use crate::contact::WheelSpring;
use crate::excitation::irregularity::RailSurface;
use crate::state::SystemState;
use crate::track::Track;
use crate::{SolveError, StepInfo};

impl Track for FeSystem {
    fn surface(&self) -> &RailSurface {
        &self.surface
    }

    fn surface_mut(&mut self) -> &mut RailSurface {
        &mut self.surface
    }

    fn state(&self) -> &SystemState {
        &self.state
    }

    fn state_mut(&mut self) -> &mut SystemState {
        &mut self.state
    }

    fn n_wheels(&self) -> usize {
        FeSystem::n_wheels(self)
    }

    fn n_unknowns(&self) -> usize {
        self.n()
    }

    fn vehicle_unknowns(&self) -> usize {
        self.n() - self.mesh.nodes() * B
    }

    fn contact_stiffness(&self) -> f64 {
        FeSystem::contact_stiffness(self)
    }

    fn length(&self) -> f64 {
        FeSystem::length(self)
    }

    fn zone_x(&self) -> &[f64] {
        &self.zone.x
    }

    fn zone_weight(&self) -> &[f64] {
        &self.zone.weight
    }

    fn zone_surface(&self) -> &[f64] {
        &self.zone.surface
    }

    fn equilibrate(&mut self, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError> {
        FeSystem::equilibrate(self, x, z)
    }

    fn equilibrate_loads(&mut self, x: &[f64], loads: &[f64]) -> Result<StepInfo, SolveError> {
        FeSystem::equilibrate_loads(self, x, loads)
    }

    fn set_extra_load(&mut self, extra: Option<Vec<f64>>) {
        self.extra_load = extra;
    }

    fn mass_damping(&self, a: &[f64], v: &[f64], out: &mut [f64]) {
        FeSystem::mass_damping(self, a, v, out);
    }

    fn consistent_acceleration(&mut self, x: &[f64], z: Option<&[f64]>) -> Result<(), SolveError> {
        FeSystem::consistent_acceleration(self, x, z)
    }

    fn step(&mut self, dt: f64, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError> {
        FeSystem::step(self, dt, x, z)
    }

    fn prepare(&mut self, dt: f64) -> Result<(), SolveError> {
        self.factor_index(dt).map(|_| ())
    }

    fn static_rail_sensitivity(&mut self, x: &[f64], out: &mut [f64]) -> Result<(), SolveError> {
        FeSystem::static_rail_sensitivity(self, x, out)
    }

    fn restore(&mut self, state: &SystemState) -> bool {
        FeSystem::restore(self, state)
    }

    fn rail_displacement(&self, x: f64) -> f64 {
        FeSystem::rail_displacement(self, x)
    }

    fn wheel_rail_displacement(&self, w: usize, x: f64) -> f64 {
        FeSystem::wheel_rail_displacement(self, w, x)
    }

    /// The contact law's tangent in series with the rail's element interior, whose deflection
    /// c F moves the rail under the wheel by c ∂F/∂z; zero off the rail.
    fn wheel_tangent(&self, x: f64, z: f64) -> (f64, f64) {
        // rail_z = u + c F: ∂rail_z/∂z = c κ = 1 − κ/k with k the contact's own tangent.
        let kappa = self.wheel_stiffness(x, z);
        if kappa == 0.0 {
            return (0.0, 0.0);
        }
        let (f, _) = FeSystem::wheel_contact(self, x, z);
        (
            kappa,
            1.0 - kappa / FeSystem::spring(self).contact_tangent(f),
        )
    }

    fn spring(&self) -> WheelSpring {
        *FeSystem::spring(self)
    }

    /// The rail, the irregularity and the deflection of the rail's element interior under the
    /// load.
    fn loaded_rail_displacement(&self, x: f64, load: f64) -> f64 {
        FeSystem::loaded_rail_displacement(self, x, load)
    }

    /// The same for any wheel: the interior deflection is that of the force found.
    fn wheel_contact(&self, _wheel: Option<usize>, x: f64, z: f64) -> (f64, f64) {
        FeSystem::wheel_contact(self, x, z)
    }

    fn zone_displacements(&self, out: &mut [f64]) {
        FeSystem::zone_displacements(self, out);
    }
}
