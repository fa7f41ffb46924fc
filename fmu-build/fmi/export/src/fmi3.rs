//! The FMI 3.0 co-simulation functions, generic over the [`Model`]; [`crate::export_fmi3!`]
//! emits them as the library's C symbols.
//!
//! Variables are Float64, Int32 and Enumeration (read and written as Int64); getters and setters
//! of the other types exist and report that the FMU has no variables of that type. Model Exchange,
//! Scheduled Execution, event mode, clocks and configuration mode are exported and return Error
//! (Instantiate of those interface types returns null).
//!
//! # Safety
//!
//! Every function here is `unsafe` for the one reason that it receives raw pointers from the
//! importer, and has the contract the FMI 3.0 standard gives the function of the same name:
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
#![allow(non_snake_case, clippy::too_many_arguments)]

use crate::description::FmiVersion;
use crate::ffi::{self, Logger};
use crate::fsm::States;
use crate::handle::{self, call};
use crate::instance::{Access, Instance};
use crate::model::Model;
use crate::status::{Failure, Outcome};
use crate::types::*;
use crate::variables::Causality;
use std::ffi::c_char;
use std::path::PathBuf;

type VR = fmi3ValueReference;

/// `fmi3GetVersion`.
///
/// # Safety
///
/// None beyond the [calling contract](self#safety): the function takes no pointer.
pub unsafe fn fmi3GetVersion<M: Model>() -> *const c_char {
    c"3.0".as_ptr()
}

/// `fmi3SetDebugLogging`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `categories`.
pub unsafe fn fmi3SetDebugLogging<M: Model>(
    c: fmi3Instance,
    on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3SetDebugLogging", States::USABLE, |i| {
            ffi::slice(categories, n, "categories")?;
            i.logger.logging_on = on != 0;
            Ok(Outcome::Ok)
        })
    }
}

/// Logs that the interface type is not supported and returns null.
///
/// # Safety
///
/// `name` is null or a NUL-terminated string valid for the call; `log` is null or an FMI 3
/// logger that accepts `env`.
unsafe fn refuse_interface<M: Model>(
    function: &str,
    name: fmi3String,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
) -> fmi3Instance {
    // SAFETY: `name` is null or a NUL-terminated string valid for the call (the contract above).
    let name = unsafe { ffi::str_arg(name) }
        .map(|s| s.into_owned())
        .unwrap_or_default();
    let logger = Logger::fmi3(log, env, &name, logging_on != 0);
    handle::instantiate::<M>(function, logger, || {
        Err(Failure::error(format!(
            "{} is a Co-Simulation FMU only",
            M::info().model_name
        )))
    })
}

/// `fmi3InstantiateModelExchange` (not supported: returns null).
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `name`, `env`, `log`.
pub unsafe fn fmi3InstantiateModelExchange<M: Model>(
    name: fmi3String,
    _token: fmi3String,
    _resources: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
) -> fmi3Instance {
    // SAFETY: the contract above covers `name`, `env` and `log`.
    unsafe { refuse_interface::<M>("fmi3InstantiateModelExchange", name, logging_on, env, log) }
}

/// `fmi3InstantiateScheduledExecution` (not supported: returns null).
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `name`, `env`, `log`.
pub unsafe fn fmi3InstantiateScheduledExecution<M: Model>(
    name: fmi3String,
    _token: fmi3String,
    _resources: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    _clock_update: fmi3ClockUpdateCallback,
    _lock: fmi3LockPreemptionCallback,
    _unlock: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    // SAFETY: the contract above covers `name`, `env` and `log`.
    unsafe {
        refuse_interface::<M>(
            "fmi3InstantiateScheduledExecution",
            name,
            logging_on,
            env,
            log,
        )
    }
}

/// `fmi3InstantiateCoSimulation`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `name`, `token`, `resources`, `env`, `log`.
pub unsafe fn fmi3InstantiateCoSimulation<M: Model>(
    name: fmi3String,
    token: fmi3String,
    resources: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    _event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required_intermediate: *const VR,
    _n_required_intermediate: usize,
    env: fmi3InstanceEnvironment,
    log: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    // SAFETY: `name` is null or a NUL-terminated string valid for the call (the contract above).
    let name = unsafe { ffi::str_arg(name) }.map(|s| s.into_owned());
    // SAFETY: `token` is null or a NUL-terminated string valid for the call (the contract above).
    let token = unsafe { ffi::str_arg(token) }.map(|s| s.into_owned());
    // SAFETY: `resources` is null or a NUL-terminated string valid for the call (the contract above).
    let resources = unsafe { ffi::str_arg(resources) }.map(|s| PathBuf::from(s.into_owned()));
    let logger = Logger::fmi3(log, env, name.as_deref().unwrap_or(""), logging_on != 0);
    handle::instantiate::<M>("fmi3InstantiateCoSimulation", logger, || {
        if name.as_deref().is_none_or(str::is_empty) {
            return Err(Failure::error("instanceName must be a non-empty string"));
        }
        Instance::<M>::new(FmiVersion::Fmi3, token.as_deref(), resources.as_deref())
    })
}

/// `fmi3FreeInstance`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi3FreeInstance<M: Model>(c: fmi3Instance) {
    // SAFETY: `c` is null or an instance of this library, not used after this call (the contract above).
    unsafe { handle::free_instance::<M>(c) }
}

/// `fmi3EnterInitializationMode`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi3EnterInitializationMode<M: Model>(
    c: fmi3Instance,
    _tolerance_defined: fmi3Boolean,
    _tolerance: fmi3Float64,
    start: fmi3Float64,
    stop_defined: fmi3Boolean,
    stop: fmi3Float64,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(
            c,
            "fmi3EnterInitializationMode",
            States::INSTANTIATED,
            |i| i.enter_initialization(Some((start, (stop_defined != 0).then_some(stop)))),
        )
    }
}

/// `fmi3ExitInitializationMode`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi3ExitInitializationMode<M: Model>(c: fmi3Instance) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(
            c,
            "fmi3ExitInitializationMode",
            States::INITIALIZATION,
            |i| i.exit_initialization(),
        )
    }
}

/// `fmi3Terminate`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi3Terminate<M: Model>(c: fmi3Instance) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe { call::<M>(c, "fmi3Terminate", States::TERMINATE, |i| i.terminate()) }
}

/// `fmi3Reset`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`.
pub unsafe fn fmi3Reset<M: Model>(c: fmi3Instance) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe { call::<M>(c, "fmi3Reset", States::USABLE, |i| i.reset()) }
}

/// `fmi3GetFloat64`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `values`.
pub unsafe fn fmi3GetFloat64<M: Model>(
    c: fmi3Instance,
    vr: *const VR,
    nvr: usize,
    values: *mut fmi3Float64,
    n: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3GetFloat64", States::GET, |i| {
            i.get_reals(
                ffi::slice(vr, nvr, "valueReferences[]")?,
                ffi::slice_mut(values, n, "values[]")?,
            )
        })
    }
}

/// `fmi3SetFloat64`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `values`.
pub unsafe fn fmi3SetFloat64<M: Model>(
    c: fmi3Instance,
    vr: *const VR,
    nvr: usize,
    values: *const fmi3Float64,
    n: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3SetFloat64", States::SET, |i| {
            i.set_reals(
                ffi::slice(vr, nvr, "valueReferences[]")?,
                ffi::slice(values, n, "values[]")?,
            )
        })
    }
}

fn check_n(nvr: usize, n: usize) -> Result<(), Failure> {
    if nvr == n {
        Ok(())
    } else {
        Err(Failure::error(format!(
            "nValues = {n}, expected {nvr} (one per value reference)"
        )))
    }
}

/// `fmi3GetInt32`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `values`.
pub unsafe fn fmi3GetInt32<M: Model>(
    c: fmi3Instance,
    vr: *const VR,
    nvr: usize,
    values: *mut fmi3Int32,
    n: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3GetInt32", States::GET, |i| {
            check_n(nvr, n)?;
            let out = ffi::slice_mut(values, n, "values[]")?;
            i.get_integers(
                Access::Int32,
                ffi::slice(vr, nvr, "valueReferences[]")?,
                |k, x| out[k] = x,
            )
        })
    }
}

/// `fmi3SetInt32`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `values`.
pub unsafe fn fmi3SetInt32<M: Model>(
    c: fmi3Instance,
    vr: *const VR,
    nvr: usize,
    values: *const fmi3Int32,
    n: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3SetInt32", States::SET, |i| {
            let v: Vec<i64> = ffi::slice(values, n, "values[]")?
                .iter()
                .map(|x| i64::from(*x))
                .collect();
            i.set_integers(Access::Int32, ffi::slice(vr, nvr, "valueReferences[]")?, &v)
        })
    }
}

/// `fmi3GetInt64` (Enumeration variables).
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `values`.
pub unsafe fn fmi3GetInt64<M: Model>(
    c: fmi3Instance,
    vr: *const VR,
    nvr: usize,
    values: *mut fmi3Int64,
    n: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3GetInt64", States::GET, |i| {
            check_n(nvr, n)?;
            let out = ffi::slice_mut(values, n, "values[]")?;
            i.get_integers(
                Access::Int64,
                ffi::slice(vr, nvr, "valueReferences[]")?,
                |k, x| out[k] = i64::from(x),
            )
        })
    }
}

/// `fmi3SetInt64` (Enumeration variables).
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `values`.
pub unsafe fn fmi3SetInt64<M: Model>(
    c: fmi3Instance,
    vr: *const VR,
    nvr: usize,
    values: *const fmi3Int64,
    n: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3SetInt64", States::SET, |i| {
            i.set_integers(
                Access::Int64,
                ffi::slice(vr, nvr, "valueReferences[]")?,
                ffi::slice(values, n, "values[]")?,
            )
        })
    }
}

/// `fmi3GetBoolean`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `values`.
pub unsafe fn fmi3GetBoolean<M: Model>(
    c: fmi3Instance,
    vr: *const VR,
    nvr: usize,
    values: *mut fmi3Boolean,
    n: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3GetBoolean", States::GET, |i| {
            check_n(nvr, n)?;
            let out = ffi::slice_mut(values, n, "values[]")?;
            i.get_booleans(ffi::slice(vr, nvr, "valueReferences[]")?, |k, x| {
                out[k] = u8::from(x)
            })
        })
    }
}

/// `fmi3SetBoolean`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `values`.
pub unsafe fn fmi3SetBoolean<M: Model>(
    c: fmi3Instance,
    vr: *const VR,
    nvr: usize,
    values: *const fmi3Boolean,
    n: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3SetBoolean", States::SET, |i| {
            let v: Vec<bool> = ffi::slice(values, n, "values[]")?
                .iter()
                .map(|x| *x != 0)
                .collect();
            i.set_booleans(ffi::slice(vr, nvr, "valueReferences[]")?, &v)
        })
    }
}

/// `fmi3GetString` (strings stay valid until the next string getter on the instance).
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `values`.
pub unsafe fn fmi3GetString<M: Model>(
    c: fmi3Instance,
    vr: *const VR,
    nvr: usize,
    values: *mut fmi3String,
    n: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3GetString", States::GET, |i| {
            i.get_strings(
                ffi::slice(vr, nvr, "valueReferences[]")?,
                ffi::slice_mut(values, n, "values[]")?,
            )
        })
    }
}

/// `fmi3SetString`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`, `values`.
pub unsafe fn fmi3SetString<M: Model>(
    c: fmi3Instance,
    vr: *const VR,
    nvr: usize,
    values: *const fmi3String,
    n: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3SetString", States::SET, |i| {
            let mut v = Vec::with_capacity(n);
            for p in ffi::slice(values, n, "values[]")? {
                v.push(
                    ffi::str_arg(*p)
                        .ok_or_else(|| Failure::error("values[] contains a null string"))?
                        .into_owned(),
                );
            }
            i.set_strings(ffi::slice(vr, nvr, "valueReferences[]")?, &v)
        })
    }
}

macro_rules! no_such_type {
    ($($get:ident / $set:ident : $t:ty, $name:literal;)*) => {$(
        #[doc = concat!("`", stringify!($get), "`: this FMU has no ", $name, " variables.")]
        ///
        /// # Safety
        ///
        /// The [calling contract](self#safety) of the module holds for `c` and `vr`.
        pub unsafe fn $get<M: Model>(c: fmi3Instance, vr: *const VR, nvr: usize, _values: *mut $t, _n: usize) -> FmiStatusCode {
            // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
            unsafe { call::<M>(c, stringify!($get), States::GET, |i| i.no_variables_of_type(ffi::slice(vr, nvr, "valueReferences[]")?, $name)) }
        }
        #[doc = concat!("`", stringify!($set), "`: this FMU has no ", $name, " variables.")]
        ///
        /// # Safety
        ///
        /// The [calling contract](self#safety) of the module holds for `c` and `vr`.
        pub unsafe fn $set<M: Model>(c: fmi3Instance, vr: *const VR, nvr: usize, _values: *const $t, _n: usize) -> FmiStatusCode {
            // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
            unsafe { call::<M>(c, stringify!($set), States::SET, |i| i.no_variables_of_type(ffi::slice(vr, nvr, "valueReferences[]")?, $name)) }
        }
    )*};
}

no_such_type! {
    fmi3GetFloat32 / fmi3SetFloat32: fmi3Float32, "Float32";
    fmi3GetInt8 / fmi3SetInt8: fmi3Int8, "Int8";
    fmi3GetUInt8 / fmi3SetUInt8: fmi3UInt8, "UInt8";
    fmi3GetInt16 / fmi3SetInt16: fmi3Int16, "Int16";
    fmi3GetUInt16 / fmi3SetUInt16: fmi3UInt16, "UInt16";
    fmi3GetUInt32 / fmi3SetUInt32: fmi3UInt32, "UInt32";
    fmi3GetUInt64 / fmi3SetUInt64: fmi3UInt64, "UInt64";
}

/// `fmi3GetBinary`: this FMU has no Binary variables.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`.
pub unsafe fn fmi3GetBinary<M: Model>(
    c: fmi3Instance,
    vr: *const VR,
    nvr: usize,
    _sizes: *mut usize,
    _values: *mut fmi3Binary,
    _n: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3GetBinary", States::GET, |i| {
            i.no_variables_of_type(ffi::slice(vr, nvr, "valueReferences[]")?, "Binary")
        })
    }
}

/// `fmi3SetBinary`: this FMU has no Binary variables.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`.
pub unsafe fn fmi3SetBinary<M: Model>(
    c: fmi3Instance,
    vr: *const VR,
    nvr: usize,
    _sizes: *const usize,
    _values: *const fmi3Binary,
    _n: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3SetBinary", States::SET, |i| {
            i.no_variables_of_type(ffi::slice(vr, nvr, "valueReferences[]")?, "Binary")
        })
    }
}

/// `fmi3GetClock`: this FMU has no clocks.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`.
pub unsafe fn fmi3GetClock<M: Model>(
    c: fmi3Instance,
    vr: *const VR,
    nvr: usize,
    _values: *mut fmi3Clock,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3GetClock", States::GET, |i| {
            i.no_variables_of_type(ffi::slice(vr, nvr, "valueReferences[]")?, "Clock")
        })
    }
}

/// `fmi3SetClock`: this FMU has no clocks.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `vr`.
pub unsafe fn fmi3SetClock<M: Model>(
    c: fmi3Instance,
    vr: *const VR,
    nvr: usize,
    _values: *const fmi3Clock,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3SetClock", States::SET, |i| {
            i.no_variables_of_type(ffi::slice(vr, nvr, "valueReferences[]")?, "Clock")
        })
    }
}

/// `fmi3GetNumberOfVariableDependencies`: the direct input dependencies of an output.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `n`.
pub unsafe fn fmi3GetNumberOfVariableDependencies<M: Model>(
    c: fmi3Instance,
    vr: VR,
    n: *mut usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(
            c,
            "fmi3GetNumberOfVariableDependencies",
            States::USABLE,
            |i| {
                let count = output_dependencies(i, vr)?.len();
                ffi::write(n, count, "nDependencies")?;
                Ok(Outcome::Ok)
            },
        )
    }
}

fn output_dependencies<M: Model>(i: &Instance<M>, vr: VR) -> Result<Vec<VR>, Failure> {
    let v = i
        .table
        .get(vr)
        .ok_or_else(|| Failure::error(format!("unknown value reference {vr}")))?;
    if v.causality != Causality::Output {
        return Err(Failure::error(format!(
            "{} is not an output (dependencies are given for outputs)",
            v.name
        )));
    }
    Ok(i.table.dependencies_of(vr).to_vec())
}

/// `fmi3GetVariableDependencies`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `element_dependent`, `independents`, `element_independents`, `kinds`.
pub unsafe fn fmi3GetVariableDependencies<M: Model>(
    c: fmi3Instance,
    dependent: VR,
    element_dependent: *mut usize,
    independents: *mut VR,
    element_independents: *mut usize,
    kinds: *mut fmi3DependencyKind,
    n: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3GetVariableDependencies", States::USABLE, |i| {
            let deps = output_dependencies(i, dependent)?;
            check_n(deps.len(), n)?;
            let (ed, ind, ei, k) = (
                ffi::slice_mut(element_dependent, n, "elementIndicesOfDependent[]")?,
                ffi::slice_mut(independents, n, "independents[]")?,
                ffi::slice_mut(element_independents, n, "elementIndicesOfIndependents[]")?,
                ffi::slice_mut(kinds, n, "dependencyKinds[]")?,
            );
            for (j, d) in deps.iter().enumerate() {
                (ed[j], ind[j], ei[j], k[j]) = (0, *d, 0, FMI3_DEPENDENT);
            }
            Ok(Outcome::Ok)
        })
    }
}

/// `fmi3GetFMUState`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `state`.
pub unsafe fn fmi3GetFMUState<M: Model>(
    c: fmi3Instance,
    state: *mut fmi3FMUState,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3GetFMUState", States::USABLE, |i| {
            handle::store_state::<M>(state, i.save()?)
        })
    }
}

/// `fmi3SetFMUState`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `state`.
pub unsafe fn fmi3SetFMUState<M: Model>(c: fmi3Instance, state: fmi3FMUState) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3SetFMUState", States::USABLE, |i| {
            i.restore(handle::state_ref::<M>(state)?)
        })
    }
}

/// `fmi3FreeFMUState`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `state`.
pub unsafe fn fmi3FreeFMUState<M: Model>(
    c: fmi3Instance,
    state: *mut fmi3FMUState,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3FreeFMUState", States::USABLE, |_| {
            handle::free_state::<M>(state)
        })
    }
}

/// `fmi3SerializedFMUStateSize`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `state`, `size`.
pub unsafe fn fmi3SerializedFMUStateSize<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3SerializedFMUStateSize", States::USABLE, |i| {
            let n = i.serialized(handle::state_ref::<M>(state)?)?.len();
            ffi::write(size, n, "size")?;
            Ok(Outcome::Ok)
        })
    }
}

/// `fmi3SerializeFMUState`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `state`, `bytes`.
pub unsafe fn fmi3SerializeFMUState<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3SerializeFMUState", States::USABLE, |i| {
            let data = i.serialized(handle::state_ref::<M>(state)?)?;
            if data.len() != size {
                return Err(Failure::error(format!(
                    "size = {size}, expected {} (from fmi3SerializedFMUStateSize)",
                    data.len()
                )));
            }
            ffi::slice_mut(bytes, size, "serializedState[]")?.copy_from_slice(data);
            Ok(Outcome::Ok)
        })
    }
}

/// `fmi3DeserializeFMUState`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `bytes`, `state`.
pub unsafe fn fmi3DeserializeFMUState<M: Model>(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3DeserializeFMUState", States::USABLE, |i| {
            let snapshot = i.deserialize(ffi::slice(bytes, size, "serializedState[]")?)?;
            handle::store_state::<M>(state, snapshot)
        })
    }
}

/// `fmi3GetDirectionalDerivative`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `unknowns`, `knowns`, `seed`, `sensitivity`.
pub unsafe fn fmi3GetDirectionalDerivative<M: Model>(
    c: fmi3Instance,
    unknowns: *const VR,
    n_unknowns: usize,
    knowns: *const VR,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3GetDirectionalDerivative", States::DERIVATIVE, |i| {
            check_n(n_knowns, n_seed).map_err(|_| {
                Failure::error(format!("nSeed = {n_seed}, expected nKnowns = {n_knowns}"))
            })?;
            check_n(n_unknowns, n_sensitivity).map_err(|_| {
                Failure::error(format!(
                    "nSensitivity = {n_sensitivity}, expected nUnknowns = {n_unknowns}"
                ))
            })?;
            i.directional_derivative(
                ffi::slice(unknowns, n_unknowns, "unknowns[]")?,
                ffi::slice(knowns, n_knowns, "knowns[]")?,
                ffi::slice(seed, n_seed, "seed[]")?,
                ffi::slice_mut(sensitivity, n_sensitivity, "sensitivity[]")?,
            )
        })
    }
}

/// `fmi3DoStep`.
///
/// # Safety
///
/// The [calling contract](self#safety) of the module holds for `c`, `event_handling_needed`, `terminate_simulation`, `early_return`, `last_successful_time`.
pub unsafe fn fmi3DoStep<M: Model>(
    c: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    _no_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> FmiStatusCode {
    // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
    unsafe {
        call::<M>(c, "fmi3DoStep", States::STEP, |i| {
            let flags = [event_handling_needed, terminate_simulation, early_return];
            if flags.iter().any(|p| p.is_null()) || last_successful_time.is_null() {
                return Err(Failure::error(
                    "eventHandlingNeeded, terminateSimulation, earlyReturn and lastSuccessfulTime must not be null",
                ));
            }
            let result = i.do_step(t, h);
            for p in flags {
                ffi::write(p, 0, "flag")?;
            }
            ffi::write(last_successful_time, i.model.time(), "lastSuccessfulTime")?;
            result
        })
    }
}

macro_rules! not_supported {
    ($($name:ident ( $($arg:ident : $t:ty),* );)*) => {$(
        #[doc = concat!("`", stringify!($name), "`: not supported by this co-simulation FMU (returns Error).")]
        ///
        /// # Safety
        ///
        /// The [calling contract](self#safety) of the module holds for `c`.
        pub unsafe fn $name<M: Model>(c: fmi3Instance, $(_: $t),*) -> FmiStatusCode {
            // SAFETY: the arguments keep the contract above, which `call` and `ffi` require.
            unsafe { call::<M>(c, stringify!($name), States::NONE, |_| Ok(Outcome::Ok)) }
        }
    )*};
}

not_supported! {
    fmi3EnterEventMode();
    fmi3GetAdjointDerivative(unknowns: *const VR, nu: usize, knowns: *const VR, nk: usize, seed: *const fmi3Float64, ns: usize, sens: *mut fmi3Float64, nsens: usize);
    fmi3EnterConfigurationMode();
    fmi3ExitConfigurationMode();
    fmi3GetIntervalDecimal(vr: *const VR, n: usize, intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier);
    fmi3GetIntervalFraction(vr: *const VR, n: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier);
    fmi3GetShiftDecimal(vr: *const VR, n: usize, shifts: *mut fmi3Float64);
    fmi3GetShiftFraction(vr: *const VR, n: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64);
    fmi3SetIntervalDecimal(vr: *const VR, n: usize, intervals: *const fmi3Float64);
    fmi3SetIntervalFraction(vr: *const VR, n: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64);
    fmi3SetShiftDecimal(vr: *const VR, n: usize, shifts: *const fmi3Float64);
    fmi3SetShiftFraction(vr: *const VR, n: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64);
    fmi3EvaluateDiscreteStates();
    fmi3UpdateDiscreteStates(a: *mut fmi3Boolean, b: *mut fmi3Boolean, c2: *mut fmi3Boolean, d: *mut fmi3Boolean, e: *mut fmi3Boolean, t: *mut fmi3Float64);
    fmi3EnterContinuousTimeMode();
    fmi3CompletedIntegratorStep(no_prior: fmi3Boolean, enter_event: *mut fmi3Boolean, terminate: *mut fmi3Boolean);
    fmi3SetTime(time: fmi3Float64);
    fmi3SetContinuousStates(x: *const fmi3Float64, n: usize);
    fmi3GetContinuousStateDerivatives(dx: *mut fmi3Float64, n: usize);
    fmi3GetEventIndicators(z: *mut fmi3Float64, n: usize);
    fmi3GetContinuousStates(x: *mut fmi3Float64, n: usize);
    fmi3GetNominalsOfContinuousStates(x: *mut fmi3Float64, n: usize);
    fmi3GetNumberOfEventIndicators(n: *mut usize);
    fmi3GetNumberOfContinuousStates(n: *mut usize);
    fmi3EnterStepMode();
    fmi3GetOutputDerivatives(vr: *const VR, nvr: usize, orders: *const fmi3Int32, values: *mut fmi3Float64, n: usize);
    fmi3ActivateModelPartition(clock: VR, time: fmi3Float64);
}

/// Emits every FMI 3.0 function as a C symbol of the invoking cdylib, for the model type given
/// (the signatures are those of [`slabtrack_fmi_types::fmi3_functions!`]).
///
/// ```ignore
/// slabtrack_fmi_export::export_fmi3!(SlabTrackModel);
/// ```
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        #[doc(hidden)]
        #[allow(non_snake_case, clippy::too_many_arguments)]
        pub mod fmi3_exports {
            use super::*;
            use $crate::types::*;
            $crate::types::fmi3_functions!($crate::__forward; $model, fmi3;);
        }
        pub use fmi3_exports::*;
    };
}

/// Emits the non-FMI symbol `slabtrack_fmu_artifact`, through which `slabtrack fmu build` asks
/// the built library for its model descriptions, documentation and resources (so the files
/// packed into the FMU are generated by the very binary that checks the token).
#[macro_export]
macro_rules! export_artifacts {
    ($model:ty) => {
        /// Copies the named artifact into `buf` and returns its length, or -1 (see the fmi crate).
        ///
        /// # Safety
        /// `name` and `config` are null or NUL-terminated; `buf` is null or has `len` bytes.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn slabtrack_fmu_artifact(
            name: *const ::std::ffi::c_char,
            config: *const ::std::ffi::c_char,
            buf: *mut u8,
            len: usize,
        ) -> isize {
            unsafe { $crate::handle::artifact::<$model>(name, config, buf, len) }
        }
    };
}
