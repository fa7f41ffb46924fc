//! The two-rail track's receptance (`TwoRailTrack::harmonic`): its symmetric part against the
//! one-rail track, reciprocity between the rails, the zero-frequency limit against the static
//! solve, the time stepper's steady state, and the antisymmetric chain's first resonance.

use std::f64::consts::PI;

use faer::c64;
use slabtrack::fe::rails::{LEFT, RIGHT};
use slabtrack::fe::{FeSystem, TwoRailTrack};
use slabtrack::params::{Scenario, Settlement};
use slabtrack::state::Beam;

#[path = "support/receptance.rs"]
mod support;
use support::{fit_harmonic, flat};

/// The default scenario on two rails.
fn two_rails() -> Scenario {
    let mut s = Scenario::default();
    s.track.rails = 2;
    s
}

/// The fastener nearest `x` whose next fastener is on the same slab, and the middle of the
/// bay between them (a mesh node with an even number of elements per bay), m.
fn bay_near(sys: &FeSystem, s: &Scenario, x: f64) -> (f64, f64) {
    let fx: Vec<f64> = sys.mesh.fastener_x();
    let per = s.track.fasteners_per_slab;
    let k = (0..fx.len() - 1)
        .filter(|k| (k + 1) % per != 0)
        .min_by(|&a, &b| (fx[a] - x).abs().total_cmp(&(fx[b] - x).abs()))
        .expect("a slab has two fasteners");
    (fx[k], 0.5 * (fx[k] + fx[k + 1]))
}

/// The two-rail track on `settlement` without wheels, in its gravity equilibrium.
fn track(s: &Scenario, settlement: &Settlement) -> TwoRailTrack {
    let mut t = TwoRailTrack::new(&s.track, settlement, &s.numerics, &[]).expect("two rails");
    t.equilibrate_loads(&[], &[]).expect("gravity equilibrium");
    t
}

/// Both rails' receptances at `at` under a unit force on `rail` at `load`, m/N, at `f` Hz.
fn two_rail_receptance(
    t: &TwoRailTrack,
    f: f64,
    rail: usize,
    load: f64,
    at: &[f64],
) -> Vec<[c64; 2]> {
    let mut h = t.harmonic().expect("the chains are independent");
    let sys = t.symmetric();
    let points: Vec<_> = at.iter().map(|&x| sys.point(x)).collect();
    let mut out = vec![[c64::new(0.0, 0.0); 2]; at.len()];
    h.rail_response(2.0 * PI * f, rail, &sys.point(load), &points, &mut out)
        .expect("a damped track is regular");
    out
}

/// The largest of |a − b| / |b| over the pairs.
fn worst(a: &[c64], b: &[c64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| (a - b).norm() / b.norm())
        .fold(0.0, f64::max)
}

/// 40 frequencies log-spaced over 10 Hz – 3 kHz, and zero.
fn band() -> Vec<f64> {
    std::iter::once(0.0)
        .chain((0..40).map(|j| 10.0 * 300f64.powf(j as f64 / 39.0)))
        .collect()
}

/// The symmetric chain is the one-rail track: equal unit forces on both rails leave the
/// antisymmetric chain at rest, so the mean of the two rails' responses, (α_LL + α_LR + α_RL +
/// α_RR)/2, is the one-rail track's receptance. On the flat default track and on the settled
/// default case (its zone in the gravity equilibrium's contact set, which the two-rail track's
/// own iteration finds: the same set as the one-rail track's is asserted), the command's mesh
/// (8 elements per bay), point and transfer receptances (above a fastener, at the mid-span
/// beside it, 1 and 4 bays along) at zero and at 40 frequencies over 10 Hz – 3 kHz. The same
/// matrices solved the same way, the halves and the sums adding round-off only: within 1e-12
/// relative. Measured: 2.2e-16 (flat) and 2.4e-15 (settled).
#[test]
fn equal_forces_on_both_rails_give_the_one_rail_receptance() {
    for settled in [false, true] {
        let mut s = two_rails();
        s.numerics.elements_per_bay = 8;
        let settlement = if settled {
            s.settlement.clone()
        } else {
            flat(&s)
        };
        let t = track(&s, &settlement);
        let mut one = s.clone();
        one.track.rails = 1;
        let mut sys = FeSystem::new(&one.track, &settlement, None, &one.numerics, 0);
        sys.equilibrate_loads(&[], &[])
            .expect("gravity equilibrium");
        assert_eq!(
            sys.state.zone_active,
            t.symmetric().state.zone_active,
            "the same contact set"
        );
        let aim = if settled {
            let z = settlement.intervals();
            0.5 * (z[0].0 + z[0].1)
        } else {
            0.5 * s.track.length()
        };
        let (x_f, x_m) = bay_near(&sys, &s, aim);
        let d = s.track.fastener_spacing;
        let at = [x_f, x_m, x_f + d, x_f + 4.0 * d];
        let points: Vec<_> = at.iter().map(|&x| sys.point(x)).collect();
        let mut h1 = sys.harmonic();
        let mut err = 0.0f64;
        for f in band() {
            for load in [x_f, x_m] {
                let mut want = vec![c64::new(0.0, 0.0); at.len()];
                h1.rail_response(2.0 * PI * f, &sys.point(load), &points, &mut want)
                    .expect("regular");
                let l = two_rail_receptance(&t, f, LEFT, load, &at);
                let r = two_rail_receptance(&t, f, RIGHT, load, &at);
                let mean: Vec<c64> = (0..at.len())
                    .map(|k| 0.5 * (l[k][LEFT] + r[k][LEFT] + l[k][RIGHT] + r[k][RIGHT]))
                    .collect();
                err = err.max(worst(&mean, &want));
            }
        }
        println!("settled {settled}: mean of both rails against one rail {err:.2e}");
        assert!(err < 1e-12, "settled {settled}: {err:.2e}");
    }
}

/// Reciprocity: the receptance from the left rail at x₁ to the right rail at x₂ equals the one
/// from the right rail at x₂ to the left rail at x₁ (the system is symmetric), and likewise
/// along one rail, the two solves having different right-hand sides and so different
/// round-off. The settled default case (its zone over the gap), a fastener and the mid-span
/// beside it, 4 bays between the second pair, zero and 40 frequencies over 10 Hz – 3 kHz.
/// Within 1e-9 relative (round-off times the conditioning of K + iωC − ω²M, whose entries span
/// the mortar's 1e9 N/m² to the rail's slope terms). Measured: 1.2e-11 at most.
#[test]
fn cross_receptances_are_reciprocal() {
    let s = two_rails();
    let t = track(&s, &s.settlement);
    let z = s.settlement.intervals();
    let (x_f, x_m) = bay_near(t.symmetric(), &s, 0.5 * (z[0].0 + z[0].1));
    let x_4 = x_f + 4.0 * s.track.fastener_spacing;
    let mut err = 0.0f64;
    for f in band() {
        for (x1, x2) in [(x_f, x_m), (x_m, x_4)] {
            let from_left = two_rail_receptance(&t, f, LEFT, x1, &[x2]);
            let from_right = two_rail_receptance(&t, f, RIGHT, x2, &[x1]);
            let lr = from_left[0][RIGHT];
            let rl = from_right[0][LEFT];
            err = err.max((lr - rl).norm() / lr.norm());
            let ll = from_left[0][LEFT];
            let back = two_rail_receptance(&t, f, LEFT, x2, &[x1])[0][LEFT];
            err = err.max((ll - back).norm() / ll.norm());
        }
    }
    println!("reciprocity {err:.2e}");
    assert!(err < 1e-9, "{err:.2e}");
}

/// At zero frequency the two-rail receptance is the static compliance. On the flat default
/// track (a linear problem: the zone bilateral) the static solve under a load P = 10 kN on the
/// left rail at x, less the solve without it, over P, is the left rail's point and the right
/// rail's cross compliance there; on the settled default case (the partial pattern, where a
/// load changes the contact set) `TwoRailTrack::load_compliance` with a wheel on each rail at x
/// (its static problem's factor and the zone's springs of the contact set). At a fastener and
/// at the mid-span beside it (mesh nodes, where the compliance has no element-interior part).
/// Direct solves of the same matrices by different eliminations, and the difference of two
/// static solves whose gravity part is of the load's order: within 1e-9 relative. Measured:
/// 2.3e-11 (the difference of solves), 6.4e-12 (`load_compliance`).
#[test]
fn zero_frequency_is_the_static_compliance() {
    let s = two_rails();
    // The flat track: the static solve under a load on one rail.
    let settlement = flat(&s);
    let t = track(&s, &settlement);
    let (x_f, x_m) = bay_near(t.symmetric(), &s, 0.5 * s.track.length());
    let mut err_solve = 0.0f64;
    for x in [x_f, x_m] {
        let alpha = two_rail_receptance(&t, 0.0, LEFT, x, &[x])[0];
        let p = 1e4;
        let mut w = TwoRailTrack::new(&s.track, &settlement, &s.numerics, &[LEFT]).expect("two");
        w.equilibrate_loads(&[x], &[0.0]).expect("unloaded");
        let (l0, r0) = (
            w.deflection(Beam::Rail, LEFT, x),
            w.deflection(Beam::Rail, RIGHT, x),
        );
        w.equilibrate_loads(&[x], &[p]).expect("loaded");
        let (l1, r1) = (
            w.deflection(Beam::Rail, LEFT, x),
            w.deflection(Beam::Rail, RIGHT, x),
        );
        let (cl, cr) = ((l1 - l0) / p, (r1 - r0) / p);
        println!("flat x = {x}: α {alpha:?}, static {cl:.6e} {cr:.6e}");
        err_solve = err_solve
            .max((alpha[LEFT] - cl).norm() / cl.abs())
            .max((alpha[RIGHT] - cr).norm() / cr.abs());
    }
    // The settled track: the static problem's compliance with a wheel on each rail.
    let t = track(&s, &s.settlement);
    let z = s.settlement.intervals();
    let (x_f, x_m) = bay_near(t.symmetric(), &s, 0.5 * (z[0].0 + z[0].1));
    let mut err_compliance = 0.0f64;
    for x in [x_f, x_m] {
        let alpha = two_rail_receptance(&t, 0.0, LEFT, x, &[x])[0];
        let mut w =
            TwoRailTrack::new(&s.track, &s.settlement, &s.numerics, &[LEFT, RIGHT]).expect("two");
        w.equilibrate_loads(&[x, x], &[0.0, 0.0]).expect("unloaded");
        let mut c = [0.0; 4];
        w.load_compliance(None, &[x, x], &mut c)
            .expect("compliance");
        // c[i n + j] = ∂w_i/∂P_j: the left wheel's own and the right wheel's under the left.
        let (cl, cr) = (c[0], c[2]);
        println!("settled x = {x}: α {alpha:?}, compliance {cl:.6e} {cr:.6e}");
        err_compliance = err_compliance
            .max((alpha[LEFT] - cl).norm() / cl.abs())
            .max((alpha[RIGHT] - cr).norm() / cr.abs());
    }
    println!("static solve {err_solve:.2e}, load_compliance {err_compliance:.2e}");
    assert!(err_solve < 1e-9 && err_compliance < 1e-9);
}

/// The time stepper on two rails reaches the receptance's steady state: the flat default track
/// (the time solver's mesh of two elements per bay in both) with one wheel standing on the left
/// rail above the fastener nearest the middle, its given load F sin ωt (`TwoRailTrack::step_loads`,
/// F = 10 kN, the zone bilateral so the track is linear). Both rails' deflections there less
/// their static values are fitted with a sin ωt + b cos ωt + c over windows of ten periods
/// until two windows in a row agree within 1e-5 (the test fails if not within 4 s), and
/// (a + i b)/F is compared with α_LL and α_RL at 50 and 200 Hz. Newmark's average acceleration
/// rule at 200 steps per period shifts the frequency by (ωΔt)²/12 = 8.2e-5, which moves α by
/// that times the curve's logarithmic slope. Within 1 % in magnitude (the criterion of the
/// check) and 1 % of |α| for the complex difference, on each rail. Measured: in magnitude
/// 4.7e-5 (left) and 3.7e-4 (right, the cross receptance 17 times smaller) at 50 Hz, 6.2e-5 and
/// 8.5e-5 at 200 Hz; complex 3.9e-4 at most; steady after 0.80 and 0.40 s.
#[test]
fn time_steps_on_two_rails_reach_the_harmonic_steady_state() {
    let s = two_rails();
    let settlement = flat(&s);
    let force = 1e4;
    let steps_per_period = 200;
    for f in [50.0, 200.0] {
        let t0 = track(&s, &settlement);
        let (x, _) = bay_near(t0.symmetric(), &s, 0.5 * s.track.length());
        let alpha = two_rail_receptance(&t0, f, LEFT, x, &[x])[0];
        let mut t =
            TwoRailTrack::new(&s.track, &settlement, &s.numerics, &[LEFT]).expect("two rails");
        t.equilibrate_loads(&[x], &[0.0])
            .expect("gravity equilibrium");
        let u0 = [LEFT, RIGHT].map(|r| t.rail_displacement(r, x));
        let omega = 2.0 * PI * f;
        let dt = 1.0 / (f * steps_per_period as f64);
        let window = 10 * steps_per_period;
        let mut time_of = vec![0.0; window];
        let mut y = [vec![0.0; window], vec![0.0; window]];
        let limit = (4.0 / (window as f64 * dt)).ceil() as usize;
        let mut last: Option<[(f64, f64); 2]> = None;
        let mut step = 0usize;
        let mut got = None;
        for w in 0..limit {
            for j in 0..window {
                step += 1;
                let time = step as f64 * dt;
                t.step_loads(dt, &[x], &[force * (omega * time).sin()])
                    .expect("a linear step");
                time_of[j] = time;
                for r in [LEFT, RIGHT] {
                    y[r][j] = t.rail_displacement(r, x) - u0[r];
                }
            }
            let ab = [LEFT, RIGHT].map(|r| fit_harmonic(omega, &time_of, &y[r]));
            if let Some(prev) = last {
                let change = (0..2)
                    .map(|r| {
                        ((ab[r].0 - prev[r].0).powi(2) + (ab[r].1 - prev[r].1).powi(2)).sqrt()
                            / ab[r].0.hypot(ab[r].1)
                    })
                    .fold(0.0, f64::max);
                if change < 1e-5 {
                    got = Some((w, ab.map(|(a, b)| c64::new(a, b) / force)));
                    break;
                }
            }
            last = Some(ab);
        }
        let (w, g) = got.expect("the transient decays within 4 s");
        for r in [LEFT, RIGHT] {
            let mag = (g[r].norm() - alpha[r].norm()).abs() / alpha[r].norm();
            let cplx = (g[r] - alpha[r]).norm() / alpha[r].norm();
            println!(
                "{f} Hz, rail {r}: receptance {:.6e}, time steps {:.6e} after {:.3} s; \
                 magnitude {mag:.1e}, complex {cplx:.1e}",
                alpha[r],
                g[r],
                (w + 1) as f64 * window as f64 * dt
            );
            assert!(
                mag < 0.01 && cplx < 0.01,
                "{f} Hz rail {r}: {} vs {}",
                g[r],
                alpha[r]
            );
        }
    }
}

/// The lowest natural frequency, Hz, of rail (mass m_r per metre), slab (m_s) and base (m_h)
/// in series on the springs k_f (rail–slab), k_m (slab–base) and k_g (base–ground) per metre:
/// the smallest root of det(K − ω² M) = 0, bisected on ω².
fn lowest_of_three(m: [f64; 3], k: [f64; 3]) -> f64 {
    let [mr, ms, mh] = m;
    let [kf, km, kg] = k;
    let det = |l: f64| {
        let (a, b, c) = (kf - l * mr, kf + km - l * ms, km + kg - l * mh);
        a * (b * c - km * km) - kf * kf * c
    };
    // det(0) = kf km kg > 0, and the rigid motion's Rayleigh quotient kg / (mr + ms + mh)
    // bounds the lowest root from above; below the second root det is negative there.
    let (mut lo, mut hi) = (0.0, kg / (mr + ms + mh));
    assert!(det(hi) < 0.0, "one root in the bracket");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if det(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).sqrt() / (2.0 * PI)
}

/// The antisymmetric chain's first resonance is the track rolling on the subgrade: the k = 0
/// (uniform along the track) mode of the rails (m_r per rail) on their pads (k_f/d) against the
/// slab's roll inertia (I_ps/(2a²) per rail, a half the rail spacing), the slab on the mortar's
/// roll stiffness (k_m b_s²/(12a²), b_s the slab's full width) and the base (I_ph/(2a²)) on the
/// subgrade's (k_g b_h²/(12a²)): for the default track 66.9 Hz, against 62.7 Hz for the same
/// three masses' bounce in the symmetric chain (the one-rail track). A unit force on one rail
/// drives the antisymmetric chain's point receptance A = α_LL − α_RL, which on a long track
/// peaks at the mode's frequency (the cut-on of the waves whose receptance grows as the
/// damping falls). The flat default track with its fasteners', mortar's and subgrade's damping
/// scaled by 0.01 (damping shifts a peak by its ratio squared; the finite track's lowest
/// standing wave lies above the cut-on by its torsion G J (π/L)², 1e-5 of it), the first local
/// maximum of |A| above a fastener on a 0.1 % grid over 55 – 80 Hz, and likewise the symmetric
/// chain's |α_LL + α_RL| against its own three-mass frequency. Within 1 % (the smeared pads
/// against the discrete fasteners, the rail's bending waves at 67 Hz about 20 bays long).
/// Measured: 66.97 Hz against 66.89 Hz (+0.12 %), 62.82 Hz against 62.69 Hz (+0.21 %).
#[test]
fn the_antisymmetric_chain_first_rolls_on_the_subgrade() {
    let mut s = two_rails();
    for c in [
        &mut s.track.fastener_damping,
        &mut s.track.mortar_damping,
        &mut s.track.subgrade_damping,
    ] {
        *c *= 0.01;
    }
    let p = &s.track;
    let a = 0.5 * p.rail_spacing;
    let kf = p.fastener_stiffness / p.fastener_spacing;
    let roll = |width: f64| (2.0 * width).powi(2) / (12.0 * a * a);
    let f_anti = lowest_of_three(
        [
            p.rail_mass,
            p.slab_polar_mass() / (2.0 * a * a),
            p.base_polar_mass() / (2.0 * a * a),
        ],
        [
            kf,
            p.mortar_stiffness * roll(p.slab_width),
            p.subgrade_stiffness * roll(p.base_width),
        ],
    );
    let f_sym = lowest_of_three(
        [p.rail_mass, p.slab_mass(), p.base_mass()],
        [kf, p.mortar_stiffness, p.subgrade_stiffness],
    );
    let t = track(&s, &flat(&s));
    let (x_f, _) = bay_near(t.symmetric(), &s, 0.5 * s.track.length());
    let freqs: Vec<f64> = (0..)
        .map(|j| 55.0 * 1.001f64.powi(j))
        .take_while(|&f| f <= 80.0)
        .collect();
    let (mut anti, mut sym) = (Vec::new(), Vec::new());
    for &f in &freqs {
        let r = two_rail_receptance(&t, f, LEFT, x_f, &[x_f])[0];
        anti.push((r[LEFT] - r[RIGHT]).norm());
        sym.push((r[LEFT] + r[RIGHT]).norm());
    }
    let first_peak = |v: &[f64]| {
        (1..v.len() - 1)
            .find(|&j| v[j] > v[j - 1] && v[j] >= v[j + 1])
            .map(|j| freqs[j])
            .expect("a peak in the band")
    };
    let (pa, ps) = (first_peak(&anti), first_peak(&sym));
    let (ea, es) = ((pa - f_anti) / f_anti, (ps - f_sym) / f_sym);
    println!(
        "antisymmetric: peak {pa:.2} Hz, three masses {f_anti:.2} Hz ({ea:+.2e}); \
         symmetric: peak {ps:.2} Hz, three masses {f_sym:.2} Hz ({es:+.2e})"
    );
    assert!(ea.abs() < 0.01 && es.abs() < 0.01, "{ea:.2e} {es:.2e}");
}

/// Where one edge of the zone lifts while the other bears, the zone couples the chains and the
/// two-rail receptance is refused, naming the place and the condition: the default case with a
/// settlement twice as deep under the left edge as in the middle and none under the right
/// (`settlement.cross_ratio` = 1), in its gravity equilibrium.
#[test]
fn a_zone_bearing_on_one_edge_is_refused() {
    let mut s = two_rails();
    s.settlement.cross_ratio = 1.0;
    let t = track(&s, &s.settlement);
    let n = t.points_across();
    let partial = (0..t.symmetric().zone.x.len())
        .any(|j| (0..n).any(|i| t.zone_bears(j, i)) && !(0..n).all(|i| t.zone_bears(j, i)));
    assert!(partial, "one edge lifts somewhere");
    let e = t.harmonic().err().expect("refused");
    let text = e.to_string();
    println!("{text}");
    assert!(e.bearing > 0 && e.bearing < e.across, "{e:?}");
    assert!(text.contains("settlement.cross_ratio = 0"), "{text}");
}
