//! `envelope.csv` and `envelope.png`, the envelopes along the track over a passage, as
//! `slabtrack solve` and `slabtrack cosim` write them.

use std::path::Path;

use slabtrack::params::TrackParams;
use slabtrack::structure::Envelope;

/// Writes `dir/envelope.csv` ([`Envelope::write_csv`]) and draws `dir/envelope.png` around the
/// settlement zone `zone` (begin, end; m); the error names the file.
pub fn write(
    dir: &Path,
    e: &Envelope,
    track: &TrackParams,
    zone: (f64, f64),
) -> Result<(), String> {
    e.write_csv(&dir.join("envelope.csv"), track)
        .map_err(|err| format!("envelope.csv: {err}"))?;
    draw(&dir.join("envelope.png"), e, zone).map_err(|err| format!("envelope.png: {err}"))
}

/// Draws `png` from the envelopes in the file `csv` ([`Envelope::read_csv`]), for a run whose
/// envelopes were written by the track model itself; the error names the file.
pub fn draw_from_csv(csv: &Path, png: &Path, zone: (f64, f64)) -> Result<(), String> {
    let e = Envelope::read_csv(csv).map_err(|err| format!("{}: {err}", csv.display()))?;
    draw(png, &e, zone).map_err(|err| format!("{}: {err}", png.display()))
}

/// One curve of `envelope.png`: its points, colour and legend.
type Curve = (Vec<(f64, f64)>, plotters::style::RGBColor, &'static str);

/// Draws `envelope.png`: around the settlement zone (15 m either side), the base's and the
/// slab's moment envelopes over the passage with their static state, and the settled surface
/// with the base's lowest, highest and static position over it (the trough and the void, drawn
/// as elevations: down is down).
fn draw(path: &Path, e: &Envelope, zone: (f64, f64)) -> Result<(), String> {
    use plotters::prelude::*;
    let labels = super::plot::font_available();
    let (x0, x1) = (zone.0 - 15.0, zone.1 + 15.0);
    let root = BitMapBackend::new(path, (1200, 1000)).into_drawing_area();
    root.fill(&WHITE).map_err(|err| err.to_string())?;
    let areas = root.split_evenly((3, 1));
    let on = |x: f64| x >= x0 && x <= x1;
    let pick = |v: &[f64], scale: f64| -> Vec<(f64, f64)> {
        e.x.iter()
            .zip(v)
            .filter(|(x, m)| on(**x) && m.is_finite())
            .map(|(&x, &m)| (x, m * scale))
            .collect()
    };
    let zone_pick = |f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
        (0..e.zone_x.len()).map(|j| (e.zone_x[j], f(j))).collect()
    };
    let panels: [(&str, &str, Vec<Curve>); 3] = [
        (
            "Concrete base: bending moment along the track",
            "M [kN·m]",
            vec![
                (pick(&e.base.max, 1e-3), RED, "largest over the passage"),
                (pick(&e.base.min, 1e-3), BLUE, "least over the passage"),
                (pick(&e.base.at_rest, 1e-3), BLACK, "static, gravity alone"),
            ],
        ),
        (
            "Slabs: bending moment along the track",
            "M [kN·m]",
            vec![
                (pick(&e.slab.max, 1e-3), RED, "largest over the passage"),
                (pick(&e.slab.min, 1e-3), BLUE, "least over the passage"),
                (pick(&e.slab.at_rest, 1e-3), BLACK, "static, gravity alone"),
            ],
        ),
        (
            "The trough and the base over it",
            "elevation [mm]",
            vec![
                (
                    zone_pick(&|j| -1e3 * e.zone_surface[j]),
                    RGBColor(120, 80, 20),
                    "settled surface",
                ),
                (
                    zone_pick(&|j| -1e3 * (e.zone_surface[j] - e.gap.min[j])),
                    RED,
                    "base, lowest",
                ),
                (
                    zone_pick(&|j| -1e3 * (e.zone_surface[j] - e.gap.max[j])),
                    BLUE,
                    "base, highest",
                ),
                (
                    zone_pick(&|j| -1e3 * (e.zone_surface[j] - e.gap.at_rest[j])),
                    BLACK,
                    "base, static",
                ),
            ],
        ),
    ];
    for (area, (title, ylabel, curves)) in areas.iter().zip(panels) {
        let (lo, hi) = curves
            .iter()
            .flat_map(|c| c.0.iter())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &(_, y)| {
                (l.min(y), h.max(y))
            });
        let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
        let pad = ((hi - lo) * 0.05).max(1e-9);
        let mut builder = ChartBuilder::on(area);
        builder
            .margin(12)
            .x_label_area_size(if labels { 32 } else { 4 })
            .y_label_area_size(if labels { 70 } else { 4 });
        if labels {
            builder.caption(title, ("sans-serif", 20));
        }
        let mut chart = builder
            .build_cartesian_2d(x0..x1, (lo - pad)..(hi + pad))
            .map_err(|err| err.to_string())?;
        let mut mesh = chart.configure_mesh();
        mesh.light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.12));
        if labels {
            mesh.x_desc("x [m]").y_desc(ylabel);
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().map_err(|err| err.to_string())?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(zone.0, lo - pad), (zone.1, hi + pad)],
                RGBColor(90, 90, 90).mix(0.08).filled(),
            )))
            .map_err(|err| err.to_string())?;
        for (points, colour, name) in curves {
            let series = chart
                .draw_series(LineSeries::new(points, colour.stroke_width(1)))
                .map_err(|err| err.to_string())?;
            if labels {
                series.label(name).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
                });
            }
        }
        if labels {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK.mix(0.3))
                .draw()
                .map_err(|err| err.to_string())?;
        }
    }
    root.present().map_err(|err| err.to_string())
}
