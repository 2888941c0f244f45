//! The stability map over `J/J_n` and `B/B_n`: the analytic cells and boundaries of each
//! controller, with the co-simulated verdicts on them.

use std::path::Path;

use plotters::prelude::*;

use super::{s, svg, Area, VIOLET};
use crate::cases::Config;
use crate::error::PaperError;
use crate::experiments::{StabilityRun, Verdict};
use crate::results::{MapLine, MapPanel, Results};

const MAP_BOTH: RGBColor = RGBColor(200, 235, 200);
const MAP_GS_ONLY: RGBColor = RGBColor(250, 225, 150);
const MAP_JACOBI_ONLY: RGBColor = RGBColor(180, 200, 240);
const MAP_NEITHER: RGBColor = RGBColor(245, 205, 205);
const SMALL_GAIN: RGBColor = RGBColor(31, 119, 180);

type Pick = fn(&MapLine) -> Option<f64>;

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

/// The marker of a verdict, at a point of the chart or of the legend.
fn verdict_marker<DB: DrawingBackend, C: Clone + 'static>(
    at: C,
    verdict: Verdict,
    c: RGBColor,
) -> DynElement<'static, DB, C> {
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
            area.draw(&verdict_marker((x, y), v, c)).map_err(s)?;
            area.draw(&text(label, x + 10, y)).map_err(s)?;
            x += 30 + 9 * label.len() as i32;
        }
        x += 20;
    }
    Ok(())
}

/// The stability map over `J/J_n` and `B/B_n`.
pub(super) fn stability_map(
    config: &Config,
    results: &Results,
    path: &Path,
) -> Result<(), PaperError> {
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
