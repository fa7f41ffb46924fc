//! The k-section search on ln H that locates a boundary between two depths, as a plan the
//! caller feeds ([`Section`]) or as one call with a callback ([`locate`]).
//!
//! A boundary is a depth where a yes/no predicate ("beyond the boundary") turns from no to yes
//! along H. Its bracket [lo, hi] (lo short of it, hi beyond) is cut into k + 1 equal parts in
//! ln H per round (k = 1: bisection at √(lo·hi)) until hi/lo ≤ 1 + r, r being the stated
//! relative resolution. A [`Section`] says which depths to run next ([`Section::pending`]) and
//! takes their answers ([`Section::feed`]), so that any scheduler — threads here, a cluster
//! elsewhere — runs the same search and gets the same depths. The module is free of any solver
//! so that it can be tested on synthetic classifiers.

/// The k interior points that cut [lo, hi] into k + 1 equal parts in ln H.
pub fn section_points(lo: f64, hi: f64, k: usize) -> Vec<f64> {
    assert!(
        k >= 1 && lo > 0.0 && hi > lo,
        "section_points: need k ≥ 1, 0 < lo < hi"
    );
    if k == 1 {
        return vec![(lo * hi).sqrt()];
    }
    let ratio = hi / lo;
    (1..=k)
        .map(|i| lo * ratio.powf(i as f64 / (k + 1) as f64))
        .collect()
}

/// Rounds of k-section that bring hi/lo down to at most 1 + `resolution` (each round divides
/// ln(hi/lo) by k + 1).
pub fn rounds_needed(lo: f64, hi: f64, resolution: f64, k: usize) -> usize {
    let target = resolution.ln_1p();
    let mut width = (hi / lo).ln();
    let mut n = 0;
    while width > target && n < 200 {
        width /= (k + 1) as f64;
        n += 1;
    }
    n
}

/// The cases the searches of `sections` need at most, `k` per round each ([`rounds_needed`]
/// from where each stands).
pub fn cases_needed<'a>(
    sections: impl Iterator<Item = &'a Section>,
    resolution: f64,
    k: usize,
) -> usize {
    sections
        .map(|s| {
            let l = s.located();
            rounds_needed(l.lo, l.hi, resolution, k) * k
        })
        .sum()
}

/// How a search ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SearchStatus {
    /// The bracket reached the resolution.
    Found,
    /// A run inside the bracket failed; the bracket is the last one known.
    Failed,
}

/// The outcome of [`locate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Located {
    /// Shallow end of the final bracket (short of the boundary), m.
    pub lo: f64,
    /// Deep end of the final bracket (beyond the boundary), m.
    pub hi: f64,
    /// Rounds run.
    pub rounds: usize,
    /// Cases run.
    pub evaluations: usize,
    /// Cases run again beside a failed one.
    pub retries: usize,
    /// Whether a round found a case short of the boundary deeper than one beyond it.
    pub monotone: bool,
    /// How the search ended.
    pub status: SearchStatus,
}

impl Located {
    /// The boundary estimate √(lo·hi), m.
    pub fn depth(&self) -> f64 {
        (self.lo * self.hi).sqrt()
    }

    /// The relative width hi/lo − 1 of the final bracket.
    pub fn resolution(&self) -> f64 {
        self.hi / self.lo - 1.0
    }
}

/// Where a failed case of a round is tried again, in sections of ln H.
pub const RETRY_SHIFTS: [f64; 2] = [0.25, -0.25];

/// Where a search stands.
#[derive(Clone, Debug, PartialEq)]
enum Stage {
    /// The round's k points are pending.
    Round,
    /// The failed points of the round (their indices) are pending at `RETRY_SHIFTS[shift]`.
    Retry { shift: usize, failed: Vec<usize> },
    /// The search has ended.
    Done,
}

/// The search of one boundary as a plan: [`Section::pending`] gives the depths to run next
/// (a round's k points, or the retries of its failed ones), [`Section::feed`] takes for each
/// whether it lies beyond the boundary (`None` where the run failed), until the bracket reaches
/// the resolution or a point and its retries all fail. The depths of a batch are independent:
/// a scheduler may run them in any order and in parallel.
///
/// A failed depth is retried at [`RETRY_SHIFTS`] (a quarter of a section deeper, then
/// shallower); the search fails only when all of them fail.
#[derive(Clone, Debug)]
pub struct Section {
    k: usize,
    resolution: f64,
    out: Located,
    /// The round's points and their answers so far.
    points: Vec<f64>,
    flags: Vec<Option<bool>>,
    /// The batch handed out.
    pending: Vec<f64>,
    stage: Stage,
}

impl Section {
    /// The search of the bracket [lo, hi] (lo short of the boundary, hi beyond) by rounds of
    /// k-section until hi/lo ≤ 1 + `resolution`.
    pub fn new(lo: f64, hi: f64, resolution: f64, k: usize) -> Self {
        assert!(resolution > 0.0, "locate: resolution must be positive");
        let mut s = Section {
            k,
            resolution,
            out: Located {
                lo,
                hi,
                rounds: 0,
                evaluations: 0,
                retries: 0,
                monotone: true,
                status: SearchStatus::Found,
            },
            points: Vec::new(),
            flags: Vec::new(),
            pending: Vec::new(),
            stage: Stage::Done,
        };
        s.next_round();
        s
    }

    fn next_round(&mut self) {
        if self.out.hi / self.out.lo > 1.0 + self.resolution {
            self.points = section_points(self.out.lo, self.out.hi, self.k);
            self.pending = self.points.clone();
            self.stage = Stage::Round;
        } else {
            self.pending.clear();
            self.stage = Stage::Done;
        }
    }

    /// The depths to run next, m; `None` once the search has ended.
    pub fn pending(&self) -> Option<&[f64]> {
        (self.stage != Stage::Done).then_some(&self.pending[..])
    }

    /// Takes the answers for the depths of [`Section::pending`], in their order: whether each
    /// lies beyond the boundary, `None` where its run failed.
    pub fn feed(&mut self, answers: &[Option<bool>]) {
        assert_eq!(
            answers.len(),
            self.pending.len(),
            "locate: one answer per depth"
        );
        let next_shift = match std::mem::replace(&mut self.stage, Stage::Done) {
            Stage::Done => panic!("Section::feed: the search has ended"),
            Stage::Round => {
                self.flags = answers.to_vec();
                self.out.rounds += 1;
                self.out.evaluations += answers.len();
                0
            }
            Stage::Retry { shift, failed } => {
                self.out.evaluations += answers.len();
                self.out.retries += answers.len();
                for ((&i, &p), &f) in failed.iter().zip(&self.pending).zip(answers) {
                    if f.is_some() {
                        self.points[i] = p;
                        self.flags[i] = f;
                    }
                }
                shift + 1
            }
        };
        // A failed run says nothing about its side: retry it a quarter of a section deeper,
        // then a quarter shallower (the order of the points is kept).
        let failed: Vec<usize> = (0..self.k).filter(|&i| self.flags[i].is_none()).collect();
        if !failed.is_empty() && next_shift < RETRY_SHIFTS.len() {
            let step = (self.out.hi / self.out.lo).powf(1.0 / (self.k + 1) as f64);
            let shift = RETRY_SHIFTS[next_shift];
            self.pending = failed
                .iter()
                .map(|&i| self.points[i] * step.powf(shift))
                .collect();
            self.stage = Stage::Retry {
                shift: next_shift,
                failed,
            };
            return;
        }
        if !failed.is_empty() {
            self.out.status = SearchStatus::Failed;
            self.pending.clear();
            return;
        }
        let flags: Vec<bool> = self.flags.iter().map(|f| f.unwrap_or(false)).collect();
        if flags.windows(2).any(|w| w[0] && !w[1]) {
            self.out.monotone = false;
        }
        let points = &self.points;
        match flags.iter().position(|&f| f) {
            Some(0) => self.out.hi = points[0],
            Some(i) => {
                self.out.lo = points[i - 1];
                self.out.hi = points[i];
            }
            None => self.out.lo = points[self.k - 1],
        }
        self.next_round();
    }

    /// The search so far: its bracket and counts; final once [`Section::pending`] is `None`.
    pub fn located(&self) -> Located {
        self.out
    }
}

/// Narrows the bracket [lo, hi] of a boundary (lo short of it, hi beyond) by rounds of
/// k-section until hi/lo ≤ 1 + `resolution` ([`Section`] run to its end). `beyond` is given the
/// depths of a batch (so that it may run them in parallel) and returns for each whether it lies
/// beyond the boundary, `None` where the run failed.
pub fn locate(
    lo: f64,
    hi: f64,
    resolution: f64,
    k: usize,
    mut beyond: impl FnMut(&[f64]) -> Vec<Option<bool>>,
) -> Located {
    let mut search = Section::new(lo, hi, resolution, k);
    while let Some(points) = search.pending() {
        let points = points.to_vec();
        let answers = beyond(&points);
        search.feed(&answers);
    }
    search.located()
}
