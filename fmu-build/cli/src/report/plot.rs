//! The report's plot: the decimated series ([`PlotBuffer`], bounded whatever the run's length,
//! peaks kept) and the three-panel PNG drawn from it: every curve named in a legend beside its
//! panel (by its column in `timeseries.csv`), the time each wheel spends over the settlement
//! (when the zone is known, [`PlotBuffer::set_zone`]) shaded in the wheel's colour, and a light
//! grid of major lines only.

use std::path::Path;

/// Most time intervals the plot keeps per series (each as its minimum and maximum).
pub const PLOT_BUCKETS: usize = 2048;

/// The plot's decimated series: bucket `b` holds, for each plotted column, the smallest and the
/// largest value of `stride` consecutive rows, and the time of its first row. When the buckets
/// are full, neighbours are merged and the stride doubles.
#[derive(Debug, Clone)]
pub(super) struct PlotBuffer {
    cols: Vec<usize>,
    /// The legend's name of each plotted column: its name in the results.
    names: Vec<String>,
    /// For each plotted column that is a wheel force `wheel[k].F`, the column of the wheel's
    /// position `wheel[k].x`, if the results have one.
    wheel_x: Vec<Option<usize>>,
    /// The settlement zone's intervals along the track, m ([`PlotBuffer::set_zone`]).
    zone: Vec<(f64, f64)>,
    /// `over[j * zone.len() + i]`: the times the wheel of plotted column `j` reached the start
    /// and the end of interval `i` (NaN until it does), taken from every row.
    over: Vec<(f64, f64)>,
    stride: usize,
    /// Rows folded into the last bucket.
    filled: usize,
    time: Vec<f64>,
    /// `lo[b * cols.len() + j]`, `hi[…]`.
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl PlotBuffer {
    /// The buffer of the plotted columns `cols` of results whose columns are `columns`.
    pub(super) fn new(cols: Vec<usize>, columns: &[String]) -> Self {
        let n = cols.len();
        let names = cols.iter().map(|&c| columns[c].clone()).collect();
        let wheel_x = cols
            .iter()
            .map(|&c| {
                let x = columns[c].strip_suffix(".F")?.to_owned() + ".x";
                columns.iter().position(|name| {
                    *name == x || name.split_once('.').is_some_and(|(_, rest)| rest == x)
                })
            })
            .collect();
        PlotBuffer {
            cols,
            names,
            wheel_x,
            zone: Vec::new(),
            over: Vec::new(),
            stride: 1,
            filled: 0,
            time: Vec::with_capacity(PLOT_BUCKETS),
            lo: Vec::with_capacity(PLOT_BUCKETS * n),
            hi: Vec::with_capacity(PLOT_BUCKETS * n),
        }
    }

    /// The settlement zone's intervals (from, to) along the track, m, so that the plot shades
    /// the time each wheel spends over them; before the first row.
    pub(super) fn set_zone(&mut self, zone: &[(f64, f64)]) {
        assert!(self.time.is_empty(), "set_zone: before the first row");
        self.zone = zone.to_vec();
        self.over = vec![(f64::NAN, f64::NAN); self.cols.len() * zone.len()];
    }

    pub(super) fn push(&mut self, row: &[f64]) {
        let n = self.cols.len();
        let nz = self.zone.len();
        if nz > 0 {
            for (j, x) in self.wheel_x.iter().enumerate() {
                let Some(x) = x.map(|c| row[c]) else {
                    continue;
                };
                for (i, &(a, b)) in self.zone.iter().enumerate() {
                    let o = &mut self.over[j * nz + i];
                    if o.0.is_nan() && x >= a {
                        o.0 = row[0];
                    }
                    if o.1.is_nan() && x >= b {
                        o.1 = row[0];
                    }
                }
            }
        }
        if self.time.is_empty() || self.filled == self.stride {
            if self.time.len() == PLOT_BUCKETS {
                self.halve();
            }
            self.time.push(row[0]);
            for _ in 0..n {
                self.lo.push(f64::NAN);
                self.hi.push(f64::NAN);
            }
            self.filled = 0;
        }
        let b = self.time.len() - 1;
        for (j, &c) in self.cols.iter().enumerate() {
            let x = row[c];
            if x.is_finite() {
                let (lo, hi) = (&mut self.lo[b * n + j], &mut self.hi[b * n + j]);
                // NaN.min(x) is x: an empty bucket takes the first finite value.
                *lo = lo.min(x);
                *hi = hi.max(x);
            }
        }
        self.filled += 1;
    }

    /// Merges bucket pairs (in place, without allocating) and doubles the stride.
    fn halve(&mut self) {
        let n = self.cols.len();
        let half = self.time.len() / 2;
        for b in 0..half {
            self.time[b] = self.time[2 * b];
            for j in 0..n {
                let (l0, l1) = (self.lo[2 * b * n + j], self.lo[(2 * b + 1) * n + j]);
                let (h0, h1) = (self.hi[2 * b * n + j], self.hi[(2 * b + 1) * n + j]);
                self.lo[b * n + j] = l0.min(l1);
                self.hi[b * n + j] = h0.max(h1);
            }
        }
        self.time.truncate(half);
        self.lo.truncate(half * n);
        self.hi.truncate(half * n);
        self.stride *= 2;
        self.filled = self.stride;
    }

    /// The (t, value) points of plotted column `j`: each bucket's minimum then maximum.
    fn series(&self, j: usize) -> Vec<(f64, f64)> {
        let n = self.cols.len();
        let mut out = Vec::with_capacity(2 * self.time.len());
        for (b, &t) in self.time.iter().enumerate() {
            let (lo, hi) = (self.lo[b * n + j], self.hi[b * n + j]);
            if lo.is_finite() {
                out.push((t, lo));
            }
            if hi.is_finite() && hi != lo {
                out.push((t, hi));
            }
        }
        out
    }
}

/// A legend entry's sample: a curve's line (over a band of its colour where its wheel's time
/// over the settlement is shaded), a band alone, or nothing (a line of text).
enum Swatch {
    Line(plotters::style::RGBAColor, bool),
    Band(plotters::style::RGBAColor),
    Text,
}

/// Height of a legend row and width of a legend column, px.
const LEGEND_ROW: i32 = 18;
const LEGEND_COLUMN: i32 = 190;

/// Opacity of the band that marks a wheel over the settlement.
const BAND_ALPHA: f64 = 0.13;

/// Draws the three panels (wheel forces, carbody acceleration, zone contact ratio: the plotted
/// columns `panels` of `plot`) over the run's time span into the PNG `path`, each with its
/// legend at its right.
pub(super) fn draw(
    plot: &PlotBuffer,
    panels: &[Vec<usize>; 3],
    (rows, first_time, last_time): (usize, f64, f64),
    path: &Path,
) -> Result<(), String> {
    use plotters::prelude::*;
    let labels = font_available();
    let (width, height) = (1200u32, 1000u32);
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((3, 1));
    let (t0, t1) = if rows > 0 && last_time > first_time {
        (first_time, last_time)
    } else if rows > 0 {
        (first_time, first_time + 1.0)
    } else {
        (0.0, 1.0)
    };
    let specs: [(&str, &str, f64); 3] = [
        ("Wheel–rail force", "F [kN]", 1e-3),
        ("Carbody acceleration", "a [m/s²]", 1.0),
        ("Zone contact ratio", "ratio [-]", 1.0),
    ];
    let colour = |k: usize| Palette99::pick(k).to_rgba();
    // The bands: each wheel's time over each interval of the zone (to the end of the run if it
    // is still there).
    let nz = plot.zone.len();
    let bands: Vec<(usize, f64, f64)> = panels[0]
        .iter()
        .enumerate()
        .flat_map(|(k, &j)| {
            (0..nz).filter_map(move |i| {
                let (a, b) = plot.over[j * nz + i];
                (a.is_finite() && (b.is_nan() || b > a))
                    .then(|| (k, a, if b.is_nan() { t1 } else { b }))
            })
        })
        .collect();
    // The legends: every curve by its column, and what the bands mean.
    let mut legends: [Vec<(String, Swatch)>; 3] = Default::default();
    for (p, (legend, cols)) in legends.iter_mut().zip(panels).enumerate() {
        for (k, &j) in cols.iter().enumerate() {
            let banded = p == 0 && bands.iter().any(|b| b.0 == k);
            legend.push((plot.names[j].clone(), Swatch::Line(colour(k), banded)));
        }
    }
    if !bands.is_empty() {
        let zone = match plot.zone.as_slice() {
            [(a, b)] => format!("(x = {a}–{b} m)"),
            many => format!("({} intervals)", many.len()),
        };
        legends[0].push((
            "shaded: the wheel over".into(),
            Swatch::Band(RGBColor(90, 90, 90).mix(2.0 * BAND_ALPHA)),
        ));
        legends[0].push(("the settlement".into(), Swatch::Text));
        legends[0].push((zone, Swatch::Text));
    }
    // One legend width for all panels, so that their time axes line up.
    let panel_height = (height / 3) as i32;
    let rows_fit = ((panel_height - 60) / LEGEND_ROW).max(1) as usize;
    let columns = legends
        .iter()
        .map(|l| l.len().div_ceil(rows_fit))
        .max()
        .unwrap_or(0)
        .max(1);
    let legend_width = if labels {
        columns as i32 * LEGEND_COLUMN
    } else {
        0
    };
    for (((area, (title, ylabel, scale)), cols), legend) in
        areas.iter().zip(specs).zip(panels).zip(&legends)
    {
        let series: Vec<Vec<(f64, f64)>> = cols
            .iter()
            .map(|&j| {
                plot.series(j)
                    .into_iter()
                    .map(|(t, y)| (t, y * scale))
                    .collect()
            })
            .collect();
        let (mut lo, mut hi) = series
            .iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &(_, y)| {
                (l.min(y), h.max(y))
            });
        if !lo.is_finite() {
            (lo, hi) = (0.0, 1.0);
        }
        let pad = ((hi - lo) * 0.05).max(1e-9 * hi.abs().max(1.0));
        let mut builder = ChartBuilder::on(area);
        builder
            .margin(12)
            .margin_right(12 + legend_width)
            .x_label_area_size(if labels { 32 } else { 4 });
        builder.y_label_area_size(if labels { 70 } else { 4 });
        if labels {
            let caption = if cols.is_empty() {
                format!("{title} (not in the results)")
            } else {
                title.to_owned()
            };
            builder.caption(caption, ("sans-serif", 20));
        }
        let (y0, y1) = (lo - pad, hi + pad);
        let mut chart = builder
            .build_cartesian_2d(t0..t1, y0..y1)
            .map_err(|e| e.to_string())?;
        let mut mesh = chart.configure_mesh();
        mesh.light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.12));
        if labels {
            mesh.x_desc("time [s]").y_desc(ylabel);
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().map_err(|e| e.to_string())?;
        if std::ptr::eq(cols, &panels[0]) {
            chart
                .draw_series(bands.iter().map(|&(k, a, b)| {
                    Rectangle::new([(a, y0), (b, y1)], colour(k).mix(BAND_ALPHA).filled())
                }))
                .map_err(|e| e.to_string())?;
        }
        for (k, s) in series.into_iter().enumerate() {
            chart
                .draw_series(LineSeries::new(s, colour(k).stroke_width(1)))
                .map_err(|e| e.to_string())?;
        }
        if labels {
            let (w, _) = area.dim_in_pixel();
            draw_legend(area, w as i32 - legend_width, 48, rows_fit, legend)?;
        }
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws `entries` in columns of at most `rows` from the pixel (`x`, `y`) of `area`.
fn draw_legend<DB: plotters::prelude::DrawingBackend>(
    area: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    x: i32,
    y: i32,
    rows: usize,
    entries: &[(String, Swatch)],
) -> Result<(), String> {
    use plotters::prelude::*;
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    for (n, (label, swatch)) in entries.iter().enumerate() {
        let ex = x + (n / rows) as i32 * LEGEND_COLUMN;
        let ey = y + (n % rows) as i32 * LEGEND_ROW;
        match swatch {
            Swatch::Line(c, banded) => {
                if *banded {
                    area.draw(&Rectangle::new(
                        [(ex, ey - 6), (ex + 24, ey + 6)],
                        c.mix(BAND_ALPHA).filled(),
                    ))
                    .map_err(e)?;
                }
                area.draw(&PathElement::new(
                    vec![(ex, ey), (ex + 24, ey)],
                    c.stroke_width(2),
                ))
                .map_err(e)?;
            }
            Swatch::Band(c) => {
                area.draw(&Rectangle::new(
                    [(ex, ey - 6), (ex + 24, ey + 6)],
                    c.filled(),
                ))
                .map_err(e)?;
            }
            Swatch::Text => {}
        }
        area.draw(&Text::new(
            label.clone(),
            (ex + 30, ey - 7),
            ("sans-serif", 14),
        ))
        .map_err(e)?;
    }
    Ok(())
}

/// Registers a system sans-serif font with plotters once; `false` if none was found (the plot
/// is then drawn without text).
pub fn font_available() -> bool {
    static FONT: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *FONT.get_or_init(|| {
        const CANDIDATES: [&str; 5] = [
            "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
            "/usr/share/fonts/TTF/DejaVuSans.ttf",
            "/usr/share/fonts/dejavu/DejaVuSans.ttf",
            "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
            "/Library/Fonts/Arial.ttf",
        ];
        for path in CANDIDATES {
            if let Ok(bytes) = std::fs::read(path) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font(
                    "sans-serif",
                    plotters::style::FontStyle::Normal,
                    bytes,
                )
                .is_ok()
                {
                    return true;
                }
            }
        }
        false
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shaded span of a wheel is the time it is over the zone, taken from every row (not
    /// from the decimated buckets): a wheel at 2 m/s from x = 0, rows every 1 ms, reaches
    /// x = 10 m at 5 s and 20 m at 10 s, to the row; a wheel without a position column is not
    /// shaded; the legend names come from the columns.
    #[test]
    fn the_time_over_the_zone_is_exact_to_the_row() {
        let columns: Vec<String> = ["time", "wheel[1].x", "wheel[1].F", "wheel[2].F"]
            .map(String::from)
            .to_vec();
        let mut p = PlotBuffer::new(vec![2, 3], &columns);
        assert_eq!(p.names, ["wheel[1].F", "wheel[2].F"]);
        assert_eq!(p.wheel_x, [Some(1), None]);
        p.set_zone(&[(10.0, 20.0)]);
        for i in 0..20_000 {
            let t = f64::from(i) * 1e-3;
            p.push(&[t, 2.0 * t, 7e4, 7e4]);
        }
        let (a, b) = p.over[0];
        assert!((a - 5.0).abs() < 1e-9 && (b - 10.0).abs() < 1e-9, "{a} {b}");
        assert!(p.over[1].0.is_nan() && p.over[1].1.is_nan());
    }

    /// The plot keeps at most PLOT_BUCKETS intervals, and an interval's extremes survive: a
    /// single spike among a million rows is in the decimated series.
    #[test]
    fn plot_decimation_is_bounded_and_keeps_peaks() {
        let mut p = PlotBuffer::new(vec![1], &["time".into(), "y".into()]);
        for i in 0..1_000_000 {
            let y = if i == 654_321 {
                9.0
            } else {
                (f64::from(i) * 1e-3).sin()
            };
            p.push(&[f64::from(i), y]);
        }
        assert!(p.time.len() <= PLOT_BUCKETS);
        let s = p.series(0);
        let peak = s.iter().map(|&(_, y)| y).fold(f64::MIN, f64::max);
        assert_eq!(peak, 9.0);
        assert!(s.iter().any(|&(_, y)| y < -0.999), "the troughs too");
    }
}
