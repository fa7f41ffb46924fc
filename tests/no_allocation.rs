//! The time step allocates nothing: the monolithic step and the track's advance (what the
//! SlabTrack FMU's doStep runs) are counted by a global allocator after a warm-up step (the first
//! step of a step size factors the matrix, which allocates once, unless the system factored it
//! ahead, as `Coupled` does at the start).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use slabtrack::contact::WheelSpring;
use slabtrack::{Coupled, RailMotion, Scenario, TrackSim, VehicleSim, WheelInput};

struct Counting;

thread_local! {
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: every call is forwarded to the system allocator; the counter is a const-initialised
// thread-local that allocates nothing itself.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        COUNT.with(|c| c.set(c.get() + 1));
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        COUNT.with(|c| c.set(c.get() + 1));
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations() -> usize {
    COUNT.with(Cell::get)
}

/// The first monolithic step allocates nothing either: it used to factor the step's effective
/// matrix (allocating it) and so cost four steps; `Coupled` now factors it at the start.
#[test]
fn the_first_step_of_a_passage_does_not_allocate() {
    let s = Scenario::default();
    let mut coupled = Coupled::new(&s).expect("default scenario");
    coupled.equilibrate().expect("static start");
    let before = allocations();
    coupled.step().expect("first step");
    assert_eq!(allocations() - before, 0, "allocations in the first step");
}

/// 200 monolithic steps of the default (partial) case, 200 track advances with prescribed
/// wheels and 200 vehicle advances with prescribed forces: no allocation in any.
#[test]
fn steps_do_not_allocate() {
    let s = Scenario::default();
    let mut coupled = Coupled::new(&s).expect("default scenario");
    coupled.equilibrate().expect("static start");
    coupled.step().expect("warm-up step");
    let before = allocations();
    for _ in 0..200 {
        coupled.step().expect("step");
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations in 200 monolithic steps"
    );

    let n = s.vehicle.n_wheels();
    let mut track = TrackSim::new(&s, n).expect("default scenario");
    let mut wheels: Vec<WheelInput> = (0..n)
        .map(|k| WheelInput {
            x: s.vehicle.x0 - s.vehicle.wheel_offset(k),
            z: 1e-3,
            vz: 0.0,
        })
        .collect();
    track.equilibrate(&wheels).expect("static start");
    let vx = vec![s.vehicle.speed; n];
    let dt = s.numerics.dt;
    track.advance(&wheels, &vx, dt).expect("warm-up step");
    let before = allocations();
    for _ in 0..200 {
        for w in &mut wheels {
            w.x += s.vehicle.speed * dt;
        }
        track.advance(&wheels, &vx, dt).expect("advance");
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations in 200 track advances"
    );
    // The envelopes along the track folded at every advance, as SlabTrack does with
    // `envelope.file` set.
    assert!(track.keep_envelope(), "the finite-element track keeps them");
    track.fold_envelope();
    let before = allocations();
    for _ in 0..200 {
        for w in &mut wheels {
            w.x += s.vehicle.speed * dt;
        }
        track.advance(&wheels, &vx, dt).expect("advance");
        track.fold_envelope();
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations in 200 track advances with the envelopes folded"
    );
    assert_eq!(track.envelope().map(|e| e.updates()), Some(201));

    let mut vehicle = VehicleSim::new(&s).expect("default scenario");
    vehicle.equilibrate(&vec![1e-3; n]);
    let forces = vec![s.vehicle.static_wheel_load(); n];
    vehicle.advance(&forces, dt).expect("warm-up step");
    let before = allocations();
    for _ in 0..200 {
        vehicle.advance(&forces, dt).expect("advance");
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations in 200 vehicle advances"
    );
}

/// 200 monolithic steps of the default case with the Timoshenko rail: no allocation.
#[test]
fn timoshenko_rail_steps_do_not_allocate() {
    let mut s = Scenario::default();
    s.track.rail_theory = slabtrack::RailTheory::Timoshenko;
    let mut coupled = Coupled::new(&s).expect("a valid scenario");
    coupled.equilibrate().expect("static start");
    coupled.step().expect("warm-up step");
    let before = allocations();
    for _ in 0..200 {
        coupled.step().expect("step");
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations in 200 monolithic steps, Timoshenko rail"
    );
}

/// The force coupling's steps: 200 track advances under given wheel forces with the outputs
/// the SlabTrack FMU reads after each (surface, its velocity, the compliance) and 200 vehicle
/// advances on its own contact law over a moving rail: no allocation in any.
#[test]
fn force_coupling_steps_do_not_allocate() {
    let s = Scenario::default();
    let n = s.vehicle.n_wheels();
    let mut track = TrackSim::new(&s, n).expect("default scenario");
    let mut x: Vec<f64> = (0..n)
        .map(|k| s.vehicle.x0 - s.vehicle.wheel_offset(k))
        .collect();
    let p = vec![s.vehicle.static_wheel_load(); n];
    let mut z_eq = vec![0.0; n];
    track
        .equilibrate_loads(&x, &p, &mut z_eq)
        .expect("static start");
    let vx = vec![s.vehicle.speed; n];
    let dt = s.numerics.dt;
    let mut c = vec![0.0; n * n];
    let mut rail = vec![0.0; n];
    track.advance_forces(&x, &vx, &p, dt).expect("warm-up step");
    track.compliance(&x, &mut c).expect("compliance");
    let before = allocations();
    for _ in 0..200 {
        for (x, v) in x.iter_mut().zip(&vx) {
            *x += v * dt;
        }
        track.advance_forces(&x, &vx, &p, dt).expect("advance");
        for k in 0..n {
            rail[k] = track.surface_under(k, x[k]) + track.surface_velocity(k, x[k], vx[k]);
        }
        track.compliance(&x, &mut c).expect("compliance");
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations in 200 track advances under forces"
    );

    let mut vehicle = VehicleSim::new(&s).expect("default scenario");
    let law = WheelSpring::new(
        s.track.contact_law,
        s.track.contact_stiffness,
        s.track.wheel_radius,
    );
    let rail = vec![1e-3; n];
    let rate = vec![1e-3; n];
    vehicle.equilibrate(&rail);
    let mut forces = vec![0.0; n];
    let motion = RailMotion {
        z0: &rail,
        rate: &rate,
    };
    vehicle
        .advance_on_rail(motion, &law, dt, &mut forces)
        .expect("warm-up step");
    let before = allocations();
    for _ in 0..200 {
        vehicle
            .advance_on_rail(motion, &law, dt, &mut forces)
            .expect("advance");
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations in 200 vehicle advances on the rail"
    );
}

/// The roll car's steps (given forces, and its own contact over a moving rail, with the
/// outputs the RailVehicle FMU reads) allocate nothing either.
#[test]
fn roll_car_steps_do_not_allocate() {
    let mut s = Scenario::default();
    s.vehicle.model = slabtrack::VehicleModel::Roll;
    let n = s.vehicle.n_wheels();
    assert_eq!(n, 8);
    let dt = s.numerics.dt;
    let mut vehicle = VehicleSim::new(&s).expect("a roll car");
    let mut out = vehicle.outputs();
    let forces: Vec<f64> = (0..n)
        .map(|k| s.vehicle.static_wheel_load() + if k % 2 == 0 { 1e3 } else { -1e3 })
        .collect();
    vehicle.advance(&forces, dt).expect("warm-up step");
    let law = WheelSpring::new(
        s.track.contact_law,
        s.track.contact_stiffness,
        s.track.wheel_radius,
    );
    let rail: Vec<f64> = (0..n).map(|k| 1e-3 * k as f64).collect();
    let rate = vec![1e-3; n];
    let mut contact = vec![0.0; n];
    let motion = RailMotion {
        z0: &rail,
        rate: &rate,
    };
    vehicle
        .advance_on_rail(motion, &law, dt, &mut contact)
        .expect("warm-up step");
    let before = allocations();
    for _ in 0..200 {
        vehicle.advance(&forces, dt).expect("advance");
        vehicle
            .advance_on_rail(motion, &law, dt, &mut contact)
            .expect("advance");
        vehicle.outputs_into(&mut out);
        let _ = vehicle.wheel(7);
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations in 200 roll-car steps"
    );
}

/// 200 steps of the two-rail track over a one-sided trough (partial contact, the zone's points
/// bearing differently across the width) under unequal rail loads, with the compliance at the
/// wheels after each: no allocation.
#[test]
fn two_rail_steps_do_not_allocate() {
    use slabtrack::fe::TwoRailTrack;
    let mut s = Scenario::default();
    s.track.rails = 2;
    s.settlement.depth = 0.0075;
    s.settlement.cross_ratio = 1.0;
    let numerics = s.numerics.resolved(&s.track);
    let n = 2 * s.vehicle.n_wheels();
    let rails: Vec<usize> = (0..n).map(|k| k % 2).collect();
    let mut track =
        TwoRailTrack::new(&s.track, &s.settlement, &numerics, &rails).expect("two rails");
    let mut x: Vec<f64> = (0..n)
        .map(|k| 50.0 - s.vehicle.wheel_offset(k / 2))
        .collect();
    let p: Vec<f64> = (0..n)
        .map(|k| s.vehicle.static_wheel_load() * if k % 2 == 0 { 1.2 } else { 0.8 })
        .collect();
    track.equilibrate_loads(&x, &p).expect("static start");
    let dt = s.numerics.dt;
    let v = s.vehicle.speed;
    let mut c = vec![0.0; n * n];
    track.step_loads(dt, &x, &p).expect("warm-up step");
    track
        .load_compliance(Some(dt), &x, &mut c)
        .expect("compliance");
    let before = allocations();
    for _ in 0..200 {
        for x in x.iter_mut() {
            *x += v * dt;
        }
        track.step_loads(dt, &x, &p).expect("step");
        track
            .load_compliance(Some(dt), &x, &mut c)
            .expect("compliance");
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations in 200 two-rail steps"
    );
}

/// Streams the passage of `s` through `Coupled::run_into`, reading `column` of every row, and
/// asserts that nothing allocates from the third row on; returns its summary.
fn stream_without_allocating(s: &Scenario, column: usize) -> slabtrack::Summary {
    let steps = s.passage_steps() as usize;
    let mut coupled = Coupled::new(s).expect("a valid scenario");
    let mut summary = slabtrack::Summary::default();
    let mut rows = 0usize;
    let mut at_row_2 = 0usize;
    let mut checksum = 0.0;
    coupled
        .run_into(
            &mut summary,
            |row| {
                checksum += row[column];
                rows += 1;
                if rows == 3 {
                    at_row_2 = allocations();
                }
                std::ops::ControlFlow::Continue(())
            },
            |_| {},
        )
        .expect("passage");
    let after = allocations();
    assert_eq!(rows, steps + 1, "the static row and every step");
    assert!(checksum.is_finite());
    assert_eq!(after - at_row_2, 0, "allocations in rows 3 to {rows}");
    summary
}

/// A whole passage streamed through `Coupled::run_into` (what `slabtrack solve` runs, its sink
/// writing each row to disk) allocates nothing from the third row on: the memory of a run does
/// not grow with its length (rows used to be kept in memory until the end).
#[test]
fn a_streamed_passage_does_not_allocate_per_row() {
    let s = Scenario::default();
    let summary = stream_without_allocating(&s, 1);
    assert_eq!(summary.steps, s.passage_steps() as usize);
}

/// The roll car's passage on two rails over a one-sided trough (partial contact, the left edge
/// settled twice the default depth, the right edge not: zone points bear on one side only and
/// couple the two chains), streamed through `Coupled::run_into`: nothing allocates from the
/// third row on.
#[test]
fn a_two_rail_passage_does_not_allocate_per_row() {
    let mut s = Scenario::default();
    s.track.rails = 2;
    s.vehicle.model = slabtrack::params::VehicleModel::Roll;
    s.settlement.cross_ratio = 1.0;
    stream_without_allocating(&s, 4);
}

/// The force-coupled track on two rails (SlabTrackForceTwoRail) over a one-sided trough: 100
/// advances under given forces, each with the outputs deferred and then read, the structure's
/// among them, and the envelopes folded: no allocation.
#[test]
fn two_rail_force_coupling_outputs_do_not_allocate() {
    let mut s = Scenario::default();
    s.track.rails = 2;
    s.settlement.cross_ratio = 1.0;
    let n = 8;
    let mut track = TrackSim::new_forces(&s, n).expect("two rails");
    let mut x: Vec<f64> = (0..n)
        .map(|k| s.vehicle.x0 - s.vehicle.wheel_offset(k / 2))
        .collect();
    let p = vec![s.vehicle.static_wheel_load(); n];
    let mut z_eq = vec![0.0; n];
    track
        .equilibrate_loads(&x, &p, &mut z_eq)
        .expect("static start");
    assert!(track.keep_envelope(), "the two-rail track keeps them");
    track.fold_envelope();
    let vx = vec![s.vehicle.speed; n];
    let dt = s.numerics.dt;
    track.advance_forces(&x, &vx, &p, dt).expect("warm-up step");
    let mut checksum = track.outputs().structure[0];
    let before = allocations();
    for _ in 0..100 {
        for (x, v) in x.iter_mut().zip(&vx) {
            *x += v * dt;
        }
        track.advance_forces(&x, &vx, &p, dt).expect("advance");
        let out = track.outputs_deferred();
        checksum += out.max_gap + track.deferred_structure()[0];
        track.fold_envelope();
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations in 100 two-rail advances with the structure and the envelopes"
    );
    assert!(checksum.is_finite(), "{checksum}");
    assert_eq!(track.envelope().map(|e| e.updates()), Some(101));
}
