//! Everything that can go wrong while importing an FMU or calling it, each naming the file or
//! component, the function and the time.

use std::path::PathBuf;

/// Why an FMU could not be loaded, or a call into it failed.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// The FMU file is missing or unreadable.
    #[error("FMU {path}: cannot open: {source}")]
    MissingFmu {
        /// The FMU file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The FMU archive or its model description is unusable.
    #[error("FMU {path}: {reason}")]
    BadFmu {
        /// The FMU file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The FMU has no co-simulation interface.
    #[error("FMU {path}: not a co-simulation FMU (modelDescription.xml has no <CoSimulation>)")]
    NotCoSimulation {
        /// The FMU file.
        path: PathBuf,
    },
    /// The shared library could not be loaded.
    #[error("FMU {path}: cannot load its shared library: {reason}")]
    Load {
        /// The FMU file.
        path: PathBuf,
        /// The loader's message.
        reason: String,
    },
    /// A required FMI function is not exported.
    #[error("FMU {path}: the shared library does not export {symbol}")]
    MissingSymbol {
        /// The FMU file.
        path: PathBuf,
        /// The missing function.
        symbol: String,
    },
    /// Instantiate returned null.
    #[error(
        "component {component} ({path}): instantiation failed{}",
        colon(message)
    )]
    Instantiate {
        /// Component name.
        component: String,
        /// The FMU file.
        path: PathBuf,
        /// What the FMU logged.
        message: String,
    },
    /// A value cannot be assigned to a variable of that type.
    #[error("component {component}: parameter {name}: {reason}")]
    Value {
        /// Component name.
        component: String,
        /// Variable name.
        name: String,
        /// Why not.
        reason: String,
    },
    /// The FMU lacks a capability the call needs.
    #[error("component {component}: the FMU does not provide {what}")]
    Capability {
        /// Component name.
        component: String,
        /// The missing capability.
        what: String,
    },
    /// An FMI call returned Discard, Error or Fatal (or FMI 3 asked to terminate or returned
    /// early).
    #[error(
        "component {component}: {function} returned {status} at t = {time} s{}",
        colon(message)
    )]
    FmuCall {
        /// Component name.
        component: String,
        /// The FMI function.
        function: &'static str,
        /// The status (`Discard`, `Error`, `Fatal`, `terminateSimulation`, `earlyReturn`).
        status: &'static str,
        /// Simulation time of the call, s.
        time: f64,
        /// The FMU's last logged warning or error.
        message: String,
    },
}

impl ImportError {
    /// Whether this is a call the FMU discarded (the instance is intact: a master may roll back).
    pub fn is_discard(&self) -> bool {
        matches!(
            self,
            ImportError::FmuCall {
                status: "Discard",
                ..
            }
        )
    }
}

/// `": message"`, or nothing for an empty message.
pub(crate) fn colon(message: &str) -> String {
    if message.is_empty() {
        String::new()
    } else {
        format!(": {message}")
    }
}
