//! The sweep's axes from the command line: wavelength and speed lists, the depth range or list.
//!
//! Values are checked against the parameter registry's ranges so that a bad axis is refused
//! before any case runs, with the option, the parameter and its valid range in the message.

use slabtrack::Scenario;

/// The registry's valid range of parameter `name`.
fn range(name: &str) -> (f64, f64, &'static str) {
    let spec = &Scenario::specs()[Scenario::index_of(name).expect("known parameter")];
    (spec.min, spec.max, spec.unit)
}

fn number(option: &str, item: &str) -> Result<f64, String> {
    let v: f64 = item
        .trim()
        .parse()
        .map_err(|_| format!("{option}: '{}' is not a number", item.trim()))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!(
            "{option}: '{}' is not a finite number",
            item.trim()
        ))
    }
}

/// Parses a comma-separated list (`5,10,20`), each value checked against parameter `name`'s
/// range; with `kmh` the values are speeds in km/h, checked in m/s. Sorted, duplicates removed.
pub fn list(option: &str, text: &str, name: &str, kmh: bool) -> Result<Vec<f64>, String> {
    let (min, max, unit) = range(name);
    let mut out = Vec::new();
    for item in text.split(',').filter(|s| !s.trim().is_empty()) {
        let v = number(option, item)?;
        let si = if kmh { v / 3.6 } else { v };
        if !(min..=max).contains(&si) || (kmh && si <= 0.0) {
            return Err(if kmh {
                format!(
                    "{option} {v} km/h: {name} must be in ({}, {}] km/h",
                    min * 3.6,
                    max * 3.6
                )
            } else {
                format!("{option} {v}: {name} must be in [{min}, {max}] {unit}")
            });
        }
        out.push(v);
    }
    if out.is_empty() {
        return Err(format!("{option}: no value given"));
    }
    out.sort_by(f64::total_cmp);
    out.dedup();
    Ok(out)
}

/// Spacing of the depths of a range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spacing {
    /// Equal ratios between successive depths.
    Log,
    /// Equal differences.
    Linear,
}

/// The depth axis: `LO..HI` with `points` depths (ends included), or a list `A,B,C`.
pub fn depths(text: &str, points: usize, spacing: Spacing) -> Result<Vec<f64>, String> {
    let option = "--depth";
    let (min, max, unit) = range("settlement.depth");
    let check = |v: f64| {
        if (min..=max).contains(&v) {
            Ok(v)
        } else {
            Err(format!(
                "{option} {text}: {v} {unit} is outside settlement.depth's valid range [{min}, {max}] {unit}"
            ))
        }
    };
    let Some((a, b)) = text.split_once("..") else {
        let v = list(option, text, "settlement.depth", false)?;
        return Ok(v);
    };
    let lo = check(number(option, a)?)?;
    let hi = check(number(option, b)?)?;
    if hi <= lo {
        return Err(format!(
            "{option} {text}: the range must rise (LO..HI with LO < HI)"
        ));
    }
    if points < 2 {
        return Err(format!(
            "--points {points}: a depth range needs at least 2 points"
        ));
    }
    if spacing == Spacing::Log && lo <= 0.0 {
        return Err(format!(
            "{option} {text}: log-spaced depths need LO > 0 (or use --linear)"
        ));
    }
    let n = points - 1;
    Ok((0..points)
        .map(|i| match (i, spacing) {
            (0, _) => lo,
            (i, _) if i == n => hi,
            (i, Spacing::Log) => lo * (hi / lo).powf(i as f64 / n as f64),
            (i, Spacing::Linear) => lo + (hi - lo) * i as f64 / n as f64,
        })
        .collect())
}

/// Parses the relative depth resolution of the boundary search.
pub fn resolution(r: f64) -> Result<f64, String> {
    if r.is_finite() && r > 0.0 && r < 1.0 {
        Ok(r)
    } else {
        Err(format!(
            "--resolution {r}: the relative depth resolution must be in (0, 1), e.g. 0.02 for 2 %"
        ))
    }
}
