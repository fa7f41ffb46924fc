//! The structural configuration of a RailVehicle FMU, `resources/config.toml`: the vehicle
//! model, the wheel count and who owns the contact. Fixed when the FMU is packaged
//! (`slabtrack fmu build`), read at instantiation; it decides the variable table ([`Variant`]).
//!
//! ```toml
//! wheels = 8
//! coupling = "force"      # default "kinematics"
//! vehicle = "roll"        # default "vertical"
//! ```

use serde::{Deserialize, Serialize};
use slabtrack::VehicleModel;
use slabtrack_fmi_export::wheels::Coupling;
use slabtrack_fmi_export::{Failure, FmiResult, config as file};

/// The structural configuration: the vehicle model, how many wheels (4 per car, 8 with the
/// roll car), and which side owns the wheel–rail contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Config {
    /// The vehicle model (`vehicle = "vertical" | "roll"`).
    pub model: VehicleModel,
    /// Number of wheels N = 4 × cars (8 × cars with the roll car).
    pub wheels: usize,
    /// `kinematics` (RailVehicle: the track's contact force in, wheel kinematics out) or
    /// `force` (RailVehicleForce: the rail's height and velocity in, the vehicle's own
    /// contact force out).
    pub coupling: Coupling,
}

/// The FMUs one library packages, as its configuration selects them: each declares the rows
/// of the variable table that name it ([`crate::variables::Variants`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// `RailVehicle`: the vertical car, contact forces in, wheel kinematics out.
    Vertical,
    /// `RailVehicleForce`: the vertical car computing its own contact force.
    Force,
    /// `RailVehicleRoll`: the roll car on two rails.
    Roll,
    /// `RailVehicleRollForce`: the roll car computing its own contact force.
    RollForce,
}

impl Variant {
    /// Every variant, in the order the documentation lists them.
    pub const ALL: [Variant; 4] = [
        Variant::Vertical,
        Variant::Force,
        Variant::Roll,
        Variant::RollForce,
    ];

    /// The model name of the FMU (`modelName`, the `.fmu` file stem).
    pub fn model_name(self) -> &'static str {
        match self {
            Variant::Vertical => "RailVehicle",
            Variant::Force => "RailVehicleForce",
            Variant::Roll => "RailVehicleRoll",
            Variant::RollForce => "RailVehicleRollForce",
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
    #[serde(default, skip_serializing_if = "Option::is_none")]
    vehicle: Option<String>,
}

fn is_kinematics(c: &Coupling) -> bool {
    *c == Coupling::Kinematics
}

impl Config {
    /// `wheels` wheels, kinematic coupling.
    pub fn with_wheels(wheels: usize) -> Self {
        Config {
            model: VehicleModel::Vertical,
            wheels,
            coupling: Coupling::Kinematics,
        }
    }

    /// The FMU this configuration packages.
    pub fn variant(&self) -> Variant {
        match (self.model, self.coupling) {
            (VehicleModel::Vertical, Coupling::Kinematics) => Variant::Vertical,
            (VehicleModel::Vertical, Coupling::Force) => Variant::Force,
            (VehicleModel::Roll, Coupling::Kinematics) => Variant::Roll,
            (VehicleModel::Roll, Coupling::Force) => Variant::RollForce,
        }
    }

    pub(crate) fn wheels_per_car(&self) -> usize {
        match self.model {
            VehicleModel::Vertical => 4,
            VehicleModel::Roll => 8,
        }
    }

    pub(crate) fn cars(&self) -> usize {
        self.wheels / self.wheels_per_car()
    }

    pub(crate) fn roll(&self) -> bool {
        self.model == VehicleModel::Roll
    }

    /// Reads `resources/config.toml`, checking every value.
    pub fn parse(text: &str) -> FmiResult<Config> {
        let f: File = file::parse(text)?;
        let model = match &f.vehicle {
            Some(v) => v
                .parse()
                .map_err(|e| Failure::error(format!("vehicle = {v}: {e}")))?,
            None => VehicleModel::Vertical,
        };
        let config = Config {
            model,
            wheels: f.wheels,
            coupling: f.coupling,
        };
        let per_car = config.wheels_per_car();
        let wheels = f.wheels;
        if wheels == 0 || !wheels.is_multiple_of(per_car) || wheels > 8 * per_car {
            let which = if config.roll() {
                " (vehicle = roll)"
            } else {
                ""
            };
            return Err(Failure::error(format!(
                "wheels = {wheels}: must be {per_car} × cars with 1 to 8 cars{which}"
            )));
        }
        Ok(config)
    }

    /// The text of `resources/config.toml` for this configuration.
    pub fn text(&self) -> String {
        file::text(&File {
            wheels: self.wheels,
            coupling: self.coupling,
            vehicle: self.roll().then(|| self.model.to_string()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every configuration the library packages reads back as written.
    #[test]
    fn the_text_reads_back() {
        let roll = Config {
            model: VehicleModel::Roll,
            ..Config::with_wheels(16)
        };
        for c in [
            Config::with_wheels(4),
            Config {
                coupling: Coupling::Force,
                ..Config::with_wheels(8)
            },
            roll,
            Config {
                coupling: Coupling::Force,
                ..roll
            },
        ] {
            let text = c.text();
            let back = Config::parse(&text).unwrap_or_else(|e| panic!("{text}: {}", e.message));
            assert_eq!(back, c, "{text}");
        }
    }

    /// A bad file is refused naming the key and what it must be.
    #[test]
    fn bad_files_name_the_key() {
        for (text, expected) in [
            (
                "wheels = 6\n",
                "wheels = 6: must be 4 × cars with 1 to 8 cars",
            ),
            (
                "wheels = 4\nvehicle = \"roll\"\n",
                "wheels = 4: must be 8 × cars with 1 to 8 cars (vehicle = roll)",
            ),
            ("wheels = 4\nvehicle = \"tilt\"\n", "vehicle = tilt: "),
            ("wheels = 4\nrails = 2\n", "line 2: unknown field `rails`"),
            ("wheels = \"four\"\n", "line 1: invalid type"),
        ] {
            let e = Config::parse(text).expect_err(text);
            assert!(e.message.contains(expected), "{text}: {}", e.message);
        }
    }
}
