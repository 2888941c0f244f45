//! `_export_ssp(system_file, out, name, drop_stimuli)`: a system file written as an SSP 1.0
//! archive by the engine's SSP export, as `harness export-ssp` writes it, so that a system
//! built in Python (`fsic_cosim.SystemBuilder.to_ssp`) reaches libcosim and ecos. The file
//! is resolved against its FMUs' model descriptions first: the connectors' kinds, units and
//! the parameter sets come from them.

use std::path::PathBuf;

use cosim::scenario::{Overrides, Scenario};
use cosim::ssp_front::{self, ExportError, ExportOptions, ScenarioExportError};
use pyo3::prelude::*;

use crate::system::run_error;
use crate::{OutputError, UsageError};

/// Writes the system file `system` as the archive `out`; returns the export's warnings.
#[pyfunction]
#[pyo3(signature = (system, out, name, drop_stimuli=false))]
fn _export_ssp(
    py: Python<'_>,
    system: PathBuf,
    out: PathBuf,
    name: String,
    drop_stimuli: bool,
) -> PyResult<Vec<String>> {
    py.detach(|| {
        let parsed = Scenario::read(&system)
            .map_err(|e| UsageError::new_err(format!("{}: {e}", system.display())))?;
        let options = ExportOptions {
            drop_stimuli,
            name,
            ..ExportOptions::default()
        };
        let (_, warnings) =
            ssp_front::export_scenario(&parsed, &Overrides::default(), &options, &out).map_err(
                |e| match e {
                    ScenarioExportError::Run(e) => run_error(e),
                    ScenarioExportError::Export(ExportError::Stimuli(labels)) => {
                        UsageError::new_err(format!(
                            "SSP 1.0 cannot hold stimuli, and the system has {}: {}; pass \
                             drop_stimuli=True to export without them (the inputs then keep \
                             their start values)",
                            labels.len(),
                            labels.join(", ")
                        ))
                    }
                    ScenarioExportError::Export(e @ ExportError::Unsupported(_)) => {
                        UsageError::new_err(e.to_string())
                    }
                    ScenarioExportError::Export(e) => {
                        OutputError::new_err(format!("{}: {e}", out.display()))
                    }
                },
            )?;
        Ok(warnings)
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_export_ssp, m)?)
}
