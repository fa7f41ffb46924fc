//! The status an FMI function returns, as the importer reads it.

use slabtrack_fmi_types::{DISCARD, ERROR, FmiStatusCode, OK, PENDING, WARNING};

/// The status of an FMI call (FMI 2 and 3 share the numbering of the first five).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum FmiStatus {
    /// All well.
    Ok,
    /// Something looks wrong, but the computation went on.
    Warning,
    /// The step was not carried out.
    Discard,
    /// The instance is unusable until reset.
    Error,
    /// All instances of the model are unusable.
    Fatal,
    /// FMI 2 asynchronous step still running (never requested by this importer).
    Pending,
}

impl FmiStatus {
    /// The status a raw return code stands for; a value outside the standard's counts as Fatal.
    pub fn from_raw(raw: FmiStatusCode) -> FmiStatus {
        match raw {
            OK => FmiStatus::Ok,
            WARNING => FmiStatus::Warning,
            DISCARD => FmiStatus::Discard,
            ERROR => FmiStatus::Error,
            PENDING => FmiStatus::Pending,
            _ => FmiStatus::Fatal,
        }
    }

    /// The FMI name of the status.
    pub fn as_str(self) -> &'static str {
        match self {
            FmiStatus::Ok => "OK",
            FmiStatus::Warning => "Warning",
            FmiStatus::Discard => "Discard",
            FmiStatus::Error => "Error",
            FmiStatus::Fatal => "Fatal",
            FmiStatus::Pending => "Pending",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_status_values_count_as_fatal() {
        assert_eq!(FmiStatus::from_raw(0), FmiStatus::Ok);
        assert_eq!(FmiStatus::from_raw(4), FmiStatus::Fatal);
        assert_eq!(FmiStatus::from_raw(77), FmiStatus::Fatal);
        assert_eq!(FmiStatus::from_raw(-1), FmiStatus::Fatal);
    }
}
