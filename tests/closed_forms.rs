//! The parts of the model against closed forms and independent computations.

// Index loops mirror the matrix notation of the equations.
#![allow(clippy::needless_range_loop)]

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use slabtrack::contact::ZoneRule;
use slabtrack::modal::assembly::TrackModel;
use slabtrack::modal::beams::{FreeFreeBeam, SimplySupportedBeam};
use slabtrack::modal::interface::{ContactSolver, DenseCoupling, Interface};
use slabtrack::params::{Numerics, Scenario, TrackParams};
use slabtrack::{TrackSim, WheelInput};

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

/// The same free–free slab by the finite elements of the track's mesh (16 Hermite elements per
/// slab: between the fasteners and to the slab ends): its flexible frequencies within 0.06 Hz of
/// 30.1, 83.0, 162.7 Hz too, and two rigid-body modes at zero (below 1e-3 Hz, round-off of the
/// generalized eigenproblem).
#[test]
fn free_free_slab_frequencies_by_finite_elements() {
    use slabtrack::fe::{hermite, mesh::Mesh};
    let t = TrackParams::default();
    let mesh = Mesh::new(&t, 2);
    let nodes: Vec<f64> = mesh
        .x
        .iter()
        .zip(&mesh.node_slab)
        .filter(|(_, s)| **s == Some(0))
        .map(|(&x, _)| x)
        .collect();
    assert_eq!(nodes.len(), 17, "16 elements on the slab");
    let n = 2 * nodes.len();
    let (ei, m) = (t.slab_ei() * 2.0, t.slab_mass() * 2.0);
    let mut k = Mat::<f64>::zeros(n, n);
    let mut mm = Mat::<f64>::zeros(n, n);
    for e in 0..nodes.len() - 1 {
        let l = nodes[e + 1] - nodes[e];
        let (ke, me) = (hermite::stiffness(ei, l), hermite::mass(m, l));
        for a in 0..4 {
            for b in 0..4 {
                k[(2 * e + a, 2 * e + b)] += ke[a][b];
                mm[(2 * e + a, 2 * e + b)] += me[a][b];
            }
        }
    }
    // K x = ω² M x as L⁻¹ K L⁻ᵀ y = ω² y with M = L Lᵀ.
    let l = mm.llt(Side::Lower).unwrap().L().to_owned();
    let mut c = k.clone();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        l.as_ref(),
        c.as_mut(),
        faer::Par::Seq,
    );
    let mut c = c.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(
        l.as_ref(),
        c.as_mut(),
        faer::Par::Seq,
    );
    let mut ev: Vec<f64> = c.self_adjoint_eigenvalues(Side::Lower).unwrap();
    ev.sort_by(f64::total_cmp);
    let hz = |w2: f64| w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI);
    assert!(
        hz(ev[0]) < 1e-3 && hz(ev[1]) < 1e-3,
        "{} {}",
        hz(ev[0]),
        hz(ev[1])
    );
    for (j, want) in [30.1, 83.0, 162.7].into_iter().enumerate() {
        let f = hz(ev[j + 2]);
        assert!((f - want).abs() < 0.06, "mode {j}: {f:.3} Hz vs {want} Hz");
    }
}

/// The assembled stiffness of the base on a uniform subgrade, with nothing else attached: its
/// eigenvalues are those of a simply supported beam on a Winkler bed, ω_n² = (nπ/L)⁴ EI/m + k/m.
/// The zone's subgrade is sampled by the midpoint rule (0.05 m points, all active under the
/// contact pattern): over the 5 m of 120.8 m it perturbs the k/m term by at most
/// (5/120.8)·h²(2nπ/L)²/24 ≈ 5e-6 for the lowest 20 modes checked; tolerance 1e-5.
#[test]
fn base_on_subgrade_frequencies() {
    let track = TrackParams {
        mortar_stiffness: 0.0,
        mortar_damping: 0.0,
        ..TrackParams::default()
    };
    let numerics = Numerics {
        base_modes: 40,
        ..Numerics::default()
    };
    let mut settlement = Scenario::default().settlement;
    settlement.pattern = slabtrack::Pattern::Contact;
    settlement.depth = 0.0;
    let model = TrackModel::new(&track, &settlement, &numerics);
    let lay = model.layout(0);
    let n = lay.n();
    let mut mass = vec![0.0; n];
    let mut k = Mat::zeros(n, n);
    let mut c = Mat::zeros(n, n);
    let mut g = vec![0.0; n];
    model.assemble(&lay, &mut mass, k.as_mut(), c.as_mut(), &mut g);
    let (h0, nh) = (lay.base0(), lay.nh);
    // Add the zone points (always active under the contact pattern).
    let mut kb = Mat::from_fn(nh, nh, |i, j| k[(h0 + i, h0 + j)]);
    for j in 0..model.zone.x.len() {
        let w = model.zone.weight[j] * track.subgrade_stiffness;
        let phi = model.zone.phi.col_as_slice(j);
        for a in 0..nh {
            for b in 0..nh {
                kb[(a, b)] += w * phi[a] * phi[b];
            }
        }
    }
    let mut ev: Vec<f64> = kb.self_adjoint_eigenvalues(Side::Lower).unwrap();
    ev.sort_by(f64::total_cmp);
    let base = &model.base;
    for (i, got) in ev.iter().take(20).enumerate() {
        let want = base.omega(i + 1).powi(2) + track.subgrade_stiffness / base.mass;
        assert!(
            (got / want - 1.0).abs() < 1e-5,
            "mode {}: {got} vs {want}",
            i + 1
        );
    }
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

/// The assembled track with a stiff substructure (slab, mortar, base, subgrade 10⁴ times stiffer
/// than the fasteners) is a rail on discrete springs. Its influence line under a wheel, from two
/// static equilibria of the SlabTrack model (at rest: the static closed form), against an
/// independent finite-element solution of the same beam (cubic Hermite elements, exact at the
/// nodes for point loads) with a node at every fastener. The modal series converges as N⁻³ under
/// the load: the largest difference on ±2 m measured 0.90 %, 0.28 %, 0.14 %, 0.10 % of the peak
/// with 240, 360, 480, 960 rail modes (the remainder is the substructure's own compliance, about
/// 1e-3); 480 modes and 0.3 % here. The finite-element track has its elements' nodes at the
/// fasteners too and is exact there: 0.12 % measured (the substructure), 0.2 % here.
#[test]
fn rail_on_discrete_fasteners_against_finite_elements() {
    rail_on_discrete_fasteners(slabtrack::Discretization::Modal, 3e-3);
    rail_on_discrete_fasteners(slabtrack::Discretization::Fe, 2e-3);
}

fn rail_on_discrete_fasteners(discretization: slabtrack::Discretization, tolerance: f64) {
    let mut s = Scenario::default();
    s.track.mortar_stiffness = 1e11;
    s.track.subgrade_stiffness = 1e11;
    s.track.slab_e = 1e11;
    s.track.base_e = 1e11;
    s.settlement.depth = 0.0;
    s.settlement.pattern = slabtrack::Pattern::Contact;
    s.numerics.rail_modes = 480;
    s.numerics.discretization = discretization;
    s.vehicle.speed = 0.0;
    let t = s.track.clone();
    let x_load = t.fastener_x(10, 3) + 0.3 * t.fastener_spacing; // between two fasteners
    let mut track = TrackSim::new(&s, 1).unwrap();
    let press = |track: &mut TrackSim, z: f64| -> (f64, Vec<f64>) {
        track
            .equilibrate(&[WheelInput {
                x: x_load,
                z,
                vz: 0.0,
            }])
            .unwrap();
        let f = track.contact_force(x_load, z);
        let u = (-20..=20)
            .map(|i| track.rail_displacement(x_load + 0.1 * i as f64))
            .collect();
        (f, u)
    };
    let (f1, u1) = press(&mut track, 2e-3);
    let (f2, u2) = press(&mut track, 4e-3);
    assert!(f1 > 0.0 && f2 > f1, "{f1} {f2}");
    let modal: Vec<f64> = u1
        .iter()
        .zip(&u2)
        .map(|(a, b)| (b - a) / (f2 - f1))
        .collect();

    // Finite elements: nodes at the ends, every fastener, the load and the sample points.
    let mut nodes = vec![0.0, t.length(), x_load];
    for sl in 0..t.slabs {
        for f in 0..t.fasteners_per_slab {
            nodes.push(t.fastener_x(sl, f));
        }
    }
    for i in -20..=20 {
        nodes.push(x_load + 0.1 * i as f64);
    }
    nodes.sort_by(f64::total_cmp);
    nodes.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let nn = nodes.len();
    let nd = 2 * nn;
    let mut k = Mat::<f64>::zeros(nd, nd);
    let ei = t.rail_ei;
    for e in 0..nn - 1 {
        let l = nodes[e + 1] - nodes[e];
        let ke = [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
        ];
        let dofs = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3];
        for a in 0..4 {
            for b in 0..4 {
                k[(dofs[a], dofs[b])] += ei / (l * l * l) * ke[a][b];
            }
        }
    }
    let node_of = |x: f64| nodes.iter().position(|&n| (n - x).abs() < 1e-9).unwrap();
    for sl in 0..t.slabs {
        for f in 0..t.fasteners_per_slab {
            let i = node_of(t.fastener_x(sl, f));
            k[(2 * i, 2 * i)] += t.fastener_stiffness;
        }
    }
    // Simple supports: w = 0 at both ends (large penalty).
    for i in [0, nn - 1] {
        k[(2 * i, 2 * i)] += 1e18;
    }
    let mut rhs = Mat::<f64>::zeros(nd, 1);
    rhs[(2 * node_of(x_load), 0)] = 1.0;
    let sol = k.partial_piv_lu().solve(&rhs);
    let peak = sol[(2 * node_of(x_load), 0)];
    let mut worst: f64 = 0.0;
    for (j, i) in (-20..=20).enumerate() {
        let fe = sol[(2 * node_of(x_load + 0.1 * i as f64), 0)];
        worst = worst.max((modal[j] - fe).abs() / peak);
    }
    assert!(
        worst < tolerance,
        "{discretization}: largest difference {worst:.2e} of the peak"
    );
}

/// Tensionless Winkler foundation, weightless beam, central point load: the contact half-length
/// is βa = π/2 and the peak deflection and moment are coth(π/2) = 1.0903 × those of the
/// bilateral foundation. The beam is free–free (12 m, βL/2 = 5.4), so the lifted ends are
/// straight and unloaded as on an infinite beam; the foundation is sampled by 0.01 m contact
/// points (βh = 0.009) and solved by the contact iteration of the track model. The central
/// 0.5 m, certainly in contact, is held bilaterally in the factored matrix so that the rigid
/// modes are supported. Both foundations use the same points and modes, so the ratios are free of
/// the modal truncation. Tolerances: the half-length to one point spacing, the deflection ratio
/// and the moment ratio to 2e-3 (the moment from the statics of the free half beam).
#[test]
fn tensionless_winkler_beam() {
    let (ei, k): (f64, f64) = (1.097e8, 2.85e8);
    let beta = (k / (4.0 * ei)).powf(0.25);
    let length = 12.0;
    let beam = FreeFreeBeam::new(length, ei, 1.0, 118);
    let n = beam.modes();
    let x0 = 0.5 * length;
    let h = 0.01;
    let xs: Vec<f64> = (0..1200).map(|j| (j as f64 + 0.5) * h).collect();
    let held: Vec<usize> = (0..xs.len())
        .filter(|&j| (xs[j] - x0).abs() < 0.25)
        .collect();
    let free: Vec<usize> = (0..xs.len())
        .filter(|&j| (xs[j] - x0).abs() >= 0.25)
        .collect();
    let shapes = |x: f64| {
        let mut phi = vec![0.0; n];
        beam.shapes(x, &mut phi);
        phi
    };
    let kz = k * h;
    let mut a = Mat::<f64>::zeros(n, n);
    for i in 2..n {
        a[(i, i)] = beam.omega(i).powi(2);
    }
    for &j in &held {
        let phi = shapes(xs[j]);
        for p in 0..n {
            for q in 0..n {
                a[(p, q)] += kz * phi[p] * phi[q];
            }
        }
    }
    let llt = a.llt(Side::Lower).unwrap();
    let l = llt.L();
    let nz = free.len();
    let mut y = Mat::<f64>::zeros(n, nz);
    for (c, &j) in free.iter().enumerate() {
        let phi = shapes(xs[j]);
        for p in 0..n {
            y[(p, c)] = phi[p];
        }
    }
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, y.as_mut(), faer::Par::Seq);
    let gzz = y.transpose() * &y;
    let p_load = 1.0e5;
    let mut z0 = Mat::<f64>::zeros(n, 1);
    let phi0 = shapes(x0);
    for p in 0..n {
        z0[(p, 0)] = p_load * phi0[p];
    }
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, z0.as_mut(), faer::Par::Seq);
    let u0: Vec<f64> = (0..nz)
        .map(|c| (0..n).map(|p| y[(p, c)] * z0[(p, 0)]).sum())
        .collect();
    let zeros = vec![0.0; nz];
    let kzs = vec![kz; nz];
    let none: [f64; 0] = [];
    let empty = Mat::<f64>::zeros(nz, 0);
    let empty_w = Mat::<f64>::zeros(0, 0);
    let solve = |rule: ZoneRule| -> (Mat<f64>, Vec<bool>, Vec<f64>) {
        let mut solver = ContactSolver::new(nz, 0);
        let mut no_wheels = DenseCoupling(empty.as_ref());
        let mut iface = Interface {
            gzz: gzz.as_ref(),
            gzw: &mut no_wheels,
            gww: empty_w.as_ref(),
            gzz_id: 1,
            u0z: &u0,
            u0w: &none,
            kz: &kzs,
            dz: &zeros,
            surface: &zeros,
            kw: 1.0,
            dw: &none,
            rule,
        };
        solver.solve(&mut iface, 1e-12, 200, true).unwrap();
        // q = L⁻ᵀ (z₀ − Σ f_j y_j)
        let mut q = z0.clone();
        for c in 0..nz {
            for p in 0..n {
                q[(p, 0)] -= solver.fz[c] * y[(p, c)];
            }
        }
        faer::linalg::triangular_solve::solve_upper_triangular_in_place(
            l.transpose(),
            q.as_mut(),
            faer::Par::Seq,
        );
        (q, solver.zone_active.clone(), solver.fz.clone())
    };
    let w = |q: &Mat<f64>, x: f64| -> f64 {
        let phi = shapes(x);
        (0..n).map(|p| phi[p] * q[(p, 0)]).sum()
    };
    // The moment under the load from the statics of the free right half: the foundation forces
    // times their lever arms (exact for a weightless beam, no modal truncation).
    let moment = |q: &Mat<f64>, fz: &[f64]| -> f64 {
        let held_part: f64 = held
            .iter()
            .filter(|&&j| xs[j] > x0)
            .map(|&j| kz * w(q, xs[j]) * (xs[j] - x0))
            .sum();
        let free_part: f64 = free
            .iter()
            .zip(fz)
            .filter(|(j, _)| xs[**j] > x0)
            .map(|(&j, f)| f * (xs[j] - x0))
            .sum();
        held_part + free_part
    };
    let (q_bi, _, f_bi) = solve(ZoneRule::Bilateral);
    let (q_uni, active, f_uni) = solve(ZoneRule::Unilateral);
    let w_ratio = w(&q_uni, x0) / w(&q_bi, x0);
    let m_ratio = moment(&q_uni, &f_uni) / moment(&q_bi, &f_bi);
    let m_inf = p_load / (4.0 * beta);
    assert!(
        (moment(&q_bi, &f_bi) / m_inf - 1.0).abs() < 2e-3,
        "bilateral moment"
    );
    let coth = 1.0 / std::f64::consts::FRAC_PI_2.tanh();
    assert!(
        (w_ratio - coth).abs() < 2e-3,
        "deflection ratio {w_ratio} vs {coth}"
    );
    assert!(
        (m_ratio - coth).abs() < 2e-3,
        "moment ratio {m_ratio} vs {coth}"
    );
    // Bilateral peak against the infinite beam, Pβ/2k (end effects e^(−βL) ≈ 2e-5).
    let w_inf = p_load * beta / (2.0 * k);
    assert!(
        (w(&q_bi, x0) / w_inf - 1.0).abs() < 2e-3,
        "{} vs {w_inf}",
        w(&q_bi, x0)
    );
    let a_contact = free
        .iter()
        .zip(&active)
        .filter(|(_, a)| **a)
        .map(|(&j, _)| (xs[j] - x0).abs())
        .fold(0.0, f64::max);
    let want = std::f64::consts::FRAC_PI_2 / beta;
    assert!(
        (a_contact - want).abs() < h,
        "contact half-length {a_contact} m vs {want} m"
    );
}
