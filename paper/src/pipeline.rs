//! The whole pipeline: analysis, co-simulations, tables, plots and report, as one function of a
//! [`Config`], an FMU directory and an output directory.
//!
//! Order: the analytic side comes first because the stability boundaries it finds decide where
//! the confirming co-simulations are run (0.9x and 1.1x of each boundary). All co-simulations
//! then go into one job list, longest first, over the worker threads, so that two cores stay
//! busy to the end; each worker measures its own run (fit, criterion) and keeps only the
//! numbers and a down-sampled series, so memory does not grow with the number of runs.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use fsic::analysis::{self, AnalysisError, Criterion, LoopDelay, StabilityRange};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use std::sync::Arc;

use crate::analytic::{self, Bode, HinfRow, Pair, StabilityRanges, TrackingAnalytic};
use crate::cases::{log_space, Config, Controller, ControllerDefaults, Fmus, PlantDefaults};
use crate::cosim::{run_case, run_parallel, Case, RunDirs};
use crate::error::PaperError;
use crate::experiments::{
    compliance_case, judge_stability, measure_compliance, measure_multisine, measure_tracking,
    multisine_case, stability_case, tracking_case, ComplianceRun, ComplianceSpec, MultisineRun,
    MultisineSpec, PlantKind, StabilityRole, StabilityRun, StabilitySpec, TrackingRun,
    TrackingSpec, Verdict,
};
use crate::findings::{self, Attribution, Check, FeedforwardEffect, MapOutcome};
use crate::multisine::Multisine;
use cosim::runtime::FmuCache;

/// Frequencies of the Bode plots, Hz.
pub const BODE_RANGE: (f64, f64) = (0.01, 100.0);
/// Points of the Bode plots.
pub const BODE_POINTS: usize = 601;

/// Table 1, one row: a controller at one frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct ComplianceRow {
    /// Controller.
    pub controller: Controller,
    /// Hz.
    pub freq: f64,
    /// `|Y/D|` continuous and sampled.
    pub analytic: Pair,
    /// Co-simulated on the rigid linear plant.
    pub linear: ComplianceRun,
    /// Co-simulated on the two-inertia plant, if run.
    pub nonlinear: Option<ComplianceRun>,
    /// Co-simulated on the two-inertia plant with one nonlinearity taken out at a time, if
    /// run ([`PlantKind::ATTRIBUTION`] order).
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
    pub controller: Controller,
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
    pub controller: Controller,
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
    pub controller: Controller,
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
    pub slowest: Vec<(Controller, f64)>,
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
    pub controller: Controller,
    /// Hz.
    pub freq: f64,
    /// The verdict and its numbers.
    pub attribution: Attribution,
}

/// The stuck fraction of one two-inertia compliance run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StickRow {
    /// Controller.
    pub controller: Controller,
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

fn bar(config: &Config, len: usize, message: &'static str) -> ProgressBar {
    let bar = if config.progress {
        ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    bar.set_length(len as u64);
    let style = ProgressStyle::with_template(
        "{msg:<14} [{bar:40}] {pos}/{len} {elapsed_precise} (ETA {eta})",
    );
    if let Ok(style) = style {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(message);
    bar
}

/// One piece of the analytic map.
#[derive(Debug, Clone, Copy)]
enum MapJob {
    /// A row of cells at one `B/B_n` cell.
    Row(Controller, usize),
    /// The boundary lines at one `B/B_n`.
    Line(Controller, f64),
}

enum MapPiece {
    Row(Vec<(bool, bool)>),
    Line(MapLine),
}

fn range_or_none(
    c: Controller,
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
fn stability_maps(config: &Config) -> Result<Vec<MapPanel>, PaperError> {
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

/// A co-simulation job and what to do with its result.
enum Job {
    Compliance(ComplianceSpec, Case),
    Tracking(TrackingSpec, Case),
    Stability(StabilitySpec, Case),
    Multisine(MultisineSpec, Case),
}

impl Job {
    fn case(&self) -> &Case {
        match self {
            Job::Compliance(_, c)
            | Job::Tracking(_, c)
            | Job::Stability(_, c)
            | Job::Multisine(_, c) => c,
        }
    }

    /// Rough cost in rigid-plant steps (the two-inertia plant integrates each step adaptively,
    /// with more substeps around belt contacts and stick-slip; on average a step costs about
    /// ten rigid steps).
    fn cost(&self) -> f64 {
        let steps = self.case().stop / crate::cosim::STEP;
        match self {
            Job::Compliance(s, _) if s.plant != PlantKind::Rigid => 10.0 * steps,
            Job::Multisine(s, _) if s.plant != PlantKind::Rigid => 10.0 * steps,
            _ => steps,
        }
    }
}

enum Done {
    Compliance(Box<ComplianceRun>),
    Tracking(Box<TrackingRun>),
    Stability(StabilityRun),
    Multisine(Box<MultisineRun>),
}

fn stability_specs(
    config: &Config,
    ranges: &[(Controller, StabilityRanges)],
) -> Result<Vec<StabilitySpec>, PaperError> {
    let mut specs = Vec::new();
    if !config.stability_runs {
        return Ok(specs);
    }
    for &(c, r) in ranges {
        for &alg in &config.stability_algorithms {
            let range = r.discrete(alg);
            for (upper, bound) in [(false, range.lower), (true, range.upper)] {
                let Some(bound) = bound else { continue };
                for factor in [0.9, 1.1] {
                    let j_ratio = factor * bound;
                    specs.push(StabilitySpec {
                        controller: c,
                        algorithm: alg,
                        j_ratio,
                        b_ratio: 1.0,
                        role: StabilityRole::Boundary {
                            upper,
                            bound,
                            factor,
                        },
                        expected_stable: analytic::discrete_stable(c, j_ratio, 1.0, alg)?,
                    });
                }
            }
            for &b_ratio in &config.map.cosim_b_ratios {
                for &j_ratio in &config.map.cosim_ratios {
                    specs.push(StabilitySpec {
                        controller: c,
                        algorithm: alg,
                        j_ratio,
                        b_ratio,
                        role: StabilityRole::Map,
                        expected_stable: analytic::discrete_stable(c, j_ratio, b_ratio, alg)?,
                    });
                }
            }
        }
    }
    Ok(specs)
}

/// Runs everything of `config` on the FMUs in `fmu_dir` and writes `out`.
pub fn run(config: &Config, fmu_dir: &Path, out: &Path) -> Result<Results, PaperError> {
    config.validate()?;
    let fmus = Fmus::in_dir(fmu_dir)?;
    std::fs::create_dir_all(out).map_err(|e| PaperError::io(out, e))?;
    let scenarios = out.join("scenarios");
    std::fs::create_dir_all(&scenarios).map_err(|e| PaperError::io(&scenarios, e))?;
    // Raw result files are large (60 s at 1 kHz per stability run): the numbers come from
    // the in-memory recordings, and a CSV of each run is written only on request.
    let results_dir = if config.keep_runs {
        let dir = out.join("runs");
        std::fs::create_dir_all(&dir).map_err(|e| PaperError::io(&dir, e))?;
        Some(dir)
    } else {
        None
    };
    let dirs = RunDirs {
        scenarios,
        results: results_dir,
    };
    // Each FMU is unpacked and loaded once for all the runs.
    let cache = FmuCache::new();

    // --- analysis ---
    let t0 = Instant::now();
    let bode_f = log_space(BODE_RANGE.0, BODE_RANGE.1, BODE_POINTS);
    let q_filters = analytic::q_filters(&bode_f)?;
    let sensitivities = analytic::sensitivities(&bode_f)?;
    let complementary = analytic::complementary(&bode_f)?;
    let compliance_curves = analytic::compliance_curves(&config.compliance_controllers, &bode_f)?;
    let hinf = Controller::ALL
        .iter()
        .map(|&c| {
            Ok(HinfTableRow {
                controller: c,
                norms: analytic::hinf(c)?,
            })
        })
        .collect::<Result<Vec<_>, PaperError>>()?;
    let map = stability_maps(config)?;
    let ranges: Vec<(Controller, StabilityRanges)> = config
        .stability_controllers
        .iter()
        .map(|&c| Ok((c, analytic::stability_ranges(c, c.params(true).bn)?)))
        .collect::<Result<_, PaperError>>()?;
    let multisine_plan = multisine_plan(config)?;
    let controller_defaults = ControllerDefaults::read(&fmus.controller)?;
    let plant_defaults = if config.nonlinear {
        Some(PlantDefaults::read(&fmus.plant)?)
    } else {
        None
    };
    let analysis_time = t0.elapsed();

    // --- co-simulation ---
    let t1 = Instant::now();
    let mut jobs: Vec<Job> = Vec::new();
    let mut plants = vec![PlantKind::Rigid];
    if config.nonlinear {
        plants.push(PlantKind::TwoInertia);
        if config.attribution {
            plants.extend(PlantKind::ATTRIBUTION);
        }
    }
    for &c in &config.compliance_controllers {
        for &freq in &config.compliance_freqs {
            for &plant in &plants {
                let spec = ComplianceSpec {
                    controller: c,
                    plant,
                    freq,
                };
                let case = compliance_case(config, &spec);
                jobs.push(Job::Compliance(spec, case));
            }
        }
    }
    for &j_ratio in &config.tracking_inertia_ratios {
        for feedforward in [true, false] {
            for &freq in &config.tracking_freqs {
                let spec = TrackingSpec {
                    feedforward,
                    j_ratio,
                    freq,
                };
                let case = tracking_case(config, &spec);
                jobs.push(Job::Tracking(spec, case));
            }
        }
    }
    for spec in stability_specs(config, &ranges)? {
        let case = stability_case(config, &spec);
        jobs.push(Job::Stability(spec, case));
    }
    if let Some(plan) = &multisine_plan {
        for &plant in &plan.plants {
            for &controller in &config.compliance_controllers {
                let spec = MultisineSpec { controller, plant };
                let case = multisine_case(&spec, &plan.design, plan.settle, plan.periods);
                jobs.push(Job::Multisine(spec, case));
            }
        }
    }
    // Longest first, so that the workers finish together.
    jobs.sort_by(|a, b| b.cost().total_cmp(&a.cost()));
    let simulated: f64 = jobs.iter().map(|j| j.case().stop).sum();
    let cosim_bar = bar(config, jobs.len(), "co-simulation");
    let done = run_parallel(
        &jobs,
        config.workers,
        &cosim_bar,
        |job| -> Result<Done, PaperError> {
            let outcome = run_case(job.case(), &fmus, &cache, &dirs)?;
            Ok(match job {
                Job::Compliance(spec, case) => Done::Compliance(Box::new(measure_compliance(
                    config,
                    spec,
                    case,
                    &outcome,
                    plant_defaults.as_ref(),
                )?)),
                Job::Multisine(spec, case) => {
                    let plan = multisine_plan.as_ref().ok_or_else(|| {
                        PaperError::Config("a multisine run without a multisine".into())
                    })?;
                    Done::Multisine(Box::new(measure_multisine(
                        spec,
                        case,
                        &plan.design,
                        plan.settle,
                        plan.periods,
                        &outcome,
                    )?))
                }
                Job::Tracking(spec, case) => {
                    Done::Tracking(Box::new(measure_tracking(config, spec, case, &outcome)?))
                }
                Job::Stability(spec, case) => {
                    Done::Stability(judge_stability(config, spec, case, &outcome)?)
                }
            })
        },
    );
    cosim_bar.finish();
    let mut compliance_runs = Vec::new();
    let mut tracking_runs = Vec::new();
    let mut stability_runs = Vec::new();
    let mut multisine_runs = Vec::new();
    for d in done {
        match d? {
            Done::Compliance(r) => compliance_runs.push(*r),
            Done::Tracking(r) => tracking_runs.push(*r),
            Done::Stability(r) => stability_runs.push(r),
            Done::Multisine(r) => multisine_runs.push(*r),
        }
    }
    let cosim_time = t1.elapsed();
    let runs = jobs.len();

    // --- tables ---
    let t2 = Instant::now();
    let mut compliance = Vec::new();
    for &c in &config.compliance_controllers {
        for &freq in &config.compliance_freqs {
            let find = |plant: PlantKind| {
                compliance_runs
                    .iter()
                    .find(|r| {
                        r.spec.controller == c && r.spec.freq == freq && r.spec.plant == plant
                    })
                    .cloned()
            };
            let linear = find(PlantKind::Rigid).ok_or_else(|| {
                PaperError::Config(format!("no rigid-plant run of {} at {freq} Hz", c.label()))
            })?;
            compliance.push(ComplianceRow {
                controller: c,
                freq,
                analytic: analytic::compliance(c, freq)?,
                linear,
                nonlinear: find(PlantKind::TwoInertia),
                attribution: PlantKind::ATTRIBUTION
                    .iter()
                    .filter_map(|&k| find(k))
                    .collect(),
            });
        }
    }
    let mut tracking = Vec::new();
    for run in tracking_runs {
        let s = &run.spec;
        tracking.push(TrackingRow {
            analytic: analytic::tracking(s.feedforward, s.j_ratio, s.freq)?,
            run,
        });
    }
    tracking.sort_by(|a, b| {
        let key = |r: &TrackingRow| (r.run.spec.j_ratio, !r.run.spec.feedforward, r.run.spec.freq);
        let (ka, kb) = (key(a), key(b));
        ka.0.total_cmp(&kb.0)
            .then(ka.1.cmp(&kb.1))
            .then(ka.2.total_cmp(&kb.2))
    });
    let mut stability = Vec::new();
    for &(c, r) in &ranges {
        for &alg in &config.stability_algorithms {
            let mut rs: Vec<StabilityRun> = stability_runs
                .iter()
                .filter(|s| {
                    s.spec.controller == c
                        && s.spec.algorithm == alg
                        && matches!(s.spec.role, StabilityRole::Boundary { .. })
                })
                .cloned()
                .collect();
            rs.sort_by(|a, b| a.spec.j_ratio.total_cmp(&b.spec.j_ratio));
            let d = r.discrete(alg);
            let mode = |bound: Option<f64>| {
                bound
                    .map(|b| analytic::critical_mode(c, b, alg))
                    .transpose()
            };
            stability.push(StabilityRow {
                controller: c,
                algorithm: alg,
                ranges: r,
                runs: rs,
                lower_mode: mode(d.lower)?,
                upper_mode: mode(d.upper)?,
                upper_efold_steps: match d.upper {
                    Some(u) => {
                        let steps = |j: f64| {
                            analytic::critical_mode(c, j, alg).map(|m| 1.0 / m.0.ln().abs())
                        };
                        Some((steps(0.9 * u)?, steps(1.1 * u)?))
                    }
                    None => None,
                },
            });
        }
    }
    let mut map_runs: Vec<StabilityRun> = stability_runs
        .into_iter()
        .filter(|s| s.spec.role == StabilityRole::Map)
        .collect();
    map_runs.sort_by(|a, b| {
        (a.spec.controller, a.spec.algorithm == LoopDelay::Jacobi)
            .cmp(&(b.spec.controller, b.spec.algorithm == LoopDelay::Jacobi))
            .then(a.spec.b_ratio.total_cmp(&b.spec.b_ratio))
            .then(a.spec.j_ratio.total_cmp(&b.spec.j_ratio))
    });
    let map_runs = map_runs
        .into_iter()
        .map(map_point)
        .collect::<Result<Vec<_>, PaperError>>()?;
    let multisine = match multisine_plan {
        Some(plan) => Some(multisine_results(config, plan, multisine_runs)?),
        None => None,
    };

    let mut results = Results {
        compliance,
        tracking,
        stability,
        map_runs,
        map,
        hinf,
        q_filters,
        sensitivities,
        complementary,
        compliance_curves,
        plant_defaults,
        controller_defaults,
        multisine,
        findings: Findings::default(),
        checks: Vec::new(),
        timings: Timings {
            analysis: analysis_time,
            cosim: cosim_time,
            output: Duration::ZERO,
            runs,
            fmu_loads: cache.loads(),
            simulated,
        },
        files: Vec::new(),
    };
    results.findings = compute_findings(&results);
    results.checks = checks(config, &results);
    let mut files = crate::report::write_tables(config, &results, out)?;
    if config.plots {
        files.extend(crate::plots::write_all(config, &results, out)?);
    }
    results.timings.output = t2.elapsed();
    files.push(crate::report::write_report(config, &results, &files, out)?);
    results.files = files;
    Ok(results)
}

/// What the multisine runs need: the design, the settling time and the plants.
struct MultisinePlan {
    design: Arc<Multisine>,
    slowest: Vec<(Controller, f64)>,
    settle: f64,
    periods: usize,
    plants: Vec<PlantKind>,
}

/// The slowest closed-loop time constant of `c` on the nominal rigid plant, s: `-Ts/ln|z|`
/// of the sampled loop's mode of largest modulus (Gauss-Seidel).
pub fn slowest_time_constant(c: Controller) -> Result<f64, PaperError> {
    let p = c.params(true);
    let plant = fsic::analysis::Plant::nominal(&p);
    let dl = fsic::analysis::DiscreteLoop::new(&p, plant, LoopDelay::GaussSeidel)
        .map_err(|e| PaperError::analysis(format!("{} sampled loop", c.label()), e))?;
    let z = dl
        .state_space()
        .a
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0f64, f64::max);
    if z.is_nan() || z >= 1.0 {
        return Err(PaperError::Config(format!(
            "the nominal loop of {} has a mode of modulus {z}: it does not settle",
            c.label()
        )));
    }
    Ok(-p.ts / z.ln())
}

fn multisine_plan(config: &Config) -> Result<Option<MultisinePlan>, PaperError> {
    let Some(m) = &config.multisine else {
        return Ok(None);
    };
    // The RMS is that of the compliance experiment's sine.
    let spec = crate::multisine::MultisineSpec {
        sine_amplitude: config.compliance_amplitude,
        ..m.spec.clone()
    };
    let design = crate::multisine::design(&spec);
    let slowest = config
        .compliance_controllers
        .iter()
        .map(|&c| Ok((c, slowest_time_constant(c)?)))
        .collect::<Result<Vec<_>, PaperError>>()?;
    let tau = slowest.iter().map(|x| x.1).fold(0.0f64, f64::max);
    // Whole seconds, so that the fit starts on the grid and the periods stay aligned.
    let settle = (m.settle_time_constants * tau).ceil().max(1.0);
    let mut plants = vec![PlantKind::Rigid];
    if m.two_inertia && config.nonlinear {
        plants.push(PlantKind::TwoInertia);
    }
    Ok(Some(MultisinePlan {
        design: Arc::new(design),
        slowest,
        settle,
        periods: m.periods,
        plants,
    }))
}

fn multisine_results(
    config: &Config,
    plan: MultisinePlan,
    runs: Vec<MultisineRun>,
) -> Result<MultisineResults, PaperError> {
    let mut rows = Vec::new();
    for &plant in &plan.plants {
        for &c in &config.compliance_controllers {
            let Some(run) = runs
                .iter()
                .find(|r| r.spec.controller == c && r.spec.plant == plant)
                .cloned()
            else {
                return Err(PaperError::Config(format!(
                    "no multisine run of {} on the {} plant",
                    c.label(),
                    plant.label()
                )));
            };
            let analytic = run
                .estimate
                .lines
                .iter()
                .map(|l| analytic::compliance(c, l.freq))
                .collect::<Result<Vec<_>, PaperError>>()?;
            rows.push(MultisineRow { run, analytic });
        }
    }
    Ok(MultisineResults {
        crest_sampled: plan.design.crest_sampled(crate::cosim::STEP),
        design: Arc::unwrap_or_clone(plan.design),
        slowest: plan.slowest,
        settle: plan.settle,
        periods: plan.periods,
        rows,
    })
}

/// Places a map run against the boundaries of the sampled loop at its `B`.
fn map_point(run: StabilityRun) -> Result<MapPoint, PaperError> {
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

/// The findings of the runs in `results`.
pub fn compute_findings(results: &Results) -> Findings {
    let mut attribution = Vec::new();
    let mut stick_slip = Vec::new();
    for r in &results.compliance {
        let Some(n) = &r.nonlinear else { continue };
        if let Some(b) = &n.belt {
            stick_slip.push(StickRow {
                controller: r.controller,
                freq: r.freq,
                stuck_fraction: b.stuck_fraction,
            });
        }
        let find = |k: PlantKind| {
            r.attribution
                .iter()
                .find(|a| a.spec.plant == k)
                .map(|a| a.compliance)
        };
        if let (Some(nf), Some(nb), Some(nfb)) = (
            find(PlantKind::NoFriction),
            find(PlantKind::NoBacklash),
            find(PlantKind::NoFrictionNoBacklash),
        ) {
            attribution.push(AttributionRow {
                controller: r.controller,
                freq: r.freq,
                attribution: findings::attribute(
                    n.compliance,
                    nf,
                    nb,
                    nfb,
                    findings::ATTRIBUTION_THRESHOLD,
                ),
            });
        }
    }
    let mut ratios: Vec<f64> = results
        .tracking
        .iter()
        .map(|r| r.run.spec.j_ratio)
        .collect();
    ratios.sort_by(f64::total_cmp);
    ratios.dedup();
    let feedforward = ratios
        .into_iter()
        .filter_map(|j_ratio| {
            let mut points: Vec<(f64, f64, f64)> = results
                .tracking
                .iter()
                .filter(|r| r.run.spec.j_ratio == j_ratio && r.run.spec.feedforward)
                .filter_map(|ff| {
                    results
                        .tracking
                        .iter()
                        .find(|n| {
                            n.run.spec.j_ratio == j_ratio
                                && !n.run.spec.feedforward
                                && n.run.spec.freq == ff.run.spec.freq
                        })
                        .map(|n| (ff.run.spec.freq, ff.run.rms_error, n.run.rms_error))
                })
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            (!points.is_empty()).then_some(FeedforwardEffect { j_ratio, points })
        })
        .collect();
    Findings {
        attribution,
        stick_slip,
        feedforward,
    }
}

/// The relative tolerance of the rigid-plant compliance against the sampled-loop analysis.
pub const SAMPLED_TOLERANCE: f64 = 1e-5;

/// The checks of the job, by name.
pub fn checks(config: &Config, results: &Results) -> Vec<Check> {
    use crate::report::{sig, COMPLIANCE_TOLERANCE};
    let mut out = Vec::new();
    let mismatches = results.controller_defaults.mismatches();
    out.push(Check::new(
        "controller FMU parameters are the analysis's",
        mismatches.is_empty(),
        if mismatches.is_empty() {
            "every start value equals the analysis's parameter".to_string()
        } else {
            mismatches
                .iter()
                .map(|(n, f, a)| format!("{n}: FMU {f}, analysis {a}"))
                .collect::<Vec<_>>()
                .join("; ")
        },
    ));
    let worst = |f: &dyn Fn(&ComplianceRow) -> f64| {
        results
            .compliance
            .iter()
            .map(|r| (f(r).abs(), r))
            .max_by(|a, b| a.0.total_cmp(&b.0))
    };
    if let Some((w, r)) = worst(&|r| r.rel_diff_continuous()) {
        out.push(Check::new(
            "rigid-plant compliance within 2 % of the continuous analysis",
            w <= COMPLIANCE_TOLERANCE,
            format!(
                "largest |difference| {:.3} % ({} at {} Hz), limit {} %",
                100.0 * w,
                r.controller.label(),
                r.freq,
                100.0 * COMPLIANCE_TOLERANCE
            ),
        ));
    }
    if let Some((w, r)) = worst(&|r| r.rel_diff_discrete()) {
        out.push(Check::new(
            "rigid-plant compliance within 1e-5 of the sampled analysis",
            w <= SAMPLED_TOLERANCE,
            format!(
                "largest |relative difference| {w:.1e} ({} at {} Hz), limit {SAMPLED_TOLERANCE:.0e}",
                r.controller.label(),
                r.freq
            ),
        ));
    }
    let confirmations: Vec<&StabilityRun> = results
        .stability
        .iter()
        .flat_map(|r| r.runs.iter())
        .collect();
    if !confirmations.is_empty() {
        let bad: Vec<String> = confirmations
            .iter()
            .filter(|r| !r.agrees())
            .map(|r| {
                format!(
                    "{} {} J/J_n = {}: {}",
                    r.spec.controller.label(),
                    crate::cases::algorithm_name(r.spec.algorithm),
                    sig(r.spec.j_ratio, 4),
                    r.verdict.word()
                )
            })
            .collect();
        out.push(Check::new(
            "every stability confirmation agrees with the analysis",
            bad.is_empty(),
            format!(
                "{} of {} agree{}",
                confirmations.len() - bad.len(),
                confirmations.len(),
                if bad.is_empty() {
                    String::new()
                } else {
                    format!("; not: {}", bad.join(", "))
                }
            ),
        ));
    }
    if !results.map_runs.is_empty() {
        let count = |o: MapOutcome| results.map_runs.iter().filter(|p| p.outcome == o).count();
        let bad: Vec<String> = results
            .map_runs
            .iter()
            .filter(|p| matches!(p.outcome, MapOutcome::Disagrees | MapOutcome::UndecidedFar))
            .map(|p| {
                format!(
                    "{} {} J/J_n = {}, B/B_n = {}: {}",
                    p.run.spec.controller.label(),
                    crate::cases::algorithm_name(p.run.spec.algorithm),
                    sig(p.run.spec.j_ratio, 3),
                    sig(p.run.spec.b_ratio, 3),
                    p.run.verdict.word()
                )
            })
            .collect();
        out.push(Check::new(
            "every decided point of the stability map agrees with the analysis",
            bad.is_empty(),
            format!(
                "{} agree, {} disagree, {} undecided within {} % of a boundary, {} undecided \
                 farther{}",
                count(MapOutcome::Agrees),
                count(MapOutcome::Disagrees),
                count(MapOutcome::UndecidedNearBoundary),
                100.0 * findings::MAP_MARGIN,
                count(MapOutcome::UndecidedFar),
                if bad.is_empty() {
                    String::new()
                } else {
                    format!("; {}", bad.join(", "))
                }
            ),
        ));
    }
    if let (Some(m), Some(mc)) = (&results.multisine, &config.multisine) {
        let target = mc.spec.crest_target;
        out.push(Check::new(
            "multisine crest factor at most its target",
            m.crest_sampled <= target,
            format!(
                "{} as the plant receives it (Schroeder phases: {}), target {target}",
                sig(m.crest_sampled, 3),
                sig(m.design.crest_schroeder, 3)
            ),
        ));
        let (tol_mag, tol_phase) = mc.tolerance;
        for row in m
            .rows
            .iter()
            .filter(|r| r.run.spec.plant == PlantKind::Rigid)
        {
            let (dm, dp) = row.worst_vs_sampled();
            out.push(Check::new(
                format!(
                    "multisine identification of {} on the rigid plant",
                    row.run.spec.controller.label()
                ),
                dm <= tol_mag && dp <= tol_phase && row.run.saturated_at.is_none(),
                format!(
                    "largest differences from the sampled analysis over {} lines: {:.1e} in \
                     magnitude (limit {}), {:.1e} degrees in phase (limit {}){}",
                    row.run.estimate.lines.len(),
                    dm,
                    tol_mag,
                    dp,
                    tol_phase,
                    if row.run.saturated_at.is_some() {
                        "; the command saturated"
                    } else {
                        ""
                    }
                ),
            ));
        }
    }
    out
}
