//! `resources/config.toml`: the structural configuration an FMU is packaged with.
//!
//! Each FMU declares its file as a serde struct (unknown keys refused) and reads and writes it
//! here, so both FMUs parse the same TOML the same way and report a bad file alike: the key as
//! written and what it must be.

use crate::status::{Failure, FmiResult};
use serde::Serialize;
use serde::de::DeserializeOwned;

/// The first line of every configuration file written.
pub const HEADER: &str = "# Structural configuration of this FMU (fixed when packaged).\n";

/// Parses a configuration file into `T`; a syntax error, an unknown key or a value of the wrong
/// type is an Error naming the key and the line.
pub fn parse<T: DeserializeOwned>(text: &str) -> FmiResult<T> {
    toml::from_str(text).map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        match line {
            Some(l) => Failure::error(format!("line {l}: {}", e.message())),
            None => Failure::error(e.message().to_string()),
        }
    })
}

/// The text of a configuration file: [`HEADER`] and `config` as TOML.
pub fn text<T: Serialize>(config: &T) -> String {
    let body = toml::to_string(config).expect("a configuration is plain keys and numbers");
    format!("{HEADER}{body}")
}

/// The wheel count of a configuration, checked: 1 to
/// [`MAX_WHEELS`](crate::wheels::MAX_WHEELS).
pub fn check_wheels(wheels: usize) -> FmiResult<usize> {
    let max = crate::wheels::MAX_WHEELS;
    if (1..=max).contains(&wheels) {
        Ok(wheels)
    } else {
        Err(Failure::error(format!(
            "wheels = {wheels}: must be in [1, {max}]"
        )))
    }
}
