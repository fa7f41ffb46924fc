//! The SlabTrack FMU through its C interface (the exported functions, called directly).
#![allow(non_snake_case)]
#![allow(
    clippy::undocumented_unsafe_blocks,
    reason = "each block calls an exported C function with pointers to the test's own locals, or with bad pointers on purpose: what the pointers are is the test"
)]

use slabtrack_fmi_export::types::*;
use slabtrack_fmi_export::{FmiVersion, description};
use slabtrack_fmu::*;
use std::ffi::{CString, c_char, c_void};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

struct Log(Mutex<Vec<String>>);

impl Log {
    fn last(&self) -> String {
        self.0.lock().unwrap().last().cloned().unwrap_or_default()
    }
}

// Stable Rust cannot define a C-variadic function; with the format fixed to "%s" the message is
// the one variadic pointer argument, passed like a sixth fixed pointer argument on x86-64.
unsafe extern "C" fn log2(
    env: *mut c_void,
    _: *const c_char,
    _: i32,
    _: *const c_char,
    _: *const c_char,
    msg: *const c_char,
) {
    let log = unsafe { &*(env as *const Log) };
    log.0.lock().unwrap().push(
        unsafe { std::ffi::CStr::from_ptr(msg) }
            .to_string_lossy()
            .into_owned(),
    );
}

type Fixed = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    i32,
    *const c_char,
    *const c_char,
    *const c_char,
);

fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        // SAFETY: see `log2`.
        logger: Some(unsafe {
            std::mem::transmute::<
                Fixed,
                unsafe extern "C" fn(
                    *mut c_void,
                    *const c_char,
                    i32,
                    *const c_char,
                    *const c_char,
                    ...
                ),
            >(log2 as Fixed)
        }),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}

struct Fmu {
    c: fmi2Component,
    log: Box<Log>,
    _cb: Box<fmi2CallbackFunctions>,
}

impl Fmu {
    fn new() -> Fmu {
        let log = Box::new(Log(Mutex::new(Vec::new())));
        let cb = Box::new(callbacks(&log));
        let guid = CString::new(description::token::<SlabTrackModel>(
            FmiVersion::Fmi2,
            &Config::with_wheels(4),
        ))
        .unwrap();
        let c = unsafe { fmi2Instantiate(c"track".as_ptr(), 1, guid.as_ptr(), null(), &*cb, 0, 0) };
        assert!(!c.is_null(), "{}", log.last());
        Fmu { c, log, _cb: cb }
    }
    fn set(&self, vr: u32, x: f64) -> i32 {
        unsafe { fmi2SetReal(self.c, &vr, 1, &x) }
    }
    fn get(&self, vr: u32) -> f64 {
        let mut y = f64::NAN;
        assert_eq!(
            unsafe { fmi2GetReal(self.c, &vr, 1, &mut y) },
            OK,
            "{}",
            self.log.last()
        );
        y
    }
    fn init(&self) {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(fmi2EnterInitializationMode(self.c), OK);
            for k in 0..4 {
                assert_eq!(self.set(wheel_vr(k, WheelVar::Z), 0.001), OK);
            }
            assert_eq!(
                fmi2ExitInitializationMode(self.c),
                OK,
                "{}",
                self.log.last()
            );
        }
    }
    /// Steps from step `from` with prescribed z inputs; returns the bits of every F.
    fn run(&self, from: usize, steps: usize, h: f64) -> Vec<u64> {
        self.run_lifted(from, steps, h, 0.0)
    }
    /// As `run` with every wheel z moved down by `lift`.
    fn run_lifted(&self, from: usize, steps: usize, h: f64, lift: f64) -> Vec<u64> {
        let mut out = Vec::new();
        for n in from..from + steps {
            for k in 0..4 {
                assert_eq!(
                    self.set(
                        wheel_vr(k, WheelVar::Z),
                        0.001 + lift + 1e-5 * ((n + k) as f64).sin()
                    ),
                    OK
                );
            }
            assert_eq!(
                unsafe { fmi2DoStep(self.c, n as f64 * h, h, 0) },
                OK,
                "{}",
                self.log.last()
            );
            out.extend((0..4).map(|k| self.get(wheel_vr(k, WheelVar::F)).to_bits()));
        }
        out
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) }
    }
}

#[test]
fn null_instances_and_wrong_guids_are_refused() {
    unsafe {
        assert_eq!(fmi2DoStep(null_mut(), 0.0, 1e-3, 0), ERROR);
        assert_eq!(fmi3ExitInitializationMode(null_mut()), ERROR);
        fmi2FreeInstance(null_mut());
    }
    let log = Log(Mutex::new(Vec::new()));
    let cb = callbacks(&log);
    let c = unsafe { fmi2Instantiate(c"track".as_ptr(), 1, c"{0}".as_ptr(), null(), &cb, 0, 0) };
    assert!(c.is_null());
    assert!(
        log.last().contains("guid = {0} does not match"),
        "{}",
        log.last()
    );
    // The FMI 3 token is not the FMI 2 guid.
    let guid2 = CString::new(description::token::<SlabTrackModel>(
        FmiVersion::Fmi2,
        &Config::with_wheels(4),
    ))
    .unwrap();
    let c = unsafe {
        fmi3InstantiateCoSimulation(
            c"t".as_ptr(),
            guid2.as_ptr(),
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
    assert!(c.is_null());
}

#[test]
fn call_sequence_inputs_and_parameters_are_checked() {
    let f = Fmu::new();
    unsafe {
        assert_eq!(fmi2DoStep(f.c, 0.0, 1e-3, 0), ERROR);
        assert!(
            f.log
                .last()
                .contains("illegal call sequence, allowed in states StepComplete"),
            "{}",
            f.log.last()
        );
        assert_eq!(
            fmi2GetReal(f.c, &wheel_vr(0, WheelVar::F), 1, &mut 0.0),
            ERROR
        );
    }
    // Physically invalid parameters: the core's validate() text, at the first output request.
    let depth = VR_PARAM0 + slabtrack_fmu_param("settlement.depth");
    assert_eq!(f.set(depth, -0.003), ERROR);
    assert!(
        f.log
            .last()
            .contains("settlement.depth = -0.003 m: must be in [0, 0.3]"),
        "{}",
        f.log.last()
    );
    let start = VR_PARAM0 + slabtrack_fmu_param("settlement.start");
    assert_eq!(f.set(start, 119.0), OK);
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), ERROR);
        assert!(
            f.log
                .last()
                .contains("fmi2ExitInitializationMode: settlement.start = 119"),
            "{}",
            f.log.last()
        );
    }
    assert_eq!(
        f.set(start, 57.5),
        OK,
        "parameters may still be fixed in Initialization Mode"
    );
    unsafe { assert_eq!(fmi2ExitInitializationMode(f.c), OK, "{}", f.log.last()) };
    assert_eq!(f.set(start, 50.0), ERROR);
    assert!(
        f.log
            .last()
            .contains("settlement.start is a fixed parameter"),
        "{}",
        f.log.last()
    );
    assert_eq!(f.set(wheel_vr(0, WheelVar::Z), f64::NAN), ERROR);
    assert_eq!(f.set(wheel_vr(0, WheelVar::Z), f64::INFINITY), ERROR);
    assert_eq!(f.set(wheel_vr(9, WheelVar::Z), 0.0), ERROR);
    assert!(
        f.log.last().contains("unknown value reference"),
        "{}",
        f.log.last()
    );
    assert_eq!(f.set(wheel_vr(0, WheelVar::F), 0.0), ERROR);
    unsafe {
        assert_eq!(fmi2DoStep(f.c, 0.0, 0.0, 0), ERROR);
        assert_eq!(fmi2DoStep(f.c, 0.1, 1e-3, 0), ERROR);
        assert!(
            f.log
                .last()
                .contains("currentCommunicationPoint = 0.1, expected 0"),
            "{}",
            f.log.last()
        );
    }
    assert!(
        !f.run(0, 3, 1e-3).is_empty(),
        "still usable after the errors"
    );
}

fn slabtrack_fmu_param(name: &str) -> u32 {
    let t = variables(&Config::with_wheels(4));
    t.by_name(name).unwrap_or_else(|| panic!("{name}")).vr - VR_PARAM0
}

#[test]
fn force_follows_a_newly_set_z_immediately() {
    force_follows_z(None);
}

/// As [`force_follows_a_newly_set_z_immediately`] under Hertz's law: ∂F/∂z is the law's
/// tangent at the present force (in series with the rail's element interior).
#[test]
fn hertz_force_follows_a_newly_set_z_with_the_law_tangent() {
    force_follows_z(Some(2));
}

/// ∂F/∂z against the central difference quotient over z ± 1e-7 m, to 1e-6: the quotient's own
/// error under Hertz's law is h² F'''/(6 F') = h²/(24 δ²) ≈ 6e-8 at the static compression
/// δ ≈ 8.5e-5 m, its round-off 1e-16 F/(h F') ≈ 1e-10.
fn force_follows_z(contact_law: Option<i32>) {
    let f = Fmu::new();
    if let Some(law) = contact_law {
        assert_eq!(unsafe { fmi2SetInteger(f.c, &VR_CONTACT_LAW, 1, &law) }, OK);
    }
    f.init();
    // After the first step (before it, `initialization = static_load` reports the static load).
    f.run(0, 1, 1e-3);
    let (z, fv) = (wheel_vr(0, WheelVar::Z), wheel_vr(0, WheelVar::F));
    assert!(f.get(fv) > 0.0, "the wheel bears on the rail");
    let h = 1e-7;
    assert_eq!(f.set(z, 0.001 + h), OK);
    let f_plus = f.get(fv);
    assert_eq!(f.set(z, 0.001 - h), OK);
    let f_minus = f.get(fv);
    assert_eq!(f.set(z, 0.001), OK);
    let mut d = 0.0;
    let seed = 1.0;
    assert_eq!(
        unsafe { fmi2GetDirectionalDerivative(f.c, &fv, 1, &z, 1, &seed, &mut d) },
        OK
    );
    let quotient = (f_plus - f_minus) / (2.0 * h);
    assert!(
        (quotient - d).abs() < 1e-6 * d.abs(),
        "ΔF/Δz = {quotient} vs ∂F/∂z = {d}"
    );
}

#[test]
fn rollback_repeats_steps_bit_for_bit_also_in_a_fresh_instance() {
    let f = Fmu::new();
    f.init();
    f.run(0, 5, 1e-3);
    unsafe {
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(fmi2GetFMUstate(f.c, &mut s), OK);
        let first = f.run(5, 10, 1e-3);
        assert_eq!(fmi2SetFMUstate(f.c, s), OK);
        assert_eq!(f.run(5, 10, 1e-3), first);
        let mut size = 0;
        assert_eq!(fmi2SerializedFMUstateSize(f.c, s, &mut size), OK);
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(fmi2SerializeFMUstate(f.c, s, bytes.as_mut_ptr(), size), OK);
        let g = Fmu::new();
        let mut s2: fmi2FMUstate = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(g.c, bytes.as_ptr(), size, &mut s2),
            OK,
            "{}",
            g.log.last()
        );
        assert_eq!(fmi2SetFMUstate(g.c, s2), OK, "{}", g.log.last());
        assert_eq!(g.run(5, 10, 1e-3), first);
        assert_eq!(fmi2FreeFMUstate(f.c, &mut s), OK);
        assert_eq!(fmi2FreeFMUstate(g.c, &mut s2), OK);
    }
}

#[test]
fn instances_on_several_threads_agree_with_one() {
    let reference = {
        let f = Fmu::new();
        f.init();
        f.run(0, 20, 7e-4)
    };
    let threads: Vec<_> = (0..3)
        .map(|_| {
            std::thread::spawn(|| {
                let (a, b) = (Fmu::new(), Fmu::new());
                a.init();
                b.init();
                let mut ra = Vec::new();
                let mut rb = Vec::new();
                for chunk in 0..4 {
                    ra.extend(a.run(chunk * 5, 5, 7e-4));
                    rb.extend(b.run(chunk * 5, 5, 7e-4));
                }
                (ra, rb)
            })
        })
        .collect();
    for t in threads {
        let (a, b) = t.join().unwrap();
        assert_eq!(a, reference);
        assert_eq!(b, reference);
    }
}

#[test]
fn committed_model_descriptions_match_the_code() {
    // Regenerate with `SLABTRACK_BLESS=1 cargo test` or `slabtrack fmu xml`.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../modelDescription");
    let kinematic = Config::with_wheels(4);
    let force = Config::force(4);
    let two_rails = Config::force_two_rails(8);
    for (v, file, config) in [
        (FmiVersion::Fmi2, "SlabTrack-fmi2.xml", &kinematic),
        (FmiVersion::Fmi3, "SlabTrack-fmi3.xml", &kinematic),
        (FmiVersion::Fmi2, "SlabTrackForce-fmi2.xml", &force),
        (FmiVersion::Fmi3, "SlabTrackForce-fmi3.xml", &force),
        (
            FmiVersion::Fmi2,
            "SlabTrackForceTwoRail-fmi2.xml",
            &two_rails,
        ),
        (
            FmiVersion::Fmi3,
            "SlabTrackForceTwoRail-fmi3.xml",
            &two_rails,
        ),
    ] {
        let generated = description::model_description::<SlabTrackModel>(v, config);
        let path = dir.join(file);
        if std::env::var_os("SLABTRACK_BLESS").is_some() {
            std::fs::write(&path, &generated).unwrap();
        }
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == generated,
            "{} drifted from the code: run `SLABTRACK_BLESS=1 cargo test` or `slabtrack fmu xml`",
            path.display()
        );
    }
}

/// `initialization = static_load` (the default): until the first step the outputs depend on no
/// wheel z (F is the static load exactly, rail_z the same), and from the first step on only
/// the z moved relative to the z held at that step counts. Two instances given z 2 mm apart
/// (and one of them changed once more after ExitInitializationMode) then compute the same
/// forces, to the round-off of z − δ (1e-19 m through K_H = 1.2e9 N/m: 1e-9 N; required
/// 1e-12 of the load).
#[test]
fn the_static_load_start_does_not_depend_on_the_wheel_z() {
    let p = slabtrack::Scenario::default().vehicle.static_wheel_load();
    let a = Fmu::new();
    a.init();
    let b = Fmu::new();
    unsafe {
        assert_eq!(fmi2SetupExperiment(b.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(b.c), OK);
        for k in 0..4 {
            assert_eq!(b.set(wheel_vr(k, WheelVar::Z), 0.003), OK);
        }
        assert_eq!(fmi2ExitInitializationMode(b.c), OK);
    }
    for k in 0..4 {
        assert_eq!(b.set(wheel_vr(k, WheelVar::Z), 0.0024), OK);
        let (fa, fb) = (
            a.get(wheel_vr(k, WheelVar::F)),
            b.get(wheel_vr(k, WheelVar::F)),
        );
        assert_eq!((fa, fb), (p, p), "wheel {k} before the first step");
        let rail = |f: &Fmu| f.get(wheel_vr(k, WheelVar::RailZ)).to_bits();
        assert_eq!(rail(&a), rail(&b));
    }
    let fa = a.run(0, 8, 1e-3);
    let fb = b.run_lifted(0, 8, 1e-3, 0.002);
    for (x, y) in fa.iter().zip(&fb) {
        let (x, y) = (f64::from_bits(*x), f64::from_bits(*y));
        assert!((x - y).abs() <= 1e-12 * p, "{x} vs {y}");
    }
    // At the first step the wheels bear their static load: the first step's forces stay
    // within the 1.3 % start transient of a moving load.
    for x in &fa[..4] {
        assert!((f64::from_bits(*x) / p - 1.0).abs() < 0.02);
    }
}

/// In Step Mode `wheel[1].z = 1e300` gave `wheel[1].F = inf` with status OK, and
/// `wheel[1].vz = 1e300` 1e305 N after an OK doStep: values outside what the track model
/// represents (|z| ≤ 1 m, |vz| ≤ 150 m/s, declared as min/max) are refused with Error and
/// leave the input as it was.
#[test]
fn non_physical_wheel_inputs_are_refused_like_nan() {
    let f = Fmu::new();
    f.init();
    let (z, vz, fv) = (
        wheel_vr(0, WheelVar::Z),
        wheel_vr(0, WheelVar::Vz),
        wheel_vr(0, WheelVar::F),
    );
    let before = f.get(fv);
    assert_eq!(f.set(z, 1e300), ERROR);
    assert!(f.log.last().contains("wheel[1].z"), "{}", f.log.last());
    assert_eq!(f.get(z), 0.001, "unchanged");
    assert_eq!(f.get(fv), before);
    assert_eq!(f.set(vz, 1e300), ERROR);
    assert_eq!(f.set(vz, -151.0), ERROR);
    assert_eq!(f.set(vz, 150.0), OK, "the bound itself is valid");
    // Within bounds, a step that would carry the wheel beyond them is discarded.
    let discarded = unsafe { fmi2DoStep(f.c, 0.0, 1e-2, 0) };
    assert_eq!(discarded, DISCARD);
    assert!(f.log.last().contains("would reach z"), "{}", f.log.last());
    assert!(f.get(fv).is_finite());
}

/// A wheel set off the track in Step Mode read 1–2 MN with status OK until the next doStep
/// was discarded: the position is refused when it is set.
#[test]
fn a_wheel_off_the_track_is_refused_when_set() {
    let f = Fmu::new();
    f.init();
    let (x, fv) = (wheel_vr(0, WheelVar::X), wheel_vr(0, WheelVar::F));
    let before = (f.get(x), f.get(fv));
    assert_eq!(f.set(x, -0.5), ERROR, "below the declared minimum");
    assert!(
        f.log.last().contains("wheel[1].x = -0.5"),
        "{}",
        f.log.last()
    );
    for off in [121.0, 1e6] {
        assert_eq!(f.set(x, off), ERROR, "x = {off}");
        assert!(
            f.log.last().contains("must be on the track, 0 to 120.768"),
            "{}",
            f.log.last()
        );
    }
    assert_eq!((f.get(x), f.get(fv)), before, "unchanged");
    // A batch with one bad value changes nothing.
    let vrs = [wheel_vr(1, WheelVar::X), x];
    let values = [30.0, 200.0];
    let s = unsafe { fmi2SetReal(f.c, vrs.as_ptr(), 2, values.as_ptr()) };
    assert_eq!(s, ERROR);
    assert_ne!(f.get(vrs[0]), 30.0, "nothing of the batch applied");
}

/// With stopTimeDefined a doStep past the stop time returned OK; FMI 2 (fmi2SetupExperiment)
/// and FMI 3 (fmi3EnterInitializationMode) require an Error. A step ending at the stop time,
/// up to round-off, is fine.
#[test]
fn steps_past_a_defined_stop_time_are_errors() {
    let f = Fmu::new();
    unsafe {
        assert_eq!(fmi2SetupExperiment(f.c, 0, 0.0, 0.0, 1, 0.002), OK);
        assert_eq!(fmi2EnterInitializationMode(f.c), OK);
        assert_eq!(fmi2ExitInitializationMode(f.c), OK, "{}", f.log.last());
        assert_eq!(fmi2DoStep(f.c, 0.0, 1e-3, 0), OK);
        assert_eq!(fmi2DoStep(f.c, 1e-3, 1e-3 * (1.0 + 1e-12), 0), OK);
        assert_eq!(fmi2DoStep(f.c, 0.002, 1e-3, 0), ERROR);
        assert!(
            f.log.last().contains("past stopTime = 0.002"),
            "{}",
            f.log.last()
        );
    }
    let token = CString::new(description::token::<SlabTrackModel>(
        FmiVersion::Fmi3,
        &Config::with_wheels(4),
    ))
    .unwrap();
    unsafe {
        let c = fmi3InstantiateCoSimulation(
            c"t3".as_ptr(),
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
        );
        assert!(!c.is_null());
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 1, 1e-3), OK);
        assert_eq!(fmi3ExitInitializationMode(c), OK);
        let (mut a, mut b, mut e, mut last) = (0u8, 0u8, 0u8, 0.0);
        assert_eq!(
            fmi3DoStep(c, 0.0, 1e-3, 0, &mut a, &mut b, &mut e, &mut last),
            OK
        );
        assert_eq!(
            fmi3DoStep(c, 1e-3, 1e-3, 0, &mut a, &mut b, &mut e, &mut last),
            ERROR
        );
        fmi3FreeInstance(c);
    }
}

/// `cosim --step 1e-300` ended in a panic inside the vehicle's Newmark factorization (caught
/// as Fatal). A step shorter than 1 ns is refused with Error by both FMUs; 1 ns itself works.
#[test]
fn steps_shorter_than_a_nanosecond_are_refused() {
    let f = Fmu::new();
    f.init();
    unsafe {
        assert_eq!(fmi2DoStep(f.c, 0.0, 1e-300, 0), ERROR);
        assert!(
            f.log.last().contains("at least 0.000000001 s"),
            "{}",
            f.log.last()
        );
        assert_eq!(fmi2DoStep(f.c, 0.0, 1e-9, 0), OK, "{}", f.log.last());
    }
    assert!(f.get(wheel_vr(0, WheelVar::F)).is_finite());
}

mod fuzz {
    //! Random call sequences through the C API (the FMI 2 functions): what an
    //! importer, careless or broken, may do. The properties, checked after every call: no
    //! Fatal (a panic caught at the boundary shows as Fatal) and no status outside the
    //! standard's; every value a getter returns with OK or Warning is finite; every Error or
    //! Discard comes with a logged message. Most sequences first make the track cheap to
    //! assemble (10 modes), so that a campaign of a million calls takes minutes.
    //!
    //! CI: a few hundred sequences. Long campaign: `SLABTRACK_FUZZ_CASES=50000 cargo test
    //! --release -p slabtrack-fmu --test c_api fuzz -- --nocapture` (it prints the calls made).

    use super::*;
    use proptest::prelude::*;
    use proptest::test_runner::{Config as RunConfig, TestRunner};
    use std::sync::atomic::{AtomicU64, Ordering};

    const VALUES: [f64; 22] = [
        0.0,
        0.001,
        -0.001,
        0.002,
        22.0,
        60.0,
        120.0,
        121.0,
        -5.0,
        1.0,
        1.5,
        150.0,
        151.0,
        10.0,
        240.0,
        1e300,
        -1e300,
        1e-300,
        5e-5,
        f64::NAN,
        f64::INFINITY,
        -f64::INFINITY,
    ];
    const STEPS: [f64; 11] = [
        1e-4,
        1e-3,
        5e-4,
        1e-9,
        1e-10,
        1e-300,
        0.0,
        -1e-3,
        f64::NAN,
        f64::INFINITY,
        0.01,
    ];

    #[derive(Clone, Debug)]
    enum Call {
        SetReal(u16, u8, f64),
        SetInteger(u16, i32),
        GetReal(u16),
        GetInteger(u16),
        Setup(bool, u8),
        EnterInit,
        ExitInit,
        DoStep(bool, u8),
        Terminate,
        Reset,
        SaveState,
        RestoreState,
        DirDeriv(u16, u16),
    }

    fn vrs() -> Vec<u32> {
        let table = variables(&Config::with_wheels(4));
        let mut v: Vec<u32> = table.variables.iter().map(|v| v.vr).collect();
        v.extend([wheel_vr(4, WheelVar::X), 77, u32::MAX]);
        v
    }

    fn call() -> impl Strategy<Value = Call> {
        prop_oneof![
            6 => (any::<u16>(), any::<u8>(), any::<f64>()).prop_map(|(v, p, x)| Call::SetReal(v, p, x)),
            2 => (any::<u16>(), -3i32..300).prop_map(|(v, x)| Call::SetInteger(v, x)),
            4 => any::<u16>().prop_map(Call::GetReal),
            1 => any::<u16>().prop_map(Call::GetInteger),
            1 => (any::<bool>(), any::<u8>()).prop_map(|(d, s)| Call::Setup(d, s)),
            2 => Just(Call::EnterInit),
            2 => Just(Call::ExitInit),
            5 => (any::<bool>(), any::<u8>()).prop_map(|(now, h)| Call::DoStep(now, h)),
            1 => Just(Call::Terminate),
            1 => Just(Call::Reset),
            1 => Just(Call::SaveState),
            1 => Just(Call::RestoreState),
            1 => (any::<u16>(), any::<u16>()).prop_map(|(a, b)| Call::DirDeriv(a, b)),
        ]
    }

    fn status_ok(s: i32, f: &Fmu, what: &str, messages: usize) -> Result<(), TestCaseError> {
        prop_assert!((0..=3).contains(&s), "{what}: status {s}: {}", f.log.last());
        if s == ERROR || s == DISCARD {
            prop_assert!(
                f.log.0.lock().unwrap().len() > messages,
                "{what}: status {s} without a message"
            );
        }
        Ok(())
    }

    #[test]
    fn random_call_sequences_keep_the_contract() {
        let cases = std::env::var("SLABTRACK_FUZZ_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(300);
        let config = RunConfig {
            cases,
            failure_persistence: None,
            ..RunConfig::default()
        };
        let vrs = vrs();
        let calls_made = AtomicU64::new(0);
        let start = std::time::Instant::now();
        let strategy = (
            proptest::bool::weighted(0.8),
            proptest::collection::vec(call(), 1..40),
        );
        TestRunner::new(config)
            .run(&strategy, |(cheap, calls)| {
                let f = Fmu::new();
                let param = |name: &str| VR_PARAM0 + slabtrack_fmu_param(name);
                if cheap {
                    for name in ["numerics.rail_modes", "numerics.base_modes"] {
                        let v = 10;
                        unsafe { fmi2SetInteger(f.c, &param(name), 1, &v) };
                    }
                }
                let mut time = 0.0;
                let mut state: fmi2FMUstate = null_mut();
                for c in &calls {
                    calls_made.fetch_add(1, Ordering::Relaxed);
                    let n = f.log.0.lock().unwrap().len();
                    let pick = |i: u16| vrs[usize::from(i) % vrs.len()];
                    let s = unsafe {
                        match *c {
                            Call::SetReal(v, p, raw) => {
                                let x = if p < 200 {
                                    VALUES[usize::from(p) % VALUES.len()]
                                } else {
                                    raw
                                };
                                fmi2SetReal(f.c, &pick(v), 1, &x)
                            }
                            Call::SetInteger(v, x) => fmi2SetInteger(f.c, &pick(v), 1, &x),
                            Call::GetReal(v) => {
                                let mut y = 0.0;
                                let s = fmi2GetReal(f.c, &pick(v), 1, &mut y);
                                if s == OK || s == WARNING {
                                    prop_assert!(
                                        y.is_finite(),
                                        "{} = {y} with status {s}",
                                        pick(v)
                                    );
                                }
                                s
                            }
                            Call::GetInteger(v) => {
                                let mut y = 0;
                                fmi2GetInteger(f.c, &pick(v), 1, &mut y)
                            }
                            Call::Setup(defined, p) => {
                                let stop = [0.0, 1e-3, 0.01, -1.0, f64::NAN][usize::from(p) % 5];
                                fmi2SetupExperiment(f.c, 0, 0.0, 0.0, i32::from(defined), stop)
                            }
                            Call::EnterInit => fmi2EnterInitializationMode(f.c),
                            Call::ExitInit => fmi2ExitInitializationMode(f.c),
                            Call::DoStep(now, p) => {
                                let h = STEPS[usize::from(p) % STEPS.len()];
                                let t = if now { time } else { time + 1e-3 };
                                let s = fmi2DoStep(f.c, t, h, 0);
                                if s == OK {
                                    time = t + h;
                                }
                                s
                            }
                            Call::Terminate => fmi2Terminate(f.c),
                            Call::Reset => {
                                let s = fmi2Reset(f.c);
                                if s == OK {
                                    time = 0.0;
                                }
                                s
                            }
                            Call::SaveState => fmi2GetFMUstate(f.c, &mut state),
                            Call::RestoreState => {
                                if state.is_null() {
                                    continue;
                                }
                                fmi2SetFMUstate(f.c, state)
                            }
                            Call::DirDeriv(a, b) => {
                                let (u, k, seed) = (pick(a), pick(b), 1.0);
                                let mut d = 0.0;
                                let s =
                                    fmi2GetDirectionalDerivative(f.c, &u, 1, &k, 1, &seed, &mut d);
                                if s == OK {
                                    prop_assert!(d.is_finite(), "∂{u}/∂{k} = {d}");
                                }
                                s
                            }
                        }
                    };
                    status_ok(s, &f, &format!("{c:?}"), n)?;
                    if s == OK && matches!(c, Call::RestoreState) {
                        // The restored time is the saved one: read it back.
                        let mut t = 0.0;
                        unsafe { fmi2GetReal(f.c, &0, 1, &mut t) };
                        time = t;
                    }
                }
                // Every output readable with OK is finite at the end too.
                for &vr in &vrs {
                    let mut y = 0.0;
                    let s = unsafe { fmi2GetReal(f.c, &vr, 1, &mut y) };
                    if s == OK {
                        prop_assert!(y.is_finite(), "{vr} = {y} at the end");
                    }
                }
                if !state.is_null() {
                    unsafe { fmi2FreeFMUstate(f.c, &mut state) };
                }
                Ok(())
            })
            .unwrap();
        eprintln!(
            "fuzz SlabTrack C API: {cases} call sequences, {} calls, no Fatal, no panic, {:.1} s",
            calls_made.load(Ordering::Relaxed),
            start.elapsed().as_secs_f64()
        );
    }
}
