//! What an instance tells the program that imports it: the messages the FMU logs, every call
//! into the FMU as it begins and ends (so that a watchdog can name a call that does not
//! return), and the folder the FMU was unpacked into (so that a process that must end at once
//! can still remove it).

use std::path::Path;
use std::sync::Arc;

use crate::FmiStatus;

/// The host side of one instance. Called from the thread that calls the FMU (messages also
/// from threads the FMU starts), so implementations must not block for long; `call_begins` and
/// `call_ends` run around every FMI call, so they must not allocate either.
pub trait InstanceHooks: Send + Sync {
    /// A message the FMU logged (the instance also keeps the last warning or error for its
    /// error reports). The default prints [`format_message`] to stderr.
    fn message(&self, component: &str, status: FmiStatus, category: &str, message: &str) {
        eprintln!("{}", format_message(component, status, category, message));
    }

    /// A call into the FMU begins: `function` (e.g. `fmi2DoStep`) at simulation time `time`.
    fn call_begins(&self, _function: &'static str, _time: f64) {}

    /// The call that began last has returned.
    fn call_ends(&self) {}

    /// The FMU is about to be unpacked into the new folder `dir` (the instance removes it when
    /// dropped; a host that may have to end the process at once removes it itself).
    fn unpacking_into(&self, _dir: &Path) {}
}

/// The one line a logged message is shown as: `[component] status: [category] message`.
pub fn format_message(component: &str, status: FmiStatus, category: &str, message: &str) -> String {
    format!(
        "[{component}] {}: [{category}] {}",
        status.as_str(),
        message.trim_end()
    )
}

/// The hooks of an instance nobody watches: messages to stderr, nothing else.
#[derive(Debug, Clone, Copy, Default)]
pub struct StderrHooks;

impl InstanceHooks for StderrHooks {}

/// Ends the call it was made for when dropped (`call_ends`).
pub(crate) struct CallGuard(Arc<dyn InstanceHooks>);

impl CallGuard {
    /// Reports the call to `hooks` and returns the guard that reports its end.
    pub(crate) fn begin(hooks: &Arc<dyn InstanceHooks>, function: &'static str, time: f64) -> Self {
        hooks.call_begins(function, time);
        CallGuard(Arc::clone(hooks))
    }
}

impl Drop for CallGuard {
    fn drop(&mut self) {
        self.0.call_ends();
    }
}
