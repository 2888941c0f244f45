//! The options of one run, from the Python values of a `System.run` or `System.measure`
//! call: typed sets of variables, stimuli as system-file entries, the experiment and the
//! record list.

use cosim::scenario::{Overrides, Set, StimulusEntry, SystemFile};
use cosim::system::{Algorithm, Array, Value};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

use crate::system::usage;

/// A Python value as system-file TOML.
fn to_toml(value: &Bound<'_, PyAny>, what: &str) -> PyResult<toml::Value> {
    if value.is_instance_of::<PyBool>() {
        Ok(toml::Value::Boolean(value.extract()?))
    } else if value.is_instance_of::<PyInt>() {
        value
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| {
                usage(format!(
                    "{what}: {} is beyond the 64-bit integers",
                    shown(value)
                ))
            })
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

/// A Python value for a message: its repr, or for a long one its type and length.
fn shown(value: &Bound<'_, PyAny>) -> String {
    match value.repr().map(|r| r.to_string()) {
        Ok(r) if r.chars().count() <= 40 => r,
        Ok(r) => format!(
            "an {} of {} characters",
            value
                .get_type()
                .name()
                .map_or_else(|_| "object".into(), |n| n.to_string()),
            r.chars().count()
        ),
        Err(_) => "a value without a repr".into(),
    }
}

/// `record_every`: a whole number at least 1; anything else is a `UsageError` that names the
/// argument (rather than pyo3's conversion errors, which name the C type).
#[derive(Debug, Clone, Copy)]
pub struct RecordEvery(pub u64);

impl<'a, 'py> FromPyObject<'a, 'py> for RecordEvery {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        let n = if obj.is_instance_of::<PyBool>() {
            None
        } else {
            obj.extract::<u64>().ok().filter(|n| *n >= 1)
        };
        n.map(RecordEvery).ok_or_else(|| {
            usage(format!(
                "record_every must be a whole number at least 1, not {}",
                shown(&obj)
            ))
        })
    }
}

/// `record`: the recorded variables, a list of names or one name; anything else is a
/// `UsageError` that names the argument.
#[derive(Debug, Clone)]
pub struct RecordList(pub Vec<String>);

impl<'a, 'py> FromPyObject<'a, 'py> for RecordList {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if let Ok(name) = obj.cast::<PyString>() {
            return Ok(RecordList(vec![name.to_string()]));
        }
        let bad = || {
            usage(format!(
                "record must be a variable name or a list of them, not {}",
                shown(&obj)
            ))
        };
        let items = obj.try_iter().map_err(|_| bad())?;
        let mut names = Vec::new();
        for item in items {
            let item = item?;
            let name = item.cast::<PyString>().map_err(|_| {
                usage(format!(
                    "record: every entry must be a variable name, not {}",
                    shown(&item)
                ))
            })?;
            names.push(name.to_string());
        }
        Ok(RecordList(names))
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
        toml::Value::Array(list) => Value::Array(array(name, &list)?),
        _ => {
            return Err(usage(format!(
                "set {name}: a value must be a number, a Boolean, a string or a list of them \
                 (an array variable's values, row-major)"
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

/// A list (nested lists row by row) as the typed array of an array variable's values: all
/// Booleans, all strings, all integers, or numbers with a float among them (as floats); the
/// front-end checks each against the variable's type.
fn array(name: &str, list: &[toml::Value]) -> PyResult<Array> {
    fn flatten(list: &[toml::Value], out: &mut Vec<toml::Value>) {
        for x in list {
            match x {
                toml::Value::Array(inner) => flatten(inner, out),
                other => out.push(other.clone()),
            }
        }
    }
    let mut items = Vec::new();
    flatten(list, &mut items);
    let all = |f: fn(&toml::Value) -> bool| items.iter().all(f);
    Ok(if all(|x| x.is_bool()) {
        Array::Boolean(items.iter().filter_map(toml::Value::as_bool).collect())
    } else if all(|x| x.is_str()) {
        Array::String(
            items
                .iter()
                .filter_map(|x| x.as_str().map(str::to_owned))
                .collect(),
        )
    } else if all(|x| x.is_integer()) {
        Array::Int64(items.iter().filter_map(toml::Value::as_integer).collect())
    } else if all(|x| x.is_integer() || x.is_float()) {
        Array::Float64(
            items
                .iter()
                .filter_map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
                .collect(),
        )
    } else {
        return Err(usage(format!(
            "set {name}: a list must hold numbers, Booleans or strings, one kind only"
        )));
    })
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
        record: Option<RecordList>,
        record_every: RecordEvery,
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
        Ok(RunArgs {
            sets,
            stimuli: list,
            start,
            stop,
            step,
            algorithm,
            record: record.map(|r| r.0),
            record_every: record_every.0,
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
