//! The track structure's internal forces (`slabtrack::fe::InternalForces`) against statics and
//! closed forms, through the public API: static equilibria of the finite-element track with
//! given wheel loads, no vehicle.

#[path = "support/peaks.rs"]
mod peaks;

use peaks::assert_peaks_within;
use slabtrack::fe::InternalForces;
use slabtrack::params::{GRAVITY, Scenario};
use slabtrack::system::System;
use slabtrack::{Discretization, Pattern};

/// The default wheel load, N.
const P: f64 = 70e3;

fn fe(system: &System) -> &slabtrack::fe::FeSystem {
    match system {
        System::Fe(f) => f,
        _ => panic!("the one-rail finite-element track"),
    }
}

/// The static state of `s` under `loads` at `x`, and its internal forces.
fn statics(s: &Scenario, x: &[f64], loads: &[f64]) -> (System, InternalForces) {
    let mut system = System::new(s, false, x.len());
    system
        .equilibrate_loads(x, loads)
        .expect("static equilibrium");
    let mut f = InternalForces::new(fe(&system));
    fe(&system).internal_forces(x, &mut f);
    (system, f)
}

fn flat(mut s: Scenario) -> Scenario {
    s.settlement.depth = 0.0;
    s.settlement.pattern = Pattern::Contact;
    s.numerics.discretization = Discretization::Fe;
    s
}

/// The largest |moment| at the nodes, N·m.
fn largest(m: &[f64]) -> f64 {
    m.iter()
        .filter(|v| v.is_finite())
        .fold(0.0, |a, v| a.max(v.abs()))
}

/// Statics of the whole track: the subgrade's reaction and the end supports of rail and base
/// carry the weights of rail, slabs and base and the wheel loads, to round-off (1e-9 of the
/// total: the factor's residual is of order 1e-14 relative, summed over ~400 nodes); the
/// fasteners carry what the wheels add to the rail, wheel by wheel far from the ends (a wheel
/// 60 m from the rail's supports sends them e^(-β 60) of its load, nothing); the two elements
/// at every node give the same moment (the recovery's equilibrium) to 1e-9 of the largest. For
/// the Euler and the Timoshenko rail (whose recovery takes its own element's end actions).
#[test]
fn statics_balance() {
    for (theory, pattern) in [
        slabtrack::RailTheory::Euler,
        slabtrack::RailTheory::Timoshenko,
    ]
    .into_iter()
    .flat_map(|t| [Pattern::Contact, Pattern::Gapped, Pattern::Partial].map(move |p| (t, p)))
    {
        let mut s = flat(Scenario::default());
        s.track.rail_theory = theory;
        s.settlement.depth = 0.02;
        s.settlement.pattern = pattern;
        let t = s.track.clone();
        let x = [58.3, 60.8];
        let (_, f) = statics(&s, &x, &[P, 1.1 * P]);
        let (_, f0) = statics(&s, &x, &[0.0, 0.0]);
        let weight = GRAVITY
            * (t.rail_mass * t.length()
                + t.slab_mass() * t.slab_length * t.slabs as f64
                + t.base_mass() * t.length());
        let total = weight + 2.1 * P;
        let carried = f.subgrade + f.supports.iter().flatten().sum::<f64>();
        assert!(
            (carried - total).abs() < 1e-9 * total,
            "{pattern}: {carried} vs {total}"
        );
        let added: f64 = f
            .fastener
            .iter()
            .zip(&f0.fastener)
            .map(|(a, b)| a - b)
            .sum();
        assert!(
            (added - 2.1 * P).abs() < 1e-9 * P,
            "{pattern}: fasteners {added} vs {}",
            2.1 * P
        );
        for (m, what) in [(&f.rail, "rail"), (&f.slab, "slab"), (&f.base, "base")] {
            assert!(
                f.mismatch < 1e-9 * largest(m).max(1.0),
                "{pattern} {what}: {}",
                f.mismatch
            );
        }
    }
}

/// The rail's moment under a static wheel against the beam on an elastic foundation,
/// M = P/(4β) with β = (k/(4EI))^(1/4) and the fasteners smeared, k = K_rs / spacing, on a
/// rigid substructure (slab, mortar, base and subgrade 10⁴ times stiffer than the pads). The
/// discrete supports make the moment depend on where the wheel stands: measured on this track,
/// 12.52 kN·m over a fastener, 14.89 kN·m mid-bay against P/(4β) = 14.06 kN·m, a ±8.7 %
/// spread about their mean (13.71 kN·m) that the smeared support cannot show; the closed form
/// is 2.6 % above the mean. So the test asks: the mid-bay moment agrees on 2, 4 and 8 elements
/// per bay to 1e-5 (measured 2.7e-6 from 2 to 8: the point load is exact between the nodes,
/// what moves is the distributed weight's share), and the closed form lies within 5 % of the
/// mean of the two, inside the discreteness band.
#[test]
fn rail_moment_against_the_elastic_foundation() {
    let mut s = flat(Scenario::default());
    s.track.mortar_stiffness = 1e11;
    s.track.subgrade_stiffness = 1e11;
    s.track.slab_e = 1e11;
    s.track.base_e = 1e11;
    let t = s.track.clone();
    let k = t.fastener_stiffness / t.fastener_spacing;
    let beta = (k / (4.0 * t.rail_ei)).powf(0.25);
    let closed = P / (4.0 * beta);
    let over = t.fastener_x(12, 3);
    let mid = over + 0.5 * t.fastener_spacing;
    let moment = |s: &Scenario, x: f64| {
        let (_, f) = statics(s, &[x], &[P]);
        f.rail_wheel[0]
    };
    let m_over = moment(&s, over);
    let m_mid = moment(&s, mid);
    let mut fine = Vec::new();
    for n in [2, 4, 8] {
        s.numerics.elements_per_bay = n;
        fine.push(moment(&s, mid));
    }
    println!(
        "P/(4β) = {closed:.1}, over a fastener {m_over:.1}, mid-bay {m_mid:.1}, by mesh {fine:?}"
    );
    for m in &fine {
        assert!((m / fine[2] - 1.0).abs() < 1e-5, "{fine:?}");
    }
    let mean = 0.5 * (m_over + m_mid);
    assert!((closed / mean - 1.0).abs() < 0.05, "{closed} vs {mean}");
    assert!(m_over < m_mid, "the mid-bay wheel bends the rail more");
}

/// A flat track fully supported under its own weight bends its slabs and its base only through
/// what is not uniform: the rail's weight reaching the slab at the fasteners (about 374 N each,
/// a moment of the order of P a / 8 ≈ 30 N·m), the joints and the simply supported base ends.
/// Away from the ends (10 m in) the slab's and the base's stresses stay below 20 kPa — a
/// thousandth of the concrete's flexural strength, where a 5 m void makes megapascals.
#[test]
fn flat_track_under_self_weight_barely_bends() {
    let s = flat(Scenario::default());
    let (system, f) = statics(&s, &[], &[]);
    let t = &s.track;
    let inner = |x: f64| x > 10.0 && x < system.length() - 10.0;
    let w_slab = t.slab_section_modulus();
    let w_base = t.base_section_modulus();
    let mut worst = (0.0f64, 0.0f64);
    for (i, &x) in f.x.iter().enumerate() {
        if inner(x) {
            if f.slab[i].is_finite() {
                worst.0 = worst.0.max(f.slab[i].abs() / w_slab);
            }
            worst.1 = worst.1.max(f.base[i].abs() / w_base);
        }
    }
    println!("flat track: slab {:.0} Pa, base {:.0} Pa", worst.0, worst.1);
    assert!(worst.0 < 20e3 && worst.1 < 20e3, "{worst:?}");
}

/// A void under the base of length L (a gapped trough deep enough that the base never reaches
/// it) with a stiff subgrade beyond: the section's moment at mid-span — rail, slab and base
/// each bend about their own axes, coupled by vertical springs only, so the section's moment is
/// the sum of the three — lies between the fixed–fixed beam's qL²/24 and the simply supported
/// beam's qL²/8 under the track's weight q per metre; on the default subgrade too, the base
/// carrying most of it (its EI is 4.4 times the slab's).
#[test]
fn base_over_a_void_within_the_beam_bounds() {
    for (k_g, wavelength) in [(1e11, 5.0), (2.85e8, 5.0), (2.85e8, 10.0)] {
        let mut s = flat(Scenario::default());
        s.track.subgrade_stiffness = k_g;
        s.settlement.pattern = Pattern::Gapped;
        s.settlement.depth = 0.1;
        s.settlement.wavelength = wavelength;
        s.settlement.start = 60.0 - 0.5 * wavelength;
        let t = s.track.clone();
        let (_, f) = statics(&s, &[], &[]);
        let q = GRAVITY
            * (t.rail_mass + t.slab_mass() * t.slab_length / t.slab_pitch() + t.base_mass());
        let i =
            f.x.iter()
                .enumerate()
                .min_by(|a, b| (a.1 - 60.0).abs().total_cmp(&(b.1 - 60.0).abs()))
                .unwrap()
                .0;
        let slab = if f.slab[i].is_finite() {
            f.slab[i]
        } else {
            0.0
        };
        let section = f.rail[i] + slab + f.base[i];
        let l2 = q * wavelength * wavelength;
        println!(
            "k_g {k_g:e}, L {wavelength}: section {section:.0} N·m (base {:.0}), qL²/24 {:.0}, qL²/8 {:.0}",
            f.base[i],
            l2 / 24.0,
            l2 / 8.0
        );
        assert!(section > l2 / 24.0 && section < l2 / 8.0, "{section}");
        assert!(f.base[i] > 0.6 * section, "the base carries most");
    }
}

/// Every structural peak of the default passage (L = 5 m, H = 15 mm, partial) and its static
/// value converge under mesh refinement and a halved time step: on 2 and 4 elements per bay
/// within 2 % of 8, and at Δt = 2.5e-4 s within 2 % of the default 5e-4 s. Measured: the base's
/// peak stress moves most, −0.55 % from 2 to 8 elements per bay (4.038 against 4.061 MPa), the
/// static slab stress −1.5 % (0.614 against 0.624 MPa: the peak sits at a node the finer mesh
/// moves), the fastener tension +0.27 % with the halved step; the rest below 0.15 %.
#[test]
fn peaks_converge_with_the_mesh_and_the_step() {
    let run = |n: usize, dt: f64| {
        let mut s = Scenario::default();
        s.numerics.elements_per_bay = n;
        s.numerics.dt = dt;
        let mut c = slabtrack::Coupled::new(&s).expect("default scenario");
        c.run(|_| {}).expect("passage").summary.structure
    };
    let fine = run(8, 5e-4);
    let default = run(2, 5e-4);
    assert_peaks_within(&default, &fine, 0.02, "2 elements per bay");
    assert_peaks_within(&run(4, 5e-4), &fine, 0.02, "4 elements per bay");
    assert_peaks_within(&run(2, 2.5e-4), &default, 0.02, "half the step");
    for (i, k) in slabtrack::outputs::STRUCTURE_PEAKS.iter().enumerate() {
        assert!(
            fine.0[i].value.is_finite() && fine.0[i].value >= 0.0,
            "{}",
            k.value
        );
    }
}

/// The void under a deep gapped trough is the trough less its shallow edges, where the base's
/// own sag (about a millimetre) reaches below the settled surface: between 80 % and 100 % of
/// L = 5 m; the largest gap the depth less the base's deflection at the trough's centre to
/// 3e-5 m (no zone point sits at the centre: the nearest is 25 mm from it, where the cosine
/// surface is 2.5e-5 m shallower); two such troughs 10 m apart give two voids, not one of twice
/// the length.
#[test]
fn the_void_under_a_deep_trough() {
    let mut s = flat(Scenario::default());
    s.settlement.pattern = Pattern::Gapped;
    s.settlement.depth = 0.1;
    s.settlement.start = 57.5;
    let void = |s: &Scenario| {
        let (system, _) = statics(s, &[], &[]);
        let mut fields = slabtrack::structure::StructureFields::new(&system, s);
        let mut out = [0.0; slabtrack::structure::COLUMNS];
        fields.update(&system, &[], &mut out);
        let centre = system.point(60.0);
        let u = system.field_at(&centre, slabtrack::state::Beam::Base, &system.state().q);
        (
            out[slabtrack::structure::COLUMNS - 2],
            out[slabtrack::structure::COLUMNS - 1],
            u,
        )
    };
    let (length, gap, u) = void(&s);
    println!("void {length} m, gap {gap} m, base at the centre {u} m");
    assert!(length > 4.0 && length <= 5.0, "{length}");
    assert!((gap - (0.1 - u)).abs() < 3e-5, "{gap} vs {}", 0.1 - u);
    s.settlement.troughs.push(slabtrack::params::Trough {
        wavelength: 5.0,
        depth: 0.1,
        start: 72.5,
    });
    let (two, _, _) = void(&s);
    assert!((two - length).abs() < 0.2, "{two} vs {length}");
}

/// The static state of a passage (the summary's `static_…`, `envelope.csv`'s static curves) is
/// the settled track at rest under gravity alone, before the train arrives
/// (`StructureFields::at_rest`), not the first row, where the vehicle already stands on the
/// rail. Checks: on a flat track its slab and base stresses are the flat track's self-weight
/// statics above (`statics` without wheels, a system built apart from the passage's) to 1e-9;
/// on the default trough the subgrade and the end supports carry the weights to 1e-9 and the
/// fasteners the rail's weight less what the rail's end supports take, to 1e-9; the static base
/// stress over the default trough is below the passage's peak; and the static rail and fastener
/// peaks carry no wheel (the rail's stress far below the 46.7 MPa under a standing wheel).
#[test]
fn the_static_state_is_gravity_alone() {
    let summary = |s: &Scenario, whole: bool| {
        let mut c = slabtrack::Coupled::new(s).expect("scenario");
        let mut summary = slabtrack::summary::Summary::default();
        c.run_into(
            &mut summary,
            |_| {
                if whole {
                    std::ops::ControlFlow::Continue(())
                } else {
                    std::ops::ControlFlow::Break(())
                }
            },
            |_| {},
        )
        .expect("passage");
        summary.structure
    };
    let s = flat(Scenario::default());
    let (system, f) = statics(&s, &[], &[]);
    let t = &s.track;
    let largest_stress = |m: &[f64], w: f64| largest(m) / w;
    let flat_peaks = summary(&s, false);
    for (key, want) in [
        (
            "slab_stress_max_Pa",
            largest_stress(&f.slab, t.slab_section_modulus()),
        ),
        (
            "base_stress_max_Pa",
            largest_stress(&f.base, t.base_section_modulus()),
        ),
    ] {
        let got = flat_peaks.get(key).unwrap().static_value;
        println!("flat track at rest: {key} {got:.1} Pa");
        assert!((got - want).abs() <= 1e-9 * want, "{key}: {got} vs {want}");
    }
    drop(system);

    let s = Scenario::default();
    let rest = slabtrack::structure::StructureFields::at_rest(&s).expect("at rest");
    let row = rest.row;
    let r = rest.fields.forces().expect("finite elements");
    let weight = GRAVITY
        * (t.rail_mass * t.length()
            + t.slab_mass() * t.slab_length * t.slabs as f64
            + t.base_mass() * t.length());
    let carried = r.subgrade + r.supports.iter().flatten().sum::<f64>();
    assert!(
        (carried - weight).abs() < 1e-9 * weight,
        "{carried} vs {weight}"
    );
    let rail = GRAVITY * t.rail_mass * t.length() - r.supports[0].iter().sum::<f64>();
    let fasteners: f64 = r.fastener.iter().sum();
    assert!(
        (fasteners - rail).abs() < 1e-9 * rail,
        "{fasteners} vs {rail}"
    );
    let peaks = summary(&s, true);
    for (i, k) in slabtrack::outputs::STRUCTURE_PEAKS.iter().enumerate() {
        let j = slabtrack::outputs::STRUCTURE
            .iter()
            .position(|o| o.name == k.column)
            .unwrap();
        assert_eq!(peaks.0[i].static_value, row[j], "{}", k.static_value);
    }
    let base = peaks.get("base_stress_max_Pa").unwrap();
    let rail = peaks.get("rail_stress_max_Pa").unwrap();
    println!(
        "default trough: base at rest {:.3} MPa at {:.2} m, passage {:.3} MPa; rail at rest {:.2} MPa",
        base.static_value / 1e6,
        base.static_x,
        base.value / 1e6,
        rail.static_value / 1e6
    );
    assert!(base.static_value < base.value, "{base:?}");
    assert!(rail.static_value < 0.25 * rail.value, "{rail:?}");
}

/// The modal and the finite-element track agree on the moments both represent: a static wheel
/// of 70 kN at x = 60 m on the flat default track and a gapped 5 m void under self-weight, each
/// solved in both discretizations, the finite elements on 8 elements per bay (converged to
/// 2.7e-6, above), the moments compared at the same points.
///
/// - The rail's moment under the wheel converges slowly with the rail's modes, its error
///   roughly halving as they double (the series of a point load's moment falls as 1/k²):
///   measured −11.8 % on the default 480 modes, −6.6 % on 960, −3.8 % on 1 920, −1.7 % on
///   3 840. Required: the error shrinks with every doubling and is within 2.5 % on 3 840.
/// - The base's moment there depends on the base's modes: −5.2 % on the default 120, +0.17 %
///   on 480 (with 12 slab modes); over the void −2.6 % on 120, −0.11 % on 480. Required on
///   480: within 0.5 %.
/// - The slab's moment under the wheel is not represented: a slab's few free–free modes (4 by
///   default, at most 12) cannot bend it between its fasteners, and the modal slab's moment at
///   the fastener next to the wheel is 91 % (4 modes) and 66 % (12 modes) below the finite
///   elements'. Required only that it is below them.
#[test]
fn modal_moments_against_the_finite_elements() {
    let state = |s: &Scenario, x: &[f64], loads: &[f64]| {
        let mut system = System::new(s, false, x.len());
        system
            .equilibrate_loads(x, loads)
            .expect("static equilibrium");
        let mut fields = slabtrack::structure::StructureFields::new(&system, s);
        let mut out = [0.0; slabtrack::structure::COLUMNS];
        fields.update(&system, x, &mut out);
        fields.forces().expect("internal forces").clone()
    };
    let at = |f: &InternalForces, m: &[f64], x: f64| {
        let i =
            f.x.iter()
                .enumerate()
                .min_by(|a, b| (a.1 - x).abs().total_cmp(&(b.1 - x).abs()))
                .unwrap()
                .0;
        (f.x[i], m[i])
    };
    let modal = |s: &Scenario, rail: usize, slab: usize, base: usize| {
        let mut s = s.clone();
        s.numerics.discretization = Discretization::Modal;
        s.numerics.rail_modes = rail;
        s.numerics.slab_modes = slab;
        s.numerics.base_modes = base;
        s
    };
    let error = |a: f64, b: f64| a / b - 1.0;
    let mut wheel = flat(Scenario::default());
    wheel.numerics.elements_per_bay = 8;
    let x = [60.0];
    let fe = state(&wheel, &x, &[P]);
    let (xb, fe_base) = at(&fe, &fe.base, 60.0);
    let (xs, fe_slab) = at(&fe, &fe.slab, 60.0);
    let mut last = f64::INFINITY;
    for modes in [480, 960, 1920, 3840] {
        let m = state(&modal(&wheel, modes, 4, 120), &x, &[P]);
        let e = error(m.rail_wheel[0], fe.rail_wheel[0]);
        println!(
            "{modes} rail modes: rail {:.1} N·m against {:.1} ({:+.2} %)",
            m.rail_wheel[0],
            fe.rail_wheel[0],
            100.0 * e
        );
        assert!(e.abs() < last, "{modes}: {e}");
        last = e.abs();
        let (xm, slab) = at(&m, &m.slab, xs);
        assert_eq!(xm, xs);
        assert!(slab.abs() < fe_slab.abs(), "slab {slab} vs {fe_slab}");
    }
    assert!(last < 0.025, "{last}");
    let m = state(&modal(&wheel, 480, 12, 480), &x, &[P]);
    let (xm, base) = at(&m, &m.base, xb);
    assert_eq!(xm, xb);
    let (_, slab) = at(&m, &m.slab, xs);
    println!(
        "480 base modes: base {base:.1} against {fe_base:.1} N·m ({:+.2} %); 12 slab modes: slab {slab:.1} against {fe_slab:.1} ({:+.1} %)",
        100.0 * error(base, fe_base),
        100.0 * error(slab, fe_slab)
    );
    assert!(error(base, fe_base).abs() < 0.005);
    assert!(slab.abs() < fe_slab.abs(), "slab {slab} vs {fe_slab}");

    let mut void = flat(Scenario::default());
    void.settlement.pattern = Pattern::Gapped;
    void.settlement.depth = 0.1;
    void.settlement.start = 57.5;
    void.numerics.elements_per_bay = 8;
    let fe = state(&void, &[], &[]);
    let (xb, fe_base) = at(&fe, &fe.base, 60.0);
    let m = state(&modal(&void, 480, 4, 480), &[], &[]);
    let (_, base) = at(&m, &m.base, xb);
    println!(
        "void: base {base:.1} against {fe_base:.1} N·m ({:+.2} %)",
        100.0 * error(base, fe_base)
    );
    assert!(error(base, fe_base).abs() < 0.005);
}

/// The structure outputs a track defers (`TrackSim::outputs_deferred`) are those `outputs`
/// gives, bit for bit, whether they are asked for after the advance, after a failed advance or
/// after a method that changes the state, and NaN once a later advance has succeeded.
#[test]
fn deferred_structure_outputs_are_the_eager_ones() {
    use slabtrack::{TrackSim, WheelInput};
    let s = Scenario::default();
    let n = s.vehicle.n_wheels();
    let (mut eager, mut lazy) = (
        TrackSim::new(&s, n).expect("default scenario"),
        TrackSim::new(&s, n).expect("default scenario"),
    );
    let mut wheels: Vec<WheelInput> = (0..n)
        .map(|k| WheelInput {
            x: s.vehicle.x0 - s.vehicle.wheel_offset(k),
            z: 1e-3,
            vz: 0.0,
        })
        .collect();
    eager.equilibrate(&wheels).expect("static start");
    lazy.equilibrate(&wheels).expect("static start");
    let vx = vec![s.vehicle.speed; n];
    let dt = s.numerics.dt;
    let (mut jf, mut jr) = (vec![0.0; n * n], vec![0.0; n * n]);
    for i in 0..40 {
        for w in &mut wheels {
            w.x += s.vehicle.speed * dt;
        }
        eager.advance(&wheels, &vx, dt).expect("advance");
        lazy.advance(&wheels, &vx, dt).expect("advance");
        let want = eager.outputs().structure;
        let got = lazy.outputs_deferred();
        assert!(got.structure.iter().all(|v| v.is_nan()), "deferred: NaN");
        match i % 4 {
            // A failed advance leaves the state, and the deferred outputs, as they were.
            1 => assert!(lazy.advance(&wheels, &vx, -dt).is_err()),
            // The Jacobian may use the state's workspaces: the outputs are computed first.
            2 => lazy
                .force_jacobian(&wheels, &mut jf, &mut jr)
                .expect("Jacobian"),
            3 => continue,
            _ => {}
        }
        let got = lazy.deferred_structure();
        for (j, (a, b)) in want.iter().zip(got).enumerate() {
            assert_eq!(a.to_bits(), b.to_bits(), "step {i}, column {j}: {a} vs {b}");
        }
    }
    // Dropped by the advance after them: they were the state's before it.
    lazy.advance(&wheels, &vx, dt).expect("advance");
    assert!(lazy.deferred_structure().iter().all(|v| v.is_nan()));
}
