//! `allowable.png`: the allowable depth (log) against the wavelength, one curve per speed and
//! pattern — the partial pattern solid with filled circles, the conventional contact pattern
//! thin with crosses; a depth above the grid is a triangle at the grid's deepest depth.
//! The legend names every colour (the speed), line and marker.

use std::path::Path;

use plotters::prelude::*;

use super::{Map, Status};
use crate::report::font_available;
use slabtrack::Pattern;

const SPEED_COLOURS: [RGBColor; 6] = [
    RGBColor(30, 90, 200),
    RGBColor(230, 120, 0),
    RGBColor(20, 150, 40),
    RGBColor(180, 0, 150),
    RGBColor(120, 80, 40),
    RGBColor(0, 150, 160),
];

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// Draws the chart of `map` into `path`.
pub fn chart(map: &Map, path: &Path) -> Result<(), String> {
    let labels = font_available();
    let root = BitMapBackend::new(path, (1000, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut speeds: Vec<f64> = map.series.iter().map(|s| s.speed_run_kmh).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    let mut patterns: Vec<Pattern> = Vec::new();
    for s in &map.series {
        if !patterns.contains(&s.pattern) {
            patterns.push(s.pattern);
        }
    }
    let (xs_lo, xs_hi) = map
        .series
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), s| {
            (l.min(s.wavelength), h.max(s.wavelength))
        });
    let pad = ((xs_hi - xs_lo) * 0.08).max(1.0);
    let (x0, x1) = (xs_lo - pad, xs_hi + pad);
    let top = map.depths.last().copied().unwrap_or(0.3) * 1e3;
    let bottom = map
        .entries
        .iter()
        .filter_map(|e| e.bracket().0.or(e.bracket().1))
        .fold(top / 1e3, f64::min)
        * 1e3;
    let (y0, y1) = (bottom / 2.0, top * if labels { 6.0 } else { 1.6 });
    let mut builder = ChartBuilder::on(&root);
    builder
        .margin(14)
        .x_label_area_size(if labels { 40 } else { 4 })
        .y_label_area_size(if labels { 70 } else { 4 });
    if labels {
        builder.caption(
            "Allowable settlement depth: every index within its limit",
            ("sans-serif", 22),
        );
    }
    let mut chart = builder
        .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
        .map_err(err)?;
    let mut mesh = chart.configure_mesh();
    mesh.light_line_style(BLACK.mix(0.04))
        .bold_line_style(BLACK.mix(0.15));
    if labels {
        mesh.x_desc("wavelength L [m]")
            .y_desc("allowable depth H [mm]");
    } else {
        mesh.x_labels(0).y_labels(0);
    }
    mesh.draw().map_err(err)?;
    for (vi, &v) in speeds.iter().enumerate() {
        let c = SPEED_COLOURS[vi % SPEED_COLOURS.len()];
        for &p in &patterns {
            let mut found = Vec::new();
            let mut above = Vec::new();
            for e in &map.entries {
                let s = &map.series[e.series];
                if s.speed_run_kmh != v || s.pattern != p {
                    continue;
                }
                match (e.status, e.depth()) {
                    (_, Some(d)) => found.push((s.wavelength, d * 1e3)),
                    (Status::AboveGrid, _) => above.push((s.wavelength, top)),
                    _ => {}
                }
            }
            found.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut line = found.clone();
            line.extend(&above);
            line.sort_by(|a, b| a.0.total_cmp(&b.0));
            let partial = p == Pattern::Partial;
            let width = if partial { 3 } else { 1 };
            let s = chart
                .draw_series(LineSeries::new(line, c.stroke_width(width)))
                .map_err(err)?;
            if labels {
                let name = if partial {
                    "partial (appropriate)"
                } else {
                    "contact (conventional)"
                };
                s.label(format!("{v} km/h, {name}")).legend(move |(x, y)| {
                    // The pattern's marker on its line: a circle or a cross.
                    let (circle, cross) = if partial { (5, 0) } else { (0, 5) };
                    EmptyElement::at((x + 10, y))
                        + PathElement::new([(-10, 0), (10, 0)], c.stroke_width(width))
                        + Circle::new((0, 0), circle, c.filled())
                        + Cross::new((0, 0), cross, c.stroke_width(2))
                });
            }
            if partial {
                chart
                    .draw_series(found.iter().map(|&q| Circle::new(q, 6, c.filled())))
                    .map_err(err)?;
            } else {
                chart
                    .draw_series(found.iter().map(|&q| Cross::new(q, 7, c.stroke_width(2))))
                    .map_err(err)?;
            }
            chart
                .draw_series(
                    above
                        .iter()
                        .map(|&q| TriangleMarker::new(q, 8, c.stroke_width(2))),
                )
                .map_err(err)?;
        }
    }
    if labels {
        // The triangle's own entry: an empty series carries it.
        let top_mm = top;
        chart
            .draw_series(std::iter::empty::<TriangleMarker<(f64, f64), i32>>())
            .map_err(err)?
            .label(format!(
                "no limit broken up to the grid's deepest depth, {top_mm} mm (speed's colour)"
            ))
            .legend(|(x, y)| TriangleMarker::new((x + 10, y), 8, BLACK.stroke_width(2)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}
