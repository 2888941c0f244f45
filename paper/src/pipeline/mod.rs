//! The whole pipeline: analysis, co-simulations, tables, plots and report, as one function of a
//! [`Config`], an FMU directory and an output directory.
//!
//! Order: the analytic side comes first because the stability boundaries it finds decide where
//! the confirming co-simulations are run (0.9x and 1.1x of each boundary). All co-simulations
//! then go into one job list over the worker threads ([`cosimulation`]); their measurements are
//! set beside the analysis in the tables' rows ([`assemble`]), and the findings, the checks and
//! the files are made from those.
//!
//! - [`map`]: the analytic stability map, computed in pieces over the workers, and the
//!   co-simulated points placed against it;
//! - [`multisine`]: the plan of the frequency-response identification and its results.

mod assemble;
mod cosimulation;
mod map;
mod multisine;

use std::path::Path;
use std::time::{Duration, Instant};

use fsic::QMode;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::analytic::{self, Bode, StabilityRanges};
use crate::cases::{log_space, Config, ControllerCase, ControllerDefaults, Fmus, PlantDefaults};
use crate::cosim::RunDirs;
use crate::error::PaperError;
use crate::results::{Findings, HinfTableRow, MapPanel, Results, Timings};
use cosim::runtime::FmuCache;

/// Frequencies of the Bode plots, Hz.
pub const BODE_RANGE: (f64, f64) = (0.01, 100.0);
/// Points of the Bode plots.
pub const BODE_POINTS: usize = 601;

/// What every co-simulation runs with: the FMUs, the cache that loads each once, and where the
/// artefacts go.
#[derive(Clone, Copy)]
struct Resources<'a> {
    fmus: &'a Fmus,
    cache: &'a FmuCache,
    dirs: &'a RunDirs,
}

/// The analytic side, and what the co-simulations are planned from.
struct Analysis {
    q_filters: Vec<Bode>,
    sensitivities: Vec<Bode>,
    complementary: Vec<Bode>,
    compliance_curves: Vec<Bode>,
    hinf: Vec<HinfTableRow>,
    map: Vec<MapPanel>,
    /// The stability ranges of each stability controller at `B = B_n`.
    ranges: Vec<(QMode, StabilityRanges)>,
    multisine: Option<multisine::MultisinePlan>,
    controller_defaults: ControllerDefaults,
    plant_defaults: Option<PlantDefaults>,
}

/// Runs everything of `config` on the FMUs in `fmu_dir` and writes `out`.
pub fn run(config: &Config, fmu_dir: &Path, out: &Path) -> Result<Results, PaperError> {
    config.validate()?;
    let fmus = Fmus::in_dir(fmu_dir)?;
    let dirs = output_dirs(config, out)?;
    // Each FMU is unpacked and loaded once for all the runs.
    let cache = FmuCache::new();

    let t0 = Instant::now();
    let analysis = analyse(config, &fmus)?;
    let analysis_time = t0.elapsed();

    let t1 = Instant::now();
    let jobs = cosimulation::jobs(config, &analysis.ranges, analysis.multisine.as_ref())?;
    let simulated: f64 = jobs.iter().map(|j| j.case().stop).sum();
    let runs = cosimulation::cosimulate(
        config,
        &jobs,
        analysis.multisine.as_ref(),
        analysis.plant_defaults.as_ref(),
        Resources {
            fmus: &fmus,
            cache: &cache,
            dirs: &dirs,
        },
    )?;
    let cosim_time = t1.elapsed();

    let t2 = Instant::now();
    let mut results = Results {
        compliance: assemble::compliance_rows(config, &runs.compliance)?,
        tracking: assemble::tracking_rows(runs.tracking)?,
        stability: assemble::stability_rows(config, &analysis.ranges, &runs.stability)?,
        map_runs: assemble::map_points(runs.stability)?,
        map: analysis.map,
        hinf: analysis.hinf,
        q_filters: analysis.q_filters,
        sensitivities: analysis.sensitivities,
        complementary: analysis.complementary,
        compliance_curves: analysis.compliance_curves,
        plant_defaults: analysis.plant_defaults,
        controller_defaults: analysis.controller_defaults,
        multisine: match analysis.multisine {
            Some(plan) => Some(multisine::multisine_results(config, plan, runs.multisine)?),
            None => None,
        },
        findings: Findings::default(),
        checks: Vec::new(),
        timings: Timings {
            analysis: analysis_time,
            cosim: cosim_time,
            output: Duration::ZERO,
            runs: jobs.len(),
            fmu_loads: cache.loads(),
            simulated,
        },
        files: Vec::new(),
    };
    results.findings = crate::findings::compute(&results);
    results.checks = crate::checks::checks(config, &results);
    let mut files = crate::tables::write_all(config, &results, out)?;
    if config.plots {
        files.extend(crate::plots::write_all(config, &results, out)?);
    }
    results.timings.output = t2.elapsed();
    files.push(crate::report::write_report(config, &results, &files, out)?);
    results.files = files;
    Ok(results)
}

/// Creates `out` and its `scenarios/` (and `runs/` when the runs are kept).
fn output_dirs(config: &Config, out: &Path) -> Result<RunDirs, PaperError> {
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
    Ok(RunDirs {
        scenarios,
        results: results_dir,
    })
}

/// Every analytic table, curve and map, and the FMUs' start values the report quotes.
fn analyse(config: &Config, fmus: &Fmus) -> Result<Analysis, PaperError> {
    let bode_f = log_space(BODE_RANGE.0, BODE_RANGE.1, BODE_POINTS);
    let q_filters = analytic::q_filters(&bode_f)?;
    let sensitivities = analytic::sensitivities(&bode_f)?;
    let complementary = analytic::complementary(&bode_f)?;
    let compliance_curves = analytic::compliance_curves(&config.compliance_controllers, &bode_f)?;
    let hinf = QMode::ALL
        .iter()
        .map(|&c| {
            Ok(HinfTableRow {
                controller: c,
                norms: analytic::hinf(c)?,
            })
        })
        .collect::<Result<Vec<_>, PaperError>>()?;
    let map = map::stability_maps(config)?;
    let ranges: Vec<(QMode, StabilityRanges)> = config
        .stability_controllers
        .iter()
        .map(|&c| Ok((c, analytic::stability_ranges(c, c.params(true).bn)?)))
        .collect::<Result<_, PaperError>>()?;
    let multisine = multisine::multisine_plan(config)?;
    let controller_defaults = ControllerDefaults::read(&fmus.controller)?;
    let plant_defaults = if config.nonlinear {
        Some(PlantDefaults::read(&fmus.plant)?)
    } else {
        None
    };
    Ok(Analysis {
        q_filters,
        sensitivities,
        complementary,
        compliance_curves,
        hinf,
        map,
        ranges,
        multisine,
        controller_defaults,
        plant_defaults,
    })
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
