//! `fsic_cosim._native`: the harness's in-memory run API, its metrics and fsic's analysis as
//! a Python extension module.
//!
//! - [`logs`]: the FMUs' log lines of a run, kept while the GIL is released and handed to
//!   `logging` (the `fsic_cosim` logger) when the call returns.
//! - [`bundle`]: a system file and every file it names (FMUs, tables) as bytes, the form in
//!   which a system is pickled and sent to machines that share no files; each process writes
//!   an FMU out and loads it once, keyed by its SHA-256.
//! - [`system`]: `load`, the `System` class and its runs (the GIL released, signals checked
//!   every 10 ms), `Result` with its NumPy columns; [`run_args`]: a run's options from Python
//!   values (sets of variables typed, as the engine takes them).
//! - [`metrics`]: the typed metric specs `Compliance`, `MaxAbs`, `Stability`, `RmsError`.
//! - [`analysis`]: compliance, sensitivities and stability boundaries of fsic's analysis;
//! - [`describe`]: an FMU's model description (variables, types, start values, ranges, units)
//!   from the importer's reader, for the studies and users that need start values;
//! - [`examples`]: the paper's closed loops of the crate `closed_loop`, as system files;
//! - [`ssp_export`]: a system file as an SSP archive, for systems built in Python;
//! - [`vocabulary`]: the controller modes and plant models by name, with their FMU codes and
//!   report labels, from the maths crates.
//!
//! The exception classes follow the harness's classes of failure (its exit codes): a usage
//! error, an FMU that cannot be loaded, an FMU that fails during a run, an output that cannot
//! be written.

#![forbid(unsafe_code)]

mod analysis;
mod bundle;
mod describe;
mod examples;
mod logs;
mod metrics;
mod run_args;
mod ssp_export;
mod system;
mod vocabulary;

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyUserWarning};
use pyo3::prelude::*;

create_exception!(
    _native,
    CosimError,
    PyException,
    "Base class of every error of fsic_cosim; the message is the harness's."
);
create_exception!(
    _native,
    UsageError,
    CosimError,
    "A system, option or value the harness refuses (the harness's exit code 2)."
);
create_exception!(
    _native,
    FmuLoadError,
    CosimError,
    "An FMU that cannot be unpacked, read, loaded or instantiated (exit code 3)."
);
create_exception!(
    _native,
    FmuFailure,
    CosimError,
    "An FMU failed during a run (exit code 4); `result` holds the rows recorded before."
);
create_exception!(
    _native,
    OutputError,
    CosimError,
    "The results could not be recorded (exit code 5)."
);
create_exception!(
    _native,
    CosimWarning,
    PyUserWarning,
    "A warning of the harness (a stop time off the grid, an FMU's model description)."
);
create_exception!(
    _native,
    EarlyEndWarning,
    CosimWarning,
    "A run that an FMU ended early with fmi2Discard and fmi2Terminated: its results are returned."
);

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("CosimError", py.get_type::<CosimError>())?;
    m.add("UsageError", py.get_type::<UsageError>())?;
    m.add("FmuLoadError", py.get_type::<FmuLoadError>())?;
    m.add("FmuFailure", py.get_type::<FmuFailure>())?;
    m.add("OutputError", py.get_type::<OutputError>())?;
    m.add("CosimWarning", py.get_type::<CosimWarning>())?;
    m.add("EarlyEndWarning", py.get_type::<EarlyEndWarning>())?;
    m.add("BUILD_ID", fsic::BUILD_ID)?;
    // The plant's maths build, which the FMUs the package carries are checked against.
    m.add("PLANT_BUILD_ID", joint::BUILD_ID)?;
    system::register(m)?;
    metrics::register(m)?;
    analysis::register(m)?;
    bundle::register(m)?;
    vocabulary::register(m)?;
    describe::register(m)?;
    ssp_export::register(m)?;
    examples::register(m)?;
    Ok(())
}
