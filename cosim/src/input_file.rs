//! The input file of `harness simulate`, for FMI 2.0 and FMI 3.0 alike: a CSV with a `time`
//! column and one column per input, applied as fmpy 0.3.32's `Input` class applies it to a
//! co-simulation FMU.
//!
//! - every column names an input or a tunable variable, the variables fmpy's `Input` sets;
//!   fmpy ignores any other column, this refuses it by name, as it refuses a column naming no
//!   variable;
//! - a continuous Real (FMI 3.0: Float32, Float64) is interpolated linearly, anything else
//!   held ([`crate::signal::Table::value`]), before every step, at the step's start;
//! - a repeated time, and for a held variable of variability discrete or tunable a change of
//!   value, is an event, a communication point of its own when the FMU can take a variable
//!   step (fmpy's `findEvents`, on the values as read);
//! - fmpy casts each column to its variable's type before it interpolates: an integer column
//!   truncates toward zero (so 1.7 is 1 and -1.7 is -1), a Boolean is true when non-zero, a
//!   Float32 column is rounded to Float32 and then interpolated in Float64, whose result is
//!   rounded to Float32 again. The same is done here, except that numpy's cast of a value
//!   out of the integer type's range wraps or gives an arbitrary value (300 for an Int8 is
//!   44): such a value is refused, naming the file, the row and the column.

use std::collections::HashSet;
use std::path::Path;

use crate::recorder::Num;
use crate::scenario;
use crate::signal::{CsvColumns, Interpolation, Signal, SignalError, TableSource};
use crate::simulate::SimulateError;
use crate::system::{Port, Stimulus, ValueType};

/// A variable as a column of the input file sees it, from either standard's description.
pub(crate) struct InputTarget {
    /// The port the column drives, named as the column.
    pub port: Port,
    /// An input or a tunable variable, the variables a column may drive.
    pub settable: bool,
    pub interpolation: Interpolation,
    /// What the variable is when no column can drive it (`a String variable`).
    pub refused: Option<String>,
}

/// The variables of an FMU as the input file needs them.
pub(crate) struct Variables<'a> {
    /// Every variable's name, for suggestions.
    pub names: Vec<&'a str>,
    /// The inputs' names: an input without a column gets a warning.
    pub inputs: Vec<&'a str>,
}

impl<'a> Variables<'a> {
    /// The variables of a description, as `(name, is an input)` in its order.
    pub fn of(variables: impl IntoIterator<Item = (&'a str, bool)>) -> Variables<'a> {
        let (mut names, mut inputs) = (Vec::new(), Vec::new());
        for (name, input) in variables {
            names.push(name);
            if input {
                inputs.push(name);
            }
        }
        Variables { names, inputs }
    }
}

/// The range of the values an integer type holds, as `f64`s: the least, and the bound the
/// truncated value must stay below.
fn integer_range(ty: ValueType) -> Option<(f64, f64)> {
    macro_rules! range {
        ($t:ty) => {
            Some((<$t>::MIN as f64, <$t>::MAX as f64 + 1.0))
        };
    }
    match ty {
        ValueType::Int8 => range!(i8),
        ValueType::UInt8 => range!(u8),
        ValueType::Int16 => range!(i16),
        ValueType::UInt16 => range!(u16),
        ValueType::Int32 => range!(i32),
        ValueType::UInt32 => range!(u32),
        ValueType::Int64 => range!(i64),
        ValueType::UInt64 => range!(u64),
        _ => None,
    }
}

/// The stimuli of the input file `file` on the FMU at `fmu_path`, whose variables `target`
/// looks up by name, and the times of the file's events, sorted, without duplicates.
/// `warn` gets a warning for each input without a column.
pub(crate) fn stimuli(
    file: &Path,
    fmu_path: &Path,
    target: impl Fn(&str) -> Option<InputTarget>,
    variables: &Variables<'_>,
    warn: &mut dyn FnMut(String),
) -> Result<(Vec<Stimulus>, Vec<f64>), SimulateError> {
    let columns = CsvColumns::read(file).map_err(|e| match &e {
        // A cell of space-separated elements, of a column no cell of which could be read.
        SignalError::NotANumber { column, .. } => match target(column) {
            Some(InputTarget {
                refused: Some(what),
                ..
            }) => {
                SimulateError::Usage(format!("{}: column \"{column}\" is {what}", file.display()))
            }
            _ => e.into(),
        },
        _ => e.into(),
    })?;
    let mut drives = Vec::new();
    let mut events = Vec::new();
    let mut used: HashSet<&str> = HashSet::new();
    for (name, values) in &columns.columns {
        let usage = |m: String| SimulateError::Usage(format!("{}: {m}", file.display()));
        let target = target(name).ok_or_else(|| {
            usage(format!(
                "column \"{name}\" names no variable of {}{}",
                fmu_path.display(),
                scenario::suggest(name, variables.names.iter().copied())
            ))
        })?;
        if !target.settable {
            return Err(usage(format!(
                "column \"{name}\" is not an input (nor a tunable variable) of {}",
                fmu_path.display()
            )));
        }
        if let Some(what) = &target.refused {
            return Err(usage(format!("column \"{name}\" is {what}")));
        }
        if let Some((least, bound)) = integer_range(target.port.ty) {
            if let Some(k) = values
                .iter()
                .position(|v| !(v.trunc() >= least && v.trunc() < bound))
            {
                return Err(usage(format!(
                    "row {}, column \"{name}\": {} does not fit the {} input (from {} to {})",
                    // Row 1 is the header.
                    k + 2,
                    Num(values[k]),
                    target.port.ty.fmi3_name(),
                    least as i128,
                    bound as i128 - 1
                )));
            }
        }
        // A present column always yields a table.
        let Some(mut table) = columns.table(name, target.interpolation) else {
            continue;
        };
        events.extend(table.event_times());
        if target.port.ty == ValueType::Float32 {
            for v in &mut table.values {
                *v = f64::from(*v as f32);
            }
        }
        drives.push(Stimulus {
            port: target.port,
            signal: Signal::Table(TableSource::read(file.to_path_buf(), name.clone(), table)),
            label: format!("{} column \"{name}\"", file.display()),
        });
        used.insert(name);
    }
    for input in &variables.inputs {
        if !used.contains(input) {
            warn(format!(
                "{}: no column for input \"{input}\"",
                file.display()
            ));
        }
    }
    // A repeated time is an event at that time (fmpy's findEvents).
    events.sort_by(f64::total_cmp);
    events.dedup();
    Ok((drives, events))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_ranges_take_truncated_values_up_to_the_largest() {
        let fits = |ty, v: f64| {
            let (least, bound) = integer_range(ty).unwrap();
            v.trunc() >= least && v.trunc() < bound
        };
        assert!(fits(ValueType::Int8, 127.9) && fits(ValueType::Int8, -128.9));
        assert!(!fits(ValueType::Int8, 128.0) && !fits(ValueType::Int8, -129.0));
        assert!(fits(ValueType::UInt8, -0.5) && !fits(ValueType::UInt8, -1.0));
        assert!(fits(ValueType::Int32, 2147483647.0) && !fits(ValueType::Int32, 2147483648.0));
        // 2^64 - 2048, the largest f64 below 2^64, fits; 2^64 (what 18446744073709551615
        // reads as) does not.
        assert!(fits(ValueType::UInt64, 18446744073709549568.0));
        assert!(!fits(ValueType::UInt64, 18446744073709551615.0));
        assert!(!fits(ValueType::Int64, 9223372036854775808.0));
        assert!(integer_range(ValueType::Float32).is_none());
    }
}
