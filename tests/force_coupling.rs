//! The force coupling: the track stepped under wheel–rail forces computed by the vehicle with
//! its own contact law, against the kinematic coupling (the track computes the contact) and
//! the monolithic solver, and the track's compliance at the contacts.
//!
//! Both couplings are plain Jacobi loops at a communication step h = 1e-4 s, each side
//! stepping from the values of the other at the start of the step, as a co-simulation master
//! runs them:
//!
//! * kinematic: the vehicle steps under the forces the track reports, the track under the
//!   wheel kinematics (z extrapolated with vz);
//! * force: the track steps under the forces the vehicle reports, the vehicle on its own
//!   contact law over the rail extrapolated with the surface velocity the track reports.

use slabtrack::contact::WheelSpring;
use slabtrack::{Coupled, Pattern, RailMotion, Scenario, TrackSim, VehicleSim, WheelInput};

/// Communication step, s.
const H: f64 = 1e-4;

fn scenario(settlement: Option<(Pattern, f64, f64)>) -> Scenario {
    let mut s = Scenario::default();
    s.numerics.dt = H;
    if let Some((pattern, wavelength, depth)) = settlement {
        let centre = s.settlement.centre();
        s.settlement.pattern = pattern;
        s.settlement.wavelength = wavelength;
        s.settlement.start = centre - 0.5 * wavelength;
        s.settlement.depth = depth;
    }
    s
}

fn steps(s: &Scenario) -> usize {
    (s.passage_steps() * s.numerics.dt / H).round() as usize
}

fn spring(s: &Scenario) -> WheelSpring {
    WheelSpring::new(
        s.track.contact_law,
        s.track.contact_stiffness,
        s.track.wheel_radius,
    )
}

/// Wheel forces (one row of N per communication point, the start included) of the kinematic
/// coupling.
fn kinematic(s: &Scenario) -> Vec<Vec<f64>> {
    let mut vehicle = VehicleSim::new(s).unwrap();
    let n = vehicle.n_wheels();
    let mut track = TrackSim::new(s, n).unwrap();
    let x: Vec<f64> = (0..n).map(|k| vehicle.wheel(k).x).collect();
    let p = vec![vehicle.static_wheel_load(); n];
    let mut z_eq = vec![0.0; n];
    track.equilibrate_loads(&x, &p, &mut z_eq).unwrap();
    let rail: Vec<f64> = (0..n)
        .map(|k| track.loaded_rail_displacement(x[k], p[k]))
        .collect();
    vehicle.equilibrate(&rail);
    let vx = vec![s.vehicle.speed; n];
    let mut forces = p.clone();
    let mut out = vec![forces.clone()];
    let mut wheels = vec![WheelInput::default(); n];
    for _ in 0..steps(s) {
        for (k, w) in wheels.iter_mut().enumerate() {
            *w = vehicle.wheel(k);
        }
        track.advance(&wheels, &vx, H).unwrap();
        vehicle.advance(&forces, H).unwrap();
        for (k, f) in forces.iter_mut().enumerate() {
            let w = vehicle.wheel(k);
            *f = track.wheel_contact_force(k, w.x, w.z);
        }
        out.push(forces.clone());
    }
    out
}

/// Wheel forces of the explicit (Jacobi) force coupling at step `h` over `steps` steps, as
/// [`kinematic`].
fn force_h(s: &Scenario, h: f64, steps: usize) -> Vec<Vec<f64>> {
    let law = spring(s);
    let mut vehicle = VehicleSim::new(s).unwrap();
    let n = vehicle.n_wheels();
    let mut track = TrackSim::new(s, n).unwrap();
    let mut x: Vec<f64> = (0..n).map(|k| vehicle.wheel(k).x).collect();
    let p = vec![vehicle.static_wheel_load(); n];
    let mut z_eq = vec![0.0; n];
    track.equilibrate_loads(&x, &p, &mut z_eq).unwrap();
    let vx = vec![s.vehicle.speed; n];
    let mut rail: Vec<f64> = (0..n).map(|k| track.surface_under(k, x[k])).collect();
    let mut rate: Vec<f64> = (0..n)
        .map(|k| track.surface_velocity(k, x[k], vx[k]))
        .collect();
    vehicle.equilibrate(&rail);
    let mut forces: Vec<f64> = (0..n)
        .map(|k| law.force(vehicle.wheel(k).z - rail[k], 0.0))
        .collect();
    let mut out = vec![forces.clone()];
    let mut inner = vec![0.0; n];
    for _ in 0..steps {
        track.advance_forces(&x, &vx, &forces, h).unwrap();
        vehicle
            .advance_on_rail(
                RailMotion {
                    z0: &rail,
                    rate: &rate,
                },
                &law,
                h,
                &mut inner,
            )
            .unwrap();
        for k in 0..n {
            x[k] = vehicle.wheel(k).x;
            rail[k] = track.surface_under(k, x[k]);
            rate[k] = track.surface_velocity(k, x[k], vx[k]);
            forces[k] = law.force(vehicle.wheel(k).z - rail[k], 0.0);
        }
        out.push(forces.clone());
    }
    out
}

/// Wheel forces of the force coupling iterated to the implicit step (the master's iterative
/// algorithm): the track under the end-of-step forces held over the step, the vehicle over the
/// rail moving linearly to its end-of-step height, until the forces agree with the vehicle's
/// law at the end of the step. Each iteration is a Newton step with the track's compliance C
/// and the law's tangent k: (I + diag(k) C) ΔF = law(z − rail) − F.
fn force_iterative(s: &Scenario, h: f64, steps: usize) -> (Vec<Vec<f64>>, usize) {
    let law = spring(s);
    let mut vehicle = VehicleSim::new(s).unwrap();
    let n = vehicle.n_wheels();
    let mut track = TrackSim::new(s, n).unwrap();
    let mut x: Vec<f64> = (0..n).map(|k| vehicle.wheel(k).x).collect();
    let p = vec![vehicle.static_wheel_load(); n];
    let mut z_eq = vec![0.0; n];
    track.equilibrate_loads(&x, &p, &mut z_eq).unwrap();
    let vx = vec![s.vehicle.speed; n];
    let mut rail: Vec<f64> = (0..n).map(|k| track.surface_under(k, x[k])).collect();
    vehicle.equilibrate(&rail);
    let mut forces = p.clone();
    let mut out = vec![forces.clone()];
    let mut inner = vec![0.0; n];
    let mut c = vec![0.0; n * n];
    let mut jac = vec![0.0; n * n];
    let mut most = 0;
    for _ in 0..steps {
        let (t0, v0) = (track.state(), vehicle.state());
        let mut guess = forces.clone();
        let mut rail_end = rail.clone();
        let mut rate = vec![0.0; n];
        for it in 1..=30 {
            track.restore(&t0).unwrap();
            vehicle.restore(&v0).unwrap();
            track.advance_forces(&x, &vx, &guess, h).unwrap();
            for k in 0..n {
                rail_end[k] = track.surface_under(k, x[k] + vx[k] * h);
                rate[k] = (rail_end[k] - rail[k]) / h;
            }
            vehicle
                .advance_on_rail(
                    RailMotion {
                        z0: &rail,
                        rate: &rate,
                    },
                    &law,
                    h,
                    &mut inner,
                )
                .unwrap();
            let xe: Vec<f64> = (0..n).map(|k| x[k] + vx[k] * h).collect();
            track.compliance(&xe, &mut c).unwrap();
            let mut r = vec![0.0; n];
            for k in 0..n {
                r[k] = law.force(vehicle.wheel(k).z - rail_end[k], 0.0) - guess[k];
                let kt = law.contact_tangent(guess[k].max(1e3));
                for j in 0..n {
                    jac[k * n + j] = kt * c[k * n + j] + if k == j { 1.0 } else { 0.0 };
                }
            }
            solve(&mut jac.clone(), n, &mut r);
            let change = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for k in 0..n {
                guess[k] += r[k];
            }
            most = most.max(it);
            if change < 1e-3 {
                break;
            }
        }
        forces.copy_from_slice(&guess);
        for (x, v) in x.iter_mut().zip(&vx) {
            *x += v * h;
        }
        rail.copy_from_slice(&rail_end);
        out.push(forces.clone());
    }
    (out, most)
}

fn solve(a: &mut [f64], n: usize, b: &mut [f64]) {
    for c in 0..n {
        for i in c + 1..n {
            let m = a[i * n + c] / a[c * n + c];
            for j in c..n {
                a[i * n + j] -= m * a[c * n + j];
            }
            b[i] -= m * b[c];
        }
    }
    for i in (0..n).rev() {
        let mut v = b[i];
        for j in i + 1..n {
            v -= a[i * n + j] * b[j];
        }
        b[i] = v / a[i * n + i];
    }
}

fn monolithic(s: &Scenario) -> Vec<Vec<f64>> {
    let r = Coupled::new(s).unwrap().run(|_| {}).unwrap();
    let n = s.vehicle.n_wheels();
    let cols: Vec<Vec<f64>> = (1..=n)
        .map(|k| r.column(&format!("wheel[{k}].F")).unwrap())
        .collect();
    (0..cols[0].len())
        .map(|i| cols.iter().map(|c| c[i]).collect())
        .collect()
}

/// ‖a_k − b_k‖₂ / ‖b_k‖₂ of each wheel's force series.
fn relative_l2(a: &[Vec<f64>], b: &[Vec<f64>]) -> Vec<f64> {
    assert_eq!(a.len(), b.len(), "series of one length");
    (0..a[0].len())
        .map(|k| {
            let (mut d, mut r) = (0.0, 0.0);
            for (ra, rb) in a.iter().zip(b) {
                d += (ra[k] - rb[k]).powi(2);
                r += rb[k].powi(2);
            }
            (d / r).sqrt()
        })
        .collect()
}

struct Case {
    force: Vec<Vec<f64>>,
    kinematic: Vec<Vec<f64>>,
    monolithic: Vec<Vec<f64>>,
}

fn run_case(s: &Scenario) -> Case {
    Case {
        force: force_iterative(s, H, steps(s)).0,
        kinematic: kinematic(s),
        monolithic: monolithic(s),
    }
}

fn check(case: &Case, what: &str) {
    let vs_kinematic = relative_l2(&case.force, &case.kinematic);
    let vs_monolithic = relative_l2(&case.force, &case.monolithic);
    println!("{what}: force vs kinematic {vs_kinematic:?}, vs monolithic {vs_monolithic:?}");
    for k in 0..vs_kinematic.len() {
        for (against, e) in [
            ("kinematic", vs_kinematic[k]),
            ("monolithic", vs_monolithic[k]),
        ] {
            assert!(
                e < 0.01,
                "{what}: wheel {}: {e} against the {against}",
                k + 1
            );
        }
    }
}

/// The default passage at h = Δt = 1e-4 s: the iterated force coupling's wheel forces agree
/// with the kinematic coupling's and the monolithic solver's to 1 % (relative L2 of each
/// wheel's series, the bound asked of the force coupling; measured 3.0e-4 against the
/// kinematic Jacobi coupling, whose own lag it is, and 3.0e-10 against the monolithic solver,
/// which solves the same implicit step).
#[test]
fn force_coupling_agrees_on_the_default_passage() {
    check(&run_case(&scenario(None)), "default");
}

/// The L = 10 m, H = 7 mm partial-contact impact, as the default passage.
#[test]
fn force_coupling_agrees_on_the_impact() {
    check(
        &run_case(&scenario(Some((Pattern::Partial, 10.0, 7e-3)))),
        "impact",
    );
}

/// The default passage with Hertz's law (conical profile, R = 0.46 m) on both sides, the
/// vehicle's `WheelSpring` the track's: as the default passage, 1 %.
#[test]
fn force_coupling_agrees_under_hertz() {
    let mut s = scenario(None);
    s.track.contact_law = slabtrack::ContactLaw::HertzConical;
    check(&run_case(&s), "hertz");
}

/// Largest |F − P₀| / P₀ of a series.
fn worst(f: &[Vec<f64>], p: f64) -> f64 {
    f.iter()
        .flatten()
        .map(|v| (v / p - 1.0).abs())
        .fold(0.0, f64::max)
}

/// The explicit (Jacobi) force coupling of the default passage, the track stepping under the
/// forces of the step's start: stable at h = 7e-5 s (the passage's own force swing, about
/// 10 % of P₀, bounded by 20 %), divergent at 8e-5 s (beyond 100 %): the stiff contact
/// spring on the light rail held explicitly. The kinematic coupling and the iterated force
/// coupling (with the compliance) run at 1e-4 s and beyond.
#[test]
fn explicit_force_coupling_has_a_step_limit() {
    let p = Scenario::default().vehicle.static_wheel_load();
    for (h, stable) in [(7e-5, true), (8e-5, false)] {
        let mut s = scenario(None);
        s.numerics.dt = h;
        let n = s.passage_steps().round() as usize;
        let w = worst(&force_h(&s, h, n), p);
        println!("h = {h}: largest |F - P0| / P0 = {w}");
        if stable {
            assert!(w < 0.2, "h = {h}: {w}");
        } else {
            assert!(w > 1.0, "h = {h}: {w}");
        }
    }
}

/// The iterated force coupling with the compliance in its Newton step stays stable at
/// h = 2e-3 s, twenty times the default step (the force swing bounded by 20 % of P₀).
#[test]
fn iterated_force_coupling_takes_long_steps() {
    let p = Scenario::default().vehicle.static_wheel_load();
    let h = 2e-3;
    let mut s = scenario(None);
    s.numerics.dt = h;
    let n = s.passage_steps().round() as usize;
    let (f, iterations) = force_iterative(&s, h, n);
    let w = worst(&f, p);
    println!("h = {h}: largest |F - P0| / P0 = {w}, at most {iterations} iterations");
    assert!(w < 0.2, "h = {h}: {w}");
}

/// The track at the default start at `speed`, loaded with the static wheel loads.
fn started(speed: f64) -> (Scenario, TrackSim, Vec<f64>, Vec<f64>) {
    let mut s = scenario(None);
    s.vehicle.speed = speed;
    let n = s.vehicle.n_wheels();
    let mut track = TrackSim::new(&s, n).unwrap();
    let x: Vec<f64> = (0..n)
        .map(|k| s.vehicle.x0 - s.vehicle.wheel_offset(k))
        .collect();
    let p = vec![s.vehicle.static_wheel_load(); n];
    let mut z_eq = vec![0.0; n];
    track.equilibrate_loads(&x, &p, &mut z_eq).unwrap();
    (s, track, x, p)
}

/// The compliance after a step against a finite difference of two steps from the same state,
/// one with wheel j's force raised by 1 kN: the step is linear in the forces for a held zone
/// contact set (the default pattern is bilateral), so the two agree to round-off of the
/// solves; 1e-6 of the largest entry is the bound asked.
#[test]
fn compliance_is_the_derivative_of_the_step() {
    let (s, mut track, x, p) = started(Scenario::default().vehicle.speed);
    let n = x.len();
    let vx = vec![s.vehicle.speed; n];
    let start = track.state();
    let xe: Vec<f64> = x.iter().map(|x| x + s.vehicle.speed * H).collect();
    track.advance_forces(&x, &vx, &p, H).unwrap();
    let base: Vec<f64> = (0..n).map(|k| track.surface_under(k, xe[k])).collect();
    let mut c = vec![0.0; n * n];
    track.compliance(&xe, &mut c).unwrap();
    let scale = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let df = 1e3;
    let mut worst = 0.0f64;
    for j in 0..n {
        track.restore(&start).unwrap();
        let mut f = p.clone();
        f[j] += df;
        track.advance_forces(&x, &vx, &f, H).unwrap();
        for i in 0..n {
            let fd = (track.surface_under(i, xe[i]) - base[i]) / df;
            worst = worst.max((fd - c[i * n + j]).abs() / scale);
        }
    }
    println!("compliance against the difference: {worst:e} of the largest entry {scale:e} m/N");
    assert!(worst < 1e-6, "{worst}");
}

/// The static compliance (the compliance a static state reports) against a finite difference
/// of two static equilibria at rest, one with wheel j's load raised by 1 kN (linear for the
/// default bilateral zone: round-off, bound 1e-6 of the largest entry). At rest, as the
/// moving start adds the moving frame's inertia and damping loads, which the static
/// compliance leaves out.
#[test]
fn static_compliance_is_the_point_compliance() {
    let (_, mut track, x, p) = started(0.0);
    let n = x.len();
    let mut c = vec![0.0; n * n];
    track.compliance(&x, &mut c).unwrap();
    let scale = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let base: Vec<f64> = (0..n).map(|k| track.surface_under(k, x[k])).collect();
    let mut z_eq = vec![0.0; n];
    let df = 1e3;
    let mut worst = 0.0f64;
    for j in 0..n {
        let mut f = p.clone();
        f[j] += df;
        track.equilibrate_loads(&x, &f, &mut z_eq).unwrap();
        for i in 0..n {
            let fd = (track.surface_under(i, x[i]) - base[i]) / df;
            worst = worst.max((fd - c[i * n + j]).abs() / scale);
        }
    }
    println!("static compliance against the difference: {worst:e} of {scale:e} m/N");
    assert!(worst < 1e-6, "{worst}");
}

/// A force that is not finite is refused with the wheel's number and changes nothing; a
/// tensile force is applied as given.
#[test]
fn bad_forces_are_refused() {
    let (s, mut track, x, p) = started(Scenario::default().vehicle.speed);
    let vx = vec![s.vehicle.speed; x.len()];
    let before = track.state();
    let mut f = p.clone();
    f[2] = f64::NAN;
    let e = track
        .advance_forces(&x, &vx, &f, H)
        .unwrap_err()
        .to_string();
    assert!(e.contains("wheel 3"), "{e}");
    assert_eq!(track.state(), before, "a refused step changes nothing");
    f[2] = -1e4;
    track.advance_forces(&x, &vx, &f, H).unwrap();
    assert_eq!(track.state().system.wheel_force[2], -1e4);
}
