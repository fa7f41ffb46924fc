//! `slabtrack receptance` on `track.rails = 2`: its columns named by rail, the scenario checked
//! as a track's (the default vertical car not refused), and the calibration refused.

use std::process::Command;

/// The columns of the two-rail receptance, in order: each curve's magnitude and phase.
const CURVES: [&str; 7] = [
    "left_point_fastener",
    "left_point_midspan",
    "right_cross_fastener",
    "right_cross_midspan",
    "left_transfer_1bay",
    "left_transfer_4bay",
    "left_transfer_16bay",
];

/// The flat default track on two rails (the default `vehicle.model = vertical` left as it is)
/// writes one row per frequency with the curves of `CURVES`; the cross receptance at 10 Hz is
/// far below the loaded rail's point receptance (1.1 % of it on the flat track: the two rails'
/// slab and base twist and bounce almost alike there), so it is checked to lie between 0.1 %
/// and 10 % of it, a bound the one-rail curve under another name (equal to it) would break.
#[test]
fn two_rails_write_curves_named_by_rail() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_slabtrack"))
        .args([
            "receptance",
            "--set",
            "track.rails=2",
            "--flat",
            "--points",
            "3",
            "--fmax",
            "100",
            "--out",
        ])
        .arg(&out)
        .output()
        .expect("the command runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("receptance.csv")).expect("receptance.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let mut want = vec!["f_Hz".to_owned()];
    for c in CURVES {
        want.push(format!("{c}_mag_m_per_N"));
        want.push(format!("{c}_phase_deg"));
    }
    assert_eq!(header, want);
    let first: Vec<f64> = lines
        .next()
        .expect("a row")
        .split(',')
        .map(|v| v.parse().expect("a number"))
        .collect();
    assert_eq!(first.len(), want.len());
    let (point, cross) = (first[1], first[5]);
    let ratio = cross / point;
    assert!((1e-3..0.1).contains(&ratio), "cross / point = {ratio}");
    assert_eq!(text.lines().count(), 4, "a header and three rows");
    assert!(out.join("decay_rate.csv").exists());
}

/// The calibration fits the one-rail track's point receptance: on two rails it is refused
/// before any work, saying so, and the output folder is not created.
#[test]
fn the_calibration_is_refused_on_two_rails() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let measured = dir.path().join("m.csv");
    std::fs::write(&measured, "f_Hz,mag\n10,1e-8\n100,5e-9\n1000,1e-9\n").expect("write");
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_slabtrack"))
        .args(["receptance", "--set", "track.rails=2", "--measured"])
        .arg(&measured)
        .args(["--fit", "fastener.stiffness", "--out"])
        .arg(&out)
        .output()
        .expect("the command runs");
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("--fit on track.rails = 2: the calibration fits the one-rail track's"),
        "{e}"
    );
    assert!(!out.exists(), "no output folder");
}
