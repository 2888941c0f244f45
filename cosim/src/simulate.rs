//! One FMU, the way `fmpy simulate` runs a co-simulation FMU (fmpy 0.3.32's
//! `simulateCS`): the front-end of `harness simulate`, which makes a [`System`] of the one
//! instance and an fmpy [`Grid`] from the FMU's model description, the options and an input
//! file.
//!
//! - start and stop from the options, else the default experiment, else 0 and start + 1; the
//!   step (fmpy's `--output-interval`) from the options, else the default experiment's
//!   `stepSize` doubled until at most 1000 steps, else fmpy's [`auto_interval`];
//! - input columns are applied at the start of each step, with fmpy's interpolation, and
//!   their discontinuities become extra communication points when the FMU can handle a
//!   variable step ([`crate::input_file`], shared with FMI 3.0);
//! - the recorded columns are the outputs (else the first five variables), Reals first, then
//!   Integers and Enumerations, then Booleans (fmpy's recorder order), named bare.
//!
//! Unlike fmpy, an input-file column that is not an input (nor a tunable variable) is refused
//! rather than ignored, and an input without a column gets a warning.

use std::path::{Path, PathBuf};

use model_description::{Causality, ModelDescription, ScalarVariable, Variability, VariableType};

use crate::input_file::{self, InputTarget, Variables};
use crate::master::Grid;
use crate::recorder::Num;
use crate::scenario::{self, resolve, values};
use crate::signal::SignalError;
use crate::system::{Algorithm, Experiment, Instance, Port, StartValue, Stimulus, System};

/// What `fmpy simulate` takes besides the FMU.
#[derive(Debug, Clone, Default)]
pub struct SimulateOptions {
    /// A CSV with a `time` column and one column per input.
    pub input_file: Option<PathBuf>,
    /// `name=value` pairs as the command line gives them (`--start-values`), parsed against
    /// each variable's type.
    pub start_values: Vec<String>,
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    /// The output interval, which is the communication step (fmpy's `--output-interval`).
    pub step: Option<f64>,
}

/// Why the run cannot be made as asked.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    /// An option, a start value or the input file does not fit the FMU.
    #[error("{0}")]
    Usage(String),
    /// The input file cannot be read.
    #[error(transparent)]
    Signal(#[from] SignalError),
}

/// The system of one FMU and how to run it.
#[derive(Debug, Clone)]
pub struct Single {
    pub system: System,
    /// The fmpy grid: regular points and the input file's events.
    pub grid: Grid,
    /// The recorded columns' names: the bare variable names, as fmpy writes them.
    pub names: Vec<String>,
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

/// fmpy's output interval, which is the communication step: the option, else `preferred`
/// (the DefaultExperiment's `stepSize`; for FMI 3.0 `fixedInternalStepSize` first) doubled
/// until there are at most 1000 intervals, else [`auto_interval`].
pub(crate) fn output_interval(
    option: Option<f64>,
    preferred: Option<f64>,
    start: f64,
    stop: f64,
) -> Result<f64, SimulateError> {
    let interval = match (option, preferred) {
        (Some(h), _) => h,
        (None, Some(mut h)) => {
            while (stop - start) / h > 1000.0 {
                h *= 2.0;
            }
            h
        }
        (None, None) => auto_interval(stop - start),
    };
    if !(interval.is_finite() && interval > 0.0) {
        return Err(SimulateError::Usage(format!(
            "step {} must be finite and > 0",
            Num(interval)
        )));
    }
    Ok(interval)
}

/// The start and stop of a run: the options, else the default experiment, else 0 and
/// start + 1.
pub(crate) fn start_stop(
    options: &SimulateOptions,
    experiment: &model_description::DefaultExperiment,
) -> Result<(f64, f64), SimulateError> {
    let start = options.start_time.or(experiment.start_time).unwrap_or(0.0);
    let stop = options
        .stop_time
        .or(experiment.stop_time)
        .unwrap_or(start + 1.0);
    if !(start.is_finite() && stop.is_finite() && stop > start) {
        return Err(SimulateError::Usage(format!(
            "stop time {} must be after start time {}",
            Num(stop),
            Num(start)
        )));
    }
    Ok((start, stop))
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

/// The run of the FMU at `fmu_path`, whose model description is `md`, as `fmpy simulate`
/// makes it. `warn` gets the warnings as they arise (an input without a column, a
/// `no_feedthrough`-like defect of the model description).
pub fn prepare(
    fmu_path: &Path,
    md: &ModelDescription,
    options: &SimulateOptions,
    warn: &mut dyn FnMut(String),
) -> Result<Single, SimulateError> {
    let instance_name = md
        .co_simulation
        .as_ref()
        .map(|cs| cs.model_identifier.clone())
        .unwrap_or_default();
    let experiment = md.default_experiment.clone().unwrap_or_default();
    let (start, stop) = start_stop(options, &experiment)?;
    let interval = output_interval(options.step, experiment.step_size, start, stop)?;
    let variable = |name: &str| -> Result<&ScalarVariable, SimulateError> {
        md.variable(name).ok_or_else(|| {
            SimulateError::Usage(format!(
                "{}: no variable \"{name}\"{}",
                fmu_path.display(),
                scenario::suggest(name, md.model_variables.iter().map(|v| v.name.as_str()))
            ))
        })
    };
    let port = |sv: &ScalarVariable| {
        Port::scalar(
            0,
            sv.value_reference,
            values::value_type(sv),
            sv.name.clone(),
        )
    };

    let mut start_values = Vec::new();
    for pair in &options.start_values {
        let (name, text) = pair.split_once('=').ok_or_else(|| {
            SimulateError::Usage(format!("--start-values {pair}: expected name=value"))
        })?;
        let sv = variable(name.trim())?;
        let value = scenario::text_value(md, sv, text.trim())
            .map_err(|m| SimulateError::Usage(format!("--start-values {pair}: {m}")))?;
        let set_phase = scenario::settable(sv)
            .map_err(|m| SimulateError::Usage(format!("--start-values {pair}: {name} {m}")))?;
        start_values.push(StartValue {
            port: port(sv),
            value,
            phase: set_phase,
        });
    }

    let (drives, events) = match &options.input_file {
        Some(file) => input_file::stimuli(
            file,
            fmu_path,
            |name| {
                let sv = md.variable(name)?;
                Some(InputTarget {
                    port: port(sv),
                    settable: sv.causality == Causality::Input
                        || sv.variability == Variability::Tunable,
                    interpolation: scenario::default_interpolation(sv),
                    refused: matches!(sv.ty, VariableType::String { .. })
                        .then(|| "a String variable".to_string()),
                })
            },
            &Variables::of(
                md.model_variables
                    .iter()
                    .map(|v| (v.name.as_str(), v.causality == Causality::Input)),
            ),
            warn,
        )?,
        None => (Vec::new(), Vec::new()),
    };

    let records: Vec<Port> = default_records(md).into_iter().map(port).collect();
    let variable_step = md
        .co_simulation
        .as_ref()
        .is_some_and(|cs| cs.can_handle_variable_communication_step_size);
    single(
        fmu_path,
        md,
        instance_name,
        Experiment {
            start,
            stop,
            step: interval,
            tolerance: experiment.tolerance,
        },
        (start_values, drives, records),
        events,
        variable_step,
        warn,
    )
}

/// The one-instance system of a `simulate` run and its fmpy grid, for both FMI versions:
/// the instance's feedthrough from `md` (an FMI 3.0 FMU's FMI 2.0 view), its start values,
/// the input file's stimuli and the recorded ports, Gauss-Seidel over the one instance, and
/// the grid of `experiment.step` with the input file's `events`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn single(
    fmu_path: &Path,
    md: &ModelDescription,
    instance_name: String,
    experiment: Experiment,
    (start_values, stimuli, records): (Vec<StartValue>, Vec<Stimulus>, Vec<Port>),
    events: Vec<f64>,
    variable_step: bool,
    warn: &mut dyn FnMut(String),
) -> Result<Single, SimulateError> {
    let mut feedthrough_warnings = Vec::new();
    let feedthrough = resolve::feedthrough(md, &[], &instance_name, &mut feedthrough_warnings)
        .map_err(SimulateError::Usage)?;
    for w in feedthrough_warnings {
        warn(w);
    }
    let (interval, stop) = (experiment.step, experiment.stop);
    let system = System {
        fmus: vec![std::path::absolute(fmu_path).unwrap_or_else(|_| fmu_path.to_path_buf())],
        instances: vec![Instance {
            name: instance_name,
            fmu: 0,
            feedthrough,
            no_feedthrough: Vec::new(),
        }],
        experiment,
        algorithm: Algorithm::GaussSeidel,
        order: vec![0],
        start_values,
        connections: Vec::new(),
        stimuli,
        records,
    };
    let names = system.records.iter().map(|r| r.name.clone()).collect();
    Ok(Single {
        system,
        grid: Grid::Fmpy {
            interval,
            stop,
            events,
            variable_step,
        },
        names,
    })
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
