//! Hostile and careless input to `slabtrack solve`, `scope` and `cosim` that needs no FMU
//! importer: each case is refused before any work, with the field as the user wrote it and its
//! valid range, a status of 1 and no panic. (Cases that need loadable FMUs are in
//! tests/python/test_hostile_inputs.py.) Each test's first line says what broke before and why.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

fn slabtrack(args: &[&str], dir: &Path) -> (i32, String, Duration) {
    let start = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_slabtrack"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run slabtrack");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "{stderr}");
    let code = out
        .status
        .code()
        .unwrap_or_else(|| panic!("ended by a signal: {stderr}"));
    (code, stderr, start.elapsed())
}

fn repo() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `--set vehicle.speed=1e-3` aborted on a 236 GB preallocation (the run length became a
/// capacity), 1e-300 never returned and 0 exited 0 after 0 steps: a passage takes at most 1e7
/// steps, checked before any work, naming `vehicle.speed` and the speed that would do.
#[test]
fn a_speed_near_zero_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    for speed in ["0", "1e-3", "1e-300", "-1"] {
        let (code, err, took) = slabtrack(
            &[
                "solve",
                "--set",
                &format!("vehicle.speed={speed}"),
                "--out",
                "o",
            ],
            dir.path(),
        );
        assert_eq!(code, 1, "{speed}: {err}");
        assert!(err.contains("vehicle.speed = "), "{err}");
        if speed != "-1" {
            assert!(err.contains("at least 0.01408 m/s"), "{err}");
        }
        assert!(took < Duration::from_secs(5), "{speed}: {took:?}");
        assert!(
            !dir.path().join("o").exists(),
            "nothing written for {speed}"
        );
    }
    let (code, err, _) = slabtrack(&["solve", "--speed", "0.01", "--out", "o"], dir.path());
    assert_eq!(code, 1);
    assert!(err.contains("--speed 0.01 km/h: vehicle.speed = "), "{err}");
}

/// `numerics.rail_modes=10.5` and `numerics.warm_start=0.5` were accepted (rounded), and
/// `vehicle.cars=1.5` was reported against `vehicle.x0` (1.5 cars became 2, which did not fit).
#[test]
fn fractional_integers_are_refused_with_their_own_name() {
    let dir = tempfile::tempdir().unwrap();
    for (set, expected) in [
        (
            "numerics.rail_modes=10.5",
            "numerics.rail_modes = 10.5: must be a whole number in [0, 4000]",
        ),
        (
            "numerics.warm_start=0.5",
            "numerics.warm_start = 0.5: must be a whole number in [0, 1]",
        ),
        (
            "vehicle.cars=1.5",
            "vehicle.cars = 1.5: must be a whole number in [1, 8]",
        ),
    ] {
        let (code, err, _) = slabtrack(&["solve", "--set", set, "--out", "o"], dir.path());
        assert_eq!(code, 1);
        assert!(err.contains(expected), "{err}");
    }
}

/// Range errors named the registry's dotted name while scenario files used struct fields
/// (`[track] subgrade_stiffness` reported as `subgrade.stiffness`): files now use the dotted
/// names, an old key is pointed to its new name, a misspelt one to the nearest known name.
#[test]
fn scenario_files_are_named_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let file = |text: &str| {
        std::fs::write(dir.path().join("s.toml"), text).unwrap();
        slabtrack(&["solve", "s.toml", "--out", "o"], dir.path())
    };
    let (code, err, _) = file("[subgrade]\nstiffness = -1\n");
    assert_eq!(code, 1);
    assert!(
        err.contains("subgrade.stiffness = -1 N/m2: must be in"),
        "{err}"
    );
    let (code, err, _) = file("[track]\nsubgrade_stiffness = 2.85e8\n");
    assert_eq!(code, 1);
    assert!(
        err.contains(
            "unknown parameter `track.subgrade_stiffness` (did you mean `subgrade.stiffness`?)"
        ),
        "{err}"
    );
    let (code, err, _) = file("[vehicle.carbody]\nmas = 23900\n");
    assert_eq!(code, 1);
    assert!(err.contains("did you mean `vehicle.carbody.mass`"), "{err}");
    let (code, err, _) = file("[numerics]\nrail_modes = 10.5\n");
    assert_eq!(code, 1);
    assert!(
        err.contains("numerics.rail_modes = 10.5: must be a whole number"),
        "{err}"
    );
    // A folder or a FIFO given as the scenario is refused, not read for ever.
    std::fs::create_dir(dir.path().join("d.toml")).unwrap();
    let (code, err, _) = slabtrack(&["solve", "d.toml", "--out", "o"], dir.path());
    assert_eq!(code, 1);
    assert!(err.contains("not a regular file"), "{err}");
}

/// A misspelt `--set` name was answered with a pointer to a parameter table the README no
/// longer has, and no nearest name (a scenario file's unknown key had one).
#[test]
fn a_misspelt_set_name_gets_the_nearest_parameter() {
    let dir = tempfile::tempdir().unwrap();
    let (code, err, _) = slabtrack(
        &["solve", "--set", "subgrade.stifness=2e8", "--out", "o"],
        dir.path(),
    );
    assert_eq!(code, 1);
    assert!(
        err.contains(
            "--set subgrade.stifness=2e8: no parameter named 'subgrade.stifness' \
             (did you mean `subgrade.stiffness`?"
        ),
        "{err}"
    );
    assert!(
        err.contains("`slabtrack params`") && err.contains("docs/parameters.md"),
        "{err}"
    );
    assert!(!dir.path().join("o").exists(), "refused before any work");
    // A text parameter is found as well.
    let (code, err, _) = slabtrack(
        &["solve", "--set", "settlement.patern=gapped", "--out", "o"],
        dir.path(),
    );
    assert_eq!(code, 1);
    assert!(err.contains("did you mean `settlement.pattern`?"), "{err}");
}

/// An `--out` that is an existing file failed only after the whole run.
#[test]
fn an_out_that_is_a_file_is_refused_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("taken"), "x").unwrap();
    let (code, err, took) = slabtrack(&["solve", "--out", "taken"], dir.path());
    assert_eq!(code, 1);
    assert!(
        err.contains("--out taken: exists and is not a folder"),
        "{err}"
    );
    assert!(
        took < Duration::from_millis(500),
        "before the run: {took:?}"
    );
    let taken = dir.path().join("taken");
    let (code, err, took) = slabtrack(&["cosim", "--out", taken.to_str().unwrap()], &repo());
    assert_eq!(code, 1);
    assert!(err.contains("exists and is not a folder"), "{err}");
    assert!(
        took < Duration::from_millis(500),
        "before the FMUs are loaded: {took:?}"
    );
}

/// `scope --speed 0.01 --wavelength 5 --points 2` aborted on a preallocation: every series'
/// run length is checked before any case runs.
#[test]
fn scope_refuses_a_speed_near_zero_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let (code, err, took) = slabtrack(
        &[
            "scope",
            "--speed",
            "0.01",
            "--wavelength",
            "5",
            "--points",
            "2",
            "--out",
            "o",
        ],
        dir.path(),
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("--speed 0.01 km/h: vehicle.speed = "), "{err}");
    assert!(took < Duration::from_secs(5), "{took:?}");
}

/// `cosim --step 1e-12 --stop 0.01` aborted on a preallocation of the whole table and
/// `--step 1e-300` reached a panic inside the vehicle FMU: the run's length is checked first.
#[test]
fn cosim_refuses_a_run_of_unbounded_length() {
    let (code, err, _) = slabtrack(&["cosim", "--step", "1e-12", "--stop", "0.01"], &repo());
    assert_eq!(code, 1);
    assert!(
        err.contains("--step 1e-12 s: must be at least 1e-9 s, so that the run from 0 to 0.01 s takes at most 1e7 steps"),
        "{err}"
    );
    let (code, err, _) = slabtrack(&["cosim", "--step", "1e-300"], &repo());
    assert_eq!(code, 1);
    assert!(err.contains("--step 1e-300 s: must be at least"), "{err}");
    let (code, err, _) = slabtrack(&["cosim", "--stop", "1e300"], &repo());
    assert_eq!(code, 1);
    assert!(
        err.contains("--stop 1e300 s: must be at most 5000 s with a step of 0.0005 s"),
        "{err}"
    );
    let (code, err, _) = slabtrack(&["cosim", "--step-timeout", "0"], &repo());
    assert_eq!(code, 1);
    assert!(err.contains("--step-timeout 0"), "{err}");
}

/// A system file that is a folder or a FIFO is refused (a FIFO used to block the reader).
#[test]
fn a_system_file_must_be_a_regular_file() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("s.ssd");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        std::fs::create_dir(&fifo).unwrap();
    }
    let (code, err, took) = slabtrack(&["cosim", "s.ssd"], dir.path());
    assert_eq!(code, 1);
    assert!(err.contains("not a regular file"), "{err}");
    assert!(took < Duration::from_secs(5));
}
