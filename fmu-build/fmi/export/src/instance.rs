//! One FMU instance: the model, its variable table, the call-sequence state and the logger, with
//! every FMI operation in safe Rust (slices and values, no pointers).
//!
//! The checks that every FMU needs live here, driven by the variable table: unknown value
//! references, wrong types, who may set what when (fixed parameters only before
//! ExitInitializationMode, inputs until Terminate, outputs never), NaN/inf and min/max, step size
//! and communication point. A batch set is checked completely before anything is applied.

use crate::description::{self, FmiVersion};
use crate::ffi::Logger;
use crate::fsm::State;
use crate::model::Model;
use crate::status::{Failure, FmiResult, Outcome, Severity};
use crate::variables::{Causality, VarType, Variable, VariableTable};
use serde::{Deserialize, Serialize};
use std::ffi::CString;
use std::path::{Path, PathBuf};

const INSTANCE_MAGIC: u64 = 0x534c_4142_464d_4931; // "SLABFMI1"
const STATE_MAGIC: u64 = 0x534c_4142_5354_4131; // "SLABSTA1"
const SERIAL_HEADER: &[u8; 8] = b"SLABFMU\x01";

/// An FMU instance (what `fmi2Component` / `fmi3Instance` points to).
pub struct Instance<M: Model> {
    magic: u64,
    /// The FMI version it was instantiated through.
    pub version: FmiVersion,
    /// Call-sequence state.
    pub state: State,
    /// The importer's logger.
    pub logger: Logger,
    /// The variable table of this configuration.
    pub table: VariableTable,
    /// The model.
    pub model: M,
    /// Strings returned to the importer, valid until the next string getter.
    pub strings: Vec<CString>,
    experiment: (f64, Option<f64>),
}

/// A saved FMU state: the call-sequence state and the model's snapshot.
pub struct Snapshot<S> {
    magic: u64,
    /// Call-sequence state at the time of saving.
    pub state: State,
    /// The model's part.
    pub model: S,
    serialized: Option<Vec<u8>>,
}

impl<S> Snapshot<S> {
    /// Whether this is a live snapshot (not freed).
    pub fn is_valid(&self) -> bool {
        self.magic == STATE_MAGIC
    }

    /// Marks the snapshot as freed.
    pub fn invalidate(&mut self) {
        self.magic = 0;
    }
}

#[derive(Serialize, Deserialize)]
struct Serialized<S> {
    model_name: String,
    state: State,
    model: S,
}

/// The configuration found in a resources directory (the default if there is none).
pub fn read_config<M: Model>(resources: Option<&Path>) -> FmiResult<M::Config> {
    let Some(dir) = resources else {
        return Ok(M::default_config());
    };
    let path = dir.join("config.toml");
    match std::fs::read_to_string(&path) {
        Ok(text) => M::parse_config(&text)
            .map_err(|f| Failure::error(format!("{}: {}", path.display(), f.message))),
        Err(_) => Ok(M::default_config()),
    }
}

/// The directory of an FMI 2 `fmuResourceLocation` URI (`file:///a/b`, `file:/a/b`,
/// `file://localhost/a/b`, percent-encoded).
pub fn path_from_uri(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let rest = if let Some(r) = rest.strip_prefix("//") {
        if r.starts_with('/') {
            r
        } else {
            r.strip_prefix("localhost").filter(|r| r.starts_with('/'))?
        }
    } else {
        rest
    };
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = (bytes[i] == b'%' && i + 2 < bytes.len())
            .then(|| std::str::from_utf8(&bytes[i + 1..i + 3]).ok())
            .flatten()
            .and_then(|h| u8::from_str_radix(h, 16).ok());
        if let Some(b) = hex {
            out.push(b);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Some(PathBuf::from(String::from_utf8(out).ok()?))
}

/// The artifacts of `M` that packaging asks the shared library for (see [`crate::handle::artifact`]).
pub fn artifact<M: Model>(name: &str, config: Option<&str>) -> Option<Vec<u8>> {
    let config = match config {
        Some(text) => M::parse_config(text).ok()?,
        None => M::default_config(),
    };
    let extra = M::resource_files(&config);
    let text = match name {
        "list" => {
            let mut names = vec![
                "modelDescription-fmi2.xml".to_string(),
                "modelDescription-fmi3.xml".to_string(),
                "documentation/index.html".to_string(),
                "resources/config.toml".to_string(),
            ];
            if crate::terminals::terminals_and_icons(&M::variables(&config)).is_some() {
                names.push("terminalsAndIcons-fmi3.xml".to_string());
            }
            names.extend(extra.iter().map(|(n, _)| format!("resources/{n}")));
            names.join("\n")
        }
        "model_identifier" => M::info_for(&config).model_identifier.to_string(),
        "model_name" => M::info_for(&config).model_name.to_string(),
        "modelDescription-fmi2.xml" => {
            description::model_description::<M>(FmiVersion::Fmi2, &config)
        }
        "modelDescription-fmi3.xml" => {
            description::model_description::<M>(FmiVersion::Fmi3, &config)
        }
        "terminalsAndIcons-fmi3.xml" => {
            crate::terminals::terminals_and_icons(&M::variables(&config))?
        }
        "documentation/index.html" => description::documentation::<M>(&config),
        // Not packaged: docs/fmi.md's table (`slabtrack fmu docs`).
        "variables-table" => M::variables_markdown(&config),
        "resources/config.toml" => M::config_text(&config),
        other => {
            let file = other.strip_prefix("resources/")?;
            extra.into_iter().find(|(n, _)| n == file)?.1
        }
    };
    Some(text.into_bytes())
}

fn set_rule(v: &Variable, state: State, version: FmiVersion) -> FmiResult<()> {
    let ok = match v.causality {
        Causality::Parameter => matches!(state, State::Instantiated | State::InitializationMode),
        Causality::Input => matches!(
            state,
            State::Instantiated | State::InitializationMode | State::Step
        ),
        Causality::Output => {
            return Err(Failure::error(format!(
                "{} is an output and cannot be set",
                v.name
            )));
        }
        Causality::Independent => {
            return Err(Failure::error(format!(
                "{} is the independent variable and cannot be set",
                v.name
            )));
        }
        // The FMUs of this workspace declare none of these; a variable table that did would
        // have them refused rather than set.
        Causality::CalculatedParameter | Causality::Local | Causality::StructuralParameter => {
            return Err(Failure::error(format!(
                "{} is a {} variable and cannot be set",
                v.name,
                v.causality.as_str()
            )));
        }
    };
    if ok {
        Ok(())
    } else {
        Err(Failure::error(format!(
            "{} is a fixed parameter: it may be set only in Instantiated or InitializationMode (now {})",
            v.name,
            state.name(version)
        )))
    }
}

fn range_message(v: &Variable, value: String, unit: &str, min: String, max: String) -> Failure {
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    Failure::error(format!(
        "{} = {value}{unit}: must be in [{min}, {max}]",
        v.name
    ))
}

fn check_real(v: &Variable, value: f64) -> FmiResult<()> {
    let VarType::Real { unit, min, max, .. } = &v.ty else {
        unreachable!("checked by the caller")
    };
    if !value.is_finite() {
        return Err(Failure::error(format!(
            "{} = {value}: must be finite",
            v.name
        )));
    }
    let (lo, hi) = (
        min.unwrap_or(f64::NEG_INFINITY),
        max.unwrap_or(f64::INFINITY),
    );
    if value < lo || value > hi {
        return Err(range_message(
            v,
            value.to_string(),
            unit,
            lo.to_string(),
            hi.to_string(),
        ));
    }
    Ok(())
}

fn check_integer(v: &Variable, value: i64) -> FmiResult<()> {
    let (lo, hi) = match &v.ty {
        VarType::Integer { min, max, .. } => (
            i64::from(min.unwrap_or(i32::MIN)),
            i64::from(max.unwrap_or(i32::MAX)),
        ),
        VarType::Enumeration { items, .. } => (1, items.len() as i64),
        _ => unreachable!("checked by the caller"),
    };
    if value < lo || value > hi {
        return Err(range_message(
            v,
            value.to_string(),
            "",
            lo.to_string(),
            hi.to_string(),
        ));
    }
    Ok(())
}

/// Which table types a getter/setter of a given C type accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// `fmi2Real` / `fmi3Float64`.
    Real,
    /// FMI 2 `fmi2Integer`: Integer and Enumeration variables.
    Fmi2Integer,
    /// FMI 3 `Int32`: Integer variables.
    Int32,
    /// FMI 3 `Int64`: Enumeration variables.
    Int64,
    /// Boolean variables.
    Boolean,
    /// String variables.
    String,
}

impl Access {
    fn accepts(self, ty: &VarType) -> bool {
        matches!(
            (self, ty),
            (Access::Real, VarType::Real { .. })
                | (
                    Access::Fmi2Integer,
                    VarType::Integer { .. } | VarType::Enumeration { .. }
                )
                | (Access::Int32, VarType::Integer { .. })
                | (Access::Int64, VarType::Enumeration { .. })
                | (Access::Boolean, VarType::Boolean { .. })
                | (Access::String, VarType::String { .. })
        )
    }

    fn name(self, version: FmiVersion) -> &'static str {
        match (self, version) {
            (Access::Real, FmiVersion::Fmi2) => "Real",
            (Access::Real, FmiVersion::Fmi3) => "Float64",
            (Access::Fmi2Integer, _) => "Integer",
            (Access::Int32, _) => "Int32",
            (Access::Int64, _) => "Int64",
            (Access::Boolean, _) => "Boolean",
            (Access::String, _) => "String",
        }
    }
}

impl<M: Model> Instance<M> {
    /// Instantiates: reads the configuration, checks the token against the model description
    /// this binary generates for it, creates the model.
    pub fn new(
        version: FmiVersion,
        token: Option<&str>,
        resources: Option<&Path>,
    ) -> FmiResult<Instance<M>> {
        let config = read_config::<M>(resources)?;
        let table = M::variables(&config);
        let expected = description::token_of(version, &M::info_for(&config), &table);
        let what = match version {
            FmiVersion::Fmi2 => "guid",
            FmiVersion::Fmi3 => "instantiationToken",
        };
        match token {
            None => {
                return Err(Failure::error(format!(
                    "{what} is null, expected {expected}"
                )));
            }
            Some(t) if t != expected => {
                return Err(Failure::error(format!(
                    "{what} = {t} does not match this binary's {expected} for the configuration `{}` \
                     read from {} (the modelDescription.xml and the binary come from different builds)",
                    M::config_text(&config).trim(),
                    resources.map_or("nowhere (no resource location)".into(), |p| p
                        .join("config.toml")
                        .display()
                        .to_string())
                )));
            }
            Some(_) => {}
        }
        let model = M::new(config)?;
        Ok(Instance {
            magic: INSTANCE_MAGIC,
            version,
            state: State::Instantiated,
            logger: Logger::fmi3(None, std::ptr::null_mut(), "", false),
            table,
            model,
            strings: Vec::new(),
            experiment: (0.0, None),
        })
    }

    /// Whether this is a live instance.
    pub fn is_valid(&self) -> bool {
        self.magic == INSTANCE_MAGIC
    }

    /// Marks the instance as freed.
    pub fn invalidate(&mut self) {
        self.magic = 0;
    }

    fn lookup(&self, vr: u32, access: Access) -> FmiResult<&Variable> {
        let v = self
            .table
            .get(vr)
            .ok_or_else(|| Failure::error(format!("unknown value reference {vr}")))?;
        if !access.accepts(&v.ty) {
            return Err(Failure::error(format!(
                "{} (value reference {vr}) is a {} variable, not {}",
                v.name,
                v.ty.name(),
                access.name(self.version)
            )));
        }
        Ok(v)
    }

    fn lookup_all(&self, vrs: &[u32], access: Access) -> FmiResult<()> {
        vrs.iter()
            .try_for_each(|vr| self.lookup(*vr, access).map(|_| ()))
    }

    fn check_len(&self, vrs: usize, values: usize) -> FmiResult<()> {
        if vrs != values {
            return Err(Failure::error(format!(
                "nValues = {values}, expected {vrs} (one per value reference)"
            )));
        }
        Ok(())
    }

    fn before_get(&mut self) -> FmiResult {
        self.model.refresh()
    }

    /// Reads real variables.
    pub fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> FmiResult {
        self.check_len(vrs.len(), out.len())?;
        self.lookup_all(vrs, Access::Real)?;
        let outcome = self.before_get()?;
        self.model.evaluate_reals(vrs);
        for (vr, o) in vrs.iter().zip(out) {
            *o = self.model.get_real(*vr);
        }
        Ok(outcome)
    }

    /// Writes real variables (all checked first, then applied in order).
    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> FmiResult {
        self.check_len(vrs.len(), values.len())?;
        for (vr, x) in vrs.iter().zip(values) {
            let v = self.lookup(*vr, Access::Real)?;
            set_rule(v, self.state, self.version)?;
            check_real(v, *x)?;
            self.model.check_real(*vr, *x)?;
        }
        let mut outcome = Outcome::Ok;
        for (vr, x) in vrs.iter().zip(values) {
            outcome = outcome.and(self.model.set_real(*vr, *x)?);
        }
        Ok(outcome)
    }

    /// Reads integer or enumeration variables (`access` says which).
    pub fn get_integers(
        &mut self,
        access: Access,
        vrs: &[u32],
        mut put: impl FnMut(usize, i32),
    ) -> FmiResult {
        self.lookup_all(vrs, access)?;
        let outcome = self.before_get()?;
        for (i, vr) in vrs.iter().enumerate() {
            put(i, self.model.get_integer(*vr));
        }
        Ok(outcome)
    }

    /// Writes integer or enumeration variables.
    pub fn set_integers(&mut self, access: Access, vrs: &[u32], values: &[i64]) -> FmiResult {
        self.check_len(vrs.len(), values.len())?;
        for (vr, x) in vrs.iter().zip(values) {
            let v = self.lookup(*vr, access)?;
            set_rule(v, self.state, self.version)?;
            check_integer(v, *x)?;
        }
        let mut outcome = Outcome::Ok;
        for (vr, x) in vrs.iter().zip(values) {
            outcome = outcome.and(self.model.set_integer(*vr, *x as i32)?);
        }
        Ok(outcome)
    }

    /// Reads boolean variables.
    pub fn get_booleans(&mut self, vrs: &[u32], mut put: impl FnMut(usize, bool)) -> FmiResult {
        self.lookup_all(vrs, Access::Boolean)?;
        let outcome = self.before_get()?;
        for (i, vr) in vrs.iter().enumerate() {
            put(i, self.model.get_boolean(*vr)?);
        }
        Ok(outcome)
    }

    /// Writes boolean variables.
    pub fn set_booleans(&mut self, vrs: &[u32], values: &[bool]) -> FmiResult {
        self.check_len(vrs.len(), values.len())?;
        for vr in vrs {
            let v = self.lookup(*vr, Access::Boolean)?;
            set_rule(v, self.state, self.version)?;
        }
        let mut outcome = Outcome::Ok;
        for (vr, x) in vrs.iter().zip(values) {
            outcome = outcome.and(self.model.set_boolean(*vr, *x)?);
        }
        Ok(outcome)
    }

    /// Reads string variables into instance-owned buffers (valid until the next string getter).
    pub fn get_strings(&mut self, vrs: &[u32], out: &mut [*const std::ffi::c_char]) -> FmiResult {
        self.check_len(vrs.len(), out.len())?;
        self.lookup_all(vrs, Access::String)?;
        let outcome = self.before_get()?;
        self.strings.clear();
        for (vr, o) in vrs.iter().zip(out) {
            let s = self.model.get_string(*vr)?;
            *o = crate::ffi::keep_string(&mut self.strings, &s);
        }
        Ok(outcome)
    }

    /// Writes string variables.
    pub fn set_strings(&mut self, vrs: &[u32], values: &[String]) -> FmiResult {
        self.check_len(vrs.len(), values.len())?;
        for vr in vrs {
            let v = self.lookup(*vr, Access::String)?;
            set_rule(v, self.state, self.version)?;
        }
        let mut outcome = Outcome::Ok;
        for (vr, x) in vrs.iter().zip(values) {
            outcome = outcome.and(self.model.set_string(*vr, x)?);
        }
        Ok(outcome)
    }

    /// Rejects a typed getter/setter for a type the FMU has no variables of.
    pub fn no_variables_of_type(&self, vrs: &[u32], type_name: &str) -> FmiResult {
        match vrs.first() {
            None => Ok(Outcome::Ok),
            Some(vr) => Err(match self.table.get(*vr) {
                Some(v) => Failure::error(format!(
                    "{} (value reference {vr}) is a {} variable, not {type_name}",
                    v.name,
                    v.ty.name()
                )),
                None => Failure::error(format!(
                    "unknown value reference {vr} (this FMU has no {type_name} variables)"
                )),
            }),
        }
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> FmiResult {
        check_times(start, stop)?;
        self.experiment = (start, stop);
        Ok(Outcome::Ok)
    }

    /// Enters Initialization Mode (FMI 3 passes the experiment here, FMI 2 in SetupExperiment).
    pub fn enter_initialization(&mut self, experiment: Option<(f64, Option<f64>)>) -> FmiResult {
        if let Some((start, stop)) = experiment {
            check_times(start, stop)?;
            self.experiment = (start, stop);
        }
        let (start, stop) = self.experiment;
        let outcome = self.model.enter_initialization(start, stop)?;
        self.state = State::InitializationMode;
        self.logger.log(
            crate::types::OK,
            "logEvents",
            &format!("entered Initialization Mode at t = {start}"),
        );
        Ok(outcome)
    }

    /// Leaves Initialization Mode.
    pub fn exit_initialization(&mut self) -> FmiResult {
        let outcome = self.model.exit_initialization()?;
        self.state = State::Step;
        Ok(outcome)
    }

    /// One communication step from `t` by `h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> FmiResult {
        if !t.is_finite() {
            return Err(Failure::error(format!(
                "currentCommunicationPoint = {t}: must be finite"
            )));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(Failure::error(format!(
                "communicationStepSize = {h}: must be finite and > 0"
            )));
        }
        let now = self.model.time();
        if (t - now).abs() > 1e-9 * now.abs().max(h) {
            return Err(Failure::error(format!(
                "currentCommunicationPoint = {t}, expected {now}"
            )));
        }
        if h < M::min_step() || t + h <= t {
            return Err(Failure::error(format!(
                "communicationStepSize = {h}: must be at least {} s and advance the time",
                M::min_step()
            )));
        }
        // FMI 2 (fmi2SetupExperiment) and FMI 3 (fmi3EnterInitializationMode): with
        // stopTimeDefined, computing past stopTime is an Error. Round-off of the last step is
        // allowed, as for the communication point.
        if let Some(stop) = self.experiment.1
            && t + h > stop + 1e-9 * stop.abs().max(h)
        {
            return Err(Failure::error(format!(
                "the step from {t} by {h} s would end at {} s, past stopTime = {stop} s \
                 (stopTimeDefined)",
                t + h
            )));
        }
        match self.model.do_step(t, h) {
            Ok(o) => Ok(o),
            Err(f) => {
                if f.severity == Severity::Discard {
                    self.state = State::StepFailed;
                }
                Err(f)
            }
        }
    }

    /// Terminates.
    pub fn terminate(&mut self) -> FmiResult {
        let outcome = self.model.terminate()?;
        self.state = State::Terminated;
        Ok(outcome)
    }

    /// Back to Instantiated with start values.
    pub fn reset(&mut self) -> FmiResult {
        let outcome = self.model.reset()?;
        self.experiment = (0.0, None);
        self.state = State::Instantiated;
        Ok(outcome)
    }

    /// A snapshot for `GetFMUstate`.
    pub fn save(&self) -> FmiResult<Snapshot<M::State>> {
        Ok(Snapshot {
            magic: STATE_MAGIC,
            state: self.state,
            model: self.model.save()?,
            serialized: None,
        })
    }

    /// Restores a snapshot (`SetFMUstate`), call-sequence state included.
    pub fn restore(&mut self, snapshot: &Snapshot<M::State>) -> FmiResult {
        let outcome = self.model.restore(&snapshot.model)?;
        self.state = snapshot.state;
        Ok(outcome)
    }

    /// The serialized form of a snapshot (computed once and kept in it).
    pub fn serialized<'s>(&self, snapshot: &'s mut Snapshot<M::State>) -> FmiResult<&'s [u8]> {
        if snapshot.serialized.is_none() {
            let body = Serialized {
                model_name: M::info().model_name.to_string(),
                state: snapshot.state,
                model: &snapshot.model,
            };
            let json = serde_json::to_vec(&body)
                .map_err(|e| Failure::error(format!("cannot serialize the FMU state: {e}")))?;
            let mut bytes = SERIAL_HEADER.to_vec();
            bytes.extend_from_slice(&json);
            snapshot.serialized = Some(bytes);
        }
        Ok(snapshot.serialized.as_deref().expect("just computed"))
    }

    /// A snapshot from its serialized form.
    pub fn deserialize(&self, bytes: &[u8]) -> FmiResult<Snapshot<M::State>> {
        let body = bytes
            .strip_prefix(SERIAL_HEADER.as_slice())
            .ok_or_else(|| Failure::error("not a serialized state of this FMU (bad header)"))?;
        let s: Serialized<M::State> = serde_json::from_slice(body)
            .map_err(|e| Failure::error(format!("corrupt serialized FMU state: {e}")))?;
        if s.model_name != M::info().model_name {
            return Err(Failure::error(format!(
                "the serialized state belongs to {}, not {}",
                s.model_name,
                M::info().model_name
            )));
        }
        if s.state == State::Fatal {
            return Err(Failure::error(
                "the serialized state is of an unusable instance",
            ));
        }
        Ok(Snapshot {
            magic: STATE_MAGIC,
            state: s.state,
            model: s.model,
            serialized: None,
        })
    }

    /// Directional derivative: checks that unknowns are real outputs and knowns real inputs.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> FmiResult {
        for vr in unknowns {
            let v = self.lookup(*vr, Access::Real)?;
            if v.causality != Causality::Output {
                return Err(Failure::error(format!(
                    "unknown {} is not an output",
                    v.name
                )));
            }
        }
        for (vr, s) in knowns.iter().zip(seed) {
            let v = self.lookup(*vr, Access::Real)?;
            if v.causality != Causality::Input {
                return Err(Failure::error(format!("known {} is not an input", v.name)));
            }
            if !s.is_finite() {
                return Err(Failure::error(format!(
                    "seed for {} = {s}: must be finite",
                    v.name
                )));
            }
        }
        let outcome = self.before_get()?;
        Ok(outcome.and(
            self.model
                .directional_derivative(unknowns, knowns, seed, out)?,
        ))
    }
}

fn check_times(start: f64, stop: Option<f64>) -> FmiResult<()> {
    if !start.is_finite() {
        return Err(Failure::error(format!(
            "startTime = {start}: must be finite"
        )));
    }
    if let Some(stop) = stop.filter(|stop| stop.is_nan() || *stop < start) {
        return Err(Failure::error(format!(
            "stopTime = {stop}: must be ≥ startTime = {start}"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_become_paths() {
        assert_eq!(
            path_from_uri("file:///tmp/a%20b/resources/"),
            Some(PathBuf::from("/tmp/a b/resources/"))
        );
        assert_eq!(path_from_uri("file:/tmp/x"), Some(PathBuf::from("/tmp/x")));
        assert_eq!(
            path_from_uri("file://localhost/tmp/x"),
            Some(PathBuf::from("/tmp/x"))
        );
        assert_eq!(path_from_uri("http://example/x"), None);
        assert_eq!(
            path_from_uri("file:///bad%2"),
            Some(PathBuf::from("/bad%2"))
        );
    }
}
