//! The time series: the compliance runs (Fig. 9) and the tracking runs (Fig. 10).

use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use fsic::QMode;

use super::{colour, draw_lines, legend, s, svg, y_range, Area, Line};
use crate::cases::{Config, FIGURES};
use crate::error::PaperError;
use crate::experiments::{PlantKind, Series};
use crate::results::Results;

fn series_points(series: &Series, name: &str, scale: f64) -> Vec<(f64, f64)> {
    series
        .column(name)
        .map(|v| {
            series
                .time
                .iter()
                .zip(v)
                .map(|(&t, &y)| (t, scale * y))
                .collect()
        })
        .unwrap_or_default()
}

fn time_panel(area: &Area<'_>, title: &str, y_desc: &str, lines: &[Line]) -> Result<(), String> {
    let t_end = lines
        .iter()
        .flat_map(|l| l.points.last().map(|p| p.0))
        .fold(0.0, f64::max)
        .max(1e-3);
    // Headroom above the curves keeps the legend off them.
    let (lo, hi) = y_range(lines, 0.08);
    let hi = hi + 0.45 * (hi - lo);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 15))
        .margin(6)
        .margin_right(24)
        .x_label_area_size(32)
        .y_label_area_size(60)
        .build_cartesian_2d(
            RangedCoordf64::from(0.0..t_end),
            RangedCoordf64::from(lo..hi),
        )
        .map_err(s)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(y_desc)
        .label_style(("sans-serif", 11))
        .draw()
        .map_err(s)?;
    draw_lines(&mut chart, lines)?;
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// Paper Fig. 9: `theta(t)` under the external torque, per frequency and plant.
pub(super) fn fig9(config: &Config, results: &Results, path: &Path) -> Result<(), PaperError> {
    let plants: Vec<PlantKind> = if config.nonlinear {
        vec![PlantKind::Rigid, PlantKind::TwoInertia]
    } else {
        vec![PlantKind::Rigid]
    };
    let freqs = &config.compliance_freqs;
    let height = 60 + 300 * freqs.len() as u32;
    svg(path, (700 * plants.len() as u32, height), |root| {
        let root = root
            .titled(
                "Fig. 9: theta(t) under tau_ext = 0.5 sin(2 pi f t) N m",
                ("sans-serif", 22),
            )
            .map_err(s)?;
        let panels = root.split_evenly((freqs.len(), plants.len()));
        for (i, &f) in freqs.iter().enumerate() {
            for (k, &plant) in plants.iter().enumerate() {
                let lines: Vec<Line> = results
                    .compliance
                    .iter()
                    .filter(|r| r.freq == f && FIGURES.contains(&r.controller))
                    .filter_map(|r| {
                        let run = if plant == PlantKind::Rigid {
                            Some(&r.linear)
                        } else {
                            r.nonlinear.as_ref()
                        }?;
                        Some(Line::new(
                            r.controller.label(),
                            colour(r.controller),
                            series_points(&run.series, "theta", 1e3),
                        ))
                    })
                    .collect();
                let title = format!("f = {f} Hz, {} plant", plant.label());
                if let Some(area) = panels.get(i * plants.len() + k) {
                    time_panel(area, &title, "theta [mrad]", &lines)?;
                }
            }
        }
        Ok(())
    })
}

/// Paper Fig. 10: tracking, FSIC with and without feedforward, per frequency and inertia.
pub(super) fn fig10(
    config: &Config,
    results: &Results,
    path: &Path,
    error: bool,
) -> Result<(), PaperError> {
    let ratios = &config.tracking_inertia_ratios;
    let freqs = &config.tracking_freqs;
    let height = 60 + 300 * freqs.len() as u32;
    let title = if error {
        "Tracking error theta_ref - theta, FSIC with and without feedforward"
    } else {
        "Fig. 10: theta(t) and theta_ref(t) = 0.5 sin(2 pi f t) rad, FSIC"
    };
    svg(path, (700 * ratios.len() as u32, height), |root| {
        let root = root.titled(title, ("sans-serif", 22)).map_err(s)?;
        let panels = root.split_evenly((freqs.len(), ratios.len()));
        for (i, &f) in freqs.iter().enumerate() {
            for (k, &ratio) in ratios.iter().enumerate() {
                let run = |ff: bool| {
                    results.tracking.iter().find(|r| {
                        r.run.spec.freq == f
                            && r.run.spec.j_ratio == ratio
                            && r.run.spec.feedforward == ff
                    })
                };
                let mut lines = Vec::new();
                if let (false, Some(r)) = (error, run(true)) {
                    lines.push(
                        Line::new(
                            "theta_ref",
                            BLACK,
                            series_points(&r.run.series, "theta_ref", 1.0),
                        )
                        .dashed(),
                    );
                }
                for (ff, name, c) in [
                    (
                        true,
                        "FSIC with feedforward",
                        colour(QMode::ImpedanceShaping),
                    ),
                    (
                        false,
                        "FSIC without feedforward",
                        colour(QMode::Conventional),
                    ),
                ] {
                    if let Some(r) = run(ff) {
                        let (col, scale) = if error {
                            ("error", 1e3)
                        } else {
                            ("theta", 1.0)
                        };
                        lines.push(Line::new(name, c, series_points(&r.run.series, col, scale)));
                    }
                }
                let title = format!("f = {f} Hz, plant J = {ratio} J_n");
                let y_desc = if error { "error [mrad]" } else { "theta [rad]" };
                if let Some(area) = panels.get(i * ratios.len() + k) {
                    time_panel(area, &title, y_desc, &lines)?;
                }
            }
        }
        Ok(())
    })
}
