//! The rail's beam elements: Euler–Bernoulli (the Hermite cubic of `hermite`) or Timoshenko.
//!
//! The Timoshenko rail carries the shear deformation γ = w′ − ψ (ψ the section's rotation,
//! downward positive like the slope of the Euler rail) and the section's rotary inertia:
//!
//! ```text
//! κGA (w″ − ψ′) − m ẅ + q = 0,      EI ψ″ + κGA (w′ − ψ) − ρI ψ̈ = 0
//! ```
//!
//! Its element is the interdependent-interpolation element (Reddy 1997; Friedman and Kosmatka
//! 1993): on ξ = (x − x_i)/l ∈ [0, 1] with Φ = 12 EI / (κGA l²) the deflection and the rotation
//! are interpolated from the same nodal values (w_i, ψ_i, w_j, ψ_j) as the Hermite element's by
//! the static solutions of the two equations,
//!
//! ```text
//! (1 + Φ) N_w = [1 + Φ − Φξ − 3ξ² + 2ξ³,  l ((1 + Φ/2) ξ − (2 + Φ/2) ξ² + ξ³),
//!                Φξ + 3ξ² − 2ξ³,          l (−(Φ/2) ξ − (1 − Φ/2) ξ² + ξ³)]
//! (1 + Φ) N_ψ = [6 (ξ² − ξ)/l,  1 + Φ − (4 + Φ) ξ + 3ξ²,  −6 (ξ² − ξ)/l,  −(2 − Φ) ξ + 3ξ²]
//! ```
//!
//! so that, like the Hermite element, it is exact for a beam loaded at its nodes, and it has
//! no shear locking. Its stiffness EI ∫ N_ψ′ N_ψ′ᵀ + κGA ∫ (N_w′ − N_ψ)(N_w′ − N_ψ)ᵀ is the
//! closed form of [`timoshenko_stiffness`], its mass m ∫ N_w N_wᵀ + ρI ∫ N_ψ N_ψᵀ is integrated
//! by Gauss–Legendre points, its consistent load of a uniform q is the Hermite element's
//! (∫ N_w = [l/2, l²/12, l/2, −l²/12] for every Φ). At Φ = 0 and ρI = 0 the element is the
//! Hermite one. A point load P at ξ deflects the element clamped at both ends (the part the
//! interpolation of the nodal values misses) by [`timoshenko_interior_compliance`] P.

use super::hermite::{self, ElementMatrix};
use crate::params::{RailTheory, TrackParams};

/// The shear and the rotary inertia of a Timoshenko rail.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shear {
    /// The section's effective shear stiffness κ G A, N.
    pub kga: f64,
    /// Rotary inertia per metre ρ I, kg·m.
    pub rho_i: f64,
}

/// The rail as a beam: its bending stiffness, mass and, for a Timoshenko rail, its shear.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RailBeam {
    /// Bending stiffness EI, N·m².
    pub ei: f64,
    /// Mass per metre, kg/m.
    pub mass: f64,
    /// `None` for the Euler–Bernoulli rail.
    pub shear: Option<Shear>,
}

impl RailBeam {
    /// The rail of the track `p` (its `rail_theory`).
    pub fn new(p: &TrackParams) -> Self {
        Self {
            ei: p.rail_ei,
            mass: p.rail_mass,
            shear: match p.rail_theory {
                RailTheory::Euler => None,
                RailTheory::Timoshenko => Some(Shear {
                    kga: p.rail_shear_coefficient * p.rail_shear_stiffness,
                    rho_i: p.rail_rotary_inertia,
                }),
            },
        }
    }

    /// The element's stiffness.
    pub fn stiffness(&self, l: f64) -> ElementMatrix {
        match self.shear {
            None => hermite::stiffness(self.ei, l),
            Some(s) => timoshenko_stiffness(self.ei, s.kga, l),
        }
    }

    /// The element's consistent mass.
    pub fn mass(&self, l: f64) -> ElementMatrix {
        match self.shear {
            None => hermite::mass(self.mass, l),
            Some(s) => timoshenko_mass(self.ei, s.kga, self.mass, s.rho_i, l),
        }
    }

    /// The deflection's shape functions at ξ.
    pub fn shapes(&self, l: f64, xi: f64) -> [f64; 4] {
        match self.shear {
            None => hermite::shapes(l, xi),
            Some(s) => timoshenko_shapes(l, phi(self.ei, s.kga, l), xi).0,
        }
    }

    /// Deflection at ξ per unit point load at ξ of the element clamped at both ends, m/N.
    pub fn interior_compliance(&self, l: f64, xi: f64) -> f64 {
        match self.shear {
            None => hermite::interior_compliance(self.ei, l, xi),
            Some(s) => timoshenko_interior_compliance(self.ei, s.kga, l, xi),
        }
    }
}

/// Φ = 12 EI / (κGA l²), the ratio of the element's shear to its bending flexibility.
pub fn phi(ei: f64, kga: f64, l: f64) -> f64 {
    12.0 * ei / (kga * l * l)
}

/// The deflection's and the rotation's shape functions (N_w, N_ψ) at ξ of an element of
/// length `l` with the ratio Φ = `phi`.
pub fn timoshenko_shapes(l: f64, phi: f64, xi: f64) -> ([f64; 4], [f64; 4]) {
    let d = 1.0 / (1.0 + phi);
    let (x2, x3) = (xi * xi, xi * xi * xi);
    let w = [
        d * (1.0 + phi - phi * xi - 3.0 * x2 + 2.0 * x3),
        d * l * ((1.0 + 0.5 * phi) * xi - (2.0 + 0.5 * phi) * x2 + x3),
        d * (phi * xi + 3.0 * x2 - 2.0 * x3),
        d * l * (-0.5 * phi * xi - (1.0 - 0.5 * phi) * x2 + x3),
    ];
    let r = 6.0 * (x2 - xi) / l;
    let psi = [
        d * r,
        d * (1.0 + phi - (4.0 + phi) * xi + 3.0 * x2),
        -d * r,
        d * (-(2.0 - phi) * xi + 3.0 * x2),
    ];
    (w, psi)
}

/// The element's stiffness EI/((1 + Φ) l³) [[12, 6l, −12, 6l], [6l, (4 + Φ) l², −6l,
/// (2 − Φ) l²], …].
pub fn timoshenko_stiffness(ei: f64, kga: f64, l: f64) -> ElementMatrix {
    let p = phi(ei, kga, l);
    let a = ei / ((1.0 + p) * l * l * l);
    let l2 = l * l;
    [
        [12.0 * a, 6.0 * l * a, -12.0 * a, 6.0 * l * a],
        [
            6.0 * l * a,
            (4.0 + p) * l2 * a,
            -6.0 * l * a,
            (2.0 - p) * l2 * a,
        ],
        [-12.0 * a, -6.0 * l * a, 12.0 * a, -6.0 * l * a],
        [
            6.0 * l * a,
            (2.0 - p) * l2 * a,
            -6.0 * l * a,
            (4.0 + p) * l2 * a,
        ],
    ]
}

/// The element's consistent mass m ∫ N_w N_wᵀ + ρI ∫ N_ψ N_ψᵀ (four Gauss–Legendre points:
/// exact for the degree-six and degree-four products).
pub fn timoshenko_mass(ei: f64, kga: f64, m: f64, rho_i: f64, l: f64) -> ElementMatrix {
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
    let p = phi(ei, kga, l);
    let mut out = [[0.0; 4]; 4];
    for (t, g) in NODES.iter().zip(WEIGHTS) {
        let (w, psi) = timoshenko_shapes(l, p, 0.5 + 0.5 * t);
        let f = 0.5 * g * l;
        for a in 0..4 {
            for b in 0..4 {
                out[a][b] += f * (m * w[a] * w[b] + rho_i * psi[a] * psi[b]);
            }
        }
    }
    out
}

/// Deflection at ξ per unit point load at ξ of the Timoshenko element clamped at both ends,
/// m/N: with a = ξ l, b = l − a and S = κGA,
/// a b (36 EI² + 3 EI S (a² + 3ab + b²) + S² a² b²) / (3 EI S l (12 EI + S l²)), which is
/// a³ b³ / (3 EI l³) as S → ∞ and l³/(192 EI) + l/(4 S) at mid-span.
pub fn timoshenko_interior_compliance(ei: f64, kga: f64, l: f64, xi: f64) -> f64 {
    let (a, b, s) = (xi * l, (1.0 - xi) * l, kga);
    a * b * (36.0 * ei * ei + 3.0 * ei * s * (a * a + 3.0 * a * b + b * b) + s * s * a * a * b * b)
        / (3.0 * ei * s * l * (12.0 * ei + s * l * l))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::Solve;
    use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
    use faer::{Mat, Par, Side};

    const EI: f64 = 6.625e6;
    const KGA: f64 = 0.4 * 6.13e8;
    const L: f64 = 0.157;

    fn gauss(f: impl Fn(f64) -> f64) -> f64 {
        // The integrands are polynomials of degree ≤ 6, which five-point Gauss–Legendre
        // integrates exactly.
        const X: [f64; 5] = [
            -0.906_179_845_938_664,
            -0.538_469_310_105_683,
            0.0,
            0.538_469_310_105_683,
            0.906_179_845_938_664,
        ];
        const W: [f64; 5] = [
            0.236_926_885_056_189,
            0.478_628_670_499_366,
            0.568_888_888_888_889,
            0.478_628_670_499_366,
            0.236_926_885_056_189,
        ];
        X.iter()
            .zip(W)
            .map(|(x, w)| 0.5 * w * f(0.5 + 0.5 * x))
            .sum()
    }

    /// The closed-form stiffness is the element's strain energy of its own shapes, EI ∫ N_ψ′
    /// N_ψ′ᵀ + κGA ∫ γ γᵀ, and the shapes are static solutions: γ = N_w′ − N_ψ is constant along
    /// the element and EI N_ψ″ + κGA γ = 0. The derivatives by Richardson-extrapolated central
    /// differences (exact for the cubics) and five-point Gauss (exact for the degree-four
    /// products): 1e-9 relative is round-off of the differences with h = 1e-3.
    #[test]
    fn stiffness_is_the_energy_of_the_shapes() {
        let p = phi(EI, KGA, L);
        let k = timoshenko_stiffness(EI, KGA, L);
        let diff = |f: &dyn Fn(f64) -> f64, xi: f64| {
            let c = |h: f64| (f(xi + h) - f(xi - h)) / (2.0 * h * L);
            (4.0 * c(1e-3) - c(2e-3)) / 3.0
        };
        let d = |xi: f64, a: usize| {
            let w = |x: f64| timoshenko_shapes(L, p, x).0[a];
            let psi = |x: f64| timoshenko_shapes(L, p, x).1[a];
            (diff(&w, xi) - psi(xi), diff(&psi, xi))
        };
        for a in 0..4 {
            for b in 0..4 {
                let e = gauss(|xi| {
                    let (ga, pa) = d(xi, a);
                    let (gb, pb) = d(xi, b);
                    (EI * pa * pb + KGA * ga * gb) * L
                });
                assert!(
                    (e - k[a][b]).abs() < 1e-9 * k[0][0] * L * L,
                    "{a},{b}: {e} vs {}",
                    k[a][b]
                );
            }
            let (g0, _) = d(0.2, a);
            let (g1, _) = d(0.7, a);
            let scale = 1.0 / L;
            assert!((g0 - g1).abs() < 1e-9 * scale, "{a}: {g0} {g1}");
            let psi = |xi: f64| timoshenko_shapes(L, p, xi).1[a];
            let h = 1e-3;
            let curv = (psi(0.5 + h) - 2.0 * psi(0.5) + psi(0.5 - h)) / (h * h * L * L);
            assert!(
                (EI * curv + KGA * g0).abs() < 1e-6 * KGA * scale,
                "{a}: {} {}",
                EI * curv,
                KGA * g0
            );
        }
    }

    /// With κGA → ∞ (Φ = 1e-13) and no rotary inertia the Timoshenko element is the Hermite
    /// element: stiffness, mass, shapes and interior compliance to round-off (1e-9 relative:
    /// Φ itself perturbs the terms by 1e-13 and the interior compliance's closed form
    /// subtracts nothing).
    #[test]
    fn euler_limit_is_the_hermite_element() {
        let kga = 12.0 * EI / (1e-13 * L * L);
        let (ke, me) = (hermite::stiffness(EI, L), hermite::mass(60.64, L));
        let (kt, mt) = (
            timoshenko_stiffness(EI, kga, L),
            timoshenko_mass(EI, kga, 60.64, 0.0, L),
        );
        for a in 0..4 {
            for b in 0..4 {
                assert!((ke[a][b] - kt[a][b]).abs() < 1e-9 * ke[0][0] * L * L);
                assert!((me[a][b] - mt[a][b]).abs() < 1e-9 * me[0][0]);
            }
        }
        for xi in [0.0, 0.13, 0.5, 0.91] {
            let (w, _) = timoshenko_shapes(L, phi(EI, kga, L), xi);
            let n = hermite::shapes(L, xi);
            for a in 0..4 {
                assert!((w[a] - n[a]).abs() < 1e-12);
            }
            let (ce, ct) = (
                hermite::interior_compliance(EI, L, xi),
                timoshenko_interior_compliance(EI, kga, L, xi),
            );
            assert!((ce - ct).abs() <= 1e-9 * ce.max(1e-30), "{xi}: {ce} {ct}");
        }
    }

    /// The interior compliance at mid-span is the clamped–clamped Timoshenko beam's
    /// l³/(192 EI) + l/(4 κGA) (bending plus the shear of the two halves, each carrying P/2),
    /// and it is symmetric in ξ ↔ 1 − ξ (1e-13 relative, round-off).
    #[test]
    fn interior_compliance_closed_form() {
        let c = timoshenko_interior_compliance(EI, KGA, L, 0.5);
        let want = L.powi(3) / (192.0 * EI) + L / (4.0 * KGA);
        assert!((c / want - 1.0).abs() < 1e-13, "{c} {want}");
        for xi in [0.1, 0.3] {
            let (a, b) = (
                timoshenko_interior_compliance(EI, KGA, L, xi),
                timoshenko_interior_compliance(EI, KGA, L, 1.0 - xi),
            );
            assert!((a / b - 1.0).abs() < 1e-13);
        }
    }

    /// The mass's translational part integrates to the rail's mass (a rigid translation:
    /// the deflection shapes at nodal values (1, 0, 1, 0) are 1 everywhere), and its rotational
    /// part to ρI l for a rigid rotation about the element's middle (nodal values
    /// (−l/2, 1, l/2, 1): w = x − l/2, ψ = 1), 1e-12 relative.
    #[test]
    fn mass_of_rigid_motions() {
        let (m, ri) = (60.64, 0.2525);
        let mt = timoshenko_mass(EI, KGA, m, ri, L);
        let e = |q: [f64; 4]| -> f64 {
            (0..4)
                .map(|i| (0..4).map(|j| q[i] * mt[i][j] * q[j]).sum::<f64>())
                .sum()
        };
        assert!((e([1.0, 0.0, 1.0, 0.0]) / (m * L) - 1.0).abs() < 1e-12);
        let want = m * L.powi(3) / 12.0 + ri * L;
        assert!((e([-0.5 * L, 1.0, 0.5 * L, 1.0]) / want - 1.0).abs() < 1e-12);
    }

    /// A simply supported beam of `n` equal Timoshenko elements over `span`: its stiffness and
    /// mass on (w, ψ) per node with the end deflections removed (rows and columns deleted).
    fn simply_supported(n: usize, span: f64, m: f64, rho_i: f64) -> (Mat<f64>, Mat<f64>) {
        let l = span / n as f64;
        let (ke, me) = (
            timoshenko_stiffness(EI, KGA, l),
            timoshenko_mass(EI, KGA, m, rho_i, l),
        );
        let full = 2 * (n + 1);
        let (mut k, mut mm) = (Mat::<f64>::zeros(full, full), Mat::<f64>::zeros(full, full));
        for e in 0..n {
            for a in 0..4 {
                for b in 0..4 {
                    k[(2 * e + a, 2 * e + b)] += ke[a][b];
                    mm[(2 * e + a, 2 * e + b)] += me[a][b];
                }
            }
        }
        let keep: Vec<usize> = (0..full).filter(|&i| i != 0 && i != 2 * n).collect();
        let pick =
            |a: &Mat<f64>| Mat::from_fn(keep.len(), keep.len(), |i, j| a[(keep[i], keep[j])]);
        (pick(&k), pick(&mm))
    }

    /// The closed-form frequency, Hz, of mode `j` of a simply supported Timoshenko beam (the
    /// lower root of (m ω² − S k²)(ρI ω² − EI k² − S) = S² k², k = jπ/span).
    fn simply_supported_hz(ei: f64, kga: f64, m: f64, rho_i: f64, k: f64) -> f64 {
        let (k2, s) = (k * k, kga);
        let b = m * (ei * k2 + s) + rho_i * s * k2;
        let c = s * ei * k2 * k2;
        let w2 = 2.0 * c / (b + (b * b - 4.0 * m * rho_i * c).sqrt());
        w2.sqrt() / (2.0 * std::f64::consts::PI)
    }

    /// A point load P on a simply supported span deflects it under the load by
    /// P a² b² / (3 EI L) + P a b / (κGA L) (bending and shear; a + b = L, P L³/48EI + P L/4κGA
    /// at mid-span): at a node (the nodal solution, exact for the element) and inside an element
    /// (the interpolation N_w plus the element's interior compliance, what a wheel feels).
    /// Four elements over 0.629 m; 1e-10 relative is round-off of the solve.
    #[test]
    fn point_load_on_a_simply_supported_span() {
        let (n, span) = (4, 0.629);
        let l = span / n as f64;
        let (k, _) = simply_supported(n, span, 60.64, 0.0);
        let lu = k.partial_piv_lu();
        // Unknowns after deleting w_0 and w_n: ψ_0, (w_i, ψ_i) for i = 1..n−1, ψ_n.
        let index = |dof: usize| dof - 1;
        for (e, xi) in [(1usize, 1.0), (1, 0.37), (2, 0.8)] {
            let a = (e as f64 + xi) * l;
            let b = span - a;
            let want = a * a * b * b / (3.0 * EI * span) + a * b / (KGA * span);
            let (nw, _) = timoshenko_shapes(l, phi(EI, KGA, l), xi);
            let mut f = Mat::<f64>::zeros(k.nrows(), 1);
            for (j, nj) in nw.iter().enumerate() {
                let dof = 2 * e + j;
                if dof != 0 && dof != 2 * n {
                    f[(index(dof), 0)] = *nj;
                }
            }
            let u = lu.solve(&f);
            let mut got = timoshenko_interior_compliance(EI, KGA, l, xi);
            for (j, nj) in nw.iter().enumerate() {
                let dof = 2 * e + j;
                if dof != 0 && dof != 2 * n {
                    got += nj * u[(index(dof), 0)];
                }
            }
            println!("a = {a:.4} m: {got:.6e} vs {want:.6e}");
            assert!((got / want - 1.0).abs() < 1e-10, "a = {a}: {got} vs {want}");
        }
    }

    /// The first five eigenfrequencies of a simply supported Timoshenko beam, the default
    /// rail over 2 m in 40 elements (a half wave of mode 5 spans eight), against the closed
    /// form of each mode within 0.5 %; and with the rail's shear and rotary inertia they lie
    /// below the Euler beam's (π j/L)² √(EI/m)/2π. Measured: 0.37 % at most (mode 5, above:
    /// the cubic elements' stiffening).
    #[test]
    fn simply_supported_eigenfrequencies() {
        let (n, span, m, ri) = (40, 2.0, 60.64, 0.2525);
        let (k, mm) = simply_supported(n, span, m, ri);
        let l = mm.llt(Side::Lower).unwrap().L().to_owned();
        let mut c = k.clone();
        solve_lower_triangular_in_place(l.as_ref(), c.as_mut(), Par::Seq);
        let mut c = c.transpose().to_owned();
        solve_lower_triangular_in_place(l.as_ref(), c.as_mut(), Par::Seq);
        let mut ev: Vec<f64> = c.self_adjoint_eigenvalues(Side::Lower).unwrap();
        ev.sort_by(f64::total_cmp);
        let mut worst: f64 = 0.0;
        for j in 1..=5 {
            let kj = j as f64 * std::f64::consts::PI / span;
            let want = simply_supported_hz(EI, KGA, m, ri, kj);
            let got = ev[j - 1].sqrt() / (2.0 * std::f64::consts::PI);
            let euler = kj * kj * (EI / m).sqrt() / (2.0 * std::f64::consts::PI);
            let err = (got / want - 1.0).abs();
            worst = worst.max(err);
            println!("mode {j}: {got:.2} Hz, closed form {want:.2} Hz, Euler {euler:.2} Hz");
            assert!(err < 0.005, "mode {j}: {got} vs {want}");
            assert!(want < euler);
        }
        println!("largest relative difference {worst:.1e}");
    }
}
