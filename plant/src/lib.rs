//! The joint of the FSIC experiments as plain dynamics, with no FMI type and no `unsafe`: a
//! rigid linear joint (`model = 0`) and a belt-driven two-inertia joint with backlash, Stribeck
//! friction, a current-loop lag, torque droop and an encoder (`model = 1`).
//!
//! Why a crate of its own: the plant FMU (`plant_fmu/`) is a thin FMI shell over this crate,
//! and the closed-loop tests and the benches need the same dynamics in process without linking
//! an FMU crate (each FMU crate exports the `fmi2*` symbols, so two cannot be linked into one
//! binary). [`BUILD_ID`] (the crate version plus a hash of this crate's source) is compiled in
//! here and, through the FMU crate, into the FMU's `generationTool`.
//!
//! - [`PlantModel`]: which equations the plant integrates, as one vocabulary (variant, FMU
//!   integer, name, label), declared in `param_table` beside the controller's modes and
//!   re-exported here;
//! - [`params`]: the parameter set, declared once (a const table with defaults, units, ranges
//!   and documentation), and the rules that make it physical;
//! - [`rigid`]: the exact solution of `J theta'' + B theta' = u` over a step;
//! - `nonlinear`: the two-inertia equations and their fixed-step RK4 integration (the
//!   reference);
//! - `adaptive`: their adaptive integration (the default): the Dormand-Prince 5(4) pair where
//!   the joint moves, its step capped by the stability bound of the belt's oscillation, RODAS4
//!   (`rosenbrock`) where friction holds the joint, and the belt contacts located as events;
//! - `elementary`: `e^x` for `x <= 0` and `tanh`, the friction law's functions, inlined;
//! - `lag`: the current loop's torque over a step split into its limit and an excess
//!   integrated in closed form, the variables the adaptive integrator advances;
//! - [`plant`]: the step / output / state-vector interface over both models.
//!
//! All torques and angles are referred to the link side. Inputs are held over each step; the
//! outputs describe the end of the last step.

#![forbid(unsafe_code)]

pub mod params;
pub mod plant;
pub mod rigid;

mod adaptive;
mod elementary;
mod lag;
mod nonlinear;
mod rosenbrock;

pub use param_table::vocabulary::ModelNameError;
pub use param_table::ParamSet;
pub use params::{
    Integrator, IntegratorError, ModelError, ParamError, PlantModel, PlantParams, DEFAULT_H_MAX,
    DEFAULT_TOL, RK4_STABLE_RADIUS,
};
pub use plant::{
    Plant, PlantOutputs, StateError, StepError, StepOutcome, StepWork, MAX_STATE_LEN, MAX_SUBSTEPS,
    RIGID_STATE_NAMES, TWO_INERTIA_STATE_NAMES,
};

/// This crate's build id: `"{version}+{16 hex digits of a SHA-256 of its source}"`.
pub const BUILD_ID: &str = env!("BUILD_ID");
