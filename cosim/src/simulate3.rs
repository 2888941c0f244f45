//! One FMI 3.0 FMU the way `fmpy simulate` runs it (fmpy 0.3.32's `simulateCS` over an
//! `FMU3Slave`): the FMI 3.0 counterpart of [`crate::simulate::prepare`], reading the FMU's
//! FMI 3.0 description, since its columns are of types and shapes FMI 2.0 does not have.
//!
//! What differs from FMI 2.0, as fmpy does it:
//! - the output interval is the CoSimulation's `fixedInternalStepSize`, else the
//!   DefaultExperiment's `stepSize`, doubled until there are at most 1000 intervals;
//! - the recorded columns are the outputs, aliases after all variables (fmpy lists them
//!   last), grouped by type in the order Float32, Float64, Int8 ... UInt64, Boolean, with
//!   Enumerations as Int64; String and Binary outputs are left out; an array is one column;
//! - start values are parsed as the variable's type, arrays as space-separated lists;
//! - an input file ([`crate::input_file`], the FMI 2.0 code) drives scalar inputs of every
//!   numeric type and Boolean; a column of an array input is refused by name, where fmpy
//!   would take space-separated elements.

use std::path::Path;

use model_description::fmi3::read::{parse_values, Causality, Description, Type, Values, Variable};
use model_description::{Initial, Variability};

use crate::input_file::{self, InputTarget, Variables};
use crate::scenario;
use crate::signal::Interpolation;
use crate::simulate::{
    output_interval, single, start_stop, SimulateError, SimulateOptions, Single,
};
use crate::system::{Array, Experiment, Phase, Port, StartValue, Value, ValueType};

/// fmpy's recorder order of the types.
const ORDER: [Type; 11] = [
    Type::Float32,
    Type::Float64,
    Type::Int8,
    Type::UInt8,
    Type::Int16,
    Type::UInt16,
    Type::Int32,
    Type::UInt32,
    Type::Int64,
    Type::UInt64,
    Type::Boolean,
];

/// The type the slave's get and set use (an Enumeration is an Int64).
pub fn value_type(ty: Type) -> ValueType {
    match ty {
        Type::Float32 => ValueType::Float32,
        Type::Float64 => ValueType::Float64,
        Type::Int8 => ValueType::Int8,
        Type::UInt8 => ValueType::UInt8,
        Type::Int16 => ValueType::Int16,
        Type::UInt16 => ValueType::UInt16,
        Type::Int32 => ValueType::Int32,
        Type::UInt32 => ValueType::UInt32,
        Type::Int64 | Type::Enumeration => ValueType::Int64,
        Type::UInt64 => ValueType::UInt64,
        Type::Boolean => ValueType::Boolean,
        Type::String => ValueType::String,
        Type::Binary => ValueType::Binary,
    }
}

/// The engine's value of parsed start values: a scalar, or an array of an array variable.
fn value(values: Values, array: bool) -> Value {
    macro_rules! one {
        ($($v:ident),+) => {
            match values {
                $(Values::$v(mut x) if !array && x.len() == 1 => Value::$v(x.remove(0)),
                  Values::$v(x) => Value::Array(Array::$v(x)),)+
            }
        };
    }
    one!(
        Float32, Float64, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Boolean,
        String, Binary
    )
}

/// When fmpy sets a start value of this variable (FMI 2.0's rules, which FMI 3.0 keeps,
/// structural parameters as parameters).
fn phase(v: &Variable) -> Result<Phase, String> {
    let initial = model_description::fmi3::read::effective_initial(v);
    let non_constant = v.variability != Variability::Constant;
    let parameter = matches!(
        v.causality,
        Causality::Parameter | Causality::StructuralParameter
    );
    if v.causality == Causality::Input
        || (non_constant && matches!(initial, Some(Initial::Exact | Initial::Approx)))
    {
        return Ok(Phase::Instantiated);
    }
    if (!parameter && v.variability == Variability::Tunable)
        || (non_constant && initial == Some(Initial::Exact))
    {
        return Ok(Phase::Initialization);
    }
    Err(format!("cannot be set: it is {}", v.causality.name()))
}

/// How an input-file column of this variable is read between its rows: linearly for a
/// continuous Float32 or Float64, held otherwise (fmpy's `Input`).
fn interpolation(v: &Variable) -> Interpolation {
    match (v.ty, v.variability) {
        (Type::Float32 | Type::Float64, Variability::Continuous) => Interpolation::Linear,
        _ => Interpolation::Hold,
    }
}

/// The run of the FMI 3.0 FMU at `fmu_path`, whose description is `d`, as `fmpy simulate`
/// makes it.
pub fn prepare(
    fmu_path: &Path,
    d: &Description,
    options: &SimulateOptions,
    warn: &mut dyn FnMut(String),
) -> Result<Single, SimulateError> {
    let instance_name = d.co_simulation.model_identifier.clone();
    let experiment = d.default_experiment.clone().unwrap_or_default();
    let (start, stop) = start_stop(options, &experiment)?;
    let preferred = d
        .co_simulation
        .fixed_internal_step_size
        .or(experiment.step_size);
    let interval = output_interval(options.step, preferred, start, stop)?;
    let port = |v: &Variable, name: &str| Port {
        instance: 0,
        vr: v.value_reference,
        ty: value_type(v.ty),
        dimensions: d.shape(v).unwrap_or_default(),
        name: name.to_string(),
    };

    let mut start_values = Vec::new();
    for pair in &options.start_values {
        let (name, text) = pair.split_once('=').ok_or_else(|| {
            SimulateError::Usage(format!("--start-values {pair}: expected name=value"))
        })?;
        let name = name.trim();
        let v = d.variable(name).ok_or_else(|| {
            SimulateError::Usage(format!(
                "{}: no variable \"{name}\"{}",
                fmu_path.display(),
                scenario::suggest(name, d.model_variables.iter().map(|v| v.name.as_str()))
            ))
        })?;
        let usage = |m: String| SimulateError::Usage(format!("--start-values {pair}: {m}"));
        let values = match v.ty {
            Type::String => Values::String(vec![text.to_string()]),
            Type::Binary => return Err(usage(format!("{name} is a Binary variable"))),
            ty => parse_values(ty, text.trim()).ok_or_else(|| {
                usage(format!("\"{}\" is not a {} value", text.trim(), ty.name()))
            })?,
        };
        let size = d.size(v).unwrap_or(1);
        if values.len() != size {
            return Err(usage(format!(
                "{name} has {size} values, {} given",
                values.len()
            )));
        }
        start_values.push(StartValue {
            port: port(v, name),
            value: value(values, v.is_array()),
            phase: phase(v).map_err(|m| usage(format!("{name} {m}")))?,
        });
    }

    let (stimuli, events) = match &options.input_file {
        Some(file) => input_file::stimuli(
            file,
            fmu_path,
            |name| {
                let v = d
                    .model_variables
                    .iter()
                    .find(|v| v.name == name || v.aliases.iter().any(|a| a == name))?;
                let shape = d.shape(v).unwrap_or_default();
                let refused = match v.ty {
                    Type::String | Type::Binary => Some(format!("a {} variable", v.ty.name())),
                    _ if v.is_array() => Some(format!(
                        "an array ({}{shape:?}); array inputs are not taken",
                        v.ty.name()
                    )),
                    _ => None,
                };
                Some(InputTarget {
                    port: port(v, name),
                    settable: v.causality == Causality::Input
                        || v.variability == Variability::Tunable,
                    interpolation: interpolation(v),
                    refused,
                })
            },
            &Variables::of(
                d.model_variables
                    .iter()
                    .map(|v| (v.name.as_str(), v.causality == Causality::Input)),
            ),
            warn,
        )?,
        None => (Vec::new(), Vec::new()),
    };

    // The outputs in the order of ModelVariables, then their aliases, as fmpy lists them.
    let outputs: Vec<(&Variable, &str)> = d
        .model_variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.name != "time")
        .map(|v| (v, v.name.as_str()))
        .chain(
            d.model_variables
                .iter()
                .filter(|v| v.causality == Causality::Output)
                .flat_map(|v| v.aliases.iter().map(move |a| (v, a.as_str()))),
        )
        .collect();
    let grouped = |t: Type| {
        outputs
            .iter()
            .filter(move |(v, _)| v.ty == t || (t == Type::Int64 && v.ty == Type::Enumeration))
    };
    let records: Vec<Port> = ORDER
        .iter()
        .flat_map(|&t| grouped(t))
        .map(|(v, name)| port(v, name))
        .collect();

    let view = d.fmi2_view();
    single(
        fmu_path,
        &view.model_description,
        instance_name,
        Experiment {
            start,
            stop,
            step: interval,
            tolerance: experiment.tolerance,
        },
        (start_values, stimuli, records),
        events,
        d.co_simulation.can_handle_variable_communication_step_size,
        warn,
    )
}
