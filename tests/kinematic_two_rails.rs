//! The kinematic track (`slabtrack::TrackSim::new`, the wheels as contact springs pressed to
//! given displacements) on two rails against the same track on one rail.

use slabtrack::params::Scenario;
use slabtrack::{Pattern, TrackSim, WheelInput};

/// Each wheel's input twice, once per rail (wheel 2k left, 2k + 1 right).
fn doubled(w: &[WheelInput]) -> Vec<WheelInput> {
    w.iter().flat_map(|&a| [a, a]).collect()
}

/// The largest difference between the one-rail wheel forces and those of each rail of the
/// two-rail track, relative to the largest one-rail force.
fn worst(one: &TrackSim, two: &TrackSim) -> f64 {
    let f1 = one.state().system.wheel_force;
    let f2 = two.state().system.wheel_force;
    let scale = f1.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    let mut diff = 0.0f64;
    for (k, f) in f1.iter().enumerate() {
        for w in [2 * k, 2 * k + 1] {
            diff = diff.max((f2[w] - f).abs());
        }
    }
    diff / scale
}

/// Symmetric wheels (each wheelset's two wheels at one x pressed to one displacement) on the
/// two-rail track with a settlement the same across the width give, per rail, the one-rail
/// track's contact forces: the two-rail track's symmetric part is the one-rail track,
/// assembled alike, the antisymmetric part carries no load, and the joint wheel solve of the
/// two rails is the one-rail wheel solve with each force split in two halves. The two differ
/// by round-off of the solves and by where Hertz's Newton iteration stops in each, once no
/// compression changes by more than 1e-13 m: at the tangent stiffness 3P/(2δ) ≈ 1.2e9 N/m of
/// the static load P ≈ 70 kN on δ ≈ 9e-5 m, a force of 1.2e-4 N, 1.7e-9 of P. Bound 2e-9 of
/// the largest force (measured, static and over the 1000 steps: 9.9e-12 and 3.2e-11
/// contact, 7.0e-12 and 4.3e-12 gapped, 1.0e-11 and 5.3e-11 partial).
///
/// The default track and trough, contact and gapped, the four wheels pressed to the
/// displacements at which they bear the vehicle's static wheel load, then 0.5 s at the
/// vehicle's speed with the displacements swinging by ±0.2 mm at 25 Hz.
#[test]
fn symmetric_wheels_are_the_one_rail_track() {
    for pattern in Pattern::ALL {
        let mut s = Scenario::default();
        s.settlement.pattern = pattern;
        let nw = s.vehicle.n_wheels();
        let v = s.vehicle.speed;
        let dt = s.numerics.dt;
        let x0: Vec<f64> = (0..nw).map(|k| s.vehicle.wheel_offset(k) + 50.0).collect();
        let loads = vec![s.vehicle.static_wheel_load(); nw];
        let mut z_eq = vec![0.0; nw];
        TrackSim::new(&s, nw)
            .unwrap()
            .equilibrate_loads(&x0, &loads, &mut z_eq)
            .unwrap();
        let omega = 2.0 * std::f64::consts::PI * 25.0;
        let at = |t: f64| -> Vec<WheelInput> {
            (0..nw)
                .map(|k| {
                    let phase = omega * t + k as f64;
                    WheelInput {
                        x: x0[k] + v * t,
                        z: z_eq[k] + 2e-4 * phase.sin(),
                        vz: 2e-4 * omega * phase.cos(),
                    }
                })
                .collect()
        };
        let mut one = TrackSim::new(&s, nw).unwrap();
        let mut s2 = s.clone();
        s2.track.rails = 2;
        let mut two = TrackSim::new(&s2, 2 * nw).unwrap();
        // Both rails' chains and no vehicle.
        assert_eq!(two.state().system.q.len(), 2 * one.state().system.q.len());
        one.equilibrate(&at(0.0)).unwrap();
        two.equilibrate(&doubled(&at(0.0))).unwrap();
        let diff = worst(&one, &two);
        eprintln!("{pattern}: static difference {diff:e}");
        assert!(diff < 2e-9, "{pattern}: static difference {diff:e}");
        let vx1 = vec![v; nw];
        let vx2 = vec![v; 2 * nw];
        let mut largest = 0.0f64;
        for i in 0..1000 {
            let t = i as f64 * dt;
            let w = at(t);
            one.advance(&w, &vx1, dt).unwrap();
            two.advance(&doubled(&w), &vx2, dt).unwrap();
            largest = largest.max(worst(&one, &two));
        }
        eprintln!("{pattern}: dynamic difference {largest:e}");
        assert!(largest < 2e-9, "{pattern}: dynamic difference {largest:e}");
        let o = two.outputs();
        assert!(
            o.slab_roll.abs() < 1e-12 && o.base_roll.abs() < 1e-12,
            "{o:?}"
        );
    }
}
