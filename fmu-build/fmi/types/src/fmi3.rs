//! FMI 3.0 (3.0.1): the typedefs of `fmi3PlatformTypes.h` and `fmi3FunctionTypes.h`, and the
//! signatures of every function of `fmi3Functions.h` (Co-Simulation, Model Exchange and
//! Scheduled Execution).
#![allow(non_camel_case_types, non_snake_case)]

use std::ffi::{c_char, c_int, c_void};

/// `fmi3Instance`: the opaque instance pointer.
pub type fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`: the importer's opaque pointer handed back to its callbacks.
pub type fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`: an opaque saved state.
pub type fmi3FMUState = *mut c_void;
/// `fmi3ValueReference`.
pub type fmi3ValueReference = u32;
/// `fmi3Float32`.
pub type fmi3Float32 = f32;
/// `fmi3Float64`.
pub type fmi3Float64 = f64;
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
/// `fmi3Boolean`: C99 `bool`, read as a byte so that any non-zero value is true (see the crate
/// docs).
pub type fmi3Boolean = u8;
/// `fmi3Char`.
pub type fmi3Char = c_char;
/// `fmi3String`: a NUL-terminated string.
pub type fmi3String = *const fmi3Char;
/// `fmi3Byte`.
pub type fmi3Byte = u8;
/// `fmi3Binary`.
pub type fmi3Binary = *const fmi3Byte;
/// `fmi3Clock` (C99 `bool`, as `fmi3Boolean`).
pub type fmi3Clock = u8;

/// `fmi3Status` (a C `enum`; see the crate docs for why an integer).
pub type fmi3Status = c_int;
/// `fmi3DependencyKind` (a C `enum`).
pub type fmi3DependencyKind = c_int;
/// `fmi3Dependent`: a dependency of no particular structure.
pub const FMI3_DEPENDENT: fmi3DependencyKind = 5;
/// `fmi3IntervalQualifier` (a C `enum`).
pub type fmi3IntervalQualifier = c_int;

/// Calls `$callback! { $extra ; name(param: type, …) -> return; … }` with every callback
/// function type of FMI 3.0.
macro_rules! fmi3_callbacks {
    ($callback:path; $($extra:tt)*) => {
        $callback! { $($extra)*
            fmi3LogMessageCallback(instance_environment: fmi3InstanceEnvironment, status: fmi3Status, category: fmi3String, message: fmi3String) -> ();
            fmi3ClockUpdateCallback(instance_environment: fmi3InstanceEnvironment) -> ();
            fmi3IntermediateUpdateCallback(instance_environment: fmi3InstanceEnvironment, intermediate_update_time: fmi3Float64, intermediate_variable_set_requested: fmi3Boolean, intermediate_variable_get_allowed: fmi3Boolean, intermediate_step_finished: fmi3Boolean, can_return_early: fmi3Boolean, early_return_requested: *mut fmi3Boolean, early_return_time: *mut fmi3Float64) -> ();
            fmi3LockPreemptionCallback() -> ();
            fmi3UnlockPreemptionCallback() -> ();
        }
    };
}
pub(crate) use fmi3_callbacks;

fmi3_callbacks!(crate::__callback_types;);

/// Calls `$callback! { $extra ; name: nameTYPE(param: type, …) -> return; … }` with every
/// function of FMI 3.0, in the order of `fmi3FunctionTypes.h` (see [`crate::fmi2_functions!`]).
#[macro_export]
macro_rules! fmi3_functions {
    ($callback:path; $($extra:tt)*) => {
        $callback! { $($extra)*
            fmi3GetVersion: fmi3GetVersionTYPE() -> *const ::std::ffi::c_char;
            fmi3SetDebugLogging: fmi3SetDebugLoggingTYPE(instance: fmi3Instance, logging_on: fmi3Boolean, n_categories: usize, categories: *const fmi3String) -> fmi3Status;
            fmi3InstantiateModelExchange: fmi3InstantiateModelExchangeTYPE(instance_name: fmi3String, instantiation_token: fmi3String, resource_path: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean, instance_environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback) -> fmi3Instance;
            fmi3InstantiateCoSimulation: fmi3InstantiateCoSimulationTYPE(instance_name: fmi3String, instantiation_token: fmi3String, resource_path: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean, event_mode_used: fmi3Boolean, early_return_allowed: fmi3Boolean, required_intermediate_variables: *const fmi3ValueReference, n_required_intermediate_variables: usize, instance_environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback, intermediate_update: fmi3IntermediateUpdateCallback) -> fmi3Instance;
            fmi3InstantiateScheduledExecution: fmi3InstantiateScheduledExecutionTYPE(instance_name: fmi3String, instantiation_token: fmi3String, resource_path: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean, instance_environment: fmi3InstanceEnvironment, log_message: fmi3LogMessageCallback, clock_update: fmi3ClockUpdateCallback, lock_preemption: fmi3LockPreemptionCallback, unlock_preemption: fmi3UnlockPreemptionCallback) -> fmi3Instance;
            fmi3FreeInstance: fmi3FreeInstanceTYPE(instance: fmi3Instance) -> ();
            fmi3EnterInitializationMode: fmi3EnterInitializationModeTYPE(instance: fmi3Instance, tolerance_defined: fmi3Boolean, tolerance: fmi3Float64, start_time: fmi3Float64, stop_time_defined: fmi3Boolean, stop_time: fmi3Float64) -> fmi3Status;
            fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE(instance: fmi3Instance) -> fmi3Status;
            fmi3EnterEventMode: fmi3EnterEventModeTYPE(instance: fmi3Instance) -> fmi3Status;
            fmi3Terminate: fmi3TerminateTYPE(instance: fmi3Instance) -> fmi3Status;
            fmi3Reset: fmi3ResetTYPE(instance: fmi3Instance) -> fmi3Status;
            fmi3GetFloat32: fmi3GetFloat32TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Float32, n_values: usize) -> fmi3Status;
            fmi3GetFloat64: fmi3GetFloat64TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Float64, n_values: usize) -> fmi3Status;
            fmi3GetInt8: fmi3GetInt8TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int8, n_values: usize) -> fmi3Status;
            fmi3GetUInt8: fmi3GetUInt8TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt8, n_values: usize) -> fmi3Status;
            fmi3GetInt16: fmi3GetInt16TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int16, n_values: usize) -> fmi3Status;
            fmi3GetUInt16: fmi3GetUInt16TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt16, n_values: usize) -> fmi3Status;
            fmi3GetInt32: fmi3GetInt32TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int32, n_values: usize) -> fmi3Status;
            fmi3GetUInt32: fmi3GetUInt32TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt32, n_values: usize) -> fmi3Status;
            fmi3GetInt64: fmi3GetInt64TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int64, n_values: usize) -> fmi3Status;
            fmi3GetUInt64: fmi3GetUInt64TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt64, n_values: usize) -> fmi3Status;
            fmi3GetBoolean: fmi3GetBooleanTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Boolean, n_values: usize) -> fmi3Status;
            fmi3GetString: fmi3GetStringTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3String, n_values: usize) -> fmi3Status;
            fmi3GetBinary: fmi3GetBinaryTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, value_sizes: *mut usize, values: *mut fmi3Binary, n_values: usize) -> fmi3Status;
            fmi3GetClock: fmi3GetClockTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Clock) -> fmi3Status;
            fmi3SetFloat32: fmi3SetFloat32TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Float32, n_values: usize) -> fmi3Status;
            fmi3SetFloat64: fmi3SetFloat64TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Float64, n_values: usize) -> fmi3Status;
            fmi3SetInt8: fmi3SetInt8TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int8, n_values: usize) -> fmi3Status;
            fmi3SetUInt8: fmi3SetUInt8TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt8, n_values: usize) -> fmi3Status;
            fmi3SetInt16: fmi3SetInt16TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int16, n_values: usize) -> fmi3Status;
            fmi3SetUInt16: fmi3SetUInt16TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt16, n_values: usize) -> fmi3Status;
            fmi3SetInt32: fmi3SetInt32TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int32, n_values: usize) -> fmi3Status;
            fmi3SetUInt32: fmi3SetUInt32TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt32, n_values: usize) -> fmi3Status;
            fmi3SetInt64: fmi3SetInt64TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int64, n_values: usize) -> fmi3Status;
            fmi3SetUInt64: fmi3SetUInt64TYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt64, n_values: usize) -> fmi3Status;
            fmi3SetBoolean: fmi3SetBooleanTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Boolean, n_values: usize) -> fmi3Status;
            fmi3SetString: fmi3SetStringTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3String, n_values: usize) -> fmi3Status;
            fmi3SetBinary: fmi3SetBinaryTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, value_sizes: *const usize, values: *const fmi3Binary, n_values: usize) -> fmi3Status;
            fmi3SetClock: fmi3SetClockTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Clock) -> fmi3Status;
            fmi3GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE(instance: fmi3Instance, vr: fmi3ValueReference, n_dependencies: *mut usize) -> fmi3Status;
            fmi3GetVariableDependencies: fmi3GetVariableDependenciesTYPE(instance: fmi3Instance, dependent: fmi3ValueReference, element_indices_of_dependent: *mut usize, independents: *mut fmi3ValueReference, element_indices_of_independents: *mut usize, dependency_kinds: *mut fmi3DependencyKind, n_dependencies: usize) -> fmi3Status;
            fmi3GetFMUState: fmi3GetFMUStateTYPE(instance: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status;
            fmi3SetFMUState: fmi3SetFMUStateTYPE(instance: fmi3Instance, state: fmi3FMUState) -> fmi3Status;
            fmi3FreeFMUState: fmi3FreeFMUStateTYPE(instance: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status;
            fmi3SerializedFMUStateSize: fmi3SerializedFMUStateSizeTYPE(instance: fmi3Instance, state: fmi3FMUState, size: *mut usize) -> fmi3Status;
            fmi3SerializeFMUState: fmi3SerializeFMUStateTYPE(instance: fmi3Instance, state: fmi3FMUState, serialized: *mut fmi3Byte, size: usize) -> fmi3Status;
            fmi3DeserializeFMUState: fmi3DeserializeFMUStateTYPE(instance: fmi3Instance, serialized: *const fmi3Byte, size: usize, state: *mut fmi3FMUState) -> fmi3Status;
            fmi3GetDirectionalDerivative: fmi3GetDirectionalDerivativeTYPE(instance: fmi3Instance, unknowns: *const fmi3ValueReference, n_unknowns: usize, knowns: *const fmi3ValueReference, n_knowns: usize, seed: *const fmi3Float64, n_seed: usize, sensitivity: *mut fmi3Float64, n_sensitivity: usize) -> fmi3Status;
            fmi3GetAdjointDerivative: fmi3GetAdjointDerivativeTYPE(instance: fmi3Instance, unknowns: *const fmi3ValueReference, n_unknowns: usize, knowns: *const fmi3ValueReference, n_knowns: usize, seed: *const fmi3Float64, n_seed: usize, sensitivity: *mut fmi3Float64, n_sensitivity: usize) -> fmi3Status;
            fmi3EnterConfigurationMode: fmi3EnterConfigurationModeTYPE(instance: fmi3Instance) -> fmi3Status;
            fmi3ExitConfigurationMode: fmi3ExitConfigurationModeTYPE(instance: fmi3Instance) -> fmi3Status;
            fmi3GetIntervalDecimal: fmi3GetIntervalDecimalTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status;
            fmi3GetIntervalFraction: fmi3GetIntervalFractionTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status;
            fmi3GetShiftDecimal: fmi3GetShiftDecimalTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, shifts: *mut fmi3Float64) -> fmi3Status;
            fmi3GetShiftFraction: fmi3GetShiftFractionTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64) -> fmi3Status;
            fmi3SetIntervalDecimal: fmi3SetIntervalDecimalTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, intervals: *const fmi3Float64) -> fmi3Status;
            fmi3SetIntervalFraction: fmi3SetIntervalFractionTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status;
            fmi3SetShiftDecimal: fmi3SetShiftDecimalTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, shifts: *const fmi3Float64) -> fmi3Status;
            fmi3SetShiftFraction: fmi3SetShiftFractionTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status;
            fmi3EvaluateDiscreteStates: fmi3EvaluateDiscreteStatesTYPE(instance: fmi3Instance) -> fmi3Status;
            fmi3UpdateDiscreteStates: fmi3UpdateDiscreteStatesTYPE(instance: fmi3Instance, discrete_states_need_update: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean, nominals_changed: *mut fmi3Boolean, values_changed: *mut fmi3Boolean, next_event_time_defined: *mut fmi3Boolean, next_event_time: *mut fmi3Float64) -> fmi3Status;
            fmi3EnterContinuousTimeMode: fmi3EnterContinuousTimeModeTYPE(instance: fmi3Instance) -> fmi3Status;
            fmi3CompletedIntegratorStep: fmi3CompletedIntegratorStepTYPE(instance: fmi3Instance, no_set_prior: fmi3Boolean, enter_event_mode: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean) -> fmi3Status;
            fmi3SetTime: fmi3SetTimeTYPE(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status;
            fmi3SetContinuousStates: fmi3SetContinuousStatesTYPE(instance: fmi3Instance, x: *const fmi3Float64, nx: usize) -> fmi3Status;
            fmi3GetContinuousStateDerivatives: fmi3GetContinuousStateDerivativesTYPE(instance: fmi3Instance, derivatives: *mut fmi3Float64, nx: usize) -> fmi3Status;
            fmi3GetEventIndicators: fmi3GetEventIndicatorsTYPE(instance: fmi3Instance, indicators: *mut fmi3Float64, ni: usize) -> fmi3Status;
            fmi3GetContinuousStates: fmi3GetContinuousStatesTYPE(instance: fmi3Instance, x: *mut fmi3Float64, nx: usize) -> fmi3Status;
            fmi3GetNominalsOfContinuousStates: fmi3GetNominalsOfContinuousStatesTYPE(instance: fmi3Instance, nominals: *mut fmi3Float64, nx: usize) -> fmi3Status;
            fmi3GetNumberOfEventIndicators: fmi3GetNumberOfEventIndicatorsTYPE(instance: fmi3Instance, n: *mut usize) -> fmi3Status;
            fmi3GetNumberOfContinuousStates: fmi3GetNumberOfContinuousStatesTYPE(instance: fmi3Instance, n: *mut usize) -> fmi3Status;
            fmi3EnterStepMode: fmi3EnterStepModeTYPE(instance: fmi3Instance) -> fmi3Status;
            fmi3GetOutputDerivatives: fmi3GetOutputDerivativesTYPE(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, orders: *const fmi3Int32, values: *mut fmi3Float64, n_values: usize) -> fmi3Status;
            fmi3DoStep: fmi3DoStepTYPE(instance: fmi3Instance, current_communication_point: fmi3Float64, communication_step_size: fmi3Float64, no_set_prior: fmi3Boolean, event_handling_needed: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean, early_return: *mut fmi3Boolean, last_successful_time: *mut fmi3Float64) -> fmi3Status;
            fmi3ActivateModelPartition: fmi3ActivateModelPartitionTYPE(instance: fmi3Instance, clock_reference: fmi3ValueReference, activation_time: fmi3Float64) -> fmi3Status;
        }
    };
}

crate::fmi3_functions!(crate::__function_types;);
