//! The co-simulation engine: a resolved [`system::System`] run by a fixed-step master over
//! the importer's slave trait, with its rows sent to a sink, and the front-ends that make a
//! system from a TOML file, an SSP or one FMU.
//!
//! Why it is shaped so. Data flows one way, and each layer can be tested alone:
//!
//! - [`system`] is the one resolved description of a co-simulation: instances, ports (value
//!   references and types), connections, start values, stimuli, records, experiment. It is
//!   checked in one place, [`system::System::validate`]. Its values are [`value::Value`]s,
//!   which carry every type of FMI 3.0, arrays included, so that an FMI 3.0 slave fits
//!   without changing the system or the master; FMI 2.0's four types are plain variants and
//!   cost what they always cost.
//! - [`master`] runs a system over the importer's `fmi_import::Slave` with fixed-step
//!   Gauss-Seidel or Jacobi: its time grid (with the fmpy mimicry and the resolution check),
//!   its algebraic-loop search and its failure policy are modules of their own. It knows
//!   nothing of archives, files or what is measured.
//! - [`sink`] receives the rows: [`sink::CsvSink`] streams CSV ([`recorder`] formats it),
//!   [`sink::MemorySink`] keeps a preallocated [`sink::Recording`].
//! - [`runtime`] is the in-memory run API: FMUs loaded once ([`runtime::FmuCache`]),
//!   instantiated per run ([`runtime::Simulation`]), rows to a sink.
//! - The front-ends turn text into a system: [`scenario`] (the TOML system file, read and
//!   written back), [`ssp_front`] (SSP 1.0, in and out) and [`simulate`] (one FMU, as
//!   `fmpy simulate` runs it). Overrides from outside a file are typed
//!   ([`scenario::Set::Typed`]); only the front-ends parse text, the command line's `--set`
//!   included.
//! - [`signal`] evaluates stimuli and CSV tables.
//!
//! What it leaves to its callers: the command line (argument parsing, signal handlers, exit
//! codes), the measurements (crate `measure`), and the decision to stop a run, which is an
//! `AtomicBool` the caller sets ([`runtime::RunOptions::cancel`]).

#![forbid(unsafe_code)]

pub mod gformat;
pub mod input_file;
pub mod master;
pub mod recorder;
pub mod runtime;
pub mod scenario;
pub mod signal;
pub mod simulate;
pub mod simulate3;
pub mod sink;
pub mod ssp_front;
pub mod system;
pub mod value;
