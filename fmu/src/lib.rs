//! The FSIC controller FMU: FMI 2.0 and FMI 3.0 co-simulation glue over the controller maths of
//! crate [`fsic`], and nothing else.
//!
//! Why it is shaped this way: the maths (discretisation, the control law, the analysis) lives
//! in `fsic`, which knows nothing of FMI, so that it can be tested, analysed and linked by the
//! paper and the benches. This crate only maps the FMI variables onto it: [`fmu`] declares the
//! inputs and outputs and takes every parameter, with its start value, unit, range and
//! documentation, from `fsic`'s parameter table; `fmi_export::export_fmi2!` and
//! `fmi_export::export_fmi3!` emit the C functions of the cdylib. One library exports both
//! versions' functions (apart by their prefixes) and serves both archives, so that the FMI 2.0
//! and the FMI 3.0 FMU run the very same machine code. A binary cannot link two FMU crates
//! (both export the same symbols), which is why nothing but this crate's own tests depends on
//! it.

pub mod fmu;

pub use fmu::FsicControllerFmu;

fmi_export::export_fmi2!(fmu::FsicControllerFmu);
fmi_export::export_fmi3!(fmu::FsicControllerFmu);
