//! The C types of FMI 2.0 and FMI 3.0, as `#[repr(C)]` definitions of our own.
//!
//! Only what crosses the boundary is here. Enumerations and booleans that the *importer* passes in
//! are plain integers (`fmi2Type`, `fmi2StatusKind`, `fmi3Boolean` as `u8`): a Rust `enum` or
//! `bool` receiving a value outside its range is undefined behaviour, an integer is checked.
#![allow(non_camel_case_types, non_snake_case)]

use std::ffi::{c_char, c_int, c_void};

/// `fmi2Status` / `fmi3Status`: the return code of every function (same numbering in both).
pub type FmiStatusCode = c_int;
/// `fmi2OK` / `fmi3OK`.
pub const OK: FmiStatusCode = 0;
/// `fmi2Warning` / `fmi3Warning`.
pub const WARNING: FmiStatusCode = 1;
/// `fmi2Discard` / `fmi3Discard`.
pub const DISCARD: FmiStatusCode = 2;
/// `fmi2Error` / `fmi3Error`.
pub const ERROR: FmiStatusCode = 3;
/// `fmi2Fatal` / `fmi3Fatal`.
pub const FATAL: FmiStatusCode = 4;

// ---- FMI 2.0 -------------------------------------------------------------------------------

/// `fmi2Component`: the opaque instance pointer.
pub type fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's opaque pointer handed back to the logger.
pub type fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: an opaque saved state.
pub type fmi2FMUstate = *mut c_void;
/// `fmi2ValueReference`.
pub type fmi2ValueReference = u32;
/// `fmi2Real`.
pub type fmi2Real = f64;
/// `fmi2Integer`.
pub type fmi2Integer = c_int;
/// `fmi2Boolean` (an `int` in FMI 2).
pub type fmi2Boolean = c_int;
/// `fmi2String`.
pub type fmi2String = *const c_char;
/// `fmi2Byte`.
pub type fmi2Byte = c_char;
/// `fmi2Type`: 0 = Model Exchange, 1 = Co-Simulation.
pub type fmi2Type = c_int;
/// `fmi2CoSimulation`.
pub const FMI2_COSIMULATION: fmi2Type = 1;
/// `fmi2StatusKind`: 0 DoStepStatus, 1 PendingStatus, 2 LastSuccessfulTime, 3 Terminated.
pub type fmi2StatusKind = c_int;
/// `fmi2LastSuccessfulTime`.
pub const FMI2_LAST_SUCCESSFUL_TIME: fmi2StatusKind = 2;
/// `fmi2Terminated`.
pub const FMI2_TERMINATED: fmi2StatusKind = 3;

/// `fmi2CallbackLogger`: printf-style and variadic; always called with format `"%s"`.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        FmiStatusCode,
        fmi2String,
        fmi2String,
        ...
    ),
>;
/// `fmi2CallbackAllocateMemory` (unused: the FMU allocates with Rust's allocator).
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>;
/// `fmi2CallbackFreeMemory` (unused).
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(*mut c_void)>;
/// `fmi2StepFinished` (unused: no asynchronous steps).
pub type fmi2StepFinished = Option<unsafe extern "C" fn(fmi2ComponentEnvironment, FmiStatusCode)>;

/// `fmi2CallbackFunctions`, copied at instantiation.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct fmi2CallbackFunctions {
    /// The logger.
    pub logger: fmi2CallbackLogger,
    /// Memory allocation callback (ignored).
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// Memory release callback (ignored).
    pub freeMemory: fmi2CallbackFreeMemory,
    /// Asynchronous step callback (ignored).
    pub stepFinished: fmi2StepFinished,
    /// Passed back to the logger.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// `fmi2EventInfo` (Model Exchange only; present so the ME stubs have their real signature).
#[repr(C)]
pub struct fmi2EventInfo {
    /// See the FMI 2 standard.
    pub newDiscreteStatesNeeded: fmi2Boolean,
    /// See the FMI 2 standard.
    pub terminateSimulation: fmi2Boolean,
    /// See the FMI 2 standard.
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    /// See the FMI 2 standard.
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    /// See the FMI 2 standard.
    pub nextEventTimeDefined: fmi2Boolean,
    /// See the FMI 2 standard.
    pub nextEventTime: fmi2Real,
}

// ---- FMI 3.0 -------------------------------------------------------------------------------

/// `fmi3Instance`.
pub type fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`.
pub type fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`.
pub type fmi3FMUState = *mut c_void;
/// `fmi3ValueReference`.
pub type fmi3ValueReference = u32;
/// `fmi3Float64`.
pub type fmi3Float64 = f64;
/// `fmi3Float32`.
pub type fmi3Float32 = f32;
/// `fmi3Int8`.
pub type fmi3Int8 = i8;
/// `fmi3UInt8`.
pub type fmi3UInt8 = u8;
/// `fmi3Int16`.
pub type fmi3Int16 = i16;
/// `fmi3UInt16`.
pub type fmi3UInt16 = u16;
/// `fmi3Int32`.
pub type fmi3Int32 = i32;
/// `fmi3UInt32`.
pub type fmi3UInt32 = u32;
/// `fmi3Int64`.
pub type fmi3Int64 = i64;
/// `fmi3UInt64`.
pub type fmi3UInt64 = u64;
/// `fmi3Boolean`: C99 `bool`, read as a byte so that any non-zero value is true.
pub type fmi3Boolean = u8;
/// `fmi3Clock` (same representation as `fmi3Boolean`).
pub type fmi3Clock = u8;
/// `fmi3String`.
pub type fmi3String = *const c_char;
/// `fmi3Byte`.
pub type fmi3Byte = u8;
/// `fmi3Binary`.
pub type fmi3Binary = *const u8;
/// `fmi3DependencyKind` (a C enum).
pub type fmi3DependencyKind = c_int;
/// `fmi3Dependent`: no particular structure.
pub const FMI3_DEPENDENT: fmi3DependencyKind = 5;
/// `fmi3IntervalQualifier` (a C enum).
pub type fmi3IntervalQualifier = c_int;

/// `fmi3LogMessageCallback`: may be null.
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, FmiStatusCode, fmi3String, fmi3String)>;
/// `fmi3IntermediateUpdateCallback` (unused: no intermediate updates).
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;
/// `fmi3ClockUpdateCallback` (Scheduled Execution, unused).
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;
/// `fmi3LockPreemptionCallback` (Scheduled Execution, unused).
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// `fmi3UnlockPreemptionCallback` (Scheduled Execution, unused).
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
