//! Our instances and FMU states as the importer's handles, and the panic boundary.
//!
//! Every exported body runs inside [`call`] / [`instantiate`], which catch panics, log them
//! through the importer's logger, mark the instance unusable and return `Fatal` (or null).
//!
//! Instances and FMU states carry a magic number that is checked on every use and cleared when
//! they are freed, so a state pointer passed as an instance (or a freed instance) is reported
//! instead of used (best effort: a dangling pointer to unmapped memory cannot be detected).

use crate::ffi::{Logger, str_arg};
use crate::fsm::{self, State, States};
use crate::instance::{Instance, Snapshot};
use crate::model::Model;
use crate::status::{Failure, FmiResult, Outcome, Severity};
use crate::types::*;
use std::ffi::{c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic payload".to_string())
}

/// The instance behind `p`, if it is one of ours.
///
/// # Safety
/// `p` is null or a pointer returned by [`instantiate`] for the same `M`.
unsafe fn instance<'a, M: Model>(p: *mut c_void) -> Option<&'a mut Instance<M>> {
    if p.is_null() {
        return None;
    }
    // SAFETY: per the function contract; the magic number rejects freed instances and states.
    let i = unsafe { &mut *(p as *mut Instance<M>) };
    i.is_valid().then_some(i)
}

/// Runs an exported function's body on the instance `p`: checks the pointer and the call
/// sequence, catches panics, logs the outcome and returns the status code.
///
/// # Safety
/// `p` is null or a pointer returned by [`instantiate`] for the same `M`, and `body` only
/// dereferences pointers that the caller guarantees valid.
pub unsafe fn call<M: Model>(
    p: *mut c_void,
    function: &str,
    allowed: States,
    body: impl FnOnce(&mut Instance<M>) -> FmiResult,
) -> FmiStatusCode {
    // SAFETY: per the function contract.
    let Some(inst) = (unsafe { instance::<M>(p) }) else {
        // Nobody to log to: the logger lives in the instance.
        return ERROR;
    };
    let version = inst.version;
    let result = catch_unwind(AssertUnwindSafe(|| {
        fsm::check(allowed, inst.state, version)?;
        body(inst)
    }));
    // SAFETY: the borrow taken inside the closure ended with it (also when it unwound).
    let inst = unsafe { &mut *(p as *mut Instance<M>) };
    match result {
        Ok(Ok(outcome)) => {
            if let Outcome::Warning(m) = &outcome {
                inst.logger
                    .log(WARNING, "logStatusWarning", &format!("{function}: {m}"));
            }
            outcome.code()
        }
        Ok(Err(failure)) => {
            if failure.severity == Severity::Fatal {
                inst.state = State::Fatal;
            }
            inst.logger.log_failure(function, &failure);
            failure.code()
        }
        Err(payload) => {
            inst.state = State::Fatal;
            let message = panic_message(payload.as_ref());
            let _ = catch_unwind(AssertUnwindSafe(|| {
                inst.logger.log_failure(
                    function,
                    &Failure::fatal(format!(
                        "internal error (panic: {message}); the instance is unusable"
                    )),
                )
            }));
            FATAL
        }
    }
}

/// Creates an instance inside the panic boundary; null on failure (logged) or panic.
pub fn instantiate<M: Model>(
    function: &str,
    logger: Logger,
    create: impl FnOnce() -> FmiResult<Instance<M>>,
) -> *mut c_void {
    let result = catch_unwind(AssertUnwindSafe(create));
    match result {
        Ok(Ok(mut inst)) => {
            inst.logger = logger;
            Box::into_raw(Box::new(inst)) as *mut c_void
        }
        Ok(Err(failure)) => {
            logger.log_failure(function, &failure);
            std::ptr::null_mut()
        }
        Err(payload) => {
            let message = panic_message(payload.as_ref());
            let _ = catch_unwind(AssertUnwindSafe(|| {
                logger.log_failure(
                    function,
                    &Failure::fatal(format!("internal error (panic: {message})")),
                )
            }));
            std::ptr::null_mut()
        }
    }
}

/// Frees an instance (null and foreign pointers are ignored).
///
/// # Safety
/// `p` is null or a pointer returned by [`instantiate`] for the same `M`, not used afterwards.
pub unsafe fn free_instance<M: Model>(p: *mut c_void) {
    // SAFETY: per the function contract.
    if unsafe { instance::<M>(p) }.is_none() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a valid instance created by `Box::into_raw` in `instantiate`.
        let mut b = unsafe { Box::from_raw(p as *mut Instance<M>) };
        b.invalidate();
        drop(b);
    }));
}

/// The FMU state behind `p`.
///
/// # Safety
/// `p` is null or a pointer created by [`store_state`] for the same `M`.
pub unsafe fn state_ref<'a, M: Model>(p: *mut c_void) -> FmiResult<&'a mut Snapshot<M::State>> {
    if p.is_null() {
        return Err(Failure::error("the FMU state is null"));
    }
    // SAFETY: per the function contract; the magic number rejects freed states and instances.
    let s = unsafe { &mut *(p as *mut Snapshot<M::State>) };
    if s.is_valid() {
        Ok(s)
    } else {
        Err(Failure::error(
            "the FMU state is not a state of this FMU (or was freed)",
        ))
    }
}

/// Stores a snapshot in `*slot`: into the existing state it points to, or a new one.
///
/// # Safety
/// `slot` is null or points to a writable pointer that is null or was created here for `M`.
pub unsafe fn store_state<M: Model>(
    slot: *mut *mut c_void,
    snapshot: Snapshot<M::State>,
) -> FmiResult {
    if slot.is_null() {
        return Err(Failure::error("the FMU state argument is null"));
    }
    // SAFETY: per the function contract.
    let existing = unsafe { *slot };
    if existing.is_null() {
        // SAFETY: per the function contract.
        unsafe { *slot = Box::into_raw(Box::new(snapshot)) as *mut c_void };
    } else {
        // SAFETY: per the function contract.
        *unsafe { state_ref::<M>(existing) }? = snapshot;
    }
    Ok(Outcome::Ok)
}

/// Frees the state `*slot` and nulls it.
///
/// # Safety
/// `slot` is null or points to a pointer that is null or was created by [`store_state`] for `M`.
pub unsafe fn free_state<M: Model>(slot: *mut *mut c_void) -> FmiResult {
    if slot.is_null() {
        return Err(Failure::error("the FMU state argument is null"));
    }
    // SAFETY: per the function contract.
    let p = unsafe { *slot };
    if p.is_null() {
        return Ok(Outcome::Ok);
    }
    // SAFETY: per the function contract.
    unsafe { state_ref::<M>(p) }?;
    // SAFETY: checked above; created by `Box::into_raw` in `store_state`.
    let mut b = unsafe { Box::from_raw(p as *mut Snapshot<M::State>) };
    b.invalidate();
    drop(b);
    // SAFETY: per the function contract.
    unsafe { *slot = std::ptr::null_mut() };
    Ok(Outcome::Ok)
}

/// The non-FMI export `slabtrack_fmu_artifact`: copies the named artifact for the configuration
/// `config` (null: the default) into `buf` and returns its length, or -1 (unknown name, bad
/// configuration, panic).
///
/// # Safety
/// `name` and `config` are null or NUL-terminated; `buf` is null or has `len` writable bytes.
pub unsafe fn artifact<M: Model>(
    name: *const c_char,
    config: *const c_char,
    buf: *mut u8,
    len: usize,
) -> isize {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: per the function contract.
        let name = unsafe { str_arg(name) }?;
        // SAFETY: per the function contract.
        let text = unsafe { str_arg(config) }.map(|c| c.into_owned());
        crate::instance::artifact::<M>(&name, text.as_deref())
    }));
    match result {
        Ok(Some(bytes)) => {
            if !buf.is_null() {
                let n = bytes.len().min(len);
                // SAFETY: per the function contract, `buf` has `len >= n` writable bytes.
                unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr(), buf, n) };
            }
            bytes.len() as isize
        }
        _ => -1,
    }
}
