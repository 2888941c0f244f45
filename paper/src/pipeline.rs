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

use crate::analytic::{self, Bode, HinfRow, Pair, StabilityRanges, TrackingAnalytic};
use crate::cases::{log_space, Config, Controller, Fmus, PlantDefaults};
use crate::cosim::{run_case, run_parallel, Case, RunDirs};
use crate::error::PaperError;
use crate::experiments::{
    compliance_case, judge_stability, measure_compliance, measure_tracking, stability_case,
    tracking_case, ComplianceRun, ComplianceSpec, PlantKind, StabilityRole, StabilityRun,
    StabilitySpec, TrackingRun, TrackingSpec,
};
use harness::runtime::FmuCache;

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
    pub map_runs: Vec<StabilityRun>,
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
}

impl Job {
    fn case(&self) -> &Case {
        match self {
            Job::Compliance(_, c) | Job::Tracking(_, c) | Job::Stability(_, c) => c,
        }
    }

    /// Rough cost in rigid-plant steps (the two-inertia plant integrates each step adaptively,
    /// with more substeps around belt contacts and stick-slip; on average a step costs about
    /// ten rigid steps).
    fn cost(&self) -> f64 {
        let steps = self.case().stop / crate::cosim::STEP;
        match self {
            Job::Compliance(s, _) if s.plant != PlantKind::Rigid => 10.0 * steps,
            _ => steps,
        }
    }
}

enum Done {
    Compliance(Box<ComplianceRun>),
    Tracking(Box<TrackingRun>),
    Stability(StabilityRun),
}

fn stability_specs(
    config: &Config,
    ranges: &[(Controller, StabilityRanges)],
) -> Result<Vec<StabilitySpec>, PaperError> {
    let mut specs = Vec::new();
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
                        role: StabilityRole::Boundary {
                            upper,
                            bound,
                            factor,
                        },
                        expected_stable: analytic::discrete_stable(c, j_ratio, 1.0, alg)?,
                    });
                }
            }
            for &j_ratio in &config.map.cosim_ratios {
                specs.push(StabilitySpec {
                    controller: c,
                    algorithm: alg,
                    j_ratio,
                    role: StabilityRole::Map,
                    expected_stable: analytic::discrete_stable(c, j_ratio, 1.0, alg)?,
                });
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
                Job::Compliance(spec, case) => {
                    Done::Compliance(Box::new(measure_compliance(config, spec, case, &outcome)?))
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
    for d in done {
        match d? {
            Done::Compliance(r) => compliance_runs.push(*r),
            Done::Tracking(r) => tracking_runs.push(*r),
            Done::Stability(r) => stability_runs.push(r),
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
            .then(a.spec.j_ratio.total_cmp(&b.spec.j_ratio))
    });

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
        plant_defaults: if config.nonlinear {
            Some(PlantDefaults::read(&fmus.plant)?)
        } else {
            None
        },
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
    let mut files = crate::report::write_tables(config, &results, out)?;
    if config.plots {
        files.extend(crate::plots::write_all(config, &results, out)?);
    }
    results.timings.output = t2.elapsed();
    files.push(crate::report::write_report(config, &results, &files, out)?);
    results.files = files;
    Ok(results)
}
