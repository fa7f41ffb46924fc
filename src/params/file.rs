//! Scenario files: TOML whose tables follow the parameters' dotted names, read through the
//! registry (an unknown key is refused with the nearest known name) and written back.

use std::path::Path;

use super::registry::SPECS;
use super::{MeasuredProfile, ParamError, ParamKind, Scenario, Spectrum, Trough};

/// A scenario file that could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The TOML was malformed.
    #[error("scenario: {0}")]
    Toml(#[from] toml::de::Error),
    /// A key that names no parameter.
    #[error("scenario: unknown parameter `{name}` (did you mean `{suggestion}`?)")]
    Unknown {
        /// The dotted key as written.
        name: String,
        /// The nearest known name.
        suggestion: &'static str,
    },
    /// A value of the wrong kind (a string for a number, a table for a value, …).
    #[error("scenario: {name} = {value}: {expected}")]
    Kind {
        /// The dotted key as written.
        name: String,
        /// The value as TOML.
        value: String,
        /// What was expected.
        expected: &'static str,
    },
    /// A value was out of range.
    #[error("scenario: {0}")]
    Param(#[from] ParamError),
    /// A text parameter, a trough or a profile that could not be taken.
    #[error("scenario: {0}")]
    Text(String),
    /// The file could not be read.
    #[error("scenario {path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        reason: String,
    },
}

/// A scenario file as read ([`Scenario::read_file`]): its scenario and the dotted names it
/// sets, so that a value the file gives can be told from a default.
#[derive(Clone, Debug)]
pub struct ScenarioFile {
    /// The scenario (the defaults where the file is silent).
    pub scenario: Scenario,
    /// The dotted names the file sets, in its order.
    pub names: Vec<String>,
}

impl ScenarioFile {
    /// Whether the file sets the parameter `name`.
    pub fn sets(&self, name: &str) -> bool {
        self.names.iter().any(|n| n == name)
    }

    /// The file sets neither `slab.count` nor `settlement.start`, so the track's length is left
    /// to the passage ([`Scenario::fit_track`]).
    pub fn leaves_track_length(&self) -> bool {
        !self.sets(SLAB_COUNT) && !self.sets(SETTLEMENT_START)
    }
}

/// The number of slabs, the parameter that sets the track's length.
pub const SLAB_COUNT: &str = "slab.count";

/// The first trough's start.
pub const SETTLEMENT_START: &str = "settlement.start";

/// The name of the settlement pattern in scenario files and on the command line (it is an
/// enumeration, not a number of the registry).
pub const PATTERN: &str = "settlement.pattern";

/// The name of the track's discretization in scenario files and on the command line (an
/// enumeration too).
pub const DISCRETIZATION: &str = "numerics.discretization";

/// The rail irregularity's spectrum, or a measured profile's CSV file (x, z in m).
pub const SPECTRUM: &str = "irregularity.spectrum";

/// A measured irregularity profile's CSV file.
pub const IRREGULARITY_FILE: &str = "irregularity.file";

/// The wheel–rail contact law.
pub const CONTACT_LAW: &str = "contact.law";

/// The rail's beam theory.
pub const RAIL_THEORY: &str = "rail.theory";

/// A measured settlement profile's CSV file (x, s in m).
pub const SETTLEMENT_FILE: &str = "settlement.file";

/// The vehicle model (an enumeration).
pub const VEHICLE_MODEL: &str = "vehicle.model";

/// The parameters given as text (enumerations and files) with what each takes.
pub const TEXT_PARAMETERS: &[(&str, &str)] = &[
    (PATTERN, "contact, gapped or partial"),
    (DISCRETIZATION, "fe or modal"),
    (
        SPECTRUM,
        "none, cn-hsr, de-low, de-high or the CSV file of a measured profile",
    ),
    (
        IRREGULARITY_FILE,
        "the CSV file of a measured profile (x, z in m, or x, z_left, z_right with a column per rail)",
    ),
    (CONTACT_LAW, "linear, hertz-conical or hertz-worn"),
    (RAIL_THEORY, "euler or timoshenko"),
    (
        SETTLEMENT_FILE,
        "the CSV file of a measured settlement profile (x, s in m)",
    ),
    (VEHICLE_MODEL, "vertical or roll"),
];

/// Largest scenario file read, bytes (a complete scenario is about 2 kB).
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

impl Scenario {
    /// The known parameter name (numeric or text) nearest to an unknown `name`, for the
    /// message that refuses it: the parameter whose old struct field path (`track.slabs`) is
    /// `name`, else the one at the smallest edit distance.
    pub fn nearest_name(name: &str) -> &'static str {
        if let Some(s) = SPECS.iter().find(|s| s.field.replace(' ', "") == name) {
            return s.name;
        }
        SPECS
            .iter()
            .map(|s| s.name)
            .chain(TEXT_PARAMETERS.iter().map(|t| t.0))
            .min_by_key(|known| strsim::levenshtein(known, name))
            .expect("the registry is not empty")
    }

    /// Sets the text parameter `name` ([`TEXT_PARAMETERS`]) from `value`, files relative to
    /// `base`; `Ok(false)` when `name` is not one. The message names the parameter and what it
    /// takes.
    pub fn set_text(&mut self, name: &str, value: &str, base: &Path) -> Result<bool, String> {
        let expected = |what: &str| format!("{name} = {value}: expected {what}");
        let what = match TEXT_PARAMETERS.iter().find(|t| t.0 == name) {
            Some(t) => t.1,
            None => return Ok(false),
        };
        let read = |file: &str| MeasuredProfile::read(&base.join(file), file);
        let read_rails = |file: &str| MeasuredProfile::read_rails(&base.join(file), file);
        match name {
            PATTERN => self.set_pattern(value.parse().map_err(|_| expected(what))?),
            DISCRETIZATION => {
                self.numerics.discretization = value.parse().map_err(|_| expected(what))?
            }
            CONTACT_LAW => self.track.contact_law = value.parse().map_err(|_| expected(what))?,
            RAIL_THEORY => self.track.rail_theory = value.parse().map_err(|_| expected(what))?,
            VEHICLE_MODEL => self.vehicle.model = value.parse().map_err(|_| expected(what))?,
            SPECTRUM => match value.parse::<Spectrum>() {
                Ok(Spectrum::Measured) => {
                    return Err(expected(
                        "the CSV file itself in place of `file` (or irregularity.file)",
                    ));
                }
                Ok(spectrum) => {
                    self.irregularity.spectrum = spectrum;
                    self.irregularity.measured = None;
                    self.irregularity.measured_right = None;
                }
                Err(_) if value.ends_with(".csv") || base.join(value).is_file() => {
                    let (left, right) = read_rails(value)?;
                    self.irregularity.measured = Some(left);
                    self.irregularity.measured_right = right;
                    self.irregularity.spectrum = Spectrum::Measured;
                }
                Err(_) => return Err(expected(what)),
            },
            IRREGULARITY_FILE => {
                let (left, right) = read_rails(value)?;
                self.irregularity.measured = Some(left);
                self.irregularity.measured_right = right;
                self.irregularity.spectrum = Spectrum::Measured;
            }
            SETTLEMENT_FILE => self.settlement.measured = Some(read(value)?),
            _ => unreachable!("every text parameter is handled"),
        }
        Ok(true)
    }

    /// The text parameter `name` as it is set (a file by its name as given).
    pub fn get_text(&self, name: &str) -> Option<String> {
        Some(match name {
            PATTERN => self.pattern().as_str().to_owned(),
            DISCRETIZATION => self.numerics.discretization.as_str().to_owned(),
            CONTACT_LAW => self.track.contact_law.as_str().to_owned(),
            RAIL_THEORY => self.track.rail_theory.as_str().to_owned(),
            VEHICLE_MODEL => self.vehicle.model.as_str().to_owned(),
            SPECTRUM => self.irregularity.spectrum.as_str().to_owned(),
            IRREGULARITY_FILE => self.irregularity.measured.as_ref()?.file.clone(),
            SETTLEMENT_FILE => self.settlement.measured.as_ref()?.file.clone(),
            _ => return None,
        })
    }

    /// Sets the parameter called `name` (a dotted name, or `settlement.pattern` with the
    /// pattern's name) from its TOML value.
    fn set_from_toml(
        &mut self,
        name: &str,
        value: &toml::Value,
        base: &Path,
    ) -> Result<(), ScenarioError> {
        let kind = |expected| ScenarioError::Kind {
            name: name.to_owned(),
            value: value.to_string(),
            expected,
        };
        if let Some(text) = value.as_str() {
            match self.set_text(name, text, base) {
                Ok(true) => return Ok(()),
                Ok(false) => {}
                Err(message) => return Err(ScenarioError::Text(message)),
            }
        }
        if TEXT_PARAMETERS.iter().any(|t| t.0 == name) {
            return Err(kind("expected a string"));
        }
        match name {
            "settlement.trough" => {
                let list = value
                    .as_array()
                    .ok_or_else(|| kind("expected [[settlement.trough]] tables"))?;
                for (i, t) in list.iter().enumerate() {
                    let t = t
                        .as_table()
                        .ok_or_else(|| kind("expected [[settlement.trough]] tables"))?;
                    let get = |key: &str| {
                        t.get(key)
                            .and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64)))
                            .ok_or_else(|| {
                                ScenarioError::Text(format!(
                                    "settlement.trough {}: needs {key} (m) as a number",
                                    i + 1
                                ))
                            })
                    };
                    if let Some(extra) = t
                        .keys()
                        .find(|k| !["wavelength", "depth", "start"].contains(&k.as_str()))
                    {
                        return Err(ScenarioError::Text(format!(
                            "settlement.trough {}: unknown key `{extra}` (a trough has wavelength, depth and start)",
                            i + 1
                        )));
                    }
                    self.settlement.troughs.push(Trough {
                        wavelength: get("wavelength")?,
                        depth: get("depth")?,
                        start: get("start")?,
                    });
                }
                return Ok(());
            }
            "irregularity.points_right" => {
                let points =
                    points_of(value).ok_or_else(|| kind("expected [[x, value], …] in metres"))?;
                let profile =
                    MeasuredProfile::from_points(name, points).map_err(ScenarioError::Text)?;
                self.irregularity.measured_right = Some(profile);
                return Ok(());
            }
            "settlement.points" | "irregularity.points" => {
                let points =
                    points_of(value).ok_or_else(|| kind("expected [[x, value], …] in metres"))?;
                let profile =
                    MeasuredProfile::from_points(name, points).map_err(ScenarioError::Text)?;
                if name == "settlement.points" {
                    self.settlement.measured = Some(profile);
                } else {
                    self.irregularity.measured = Some(profile);
                    self.irregularity.spectrum = Spectrum::Measured;
                }
                return Ok(());
            }
            _ => {}
        }
        let index = Self::index_of(name).ok_or_else(|| ScenarioError::Unknown {
            name: name.to_owned(),
            suggestion: Scenario::nearest_name(name),
        })?;
        let x = match value {
            toml::Value::Integer(i) => *i as f64,
            toml::Value::Float(x) => *x,
            _ => {
                return Err(kind(match SPECS[index].kind {
                    ParamKind::Real => "expected a number",
                    ParamKind::Integer => "expected a whole number",
                }));
            }
        };
        self.set_checked(index, x)?;
        Ok(())
    }

    /// Sets every value of `table` (its keys under `prefix`), adding the dotted names it sets
    /// to `names`.
    fn apply_table(
        &mut self,
        table: &toml::Table,
        prefix: &str,
        base: &Path,
        names: &mut Vec<String>,
    ) -> Result<(), ScenarioError> {
        for (key, value) in table {
            let name = if prefix.is_empty() {
                key.clone()
            } else {
                format!("{prefix}.{key}")
            };
            match value {
                toml::Value::Table(inner) => self.apply_table(inner, &name, base, names)?,
                _ => {
                    self.set_from_toml(&name, value, base)?;
                    names.push(name);
                }
            }
        }
        Ok(())
    }

    /// Reads a scenario from TOML text whose keys are the parameters' dotted names (as tables,
    /// `[subgrade]` `stiffness = …`, or as dotted keys, `subgrade.stiffness = …`); absent
    /// parameters keep their defaults. An unknown key is refused with the nearest known name,
    /// a value out of range or an integer parameter given a fraction with the name as written
    /// and the valid range.
    pub fn from_toml_str(text: &str) -> Result<Scenario, ScenarioError> {
        Self::from_toml_in(text, Path::new("."))
    }

    /// [`Scenario::from_toml_str`] with profile files relative to `base`.
    pub fn from_toml_in(text: &str, base: &Path) -> Result<Scenario, ScenarioError> {
        let (scenario, _) = Self::parse_toml(text, base)?;
        scenario.validate()?;
        Ok(scenario)
    }

    /// The scenario of a TOML text, each value checked on its own, and the dotted names the
    /// text sets.
    fn parse_toml(text: &str, base: &Path) -> Result<(Scenario, Vec<String>), ScenarioError> {
        let table: toml::Table = text.parse()?;
        let mut scenario = Scenario::default();
        let mut names = Vec::new();
        scenario.apply_table(&table, "", base, &mut names)?;
        Ok((scenario, names))
    }

    /// Reads a scenario file (a regular file of at most [`MAX_SCENARIO_BYTES`]).
    pub fn from_file(path: &std::path::Path) -> Result<Scenario, ScenarioError> {
        let text = Self::read_text(path)?;
        Self::from_toml_in(&text, path.parent().unwrap_or(Path::new(".")))
    }

    /// Reads a scenario file as [`Scenario::from_file`] does, and says which parameters it
    /// sets. A file that sets neither `slab.count` nor `settlement.start` leaves the track's
    /// length to the passage ([`Scenario::fit_track`]): its conditions are checked on the track
    /// fitted to what it gives, and the caller fits the track once the scenario is complete.
    pub fn read_file(path: &std::path::Path) -> Result<ScenarioFile, ScenarioError> {
        let text = Self::read_text(path)?;
        Self::read_toml(&text, path.parent().unwrap_or(Path::new(".")))
    }

    /// Reads a scenario from TOML text as [`Scenario::read_file`] reads a file's, profile
    /// files relative to `base`.
    pub fn read_toml(text: &str, base: &Path) -> Result<ScenarioFile, ScenarioError> {
        let (scenario, names) = Self::parse_toml(text, base)?;
        let file = ScenarioFile { scenario, names };
        let mut check = file.scenario.clone();
        if file.leaves_track_length() {
            check.fit_track();
        }
        check.validate()?;
        Ok(file)
    }

    /// The text of a scenario file: a regular file of at most [`MAX_SCENARIO_BYTES`].
    fn read_text(path: &std::path::Path) -> Result<String, ScenarioError> {
        let io = |reason: String| ScenarioError::Io {
            path: path.display().to_string(),
            reason,
        };
        let meta = std::fs::metadata(path).map_err(|e| io(e.to_string()))?;
        if !meta.is_file() {
            return Err(io("not a regular file".into()));
        }
        if meta.len() > MAX_SCENARIO_BYTES {
            return Err(io(format!(
                "{} bytes: a scenario file may have at most {MAX_SCENARIO_BYTES}",
                meta.len()
            )));
        }
        std::fs::read_to_string(path).map_err(|e| io(e.to_string()))
    }

    /// The scenario as TOML text, every parameter under its dotted name.
    pub fn to_toml_string(&self) -> String {
        let mut root = toml::Table::new();
        let mut put = |name: &str, value: toml::Value| {
            let mut parts: Vec<&str> = name.split('.').collect();
            let leaf = parts.pop().expect("a dotted name");
            let mut table = &mut root;
            for part in parts {
                table = table
                    .entry(part)
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .expect("registry names never make a value a table");
            }
            table.insert(leaf.to_owned(), value);
        };
        for &(name, _) in TEXT_PARAMETERS {
            // Measured profiles travel inline (the file need not be there where it is read).
            if [
                SPECTRUM,
                PATTERN,
                DISCRETIZATION,
                CONTACT_LAW,
                RAIL_THEORY,
                VEHICLE_MODEL,
            ]
            .contains(&name)
                && !(name == SPECTRUM && self.irregularity.spectrum == Spectrum::Measured)
            {
                put(name, toml::Value::String(self.get_text(name).expect("set")));
            }
        }
        let inline = |p: &MeasuredProfile| {
            toml::Value::Array(
                p.points
                    .iter()
                    .map(|&(x, z)| {
                        toml::Value::Array(vec![toml::Value::Float(x), toml::Value::Float(z)])
                    })
                    .collect(),
            )
        };
        if let Some(p) = &self.settlement.measured {
            put("settlement.points", inline(p));
        }
        if let Some(p) = &self.irregularity.measured {
            put("irregularity.points", inline(p));
        }
        if let Some(p) = &self.irregularity.measured_right {
            put("irregularity.points_right", inline(p));
        }
        if !self.settlement.troughs.is_empty() {
            put(
                "settlement.trough",
                toml::Value::Array(
                    self.settlement
                        .troughs
                        .iter()
                        .map(|t| {
                            let mut table = toml::Table::new();
                            table.insert("wavelength".into(), toml::Value::Float(t.wavelength));
                            table.insert("depth".into(), toml::Value::Float(t.depth));
                            table.insert("start".into(), toml::Value::Float(t.start));
                            toml::Value::Table(table)
                        })
                        .collect(),
                ),
            );
        }
        for (i, spec) in SPECS.iter().enumerate() {
            let v = self.get(i);
            put(
                spec.name,
                match spec.kind {
                    ParamKind::Real => toml::Value::Float(v),
                    ParamKind::Integer => toml::Value::Integer(v as i64),
                },
            );
        }
        toml::to_string(&root).expect("a table of numbers and a string always serialises")
    }
}

/// `[[x, value], …]` as points.
fn points_of(value: &toml::Value) -> Option<Vec<(f64, f64)>> {
    let number = |v: &toml::Value| v.as_float().or(v.as_integer().map(|i| i as f64));
    value
        .as_array()?
        .iter()
        .map(|p| {
            let p = p.as_array()?;
            (p.len() == 2).then_some(())?;
            Some((number(&p[0])?, number(&p[1])?))
        })
        .collect()
}
