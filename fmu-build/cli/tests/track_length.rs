//! The track holds the passage: a long trough on the default 24 slabs was refused, naming
//! `run.run_out` though the user had changed `settlement.wavelength`. Where neither
//! `slab.count` nor `settlement.start` is given the track now grows to hold it, and where one
//! is, the refusal names the parameters and the fix.
//!
//! Validation only (no passage runs), through the command line's own scenario building
//! (`slabtrack solve --pattern P --wavelength L --depth H --speed V --set …`).

use slabtrack::{Pattern, Scenario};
use slabtrack_studies::case::{Flags, scenario};

/// splitmix64: a seeded stream of uniform numbers in [0, 1), so that the scenarios are the
/// same on every run.
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// One random scenario inside the declared ranges: a trough of 0.5–60 m (kept centred at 60 m,
/// as `--wavelength` does), 0–300 mm deep, 100–350 km/h, any pattern, 1–4 cars with the
/// leading wheel where the trailing one starts on the track (as `Scenario::with_cars` puts it).
struct Case {
    pattern: Pattern,
    wavelength: f64,
    depth: f64,
    speed_kmh: f64,
    sets: Vec<String>,
}

fn cases(n: usize) -> Vec<Case> {
    let mut r = Stream(24);
    (0..n)
        .map(|_| {
            let pattern =
                [Pattern::Contact, Pattern::Gapped, Pattern::Partial][(r.next() * 3.0) as usize];
            let wavelength = r.uniform(0.5, 60.0);
            let depth = r.uniform(0.0, 0.3);
            let speed_kmh = r.uniform(100.0, 350.0);
            let cars = 1 + (r.next() * 4.0) as usize;
            let x0 = Scenario::with_cars(cars).vehicle.x0;
            Case {
                pattern,
                wavelength,
                depth,
                speed_kmh,
                sets: vec![format!("vehicle.cars={cars}"), format!("vehicle.x0={x0}")],
            }
        })
        .collect()
}

/// How the wavelength is given: `--wavelength L` (the trough kept centred at 60 m) or
/// `--set settlement.wavelength=L` (the trough starting at the default 57.5 m).
#[derive(Clone, Copy, PartialEq)]
enum Given {
    Flag,
    Set,
}

fn build(case: &Case, given: Given, extra: &[&str]) -> Result<Scenario, String> {
    let mut set = case.sets.clone();
    if given == Given::Set {
        set.push(format!("settlement.wavelength={}", case.wavelength));
    }
    set.extend(extra.iter().map(|s| s.to_string()));
    let flags = Flags {
        wavelength: (given == Given::Flag).then_some(case.wavelength),
        depth: Some(case.depth),
        speed_kmh: Some(case.speed_kmh),
        set: &set,
        ..Default::default()
    };
    scenario(None, Some(case.pattern), &flags)
}

/// 200 seeded scenarios, their wavelength given either way: on the 24 slabs the user used to
/// get (`--set slab.count=24` keeps them) many are refused, every one for a track too short for
/// the passage and with the slab count that would hold it; left to size itself, the track
/// holds every one, with the fewest slabs that do, and keeps its 24 slabs wherever they did.
/// Measured, (refused, cases) by 1–4 cars: `--wavelength` 141 refused, [(0, 50), (39, 48),
/// (44, 44), (58, 58)] (one car passes a trough centred at 60 m on 24 slabs); `--set
/// settlement.wavelength` 166 refused, [(22, 50), (42, 48), (44, 44), (58, 58)].
#[test]
fn random_scenarios_fit_the_track() {
    let cases = cases(200);
    for (given, expected) in [(Given::Flag, 141), (Given::Set, 166)] {
        let mut refused = 0;
        let mut by_cars = [(0, 0); 4]; // (refused, cases) per car count
        for case in &cases {
            let fixed = build(case, given, &["slab.count=24"]);
            let sized = build(case, given, &[]).unwrap_or_else(|e| panic!("refused: {e}"));
            let cars = sized.vehicle.cars;
            by_cars[cars - 1].1 += 1;
            match fixed {
                Ok(s) => {
                    assert_eq!(sized, s, "a track that holds the passage is left as it is");
                }
                Err(e) => {
                    refused += 1;
                    by_cars[cars - 1].0 += 1;
                    assert!(
                        e.starts_with(
                            "slab.count = 24: must be a whole number in [3, 200] and long \
                             enough for the passage"
                        ),
                        "{e}"
                    );
                    let n = sized.track.slabs;
                    assert!(n > 24, "{e}");
                    assert!(e.contains(&format!("give slab.count = {n} or more")), "{e}");
                    assert!(
                        e.contains(
                            "a smaller settlement.start, settlement.wavelength or run.run_out"
                        ),
                        "{e}"
                    );
                    let mut shorter = sized.clone();
                    shorter.track.slabs = n - 1;
                    assert!(shorter.validate_passage().is_err(), "the fewest slabs: {n}");
                }
            }
        }
        println!(
            "200 scenarios, wavelength by {}: {refused} refused on 24 slabs, none once the \
             track sizes itself; (refused, cases) by 1-4 cars: {by_cars:?}",
            if given == Given::Flag {
                "--wavelength"
            } else {
                "--set"
            }
        );
        assert_eq!(refused, expected);
    }
}

/// The default case keeps its track, and the case — a 60 m trough at the default start
/// 57.5 m — grows it to 30 slabs; given a slab count, it is refused with the fix.
#[test]
fn a_long_trough_grows_the_track_unless_the_track_is_given() {
    let default = scenario(None, None, &Flags::default()).unwrap();
    assert_eq!(default, Scenario::default());
    let set = ["settlement.wavelength=60".to_string()];
    let flags = Flags {
        set: &set,
        ..Default::default()
    };
    let s = scenario(None, None, &flags).unwrap();
    assert_eq!(s.track.slabs, 30);
    for given in ["slab.count=24", "settlement.start=57.5"] {
        let set = ["settlement.wavelength=60".to_string(), given.to_string()];
        let flags = Flags {
            set: &set,
            ..Default::default()
        };
        let e = scenario(None, None, &flags).unwrap_err();
        assert!(
            e.contains(
                "the leading wheel would reach 147.375 m, past the end of the 120.768 m track"
            ),
            "{e}"
        );
        assert!(
            e.contains("(settlement.start = 57.5 m, settlement.wavelength = 60 m)"),
            "{e}"
        );
        assert!(e.contains("give slab.count = 30 or more"), "{e}");
    }
}

/// A scenario file is read the same way: silent on `slab.count` and `settlement.start`, its
/// 80 m trough (which would end at 137.5 m, past the 24 slabs) is held by a grown track, and
/// stays refused, with the fix, where the file gives the slab count.
#[test]
fn a_scenario_file_leaves_the_track_length_to_the_passage() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("long.toml");
    std::fs::write(&path, "[settlement]\nwavelength = 80\n").unwrap();
    let s = scenario(Some(&path), None, &Flags::default()).unwrap();
    assert!(s.track.length() >= s.track_length_needed() && s.track.slabs > 24);
    std::fs::write(&path, "[settlement]\nwavelength = 80\n[slab]\ncount = 24\n").unwrap();
    let e = scenario(Some(&path), None, &Flags::default()).unwrap_err();
    assert!(
        e.contains("with the trough ending inside the 120.768 m track of 24 slabs (it ends at 137.500 m): give slab.count = 28 or more"),
        "{e}"
    );
}
