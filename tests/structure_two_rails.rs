//! The two-rail track's internal forces (`slabtrack::fe::TwoRailForces`) against the one-rail
//! track, statics, the layers' law across the width and the torsion beam's closed form, and
//! the two-rail passage's structural peaks under mesh refinement.

#[path = "support/peaks.rs"]
mod peaks;
#[path = "support/torsion.rs"]
mod torsion;

use peaks::assert_peaks_within;
use slabtrack::fe::rails::{LEFT, RIGHT};
use slabtrack::fe::{FeSystem, InternalForces, TwoRailForces, TwoRailTrack};
use slabtrack::params::{GRAVITY, Scenario, VehicleModel};
use slabtrack::state::Beam;
use slabtrack::{Coupled, Pattern};
use torsion::{roll_stiffness, torsion_beam};

/// The default wheel load, N.
const P: f64 = 70e3;

/// The largest |value| (NaN left out).
fn largest(v: &[f64]) -> f64 {
    v.iter()
        .filter(|v| v.is_finite())
        .fold(0.0, |a, v| a.max(v.abs()))
}

/// The largest |a − b| over the finite entries (NaN in both at the same places, checked).
fn worst(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0f64, |w, (u, v)| {
        assert_eq!(u.is_nan(), v.is_nan(), "{u} {v}");
        if u.is_nan() { w } else { w.max((u - v).abs()) }
    })
}

/// The one-rail track's static state under `loads` at `x` and its internal forces.
fn one_rail(s: &Scenario, x: &[f64], loads: &[f64]) -> (FeSystem, InternalForces) {
    let numerics = s.numerics.resolved(&s.track);
    let mut one = FeSystem::new(&s.track, &s.settlement, None, &numerics, x.len());
    one.equilibrate_loads(x, loads).expect("one rail");
    let mut f = InternalForces::new(&one);
    one.internal_forces(x, &mut f);
    (one, f)
}

/// The two-rail track's static state with wheel k on `rails[k]` at `x[k]` under `loads[k]`, and
/// its internal forces.
fn two_rail(
    s: &Scenario,
    rails: &[usize],
    x: &[f64],
    loads: &[f64],
) -> (TwoRailTrack, TwoRailForces) {
    let numerics = s.numerics.resolved(&s.track);
    let mut track = s.track.clone();
    track.rails = 2;
    let mut two = TwoRailTrack::new(&track, &s.settlement, &numerics, rails).expect("two rails");
    two.equilibrate_loads(x, loads).expect("two rails");
    let mut f = TwoRailForces::new(&two);
    two.internal_forces(x, loads, &mut f);
    (two, f)
}

fn trough(pattern: Pattern) -> Scenario {
    let mut s = Scenario::default();
    s.settlement.pattern = pattern;
    s.settlement.depth = 0.02;
    s
}

/// A level two-rail track under equal wheel loads on both rails (each one-rail wheel's load on
/// both rails at its x) carries, per rail, the one-rail track's loads: its symmetric part is
/// the one-rail track assembled alike, and the antisymmetric part stays at rest. So each rail's
/// moment (at the nodes and under the wheels) and each rail's fastener forces are the one-rail
/// track's; the slab's and the base's full-section moments are twice the one-rail half-track's
/// (the model's half track is half the section, `slab.width` and `base.width` the half
/// widths), their stress |M| / (2 b h²/6) the same; the mortar pressure at both edges and the
/// gap under both edges of the base are the one-rail track's; the torques vanish. The two
/// solutions differ by the factor's round-off (1e-12 of the deflections, `tests/two_rails.rs`),
/// which the recovery's K u − f amplifies by the ratio of the element's end actions to the
/// moment: bound 1e-9 of each quantity's largest value (the one-rail recovery's own
/// equilibrium bound, `tests/structure.rs`), every pattern over a 20 mm trough.
#[test]
fn symmetric_loads_give_the_one_rail_forces() {
    for pattern in [Pattern::Contact, Pattern::Gapped, Pattern::Partial] {
        let s = trough(pattern);
        let x = [58.3, 60.8];
        let loads = [P, 1.1 * P];
        let (_, one) = one_rail(&s, &x, &loads);
        let x2 = [x[0], x[0], x[1], x[1]];
        let loads2 = [loads[0], loads[0], loads[1], loads[1]];
        let (_, two) = two_rail(&s, &[LEFT, RIGHT, LEFT, RIGHT], &x2, &loads2);
        let doubled = |v: &[f64]| v.iter().map(|a| 2.0 * a).collect::<Vec<_>>();
        let mut report = Vec::new();
        let mut check = |what: &str, a: &[f64], b: &[f64], scale: f64| {
            let d = worst(a, b) / scale;
            report.push(format!("{what} {d:.1e}"));
            assert!(d < 1e-9, "{pattern} {what}: {d:e} of {scale}");
        };
        for r in [LEFT, RIGHT] {
            check("rail", &two.rail[r], &one.rail, largest(&one.rail));
            check(
                "fastener",
                &two.fastener[r],
                &one.fastener,
                largest(&one.fastener),
            );
            check("mortar", &two.mortar[r], &one.mortar, largest(&one.mortar));
        }
        let under: Vec<f64> = (0..4).map(|w| one.rail_wheel[w / 2]).collect();
        check(
            "rail under the wheels",
            &two.rail_wheel,
            &under,
            largest(&under),
        );
        check(
            "slab",
            &two.slab,
            &doubled(&one.slab),
            2.0 * largest(&one.slab),
        );
        check(
            "base",
            &two.base,
            &doubled(&one.base),
            2.0 * largest(&one.base),
        );
        let torque = largest(&two.slab_torque).max(largest(&two.base_torque));
        // A torque's scale: the wheel's load at the rail's lever arm.
        let lever = P * 0.5 * s.track.rail_spacing;
        check("torque", &[torque], &[0.0], lever);
        println!("{pattern}: {}", report.join(", "));
    }
}

/// The stresses of the columns: the one-rail track's and the level two-rail track's peaks
/// under the same symmetric loads agree to 1e-9 (the full section's modulus is twice the half
/// track's), and so do the voids.
#[test]
fn symmetric_loads_give_the_one_rail_peaks() {
    use slabtrack::structure::{COLUMNS, StructureFields};
    use slabtrack::system::System;
    let s = trough(Pattern::Partial);
    let x = [58.3, 60.8];
    let loads = [P, 1.1 * P];
    let mut one = System::new(&s, false, 2);
    one.equilibrate_loads(&x, &loads).expect("one rail");
    let mut fields = StructureFields::new(&one, &s);
    let mut a = [0.0; COLUMNS];
    fields.update(&one, &x, &mut a);
    let x2 = [x[0], x[0], x[1], x[1]];
    let loads2 = [loads[0], loads[0], loads[1], loads[1]];
    let mut s2 = s.clone();
    s2.track.rails = 2;
    let (two, _) = two_rail(&s, &[LEFT, RIGHT, LEFT, RIGHT], &x2, &loads2);
    let mut fields = StructureFields::two_rails(&two, &s2);
    let mut b = [0.0; COLUMNS];
    fields.update_given(&two, &x2, &mut b);
    for k in 0..COLUMNS {
        assert!(
            a[k].is_finite() && b[k].is_finite(),
            "column {k}: {a:?} {b:?}"
        );
        assert!(
            (a[k] - b[k]).abs() <= 1e-9 * a[k].abs().max(1e-12),
            "column {k}: one rail {}, two rails {}",
            a[k],
            b[k]
        );
    }
}

/// Statics on two rails, a one-sided trough (`settlement.cross_ratio = 1`, partial contact,
/// one edge bears while the other hangs) and unequal loads on the two rails at different x:
/// each rail's fasteners and end supports carry its weight and its own wheels' loads; the
/// subgrade and the base's and the rails' end supports carry both rails', the slabs' and the
/// base's weights and all the loads; and the roll: the antisymmetric part's reactions (its
/// subgrade's and its end supports' generalised forces on φ, the roll moment over 2a) balance
/// the loads' Σ s P/2. All to 1e-9 of the total (the factor's residual summed over the nodes).
#[test]
fn statics_balance_on_two_rails() {
    let mut s = trough(Pattern::Partial);
    s.settlement.cross_ratio = 1.0;
    let t = s.track.clone();
    let rails = [LEFT, RIGHT, RIGHT];
    let x = [58.3, 60.8, 62.1];
    let loads = [P, 0.6 * P, 0.9 * P];
    let (_, f) = two_rail(&s, &rails, &x, &loads);
    let rail_weight = GRAVITY * t.rail_mass * t.length();
    let total = 2.0 * rail_weight
        + 2.0
            * GRAVITY
            * (t.slab_mass() * t.slab_length * t.slabs as f64 + t.base_mass() * t.length())
        + loads.iter().sum::<f64>();
    for r in [LEFT, RIGHT] {
        let on: f64 = rails
            .iter()
            .zip(&loads)
            .filter(|(k, _)| **k == r)
            .map(|(_, p)| p)
            .sum();
        let carried = f.fastener[r].iter().sum::<f64>() + f.rail_supports(r).iter().sum::<f64>();
        let expected = rail_weight + on;
        assert!(
            (carried - expected).abs() < 1e-9 * total,
            "rail {r}: {carried} vs {expected}"
        );
    }
    let carried = f.subgrade()
        + f.base_supports().iter().sum::<f64>()
        + [LEFT, RIGHT]
            .iter()
            .map(|&r| f.rail_supports(r).iter().sum::<f64>())
            .sum::<f64>();
    assert!(
        (carried - total).abs() < 1e-9 * total,
        "{carried} vs {total}"
    );
    let a = &f.antisymmetric;
    let roll = a.subgrade + a.supports.iter().flatten().sum::<f64>();
    let applied: f64 = rails
        .iter()
        .zip(&loads)
        .map(|(&r, p)| if r == LEFT { 0.5 * p } else { -0.5 * p })
        .sum();
    assert!(
        (roll - applied).abs() < 1e-9 * total,
        "roll: {roll} vs {applied}"
    );
    assert!(
        f.zone_gap[RIGHT].iter().cloned().fold(f64::MIN, f64::max)
            < f.zone_gap[LEFT].iter().cloned().fold(f64::MIN, f64::max),
        "the left edge, settled twice as deep, hangs further"
    );
}

/// A wheel on the left rail alone, flat fully supported track (the layers linear, so the
/// closed form holds): the mortar pressure at the slab's edges is the layer's law k' (Δw ± Δθ
/// b_s), k' = k_sh / b_s per square metre, evaluated independently from the slab's and the
/// base's deflections under the two rails (`TwoRailTrack::deflection`: w ± θ a, so w ± θ b_s =
/// mean ± (b_s/a) half-difference), to 1e-9 of the largest pressure; the left edge presses
/// harder than the right under the wheel (the slab rolls to the loaded side more than the
/// base); the mean of the two edges equals the level case's pressure, the one-rail track under
/// half the load (the symmetric part carries P/2 on each rail), to 1e-9. The same holds under a
/// one-sided trough where every point bears (the contact pattern: the bilateral support is
/// linear): the left edge, settled deeper, then presses more under self-weight too.
#[test]
fn one_sided_load_tilts_the_mortar() {
    let mut s = Scenario::default();
    s.settlement.pattern = Pattern::Contact;
    s.settlement.depth = 0.0;
    let t = s.track.clone();
    let xw = 60.8;
    let (two, f) = two_rail(&s, &[LEFT], &[xw], &[P]);
    let (_, level) = one_rail(&s, &[xw], &[0.5 * P]);
    let (a, b) = (0.5 * t.rail_spacing, t.slab_width);
    let k = t.mortar_stiffness / b;
    let scale = largest(&f.mortar[LEFT]).max(largest(&f.mortar[RIGHT]));
    let (mut law, mut mean) = (0.0f64, 0.0f64);
    for (i, &xi) in f.x().iter().enumerate() {
        if f.mortar[LEFT][i].is_nan() {
            continue;
        }
        let d = |r| two.deflection(Beam::Slab, r, xi) - two.deflection(Beam::Base, r, xi);
        let (dl, dr) = (d(LEFT), d(RIGHT));
        let (w, half) = (0.5 * (dl + dr), 0.5 * (dl - dr));
        law = law
            .max((f.mortar[LEFT][i] - k * (w + b / a * half)).abs())
            .max((f.mortar[RIGHT][i] - k * (w - b / a * half)).abs());
        mean = mean.max((0.5 * (f.mortar[LEFT][i] + f.mortar[RIGHT][i]) - level.mortar[i]).abs());
    }
    println!("law {:.1e}, mean {:.1e}", law / scale, mean / scale);
    assert!(law < 1e-9 * scale && mean < 1e-9 * scale, "{law} {mean}");
    // The nodes within a fastener bay of the wheel.
    let at = |r: usize| {
        f.x()
            .iter()
            .zip(&f.mortar[r])
            .filter(|(xi, v)| (**xi - xw).abs() <= t.fastener_spacing && v.is_finite())
            .fold(f64::MIN, |m, (_, v)| m.max(*v))
    };
    assert!(
        at(LEFT) > at(RIGHT) && at(RIGHT) > 0.0,
        "{} {}",
        at(LEFT),
        at(RIGHT)
    );
    // The one-sided trough, every point bearing.
    let mut s = Scenario::default();
    s.settlement.pattern = Pattern::Contact;
    s.settlement.cross_ratio = 1.0;
    let (_, f) = two_rail(&s, &[], &[], &[]);
    let (_, level) = one_rail(&s, &[], &[]);
    let scale = largest(&f.mortar[LEFT]);
    let mut mean = 0.0f64;
    let mut tilt = 0.0f64;
    for i in 0..f.x().len() {
        if f.mortar[LEFT][i].is_nan() {
            continue;
        }
        mean = mean.max((0.5 * (f.mortar[LEFT][i] + f.mortar[RIGHT][i]) - level.mortar[i]).abs());
        tilt = tilt.max(f.mortar[LEFT][i] - f.mortar[RIGHT][i]);
    }
    println!(
        "one-sided trough: mean {:.1e}, largest tilt {tilt:.0} Pa",
        mean / scale
    );
    assert!(mean < 1e-9 * scale, "{mean}");
    assert!(tilt > 1e-3 * scale, "{tilt}");
}

/// The base's torque against the torsion beam on an elastic rotational foundation (the
/// configuration of `tests/two_rails.rs`, where the base alone carries the torque T₀ = 2 P a of
/// equal and opposite loads ±P at one fastener and the subgrade alone resists it): T(x) =
/// G J θ′ = −sign(x) (T₀/2) e^{−λ|x|}, λ = √(k_θ / G J). Compared from 0.5 m to 3 m either side
/// (the mortar hands the fastener's torque to the base over the elements next to it, which
/// rounds the cusp at the load, as the roll's 1.26 % there): bound 2 % of T₀/2. The slabs'
/// torque at their free ends is zero: the recovery's equilibrium, to 1e-9 of T₀.
#[test]
fn base_torque_against_the_torsion_beam() {
    let s = torsion_beam();
    let t = s.track.clone();
    let x0 = t.fastener_x(2, 7);
    let p = 5e4;
    let (_, f) = two_rail(&s, &[LEFT, RIGHT], &[x0, x0], &[p, -p]);
    let a = 0.5 * t.rail_spacing;
    let applied = 2.0 * p * a;
    let gj = t.base_gj();
    let k_theta = roll_stiffness(&t);
    let lambda = (k_theta / gj).sqrt();
    let mut worst = 0.0f64;
    let nodes = f.x();
    for e in 0..nodes.len() - 1 {
        for (end, xe) in [(0, nodes[e]), (1, nodes[e + 1])] {
            let dx = xe - x0;
            if dx.abs() < 0.5 || dx.abs() > 3.0 {
                continue;
            }
            let expected = -dx.signum() * 0.5 * applied * (-lambda * dx.abs()).exp();
            worst = worst.max((f.base_torque[2 * e + end] - expected).abs());
        }
    }
    println!(
        "base torque: worst {:.2} % of T0/2",
        100.0 * worst / (0.5 * applied)
    );
    assert!(worst < 0.02 * 0.5 * applied, "{worst}");
    // The slabs' free ends: the first element of each slab at its left end, the last at its
    // right end.
    let mut ends = 0.0f64;
    for e in 0..nodes.len() - 1 {
        let (left, right) = (f.slab_torque[2 * e], f.slab_torque[2 * e + 1]);
        let before = e
            .checked_sub(1)
            .map_or(f64::NAN, |k| f.slab_torque[2 * k + 1]);
        let after = f.slab_torque.get(2 * e + 2).copied().unwrap_or(f64::NAN);
        if left.is_finite() && before.is_nan() {
            ends = ends.max(left.abs());
        }
        if right.is_finite() && after.is_nan() {
            ends = ends.max(right.abs());
        }
    }
    assert!(ends < 1e-9 * applied, "the slabs' ends: {ends}");
}

/// The two-rail passage's structural peaks and their static values (the roll car over the
/// default trough made one-sided, `settlement.cross_ratio = 1`, partial contact) on 2 and 4
/// against 8 elements per bay, within 2 % of the fine mesh's (the one-rail track's bound,
/// `tests/structure.rs`).
#[test]
fn two_rail_peaks_converge_with_the_mesh() {
    let run = |n: usize| {
        let mut s = Scenario::default();
        s.track.rails = 2;
        s.vehicle.model = VehicleModel::Roll;
        s.settlement.cross_ratio = 1.0;
        s.numerics.elements_per_bay = n;
        let mut c = Coupled::new(&s).expect("the one-sided trough on two rails");
        c.run(|_| {}).expect("passage").summary.structure
    };
    let fine = run(8);
    let coarse = [run(2), run(4)];
    for (i, k) in slabtrack::outputs::STRUCTURE_PEAKS.iter().enumerate() {
        println!(
            "{}: {:?} / static {:?}",
            k.value,
            [coarse[0].0[i].value, coarse[1].0[i].value, fine.0[i].value],
            [
                coarse[0].0[i].static_value,
                coarse[1].0[i].static_value,
                fine.0[i].static_value
            ]
        );
        assert!(
            fine.0[i].value.is_finite() && fine.0[i].static_value.is_finite(),
            "{}",
            k.value
        );
    }
    assert_peaks_within(&coarse[0], &fine, 0.02, "2 elements per bay");
    assert_peaks_within(&coarse[1], &fine, 0.02, "4 elements per bay");
}

/// The torque of the slab and the base, which the structure's columns do not carry: over a
/// trough level across the width it is zero (round-off, 1e-9 of a wheel load's lever P a), over
/// the one-sided default trough (`settlement.cross_ratio = 1`, partial contact) the base
/// twists, at rest under gravity alone and with the car's static wheel loads standing over the
/// trough (a bogie: two wheelsets at 58.75 and 61.25 m); printed as the largest St Venant shear
/// stress T / (J / t) of each, for the documentation.
#[test]
fn one_sided_trough_twists_the_slab_and_the_base() {
    use slabtrack::structure::StructureFields;
    let shear = |s: &Scenario, rails: &[usize], x: &[f64], loads: &[f64]| {
        let (_, f) = two_rail(s, rails, x, loads);
        let t = &s.track;
        [
            largest(&f.slab_torque) / t.slab_torsion_modulus(),
            largest(&f.base_torque) / t.base_torsion_modulus(),
        ]
    };
    let mut s = Scenario::default();
    s.track.rails = 2;
    let lever = P * 0.5 * s.track.rail_spacing;
    let x = [58.75, 58.75, 61.25, 61.25];
    let rails = [LEFT, RIGHT, LEFT, RIGHT];
    let p = s.vehicle.static_wheel_load();
    let level = shear(&s, &rails, &x, &[p; 4]);
    let torsion = s.track.base_torsion_modulus();
    assert!(
        level.iter().all(|&tau| tau * torsion < 1e-9 * lever),
        "level: {level:?}"
    );
    s.settlement.cross_ratio = 1.0;
    let rest = shear(&s, &[], &[], &[]);
    let loaded = shear(&s, &rails, &x, &[p; 4]);
    println!(
        "one-sided trough, torsional shear (slab, base): at rest {:.3} / {:.3} MPa, under the \
         standing bogie {:.3} / {:.3} MPa",
        rest[0] / 1e6,
        rest[1] / 1e6,
        loaded[0] / 1e6,
        loaded[1] / 1e6
    );
    assert!(rest[1] > 0.0 && loaded[1] > 0.0, "{rest:?} {loaded:?}");
    // The static state the passage reports is this track's at rest.
    let settled = StructureFields::at_rest(&s).expect("at rest");
    let f = settled.fields.two_rail_forces().expect("two rails");
    let at_rest = largest(&f.base_torque) / torsion;
    assert!(
        (at_rest - rest[1]).abs() <= 1e-9 * rest[1],
        "{at_rest} vs {}",
        rest[1]
    );
}

/// The envelopes along the track on two rails hold the passage's peaks: the largest over the
/// track of each band (over both rails or both edges; the slab's and the base's moments the
/// full section's, over twice the half track's section modulus) is the summary's peak, which
/// is the largest over the rows of the largest over the track — the same maximum taken in the
/// other order, so equal to round-off (1e-12) — for the slab, the base, the mortar, the
/// fastener force and the gap, over the one-sided trough.
#[test]
fn the_envelopes_hold_the_peaks_on_two_rails() {
    let mut s = Scenario::default();
    s.track.rails = 2;
    s.vehicle.model = VehicleModel::Roll;
    s.settlement.cross_ratio = 1.0;
    let mut c = Coupled::new(&s).expect("the one-sided trough on two rails");
    let peaks = c.run(|_| {}).expect("passage").summary.structure;
    let e = c.envelope().expect("the envelopes on two rails");
    let t = &s.track;
    let band = |b: &slabtrack::structure::Band, w: f64| {
        b.min
            .iter()
            .chain(&b.max)
            .filter(|v| v.is_finite())
            .fold(0.0f64, |m, v| m.max(v.abs()))
            / w
    };
    let peak = |name: &str| {
        let k = slabtrack::outputs::STRUCTURE_PEAKS
            .iter()
            .position(|p| p.value == name)
            .expect(name);
        peaks.0[k].value
    };
    let largest_of = |v: &[f64]| v.iter().fold(f64::MIN, |m, &x| m.max(x));
    for (what, from_envelope, from_rows) in [
        (
            "slab",
            band(&e.slab, 2.0 * t.slab_section_modulus()),
            peak("slab_stress_max_Pa"),
        ),
        (
            "base",
            band(&e.base, 2.0 * t.base_section_modulus()),
            peak("base_stress_max_Pa"),
        ),
        (
            "mortar",
            largest_of(&e.mortar.max),
            peak("mortar_pressure_max_Pa"),
        ),
        (
            "fastener",
            largest_of(&e.fastener.max),
            peak("fastener_force_max_N"),
        ),
        ("gap", largest_of(&e.gap.max), peak("void_gap_max_m")),
    ] {
        assert!(
            (from_envelope - from_rows).abs() <= 1e-12 * from_rows,
            "{what}: envelope {from_envelope}, rows {from_rows}"
        );
    }
    assert_eq!(e.updates(), s.passage_steps() as usize + 1);
}

/// The interface stress of the passage on two rails is the largest over the zone's points
/// along and across the width: over a trough level across it equals the one-rail passage's
/// (every point across a zone point bears alike, so each carries its share of the mean), to
/// 1e-9 of itself (the two passages agree to 1.2e-10 of their peaks, `tests/roll_passage.rs`);
/// over the one-sided trough it is finite and positive.
#[test]
fn the_interface_stress_on_two_rails() {
    let peak = |s: &Scenario| {
        let r = Coupled::new(s)
            .expect("a passage")
            .run(|_| {})
            .expect("passage");
        r.column("zone.subgrade_stress_max")
            .expect("the interface stress")
            .iter()
            .fold(f64::MIN, |m, &v| m.max(v))
    };
    let a = peak(&Scenario::default());
    let mut s = Scenario::default();
    s.track.rails = 2;
    s.vehicle.model = VehicleModel::Roll;
    let b = peak(&s);
    println!("interface stress: one rail {a} Pa, two rails {b} Pa");
    assert!(a > 0.0 && (a - b).abs() <= 1e-9 * a, "{a} vs {b}");
    s.settlement.cross_ratio = 1.0;
    let sided = peak(&s);
    println!("one-sided: {sided} Pa");
    assert!(sided.is_finite() && sided > 0.0, "{sided}");
}
