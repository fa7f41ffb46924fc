//! The `unsafe` operations on the importer's values: arguments and their arrays, the importer's
//! logger, C strings.
//!
//! Raw pointers from the importer become references, slices and strings here, and the pointers
//! to our own instances and FMU states become references in [`crate::handle`], and nowhere else.
//! This module knows nothing of an instance: it is the lowest layer of the boundary.

use crate::status::{Failure, FmiResult, Severity};
use crate::types::*;
use std::ffi::{CStr, CString, c_char, c_void};

/// The importer's logger, FMI 2 or FMI 3 flavour.
pub struct Logger {
    kind: LoggerKind,
    env: *mut c_void,
    name: CString,
    /// Whether debug (informational) messages are passed on; warnings and errors always are.
    pub logging_on: bool,
}

enum LoggerKind {
    Fmi2(fmi2CallbackLogger),
    Fmi3(fmi3LogMessageCallback),
}

impl Logger {
    /// An FMI 2 logger (called with format `"%s"` and the message as the variadic argument).
    pub fn fmi2(callbacks: Option<&fmi2CallbackFunctions>, name: &str, logging_on: bool) -> Logger {
        Logger {
            kind: LoggerKind::Fmi2(callbacks.and_then(|c| c.logger)),
            env: callbacks.map_or(std::ptr::null_mut(), |c| c.componentEnvironment),
            name: c_string(name),
            logging_on,
        }
    }

    /// An FMI 3 logger (may be null).
    pub fn fmi3(
        callback: fmi3LogMessageCallback,
        env: *mut c_void,
        name: &str,
        logging_on: bool,
    ) -> Logger {
        Logger {
            kind: LoggerKind::Fmi3(callback),
            env,
            name: c_string(name),
            logging_on,
        }
    }

    /// Passes a message to the importer.
    pub fn log(&self, status: FmiStatusCode, category: &str, message: &str) {
        if status == OK && !self.logging_on {
            return;
        }
        let category = c_string(category);
        let message = c_string(message);
        match self.kind {
            LoggerKind::Fmi2(Some(f)) => {
                // SAFETY: the importer's logger, called with valid C strings; "%s" consumes
                // exactly the one variadic argument that follows.
                unsafe {
                    f(
                        self.env,
                        self.name.as_ptr(),
                        status,
                        category.as_ptr(),
                        c"%s".as_ptr(),
                        message.as_ptr(),
                    )
                }
            }
            LoggerKind::Fmi3(Some(f)) => {
                // SAFETY: the importer's logger, called with valid C strings.
                unsafe { f(self.env, status, category.as_ptr(), message.as_ptr()) }
            }
            _ => {}
        }
    }

    /// Logs a failure under its status category.
    pub fn log_failure(&self, function: &str, failure: &Failure) {
        let category = match failure.severity {
            Severity::Discard => "logStatusDiscard",
            Severity::Error => "logStatusError",
            Severity::Fatal => "logStatusFatal",
        };
        self.log(
            failure.code(),
            category,
            &format!("{function}: {}", failure.message),
        );
    }
}

/// A C string from Rust text (interior NULs replaced, since messages are user-visible text).
pub fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{FFFD}")).expect("NULs were replaced")
}

/// A string argument; `None` for null. Invalid UTF-8 is replaced.
///
/// # Safety
/// `p` is null or points to a NUL-terminated string valid for the call.
pub unsafe fn str_arg<'a>(p: *const c_char) -> Option<std::borrow::Cow<'a, str>> {
    // SAFETY: per the function contract.
    (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy())
}

/// An input array of `n` elements (`n == 0` accepts null).
///
/// # Safety
/// `p` is null or points to `n` initialised elements valid for the call.
pub unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> FmiResult<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(Failure::error(format!(
            "{what} is null but {n} elements were announced"
        )))
    } else {
        // SAFETY: per the function contract.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// An output array of `n` elements (`n == 0` accepts null).
///
/// # Safety
/// `p` is null or points to `n` writable elements valid for the call, not aliased.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> FmiResult<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(Failure::error(format!(
            "{what} is null but {n} elements were announced"
        )))
    } else {
        // SAFETY: per the function contract.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// Writes an output argument.
///
/// # Safety
/// `p` is null or points to a writable `T`.
pub unsafe fn write<T>(p: *mut T, value: T, what: &str) -> FmiResult<()> {
    if p.is_null() {
        return Err(Failure::error(format!("{what} is null")));
    }
    // SAFETY: per the function contract.
    unsafe { p.write(value) };
    Ok(())
}

/// Reads the callback structure of `fmi2Instantiate`.
///
/// # Safety
/// `p` is null or points to an `fmi2CallbackFunctions`.
pub unsafe fn fmi2_callbacks(p: *const fmi2CallbackFunctions) -> Option<fmi2CallbackFunctions> {
    // SAFETY: per the function contract; the structure is copied (it need not outlive the call).
    (!p.is_null()).then(|| unsafe { *p })
}

/// Copies a string result into an instance-owned buffer and returns the pointer.
pub fn keep_string(strings: &mut Vec<CString>, s: &str) -> *const c_char {
    strings.push(c_string(s));
    strings.last().expect("just pushed").as_ptr()
}
