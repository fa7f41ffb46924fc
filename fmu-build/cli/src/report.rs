//! Results on disk: `timeseries.csv`, `summary.json` and `plot.png`, and the progress bar.

use std::fmt::Write as _;
use std::path::Path;

use indicatif::{ProgressBar, ProgressStyle};
use plotters::prelude::*;
use serde::Serialize;

/// A progress bar on a terminal, nothing elsewhere.
pub struct Progress(ProgressBar);

impl Progress {
    /// A bar labelled `what`, counting per mille.
    pub fn new(what: &str) -> Self {
        let bar = ProgressBar::new(1000);
        bar.set_style(
            ProgressStyle::with_template(
                "{msg} [{bar:40}] {percent:>3}% {elapsed_precise} eta {eta}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar.set_message(what.to_string());
        Self(bar)
    }

    /// Sets the share done, 0 to 1.
    pub fn set(&self, fraction: f64) {
        self.0
            .set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.0.finish_and_clear();
    }
}

/// Writes the table, the summary and the plot into `dir`.
pub fn write_all(
    dir: &Path,
    columns: &[String],
    data: &[f64],
    summary: &impl Serialize,
) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    write_csv(&dir.join("timeseries.csv"), columns, data)?;
    let json = serde_json::to_string_pretty(summary).map_err(|e| e.to_string())?;
    let path = dir.join("summary.json");
    std::fs::write(&path, json + "\n").map_err(|e| format!("{}: {e}", path.display()))?;
    write_plot(&dir.join("plot.png"), columns, data)
}

/// A CSV table with a header row; values with 17 significant digits so they read back exactly.
pub fn write_csv(path: &Path, columns: &[String], data: &[f64]) -> Result<(), String> {
    let n = columns.len();
    let mut text = String::with_capacity(data.len() * 24);
    text.push_str(&columns.join(","));
    text.push('\n');
    for row in data.chunks(n) {
        for (j, v) in row.iter().enumerate() {
            if j > 0 {
                text.push(',');
            }
            let _ = write!(text, "{v:.16e}");
        }
        text.push('\n');
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

const FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Wheel force, carbody acceleration and zone contact ratio against time, one panel each.
pub fn write_plot(path: &Path, columns: &[String], data: &[f64]) -> Result<(), String> {
    let font = std::fs::read(FONT).map_err(|e| format!("plot font {FONT}: {e}"))?;
    let font: &'static [u8] = Box::leak(font.into_boxed_slice());
    plotters::style::register_font("sans-serif", FontStyle::Normal, font)
        .map_err(|_| format!("plot font {FONT}: not a usable TrueType font"))?;
    let n = columns.len();
    let col = |name: &str| -> Option<Vec<(f64, f64)>> {
        let t = columns.iter().position(|c| c == "time")?;
        let j = columns.iter().position(|c| c == name)?;
        Some(data.chunks(n).map(|r| (r[t], r[j])).collect())
    };
    let panels: [(&str, &str, f64, Vec<&str>); 3] = [
        (
            "wheel-rail force (kN)",
            "",
            1e-3,
            vec!["wheel[1].F", "wheel[4].F"],
        ),
        (
            "carbody acceleration (m/s²)",
            "",
            1.0,
            vec!["carbody.a", "carbody[1].a"],
        ),
        ("zone contact ratio", "", 1.0, vec!["zone.contact_ratio"]),
    ];
    let root = BitMapBackend::new(path, (1200, 1100)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((3, 1));
    for (area, (title, _, scale, names)) in areas.iter().zip(panels) {
        let series: Vec<(&str, Vec<(f64, f64)>)> = names
            .iter()
            .filter_map(|name| col(name).map(|s| (*name, s)))
            .map(|(name, s)| (name, s.into_iter().map(|(t, v)| (t, v * scale)).collect()))
            .collect();
        if series.is_empty() {
            continue;
        }
        let (mut t0, mut t1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for (_, s) in &series {
            for &(t, v) in s {
                t0 = t0.min(t);
                t1 = t1.max(t);
                y0 = y0.min(v);
                y1 = y1.max(v);
            }
        }
        let pad = ((y1 - y0) * 0.05).max(1e-9);
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t1.max(t0 + 1e-9), (y0 - pad)..(y1 + pad))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
        for (i, (name, s)) in series.into_iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            chart
                .draw_series(LineSeries::new(s, color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present()
        .map_err(|e| format!("{}: {e}", path.display()))
}
