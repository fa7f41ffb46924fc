//! The boundary through its C interface, with a toy model: `y = k·u + x`, `ẋ = u`.
//!
//! The toy's `do_step` panics when `u = 13` — the forced panic lives in this test's model, so no
//! hook ships in the real FMUs. The exported functions are called directly (the macros expand in
//! this test crate exactly as in an FMU's cdylib).
#![allow(non_snake_case)]
#![allow(
    clippy::undocumented_unsafe_blocks,
    reason = "each block calls an exported C function with pointers to the test's own locals, or with bad pointers on purpose: what the pointers are is the test"
)]

use serde::{Deserialize, Serialize};
use slabtrack_fmi_export::types::*;
use slabtrack_fmi_export::*;
use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

const VR_K: u32 = 1;
const VR_U: u32 = 2;
const VR_Y: u32 = 3;

#[derive(Clone, Serialize, Deserialize)]
pub struct ToyState {
    k: f64,
    u: f64,
    x: f64,
    t: f64,
}

pub struct Toy(ToyState);

impl Model for Toy {
    type Config = ();
    type State = ToyState;

    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "Toy",
            model_identifier: "Toy",
            description: "test model",
            version: "1",
            default_experiment: None,
        }
    }
    fn default_config() {}
    fn parse_config(_: &str) -> FmiResult<()> {
        Ok(())
    }
    fn config_text(_: &()) -> String {
        String::new()
    }
    fn variables(_: &()) -> VariableTable {
        let mut t = VariableTable::default();
        let real = |name: &str, vr, causality, variability, initial, start: Option<f64>| Variable {
            name: name.into(),
            vr,
            ty: VarType::Real {
                unit: "m".into(),
                start,
                min: Some(0.0),
                max: Some(100.0),
                nominal: None,
            },
            causality,
            variability,
            initial,
            description: String::new(),
        };
        t.push(real(
            "time",
            0,
            Causality::Independent,
            Variability::Continuous,
            None,
            None,
        ));
        t.push(real(
            "k",
            VR_K,
            Causality::Parameter,
            Variability::Fixed,
            Some(Initial::Exact),
            Some(2.0),
        ));
        t.push(real(
            "u",
            VR_U,
            Causality::Input,
            Variability::Continuous,
            None,
            Some(1.0),
        ));
        t.push(real(
            "y",
            VR_Y,
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Calculated),
            None,
        ));
        t.depends(VR_Y, vec![VR_U]);
        t.finish()
    }
    fn new(_: ()) -> FmiResult<Toy> {
        Ok(Toy(ToyState {
            k: 2.0,
            u: 1.0,
            x: 0.0,
            t: 0.0,
        }))
    }
    fn reset(&mut self) -> FmiResult {
        *self = Toy::new(())?;
        Ok(Outcome::Ok)
    }
    fn enter_initialization(&mut self, start: f64, _: Option<f64>) -> FmiResult {
        self.0.t = start;
        Ok(Outcome::Ok)
    }
    fn exit_initialization(&mut self) -> FmiResult {
        Ok(Outcome::Ok)
    }
    fn refresh(&mut self) -> FmiResult {
        Ok(Outcome::Ok)
    }
    fn get_real(&self, vr: u32) -> f64 {
        match vr {
            0 => self.0.t,
            VR_K => self.0.k,
            VR_U => self.0.u,
            _ => self.0.k * self.0.u + self.0.x,
        }
    }
    fn set_real(&mut self, vr: u32, value: f64) -> FmiResult {
        match vr {
            VR_K => self.0.k = value,
            _ => self.0.u = value,
        }
        Ok(Outcome::Ok)
    }
    fn get_integer(&self, _: u32) -> i32 {
        unreachable!("no integer variables")
    }
    fn set_integer(&mut self, _: u32, _: i32) -> FmiResult {
        unreachable!("no integer variables")
    }
    fn time(&self) -> f64 {
        self.0.t
    }
    fn do_step(&mut self, _t: f64, h: f64) -> FmiResult {
        assert!(self.0.u != 13.0, "unlucky input");
        // A rounding-sensitive update, so that a wrong rollback shows in the bits.
        self.0.x = (self.0.x + self.0.u * h).sin() * 1.000_000_1 + 0.1;
        self.0.t += h;
        Ok(Outcome::Ok)
    }
    fn save(&self) -> FmiResult<ToyState> {
        Ok(self.0.clone())
    }
    fn restore(&mut self, s: &ToyState) -> FmiResult {
        self.0 = s.clone();
        Ok(Outcome::Ok)
    }
    fn directional_derivative(
        &mut self,
        _: &[u32],
        _: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> FmiResult {
        out[0] = self.0.k * seed[0];
        Ok(Outcome::Ok)
    }
}

export_fmi2!(Toy);
export_fmi3!(Toy);

/// Messages collected by the test loggers.
struct Log(Mutex<Vec<(i32, String)>>);

impl Log {
    fn new() -> Box<Log> {
        Box::new(Log(Mutex::new(Vec::new())))
    }
    fn last(&self) -> String {
        self.0
            .lock()
            .unwrap()
            .last()
            .map(|m| m.1.clone())
            .unwrap_or_default()
    }
    fn env(&self) -> *mut c_void {
        self as *const Log as *mut c_void
    }
}

// Stable Rust cannot define a C-variadic function; with the format fixed to "%s" the message is
// the one variadic pointer argument, which the x86-64 and AArch64 calling conventions pass like a
// sixth fixed pointer argument.
unsafe extern "C" fn log2(
    env: *mut c_void,
    _name: *const c_char,
    status: i32,
    _cat: *const c_char,
    fmt: *const c_char,
    msg: *const c_char,
) {
    let log = unsafe { &*(env as *const Log) };
    assert_eq!(unsafe { CStr::from_ptr(fmt) }.to_str().unwrap(), "%s");
    let m = unsafe { CStr::from_ptr(msg) }
        .to_string_lossy()
        .into_owned();
    log.0.lock().unwrap().push((status, m));
}

unsafe extern "C" fn log3(env: *mut c_void, status: i32, _cat: *const c_char, msg: *const c_char) {
    let log = unsafe { &*(env as *const Log) };
    let m = unsafe { CStr::from_ptr(msg) }
        .to_string_lossy()
        .into_owned();
    log.0.lock().unwrap().push((status, m));
}

fn callbacks(log: &Log) -> fmi2CallbackFunctions {
    type Fixed = unsafe extern "C" fn(
        *mut c_void,
        *const c_char,
        i32,
        *const c_char,
        *const c_char,
        *const c_char,
    );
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
        componentEnvironment: log.env(),
    }
}

fn guid() -> CString {
    CString::new(description::token::<Toy>(FmiVersion::Fmi2, &())).unwrap()
}

fn instantiate2(log: &Log, cb: &fmi2CallbackFunctions) -> fmi2Component {
    let c = unsafe { fmi2Instantiate(c"toy".as_ptr(), 1, guid().as_ptr(), null(), cb, 0, 0) };
    assert!(!c.is_null(), "{}", log.last());
    c
}

fn init2(c: fmi2Component) {
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi2EnterInitializationMode(c), OK);
        assert_eq!(fmi2ExitInitializationMode(c), OK);
    }
}

fn get(c: fmi2Component, vr: u32) -> f64 {
    let mut y = f64::NAN;
    assert_eq!(unsafe { fmi2GetReal(c, &vr, 1, &mut y) }, OK);
    y
}

#[test]
fn every_function_rejects_a_null_instance() {
    unsafe {
        assert_eq!(fmi2DoStep(null_mut(), 0.0, 0.1, 0), ERROR);
        assert_eq!(fmi2EnterInitializationMode(null_mut()), ERROR);
        assert_eq!(fmi2GetReal(null_mut(), &VR_Y, 1, &mut 0.0), ERROR);
        assert_eq!(
            fmi3DoStep(
                null_mut(),
                0.0,
                0.1,
                0,
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut()
            ),
            ERROR
        );
        fmi2FreeInstance(null_mut());
        fmi3FreeInstance(null_mut());
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_str().unwrap(),
            "default"
        );
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str().unwrap(), "2.0");
        assert_eq!(CStr::from_ptr(fmi3GetVersion()).to_str().unwrap(), "3.0");
    }
}

#[test]
fn illegal_call_sequences_are_errors_that_lose_nothing() {
    let log = Log::new();
    let cb = callbacks(&log);
    let c = instantiate2(&log, &cb);
    unsafe {
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), ERROR);
        assert_eq!(
            log.last(),
            "fmi2DoStep: illegal call sequence, allowed in states StepComplete (now Instantiated)"
        );
        assert_eq!(fmi2ExitInitializationMode(c), ERROR);
        assert_eq!(fmi2EnterEventMode(c), ERROR);
        assert!(
            log.last().contains("allowed in states none"),
            "{}",
            log.last()
        );
        init2(c);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), ERROR);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), OK);
        assert_eq!(fmi2DoStep(c, 0.5, 0.1, 0), ERROR);
        assert!(
            log.last()
                .contains("currentCommunicationPoint = 0.5, expected 0.1"),
            "{}",
            log.last()
        );
        assert_eq!(fmi2DoStep(c, 0.1, 0.0, 0), ERROR);
        assert_eq!(fmi2DoStep(c, 0.1, -1.0, 0), ERROR);
        assert!(
            log.last().contains("communicationStepSize = -1"),
            "{}",
            log.last()
        );
        assert_eq!(fmi2SetReal(c, &VR_K, 1, &3.0), ERROR);
        assert!(
            log.last().contains("k is a fixed parameter"),
            "{}",
            log.last()
        );
        assert_eq!(fmi2SetReal(c, &VR_Y, 1, &3.0), ERROR);
        assert_eq!(fmi2SetReal(c, &99, 1, &3.0), ERROR);
        assert!(
            log.last().contains("unknown value reference 99"),
            "{}",
            log.last()
        );
        assert_eq!(fmi2GetInteger(c, &VR_Y, 1, &mut 0), ERROR);
        assert!(
            log.last().contains("is a Float64 variable, not Integer"),
            "{}",
            log.last()
        );
        // Still usable after all of that.
        assert_eq!(fmi2DoStep(c, 0.1, 0.1, 0), OK);
        assert_eq!(fmi2Terminate(c), OK);
        assert_eq!(fmi2DoStep(c, 0.2, 0.1, 0), ERROR);
        assert_eq!(fmi2Reset(c), OK);
        init2(c);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), OK);
        fmi2FreeInstance(c);
    }
}

#[test]
fn nan_and_out_of_range_inputs_are_rejected_and_nothing_is_applied() {
    let log = Log::new();
    let cb = callbacks(&log);
    let c = instantiate2(&log, &cb);
    init2(c);
    unsafe {
        assert_eq!(fmi2SetReal(c, &VR_U, 1, &f64::NAN), ERROR);
        assert_eq!(log.last(), "fmi2SetReal: u = NaN: must be finite");
        assert_eq!(
            fmi2SetReal(c, [VR_U, VR_U].as_ptr(), 2, [5.0, f64::INFINITY].as_ptr()),
            ERROR
        );
        assert_eq!(get(c, VR_U), 1.0, "a rejected batch applies nothing");
        assert_eq!(fmi2SetReal(c, &VR_U, 1, &-1.0), ERROR);
        assert_eq!(log.last(), "fmi2SetReal: u = -1 m: must be in [0, 100]");
        assert_eq!(fmi2SetReal(c, &VR_U, 1, null()), ERROR);
        assert!(log.last().contains("value[] is null"), "{}", log.last());
        assert_eq!(fmi2DoStep(c, 0.0, f64::NAN, 0), ERROR);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), OK);
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_panic_becomes_fatal_and_the_instance_unusable() {
    let log = Log::new();
    let cb = callbacks(&log);
    let c = instantiate2(&log, &cb);
    init2(c);
    unsafe {
        assert_eq!(fmi2SetReal(c, &VR_U, 1, &13.0), OK);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 0), FATAL);
        assert!(
            log.last()
                .contains("fmi2DoStep: internal error (panic: unlucky input)"),
            "{}",
            log.last()
        );
        assert_eq!(fmi2GetReal(c, &VR_Y, 1, &mut 0.0), ERROR);
        assert!(log.last().contains("now Fatal"), "{}", log.last());
        assert_eq!(fmi2Reset(c), ERROR);
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_wrong_guid_is_refused_with_a_message() {
    let log = Log::new();
    let cb = callbacks(&log);
    unsafe {
        let c = fmi2Instantiate(
            c"toy".as_ptr(),
            1,
            c"{nonsense}".as_ptr(),
            null(),
            &cb,
            0,
            0,
        );
        assert!(c.is_null());
        assert!(
            log.last().contains("guid = {nonsense} does not match"),
            "{}",
            log.last()
        );
        let c = fmi2Instantiate(c"toy".as_ptr(), 0, guid().as_ptr(), null(), &cb, 0, 0);
        assert!(c.is_null());
        assert!(
            log.last().contains("Co-Simulation (1) only"),
            "{}",
            log.last()
        );
        let c = fmi3InstantiateCoSimulation(
            c"toy".as_ptr(),
            c"x".as_ptr(),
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
        assert!(c.is_null(), "a null FMI 3 logger is fine");
    }
}

fn run(c: fmi2Component, from: usize, steps: usize) -> Vec<u64> {
    (from..from + steps)
        .map(|n| {
            let u = 1.0 + n as f64 * 0.37;
            unsafe {
                assert_eq!(fmi2SetReal(c, &VR_U, 1, &u), OK);
                assert_eq!(fmi2DoStep(c, n as f64 * 0.01, 0.01, 0), OK);
            }
            get(c, VR_Y).to_bits()
        })
        .collect()
}

#[test]
fn states_roll_back_bit_for_bit_also_through_serialization() {
    let log = Log::new();
    let cb = callbacks(&log);
    let c = instantiate2(&log, &cb);
    init2(c);
    run(c, 0, 10);
    unsafe {
        let mut s: fmi2FMUstate = null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), OK);
        let first = run(c, 10, 20);
        assert_eq!(fmi2SetFMUstate(c, s), OK);
        assert_eq!(run(c, 10, 20), first);
        let mut size = 0;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut size), OK);
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), size), OK);
        assert_eq!(
            fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), size - 1),
            ERROR
        );
        // Into a fresh instance, still Instantiated: the state brings the mode along.
        let fresh = instantiate2(&log, &cb);
        let mut s2: fmi2FMUstate = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(fresh, bytes.as_ptr(), size, &mut s2),
            OK
        );
        assert_eq!(fmi2SetFMUstate(fresh, s2), OK);
        assert_eq!(run(fresh, 10, 20), first);
        assert_eq!(
            fmi2DeSerializeFMUstate(fresh, bytes.as_ptr(), size / 2, &mut s2),
            ERROR
        );
        assert_eq!(fmi2FreeFMUstate(c, &mut s), OK);
        assert!(s.is_null());
        assert_eq!(fmi2SetFMUstate(c, s), ERROR);
        assert_eq!(fmi2FreeFMUstate(fresh, &mut s2), OK);
        fmi2FreeInstance(fresh);
        fmi2FreeInstance(c);
    }
}

#[test]
fn fmi3_steps_and_reports() {
    let log = Log::new();
    let token = CString::new(description::token::<Toy>(FmiVersion::Fmi3, &())).unwrap();
    unsafe {
        let c = fmi3InstantiateCoSimulation(
            c"toy".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            log.env(),
            Some(log3),
            None,
        );
        assert!(!c.is_null(), "{}", log.last());
        assert_eq!(
            fmi3DoStep(
                c,
                0.0,
                0.1,
                0,
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut()
            ),
            ERROR
        );
        assert_eq!(
            log.last(),
            "fmi3DoStep: illegal call sequence, allowed in states StepMode (now Instantiated)"
        );
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(fmi3ExitInitializationMode(c), OK);
        let (mut a, mut b, mut e, mut last) = (1u8, 1u8, 1u8, 0.0);
        assert_eq!(
            fmi3DoStep(c, 0.0, 0.1, 0, &mut a, &mut b, &mut e, &mut last),
            OK
        );
        assert_eq!((a, b, e, last), (0, 0, 0, 0.1));
        let mut y = [0.0];
        assert_eq!(fmi3GetFloat64(c, &VR_Y, 1, y.as_mut_ptr(), 2), ERROR);
        assert!(
            log.last().contains("nValues = 2, expected 1"),
            "{}",
            log.last()
        );
        assert_eq!(fmi3GetFloat32(c, &VR_Y, 1, &mut 0.0f32, 1), ERROR);
        assert!(log.last().contains("not Float32"), "{}", log.last());
        let mut n = 9;
        assert_eq!(fmi3GetNumberOfVariableDependencies(c, VR_Y, &mut n), OK);
        assert_eq!(n, 1);
        let (mut dy, seed) = (0.0, 1.0);
        assert_eq!(
            fmi3GetDirectionalDerivative(c, &VR_Y, 1, &VR_U, 1, &seed, 1, &mut dy, 1),
            OK
        );
        assert_eq!(dy, 2.0);
        assert_eq!(
            fmi3GetDirectionalDerivative(c, &VR_U, 1, &VR_U, 1, &seed, 1, &mut dy, 1),
            ERROR
        );
        assert_eq!(fmi3EnterEventMode(c), ERROR);
        fmi3FreeInstance(c);
    }
}

#[test]
fn instances_on_many_threads_do_not_interfere() {
    let reference = {
        let log = Log::new();
        let cb = callbacks(&log);
        let c = instantiate2(&log, &cb);
        init2(c);
        let r = run(c, 0, 200);
        unsafe { fmi2FreeInstance(c) };
        r
    };
    let handles: Vec<_> = (0..8)
        .map(|_| {
            std::thread::spawn(|| {
                let log = Log::new();
                let cb = callbacks(&log);
                let cs: Vec<_> = (0..4).map(|_| instantiate2(&log, &cb) as usize).collect();
                cs.iter().for_each(|c| init2(*c as fmi2Component));
                let mut out = vec![Vec::new(); 4];
                for chunk in 0..20 {
                    for (k, c) in cs.iter().enumerate() {
                        out[k].extend(run(*c as fmi2Component, chunk * 10, 10));
                    }
                }
                cs.iter()
                    .for_each(|c| unsafe { fmi2FreeInstance(*c as fmi2Component) });
                out
            })
        })
        .collect();
    for h in handles {
        for r in h.join().unwrap() {
            assert_eq!(r, reference);
        }
    }
}

#[test]
fn the_model_description_declares_what_the_table_says() {
    let x2 = description::model_description::<Toy>(FmiVersion::Fmi2, &());
    assert!(x2.contains(&format!(
        "guid=\"{}\"",
        description::token::<Toy>(FmiVersion::Fmi2, &())
    )));
    assert!(
        x2.contains("<Unknown index=\"4\" dependencies=\"3\"/>"),
        "{x2}"
    );
    assert!(x2.contains("canGetAndSetFMUstate=\"true\""));
    let x3 = description::model_description::<Toy>(FmiVersion::Fmi3, &());
    assert!(
        x3.contains("<Output valueReference=\"3\" dependencies=\"2\"/>"),
        "{x3}"
    );
    assert!(x3.contains("canGetAndSetFMUState=\"true\""));
    assert!(x3.contains("providesDirectionalDerivatives=\"true\""));
    assert_ne!(
        description::token::<Toy>(FmiVersion::Fmi2, &()),
        description::token::<Toy>(FmiVersion::Fmi3, &())
    );
}
