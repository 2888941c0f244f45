//! A system file exported as an SSP archive: the file resolved with its overrides against its
//! FMUs (the connectors' kinds and units and the parameter sets come from their model
//! descriptions), then [`super::export`]ed. `harness export-ssp` and the Python package's
//! `SystemBuilder.to_ssp` both go through it.

use std::path::Path;

use super::export::{export, ExportError, ExportOptions, Exported};
use crate::runtime::{resolve_scenario, FmuCache, RunError};
use crate::scenario::{Overrides, Scenario};

/// Why a system file could not be exported.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioExportError {
    /// The file does not resolve, or an FMU cannot be loaded.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The resolved system cannot be an SSP archive, or the archive cannot be written.
    #[error(transparent)]
    Export(#[from] ExportError),
}

/// Exports `scenario` with `overrides` to the archive `out`; the records are explicit when the
/// file has a `[record]` list (`options.explicit_records` is taken from it). Returns what was
/// exported and the warnings of resolution and export.
pub fn export_scenario(
    scenario: &Scenario,
    overrides: &Overrides,
    options: &ExportOptions,
    out: &Path,
) -> Result<(Exported, Vec<String>), ScenarioExportError> {
    let cache = FmuCache::new();
    let (system, mut warnings) = resolve_scenario(scenario, overrides, &cache)?;
    let fmus = system
        .fmus
        .iter()
        .map(|p| cache.get(p))
        .collect::<Result<Vec<_>, _>>()
        .map_err(RunError::from)?;
    let descriptions: Vec<crate::scenario::Described<'_>> = fmus
        .iter()
        .map(|f| crate::scenario::Described::of(f))
        .collect();
    let options = ExportOptions {
        explicit_records: scenario.content().record.variables.is_some(),
        ..options.clone()
    };
    let exported = export(&system, &descriptions, &options, out)?;
    warnings.extend(exported.warnings.iter().cloned());
    Ok((exported, warnings))
}
