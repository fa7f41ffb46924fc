//! The structural configuration of a SlabTrack FMU, `resources/config.toml`: the wheel count,
//! who owns the contact, the rails, and a measured irregularity packaged with it. Fixed when
//! the FMU is packaged (`slabtrack fmu build`), read at instantiation; it decides the variable
//! table ([`Variant`]).
//!
//! ```toml
//! wheels = 8
//! coupling = "force"      # default "kinematics"
//! rails = 2               # default 1; 2 with coupling = "force" only
//! irregularity = [[0.0, 0.0], [1.0, 1e-4]]   # x, z in m, for irregularity.spectrum = file
//! ```

use serde::{Deserialize, Serialize};
use slabtrack::Scenario;
use slabtrack::params::MeasuredProfile;
use slabtrack_fmi_export::wheels::Coupling;
use slabtrack_fmi_export::{Failure, FmiResult, config as file};

/// Where the packaged profile comes from, as error messages and the scenario name it.
pub(crate) const PACKAGED_PROFILE: &str = "resources/config.toml";

/// The structural configuration: how many wheels the interface has, and a measured rail
/// irregularity packaged with the FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Number of wheels N (4 per car).
    pub wheels: usize,
    /// A measured irregularity (x, z in m, x increasing) for `irregularity.spectrum = file`
    /// (`slabtrack fmu build --irregularity FILE.csv`).
    pub irregularity: Option<Vec<(f64, f64)>>,
    /// Which side owns the wheel–rail contact: the track (`kinematics`, SlabTrack) or the
    /// vehicle (`force`, SlabTrackForce).
    pub coupling: Coupling,
    /// The rails of the packaged track, the start value of `track.rails`: 1, or 2 for the
    /// force coupling on the two-rail track (`rails = 2`, SlabTrackForceTwoRail; wheel k on
    /// the rail `wheel[k].rail` names, by default the left rail for even 0-based k, the right
    /// for odd k).
    pub rails: usize,
}

/// The FMUs one library packages, as its configuration selects them: each declares the rows
/// of the variable table that name it ([`crate::variables::Variants`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// `SlabTrack`: wheel kinematics in, contact forces out.
    Kinematic,
    /// `SlabTrackForce`: contact forces in, the running surface and the compliance out.
    Force,
    /// `SlabTrackForceTwoRail`: the force coupling on the two-rail track.
    ForceTwoRail,
}

impl Variant {
    /// Every variant, in the order the documentation lists them.
    pub const ALL: [Variant; 3] = [Variant::Kinematic, Variant::Force, Variant::ForceTwoRail];

    /// The model name of the FMU (`modelName`, the `.fmu` file stem).
    pub fn model_name(self) -> &'static str {
        match self {
            Variant::Kinematic => "SlabTrack",
            Variant::Force => "SlabTrackForce",
            Variant::ForceTwoRail => "SlabTrackForceTwoRail",
        }
    }
}

/// The file as written: unknown keys are refused.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    wheels: usize,
    #[serde(default, skip_serializing_if = "is_kinematics")]
    coupling: Coupling,
    #[serde(default = "one_rail", skip_serializing_if = "is_one_rail")]
    rails: usize,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    irregularity: Vec<[f64; 2]>,
}

fn is_kinematics(c: &Coupling) -> bool {
    *c == Coupling::Kinematics
}

fn one_rail() -> usize {
    1
}

fn is_one_rail(r: &usize) -> bool {
    *r == 1
}

impl Config {
    /// `wheels` wheels, no packaged irregularity, kinematic coupling.
    pub fn with_wheels(wheels: usize) -> Self {
        Self {
            wheels,
            irregularity: None,
            coupling: Coupling::Kinematics,
            rails: 1,
        }
    }

    /// `wheels` wheels, no packaged irregularity, force coupling.
    pub fn force(wheels: usize) -> Self {
        Self {
            coupling: Coupling::Force,
            ..Self::with_wheels(wheels)
        }
    }

    /// `wheels` wheels, force coupling on the two-rail track.
    pub fn force_two_rails(wheels: usize) -> Self {
        Self {
            rails: 2,
            ..Self::force(wheels)
        }
    }

    /// The FMU this configuration packages.
    pub fn variant(&self) -> Variant {
        match (self.coupling, self.rails) {
            (Coupling::Kinematics, _) => Variant::Kinematic,
            (Coupling::Force, 2) => Variant::ForceTwoRail,
            (Coupling::Force, _) => Variant::Force,
        }
    }

    /// The scenario the FMU starts from: the default one with this configuration's rails.
    pub(crate) fn scenario(&self) -> Scenario {
        scenario_with_rails(self.rails)
    }

    /// Reads `resources/config.toml`, checking every value.
    pub fn parse(text: &str) -> FmiResult<Config> {
        let f: File = file::parse(text)?;
        let wheels = file::check_wheels(f.wheels)?;
        if !matches!(f.rails, 1 | 2) {
            return Err(Failure::error(format!(
                "rails = {}: expected 1 or 2",
                f.rails
            )));
        }
        if f.rails == 2 && f.coupling != Coupling::Force {
            return Err(Failure::error(
                "rails = 2 needs coupling = \"force\" (the wheels as contact springs on two \
                 rails are not built)",
            ));
        }
        let irregularity = if f.irregularity.is_empty() {
            None
        } else {
            let points: Vec<(f64, f64)> = f.irregularity.iter().map(|p| (p[0], p[1])).collect();
            MeasuredProfile::from_points(PACKAGED_PROFILE, points.clone())
                .map_err(Failure::error)?;
            Some(points)
        };
        Ok(Config {
            wheels,
            irregularity,
            coupling: f.coupling,
            rails: f.rails,
        })
    }

    /// The text of `resources/config.toml` for this configuration.
    pub fn text(&self) -> String {
        file::text(&File {
            wheels: self.wheels,
            coupling: self.coupling,
            rails: self.rails,
            irregularity: self
                .irregularity
                .iter()
                .flatten()
                .map(|&(x, z)| [x, z])
                .collect(),
        })
    }
}

/// The default scenario with `rails` rails.
pub(crate) fn scenario_with_rails(rails: usize) -> Scenario {
    let mut s = Scenario::default();
    s.track.rails = rails;
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every configuration the library packages reads back as written, a measured profile's
    /// points bit for bit (the profile is the rail of `irregularity.spectrum = file`).
    #[test]
    fn the_text_reads_back() {
        let mut measured = Config::with_wheels(8);
        measured.irregularity = Some(vec![
            (0.0, -0.0),
            (0.1, 1e-7),
            (2.5, 1.234_567_890_123_4e-3),
        ]);
        for c in [
            Config::with_wheels(4),
            Config::force(4),
            Config::force_two_rails(8),
            measured,
        ] {
            let text = c.text();
            let back = Config::parse(&text).unwrap_or_else(|e| panic!("{text}: {}", e.message));
            assert_eq!(back, c, "{text}");
            for (a, b) in back
                .irregularity
                .iter()
                .flatten()
                .zip(c.irregularity.iter().flatten())
            {
                assert_eq!(a.1.to_bits(), b.1.to_bits(), "{text}");
            }
        }
    }

    /// A bad file is refused naming the key and what it must be.
    #[test]
    fn bad_files_name_the_key() {
        for (text, expected) in [
            ("wheels = 0\n", "wheels = 0: must be in [1, 400]"),
            ("wheels = 4\nrails = 3\n", "rails = 3: expected 1 or 2"),
            (
                "wheels = 4\nrails = 2\n",
                "rails = 2 needs coupling = \"force\"",
            ),
            (
                "wheels = 4\ncoupling = \"both\"\n",
                "line 2: unknown variant `both`",
            ),
            ("wheels = 4\nspeed = 3\n", "line 2: unknown field `speed`"),
            ("coupling = \"force\"\n", "missing field `wheels`"),
        ] {
            let e = Config::parse(text).expect_err(text);
            assert!(e.message.contains(expected), "{text}: {}", e.message);
        }
    }
}
