//! The coupling algorithms the master steps a system with.

/// How the components are stepped and their values exchanged (see the crate docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algorithm {
    /// All FMUs step in parallel from the values at t.
    Jacobi,
    /// FMUs step one after the other in dependency order, each using the newest values.
    GaussSeidel,
    /// Each step is repeated with rollback until the interface converges.
    Iterative,
}

impl Algorithm {
    /// Every algorithm, in the order the documentation gives them.
    pub const ALL: [Algorithm; 3] = [
        Algorithm::Jacobi,
        Algorithm::GaussSeidel,
        Algorithm::Iterative,
    ];

    /// The name (`jacobi`, `gauss-seidel`, `iterative`), as the command line and the system
    /// file's annotation spell it.
    pub fn as_str(self) -> &'static str {
        match self {
            Algorithm::Jacobi => "jacobi",
            Algorithm::GaussSeidel => "gauss-seidel",
            Algorithm::Iterative => "iterative",
        }
    }

    /// The algorithm a name stands for (`gauss_seidel` and `gaussseidel` are accepted too).
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "jacobi" => Some(Algorithm::Jacobi),
            "gauss-seidel" | "gauss_seidel" | "gaussseidel" => Some(Algorithm::GaussSeidel),
            "iterative" => Some(Algorithm::Iterative),
            _ => None,
        }
    }
}

/// What a component is given over a step for an input whose source has not yet stepped to the
/// step's end (every input under Jacobi; under Gauss–Seidel those fed by components later in the
/// order, such as RailVehicle's `wheel[k].F`). Not used by [`Algorithm::Iterative`], whose
/// interface iteration starts from the linear extrapolation and converges to the step's end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Extrapolation {
    /// The value at the communication point the step starts from, held (first order in h).
    #[default]
    None,
    /// The value at the step's end extrapolated linearly from the last two communication
    /// points, u(t + h) ≈ u(t) + h (u(t) − u(t − h′)) / h′, kept within the range the source
    /// output and the destination input declare (second order in h for a component that uses
    /// its inputs as end-of-step values).
    Linear,
}

impl Extrapolation {
    /// Every mode, in the order the documentation gives them.
    pub const ALL: [Extrapolation; 2] = [Extrapolation::None, Extrapolation::Linear];

    /// The name (`none`, `linear`), as the command line and the system file's annotation spell
    /// it.
    pub fn as_str(self) -> &'static str {
        match self {
            Extrapolation::None => "none",
            Extrapolation::Linear => "linear",
        }
    }

    /// The mode a name stands for.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "none" => Some(Extrapolation::None),
            "linear" => Some(Extrapolation::Linear),
            _ => None,
        }
    }
}

/// The linear extrapolation to the step's end: `now` + `ratio` (`now` − `before`), where `before`
/// is the value one step back and `ratio` = h / h′ (this step over the one before), kept within
/// `range` (lower, upper; infinite where undeclared).
pub(crate) fn extrapolate(now: f64, before: f64, ratio: f64, range: (f64, f64)) -> f64 {
    (now + ratio * (now - before)).max(range.0).min(range.1)
}

/// The range an extrapolated value may take on a connection: the source output's declared
/// range `src` mapped through `factor · y + offset`, within the destination input's `dst`
/// (each side `None` where undeclared; the result infinite there).
pub(crate) fn connection_range(
    src: (Option<f64>, Option<f64>),
    dst: (Option<f64>, Option<f64>),
    factor: f64,
    offset: f64,
) -> (f64, f64) {
    let lo = factor * src.0.unwrap_or(f64::NEG_INFINITY) + offset;
    let hi = factor * src.1.unwrap_or(f64::INFINITY) + offset;
    // A negative factor turns the range over; a zero one maps it to the offset (an infinite
    // bound times zero is NaN, which is taken as no bound).
    let (lo, hi) = if factor < 0.0 { (hi, lo) } else { (lo, hi) };
    let lo = if lo.is_nan() { f64::NEG_INFINITY } else { lo };
    let hi = if hi.is_nan() { f64::INFINITY } else { hi };
    (
        dst.0.map_or(lo, |d| lo.max(d)),
        dst.1.map_or(hi, |d| hi.min(d)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for a in Algorithm::ALL {
            assert_eq!(Algorithm::parse(a.as_str()), Some(a));
        }
        assert_eq!(
            Algorithm::parse("gauss_seidel"),
            Some(Algorithm::GaussSeidel)
        );
        assert_eq!(Algorithm::parse("newton"), None);
    }

    #[test]
    fn extrapolation_is_linear_and_stays_in_range() {
        let open = (f64::NEG_INFINITY, f64::INFINITY);
        // A straight line is continued exactly, with equal and with unequal steps.
        assert_eq!(extrapolate(3.0, 1.0, 1.0, open), 5.0);
        assert_eq!(extrapolate(3.0, 1.0, 0.5, open), 4.0);
        // At the first step the two values are equal: the value itself.
        assert_eq!(extrapolate(76_027.5, 76_027.5, 1.0, open), 76_027.5);
        // A contact force falling fast is given 0, not a pull.
        assert_eq!(
            extrapolate(1_000.0, 5_000.0, 1.0, (0.0, f64::INFINITY)),
            0.0
        );
        assert_eq!(extrapolate(9.0, 1.0, 1.0, (0.0, 10.0)), 10.0);
    }

    #[test]
    fn connection_ranges() {
        let inf = f64::INFINITY;
        // SlabTrack's wheel force (min 0) into RailVehicle's (±1e11).
        assert_eq!(
            connection_range((Some(0.0), None), (Some(-1e11), Some(1e11)), 1.0, 0.0),
            (0.0, 1e11)
        );
        // Nothing declared: no bound.
        assert_eq!(
            connection_range((None, None), (None, None), 1.0, 0.0),
            (-inf, inf)
        );
        // Through a transformation, turned over by a negative factor.
        assert_eq!(
            connection_range((Some(0.0), Some(2.0)), (None, None), -2.0, 1.0),
            (-3.0, 1.0)
        );
        assert_eq!(
            connection_range((Some(0.0), None), (None, None), 1e-3, 5.0),
            (5.0, inf)
        );
        // A zero factor: the offset alone, whatever the source declares.
        assert_eq!(
            connection_range((None, None), (None, None), 0.0, 7.0),
            (-inf, inf)
        );
        assert_eq!(
            connection_range((Some(1.0), Some(2.0)), (None, None), 0.0, 7.0),
            (7.0, 7.0)
        );
    }

    #[test]
    fn extrapolation_names_round_trip() {
        for e in Extrapolation::ALL {
            assert_eq!(Extrapolation::parse(e.as_str()), Some(e));
        }
        assert_eq!(Extrapolation::parse("quadratic"), None);
    }
}
