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
    fn extrapolation_names_round_trip() {
        for e in Extrapolation::ALL {
            assert_eq!(Extrapolation::parse(e.as_str()), Some(e));
        }
        assert_eq!(Extrapolation::parse("quadratic"), None);
    }
}
