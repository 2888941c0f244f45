//! The frequency-response identification: the multisine's design and settling time planned
//! before the runs (from the slowest closed-loop mode), and the results assembled after them.

use std::sync::Arc;

use fsic::analysis::LoopDelay;
use fsic::QMode;

use crate::analytic;
use crate::cases::{Config, ControllerCase};
use crate::error::PaperError;
use crate::experiments::{MultisineRun, PlantKind};
use crate::multisine::Multisine;
use crate::results::{MultisineResults, MultisineRow};

/// What the multisine runs need: the design, the settling time and the plants.
pub(super) struct MultisinePlan {
    pub(super) design: Arc<Multisine>,
    slowest: Vec<(QMode, f64)>,
    pub(super) settle: f64,
    pub(super) periods: usize,
    pub(super) plants: Vec<PlantKind>,
}

/// The slowest closed-loop time constant of `c` on the nominal rigid plant, s: `-Ts/ln|z|`
/// of the sampled loop's mode of largest modulus (Gauss-Seidel).
fn slowest_time_constant(c: QMode) -> Result<f64, PaperError> {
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

/// The plan of the multisine runs, if the configuration asks for them.
pub(super) fn multisine_plan(config: &Config) -> Result<Option<MultisinePlan>, PaperError> {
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

/// The identification from the runs of the plan, with the analysis at every line.
pub(super) fn multisine_results(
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
