//! RailVehicle's communication step allocates nothing: through the FMI 3 functions (called
//! directly), what an explicit master does at each step — set the wheel forces and rail
//! displacements, step, read the wheels' kinematics and the car's outputs — counted by a global allocator after a warm-up step (the first step of a step
//! size factors the vehicle's matrix).
#![allow(non_snake_case)]
#![allow(
    clippy::undocumented_unsafe_blocks,
    reason = "each block calls an exported C function with pointers to the test's own locals"
)]

use slabtrack_test_support::Counting;
use std::ffi::CString;
use std::ptr::{null, null_mut};

use railvehicle_fmu::*;
use slabtrack_fmi_export::types::*;
use slabtrack_fmi_export::{FmiVersion, description};

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// One communication step of 5e-4 s from step `n`: inputs, step, outputs.
fn communication_step(c: fmi3Instance, n: usize, inputs: &[u32; 8], outputs: &[u32; 17]) {
    let h = 5e-4;
    let t = n as f64 * h;
    let mut values = [0.0; 8];
    for k in 0..4 {
        values[2 * k] = 76e3 + 1e3 * ((n + k) as f64).sin();
        values[2 * k + 1] = 1e-3;
    }
    let mut out = [0.0; 17];
    let (mut a, mut b, mut e, mut last) = (0u8, 0u8, 0u8, 0.0);
    unsafe {
        assert_eq!(
            fmi3SetFloat64(c, inputs.as_ptr(), 8, values.as_ptr(), 8),
            OK
        );
        // The first step's forces are not the static load: the start check warns.
        let expected = if n == 0 { WARNING } else { OK };
        assert_eq!(
            fmi3DoStep(c, t, h, 0, &mut a, &mut b, &mut e, &mut last),
            expected
        );
        assert_eq!(
            fmi3GetFloat64(c, outputs.as_ptr(), 17, out.as_mut_ptr(), 17),
            OK
        );
    }
    assert!(out[0] > 0.0, "wheel 1 moves forward");
}

#[test]
fn communication_steps_do_not_allocate() {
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
    let mut inputs = [0u32; 8];
    for k in 0..4 {
        inputs[2 * k] = wheel_vr(k, WheelVar::F);
        inputs[2 * k + 1] = wheel_vr(k, WheelVar::RailZ);
    }
    // Each wheel's x, z and vz, the carbody's z, acceleration and pitch, the bogies' z.
    let mut outputs = [0u32; 17];
    for k in 0..4 {
        outputs[3 * k] = wheel_vr(k, WheelVar::X);
        outputs[3 * k + 1] = wheel_vr(k, WheelVar::Z);
        outputs[3 * k + 2] = wheel_vr(k, WheelVar::Vz);
    }
    outputs[12..15].copy_from_slice(&[VR_CARBODY0, VR_CARBODY0 + 1, VR_CARBODY0 + 2]);
    outputs[15..17].copy_from_slice(&[VR_BOGIE0, VR_BOGIE0 + 10]);
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi3ExitInitializationMode(c), OK);
    }
    communication_step(c, 0, &inputs, &outputs);
    let before = slabtrack_test_support::allocations();
    for n in 1..=100 {
        communication_step(c, n, &inputs, &outputs);
    }
    assert_eq!(
        slabtrack_test_support::allocations() - before,
        0,
        "allocations in 100 communication steps"
    );
    unsafe { fmi3FreeInstance(c) };
}
