//! The importer's side of the FMU logger: one environment per instance, handed to the FMU at
//! instantiation and passed back with every message.
//!
//! The FMI 2 logger is variadic (printf-style). C-variadic *definitions* are unstable in Rust,
//! so `logger.c` (compiled with `cc` by the build script) formats the message and calls back
//! into the environment's sink, [`log_sink`]; the FMI 3 logger is a plain function,
//! [`fmi3_log_message`]. The environment pointer is per instance, so nothing is global and
//! several instances may log from different threads. Messages go to the instance's
//! [`InstanceHooks`]; the last warning or error is kept for the instance's error reports.

use std::ffi::{CStr, c_char, c_void};
use std::sync::{Arc, Mutex};

use slabtrack_fmi_types::{
    FmiStatusCode, fmi2CallbackAllocateMemory, fmi2CallbackFreeMemory, fmi2CallbackLogger,
    fmi3LogMessageCallback,
};

use crate::{FmiStatus, InstanceHooks};

/// `void sink(env, instanceName, status, category, message)`: what `logger.c` calls with the
/// formatted message.
type LogSink =
    unsafe extern "C" fn(*mut c_void, *const c_char, FmiStatusCode, *const c_char, *const c_char);

/// The logger environment of one instance. `#[repr(C)]` with the sink first: `logger.c` reads
/// that member and nothing else.
#[repr(C)]
pub(crate) struct LogEnv {
    sink: LogSink,
    component: String,
    hooks: Arc<dyn InstanceHooks>,
    last_problem: Mutex<String>,
}

impl LogEnv {
    /// The environment of component `component`, boxed so that its address is stable.
    pub(crate) fn new(component: &str, hooks: Arc<dyn InstanceHooks>) -> Box<LogEnv> {
        Box::new(LogEnv {
            sink: log_sink,
            component: component.to_owned(),
            hooks,
            last_problem: Mutex::new(String::new()),
        })
    }

    /// The pointer the FMU is given as its component / instance environment.
    pub(crate) fn as_env(&self) -> *mut c_void {
        (self as *const LogEnv).cast_mut().cast::<c_void>()
    }

    fn record(&self, status: FmiStatus, category: &str, message: &str) {
        self.hooks
            .message(&self.component, status, category, message);
        if status >= FmiStatus::Warning {
            let mut last = self.last_problem.lock().unwrap_or_else(|e| e.into_inner());
            last.clear();
            last.push_str(message.trim_end());
        }
    }

    /// The last warning or error the FMU logged (empty after [`LogEnv::forget`]).
    pub(crate) fn last_problem(&self) -> String {
        self.last_problem
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    /// Forgets the last problem, so that an error reports only what the next call logs.
    pub(crate) fn forget(&self) {
        self.last_problem
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clear();
    }
}

/// A string from the FMU; empty for null.
///
/// # Safety
/// `p` is null or a NUL-terminated string valid for the duration of the call.
unsafe fn lossy(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: per the function contract.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// Receives formatted FMI 2 messages from `logger.c`. Never unwinds into C.
///
/// # Safety
/// `env` is null or the [`LogEnv::as_env`] pointer of a live environment; the strings are null
/// or NUL-terminated and valid for the call.
unsafe extern "C" fn log_sink(
    env: *mut c_void,
    _instance_name: *const c_char,
    status: FmiStatusCode,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: `env` is the `LogEnv` this crate passed at instantiation; it outlives the
        // instance and is only read through shared references.
        let env = unsafe { &*(env as *const LogEnv) };
        // SAFETY: the FMU passes NUL-terminated strings (or null) valid during the call.
        let (category, message) = unsafe { (lossy(category), lossy(message)) };
        env.record(FmiStatus::from_raw(status), &category, &message);
    });
}

/// The FMI 3 `fmi3LogMessageCallback`. Never unwinds into C.
///
/// # Safety
/// As [`log_sink`].
unsafe extern "C" fn fmi3_log_message(
    env: *mut c_void,
    status: FmiStatusCode,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: same contract as `log_sink`.
    unsafe { log_sink(env, std::ptr::null(), status, category, message) }
}

unsafe extern "C" {
    /// Defined in `logger.c`: formats printf-style and forwards to `LogEnv::sink`.
    fn slabtrack_fmi2_logger(
        env: *mut c_void,
        instance_name: *const c_char,
        status: FmiStatusCode,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// The FMI 2 logger (the C shim).
pub(crate) const FMI2_LOGGER: fmi2CallbackLogger = Some(slabtrack_fmi2_logger);
/// The FMI 2 memory callbacks: the C library's `calloc` and `free`.
pub(crate) const FMI2_MEMORY: (fmi2CallbackAllocateMemory, fmi2CallbackFreeMemory) =
    (Some(calloc), Some(free));
/// The FMI 3 logger.
pub(crate) const FMI3_LOGGER: fmi3LogMessageCallback = Some(fmi3_log_message);
