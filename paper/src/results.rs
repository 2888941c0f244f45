//! Everything the pipeline computes, as typed values: one row type per table, the analytic map,
//! the multisine identification, the findings, the timings, and [`Results`], which holds them all.
//!
//! Why a module of its own: the tables ([`crate::tables`]), the checks ([`crate::checks`]), the
//! findings ([`crate::findings`]), the report ([`crate::report`]), the plots and the generated block of `docs/paper.md`
//! all read these types, and none of them needs to know how the pipeline filled them.

use std::path::PathBuf;
use std::time::Duration;

use fsic::analysis::{LoopDelay, StabilityRange};
use fsic::QMode;

use crate::analytic::{Bode, HinfRow, Pair, StabilityRanges, TrackingAnalytic};
use crate::cases::{ControllerDefaults, PlantDefaults};
use crate::checks::Check;
use crate::experiments::{ComplianceRun, MultisineRun, StabilityRun, TrackingRun};
use crate::findings::{self, Attribution, FeedforwardEffect, MapOutcome};
use crate::multisine::Multisine;

/// Table 1, one row: a controller at one frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct ComplianceRow {
    /// Controller.
    pub controller: QMode,
    /// Hz.
    pub freq: f64,
    /// `|Y/D|` continuous and sampled.
    pub analytic: Pair,
    /// Co-simulated on the rigid linear plant.
    pub linear: ComplianceRun,
    /// Co-simulated on the two-inertia plant, if run.
    pub nonlinear: Option<ComplianceRun>,
    /// Co-simulated on the two-inertia plant with one nonlinearity taken out at a time, if
    /// run ([`crate::experiments::PlantKind::ATTRIBUTION`] order).
    pub attribution: Vec<ComplianceRun>,
}

impl ComplianceRow {
    /// `linear / sampled analytic - 1`.
    pub fn rel_diff_discrete(&self) -> f64 {
        self.linear.compliance / self.analytic.discrete.mag - 1.0
    }

    /// `linear / continuous analytic - 1`.
    pub fn rel_diff_continuous(&self) -> f64 {
        self.linear.compliance / self.analytic.continuous.mag - 1.0
    }
}

/// Table 2, one row.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingRow {
    /// The analysis.
    pub analytic: TrackingAnalytic,
    /// The co-simulation.
    pub run: TrackingRun,
}

impl TrackingRow {
    /// Analytic RMS error of the sampled loop, `|E/R| A/sqrt(2)`.
    pub fn analytic_rms(&self, amplitude: f64, discrete: bool) -> f64 {
        let e = if discrete {
            self.analytic.error.discrete.mag
        } else {
            self.analytic.error.continuous.mag
        };
        e * amplitude / std::f64::consts::SQRT_2
    }
}

/// Table 3, one row: a controller under one master algorithm.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityRow {
    /// Controller.
    pub controller: QMode,
    /// Master algorithm.
    pub algorithm: LoopDelay,
    /// All analytic ranges of the controller.
    pub ranges: StabilityRanges,
    /// The confirming runs at 0.9x and 1.1x of each boundary.
    pub runs: Vec<StabilityRun>,
    /// The critical mode at the lower boundary: `(|z|, frequency in Hz)`.
    pub lower_mode: Option<(f64, f64)>,
    /// The critical mode at the upper boundary.
    pub upper_mode: Option<(f64, f64)>,
    /// Steps per e-fold of the critical mode at 0.9x and 1.1x of the upper boundary,
    /// `1/|ln |z||`.
    pub upper_efold_steps: Option<(f64, f64)>,
}

/// Table 4, one row.
#[derive(Debug, Clone, PartialEq)]
pub struct HinfTableRow {
    /// Controller.
    pub controller: QMode,
    /// The norms.
    pub norms: HinfRow,
}

/// Boundary lines of the stability map at one `B/B_n`; a criterion that already fails at
/// `J = J_n` has no range (`None`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapLine {
    /// `B/B_n`.
    pub b_ratio: f64,
    /// Sampled loop, Gauss-Seidel.
    pub gauss_seidel: Option<StabilityRange>,
    /// Sampled loop, Jacobi.
    pub jacobi: Option<StabilityRange>,
    /// Small-gain condition.
    pub small_gain: Option<StabilityRange>,
}

/// The analytic stability map of one controller.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPanel {
    /// Controller.
    pub controller: QMode,
    /// Cell edges along `J/J_n`.
    pub j_edges: Vec<f64>,
    /// Cell edges along `B/B_n`.
    pub b_edges: Vec<f64>,
    /// `[b cell][j cell]`: (stable under Gauss-Seidel, stable under Jacobi), at cell centres.
    pub cells: Vec<Vec<(bool, bool)>>,
    /// Boundary lines, by increasing `B/B_n`.
    pub lines: Vec<MapLine>,
}

/// A co-simulated point of the stability map, against the sampled-loop analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPoint {
    /// The run.
    pub run: StabilityRun,
    /// `|J/J_boundary - 1|` to the nearest boundary of the sampled loop under the run's
    /// master at the run's `B` (`None`: the analysis finds none).
    pub boundary_distance: Option<f64>,
    /// The comparison.
    pub outcome: MapOutcome,
}

/// One controller on one plant under the multisine, with the analysis at its lines.
#[derive(Debug, Clone, PartialEq)]
pub struct MultisineRow {
    /// The run.
    pub run: MultisineRun,
    /// The compliance `|Y/D|` at each line, continuous and sampled.
    pub analytic: Vec<Pair>,
}

impl MultisineRow {
    /// `(largest |mag/sampled - 1|, largest |phase - sampled| in degrees)` over the lines.
    pub fn worst_vs_sampled(&self) -> (f64, f64) {
        self.run.estimate.lines.iter().zip(&self.analytic).fold(
            (0.0f64, 0.0f64),
            |(m, p), (l, a)| {
                (
                    m.max((l.mag / a.discrete.mag - 1.0).abs()),
                    p.max(crate::fit::wrap_deg(l.phase_deg - a.discrete.phase_deg).abs()),
                )
            },
        )
    }
}

/// The frequency-response identification.
#[derive(Debug, Clone, PartialEq)]
pub struct MultisineResults {
    /// The multisine.
    pub design: Multisine,
    /// Its crest factor as the plant receives it (the 1 kHz samples of one period).
    pub crest_sampled: f64,
    /// The slowest closed-loop time constant of each controller on the nominal rigid plant
    /// (sampled loop, Gauss-Seidel), s.
    pub slowest: Vec<(QMode, f64)>,
    /// Settling time before the fit, s.
    pub settle: f64,
    /// Whole periods fitted.
    pub periods: usize,
    /// One row per controller and plant.
    pub rows: Vec<MultisineRow>,
}

/// The attribution of one two-inertia compliance value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttributionRow {
    /// Controller.
    pub controller: QMode,
    /// Hz.
    pub freq: f64,
    /// The verdict and its numbers.
    pub attribution: Attribution,
}

/// The stuck fraction of one two-inertia compliance run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StickRow {
    /// Controller.
    pub controller: QMode,
    /// Hz.
    pub freq: f64,
    /// Fraction of the fit window with the link stuck.
    pub stuck_fraction: f64,
}

impl StickRow {
    /// Stick-slip holds ([`findings::STICK_THRESHOLD`]).
    pub fn sticks(&self) -> bool {
        findings::sticks(self.stuck_fraction)
    }
}

/// The findings the report states, computed from the runs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Findings {
    /// Friction or backlash, per two-inertia compliance value with all three variants run.
    pub attribution: Vec<AttributionRow>,
    /// Stick-slip, per two-inertia compliance run.
    pub stick_slip: Vec<StickRow>,
    /// The feedforward's effect at each tracking inertia.
    pub feedforward: Vec<FeedforwardEffect>,
}

/// Wall-clock times of the phases.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Timings {
    /// Analytic tables, curves and map.
    pub analysis: Duration,
    /// All co-simulations.
    pub cosim: Duration,
    /// Tables, CSV files, plots and report.
    pub output: Duration,
    /// Number of co-simulation runs.
    pub runs: usize,
    /// How many times an FMU was unpacked and loaded for them (once per FMU).
    pub fmu_loads: usize,
    /// Simulated seconds over all runs.
    pub simulated: f64,
}

/// Everything computed.
#[derive(Debug, Clone, PartialEq)]
pub struct Results {
    /// Table 1.
    pub compliance: Vec<ComplianceRow>,
    /// Table 2.
    pub tracking: Vec<TrackingRow>,
    /// Table 3.
    pub stability: Vec<StabilityRow>,
    /// The co-simulated map points (besides the confirmations).
    pub map_runs: Vec<MapPoint>,
    /// The analytic map.
    pub map: Vec<MapPanel>,
    /// Table 4.
    pub hinf: Vec<HinfTableRow>,
    /// Fig. 4 curves.
    pub q_filters: Vec<Bode>,
    /// Fig. 5 curves.
    pub sensitivities: Vec<Bode>,
    /// Fig. 7 curves.
    pub complementary: Vec<Bode>,
    /// Analytic compliance curves.
    pub compliance_curves: Vec<Bode>,
    /// The two-inertia plant's friction and backlash, from its model description (when the
    /// two-inertia plant was run).
    pub plant_defaults: Option<PlantDefaults>,
    /// The controller's parameters, from the controller FMU's model description.
    pub controller_defaults: ControllerDefaults,
    /// The frequency-response identification, if run.
    pub multisine: Option<MultisineResults>,
    /// The findings.
    pub findings: Findings,
    /// The checks; the job fails when one fails.
    pub checks: Vec<Check>,
    /// The phases' times.
    pub timings: Timings,
    /// Every file written, relative to the output directory.
    pub files: Vec<PathBuf>,
}
