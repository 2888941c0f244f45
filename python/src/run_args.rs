//! The options of one run, from the Python values of a `System.run` or `System.measure`
//! call: typed sets of variables, stimuli as system-file entries, the experiment and the
//! record list.

use cosim::scenario::{Overrides, Set, StimulusEntry, SystemFile};
use cosim::system::{Algorithm, Value};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

use crate::system::usage;

/// A Python value as system-file TOML.
fn to_toml(value: &Bound<'_, PyAny>, what: &str) -> PyResult<toml::Value> {
    if value.is_instance_of::<PyBool>() {
        Ok(toml::Value::Boolean(value.extract()?))
    } else if value.is_instance_of::<PyInt>() {
        Ok(toml::Value::Integer(value.extract()?))
    } else if value.is_instance_of::<PyFloat>() {
        Ok(toml::Value::Float(value.extract()?))
    } else if value.is_instance_of::<PyString>() {
        Ok(toml::Value::String(value.extract()?))
    } else if let Ok(d) = value.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, v) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| usage(format!("{what}: keys must be strings")))?;
            let v = to_toml(&v, &format!("{what}.{k}"))?;
            t.insert(k, v);
        }
        Ok(toml::Value::Table(t))
    } else if let Ok(f) = value.extract::<f64>() {
        // NumPy scalars and other numbers.
        if let Ok(i) = value.extract::<i64>() {
            if value.hasattr("dtype")?
                && value.getattr("dtype")?.getattr("kind")?.to_string() != "f"
            {
                return Ok(toml::Value::Integer(i));
            }
        }
        Ok(toml::Value::Float(f))
    } else if let Ok(items) = value.try_iter() {
        let mut list = Vec::new();
        for item in items {
            list.push(to_toml(&item?, what)?);
        }
        Ok(toml::Value::Array(list))
    } else {
        Err(usage(format!(
            "{what}: cannot use a value of type {}",
            value.get_type().name()?
        )))
    }
}

/// `set[name] = value` as a typed set of `instance.variable`; the front-end checks the
/// value against the variable's type.
fn typed_set(name: &str, value: &Bound<'_, PyAny>) -> PyResult<Set> {
    let value = match to_toml(value, name)? {
        toml::Value::Boolean(b) => Value::Boolean(b),
        toml::Value::Integer(i) => Value::Int64(i),
        toml::Value::Float(f) => Value::Float64(f),
        toml::Value::String(s) => Value::String(s),
        _ => {
            return Err(usage(format!(
                "set {name}: a value must be a number, a Boolean or a string"
            )))
        }
    };
    let (instance, variable) = name.split_once('.').ok_or_else(|| {
        usage(format!(
            "set {name}: \"{name}\" is not of the form instance.variable"
        ))
    })?;
    Ok(Set::typed(instance, variable, value))
}

/// The options of one run, extracted with the GIL.
#[derive(Debug, Clone, Default)]
pub struct RunArgs {
    pub sets: Vec<Set>,
    /// Stimuli by input; `None` removes the file's stimulus of that input.
    pub stimuli: Vec<(String, Option<StimulusEntry>)>,
    pub start: Option<f64>,
    pub stop: Option<f64>,
    pub step: Option<f64>,
    pub algorithm: Option<Algorithm>,
    pub record: Option<Vec<String>>,
    pub record_every: u64,
}

impl RunArgs {
    #[allow(clippy::too_many_arguments)]
    pub fn extract(
        set: Option<&Bound<'_, PyDict>>,
        stimuli: Option<&Bound<'_, PyDict>>,
        start: Option<f64>,
        stop: Option<f64>,
        step: Option<f64>,
        algorithm: Option<&str>,
        record: Option<Vec<String>>,
        record_every: u64,
    ) -> PyResult<RunArgs> {
        let mut sets = Vec::new();
        if let Some(set) = set {
            for (k, v) in set.iter() {
                let name: String = k
                    .extract()
                    .map_err(|_| usage("set: keys must be strings instance.variable"))?;
                sets.push(typed_set(&name, &v)?);
            }
        }
        let mut list = Vec::new();
        if let Some(stimuli) = stimuli {
            for (k, v) in stimuli.iter() {
                let input: String = k
                    .extract()
                    .map_err(|_| usage("stimuli: keys must be strings instance.variable"))?;
                if v.is_none() {
                    list.push((input, None));
                    continue;
                }
                let what = format!("stimuli[{input:?}]");
                let toml::Value::Table(mut table) = to_toml(&v, &what)? else {
                    return Err(usage(format!(
                        "{what}: a stimulus is a dict with a kind, e.g. {{\"kind\": \"sine\", \
                         \"amplitude\": 0.5, \"frequency\": 0.4}}"
                    )));
                };
                table.insert("input".into(), toml::Value::String(input.clone()));
                let entry: StimulusEntry = toml::Value::Table(table)
                    .try_into()
                    .map_err(|e: toml::de::Error| usage(e.to_string().trim().replace('\n', " ")))?;
                list.push((input, Some(entry)));
            }
        }
        let algorithm = algorithm
            .map(|a| a.parse::<Algorithm>().map_err(usage))
            .transpose()?;
        if record_every == 0 {
            return Err(usage("record_every must be at least 1"));
        }
        Ok(RunArgs {
            sets,
            stimuli: list,
            start,
            stop,
            step,
            algorithm,
            record,
            record_every,
        })
    }

    /// The system file with this run's experiment, stimuli and record list.
    pub fn apply(&self, content: &SystemFile) -> SystemFile {
        let mut c = content.clone();
        if let Some(start) = self.start {
            c.experiment.start = start;
        }
        for (input, entry) in &self.stimuli {
            c.stimulus.retain(|s| &s.input != input);
            if let Some(entry) = entry {
                c.stimulus.push(entry.clone());
            }
        }
        if let Some(record) = &self.record {
            c.record.variables = Some(record.clone());
        }
        c
    }

    pub fn overrides(&self) -> Overrides {
        Overrides {
            sets: self.sets.clone(),
            stop: self.stop,
            step: self.step,
            algorithm: self.algorithm,
        }
    }
}
