//! Euler–Bernoulli beams by modal superposition.
//!
//! `EI w'''' + m ẅ = p(x, t)` with w = Σ φ_k(x) q_k(t). The modes are mass-normalised
//! (∫ m φ_j φ_k dx = δ_jk), so each beam contributes an identity mass block and a diagonal
//! stiffness block diag(ω_k²); everything that couples beams enters through the values of φ_k at
//! points or through integrals of products of φ's, which [`gauss_legendre`] evaluates.
//!
//! - [`SimplySupportedBeam`] (rail, concrete base): φ_k = sqrt(2/(mL)) sin(kπx/L),
//!   ω_k = (kπ/L)² sqrt(EI/m).
//! - [`FreeFreeBeam`] (each track slab): a bounce and a pitch rigid-body mode, then the flexible
//!   modes cosh βx + cos βx − σ_n (sinh βx + sin βx) with cos βL cosh βL = 1
//!   (βL = 4.7300, 7.8532, 10.9956, …), ω = β² sqrt(EI/m).

use std::f64::consts::PI;

/// A simply supported beam on [0, L].
#[derive(Clone, Debug)]
pub struct SimplySupportedBeam {
    /// Length, m.
    pub length: f64,
    /// Bending stiffness, N·m².
    pub ei: f64,
    /// Mass per metre, kg/m.
    pub mass: f64,
    /// Number of modes kept.
    pub modes: usize,
}

impl SimplySupportedBeam {
    /// Circular frequency of mode `k` (1-based), rad/s.
    pub fn omega(&self, k: usize) -> f64 {
        let a = k as f64 * PI / self.length;
        a * a * (self.ei / self.mass).sqrt()
    }

    /// Amplitude sqrt(2/(mL)) of the mass-normalised modes.
    fn amplitude(&self) -> f64 {
        (2.0 / (self.mass * self.length)).sqrt()
    }

    /// Writes φ_1(x) … φ_n(x) into `out` (length `modes`), by the Chebyshev recurrence
    /// sin((k+1)θ) = 2 cos θ sin kθ − sin((k−1)θ), so one call costs one sine and one cosine.
    pub fn shapes(&self, x: f64, out: &mut [f64]) {
        assert_eq!(out.len(), self.modes, "shape buffer length");
        let theta = PI * x / self.length;
        let a = self.amplitude();
        let (s1, c1) = theta.sin_cos();
        let two_c = 2.0 * c1;
        let (mut prev, mut cur) = (0.0, s1);
        for o in out.iter_mut() {
            *o = a * cur;
            let next = two_c * cur - prev;
            prev = cur;
            cur = next;
        }
    }

    /// The bending moment −EI w″(x) of the field w = Σ φ_k q_k, N·m (sagging positive with w
    /// downward): EI Σ (kπ/L)² φ_k(x) q_k, by the same recurrence (no allocation).
    pub fn moment(&self, x: f64, q: &[f64]) -> f64 {
        let theta = PI * x / self.length;
        let (s1, c1) = theta.sin_cos();
        let two_c = 2.0 * c1;
        let (mut prev, mut cur) = (0.0, s1);
        let mut sum = 0.0;
        for (i, qk) in q.iter().enumerate() {
            let a = (i + 1) as f64 * PI / self.length;
            sum += a * a * cur * qk;
            let next = two_c * cur - prev;
            prev = cur;
            cur = next;
        }
        self.ei * self.amplitude() * sum
    }

    /// ∫_0^L m φ_k dx for every mode; times g, the generalised force of the beam's own weight.
    pub fn mass_integrals(&self, out: &mut [f64]) {
        let a = self.amplitude();
        for (i, o) in out.iter_mut().enumerate() {
            let k = (i + 1) as f64;
            // ∫ sin(kπx/L) dx = L/(kπ) (1 − cos kπ)
            let integral = self.length / (k * PI) * (1.0 - (k * PI).cos());
            *o = self.mass * a * integral;
        }
    }
}

/// A free–free beam on [0, l] (one track slab), local coordinate ξ.
#[derive(Clone, Debug)]
pub struct FreeFreeBeam {
    /// Length, m.
    pub length: f64,
    /// Bending stiffness, N·m².
    pub ei: f64,
    /// Mass per metre, kg/m.
    pub mass: f64,
    /// βL of each flexible mode.
    beta_l: Vec<f64>,
    /// 1 − σ for each flexible mode, computed without cancellation.
    one_minus_sigma: Vec<f64>,
    /// Mass-normalisation factor of each flexible mode.
    norm: Vec<f64>,
}

/// Roots βL of cos x cosh x = 1 (the free–free beam's flexible modes).
pub fn free_free_roots(n: usize) -> Vec<f64> {
    (1..=n)
        .map(|k| {
            // Start at (2k+1)π/2 and refine f(x) = cos x − 1/cosh x by Newton.
            let mut x = (2 * k + 1) as f64 * PI / 2.0;
            for _ in 0..50 {
                let f = x.cos() - 1.0 / x.cosh();
                let df = -x.sin() + x.tanh() / x.cosh();
                let dx = f / df;
                x -= dx;
                if dx.abs() < 1e-15 * x {
                    break;
                }
            }
            x
        })
        .collect()
}

impl FreeFreeBeam {
    /// A slab with `flexible` flexible modes besides its two rigid-body modes.
    pub fn new(length: f64, ei: f64, mass: f64, flexible: usize) -> Self {
        let beta_l = free_free_roots(flexible);
        let one_minus_sigma = beta_l
            .iter()
            .map(|&bl| {
                // σ = (cosh βL − cos βL)/(sinh βL − sin βL); 1 − σ written so that the two
                // large hyperbolic terms cancel exactly: sinh − cosh = −e^{−βL}.
                (-(-bl).exp() - bl.sin() + bl.cos()) / (bl.sinh() - bl.sin())
            })
            .collect();
        let mut beam = Self {
            length,
            ei,
            mass,
            beta_l,
            one_minus_sigma,
            norm: vec![1.0; flexible],
        };
        // Mass-normalise the flexible shapes numerically (the integrals are exact to round-off
        // with the composite Gauss rule used here).
        let points = gauss_legendre(0.0, length, length / (8.0 * (flexible + 2) as f64));
        for j in 0..flexible {
            let integral: f64 = points
                .iter()
                .map(|&(x, w)| w * beam.raw_flexible(j, x).powi(2))
                .sum();
            beam.norm[j] = 1.0 / (mass * integral).sqrt();
        }
        beam
    }

    /// Number of modes: two rigid-body modes plus the flexible ones.
    pub fn modes(&self) -> usize {
        2 + self.beta_l.len()
    }

    /// Circular frequency of mode `j` (0, 1: rigid, 0 rad/s), rad/s.
    pub fn omega(&self, j: usize) -> f64 {
        if j < 2 {
            0.0
        } else {
            let b = self.beta_l[j - 2] / self.length;
            b * b * (self.ei / self.mass).sqrt()
        }
    }

    fn raw_flexible(&self, j: usize, xi: f64) -> f64 {
        let b = self.beta_l[j] / self.length;
        let bx = b * xi;
        let oms = self.one_minus_sigma[j];
        let sigma = 1.0 - oms;
        // cosh βx − σ sinh βx = ½ e^{βx} (1 − σ) + ½ e^{−βx} (1 + σ): no cancellation.
        let hyper = 0.5 * bx.exp() * oms + 0.5 * (-bx).exp() * (1.0 + sigma);
        hyper + bx.cos() - sigma * bx.sin()
    }

    /// The bending moment −EI w″(ξ) of the field w = Σ φ_j q_j (`q` the slab's generalised
    /// coordinates, rigid ones first), N·m, sagging positive with w downward: the rigid modes
    /// do not bend; a flexible shape's second derivative is β² (cosh βξ − σ sinh βξ − cos βξ +
    /// σ sin βξ).
    pub fn moment(&self, xi: f64, q: &[f64]) -> f64 {
        let mut sum = 0.0;
        for (j, qj) in q.iter().enumerate().skip(2).take(self.beta_l.len()) {
            let j = j - 2;
            let b = self.beta_l[j] / self.length;
            let bx = b * xi;
            let oms = self.one_minus_sigma[j];
            let sigma = 1.0 - oms;
            let hyper = 0.5 * bx.exp() * oms + 0.5 * (-bx).exp() * (1.0 + sigma);
            sum += self.norm[j] * b * b * (hyper - bx.cos() + sigma * bx.sin()) * qj;
        }
        -self.ei * sum
    }

    /// Writes every mode shape at local coordinate `xi` into `out` (length [`Self::modes`]).
    pub fn shapes(&self, xi: f64, out: &mut [f64]) {
        assert_eq!(out.len(), self.modes(), "shape buffer length");
        let l = self.length;
        out[0] = 1.0 / (self.mass * l).sqrt();
        out[1] = (12.0 / (self.mass * l * l * l)).sqrt() * (xi - 0.5 * l);
        for j in 0..self.beta_l.len() {
            out[2 + j] = self.norm[j] * self.raw_flexible(j, xi);
        }
    }
}

/// Composite 4-point Gauss–Legendre rule on [a, b] with panels no longer than `max_panel`:
/// the (x, weight) pairs.
pub fn gauss_legendre(a: f64, b: f64, max_panel: f64) -> Vec<(f64, f64)> {
    const NODES: [f64; 4] = [
        -0.861_136_311_594_052_6,
        -0.339_981_043_584_856_3,
        0.339_981_043_584_856_3,
        0.861_136_311_594_052_6,
    ];
    const WEIGHTS: [f64; 4] = [
        0.347_854_845_137_453_9,
        0.652_145_154_862_546_1,
        0.652_145_154_862_546_1,
        0.347_854_845_137_453_9,
    ];
    if b <= a {
        return Vec::new();
    }
    let panels = ((b - a) / max_panel).ceil().max(1.0) as usize;
    let h = (b - a) / panels as f64;
    let mut out = Vec::with_capacity(4 * panels);
    for p in 0..panels {
        let mid = a + (p as f64 + 0.5) * h;
        for (n, w) in NODES.iter().zip(WEIGHTS) {
            out.push((mid + 0.5 * h * n, 0.5 * h * w));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::TrackParams;

    #[test]
    fn free_free_roots_match_the_tables() {
        let r = free_free_roots(3);
        for (got, want) in r.iter().zip([4.730_040_7, 7.853_204_6, 10.995_607_8]) {
            assert!((got - want).abs() < 1e-7, "{got} vs {want}");
        }
    }

    /// The moments −EI w″ of both beams against a central second difference of their shapes
    /// (h = 1e-5 of the length: the difference's truncation error (βh)²/12 is 1.3e-7 for the
    /// rail's 40th mode and 4e-9 for the slab's, its round-off 1e-16 / (βh)² below 1e-7: both
    /// well below the 1e-6 of the moment required).
    #[test]
    fn moments_are_the_shapes_second_derivatives() {
        let seeded = |i: usize| ((i * 7919 % 13) as f64 - 6.0) * 1e-4;
        let rail = SimplySupportedBeam {
            length: 120.0,
            ei: 6.625e6,
            mass: 60.64,
            modes: 40,
        };
        let q: Vec<f64> = (0..rail.modes).map(seeded).collect();
        let w = |x: f64| {
            let mut phi = vec![0.0; rail.modes];
            rail.shapes(x, &mut phi);
            phi.iter().zip(&q).map(|(a, b)| a * b).sum::<f64>()
        };
        let slab = FreeFreeBeam::new(4.962, 2.469e7, 570.0, 6);
        let qs: Vec<f64> = (0..slab.modes()).map(|i| seeded(i + 3)).collect();
        let ws = |x: f64| {
            let mut phi = vec![0.0; slab.modes()];
            slab.shapes(x, &mut phi);
            phi.iter().zip(&qs).map(|(a, b)| a * b).sum::<f64>()
        };
        for (beam_w, moment, ei, length, x) in [
            (
                &w as &dyn Fn(f64) -> f64,
                rail.moment(37.3, &q),
                rail.ei,
                120.0,
                37.3,
            ),
            (&ws, slab.moment(1.3, &qs), slab.ei, 4.962, 1.3),
            (&ws, slab.moment(4.5, &qs), slab.ei, 4.962, 4.5),
        ] {
            let h = 1e-5 * length;
            let d2 = (beam_w(x + h) - 2.0 * beam_w(x) + beam_w(x - h)) / (h * h);
            let want = -ei * d2;
            assert!(
                (moment - want).abs() < 1e-6 * want.abs().max(1.0),
                "{moment} vs {want}"
            );
        }
    }

    #[test]
    fn modes_are_mass_orthonormal() {
        // Tolerance 1e-10: the composite Gauss rule integrates these smooth shapes to round-off.
        let slab = FreeFreeBeam::new(4.962, 2.469e7, 570.0, 8);
        let pts = gauss_legendre(0.0, slab.length, 0.05);
        let n = slab.modes();
        let mut phi = vec![0.0; n];
        let mut gram = vec![0.0; n * n];
        for &(x, w) in &pts {
            slab.shapes(x, &mut phi);
            for i in 0..n {
                for j in 0..n {
                    gram[i * n + j] += slab.mass * w * phi[i] * phi[j];
                }
            }
        }
        for i in 0..n {
            for j in 0..n {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!(
                    (gram[i * n + j] - want).abs() < 1e-10,
                    "({i},{j}) {}",
                    gram[i * n + j]
                );
            }
        }
        let rail = SimplySupportedBeam {
            length: 120.768,
            ei: 6.625e6,
            mass: 60.64,
            modes: 50,
        };
        let mut s = vec![0.0; 50];
        rail.shapes(37.3, &mut s);
        for (k, v) in s.iter().enumerate() {
            let direct = (2.0 / (rail.mass * rail.length)).sqrt()
                * ((k + 1) as f64 * PI * 37.3 / rail.length).sin();
            assert!((v - direct).abs() < 1e-12, "mode {k}");
        }
    }

    /// Free–free slab P4962 (E = 3.6e10 Pa, 2 500 kg/m³): 30.1, 83.0, 162.7 Hz. The frequencies do
    /// not depend on the width; the reference values are quoted to 0.1 Hz, hence the 0.06 Hz
    /// tolerance.
    #[test]
    fn free_free_slab_frequencies() {
        let t = TrackParams::default();
        let slab = FreeFreeBeam::new(t.slab_length, t.slab_ei() * 2.0, t.slab_mass() * 2.0, 3);
        for (j, want) in [30.1, 83.0, 162.7].into_iter().enumerate() {
            let f = slab.omega(j + 2) / (2.0 * std::f64::consts::PI);
            assert!((f - want).abs() < 0.06, "mode {j}: {f:.3} Hz vs {want} Hz");
        }
        assert_eq!(slab.omega(0), 0.0);
        assert_eq!(slab.omega(1), 0.0);
    }

    /// A simply supported beam on a uniform Winkler bed, by the modal series, against the infinite
    /// beam's w(x) = (Pβ/2k) e^(−β|x|)(cos βx + sin β|x|): the rail smeared over its fasteners
    /// (k = 4.0e7/0.629 N/m², EI = 6.625e6 N·m²), 1 200 modes on the 120.768 m rail. The series
    /// converges as N⁻³ at the load; the finite length adds e^(−βL/2) ≈ 1e-33. Tolerance 1e-4 of
    /// the peak deflection. The first zero sits at βx = 3π/4 (checked to the 1 mm sampling).
    #[test]
    fn rail_on_smeared_fasteners() {
        let t = TrackParams::default();
        let k = t.fastener_stiffness / t.fastener_spacing;
        let rail = SimplySupportedBeam {
            length: t.length(),
            ei: t.rail_ei,
            mass: t.rail_mass,
            modes: 1200,
        };
        let beta = (k / (4.0 * t.rail_ei)).powf(0.25);
        let (p, x0) = (1.0e5, 0.5 * rail.length);
        let mut phi0 = vec![0.0; rail.modes];
        rail.shapes(x0, &mut phi0);
        // q_n = P φ_n(x0) / (ω_n² + k/m)
        let q: Vec<f64> = (0..rail.modes)
            .map(|i| p * phi0[i] / (rail.omega(i + 1).powi(2) + k / rail.mass))
            .collect();
        let mut phi = vec![0.0; rail.modes];
        let mut w = |x: f64| {
            rail.shapes(x, &mut phi);
            phi.iter().zip(&q).map(|(a, b)| a * b).sum::<f64>()
        };
        let peak = p * beta / (2.0 * k);
        for dx in [0.0, 0.3, 0.7, 1.5, 3.0] {
            let bx = beta * dx;
            let want = peak * (-bx).exp() * (bx.cos() + bx.sin());
            let got = w(x0 + dx);
            assert!(
                (got - want).abs() < 1e-4 * peak,
                "x = {dx}: {got} vs {want}"
            );
        }
        let mut first_zero = None;
        let mut prev = w(x0);
        for i in 1..5000 {
            let x = x0 + i as f64 * 1e-3;
            let cur = w(x);
            if prev > 0.0 && cur <= 0.0 {
                first_zero = Some(x - x0);
                break;
            }
            prev = cur;
        }
        let z = first_zero.expect("the deflection changes sign");
        let want = 0.75 * std::f64::consts::PI / beta;
        assert!((z - want).abs() < 2e-3, "first zero {z} m vs {want} m");
    }
}
