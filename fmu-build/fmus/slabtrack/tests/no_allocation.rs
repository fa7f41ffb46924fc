//! SlabTrack's communication step allocates nothing: through the FMI 3 functions (called
//! directly), what an explicit master does at each step — set the wheel inputs, step, read
//! every output — counted by a global allocator after a warm-up step (the first step of a step
//! size factors the matrix, which allocates once), on one rail and, in the force coupling, on two.
#![allow(non_snake_case)]
#![allow(
    clippy::undocumented_unsafe_blocks,
    reason = "each block calls an exported C function with pointers to the test's own locals"
)]

use std::ffi::CString;
use std::ptr::{null, null_mut};

use slabtrack_fmi_export::types::*;
use slabtrack_fmi_export::wheels::compliance_vr;
use slabtrack_fmi_export::{FmiVersion, description};
use slabtrack_fmu::*;
use slabtrack_test_support::Counting;

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Per thread: the test harness's own threads allocate while a test runs.
fn allocations() -> usize {
    slabtrack_test_support::thread_allocations()
}

/// One communication step of 5e-4 s from step `n`: inputs, step, outputs.
fn communication_step(c: fmi3Instance, n: usize, inputs: &[u32; 12], outputs: &[u32; 41]) {
    let h = 5e-4;
    let t = n as f64 * h;
    let mut values = [0.0; 12];
    for k in 0..4 {
        let x = 20.0 - 2.5 * k as f64 + 83.33 * t;
        values[3 * k] = x;
        values[3 * k + 1] = 1e-3 + 1e-5 * ((n + k) as f64).sin();
        values[3 * k + 2] = 0.0;
    }
    let mut out = [0.0; 41];
    let (mut a, mut b, mut e, mut last) = (0u8, 0u8, 0u8, 0.0);
    unsafe {
        assert_eq!(
            fmi3SetFloat64(c, inputs.as_ptr(), 12, values.as_ptr(), 12),
            OK
        );
        assert_eq!(
            fmi3DoStep(c, t, h, 0, &mut a, &mut b, &mut e, &mut last),
            OK
        );
        assert_eq!(
            fmi3GetFloat64(c, outputs.as_ptr(), 41, out.as_mut_ptr(), 41),
            OK
        );
    }
    assert!(out[33] > 0.0, "wheel 1 bears on the rail");
    assert!(out[17] > 0.0, "the rail stress is computed");
}

#[test]
fn communication_steps_do_not_allocate() {
    communication_steps(None);
}

/// With `envelope.file` set the envelopes are folded at every communication step: still
/// nothing allocates, and the file is written at terminate.
#[test]
fn communication_steps_with_envelopes_do_not_allocate() {
    let file = std::env::temp_dir().join(format!("slabtrack-envelope-{}.csv", std::process::id()));
    let _ = std::fs::remove_file(&file);
    communication_steps(Some(&file));
    let text = std::fs::read_to_string(&file).expect("envelope.csv written at terminate");
    assert!(text.starts_with("x_m,rail_moment_min_Nm"));
    assert!(text.lines().count() > 100, "a row per node and zone point");
    let _ = std::fs::remove_file(&file);
}

fn communication_steps(envelope: Option<&std::path::Path>) {
    let token = CString::new(description::token::<SlabTrackModel>(
        FmiVersion::Fmi3,
        &Config::with_wheels(4),
    ))
    .unwrap();
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"track".as_ptr(),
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
    let mut inputs = [0u32; 12];
    for k in 0..4 {
        inputs[3 * k] = wheel_vr(k, WheelVar::X);
        inputs[3 * k + 1] = wheel_vr(k, WheelVar::Z);
        inputs[3 * k + 2] = wheel_vr(k, WheelVar::Vz);
    }
    // Every scalar output (1 to 34 but 13: the structure's too, which SlabTrack computes when
    // they are read) and each wheel's force and rail displacement.
    let mut outputs = [0u32; 41];
    let scalars = (1..=34).filter(|&vr| vr != 13);
    for (o, vr) in outputs.iter_mut().zip(scalars) {
        *o = vr;
    }
    for k in 0..4 {
        outputs[33 + 2 * k] = wheel_vr(k, WheelVar::F);
        outputs[34 + 2 * k] = wheel_vr(k, WheelVar::RailZ);
    }
    if let Some(file) = envelope {
        let value = CString::new(file.to_str().expect("a UTF-8 path")).unwrap();
        let vr = [VR_ENVELOPE_FILE];
        let values = [value.as_ptr()];
        assert_eq!(
            unsafe { fmi3SetString(c, vr.as_ptr(), 1, values.as_ptr(), 1) },
            OK
        );
    }
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), OK);
        let mut values = [0.0; 12];
        for k in 0..4 {
            values[3 * k] = 20.0 - 2.5 * k as f64;
            values[3 * k + 1] = 1e-3;
        }
        assert_eq!(
            fmi3SetFloat64(c, inputs.as_ptr(), 12, values.as_ptr(), 12),
            OK
        );
        assert_eq!(fmi3ExitInitializationMode(c), OK);
    }
    communication_step(c, 0, &inputs, &outputs);
    let before = allocations();
    for n in 1..=100 {
        communication_step(c, n, &inputs, &outputs);
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations in 100 communication steps"
    );
    unsafe {
        assert_eq!(fmi3Terminate(c), OK);
        fmi3FreeInstance(c);
    }
}

/// One communication step of the two-rail force coupling of 5e-4 s (five internal steps) from
/// step `n`: the wheels' x and forces, step, every wheel's running surface, its velocity and
/// the compliance.
fn two_rail_step(c: fmi3Instance, n: usize, inputs: &[u32; 16], outputs: &[u32; 80]) {
    let h = 5e-4;
    let t = n as f64 * h;
    let mut values = [0.0; 16];
    for k in 0..8 {
        values[2 * k] = 20.0 - 2.5 * (k / 2) as f64 + 83.33 * t;
        values[2 * k + 1] = 76027.5 * (1.0 + 0.01 * ((n + k) as f64).sin());
    }
    let mut out = [0.0; 80];
    let (mut a, mut b, mut e, mut last) = (0u8, 0u8, 0u8, 0.0);
    unsafe {
        assert_eq!(
            fmi3SetFloat64(c, inputs.as_ptr(), 16, values.as_ptr(), 16),
            OK
        );
        assert_eq!(
            fmi3DoStep(c, t, h, 0, &mut a, &mut b, &mut e, &mut last),
            OK
        );
        assert_eq!(
            fmi3GetFloat64(c, outputs.as_ptr(), 80, out.as_mut_ptr(), 80),
            OK
        );
    }
    assert!(out[16] > 0.0, "wheel 1's compliance on its own rail");
}

#[test]
fn two_rail_force_steps_do_not_allocate() {
    // The packaged configuration, read from the resources at instantiation.
    let resources = std::env::temp_dir().join(format!("slabtrack-two-rail-{}", std::process::id()));
    std::fs::create_dir_all(&resources).unwrap();
    std::fs::write(
        resources.join("config.toml"),
        "wheels = 8\ncoupling = \"force\"\nrails = 2\n",
    )
    .unwrap();
    let resource_path = CString::new(format!("{}/", resources.display())).unwrap();
    let token = CString::new(description::token::<SlabTrackModel>(
        FmiVersion::Fmi3,
        &Config::force_two_rails(8),
    ))
    .unwrap();
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"two-rail track".as_ptr(),
            token.as_ptr(),
            resource_path.as_ptr(),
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
    let mut inputs = [0u32; 16];
    for k in 0..8 {
        inputs[2 * k] = wheel_vr(k, WheelVar::X);
        inputs[2 * k + 1] = wheel_vr(k, WheelVar::F);
    }
    // Each wheel's running surface and its velocity, then the compliance of every pair.
    let mut outputs = [0u32; 80];
    for k in 0..8 {
        outputs[2 * k] = wheel_vr(k, WheelVar::RailZ);
        outputs[2 * k + 1] = wheel_vr(k, WheelVar::RailVz);
    }
    for i in 0..8 {
        for j in 0..8 {
            outputs[16 + 8 * i + j] = compliance_vr(i, j);
        }
    }
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), OK);
        let mut values = [0.0; 16];
        for k in 0..8 {
            values[2 * k] = 20.0 - 2.5 * (k / 2) as f64;
            values[2 * k + 1] = 76027.5;
        }
        assert_eq!(
            fmi3SetFloat64(c, inputs.as_ptr(), 16, values.as_ptr(), 16),
            OK
        );
        assert_eq!(fmi3ExitInitializationMode(c), OK);
    }
    two_rail_step(c, 0, &inputs, &outputs);
    let before = allocations();
    for n in 1..=50 {
        two_rail_step(c, n, &inputs, &outputs);
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations in 50 communication steps on two rails"
    );
    unsafe { fmi3FreeInstance(c) };
    std::fs::remove_dir_all(&resources).unwrap();
}
