//! Where a study's independent tasks run: a [`Scheduler`] maps a function over a batch of them.
//!
//! The studies hand the scheduler only tasks that do not depend on one another (the grid's
//! cases, the searches, the depths of one round), and take the results in the order of the
//! batch, so that any scheduler — [`Serial`], a thread pool, a cluster — gives the same study.

/// Runs a batch of independent tasks.
pub trait Scheduler: Sync {
    /// `f` of every item, in the order of `items`. The calls may run in any order and in
    /// parallel; a scheduler may be called again from inside `f` (a search's rounds inside
    /// the parallel searches).
    fn map<T: Sync, R: Send>(&self, items: &[T], f: &(dyn Fn(&T) -> R + Sync)) -> Vec<R>;
}

/// One task after the other on the calling thread.
#[derive(Clone, Copy, Debug, Default)]
pub struct Serial;

impl Scheduler for Serial {
    fn map<T: Sync, R: Send>(&self, items: &[T], f: &(dyn Fn(&T) -> R + Sync)) -> Vec<R> {
        items.iter().map(f).collect()
    }
}
