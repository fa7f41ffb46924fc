//! The FMI 2.0 co-simulation functions, generic over the [`Model`]; [`crate::export_fmi2!`]
//! emits them as the library's C symbols. Each body is a few lines: arguments become slices and
//! strings through [`crate::ffi`], each body runs on its instance inside [`crate::handle::call`],
//! the work is done by [`Instance`].
//!
//! Model Exchange functions are exported (importers resolve every symbol) and answer
//! "illegal call sequence, allowed in states none", i.e. Error.
//!
//! # Safety
//!
//! Every function here is `unsafe` for the one reason that it receives raw pointers from the
//! importer, and has the contract the FMI 2.0 standard gives the function of the same name:
//!
//! - the instance (`c`) is null or a pointer this library's instantiate function returned and
//!   that has not been freed;
//! - an array argument is null or points to at least as many initialised (input) or writable
//!   (output) elements as its count says: the count that follows it (`nvr`, `n`, `size`, …; in
//!   FMI 2 the value arrays have one element per value reference), and is not aliased by
//!   another output argument;
//! - a single output argument (a size, a state slot, a status, a flag) is null or writable;
//!   a string is null or NUL-terminated; an FMU state is null or one this library created for
//!   the same model and has not freed; a callback is null or a function of the declared type;
//! - all of it valid for the duration of the call.
//!
//! Within it the functions are defensive: null pointers, instances and states that are not this
//! library's (their magic numbers), counts that disagree and illegal call sequences are answered
//! with Error and a logged message, not undefined behaviour.
#![allow(non_snake_case)]

use crate::description::FmiVersion;
use crate::ffi::{self, Logger};
use crate::fsm::States;
use crate::handle::{self, call};
use crate::instance::{Access, Instance, path_from_uri};
use crate::model::Model;
use crate::status::{Failure, Outcome};
use crate::types::*;
use std::ffi::c_char;

type VR = fmi2ValueReference;

/// `fmi2GetTypesPlatform`.
///
/// # Safety
///
/// None beyond the [calling contract](self#safety): the function takes no pointer.
pub unsafe fn fmi2GetTypesPlatform<M: Model>() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
///
/// # Safety
///
/// None beyond the [calling contract](self#safety): the function takes no pointer.
pub unsafe fn fmi2GetVersion<M: Model>() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `categories`.
pub unsafe fn fmi2SetDebugLogging<M: Model>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi2SetDebugLogging", States::USABLE, |i| {
            ffi::slice(categories, n, "categories")?;
            i.logger.logging_on = on != 0;
            Ok(Outcome::Ok)
        })
    }
}

/// `fmi2Instantiate`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `name`, `guid`, `resources`, `functions`.
pub unsafe fn fmi2Instantiate<M: Model>(
    name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resources: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: `functions` is null or points to an `fmi2CallbackFunctions` (the contract above); it is copied.
    let callbacks = unsafe { ffi::fmi2_callbacks(functions) };
    // SAFETY: `name` is null or a NUL-terminated string valid for the call (the contract above).
    let name = unsafe { ffi::str_arg(name) }.map(|s| s.into_owned());
    // SAFETY: `guid` is null or a NUL-terminated string valid for the call (the contract above).
    let guid = unsafe { ffi::str_arg(guid) }.map(|s| s.into_owned());
    // SAFETY: `resources` is null or a NUL-terminated string valid for the call (the contract above).
    let resources = unsafe { ffi::str_arg(resources) }.map(|s| s.into_owned());
    let logger = Logger::fmi2(
        callbacks.as_ref(),
        name.as_deref().unwrap_or(""),
        logging_on != 0,
    );
    handle::instantiate::<M>("fmi2Instantiate", logger, || {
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
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi2FreeInstance<M: Model>(c: fmi2Component) {
    // SAFETY: `c` is null or an instance of this library, not used after this call (the contract above).
    unsafe { handle::free_instance::<M>(c) }
}

/// `fmi2SetupExperiment`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi2SetupExperiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start: fmi2Real,
    stop_defined: fmi2Boolean,
    stop: fmi2Real,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi2SetupExperiment", States::INSTANTIATED, |i| {
            i.setup_experiment(start, (stop_defined != 0).then_some(stop))
        })
    }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi2EnterInitializationMode<M: Model>(c: fmi2Component) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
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
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi2ExitInitializationMode<M: Model>(c: fmi2Component) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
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
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi2Terminate<M: Model>(c: fmi2Component) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe { call::<M>(c, "fmi2Terminate", States::TERMINATE, |i| i.terminate()) }
}

/// `fmi2Reset`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi2Reset<M: Model>(c: fmi2Component) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe { call::<M>(c, "fmi2Reset", States::USABLE, |i| i.reset()) }
}

/// `fmi2GetReal`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `value`.
pub unsafe fn fmi2GetReal<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *mut fmi2Real,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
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
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `value`.
pub unsafe fn fmi2GetInteger<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *mut fmi2Integer,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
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
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `value`.
pub unsafe fn fmi2GetBoolean<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *mut fmi2Boolean,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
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
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `value`.
pub unsafe fn fmi2GetString<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *mut fmi2String,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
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
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `value`.
pub unsafe fn fmi2SetReal<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *const fmi2Real,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi2SetReal", States::SET, |i| {
            i.set_reals(ffi::slice(vr, n, "vr[]")?, ffi::slice(value, n, "value[]")?)
        })
    }
}

/// `fmi2SetInteger`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `value`.
pub unsafe fn fmi2SetInteger<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *const fmi2Integer,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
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
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `value`.
pub unsafe fn fmi2SetBoolean<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *const fmi2Boolean,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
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
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `value`.
pub unsafe fn fmi2SetString<M: Model>(
    c: fmi2Component,
    vr: *const VR,
    n: usize,
    value: *const fmi2String,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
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
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `state`.
pub unsafe fn fmi2GetFMUstate<M: Model>(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi2GetFMUstate", States::USABLE, |i| {
            handle::store_state::<M>(state, i.save()?)
        })
    }
}

/// `fmi2SetFMUstate`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `state`.
pub unsafe fn fmi2SetFMUstate<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi2SetFMUstate", States::USABLE, |i| {
            i.restore(handle::state_ref::<M>(state)?)
        })
    }
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `state`.
pub unsafe fn fmi2FreeFMUstate<M: Model>(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi2FreeFMUstate", States::USABLE, |_| {
            handle::free_state::<M>(state)
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `state`, `size`.
pub unsafe fn fmi2SerializedFMUstateSize<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi2SerializedFMUstateSize", States::USABLE, |i| {
            let n = i.serialized(handle::state_ref::<M>(state)?)?.len();
            ffi::write(size, n, "size")?;
            Ok(Outcome::Ok)
        })
    }
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `state`, `bytes`.
pub unsafe fn fmi2SerializeFMUstate<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi2SerializeFMUstate", States::USABLE, |i| {
            let data = i.serialized(handle::state_ref::<M>(state)?)?;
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
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `bytes`, `state`.
pub unsafe fn fmi2DeSerializeFMUstate<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi2DeSerializeFMUstate", States::USABLE, |i| {
            let snapshot =
                i.deserialize(ffi::slice(bytes as *const u8, size, "serializedState[]")?)?;
            handle::store_state::<M>(state, snapshot)
        })
    }
}

/// `fmi2GetDirectionalDerivative`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `unknowns`, `knowns`, `dv_known`, `dv_unknown`.
pub unsafe fn fmi2GetDirectionalDerivative<M: Model>(
    c: fmi2Component,
    unknowns: *const VR,
    n_unknown: usize,
    knowns: *const VR,
    n_known: usize,
    dv_known: *const fmi2Real,
    dv_unknown: *mut fmi2Real,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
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
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi2SetRealInputDerivatives<M: Model>(
    c: fmi2Component,
    _vr: *const VR,
    _n: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi2SetRealInputDerivatives", States::SET, |_| {
            Err(unsupported(
                "input interpolation (canInterpolateInputs = false)",
            ))
        })
    }
}

/// `fmi2GetRealOutputDerivatives` (not supported: `maxOutputDerivativeOrder = 0`).
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi2GetRealOutputDerivatives<M: Model>(
    c: fmi2Component,
    _vr: *const VR,
    _n: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi2GetRealOutputDerivatives", States::GET, |_| {
            Err(unsupported(
                "output derivatives (maxOutputDerivativeOrder = 0)",
            ))
        })
    }
}

/// `fmi2DoStep`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi2DoStep<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_prior: fmi2Boolean,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe { call::<M>(c, "fmi2DoStep", States::STEP, |i| i.do_step(t, h)) }
}

/// `fmi2CancelStep` (steps are synchronous: never in progress).
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi2CancelStep<M: Model>(c: fmi2Component) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe { call::<M>(c, "fmi2CancelStep", States::NONE, |_| Ok(Outcome::Ok)) }
}

/// `fmi2GetStatus` (only meaningful for asynchronous steps, which this FMU does not do).
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi2GetStatus<M: Model>(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    _value: *mut FmiStatusCode,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi2GetStatus", States::GET, |_| {
            Err(Failure::discard(
                "no asynchronous step status: doStep is synchronous",
            ))
        })
    }
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `value`.
pub unsafe fn fmi2GetRealStatus<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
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
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi2GetIntegerStatus<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi2GetIntegerStatus", States::GET, |_| {
            Err(Failure::discard(format!(
                "status kind {kind} has no integer value"
            )))
        })
    }
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` (the FMU never asks to terminate).
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `value`.
pub unsafe fn fmi2GetBooleanStatus<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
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
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi2GetStringStatus<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2String,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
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
        ///
        /// # Safety
        ///
        /// The [calling contract](self#safety) of the module holds for `c`.
        pub unsafe fn $name<M: Model>(c: fmi2Component, $(_: $t),*) -> FmiStatusCode {
            // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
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

/// Emits every FMI 2.0 function as a C symbol of the invoking cdylib, for the model type given
/// (the signatures are those of [`slabtrack_fmi_types::fmi2_functions!`]).
///
/// ```ignore
/// slabtrack_fmi_export::export_fmi2!(SlabTrackModel);
/// ```
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        #[doc(hidden)]
        #[allow(non_snake_case)]
        pub mod fmi2_exports {
            use super::*;
            use $crate::types::*;
            $crate::types::fmi2_functions!($crate::__forward; $model, fmi2;);
        }
        pub use fmi2_exports::*;
    };
}

/// Internal: one exported C function per entry of a function list, forwarding to
/// `$crate::$module::$name::<$model>`, and bound to the list's function type so that the
/// symbol's signature is the one the ABI test checks against the standard's headers.
#[doc(hidden)]
#[macro_export]
macro_rules! __forward {
    ($model:ty, $module:ident; $( $name:ident : $ty:ident ( $($arg:ident : $t:ty),* ) -> $ret:ty ;)*) => {$(
        #[doc = concat!("The C symbol `", stringify!($name), "`.")]
        ///
        /// # Safety
        ///
        /// The caller keeps the contract the FMI standard gives this function: the instance is
        /// null or one this library returned and has not freed, and every pointer argument is
        /// null or valid for the elements its count announces, for the duration of the call.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name($($arg: $t),*) -> $ret {
            // SAFETY: the generic body has the contract of this function, which the caller keeps.
            unsafe { $crate::$module::$name::<$model>($($arg),*) }
        }
        const _: $crate::types::$ty = $name;
    )*};
}
