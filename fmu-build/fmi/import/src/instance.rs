//! [`FmuInstance`]: one co-simulation FMU, unpacked, loaded, instantiated and called.
//!
//! [`FmuInstance::load`] unzips an FMU into a temporary folder ([`crate::archive`]), reads its
//! modelDescription.xml (at most [`MAX_DESCRIPTION_BYTES`]), checks and loads
//! `binaries/<platform>/<modelIdentifier>.so` ([`crate::library_check`]), resolves the functions
//! (the `api` module) and instantiates it for co-simulation. Every call into the FMU is made here,
//! bracketed by the instance's [`InstanceHooks`] (`call_begins` / `call_ends`), and every raw
//! status is turned into `Ok` or an [`ImportError`] naming the component, the function, the
//! time and the FMU's last logged problem.
//!
//! Call sequences follow the standard: FMI 2 `Instantiate → SetupExperiment →
//! EnterInitializationMode → ExitInitializationMode → DoStep… → Terminate → FreeInstance`;
//! FMI 3 `InstantiateCoSimulation (eventModeUsed = false, earlyReturnAllowed = false) →
//! EnterInitializationMode → ExitInitializationMode (Step Mode) → DoStep… → Terminate →
//! FreeInstance`. After a Fatal status nothing more is called on the instance (not even
//! FreeInstance) and its library is never unloaded. FMU states are taken with a reused handle
//! (`Get(FMU)State` with a non-null state overwrites it), so rollback allocates nothing per step.
//! The `fmi2CallbackFunctions` passed to `fmi2Instantiate` is boxed and lives as long as the
//! instance (FMUs may keep the pointer).

use std::ffi::{CString, c_char, c_void};
use std::mem::ManuallyDrop;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use libloading::Library;
use slabtrack_fmi_types::*;

use crate::api::{Api, resolve_fmi2, resolve_fmi3};
use crate::archive::{MAX_DESCRIPTION_BYTES, unpack};
use crate::hooks::CallGuard;
use crate::library_check::check_library;
use crate::logger::{FMI2_LOGGER, FMI2_MEMORY, FMI3_LOGGER, LogEnv};
use crate::model_description::{DataType, FmiVersion, MdError, ModelDescription, ModelVariable};
use crate::terminals::{self, TERMINALS_FILE, Terminal};
use crate::{FmiStatus, ImportError, InstanceHooks};

#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
const PLATFORMS: (&str, &str, &str) = ("linux64", "x86_64-linux", "so");
#[cfg(all(target_os = "linux", target_arch = "aarch64"))]
const PLATFORMS: (&str, &str, &str) = ("aarch64-linux", "aarch64-linux", "so");
#[cfg(all(target_os = "macos", target_arch = "x86_64"))]
const PLATFORMS: (&str, &str, &str) = ("darwin64", "x86_64-darwin", "dylib");
#[cfg(all(target_os = "macos", target_arch = "aarch64"))]
const PLATFORMS: (&str, &str, &str) = ("aarch64-darwin", "aarch64-darwin", "dylib");
#[cfg(all(target_os = "windows", target_arch = "x86_64"))]
const PLATFORMS: (&str, &str, &str) = ("win64", "x86_64-windows", "dll");

/// Where the instance is in the FMI state machine (as far as the master needs to know).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Initialization,
    Stepping,
    Terminated,
    Failed,
    Fatal,
}

/// A parameter or start value to set before initialization.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Real / Float64 / Float32.
    Real(f64),
    /// Integer / Int32 / Int64 / Enumeration.
    Integer(i64),
    /// Boolean.
    Boolean(bool),
    /// String.
    String(String),
}

/// Options for loading an FMU.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// Pass `loggingOn = true` at instantiation (the FMU then logs its debug categories).
    pub logging_on: bool,
    /// Resolve the FMU-state functions (needed for the iterative algorithm).
    pub need_state: bool,
}

/// One instantiated co-simulation FMU: loaded, resolved and instantiated by
/// [`FmuInstance::load`], freed (and its folder removed) when dropped.
pub struct FmuInstance {
    name: String,
    path: PathBuf,
    md: ModelDescription,
    terminals: Vec<Terminal>,
    handle: *mut c_void,
    api: Api,
    phase: Phase,
    time: f64,
    state: *mut c_void,
    log: Box<LogEnv>,
    _callbacks: Option<Box<fmi2CallbackFunctions>>,
    lib: ManuallyDrop<Library>,
    hooks: Arc<dyn InstanceHooks>,
    _dir: tempfile::TempDir,
}

/// The terminals of the FMU unpacked in `dir`: FMI 3.0 only, none when the file is absent.
fn read_terminals(dir: &Path, md: &ModelDescription) -> Result<Vec<Terminal>, String> {
    let path = dir.join(TERMINALS_FILE);
    if md.fmi_version != FmiVersion::V3 || !path.is_file() {
        return Ok(Vec::new());
    }
    let size = std::fs::metadata(&path)
        .map_err(|e| format!("cannot read {TERMINALS_FILE}: {e}"))?
        .len();
    if size > MAX_DESCRIPTION_BYTES {
        return Err(format!(
            "{TERMINALS_FILE} has {size} bytes, at most {MAX_DESCRIPTION_BYTES} are read"
        ));
    }
    let text =
        std::fs::read_to_string(&path).map_err(|e| format!("cannot read {TERMINALS_FILE}: {e}"))?;
    terminals::parse(&text, md).map_err(|e| format!("{TERMINALS_FILE}: {e}"))
}

/// The `file://` URI of a folder (percent-encoded, with a trailing slash): FMI 2's
/// `fmuResourceLocation`.
fn file_uri(dir: &Path) -> String {
    let mut uri = String::from("file://");
    for b in dir.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            uri.push(char::from(b));
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    if !uri.ends_with('/') {
        uri.push('/');
    }
    uri
}

impl FmuInstance {
    /// Unzips, loads and instantiates the FMU at `path` as component `name`.
    pub fn load(
        name: &str,
        path: &Path,
        options: &LoadOptions,
        hooks: Arc<dyn InstanceHooks>,
    ) -> Result<FmuInstance, ImportError> {
        let bad = |reason: String| ImportError::BadFmu {
            path: path.to_owned(),
            reason,
        };
        let dir = tempfile::Builder::new()
            .prefix("slabtrack-fmu-")
            .tempdir()
            .map_err(|e| bad(format!("cannot create a temporary directory: {e}")))?;
        hooks.unpacking_into(dir.path());
        unpack(path, dir.path())?;
        let md_path = dir.path().join("modelDescription.xml");
        let md_size = std::fs::metadata(&md_path)
            .map_err(|e| bad(format!("cannot read modelDescription.xml: {e}")))?
            .len();
        if md_size > MAX_DESCRIPTION_BYTES {
            return Err(bad(format!(
                "modelDescription.xml has {md_size} bytes, at most {MAX_DESCRIPTION_BYTES} are read"
            )));
        }
        let text = std::fs::read_to_string(&md_path)
            .map_err(|e| bad(format!("cannot read modelDescription.xml: {e}")))?;
        let md = ModelDescription::parse(&text).map_err(|e| match e {
            MdError::NotCoSimulation => ImportError::NotCoSimulation {
                path: path.to_owned(),
            },
            other => bad(format!("modelDescription.xml: {other}")),
        })?;
        let terminals = read_terminals(dir.path(), &md).map_err(bad)?;
        let (p2, p3, ext) = PLATFORMS;
        let platform = match md.fmi_version {
            FmiVersion::V2 => p2,
            FmiVersion::V3 => p3,
        };
        let binary = dir
            .path()
            .join("binaries")
            .join(platform)
            .join(format!("{}.{ext}", md.model_identifier));
        if !binary.is_file() {
            return Err(bad(format!(
                "no binary for this platform: binaries/{platform}/{}.{ext} is missing",
                md.model_identifier
            )));
        }
        let rel = format!("binaries/{platform}/{}.{ext}", md.model_identifier);
        check_library(&binary).map_err(|reason| ImportError::Load {
            path: path.to_owned(),
            reason: format!("{rel} is not a usable shared library: {reason}"),
        })?;
        let watch = CallGuard::begin(&hooks, "dlopen", 0.0);
        // SAFETY: loading a shared library runs its initializers; that is what importing an
        // FMU means. The library stays loaded while any function pointer from it is used.
        let lib = unsafe { Library::new(&binary) }.map_err(|e| ImportError::Load {
            path: path.to_owned(),
            reason: e.to_string(),
        })?;
        drop(watch);
        let api = match md.fmi_version {
            FmiVersion::V2 => Api::V2(resolve_fmi2(&lib, path, &md, options.need_state)?),
            FmiVersion::V3 => Api::V3(resolve_fmi3(&lib, path, &md, options.need_state)?),
        };
        let log = LogEnv::new(name, Arc::clone(&hooks));
        let c_name = CString::new(name).map_err(|_| bad("component name contains NUL".into()))?;
        let c_token = CString::new(md.token.clone())
            .map_err(|_| bad("guid / instantiationToken contains NUL".into()))?;
        let resources = dir.path().join("resources");
        let env_ptr = log.as_env();
        let mut callbacks = None;
        let watch = CallGuard::begin(
            &hooks,
            match api {
                Api::V2(_) => "fmi2Instantiate",
                Api::V3(_) => "fmi3InstantiateCoSimulation",
            },
            0.0,
        );
        let handle = match api {
            Api::V2(f) => {
                let cb = Box::new(fmi2CallbackFunctions {
                    logger: FMI2_LOGGER,
                    allocateMemory: FMI2_MEMORY.0,
                    freeMemory: FMI2_MEMORY.1,
                    stepFinished: None,
                    componentEnvironment: env_ptr,
                });
                let uri = CString::new(file_uri(&resources))
                    .map_err(|_| bad("resource path contains NUL".into()))?;
                // SAFETY: all strings are NUL-terminated and outlive the call; `cb` is boxed
                // and kept in the instance until after fmi2FreeInstance.
                let h = unsafe {
                    (f.instantiate)(
                        c_name.as_ptr(),
                        FMI2_COSIMULATION,
                        c_token.as_ptr(),
                        uri.as_ptr(),
                        &*cb,
                        0,
                        fmi2Boolean::from(options.logging_on),
                    )
                };
                callbacks = Some(cb);
                h
            }
            Api::V3(f) => {
                let mut res = resources.to_string_lossy().into_owned();
                res.push(std::path::MAIN_SEPARATOR);
                let res =
                    CString::new(res).map_err(|_| bad("resource path contains NUL".into()))?;
                // SAFETY: strings outlive the call; `log` outlives the instance.
                unsafe {
                    (f.instantiate)(
                        c_name.as_ptr(),
                        c_token.as_ptr(),
                        res.as_ptr(),
                        0,
                        fmi3Boolean::from(options.logging_on),
                        0,
                        0,
                        std::ptr::null(),
                        0,
                        env_ptr,
                        FMI3_LOGGER,
                        None,
                    )
                }
            }
        };
        drop(watch);
        if handle.is_null() {
            let message = log.last_problem();
            return Err(ImportError::Instantiate {
                component: name.to_owned(),
                path: path.to_owned(),
                message,
            });
        }
        let mut instance = FmuInstance {
            name: name.to_owned(),
            path: path.to_owned(),
            md,
            terminals,
            handle,
            api,
            phase: Phase::Instantiated,
            time: 0.0,
            state: std::ptr::null_mut(),
            log,
            _callbacks: callbacks,
            lib: ManuallyDrop::new(lib),
            hooks,
            _dir: dir,
        };
        if !options.logging_on {
            instance.enable_problem_logging()?;
        }
        Ok(instance)
    }

    /// With `loggingOn = false` some FMUs stay silent even about their errors; enable just
    /// the declared log categories that name problems (`…Error`, `…Warning`, `…Fatal`,
    /// `…Discard`), so that a failing call comes with the FMU's own explanation.
    fn enable_problem_logging(&mut self) -> Result<(), ImportError> {
        let names: Vec<CString> = self
            .md
            .log_categories
            .iter()
            .filter(|c| {
                let c = c.to_ascii_lowercase();
                ["error", "warning", "fatal", "discard"]
                    .iter()
                    .any(|w| c.contains(w))
            })
            .filter_map(|c| CString::new(c.as_str()).ok())
            .collect();
        if names.is_empty() {
            return Ok(());
        }
        let ptrs: Vec<*const c_char> = names.iter().map(|c| c.as_ptr()).collect();
        let _watch = self.watch("fmi2SetDebugLogging", "fmi3SetDebugLogging");
        let (function, s) = match self.api {
            // SAFETY: `ptrs` holds `ptrs.len()` NUL-terminated strings alive during the call.
            Api::V2(f) => ("fmi2SetDebugLogging", unsafe {
                (f.set_debug_logging)(self.handle, 1, ptrs.len(), ptrs.as_ptr())
            }),
            // SAFETY: as above.
            Api::V3(f) => ("fmi3SetDebugLogging", unsafe {
                (f.set_debug_logging)(self.handle, 1, ptrs.len(), ptrs.as_ptr())
            }),
        };
        self.check(function, s)
    }

    /// Records the call about to be made for the watchdog (ended when the guard drops).
    fn watch(&self, fmi2: &'static str, fmi3: &'static str) -> CallGuard {
        let function = match self.api {
            Api::V2(_) => fmi2,
            Api::V3(_) => fmi3,
        };
        CallGuard::begin(&self.hooks, function, self.time)
    }

    /// The component name this instance was created under.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The FMU file it was loaded from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Its model description.
    pub fn model_description(&self) -> &ModelDescription {
        &self.md
    }

    /// The FMU's terminals (FMI 3.0 `terminalsAndIcons/terminalsAndIcons.xml`; none for FMI 2.0
    /// or when the file is absent).
    pub fn terminals(&self) -> &[Terminal] {
        &self.terminals
    }

    /// Whether directional derivatives can be asked for.
    pub fn has_directional_derivatives(&self) -> bool {
        match self.api {
            Api::V2(f) => f.directional_derivative.is_some(),
            Api::V3(f) => f.directional_derivative.is_some(),
        }
    }

    /// Turns a raw status into `Ok` (OK, Warning) or an error naming the function and time,
    /// with the last message the FMU logged.
    fn check(&mut self, function: &'static str, raw: FmiStatusCode) -> Result<(), ImportError> {
        let status = FmiStatus::from_raw(raw);
        match status {
            FmiStatus::Ok | FmiStatus::Warning => return Ok(()),
            FmiStatus::Error | FmiStatus::Pending => self.phase = Phase::Failed,
            FmiStatus::Fatal => self.phase = Phase::Fatal,
            FmiStatus::Discard => {}
        }
        let message = self.log.last_problem();
        Err(ImportError::FmuCall {
            component: self.name.clone(),
            function,
            status: status.as_str(),
            time: self.time,
            message,
        })
    }

    /// Forgets the last logged problem, so an error reports only what this call logged.
    fn begin(&self) {
        self.log.forget();
    }

    /// FMI 2 `SetupExperiment` + `EnterInitializationMode`; FMI 3 `EnterInitializationMode`.
    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), ImportError> {
        self.begin();
        self.time = start;
        let _watch = self.watch("fmi2EnterInitializationMode", "fmi3EnterInitializationMode");
        let h = self.handle;
        match self.api {
            Api::V2(f) => {
                // SAFETY: valid instance handle, plain values.
                let s = unsafe {
                    (f.setup_experiment)(
                        h,
                        fmi2Boolean::from(tolerance.is_some()),
                        tolerance.unwrap_or(0.0),
                        start,
                        fmi2Boolean::from(stop.is_some()),
                        stop.unwrap_or(0.0),
                    )
                };
                self.check("fmi2SetupExperiment", s)?;
                // SAFETY: valid instance handle.
                let s = unsafe { (f.enter_initialization_mode)(h) };
                self.check("fmi2EnterInitializationMode", s)?;
            }
            Api::V3(f) => {
                // SAFETY: valid instance handle, plain values.
                let s = unsafe {
                    (f.enter_initialization_mode)(
                        h,
                        fmi3Boolean::from(tolerance.is_some()),
                        tolerance.unwrap_or(0.0),
                        start,
                        fmi3Boolean::from(stop.is_some()),
                        stop.unwrap_or(0.0),
                    )
                };
                self.check("fmi3EnterInitializationMode", s)?;
            }
        }
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// `ExitInitializationMode`; the instance is then ready to step.
    pub fn exit_initialization_mode(&mut self) -> Result<(), ImportError> {
        self.begin();
        let _watch = self.watch("fmi2ExitInitializationMode", "fmi3ExitInitializationMode");
        let (name, s) = match self.api {
            // SAFETY: valid instance handle.
            Api::V2(f) => ("fmi2ExitInitializationMode", unsafe {
                (f.exit_initialization_mode)(self.handle)
            }),
            // SAFETY: valid instance handle.
            Api::V3(f) => ("fmi3ExitInitializationMode", unsafe {
                (f.exit_initialization_mode)(self.handle)
            }),
        };
        self.check(name, s)?;
        self.phase = Phase::Stepping;
        Ok(())
    }

    /// Reads Real / Float64 values.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), ImportError> {
        assert_eq!(vrs.len(), out.len(), "get_real: one value per reference");
        if vrs.is_empty() {
            return Ok(());
        }
        let _watch = self.watch("fmi2GetReal", "fmi3GetFloat64");
        let (name, s) = match self.api {
            // SAFETY: both slices have `vrs.len()` elements.
            Api::V2(f) => ("fmi2GetReal", unsafe {
                (f.get_real)(self.handle, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
            }),
            // SAFETY: both slices have `vrs.len()` elements (scalar variables only).
            Api::V3(f) => ("fmi3GetFloat64", unsafe {
                (f.get_float64)(
                    self.handle,
                    vrs.as_ptr(),
                    vrs.len(),
                    out.as_mut_ptr(),
                    out.len(),
                )
            }),
        };
        self.check(name, s)
    }

    /// Writes Real / Float64 values.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), ImportError> {
        assert_eq!(vrs.len(), values.len(), "set_real: one value per reference");
        if vrs.is_empty() {
            return Ok(());
        }
        let _watch = self.watch("fmi2SetReal", "fmi3SetFloat64");
        let (name, s) = match self.api {
            // SAFETY: both slices have `vrs.len()` elements.
            Api::V2(f) => ("fmi2SetReal", unsafe {
                (f.set_real)(self.handle, vrs.as_ptr(), vrs.len(), values.as_ptr())
            }),
            // SAFETY: both slices have `vrs.len()` elements (scalar variables only).
            Api::V3(f) => ("fmi3SetFloat64", unsafe {
                (f.set_float64)(
                    self.handle,
                    vrs.as_ptr(),
                    vrs.len(),
                    values.as_ptr(),
                    values.len(),
                )
            }),
        };
        self.check(name, s)
    }

    /// Reads one scalar of numeric type `ty` as `f64` (for the report's non-Real outputs);
    /// NaN for types the master does not read.
    pub fn get_scalar_as_f64(&mut self, vr: u32, ty: DataType) -> Result<f64, ImportError> {
        let _watch = self.watch("fmi2Get*", "fmi3Get*");
        let vr = [vr];
        let h = self.handle;
        let (name, s, value) = match (self.api, ty) {
            (_, DataType::Real) => {
                let mut v = [0.0];
                self.get_real(&vr, &mut v)?;
                return Ok(v[0]);
            }
            (Api::V2(f), DataType::Integer | DataType::Enumeration) => {
                let mut v: fmi2Integer = 0;
                // SAFETY: one reference, one value.
                let s = unsafe { (f.get_integer)(h, vr.as_ptr(), 1, &mut v) };
                ("fmi2GetInteger", s, f64::from(v))
            }
            (Api::V2(f), DataType::Boolean) => {
                let mut v: fmi2Integer = 0;
                // SAFETY: one reference, one value.
                let s = unsafe { (f.get_boolean)(h, vr.as_ptr(), 1, &mut v) };
                ("fmi2GetBoolean", s, if v != 0 { 1.0 } else { 0.0 })
            }
            (Api::V3(f), DataType::Float32) => {
                let mut v: f32 = 0.0;
                // SAFETY: one reference, one value.
                let s = unsafe { (f.get_float32)(h, vr.as_ptr(), 1, &mut v, 1) };
                ("fmi3GetFloat32", s, f64::from(v))
            }
            (Api::V3(f), DataType::Integer) => {
                let mut v: i32 = 0;
                // SAFETY: one reference, one value.
                let s = unsafe { (f.get_int32)(h, vr.as_ptr(), 1, &mut v, 1) };
                ("fmi3GetInt32", s, f64::from(v))
            }
            (Api::V3(f), DataType::Int64 | DataType::Enumeration) => {
                let mut v: i64 = 0;
                // SAFETY: one reference, one value.
                let s = unsafe { (f.get_int64)(h, vr.as_ptr(), 1, &mut v, 1) };
                #[allow(
                    clippy::cast_precision_loss,
                    reason = "report column, exact below 2^53"
                )]
                ("fmi3GetInt64", s, v as f64)
            }
            (Api::V3(f), DataType::Boolean) => {
                let mut v: fmi3Boolean = 0;
                // SAFETY: one reference, one value.
                let s = unsafe { (f.get_boolean)(h, vr.as_ptr(), 1, &mut v, 1) };
                ("fmi3GetBoolean", s, if v != 0 { 1.0 } else { 0.0 })
            }
            _ => return Ok(f64::NAN),
        };
        self.check(name, s)?;
        Ok(value)
    }

    /// Sets a parameter or start value (before initialization; allocates).
    pub fn set_value(&mut self, var: &ModelVariable, value: &Value) -> Result<(), ImportError> {
        let _watch = self.watch("fmi2Set*", "fmi3Set*");
        let vr = [var.vr];
        let h = self.handle;
        let mismatch = || ImportError::Value {
            component: self.name.clone(),
            name: var.name.clone(),
            reason: format!(
                "a {value:?} cannot be assigned to a variable of type {:?}",
                var.ty
            ),
        };
        let (name, s) = match (self.api, var.ty, value) {
            (_, DataType::Real, Value::Real(x)) => return self.set_real(&vr, &[*x]),
            (_, DataType::Real, Value::Integer(i)) => {
                #[allow(clippy::cast_precision_loss, reason = "integer literal for a Real")]
                let x = *i as f64;
                return self.set_real(&vr, &[x]);
            }
            (Api::V3(f), DataType::Float32, Value::Real(x)) => {
                #[allow(clippy::cast_possible_truncation, reason = "Float32 parameter")]
                let v = *x as f32;
                // SAFETY: one reference, one value.
                ("fmi3SetFloat32", unsafe {
                    (f.set_float32)(h, vr.as_ptr(), 1, &v, 1)
                })
            }
            (Api::V2(f), DataType::Integer | DataType::Enumeration, Value::Integer(i)) => {
                let v = fmi2Integer::try_from(*i).map_err(|_| mismatch())?;
                // SAFETY: one reference, one value.
                ("fmi2SetInteger", unsafe {
                    (f.set_integer)(h, vr.as_ptr(), 1, &v)
                })
            }
            (Api::V3(f), DataType::Integer, Value::Integer(i)) => {
                let v = i32::try_from(*i).map_err(|_| mismatch())?;
                // SAFETY: one reference, one value.
                ("fmi3SetInt32", unsafe {
                    (f.set_int32)(h, vr.as_ptr(), 1, &v, 1)
                })
            }
            (Api::V3(f), DataType::Int64 | DataType::Enumeration, Value::Integer(i)) => {
                // SAFETY: one reference, one value.
                ("fmi3SetInt64", unsafe {
                    (f.set_int64)(h, vr.as_ptr(), 1, i, 1)
                })
            }
            (Api::V2(f), DataType::Boolean, Value::Boolean(b)) => {
                let v = fmi2Boolean::from(*b);
                // SAFETY: one reference, one value.
                ("fmi2SetBoolean", unsafe {
                    (f.set_boolean)(h, vr.as_ptr(), 1, &v)
                })
            }
            (Api::V3(f), DataType::Boolean, Value::Boolean(b)) => {
                let v = fmi3Boolean::from(*b);
                // SAFETY: one reference, one value.
                ("fmi3SetBoolean", unsafe {
                    (f.set_boolean)(h, vr.as_ptr(), 1, &v, 1)
                })
            }
            (api, DataType::String, Value::String(text)) => {
                let c = CString::new(text.as_str()).map_err(|_| mismatch())?;
                let p = c.as_ptr();
                match api {
                    // SAFETY: one reference, one NUL-terminated string valid for the call.
                    Api::V2(f) => ("fmi2SetString", unsafe {
                        (f.set_string)(h, vr.as_ptr(), 1, &p)
                    }),
                    // SAFETY: as above.
                    Api::V3(f) => ("fmi3SetString", unsafe {
                        (f.set_string)(h, vr.as_ptr(), 1, &p, 1)
                    }),
                }
            }
            _ => return Err(mismatch()),
        };
        self.check(name, s)
    }

    /// Advances from `t` by `h`. `may_roll_back` tells the FMU a state may be restored to a
    /// point before `t` (FMI `noSetFMUStatePriorToCurrentPoint = false`).
    pub fn do_step(&mut self, t: f64, h: f64, may_roll_back: bool) -> Result<(), ImportError> {
        self.begin();
        self.time = t;
        let watch = self.watch("fmi2DoStep", "fmi3DoStep");
        match self.api {
            Api::V2(f) => {
                // SAFETY: valid instance handle, plain values.
                let s =
                    unsafe { (f.do_step)(self.handle, t, h, fmi2Boolean::from(!may_roll_back)) };
                self.check("fmi2DoStep", s)?;
            }
            Api::V3(f) => {
                let (mut event, mut terminate, mut early): (fmi3Boolean, fmi3Boolean, fmi3Boolean) =
                    (0, 0, 0);
                let mut last = t;
                // SAFETY: valid instance handle, all out-pointers point to locals.
                let s = unsafe {
                    (f.do_step)(
                        self.handle,
                        t,
                        h,
                        fmi3Boolean::from(!may_roll_back),
                        &mut event,
                        &mut terminate,
                        &mut early,
                        &mut last,
                    )
                };
                self.check("fmi3DoStep", s)?;
                let _ = event; // eventModeUsed = false: event handling is never asked for.
                if terminate != 0 || early != 0 {
                    let message = self.log.last_problem();
                    return Err(ImportError::FmuCall {
                        component: self.name.clone(),
                        function: "fmi3DoStep",
                        status: if terminate != 0 {
                            "terminateSimulation"
                        } else {
                            "earlyReturn"
                        },
                        time: last,
                        message,
                    });
                }
            }
        }
        drop(watch);
        self.time = t + h;
        Ok(())
    }

    /// Saves the FMU state into the instance's one state slot (reused between calls).
    pub fn save_state(&mut self) -> Result<(), ImportError> {
        let _watch = self.watch("fmi2GetFMUstate", "fmi3GetFMUState");
        let (name, s) = match self.api {
            Api::V2(f) => match f.get_state {
                // SAFETY: `self.state` is null or a state this FMU returned and not freed.
                Some(g) => ("fmi2GetFMUstate", unsafe {
                    g(self.handle, &mut self.state)
                }),
                None => return Err(self.no_capability("canGetAndSetFMUstate")),
            },
            Api::V3(f) => match f.get_state {
                // SAFETY: as above.
                Some(g) => ("fmi3GetFMUState", unsafe {
                    g(self.handle, &mut self.state)
                }),
                None => return Err(self.no_capability("canGetAndSetFMUState")),
            },
        };
        self.check(name, s)
    }

    /// Restores the state saved by [`FmuInstance::save_state`] and the time it was saved at.
    pub fn restore_state(&mut self, time: f64) -> Result<(), ImportError> {
        if self.state.is_null() {
            return Err(self.no_capability("a saved FMU state"));
        }
        let watch = self.watch("fmi2SetFMUstate", "fmi3SetFMUState");
        let (name, s) = match self.api {
            Api::V2(f) => match f.set_state {
                // SAFETY: `self.state` was returned by this FMU's GetFMUstate.
                Some(g) => ("fmi2SetFMUstate", unsafe { g(self.handle, self.state) }),
                None => return Err(self.no_capability("canGetAndSetFMUstate")),
            },
            Api::V3(f) => match f.set_state {
                // SAFETY: as above.
                Some(g) => ("fmi3SetFMUState", unsafe { g(self.handle, self.state) }),
                None => return Err(self.no_capability("canGetAndSetFMUState")),
            },
        };
        drop(watch);
        self.check(name, s)?;
        self.time = time;
        Ok(())
    }

    /// Directional derivative `sensitivity = ∂unknowns/∂knowns · seed` at the current point.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<(), ImportError> {
        assert_eq!(knowns.len(), seed.len(), "one seed per known");
        assert_eq!(
            unknowns.len(),
            sensitivity.len(),
            "one sensitivity per unknown"
        );
        let _watch = self.watch(
            "fmi2GetDirectionalDerivative",
            "fmi3GetDirectionalDerivative",
        );
        let (name, s) = match self.api {
            Api::V2(f) => match f.directional_derivative {
                // SAFETY: slice lengths as passed.
                Some(g) => ("fmi2GetDirectionalDerivative", unsafe {
                    g(
                        self.handle,
                        unknowns.as_ptr(),
                        unknowns.len(),
                        knowns.as_ptr(),
                        knowns.len(),
                        seed.as_ptr(),
                        sensitivity.as_mut_ptr(),
                    )
                }),
                None => return Err(self.no_capability("providesDirectionalDerivative")),
            },
            Api::V3(f) => match f.directional_derivative {
                // SAFETY: slice lengths as passed.
                Some(g) => ("fmi3GetDirectionalDerivative", unsafe {
                    g(
                        self.handle,
                        unknowns.as_ptr(),
                        unknowns.len(),
                        knowns.as_ptr(),
                        knowns.len(),
                        seed.as_ptr(),
                        seed.len(),
                        sensitivity.as_mut_ptr(),
                        sensitivity.len(),
                    )
                }),
                None => return Err(self.no_capability("providesDirectionalDerivatives")),
            },
        };
        self.check(name, s)
    }

    /// `Terminate` (only from Initialization or Step Mode; a no-op otherwise).
    pub fn terminate(&mut self) -> Result<(), ImportError> {
        if !matches!(self.phase, Phase::Initialization | Phase::Stepping) {
            return Ok(());
        }
        let _watch = self.watch("fmi2Terminate", "fmi3Terminate");
        let (name, s) = match self.api {
            // SAFETY: valid instance handle.
            Api::V2(f) => ("fmi2Terminate", unsafe { (f.terminate)(self.handle) }),
            // SAFETY: valid instance handle.
            Api::V3(f) => ("fmi3Terminate", unsafe { (f.terminate)(self.handle) }),
        };
        self.check(name, s)?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    fn no_capability(&self, what: &str) -> ImportError {
        ImportError::Capability {
            component: self.name.clone(),
            what: what.to_owned(),
        }
    }
}

impl Drop for FmuInstance {
    fn drop(&mut self) {
        if self.phase == Phase::Fatal {
            // FMI: after Fatal no function of the model may be called; keep the code mapped.
            return;
        }
        let _watch = self.watch("fmi2FreeInstance", "fmi3FreeInstance");
        match self.api {
            Api::V2(f) => {
                if !self.state.is_null()
                    && let Some(g) = f.free_state
                {
                    // SAFETY: the state was returned by this instance and not freed.
                    unsafe { g(self.handle, &mut self.state) };
                }
                // SAFETY: valid handle, freed exactly once.
                unsafe { (f.free_instance)(self.handle) };
            }
            Api::V3(f) => {
                if !self.state.is_null()
                    && let Some(g) = f.free_state
                {
                    // SAFETY: the state was returned by this instance and not freed.
                    unsafe { g(self.handle, &mut self.state) };
                }
                // SAFETY: valid handle, freed exactly once.
                unsafe { (f.free_instance)(self.handle) };
            }
        }
        // SAFETY: the instance is freed and no function pointer into the library is used again.
        unsafe { ManuallyDrop::drop(&mut self.lib) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uri_is_percent_encoded_with_trailing_slash() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/resources")),
            "file:///tmp/a%20b/resources/"
        );
    }
}
