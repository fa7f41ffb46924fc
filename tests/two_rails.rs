//! The two-rail finite-element track (`slabtrack::fe::TwoRailTrack`) against the one-rail track
//! and against the closed form of a torsion beam on an elastic rotational foundation.

#[path = "support/torsion.rs"]
mod torsion;

use slabtrack::Pattern;
use slabtrack::fe::rails::{LEFT, RIGHT};
use slabtrack::fe::{FeSystem, TwoRailTrack};
use slabtrack::params::Scenario;
use slabtrack::state::Beam;
use torsion::{roll_stiffness, torsion_beam};

/// The one-rail track and the two-rail track with a wheel on each rail at every one-rail
/// wheel's position (wheel 2k left, 2k + 1 right).
fn pair(s: &Scenario, nw: usize) -> (FeSystem, TwoRailTrack) {
    let numerics = s.numerics.resolved(&s.track);
    let one = FeSystem::new(&s.track, &s.settlement, None, &numerics, nw);
    let rails: Vec<usize> = (0..2 * nw).map(|k| k % 2).collect();
    let mut track = s.track.clone();
    track.rails = 2;
    let two = TwoRailTrack::new(&track, &s.settlement, &numerics, &rails).unwrap();
    (one, two)
}

fn doubled(v: &[f64]) -> Vec<f64> {
    v.iter().flat_map(|&a| [a, a]).collect()
}

/// The largest difference between the one-rail track's fields and each of the two-rail track's
/// rails (rail, slab and base under the rail, every 0.25 m; the running surface under each
/// wheel), relative to the largest one-rail value; and the largest roll angle, rad.
fn worst(one: &FeSystem, two: &TwoRailTrack, x: &[f64]) -> (f64, f64) {
    let mut scale = 0.0f64;
    let mut diff = 0.0f64;
    let mut roll = 0.0f64;
    let n = (one.length() / 0.25) as usize;
    for i in 0..=n {
        let xi = i as f64 * 0.25;
        for beam in [Beam::Rail, Beam::Slab, Beam::Base] {
            let u = one.beam_value(xi, beam, &one.state.q);
            scale = scale.max(u.abs());
            for rail in [LEFT, RIGHT] {
                diff = diff.max((two.deflection(beam, rail, xi) - u).abs());
            }
        }
        roll = roll
            .max(two.slab_roll(xi).abs())
            .max(two.base_roll(xi).abs());
    }
    for (k, &xk) in x.iter().enumerate() {
        let u = one.wheel_rail_displacement(k, xk);
        for w in [2 * k, 2 * k + 1] {
            diff = diff.max((two.wheel_rail_displacement(w, xk) - u).abs());
        }
    }
    (diff / scale, roll)
}

/// Symmetric loading on both rails with a settlement the same across the width gives, per
/// rail, the one-rail track's deflections: the two-rail track's symmetric part is the one-rail
/// track, assembled alike; its loads are each rail's half, P/2 + P/2 = P to one rounding, so
/// the two solutions differ by round-off of the factor's solve. Bound 1e-12 of the largest
/// deflection (measured: 1.4e-16 and 1.2e-16 static, 1.7e-14 and 8.3e-13 over the 1000 steps
/// of the impact case, contact and gapped, the step's round-off carried by the Newmark history
/// without growing); the roll stays zero
/// (the antisymmetric part carries no load and no gravity).
///
/// The default track with the vehicle's static wheel loads (contact and gapped patterns under
/// the default 15 mm trough), and an impact case: a 10 m long, 7 mm deep trough and 0.5 s of
/// the four wheels running over it at 300 km/h under loads that swing by ±40 % at 25 Hz.
#[test]
fn symmetric_loading_is_the_one_rail_track() {
    for pattern in Pattern::ALL {
        let mut s = Scenario::default();
        s.settlement.pattern = pattern;
        let nw = s.vehicle.n_wheels();
        let x: Vec<f64> = (0..nw).map(|k| s.vehicle.wheel_offset(k) + 58.0).collect();
        let p = vec![s.vehicle.static_wheel_load(); nw];
        let (mut one, mut two) = pair(&s, nw);
        one.equilibrate_loads(&x, &p).unwrap();
        two.equilibrate_loads(&doubled(&x), &doubled(&p)).unwrap();
        let (diff, roll) = worst(&one, &two, &x);
        assert!(diff < 1e-12, "{pattern}: static difference {diff:e}");
        eprintln!("{pattern}: static difference {diff:e}");
        assert_eq!(roll, 0.0, "{pattern}: roll");
    }
    for pattern in Pattern::ALL {
        let mut s = Scenario::default();
        s.settlement.pattern = pattern;
        s.settlement.wavelength = 10.0;
        s.settlement.depth = 0.007;
        s.settlement.start = 55.0;
        let nw = s.vehicle.n_wheels();
        let v = s.vehicle.speed;
        let dt = s.numerics.dt;
        let p0 = s.vehicle.static_wheel_load();
        let at = |t: f64| -> Vec<f64> {
            (0..nw)
                .map(|k| s.vehicle.wheel_offset(k) + 40.0 + v * t)
                .collect()
        };
        let load = |t: f64| -> Vec<f64> {
            (0..nw)
                .map(|k| {
                    p0 * (1.0 + 0.4 * (2.0 * std::f64::consts::PI * 25.0 * t + k as f64).sin())
                })
                .collect()
        };
        let (mut one, mut two) = pair(&s, nw);
        one.equilibrate_loads(&at(0.0), &load(0.0)).unwrap();
        two.equilibrate_loads(&doubled(&at(0.0)), &doubled(&load(0.0)))
            .unwrap();
        let mut largest = 0.0f64;
        for i in 1..=1000 {
            let t = i as f64 * dt;
            let (x, p) = (at(t), load(t));
            one.step_loads(dt, &x, &p).unwrap();
            two.step_loads(dt, &doubled(&x), &doubled(&p)).unwrap();
            if i % 50 == 0 {
                let (diff, roll) = worst(&one, &two, &x);
                assert_eq!(roll, 0.0, "{pattern}: roll at {t} s");
                largest = largest.max(diff);
            }
        }
        assert!(largest < 1e-12, "{pattern}: dynamic difference {largest:e}");
        eprintln!("{pattern}: dynamic difference {largest:e}");
    }
}

/// Equal and opposite loads ±P on the two rails at one fastener of a long track twist the
/// base, which a torsion beam on an elastic rotational foundation describes:
/// θ(x) = T e^{−λ|x|} / (2 √(GJ k_θ)), λ = √(k_θ / GJ), with T = 2 P a, GJ the base's and
/// k_θ = k' b³/12 the subgrade's (k' = 2 k_g / b per square metre under the full width b).
///
/// The configuration where the closed form holds: the slab thin and soft (its G J 1.2·10⁻⁴ of the
/// base's), tied to the base by a mortar 350 times stiffer than the subgrade, the fasteners
/// stiff and the rails soft in bending (their 2 EI_r a² λ² below 10⁻³ of GJ), so the base
/// alone carries the torque and the subgrade alone resists it; 10 m slabs, eight elements per
/// fastener bay. The mortar hands the fastener's torque to the base over the elements next to
/// it, which rounds the closed form's cusp at the load: measured 1.26 % of the peak there
/// (4.3 % with two elements per bay), below 0.3 % from 0.5 m on, on ±3 m; bound 2 %.
#[test]
fn antisymmetric_load_against_the_torsion_beam() {
    let s = torsion_beam();
    let t = s.track.clone();
    let numerics = s.numerics.resolved(&t);
    let x0 = t.fastener_x(2, 7);
    let mut two = TwoRailTrack::new(&t, &s.settlement, &numerics, &[LEFT, RIGHT]).unwrap();
    let p = 5e4;
    two.equilibrate_loads(&[x0, x0], &[p, -p]).unwrap();

    let a = 0.5 * t.rail_spacing;
    let torque = 2.0 * p * a;
    let gj = t.base_gj();
    let k_theta = roll_stiffness(&t);
    let lambda = (k_theta / gj).sqrt();
    let peak = torque / (2.0 * (gj * k_theta).sqrt());
    assert!(
        t.slab_gj() < 2e-4 * gj,
        "the slab's torsion is negligible: {}",
        t.slab_gj() / gj
    );
    let mut worst = 0.0f64;
    for i in -12..=12 {
        let dx = 0.25 * i as f64;
        let expected = peak * (-lambda * dx.abs()).exp();
        let theta = two.base_roll(x0 + dx);
        worst = worst.max((theta - expected).abs() / peak);
    }
    assert!(
        worst < 0.02,
        "largest difference {:.3} % of the peak",
        100.0 * worst
    );
    eprintln!(
        "torsion beam: peak {peak:e} rad, lambda {lambda:.4} 1/m, largest difference {:.3} %",
        100.0 * worst
    );
    // Equilibrium of moments: the subgrade's reaction k_θ ∫ θ dx is the torque (trapezoid
    // rule every 2 cm over ±20 m, where θ has fallen to e^{−22} of its peak: 1e-4).
    let h = 0.02;
    let n = (20.0 / h) as i32;
    let integral: f64 = (-n..=n)
        .map(|i| {
            let w = if i.abs() == n { 0.5 } else { 1.0 };
            w * h * two.base_roll(x0 + i as f64 * h)
        })
        .sum();
    let moment = k_theta * integral / torque - 1.0;
    assert!(moment.abs() < 1e-4, "k_θ ∫θ / T − 1 = {moment:e}");
    eprintln!("torsion beam: k_theta * integral / T - 1 = {moment:e}");
    // The rails deflect equally and oppositely about their gravity deflection, and the slab
    // rolls with the base half a metre from the load (where the mortar's local twist under
    // the fastener has died out: 1 %).
    let (l, r) = (
        two.rail_displacement(LEFT, x0),
        two.rail_displacement(RIGHT, x0),
    );
    let gravity = two.symmetric().rail_displacement(x0);
    assert!(((l - gravity) + (r - gravity)).abs() < 1e-12 * (l - gravity).abs());
    for dx in [-0.5, 0.5, 1.0] {
        assert!((two.slab_roll(x0 + dx) / two.base_roll(x0 + dx) - 1.0).abs() < 0.01);
    }
}

/// The peaks of a one-sided trough (the left edge settled 15 mm, the right edge not; partial
/// contact) under the default car standing over it with its static loads on both rails: the
/// largest deflection of each rail, the largest roll of the slab and of the base, and the
/// unsupported length under the outermost zone points of each side.
fn one_sided_peaks(across: usize, spacing: f64) -> [f64; 6] {
    let mut s = Scenario::default();
    s.track.rails = 2;
    s.settlement.depth = 0.0075;
    s.settlement.cross_ratio = 1.0;
    s.numerics.zone_points_across = across;
    s.numerics.zone_spacing = spacing;
    let numerics = s.numerics.resolved(&s.track);
    let nw = s.vehicle.n_wheels();
    let rails: Vec<usize> = (0..2 * nw).map(|k| k % 2).collect();
    let x: Vec<f64> = (0..2 * nw)
        .map(|k| 62.5 - s.vehicle.wheel_offset(k / 2))
        .collect();
    let p = vec![s.vehicle.static_wheel_load(); 2 * nw];
    s.validate().unwrap();
    let mut t = TwoRailTrack::new(&s.track, &s.settlement, &numerics, &rails).unwrap();
    t.equilibrate_loads(&x, &p).unwrap();
    let mut peaks = [0.0f64; 6];
    for i in 0..=2000 {
        let xi = 50.0 + 0.01 * i as f64;
        peaks[0] = peaks[0].max(t.rail_displacement(LEFT, xi));
        peaks[1] = peaks[1].max(t.rail_displacement(RIGHT, xi));
        peaks[2] = peaks[2].max(t.slab_roll(xi).abs());
        peaks[3] = peaks[3].max(t.base_roll(xi).abs());
    }
    let zone = &t.symmetric().zone;
    for j in 0..zone.x.len() {
        if !t.zone_bears(j, across - 1) {
            peaks[4] += zone.weight[j];
        }
        if !t.zone_bears(j, 0) {
            peaks[5] += zone.weight[j];
        }
    }
    peaks
}

/// A one-sided trough: the settled (left) edge sags, the base rolls towards it, the two rails
/// deflect differently and the zone's contact differs by edge. Its peaks converge with the
/// zone points across the width and along the track: the default (8 Gauss points across, a
/// point every 0.05 m along) against 16 across and 0.0125 m along, each rail's deflection and
/// each roll within 0.5 % (measured: 0.16 % and below; 2 points across are 59 % off in the
/// roll, 4 points 12 %). The unsupported length is resolved to the zone's spacing: within one
/// spacing, 0.05 m (measured 4.15 m against 4.175 m).
#[test]
fn one_sided_trough_converges() {
    let default = one_sided_peaks(8, 0.05);
    let fine = one_sided_peaks(16, 0.0125);
    eprintln!("8 across, 0.05 m: {default:?}");
    eprintln!("16 across, 0.0125 m: {fine:?}");
    for n in [2, 4] {
        eprintln!("{n} across, 0.05 m: {:?}", one_sided_peaks(n, 0.05));
    }
    assert!(
        default[0] > 1.2 * default[1],
        "the settled side's rail deflects more"
    );
    assert!(default[3] > 1e-4, "the base rolls");
    assert!(
        default[4] > 4.0 && default[5] < 0.05,
        "the settled edge lifts, the other bears"
    );
    for k in 0..4 {
        let e = default[k] / fine[k] - 1.0;
        assert!(e.abs() < 5e-3, "peak {k}: {:.3} %", 100.0 * e);
    }
    for k in 4..6 {
        assert!((default[k] - fine[k]).abs() <= 0.05 + 1e-9, "length {k}");
    }
}

/// `track.rails = 2` is a valid scenario for the library's two-rail track, which refuses a
/// one-rail track's parameters; a passage runs two rails under the roll car and refuses the
/// vertical car there, naming both fields; SlabTrack runs two rails with a wheel on each per
/// wheelset (an even number of wheels), as the force coupling does (`TrackSim::new_forces`);
/// the modal track is refused always, and a settlement
/// varying across the width needs two rails.
#[test]
fn two_rails_where_they_run() {
    let mut s = Scenario::default();
    s.track.rails = 2;
    s.validate().unwrap();
    let e = s.validate_passage().unwrap_err().to_string();
    assert!(
        e.starts_with("vehicle.model = vertical: needs track.rails = 1")
            && e.contains("vehicle.model = roll"),
        "{e}"
    );
    let mut roll = s.clone();
    roll.vehicle.model = slabtrack::params::VehicleModel::Roll;
    roll.validate_passage().expect("the roll car on two rails");
    let kinematic = slabtrack::TrackSim::new(&s, 4).expect("SlabTrack on two rails");
    assert!(kinematic.two_rails());
    let e = slabtrack::TrackSim::new(&s, 3)
        .err()
        .expect("a wheel on each rail per wheelset")
        .to_string();
    assert!(e.starts_with("number of wheels = 3: must be even"), "{e}");
    let two = slabtrack::TrackSim::new_forces(&s, 4).expect("two rails in force coupling");
    assert!(two.two_rails());
    s.numerics.discretization = slabtrack::Discretization::Modal;
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("numerics.discretization = fe"), "{e}");
    let mut s = Scenario::default();
    s.settlement.cross_ratio = 0.5;
    let e = s.validate().unwrap_err().to_string();
    assert!(e.starts_with("settlement.cross_ratio = 0.5:"), "{e}");
    let numerics = s.numerics.resolved(&s.track);
    let e = TwoRailTrack::new(&s.track, &s.settlement, &numerics, &[LEFT, RIGHT]);
    assert!(e.is_err_and(|e| e.to_string().starts_with("track.rails = 1:")));
}

/// The static compliance at the wheels, the cross-rail terms included, against finite
/// differences of two static equilibria (contact pattern: linear, so the difference quotient is
/// exact but for round-off, 1e-8 of the largest entry): two wheels at one position on the two
/// rails and a third on the left rail 1.3 m on.
#[test]
fn compliance_against_finite_differences() {
    let mut s = Scenario::default();
    s.track.rails = 2;
    s.settlement.pattern = Pattern::Contact;
    let numerics = s.numerics.resolved(&s.track);
    let rails = [LEFT, RIGHT, LEFT];
    let x = [40.1, 40.1, 41.4];
    let mut t = TwoRailTrack::new(&s.track, &s.settlement, &numerics, &rails).unwrap();
    let p = [7e4, 5e4, 6e4];
    t.equilibrate_loads(&x, &p).unwrap();
    let mut c = [0.0; 9];
    t.load_compliance(None, &x, &mut c).unwrap();
    let surface = |t: &TwoRailTrack| -> Vec<f64> {
        (0..3).map(|w| t.wheel_rail_displacement(w, x[w])).collect()
    };
    let base = surface(&t);
    let scale = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let delta = 1e3;
    for j in 0..3 {
        let mut q = p;
        q[j] += delta;
        t.equilibrate_loads(&x, &q).unwrap();
        let moved = surface(&t);
        for i in 0..3 {
            let fd = (moved[i] - base[i]) / delta;
            assert!(
                (fd - c[i * 3 + j]).abs() < 1e-8 * scale,
                "C[{i}][{j}] = {:e}, difference quotient {fd:e}",
                c[i * 3 + j]
            );
        }
    }
    assert!(
        c[1] > 0.0 && c[1] < 0.5 * c[0],
        "the other rail moves less: {c:?}"
    );
}
