//! A general FMI 2.0 co-simulation importer and master: point it at any co-simulation FMU (or
//! several, with a scenario file) and get a deterministic result or a clear error.
//!
//! The crate is layered so that data flows one way and each layer can be tested alone:
//!
//! - [`loader`] unpacks an .fmu, reads and checks its model description, dlopens the binary
//!   and wraps instances in a safe type. All `unsafe` code of the crate is there; the other
//!   modules forbid it.
//! - [`master`] runs fixed-step Gauss-Seidel or Jacobi over a small [`master::Slave`] trait,
//!   with the FMI 2.0 failure policy; it knows nothing of FMUs, files or names.
//! - [`scenario`] reads TOML scenario files and resolves `instance.variable` names against
//!   model descriptions.
//! - [`signal`] evaluates stimuli and CSV tables; [`recorder`] streams CSV results.
//! - [`metrics`] computes typed measurements (compliance, extremes, stability, RMS) from a
//!   run's recorded values.
//! - [`app`] joins them into the commands of the `harness` binary, whose `main` only parses
//!   the command line and maps errors to exit codes.
//!
//! Only linux64 binaries are supported: it is the one platform this project can build and
//! test.

#[forbid(unsafe_code)]
pub mod app;
pub mod loader;
#[forbid(unsafe_code)]
pub mod master;
#[forbid(unsafe_code)]
pub mod metrics;
#[forbid(unsafe_code)]
pub mod recorder;
#[forbid(unsafe_code)]
pub mod scenario;
#[forbid(unsafe_code)]
pub mod signal;
