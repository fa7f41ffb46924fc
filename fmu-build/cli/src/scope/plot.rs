//! The pictures of `slabtrack scope`: the scope map (depth, log, against wavelength; one panel
//! per speed) and the sensitivity plot (boundary depth against the factor on each parameter).
//! Each legend names every colour, line and marker.

use std::path::Path;

use plotters::prelude::*;

use crate::report::font_available;
use slabtrack_studies::scope::{Boundary, BoundaryResult, Kind, Scope, Sweep};

const CONTACT: RGBColor = RGBColor(20, 150, 40);
const PARTIAL: RGBColor = RGBColor(230, 140, 0);
const GAPPED: RGBColor = RGBColor(30, 90, 200);
const FAILED: RGBColor = RGBColor(210, 20, 20);
const LINE_CP: RGBColor = RGBColor(0, 0, 0);
const LINE_PG: RGBColor = RGBColor(150, 0, 150);
const LINE_LIMIT: RGBColor = RGBColor(130, 130, 130);

fn colour(s: Option<Scope>) -> RGBColor {
    match s {
        Some(Scope::Contact) => CONTACT,
        Some(Scope::Partial) => PARTIAL,
        Some(Scope::Gapped) => GAPPED,
        None => FAILED,
    }
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Padded bounds of `values` on a linear axis.
fn linear_bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1.0);
    (lo - pad, hi + pad)
}

/// Padded bounds of `values` on a log axis.
fn log_bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| *v > 0.0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if !lo.is_finite() {
        return (0.1, 10.0);
    }
    (lo / 1.6, hi * 1.6)
}

/// Draws `scope_map.png`: the base variant's cases, both boundary curves, and H/L = 1‰.
pub fn scope_map(sweep: &Sweep, path: &Path) -> Result<(), String> {
    let labels = font_available();
    let mut speeds: Vec<f64> = sweep
        .series
        .iter()
        .filter(|s| s.variant == "base")
        .map(|s| s.speed_run_kmh)
        .collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    let width = 900 * speeds.len().max(1) as u32;
    let root = BitMapBackend::new(path, (width.min(3600), 750)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let panels = root.split_evenly((1, speeds.len().max(1)));
    let in_base = |i: usize, v: f64| {
        let s = &sweep.series[i];
        s.variant == "base" && s.speed_run_kmh == v
    };
    let (x0, x1) = linear_bounds(
        sweep
            .series
            .iter()
            .filter(|s| s.variant == "base")
            .map(|s| s.wavelength),
    );
    let (y0, mut y1) = log_bounds(sweep.cases.iter().map(|c| c.depth * 1e3));
    if labels {
        // Room for the legend above the deepest cases.
        y1 *= 12.0;
    }
    for (area, &v) in panels.iter().zip(&speeds) {
        let mut builder = ChartBuilder::on(area);
        builder
            .margin(14)
            .x_label_area_size(if labels { 40 } else { 4 })
            .y_label_area_size(if labels { 70 } else { 4 });
        if labels {
            builder.caption(format!("Settlement scopes at {v} km/h"), ("sans-serif", 22));
        }
        let mut chart = builder
            .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
            .map_err(err)?;
        let mut mesh = chart.configure_mesh();
        mesh.light_line_style(BLACK.mix(0.04))
            .bold_line_style(BLACK.mix(0.15));
        if labels {
            mesh.x_desc("wavelength L [m]").y_desc("depth H [mm]");
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().map_err(err)?;

        // H/L = 1‰: H [mm] = L [m].
        let limit = vec![(x0.max(0.0), x0.max(1e-3)), (x1, x1)];
        let s = chart
            .draw_series(LineSeries::new(limit, LINE_LIMIT.stroke_width(2)))
            .map_err(err)?;
        if labels {
            s.label("H/L = 1‰")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], LINE_LIMIT));
        }
        for (b, c, name) in [
            (
                Boundary::ContactPartial,
                LINE_CP,
                "contact|partial boundary",
            ),
            (Boundary::PartialGapped, LINE_PG, "partial|gapped boundary"),
        ] {
            let mut pts: Vec<(f64, f64)> = sweep
                .boundaries
                .iter()
                .filter(|r| r.boundary == b && in_base(r.series, v))
                .filter_map(|r| {
                    r.depth()
                        .map(|d| (sweep.series[r.series].wavelength, d * 1e3))
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let s = chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                .map_err(err)?;
            if labels {
                s.label(format!("{name} (crosses: located depths)"))
                    .legend(move |(x, y)| {
                        EmptyElement::at((x + 10, y))
                            + PathElement::new([(-10, 0), (10, 0)], c.stroke_width(2))
                            + Cross::new((0, 0), 5, c.stroke_width(2))
                    });
            }
            chart
                .draw_series(pts.into_iter().map(|p| Cross::new(p, 7, c.stroke_width(2))))
                .map_err(err)?;
        }
        for (scope, name) in [
            (Some(Scope::Contact), "contact scope"),
            (Some(Scope::Partial), "partial scope"),
            (Some(Scope::Gapped), "gapped scope"),
            (None, "failed run"),
        ] {
            let c = colour(scope);
            let pts: Vec<(f64, f64, bool)> = sweep
                .cases
                .iter()
                .filter(|k| in_base(k.series, v) && k.scope() == scope)
                .map(|k| {
                    (
                        sweep.series[k.series].wavelength,
                        k.depth * 1e3,
                        k.kind == Kind::Grid,
                    )
                })
                .collect();
            let s =
                chart
                    .draw_series(pts.iter().map(|&(x, y, grid)| {
                        Circle::new((x, y), if grid { 6 } else { 3 }, c.filled())
                    }))
                    .map_err(err)?;
            if labels {
                s.label(name)
                    .legend(move |(x, y)| Circle::new((x + 10, y), 5, c.filled()));
            }
        }
        if labels {
            // The two sizes of dot: empty series carry their entries.
            for (name, radius) in [
                ("large dot: a grid case", 6),
                ("small dot: a search case", 3),
            ] {
                chart
                    .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                    .map_err(err)?
                    .label(name)
                    .legend(move |(x, y)| Circle::new((x + 10, y), radius, BLACK.filled()));
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperLeft)
                .label_font(("sans-serif", 15))
                .draw()
                .map_err(err)?;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Draws `sensitivity.png`: per boundary a panel of depth against factor, one line per parameter.
pub fn sensitivity(sweep: &Sweep, path: &Path) -> Result<(), String> {
    let labels = font_available();
    let root = BitMapBackend::new(path, (1500, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let panels = root.split_evenly((1, 2));
    let base = sweep.series.iter().position(|s| s.scaled.is_none());
    let mut params: Vec<String> = sweep
        .series
        .iter()
        .filter_map(|s| s.scaled.as_ref().map(|(p, _)| p.clone()))
        .collect();
    params.dedup();
    let factors = || {
        sweep
            .series
            .iter()
            .map(|s| s.scaled.as_ref().map_or(1.0, |(_, f)| *f))
    };
    let (f0, f1) = log_bounds(factors());
    // The paper's boundaries at L = 5 m (docs/model.md, "Scopes"), drawn when the study is at 5 m.
    let wavelength = sweep.series.first().map_or(0.0, |s| s.wavelength);
    let paper = |b: Boundary| {
        (wavelength == 5.0).then_some(match b {
            Boundary::ContactPartial => 7.0,
            Boundary::PartialGapped => 30.0,
        })
    };
    let (y0, mut y1) = log_bounds(
        sweep
            .boundaries
            .iter()
            .filter_map(|b| b.depth().map(|d| d * 1e3))
            .chain(Boundary::BOTH.into_iter().filter_map(paper)),
    );
    if labels {
        // Room for the legend above the curves.
        y1 *= 10.0;
    }
    for (area, b) in panels.iter().zip(Boundary::BOTH) {
        let mut builder = ChartBuilder::on(area);
        builder
            .margin(14)
            .x_label_area_size(if labels { 40 } else { 4 })
            .y_label_area_size(if labels { 70 } else { 4 });
        if labels {
            builder.caption(
                format!("{} boundary, L = {wavelength} m", b.as_str()),
                ("sans-serif", 22),
            );
        }
        let mut chart = builder
            .build_cartesian_2d((f0..f1).log_scale(), (y0..y1).log_scale())
            .map_err(err)?;
        let mut mesh = chart.configure_mesh();
        mesh.light_line_style(BLACK.mix(0.04))
            .bold_line_style(BLACK.mix(0.15));
        if labels {
            mesh.x_desc("factor on the parameter")
                .y_desc("boundary depth H [mm]");
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().map_err(err)?;
        if let Some(h) = paper(b) {
            let s = chart
                .draw_series(LineSeries::new(
                    [(f0, h), (f1, h)],
                    LINE_LIMIT.stroke_width(2),
                ))
                .map_err(err)?;
            if labels {
                s.label("paper, L = 5 m")
                    .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], LINE_LIMIT));
            }
        }
        let at = |i: usize| {
            sweep
                .boundaries
                .iter()
                .find(|r| r.series == i && r.boundary == b)
                .and_then(BoundaryResult::depth)
        };
        for (k, p) in params.iter().enumerate() {
            let c = Palette99::pick(k).to_rgba();
            let mut pts: Vec<(f64, f64)> = sweep
                .series
                .iter()
                .enumerate()
                .filter(|(_, s)| s.scaled.as_ref().is_some_and(|(q, _)| q == p))
                .filter_map(|(i, s)| {
                    at(i).map(|d| (s.scaled.as_ref().map_or(1.0, |(_, f)| *f), d * 1e3))
                })
                .chain(base.and_then(at).map(|d| (1.0, d * 1e3)))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let s = chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                .map_err(err)?;
            if labels {
                s.label(p.as_str()).legend(move |(x, y)| {
                    EmptyElement::at((x + 10, y))
                        + PathElement::new([(-10, 0), (10, 0)], c.stroke_width(2))
                        + Circle::new((0, 0), 4, c.filled())
                });
            }
            chart
                .draw_series(pts.into_iter().map(|q| Circle::new(q, 4, c.filled())))
                .map_err(err)?;
        }
        if labels {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperRight)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(err)?;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}
