//! The scope classification, the grid brackets and the k-section search of the studies,
//! on synthetic monotone classifiers (no solver runs, so these are fast).

use slabtrack_studies::scope::{Boundary, Bracket, Scope, bracket};
use slabtrack_studies::search::{SearchStatus, Section, locate, rounds_needed, section_points};

/// A synthetic track: contact below `a`, gapped above `b`, partial in between.
fn synthetic(a: f64, b: f64) -> impl Fn(f64) -> Scope {
    move |h| {
        if h < a {
            Scope::Contact
        } else if h > b {
            Scope::Gapped
        } else {
            Scope::Partial
        }
    }
}

fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

#[test]
fn classification_follows_the_scope_definitions() {
    assert_eq!(Scope::classify(1.0, 1.0), Scope::Contact);
    assert_eq!(Scope::classify(0.99, 0.5), Scope::Partial);
    assert_eq!(Scope::classify(0.2, 0.0), Scope::Gapped);
    // A zone in contact everywhere cannot be gapped, whatever the touched share says.
    assert_eq!(Scope::classify(1.0, 0.0), Scope::Contact);
    assert!(Boundary::ContactPartial.beyond(Scope::Gapped));
    assert!(!Boundary::PartialGapped.beyond(Scope::Partial));
}

#[test]
fn both_boundaries_are_found_to_the_resolution() {
    let (a, b) = (0.239e-3, 1.98e-3);
    let scope = synthetic(a, b);
    let depths = log_grid(0.05e-3, 150e-3, 8);
    let scopes: Vec<Option<Scope>> = depths.iter().map(|&h| Some(scope(h))).collect();
    for (boundary, truth) in [(Boundary::ContactPartial, a), (Boundary::PartialGapped, b)] {
        let (br, monotone) = bracket(&depths, &scopes, boundary);
        assert!(monotone);
        let Bracket::Between { lo, hi } = br else {
            panic!("{boundary:?}: {br:?}")
        };
        assert!(lo < truth && truth <= hi, "{lo} {truth} {hi}");
        for k in [1, 2, 5] {
            let r = 0.02;
            let mut calls = 0;
            let found = locate(lo, hi, r, k, |pts| {
                calls += pts.len();
                assert_eq!(pts.len(), k);
                pts.iter()
                    .map(|&h| Some(boundary.beyond(scope(h))))
                    .collect()
            });
            assert_eq!(found.status, SearchStatus::Found);
            assert!(found.monotone);
            assert!(found.lo < truth && truth <= found.hi, "{found:?}");
            assert!(found.resolution() <= r, "{found:?}");
            assert!((found.depth() / truth - 1.0).abs() <= r, "{found:?}");
            assert_eq!(found.evaluations, calls);
            assert_eq!(found.rounds, rounds_needed(lo, hi, r, k), "k = {k}");
        }
    }
}

#[test]
fn bisection_is_at_the_geometric_mean() {
    assert_eq!(section_points(1e-4, 1e-2, 1), vec![(1e-4f64 * 1e-2).sqrt()]);
    let p = section_points(1.0, 8.0, 2);
    assert!(
        (p[0] - 2.0).abs() < 1e-12 && (p[1] - 4.0).abs() < 1e-12,
        "{p:?}"
    );
}

#[test]
fn boundaries_outside_the_grid_and_failed_runs() {
    let depths = [1e-3, 2e-3, 4e-3, 8e-3];
    let all = |s| vec![Some(s); 4];
    let (br, _) = bracket(&depths, &all(Scope::Gapped), Boundary::ContactPartial);
    assert_eq!(br, Bracket::BelowGrid { lowest: 1e-3 });
    let (br, _) = bracket(&depths, &all(Scope::Gapped), Boundary::PartialGapped);
    assert_eq!(br, Bracket::BelowGrid { lowest: 1e-3 });
    let (br, _) = bracket(&depths, &all(Scope::Contact), Boundary::PartialGapped);
    assert_eq!(br, Bracket::AboveGrid { highest: 8e-3 });
    let (br, _) = bracket(&depths, &[None; 4], Boundary::PartialGapped);
    assert_eq!(br, Bracket::Unknown);
    // A failed case is skipped: the bracket spans it.
    let s = [
        Some(Scope::Contact),
        None,
        Some(Scope::Partial),
        Some(Scope::Gapped),
    ];
    let (br, _) = bracket(&depths, &s, Boundary::ContactPartial);
    assert_eq!(br, Bracket::Between { lo: 1e-3, hi: 4e-3 });
    // Runs failing at a depth and at both retries beside it end the search with the last
    // bracket known.
    let found = locate(1e-3, 4e-3, 0.01, 1, |p| vec![None; p.len()]);
    assert_eq!(found.status, SearchStatus::Failed);
    assert_eq!((found.lo, found.hi, found.rounds), (1e-3, 4e-3, 1));
    assert_eq!((found.evaluations, found.retries), (3, 2));
}

#[test]
fn a_failed_search_case_is_retried_beside_it() {
    // The first midpoint of [1, 16] mm, 4 mm, fails (a contact iteration that cycles); the
    // retry a quarter of a section deeper, 4·4^0.25 mm (the section is a factor 4), answers.
    let truth = 5.5e-3;
    let mut seen = Vec::new();
    let found = locate(1e-3, 16e-3, 0.02, 1, |pts| {
        seen.extend_from_slice(pts);
        pts.iter()
            .map(|&h| ((h / 4e-3 - 1.0).abs() > 1e-9).then_some(h > truth))
            .collect()
    });
    assert_eq!(found.status, SearchStatus::Found);
    assert!(found.lo < truth && truth <= found.hi, "{found:?}");
    assert!(
        (seen[1] / (4e-3 * 4f64.powf(0.25)) - 1.0).abs() < 1e-12,
        "{seen:?}"
    );
    assert_eq!(found.retries, 1);
    assert_eq!(found.evaluations, found.rounds + 1);
}

#[test]
fn a_gapped_island_inside_the_partial_scope_is_flagged_not_taken() {
    // Impacts can make one deeper case partial again: the partial|gapped boundary is put above
    // the last partial case and the grid is flagged non-monotone.
    let depths = [1e-3, 2e-3, 4e-3, 8e-3, 16e-3];
    let s = [
        Some(Scope::Contact),
        Some(Scope::Partial),
        Some(Scope::Gapped),
        Some(Scope::Partial),
        Some(Scope::Gapped),
    ];
    let (br, monotone) = bracket(&depths, &s, Boundary::PartialGapped);
    assert_eq!(
        br,
        Bracket::Between {
            lo: 8e-3,
            hi: 16e-3
        }
    );
    assert!(!monotone);
    let (br, monotone) = bracket(&depths, &s, Boundary::ContactPartial);
    assert_eq!(br, Bracket::Between { lo: 1e-3, hi: 2e-3 });
    assert!(monotone);
}

/// The plan/feed form hands out a round's k points (those of `section_points`), then the
/// retries of a failed one only, and ends with the bracket at the resolution — each answer
/// given by hand here, as a scheduler that runs the batches elsewhere gives them.
#[test]
fn a_section_fed_by_hand() {
    let truth = 3e-3;
    let mut s = Section::new(1e-3, 16e-3, 0.05, 3);
    let first = s.pending().expect("a round").to_vec();
    assert_eq!(first, section_points(1e-3, 16e-3, 3));
    // The middle point fails: only it comes back, a quarter of a section deeper.
    s.feed(&[Some(first[0] > truth), None, Some(first[2] > truth)]);
    let retry = s.pending().expect("the retry").to_vec();
    assert_eq!(retry.len(), 1);
    assert!((retry[0] / (first[1] * 2f64.powf(0.25)) - 1.0).abs() < 1e-12);
    s.feed(&[Some(retry[0] > truth)]);
    while let Some(p) = s.pending() {
        let answers: Vec<Option<bool>> = p.iter().map(|&h| Some(h > truth)).collect();
        s.feed(&answers);
    }
    let found = s.located();
    assert_eq!(found.status, SearchStatus::Found);
    assert!(found.lo < truth && truth <= found.hi);
    assert!(found.hi / found.lo <= 1.05);
    assert_eq!(found.retries, 1);
    assert_eq!(found.evaluations, 3 * found.rounds + 1);
}
