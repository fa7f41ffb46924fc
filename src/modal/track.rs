//! The modal track as a [`Track`].

use super::ModalSystem;
use crate::contact::WheelSpring;
use crate::excitation::irregularity::RailSurface;
use crate::params::ContactLaw;
use crate::state::SystemState;
use crate::track::Track;
use crate::{SolveError, StepInfo};

impl Track for ModalSystem {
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
        ModalSystem::n_wheels(self)
    }

    fn n_unknowns(&self) -> usize {
        self.lay.n()
    }

    fn vehicle_unknowns(&self) -> usize {
        self.lay.nv
    }

    fn contact_stiffness(&self) -> f64 {
        ModalSystem::contact_stiffness(self)
    }

    fn length(&self) -> f64 {
        self.track.rail.length
    }

    fn zone_x(&self) -> &[f64] {
        &self.track.zone.x
    }

    fn zone_weight(&self) -> &[f64] {
        &self.track.zone.weight
    }

    fn zone_surface(&self) -> &[f64] {
        &self.track.zone.surface
    }

    fn equilibrate(&mut self, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError> {
        ModalSystem::equilibrate(self, x, z)
    }

    fn equilibrate_loads(&mut self, x: &[f64], loads: &[f64]) -> Result<StepInfo, SolveError> {
        ModalSystem::equilibrate_loads(self, x, loads)
    }

    fn set_extra_load(&mut self, extra: Option<Vec<f64>>) {
        self.extra_load = extra;
    }

    fn mass_damping(&self, a: &[f64], v: &[f64], out: &mut [f64]) {
        ModalSystem::mass_damping(self, a, v, out);
    }

    fn consistent_acceleration(&mut self, x: &[f64], z: Option<&[f64]>) -> Result<(), SolveError> {
        ModalSystem::consistent_acceleration(self, x, z);
        Ok(())
    }

    fn step(&mut self, dt: f64, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError> {
        ModalSystem::step(self, dt, x, z)
    }

    fn prepare(&mut self, dt: f64) -> Result<(), SolveError> {
        self.factor_index(dt).map(|_| ())
    }

    fn static_rail_sensitivity(&mut self, x: &[f64], out: &mut [f64]) -> Result<(), SolveError> {
        ModalSystem::static_rail_sensitivity(self, x, out)
    }

    fn restore(&mut self, state: &SystemState) -> bool {
        ModalSystem::restore(self, state)
    }

    fn rail_displacement(&self, x: f64) -> f64 {
        ModalSystem::rail_displacement(self, x)
    }

    fn wheel_rail_displacement(&self, w: usize, x: f64) -> f64 {
        ModalSystem::wheel_rail_displacement(self, Some(w), x)
    }

    /// K_H while the wheel bears, else zero; the rail under a wheel does not move with its
    /// force in the modal track.
    fn wheel_tangent(&self, x: f64, z: f64) -> (f64, f64) {
        let bears = Track::wheel_contact(self, None, x, z).0 > 0.0;
        (
            if bears {
                ModalSystem::contact_stiffness(self)
            } else {
                0.0
            },
            0.0,
        )
    }

    /// The linear law only.
    fn spring(&self) -> WheelSpring {
        WheelSpring::new(
            ContactLaw::Linear,
            ModalSystem::contact_stiffness(self),
            1.0,
        )
    }

    fn loaded_rail_displacement(&self, x: f64, _load: f64) -> f64 {
        ModalSystem::rail_displacement(self, x) + self.surface.value(x)
    }

    /// F = K_H (z − rail) while positive.
    fn wheel_contact(&self, wheel: Option<usize>, x: f64, z: f64) -> (f64, f64) {
        let u = ModalSystem::wheel_rail_displacement(self, wheel, x);
        ((ModalSystem::contact_stiffness(self) * (z - u)).max(0.0), u)
    }

    fn zone_displacements(&self, out: &mut [f64]) {
        ModalSystem::zone_displacements(self, out);
    }
}
