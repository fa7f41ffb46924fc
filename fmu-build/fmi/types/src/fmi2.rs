//! FMI 2.0 (2.0.4): the typedefs of `fmi2TypesPlatform.h` and `fmi2FunctionTypes.h`, and the
//! signatures of every function of `fmi2Functions.h` (Co-Simulation and Model Exchange).
#![allow(non_camel_case_types, non_snake_case)]

use std::ffi::{c_char, c_int, c_void};

/// `fmi2Component`: the opaque instance pointer.
pub type fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's opaque pointer handed back to the logger.
pub type fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: an opaque saved state.
pub type fmi2FMUstate = *mut c_void;
/// `fmi2ValueReference` (`unsigned int`).
pub type fmi2ValueReference = u32;
/// `fmi2Real`.
pub type fmi2Real = f64;
/// `fmi2Integer`.
pub type fmi2Integer = c_int;
/// `fmi2Boolean` (an `int` in FMI 2: 0 false, anything else true).
pub type fmi2Boolean = c_int;
/// `fmi2Char`.
pub type fmi2Char = c_char;
/// `fmi2String`: a NUL-terminated string.
pub type fmi2String = *const fmi2Char;
/// `fmi2Byte`.
pub type fmi2Byte = c_char;

/// `fmi2Status` (a C `enum`; see the crate docs for why an integer).
pub type fmi2Status = c_int;
/// `fmi2Type`: 0 = Model Exchange, 1 = Co-Simulation (a C `enum`).
pub type fmi2Type = c_int;
/// `fmi2ModelExchange`.
pub const FMI2_MODEL_EXCHANGE: fmi2Type = 0;
/// `fmi2CoSimulation`.
pub const FMI2_COSIMULATION: fmi2Type = 1;
/// `fmi2StatusKind`: 0 DoStepStatus, 1 PendingStatus, 2 LastSuccessfulTime, 3 Terminated (a C
/// `enum`).
pub type fmi2StatusKind = c_int;
/// `fmi2DoStepStatus`.
pub const FMI2_DO_STEP_STATUS: fmi2StatusKind = 0;
/// `fmi2PendingStatus`.
pub const FMI2_PENDING_STATUS: fmi2StatusKind = 1;
/// `fmi2LastSuccessfulTime`.
pub const FMI2_LAST_SUCCESSFUL_TIME: fmi2StatusKind = 2;
/// `fmi2Terminated`.
pub const FMI2_TERMINATED: fmi2StatusKind = 3;

/// Calls `$callback! { $extra ; name(param: type, … [; ...]) -> return; … }` with every callback
/// function type of FMI 2.0 (`; ...` marks the variadic logger).
macro_rules! fmi2_callbacks {
    ($callback:path; $($extra:tt)*) => {
        $callback! { $($extra)*
            fmi2CallbackLogger(component_environment: fmi2ComponentEnvironment, instance_name: fmi2String, status: fmi2Status, category: fmi2String, message: fmi2String; ...) -> ();
            fmi2CallbackAllocateMemory(nobj: usize, size: usize) -> *mut c_void;
            fmi2CallbackFreeMemory(obj: *mut c_void) -> ();
            fmi2StepFinished(component_environment: fmi2ComponentEnvironment, status: fmi2Status) -> ();
        }
    };
}
pub(crate) use fmi2_callbacks;

fmi2_callbacks!(crate::__callback_types;);

/// `fmi2CallbackFunctions`: what the importer passes to `fmi2Instantiate`.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct fmi2CallbackFunctions {
    /// The logger (required by the standard; an FMU should cope with null).
    pub logger: fmi2CallbackLogger,
    /// Memory allocation (`calloc`-like).
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// Memory release.
    pub freeMemory: fmi2CallbackFreeMemory,
    /// Called when an asynchronous step has finished (may be null).
    pub stepFinished: fmi2StepFinished,
    /// Passed back to the logger and `stepFinished`.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// `fmi2EventInfo` (Model Exchange: `fmi2NewDiscreteStates`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct fmi2EventInfo {
    /// Another event iteration is needed.
    pub newDiscreteStatesNeeded: fmi2Boolean,
    /// The FMU asks to end the simulation.
    pub terminateSimulation: fmi2Boolean,
    /// The nominals of the continuous states changed.
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    /// The values of the continuous states changed.
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    /// `nextEventTime` is defined.
    pub nextEventTimeDefined: fmi2Boolean,
    /// The time of the next time event.
    pub nextEventTime: fmi2Real,
}

/// Calls `$callback! { $extra ; name: nameTYPE(param: type, …) -> return; … }` with every
/// function of FMI 2.0, in the order of `fmi2FunctionTypes.h`. The function pointer types of
/// this module, the exporter's C symbols and the ABI test's declarations are all generated from
/// this one list.
#[macro_export]
macro_rules! fmi2_functions {
    ($callback:path; $($extra:tt)*) => {
        $callback! { $($extra)*
            fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE() -> *const ::std::ffi::c_char;
            fmi2GetVersion: fmi2GetVersionTYPE() -> *const ::std::ffi::c_char;
            fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE(c: fmi2Component, logging_on: fmi2Boolean, n_categories: usize, categories: *const fmi2String) -> fmi2Status;
            fmi2Instantiate: fmi2InstantiateTYPE(instance_name: fmi2String, fmu_type: fmi2Type, guid: fmi2String, resource_location: fmi2String, functions: *const fmi2CallbackFunctions, visible: fmi2Boolean, logging_on: fmi2Boolean) -> fmi2Component;
            fmi2FreeInstance: fmi2FreeInstanceTYPE(c: fmi2Component) -> ();
            fmi2SetupExperiment: fmi2SetupExperimentTYPE(c: fmi2Component, tolerance_defined: fmi2Boolean, tolerance: fmi2Real, start_time: fmi2Real, stop_time_defined: fmi2Boolean, stop_time: fmi2Real) -> fmi2Status;
            fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE(c: fmi2Component) -> fmi2Status;
            fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE(c: fmi2Component) -> fmi2Status;
            fmi2Terminate: fmi2TerminateTYPE(c: fmi2Component) -> fmi2Status;
            fmi2Reset: fmi2ResetTYPE(c: fmi2Component) -> fmi2Status;
            fmi2GetReal: fmi2GetRealTYPE(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status;
            fmi2GetInteger: fmi2GetIntegerTYPE(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer) -> fmi2Status;
            fmi2GetBoolean: fmi2GetBooleanTYPE(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean) -> fmi2Status;
            fmi2GetString: fmi2GetStringTYPE(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2String) -> fmi2Status;
            fmi2SetReal: fmi2SetRealTYPE(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status;
            fmi2SetInteger: fmi2SetIntegerTYPE(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer) -> fmi2Status;
            fmi2SetBoolean: fmi2SetBooleanTYPE(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean) -> fmi2Status;
            fmi2SetString: fmi2SetStringTYPE(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2String) -> fmi2Status;
            fmi2GetFMUstate: fmi2GetFMUstateTYPE(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status;
            fmi2SetFMUstate: fmi2SetFMUstateTYPE(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status;
            fmi2FreeFMUstate: fmi2FreeFMUstateTYPE(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status;
            fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE(c: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> fmi2Status;
            fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE(c: fmi2Component, state: fmi2FMUstate, serialized: *mut fmi2Byte, size: usize) -> fmi2Status;
            fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE(c: fmi2Component, serialized: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate) -> fmi2Status;
            fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE(c: fmi2Component, unknowns: *const fmi2ValueReference, n_unknowns: usize, knowns: *const fmi2ValueReference, n_knowns: usize, dv_known: *const fmi2Real, dv_unknown: *mut fmi2Real) -> fmi2Status;
            fmi2EnterEventMode: fmi2EnterEventModeTYPE(c: fmi2Component) -> fmi2Status;
            fmi2NewDiscreteStates: fmi2NewDiscreteStatesTYPE(c: fmi2Component, event_info: *mut fmi2EventInfo) -> fmi2Status;
            fmi2EnterContinuousTimeMode: fmi2EnterContinuousTimeModeTYPE(c: fmi2Component) -> fmi2Status;
            fmi2CompletedIntegratorStep: fmi2CompletedIntegratorStepTYPE(c: fmi2Component, no_set_prior: fmi2Boolean, enter_event_mode: *mut fmi2Boolean, terminate_simulation: *mut fmi2Boolean) -> fmi2Status;
            fmi2SetTime: fmi2SetTimeTYPE(c: fmi2Component, time: fmi2Real) -> fmi2Status;
            fmi2SetContinuousStates: fmi2SetContinuousStatesTYPE(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status;
            fmi2GetDerivatives: fmi2GetDerivativesTYPE(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status;
            fmi2GetEventIndicators: fmi2GetEventIndicatorsTYPE(c: fmi2Component, indicators: *mut fmi2Real, ni: usize) -> fmi2Status;
            fmi2GetContinuousStates: fmi2GetContinuousStatesTYPE(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status;
            fmi2GetNominalsOfContinuousStates: fmi2GetNominalsOfContinuousStatesTYPE(c: fmi2Component, x_nominal: *mut fmi2Real, nx: usize) -> fmi2Status;
            fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *const fmi2Real) -> fmi2Status;
            fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *mut fmi2Real) -> fmi2Status;
            fmi2DoStep: fmi2DoStepTYPE(c: fmi2Component, current_communication_point: fmi2Real, communication_step_size: fmi2Real, no_set_prior: fmi2Boolean) -> fmi2Status;
            fmi2CancelStep: fmi2CancelStepTYPE(c: fmi2Component) -> fmi2Status;
            fmi2GetStatus: fmi2GetStatusTYPE(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status;
            fmi2GetRealStatus: fmi2GetRealStatusTYPE(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status;
            fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Integer) -> fmi2Status;
            fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status;
            fmi2GetStringStatus: fmi2GetStringStatusTYPE(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2String) -> fmi2Status;
        }
    };
}

crate::fmi2_functions!(crate::__function_types;);
