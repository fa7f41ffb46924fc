//! What the receptance tests share: the flat track and the steady harmonic amplitude of a
//! sampled response.

use slabtrack::Pattern;
use slabtrack::params::{Scenario, Settlement};

/// A track without settlement: the zone's subgrade bearing everywhere.
pub fn flat(s: &Scenario) -> Settlement {
    let mut z = s.settlement.clone();
    z.pattern = Pattern::Contact;
    z.depth = 0.0;
    z.troughs.clear();
    z.measured = None;
    z
}

/// The amplitude (a, b) of a sin ωt + b cos ωt + c fitted by least squares to `y` sampled at
/// `t` (the normal equations of the three functions, solved by Cramer's rule).
pub fn fit_harmonic(omega: f64, t: &[f64], y: &[f64]) -> (f64, f64) {
    let mut n = [[0.0; 3]; 3];
    let mut r = [0.0; 3];
    for (&t, &y) in t.iter().zip(y) {
        let g = [(omega * t).sin(), (omega * t).cos(), 1.0];
        for a in 0..3 {
            for b in 0..3 {
                n[a][b] += g[a] * g[b];
            }
            r[a] += g[a] * y;
        }
    }
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&n);
    let col = |k: usize| {
        let mut m = n;
        for a in 0..3 {
            m[a][k] = r[a];
        }
        det(&m) / d
    };
    (col(0), col(1))
}
