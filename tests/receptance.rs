//! The track's receptance (the harmonic solve of `fe::receptance`) against the static solve,
//! the closed form of an infinite beam on a damped Winkler foundation and the pinned–pinned
//! frequency of a rail on discrete supports, for the Euler and the Timoshenko rail.

use std::f64::consts::PI;

use faer::c64;
use slabtrack::fe::FeSystem;
use slabtrack::params::Scenario;

#[path = "support/receptance.rs"]
mod support;
use support::{fit_harmonic, flat};

/// The fastener nearest `x` whose next fastener is on the same slab, and the middle of the
/// bay between them (a mesh node with an even number of elements per bay), m.
fn bay_near(sys: &FeSystem, s: &Scenario, x: f64) -> (f64, f64) {
    let fx: Vec<f64> = sys.mesh.fastener_x();
    let per = s.track.fasteners_per_slab;
    let k = (0..fx.len() - 1)
        .filter(|k| (k + 1) % per != 0)
        .min_by(|&a, &b| (fx[a] - x).abs().total_cmp(&(fx[b] - x).abs()))
        .expect("a slab has two fasteners");
    let mid = 0.5 * (fx[k] + fx[k + 1]);
    let node = sys
        .mesh
        .x
        .iter()
        .copied()
        .min_by(|a, b| (a - mid).abs().total_cmp(&(b - mid).abs()))
        .expect("a mesh has nodes");
    assert!((node - mid).abs() < 1e-9, "the bay's middle is a node");
    (fx[k], node)
}

/// The rail's receptance at `at` under a unit force at `load`, m/N, at `f` Hz.
fn receptance(sys: &FeSystem, f: f64, load: f64, at: &[f64]) -> Vec<c64> {
    let mut h = sys.harmonic();
    let points: Vec<_> = at.iter().map(|&x| sys.point(x)).collect();
    let mut out = vec![c64::new(0.0, 0.0); at.len()];
    h.rail_response(2.0 * PI * f, &sys.point(load), &points, &mut out)
        .expect("a damped track is regular");
    out
}

/// At zero frequency the receptance is the static compliance: the default track with its
/// settlement in the gravity equilibrium's contact set and the flat track, the point above the
/// fastener nearest the zone's middle and at the mid-span beside it (both mesh nodes, where
/// the static compliance has no element-interior part), against `FeSystem::load_compliance` — the
/// static problem's own solve (the tree-ordered Cholesky factor of K and the zone's springs).
/// Both are direct solves of the same matrices in double precision, different orders of
/// elimination: 1e-9 relative is round-off times the matrices' conditioning (K spans the
/// mortar's 1e9 N/m² to the rail's slope terms); measured 8e-14 to 2.3e-12.
#[test]
fn zero_frequency_is_the_static_compliance() {
    let s = Scenario::default();
    for settlement in [s.settlement.clone(), flat(&s)] {
        let mut sys = FeSystem::new(&s.track, &settlement, None, &s.numerics, 1);
        let xm = settlement.start + 0.5 * settlement.wavelength;
        let (xf, xs) = bay_near(&sys, &s, xm);
        for x in [xf, xs] {
            sys.equilibrate_loads(&[x], &[0.0])
                .expect("gravity equilibrium");
            let mut c = [0.0];
            sys.load_compliance(None, &[x], &mut c)
                .expect("static compliance");
            let a = receptance(&sys, 0.0, x, &[x])[0];
            let err = (a.re - c[0]).abs() / c[0];
            println!(
                "x = {x:.3} m: static {:.6e}, receptance {:.6e}, rel {err:.1e}",
                c[0], a.re
            );
            assert!(
                err < 1e-9 && a.im.abs() < 1e-9 * c[0],
                "x = {x}: {a} vs {}",
                c[0]
            );
        }
    }
}

/// An infinite Euler beam (EI, m) on a continuous Winkler foundation of stiffness k and
/// damping c per metre: α(x) = e^{−λx}(cos λx + sin λx) / (8 EI λ³), λ⁴ = (k + iωc − ω²m)/(4 EI)
/// (the principal root, both waves e^{−λ(1±i)x} decaying). Against the finite-element track
/// made that model: fasteners 0.1 m apart (k = K_f/d, c = C_f/d; the bending wave at 3 kHz is
/// 0.83 m long, eight bays, so the supports' discreteness and the pinned–pinned frequency,
/// 52 kHz, are far away), slab, mortar, base and subgrade stiffened to 1e13 N/m² so that the
/// slab stands still (ω²m_s at 3 kHz is 2e11), a flat zone, 40 slabs (200 m): with the
/// fasteners' damping the waves decay by e^{−85} over the 100 m to an end at 3 kHz and faster
/// below, so the finite track is infinite to round-off. The point and the transfer receptance
/// at 0.5 m and 2 m, 10 Hz – 3 kHz, within 2 % (the criterion, resonance included: the
/// damped foundation has no sharp peak). Measured: 0.36 % at most.
#[test]
fn continuous_foundation_closed_form() {
    let mut s = Scenario::default();
    let t = &mut s.track;
    t.fastener_spacing = 0.1;
    t.fasteners_per_slab = 50;
    t.slab_length = 4.95;
    t.slab_joint = 0.05;
    t.slabs = 40;
    t.mortar_stiffness = 1e13;
    t.subgrade_stiffness = 1e13;
    let (ei, m) = (t.rail_ei, t.rail_mass);
    let (k, c) = (
        t.fastener_stiffness / t.fastener_spacing,
        t.fastener_damping / t.fastener_spacing,
    );
    let settlement = flat(&s);
    let mut sys = FeSystem::new(&s.track, &settlement, None, &s.numerics, 0);
    sys.equilibrate_loads(&[], &[])
        .expect("gravity equilibrium");
    let (x0, _) = bay_near(&sys, &s, 0.5 * s.track.length());
    let d = [0.0, 0.5, 2.0];
    let at: Vec<f64> = d.iter().map(|&d| x0 + d).collect();
    let mut worst: f64 = 0.0;
    for j in 0..=60 {
        let f = 10.0 * 300f64.powf(j as f64 / 60.0);
        let w = 2.0 * PI * f;
        let lam = (c64::new(k - w * w * m, w * c) / (4.0 * ei)).powf(0.25);
        let a0 = c64::new(1.0, 0.0) / (8.0 * ei * lam * lam * lam);
        let got = receptance(&sys, f, x0, &at);
        for (&x, g) in d.iter().zip(&got) {
            let e = (-lam * x).exp() * ((lam * x).cos() + (lam * x).sin());
            let want = a0 * e;
            let err = (g - want).norm() / want.norm();
            worst = worst.max(err);
            assert!(
                err < 0.02,
                "f = {f:.1} Hz, x = {x} m: {g} vs {want} ({err:.2e})"
            );
        }
    }
    println!("largest relative difference {worst:.2e}");
}

/// The mid-span receptance of a rail on stiff discrete supports peaks at the pinned–pinned
/// frequency (π/d)² √(EI/m) / 2π, 1312 Hz for the default rail and fastener spacing (Euler
/// rail): the rail's mode with nodes at the fasteners. Fasteners 1e9 N/m (25 times the
/// default) so that the track's own resonances lie far below; the default mesh (two elements
/// per bay); the peak found on a grid of 0.05 % steps over ±10 %. Within 2 % (the issue's
/// criterion). Measured: the peak at 1316.9 Hz, 0.35 % above (the two cubic elements' stiffening).
#[test]
fn mid_span_peaks_at_the_pinned_pinned_frequency() {
    let mut s = Scenario::default();
    s.track.fastener_stiffness = 1e9;
    let t = &s.track;
    let fpp = (PI / t.fastener_spacing).powi(2) * (t.rail_ei / t.rail_mass).sqrt() / (2.0 * PI);
    let settlement = flat(&s);
    let mut sys = FeSystem::new(&s.track, &settlement, None, &s.numerics, 0);
    sys.equilibrate_loads(&[], &[])
        .expect("gravity equilibrium");
    let (_, xs) = bay_near(&sys, &s, 0.5 * s.track.length());
    let (mut best, mut at) = (0.0, 0.0);
    for j in 0..=400 {
        let f = fpp * (0.9 + 0.2 * j as f64 / 400.0);
        let a = receptance(&sys, f, xs, &[xs])[0].norm();
        if a > best {
            (best, at) = (a, f);
        }
    }
    let err = (at - fpp).abs() / fpp;
    println!("pinned–pinned: closed form {fpp:.1} Hz, peak {at:.1} Hz ({err:.2e})");
    assert!(err < 0.02, "peak at {at} Hz, closed form {fpp} Hz");
}

/// The meshes the command uses by default are converged: on the flat default track the point
/// receptances above a fastener and at mid-span and the transfer receptance one bay along agree
/// with those of twice as many elements within 1 % (the criterion of mesh convergence) from 10 Hz to the
/// band's top, 3 kHz (100 log-spaced frequencies, and for the Timoshenko rail 0.5 % steps from
/// 2 to 6 % on either side of each pinned–pinned frequency, where its error is largest). The
/// Euler rail: 8 against 16 elements per bay, everywhere; measured 3.3e-4 of the complex
/// receptance at most. The Timoshenko rail converges more slowly (its element's shear strain is
/// constant along it, so its dynamic error falls as h²: measured, a factor 4 per halving) and
/// takes 64 elements per bay against 128, leaving out ±2 % around the rail's two pinned–pinned
/// frequencies in the band, the simply supported Timoshenko span's first frequency for the span
/// d (995.5 Hz) and for d/2 (2686 Hz, its second mode: nodes at the fasteners and at mid-span,
/// so that neither load point drives it and a sharp minimum appears in all three curves). No
/// damping acts on either mode (the rail has none, the fasteners sit at its nodes), so the top
/// of the first and the bottom of the second move with the mesh's slight shift of their
/// frequency and the relative difference there reaches 4 % and 86 % (measured on a 0.25 %
/// grid; 32 elements per bay against 64: 15 % and 100 %, and 1.5 % at 2.83 kHz outside the
/// windows, so 32 do not meet the criterion). Measured: 6.2e-3 at most outside the windows (at
/// 2740 Hz, the second window's edge), 1.9e-2 at the one frequency of the 100 inside them.
/// Inside the second window the minimum's frequency is what converges: the minimum of the
/// point receptance above the fastener on a 0.1 % grid lies at the same frequency on both
/// meshes (within one step) and within 2 % of the closed form (the criterion of the check of the
/// pinned–pinned frequency); measured 2689.1 Hz on both meshes on a 0.05 % grid, +0.10 %.
#[test]
fn the_default_meshes_are_converged() {
    for theory in [
        slabtrack::RailTheory::Euler,
        slabtrack::RailTheory::Timoshenko,
    ] {
        let mut s = Scenario::default();
        s.track.rail_theory = theory;
        let settlement = flat(&s);
        let timoshenko = theory == slabtrack::RailTheory::Timoshenko;
        let pair = if timoshenko { [64, 128] } else { [8, 16] };
        let systems: Vec<FeSystem> = pair
            .into_iter()
            .map(|e| {
                let mut n = s.numerics.clone();
                n.elements_per_bay = e;
                let mut sys = FeSystem::new(&s.track, &settlement, None, &n, 0);
                sys.equilibrate_loads(&[], &[])
                    .expect("gravity equilibrium");
                sys
            })
            .collect();
        let (xf, xs) = bay_near(&systems[0], &s, 0.5 * s.track.length());
        let next = xf + s.track.fastener_spacing;
        let d = s.track.fastener_spacing;
        // The Timoshenko rail's pinned–pinned frequencies, each left out of the 1 % criterion
        // within ±2 %.
        let fpp = [
            timoshenko_span_hz(&s.track, d),
            timoshenko_span_hz(&s.track, d / 2.0),
        ];
        let window = 0.02;
        let mut freqs: Vec<f64> = (0..100)
            .map(|j| 10.0 * 300f64.powf(j as f64 / 99.0))
            .collect();
        if timoshenko {
            for p in fpp {
                for k in 0..=8 {
                    let r = window + 0.005 * k as f64;
                    freqs.extend([p * (1.0 - r), p * (1.0 + r)]);
                }
            }
        }
        let (mut worst, mut worst_f, mut inside): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for &f in &freqs {
            let left_out = timoshenko && fpp.iter().any(|p| (f / p - 1.0).abs() < window);
            let a: Vec<Vec<c64>> = systems
                .iter()
                .map(|sys| {
                    let mut v = receptance(sys, f, xf, &[xf, next]);
                    v.extend(receptance(sys, f, xs, &[xs]));
                    v
                })
                .collect();
            for (coarse, fine) in a[0].iter().zip(&a[1]) {
                let err = (coarse - fine).norm() / fine.norm();
                if left_out {
                    inside = inside.max(err);
                    continue;
                }
                if err > worst {
                    (worst, worst_f) = (err, f);
                }
                assert!(
                    err < 0.01,
                    "{theory:?}, f = {f:.1} Hz: {coarse} vs {fine} ({err:.2e})"
                );
            }
        }
        println!(
            "{theory:?}: largest relative difference, {pair:?} elements per bay: {worst:.2e} at \
             {worst_f:.0} Hz (left out: {inside:.2e})"
        );
        if timoshenko {
            // The second pinned–pinned frequency's minimum, on a 0.1 % grid over the window.
            let grid: Vec<f64> = (0..=40)
                .map(|j| fpp[1] * (1.0 - window + 0.001 * j as f64))
                .collect();
            let minima: Vec<f64> = systems
                .iter()
                .map(|sys| {
                    let a: Vec<f64> = grid
                        .iter()
                        .map(|&f| receptance(sys, f, xf, &[xf])[0].norm())
                        .collect();
                    let j = (0..a.len())
                        .min_by(|&i, &k| a[i].total_cmp(&a[k]))
                        .expect("a grid");
                    assert!(
                        a[j] < 0.5 * a[0].min(a[a.len() - 1]),
                        "a sharp minimum: {} against {} and {}",
                        a[j],
                        a[0],
                        a[a.len() - 1]
                    );
                    grid[j]
                })
                .collect();
            println!(
                "second pinned–pinned frequency {:.1} Hz: the minimum above the fastener at \
                 {:.1} and {:.1} Hz",
                fpp[1], minima[0], minima[1]
            );
            assert!(
                (minima[0] / minima[1] - 1.0).abs() < 1.5e-3,
                "minima at {minima:?} Hz"
            );
            assert!(
                (minima[0] / fpp[1] - 1.0).abs() < 0.02,
                "minimum at {} Hz, closed form {} Hz",
                minima[0],
                fpp[1]
            );
        }
    }
}

/// The lowest frequency, Hz, of a simply supported Timoshenko span of length `d`: the lower
/// root of (m ω² − S k²)(ρI ω² − EI k² − S) = S² k² with k = π/d and S = κGA.
fn timoshenko_span_hz(t: &slabtrack::params::TrackParams, d: f64) -> f64 {
    let (ei, m, ri) = (t.rail_ei, t.rail_mass, t.rail_rotary_inertia);
    let s = t.rail_shear_coefficient * t.rail_shear_stiffness;
    let k2 = (PI / d).powi(2);
    let b = m * (ei * k2 + s) + ri * s * k2;
    let c = s * ei * k2 * k2;
    (2.0 * c / (b + (b * b - 4.0 * m * ri * c).sqrt())).sqrt() / (2.0 * PI)
}

/// The Timoshenko rail's mid-span receptance peaks at its pinned–pinned frequency: the mode
/// with nodes at the fasteners is the simply supported span's first mode repeated from bay to
/// bay (w and ψ continuous at the supports), so the closed form of a simply supported
/// Timoshenko span of one fastener spacing gives it — 996 Hz for the default rail (κ = 0.4,
/// G A = 6.13e8 N, ρI = 0.2525 kg·m), a quarter below the Euler rail's 1312 Hz. As the Euler
/// test above: fasteners 1e9 N/m, a flat track, the peak on a 0.05 % grid over ±10 %, here with
/// the command's mesh for this rail (64 elements per bay). Within 2 % (the check's criterion).
/// Measured: the peak at 995.5 Hz, the grid's point at the closed form (996.0 Hz with 32
/// elements, 998.0 Hz with 8).
#[test]
fn timoshenko_mid_span_peaks_at_the_span_frequency() {
    let mut s = Scenario::default();
    s.track.fastener_stiffness = 1e9;
    s.track.rail_theory = slabtrack::RailTheory::Timoshenko;
    s.numerics.elements_per_bay = 64;
    let fpp = timoshenko_span_hz(&s.track, s.track.fastener_spacing);
    let settlement = flat(&s);
    let mut sys = FeSystem::new(&s.track, &settlement, None, &s.numerics, 0);
    sys.equilibrate_loads(&[], &[])
        .expect("gravity equilibrium");
    let (_, xs) = bay_near(&sys, &s, 0.5 * s.track.length());
    let (mut best, mut at) = (0.0, 0.0);
    for j in 0..=400 {
        let f = fpp * (0.9 + 0.2 * j as f64 / 400.0);
        let a = receptance(&sys, f, xs, &[xs])[0].norm();
        if a > best {
            (best, at) = (a, f);
        }
    }
    let err = (at - fpp).abs() / fpp;
    println!("Timoshenko pinned–pinned: closed form {fpp:.1} Hz, peak {at:.1} Hz ({err:.2e})");
    assert!(err < 0.02, "peak at {at} Hz, closed form {fpp} Hz");
}

/// With κGA → ∞ (1e20 N) and no rotary inertia the Timoshenko rail is the Euler rail: the
/// point and transfer receptances of the default track (its settlement in the gravity
/// equilibrium's contact set) at 10 Hz – 3 kHz agree with the Euler rail's to 1e-8 relative
/// (Φ = 12 EI / (κGA l²) ≈ 3e-10 on the default mesh perturbs the matrices by that much, and
/// the Gauss-integrated mass differs from the closed form by round-off). Measured: 2.9e-11.
#[test]
fn timoshenko_rail_without_shear_is_the_euler_rail() {
    let s = Scenario::default();
    let mut st = s.clone();
    st.track.rail_theory = slabtrack::RailTheory::Timoshenko;
    st.track.rail_shear_stiffness = 1e20;
    st.track.rail_shear_coefficient = 1.0;
    st.track.rail_rotary_inertia = 0.0;
    let systems: Vec<FeSystem> = [&s, &st]
        .into_iter()
        .map(|sc| {
            let mut sys = FeSystem::new(&sc.track, &sc.settlement, None, &sc.numerics, 1);
            let xm = sc.settlement.start + 0.5 * sc.settlement.wavelength;
            sys.equilibrate_loads(&[xm], &[0.0])
                .expect("gravity equilibrium");
            sys
        })
        .collect();
    let xm = s.settlement.start + 0.5 * s.settlement.wavelength;
    let at = [xm, xm + 0.2, xm + 1.3];
    let mut worst: f64 = 0.0;
    for j in 0..40 {
        let f = 10.0 * 300f64.powf(j as f64 / 39.0);
        let e = receptance(&systems[0], f, xm, &at);
        let t = receptance(&systems[1], f, xm, &at);
        for (a, b) in e.iter().zip(&t) {
            let err = (a - b).norm() / a.norm();
            worst = worst.max(err);
            assert!(err < 1e-8, "f = {f:.1} Hz: {a} vs {b} ({err:.1e})");
        }
    }
    println!("largest relative difference, Timoshenko without shear against Euler: {worst:.1e}");
}

/// The zero-frequency receptance under a wheel is what the force-coupled SlabTrack reports as
/// its compliance ∂rail_z/∂F (`TrackSim::compliance` in its static start state, the wheel
/// unloaded as the receptance's track): the rail's
/// static compliance there plus the element interior's under the wheel's own load (the
/// receptance at a point between nodes is the nodes' interpolation; the wheel's rail_z also
/// holds c F). The flat default track (its zone bearing everywhere, so both hold one contact
/// set), a point between nodes, the Euler and the Timoshenko rail. Two direct solves of the
/// same matrices in different orders: 1e-9 relative, as at the nodes above. Measured: 5.9e-13
/// (Euler) and 1.5e-13 (Timoshenko).
#[test]
fn zero_frequency_is_the_force_coupled_compliance() {
    for theory in [
        slabtrack::RailTheory::Euler,
        slabtrack::RailTheory::Timoshenko,
    ] {
        let mut s = Scenario::default();
        s.track.rail_theory = theory;
        s.settlement = flat(&s);
        let x = 60.3;
        let mut sim = slabtrack::TrackSim::new_forces(&s, 1).expect("a valid scenario");
        let mut z_eq = [0.0];
        sim.equilibrate_loads(&[x], &[0.0], &mut z_eq)
            .expect("the static start");
        let mut c = [0.0];
        sim.compliance(&[x], &mut c).expect("the compliance");
        let mut sys = FeSystem::new(&s.track, &s.settlement, None, &s.numerics, 1);
        sys.equilibrate_loads(&[x], &[0.0])
            .expect("gravity equilibrium");
        let a = receptance(&sys, 0.0, x, &[x])[0];
        let total = a.re + sys.interior_compliance(x);
        let err = (total - c[0]).abs() / c[0];
        println!(
            "{theory:?}: SlabTrack {:.6e} m/N, receptance {:.6e} + interior {:.3e} ({err:.1e})",
            c[0],
            a.re,
            sys.interior_compliance(x)
        );
        assert!(err < 1e-9, "{theory:?}: {total} vs {}", c[0]);
    }
}

/// The time-domain solver reaches the receptance's steady state: the flat default track (its
/// zone bearing everywhere, the gravity equilibrium's contact set, the time solver's default
/// mesh of two elements per bay in both) under a force F sin ωt on the rail above the fastener
/// nearest the middle (`FeSystem::step_loads`, one wheel standing there; F = 10 kN, far below
/// the gravity preload that holds the zone's contact set, so the track stays linear). The
/// rail's deflection there less its static value is fitted by least squares with
/// a sin ωt + b cos ωt + c over windows of ten periods until two windows in a row agree within
/// 1e-5 (the transient's free modes decayed; the test fails if they have not within 4 s), and
/// (a + i b)/F is compared with α(f) at 50, 200 and 800 Hz. Newmark's average acceleration
/// rule, the solver's, with the force sampled at the step's end is the bilinear map of the
/// continuous system: its steady state at ω is the continuous one at (2/Δt) tan(ωΔt/2), a
/// relative frequency error of (ωΔt)²/12 = 8.2e-5 at the 200 steps per period used here, which
/// moves α by that times the curve's logarithmic slope, of order one away from the resonances'
/// tops. Within 1 % in magnitude (the criterion of the check) and 1 % of |α| for the complex
/// difference. Measured: 6.5e-5, 6.5e-5 and 9.8e-5 in magnitude (complex 7.8e-5, 1.2e-4,
/// 1.2e-4), steady after 0.80, 0.30 and 0.21 s.
#[test]
fn time_steps_reach_the_harmonic_steady_state() {
    let s = Scenario::default();
    let settlement = flat(&s);
    let force = 1e4;
    let steps_per_period = 200;
    for f in [50.0, 200.0, 800.0] {
        let mut sys = FeSystem::new(&s.track, &settlement, None, &s.numerics, 1);
        let (x, _) = bay_near(&sys, &s, 0.5 * s.track.length());
        sys.equilibrate_loads(&[x], &[0.0])
            .expect("gravity equilibrium");
        let alpha = receptance(&sys, f, x, &[x])[0];
        let u0 = sys.rail_displacement(x);
        let omega = 2.0 * PI * f;
        let dt = 1.0 / (f * steps_per_period as f64);
        let window = 10 * steps_per_period;
        let (mut t, mut y) = (vec![0.0; window], vec![0.0; window]);
        let limit = (4.0 / (window as f64 * dt)).ceil() as usize;
        let mut last: Option<(f64, f64)> = None;
        let mut step = 0usize;
        let mut got = None;
        for w in 0..limit {
            for j in 0..window {
                step += 1;
                let time = step as f64 * dt;
                sys.step_loads(dt, &[x], &[force * (omega * time).sin()])
                    .expect("a linear step");
                t[j] = time;
                y[j] = sys.rail_displacement(x) - u0;
            }
            let (a, b) = fit_harmonic(omega, &t, &y);
            if let Some((a0, b0)) = last {
                let change = ((a - a0).powi(2) + (b - b0).powi(2)).sqrt() / a.hypot(b);
                if change < 1e-5 {
                    got = Some((w, c64::new(a, b) / force));
                    break;
                }
            }
            last = Some((a, b));
        }
        let (w, g) = got.expect("the transient decays within 4 s");
        let mag = (g.norm() - alpha.norm()).abs() / alpha.norm();
        let cplx = (g - alpha).norm() / alpha.norm();
        println!(
            "{f} Hz: receptance {alpha:.6e}, time steps {g:.6e} after {:.3} s; \
             magnitude {mag:.1e}, complex {cplx:.1e}",
            (w + 1) as f64 * window as f64 * dt
        );
        assert!(mag < 0.01 && cplx < 0.01, "{f} Hz: {g} vs {alpha}");
    }
}

/// The finite track's ends reflect the rail's waves, and the curves converge with its length:
/// the flat default track (the command's Euler mesh, 8 elements per bay) of 12, 24 (the
/// default), 48 and 96 slabs, the point receptance above the fastener nearest a third of a
/// slab past the track's middle (the same fastener of its slab in each, 1.54 m from the slab's
/// start) and at the mid-span beside it, 100 log-spaced frequencies over 10 Hz – 3 kHz, each
/// against the 96 slabs' outside ±5 % of the pinned–pinned frequency (π/d)²√(EI/m)/2π, where the
/// undamped mode with nodes at the fasteners makes the peak's height grow with the track (on a
/// 0.05 % grid over ±10 %: 3.8e-9, 7.5e-9, 1.5e-8 and 2.8e-8 m/N at mid-span for 12 to 96
/// slabs, in proportion to the length; its frequency 1312.3 Hz from 24 slabs on, 1313.0 Hz on
/// 12). Within 1 % (the check's criterion) for 24 slabs and more. Measured: 1.6e-5 (fastener)
/// and 2.3e-5 (mid-span) for 48 slabs, 1.3e-3 and 1.8e-3 for 24, both largest where the rail
/// rides on its pads (134–150 Hz); 12 slabs miss by 1.6e-2.
#[test]
fn the_receptance_converges_with_track_length() {
    let base = Scenario::default();
    let t = &base.track;
    let fpp = (PI / t.fastener_spacing).powi(2) * (t.rail_ei / t.rail_mass).sqrt() / (2.0 * PI);
    let pitch = t.slab_length + t.slab_joint;
    let freqs: Vec<f64> = (0..100)
        .map(|j| 10.0 * 300f64.powf(j as f64 / 99.0))
        .collect();
    let peak_grid: Vec<f64> = (0..=400)
        .map(|j| fpp * (0.9 + 0.2 * j as f64 / 400.0))
        .collect();
    let curves: Vec<(usize, Vec<[c64; 2]>)> = [96, 48, 24, 12]
        .into_iter()
        .map(|slabs| {
            let mut s = base.clone();
            s.track.slabs = slabs;
            s.numerics.elements_per_bay = 8;
            let settlement = flat(&s);
            let mut sys = FeSystem::new(&s.track, &settlement, None, &s.numerics, 0);
            sys.equilibrate_loads(&[], &[])
                .expect("gravity equilibrium");
            let (xf, xs) = bay_near(&sys, &s, 0.5 * s.track.length() + pitch / 3.0);
            let curve = freqs
                .iter()
                .map(|&f| {
                    [
                        receptance(&sys, f, xf, &[xf])[0],
                        receptance(&sys, f, xs, &[xs])[0],
                    ]
                })
                .collect();
            let (mut best, mut at) = (0.0, 0.0);
            for &f in &peak_grid {
                let a = receptance(&sys, f, xs, &[xs])[0].norm();
                if a > best {
                    (best, at) = (a, f);
                }
            }
            println!(
                "{slabs} slabs ({:.1} m), fastener at {:.3} m of its slab: pinned–pinned peak at \
                 {at:.1} Hz, {best:.3e} m/N at mid-span",
                s.track.length(),
                xf - pitch * (xf / pitch).floor()
            );
            (slabs, curve)
        })
        .collect();
    let reference = &curves[0].1;
    for (slabs, curve) in &curves[1..] {
        let (mut worst, mut inside): ([f64; 2], f64) = ([0.0; 2], 0.0);
        let mut worst_f = [0.0; 2];
        for ((&f, a), r) in freqs.iter().zip(curve).zip(reference) {
            for p in 0..2 {
                let err = (a[p] - r[p]).norm() / r[p].norm();
                if (f / fpp - 1.0).abs() < 0.05 {
                    inside = inside.max(err);
                } else if err > worst[p] {
                    (worst[p], worst_f[p]) = (err, f);
                }
            }
        }
        println!(
            "{slabs} slabs against 96: fastener {:.2e} (at {:.0} Hz), mid-span {:.2e} (at {:.0} \
             Hz); within ±5 % of the pinned–pinned frequency {inside:.2e}",
            worst[0], worst_f[0], worst[1], worst_f[1]
        );
        if *slabs >= 24 {
            assert!(
                worst[0] < 0.01 && worst[1] < 0.01,
                "{slabs} slabs: {worst:?} at {worst_f:?} Hz"
            );
        }
    }
}

/// The Timoshenko rail's mid-span receptance has a small peak near 442 Hz (the command's
/// `peaks at` list on the default case and the flat track) that the Euler rail's lacks. It is
/// the slab bending on the CA mortar: on the flat track (16 elements per bay, converged to
/// 1e-3 below 1 kHz) the peak, located on a 1 Hz grid, does not move with the pads or the
/// subgrade stiffened by half (a rail-on-pads or a track-on-subgrade resonance would move by
/// up to √1.5 − 1 = 22 %; bound 0.5 %, two grid steps), and it moves up with the mortar
/// stiffened by half and down with the slab made heavier by a fifth (bounds: at least 1.5 %
/// each way, against √1.5 − 1 and 1 − 1/√1.2 = 22 and 8.7 % for a slab mode on the mortar
/// alone, less where the rail and the base take part). The free–free slab's fifth bending mode
/// on the mortar with the base held, √((k_m + E_s I_s β⁴)/m_s), β = 17.279/L_s, is at 453 Hz.
/// Measured: 444 Hz; 444 with the pads, 445 with the subgrade, 457 (+2.9 %) with the mortar,
/// 411 Hz (−7.4 %) with the heavier slab.
#[test]
fn the_timoshenko_peak_near_442_hz_is_the_slab_on_the_mortar() {
    let peak = |vary: &dyn Fn(&mut Scenario)| -> f64 {
        let mut s = Scenario::default();
        s.track.rail_theory = slabtrack::RailTheory::Timoshenko;
        s.numerics.elements_per_bay = 16;
        vary(&mut s);
        let settlement = flat(&s);
        let mut sys = FeSystem::new(&s.track, &settlement, None, &s.numerics, 0);
        sys.equilibrate_loads(&[], &[])
            .expect("gravity equilibrium");
        let (_, xs) = bay_near(&sys, &s, 0.5 * s.track.length());
        let grid: Vec<f64> = (0..=160).map(|j| 380.0 + j as f64).collect();
        let a: Vec<f64> = grid
            .iter()
            .map(|&f| receptance(&sys, f, xs, &[xs])[0].norm())
            .collect();
        let maxima: Vec<f64> = (1..a.len() - 1)
            .filter(|&j| a[j] > a[j - 1] && a[j] > a[j + 1])
            .map(|j| grid[j])
            .collect();
        assert_eq!(maxima.len(), 1, "one peak in 380–540 Hz: {maxima:?}");
        maxima[0]
    };
    let base = peak(&|_| {});
    let pads = peak(&|s| s.track.fastener_stiffness *= 1.5);
    let subgrade = peak(&|s| s.track.subgrade_stiffness *= 1.5);
    let mortar = peak(&|s| s.track.mortar_stiffness *= 1.5);
    let heavy = peak(&|s| s.track.slab_density *= 1.2);
    let t = Scenario::default().track;
    let (ms, eis) = (
        t.slab_density * t.slab_width * t.slab_thickness,
        t.slab_e * t.slab_width * t.slab_thickness.powi(3) / 12.0,
    );
    let beta = 17.279 / t.slab_length;
    let closed = ((t.mortar_stiffness + eis * beta.powi(4)) / ms).sqrt() / (2.0 * PI);
    println!(
        "peak at {base} Hz; pads × 1.5: {pads}, subgrade × 1.5: {subgrade}, mortar × 1.5: \
         {mortar}, slab density × 1.2: {heavy} Hz; the slab's fifth mode on the mortar \
         {closed:.1} Hz"
    );
    assert!((pads / base - 1.0).abs() < 5e-3, "pads: {pads} vs {base}");
    assert!(
        (subgrade / base - 1.0).abs() < 5e-3,
        "subgrade: {subgrade} vs {base}"
    );
    assert!(mortar / base - 1.0 > 0.015, "mortar: {mortar} vs {base}");
    assert!(1.0 - heavy / base > 0.015, "slab mass: {heavy} vs {base}");
}
