//! The run settings of a master: times, step, algorithm and the interface iteration's tolerance
//! and cap.

use crate::{Algorithm, Extrapolation};

/// Run settings (after the caller's, the system file's and the FMUs' defaults have been merged).
#[derive(Debug, Clone)]
pub struct Settings {
    /// Start time, s.
    pub start: f64,
    /// Stop time, s.
    pub stop: f64,
    /// Communication step, s.
    pub step: f64,
    /// Coupling algorithm.
    pub algorithm: Algorithm,
    /// Interface residual tolerance (max relative change of any connected value).
    pub tolerance: f64,
    /// Iteration cap for the coupled initialization and for each iterative step.
    pub max_iterations: usize,
    /// Instantiate with `loggingOn = true` (otherwise only the FMUs' problem categories are
    /// enabled).
    pub logging_on: bool,
    /// Under `iterative`: the interface iteration of each step starts with a Newton step
    /// built from the FMUs' directional derivatives after its first evaluation (for FMUs whose
    /// derivatives are those of the step map, as the force-coupled SlabTrack's compliance
    /// is); otherwise the multi-secant updates start from a fixed-point step.
    pub interface_jacobian: bool,
    /// Under Jacobi and Gauss–Seidel: what a component holds over a step for an input whose
    /// source has not yet stepped (see [`Extrapolation`]); not used by the iterative algorithm.
    pub extrapolation: Extrapolation,
}

/// The interface residual tolerance of `slabtrack cosim` (`--tolerance`).
pub const DEFAULT_TOLERANCE: f64 = 1e-8;
/// The iteration cap of `slabtrack cosim` (`--max-iterations`).
pub const DEFAULT_MAX_ITERATIONS: usize = 50;

impl Settings {
    /// A run from `start` to `stop` with communication step `step`, the default tolerance and
    /// iteration cap, `loggingOn = false`, no extrapolation.
    pub fn new(start: f64, stop: f64, step: f64, algorithm: Algorithm) -> Settings {
        Settings {
            start,
            stop,
            step,
            algorithm,
            tolerance: DEFAULT_TOLERANCE,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            logging_on: false,
            interface_jacobian: false,
            extrapolation: Extrapolation::None,
        }
    }
}
