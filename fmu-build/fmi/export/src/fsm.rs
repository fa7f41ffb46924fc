//! The call-sequence table: in which states each FMI function may be called.
//!
//! FMI 2 (co-simulation): Instantiated → (SetupExperiment) → InitializationMode → StepComplete
//! ⇄ StepFailed → Terminated; Reset → Instantiated. FMI 3 (co-simulation without event mode):
//! Instantiated → InitializationMode → StepMode → Terminated; Reset → Instantiated. A Fatal
//! return leaves the instance in `Fatal`, where only FreeInstance is allowed.

use crate::description::FmiVersion;
use crate::status::Failure;

/// The state of an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum State {
    /// After Instantiate or Reset.
    Instantiated,
    /// Between EnterInitializationMode and ExitInitializationMode.
    InitializationMode,
    /// FMI 2 StepComplete / FMI 3 StepMode: ready for the next step.
    Step,
    /// FMI 2 StepFailed: the last doStep returned Discard.
    StepFailed,
    /// After Terminate.
    Terminated,
    /// After a Fatal return or a panic: unusable.
    Fatal,
}

impl State {
    const fn bit(self) -> u8 {
        1 << self as u8
    }

    /// The state's name in the standard of `version`.
    pub fn name(self, version: FmiVersion) -> &'static str {
        match (self, version) {
            (State::Instantiated, _) => "Instantiated",
            (State::InitializationMode, _) => "InitializationMode",
            (State::Step, FmiVersion::Fmi2) => "StepComplete",
            (State::Step, FmiVersion::Fmi3) => "StepMode",
            (State::StepFailed, FmiVersion::Fmi2) => "StepFailed",
            (State::StepFailed, FmiVersion::Fmi3) => "StepDiscarded",
            (State::Terminated, _) => "Terminated",
            (State::Fatal, _) => "Fatal",
        }
    }
}

/// A set of states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct States(u8);

const I: u8 = State::Instantiated.bit();
const N: u8 = State::InitializationMode.bit();
const S: u8 = State::Step.bit();
const F: u8 = State::StepFailed.bit();
const T: u8 = State::Terminated.bit();
const X: u8 = State::Fatal.bit();

impl States {
    /// Every state but Fatal.
    pub const USABLE: States = States(I | N | S | F | T);
    /// Instantiated only.
    pub const INSTANTIATED: States = States(I);
    /// Initialization Mode only.
    pub const INITIALIZATION: States = States(N);
    /// Step Mode only.
    pub const STEP: States = States(S);
    /// No state: functions the FMU does not support.
    pub const NONE: States = States(0);
    /// Any state, Fatal included (FreeInstance).
    pub const ANY: States = States(I | N | S | F | T | X);
    /// Where variables may be read.
    pub const GET: States = States(N | S | F | T);
    /// Where variables may be written (per-variable rules apply on top).
    pub const SET: States = States(I | N | S);
    /// Where the simulation may be terminated.
    pub const TERMINATE: States = States(S | F);
    /// Where directional derivatives may be asked for.
    pub const DERIVATIVE: States = States(N | S | F | T);

    /// Whether `state` is in the set.
    pub fn contains(self, state: State) -> bool {
        self.0 & state.bit() != 0
    }

    /// Names of the states in the set.
    pub fn names(self, version: FmiVersion) -> String {
        let all = [
            State::Instantiated,
            State::InitializationMode,
            State::Step,
            State::StepFailed,
            State::Terminated,
            State::Fatal,
        ];
        let names: Vec<&str> = all
            .iter()
            .filter(|s| self.contains(**s))
            .map(|s| s.name(version))
            .collect();
        if names.is_empty() {
            "none (not supported by this FMU)".to_string()
        } else {
            names.join(", ")
        }
    }
}

/// Checks that a function may be called in `state` (the caller prefixes the function name).
pub fn check(allowed: States, state: State, version: FmiVersion) -> Result<(), Failure> {
    if allowed.contains(state) {
        Ok(())
    } else {
        Err(Failure::error(format!(
            "illegal call sequence, allowed in states {} (now {})",
            allowed.names(version),
            state.name(version)
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_allowed_states() {
        let e = check(States::STEP, State::Instantiated, FmiVersion::Fmi2).unwrap_err();
        assert_eq!(
            e.message,
            "illegal call sequence, allowed in states StepComplete (now Instantiated)"
        );
        assert!(check(States::STEP, State::Step, FmiVersion::Fmi3).is_ok());
    }
}
