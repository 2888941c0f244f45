//! The joint plant FMU: FMI 2.0 and FMI 3.0 co-simulation glue over the joint dynamics of crate
//! [`joint`], and nothing else.
//!
//! Why it is shaped this way: the dynamics (the rigid joint integrated exactly, the
//! two-inertia joint and its integrator) live in `joint`, which knows nothing of FMI, so that
//! they can be tested, benchmarked and linked in process. This crate only maps the FMI
//! variables onto them: [`fmu`] declares the inputs and outputs and takes every parameter, with
//! its start value, unit, range and documentation, from `joint`'s parameter table; the model
//! calls `Plant::step` once per communication step and copies the outputs out.
//! `fmi_export::export_fmi2!` and `fmi_export::export_fmi3!` emit the C functions of the cdylib:
//! one library serves the FMI 2.0 and the FMI 3.0 archive, so both run the same machine code. A
//! binary cannot link two FMU crates (both export the same symbols), which is why nothing but
//! this crate's own tests and bench depends on it.

pub mod fmu;

pub use fmu::JointPlantFmu;

fmi_export::export_fmi2!(fmu::JointPlantFmu);
fmi_export::export_fmi3!(fmu::JointPlantFmu);
