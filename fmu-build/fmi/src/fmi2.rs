//! The FMI 2.0 co-simulation functions, generic over the [`Model`]; [`crate::export_fmi2!`]
//! emits them as the library's C symbols. Each body is a few lines: arguments become slices and
//! strings through [`crate::ffi`], the work is done by [`Instance`].
//!
//! Model Exchange functions are exported (importers resolve every symbol) and answer
//! "illegal call sequence, allowed in states none", i.e. Error.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use crate::ffi::{self, Logger, call};
use crate::fsm::States;
use crate::instance::{Access, Instance, path_from_uri};
use crate::model::Model;
use crate::status::{Failure, Outcome};
use crate::types::*;
use crate::xml::FmiVersion;
use std::ffi::c_char;

type VR = fmi2ValueReference;

/// `fmi2GetTypesPlatform`.
pub unsafe fn fmi2GetTypesPlatform<M: Model>() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
pub unsafe fn fmi2GetVersion<M: Model>() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging`.
pub unsafe fn fmi2SetDebugLogging<M: Model>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2SetDebugLogging", States::USABLE, |i| {
            ffi::slice(categories, n, "categories")?;
            i.logger.logging_on = on != 0;
            Ok(Outcome::Ok)
        })
    }
}

/// `fmi2Instantiate`.
pub unsafe fn fmi2Instantiate<M: Model>(
    name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resources: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let callbacks = unsafe { ffi::fmi2_callbacks(functions) };
    let name = unsafe { ffi::str_arg(name) }.map(|s| s.into_owned());
    let guid = unsafe { ffi::str_arg(guid) }.map(|s| s.into_owned());
    let resources = unsafe { ffi::str_arg(resources) }.map(|s| s.into_owned());
    let logger = Logger::fmi2(
        callbacks.as_ref(),
        name.as_deref().unwrap_or(""),
        logging_on != 0,
    );
    ffi::instantiate::<M>("fmi2Instantiate", logger, || {
        if name.as_deref().is_none_or(str::is_empty) {
            return Err(Failure::error("instanceName must be a non-empty string"));
        }
        if fmu_type != FMI2_COSIMULATION {
            return Err(Failure::error(format!(
                "fmuType = {fmu_type}: {} supports Co-Simulation (1) only",
                M::info().model_name
            )));
        }
        let dir = resources.as_deref().and_then(path_from_uri);
        Instance::<M>::new(FmiVersion::Fmi2, guid.as_deref(), dir.as_deref())
    })
}

/// `fmi2FreeInstance`.
pub unsafe fn fmi2FreeInstance<M: Model>(c: fmi2Component) {
    unsafe { ffi::free_instance::<M>(c) }
}

/// `fmi2SetupExperiment`.
pub unsafe fn fmi2SetupExperiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start: fmi2Real,
    stop_defined: fmi2Boolean,
    stop: fmi2Real,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2SetupExperiment", States::INSTANTIATED, |i| {
            i.setup_experiment(start, (stop_defined != 0).then_some(stop))
        })
    }
}

/// `fmi2EnterInitializationMode`.
pub unsafe fn fmi2EnterInitializationMode<M: Model>(c: fmi2Component) -> FmiStatusCode {
    unsafe {
        call::<M>(
            c,
            "fmi2EnterInitializationMode",
            States::INSTANTIATED,
            |i| i.enter_initialization(None),
        )
    }
}

/// `fmi2ExitInitializationMode`.
pub unsafe fn fmi2ExitInitializationMode<M: Model>(c: fmi2Component) -> FmiStatusCode {
    unsafe {
        call::<M>(
            c,
            "fmi2ExitInitializationMode",
            States::INITIALIZATION,
            |i| i.exit_initialization(),
        )
    }
}

/// `fmi2Terminate`.
pub unsafe fn fmi2Terminate<M: Model>(c: fmi2Component) -> FmiStatusCode {
    unsafe { call::<M>(c, "fmi2Terminate", States::TERMINATE, |i| i.terminate()) }
}

/// `fmi2Reset`.
pub unsafe fn fmi2Reset<M: Model>(c: fmi2Component) -> FmiStatusCode {
    unsafe { call::<M>(c, "fmi2Reset", States::USABLE, |i| i.reset()) }
}

/// `fmi2GetReal`.
pub unsafe fn fmi2GetReal<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *mut fmi2Real,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2GetReal", States::GET, |i| {
            i.get_reals(
                ffi::slice(vr, n, "vr[]")?,
                ffi::slice_mut(value, n, "value[]")?,
            )
        })
    }
}

/// `fmi2GetInteger` (Integer and Enumeration variables).
pub unsafe fn fmi2GetInteger<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *mut fmi2Integer,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2GetInteger", States::GET, |i| {
            let out = ffi::slice_mut(value, n, "value[]")?;
            i.get_integers(Access::Fmi2Integer, ffi::slice(vr, n, "vr[]")?, |k, x| {
                out[k] = x
            })
        })
    }
}

/// `fmi2GetBoolean`.
pub unsafe fn fmi2GetBoolean<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *mut fmi2Boolean,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2GetBoolean", States::GET, |i| {
            let out = ffi::slice_mut(value, n, "value[]")?;
            i.get_booleans(ffi::slice(vr, n, "vr[]")?, |k, x| {
                out[k] = fmi2Boolean::from(x)
            })
        })
    }
}

/// `fmi2GetString` (strings stay valid until the next string getter on the instance).
pub unsafe fn fmi2GetString<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *mut fmi2String,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2GetString", States::GET, |i| {
            i.get_strings(
                ffi::slice(vr, n, "vr[]")?,
                ffi::slice_mut(value, n, "value[]")?,
            )
        })
    }
}

/// `fmi2SetReal`.
pub unsafe fn fmi2SetReal<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *const fmi2Real,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2SetReal", States::SET, |i| {
            i.set_reals(ffi::slice(vr, n, "vr[]")?, ffi::slice(value, n, "value[]")?)
        })
    }
}

/// `fmi2SetInteger`.
pub unsafe fn fmi2SetInteger<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *const fmi2Integer,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2SetInteger", States::SET, |i| {
            let values: Vec<i64> = ffi::slice(value, n, "value[]")?
                .iter()
                .map(|x| i64::from(*x))
                .collect();
            i.set_integers(Access::Fmi2Integer, ffi::slice(vr, n, "vr[]")?, &values)
        })
    }
}

/// `fmi2SetBoolean`.
pub unsafe fn fmi2SetBoolean<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *const fmi2Boolean,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2SetBoolean", States::SET, |i| {
            let values: Vec<bool> = ffi::slice(value, n, "value[]")?
                .iter()
                .map(|x| *x != 0)
                .collect();
            i.set_booleans(ffi::slice(vr, n, "vr[]")?, &values)
        })
    }
}

/// `fmi2SetString`.
pub unsafe fn fmi2SetString<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *const fmi2String,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2SetString", States::SET, |i| {
            let mut values = Vec::with_capacity(n);
            for p in ffi::slice(value, n, "value[]")? {
                values.push(
                    ffi::str_arg(*p)
                        .ok_or_else(|| Failure::error("value[] contains a null string"))?
                        .into_owned(),
                );
            }
            i.set_strings(ffi::slice(vr, n, "vr[]")?, &values)
        })
    }
}

/// `fmi2GetFMUstate`.
pub unsafe fn fmi2GetFMUstate<M: Model>(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2GetFMUstate", States::USABLE, |i| {
            ffi::store_state::<M>(state, i.save()?)
        })
    }
}

/// `fmi2SetFMUstate`.
pub unsafe fn fmi2SetFMUstate<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2SetFMUstate", States::USABLE, |i| {
            i.restore(ffi::state_ref::<M>(state)?)
        })
    }
}

/// `fmi2FreeFMUstate`.
pub unsafe fn fmi2FreeFMUstate<M: Model>(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2FreeFMUstate", States::USABLE, |_| {
            ffi::free_state::<M>(state)
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
pub unsafe fn fmi2SerializedFMUstateSize<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2SerializedFMUstateSize", States::USABLE, |i| {
            let n = i.serialized(ffi::state_ref::<M>(state)?)?.len();
            ffi::write(size, n, "size")?;
            Ok(Outcome::Ok)
        })
    }
}

/// `fmi2SerializeFMUstate`.
pub unsafe fn fmi2SerializeFMUstate<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2SerializeFMUstate", States::USABLE, |i| {
            let data = i.serialized(ffi::state_ref::<M>(state)?)?;
            if data.len() != size {
                return Err(Failure::error(format!(
                    "size = {size}, expected {} (from fmi2SerializedFMUstateSize)",
                    data.len()
                )));
            }
            ffi::slice_mut(bytes as *mut u8, size, "serializedState[]")?.copy_from_slice(data);
            Ok(Outcome::Ok)
        })
    }
}

/// `fmi2DeSerializeFMUstate`.
pub unsafe fn fmi2DeSerializeFMUstate<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2DeSerializeFMUstate", States::USABLE, |i| {
            let snapshot =
                i.deserialize(ffi::slice(bytes as *const u8, size, "serializedState[]")?)?;
            ffi::store_state::<M>(state, snapshot)
        })
    }
}

/// `fmi2GetDirectionalDerivative`.
pub unsafe fn fmi2GetDirectionalDerivative<M: Model>(
    c: fmi2Component,
    unknowns: *const VR,
    n_unknown: usize,
    knowns: *const VR,
    n_known: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2GetDirectionalDerivative", States::DERIVATIVE, |i| {
            i.directional_derivative(
                ffi::slice(unknowns, n_unknown, "vUnknown_ref[]")?,
                ffi::slice(knowns, n_known, "vKnown_ref[]")?,
                ffi::slice(dv_known, n_known, "dvKnown[]")?,
                ffi::slice_mut(dv_unknown, n_unknown, "dvUnknown[]")?,
            )
        })
    }
}

fn unsupported(what: &str) -> Failure {
    Failure::error(format!("{what} is not supported by this FMU"))
}

/// `fmi2SetRealInputDerivatives` (not supported: `canInterpolateInputs = false`).
pub unsafe fn fmi2SetRealInputDerivatives<M: Model>(
    c: fmi2Component,
    _vr: *const VR,
    _n: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2SetRealInputDerivatives", States::SET, |_| {
            Err(unsupported(
                "input interpolation (canInterpolateInputs = false)",
            ))
        })
    }
}

/// `fmi2GetRealOutputDerivatives` (not supported: `maxOutputDerivativeOrder = 0`).
pub unsafe fn fmi2GetRealOutputDerivatives<M: Model>(
    c: fmi2Component,
    _vr: *const VR,
    _n: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2GetRealOutputDerivatives", States::GET, |_| {
            Err(unsupported(
                "output derivatives (maxOutputDerivativeOrder = 0)",
            ))
        })
    }
}

/// `fmi2DoStep`.
pub unsafe fn fmi2DoStep<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_prior: fmi2Boolean,
) -> FmiStatusCode {
    unsafe { call::<M>(c, "fmi2DoStep", States::STEP, |i| i.do_step(t, h)) }
}

/// `fmi2CancelStep` (steps are synchronous: never in progress).
pub unsafe fn fmi2CancelStep<M: Model>(c: fmi2Component) -> FmiStatusCode {
    unsafe { call::<M>(c, "fmi2CancelStep", States::NONE, |_| Ok(Outcome::Ok)) }
}

/// `fmi2GetStatus` (only meaningful for asynchronous steps, which this FMU does not do).
pub unsafe fn fmi2GetStatus<M: Model>(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    _value: *mut FmiStatusCode,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2GetStatus", States::GET, |_| {
            Err(Failure::discard(
                "no asynchronous step status: doStep is synchronous",
            ))
        })
    }
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime`.
pub unsafe fn fmi2GetRealStatus<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2GetRealStatus", States::GET, |i| {
            if kind != FMI2_LAST_SUCCESSFUL_TIME {
                return Err(Failure::discard(format!(
                    "status kind {kind} has no real value (only fmi2LastSuccessfulTime = 2)"
                )));
            }
            ffi::write(value, i.model.time(), "value")?;
            Ok(Outcome::Ok)
        })
    }
}

/// `fmi2GetIntegerStatus` (no integer status kinds exist).
pub unsafe fn fmi2GetIntegerStatus<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2GetIntegerStatus", States::GET, |_| {
            Err(Failure::discard(format!(
                "status kind {kind} has no integer value"
            )))
        })
    }
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` (the FMU never asks to terminate).
pub unsafe fn fmi2GetBooleanStatus<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2GetBooleanStatus", States::GET, |_| {
            if kind != FMI2_TERMINATED {
                return Err(Failure::discard(format!(
                    "status kind {kind} has no boolean value (only fmi2Terminated = 3)"
                )));
            }
            ffi::write(value, 0, "value")?;
            Ok(Outcome::Ok)
        })
    }
}

/// `fmi2GetStringStatus` (only `fmi2PendingStatus`, never pending here).
pub unsafe fn fmi2GetStringStatus<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2String,
) -> FmiStatusCode {
    unsafe {
        call::<M>(c, "fmi2GetStringStatus", States::GET, |_| {
            Err(Failure::discard(format!(
                "status kind {kind}: no pending asynchronous step"
            )))
        })
    }
}

macro_rules! model_exchange_only {
    ($($name:ident ( $($arg:ident : $t:ty),* );)*) => {$(
        #[doc = concat!("`", stringify!($name), "` (Model Exchange: not supported, returns Error).")]
        pub unsafe fn $name<M: Model>(c: fmi2Component, $(_: $t),*) -> FmiStatusCode {
            unsafe { call::<M>(c, stringify!($name), States::NONE, |_| Ok(Outcome::Ok)) }
        }
    )*};
}

model_exchange_only! {
    fmi2EnterEventMode();
    fmi2NewDiscreteStates(info: *mut fmi2EventInfo);
    fmi2EnterContinuousTimeMode();
    fmi2CompletedIntegratorStep(no_prior: fmi2Boolean, enter_event: *mut fmi2Boolean, terminate: *mut fmi2Boolean);
    fmi2SetTime(time: fmi2Real);
    fmi2SetContinuousStates(x: *const fmi2Real, nx: usize);
    fmi2GetDerivatives(dx: *mut fmi2Real, nx: usize);
    fmi2GetEventIndicators(z: *mut fmi2Real, nz: usize);
    fmi2GetContinuousStates(x: *mut fmi2Real, nx: usize);
    fmi2GetNominalsOfContinuousStates(x: *mut fmi2Real, nx: usize);
}

/// Emits every FMI 2.0 function as a C symbol of the invoking cdylib, for the model type given.
///
/// ```ignore
/// slabtrack_fmi::export_fmi2!(SlabTrackModel);
/// ```
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        #[doc(hidden)]
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        pub mod fmi2_exports {
            use super::*;
            use $crate::types::*;
            use ::std::ffi::c_char;
            $crate::__forward! { $model, fmi2;
                fmi2GetTypesPlatform() -> *const c_char;
                fmi2GetVersion() -> *const c_char;
                fmi2SetDebugLogging(c: fmi2Component, on: fmi2Boolean, n: usize, categories: *const fmi2String) -> FmiStatusCode;
                fmi2Instantiate(name: fmi2String, ty: fmi2Type, guid: fmi2String, resources: fmi2String, functions: *const fmi2CallbackFunctions, visible: fmi2Boolean, logging_on: fmi2Boolean) -> fmi2Component;
                fmi2FreeInstance(c: fmi2Component) -> ();
                fmi2SetupExperiment(c: fmi2Component, tol_defined: fmi2Boolean, tol: fmi2Real, start: fmi2Real, stop_defined: fmi2Boolean, stop: fmi2Real) -> FmiStatusCode;
                fmi2EnterInitializationMode(c: fmi2Component) -> FmiStatusCode;
                fmi2ExitInitializationMode(c: fmi2Component) -> FmiStatusCode;
                fmi2Terminate(c: fmi2Component) -> FmiStatusCode;
                fmi2Reset(c: fmi2Component) -> FmiStatusCode;
                fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *mut fmi2Real) -> FmiStatusCode;
                fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *mut fmi2Integer) -> FmiStatusCode;
                fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *mut fmi2Boolean) -> FmiStatusCode;
                fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *mut fmi2String) -> FmiStatusCode;
                fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *const fmi2Real) -> FmiStatusCode;
                fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *const fmi2Integer) -> FmiStatusCode;
                fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *const fmi2Boolean) -> FmiStatusCode;
                fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, value: *const fmi2String) -> FmiStatusCode;
                fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> FmiStatusCode;
                fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> FmiStatusCode;
                fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> FmiStatusCode;
                fmi2SerializedFMUstateSize(c: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> FmiStatusCode;
                fmi2SerializeFMUstate(c: fmi2Component, state: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize) -> FmiStatusCode;
                fmi2DeSerializeFMUstate(c: fmi2Component, bytes: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate) -> FmiStatusCode;
                fmi2GetDirectionalDerivative(c: fmi2Component, unknowns: *const fmi2ValueReference, n_unknown: usize, knowns: *const fmi2ValueReference, n_known: usize, dv_known: *const fmi2Real, dv_unknown: *mut fmi2Real) -> FmiStatusCode;
                fmi2EnterEventMode(c: fmi2Component) -> FmiStatusCode;
                fmi2NewDiscreteStates(c: fmi2Component, info: *mut fmi2EventInfo) -> FmiStatusCode;
                fmi2EnterContinuousTimeMode(c: fmi2Component) -> FmiStatusCode;
                fmi2CompletedIntegratorStep(c: fmi2Component, no_prior: fmi2Boolean, enter_event: *mut fmi2Boolean, terminate: *mut fmi2Boolean) -> FmiStatusCode;
                fmi2SetTime(c: fmi2Component, time: fmi2Real) -> FmiStatusCode;
                fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> FmiStatusCode;
                fmi2GetDerivatives(c: fmi2Component, dx: *mut fmi2Real, nx: usize) -> FmiStatusCode;
                fmi2GetEventIndicators(c: fmi2Component, z: *mut fmi2Real, nz: usize) -> FmiStatusCode;
                fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> FmiStatusCode;
                fmi2GetNominalsOfContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> FmiStatusCode;
                fmi2SetRealInputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, order: *const fmi2Integer, value: *const fmi2Real) -> FmiStatusCode;
                fmi2GetRealOutputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, order: *const fmi2Integer, value: *mut fmi2Real) -> FmiStatusCode;
                fmi2DoStep(c: fmi2Component, t: fmi2Real, h: fmi2Real, no_prior: fmi2Boolean) -> FmiStatusCode;
                fmi2CancelStep(c: fmi2Component) -> FmiStatusCode;
                fmi2GetStatus(c: fmi2Component, kind: fmi2StatusKind, value: *mut FmiStatusCode) -> FmiStatusCode;
                fmi2GetRealStatus(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> FmiStatusCode;
                fmi2GetIntegerStatus(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Integer) -> FmiStatusCode;
                fmi2GetBooleanStatus(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Boolean) -> FmiStatusCode;
                fmi2GetStringStatus(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2String) -> FmiStatusCode;
            }
        }
        pub use fmi2_exports::*;
    };
}

/// Internal: one exported C function per entry, forwarding to `$crate::$module::$name::<$model>`.
#[doc(hidden)]
#[macro_export]
macro_rules! __forward {
    ($model:ty, $module:ident; $( $name:ident ( $($arg:ident : $t:ty),* ) -> $ret:ty ;)*) => {$(
        #[doc = concat!("The C symbol `", stringify!($name), "`.")]
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name($($arg: $t),*) -> $ret {
            unsafe { $crate::$module::$name::<$model>($($arg),*) }
        }
    )*};
}
