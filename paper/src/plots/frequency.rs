//! The figures over frequency: the Q filters (Fig. 4), the closed-loop magnitudes (Figs. 5 and
//! 7), the compliance, and the two-inertia plant's response to the multisine.

use std::path::Path;

use plotters::prelude::*;

use fsic::QMode;

use super::{bode_lines, colour, draw_lines, legend, log_x_panel, s, svg, y_range, Line, GREY};
use crate::cases::Config;
use crate::error::PaperError;
use crate::experiments::PlantKind;
use crate::pipeline::BODE_RANGE;
use crate::results::{MultisineResults, Results};

/// Paper Fig. 4.
pub(super) fn fig4(results: &Results, path: &Path) -> Result<(), PaperError> {
    let colours = [
        colour(QMode::Conventional),
        colour(QMode::ImpedanceShaping),
        GREY,
    ];
    svg(path, (900, 800), |root| {
        let root = root
            .titled("Fig. 4: Q filters", ("sans-serif", 22))
            .map_err(s)?;
        let (top, bottom) = root.split_vertically(380);
        let mag = bode_lines(&results.q_filters, &colours, false);
        log_x_panel(
            &top,
            "magnitude",
            BODE_RANGE,
            (-40.0, 6.0),
            "frequency [Hz]",
            "|Q| [dB]",
            &mag,
            SeriesLabelPosition::LowerLeft,
        )?;
        let phase = bode_lines(&results.q_filters, &colours, true);
        let (lo, hi) = y_range(&phase, 0.05);
        log_x_panel(
            &bottom,
            "phase",
            BODE_RANGE,
            (lo, hi),
            "frequency [Hz]",
            "phase [deg]",
            &phase,
            SeriesLabelPosition::LowerLeft,
        )
    })
}

/// Paper Figs. 5 and 7: closed-loop magnitudes in dB.
pub(super) fn magnitude_figure(
    title: &str,
    curves: &[crate::analytic::Bode],
    y: (f64, f64),
    y_desc: &str,
    zoom: Option<(f64, f64)>,
    path: &Path,
) -> Result<(), PaperError> {
    let colours = [
        colour(QMode::None),
        colour(QMode::Conventional),
        colour(QMode::ImpedanceShaping),
    ];
    let mut lines = bode_lines(curves, &colours, false);
    if let Some(first) = lines.first_mut() {
        first.dashed = true;
    }
    let height = if zoom.is_some() { 900 } else { 500 };
    svg(path, (900, height), |root| {
        let Some((lo, hi)) = zoom else {
            return log_x_panel(
                root,
                title,
                BODE_RANGE,
                y,
                "frequency [Hz]",
                y_desc,
                &lines,
                SeriesLabelPosition::LowerRight,
            );
        };
        let (top, bottom) = root.split_vertically(480);
        log_x_panel(
            &top,
            title,
            BODE_RANGE,
            y,
            "frequency [Hz]",
            y_desc,
            &lines,
            SeriesLabelPosition::LowerLeft,
        )?;
        // The same curves as plain magnitudes around 1, where the Q filters differ.
        let x = (0.05, 20.0);
        let linear: Vec<Line> = curves
            .iter()
            .zip(&colours)
            .enumerate()
            .map(|(i, (b, &c))| {
                let pts = b
                    .freq
                    .iter()
                    .zip(&b.mag)
                    .filter(|(&f, &m)| f >= x.0 && f <= x.1 && m >= lo && m <= hi)
                    .map(|(&f, &m)| (f, m))
                    .collect();
                let mut l = Line::new(&b.name, c, pts);
                l.dashed = i == 0;
                l
            })
            .collect();
        log_x_panel(
            &bottom,
            "zoom: magnitude near 1",
            x,
            (lo, hi),
            "frequency [Hz]",
            "|T|",
            &linear,
            SeriesLabelPosition::LowerLeft,
        )
    })
}

/// Compliance magnitude: analytic curves and co-simulated points.
pub(super) fn compliance_figure(
    config: &Config,
    results: &Results,
    path: &Path,
) -> Result<(), PaperError> {
    let (x, y) = ((0.03, 10.0), (0.005, 1.5));
    svg(path, (900, 600), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(
                "Compliance |theta/tau_ext|: analytic (lines), co-simulated (markers)",
                ("sans-serif", 18),
            )
            .margin(10)
            .margin_right(30)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d((x.0..x.1).log_scale(), (y.0..y.1).log_scale())
            .map_err(s)?;
        chart
            .configure_mesh()
            .x_desc("frequency of tau_ext [Hz]")
            .y_desc("|theta/tau_ext| [rad/(N m)]")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(s)?;
        let lines: Vec<Line> = config
            .compliance_controllers
            .iter()
            .zip(&results.compliance_curves)
            .map(|(&c, b)| {
                let pts = b
                    .freq
                    .iter()
                    .zip(&b.mag)
                    .filter(|(&f, &m)| f >= x.0 && f <= x.1 && m >= y.0 && m <= y.1)
                    .map(|(&f, &m)| (f, m))
                    .collect();
                Line::new(&format!("{} (analytic)", c.label()), colour(c), pts)
            })
            .collect();
        draw_lines(&mut chart, &lines)?;
        let rigid: Vec<(f64, f64, RGBColor)> = results
            .compliance
            .iter()
            .map(|r| (r.freq, r.linear.compliance, colour(r.controller)))
            .collect();
        chart
            .draw_series(
                rigid
                    .iter()
                    .map(|&(f, m, c)| Circle::new((f, m), 5, ShapeStyle::from(&c).filled())),
            )
            .map_err(s)?
            .label("co-simulated, rigid plant: theta")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, ShapeStyle::from(&BLACK).filled()));
        let nonlinear: Vec<(f64, f64, f64, RGBColor)> = results
            .compliance
            .iter()
            .filter_map(|r| {
                r.nonlinear.as_ref().map(|n| {
                    (
                        r.freq,
                        n.compliance,
                        n.compliance_link,
                        colour(r.controller),
                    )
                })
            })
            .collect();
        if !nonlinear.is_empty() {
            chart
                .draw_series(nonlinear.iter().map(|&(f, m, _, c)| {
                    TriangleMarker::new((f, m), 7, ShapeStyle::from(&c).stroke_width(2))
                }))
                .map_err(s)?
                .label("co-simulated, two-inertia plant: theta")
                .legend(|(x, y)| {
                    TriangleMarker::new((x + 10, y), 7, ShapeStyle::from(&BLACK).stroke_width(2))
                });
            chart
                .draw_series(nonlinear.iter().map(|&(f, _, l, c)| {
                    Cross::new((f, l), 5, ShapeStyle::from(&c).stroke_width(2))
                }))
                .map_err(s)?
                .label("co-simulated, two-inertia plant: theta_link")
                .legend(|(x, y)| {
                    Cross::new((x + 10, y), 5, ShapeStyle::from(&BLACK).stroke_width(2))
                });
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    })
}

/// The two-inertia plant's best linear approximation from the multisine, its single-sine
/// compliance, and the analytic curves, one panel per controller.
pub(super) fn multisine_figure(
    config: &Config,
    results: &Results,
    m: &MultisineResults,
    path: &Path,
) -> Result<(), PaperError> {
    let controllers: Vec<QMode> = config.compliance_controllers.clone();
    let cols = 2usize;
    let rows_n = controllers.len().div_ceil(cols).max(1);
    svg(path, (1100, 420 * rows_n as u32 + 40), |root| {
        let root = root
            .titled(
                "Two-inertia plant: multisine BLA (circles), single sines (triangles), analytic |Y/D| (lines)",
                ("sans-serif", 18),
            )
            .map_err(s)?;
        let areas = root.split_evenly((rows_n, cols));
        for (&c, area) in controllers.iter().zip(&areas) {
            let bla: Vec<(f64, f64)> = m
                .rows
                .iter()
                .filter(|r| r.run.spec.controller == c && r.run.spec.plant == PlantKind::TwoInertia)
                .flat_map(|r| r.run.estimate.lines.iter().map(|l| (l.freq, l.mag)))
                .collect();
            let sampled: Vec<(f64, f64)> = m
                .rows
                .iter()
                .filter(|r| r.run.spec.controller == c && r.run.spec.plant == PlantKind::TwoInertia)
                .flat_map(|r| {
                    r.run
                        .estimate
                        .lines
                        .iter()
                        .zip(&r.analytic)
                        .map(|(l, a)| (l.freq, a.discrete.mag))
                })
                .collect();
            let continuous: Vec<(f64, f64)> = config
                .compliance_controllers
                .iter()
                .zip(&results.compliance_curves)
                .filter(|(k, _)| **k == c)
                .flat_map(|(_, b)| {
                    b.freq
                        .iter()
                        .zip(&b.mag)
                        .filter(|(f, _)| **f >= 0.03 && **f <= 15.0)
                        .map(|(f, v)| (*f, *v))
                        .collect::<Vec<_>>()
                })
                .collect();
            let single: Vec<(f64, f64)> = results
                .compliance
                .iter()
                .filter(|r| r.controller == c)
                .filter_map(|r| r.nonlinear.as_ref().map(|n| (r.freq, n.compliance)))
                .collect();
            let all: Vec<f64> = bla
                .iter()
                .chain(&continuous)
                .chain(&single)
                .map(|p| p.1)
                .filter(|v| *v > 0.0 && v.is_finite())
                .collect();
            let lo = all.iter().copied().fold(f64::INFINITY, f64::min) * 0.7;
            let hi = all.iter().copied().fold(0.0, f64::max) * 1.4;
            let mut chart = ChartBuilder::on(area)
                .caption(c.label(), ("sans-serif", 16))
                .margin(10)
                .margin_right(25)
                .x_label_area_size(40)
                .y_label_area_size(65)
                .build_cartesian_2d((0.03..15.0).log_scale(), (lo..hi).log_scale())
                .map_err(s)?;
            chart
                .configure_mesh()
                .x_desc("frequency [Hz]")
                .y_desc("|theta/tau_ext| [rad/(N m)]")
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(s)?;
            let lines = vec![
                Line::new("analytic, continuous", GREY, continuous),
                Line::new("analytic, sampled (at the lines)", colour(c), sampled).dashed(),
            ];
            draw_lines(&mut chart, &lines)?;
            let col = colour(c);
            chart
                .draw_series(
                    bla.iter()
                        .map(|&p| Circle::new(p, 4, ShapeStyle::from(&col).filled())),
                )
                .map_err(s)?
                .label("multisine BLA")
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, ShapeStyle::from(&col).filled()));
            chart
                .draw_series(
                    single.iter().map(|&p| {
                        TriangleMarker::new(p, 7, ShapeStyle::from(&BLACK).stroke_width(2))
                    }),
                )
                .map_err(s)?
                .label("single sine")
                .legend(|(x, y)| {
                    TriangleMarker::new((x + 10, y), 7, ShapeStyle::from(&BLACK).stroke_width(2))
                });
            legend(&mut chart, SeriesLabelPosition::LowerLeft)?;
        }
        Ok(())
    })
}
