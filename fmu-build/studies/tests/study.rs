//! The allowable map as a plan fed by hand ([`allowable::Study`]) on a synthetic verdict (no
//! solver runs): the grid, then every search's rounds together, then the failing ends cut short
//! run again whole; each entry located as [`search::locate`] locates its grid bracket alone.

use slabtrack::Pattern;
use slabtrack_studies::allowable::{self, Outcome, Request, Status, Study};
use slabtrack_studies::indices::{Values, Verdict};
use slabtrack_studies::search::{self, SearchStatus};

/// A depth fails beyond `truth(series)`; a failing case is cut short unless run whole.
fn outcome(depth: f64, truth: f64, whole: bool) -> Outcome {
    let pass = depth <= truth;
    Outcome {
        values: Values::default(),
        verdict: Verdict {
            pass,
            governing: None,
            utilisation: Vec::new(),
            missing: Vec::new(),
        },
        steps: 1,
        wall_s: 0.0,
        cut_short: !pass && !whole,
        zone_bore: false,
    }
}

#[test]
fn a_fed_plan_locates_every_entry_as_its_search_alone() {
    let request = Request {
        wavelength: "5,10,20".into(),
        pattern: "partial,contact".into(),
        depth: "0.5e-3..300e-3".into(),
        points: 12,
        resolution: 0.01,
        seeds: 1,
        percentile: 95.0,
        threads: Some(4),
        ..Default::default()
    };
    let plan = allowable::plan(&request).unwrap();
    let truths: Vec<f64> = (0..plan.series.len())
        .map(|i| 1.3e-3 * 1.9f64.powi(i as i32))
        .collect();
    let mut study = Study::new(&plan);
    let (mut batches, mut whole) = (0, 0);
    while let Some(tasks) = study.pending() {
        let tasks = tasks.to_vec();
        whole += tasks.iter().filter(|t| t.whole).count();
        // Any order of running gives the same results: the outcomes go back in the batch's.
        let outcomes = tasks
            .iter()
            .map(|t| Ok(outcome(t.depth, truths[t.series], t.whole)))
            .collect();
        study.feed(&plan, outcomes);
        batches += 1;
    }
    let map = study.map(&plan);
    assert!(batches > 2, "{batches}");
    assert_eq!(
        whole,
        plan.series.len(),
        "one failing end per entry, run again whole"
    );
    assert_eq!(map.sections, 1, "6 searches on 4 threads: bisection");
    for e in &map.entries {
        assert_eq!(e.status, Status::Found);
        let (lo, hi) = (e.grid_bracket.0.unwrap(), e.grid_bracket.1.unwrap());
        let truth = truths[e.series];
        let alone = search::locate(lo, hi, plan.resolution, map.sections, |d| {
            d.iter().map(|&h| Some(h > truth)).collect()
        });
        let located = e.located.unwrap();
        assert_eq!(located, alone);
        assert_eq!(located.status, SearchStatus::Found);
        assert!(located.lo <= truth && truth < located.hi);
        // The failing end was run whole.
        let end = map.case_at(e.series, located.hi).unwrap();
        assert!(!end.run.as_ref().unwrap().cut_short);
    }
    // The grid cases first, then each search's cases in the order of the entries.
    let grid = plan.series.len() * plan.depths.len();
    assert!(map.cases[..grid].iter().all(|c| c.grid));
    let order: Vec<usize> = map.cases[grid..].iter().map(|c| c.series).collect();
    assert!(order.windows(2).all(|w| w[0] <= w[1]), "{order:?}");
}

/// A contact-pattern grid case takes its partial-contact twin's outcome where the twin's zone
/// bore throughout and runs only where it did not; the map is the one of every case run.
#[test]
fn contact_cases_take_the_outcome_of_a_twin_whose_zone_bore() {
    let request = Request {
        wavelength: "5,10".into(),
        pattern: "partial,contact".into(),
        depth: "0.5e-3..300e-3".into(),
        points: 24,
        resolution: 0.01,
        seeds: 1,
        percentile: 95.0,
        threads: Some(2),
        ..Default::default()
    };
    let plan = allowable::plan(&request).unwrap();
    // The two patterns of a wavelength agree wherever the zone bears (below `bears`), and
    // differ above it.
    let (bears, truth) = (4e-3, [3e-3, 20e-3]);
    let limit = |series: usize, depth: f64| {
        let s = &plan.series[series];
        let l = usize::from(s.wavelength > 5.0);
        match s.pattern {
            Pattern::Contact if depth > bears => 0.7 * truth[l],
            _ => truth[l],
        }
    };
    let mut study = Study::new(&plan);
    let mut ran = Vec::new();
    while let Some(tasks) = study.pending() {
        let tasks = tasks.to_vec();
        let outcomes = tasks
            .iter()
            .map(|t| {
                ran.push((t.series, t.depth, t.grid));
                let mut o = outcome(t.depth, limit(t.series, t.depth), t.whole);
                o.zone_bore = plan.series[t.series].pattern == Pattern::Partial && t.depth <= bears;
                Ok(o)
            })
            .collect();
        study.feed(&plan, outcomes);
    }
    let map = study.map(&plan);
    let contact_grid_runs: Vec<f64> = ran
        .iter()
        .filter(|&&(s, _, grid)| grid && plan.series[s].pattern == Pattern::Contact)
        .map(|&(_, d, _)| d)
        .collect();
    assert!(!contact_grid_runs.is_empty());
    assert!(
        contact_grid_runs.iter().all(|&d| d > bears),
        "{contact_grid_runs:?}"
    );
    let grid = plan.series.len() * plan.depths.len();
    assert!(map.cases[..grid].iter().all(|c| c.grid));
    for (si, s) in plan.series.iter().enumerate() {
        // The grid cases of each series in the order of the depths, each taken from the twin
        // exactly where the twin bore.
        let cases: Vec<_> = map.cases[..grid]
            .iter()
            .filter(|c| c.series == si)
            .collect();
        let depths: Vec<f64> = cases.iter().map(|c| c.depth).collect();
        assert_eq!(depths, plan.depths);
        for c in cases {
            let shared = s.pattern == Pattern::Contact && c.depth <= bears;
            assert_eq!(c.from.is_some(), shared, "{si} {}", c.depth);
            if let Some(from) = c.from {
                assert_eq!(plan.series[from].pattern, Pattern::Partial);
                assert_eq!(plan.series[from].wavelength, s.wavelength);
            }
        }
    }
    // Every entry where its own verdicts put it.
    for e in &map.entries {
        let (lo, hi) = (e.grid_bracket.0.unwrap(), e.grid_bracket.1.unwrap());
        let alone = search::locate(lo, hi, plan.resolution, map.sections, |d| {
            d.iter().map(|&h| Some(h > limit(e.series, h))).collect()
        });
        assert_eq!(e.located.unwrap(), alone);
    }
}
