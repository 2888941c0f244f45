//! `harness simulate`: one FMU, the way `fmpy simulate` runs a co-simulation FMU.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use model_description::{Causality, ModelDescription, ScalarVariable, Variability, VariableType};

use cosim::master::Grid;
use cosim::recorder::Num;
use cosim::runtime::{self, Limits, LogOptions, Simulation};
use cosim::scenario::{self, resolve, values};
use cosim::signal::{CsvColumns, Signal, TableSource};
use cosim::sink::CsvSink;
use cosim::system::{Algorithm, Experiment, Instance, Port, StartValue, Stimulus, System};
use fmi_import::Fmu;

use super::{refuse_overwriting_inputs, report, AppError, Report, Warn};

/// Options of `harness simulate`.
#[derive(Debug, Clone, Default)]
pub struct SimulateOptions {
    pub input_file: Option<PathBuf>,
    /// `name=value` pairs.
    pub start_values: Vec<String>,
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    /// The output interval, which is the communication step (fmpy's `--output-interval`).
    pub step: Option<f64>,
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

/// fmpy's `auto_interval`: a round interval dividing `t` into 500 to 1000 steps.
pub fn auto_interval(t: f64) -> f64 {
    // `np.round` rounds half to even, as `f64::round_ties_even` does.
    let mut h = 10f64.powf(t.log10().round_ties_even() - 3.0);
    let n = t / h;
    if n >= 2500.0 {
        h *= 5.0;
    } else if n >= 2000.0 {
        h *= 4.0;
    } else if n >= 1000.0 {
        h *= 2.0;
    } else if n <= 200.0 {
        h /= 5.0;
    } else if n <= 250.0 {
        h /= 4.0;
    } else if n <= 500.0 {
        h /= 2.0;
    }
    h
}

/// The variables fmpy records by default, in the column order its recorder gives them: the
/// outputs (else the first five variables), Reals first, then Integers and Enumerations,
/// then Booleans; Strings and a variable named `time` are left out.
fn default_records(md: &ModelDescription) -> Vec<&ScalarVariable> {
    let outputs: Vec<&ScalarVariable> = md
        .model_variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    let chosen = if outputs.is_empty() {
        md.model_variables.iter().take(5).collect()
    } else {
        outputs
    };
    let of = |pred: fn(&VariableType) -> bool| {
        chosen
            .iter()
            .copied()
            .filter(move |v| v.name != "time" && pred(&v.ty))
    };
    of(|t| matches!(t, VariableType::Real { .. }))
        .chain(of(|t| {
            matches!(
                t,
                VariableType::Integer { .. } | VariableType::Enumeration { .. }
            )
        }))
        .chain(of(|t| matches!(t, VariableType::Boolean { .. })))
        .collect()
}

/// `harness simulate`: one FMU, the way `fmpy simulate` runs a co-simulation FMU.
pub fn simulate(fmu_path: &Path, options: &SimulateOptions) -> Result<Report, AppError> {
    let fmu = Arc::new(Fmu::load(fmu_path)?);
    let md = fmu.model_description();
    let mut warnings = Vec::new();
    options.warn.fmu(&mut warnings, &fmu, options.verbose);
    let instance_name = md
        .co_simulation
        .as_ref()
        .map(|cs| cs.model_identifier.clone())
        .unwrap_or_default();
    let experiment = md.default_experiment.clone().unwrap_or_default();
    let start = options.start_time.or(experiment.start_time).unwrap_or(0.0);
    let stop = options
        .stop_time
        .or(experiment.stop_time)
        .unwrap_or(start + 1.0);
    if !(start.is_finite() && stop.is_finite() && stop > start) {
        return Err(AppError::Usage(format!(
            "stop time {} must be after start time {}",
            Num(stop),
            Num(start)
        )));
    }
    let interval = match options.step {
        Some(h) => h,
        None => match experiment.step_size {
            Some(mut h) => {
                while (stop - start) / h > 1000.0 {
                    h *= 2.0;
                }
                h
            }
            None => auto_interval(stop - start),
        },
    };
    if !(interval.is_finite() && interval > 0.0) {
        return Err(AppError::Usage(format!(
            "step {} must be finite and > 0",
            Num(interval)
        )));
    }
    let variable = |name: &str| -> Result<&ScalarVariable, AppError> {
        md.variable(name).ok_or_else(|| {
            AppError::Usage(format!(
                "{}: no variable \"{name}\"{}",
                fmu_path.display(),
                scenario::suggest(name, md.model_variables.iter().map(|v| v.name.as_str()))
            ))
        })
    };
    let port = |sv: &ScalarVariable| Port {
        instance: 0,
        vr: sv.value_reference,
        ty: values::value_type(sv),
        name: sv.name.clone(),
    };

    let mut start_values = Vec::new();
    for pair in &options.start_values {
        let (name, text) = pair.split_once('=').ok_or_else(|| {
            AppError::Usage(format!("--start-values {pair}: expected name=value"))
        })?;
        let sv = variable(name.trim())?;
        let value = scenario::text_value(md, sv, text.trim())
            .map_err(|m| AppError::Usage(format!("--start-values {pair}: {m}")))?;
        let set_phase = scenario::settable(sv)
            .map_err(|m| AppError::Usage(format!("--start-values {pair}: {name} {m}")))?;
        start_values.push(StartValue {
            port: port(sv),
            value,
            phase: set_phase,
        });
    }

    let mut drives = Vec::new();
    let mut events = Vec::new();
    if let Some(input_file) = &options.input_file {
        let columns = CsvColumns::read(input_file)?;
        let mut used: HashSet<String> = HashSet::new();
        for (name, _) in &columns.columns {
            let sv = md.variable(name).ok_or_else(|| {
                AppError::Usage(format!(
                    "{}: column \"{name}\" names no variable of {}{}",
                    input_file.display(),
                    fmu_path.display(),
                    scenario::suggest(name, md.model_variables.iter().map(|v| v.name.as_str()))
                ))
            })?;
            if sv.causality != Causality::Input && sv.variability != Variability::Tunable {
                return Err(AppError::Usage(format!(
                    "{}: column \"{name}\" is not an input (nor a tunable variable) of {}",
                    input_file.display(),
                    fmu_path.display()
                )));
            }
            if matches!(sv.ty, VariableType::String { .. }) {
                return Err(AppError::Usage(format!(
                    "{}: column \"{name}\" is a String variable",
                    input_file.display()
                )));
            }
            let interpolation = scenario::default_interpolation(sv);
            // A present column always yields a table.
            if let Some(table) = columns.table(name, interpolation) {
                events.extend(table.event_times());
                drives.push(Stimulus {
                    port: port(sv),
                    signal: Signal::Table(TableSource::read(
                        input_file.clone(),
                        name.clone(),
                        table,
                    )),
                    label: format!("{} column \"{name}\"", input_file.display()),
                });
            }
            used.insert(name.clone());
        }
        for sv in md
            .model_variables
            .iter()
            .filter(|v| v.causality == Causality::Input)
        {
            if !used.contains(&sv.name) {
                options.warn.emit(
                    &mut warnings,
                    format!(
                        "{}: no column for input \"{}\"",
                        input_file.display(),
                        sv.name
                    ),
                );
            }
        }
        // A repeated time is an event at that time (fmpy's findEvents).
        events.sort_by(f64::total_cmp);
        events.dedup();
    }

    let records: Vec<Port> = default_records(md).into_iter().map(port).collect();
    let variable_step = md
        .co_simulation
        .as_ref()
        .is_some_and(|cs| cs.can_handle_variable_communication_step_size);
    let mut feedthrough_warnings = Vec::new();
    let feedthrough = resolve::feedthrough(md, &[], &instance_name, &mut feedthrough_warnings)
        .map_err(AppError::Usage)?;
    for w in feedthrough_warnings {
        options.warn.emit(&mut warnings, w);
    }
    let system = System {
        fmus: vec![std::path::absolute(fmu_path).unwrap_or_else(|_| fmu_path.to_path_buf())],
        instances: vec![Instance {
            name: instance_name,
            fmu: 0,
            feedthrough,
            no_feedthrough: Vec::new(),
        }],
        experiment: Experiment {
            start,
            stop,
            step: interval,
            tolerance: experiment.tolerance,
        },
        algorithm: Algorithm::GaussSeidel,
        order: vec![0],
        start_values,
        connections: Vec::new(),
        stimuli: drives,
        records,
    };
    let output = options.output.clone().unwrap_or_else(|| {
        let stem = fmu_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "fmu".into());
        PathBuf::from(format!("{stem}_out.csv"))
    });
    let mut inputs: Vec<(&str, &Path)> = vec![("FMU", fmu_path)];
    if let Some(input_file) = &options.input_file {
        inputs.push(("input file", input_file));
    }
    refuse_overwriting_inputs(&output, &inputs)?;
    let names: Vec<String> = system.records.iter().map(|r| r.name.clone()).collect();
    let simulation = Simulation::with_fmus(system, vec![fmu.clone()])?;
    let run_options = runtime::RunOptions {
        limits: options.limits,
        log: options.log,
        grid: Some(Grid::Fmpy {
            interval,
            stop,
            events,
            variable_step,
        }),
        cancel: options.cancel.clone(),
        // fmpy sets the inputs at t_0 inside initialisation mode only.
        inputs_before_initialization: false,
        ..runtime::RunOptions::default()
    };
    let mut sink = CsvSink::new(&output, options.limits.max_csv_bytes).with_names(names);
    let outcome = simulation.run(&run_options, &mut sink)?;
    Ok(report(output, outcome, warnings))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_interval_matches_fmpy() {
        // fmpy.util.auto_interval for a few spans (values computed by its formula).
        assert_eq!(auto_interval(1.0), 0.002);
        assert_eq!(auto_interval(10.0), 0.02);
        assert_eq!(auto_interval(2.0), 0.004);
        assert_eq!(auto_interval(3.0), 0.005);
        assert!((auto_interval(0.35) - 0.0005).abs() < 1e-18);
    }
}
