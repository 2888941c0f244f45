//! The co-simulations: every run of the configuration as one job list, longest first, over the
//! worker threads; each worker measures its own run (fit, criterion) and keeps only the numbers
//! and a down-sampled series, so memory does not grow with the number of runs.

use fsic::QMode;

use super::multisine::MultisinePlan;
use super::{bar, Resources};
use crate::analytic::{self, StabilityRanges};
use crate::cases::{Config, PlantDefaults};
use crate::cosim::{run_case, run_parallel, Case};
use crate::error::PaperError;
use crate::experiments::{
    compliance_case, judge_stability, measure_compliance, measure_multisine, measure_tracking,
    multisine_case, stability_case, tracking_case, ComplianceRun, ComplianceSpec, MultisineRun,
    MultisineSpec, PlantKind, StabilityRole, StabilityRun, StabilitySpec, TrackingRun,
    TrackingSpec,
};

/// The measured runs, by experiment.
#[derive(Default)]
pub(super) struct Runs {
    pub(super) compliance: Vec<ComplianceRun>,
    pub(super) tracking: Vec<TrackingRun>,
    pub(super) stability: Vec<StabilityRun>,
    pub(super) multisine: Vec<MultisineRun>,
}

/// A co-simulation job and what to do with its result.
pub(super) enum Job {
    Compliance(ComplianceSpec, Case),
    Tracking(TrackingSpec, Case),
    Stability(StabilitySpec, Case),
    Multisine(MultisineSpec, Case),
}

impl Job {
    /// The run.
    pub(super) fn case(&self) -> &Case {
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

/// A measured run.
enum Done {
    Compliance(Box<ComplianceRun>),
    Tracking(Box<TrackingRun>),
    Stability(StabilityRun),
    Multisine(Box<MultisineRun>),
}

fn stability_specs(
    config: &Config,
    ranges: &[(QMode, StabilityRanges)],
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

/// Every co-simulation of `config`, longest first: the confirmations of the stability
/// `ranges` and, with a `multisine` plan, its runs.
pub(super) fn jobs(
    config: &Config,
    ranges: &[(QMode, StabilityRanges)],
    multisine: Option<&MultisinePlan>,
) -> Result<Vec<Job>, PaperError> {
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
    for spec in stability_specs(config, ranges)? {
        let case = stability_case(config, &spec);
        jobs.push(Job::Stability(spec, case));
    }
    if let Some(plan) = multisine {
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
    Ok(jobs)
}

/// Runs the `jobs` over the workers, each measured by its own worker as it ends.
pub(super) fn cosimulate(
    config: &Config,
    jobs: &[Job],
    multisine: Option<&MultisinePlan>,
    plant_defaults: Option<&PlantDefaults>,
    run: Resources<'_>,
) -> Result<Runs, PaperError> {
    let Resources { fmus, cache, dirs } = run;
    let cosim_bar = bar(config, jobs.len(), "co-simulation");
    let done = run_parallel(
        jobs,
        config.workers,
        &cosim_bar,
        |job| -> Result<Done, PaperError> {
            let outcome = run_case(job.case(), fmus, cache, dirs)?;
            Ok(match job {
                Job::Compliance(spec, case) => Done::Compliance(Box::new(measure_compliance(
                    config,
                    spec,
                    case,
                    &outcome,
                    plant_defaults,
                )?)),
                Job::Multisine(spec, case) => {
                    let plan = multisine.ok_or_else(|| {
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
    let mut runs = Runs::default();
    for d in done {
        match d? {
            Done::Compliance(r) => runs.compliance.push(*r),
            Done::Tracking(r) => runs.tracking.push(*r),
            Done::Stability(r) => runs.stability.push(r),
            Done::Multisine(r) => runs.multisine.push(*r),
        }
    }
    Ok(runs)
}
