//! The SSP 1.0 front-end: an `.ssp` archive, a `SystemStructure.ssd` or a directory holding one
//! becomes a resolved [`crate::system::System`] ([`import`]), and a resolved system becomes an
//! `.ssp` archive ([`export`]). Both go through the `ssp` crate's typed model; its reader
//! resolves the namespaces whatever prefixes a file binds, refuses with file, line and element
//! whatever would change the meaning of the system, and lists what it leaves aside.
//!
//! What the import supports, and where it differs from the TOML front-end:
//!
//! - components of type `application/x-fmu-sharedlibrary` (the default when `type` is
//!   omitted), each an instance named after the component, in document order (the execution
//!   order of Gauss-Seidel); `source` relative to the SSD, or to the archive's root;
//! - connectors, checked against the FMU's variables (a connector that names no variable, or
//!   one of another type, is refused at the `ssd:Connector`);
//! - connections from an output to an input, with `ssc:LinearTransformation` (`input = factor *
//!   output + offset`, floating-point ends only, a [`crate::system::Transform`]);
//! - parameter bindings, inline or from `.ssv` files, applied in document order, a later value
//!   winning; `--parameter-set NAME` applies only the sets of that name; a warning when a
//!   component's sets carry different names and none is chosen; `--set` wins over every set;
//! - the experiment: `ssd:DefaultExperiment` startTime (default 0) and stopTime, the step from
//!   the Open Simulation Platform annotation (`osp:FixedStepAlgorithm baseStepSize`); `--step`
//!   and `--stop-time` win, and a run without a step or a stop time is refused with what to
//!   pass;
//! - the algorithm: Jacobi, as libcosim and ecos run an SSP, unless `--algorithm` says
//!   otherwise;
//! - the record list: every output of every instance, as for a TOML file without `[record]`.

pub mod export;
mod from_scenario;
pub mod import;

use std::path::Path;

pub use export::{export, to_ssd, write_archive, ExportError, ExportOptions, Exported};
pub use from_scenario::{export_scenario, ScenarioExportError};
pub use import::{load, resolve, SspInput, SspInputError, SspOptions};

/// Whether `path` is SSP input rather than a TOML system file: a directory, or a file named
/// `*.ssp` or `*.ssd`.
pub fn is_ssp_input(path: &Path) -> bool {
    path.is_dir()
        || path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("ssp") || e.eq_ignore_ascii_case("ssd"))
}
