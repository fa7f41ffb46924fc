//! Newmark-β time integration of M q̈ + C q̇ + K q = F.
//!
//! With the constants of [`Newmark`], one step solves the effective system
//!
//! ```text
//! (K + a0 M + a1 C) q_{n+1} = F_{n+1} + M (a0 q_n + a2 q̇_n + a3 q̈_n) + C (a1 q_n + a4 q̇_n + a5 q̈_n)
//! ```
//!
//! then updates q̈_{n+1} = a0 (q_{n+1} − q_n) − a2 q̇_n − a3 q̈_n and
//! q̇_{n+1} = q̇_n + a6 q̈_n + a7 q̈_{n+1}. β = 1/4, γ = 1/2 is the average-acceleration rule:
//! unconditionally stable, no amplitude decay, period error ≈ (ωΔt)²/12.

use faer::{Mat, MatRef};

/// Factorisations of the effective matrix a track keeps, one per step size (a co-simulation's
/// last, shorter substep of a communication step needs a second one), in both discretizations.
pub(crate) const FACTOR_CACHE: usize = 3;

/// The Newmark constants for one step size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Newmark {
    /// Step size Δt, s.
    pub dt: f64,
    /// β.
    pub beta: f64,
    /// γ.
    pub gamma: f64,
    /// 1/(βΔt²).
    pub a0: f64,
    /// γ/(βΔt).
    pub a1: f64,
    /// 1/(βΔt).
    pub a2: f64,
    /// 1/(2β) − 1.
    pub a3: f64,
    /// γ/β − 1.
    pub a4: f64,
    /// Δt (γ/(2β) − 1).
    pub a5: f64,
    /// Δt (1 − γ).
    pub a6: f64,
    /// γΔt.
    pub a7: f64,
}

impl Newmark {
    /// The constants for step `dt` with parameters `beta`, `gamma`.
    pub fn new(dt: f64, beta: f64, gamma: f64) -> Self {
        Self {
            dt,
            beta,
            gamma,
            a0: 1.0 / (beta * dt * dt),
            a1: gamma / (beta * dt),
            a2: 1.0 / (beta * dt),
            a3: 0.5 / beta - 1.0,
            a4: gamma / beta - 1.0,
            a5: dt * (0.5 * gamma / beta - 1.0),
            a6: dt * (1.0 - gamma),
            a7: gamma * dt,
        }
    }

    /// The effective matrix K + a0 M + a1 C of a dense system with a diagonal mass `mass`.
    pub fn effective_dense(
        &self,
        k: MatRef<'_, f64>,
        c: MatRef<'_, f64>,
        mass: &[f64],
    ) -> Mat<f64> {
        let n = mass.len();
        assert!(k.nrows() == n && c.nrows() == n, "K, C and M of one system");
        Mat::from_fn(n, n, |i, j| {
            k[(i, j)] + self.a1 * c[(i, j)] + if i == j { self.a0 * mass[i] } else { 0.0 }
        })
    }

    /// The velocity and acceleration at the end of the step from the new displacement, in place:
    /// `v`, `a` hold q̇_n, q̈_n on entry and q̇_{n+1}, q̈_{n+1} on return.
    pub fn update(&self, q_old: &[f64], q_new: &[f64], v: &mut [f64], a: &mut [f64]) {
        for (((qn, qo), v), a) in q_new.iter().zip(q_old).zip(v.iter_mut()).zip(a.iter_mut()) {
            let a_new = self.a0 * (qn - qo) - self.a2 * *v - self.a3 * *a;
            *v += self.a6 * *a + self.a7 * a_new;
            *a = a_new;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Free vibration of one oscillator: the average-acceleration rule keeps the amplitude
    /// (energy) and lengthens the period by (ωΔt)²/12 to leading order.
    #[test]
    fn period_error_and_no_decay() {
        let omega: f64 = 2.0 * std::f64::consts::PI * 50.0;
        let dt = 1e-3; // ωΔt = 0.314
        let nm = Newmark::new(dt, 0.25, 0.5);
        let k = omega * omega;
        let (mut q, mut v, mut a) = (1.0, 0.0, -k);
        let mut crossings = Vec::new();
        let mut t = 0.0;
        let mut max_energy_drift: f64 = 0.0;
        for _ in 0..20_000 {
            let rhs = nm.a0 * q + nm.a2 * v + nm.a3 * a;
            let q_new = rhs / (k + nm.a0);
            let (mut vv, mut aa) = ([v], [a]);
            nm.update(&[q], &[q_new], &mut vv, &mut aa);
            if q > 0.0 && q_new <= 0.0 {
                crossings.push(t + dt * q / (q - q_new));
            }
            q = q_new;
            v = vv[0];
            a = aa[0];
            t += dt;
            let energy = 0.5 * (v * v + k * q * q) / (0.5 * k);
            max_energy_drift = max_energy_drift.max((energy - 1.0).abs());
        }
        let n = crossings.len() - 1;
        let period = (crossings[n] - crossings[0]) / n as f64;
        let exact = 2.0 * std::f64::consts::PI / omega;
        let error = period / exact - 1.0;
        let predicted = (omega * dt).powi(2) / 12.0;
        // The exact relative period error of the rule is 2 atan(ωΔt/2)/(ωΔt) inverted,
        // (ωΔt)²/12 − O((ωΔt)⁴): at ωΔt = 0.314 the fourth-order term is 1 % of the second.
        assert!(
            (error / predicted - 1.0).abs() < 0.02,
            "{error} vs {predicted}"
        );
        assert!(max_energy_drift < 1e-9, "energy drift {max_energy_drift}");
    }
}
