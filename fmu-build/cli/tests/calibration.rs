//! `slabtrack receptance --measured … --fit …`: the calibration recovers known parameters from
//! a synthetic measurement made by the model itself, says when a parameter is not
//! identifiable, and refuses bad input before any work.

use std::path::Path;
use std::process::Command;

use slabtrack::Pattern;
use slabtrack::params::Scenario;
use slabtrack_cli::calibrate::{self, FitAt, Measured, Model};

/// A flat track of ten slabs (50 m: the model evaluations of the fit stay quick), its zone
/// and probe moved onto it; 8 elements per bay (the command's mesh for the Euler rail).
fn model() -> Model {
    let mut s = Scenario::default();
    s.track.slabs = 10;
    s.settlement.start = 10.0;
    s.run.probe_x = 20.0;
    s.validate().expect("a valid scenario");
    let mut settlement = s.settlement.clone();
    settlement.pattern = Pattern::Contact;
    settlement.depth = 0.0;
    settlement.troughs.clear();
    let mut numerics = s.numerics.clone();
    numerics.elements_per_bay = 8;
    Model {
        scenario: s,
        settlement,
        numerics,
        flat: true,
        at: FitAt::Fastener,
    }
}

/// Seeded standard normal numbers (SplitMix64 and Box–Muller): the noise of the synthetic
/// measurement, the same on every run.
fn normals(seed: u64, n: usize) -> Vec<f64> {
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let (u1, u2) = (next().max(1e-300), next());
            (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        })
        .collect()
}

/// 60 log-spaced frequencies, 20 Hz – 2 kHz.
fn band() -> Vec<f64> {
    (0..60)
        .map(|j| 20.0 * 100f64.powf(j as f64 / 59.0))
        .collect()
}

/// The model with pad stiffness 6e7 N/m and damping 7e4 N·s/m (the defaults 4e7 and 5.2e4,
/// where the fit starts) makes the "measured" point receptance above the fastener, its
/// magnitude times 1 + 0.02 n (n standard normal, seeded: 2 % noise), no phase; the fit over
/// 20 Hz – 2 kHz recovers both within 3 % (the criterion). The noise justifies it: the
/// fit's own standard uncertainties are about 0.7 % for 60 points, so 3 % is more than four of
/// them; each error is also checked against four times its reported uncertainty, and the rms
/// residual against the noise level (between 0.7 and 1.3 times 0.02). Measured: stiffness
/// −0.41 %, damping +0.62 %, uncertainties 0.70 % and 0.76 %, rms 0.0175 (32 evaluations).
#[test]
fn recovers_pad_stiffness_and_damping_from_noisy_data() {
    let m = model();
    let params = calibrate::parse_fit("fastener.stiffness,fastener.damping").expect("names");
    let truth = [6e7, 7e4];
    let f = band();
    let exact = m.receptance(&params, &truth, &f).expect("the model");
    let noise = normals(7, f.len());
    let measured = Measured {
        mag: exact
            .iter()
            .zip(&noise)
            .map(|(a, n)| a.norm() * (1.0 + 0.02 * n))
            .collect(),
        f: f.clone(),
        phase_deg: None,
    };
    let fit = calibrate::fit(&m, &params, &measured, (20.0, 2000.0)).expect("a fit");
    for (k, p) in params.iter().enumerate() {
        let err = fit.values[k] / truth[k] - 1.0;
        println!(
            "{}: {:.5e} (truth {:.1e}, {:+.2} %), ± {:.2} %",
            p.name,
            fit.values[k],
            truth[k],
            100.0 * err,
            100.0 * fit.sigma_rel[k]
        );
        assert!(err.abs() < 0.03, "{}: {err}", p.name);
        assert!(err.abs() < 4.0 * fit.sigma_rel[k], "{}: {err} vs σ", p.name);
        assert!(fit.identifiable[k]);
    }
    println!(
        "rms {:.4} (start {:.4}), {} evaluations",
        fit.rms, fit.rms_start, fit.evaluations
    );
    assert!(
        fit.rms > 0.7 * 0.02 && fit.rms < 1.3 * 0.02,
        "rms {}",
        fit.rms
    );
}

/// The fit with a phase column: the model with pad stiffness 6e7 N/m, pad damping 7e4 N·s/m
/// and subgrade stiffness 3.5e8 N/m² (the defaults 4e7, 5.2e4 and 2.85e8, where the fit
/// starts) makes the "measured" point receptance above the fastener times 1 + 0.02 (n₁ + i n₂),
/// n₁ and n₂ seeded standard normals: 2 % noise on the magnitude and 0.02 rad (1.1°) on the
/// phase. The fit of magnitude and phase over 20 Hz – 2 kHz recovers the three within 3 % (the
/// calibration's criterion), each error also within four of the fit's own standard uncertainties,
/// and the rms residual (log magnitude and phase in radians together) is the noise's level,
/// between 0.7 and 1.3 times 0.02. Measured: stiffness −0.75 %, damping +0.39 %, subgrade
/// −0.03 %, uncertainties 0.58, 0.64 and 0.36 %, rms 0.0182 (46 evaluations).
#[test]
fn recovers_three_parameters_from_noisy_magnitude_and_phase() {
    let m = model();
    let params = calibrate::parse_fit("fastener.stiffness,fastener.damping,subgrade.stiffness")
        .expect("names");
    let truth = [6e7, 7e4, 3.5e8];
    let f = band();
    let exact = m.receptance(&params, &truth, &f).expect("the model");
    let (n1, n2) = (normals(11, f.len()), normals(12, f.len()));
    let noisy: Vec<_> = exact
        .iter()
        .zip(n1.iter().zip(&n2))
        .map(|(a, (x, y))| a * slabtrack::fe::c64::new(1.0 + 0.02 * x, 0.02 * y))
        .collect();
    let measured = Measured {
        mag: noisy.iter().map(|a| a.norm()).collect(),
        phase_deg: Some(noisy.iter().map(|a| a.arg().to_degrees()).collect()),
        f: f.clone(),
    };
    let fit = calibrate::fit(&m, &params, &measured, (20.0, 2000.0)).expect("a fit");
    for (k, p) in params.iter().enumerate() {
        let err = fit.values[k] / truth[k] - 1.0;
        println!(
            "{}: {:.5e} (truth {:.2e}, {:+.2} %), ± {:.2} %",
            p.name,
            fit.values[k],
            truth[k],
            100.0 * err,
            100.0 * fit.sigma_rel[k]
        );
        assert!(err.abs() < 0.03, "{}: {err}", p.name);
        assert!(err.abs() < 4.0 * fit.sigma_rel[k], "{}: {err} vs σ", p.name);
        assert!(fit.identifiable[k]);
    }
    println!(
        "rms {:.4} (start {:.4}), {} evaluations, {}",
        fit.rms, fit.rms_start, fit.evaluations, fit.termination
    );
    assert!(
        fit.rms > 0.7 * 0.02 && fit.rms < 1.3 * 0.02,
        "rms {}",
        fit.rms
    );
}

/// A parameter the receptance does not depend on (the rail's section modulus, used only for
/// its stress) is reported as not identifiable (its Jacobian column zero: no uncertainty to
/// give), beside an identifiable one fitted from exact data to 1e-3 (the optimizer's
/// tolerance on the step), its uncertainty below 0.1 % (the residuals are round-off).
#[test]
fn says_when_a_parameter_is_not_identifiable() {
    let m = model();
    let params =
        calibrate::parse_fit("fastener.stiffness,rail.section_modulus_head").expect("names");
    let f = band();
    let start_modulus = m.scenario.get(params[1].index);
    let exact = m
        .receptance(&params, &[6e7, start_modulus], &f)
        .expect("the model");
    let measured = Measured {
        mag: exact.iter().map(|a| a.norm()).collect(),
        f,
        phase_deg: None,
    };
    let fit = calibrate::fit(&m, &params, &measured, (20.0, 2000.0)).expect("a fit");
    println!("{:?} {:?}", fit.values, fit.sigma_rel);
    assert!(!fit.identifiable[1]);
    assert!(
        fit.identifiable[0] && fit.sigma_rel[0] < 1e-3,
        "{:?}",
        fit.sigma_rel
    );
    assert!(
        (fit.values[0] / 6e7 - 1.0).abs() < 1e-3,
        "{}",
        fit.values[0]
    );
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p
}

/// Bad input is refused before any work, naming the field and what it takes: an unknown
/// parameter, a non-numeric column (by line and column), a band outside the data (with the
/// measured range); the output folder is not created.
#[test]
fn bad_input_is_refused_before_any_work() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let good = write(
        dir.path(),
        "good.csv",
        "f_Hz,mag\n10,1e-8\n100,5e-9\n1000,1e-9\n",
    );
    let bad = write(dir.path(), "bad.csv", "f_Hz,mag\n10,1e-8\n100,abc\n");
    let out = dir.path().join("out");
    let run = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_slabtrack"))
            .arg("receptance")
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("the command runs");
        assert!(!o.status.success());
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let g = good.to_str().expect("utf-8");
    let e = run(&["--measured", g, "--fit", "fastener.stifness"]);
    assert!(
        e.contains("--fit fastener.stifness: unknown parameter"),
        "{e}"
    );
    let e = run(&[
        "--measured",
        bad.to_str().expect("utf-8"),
        "--fit",
        "fastener.stiffness",
    ]);
    assert!(
        e.contains("line 3, column magnitude (m/N): 'abc' is not a number"),
        "{e}"
    );
    let e = run(&[
        "--measured",
        g,
        "--fit",
        "fastener.stiffness",
        "--band",
        "5,500",
    ]);
    assert!(
        e.contains("--band 5,500: must lie within the measured frequencies [10, 1000] Hz"),
        "{e}"
    );
    let e = run(&["--measured", g, "--fit", "slab.count"]);
    assert!(
        e.contains("--fit slab.count: not a real track parameter"),
        "{e}"
    );
    assert!(!out.exists(), "no output before the checks pass");
}
