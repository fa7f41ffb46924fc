//! The structural peaks of passages compared: the mesh and step convergence checks of
//! `tests/structure.rs` and `tests/structure_two_rails.rs`.

use slabtrack::outputs::STRUCTURE_PEAKS;
use slabtrack::summary::StructurePeaks;

/// Asserts that every structural peak of `run` and its static value lie within `tol`
/// (relative) of `reference`'s; `what` names the run in the message.
pub fn assert_peaks_within(run: &StructurePeaks, reference: &StructurePeaks, tol: f64, what: &str) {
    let close = |a: f64, b: f64| (a - b).abs() <= tol * b.abs().max(1e-12);
    for (i, k) in STRUCTURE_PEAKS.iter().enumerate() {
        let (a, b) = (&run.0[i], &reference.0[i]);
        assert!(
            close(a.value, b.value),
            "{what}: {}: {a:?} vs {b:?}",
            k.value
        );
        assert!(
            close(a.static_value, b.static_value),
            "{what}: {}: {a:?} vs {b:?}",
            k.static_value
        );
    }
}
