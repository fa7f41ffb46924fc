//! The contact rules both tracks share: which of the zone's subgrade points may act
//! ([`ZoneRule`]) and where they are ([`zone_points`]), when an alternation between two contact
//! sets counts as converged ([`CYCLE_FACTOR`]), and the wheel–rail spring of either contact law
//! ([`WheelSpring`]). The contact iterations themselves are the discretizations' own: the
//! finite-element track's in `fe/solve.rs`, the modal track's Schur-complement solver in
//! `modal/interface.rs`.

use crate::params::{ContactLaw, Settlement};

/// A two-set alternation whose displacements differ by less than this multiple of the contact
/// tolerance counts as converged (see the contact iterations of both tracks).
pub const CYCLE_FACTOR: f64 = 10.0;

/// How the zone's subgrade points take part.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ZoneRule {
    /// Always active, in tension too (the contact pattern: track glued to the trough).
    Bilateral,
    /// Never active (the gapped pattern).
    Off,
    /// Active where the base bears on the settled surface (the partial-contact pattern).
    Unilateral,
}

/// Positions and weights of the zone's contact points: about `spacing` apart over each of the
/// settlement's intervals, in increasing x.
pub fn zone_points(settlement: &Settlement, spacing: f64) -> (Vec<f64>, Vec<f64>) {
    // (start, length) of each interval: a trough's own wavelength, not end − start.
    let mut intervals: Vec<(f64, f64)> = match &settlement.measured {
        Some(_) => settlement
            .intervals()
            .into_iter()
            .map(|(a, b)| (a, b - a))
            .collect(),
        None => std::iter::once(settlement.first())
            .chain(settlement.troughs.iter().copied())
            .map(|t| (t.start, t.wavelength))
            .collect(),
    };
    intervals.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut x, mut w) = (Vec::new(), Vec::new());
    for (a, length) in intervals {
        if length <= 0.0 {
            continue;
        }
        let n = (length / spacing).round().max(1.0) as usize;
        let h = length / n as f64;
        for j in 0..n {
            x.push(a + (j as f64 + 0.5) * h);
            w.push(h);
        }
    }
    (x, w)
}

/// The wheel–rail spring: the contact law (the paper's linear K_H, or Hertz's
/// F = (δ/G)^{3/2}) with a compliance c in series — the rail element's interior under the wheel
/// in the finite-element track, zero in the modal one. Δ is the total compression the wheel
/// imposes, z − u_r − η (wheel, rail at the nodes' interpolation, irregularity), and
/// Δ = δ(F) + c F.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WheelSpring {
    kh: f64,
    /// Hertz's G, m/N^{2/3}; `None` for the linear spring.
    g: Option<f64>,
}

impl WheelSpring {
    /// The spring of `law` (K_H for the linear law, the wheel radius for Hertz's G).
    pub fn new(law: ContactLaw, kh: f64, radius: f64) -> Self {
        Self {
            kh,
            g: law.hertz_g(radius),
        }
    }

    /// Whether the law is the linear spring.
    pub fn is_linear(&self) -> bool {
        self.g.is_none()
    }

    /// The contact's own compression under the force `f` (without c), m: f / K_H or G f^{2/3}.
    pub fn compression(&self, f: f64) -> f64 {
        let f = f.max(0.0);
        match self.g {
            None => f / self.kh,
            Some(g) => g * f.powf(2.0 / 3.0),
        }
    }

    /// The force at the total compression `delta` with `c` in series, N (zero for Δ ≤ 0).
    pub fn force(&self, delta: f64, c: f64) -> f64 {
        if delta <= 0.0 {
            return 0.0;
        }
        match self.g {
            None => delta / (1.0 / self.kh + c),
            Some(g) => {
                // G y² + c y³ = Δ with y = F^{1/3}: Newton from y₀ = √(Δ/G), above the root
                // (convex and increasing, so it descends to it monotonically).
                let mut y = (delta / g).sqrt();
                for _ in 0..60 {
                    let h = g * y * y + c * y * y * y - delta;
                    let dy = h / (2.0 * g * y + 3.0 * c * y * y);
                    y -= dy;
                    if dy.abs() <= 1e-15 * y {
                        break;
                    }
                }
                y * y * y
            }
        }
    }

    /// dF/dΔ at the force `f`, N/m: 1 / (δ'(F) + c). Hertz's tangent vanishes as F → 0; it is
    /// taken no smaller than at `floor` N so that a linearised step can bring a wheel back.
    pub fn tangent(&self, f: f64, c: f64, floor: f64) -> f64 {
        match self.g {
            None => 1.0 / (1.0 / self.kh + c),
            Some(g) => {
                let f = f.max(floor);
                1.0 / (2.0 / 3.0 * g / f.cbrt() + c)
            }
        }
    }

    /// The contact's own tangent dF/dδ at the force `f` (without a compliance in series), N/m:
    /// K_H for the linear law, Hertz's 3 F^{1/3} / (2 G), zero at F = 0.
    pub fn contact_tangent(&self, f: f64) -> f64 {
        match self.g {
            None => self.kh,
            Some(_) => self.tangent(f, 0.0, 0.0),
        }
    }

    /// The secant stiffness at the force `f`, f / δ(f), N/m (K_H for the linear law).
    pub fn secant(&self, f: f64) -> f64 {
        match self.g {
            None => self.kh,
            Some(_) => f / self.compression(f),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hertz: the static compression δ = G P^{2/3} and the force read back from it agree to
    /// 1e-12; with a compliance c in series the total compression is δ(F) + c F; the tangent is
    /// the derivative (central difference, 1e-6).
    #[test]
    fn hertz_spring() {
        let s = WheelSpring::new(ContactLaw::HertzConical, 1.2e9, 0.46);
        let g = 4.57 * 0.46f64.powf(-0.149) * 1e-8;
        let p = 76_027.5;
        let d = s.compression(p);
        assert!((d / (g * p.powf(2.0 / 3.0)) - 1.0).abs() < 1e-15);
        assert!((s.force(d, 0.0) / p - 1.0).abs() < 1e-12);
        let c = 2e-11;
        let f = s.force(d + c * p, c);
        assert!((f / p - 1.0).abs() < 1e-12, "{f}");
        let h = 1e-9;
        let fd = (s.force(d + c * p + h, c) - s.force(d + c * p - h, c)) / (2.0 * h);
        assert!((s.tangent(p, c, 0.0) / fd - 1.0).abs() < 1e-6);
        // Linearised at the static load it is close to the paper's K_H = 1.2e9 N/m (R = 0.46 m).
        let k = s.tangent(p, 0.0, 0.0);
        assert!((k / 1.2e9 - 1.0).abs() < 0.05, "{k}");
        let lin = WheelSpring::new(ContactLaw::Linear, 1.2e9, 0.46);
        assert_eq!(lin.force(1e-4, 0.0), 1.2e5);
        assert_eq!(lin.compression(1.2e5), 1e-4);
    }
}
