//! The [`Model`] trait: what an FMU implements, in safe Rust and physics terms.
//!
//! The boundary has already checked the call sequence, null pointers, value references, types,
//! causality (who may set what, when), finiteness and min/max before a model method runs; a model
//! only sees valid value references of the right type and finite values inside their bounds. A
//! model adds the checks only it can make (a position against its own extent) in
//! [`Model::check_real`], and bounds the communication step from below with [`Model::min_step`].

use crate::status::{Failure, FmiResult};
use crate::variables::VariableTable;
use serde::{Serialize, de::DeserializeOwned};

/// Static facts about an FMU, for the model description.
#[derive(Debug, Clone)]
pub struct ModelInfo {
    /// `modelName`, also the `.fmu` file stem.
    pub model_name: &'static str,
    /// `modelIdentifier`: the shared library's file stem.
    pub model_identifier: &'static str,
    /// `description`.
    pub description: &'static str,
    /// `version` of the model.
    pub version: &'static str,
    /// `DefaultExperiment` as (start, stop, step), if any.
    pub default_experiment: Option<(f64, f64, f64)>,
}

/// An FMU's model behind the boundary.
pub trait Model: Sized + Send + 'static {
    /// Structural configuration fixed when the FMU is packaged (e.g. the number of wheels); it
    /// decides the variable table, is written to `resources/config.toml` and read at instantiation.
    type Config: Clone + Send;
    /// Everything a rollback needs, saved by `fmi2GetFMUstate` / `fmi3GetFMUState`.
    type State: Clone + Send + Serialize + DeserializeOwned;

    /// Static facts for the model description.
    fn info() -> ModelInfo;

    /// The facts for a configuration: [`Model::info`] unless a configuration packages a
    /// variant of the model under its own name (one shared library, several FMUs).
    fn info_for(config: &Self::Config) -> ModelInfo {
        let _ = config;
        Self::info()
    }

    /// The configuration used when the FMU has no `resources/config.toml`.
    fn default_config() -> Self::Config;

    /// Parses the content of `resources/config.toml`.
    fn parse_config(text: &str) -> FmiResult<Self::Config>;

    /// The content of `resources/config.toml` for a configuration.
    fn config_text(config: &Self::Config) -> String;

    /// The variable table of a configuration (the one source of truth for the XML).
    fn variables(config: &Self::Config) -> VariableTable;

    /// The variables of a configuration's variant as rows of a Markdown table (docs/fmi.md),
    /// each group of like variables in one row ([`crate::description::markdown_table`]).
    fn variables_markdown(config: &Self::Config) -> String {
        let _ = config;
        String::new()
    }

    /// Extra files for `resources/` as (file name, content), e.g. the default scenario.
    fn resource_files(config: &Self::Config) -> Vec<(String, String)> {
        let _ = config;
        Vec::new()
    }

    /// An HTML fragment of conventions for `documentation/index.html`.
    fn documentation(config: &Self::Config) -> String {
        let _ = config;
        String::new()
    }

    /// A new instance with every variable at its start value (must be cheap: no assembly here).
    fn new(config: Self::Config) -> FmiResult<Self>;

    /// Back to start values (`fmi2Reset` / `fmi3Reset`).
    fn reset(&mut self) -> FmiResult;

    /// Enters Initialization Mode at `start_time`.
    fn enter_initialization(&mut self, start_time: f64, stop_time: Option<f64>) -> FmiResult;

    /// Leaves Initialization Mode: the state must now be consistent with parameters and inputs.
    fn exit_initialization(&mut self) -> FmiResult;

    /// Called before a batch of getters (lazy evaluation of outputs).
    fn refresh(&mut self) -> FmiResult;

    /// Called before a batch of real getters after [`Model::refresh`], with their value
    /// references: outputs that cost a computation of their own are evaluated here only when
    /// one of them is asked for. Nothing by default.
    fn evaluate_reals(&mut self, _vrs: &[u32]) {}

    /// Current value of a real variable.
    fn get_real(&self, vr: u32) -> f64;

    /// Sets a real variable.
    fn set_real(&mut self, vr: u32, value: f64) -> FmiResult;

    /// Checks a real value about to be set, beyond its declared min/max (e.g. a position
    /// against the model's current extent). Called for every value of a batch before any is
    /// applied, so an `Err` leaves the instance unchanged.
    fn check_real(&self, vr: u32, value: f64) -> FmiResult<()> {
        let _ = (vr, value);
        Ok(())
    }

    /// The shortest communication step the model takes, s (shorter ones are refused with
    /// Error before the model runs).
    fn min_step() -> f64 {
        0.0
    }

    /// Current value of an integer or enumeration variable.
    fn get_integer(&self, vr: u32) -> i32;

    /// Sets an integer or enumeration variable.
    fn set_integer(&mut self, vr: u32, value: i32) -> FmiResult;

    /// Current value of a boolean variable (the table has none unless the model overrides this).
    fn get_boolean(&self, vr: u32) -> FmiResult<bool> {
        Err(Failure::error(format!(
            "value reference {vr} is not a Boolean variable"
        )))
    }

    /// Sets a boolean variable.
    fn set_boolean(&mut self, vr: u32, value: bool) -> FmiResult {
        let _ = value;
        Err(Failure::error(format!(
            "value reference {vr} is not a Boolean variable"
        )))
    }

    /// Current value of a string variable.
    fn get_string(&self, vr: u32) -> FmiResult<String> {
        Err(Failure::error(format!(
            "value reference {vr} is not a String variable"
        )))
    }

    /// Sets a string variable.
    fn set_string(&mut self, vr: u32, value: &str) -> FmiResult {
        let _ = value;
        Err(Failure::error(format!(
            "value reference {vr} is not a String variable"
        )))
    }

    /// Current simulation time.
    fn time(&self) -> f64;

    /// Advances from `t` (already checked to be the current time) by `h > 0`.
    fn do_step(&mut self, t: f64, h: f64) -> FmiResult;

    /// Leaves the simulation (`fmi2Terminate` / `fmi3Terminate`).
    fn terminate(&mut self) -> FmiResult {
        Ok(Default::default())
    }

    /// A snapshot of everything a rollback needs.
    fn save(&self) -> FmiResult<Self::State>;

    /// Restores a snapshot taken by [`Model::save`] (possibly by another instance).
    fn restore(&mut self, state: &Self::State) -> FmiResult;

    /// `sensitivity = J · seed` with `J[i][j] = ∂unknowns[i] / ∂knowns[j]` at the current point
    /// (value references already checked: unknowns are outputs, knowns are inputs).
    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> FmiResult;
}
