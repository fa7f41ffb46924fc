//! The monolithic passage on two rails: the roll car (`vehicle.model = roll`) on the two-rail
//! finite-element track (`track.rails = 2`), against the vertical car on one rail and over a
//! one-sided trough.

use slabtrack::params::VehicleModel;
use slabtrack::{Coupled, Pattern, RunResult, Scenario};

fn run(s: &Scenario) -> RunResult {
    Coupled::new(s)
        .expect("a valid passage")
        .run(|_| {})
        .expect("the passage runs")
}

/// `s` with the roll car on two rails.
fn on_two_rails(s: &Scenario) -> Scenario {
    let mut two = s.clone();
    two.track.rails = 2;
    two.vehicle.model = VehicleModel::Roll;
    two
}

fn column(r: &RunResult, name: &str) -> Vec<f64> {
    r.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

fn largest(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, a| m.max(a.abs()))
}

/// The largest difference over the run between the one-rail column `a` and the two-rail
/// column `b`, relative to the largest |value| of `a`.
fn relative(one: &RunResult, a: &str, two: &RunResult, b: &str) -> f64 {
    let (x, y) = (column(one, a), column(two, b));
    assert_eq!(x.len(), y.len(), "{a}: the same rows");
    let diff = x
        .iter()
        .zip(&y)
        .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
    diff / largest(&x)
}

/// The symmetric identity on `s`: per quantity group, the largest relative difference between
/// the vertical car on one rail and the roll car on two (each of a wheelset's two wheels
/// against the vertical car's wheel), and the largest roll angle of the slab, the base and the
/// carbody, rad.
fn identity(s: &Scenario) -> ([f64; 4], f64) {
    let one = run(s);
    let two = run(&on_two_rails(s));
    let nw = s.vehicle.n_wheels();
    let mut worst = [0.0f64; 4];
    for k in 1..=nw {
        for w in [2 * k - 1, 2 * k] {
            let f = relative(
                &one,
                &format!("wheel[{k}].F"),
                &two,
                &format!("wheel[{w}].F"),
            );
            let r = relative(
                &one,
                &format!("wheel[{k}].rail_z"),
                &two,
                &format!("wheel[{w}].rail_z"),
            );
            worst[0] = worst[0].max(f);
            worst[1] = worst[1].max(r);
        }
    }
    for name in ["probe.rail.z", "probe.slab.z", "probe.base.z"] {
        worst[1] = worst[1].max(relative(&one, name, &two, name));
    }
    for name in ["carbody.z", "bogie[1].z", "bogie[2].z"] {
        worst[2] = worst[2].max(relative(&one, name, &two, name));
    }
    worst[3] = relative(&one, "carbody.pitch", &two, "carbody.pitch");
    let mut roll = largest(&column(&two, "carbody.roll"));
    for j in 1..=nw {
        for q in ["slab_roll", "base_roll"] {
            roll = roll.max(largest(&column(&two, &format!("wheelset[{j}].{q}"))));
        }
    }
    (worst, roll)
}

/// Symmetric loading on two rails gives the one-rail passage: the roll car on two rails with a
/// settlement level across the width and a smooth track against the vertical car on one rail,
/// over the whole default passage and the impact case (L = 10 m, H = 7 mm, partial contact).
/// The two-rail symmetric chain is the one-rail track and the roll car's bounce and pitch are
/// the vertical car's (twice the mass under twice the force); what differs is the order of
/// the arithmetic: each wheel load enters as P/2 + P/2, the wheels' interface is the 2n × 2n
/// problem ½ (G_s + G_a) + G_v instead of the n × n one, the roll car's dense block is another
/// matrix, the zone's points across the width sum to the one-rail spring to one rounding.
/// Those differences are round-off, carried on by the undamped average-acceleration
/// integrator and the lightly damped car, and the impact case amplifies them: the one-rail
/// passage itself moves by 3.9e-12 (default) and 1.7e-10 (impact) of its largest wheel force
/// when K_H moves by one ulp. Measured at the default Δt = 5e-4 s, relative to each quantity's
/// largest value over the run (default, impact): wheel forces 1.2e-10 and 1.2e-9, rail, slab
/// and base 8.6e-11 and 3.2e-10, body bounce 1.6e-10 and 1.5e-10, pitch 1.3e-9 (its peak is
/// small) and 2.8e-10; on the contact pattern at Δt = 1e-4 s (5 times the steps) the wheel
/// forces differ by 3.5e-9. Bounds 3e-9 on the forces, 1e-9 on the deflections and the
/// bounce, 5e-9 on the pitch. The roll angles stay at round-off, below 1e-13 rad (measured
/// 1.1e-15 and 8.3e-16).
#[test]
fn symmetric_roll_car_is_the_vertical_car() {
    let default = Scenario::default();
    let mut impact = Scenario::default();
    impact.settlement.wavelength = 10.0;
    impact.settlement.depth = 0.007;
    impact.settlement.pattern = Pattern::Partial;
    for (name, s) in [("default", default), ("impact", impact)] {
        let (worst, roll) = identity(&s);
        eprintln!(
            "{name}: relative difference wheel forces {:.2e}, rail/slab/base {:.2e}, body bounce \
             {:.2e}, pitch {:.2e}; largest roll {roll:.2e} rad",
            worst[0], worst[1], worst[2], worst[3]
        );
        for (w, (what, bound)) in worst.iter().zip([
            ("wheel forces", 3e-9),
            ("deflections", 1e-9),
            ("bounce", 1e-9),
            ("pitch", 5e-9),
        ]) {
            assert!(*w <= bound, "{name}: {what} differ by {w:e}");
        }
        assert!(roll < 1e-13, "{name}: roll {roll:e} rad");
    }
}

/// Peaks of a one-sided trough's passage: per rail the largest and the smallest wheel force
/// (N), the largest carbody and base roll (rad), and the largest left–right difference of a
/// wheelset's forces (N); the summary's per-rail extremes checked against the columns'.
fn one_sided_peaks(dt: f64) -> [f64; 7] {
    let mut s = on_two_rails(&Scenario::default());
    s.settlement.cross_ratio = 1.0;
    s.numerics.dt = dt;
    let r = run(&s);
    let nw = s.vehicle.n_wheels();
    let (mut max_l, mut max_r, mut min_l, mut min_r) = (0.0f64, 0.0f64, f64::MAX, f64::MAX);
    let mut split = 0.0f64;
    let mut base = 0.0f64;
    for j in 1..=nw / 2 {
        let left = column(&r, &format!("wheel[{}].F", 2 * j - 1));
        let right = column(&r, &format!("wheel[{}].F", 2 * j));
        for (l, rr) in left.iter().zip(&right) {
            max_l = max_l.max(*l);
            max_r = max_r.max(*rr);
            min_l = min_l.min(*l);
            min_r = min_r.min(*rr);
            split = split.max((l - rr).abs());
        }
        base = base.max(
            column(&r, &format!("wheelset[{j}].base_roll"))
                .into_iter()
                .fold(f64::MIN, f64::max),
        );
    }
    // The summary's per-rail extremes are these columns' (odd wheels left, even right).
    let sm = &r.summary;
    assert_eq!(sm.wheel_force_max_n_left, Some(max_l));
    assert_eq!(sm.wheel_force_max_n_right, Some(max_r));
    assert_eq!(sm.wheel_force_min_n_left, Some(min_l));
    assert_eq!(sm.wheel_force_min_n_right, Some(min_r));
    let car = column(&r, "carbody.roll")
        .into_iter()
        .fold(f64::MIN, f64::max);
    [max_l, max_r, min_l, min_r, car, base, split]
}

/// A one-sided trough (the default partial trough, settled twice its depth under the left edge
/// of the base and not at all under the right, `settlement.cross_ratio = 1`): a wheelset's left
/// and right wheel loads differ by more than 1 % of the static load (measured 1.44 kN, 1.9 %),
/// the car and the base roll to the left (positive; the left edge sinks more; measured
/// 4.0e-5 rad and 3.9e-4 rad), and the peaks converge with Δt: halving the default step moves
/// each wheel-force peak (per rail, largest and smallest) by less than 0.1 % of the static load
/// (measured 0.028, 0.004, 0.042 and 0.045 %) and each roll peak by less than 0.1 % of itself
/// (measured 0.0004 % and 0.017 %).
#[test]
fn one_sided_trough_rolls_the_car_and_the_base() {
    let p0 = Scenario::default().vehicle.static_wheel_load();
    let dt = Scenario::default().numerics.dt;
    let coarse = one_sided_peaks(dt);
    let fine = one_sided_peaks(0.5 * dt);
    eprintln!("peaks at dt: {coarse:?}\npeaks at dt/2: {fine:?}");
    let [.., car, base, split] = coarse;
    assert!(split > 0.01 * p0, "left and right differ by {split} N");
    assert!(
        car > 1e-6 && base > 1e-6,
        "roll: car {car:e}, base {base:e}"
    );
    for k in 0..4 {
        let e = (coarse[k] - fine[k]).abs() / p0;
        eprintln!("force peak {k}: {:.3} % of P0", 100.0 * e);
        assert!(e < 1e-3, "force peak {k}: {:.3} % of P0", 100.0 * e);
    }
    for k in 4..6 {
        let e = (coarse[k] - fine[k]).abs() / fine[k].abs();
        eprintln!("roll peak {k}: {:.3} %", 100.0 * e);
        assert!(e < 1e-3, "roll peak {k}: {:.3} %", 100.0 * e);
    }
}
