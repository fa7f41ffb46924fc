//! The assembled track against closed forms and independent computations, through the public
//! API. The parts (beams, elements, the modal assembly, the modal interface solver) are tested
//! beside their code: `modal::beams`, `fe::mesh`, `modal::assembly`, `modal::interface`.

// Index loops mirror the matrix notation of the equations.
#![allow(clippy::needless_range_loop)]

use faer::Mat;
use faer::linalg::solvers::Solve;
use slabtrack::params::Scenario;
use slabtrack::{TrackSim, WheelInput};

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
