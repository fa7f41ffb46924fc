//! The track system in either discretization, behind one interface.
//!
//! [`System`] is the track on its subgrade (with the vehicle when it is part of the solve) as
//! the solvers above it use it: static equilibrium, the Newmark step with the contact
//! iteration, fields at points and the state. [`Discretization::Fe`] (the default) is the
//! finite-element track of [`crate::fe`], whose cost per step grows linearly with the track's
//! length; [`Discretization::Modal`] is the paper's modal superposition of [`crate::modal`],
//! kept as the reference. Both share the vehicle, the settlement zone's contact points and the
//! contact iteration's rules, so the same scenario means the same physics in either.

use crate::contact::WheelSpring;
use crate::excitation::irregularity::RailSurface;
pub use crate::fe::rails::TWO_RAIL_FORCES;
use crate::fe::rails::TwoRailError;
use crate::fe::{FePoint, FeSystem, TwoRailSystem};
use crate::modal::assembly::TrackModel;
use crate::modal::{ModalSystem, PointShapes};
use crate::params::{Discretization, Scenario};
pub use crate::state::{Beam, SystemState, Wheels};
pub use crate::track::Track;
use crate::vehicle;
use crate::{SolveError, StepInfo};

/// Why the modal track refuses given wheel forces.
pub const MODAL_FORCES: &str = "numerics.discretization = modal: the modal track is driven by wheel \
    kinematics only; force coupling needs numerics.discretization = fe";

/// The track system.
// The two variants are boxed: each is a large struct, moved only when built.
pub enum System {
    /// The paper's modal superposition.
    Modal(Box<ModalSystem>),
    /// Finite elements.
    Fe(Box<FeSystem>),
    /// The roll car on the two-rail finite-element track.
    TwoRail(Box<TwoRailSystem>),
}

/// A point of the track, for reading fields there ([`System::field_at`]).
#[derive(Clone, Debug)]
pub enum Point {
    /// Mode shapes at the point.
    Modal(PointShapes),
    /// Element and shapes at the point.
    Fe(FePoint),
}

impl System {
    /// The discretization behind the system.
    pub fn track(&self) -> &dyn Track {
        match self {
            System::Modal(s) => s.as_ref(),
            System::Fe(s) => s.as_ref(),
            System::TwoRail(s) => s.as_ref(),
        }
    }

    /// The discretization behind the system, mutable.
    pub fn track_mut(&mut self) -> &mut dyn Track {
        match self {
            System::Modal(s) => s.as_mut(),
            System::Fe(s) => s.as_mut(),
            System::TwoRail(s) => s.as_mut(),
        }
    }

    /// Assembles the track of `scenario` in its discretization, with the scenario's vehicle
    /// when `with_vehicle`, for `nw` wheels. With `track.rails = 2` and the vehicle, the roll
    /// car on the two-rail track ([`TwoRailSystem`]; the scenario validated for a passage).
    pub fn new(scenario: &Scenario, with_vehicle: bool, nw: usize) -> Self {
        let vehicle = with_vehicle.then(|| scenario.vehicle_params());
        let numerics = scenario.numerics.resolved(&scenario.track);
        if let (Some(v), 2) = (&vehicle, scenario.track.rails) {
            let mut system =
                TwoRailSystem::new(&scenario.track, &scenario.settlement, v.clone(), &numerics)
                    .expect("a two-rail passage validated");
            *Track::surface_mut(&mut system) = scenario
                .irregularity
                .rail_surface(scenario.track.length(), 2);
            return System::TwoRail(Box::new(system));
        }
        let surface = RailSurface::new(
            scenario.irregularity.profile(scenario.track.length()),
            scenario.irregularity.lead_in,
        );
        let mut system = match numerics.discretization {
            Discretization::Modal => {
                let track = TrackModel::new(&scenario.track, &scenario.settlement, &numerics);
                System::Modal(Box::new(ModalSystem::new(
                    track,
                    vehicle,
                    scenario.track.contact_stiffness,
                    &numerics,
                    nw,
                )))
            }
            Discretization::Fe => System::Fe(Box::new(FeSystem::new(
                &scenario.track,
                &scenario.settlement,
                vehicle,
                &numerics,
                nw,
            ))),
        };
        *system.track_mut().surface_mut() = surface;
        system
    }

    /// The two-rail track of `scenario` (`track.rails = 2`, finite elements) with `nw` wheels
    /// pressed to given displacements and no vehicle ([`TwoRailSystem::pressed`]).
    pub fn two_rail_pressed(scenario: &Scenario, nw: usize) -> Result<Self, TwoRailError> {
        let numerics = scenario.numerics.resolved(&scenario.track);
        let mut system =
            TwoRailSystem::pressed(&scenario.track, &scenario.settlement, &numerics, nw)?;
        *Track::surface_mut(&mut system) = scenario
            .irregularity
            .rail_surface(scenario.track.length(), 2);
        Ok(System::TwoRail(Box::new(system)))
    }

    /// The rail's running surface.
    pub fn surface(&self) -> &RailSurface {
        self.track().surface()
    }

    /// Places the irregularity's lead-in to start at `x` (the leading wheel where a passage
    /// starts).
    pub fn start_lead_in(&mut self, x: f64) {
        let track = self.track_mut();
        track.surface_mut().start_at(Some(x));
        track.state_mut().lead_in = Some(x);
    }

    /// The state.
    pub fn state(&self) -> &SystemState {
        self.track().state()
    }

    /// The state, mutable.
    pub fn state_mut(&mut self) -> &mut SystemState {
        self.track_mut().state_mut()
    }

    /// Number of wheels.
    pub fn n_wheels(&self) -> usize {
        self.track().n_wheels()
    }

    /// The vehicle, when it is part of the system.
    pub fn vehicle(&self) -> Option<&crate::params::VehicleParams> {
        match self {
            System::Modal(m) => m.vehicle.as_ref(),
            System::Fe(f) => f.vehicle.as_ref(),
            System::TwoRail(t) => t.vehicle.as_ref(),
        }
    }

    /// Number of unknowns.
    pub fn n_unknowns(&self) -> usize {
        self.track().n_unknowns()
    }

    /// The wheel–rail contact stiffness K_H, N/m.
    pub fn contact_stiffness(&self) -> f64 {
        self.track().contact_stiffness()
    }

    /// Track length, m.
    pub fn length(&self) -> f64 {
        self.track().length()
    }

    /// Positions of the zone's contact points, m.
    pub fn zone_x(&self) -> &[f64] {
        self.track().zone_x()
    }

    /// Length of the base each of the zone's contact points stands for, m.
    pub fn zone_weight(&self) -> &[f64] {
        self.track().zone_weight()
    }

    /// Settled surface at the zone's contact points, m.
    pub fn zone_surface(&self) -> &[f64] {
        self.track().zone_surface()
    }

    /// Static equilibrium under gravity with the wheels at `x`: on the vehicle when the system
    /// has one and `z` is `None`, pressed by Hertz springs to the displacements `z` otherwise.
    pub fn equilibrate(&mut self, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError> {
        self.track_mut().equilibrate(x, z)
    }

    /// The static equilibrium under gravity with the given wheel loads (N, ≥ 0) on the rail at
    /// `x` instead of Hertz springs; a vehicle in the system is held where it is.
    pub fn equilibrate_loads(&mut self, x: &[f64], loads: &[f64]) -> Result<StepInfo, SolveError> {
        self.track_mut().equilibrate_loads(x, loads)
    }

    /// The static equilibrium of [`System::equilibrate`] set in steady motion at `speed` along
    /// the track ([`System::start`]).
    pub fn start_moving(
        &mut self,
        x: &[f64],
        z: Option<&[f64]>,
        speed: f64,
    ) -> Result<StepInfo, SolveError> {
        let wheels = match z {
            Some(z) => Wheels::Pressed(z),
            None => Wheels::Vehicle,
        };
        self.start(x, wheels, speed)
    }

    /// The static equilibrium of [`System::equilibrate_loads`] set in steady motion at `speed`
    /// ([`System::start`]); a wheel at `x[k]` bears `loads[k]` at the displacement
    /// [`System::loaded_rail_displacement`] + `loads[k]` / K_H.
    pub fn start_moving_loads(
        &mut self,
        x: &[f64],
        loads: &[f64],
        speed: f64,
    ) -> Result<StepInfo, SolveError> {
        self.start(x, Wheels::Loads(loads), speed)
    }

    fn equilibrate_as(&mut self, x: &[f64], wheels: Wheels<'_>) -> Result<StepInfo, SolveError> {
        match wheels {
            Wheels::Vehicle => self.equilibrate(x, None),
            Wheels::Pressed(z) => self.equilibrate(x, Some(z)),
            Wheels::Loads(p) => self.equilibrate_loads(x, p),
        }
    }

    /// The wheels' displacements in the state: the vehicle's, the prescribed ones, or those at
    /// which wheels on the loaded rail bear their loads.
    fn wheel_displacements(&self, x: &[f64], wheels: Wheels<'_>) -> Vec<f64> {
        match wheels {
            Wheels::Vehicle => {
                let v = self.vehicle().expect("wheels on the system's vehicle");
                (0..self.n_wheels())
                    .map(|w| vehicle::wheel_value(vehicle::wheel_dofs(v, w), |i| self.state().q[i]))
                    .collect()
            }
            Wheels::Pressed(z) => z.to_vec(),
            Wheels::Loads(p) => x
                .iter()
                .zip(p)
                .map(|(&xw, &pw)| {
                    self.loaded_rail_displacement(xw, pw) + self.spring().compression(pw)
                })
                .collect(),
        }
    }

    fn set_extra_load(&mut self, extra: Option<Vec<f64>>) {
        self.track_mut().set_extra_load(extra);
    }

    /// The start of a passage at `speed`: the static equilibrium under gravity with the wheels
    /// at `x`, brought to the state in which it moves with the wheels.
    ///
    /// A load moving at speed v carries a deflection q(x, t) = Q(x − v t), so q̇ = v ∂Q/∂x_w and
    /// q̈ = v² ∂²Q/∂x_w² (x_w the wheels' position) and Q solves the static problem with the
    /// inertia and damping of the moving frame as a further load,
    /// K Q = F − M v² ∂²Q/∂x_w² − C v ∂Q/∂x_w. The start takes one step of that fixed point from
    /// the static solution Q₀: the derivatives by central differences over ±1 mm of static
    /// solves with the wheel displacements held (the vehicle starts at rest), Q₁ the static
    /// solve under the further load with the wheels as in the first (the vehicle's statically
    /// determinate loads stay its loads, so F(0) is still the static wheel load), and the track
    /// set moving with q̇ = v ∂Q₀/∂x_w; the accelerations are those the equations of motion give.
    /// (Taking the velocity from the corrected solutions too was tried: it is worse on the
    /// finite-element track, whose fastener-passage harmonics the quasi-static expansion
    /// over-weights.) On the default case at Δt = 1e-4 s the largest |F − P₀|/P₀ in the first
    /// 0.05 s falls from 1.90 % (static start) to 1.18 %, of which 0.83 % is the steady
    /// fastener-passage ripple that no start removes.
    pub fn start(
        &mut self,
        x: &[f64],
        wheels: Wheels<'_>,
        speed: f64,
    ) -> Result<StepInfo, SolveError> {
        if let Some(lead) = x.iter().copied().reduce(f64::max) {
            self.start_lead_in(lead);
        }
        let info = self.equilibrate_as(x, wheels)?;
        if speed == 0.0 {
            return Ok(info);
        }
        const DELTA: f64 = 1e-3;
        let q0 = self.state().clone();
        let zw = self.wheel_displacements(x, wheels);
        // Central differences, or one-sided ones of the same order where a wheel stands within
        // DELTA of a track end (a shifted wheel off the track would see no rail).
        let length = self.length();
        let first = x.iter().copied().fold(f64::INFINITY, f64::min);
        let last = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let side = if first - DELTA < 0.0 {
            1.0
        } else if last + DELTA > length {
            -1.0
        } else {
            0.0
        };
        let n = q0.q.len();
        let nv = self.vehicle_unknowns();
        let mut shifted = |dx: f64| -> Result<Vec<f64>, SolveError> {
            let xs: Vec<f64> = x.iter().map(|&xi| xi + dx).collect();
            self.restore(&q0);
            self.equilibrate(&xs, Some(&zw))?;
            Ok(self.state().q.clone())
        };
        let mut d1 = vec![0.0; n];
        let mut d2 = vec![0.0; n];
        if side == 0.0 {
            let q_plus = shifted(DELTA)?;
            let q_minus = shifted(-DELTA)?;
            for i in nv..n {
                d1[i] = -speed * (q_plus[i] - q_minus[i]) / (2.0 * DELTA);
                d2[i] = -speed * speed * (q_plus[i] - 2.0 * q0.q[i] + q_minus[i]) / (DELTA * DELTA);
            }
        } else {
            // h = ±DELTA: Q' ≈ (−3 Q₀ + 4 Q(h) − Q(2h)) / 2h, Q'' ≈ (Q₀ − 2 Q(h) + Q(2h)) / h².
            let h = side * DELTA;
            let q1 = shifted(h)?;
            let q2 = shifted(2.0 * h)?;
            for i in nv..n {
                d1[i] = -speed * (-3.0 * q0.q[i] + 4.0 * q1[i] - q2[i]) / (2.0 * h);
                d2[i] = -speed * speed * (q0.q[i] - 2.0 * q1[i] + q2[i]) / (h * h);
            }
        }
        self.restore(&q0);
        let mut extra = vec![0.0; n];
        self.track().mass_damping(&d2, &d1, &mut extra);
        for e in &mut extra[..nv] {
            *e = 0.0;
        }
        self.set_extra_load(Some(extra));
        let corrected = self.equilibrate_as(x, wheels);
        self.set_extra_load(None);
        corrected?;
        let s = self.state_mut();
        for i in nv..n {
            s.v[i] = -d1[i];
        }
        let za = match wheels {
            Wheels::Vehicle => None,
            Wheels::Pressed(z) => Some(z.to_vec()),
            Wheels::Loads(_) => Some(self.wheel_displacements(x, wheels)),
        };
        self.track_mut().consistent_acceleration(x, za.as_deref())?;
        Ok(info)
    }

    /// Unknowns of the vehicle (first in the state; 0 without a vehicle).
    pub fn vehicle_unknowns(&self) -> usize {
        self.track().vehicle_unknowns()
    }

    /// One Newmark step of `dt` to wheel positions `x` at its end (and the prescribed wheel
    /// displacements `z` at its end when the system has no vehicle).
    pub fn step(&mut self, dt: f64, x: &[f64], z: Option<&[f64]>) -> Result<StepInfo, SolveError> {
        self.track_mut().step(dt, x, z)
    }

    /// Factors the effective matrix of a step of `dt` now, so that the first step of that size
    /// does no more work than any other ([`Track::prepare`]).
    pub fn prepare(&mut self, dt: f64) -> Result<(), SolveError> {
        self.track_mut().prepare(dt)
    }

    /// One Newmark step of `dt` under the wheel forces `loads` (N, compression positive) held
    /// over it, the wheels at `x` at its end (a track without a vehicle; finite elements only).
    pub fn step_loads(
        &mut self,
        dt: f64,
        x: &[f64],
        loads: &[f64],
    ) -> Result<StepInfo, SolveError> {
        match self {
            System::Modal(_) => Err(SolveError::Unsupported(MODAL_FORCES)),
            System::Fe(s) => s.step_loads(dt, x, loads),
            System::TwoRail(_) => Err(SolveError::Unsupported(TWO_RAIL_FORCES)),
        }
    }

    /// The track's compliance at the wheels at `x` under loads held over a step of `dt`
    /// (`None`: static), row-major n × n, m/N ([`crate::fe::FeSystem::load_compliance`]).
    pub fn load_compliance(
        &mut self,
        dt: Option<f64>,
        x: &[f64],
        out: &mut [f64],
    ) -> Result<(), SolveError> {
        match self {
            System::Modal(_) => Err(SolveError::Unsupported(MODAL_FORCES)),
            System::Fe(s) => s.load_compliance(dt, x, out),
            System::TwoRail(_) => Err(SolveError::Unsupported(TWO_RAIL_FORCES)),
        }
    }

    /// ∂u_r(x_i)/∂z_j (row-major n × n) in the static state with the bearing wheels as springs.
    pub fn static_rail_sensitivity(
        &mut self,
        x: &[f64],
        out: &mut [f64],
    ) -> Result<(), SolveError> {
        self.track_mut().static_rail_sensitivity(x, out)
    }

    /// Restores a state of the same shape; false when the shape differs.
    pub fn restore(&mut self, state: &SystemState) -> bool {
        self.track_mut().restore(state)
    }

    /// Rail displacement at `x`, m.
    pub fn rail_displacement(&self, x: f64) -> f64 {
        self.track().rail_displacement(x)
    }

    /// Rail displacement under wheel `w` at `x` with its force of the last solve, m.
    pub fn wheel_rail_displacement(&self, w: usize, x: f64) -> f64 {
        self.track().wheel_rail_displacement(w, x)
    }

    /// ∂F/∂z and ∂rail_z/∂z of a wheel at (x, z) with the track's unknowns held: the contact
    /// law's tangent (in series with the rail's element interior under finite elements, whose
    /// deflection c F moves the rail under the wheel by c ∂F/∂z); zero off the rail.
    pub fn wheel_tangent(&self, x: f64, z: f64) -> (f64, f64) {
        self.track().wheel_tangent(x, z)
    }

    /// The wheel–rail contact law (the modal track takes the linear one only).
    pub fn spring(&self) -> WheelSpring {
        self.track().spring()
    }

    /// The running surface under a wheel at `x` pressing with `load`, m: the rail, the
    /// irregularity and, with finite elements, the deflection of the rail's element interior
    /// under the load.
    pub fn loaded_rail_displacement(&self, x: f64, load: f64) -> f64 {
        self.track().loaded_rail_displacement(x, load)
    }

    /// Contact force of a wheel at (x, z) on the current rail, N, and the rail's displacement
    /// under it, m (F = K_H (z − rail) while positive, or Hertz's law); `wheel` is the system's
    /// wheel standing there, `None` for a wheel that is not one of the system's.
    pub fn wheel_contact(&self, wheel: Option<usize>, x: f64, z: f64) -> (f64, f64) {
        self.track().wheel_contact(wheel, x, z)
    }

    /// Where `x` sits, for [`System::field_at`].
    pub fn point(&self, x: f64) -> Point {
        match self {
            System::Modal(s) => Point::Modal(s.point_shapes(x)),
            System::Fe(s) => Point::Fe(s.point(x)),
            System::TwoRail(s) => Point::Fe(s.point(x)),
        }
    }

    /// Value of a beam's field at `p` from the generalised vector `v` (displacements,
    /// velocities or accelerations).
    pub fn field_at(&self, p: &Point, block: Beam, v: &[f64]) -> f64 {
        match (self, p) {
            (System::Modal(s), Point::Modal(p)) => s.field_at(p, block, v),
            (System::Fe(s), Point::Fe(p)) => s.field_at(p, block, v),
            (System::TwoRail(s), Point::Fe(p)) => s.centre_field(p, block, v),
            _ => panic!("a point of the other discretization"),
        }
    }

    /// Base displacement at the zone points (into `out`), m.
    pub fn zone_displacements(&self, out: &mut [f64]) {
        self.track().zone_displacements(out)
    }
}
