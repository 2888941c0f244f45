//! A general FMI 2.0 co-simulation importer and master: point it at any co-simulation FMU (or
//! several, with a scenario file) and get a deterministic result or a clear error.
//!
//! The crate is layered so that data flows one way and each layer can be tested alone:
//!
//! - the importer (crate `fmi_import`) unpacks an .fmu, reads and checks its model
//!   description, dlopens the binary and wraps instances in a safe type, with all the
//!   `unsafe` code; the modules here forbid it.
//! - [`system`] is the one resolved description of a co-simulation: instances, ports (value
//!   references and types), connections, start values, stimuli, records, experiment. It is
//!   checked in one place, [`system::System::validate`].
//! - [`scenario`] is the TOML front-end: it reads system files (serde, both ways), resolves
//!   `instance.variable` names against model descriptions into a [`system::System`], and
//!   writes a system back as a file that runs identically.
//! - [`master`] runs a [`system::System`] with fixed-step Gauss-Seidel or Jacobi over a small
//!   [`master::Slave`] trait, with the FMI 2.0 failure policy, limits and cancellation; it
//!   knows nothing of FMUs or files.
//! - [`sink`] receives the rows: [`sink::CsvSink`] streams CSV ([`recorder`] formats it),
//!   [`sink::MemorySink`] keeps a preallocated [`sink::Recording`].
//! - [`runtime`] is the in-memory run API: FMUs loaded once ([`runtime::FmuCache`]),
//!   instantiated per run ([`runtime::Simulation`]), rows to a sink.
//! - [`ssp_front`] is the SSP 1.0 front-end: an `.ssp` archive, an `.ssd` or a directory
//!   resolved into a [`system::System`], and a system exported as an `.ssp` archive.
//! - [`signal`] evaluates stimuli and CSV tables.
//! - [`metrics`] computes typed measurements (compliance, extremes, stability, RMS) from a
//!   run's recorded values.
//! - [`app`] is the commands of the `harness` binary (`run`, `simulate`, `info`), whose
//!   `main` only parses the command line and maps errors to exit codes.
//!
//! Only linux64 binaries are supported: it is the one platform this project can build and
//! test.

#[forbid(unsafe_code)]
pub mod app;
#[forbid(unsafe_code)]
pub mod master;
#[forbid(unsafe_code)]
pub mod metrics;
#[forbid(unsafe_code)]
pub mod recorder;
#[forbid(unsafe_code)]
pub mod runtime;
#[forbid(unsafe_code)]
pub mod scenario;
#[forbid(unsafe_code)]
pub mod signal;
#[forbid(unsafe_code)]
pub mod sink;
#[forbid(unsafe_code)]
pub mod ssp_front;
#[forbid(unsafe_code)]
pub mod system;
