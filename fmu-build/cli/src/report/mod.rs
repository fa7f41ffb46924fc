//! Results of a run: `timeseries.csv`, `summary.json` and `plot.png`, written as the run goes
//! (and the envelopes along the track, `envelope`).
//!
//! Solver-agnostic on purpose (`slabtrack solve` and `slabtrack cosim` both use it): a
//! [`ReportWriter`] is created in the output folder before the run starts (so that an unusable
//! `--out` is refused before any work), writes the CSV header, then takes one row at a time:
//! each row is formatted into a buffered writer (flushed at least every second, so a run that
//! stops leaves a usable CSV), folded into the summary's running metrics and into a bounded,
//! decimated copy for the plot. Memory does not grow with the length of the run. The first column
//! is `time`. [`ReportWriter::finish`] flushes the CSV and writes `summary.json` and `plot.png`,
//! also after an error or an interruption (the caller adds the reason).
//!
//! The summary has the figures the rows give ([`slabtrack::summary`], by column name, with or
//! without a `Component.` prefix: the same definitions for `solve` and `cosim`) and the
//! engineering indices of [`slabtrack_studies::indices`] (ΔP/P, Sperling, the subgrade stress,
//! the zone's displacement peaks), with `limits` and their `assessment` (pass, governing index,
//! value over limit of each): limits and P₀ from [`ReportWriter::with_assessment`], else the
//! defaults and each wheel's force in the first row.
//!
//! A metric whose column is absent (or never finite) is `null`. The caller adds run facts
//! (`wall_s`, `realtime_factor`, `algorithm`, `stopped`, `error`, …) through `summary_extra`,
//! which may also override a metric. The plot has three panels against time: wheel forces,
//! carbody acceleration, zone contact ratio; each series is kept as the smallest and largest
//! value of at most [`PLOT_BUCKETS`] intervals of time, so that peaks survive the decimation.
//! Every curve is named in a legend; the time each wheel spends over the settlement zone given
//! by [`ReportWriter::with_zone`] is shaded.

pub(crate) mod envelope;
pub(crate) mod plot;
mod progress;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde_json::{Map, Value};

use plot::PlotBuffer;
pub use plot::{PLOT_BUCKETS, font_available};
pub use progress::Progress;
use slabtrack::outputs::{self, names};
use slabtrack_studies::indices::Limits;
use slabtrack_studies::report::RowSummary;

/// How often the CSV is flushed to disk at the latest.
const FLUSH_EVERY: Duration = Duration::from_secs(1);

/// Why the report could not be written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file could not be created or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The output folder given is something else.
    #[error("--out {path}: exists and is not a folder")]
    NotAFolder {
        /// The path given.
        path: PathBuf,
    },
    /// The plot could not be drawn.
    #[error("{path}: cannot draw the plot: {message}")]
    Plot {
        /// The file.
        path: PathBuf,
        /// What plotters said.
        message: String,
    },
}

/// A time series table written row by row, with its running summary and plot.
pub struct ReportWriter {
    dir: PathBuf,
    csv_path: PathBuf,
    columns: Vec<String>,
    csv: BufWriter<File>,
    rows: usize,
    first_time: f64,
    last_time: f64,
    summary: RowSummary,
    /// Plot panels: wheel forces, carbody acceleration, zone contact ratio (indices into
    /// `plot.cols`).
    panels: [Vec<usize>; 3],
    plot: PlotBuffer,
    last_flush: Instant,
    number: zmij::Buffer,
    failed: Option<std::io::Error>,
}

impl ReportWriter {
    /// Creates `dir` (refusing a path that exists and is not a folder), starts
    /// `dir/timeseries.csv` with the header and removes a `summary.json` and `plot.png` left
    /// there by an earlier run (a run that is killed then leaves no summary that is not its
    /// own). `columns[0]` is expected to be `time`.
    pub fn create(dir: &Path, columns: Vec<String>) -> Result<ReportWriter, ReportError> {
        let io = |path: &Path| {
            let path = path.to_owned();
            move |source| ReportError::Io { path, source }
        };
        check_out_dir(dir)?;
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        for stale in ["summary.json", "plot.png"] {
            let path = dir.join(stale);
            match std::fs::remove_file(&path) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(io(&path)(e)),
            }
        }
        let csv_path = dir.join("timeseries.csv");
        let file = File::create(&csv_path).map_err(io(&csv_path))?;
        let mut csv = BufWriter::with_capacity(1 << 16, file);
        let header: Vec<String> = columns.iter().map(|c| csv_field(c)).collect();
        writeln!(csv, "{}", header.join(",")).map_err(io(&csv_path))?;
        csv.flush().map_err(io(&csv_path))?;

        let matching = |pred: &dyn Fn(&str) -> bool| -> Vec<usize> {
            columns
                .iter()
                .enumerate()
                .filter(|(_, name)| names(name, pred))
                .map(|(i, _)| i)
                .collect()
        };
        let forces = matching(&outputs::is_wheel_force);
        let carbody = matching(&outputs::is_carbody_acceleration);
        let ratio = matching(&|n| n == outputs::ZONE_CONTACT_RATIO);
        let mut plot_cols = forces.clone();
        plot_cols.extend(&carbody);
        plot_cols.extend(&ratio);
        let panels = [
            (0..forces.len()).collect(),
            (forces.len()..forces.len() + carbody.len()).collect(),
            (forces.len() + carbody.len()..plot_cols.len()).collect(),
        ];
        Ok(ReportWriter {
            dir: dir.to_owned(),
            csv_path,
            summary: RowSummary::new(&columns, Limits::default(), None),
            panels,
            plot: PlotBuffer::new(plot_cols, &columns),
            columns,
            csv,
            rows: 0,
            first_time: 0.0,
            last_time: 0.0,
            last_flush: Instant::now(),
            number: zmij::Buffer::new(),
            failed: None,
        })
    }

    /// The settlement zone's intervals (from, to) along the track, m, for the plot to shade the
    /// time each wheel spends over them; before the first row.
    pub fn with_zone(mut self, zone: &[(f64, f64)]) -> Self {
        self.plot.set_zone(zone);
        self
    }

    /// The limits the indices are assessed against and the static wheel load P₀ (`None`: each
    /// wheel's force in the first row); before the first row.
    pub fn with_assessment(mut self, limits: Limits, static_wheel_load: Option<f64>) -> Self {
        assert_eq!(self.rows, 0, "with_assessment: before the first row");
        self.summary = RowSummary::new(&self.columns, limits, static_wheel_load);
        self
    }

    /// Writes one row; `row` must have one value per column. Allocates nothing once the plot's
    /// buckets are reserved. A write error is returned here and kept: later rows are dropped
    /// and [`ReportWriter::finish`] reports it again.
    pub fn push_row(&mut self, row: &[f64]) -> Result<(), ReportError> {
        assert_eq!(
            row.len(),
            self.columns.len(),
            "push_row: {} values for {} columns",
            row.len(),
            self.columns.len()
        );
        if let Some(e) = &self.failed {
            return Err(self.io_error(e.kind(), e.to_string()));
        }
        if let Err(e) = self.write_csv_row(row) {
            let out = self.io_error(e.kind(), e.to_string());
            self.failed = Some(e);
            return Err(out);
        }
        if self.rows == 0 {
            self.first_time = row[0];
        }
        self.last_time = row[0];
        self.rows += 1;
        self.summary.push(row);
        self.plot.push(row);
        Ok(())
    }

    fn io_error(&self, kind: std::io::ErrorKind, message: String) -> ReportError {
        ReportError::Io {
            path: self.csv_path.clone(),
            source: std::io::Error::new(kind, message),
        }
    }

    fn write_csv_row(&mut self, row: &[f64]) -> std::io::Result<()> {
        for (i, &v) in row.iter().enumerate() {
            if i > 0 {
                self.csv.write_all(b",")?;
            }
            self.csv.write_all(self.number.format(v).as_bytes())?;
        }
        self.csv.write_all(b"\n")?;
        if self.rows.is_multiple_of(64) && self.last_flush.elapsed() >= FLUSH_EVERY {
            self.csv.flush()?;
            self.last_flush = Instant::now();
        }
        Ok(())
    }

    /// The figures and indices of the rows so far (see the module docs).
    pub fn summary(&self) -> Map<String, Value> {
        self.summary.json()
    }

    /// Flushes the CSV, writes `summary.json` (metrics, the process's peak resident memory so
    /// far as `peak_rss_mb`, and `summary_extra`) and `plot.png`. Returns the summary written.
    /// May be called again (it rewrites both files).
    pub fn finish(
        &mut self,
        summary_extra: Map<String, Value>,
    ) -> Result<Map<String, Value>, ReportError> {
        let csv_result = self.csv.flush();
        let mut summary = self.summary();
        if let Some(mb) = peak_rss_mb() {
            summary.insert("peak_rss_mb".into(), mb.into());
        }
        summary.extend(summary_extra);
        let json = self.dir.join("summary.json");
        let text = serde_json::to_string_pretty(&Value::Object(summary.clone()))
            .unwrap_or_else(|_| "{}".to_owned());
        std::fs::write(&json, text + "\n").map_err(|source| ReportError::Io {
            path: json.clone(),
            source,
        })?;
        if let Some(e) = &self.failed {
            return Err(self.io_error(e.kind(), e.to_string()));
        }
        csv_result.map_err(|source| ReportError::Io {
            path: self.csv_path.clone(),
            source,
        })?;
        let png = self.dir.join("plot.png");
        plot::draw(
            &self.plot,
            &self.panels,
            (self.rows, self.first_time, self.last_time),
            &png,
        )
        .map_err(|message| ReportError::Plot {
            path: png.clone(),
            message,
        })?;
        Ok(summary)
    }
}

/// Refuses an output folder that exists as something else (checked before a run starts).
pub fn check_out_dir(dir: &Path) -> Result<(), ReportError> {
    match std::fs::metadata(dir) {
        Ok(m) if !m.is_dir() => Err(ReportError::NotAFolder {
            path: dir.to_owned(),
        }),
        _ => Ok(()),
    }
}

/// The process's peak resident memory, MB (Linux: `VmHWM` of /proc/self/status).
pub fn peak_rss_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

/// The distribution of the steps' wall times into a summary: `step_wall_median_s`,
/// `step_wall_p99_s`, `step_wall_max_s` and the number of steps they are over,
/// `step_wall_steps` (nothing without a timed step).
pub fn insert_step_times(extra: &mut Map<String, Value>, times: &slabtrack_cosim::StepTimes) {
    if let Some(d) = times.distribution() {
        extra.insert("step_wall_median_s".into(), d.median.into());
        extra.insert("step_wall_p99_s".into(), d.p99.into());
        extra.insert("step_wall_max_s".into(), d.max.into());
        extra.insert("step_wall_steps".into(), d.steps.into());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const COLS: [&str; 7] = [
        "time",
        "wheel[1].F",
        "wheel[2].F",
        "carbody.a",
        "zone.contact_ratio",
        "solver.iterations",
        "probe.base.v",
    ];

    fn sample(dir: &Path) -> ReportWriter {
        let mut r =
            ReportWriter::create(dir, COLS.iter().map(|s| s.to_string()).collect()).unwrap();
        r.push_row(&[0.0, 70e3, 71e3, -0.1, 1.0, 2.0, 0.0]).unwrap();
        r.push_row(&[0.1, 90e3, 60e3, 0.3, 0.4, 5.0, -0.002])
            .unwrap();
        r.push_row(&[0.2, 75e3, 72e3, -0.5, 0.8, 3.0, 0.001])
            .unwrap();
        r
    }

    #[test]
    fn summary_metrics_by_column_name() {
        let dir = tempfile::tempdir().unwrap();
        let s = sample(dir.path()).summary();
        assert_eq!(s["wheel_force_max_N"], 90e3);
        assert_eq!(s["wheel_force_min_N"], 60e3);
        assert_eq!(s["carbody_acc_max_ms2"], 0.5);
        assert_eq!(s["zone_contact_ratio_min"], 0.4);
        assert_eq!(s["contact_iterations_max"], 5.0);
        assert_eq!(s["base_velocity_max_ms"], 0.002);
        assert_eq!(s["steps"], 2);
        assert_eq!(s["simulated_s"], 0.2);
    }

    #[test]
    fn prefixed_names_count_and_missing_metrics_are_null() {
        let dir = tempfile::tempdir().unwrap();
        let mut r = ReportWriter::create(
            dir.path(),
            vec!["time".into(), "SlabTrack.wheel[3].F".into()],
        )
        .unwrap();
        r.push_row(&[0.0, 5.0]).unwrap();
        let s = r.summary();
        assert_eq!(s["wheel_force_max_N"], 5.0);
        assert_eq!(s["carbody_acc_max_ms2"], Value::Null);
    }

    #[test]
    fn writes_csv_json_and_png() {
        let dir = tempfile::tempdir().unwrap();
        let mut extra = Map::new();
        extra.insert("algorithm".into(), "jacobi".into());
        sample(dir.path()).finish(extra).unwrap();
        let csv = std::fs::read_to_string(dir.path().join("timeseries.csv")).unwrap();
        assert!(csv.starts_with("time,wheel[1].F,wheel[2].F,"));
        assert_eq!(csv.lines().count(), 4);
        let json: Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(json["algorithm"], "jacobi");
        let png = std::fs::read(dir.path().join("plot.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }

    /// The CSV is on disk row by row (not only at the end), and a stale summary from an earlier
    /// run in the same folder is removed when a new run starts.
    #[test]
    fn rows_reach_the_disk_before_the_end() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("summary.json"), "{}").unwrap();
        let mut r = ReportWriter::create(dir.path(), vec!["time".into(), "x".into()]).unwrap();
        assert!(!dir.path().join("summary.json").exists());
        for i in 0..100_000 {
            r.push_row(&[f64::from(i), 1.0]).unwrap();
        }
        let on_disk = std::fs::metadata(dir.path().join("timeseries.csv"))
            .unwrap()
            .len();
        assert!(on_disk > 500_000, "{on_disk} bytes written before finish");
    }

    #[test]
    fn an_out_path_that_is_a_file_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("f");
        std::fs::write(&file, "x").unwrap();
        let e = ReportWriter::create(&file, vec!["time".into()])
            .err()
            .unwrap();
        assert_eq!(
            e.to_string(),
            format!("--out {}: exists and is not a folder", file.display())
        );
    }

    #[test]
    #[should_panic(expected = "push_row")]
    fn wrong_row_length_is_a_caller_error() {
        let dir = tempfile::tempdir().unwrap();
        let mut r = ReportWriter::create(dir.path(), vec!["time".into()]).unwrap();
        let _ = r.push_row(&[0.0, 1.0]);
    }
}
