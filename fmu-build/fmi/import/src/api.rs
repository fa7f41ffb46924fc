//! The functions of an FMU's shared library that the importer calls, resolved by name into
//! tables of function pointers whose types are the standard's (`slabtrack-fmi-types`, checked
//! against the FMI headers).
//!
//! Every required function must be exported; the FMU-state functions are resolved only when the
//! FMU declares `canGetAndSetFMUstate` and the caller asks for them, the directional
//! derivative only when the FMU declares it.

use std::path::Path;

use libloading::Library;
use slabtrack_fmi_types::*;

use crate::ImportError;
use crate::model_description::ModelDescription;

/// The FMI 2.0 functions the importer calls.
#[derive(Clone, Copy)]
pub(crate) struct Fmi2Api {
    pub instantiate: fmi2InstantiateTYPE,
    pub free_instance: fmi2FreeInstanceTYPE,
    pub set_debug_logging: fmi2SetDebugLoggingTYPE,
    pub setup_experiment: fmi2SetupExperimentTYPE,
    pub enter_initialization_mode: fmi2EnterInitializationModeTYPE,
    pub exit_initialization_mode: fmi2ExitInitializationModeTYPE,
    pub terminate: fmi2TerminateTYPE,
    pub do_step: fmi2DoStepTYPE,
    pub get_real: fmi2GetRealTYPE,
    pub get_integer: fmi2GetIntegerTYPE,
    pub get_boolean: fmi2GetBooleanTYPE,
    pub set_real: fmi2SetRealTYPE,
    pub set_integer: fmi2SetIntegerTYPE,
    pub set_boolean: fmi2SetBooleanTYPE,
    pub set_string: fmi2SetStringTYPE,
    pub get_state: Option<fmi2GetFMUstateTYPE>,
    pub set_state: Option<fmi2SetFMUstateTYPE>,
    pub free_state: Option<fmi2FreeFMUstateTYPE>,
    pub directional_derivative: Option<fmi2GetDirectionalDerivativeTYPE>,
}

/// The FMI 3.0 functions the importer calls.
#[derive(Clone, Copy)]
pub(crate) struct Fmi3Api {
    pub instantiate: fmi3InstantiateCoSimulationTYPE,
    pub free_instance: fmi3FreeInstanceTYPE,
    pub set_debug_logging: fmi3SetDebugLoggingTYPE,
    pub enter_initialization_mode: fmi3EnterInitializationModeTYPE,
    pub exit_initialization_mode: fmi3ExitInitializationModeTYPE,
    pub terminate: fmi3TerminateTYPE,
    pub do_step: fmi3DoStepTYPE,
    pub get_float64: fmi3GetFloat64TYPE,
    pub get_float32: fmi3GetFloat32TYPE,
    pub get_int32: fmi3GetInt32TYPE,
    pub get_int64: fmi3GetInt64TYPE,
    pub get_boolean: fmi3GetBooleanTYPE,
    pub set_float64: fmi3SetFloat64TYPE,
    pub set_float32: fmi3SetFloat32TYPE,
    pub set_int32: fmi3SetInt32TYPE,
    pub set_int64: fmi3SetInt64TYPE,
    pub set_boolean: fmi3SetBooleanTYPE,
    pub set_string: fmi3SetStringTYPE,
    pub get_state: Option<fmi3GetFMUStateTYPE>,
    pub set_state: Option<fmi3SetFMUStateTYPE>,
    pub free_state: Option<fmi3FreeFMUStateTYPE>,
    pub directional_derivative: Option<fmi3GetDirectionalDerivativeTYPE>,
}

/// The functions of one FMU, of its FMI version.
#[derive(Clone, Copy)]
pub(crate) enum Api {
    V2(Fmi2Api),
    V3(Fmi3Api),
}

/// Loads the function `name` of type `T` from `lib`.
///
/// # Safety
/// `T` is the function pointer type the FMI standard gives `name` (the `…TYPE` aliases).
unsafe fn symbol<T: Copy>(lib: &Library, path: &Path, name: &str) -> Result<T, ImportError> {
    // SAFETY: per the function contract, the symbol is a function of type `T`; the pointer is
    // used only while `lib` stays loaded (the instance keeps it).
    let found = unsafe { lib.get::<T>(name.as_bytes()) }.ok().map(|s| *s);
    found.ok_or_else(|| ImportError::MissingSymbol {
        path: path.to_owned(),
        symbol: name.to_owned(),
    })
}

/// `symbol` when `wanted`, else `None`.
///
/// # Safety
/// As [`symbol`].
unsafe fn symbol_if<T: Copy>(
    wanted: bool,
    lib: &Library,
    path: &Path,
    name: &str,
) -> Result<Option<T>, ImportError> {
    // SAFETY: per the function contract.
    wanted
        .then(|| unsafe { symbol(lib, path, name) })
        .transpose()
}

/// Resolves the FMI 2.0 functions of `lib` (the FMU-state ones when the FMU has them and
/// `need_state`).
pub(crate) fn resolve_fmi2(
    lib: &Library,
    path: &Path,
    md: &ModelDescription,
    need_state: bool,
) -> Result<Fmi2Api, ImportError> {
    let state = md.can_get_and_set_state && need_state;
    let derivative = md.provides_directional_derivatives;
    // SAFETY: each name is given the type the standard gives it (the `…TYPE` of its name).
    unsafe {
        Ok(Fmi2Api {
            instantiate: symbol(lib, path, "fmi2Instantiate")?,
            free_instance: symbol(lib, path, "fmi2FreeInstance")?,
            set_debug_logging: symbol(lib, path, "fmi2SetDebugLogging")?,
            setup_experiment: symbol(lib, path, "fmi2SetupExperiment")?,
            enter_initialization_mode: symbol(lib, path, "fmi2EnterInitializationMode")?,
            exit_initialization_mode: symbol(lib, path, "fmi2ExitInitializationMode")?,
            terminate: symbol(lib, path, "fmi2Terminate")?,
            do_step: symbol(lib, path, "fmi2DoStep")?,
            get_real: symbol(lib, path, "fmi2GetReal")?,
            get_integer: symbol(lib, path, "fmi2GetInteger")?,
            get_boolean: symbol(lib, path, "fmi2GetBoolean")?,
            set_real: symbol(lib, path, "fmi2SetReal")?,
            set_integer: symbol(lib, path, "fmi2SetInteger")?,
            set_boolean: symbol(lib, path, "fmi2SetBoolean")?,
            set_string: symbol(lib, path, "fmi2SetString")?,
            get_state: symbol_if(state, lib, path, "fmi2GetFMUstate")?,
            set_state: symbol_if(state, lib, path, "fmi2SetFMUstate")?,
            free_state: symbol_if(state, lib, path, "fmi2FreeFMUstate")?,
            directional_derivative: symbol_if(
                derivative,
                lib,
                path,
                "fmi2GetDirectionalDerivative",
            )?,
        })
    }
}

/// Resolves the FMI 3.0 functions of `lib` (the FMU-state ones when the FMU has them and
/// `need_state`).
pub(crate) fn resolve_fmi3(
    lib: &Library,
    path: &Path,
    md: &ModelDescription,
    need_state: bool,
) -> Result<Fmi3Api, ImportError> {
    let state = md.can_get_and_set_state && need_state;
    let derivative = md.provides_directional_derivatives;
    // SAFETY: each name is given the type the standard gives it (the `…TYPE` of its name).
    unsafe {
        Ok(Fmi3Api {
            instantiate: symbol(lib, path, "fmi3InstantiateCoSimulation")?,
            free_instance: symbol(lib, path, "fmi3FreeInstance")?,
            set_debug_logging: symbol(lib, path, "fmi3SetDebugLogging")?,
            enter_initialization_mode: symbol(lib, path, "fmi3EnterInitializationMode")?,
            exit_initialization_mode: symbol(lib, path, "fmi3ExitInitializationMode")?,
            terminate: symbol(lib, path, "fmi3Terminate")?,
            do_step: symbol(lib, path, "fmi3DoStep")?,
            get_float64: symbol(lib, path, "fmi3GetFloat64")?,
            get_float32: symbol(lib, path, "fmi3GetFloat32")?,
            get_int32: symbol(lib, path, "fmi3GetInt32")?,
            get_int64: symbol(lib, path, "fmi3GetInt64")?,
            get_boolean: symbol(lib, path, "fmi3GetBoolean")?,
            set_float64: symbol(lib, path, "fmi3SetFloat64")?,
            set_float32: symbol(lib, path, "fmi3SetFloat32")?,
            set_int32: symbol(lib, path, "fmi3SetInt32")?,
            set_int64: symbol(lib, path, "fmi3SetInt64")?,
            set_boolean: symbol(lib, path, "fmi3SetBoolean")?,
            set_string: symbol(lib, path, "fmi3SetString")?,
            get_state: symbol_if(state, lib, path, "fmi3GetFMUState")?,
            set_state: symbol_if(state, lib, path, "fmi3SetFMUState")?,
            free_state: symbol_if(state, lib, path, "fmi3FreeFMUState")?,
            directional_derivative: symbol_if(
                derivative,
                lib,
                path,
                "fmi3GetDirectionalDerivative",
            )?,
        })
    }
}
