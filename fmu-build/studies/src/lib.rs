//! The engineering studies on the slab track model, as a library: the indices of a passage and
//! their assessment ([`indices`]), the settlement scope map ([`scope`]) and the
//! allowable-settlement map ([`allowable`]) with the k-section search they share
//! ([`search`]), the cases' scenarios ([`case`]) and their axes ([`axes`]).
//!
//! A study is planned from a request (nothing runs), then run in stages on a [`Scheduler`] the
//! caller chooses ([`schedule::Serial`], a thread pool, a cluster); a search may also be driven
//! one batch at a time ([`search::Section`]: the depths to run, then their answers). Writing
//! the results to files is the front end's job (`slabtrack scope`, `slabtrack allowable`).

pub mod allowable;
pub mod axes;
pub mod case;
pub mod indices;
pub mod schedule;
pub mod scope;
pub mod search;

pub use schedule::{Scheduler, Serial};
