//! The SVG figures, drawn with plotters' SVG backend.
//!
//! plotters is built without its font features: the SVG backend writes `<text>` elements and
//! leaves the glyphs to the viewer, so no system font library is needed; label sizes are
//! estimated. Every figure is drawn from the same [`Results`] the tables come from, and each
//! has a CSV file with the same numbers (written by [`crate::tables`]).
//!
//! This module holds what every figure shares (the controllers' colours, curves, panels, the
//! SVG file) and the list of figures ([`write_all`]); the figures are drawn in `frequency`
//! (Bode plots, compliance, the multisine), `time` (the time series of Figs. 9 and 10) and
//! `map` (the stability map).

mod frequency;
mod map;
mod time;

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use fsic::QMode;

use crate::cases::Config;
use crate::error::PaperError;
use crate::experiments::PlantKind;
use crate::results::Results;

pub(super) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// The colour of a controller in every figure.
pub fn colour(c: QMode) -> RGBColor {
    match c {
        QMode::None => RGBColor(0, 0, 0),
        QMode::Conventional => RGBColor(31, 119, 180),
        QMode::ImpedanceShaping => RGBColor(214, 39, 40),
        QMode::Fspac => RGBColor(44, 160, 44),
    }
}

pub(super) const GREY: RGBColor = RGBColor(110, 110, 110);
pub(super) const VIOLET: RGBColor = RGBColor(120, 40, 160);

/// A curve of a panel.
pub(super) struct Line {
    name: String,
    colour: RGBColor,
    pub(super) dashed: bool,
    pub(super) points: Vec<(f64, f64)>,
}

impl Line {
    pub(super) fn new(name: &str, colour: RGBColor, points: Vec<(f64, f64)>) -> Line {
        Line {
            name: name.to_string(),
            colour,
            dashed: false,
            points,
        }
    }

    pub(super) fn dashed(mut self) -> Line {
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

pub(super) fn s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Draws `lines` into a chart with any coordinate types whose values are `f64`.
pub(super) fn draw_lines<'a, 'b: 'a, X, Y>(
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

pub(super) fn legend<'a, 'b: 'a, X, Y>(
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
pub(super) fn log_x_panel(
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

pub(super) fn bode_lines(
    curves: &[crate::analytic::Bode],
    colours: &[RGBColor],
    phase: bool,
) -> Vec<Line> {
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

pub(super) fn y_range(lines: &[Line], pad: f64) -> (f64, f64) {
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

pub(super) fn svg(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> Result<(), String>,
) -> Result<(), PaperError> {
    let root = SVGBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(s).map_err(plot_err(path))?;
    draw(&root).map_err(plot_err(path))?;
    root.present().map_err(s).map_err(plot_err(path))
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
    frequency::fig4(results, &file("fig4_q_filters.svg"))?;
    frequency::magnitude_figure(
        "Fig. 5: sensitivity functions",
        &results.sensitivities,
        (-120.0, 10.0),
        "|S| [dB]",
        None,
        &file("fig5_sensitivity.svg"),
    )?;
    frequency::magnitude_figure(
        "Fig. 7: complementary sensitivity functions",
        &results.complementary,
        (-20.0, 3.0),
        "|T| [dB]",
        Some((0.8, 1.1)),
        &file("fig7_complementary.svg"),
    )?;
    frequency::compliance_figure(config, results, &file("compliance.svg"))?;
    time::fig9(config, results, &file("fig9_compliance_time.svg"))?;
    time::fig10(config, results, &file("fig10_tracking_time.svg"), false)?;
    time::fig10(config, results, &file("fig10_tracking_error.svg"), true)?;
    map::stability_map(config, results, &file("stability_map.svg"))?;
    if let Some(m) = &results.multisine {
        if m.rows
            .iter()
            .any(|r| r.run.spec.plant == PlantKind::TwoInertia)
        {
            frequency::multisine_figure(config, results, m, &file("multisine_two_inertia.svg"))?;
        }
    }
    Ok(files)
}
