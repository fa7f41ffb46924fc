//! The master's communication step allocates nothing: the bundled master runs the default
//! system (`examples/default.ssd`) under each algorithm, Jacobi and Gauss–Seidel also with the
//! inputs extrapolated linearly, and the force coupling
//! (`examples/force.ssd`, iterative with the interface Jacobian), with a counting global
//! allocator; the count may not move from the row after the first step to the last row. The
//! FMUs, loaded as shared libraries, allocate through their own allocator: their steps are
//! counted in their crates' `tests/no_allocation.rs`.
//!
//! The FMUs are packaged by `slabtrack fmu build` (the test's `slabtrack`) into a scratch
//! folder laid out as the repository is, so that the systems' relative sources resolve.

use slabtrack_test_support::Counting;
use std::path::{Path, PathBuf};
use std::process::Command;

use slabtrack_cosim::{
    Algorithm, Extrapolation, Master, RecordError, Recorder, Settings, SystemStructure,
};

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The allocation count at each row (the recorder itself allocates nothing).
struct Counts {
    at_row: Vec<usize>,
}

impl Recorder for Counts {
    fn record(&mut self, _row: &[f64]) -> Result<(), RecordError> {
        let n = slabtrack_test_support::allocations();
        if self.at_row.len() < self.at_row.capacity() {
            self.at_row.push(n);
        }
        Ok(())
    }
}

/// A scratch repository: `examples/` with the two systems, `target/fmu/` with the FMUs.
fn scratch() -> (tempfile::TempDir, PathBuf) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = tempfile::tempdir().expect("scratch folder");
    let examples = dir.path().join("examples");
    std::fs::create_dir_all(&examples).expect("examples/");
    for name in ["default.ssd", "force.ssd"] {
        std::fs::copy(repo.join("examples").join(name), examples.join(name)).expect("system");
    }
    let out = Command::new(env!("CARGO_BIN_EXE_slabtrack"))
        .args(["fmu", "build", "--out"])
        .arg(dir.path().join("target/fmu"))
        .output()
        .expect("slabtrack fmu build");
    assert!(
        out.status.success(),
        "slabtrack fmu build: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    (dir, examples)
}

/// Runs `system` for 0.05 s (100 steps of 5e-4 s) and returns the allocations from the row
/// after the first step to the last.
fn allocations_in_steps(
    system: &Path,
    algorithm: Algorithm,
    extrapolation: Extrapolation,
    jacobian: bool,
) -> usize {
    let system = SystemStructure::load(system).expect("system");
    let mut settings = Settings::new(0.0, 0.05, 5e-4, algorithm);
    settings.interface_jacobian = jacobian;
    settings.extrapolation = extrapolation;
    let mut master = Master::build(&system, settings).expect("master");
    let mut counts = Counts {
        at_row: Vec::with_capacity(200),
    };
    let info = master.run(&mut counts).expect("run");
    assert_eq!(info.steps, 100);
    assert_eq!(
        counts.at_row.len(),
        101,
        "a row at the start and after each step"
    );
    counts.at_row[100] - counts.at_row[1]
}

#[test]
fn communication_steps_do_not_allocate() {
    let (_dir, examples) = scratch();
    let default = examples.join("default.ssd");
    for (algorithm, extrapolation) in [
        (Algorithm::Jacobi, Extrapolation::None),
        (Algorithm::Jacobi, Extrapolation::Linear),
        (Algorithm::GaussSeidel, Extrapolation::None),
        (Algorithm::GaussSeidel, Extrapolation::Linear),
        (Algorithm::Iterative, Extrapolation::None),
    ] {
        assert_eq!(
            allocations_in_steps(&default, algorithm, extrapolation, false),
            0,
            "allocations in 99 steps of default.ssd under {}, extrapolation {}",
            algorithm.as_str(),
            extrapolation.as_str()
        );
    }
    assert_eq!(
        allocations_in_steps(
            &examples.join("force.ssd"),
            Algorithm::Iterative,
            Extrapolation::None,
            true
        ),
        0,
        "allocations in 99 steps of force.ssd (iterative, interface Jacobian)"
    );
}
