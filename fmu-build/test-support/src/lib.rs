//! What the workspace's tests share (a dev-dependency only): the counting global allocator of
//! the no-allocation tests.
//!
//! A test binary installs it and reads the count around the code that must not allocate:
//!
//! ```ignore
//! use slabtrack_test_support::Counting;
//!
//! #[global_allocator]
//! static ALLOCATOR: Counting = Counting;
//!
//! let before = slabtrack_test_support::thread_allocations();
//! step();
//! assert_eq!(slabtrack_test_support::thread_allocations() - before, 0);
//! ```
//!
//! Allocations and reallocations are counted, frees are not. [`allocations`] counts those of
//! every thread of the process, [`thread_allocations`] those of the calling thread only (the
//! test harness's own threads allocate while a test runs).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A global allocator that forwards to [`System`] and counts allocations and reallocations.
pub struct Counting;

static COUNT: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static THREAD_COUNT: Cell<usize> = const { Cell::new(0) };
}

/// Allocations and reallocations by every thread since the process started (with [`Counting`]
/// installed as the global allocator).
pub fn allocations() -> usize {
    COUNT.load(Ordering::Relaxed)
}

/// Allocations and reallocations by the calling thread since it started.
pub fn thread_allocations() -> usize {
    THREAD_COUNT.with(Cell::get)
}

fn count() {
    COUNT.fetch_add(1, Ordering::Relaxed);
    // A const-initialised thread-local without destructor allocates nothing itself; during a
    // thread's teardown it may be gone, and that allocation goes uncounted.
    let _ = THREAD_COUNT.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: every call is forwarded to the system allocator with its arguments unchanged; the
// counters are an atomic and a const-initialised thread-local that allocate nothing.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[global_allocator]
    static ALLOCATOR: Counting = Counting;

    /// The counters see an allocation and a reallocation, and nothing when nothing allocates.
    #[test]
    fn allocations_are_counted() {
        let (all, this) = (allocations(), thread_allocations());
        let mut v: Vec<u64> = Vec::with_capacity(1);
        v.extend([1, 2, 3]);
        assert_eq!(
            thread_allocations() - this,
            2,
            "one allocation, one reallocation"
        );
        assert!(allocations() - all >= 2);
        let this = thread_allocations();
        let sum: u64 = v.iter().sum();
        assert_eq!(
            thread_allocations() - this,
            0,
            "summing allocates nothing ({sum})"
        );
    }
}
