//! Joint plant of the FSIC experiments: a rigid linear joint (`model = 0`) and a belt-driven
//! two-inertia joint with backlash, Stribeck friction, a current-loop lag, torque droop and an
//! encoder (`model = 1`).
//!
//! The dynamics live in plain Rust with no FMI type in sight, so that they can be tested,
//! benchmarked and reused on their own; the FMU layer only maps variables onto [`PlantParams`],
//! calls [`Plant::step`] once per communication step and copies [`Plant::outputs`] out.
//!
//! - [`params`]: the parameter set, its defaults and the physical-range rules.
//! - [`rigid`]: the exact solution of `J theta'' + B theta' = u` over a step.
//! - `nonlinear`: the two-inertia equations and their substepped RK4 integration.
//! - [`plant`]: the step / output / state-vector interface over both models.
//! - [`fmu`]: the FMI 2.0 variable table and the mapping onto [`Plant`]; `fmi2::export_fmi2!`
//!   emits the C functions of the cdylib.
//!
//! All torques and angles are referred to the link side. Inputs are held over each step; the
//! outputs describe the end of the last step.

pub mod params;
pub mod plant;
pub mod rigid;

mod nonlinear;

pub use params::{ParamError, PlantModel, PlantParams, DEFAULT_H_MAX, RK4_STABLE_RADIUS};
pub use plant::{
    Plant, PlantOutputs, StateError, StepError, StepOutcome, MAX_STATE_LEN, MAX_SUBSTEPS,
    RIGID_STATE_NAMES, TWO_INERTIA_STATE_NAMES,
};

pub mod fmu;

pub use fmu::JointPlantFmu;

fmi2::export_fmi2!(fmu::JointPlantFmu);
