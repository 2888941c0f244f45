//! The stability map over `J/J_n` and `B/B_n`: the analytic cells and boundary lines of each
//! controller, computed in pieces over the workers, and the co-simulated points placed against
//! the boundaries of the sampled loop.

use fsic::analysis::{self, AnalysisError, Criterion, LoopDelay, StabilityRange};
use fsic::QMode;

use super::bar;
use crate::analytic;
use crate::cases::{log_space, Config, ControllerCase};
use crate::cosim::run_parallel;
use crate::error::PaperError;
use crate::experiments::{StabilityRun, Verdict};
use crate::findings;
use crate::results::{MapLine, MapPanel, MapPoint};

/// One piece of the analytic map.
#[derive(Debug, Clone, Copy)]
enum MapJob {
    /// A row of cells at one `B/B_n` cell.
    Row(QMode, usize),
    /// The boundary lines at one `B/B_n`.
    Line(QMode, f64),
}

enum MapPiece {
    Row(Vec<(bool, bool)>),
    Line(MapLine),
}

fn range_or_none(
    c: QMode,
    b_ratio: f64,
    criterion: Criterion,
) -> Result<Option<StabilityRange>, PaperError> {
    let p = c.params(true);
    match analysis::inertia_stability_range(&p, b_ratio * p.bn, criterion) {
        Ok(r) => Ok(Some(r)),
        Err(AnalysisError::NominalUnstable) => Ok(None),
        Err(e) => Err(PaperError::analysis(
            format!("{} map at B/B_n = {b_ratio} ({criterion:?})", c.label()),
            e,
        )),
    }
}

fn map_piece(config: &Config, job: MapJob) -> Result<MapPiece, PaperError> {
    let m = &config.map;
    match job {
        MapJob::Row(c, bi) => {
            let j_edges = log_space(m.j_range.0, m.j_range.1, m.j_cells + 1);
            let b_edges = log_space(m.b_range.0, m.b_range.1, m.b_cells + 1);
            let b = (b_edges[bi] * b_edges[bi + 1]).sqrt();
            let mut row = Vec::with_capacity(m.j_cells);
            for w in j_edges.windows(2) {
                let j = (w[0] * w[1]).sqrt();
                row.push((
                    analytic::discrete_stable(c, j, b, LoopDelay::GaussSeidel)?,
                    analytic::discrete_stable(c, j, b, LoopDelay::Jacobi)?,
                ));
            }
            Ok(MapPiece::Row(row))
        }
        MapJob::Line(c, b) => Ok(MapPiece::Line(MapLine {
            b_ratio: b,
            gauss_seidel: range_or_none(c, b, Criterion::Discrete(LoopDelay::GaussSeidel))?,
            jacobi: range_or_none(c, b, Criterion::Discrete(LoopDelay::Jacobi))?,
            small_gain: range_or_none(c, b, Criterion::SmallGain)?,
        })),
    }
}

/// The analytic stability maps, computed in pieces over the workers.
pub(super) fn stability_maps(config: &Config) -> Result<Vec<MapPanel>, PaperError> {
    let m = &config.map;
    let b_lines = log_space(m.b_range.0, m.b_range.1, m.b_lines);
    let mut jobs = Vec::new();
    for &c in &config.stability_controllers {
        jobs.extend(b_lines.iter().map(|&b| MapJob::Line(c, b)));
        jobs.extend((0..m.b_cells).map(|bi| MapJob::Row(c, bi)));
    }
    let bar = bar(config, jobs.len(), "analysis");
    let pieces = run_parallel(&jobs, config.workers, &bar, |&job| map_piece(config, job));
    bar.finish();
    let mut panels: Vec<MapPanel> = config
        .stability_controllers
        .iter()
        .map(|&c| MapPanel {
            controller: c,
            j_edges: log_space(m.j_range.0, m.j_range.1, m.j_cells + 1),
            b_edges: log_space(m.b_range.0, m.b_range.1, m.b_cells + 1),
            cells: Vec::new(),
            lines: Vec::new(),
        })
        .collect();
    for (job, piece) in jobs.iter().zip(pieces) {
        let c = match job {
            MapJob::Row(c, _) | MapJob::Line(c, _) => *c,
        };
        let Some(panel) = panels.iter_mut().find(|p| p.controller == c) else {
            continue;
        };
        // Jobs are listed in increasing B within each controller, so pushing keeps the order.
        match piece? {
            MapPiece::Row(row) => panel.cells.push(row),
            MapPiece::Line(line) => panel.lines.push(line),
        }
    }
    Ok(panels)
}

/// Places a map run against the boundaries of the sampled loop at its `B`.
pub(super) fn map_point(run: StabilityRun) -> Result<MapPoint, PaperError> {
    let s = &run.spec;
    let range = range_or_none(s.controller, s.b_ratio, Criterion::Discrete(s.algorithm))?;
    let boundary_distance = range.and_then(|r| {
        [r.lower, r.upper]
            .into_iter()
            .flatten()
            .map(|b| (s.j_ratio / b - 1.0).abs())
            .min_by(f64::total_cmp)
    });
    let decided = match run.verdict {
        Verdict::Stable => Some(true),
        Verdict::Unstable => Some(false),
        Verdict::Undecided => None,
    };
    let outcome = findings::map_outcome(decided, s.expected_stable, boundary_distance);
    Ok(MapPoint {
        run,
        boundary_distance,
        outcome,
    })
}
