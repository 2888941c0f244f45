//! The accuracy study of the two-inertia integration: the chirp of `tests/accuracy.rs` run on a
//! parameter set by the plant and by the RK4 reference, the largest errors between the two,
//! and the parameter sets it is run on (the 16 corners of the accuracy test and the 89 sets
//! of `DEFAULT_TOL`'s table). Shared by `tests/accuracy.rs` and `examples/tol_frontier.rs`.

use joint::{
    ParamError, ParamSet, Plant, PlantModel, PlantParams, StepError, StepOutcome, StepWork,
    DEFAULT_H_MAX,
};
use param_table::Value;
use thiserror::Error;

use super::{chirp, pulse, Reference, H};

/// Steps of the chirp: 3 s.
pub const STEPS: u64 = 3000;

/// Reference substeps per 1 ms step at `1/div` of the default `h_max`.
pub fn fine(div: u32) -> u32 {
    div * (H / DEFAULT_H_MAX).round() as u32
}

/// The default two-inertia plant.
pub fn two_inertia() -> PlantParams {
    PlantParams {
        model: PlantModel::TwoInertia,
        ..PlantParams::default()
    }
}

/// The reference's `(theta_link, theta)` after every step of the chirp, RK4 in `substeps`
/// per step.
pub fn reference(p: &PlantParams, substeps: u32) -> Vec<(f64, f64)> {
    let mut r = Reference::new(p);
    (0..STEPS)
        .map(|k| {
            r.step(H, substeps, chirp(k as f64 * H), pulse(k));
            (r.x[2], r.theta_measured())
        })
        .collect()
}

/// The plant's run of the chirp against a reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    /// Largest `|theta_link|` error, rad.
    pub link: f64,
    /// Largest `|theta|` error (the encoder reading), rad.
    pub theta: f64,
    /// Largest `|theta_link|`, rad: how far the joint moved.
    pub travel: f64,
    /// The steps the plant took over the chirp.
    pub work: StepWork,
}

/// A chirp the plant did not run to its end.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RunError {
    /// The parameters are not a plant.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// The plant refused the step.
    #[error("step {k} of the chirp refused: {source}")]
    Refused {
        /// Index of the 1 ms step.
        k: u64,
        source: StepError,
    },
    /// The step did not complete (the state stopped being finite, or the error test could not
    /// be met).
    #[error("step {k} of the chirp did not complete: {outcome:?}")]
    Incomplete {
        /// Index of the 1 ms step.
        k: u64,
        outcome: StepOutcome,
    },
    /// The reference is shorter than the chirp.
    #[error("the reference has {got} steps, the chirp {STEPS}")]
    ShortReference { got: usize },
}

/// Runs the chirp on a plant with the parameters `p` and compares it with `reference` step by
/// step.
pub fn errors(p: &PlantParams, reference: &[(f64, f64)]) -> Result<Run, RunError> {
    if reference.len() < STEPS as usize {
        return Err(RunError::ShortReference {
            got: reference.len(),
        });
    }
    let mut plant = Plant::new(p)?;
    let mut run = Run {
        link: 0.0,
        theta: 0.0,
        travel: 0.0,
        work: StepWork::default(),
    };
    for (k, &(link, theta)) in (0..STEPS).zip(reference) {
        let (outcome, work) = plant
            .step_counted(H, chirp(k as f64 * H), pulse(k))
            .map_err(|source| RunError::Refused { k, source })?;
        run.work += work;
        if outcome != StepOutcome::Completed {
            return Err(RunError::Incomplete { k, outcome });
        }
        let o = plant.outputs();
        run.link = run.link.max((o.theta_link - link).abs());
        run.theta = run.theta.max((o.theta - theta).abs());
        run.travel = run.travel.max(o.theta_link.abs());
    }
    Ok(run)
}

/// The parameters the study scales, by FMU name: the four of the corners first, then the four
/// scaled one at a time.
pub const SCALED: [&str; 8] = [
    "J_l", "k_belt", "Fc_m", "backlash", "J_m", "c_belt", "eps", "Fc_l",
];

/// The default two-inertia plant with the parameters of [`SCALED`] times `factors`, each
/// found by its name in the parameter table.
pub fn scaled(factors: [f64; 8]) -> PlantParams {
    let mut p = two_inertia();
    for (&name, factor) in SCALED.iter().zip(factors) {
        let param = PlantParams::TABLE
            .iter()
            .find(|param| param.name == name)
            .unwrap_or_else(|| panic!("{name} is not a plant parameter"));
        let Value::Real(value) = param.get(&p) else {
            panic!("{name} is not a real parameter");
        };
        param
            .set(&mut p, Value::Real(value * factor))
            .unwrap_or_else(|e| panic!("{name} times {factor}: {e}"));
    }
    p
}

/// A name for the set [`scaled`] gives: the factors that are not 1, as `J_l 0.5x k_belt
/// 1.5x`, or `default`.
pub fn set_name(factors: [f64; 8]) -> String {
    let parts: Vec<String> = SCALED
        .iter()
        .zip(factors)
        .filter(|&(_, f)| f != 1.0)
        .map(|(name, f)| format!("{name} {f}x"))
        .collect();
    if parts.is_empty() {
        "default".to_owned()
    } else {
        parts.join(" ")
    }
}

/// The factors of the 16 corners: `J_l`, `k_belt`, `Fc_m` and `backlash` at 0.5x and 1.5x
/// their defaults, `J_l` changing fastest.
pub fn corner_factors() -> Vec<[f64; 8]> {
    (0..16u32)
        .map(|bits| {
            let mut factors = [1.0; 8];
            for (bit, f) in factors[..4].iter_mut().enumerate() {
                *f = if bits & (1 << bit) == 0 { 0.5 } else { 1.5 };
            }
            factors
        })
        .collect()
}

/// The 16 corners of `J_l`, `k_belt`, `Fc_m` and `backlash` at 0.5x and 1.5x their defaults.
pub fn corners() -> Vec<PlantParams> {
    corner_factors().into_iter().map(scaled).collect()
}

/// The factors of the study's 89 parameter sets: `J_l`, `k_belt`, `Fc_m` and `backlash` at
/// 0.5x, 1x and 1.5x in every combination (81, the default and the 16 corners among them,
/// `J_l` changing fastest), then `J_m`, `c_belt`, `eps` and `Fc_l` alone at 0.5x and 1.5x (8).
pub fn set_factors() -> Vec<[f64; 8]> {
    const LEVELS: [f64; 3] = [0.5, 1.0, 1.5];
    let grid = (0..81usize).map(|i| {
        let mut factors = [1.0; 8];
        let mut rest = i;
        for f in &mut factors[..4] {
            *f = LEVELS[rest % 3];
            rest /= 3;
        }
        factors
    });
    let singles = (4..8).flat_map(|j| {
        [0.5, 1.5].map(|level| {
            let mut factors = [1.0; 8];
            factors[j] = level;
            factors
        })
    });
    grid.chain(singles).collect()
}
