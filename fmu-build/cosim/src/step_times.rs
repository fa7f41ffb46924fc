//! The wall time of each step of a run and its distribution (median, 99th percentile, maximum):
//! what a real-time (hardware-in-the-loop) user compares with the step to see the margin.
//!
//! The times go to a buffer sized before the run, so that keeping them allocates nothing in
//! the stepping loop; a run longer than the buffer keeps its first [`StepTimes::CAPACITY`]
//! steps' times (the distribution says how many it is over).

/// The wall time of each step, s, in a buffer sized before the run.
#[derive(Debug, Clone, Default)]
pub struct StepTimes {
    times: Vec<f64>,
}

/// Median, 99th percentile and maximum of the steps' wall times, s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepDistribution {
    /// Steps the distribution is over.
    pub steps: usize,
    /// Median wall time of a step, s.
    pub median: f64,
    /// 99th percentile (nearest rank), s.
    pub p99: f64,
    /// Longest step, s.
    pub max: f64,
}

impl StepTimes {
    /// The most steps kept (8 MB of times).
    pub const CAPACITY: usize = 1 << 20;

    /// A buffer for a run of `steps` steps (at most [`StepTimes::CAPACITY`]).
    pub fn for_steps(steps: usize) -> StepTimes {
        StepTimes {
            times: Vec::with_capacity(steps.min(Self::CAPACITY)),
        }
    }

    /// Keeps one step's wall time, s (allocation-free: beyond the buffer it is not kept).
    pub fn push(&mut self, seconds: f64) {
        if self.times.len() < self.times.capacity() {
            self.times.push(seconds);
        }
    }

    /// Number of steps kept.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// Whether no step was kept.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The distribution of the kept times (`None` without any); sorts a copy, after the run.
    pub fn distribution(&self) -> Option<StepDistribution> {
        let mut t = self.times.clone();
        if t.is_empty() {
            return None;
        }
        t.sort_by(f64::total_cmp);
        let n = t.len();
        // Nearest rank: the smallest time that at least p of the steps do not exceed.
        let rank = |p: f64| {
            #[allow(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                clippy::cast_precision_loss,
                reason = "a rank between 1 and n, n far below 2^53"
            )]
            let r = (p * n as f64).ceil() as usize;
            t[r.clamp(1, n) - 1]
        };
        Some(StepDistribution {
            steps: n,
            median: rank(0.5),
            p99: rank(0.99),
            max: t[n - 1],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The nearest-rank percentiles of 1..=200 ms: the 100th and the 198th value, the largest.
    #[test]
    fn percentiles_by_nearest_rank() {
        let mut s = StepTimes::for_steps(200);
        for k in (1..=200).rev() {
            s.push(f64::from(k) * 1e-3);
        }
        let d = s.distribution().expect("200 steps");
        assert_eq!(d.steps, 200);
        assert_eq!(d.median, 0.100);
        assert_eq!(d.p99, 0.198);
        assert_eq!(d.max, 0.200);
        assert!(StepTimes::for_steps(0).distribution().is_none());
    }

    /// A step beyond the buffer is not kept (and nothing is reallocated).
    #[test]
    fn a_full_buffer_keeps_its_steps() {
        let mut s = StepTimes::for_steps(2);
        for t in [1.0, 2.0, 3.0] {
            s.push(t);
        }
        assert_eq!(s.len(), 2);
        assert_eq!(s.distribution().map(|d| d.max), Some(2.0));
    }
}
