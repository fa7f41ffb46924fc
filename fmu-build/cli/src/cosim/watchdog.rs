//! The master's supervisor: the FMU call in progress, the per-call watchdog (`--step-timeout`),
//! Ctrl-C / SIGTERM while an FMU does not return, and the cleanup that must happen on every way
//! out.
//!
//! Every call into an FMU (dlopen included) is bracketed by [`Supervisor::begin_call`] and
//! [`Supervisor::end_call`] (through the importer's hooks, `super::hooks`), which record the
//! component, the function, the simulation time and when the call began (no allocation: a copy
//! into a mutex-guarded slot). The report writer and the list of
//! temporary folders the FMUs were unpacked into live here too.
//!
//! A watchdog thread looks at that slot every 50 ms. A call that has not returned within
//! `--step-timeout` seconds, or a run that has not come back to its loop within
//! [`SIGNAL_GRACE`] of a SIGINT / SIGTERM, cannot be cancelled (a hung C call cannot be
//! interrupted, and unwinding through it is undefined), so the watchdog ends the process
//! itself: it writes `summary.json` with the reason (the CSV holds every row finished so far),
//! removes the temporary folders and calls `_exit` — not `exit`, whose atexit handlers and
//! library destructors could block on a lock the hung FMU holds. The exit status is 1 for a
//! timeout and 128 + the signal number after a signal, as when the main thread ends the run.
//! Without `--step-timeout` and without a signal the master waits for the FMU.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use serde_json::{Map, Value};

use crate::interrupt::Interrupt;
use crate::report::ReportWriter;

/// How long the run may take after a signal to finish the row in hand before the watchdog
/// writes the results and exits on its own.
pub const SIGNAL_GRACE: Duration = Duration::from_secs(3);

/// How often the watchdog looks.
const POLL: Duration = Duration::from_millis(50);

/// The FMU call in progress.
#[derive(Clone, Copy, Debug)]
struct Call {
    slot: usize,
    function: &'static str,
    time: f64,
    since: Instant,
}

/// Shared between the master's thread, the FMU instances and the watchdog thread.
pub struct Supervisor {
    interrupt: Interrupt,
    step_timeout: Option<Duration>,
    call: Mutex<Option<Call>>,
    names: Mutex<Vec<String>>,
    temp_dirs: Mutex<Vec<PathBuf>>,
    report: Mutex<Option<ReportWriter>>,
    extra: Mutex<Map<String, Value>>,
    done: AtomicBool,
    /// The watchdog thread, woken by [`Supervisor::finish`] so that the end of a run does not
    /// wait out its poll interval.
    watcher: Mutex<Option<std::thread::Thread>>,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

impl Supervisor {
    /// A supervisor for one run; `step_timeout` is `--step-timeout`.
    pub fn new(interrupt: Interrupt, step_timeout: Option<Duration>) -> Arc<Supervisor> {
        Arc::new(Supervisor {
            interrupt,
            step_timeout,
            call: Mutex::new(None),
            names: Mutex::new(Vec::new()),
            temp_dirs: Mutex::new(Vec::new()),
            report: Mutex::new(None),
            extra: Mutex::new(Map::new()),
            done: AtomicBool::new(false),
            watcher: Mutex::new(None),
        })
    }

    /// The signal flag of the process.
    pub fn interrupt(&self) -> &Interrupt {
        &self.interrupt
    }

    /// Registers a component name; the slot names it in the calls it makes.
    pub fn register_component(&self, name: &str) -> usize {
        let mut names = lock(&self.names);
        names.push(name.to_owned());
        names.len() - 1
    }

    /// Registers a temporary folder to remove should the watchdog end the process.
    pub fn register_temp_dir(&self, dir: PathBuf) {
        lock(&self.temp_dirs).push(dir);
    }

    /// Records that component `slot` calls `function` at simulation time `time` (no
    /// allocation: a copy into the mutex-guarded slot).
    pub fn begin_call(&self, slot: usize, function: &'static str, time: f64) {
        *lock(&self.call) = Some(Call {
            slot,
            function,
            time,
            since: Instant::now(),
        });
    }

    /// Records that the call in progress has returned.
    pub fn end_call(&self) {
        *lock(&self.call) = None;
    }

    /// Hands the report writer over (it is written through [`Supervisor::report`]).
    pub fn set_report(&self, writer: ReportWriter) {
        *lock(&self.report) = Some(writer);
    }

    /// The report writer, if there is one yet.
    pub fn report(&self) -> MutexGuard<'_, Option<ReportWriter>> {
        lock(&self.report)
    }

    /// Facts of the run for `summary.json` should the watchdog have to write it.
    pub fn set_extra(&self, extra: Map<String, Value>) {
        *lock(&self.extra) = extra;
    }

    /// Ends the watchdog (the run finished on its own).
    pub fn finish(&self) {
        self.done.store(true, Ordering::SeqCst);
        if let Some(watcher) = lock(&self.watcher).as_ref() {
            watcher.unpark();
        }
    }

    /// Starts the watchdog thread.
    pub fn watch(self: &Arc<Self>) -> std::thread::JoinHandle<()> {
        let me = Arc::clone(self);
        let handle = std::thread::spawn(move || {
            let mut signal_at: Option<Instant> = None;
            while !me.done.load(Ordering::SeqCst) {
                // Woken early by `finish`; a spurious wake-up only looks once more.
                std::thread::park_timeout(POLL);
                if me.done.load(Ordering::SeqCst) {
                    break;
                }
                let call = *lock(&me.call);
                if let (Some(c), Some(limit)) = (call, me.step_timeout)
                    && c.since.elapsed() > limit
                {
                    let message = format!(
                        "component {}: {} did not return within {} s (--step-timeout) at t = {} s; \
                         a call into an FMU cannot be cancelled, so the master wrote its results \
                         and exits",
                        me.name(c.slot),
                        c.function,
                        limit.as_secs_f64(),
                        c.time
                    );
                    me.abandon(&message, "error", 1);
                }
                if let Some(reason) = me.interrupt.reason() {
                    let at = *signal_at.get_or_insert_with(Instant::now);
                    if at.elapsed() > SIGNAL_GRACE {
                        let message = match call {
                            Some(c) => format!(
                                "{reason} while component {} was in {} at t = {} s (it did not \
                                 return within {} s); the master wrote its results and exits",
                                me.name(c.slot),
                                c.function,
                                c.time,
                                SIGNAL_GRACE.as_secs()
                            ),
                            None => format!("{reason}; the master wrote its results and exits"),
                        };
                        me.abandon(&message, "stopped", me.interrupt.exit_code().into());
                    }
                }
            }
        });
        *lock(&self.watcher) = Some(handle.thread().clone());
        handle
    }

    fn name(&self, slot: usize) -> String {
        lock(&self.names)
            .get(slot)
            .cloned()
            .unwrap_or_else(|| "?".into())
    }

    /// Writes the summary with `message` under `key`, removes the temporary folders and ends the
    /// process with `code`, from the watchdog thread while the master's thread is stuck.
    fn abandon(&self, message: &str, key: &str, code: i32) -> ! {
        use std::io::Write;
        let mut extra = lock(&self.extra).clone();
        extra.insert(key.into(), message.into());
        if let Some(writer) = lock(&self.report).as_mut()
            && let Err(e) = writer.finish(extra)
        {
            eprintln!("slabtrack cosim: {e}");
        }
        for dir in lock(&self.temp_dirs).iter() {
            let _ = std::fs::remove_dir_all(dir);
        }
        eprintln!("slabtrack cosim: {message}");
        let _ = std::io::stdout().flush();
        let _ = std::io::stderr().flush();
        // SAFETY: `_exit` ends the process at once; it is safe to call from any thread in any
        // state (nothing of this process runs after it).
        unsafe { libc::_exit(code) }
    }
}
