//! The RailVehicle FMU through its C interface (the exported functions, called directly).
#![allow(non_snake_case)]
#![allow(
    clippy::undocumented_unsafe_blocks,
    reason = "each block calls an exported C function with pointers to the test's own locals, or with bad pointers on purpose: what the pointers are is the test"
)]

use railvehicle_fmu::*;
use slabtrack_fmi_export::types::*;
use slabtrack_fmi_export::{FmiVersion, description};
use std::ffi::{CString, c_char};
use std::ptr::{null, null_mut};

fn instantiate() -> fmi3Instance {
    let token = CString::new(description::token::<RailVehicleModel>(
        FmiVersion::Fmi3,
        &Config::with_wheels(4),
    ))
    .unwrap();
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"car".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            null_mut(),
            None,
            None,
        )
    };
    assert!(!c.is_null());
    c
}

fn step(c: fmi3Instance, t: f64, h: f64) -> i32 {
    let (mut a, mut b, mut e, mut last) = (0u8, 0u8, 0u8, 0.0);
    unsafe { fmi3DoStep(c, t, h, 0, &mut a, &mut b, &mut e, &mut last) }
}

fn z(c: fmi3Instance) -> Vec<u64> {
    let vrs: Vec<u32> = (0..4).map(|k| wheel_vr(k, WheelVar::Z)).collect();
    let mut out = [0.0; 4];
    assert_eq!(
        unsafe { fmi3GetFloat64(c, vrs.as_ptr(), 4, out.as_mut_ptr(), 4) },
        OK
    );
    out.iter().map(|x| x.to_bits()).collect()
}

fn run(c: fmi3Instance, from: usize, n: usize) -> Vec<u64> {
    let mut out = Vec::new();
    for i in from..from + n {
        let f: Vec<f64> = (0..4)
            .map(|k| 76e3 + 1e3 * ((i + k) as f64).sin())
            .collect();
        let vrs: Vec<u32> = (0..4).map(|k| wheel_vr(k, WheelVar::F)).collect();
        assert_eq!(
            unsafe { fmi3SetFloat64(c, vrs.as_ptr(), 4, f.as_ptr(), 4) },
            OK
        );
        // The first step's forces are not the static load: the start check warns.
        let expected = if i == 0 { WARNING } else { OK };
        assert_eq!(step(c, i as f64 * 1e-3, 1e-3), expected);
        out.extend(z(c));
    }
    out
}

#[test]
fn seats_steps_rolls_back_and_refuses_bad_calls() {
    let c = instantiate();
    unsafe {
        assert_eq!(step(c, 0.0, 1e-3), ERROR);
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(
            fmi3SetFloat64(c, &wheel_vr(0, WheelVar::F), 1, &f64::NAN, 1),
            ERROR
        );
        assert_eq!(
            fmi3SetFloat64(c, &wheel_vr(0, WheelVar::Z), 1, &0.0, 1),
            ERROR
        );
        assert_eq!(fmi3ExitInitializationMode(c), OK);
        run(c, 0, 3);
        let mut s: fmi3FMUState = null_mut();
        assert_eq!(fmi3GetFMUState(c, &mut s), OK);
        let first = run(c, 3, 10);
        assert_eq!(fmi3SetFMUState(c, s), OK);
        assert_eq!(run(c, 3, 10), first);
        let mut size = 0;
        assert_eq!(fmi3SerializedFMUStateSize(c, s, &mut size), OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(fmi3SerializeFMUState(c, s, bytes.as_mut_ptr(), size), OK);
        let g = instantiate();
        let mut s2: fmi3FMUState = null_mut();
        assert_eq!(
            fmi3DeserializeFMUState(g, bytes.as_ptr(), size, &mut s2),
            OK
        );
        assert_eq!(fmi3SetFMUState(g, s2), OK);
        assert_eq!(run(g, 3, 10), first);
        assert_eq!(fmi3FreeFMUState(c, &mut s), OK);
        assert_eq!(fmi3FreeFMUState(g, &mut s2), OK);
        assert_eq!(step(c, 99.0, 1e-3), ERROR);
        assert_eq!(step(null_mut(), 0.0, 1e-3), ERROR);
        fmi3FreeInstance(g);
        fmi3FreeInstance(c);
        let _: *const c_char = fmi3GetVersion();
    }
}

fn get(c: fmi3Instance, vr: u32) -> f64 {
    let mut y = f64::NAN;
    assert_eq!(unsafe { fmi3GetFloat64(c, &vr, 1, &mut y, 1) }, OK);
    y
}

/// `initialization = static_load` (default) seats the wheels on a rigid rail whatever
/// `wheel[k].rail_z` says: z = P / K_H, the closed form of a wheel on its Hertz spring (to the
/// round-off of the seating solve, 1e-10 of the carbody's 0.39 m); `coupled` seats them on
/// rail_z, z = rail_z + P / K_H. `vehicle.static_wheel_load` is the statically determinate load
/// P = g (m_c / 4 + m_b / 2 + m_w). A first step under the static loads returns OK; one where a
/// force differs from P by 1e-6 of P or more returns Warning, once.
#[test]
fn seats_on_a_rigid_rail_reports_its_load_and_checks_the_first_forces() {
    let s = slabtrack::Scenario::default();
    let v = &s.vehicle;
    let p =
        slabtrack::params::GRAVITY * (v.carbody_mass / 4.0 + v.bogie_mass / 2.0 + v.wheelset_mass);
    let zs = p / s.track.contact_stiffness;
    let tol = 1e-10 * 0.39;
    let forces = |c: fmi3Instance, f: [f64; 4]| {
        let vrs: Vec<u32> = (0..4).map(|k| wheel_vr(k, WheelVar::F)).collect();
        assert_eq!(
            unsafe { fmi3SetFloat64(c, vrs.as_ptr(), 4, f.as_ptr(), 4) },
            OK
        );
    };
    for (initialization, seat) in [(1i64, 0.0), (2, 1e-3)] {
        let c = instantiate();
        unsafe {
            assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(
                fmi3SetInt64(c, &VR_INITIALIZATION, 1, &initialization, 1),
                OK
            );
            for k in 0..4 {
                assert_eq!(
                    fmi3SetFloat64(c, &wheel_vr(k, WheelVar::RailZ), 1, &1e-3, 1),
                    OK
                );
            }
            let load = get(c, VR_STATIC_LOAD);
            assert!((load / p - 1.0).abs() < 1e-12, "{load} vs {p}");
            for k in 0..4 {
                let z = get(c, wheel_vr(k, WheelVar::Z));
                assert!((z - (seat + zs)).abs() < tol, "wheel {k}: {z}");
            }
            assert_eq!(fmi3ExitInitializationMode(c), OK);
            forces(c, [load; 4]);
            assert_eq!(step(c, 0.0, 1e-3), OK);
            fmi3FreeInstance(c);
        }
    }
    let c = instantiate();
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi3ExitInitializationMode(c), OK);
        forces(c, [p, p * (1.0 - 2e-6), p, p]);
        assert_eq!(step(c, 0.0, 1e-3), WARNING);
        assert_eq!(step(c, 1e-3, 1e-3), OK, "the check is made once");
        fmi3FreeInstance(c);
    }
}

#[test]
fn committed_model_descriptions_match_the_code() {
    // Regenerate with `SLABTRACK_BLESS=1 cargo test` or `slabtrack fmu xml`.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../modelDescription");
    let kinematic = Config::with_wheels(4);
    let force = Config {
        coupling: slabtrack_fmi_export::wheels::Coupling::Force,
        ..Config::with_wheels(4)
    };
    let roll = Config {
        model: slabtrack::VehicleModel::Roll,
        ..Config::with_wheels(8)
    };
    for (v, file, config) in [
        (FmiVersion::Fmi2, "RailVehicle-fmi2.xml", &kinematic),
        (FmiVersion::Fmi3, "RailVehicle-fmi3.xml", &kinematic),
        (FmiVersion::Fmi2, "RailVehicleForce-fmi2.xml", &force),
        (FmiVersion::Fmi3, "RailVehicleForce-fmi3.xml", &force),
        (FmiVersion::Fmi2, "RailVehicleRoll-fmi2.xml", &roll),
        (FmiVersion::Fmi3, "RailVehicleRoll-fmi3.xml", &roll),
    ] {
        let generated = description::model_description::<RailVehicleModel>(v, config);
        let path = dir.join(file);
        if std::env::var_os("SLABTRACK_BLESS").is_some() {
            std::fs::write(&path, &generated).unwrap();
        }
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == generated,
            "{} drifted from the code: run `SLABTRACK_BLESS=1 cargo test`",
            path.display()
        );
    }
}

/// `cosim --step 1e-300` reached a panic in the vehicle's Newmark factorization (caught at the
/// boundary as Fatal, the instance lost): a step below 1 ns is refused with Error and the
/// instance steps on; forces and rail displacements beyond what the models represent are
/// refused like NaN.
#[test]
fn tiny_steps_and_non_physical_inputs_are_errors_not_panics() {
    let c = instantiate();
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(
            fmi3SetFloat64(c, &wheel_vr(0, WheelVar::F), 1, &1e300, 1),
            ERROR
        );
        assert_eq!(
            fmi3SetFloat64(c, &wheel_vr(0, WheelVar::RailZ), 1, &-2.0, 1),
            ERROR
        );
        assert_eq!(fmi3ExitInitializationMode(c), OK);
        assert_eq!(step(c, 0.0, 1e-300), ERROR);
        assert_eq!(step(c, 0.0, 1e-10), ERROR);
        assert_eq!(step(c, 0.0, 1e-9), OK, "the shortest step taken");
        assert!(z(c).iter().all(|b| f64::from_bits(*b).is_finite()));
        fmi3FreeInstance(c);
    }
}
