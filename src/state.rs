//! The state of the track system and the words its solvers share: the state a restart needs
//! ([`SystemState`]), which beam a field belongs to ([`Beam`]) and how the wheels act on the
//! track in a solve ([`Wheels`]).
//!
//! A leaf of the crate: it uses no other module, so the system and both discretizations take
//! these types from here without depending on one another.

/// Displacements, velocities, accelerations and the contact sets: everything a restart needs.
#[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SystemState {
    /// Time, s.
    pub time: f64,
    /// Generalised displacements.
    pub q: Vec<f64>,
    /// Generalised velocities.
    pub v: Vec<f64>,
    /// Generalised accelerations.
    pub a: Vec<f64>,
    /// Active zone points.
    pub zone_active: Vec<bool>,
    /// Wheels in contact.
    pub wheel_active: Vec<bool>,
    /// Zone forces of the last solve, N.
    pub zone_force: Vec<f64>,
    /// Wheel forces of the last solve, N.
    pub wheel_force: Vec<f64>,
    /// Where the rail's irregularity starts to rise (the leading wheel at the start), m;
    /// `None` before a passage starts.
    pub lead_in: Option<f64>,
}

impl SystemState {
    /// The state before any solve: `n` unknowns at zero, at time zero, its `nz` zone
    /// points off and its `nw` wheels in contact, every force zero, no passage started.
    pub fn zeroed(n: usize, nz: usize, nw: usize) -> Self {
        Self {
            time: 0.0,
            q: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            zone_active: vec![false; nz],
            wheel_active: vec![true; nw],
            zone_force: vec![0.0; nz],
            wheel_force: vec![0.0; nw],
            lead_in: None,
        }
    }

    /// Whether `other` has this state's shape (the same unknowns, zone points and wheels).
    pub fn same_shape(&self, other: &SystemState) -> bool {
        self.q.len() == other.q.len()
            && self.v.len() == other.v.len()
            && self.a.len() == other.a.len()
            && self.zone_active.len() == other.zone_active.len()
            && self.wheel_active.len() == other.wheel_active.len()
            && self.zone_force.len() == other.zone_force.len()
            && self.wheel_force.len() == other.wheel_force.len()
    }
}

impl Clone for SystemState {
    fn clone(&self) -> Self {
        Self {
            time: self.time,
            q: self.q.clone(),
            v: self.v.clone(),
            a: self.a.clone(),
            zone_active: self.zone_active.clone(),
            wheel_active: self.wheel_active.clone(),
            zone_force: self.zone_force.clone(),
            wheel_force: self.wheel_force.clone(),
            lead_in: self.lead_in,
        }
    }

    /// Field by field, reusing the vectors' storage: saving the state before a step allocates
    /// nothing.
    fn clone_from(&mut self, source: &Self) {
        self.time = source.time;
        self.q.clone_from(&source.q);
        self.v.clone_from(&source.v);
        self.a.clone_from(&source.a);
        self.zone_active.clone_from(&source.zone_active);
        self.wheel_active.clone_from(&source.wheel_active);
        self.zone_force.clone_from(&source.zone_force);
        self.wheel_force.clone_from(&source.wheel_force);
        self.lead_in = source.lead_in;
    }
}

/// Which beam a field belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Beam {
    /// The rail.
    Rail,
    /// The slab under the point.
    Slab,
    /// The concrete base.
    Base,
}

/// How the wheels act on the track in a solve.
#[derive(Clone, Copy, Debug)]
pub enum Wheels<'a> {
    /// On the vehicle's wheelsets through Hertz springs (the system has a vehicle).
    Vehicle,
    /// Hertz springs pressed to the given wheel displacements.
    Pressed(&'a [f64]),
    /// The given forces on the rail.
    Loads(&'a [f64]),
}
