//! `harness simulate`: one FMU, the way `fmpy simulate` runs a co-simulation FMU
//! (the front-end is `cosim::simulate`).

#![forbid(unsafe_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use cosim::runtime::{self, Limits, LogOptions, Simulation};
use cosim::simulate;
use cosim::sink::CsvSink;
use fmi_import::Fmu;

use super::{refuse_overwriting_inputs, report, AppError, Report, Warn};

/// Options of `harness simulate`.
#[derive(Debug, Clone, Default)]
pub struct SimulateOptions {
    /// The input file, start values, start and stop, step.
    pub run: simulate::SimulateOptions,
    /// Default: `<fmu stem>_out.csv` in the current directory.
    pub output: Option<PathBuf>,
    pub log: LogOptions,
    pub limits: Limits,
    /// Where warnings go as they arise (default: into the report).
    pub warn: Warn,
    /// List every alias of the FMU, not only their count.
    pub verbose: bool,
    /// Set it to stop the run between two steps ([`Report::cancelled_at`]).
    pub cancel: Option<Arc<AtomicBool>>,
}

/// `harness simulate`: loads the FMU, makes its run as fmpy does, and runs it into a CSV
/// file.
pub fn simulate(fmu_path: &Path, options: &SimulateOptions) -> Result<Report, AppError> {
    let fmu = Arc::new(Fmu::load(fmu_path)?);
    let mut warnings = Vec::new();
    options.warn.fmu(&mut warnings, &fmu, options.verbose);
    let single = simulate::prepare(fmu_path, fmu.model_description(), &options.run, &mut |w| {
        options.warn.emit(&mut warnings, w)
    })?;
    let output = options.output.clone().unwrap_or_else(|| {
        let stem = fmu_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "fmu".into());
        PathBuf::from(format!("{stem}_out.csv"))
    });
    let mut inputs: Vec<(&str, &Path)> = vec![("FMU", fmu_path)];
    if let Some(input_file) = &options.run.input_file {
        inputs.push(("input file", input_file));
    }
    refuse_overwriting_inputs(&output, &inputs)?;
    let simulation = Simulation::with_fmus(single.system, vec![fmu.clone()])?;
    let run_options = runtime::RunOptions {
        limits: options.limits,
        log: options.log,
        grid: Some(single.grid),
        cancel: options.cancel.clone(),
        // fmpy sets the inputs at t_0 inside initialisation mode only.
        inputs_before_initialization: false,
        ..runtime::RunOptions::default()
    };
    let mut sink = CsvSink::new(&output, options.limits.max_csv_bytes).with_names(single.names);
    let outcome = simulation.run(&run_options, &mut sink)?;
    Ok(report(output, outcome, warnings))
}
