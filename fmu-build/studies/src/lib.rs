//! The engineering studies on the slab track model, as a library: the indices of a passage and
//! their assessment ([`indices`]), a passage's summary from its rows ([`report`]), the
//! settlement scope map ([`scope`]) and the
//! allowable-settlement map ([`allowable`]) with the k-section search they share
//! ([`search`]), the cases' scenarios ([`case`]) and their axes ([`axes`]).
//!
//! A study is planned from a request (nothing runs), then driven as a plan the caller feeds
//! ([`allowable::Study`], [`scope::Study`]: the tasks of a batch, then their results, until
//! nothing is pending), so that any scheduler runs the same study: [`Scheduler::map`] of a
//! batch ([`schedule::Serial`], a thread pool: `allowable::grid` and `allowable::search`), a
//! cluster (the Python package). A single search may also be driven one batch at a time
//! ([`search::Section`]: the depths to run, then their answers). Writing
//! the results to files is the front end's job (`slabtrack scope`, `slabtrack allowable`).

pub mod allowable;
pub mod axes;
pub mod case;
pub mod indices;
pub mod report;
pub mod schedule;
pub mod scope;
pub mod search;

pub use schedule::{Scheduler, Serial};
