//! Scenario parameters: the vehicle, the track, the settlement, the numerics and the run.
//!
//! Every value is in SI units. [`Scenario::default`] is the default preset (one rail, half of the
//! track cross-section and half of a CRH3/Velaro-type car); each field's doc gives its meaning,
//! unit, default, source and valid range. The same parameters are reachable by name through
//! [`Scenario::specs`], [`Scenario::get`] and [`Scenario::set`], which is what the FMUs, the TOML
//! loader and the command line use, so that a parameter has one name everywhere: a scenario file
//! is TOML whose tables follow the dotted names (`[subgrade] stiffness = 2.85e8` is
//! `subgrade.stiffness`, `[vehicle.carbody] mass = 23900` is `vehicle.carbody.mass`).
//!
//! A passage ([`Scenario::validate_passage`]) also has a bounded length: at most [`MAX_STEPS`]
//! time steps, so that a speed near zero or a tiny step is refused before any work instead of
//! running for ever.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

pub use crate::excitation::irregularity::Spectrum;

mod file;
mod registry;
mod validate;

pub use file::{
    CONTACT_LAW, DISCRETIZATION, IRREGULARITY_FILE, MAX_SCENARIO_BYTES, PATTERN, RAIL_THEORY,
    SETTLEMENT_FILE, SETTLEMENT_START, SLAB_COUNT, SPECTRUM, ScenarioError, ScenarioFile,
    TEXT_PARAMETERS, VEHICLE_MODEL,
};
pub use registry::{ParamError, ParamKind, ParamSpec, number};
pub use validate::{sig_down, sig_up};

/// Most time steps one run may take: a passage of `slabtrack solve` (its length over
/// `vehicle.speed` × `numerics.dt`) and a co-simulation (its time span over the communication
/// step). Ten million steps are 5000 s of simulated time at the default Δt = 5e-4 s, minutes
/// of computing and gigabytes of time series; a run that needs more is almost always a speed or
/// a step given in the wrong unit.
pub const MAX_STEPS: f64 = 1e7;

/// Gravitational acceleration, m/s².
pub const GRAVITY: f64 = 9.81;

/// Bounds of the wheel–rail interface quantities the models represent; the FMUs refuse values
/// outside them as they refuse NaN.
pub mod interface {
    /// Largest wheel or rail vertical displacement, m: three times the deepest trough the model
    /// takes (`settlement.depth` ≤ 0.3 m) with the track's own deflection of millimetres. Beyond
    /// it the small-displacement (linear) track does not hold.
    pub const DISPLACEMENT_MAX: f64 = 1.0;
    /// Largest wheel vertical velocity, m/s: a wheel following the rail moves vertically at
    /// most at the running speed (`vehicle.speed` ≤ 150 m/s) times the rail's slope, which
    /// stays far below 1.
    pub const VELOCITY_MAX: f64 = 150.0;
    /// Largest wheel–rail force, N: the stiffest Hertz spring the model takes
    /// (`contact.stiffness` ≤ 1e11 N/m) pressed by the largest displacement.
    pub const FORCE_MAX: f64 = 1e11;
}

/// How the subgrade supports the concrete base inside the settlement zone.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Pattern {
    /// Bilateral Kelvin support measured from the settled surface: the track is glued to the
    /// trough (the conventional model).
    Contact,
    /// No support inside the zone: the track spans the trough.
    Gapped,
    /// Unilateral support where the base reaches the settled surface, solved by the trial-iterate
    /// contact algorithm in every time step.
    #[default]
    Partial,
}

impl Pattern {
    /// The three patterns, in the order of the FMI enumeration (1, 2, 3).
    pub const ALL: [Pattern; 3] = [Pattern::Contact, Pattern::Gapped, Pattern::Partial];

    /// The lower-case name used in files, on the command line and in the FMUs.
    pub fn as_str(self) -> &'static str {
        match self {
            Pattern::Contact => "contact",
            Pattern::Gapped => "gapped",
            Pattern::Partial => "partial",
        }
    }
}

impl fmt::Display for Pattern {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Pattern {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Pattern::ALL
            .into_iter()
            .find(|p| p.as_str() == s)
            .ok_or_else(|| {
                format!("unknown settlement pattern '{s}': expected contact, gapped or partial")
            })
    }
}

/// Which vehicle model runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VehicleModel {
    /// The plane half car on one rail: 10 degrees of freedom per car, four wheels.
    #[default]
    Vertical,
    /// The full car with roll on two rails: 17 degrees of freedom per car, eight wheels.
    Roll,
}

impl VehicleModel {
    /// Both, in the order of the FMI enumeration (1, 2).
    pub const ALL: [VehicleModel; 2] = [VehicleModel::Vertical, VehicleModel::Roll];

    /// The lower-case name used in files, on the command line and in the FMUs.
    pub fn as_str(self) -> &'static str {
        match self {
            VehicleModel::Vertical => "vertical",
            VehicleModel::Roll => "roll",
        }
    }
}

impl fmt::Display for VehicleModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for VehicleModel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        VehicleModel::ALL
            .into_iter()
            .find(|m| m.as_str() == s)
            .ok_or_else(|| format!("unknown vehicle model '{s}': expected vertical or roll"))
    }
}

/// The vehicle: per car a carbody (bounce, pitch), two bogies (bounce, pitch) and four wheelsets
/// (bounce), for one rail (half of the car); or, with [`VehicleModel::Roll`], the full car built
/// from the same half-car values with the roll of each body besides ([`crate::vehicle`]). Defaults: ICE3/Velaro E (AVE S103) coach after
/// Goicolea 2014; CRH3 is a Velaro variant. Each field's default, range and source: the
/// registry ([`Scenario::specs`]).
#[derive(Clone, Debug, PartialEq)]
pub struct VehicleParams {
    /// The model: the vertical half car (default) or the roll car.
    pub model: VehicleModel,
    /// Number of cars, 1 to 8.
    pub cars: usize,
    /// Carbody mass (half car), kg.
    pub carbody_mass: f64,
    /// Carbody pitch inertia (half car), kg·m².
    pub carbody_inertia: f64,
    /// Bogie frame mass (half), kg.
    pub bogie_mass: f64,
    /// Bogie pitch inertia (half), kg·m².
    pub bogie_inertia: f64,
    /// Wheelset mass (half), kg.
    pub wheelset_mass: f64,
    /// Primary suspension stiffness per wheel, N/m.
    pub primary_stiffness: f64,
    /// Primary suspension damping per wheel, N·s/m.
    pub primary_damping: f64,
    /// Secondary suspension stiffness per bogie (one side), N/m.
    pub secondary_stiffness: f64,
    /// Secondary suspension damping per bogie (one side), N·s/m.
    pub secondary_damping: f64,
    /// Half distance between the bogie centres l_c, m.
    pub bogie_half_distance: f64,
    /// Half wheelbase of a bogie l_t, m.
    pub half_wheelbase: f64,
    /// Distance between the centres of successive cars, m.
    pub car_spacing: f64,
    /// Constant running speed, m/s.
    pub speed: f64,
    /// Position of the leading wheel at t = 0, m.
    pub x0: f64,
    /// Carbody roll inertia (full car; roll car only), kg·m².
    pub carbody_roll_inertia: f64,
    /// Bogie frame roll inertia (full frame; roll car only), kg·m².
    pub bogie_roll_inertia: f64,
    /// Wheelset roll inertia (full wheelset; roll car only), kg·m².
    pub wheelset_roll_inertia: f64,
    /// Lateral half-spacing of the primary suspension d_p (roll car only), m.
    pub primary_half_spacing: f64,
    /// Lateral half-spacing of the secondary suspension d_s (roll car only), m.
    pub secondary_half_spacing: f64,
    /// Lateral distance between the left and right wheels' contact points 2b (roll car only),
    /// m: the rail spacing of the track the car runs on (standard gauge, 1.5 m; set from
    /// `track.rail_spacing` by [`Scenario::vehicle_params`]). Not a
    /// parameter of its own: it follows the track's.
    pub contact_spacing: f64,
}

impl Default for VehicleParams {
    fn default() -> Self {
        Self::crh3_half_car()
    }
}

impl VehicleParams {
    /// The default vehicle: one CRH3/Velaro-type car, half of it (one rail).
    pub fn crh3_half_car() -> Self {
        Self {
            model: VehicleModel::Vertical,
            cars: 1,
            carbody_mass: 23_900.0,
            carbody_inertia: 978_944.0,
            bogie_mass: 1_750.0,
            bogie_inertia: 857.5,
            wheelset_mass: 900.0,
            primary_stiffness: 1.2e6,
            primary_damping: 1.0e4,
            secondary_stiffness: 3.5e5,
            secondary_damping: 2.0e4,
            bogie_half_distance: 8.6875,
            half_wheelbase: 1.25,
            car_spacing: 24.775,
            speed: 300.0 / 3.6,
            x0: 22.0,
            carbody_roll_inertia: 1.38e5,
            bogie_roll_inertia: 2_840.0,
            wheelset_roll_inertia: 884.0,
            primary_half_spacing: 1.0,
            secondary_half_spacing: 1.01,
            contact_spacing: 1.5,
        }
    }

    /// Wheels per car: four on one rail (the vertical car), eight on two (the roll car).
    pub fn wheels_per_car(&self) -> usize {
        match self.model {
            VehicleModel::Vertical => 4,
            VehicleModel::Roll => 8,
        }
    }

    /// Number of wheels (four per car, eight with the roll car).
    pub fn n_wheels(&self) -> usize {
        self.wheels_per_car() * self.cars
    }

    /// The wheelset of wheel `k` counted as the vertical car counts its wheels (per car, front
    /// to rear): `k` itself for the vertical car; for the roll car, whose wheels go left then
    /// right per wheelset, `k / 2`.
    pub fn wheelset(&self, k: usize) -> usize {
        match self.model {
            VehicleModel::Vertical => k,
            VehicleModel::Roll => k / 2,
        }
    }

    /// The rail wheel `k` runs on: 0 (left) for every wheel of the vertical car; for the roll
    /// car 0 for the left wheel of a wheelset (even `k`), 1 for the right (odd `k`).
    pub fn wheel_rail(&self, k: usize) -> usize {
        match self.model {
            VehicleModel::Vertical => 0,
            VehicleModel::Roll => k % 2,
        }
    }

    /// Offset of wheel `k` (0-based) behind the leading wheel, m (the roll car's left and right
    /// wheels of a wheelset at the same offset).
    pub fn wheel_offset(&self, k: usize) -> f64 {
        let k = self.wheelset(k);
        let car = k / 4;
        let lead = self.bogie_half_distance + self.half_wheelbase;
        let local = match k % 4 {
            0 => self.bogie_half_distance + self.half_wheelbase,
            1 => self.bogie_half_distance - self.half_wheelbase,
            2 => -self.bogie_half_distance + self.half_wheelbase,
            _ => -self.bogie_half_distance - self.half_wheelbase,
        };
        car as f64 * self.car_spacing + lead - local
    }

    /// Static load of each wheel on the rail, N (the vehicle is statically determinate).
    pub fn static_wheel_load(&self) -> f64 {
        (self.carbody_mass / 4.0 + self.bogie_mass / 2.0 + self.wheelset_mass) * GRAVITY
    }
}

/// The CRTS I slab track on its subgrade, one rail and half of the cross-section. Each field's
/// default, range and source: the registry ([`Scenario::specs`]).
#[derive(Clone, Debug, PartialEq)]
pub struct TrackParams {
    /// Rail bending stiffness E_r I_r (CHN60), N·m².
    pub rail_ei: f64,
    /// Rail mass per metre m_r (CHN60), kg/m.
    pub rail_mass: f64,
    /// The rail's beam theory: Euler–Bernoulli (the paper's) or Timoshenko.
    pub rail_theory: RailTheory,
    /// The rail's shear coefficient κ for vertical bending (Timoshenko rail), 1.
    pub rail_shear_coefficient: f64,
    /// The rail section's shear stiffness G A (without κ), N.
    pub rail_shear_stiffness: f64,
    /// The rail's rotary inertia per metre ρ I, kg·m (Timoshenko rail).
    pub rail_rotary_inertia: f64,
    /// Linear Hertz wheel–rail contact stiffness K_H, N/m.
    pub contact_stiffness: f64,
    /// The wheel–rail contact law: the paper's linear spring or Hertz's.
    pub contact_law: ContactLaw,
    /// Wheel radius R, m (Hertz's coefficient G follows from it).
    pub wheel_radius: f64,
    /// Fastener (pad) stiffness K_rs, N/m.
    pub fastener_stiffness: f64,
    /// Fastener damping C_rs, N·s/m.
    pub fastener_damping: f64,
    /// Fastener spacing, m.
    pub fastener_spacing: f64,
    /// Fasteners per slab.
    pub fasteners_per_slab: usize,
    /// Number of slabs; the track length is slabs × (slab length + joint).
    pub slabs: usize,
    /// Slab length (CRTS I P4962), m.
    pub slab_length: f64,
    /// Slab width carried per rail (half of the 2.4 m slab; the two-rail slab is twice it), m.
    pub slab_width: f64,
    /// Slab thickness, m.
    pub slab_thickness: f64,
    /// Slab Young's modulus, Pa.
    pub slab_e: f64,
    /// Slab density, kg/m³.
    pub slab_density: f64,
    /// Joint between slabs, m.
    pub slab_joint: f64,
    /// CA mortar stiffness per metre of track k_sh, N/m².
    pub mortar_stiffness: f64,
    /// CA mortar damping per metre c_sh, N·s/m².
    pub mortar_damping: f64,
    /// Concrete base width carried per rail (half; the two-rail base is twice it), m.
    pub base_width: f64,
    /// Concrete base thickness, m.
    pub base_thickness: f64,
    /// Concrete base Young's modulus, Pa.
    pub base_e: f64,
    /// Concrete base density, kg/m³.
    pub base_density: f64,
    /// Subgrade stiffness per metre k_g, N/m².
    pub subgrade_stiffness: f64,
    /// Subgrade damping per metre c_g, N·s/m².
    pub subgrade_damping: f64,
    /// Elastic section modulus of the rail to the top of its head (CHN60), m³.
    pub rail_section_modulus_head: f64,
    /// Elastic section modulus of the rail to the bottom of its foot (CHN60), m³.
    pub rail_section_modulus_foot: f64,
    /// Number of rails: 1 (half the track, the symmetric half of the cross-section) or 2 (a
    /// left and a right rail over the full width, the slab and the base rolling as well).
    pub rails: usize,
    /// Lateral distance between the two rails' wheel contact points (standard gauge), m.
    pub rail_spacing: f64,
    /// Slab Poisson's ratio (its shear modulus G_s = E_s / (2 (1 + ν)) for torsion).
    pub slab_poisson: f64,
    /// Concrete base Poisson's ratio (its shear modulus for torsion).
    pub base_poisson: f64,
}

impl Default for TrackParams {
    fn default() -> Self {
        Self::crts1_half_track()
    }
}

impl TrackParams {
    /// The default CRTS I track: 24 P4962 slabs on a C40 base and a K30 = 190 MPa/m subgrade.
    pub fn crts1_half_track() -> Self {
        Self {
            rail_ei: 6.625e6,
            rail_mass: 60.64,
            rail_theory: RailTheory::Euler,
            rail_shear_coefficient: 0.4,
            rail_shear_stiffness: 6.13e8,
            rail_rotary_inertia: 0.2525,
            contact_stiffness: 1.2e9,
            contact_law: ContactLaw::Linear,
            wheel_radius: 0.46,
            fastener_stiffness: 4.0e7,
            fastener_damping: 5.2e4,
            fastener_spacing: 0.629,
            fasteners_per_slab: 8,
            slabs: 24,
            slab_length: 4.962,
            slab_width: 1.2,
            slab_thickness: 0.19,
            slab_e: 3.6e10,
            slab_density: 2_500.0,
            slab_joint: 0.07,
            mortar_stiffness: 1.0e9,
            mortar_damping: 8.0e4,
            base_width: 1.5,
            base_thickness: 0.30,
            base_e: 3.25e10,
            base_density: 2_500.0,
            subgrade_stiffness: 2.85e8,
            subgrade_damping: 1.0e5,
            rail_section_modulus_head: 3.394e-4,
            rail_section_modulus_foot: 3.960e-4,
            rails: 1,
            rail_spacing: 1.5,
            slab_poisson: 0.2,
            base_poisson: 0.2,
        }
    }

    /// Track length: the rail and the base span the slabs and their joints, m.
    pub fn length(&self) -> f64 {
        self.slabs as f64 * self.slab_pitch()
    }

    /// Distance from one slab's start to the next one's, m.
    pub fn slab_pitch(&self) -> f64 {
        self.slab_length + self.slab_joint
    }

    /// Start of slab `i`, m.
    pub fn slab_start(&self, i: usize) -> f64 {
        i as f64 * self.slab_pitch()
    }

    /// Position of fastener `j` on slab `i`, m: evenly spaced and centred on the slab.
    pub fn fastener_x(&self, i: usize, j: usize) -> f64 {
        let span = (self.fasteners_per_slab - 1) as f64 * self.fastener_spacing;
        self.slab_start(i) + 0.5 * (self.slab_length - span) + j as f64 * self.fastener_spacing
    }

    /// Slab mass per metre m_s, kg/m.
    pub fn slab_mass(&self) -> f64 {
        self.slab_density * self.slab_width * self.slab_thickness
    }

    /// Slab bending stiffness E_s I_s, N·m².
    pub fn slab_ei(&self) -> f64 {
        self.slab_e * self.slab_width * self.slab_thickness.powi(3) / 12.0
    }

    /// Base mass per metre m_h, kg/m.
    pub fn base_mass(&self) -> f64 {
        self.base_density * self.base_width * self.base_thickness
    }

    /// Base bending stiffness E_h I_h, N·m².
    pub fn base_ei(&self) -> f64 {
        self.base_e * self.base_width * self.base_thickness.powi(3) / 12.0
    }

    /// Slab section modulus b h²/6 (a rectangle: the same to either face), m³.
    pub fn slab_section_modulus(&self) -> f64 {
        self.slab_width * self.slab_thickness.powi(2) / 6.0
    }

    /// Base section modulus b h²/6, m³.
    pub fn base_section_modulus(&self) -> f64 {
        self.base_width * self.base_thickness.powi(2) / 6.0
    }

    /// St Venant torsional stiffness G_s J_s of the full-width slab (width 2 × `slab_width`),
    /// N·m²: J of a thin rectangle.
    pub fn slab_gj(&self) -> f64 {
        torsion_stiffness(
            self.slab_e,
            self.slab_poisson,
            2.0 * self.slab_width,
            self.slab_thickness,
        )
    }

    /// Polar mass moment of the full-width slab's section per metre, kg·m.
    pub fn slab_polar_mass(&self) -> f64 {
        polar_mass(
            self.slab_density,
            2.0 * self.slab_width,
            self.slab_thickness,
        )
    }

    /// St Venant torsional stiffness G_h J_h of the full-width base, N·m².
    pub fn base_gj(&self) -> f64 {
        torsion_stiffness(
            self.base_e,
            self.base_poisson,
            2.0 * self.base_width,
            self.base_thickness,
        )
    }

    /// Torsional section modulus J / t of the full-width slab, m³: the largest St Venant
    /// shear stress of a torque T is T / (J / t) (Roark, table 10.7: τ = T t / J of the thin
    /// rectangle, at the middle of its long sides).
    pub fn slab_torsion_modulus(&self) -> f64 {
        torsion_modulus(2.0 * self.slab_width, self.slab_thickness)
    }

    /// Torsional section modulus J / t of the full-width base, m³.
    pub fn base_torsion_modulus(&self) -> f64 {
        torsion_modulus(2.0 * self.base_width, self.base_thickness)
    }

    /// Polar mass moment of the full-width base's section per metre, kg·m.
    pub fn base_polar_mass(&self) -> f64 {
        polar_mass(
            self.base_density,
            2.0 * self.base_width,
            self.base_thickness,
        )
    }
}

/// G J of a solid rectangle `b` wide and `t` thick (t ≤ b) of Young's modulus `e` and
/// Poisson's ratio `nu`: G = E / (2 (1 + ν)), J = b t³ / 3 · (1 − 0.63 t / b) (the thin
/// rectangle's St Venant constant with its first correction; Roark, table 10.7).
fn torsion_stiffness(e: f64, nu: f64, b: f64, t: f64) -> f64 {
    let (b, t) = (b.max(t), b.min(t));
    let g = e / (2.0 * (1.0 + nu));
    g * b * t.powi(3) / 3.0 * (1.0 - 0.63 * t / b)
}

/// J / t of a solid rectangle `b` × `t` with J as [`torsion_stiffness`] has it, m³.
fn torsion_modulus(b: f64, t: f64) -> f64 {
    let (b, t) = (b.max(t), b.min(t));
    b * t * t / 3.0 * (1.0 - 0.63 * t / b)
}

/// ρ (b t³ + t b³) / 12: the polar mass moment per metre of a rectangle `b` × `t`, kg·m.
fn polar_mass(density: f64, b: f64, t: f64) -> f64 {
    density * b * t * (b * b + t * t) / 12.0
}

/// The settled subgrade surface s(x) and how the subgrade supports the base over it.
///
/// By default one cosine trough s(x) = (H/2)(1 − cos(2π(x − x_0)/L)) on [x_0, x_0 + L] (the
/// `settlement.*` parameters); further troughs add to it ([`Settlement::troughs`]); a measured
/// profile ([`Settlement::measured`]) takes the troughs' place. The settlement zone — where
/// the pattern switches the subgrade's support — is each trough's interval, or the measured
/// profile's extent.
#[derive(Clone, Debug, PartialEq)]
pub struct Settlement {
    /// How the subgrade supports the base inside the zone.
    pub pattern: Pattern,
    /// Wavelength L (length of the trough), m.
    pub wavelength: f64,
    /// Depth H (the trough's maximum, not its half-amplitude), m.
    pub depth: f64,
    /// Start x_0 of the trough, m.
    pub start: f64,
    /// Further cosine troughs (`[[settlement.trough]]` in a scenario file).
    pub troughs: Vec<Trough>,
    /// A measured settlement profile in place of the troughs: its file (as given) and its
    /// points (x, s) in metres, x increasing, s downward.
    pub measured: Option<MeasuredProfile>,
    /// How the settlement varies across the base's width with two rails: at lateral position y
    /// (left positive) it is s(x) (1 + ρ y / b_h), b_h the base's half width (`base.width`), so
    /// the left edge settles by (1 + ρ) s and the right edge by (1 − ρ) s; 0: the same across.
    pub cross_ratio: f64,
}

/// One cosine trough s(x) = (H/2)(1 − cos(2π(x − x_0)/L)) on [x_0, x_0 + L].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trough {
    /// Wavelength L, m.
    pub wavelength: f64,
    /// Depth H, m.
    pub depth: f64,
    /// Start x_0, m.
    pub start: f64,
}

impl Trough {
    /// The trough's surface at `x`, m.
    pub fn surface(&self, x: f64) -> f64 {
        let xi = x - self.start;
        if self.depth == 0.0 || xi <= 0.0 || xi >= self.wavelength {
            0.0
        } else {
            0.5 * self.depth * (1.0 - (std::f64::consts::TAU * xi / self.wavelength).cos())
        }
    }
}

/// A profile read from a CSV file of two columns (x and a displacement, metres).
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredProfile {
    /// The file as it was given.
    pub file: String,
    /// The points, x increasing.
    pub points: Vec<(f64, f64)>,
}

impl MeasuredProfile {
    /// Reads a profile with a column per rail, `x, z_left, z_right` (or `x, z`, one profile
    /// for both: the right rail then `None`), as [`MeasuredProfile::read`] reads one.
    pub fn read_rails(path: &std::path::Path, shown: &str) -> Result<(Self, Option<Self>), String> {
        let left = Self::read(path, shown)?;
        let text = std::fs::read_to_string(path).map_err(|e| format!("{shown}: {e}"))?;
        let columns = |line: &str| -> Vec<Option<f64>> {
            line.split([',', ';', '\t', ' '])
                .filter(|c| !c.is_empty())
                .map(|c| c.parse::<f64>().ok())
                .collect()
        };
        let data: Vec<&str> = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
            .filter(|l| columns(l).first().copied().flatten().is_some())
            .collect();
        if data.first().is_none_or(|l| columns(l).len() < 3) {
            return Ok((left, None));
        }
        let mut points = Vec::with_capacity(data.len());
        for line in data {
            match columns(line)[..] {
                [Some(x), _, Some(z), ..] if z.is_finite() => points.push((x, z)),
                _ => {
                    return Err(format!(
                        "{shown}: expected three finite numbers (x, z_left, z_right in m) on \
                         every line, found '{line}'"
                    ));
                }
            }
        }
        Ok((left, Some(Self::from_points(shown, points)?)))
    }

    /// Reads `path` (a header line of non-numbers is skipped; `,`, `;`, tabs or spaces between
    /// the columns), at most [`MAX_PROFILE_POINTS`] points.
    pub fn read(path: &std::path::Path, shown: &str) -> Result<Self, String> {
        let meta = std::fs::metadata(path).map_err(|e| format!("{shown}: {e}"))?;
        if !meta.is_file() || meta.len() > MAX_PROFILE_BYTES {
            return Err(format!(
                "{shown}: must be a regular file of at most {MAX_PROFILE_BYTES} bytes"
            ));
        }
        let text = std::fs::read_to_string(path).map_err(|e| format!("{shown}: {e}"))?;
        let mut points = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let cols: Vec<&str> = line
                .split([',', ';', '\t', ' '])
                .filter(|c| !c.is_empty())
                .collect();
            let parse = |c: Option<&&str>| c.and_then(|c| c.parse::<f64>().ok());
            match (parse(cols.first()), parse(cols.get(1))) {
                (Some(x), Some(z)) if x.is_finite() && z.is_finite() => points.push((x, z)),
                _ if points.is_empty() && n == 0 => {} // a header
                _ => {
                    return Err(format!(
                        "{shown}, line {}: expected two finite numbers (x, value in m), found '{line}'",
                        n + 1
                    ));
                }
            }
            if points.len() > MAX_PROFILE_POINTS {
                return Err(format!("{shown}: more than {MAX_PROFILE_POINTS} points"));
            }
        }
        Self::from_points(shown, points)
    }

    /// A profile given by its points (x increasing), `shown` naming it in messages.
    pub fn from_points(shown: &str, points: Vec<(f64, f64)>) -> Result<Self, String> {
        if points.len() < 2 || points.len() > MAX_PROFILE_POINTS {
            return Err(format!(
                "{shown}: a profile needs 2 to {MAX_PROFILE_POINTS} points, it has {}",
                points.len()
            ));
        }
        for (i, w) in points.windows(2).enumerate() {
            if w[1].0.partial_cmp(&w[0].0) != Some(std::cmp::Ordering::Greater)
                || !w[1].1.is_finite()
                || !w[0].1.is_finite()
            {
                return Err(format!(
                    "{shown}: point {}: x = {} m must be finite and greater than the point before it ({} m)",
                    i + 2,
                    w[1].0,
                    w[0].0
                ));
            }
        }
        Ok(Self {
            file: shown.to_owned(),
            points,
        })
    }

    /// The profile at `x`, linear between the points, zero outside them, m.
    pub fn value(&self, x: f64) -> f64 {
        let p = &self.points;
        if x < p[0].0 || x > p[p.len() - 1].0 {
            return 0.0;
        }
        let i = p.partition_point(|q| q.0 <= x).clamp(1, p.len() - 1);
        let t = (x - p[i - 1].0) / (p[i].0 - p[i - 1].0);
        p[i - 1].1 + t * (p[i].1 - p[i - 1].1)
    }
}

/// Largest profile file read, bytes.
pub const MAX_PROFILE_BYTES: u64 = 64 << 20;

/// Most points of a profile file.
pub const MAX_PROFILE_POINTS: usize = 1_000_000;

impl Default for Settlement {
    fn default() -> Self {
        Self {
            pattern: Pattern::Partial,
            wavelength: 5.0,
            depth: 0.015,
            start: 57.5,
            troughs: Vec::new(),
            measured: None,
            cross_ratio: 0.0,
        }
    }
}

impl Settlement {
    /// The first trough (the `settlement.*` parameters).
    pub fn first(&self) -> Trough {
        Trough {
            wavelength: self.wavelength,
            depth: self.depth,
            start: self.start,
        }
    }

    /// Settled surface s(x), m (downward): the measured profile, or the sum of the troughs.
    pub fn surface(&self, x: f64) -> f64 {
        match &self.measured {
            Some(m) => m.value(x),
            None => {
                self.first().surface(x) + self.troughs.iter().map(|t| t.surface(x)).sum::<f64>()
            }
        }
    }

    /// The settlement zone: each trough's interval [x_0, x_0 + L] (the first one first), or
    /// the measured profile's extent.
    pub fn intervals(&self) -> Vec<(f64, f64)> {
        match &self.measured {
            Some(m) => vec![(m.points[0].0, m.points[m.points.len() - 1].0)],
            None => std::iter::once(self.first())
                .chain(self.troughs.iter().copied())
                .map(|t| (t.start, t.start + t.wavelength))
                .collect(),
        }
    }

    /// End of the settlement zone (the last interval's end), m.
    pub fn end(&self) -> f64 {
        self.intervals()
            .iter()
            .map(|i| i.1)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Start of the settlement zone, m.
    pub fn begin(&self) -> f64 {
        self.intervals()
            .iter()
            .map(|i| i.0)
            .fold(f64::INFINITY, f64::min)
    }

    /// Centre of the first trough (of the measured profile's extent), m.
    pub fn centre(&self) -> f64 {
        let (a, b) = self.intervals()[0];
        0.5 * (a + b)
    }
}

/// The rail's beam theory.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RailTheory {
    /// Euler–Bernoulli: plane sections stay normal to the axis, no rotary inertia (the paper's).
    #[default]
    Euler,
    /// Timoshenko: the shear deformation κ G A and the rotary inertia ρ I of the section.
    Timoshenko,
}

impl RailTheory {
    /// Both theories.
    pub const ALL: [RailTheory; 2] = [RailTheory::Euler, RailTheory::Timoshenko];

    /// The name used in files, on the command line and in the FMUs.
    pub fn as_str(self) -> &'static str {
        match self {
            RailTheory::Euler => "euler",
            RailTheory::Timoshenko => "timoshenko",
        }
    }

    /// Its place in [`RailTheory::ALL`], from 0 (the FMI enumeration's value less one).
    pub fn position(self) -> usize {
        RailTheory::ALL
            .iter()
            .position(|l| *l == self)
            .expect("every theory is in ALL")
    }

    /// Every theory as (name, what it is), in the order of [`RailTheory::ALL`].
    pub fn items() -> Vec<(String, String)> {
        RailTheory::ALL
            .iter()
            .map(|l| (l.as_str().into(), l.describe().into()))
            .collect()
    }

    /// What the theory is, in a line.
    pub fn describe(self) -> &'static str {
        match self {
            RailTheory::Euler => "Euler-Bernoulli beam (the paper's)",
            RailTheory::Timoshenko => {
                "Timoshenko beam: shear rail.shear_coefficient x rail.GA, rotary inertia \
                 rail.rotary_inertia"
            }
        }
    }
}

impl fmt::Display for RailTheory {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for RailTheory {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        RailTheory::ALL
            .into_iter()
            .find(|p| p.as_str() == s)
            .ok_or_else(|| format!("unknown rail theory '{s}': expected euler or timoshenko"))
    }
}

/// How the wheel presses on the rail.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ContactLaw {
    /// The paper's linear spring, F = K_H δ.
    #[default]
    Linear,
    /// Hertz, F = (δ/G)^{3/2} with G = 4.57 R^−0.149 × 10⁻⁸ m/N^{2/3} (conical tread).
    HertzConical,
    /// Hertz with G = 3.86 R^−0.115 × 10⁻⁸ m/N^{2/3} (worn tread).
    HertzWorn,
}

impl ContactLaw {
    /// Every law, in the order of the FMI enumeration (1, 2, 3).
    pub const ALL: [ContactLaw; 3] = [
        ContactLaw::Linear,
        ContactLaw::HertzConical,
        ContactLaw::HertzWorn,
    ];

    /// The name used in files, on the command line and in the FMUs.
    pub fn as_str(self) -> &'static str {
        match self {
            ContactLaw::Linear => "linear",
            ContactLaw::HertzConical => "hertz-conical",
            ContactLaw::HertzWorn => "hertz-worn",
        }
    }

    /// Its place in [`ContactLaw::ALL`], from 0.
    pub fn position(self) -> usize {
        ContactLaw::ALL
            .iter()
            .position(|l| *l == self)
            .expect("every law is in ALL")
    }

    /// Every law as (name, what it is), in the order of [`ContactLaw::ALL`].
    pub fn items() -> Vec<(String, String)> {
        ContactLaw::ALL
            .iter()
            .map(|l| (l.as_str().into(), l.describe().into()))
            .collect()
    }

    /// What the law is, in a line.
    pub fn describe(self) -> &'static str {
        match self {
            ContactLaw::Linear => "The linear spring contact.stiffness (the paper's)",
            ContactLaw::HertzConical => {
                "Hertz, P = (d/G)^1.5, G = 4.57 R^-0.149 1e-8 m/N^(2/3) (conical tread)"
            }
            ContactLaw::HertzWorn => {
                "Hertz, P = (d/G)^1.5, G = 3.86 R^-0.115 1e-8 m/N^(2/3) (worn tread)"
            }
        }
    }

    /// Hertz's coefficient G for a wheel of radius `r` (m), m/N^{2/3}; `None` for the linear
    /// spring.
    pub fn hertz_g(self, r: f64) -> Option<f64> {
        match self {
            ContactLaw::Linear => None,
            ContactLaw::HertzConical => Some(4.57 * r.powf(-0.149) * 1e-8),
            ContactLaw::HertzWorn => Some(3.86 * r.powf(-0.115) * 1e-8),
        }
    }
}

impl fmt::Display for ContactLaw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for ContactLaw {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        ContactLaw::ALL
            .into_iter()
            .find(|p| p.as_str() == s)
            .ok_or_else(|| {
                format!("unknown contact law '{s}': expected linear, hertz-conical or hertz-worn")
            })
    }
}

/// The rail's vertical irregularity ([`crate::excitation::irregularity`]). Each numeric
/// field's default, range and source: the registry ([`Scenario::specs`]).
#[derive(Clone, Debug, PartialEq)]
pub struct IrregularityParams {
    /// The spectrum the samples are drawn from (or a measured profile, or a smooth rail).
    pub spectrum: Spectrum,
    /// Seed of the random phases.
    pub seed: usize,
    /// Shortest wavelength of the samples, m.
    pub lambda_min: f64,
    /// Longest wavelength of the samples, m.
    pub lambda_max: f64,
    /// Distance over which the irregularity rises ahead of where the train starts, m.
    pub lead_in: f64,
    /// The measured profile when `spectrum` is a file (the left rail's when the file has a
    /// column per rail).
    pub measured: Option<MeasuredProfile>,
    /// The right rail's measured profile, when the file has a column per rail (x, z_left,
    /// z_right).
    pub measured_right: Option<MeasuredProfile>,
}

impl Default for IrregularityParams {
    fn default() -> Self {
        Self {
            spectrum: Spectrum::None,
            seed: 1,
            lambda_min: 2.0,
            lambda_max: 120.0,
            lead_in: 10.0,
            measured: None,
            measured_right: None,
        }
    }
}

/// The points of two rails' measured profiles combined by `f` (the right rail's read at the
/// left's points).
fn rail_pair(
    left: &MeasuredProfile,
    right: &MeasuredProfile,
    f: impl Fn(f64, f64) -> f64,
) -> Vec<(f64, f64)> {
    let r = crate::excitation::irregularity::Profile::measured(&right.points)
        .expect("a validated measured profile");
    left.points
        .iter()
        .map(|&(x, z)| (x, f(z, r.value(x))))
        .collect()
}

impl IrregularityParams {
    /// The cross-level (left rail less right) on a track of `length` m: samples of the
    /// spectrum's cross-level with the seed (independent of [`IrregularityParams::profile`]'s),
    /// the difference of a measured profile's two rails, or none (a measured profile of one
    /// column, a smooth rail); without its lead-in.
    pub fn cross_level(&self, length: f64) -> crate::excitation::irregularity::Profile {
        use crate::excitation::irregularity::Profile;
        match (self.spectrum, &self.measured, &self.measured_right) {
            (Spectrum::None, ..) | (Spectrum::Measured, _, None) => Profile::smooth(),
            (Spectrum::Measured, Some(l), Some(r)) => {
                Profile::measured(&rail_pair(l, r, |l, r| l - r))
                    .expect("a validated measured profile")
            }
            (Spectrum::Measured, None, Some(_)) => Profile::smooth(),
            (s, ..) => Profile::sampled_cross_level(
                s,
                self.lambda_min,
                self.lambda_max,
                length,
                self.seed as u64,
            ),
        }
    }

    /// The running surface of a track of `length` m with `rails` rails (1 or 2): the
    /// vertical profile alone on one rail (the one-rail model's surface), with the
    /// cross-level on two; its lead-in not yet placed.
    pub fn rail_surface(
        &self,
        length: f64,
        rails: usize,
    ) -> crate::excitation::irregularity::RailSurface {
        use crate::excitation::irregularity::RailSurface;
        let profile = self.profile(length);
        if rails < 2 {
            RailSurface::new(profile, self.lead_in)
        } else {
            RailSurface::with_cross_level(profile, self.cross_level(length), self.lead_in)
        }
    }

    /// The rail's irregularity on a track of `length` m: samples of the spectrum with the
    /// seed, the measured profile, or a smooth rail; without its lead-in (that starts where the
    /// train does, [`crate::system::System::start`]).
    pub fn profile(&self, length: f64) -> crate::excitation::irregularity::Profile {
        use crate::excitation::irregularity::Profile;
        match (self.spectrum, &self.measured) {
            (Spectrum::None, _) => Profile::smooth(),
            (Spectrum::Measured, Some(m)) => {
                let points = match &self.measured_right {
                    None => m.points.clone(),
                    // The vertical profile of two measured rails is their mean.
                    Some(r) => rail_pair(m, r, |l, r| 0.5 * (l + r)),
                };
                Profile::measured(&points).expect("a validated measured profile")
            }
            (Spectrum::Measured, None) => Profile::smooth(),
            (s, _) => Profile::sampled(
                s,
                self.lambda_min,
                self.lambda_max,
                length,
                self.seed as u64,
            ),
        }
    }
}

/// How the track's beams are discretised.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Discretization {
    /// Hermite finite elements on a mesh that follows the fasteners and slab ends: cost per
    /// step and memory linear in the track's length.
    #[default]
    Fe,
    /// The paper's modal superposition (simply supported rail and base, free–free slabs): the
    /// reference.
    Modal,
}

impl Discretization {
    /// Both, in the order of the FMI enumeration (1, 2).
    pub const ALL: [Discretization; 2] = [Discretization::Fe, Discretization::Modal];

    /// The lower-case name used in files, on the command line and in the FMUs.
    pub fn as_str(self) -> &'static str {
        match self {
            Discretization::Fe => "fe",
            Discretization::Modal => "modal",
        }
    }
}

impl fmt::Display for Discretization {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Discretization {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Discretization::ALL
            .into_iter()
            .find(|p| p.as_str() == s)
            .ok_or_else(|| format!("unknown discretization '{s}': expected fe or modal"))
    }
}

/// Discretisation and solver settings. Each field's default, range and source: the registry
/// ([`Scenario::specs`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Numerics {
    /// Finite elements (default) or the paper's modal superposition.
    pub discretization: Discretization,
    /// Finite elements between neighbouring fasteners (the mesh also has nodes at the slab ends).
    pub elements_per_bay: usize,
    /// Time step Δt, s.
    pub dt: f64,
    /// Newmark β.
    pub beta: f64,
    /// Newmark γ.
    pub gamma: f64,
    /// Rail modes of the modal discretization (simply supported); 0 follows the track, twenty per
    /// slab (480 on the default 24 slabs).
    pub rail_modes: usize,
    /// Base modes of the modal discretization (simply supported); 0 follows the track, five per
    /// slab (120 on 24 slabs).
    pub base_modes: usize,
    /// Flexible modes per slab, besides its two rigid-body modes.
    pub slab_modes: usize,
    /// Spacing of the contact points that sample the subgrade inside the zone, m.
    pub zone_spacing: f64,
    /// Points across the base's width at each of the zone's points along it, with two rails
    /// (Gauss–Legendre across the width), at least 2; 8 by default (a one-sided trough's
    /// peaks within 0.3 % of 16 points').
    pub zone_points_across: usize,
    /// Contact tolerance e: the iteration stops when no zone displacement changes by more, m.
    pub tolerance: f64,
    /// Most contact iterations in one time step.
    pub max_iterations: usize,
    /// Start each step's contact iteration from the previous step's contact set (1) or, as in the
    /// paper, from a trial with no contact (0).
    pub warm_start: usize,
}

impl Default for Numerics {
    fn default() -> Self {
        Self {
            discretization: Discretization::Fe,
            elements_per_bay: 2,
            dt: 5e-4,
            beta: 0.25,
            gamma: 0.5,
            rail_modes: 0,
            base_modes: 0,
            slab_modes: 4,
            zone_spacing: 0.05,
            zone_points_across: 8,
            tolerance: 1e-9,
            max_iterations: 50,
            warm_start: 1,
        }
    }
}

impl Numerics {
    /// Rail modes per slab when `rail_modes` follows the track.
    pub const RAIL_MODES_PER_SLAB: usize = 20;
    /// Base modes per slab when `base_modes` follows the track.
    pub const BASE_MODES_PER_SLAB: usize = 5;

    /// The settings with the mode counts that follow the track made explicit for `track`.
    pub fn resolved(&self, track: &TrackParams) -> Numerics {
        let mut n = self.clone();
        if n.rail_modes == 0 {
            n.rail_modes = Self::RAIL_MODES_PER_SLAB * track.slabs;
        }
        if n.base_modes == 0 {
            n.base_modes = Self::BASE_MODES_PER_SLAB * track.slabs;
        }
        n
    }
}

/// What a run records and how long it lasts.
#[derive(Clone, Debug, PartialEq)]
pub struct RunParams {
    /// Position of the response probe on rail, slab and base, m.
    pub probe_x: f64,
    /// Distance the trailing wheel runs past the end of the zone before the run stops, m.
    pub run_out: f64,
}

impl Default for RunParams {
    fn default() -> Self {
        Self {
            probe_x: 60.0,
            run_out: 10.0,
        }
    }
}

/// The limits a run's engineering indices are assessed against (the command line's summaries and
/// `slabtrack allowable`; the physics does not read them). Sources in docs/assessment.md.
#[derive(Clone, Debug, PartialEq)]
pub struct AssessmentLimits {
    /// Largest wheel load reduction rate ΔP/P = (P₀ − P_min)/P₀.
    pub wheel_load_reduction: f64,
    /// Largest vertical carbody acceleration magnitude, m/s².
    pub carbody_acceleration: f64,
    /// Largest vertical Sperling ride index.
    pub sperling: f64,
    /// The record the Sperling index is computed on, s: 0 the acceleration weighted in the time
    /// domain and its peak, T > 0 the spectrum of the run's record zero-padded to T.
    pub sperling_record: f64,
    /// Largest stress at the base–subgrade interface in the zone, Pa; 0: not assessed.
    pub subgrade_stress: f64,
    /// Largest extreme-fibre bending stress of the rail, Pa; 0: not assessed.
    pub rail_stress: f64,
    /// Largest fastener tension (the clips' clamping force), N; 0: not assessed.
    pub fastener_tension: f64,
    /// Largest extreme-fibre bending stress of the slabs (their flexural tensile strength), Pa;
    /// 0: not assessed.
    pub slab_stress: f64,
    /// Largest extreme-fibre bending stress of the base (its flexural tensile strength), Pa;
    /// 0: not assessed.
    pub base_stress: f64,
    /// Largest CA mortar pressure (its compressive strength), Pa; 0: not assessed.
    pub mortar_pressure: f64,
    /// Largest CA mortar tension, Pa; 0: not assessed.
    pub mortar_tension: f64,
}

impl Default for AssessmentLimits {
    fn default() -> Self {
        Self {
            wheel_load_reduction: 0.6,
            carbody_acceleration: 1.3,
            sperling: 2.5,
            sperling_record: 0.0,
            subgrade_stress: 0.0,
            rail_stress: 351e6,
            fastener_tension: 9e3,
            slab_stress: 4.37e6,
            base_stress: 3.25e6,
            mortar_pressure: 1.8e6,
            mortar_tension: 0.0,
        }
    }
}

/// A complete case: vehicle, track, settlement, numerics and run.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Scenario {
    /// The vehicle.
    pub vehicle: VehicleParams,
    /// The track.
    pub track: TrackParams,
    /// The settlement trough.
    pub settlement: Settlement,
    /// The rail's irregularity.
    pub irregularity: IrregularityParams,
    /// Discretisation and solver settings.
    pub numerics: Numerics,
    /// Probe and run length.
    pub run: RunParams,
    /// Limits of the engineering indices.
    pub assessment: AssessmentLimits,
}

impl Scenario {
    /// The vehicle as it runs on this scenario's track: its wheels' contact spacing is the
    /// track's rail spacing (`track.rail_spacing`), the one value both sides share.
    pub fn vehicle_params(&self) -> VehicleParams {
        VehicleParams {
            contact_spacing: self.track.rail_spacing,
            ..self.vehicle.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_round_trip_through_the_registry() {
        let mut s = Scenario::default();
        s.validate().unwrap();
        for i in 0..Scenario::specs().len() {
            let v = s.get(i);
            s.set(i, v);
        }
        assert_eq!(s, Scenario::default());
    }

    #[test]
    fn static_wheel_load_is_about_76_kn() {
        let p = VehicleParams::default().static_wheel_load();
        assert!((p - 76_027.5).abs() < 1.0, "{p}");
    }

    #[test]
    fn default_geometry_is_the_documented_one() {
        let t = TrackParams::default();
        assert!((t.length() - 120.768).abs() < 1e-9);
        // Fasteners are evenly spaced across the joints too.
        let gap = t.fastener_x(1, 0) - t.fastener_x(0, 7);
        assert!((gap - t.fastener_spacing).abs() < 1e-9, "{gap}");
        let s = Scenario::default();
        // Trailing wheel (19.875 m behind the leader) 10 m past the zone end at 62.5 m.
        let expected = (62.5 + 10.0 - (22.0 - 19.875)) / (300.0 / 3.6);
        assert!((s.stop_time() - expected).abs() < 1e-12);
    }

    #[test]
    fn out_of_range_values_name_the_field() {
        let mut s = Scenario::default();
        s.settlement.depth = -0.003;
        let e = s.validate().unwrap_err().to_string();
        assert!(
            e.starts_with("settlement.depth = -0.003 m: must be in [0, 0.3]"),
            "{e}"
        );
        let e = Scenario::from_toml_str("[subgrade]\nstiffness = -1.0\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("subgrade.stiffness = -1 N/m2: must be in [1000000, 100000000000]"),
            "{e}"
        );
    }

    /// Scenario files use the registry's dotted names, as tables or as dotted keys; an unknown
    /// key is refused with the nearest known name, old struct-field keys with their new name.
    #[test]
    fn scenario_files_use_the_dotted_names() {
        let text = "[subgrade]\nstiffness = 3e8\n[vehicle.carbody]\nmass = 24000\n\
                    [settlement]\npattern = \"gapped\"\n[numerics]\nrail_modes = 120\n\
                    [probe]\nx = 61\n";
        let s = Scenario::from_toml_str(text).unwrap();
        assert_eq!(s.track.subgrade_stiffness, 3e8);
        assert_eq!(s.vehicle.carbody_mass, 24000.0);
        assert_eq!(s.pattern(), Pattern::Gapped);
        assert_eq!(s.numerics.rail_modes, 120);
        assert_eq!(s.run.probe_x, 61.0);
        let dotted = Scenario::from_toml_str("subgrade.stiffness = 3e8\n").unwrap();
        assert_eq!(dotted.track.subgrade_stiffness, 3e8);
        let e = Scenario::from_toml_str("[subgrade]\nstifness = 1.0\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(
                "unknown parameter `subgrade.stifness` (did you mean `subgrade.stiffness`?)"
            ),
            "{e}"
        );
        let e = Scenario::from_toml_str("[track]\nsubgrade_stiffness = 3e8\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("did you mean `subgrade.stiffness`"), "{e}");
        let e = Scenario::from_toml_str("[track]\nslabs = 30\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("did you mean `slab.count`"), "{e}");
        let e = Scenario::from_toml_str("[settlement]\npattern = 3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("settlement.pattern = 3: expected"), "{e}");
        let e = Scenario::from_toml_str("[vehicle]\nspeed = \"fast\"\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("vehicle.speed = \"fast\": expected a number"),
            "{e}"
        );
    }

    /// An integer parameter given a fraction was rounded before (10.5 modes became 10, 1.5
    /// cars became 2 and the error then named `vehicle.x0`): it is refused with its own name.
    #[test]
    fn integer_parameters_take_whole_numbers_only() {
        let mut s = Scenario::default();
        let i = Scenario::index_of("numerics.rail_modes").unwrap();
        let e = s.set_checked(i, 10.5).unwrap_err().to_string();
        assert_eq!(
            e,
            "numerics.rail_modes = 10.5: must be a whole number in [0, 4000]"
        );
        assert_eq!(
            s.numerics.rail_modes, 0,
            "unchanged (the default follows the track)"
        );
        let e = Scenario::from_toml_str("[numerics]\nwarm_start = 0.5\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("numerics.warm_start = 0.5: must be a whole number in [0, 1]"),
            "{e}"
        );
        let e = Scenario::from_toml_str("[vehicle]\ncars = 1.5\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("vehicle.cars = 1.5: must be a whole number in [1, 8]"),
            "{e}"
        );
        let ok = Scenario::from_toml_str("[numerics]\nrail_modes = 120.0\n").unwrap();
        assert_eq!(ok.numerics.rail_modes, 120);
        let big = s.set_checked(i, 1e30).unwrap_err();
        assert_eq!(
            big.value, 1e30,
            "the value as given, not a saturated integer"
        );
    }

    /// The roll car needs a rail under each side: on the one-rail track a passage refuses it,
    /// naming both fields; the car itself is valid (RailVehicle runs it on given forces), and
    /// the model reads and writes as text.
    #[test]
    fn the_roll_car_is_refused_on_one_rail() {
        let s = Scenario::from_toml_str("[vehicle]\nmodel = \"roll\"\n").unwrap();
        assert_eq!(s.vehicle.model, VehicleModel::Roll);
        assert_eq!(s.vehicle.n_wheels(), 8);
        s.validate().expect("a valid car");
        let e = s.validate_passage().unwrap_err().to_string();
        assert!(
            e.starts_with("vehicle.model = roll: needs track.rails = 2")
                && e.contains("track.rails = 1"),
            "{e}"
        );
        assert_eq!(Scenario::from_toml_str(&s.to_toml_string()).unwrap(), s);
        let e = Scenario::from_toml_str("[vehicle]\nmodel = \"rolling\"\n")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("vehicle.model = rolling: expected vertical or roll"),
            "{e}"
        );
    }

    /// A measured irregularity with a column per rail: the vertical profile is the rails' mean,
    /// the cross-level their difference, both rails read back as given (to round-off of the
    /// mean and half-difference, 1e-18 m on millimetres), the scenario round-trips through
    /// TOML; a file of one column keeps the one-rail profile exactly and has no cross-level.
    #[test]
    fn measured_irregularity_per_rail() {
        let dir = std::env::temp_dir().join(format!("slabtrack-rails-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("two.csv"),
            "x,left,right\n0,0,0\n10,2e-3,-1e-3\n20,0,1e-3\n",
        )
        .unwrap();
        std::fs::write(dir.join("one.csv"), "x,z\n0,0\n10,2e-3\n20,0\n").unwrap();
        let mut s = Scenario::default();
        assert!(s.set_text(IRREGULARITY_FILE, "two.csv", &dir).unwrap());
        let surface = s.irregularity.rail_surface(100.0, 2);
        for (x, l, r) in [(10.0, 2e-3, -1e-3), (15.0, 1e-3, 0.0), (20.0, 0.0, 1e-3)] {
            assert!((surface.height(0, x) - l).abs() < 1e-18, "left at {x}");
            assert!((surface.height(1, x) - r).abs() < 1e-18, "right at {x}");
            assert!((surface.cross_level(x) - (l - r)).abs() < 1e-18);
            assert!((s.irregularity.profile(100.0).value(x) - 0.5 * (l + r)).abs() < 1e-18);
        }
        // Inline, the profiles are named by their keys; their points travel exactly.
        let back = Scenario::from_toml_str(&s.to_toml_string())
            .unwrap()
            .irregularity;
        let points = |m: &Option<MeasuredProfile>| m.as_ref().unwrap().points.clone();
        assert_eq!(points(&back.measured), points(&s.irregularity.measured));
        assert_eq!(
            points(&back.measured_right),
            points(&s.irregularity.measured_right)
        );
        let mut one = Scenario::default();
        assert!(one.set_text(IRREGULARITY_FILE, "one.csv", &dir).unwrap());
        assert_eq!(one.irregularity.measured_right, None);
        assert_eq!(
            one.irregularity.measured.as_ref().unwrap().points[1],
            (10.0, 2e-3)
        );
        assert!(!one.irregularity.rail_surface(100.0, 2).has_cross_level());
        std::fs::write(dir.join("bad.csv"), "0,0,0\n10,2e-3\n").unwrap();
        let e = one
            .set_text(IRREGULARITY_FILE, "bad.csv", &dir)
            .unwrap_err();
        assert!(e.contains("expected three finite numbers"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn toml_round_trip() {
        let mut s = Scenario::default();
        s.settlement.pattern = Pattern::Gapped;
        s.vehicle.cars = 2;
        s.vehicle.x0 = 45.0;
        s.track.subgrade_stiffness = 1.234_567_890_123e8;
        s.numerics.discretization = Discretization::Modal;
        let text = s.to_toml_string();
        assert!(
            text.contains("[subgrade]") && text.contains("[vehicle.carbody]"),
            "{text}"
        );
        let back = Scenario::from_toml_str(&text).unwrap();
        assert_eq!(back, s);
    }

    /// A passage at speed zero took 0 steps and reported success; at 1e-3 m/s its length
    /// became a preallocation of 236 GB; at 1e-300 m/s it never returned. The number of steps
    /// is bounded before any work, naming the field that makes the run long.
    #[test]
    fn a_passage_has_a_bounded_number_of_steps() {
        let mut s = Scenario::default();
        assert_eq!(s.passage_steps(), 1689.0);
        for speed in [0.0, 1e-300, 1e-3] {
            s.vehicle.speed = speed;
            let e = s.validate_passage().unwrap_err();
            assert_eq!(e.name, "vehicle.speed", "{e}");
            let text = e.to_string();
            assert!(
                text.contains("at least 0.01408 m/s") && text.contains("at most 1e7 steps"),
                "{text}"
            );
        }
        // At the smallest speed the message names, the run fits.
        s.vehicle.speed = 0.01408;
        assert!(s.passage_steps() <= MAX_STEPS);
        s.check_run_length().unwrap();

        let mut s = Scenario::default();
        s.numerics.dt = 1e-6;
        s.run.run_out = 1000.0;
        let e = s.check_run_length().unwrap_err();
        assert_eq!(e.name, "numerics.dt", "the default dt would do: {e}");
        assert!(e.to_string().contains("at least 1.273e-6 s"), "{e}");
        let mut s = Scenario::default();
        s.vehicle.speed = 0.1;
        s.run.run_out = 1000.0;
        let e = s.check_run_length().unwrap_err();
        assert_eq!(e.name, "run.run_out", "the default run-out would do: {e}");
        s.run.run_out = 10.0;
        s.check_run_length().unwrap();

        let mut s = Scenario::default();
        s.vehicle.x0 = 100.0;
        s.run.run_out = 0.0;
        let e = s.check_run_length().unwrap_err();
        assert_eq!(e.name, "vehicle.x0", "{e}");
    }

    /// The registry is where a parameter's default is written down: the value its description
    /// names ("Default 23900 (…)") is the one the default scenario holds, to the description's
    /// rounding (83.333 for 300 km/h: 1e-5 relative).
    #[test]
    fn registry_defaults_are_the_scenario_defaults() {
        let s = Scenario::default();
        for (i, spec) in Scenario::specs().iter().enumerate() {
            let text = spec
                .description
                .split("Default ")
                .nth(1)
                .unwrap_or_else(|| panic!("{}: no default in its description", spec.name));
            let number: String = text
                .chars()
                .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | '-' | '+'))
                .collect();
            let number = number.trim_end_matches('.');
            let named: f64 = number
                .parse()
                .unwrap_or_else(|_| panic!("{}: default '{number}' is not a number", spec.name));
            let actual = s.get(i);
            assert!(
                (named - actual).abs() <= 1e-5 * actual.abs(),
                "{}: the description says {named}, the default is {actual}",
                spec.name
            );
        }
    }

    /// Every wheel stays on the track for the whole run: a second car behind the default start
    /// would begin off the track's left end, a third would run off its right end.
    #[test]
    fn the_train_must_stay_on_the_track() {
        let mut s = Scenario::default();
        s.vehicle.cars = 2;
        s.validate().expect("the parameters themselves are valid");
        let e = s.validate_passage().unwrap_err();
        assert_eq!(e.name, "vehicle.x0");
        let behind = s.vehicle.wheel_offset(7);
        assert!(e.extra.contains(&format!("at least {behind:.3} m")), "{e}");
        s.vehicle.x0 = behind;
        s.validate_passage().expect("the trailing wheel at x = 0");
        assert_eq!(Scenario::with_cars(2), s);
        let mut s = Scenario::with_cars(3);
        let e = s.validate_passage().unwrap_err();
        assert_eq!(e.name, "slab.count");
        assert!(e.extra.contains("120.768 m track"), "{e}");
        assert!(e.extra.contains("vehicle.cars = 3"), "{e}");
        s.run.run_out = 0.0;
        s.validate_passage().unwrap_err();
    }

    /// The track grows to hold the passage only where it does not: the default keeps its 24
    /// slabs; three cars get the fewest slabs that hold them; a passage beyond 200 slabs is
    /// left for the validation to refuse.
    #[test]
    fn the_track_grows_to_hold_the_passage() {
        let mut s = Scenario::default();
        assert!(!s.fit_track());
        assert_eq!(s, Scenario::default());
        let mut s = Scenario::with_cars(3);
        assert!(s.fit_track());
        let n = s.track.slabs;
        assert!(n > 24);
        s.validate_passage().expect("held by the grown track");
        assert!(s.track.length() >= s.track_length_needed());
        let mut shorter = s.clone();
        shorter.track.slabs = n - 1;
        let e = shorter.validate_passage().unwrap_err();
        assert!(
            e.extra.contains(&format!("give slab.count = {n} or more")),
            "{e}"
        );
        let mut far = Scenario::default();
        far.settlement.start = 5000.0;
        assert!(!far.fit_track());
        let e = far.validate().unwrap_err();
        assert_eq!(e.name, "settlement.start");
        assert!(e.extra.contains("more than 200 slabs"), "{e}");
    }
}
