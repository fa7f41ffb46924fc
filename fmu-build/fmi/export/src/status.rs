//! Statuses that compose.
//!
//! Every operation of the boundary and of a [`crate::Model`] returns [`FmiResult`]: the success
//! side is [`Outcome`] (OK or Warning), the failure side is a [`Failure`] (Discard, Error or Fatal)
//! carrying the message to log. `?` propagates failures; [`Outcome::and`] keeps the most severe
//! success. Any `std::error::Error` converts into an Error-severity failure with its `Display`
//! text, so the physics crate's errors reach the importer's log unchanged.

use crate::types::{DISCARD, ERROR, FATAL, FmiStatusCode, OK, WARNING};
use std::fmt;

/// A successful call: OK, or OK with a warning to log.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Outcome {
    /// `fmi2OK` / `fmi3OK`.
    #[default]
    Ok,
    /// `fmi2Warning` / `fmi3Warning`, with the message to log.
    Warning(String),
}

impl Outcome {
    /// The more severe of two outcomes (warnings are concatenated).
    pub fn and(self, other: Outcome) -> Outcome {
        match (self, other) {
            (Outcome::Ok, o) | (o, Outcome::Ok) => o,
            (Outcome::Warning(a), Outcome::Warning(b)) => Outcome::Warning(format!("{a}; {b}")),
        }
    }

    /// The C status code.
    pub fn code(&self) -> FmiStatusCode {
        match self {
            Outcome::Ok => OK,
            Outcome::Warning(_) => WARNING,
        }
    }
}

/// How bad a failure is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// The call could not be completed, the instance is intact (e.g. a step that did not converge).
    Discard,
    /// The call was wrong (bad argument, illegal call sequence); nothing was changed.
    Error,
    /// The instance is unusable from now on.
    Fatal,
}

/// A failed call: its severity and the message for the importer's log.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Failure {
    /// Discard, Error or Fatal.
    pub severity: Severity,
    /// What went wrong, saying what was expected.
    pub message: String,
}

impl Failure {
    /// A Discard failure.
    pub fn discard(message: impl Into<String>) -> Failure {
        Failure {
            severity: Severity::Discard,
            message: message.into(),
        }
    }

    /// An Error failure.
    pub fn error(message: impl Into<String>) -> Failure {
        Failure {
            severity: Severity::Error,
            message: message.into(),
        }
    }

    /// A Fatal failure.
    pub fn fatal(message: impl Into<String>) -> Failure {
        Failure {
            severity: Severity::Fatal,
            message: message.into(),
        }
    }

    /// The C status code.
    pub fn code(&self) -> FmiStatusCode {
        match self.severity {
            Severity::Discard => DISCARD,
            Severity::Error => ERROR,
            Severity::Fatal => FATAL,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}: {}", self.severity, self.message)
    }
}

// `Failure` deliberately does not implement `std::error::Error`, so that this blanket conversion
// does not overlap `From<T> for T`.
impl<E: std::error::Error> From<E> for Failure {
    fn from(e: E) -> Failure {
        Failure::error(e.to_string())
    }
}

/// The result of every boundary and model operation.
pub type FmiResult<T = Outcome> = Result<T, Failure>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outcomes_keep_the_most_severe() {
        assert_eq!(Outcome::Ok.and(Outcome::Ok), Outcome::Ok);
        let w = Outcome::Ok.and(Outcome::Warning("a".into()));
        assert_eq!(w, Outcome::Warning("a".into()));
        assert_eq!(
            w.and(Outcome::Warning("b".into())),
            Outcome::Warning("a; b".into())
        );
    }

    #[test]
    fn errors_convert_with_their_text() {
        fn parse(s: &str) -> FmiResult<i32> {
            Ok(s.parse::<i32>()?)
        }
        let f = parse("x").unwrap_err();
        assert_eq!(f.severity, Severity::Error);
        assert_eq!(f.code(), ERROR);
        assert!(f.message.contains("invalid digit"));
    }
}
