//! The scenario of one case, built as `slabtrack solve` builds it from its flags (so that any
//! case of a study reproduces with that command), and a passage of which only the summary and
//! the engineering indices are kept.
//!
//! The flags are checked one by one as they are applied, each refusal naming the value as the
//! user wrote it (`--speed 0.01 km/h: vehicle.speed = …`, `--set numerics.dt=abc: 'abc' is not
//! a number`); the conditions that tie parameters together are left to
//! [`Scenario::validate_passage`].

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use slabtrack::{Coupled, ParamError, Pattern, Scenario, Summary};

use crate::indices::{Indices, Limits, Values};

/// Asked between the rows of a passage: `Some(reason)` ends it with the reason as its error
/// (a signal, a cancelled task).
pub type Stop<'a> = dyn Fn() -> Option<String> + Sync + 'a;

/// The command-line flags that set a parameter, to name a refused value as the user wrote it.
#[derive(Clone, Copy, Debug, Default)]
pub struct Flags<'a> {
    /// `--wavelength`, m.
    pub wavelength: Option<f64>,
    /// `--depth`, m.
    pub depth: Option<f64>,
    /// `--speed`, km/h.
    pub speed_kmh: Option<f64>,
    /// `--irregularity`: a spectrum or a file.
    pub irregularity: Option<&'a str>,
    /// `--seed`, as written.
    pub seed: Option<&'a str>,
    /// `--settlement`: a measured settlement profile.
    pub settlement: Option<&'a std::path::Path>,
    /// The `--set` items (a parameter they name is written as `--set` wrote it).
    pub set: &'a [String],
    /// How the messages name the `set` items' option: `--set` when `None`.
    pub set_option: Option<&'a str>,
}

impl Flags<'_> {
    /// `e` with the flag that set the parameter in front, where a flag did (and no later
    /// `--set` item overrode it): `--speed 0.01 km/h: vehicle.speed = 0.002778 m/s: …`.
    pub fn name(&self, e: &ParamError) -> String {
        let by_set = self
            .set
            .iter()
            .any(|item| item.split_once('=').is_some_and(|(n, _)| n == e.name));
        let flag = match e.name {
            _ if by_set => None,
            "vehicle.speed" => self.speed_kmh.map(|v| format!("--speed {v} km/h")),
            "settlement.wavelength" => self.wavelength.map(|l| format!("--wavelength {l}")),
            "settlement.start" => self.wavelength.map(|l| {
                format!(
                    "--wavelength {l} (which moves settlement.start to keep the trough centred)"
                )
            }),
            "settlement.depth" => self.depth.map(|h| format!("--depth {h}")),
            "irregularity.seed" => self.seed.map(|v| format!("--seed {v}")),
            _ => None,
        };
        match flag {
            Some(f) => format!("{f}: {e}"),
            None => e.to_string(),
        }
    }
}

/// Where a case's scenario comes from.
#[derive(Clone, Copy, Debug)]
pub enum Source<'a> {
    /// The default case ([`Scenario::default`]).
    Default,
    /// A scenario file (TOML).
    File(&'a Path),
    /// TOML text, profile files relative to `base`.
    Toml {
        /// The text.
        text: &'a str,
        /// The folder profile files are relative to.
        base: &'a Path,
    },
}

impl<'a> From<Option<&'a PathBuf>> for Source<'a> {
    fn from(file: Option<&'a PathBuf>) -> Self {
        file.map_or(Source::Default, |p| Source::File(p))
    }
}

/// Why a case's scenario was refused; its text is the message the command line prints.
#[derive(Clone, Debug, PartialEq)]
pub enum CaseError {
    /// The scenario file or text could not be read (malformed TOML, a value of the wrong
    /// kind, an unreadable file).
    Scenario(String),
    /// A parameter refused: unknown, out of its range, or breaking a condition with others.
    Parameter {
        /// The parameter's dotted name as written.
        name: String,
        /// The message, naming the value as written and the valid range.
        message: String,
    },
    /// An option refused (a malformed `--set` item, `--seed`, …).
    Input(String),
}

impl std::fmt::Display for CaseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CaseError::Scenario(m) | CaseError::Input(m) => f.write_str(m),
            CaseError::Parameter { message, .. } => f.write_str(message),
        }
    }
}

impl std::error::Error for CaseError {}

impl From<CaseError> for String {
    fn from(e: CaseError) -> String {
        e.to_string()
    }
}

impl CaseError {
    fn of_scenario(e: slabtrack::ScenarioError) -> CaseError {
        use slabtrack::ScenarioError as E;
        let message = e.to_string();
        match e {
            E::Unknown { name, .. } | E::Kind { name, .. } => {
                CaseError::Parameter { name, message }
            }
            E::Param(p) => CaseError::Parameter {
                name: p.name.to_string(),
                message,
            },
            _ => CaseError::Scenario(message),
        }
    }

    fn param(e: &ParamError, message: String) -> CaseError {
        CaseError::Parameter {
            name: e.name.to_string(),
            message,
        }
    }
}

/// Builds the scenario from a file and the command-line overrides, each `--set` value checked
/// on its own (a number, a whole number for an integer parameter, within its range); the
/// conditions that tie parameters together are left to [`Scenario::validate_passage`]. Where
/// neither the file nor a `--set` item gives `slab.count` or `settlement.start`, the track
/// grows to hold the passage when the default 24 slabs do not ([`Scenario::fit_track`]).
pub fn build(
    file: Option<&PathBuf>,
    pattern: Option<Pattern>,
    flags: &Flags<'_>,
) -> Result<Scenario, String> {
    Ok(build_from(file.into(), pattern, flags)?)
}

/// [`build`] from any [`Source`], its refusals typed.
pub fn build_from(
    source: Source<'_>,
    pattern: Option<Pattern>,
    flags: &Flags<'_>,
) -> Result<Scenario, CaseError> {
    let read = match source {
        Source::Default => None,
        Source::File(path) => Some(Scenario::read_file(path)),
        Source::Toml { text, base } => Some(Scenario::read_toml(text, base)),
    };
    let (mut s, mut fit_track) = match read {
        Some(file) => {
            let file = file.map_err(CaseError::of_scenario)?;
            let fit = file.leaves_track_length();
            (file.scenario, fit)
        }
        None => (Scenario::default(), true),
    };
    fit_track &= !flags.set.iter().any(|item| {
        item.split_once('=').is_some_and(|(n, _)| {
            [
                slabtrack::params::SLAB_COUNT,
                slabtrack::params::SETTLEMENT_START,
            ]
            .contains(&n)
        })
    });
    if let Some(p) = pattern {
        s.set_pattern(p);
    }
    if let Some(l) = flags.wavelength {
        // Keep the trough centred where it was.
        let centre = s.settlement.centre();
        s.settlement.wavelength = l;
        s.settlement.start = centre - 0.5 * l;
    }
    if let Some(h) = flags.depth {
        s.settlement.depth = h;
    }
    if let Some(v) = flags.speed_kmh {
        s.vehicle.speed = v / 3.6;
    }
    let here = std::path::Path::new(".");
    if let Some(i) = flags.irregularity {
        s.set_text(slabtrack::params::SPECTRUM, i, here)
            .map_err(|e| CaseError::Parameter {
                name: slabtrack::params::SPECTRUM.into(),
                message: format!("--irregularity {i}: {e}"),
            })?;
    }
    if let Some(seed) = flags.seed {
        let index = Scenario::index_of("irregularity.seed").expect("a registered parameter");
        let v: f64 = seed
            .trim()
            .parse()
            .map_err(|_| CaseError::Input(format!("--seed {seed}: not a whole number")))?;
        s.set_checked(index, v)
            .map_err(|e| CaseError::param(&e, format!("--seed {seed}: {e}")))?;
    }
    if let Some(file) = flags.settlement {
        let shown = file.display().to_string();
        s.set_text(slabtrack::params::SETTLEMENT_FILE, &shown, here)
            .map_err(|e| CaseError::Parameter {
                name: slabtrack::params::SETTLEMENT_FILE.into(),
                message: format!("--settlement {shown}: {e}"),
            })?;
    }
    let option = flags.set_option.unwrap_or("--set");
    for item in flags.set {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| CaseError::Input(format!("{option} {item}: expected NAME=VALUE")))?;
        let refused = |message: String| CaseError::Parameter {
            name: name.to_string(),
            message,
        };
        if s.set_text(name, value, here)
            .map_err(|e| refused(format!("{option} {item}: {e}")))?
        {
            continue;
        }
        let index = Scenario::index_of(name).ok_or_else(|| {
            refused(format!(
                "{option} {item}: no parameter named '{name}' (did you mean `{}`? `slabtrack params` \
                 lists every parameter with its unit, default and range, as docs/parameters.md does)",
                Scenario::nearest_name(name)
            ))
        })?;
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| refused(format!("{option} {item}: '{value}' is not a number")))?;
        s.set_checked(index, v)
            .map_err(|e| CaseError::param(&e, e.to_string()))?;
    }
    if fit_track {
        s.fit_track();
    }
    Ok(s)
}

/// Builds the scenario from a file and the command-line overrides, validated for a passage.
pub fn scenario(
    file: Option<&PathBuf>,
    pattern: Option<Pattern>,
    flags: &Flags<'_>,
) -> Result<Scenario, String> {
    Ok(scenario_from(file.into(), pattern, flags)?)
}

/// [`scenario`] from any [`Source`], its refusals typed.
pub fn scenario_from(
    source: Source<'_>,
    pattern: Option<Pattern>,
    flags: &Flags<'_>,
) -> Result<Scenario, CaseError> {
    let s = build_from(source, pattern, flags)?;
    s.validate_passage()
        .map_err(|e| CaseError::param(&e, flags.name(&e)))?;
    Ok(s)
}

/// Moves the vehicle forward so that its leading wheel starts `lead_in` metres before the
/// settlement zone's first point, on a smooth rail (`irregularity.spectrum = none`) and only
/// when that is ahead of where it starts: there the approach over flat, evenly supported track
/// is the moving start's steady state and changes no index beyond the start's own transient,
/// so the time steps over it can be left out (docs/results.md measures what a lead-in moves).
/// A rough rail excites the vehicle all along, so its lead-in is kept. Returns whether the
/// start moved.
pub fn shorten_lead_in(s: &mut Scenario, lead_in: f64) -> bool {
    if s.irregularity.spectrum != slabtrack::Spectrum::None {
        return false;
    }
    let zone = s
        .settlement
        .intervals()
        .iter()
        .map(|i| i.0)
        .fold(f64::INFINITY, f64::min);
    let x0 = zone - lead_in;
    if x0 > s.vehicle.x0 {
        s.vehicle.x0 = x0;
        true
    } else {
        false
    }
}

/// What [`assessed_passage`] keeps of a passage.
#[derive(Clone, Debug)]
pub struct Assessed {
    /// The summary of the rows run.
    pub summary: Summary,
    /// The engineering indices of the rows run.
    pub values: Values,
    /// The passage ended at the row after which an index that can only grow broke its limit.
    pub broke: bool,
    /// Every point of the zone bore on the settled surface at rest and in every row run, by
    /// the solves' own contact sets: under the partial-contact pattern the passage is then the
    /// contact pattern's as well ([`slabtrack::Coupled::zone_bears_at_rest`]).
    pub zone_bore: bool,
}

/// One passage of `s` of which only the summary and the engineering indices are kept (they
/// cover the static start and every step); a reason from `stop` ends it with the reason as its
/// error. With `limits` the passage also ends at the first row after which an index that can
/// only grow breaks its limit ([`Indices::breaks`]): its verdict is then known to be a failure,
/// its indices are those of the rows so far, and [`Assessed::broke`] says so.
pub fn assessed_passage(
    s: &Scenario,
    stop: &Stop<'_>,
    limits: Option<&Limits>,
) -> Result<Assessed, String> {
    let mut model = Coupled::new(s).map_err(|e| e.to_string())?;
    model.without_envelope();
    let mut m = Summary::default();
    let mut indices = Indices::new(&model.columns(), Some(s.vehicle.static_wheel_load()))
        .with_sperling_record(s.assessment.sperling_record);
    let mut stopped = None;
    let mut broke = false;
    model
        .run_into(
            &mut m,
            |row| {
                indices.push(row);
                stopped = stop();
                broke = limits.is_some_and(|l| indices.breaks(l));
                if stopped.is_some() || broke {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            },
            |_| {},
        )
        .map_err(|e| e.to_string())?;
    if let Some(reason) = stopped.or_else(stop) {
        return Err(reason);
    }
    let zone_bore = model.zone_bears_at_rest() == Some(true) && m.zone_contact_ratio_min == 1.0;
    Ok(Assessed {
        values: indices.values(),
        summary: m,
        broke,
        zone_bore,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a smooth rail the leading wheel is moved to `lead_in` before the zone's first point
    /// (the first of several troughs), never back; a rough rail keeps its start.
    #[test]
    fn the_lead_in_is_shortened_on_a_smooth_rail_only() {
        let mut s = Scenario::default();
        let zone = s.settlement.start;
        assert!(shorten_lead_in(&mut s, 15.0));
        assert_eq!(s.vehicle.x0, zone - 15.0);
        // Already closer than 40 m: unchanged.
        assert!(!shorten_lead_in(&mut s, 40.0));
        assert_eq!(s.vehicle.x0, zone - 15.0);
        let mut s = Scenario::default();
        s.settlement.troughs.push(slabtrack::params::Trough {
            wavelength: 5.0,
            depth: 0.01,
            start: zone - 25.0,
        });
        let x0 = s.vehicle.x0;
        assert!(
            !shorten_lead_in(&mut s, 15.0),
            "15 m before the first trough is behind the start"
        );
        assert_eq!(s.vehicle.x0, x0);
        let mut s = Scenario::default();
        s.irregularity.spectrum = slabtrack::Spectrum::ChineseHsr;
        assert!(!shorten_lead_in(&mut s, 15.0));
        assert_eq!(s.vehicle.x0, Scenario::default().vehicle.x0);
    }

    fn passage(wavelength: f64, depth: f64, pattern: Pattern) -> Assessed {
        // The leading wheel 5 m before the zone (centred at 60 m), 2 m of run-out: short
        // passages, the trough and the whole car over it.
        let set = [
            format!("vehicle.x0={}", 55.0 - wavelength / 2.0),
            "run.run_out=2".to_string(),
        ];
        let flags = Flags {
            wavelength: Some(wavelength),
            depth: Some(depth),
            speed_kmh: Some(300.0),
            set: &set,
            ..Default::default()
        };
        let s = scenario(None, Some(pattern), &flags).expect("a valid case");
        assessed_passage(&s, &|| None, None).expect("a passage")
    }

    /// Where the zone bears on the settled surface at rest and in every row, the partial-contact
    /// passage is the contact pattern's: the same indices, to the last bit (L = 20 m, 5 mm: the
    /// track follows the trough). Where the track bridges part of the trough (L = 5 m, 3 mm),
    /// the passage says so and the patterns differ.
    #[test]
    fn a_partial_passage_whose_zone_bore_is_the_contact_passage() {
        let partial = passage(20.0, 5e-3, Pattern::Partial);
        let contact = passage(20.0, 5e-3, Pattern::Contact);
        assert!(partial.zone_bore && contact.zone_bore);
        assert_eq!(partial.summary.steps, contact.summary.steps);
        assert_eq!(
            format!("{:?}", partial.values),
            format!("{:?}", contact.values)
        );
        let partial = passage(5.0, 3e-3, Pattern::Partial);
        let contact = passage(5.0, 3e-3, Pattern::Contact);
        assert!(!partial.zone_bore && contact.zone_bore);
        let (a, b) = (
            partial.values.get("base_stress_max_Pa").expect("assessed"),
            contact.values.get("base_stress_max_Pa").expect("assessed"),
        );
        assert!((a - b).abs() > 1e-3 * b, "{a} {b}");
    }
}
