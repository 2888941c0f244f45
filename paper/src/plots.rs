//! The SVG figures, drawn with plotters' SVG backend.
//!
//! plotters is built without its font features: the SVG backend writes `<text>` elements and
//! leaves the glyphs to the viewer, so no system font library is needed; label sizes are
//! estimated. Every figure is drawn from the same [`Results`] the tables come from, and each
//! has a CSV file with the same numbers (written by [`crate::report`]).

use std::path::{Path, PathBuf};

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use fsic::QMode;

use crate::cases::{Config, FIGURES};
use crate::error::PaperError;
use crate::experiments::{PlantKind, Series, StabilityRun, Verdict};
use crate::pipeline::{MapPanel, Results, BODE_RANGE};

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// The colour of a controller in every figure.
pub fn colour(c: QMode) -> RGBColor {
    match c {
        QMode::None => RGBColor(0, 0, 0),
        QMode::Conventional => RGBColor(31, 119, 180),
        QMode::ImpedanceShaping => RGBColor(214, 39, 40),
        QMode::Fspac => RGBColor(44, 160, 44),
    }
}

const GREY: RGBColor = RGBColor(110, 110, 110);
const VIOLET: RGBColor = RGBColor(120, 40, 160);

/// A curve of a panel.
struct Line {
    name: String,
    colour: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

impl Line {
    fn new(name: &str, colour: RGBColor, points: Vec<(f64, f64)>) -> Line {
        Line {
            name: name.to_string(),
            colour,
            dashed: false,
            points,
        }
    }

    fn dashed(mut self) -> Line {
        self.dashed = true;
        self
    }
}

fn plot_err(path: &Path) -> impl Fn(String) -> PaperError + '_ {
    move |message| PaperError::Plot {
        path: path.to_path_buf(),
        message,
    }
}

fn s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Draws `lines` into a chart with any coordinate types whose values are `f64`.
fn draw_lines<'a, 'b: 'a, X, Y>(
    chart: &mut ChartContext<'a, SVGBackend<'b>, Cartesian2d<X, Y>>,
    lines: &[Line],
) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for l in lines {
        let style = ShapeStyle::from(&l.colour).stroke_width(2);
        let colour = l.colour;
        let dashed = l.dashed;
        let legend = move |(x, y): (i32, i32)| {
            let style = ShapeStyle::from(&colour).stroke_width(2);
            // Two segments: with a gap for a dashed line, touching for a solid one.
            let (a, b) = if dashed { (7, 12) } else { (10, 10) };
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (a, 0)], style)
                + PathElement::new(vec![(b, 0), (20, 0)], style)
        };
        if l.dashed {
            chart
                .draw_series(DashedLineSeries::new(l.points.iter().copied(), 6, 4, style))
                .map_err(s)?
                .label(l.name.clone())
                .legend(legend);
        } else {
            chart
                .draw_series(LineSeries::new(l.points.iter().copied(), style))
                .map_err(s)?
                .label(l.name.clone())
                .legend(legend);
        }
    }
    Ok(())
}

fn legend<'a, 'b: 'a, X, Y>(
    chart: &mut ChartContext<'a, SVGBackend<'b>, Cartesian2d<X, Y>>,
    position: SeriesLabelPosition,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(GREY)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(s)
}

/// A panel with a log frequency axis and a linear y axis.
#[allow(clippy::too_many_arguments)]
fn log_x_panel(
    area: &Area<'_>,
    title: &str,
    x: (f64, f64),
    y: (f64, f64),
    x_desc: &str,
    y_desc: &str,
    lines: &[Line],
    position: SeriesLabelPosition,
) -> Result<(), String> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .margin_right(30)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d((x.0..x.1).log_scale(), y.0..y.1)
        .map_err(s)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(s)?;
    draw_lines(&mut chart, lines)?;
    legend(&mut chart, position)
}

fn db(x: f64) -> f64 {
    20.0 * x.log10()
}

fn bode_lines(curves: &[crate::analytic::Bode], colours: &[RGBColor], phase: bool) -> Vec<Line> {
    curves
        .iter()
        .zip(colours)
        .map(|(b, &c)| {
            let pts = b
                .freq
                .iter()
                .zip(if phase { &b.phase_deg } else { &b.mag })
                .map(|(&f, &v)| (f, if phase { v } else { db(v) }))
                .collect();
            Line::new(&b.name, c, pts)
        })
        .collect()
}

fn y_range(lines: &[Line], pad: f64) -> (f64, f64) {
    let (lo, hi) = lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    let span = (hi - lo).max(1e-12);
    (lo - pad * span, hi + pad * span)
}

fn svg(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> Result<(), String>,
) -> Result<(), PaperError> {
    let root = SVGBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(s).map_err(plot_err(path))?;
    draw(&root).map_err(plot_err(path))?;
    root.present().map_err(s).map_err(plot_err(path))
}

/// Paper Fig. 4.
fn fig4(results: &Results, path: &Path) -> Result<(), PaperError> {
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
fn magnitude_figure(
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
fn compliance_figure(config: &Config, results: &Results, path: &Path) -> Result<(), PaperError> {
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
fn fig9(config: &Config, results: &Results, path: &Path) -> Result<(), PaperError> {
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
fn fig10(config: &Config, results: &Results, path: &Path, error: bool) -> Result<(), PaperError> {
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

const MAP_BOTH: RGBColor = RGBColor(200, 235, 200);
const MAP_GS_ONLY: RGBColor = RGBColor(250, 225, 150);
const MAP_JACOBI_ONLY: RGBColor = RGBColor(180, 200, 240);
const MAP_NEITHER: RGBColor = RGBColor(245, 205, 205);
const SMALL_GAIN: RGBColor = RGBColor(31, 119, 180);

type Pick = fn(&crate::pipeline::MapLine) -> Option<f64>;

/// The boundary curves of a map: (colour, dashed, lower-bound picker, upper-bound picker).
const MAP_CRITERIA: [(&str, RGBColor, bool, Pick, Pick); 3] = [
    (
        "analytic boundary, Gauss-Seidel",
        BLACK,
        false,
        |l| l.gauss_seidel.and_then(|r| r.lower),
        |l| l.gauss_seidel.and_then(|r| r.upper),
    ),
    (
        "analytic boundary, Jacobi",
        VIOLET,
        true,
        |l| l.jacobi.and_then(|r| r.lower),
        |l| l.jacobi.and_then(|r| r.upper),
    ),
    (
        "small-gain bound (sufficient)",
        SMALL_GAIN,
        false,
        |l| l.small_gain.and_then(|r| r.lower),
        |l| l.small_gain.and_then(|r| r.upper),
    ),
];

/// Gauss-Seidel verdicts are drawn just above the point's `B`, Jacobi just below.
const MAP_OFFSET: f64 = 1.07;

fn verdict_marker<DB: DrawingBackend>(
    at: (f64, f64),
    verdict: Verdict,
    c: RGBColor,
) -> DynElement<'static, DB, (f64, f64)> {
    match verdict {
        Verdict::Stable => Circle::new(at, 5, ShapeStyle::from(&c).filled()).into_dyn(),
        Verdict::Unstable => Cross::new(at, 5, ShapeStyle::from(&c).stroke_width(2)).into_dyn(),
        Verdict::Undecided => Circle::new(at, 5, ShapeStyle::from(&c).stroke_width(1)).into_dyn(),
    }
}

fn map_panel(
    area: &Area<'_>,
    panel: &MapPanel,
    runs: &[&StabilityRun],
    config: &Config,
) -> Result<(), String> {
    let m = &config.map;
    let mut chart = ChartBuilder::on(area)
        .caption(panel.controller.label(), ("sans-serif", 18))
        .margin(10)
        .margin_right(30)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(
            (m.j_range.0..m.j_range.1).log_scale(),
            (m.b_range.0..m.b_range.1).log_scale(),
        )
        .map_err(s)?;
    for (bi, row) in panel.cells.iter().enumerate() {
        for (ji, &(gs, jac)) in row.iter().enumerate() {
            let fill = match (gs, jac) {
                (true, true) => MAP_BOTH,
                (true, false) => MAP_GS_ONLY,
                (false, true) => MAP_JACOBI_ONLY,
                (false, false) => MAP_NEITHER,
            };
            let (j0, j1) = (panel.j_edges[ji], panel.j_edges[ji + 1]);
            let (b0, b1) = (panel.b_edges[bi], panel.b_edges[bi + 1]);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(j0, b0), (j1, b1)],
                    ShapeStyle::from(&fill).filled(),
                )))
                .map_err(s)?;
        }
    }
    chart
        .configure_mesh()
        .x_desc("J / J_n")
        .y_desc("B / B_n")
        .label_style(("sans-serif", 13))
        .light_line_style(TRANSPARENT)
        .draw()
        .map_err(s)?;
    // Each criterion's lower and upper bound as functions of B.
    for (_, c, dashed, lower, upper) in MAP_CRITERIA {
        for pick in [lower, upper] {
            let pts: Vec<(f64, f64)> = panel
                .lines
                .iter()
                .filter_map(|l| pick(l).map(|j| (j, l.b_ratio)))
                .filter(|(j, _)| *j >= m.j_range.0 && *j <= m.j_range.1)
                .collect();
            if pts.len() < 2 {
                continue;
            }
            let style = ShapeStyle::from(&c).stroke_width(2);
            if dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts, 6, 4, style))
                    .map_err(s)?;
            } else {
                chart.draw_series(LineSeries::new(pts, style)).map_err(s)?;
            }
        }
    }
    for (alg, y, c) in [
        (fsic::analysis::LoopDelay::GaussSeidel, MAP_OFFSET, BLACK),
        (fsic::analysis::LoopDelay::Jacobi, 1.0 / MAP_OFFSET, VIOLET),
    ] {
        chart
            .draw_series(
                runs.iter()
                    .filter(|r| r.spec.algorithm == alg)
                    .map(|r| verdict_marker((r.spec.j_ratio, r.spec.b_ratio * y), r.verdict, c)),
            )
            .map_err(s)?;
    }
    Ok(())
}

/// The legend of the stability map, drawn below the panels so that it hides nothing.
fn map_legend(area: &Area<'_>) -> Result<(), String> {
    let text = |t: &str, x: i32, y: i32| Text::new(t.to_string(), (x, y - 7), ("sans-serif", 14));
    let mut x = 20;
    let y = 22;
    for (name, fill) in [
        ("stable under both masters", MAP_BOTH),
        ("Gauss-Seidel only", MAP_GS_ONLY),
        ("Jacobi only", MAP_JACOBI_ONLY),
        ("unstable under both", MAP_NEITHER),
    ] {
        area.draw(&Rectangle::new(
            [(x, y - 8), (x + 22, y + 8)],
            ShapeStyle::from(&fill).filled(),
        ))
        .map_err(s)?;
        area.draw(&text(name, x + 30, y)).map_err(s)?;
        x += 60 + 9 * name.len() as i32;
    }
    let mut x = 20;
    let y = 52;
    for (name, c, dashed, _, _) in MAP_CRITERIA {
        let style = ShapeStyle::from(&c).stroke_width(2);
        if dashed {
            for k in 0..3 {
                area.draw(&PathElement::new(
                    vec![(x + 9 * k, y), (x + 9 * k + 5, y)],
                    style,
                ))
                .map_err(s)?;
            }
        } else {
            area.draw(&PathElement::new(vec![(x, y), (x + 24, y)], style))
                .map_err(s)?;
        }
        area.draw(&text(name, x + 32, y)).map_err(s)?;
        x += 60 + 9 * name.len() as i32;
    }
    let y = 82;
    let mut x = 20;
    for (name, c) in [
        (
            "co-simulated, Gauss-Seidel (drawn just above its B):",
            BLACK,
        ),
        ("Jacobi (below):", VIOLET),
    ] {
        area.draw(&text(name, x, y)).map_err(s)?;
        x += 20 + 8 * name.len() as i32;
        for (v, label) in [
            (Verdict::Stable, "stable"),
            (Verdict::Unstable, "unstable"),
            (Verdict::Undecided, "undecided"),
        ] {
            let marker = match v {
                Verdict::Stable => Circle::new((x, y), 5, ShapeStyle::from(&c).filled()).into_dyn(),
                Verdict::Unstable => {
                    Cross::new((x, y), 5, ShapeStyle::from(&c).stroke_width(2)).into_dyn()
                }
                Verdict::Undecided => {
                    Circle::new((x, y), 5, ShapeStyle::from(&c).stroke_width(1)).into_dyn()
                }
            };
            area.draw(&marker).map_err(s)?;
            area.draw(&text(label, x + 10, y)).map_err(s)?;
            x += 30 + 9 * label.len() as i32;
        }
        x += 20;
    }
    Ok(())
}

/// The stability map over `J/J_n` and `B/B_n`.
fn stability_map(config: &Config, results: &Results, path: &Path) -> Result<(), PaperError> {
    let n = results.map.len().max(1) as u32;
    svg(path, (620 * n, 700), |root| {
        let root = root
            .titled(
                "Stability of the sampled loop over the plant's J/J_n and B/B_n",
                ("sans-serif", 20),
            )
            .map_err(s)?;
        let (panels, legend_area) = root.split_vertically(560);
        let areas = panels.split_evenly((1, n as usize));
        for (panel, area) in results.map.iter().zip(&areas) {
            let runs: Vec<&StabilityRun> = results
                .stability
                .iter()
                .flat_map(|r| r.runs.iter())
                .chain(results.map_runs.iter().map(|p| &p.run))
                .filter(|r| r.spec.controller == panel.controller)
                .collect();
            map_panel(area, panel, &runs, config)?;
        }
        map_legend(&legend_area)
    })
}

/// The two-inertia plant's best linear approximation from the multisine, its single-sine
/// compliance, and the analytic curves, one panel per controller.
fn multisine_figure(
    config: &Config,
    results: &Results,
    m: &crate::pipeline::MultisineResults,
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

/// Draws every figure into `out`; returns the files, relative to `out`.
pub fn write_all(
    config: &Config,
    results: &Results,
    out: &Path,
) -> Result<Vec<PathBuf>, PaperError> {
    let mut files = Vec::new();
    let mut file = |name: &str| {
        files.push(PathBuf::from(name));
        out.join(name)
    };
    fig4(results, &file("fig4_q_filters.svg"))?;
    magnitude_figure(
        "Fig. 5: sensitivity functions",
        &results.sensitivities,
        (-120.0, 10.0),
        "|S| [dB]",
        None,
        &file("fig5_sensitivity.svg"),
    )?;
    magnitude_figure(
        "Fig. 7: complementary sensitivity functions",
        &results.complementary,
        (-20.0, 3.0),
        "|T| [dB]",
        Some((0.8, 1.1)),
        &file("fig7_complementary.svg"),
    )?;
    compliance_figure(config, results, &file("compliance.svg"))?;
    fig9(config, results, &file("fig9_compliance_time.svg"))?;
    fig10(config, results, &file("fig10_tracking_time.svg"), false)?;
    fig10(config, results, &file("fig10_tracking_error.svg"), true)?;
    stability_map(config, results, &file("stability_map.svg"))?;
    if let Some(m) = &results.multisine {
        if m.rows
            .iter()
            .any(|r| r.run.spec.plant == PlantKind::TwoInertia)
        {
            multisine_figure(config, results, m, &file("multisine_two_inertia.svg"))?;
        }
    }
    Ok(files)
}
