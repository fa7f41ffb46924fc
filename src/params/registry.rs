//! The registry: every numeric parameter by its dotted name, with its unit, valid range, the
//! models that use it, its description (meaning, default and source) and the struct field that
//! holds it — one table that the FMUs, the scenario files, the command line and the docs read.

use std::fmt;

use super::{Pattern, Scenario};

/// Whether a parameter is real or integer valued.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamKind {
    /// A real number.
    Real,
    /// A whole number (stored as f64 in [`Scenario::get`]/[`Scenario::set`]).
    Integer,
}

/// The description of one named parameter.
#[derive(Clone, Copy, Debug)]
pub struct ParamSpec {
    /// Dotted name, as in the FMUs and on the command line.
    pub name: &'static str,
    /// Real or integer.
    pub kind: ParamKind,
    /// SI unit ("1" for dimensionless).
    pub unit: &'static str,
    /// Meaning, default and source.
    pub description: &'static str,
    /// Smallest valid value.
    pub min: f64,
    /// Largest valid value.
    pub max: f64,
    /// Used by the track model.
    pub track: bool,
    /// Used by the vehicle model.
    pub vehicle: bool,
    /// The struct field that holds it (`track.subgrade_stiffness`), the name scenario files
    /// used before they followed the dotted names; an unknown key matching one is pointed to
    /// the dotted name.
    pub field: &'static str,
}

/// A parameter outside its valid range.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The parameter's name.
    pub name: &'static str,
    /// The value given.
    pub value: f64,
    /// Its unit.
    pub unit: &'static str,
    /// Smallest valid value.
    pub min: f64,
    /// Largest valid value.
    pub max: f64,
    /// An integer parameter (the message then asks for a whole number).
    pub whole: bool,
    /// A further condition that was broken, if any.
    pub extra: String,
}

impl ParamError {
    /// A refused text parameter (a choice or a file, no number): `name = value: message`.
    pub fn text(name: &'static str, value: &str, message: &str) -> Self {
        Self {
            name,
            value: f64::NAN,
            unit: TEXT_UNIT,
            min: f64::NAN,
            max: f64::NAN,
            whole: false,
            extra: format!(" = {value}: {message}"),
        }
    }
}

/// The unit of a refused text parameter ([`ParamError::text`]).
const TEXT_UNIT: &str = "text";

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.unit == TEXT_UNIT {
            return write!(f, "{}{}", self.name, self.extra);
        }
        write!(f, "{} = {}", self.name, number(self.value))?;
        if self.unit != "1" {
            write!(f, " {}", self.unit)?;
        }
        let whole = if self.whole { "a whole number " } else { "" };
        write!(
            f,
            ": must be {whole}in [{}, {}]{}",
            number(self.min),
            number(self.max),
            self.extra
        )
    }
}

/// A number as a person writes it: plainly between 1e-4 and 1e15, in exponent form outside
/// (`1e-300`, not three hundred zeros), exactly (the shortest form that reads back the same).
pub fn number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&a) {
        x.to_string()
    } else {
        format!("{x:e}")
    }
}

impl std::error::Error for ParamError {}

macro_rules! registry {
    ($( $name:literal, $kind:ident, $unit:literal, $min:expr, $max:expr, $track:literal, $vehicle:literal,
        $desc:literal => $($field:ident).+ ;)*) => {
        pub(super) const SPECS: &[ParamSpec] = &[$(ParamSpec {
            name: $name, kind: ParamKind::$kind, unit: $unit, description: $desc,
            min: $min, max: $max, track: $track, vehicle: $vehicle,
            field: stringify!($($field).+),
        }),*];

        impl Scenario {
            /// Every numeric parameter, in a fixed order.
            pub fn specs() -> &'static [ParamSpec] {
                SPECS
            }

            /// The value of parameter `index` of [`Scenario::specs`].
            pub fn get(&self, index: usize) -> f64 {
                let mut i = 0usize;
                $(
                    if i == index {
                        return registry!(@get self.$($field).+, $kind);
                    }
                    i += 1;
                )*
                panic!("parameter index {index} out of range (there are {i})")
            }

            /// Sets parameter `index` of [`Scenario::specs`] (no validation: call
            /// [`Scenario::validate`], or use [`Scenario::set_checked`] for a value a user
            /// wrote). Integer parameters take the value rounded to the nearest whole number,
            /// negative values as zero.
            pub fn set(&mut self, index: usize, value: f64) {
                let mut i = 0usize;
                $(
                    if i == index {
                        registry!(@set self.$($field).+, $kind, value);
                        return;
                    }
                    i += 1;
                )*
                panic!("parameter index {index} out of range (there are {i})")
            }
        }
    };
    (@get $e:expr, Real) => { $e };
    (@get $e:expr, Integer) => { $e as f64 };
    (@set $e:expr, Real, $v:expr) => { $e = $v };
    (@set $e:expr, Integer, $v:expr) => { $e = $v.round().max(0.0) as usize };
}

registry! {
    "vehicle.cars", Integer, "1", 1.0, 8.0, false, true,
        "Number of cars (4 wheels each). Default 1." => vehicle.cars;
    "vehicle.carbody.mass", Real, "kg", 1e3, 1e5, false, true,
        "Carbody mass, half car. Default 23900 (ICE3/Velaro E, Goicolea 2014)." => vehicle.carbody_mass;
    "vehicle.carbody.inertia", Real, "kg.m2", 1e4, 1e8, false, true,
        "Carbody pitch inertia, half car. Default 978944 (ICE3/Velaro E, Goicolea 2014)." => vehicle.carbody_inertia;
    "vehicle.bogie.mass", Real, "kg", 100.0, 1e4, false, true,
        "Bogie frame mass, half. Default 1750 (ICE3/Velaro E, Goicolea 2014)." => vehicle.bogie_mass;
    "vehicle.bogie.inertia", Real, "kg.m2", 10.0, 1e5, false, true,
        "Bogie pitch inertia, half. Default 857.5 (ICE3/Velaro E, Goicolea 2014)." => vehicle.bogie_inertia;
    "vehicle.wheelset.mass", Real, "kg", 100.0, 5e3, false, true,
        "Wheelset mass, half. Default 900 (ICE3/Velaro E, Goicolea 2014)." => vehicle.wheelset_mass;
    "vehicle.primary.stiffness", Real, "N/m", 1e4, 1e9, false, true,
        "Primary suspension stiffness per wheel. Default 1.2e6 (Goicolea 2014)." => vehicle.primary_stiffness;
    "vehicle.primary.damping", Real, "N.s/m", 0.0, 1e7, false, true,
        "Primary suspension damping per wheel. Default 1.0e4 (Goicolea 2014)." => vehicle.primary_damping;
    "vehicle.secondary.stiffness", Real, "N/m", 1e3, 1e9, false, true,
        "Secondary suspension stiffness per bogie side. Default 3.5e5 (Goicolea 2014)." => vehicle.secondary_stiffness;
    "vehicle.secondary.damping", Real, "N.s/m", 0.0, 1e7, false, true,
        "Secondary suspension damping per bogie side. Default 2.0e4 (Goicolea 2014)." => vehicle.secondary_damping;
    "vehicle.bogie_half_distance", Real, "m", 0.5, 20.0, false, true,
        "Half distance between bogie centres l_c. Default 8.6875 (Goicolea 2014)." => vehicle.bogie_half_distance;
    "vehicle.half_wheelbase", Real, "m", 0.3, 5.0, false, true,
        "Half wheelbase of a bogie l_t. Default 1.25 (Goicolea 2014)." => vehicle.half_wheelbase;
    "vehicle.car_spacing", Real, "m", 5.0, 50.0, false, true,
        "Distance between the centres of successive cars. Default 24.775 (estimate, Velaro)." => vehicle.car_spacing;
    "vehicle.speed", Real, "m/s", 0.0, 150.0, true, true,
        "Constant running speed. Default 83.333 (300 km/h); the track uses it to advance the wheels within a first step." => vehicle.speed;
    "vehicle.x0", Real, "m", -1e4, 1e4, false, true,
        "Position of the leading wheel at t = 0. Default 22." => vehicle.x0;
    "rail.EI", Real, "N.m2", 1e5, 1e8, true, false,
        "Rail bending stiffness, CHN60. Default 6.625e6 (Zhai et al. 2004)." => track.rail_ei;
    "rail.mass", Real, "kg/m", 10.0, 200.0, true, false,
        "Rail mass per metre, CHN60. Default 60.64 (Zhai et al. 2004)." => track.rail_mass;
    "contact.stiffness", Real, "N/m", 1e7, 1e11, true, true,
        "Linear Hertz wheel-rail stiffness K_H. Default 1.2e9 (Zhai, R = 0.46 m, P0 = 70-76 kN)." => track.contact_stiffness;
    "fastener.stiffness", Real, "N/m", 1e5, 1e10, true, false,
        "Fastener (pad) stiffness K_rs. Default 4.0e7 (CRTS I line, Shock and Vibration 2020)." => track.fastener_stiffness;
    "fastener.damping", Real, "N.s/m", 0.0, 1e7, true, false,
        "Fastener damping C_rs. Default 5.2e4 (CRTS I line, Shock and Vibration 2020)." => track.fastener_damping;
    "fastener.spacing", Real, "m", 0.3, 1.0, true, false,
        "Fastener spacing. Default 0.629." => track.fastener_spacing;
    "fastener.per_slab", Integer, "1", 1.0, 16.0, true, false,
        "Fasteners per slab. Default 8." => track.fasteners_per_slab;
    "slab.count", Integer, "1", 3.0, 200.0, true, false,
        "Number of slabs; the track (rail, base) is count x (length + joint) long. Default 24." => track.slabs;
    "slab.length", Real, "m", 1.0, 10.0, true, false,
        "Slab length, CRTS I P4962. Default 4.962." => track.slab_length;
    "slab.width", Real, "m", 0.2, 3.0, true, false,
        "Slab width carried per rail: half of the 2.4 m slab, with track.rails = 2 as well (the two-rail slab is twice this wide). Default 1.2." => track.slab_width;
    "slab.thickness", Real, "m", 0.05, 1.0, true, false,
        "Slab thickness. Default 0.19 (CRTS I)." => track.slab_thickness;
    "slab.E", Real, "Pa", 1e9, 1e11, true, false,
        "Slab Young's modulus. Default 3.6e10 (Shock and Vibration 2020)." => track.slab_e;
    "slab.density", Real, "kg/m3", 1e3, 5e3, true, false,
        "Slab density. Default 2500." => track.slab_density;
    "slab.joint", Real, "m", 0.0, 1.0, true, false,
        "Joint between slabs. Default 0.07." => track.slab_joint;
    "mortar.stiffness", Real, "N/m2", 1e6, 1e11, true, false,
        "CA mortar stiffness per metre k_sh. Default 1.0e9 (estimate, 900 MN/m3 x 1.2 m)." => track.mortar_stiffness;
    "mortar.damping", Real, "N.s/m2", 0.0, 1e7, true, false,
        "CA mortar damping per metre c_sh. Default 8.0e4 (estimate)." => track.mortar_damping;
    "base.width", Real, "m", 0.2, 5.0, true, false,
        "Concrete base width carried per rail: half of the base, with track.rails = 2 as well (the two-rail base is twice this wide). Default 1.5 (estimate, CRTS I base 3.0 m)." => track.base_width;
    "base.thickness", Real, "m", 0.05, 2.0, true, false,
        "Concrete base thickness. Default 0.30 (estimate)." => track.base_thickness;
    "base.E", Real, "Pa", 1e9, 1e11, true, false,
        "Concrete base Young's modulus. Default 3.25e10 (C40)." => track.base_e;
    "base.density", Real, "kg/m3", 1e3, 5e3, true, false,
        "Concrete base density. Default 2500." => track.base_density;
    "subgrade.stiffness", Real, "N/m2", 1e6, 1e11, true, false,
        "Subgrade stiffness per metre k_g. Default 2.85e8 (estimate, K30 = 190 MPa/m x 1.5 m)." => track.subgrade_stiffness;
    "subgrade.damping", Real, "N.s/m2", 0.0, 1e8, true, false,
        "Subgrade damping per metre c_g. Default 1.0e5 (estimate)." => track.subgrade_damping;
    "settlement.wavelength", Real, "m", 0.5, 100.0, true, false,
        "Wavelength L of the cosine trough. Default 5." => settlement.wavelength;
    "settlement.depth", Real, "m", 0.0, 0.3, true, false,
        "Depth H of the trough (its maximum, not the half-amplitude). Default 0.015." => settlement.depth;
    "settlement.start", Real, "m", 0.0, 1e4, true, false,
        "Start x0 of the trough. Default 57.5 (zone centred at 60 m)." => settlement.start;
    "numerics.dt", Real, "s", 1e-6, 1e-2, true, true,
        "Internal time step. Default 5e-4 (converged to 0.5 % in the peak wheel force)." => numerics.dt;
    "numerics.beta", Real, "1", 0.0, 0.5, true, true,
        "Newmark beta. Default 0.25 (average acceleration)." => numerics.beta;
    "numerics.gamma", Real, "1", 0.5, 1.0, true, true,
        "Newmark gamma. Default 0.5." => numerics.gamma;
    "numerics.elements_per_bay", Integer, "1", 1.0, 8.0, true, false,
        "Finite elements between neighbouring fasteners (discretization fe). Default 2." => numerics.elements_per_bay;
    "numerics.rail_modes", Integer, "1", 0.0, 4000.0, true, false,
        "Rail modes (discretization modal); 0: twenty per slab (480 on 24 slabs). Default 0." => numerics.rail_modes;
    "numerics.base_modes", Integer, "1", 0.0, 4000.0, true, false,
        "Base modes (discretization modal); 0: five per slab (120 on 24 slabs). Default 0." => numerics.base_modes;
    "numerics.slab_modes", Integer, "1", 0.0, 12.0, true, false,
        "Flexible modes per slab besides its two rigid-body modes. Default 4." => numerics.slab_modes;
    "numerics.zone_spacing", Real, "m", 0.005, 0.5, true, false,
        "Spacing of the subgrade contact points in the zone. Default 0.05." => numerics.zone_spacing;
    "numerics.tolerance", Real, "m", 1e-15, 1e-3, true, false,
        "Contact tolerance e on the zone displacement change between iterations. Default 1e-9." => numerics.tolerance;
    "numerics.max_iterations", Integer, "1", 1.0, 10000.0, true, false,
        "Most contact iterations per time step. Default 50." => numerics.max_iterations;
    "numerics.warm_start", Integer, "1", 0.0, 1.0, true, false,
        "1: start each step from the previous contact set; 0: from a no-contact trial (paper). Default 1." => numerics.warm_start;
    "probe.x", Real, "m", 0.0, 1e4, true, false,
        "Position of the rail/slab/base probe. Default 60 (zone centre)." => run.probe_x;
    "contact.wheel_radius", Real, "m", 0.2, 1.0, true, true,
        "Wheel radius R of the Hertz contact laws, G = 4.57 R^-0.149 x 1e-8 (conical) or 3.86 R^-0.115 x 1e-8 m/N^(2/3) (worn; Zhai). Default 0.46 (CRH3)." => track.wheel_radius;
    "irregularity.seed", Integer, "1", 0.0, 4294967295.0, true, false,
        "Seed of the random phases of the sampled irregularity (the same seed, the same rail). Default 1." => irregularity.seed;
    "irregularity.lambda_min", Real, "m", 0.5, 50.0, true, false,
        "Shortest wavelength of the sampled irregularity. Default 2 (the spectra's lower end of validity)." => irregularity.lambda_min;
    "irregularity.lambda_max", Real, "m", 2.0, 500.0, true, false,
        "Longest wavelength of the sampled irregularity. Default 120." => irregularity.lambda_max;
    "irregularity.lead_in", Real, "m", 0.0, 1e3, true, false,
        "Distance over which the irregularity rises (cosine taper) ahead of the leading wheel's start position, the rail smooth under the train at the start. Default 10." => irregularity.lead_in;
    "run.run_out", Real, "m", 0.0, 1e3, false, false,
        "Distance the trailing wheel runs past the zone before the run stops. Default 10." => run.run_out;
    "assessment.wheel_load_reduction", Real, "1", 0.01, 1.0, false, false,
        "Limit of the wheel load reduction rate (P0 - P_min)/P0. Default 0.6 (Chinese practice, GB 5599 and TB 10621-2014: docs/assessment.md)." => assessment.wheel_load_reduction;
    "assessment.carbody_acceleration", Real, "m/s2", 0.01, 20.0, false, false,
        "Limit of the peak vertical carbody acceleration. Default 1.3 (0.13 g, TB 10621-2014: docs/assessment.md)." => assessment.carbody_acceleration;
    "assessment.sperling", Real, "1", 0.5, 10.0, false, false,
        "Limit of the vertical Sperling ride index. Default 2.5 (the grade excellent of GB 5599: docs/assessment.md)." => assessment.sperling;
    "assessment.subgrade_stress", Real, "Pa", 0.0, 1e8, false, false,
        "Limit of the peak stress at the base-subgrade interface in the zone; 0: not assessed. Default 0." => assessment.subgrade_stress;
    "assessment.rail_stress", Real, "Pa", 0.0, 2e9, false, false,
        "Limit of the rail's peak extreme-fibre bending stress; 0: not assessed. Default 351e6 (U71Mn yield strength 457 MPa over the safety factor 1.3 of Chinese track design, the allowance before temperature and braking stresses are deducted: docs/assessment.md; not checked against a standard's text here)." => assessment.rail_stress;
    "assessment.fastener_tension", Real, "N", 0.0, 1e6, false, false,
        "Limit of the largest fastener tension, the clips' clamping force per rail seat; 0: not assessed. Default 9e3 (WJ-7/WJ-8 fastening, clamping force of at least 9 kN per rail seat: docs/assessment.md; not checked against a standard's text here)." => assessment.fastener_tension;
    "assessment.slab_stress", Real, "Pa", 0.0, 1e8, false, false,
        "Limit of the slabs' peak extreme-fibre bending stress, the flexural tensile strength of C60 concrete; 0: not assessed. Default 4.37e6 (EN 1992-1-1: fctk,0.05 = 3.1 MPa times 1.6 - h/1 m for h = 0.19 m: docs/assessment.md)." => assessment.slab_stress;
    "assessment.base_stress", Real, "Pa", 0.0, 1e8, false, false,
        "Limit of the base's peak extreme-fibre bending stress, the flexural tensile strength of C40 concrete; 0: not assessed. Default 3.25e6 (EN 1992-1-1: fctk,0.05 = 2.5 MPa times 1.6 - h/1 m for h = 0.30 m: docs/assessment.md)." => assessment.base_stress;
    "assessment.mortar_pressure", Real, "Pa", 0.0, 1e8, false, false,
        "Limit of the CA mortar's peak pressure, its compressive strength; 0: not assessed. Default 1.8e6 (the 28-day compressive strength required of CRTS I CA mortar: docs/assessment.md; not checked against a standard's text here)." => assessment.mortar_pressure;
    "assessment.mortar_tension", Real, "Pa", 0.0, 1e8, false, false,
        "Limit of the CA mortar's peak tension (its bond to slab and base); 0: not assessed. Default 0 (no source for the bond strength was at hand: docs/assessment.md)." => assessment.mortar_tension;
    "rail.section_modulus_head", Real, "m3", 1e-5, 1e-2, true, false,
        "Elastic section modulus of the rail to the top of its head, I / distance of the head's top from the neutral axis, CHN60. Default 3.394e-4 (339.4 cm3, the CHN60 section table of TB/T 2344; not checked against the standard's text here)." => track.rail_section_modulus_head;
    "rail.section_modulus_foot", Real, "m3", 1e-5, 1e-2, true, false,
        "Elastic section modulus of the rail to the bottom of its foot, CHN60. Default 3.960e-4 (396.0 cm3, the CHN60 section table of TB/T 2344; not checked against the standard's text here)." => track.rail_section_modulus_foot;
    "vehicle.carbody.roll_inertia", Real, "kg.m2", 1e3, 1e7, false, true,
        "Carbody roll inertia, full car (vehicle.model = roll). Default 1.38e5 (estimate: the CRH6 carbody's radius of gyration, 107.6 t.m2 at 37.2 t, at twice vehicle.carbody.mass)." => vehicle.carbody_roll_inertia;
    "vehicle.bogie.roll_inertia", Real, "kg.m2", 10.0, 1e5, false, true,
        "Bogie frame roll inertia, full frame (vehicle.model = roll). Default 2840 (estimate: the CRH6 frame's radius of gyration, 2.19 t.m2 at 2.70 t, at twice vehicle.bogie.mass)." => vehicle.bogie_roll_inertia;
    "vehicle.wheelset.roll_inertia", Real, "kg.m2", 10.0, 1e5, false, true,
        "Wheelset roll inertia, full wheelset (vehicle.model = roll). Default 884 (estimate: the CRH6 wheelset's radius of gyration, 0.95 t.m2 at 1.935 t, at twice vehicle.wheelset.mass)." => vehicle.wheelset_roll_inertia;
    "vehicle.primary.half_spacing", Real, "m", 0.1, 2.0, false, true,
        "Lateral half-spacing d_p of the primary springs, one per side of each wheelset (vehicle.model = roll). Default 1.0 (estimate: axle-box springs 2.0 m apart on a standard-gauge bogie)." => vehicle.primary_half_spacing;
    "vehicle.secondary.half_spacing", Real, "m", 0.1, 2.0, false, true,
        "Lateral half-spacing d_s of the air springs, one per side of each bogie (vehicle.model = roll). Default 1.01 (the CRH6 air-spring span 2.02 m; a Velaro value not found)." => vehicle.secondary_half_spacing;
    "track.rails", Integer, "1", 1.0, 2.0, true, false,
        "Number of rails: 1, half the track (the symmetric half of the cross-section), or 2, a left and a right rail on the full-width slab and base, which roll as well (discretization fe). Default 1." => track.rails;
    "track.rail_spacing", Real, "m", 1.0, 2.0, true, true,
        "Lateral distance between the two rails' wheel contact points. Default 1.5 (standard gauge 1.435 m plus the rail head, EN 13848-1 and Zhai 2009); the roll car's wheels are as far apart." => track.rail_spacing;
    "slab.poisson", Real, "1", 0.0, 0.49, true, false,
        "Slab Poisson's ratio; the slab's torsion takes G = E / (2 (1 + nu)). Default 0.2 (uncracked concrete, EN 1992-1-1 3.1.3)." => track.slab_poisson;
    "base.poisson", Real, "1", 0.0, 0.49, true, false,
        "Concrete base Poisson's ratio; the base's torsion takes G = E / (2 (1 + nu)). Default 0.2 (uncracked concrete, EN 1992-1-1 3.1.3)." => track.base_poisson;
    "numerics.zone_points_across", Integer, "1", 2.0, 16.0, true, false,
        "Subgrade contact points across the base's width at each zone point along it, with track.rails = 2 (Gauss-Legendre: exact for the layer's bounce and roll stiffness when all bear). Default 8 (a one-sided trough's peaks within 0.3 % of 16 points': docs/results.md)." => numerics.zone_points_across;
    "settlement.cross_ratio", Real, "1", -1.0, 1.0, true, false,
        "How the settlement varies across the width with track.rails = 2: at y (left positive) it is s(x) (1 + ratio y / base.width), linear across, the left edge (1 + ratio) s, the right edge (1 - ratio) s; 1: a one-sided trough, all under the left edge. Default 0 (the same across)." => settlement.cross_ratio;
    "rail.shear_coefficient", Real, "1", 0.1, 1.0, true, false,
        "Shear coefficient kappa of the rail section in vertical bending, with rail.theory = timoshenko. Default 0.4 (the value Thompson 2009, Railway Noise and Vibration, gives for a UIC 60 rail; not checked against the book here)." => track.rail_shear_coefficient;
    "rail.GA", Real, "N", 1e7, 1e10, true, false,
        "Shear stiffness G A of the rail section (without kappa), with rail.theory = timoshenko. Default 6.13e8: G = E / (2 (1 + nu)) = 7.92e10 Pa for steel (E = 2.06e11 Pa, nu = 0.3) times A = 77.45 cm2 (CHN60, GB 2585; the area not checked against the standard here)." => track.rail_shear_stiffness;
    "rail.rotary_inertia", Real, "kg.m", 0.0, 10.0, true, false,
        "Rotary inertia per metre rho I of the rail section, with rail.theory = timoshenko. Default 0.2525: rho = 7850 kg/m3 times I = 3217 cm4 (CHN60, GB 2585, consistent with rail.EI = 6.625e6 and E = 2.06e11; not checked against the standard here)." => track.rail_rotary_inertia;
    "assessment.sperling_record", Real, "s", 0.0, 3600.0, false, false,
        "The record the Sperling index is computed on. 0: the carbody acceleration weighted in the time domain by (F(f)/f)^(1/3), the index 0.896 a_w^0.3 of its largest value, independent of the record's length; T > 0: the spectrum of GB 5599's form on the run's record zero-padded to T s (the record as it stands when longer). Default 0 (docs/assessment.md)." => assessment.sperling_record;
}

impl Scenario {
    /// Index of the parameter called `name` in [`Scenario::specs`].
    pub fn index_of(name: &str) -> Option<usize> {
        SPECS.iter().position(|s| s.name == name)
    }

    /// The settlement pattern.
    pub fn pattern(&self) -> Pattern {
        self.settlement.pattern
    }

    /// Sets the settlement pattern.
    pub fn set_pattern(&mut self, pattern: Pattern) {
        self.settlement.pattern = pattern;
    }

    /// Sets parameter `index` to a value a user wrote: finite, within the parameter's range and,
    /// for an integer parameter, a whole number. On an error nothing changes.
    pub fn set_checked(&mut self, index: usize, value: f64) -> Result<(), ParamError> {
        let spec = &SPECS[index];
        let whole = spec.kind == ParamKind::Integer;
        if !value.is_finite()
            || value < spec.min
            || value > spec.max
            || (whole && value.fract() != 0.0)
        {
            return Err(spec.error(value, String::new()));
        }
        self.set(index, value);
        Ok(())
    }
}

impl ParamSpec {
    pub(super) fn error(&self, value: f64, extra: String) -> ParamError {
        ParamError {
            name: self.name,
            value,
            unit: self.unit,
            min: self.min,
            max: self.max,
            whole: self.kind == ParamKind::Integer,
            extra,
        }
    }
}
