//! Name resolution: a parsed system file and the model descriptions of its instances become a
//! [`System`]; and back, a [`System`] becomes a [`SystemFile`].

use std::path::PathBuf;

use crate::recorder::Num;
use crate::signal::{CsvColumns, Interpolation, Signal, TableSource};
use crate::system::{
    Algorithm, Connection, Dependencies, Experiment, Feedthrough, Instance, Port, StartValue,
    Stimulus, System,
};

use super::file::{
    ConnectionEntry, ExperimentEntry, FmuEntry, RecordEntry, StimulusEntry, SystemFile,
};
use super::values::{suggest, to_toml, Given};
use super::variable::{connect, Described, Refusal, Var};
use super::{Overrides, Scenario, ScenarioError, Set};

/// A resolved system file: the system, and what resolution warned about (a stop time off the
/// grid, a `no_feedthrough` entry the model description overrides).
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    pub system: System,
    pub warnings: Vec<String>,
}

struct Lookup<'a> {
    names: &'a [&'a str],
    descriptions: &'a [Described<'a>],
}

impl<'a> Lookup<'a> {
    fn instance(&self, name: &str) -> Result<usize, String> {
        self.names.iter().position(|n| *n == name).ok_or_else(|| {
            format!(
                "unknown instance \"{name}\"{}",
                suggest(name, self.names.iter().copied())
            )
        })
    }

    fn variable(&self, full: &str) -> Result<(Port, Var<'a>), String> {
        let (inst, var) = full
            .split_once('.')
            .ok_or_else(|| format!("\"{full}\" is not of the form instance.variable"))?;
        let i = self.instance(inst)?;
        let d = self.descriptions[i];
        match d.variable(var) {
            Some(v) => Ok((v.port(i, inst), v)),
            None => Err(format!(
                "{inst} has no variable \"{var}\"{}",
                suggest(var, d.names())
            )),
        }
    }
}

/// The direct feedthrough of every output, from ModelStructure/Outputs (`dependencies` lists
/// FMI 2.0's 1-based ModelVariables indices or FMI 3.0's value references; only the inputs
/// among them matter to the master), with the outputs of `no_feedthrough` declared
/// independent of every input where the model description says nothing. Where it does
/// declare `dependencies`, it wins: the entry is ignored with a warning that names the FMU
/// (`what`), the output and the declared dependencies.
pub fn feedthrough<'a>(
    md: impl Into<Described<'a>>,
    no_feedthrough: &[String],
    what: &str,
    warnings: &mut Vec<String>,
) -> Result<Vec<Feedthrough>, String> {
    let d: Described<'a> = md.into();
    let declared = d.declared_outputs();
    let mut list: Vec<Feedthrough> = declared
        .iter()
        .map(|o| Feedthrough {
            output: o.output.vr(),
            dependencies: match &o.dependencies {
                None => Dependencies::All,
                Some((vars, _)) => Dependencies::Inputs(
                    vars.iter()
                        .filter(|v| v.is_input())
                        .map(|v| v.vr())
                        .collect(),
                ),
            },
        })
        .collect();
    for name in no_feedthrough {
        let v = d.variable(name).ok_or_else(|| {
            format!(
                "no_feedthrough: no variable \"{name}\"{}",
                suggest(
                    name,
                    d.outputs().iter().map(|v| v.name()).collect::<Vec<_>>()
                )
            )
        })?;
        if !v.is_output() {
            return Err(format!(
                "no_feedthrough: {name} is {}, not an output",
                v.causality_text()
            ));
        }
        let declared = declared
            .iter()
            .find(|o| o.output.vr() == v.vr())
            .and_then(|o| o.dependencies.as_ref());
        if let Some((vars, attribute)) = declared {
            let names: Vec<&str> = vars.iter().map(|v| v.name()).collect();
            warnings.push(format!(
                "{what}: no_feedthrough lists output \"{name}\", but its model description \
                 declares dependencies=\"{attribute}\" ({}); the model description wins and the entry is \
                 ignored",
                if names.is_empty() {
                    "no direct feedthrough".to_string()
                } else {
                    names.join(", ")
                }
            ));
            continue;
        }
        let entry = Feedthrough {
            output: v.vr(),
            dependencies: Dependencies::Inputs(Vec::new()),
        };
        match list.iter_mut().find(|f| f.output == v.vr()) {
            Some(slot) => *slot = entry,
            None => list.push(entry),
        }
    }
    Ok(list)
}

/// The key under which two instance paths are the same FMU.
fn fmu_key(path: &std::path::Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

pub(super) fn resolve(
    scenario: &Scenario,
    descriptions: &[Described<'_>],
    overrides: &Overrides,
) -> Result<Resolved, ScenarioError> {
    let content = &scenario.content;
    let instances = scenario.instances();
    if descriptions.len() != instances.len() {
        return Err(scenario.invalid(format!(
            "{} model descriptions for {} instances",
            descriptions.len(),
            instances.len()
        )));
    }
    let names: Vec<&str> = instances.iter().map(|i| i.name.as_str()).collect();
    let lookup = Lookup {
        names: &names,
        descriptions,
    };
    let e = &content.experiment;
    let mut warnings = Vec::new();

    let start = e.start;
    let stop = overrides.stop.unwrap_or(e.stop);
    let step = overrides.step.unwrap_or(e.step);
    let experiment = Experiment {
        start,
        stop,
        step,
        tolerance: e.tolerance,
    };
    if [start, stop, step].iter().all(|v| v.is_finite()) && step > 0.0 {
        let steps = experiment.steps().ok_or_else(|| {
            scenario.invalid(format!(
                "experiment stop = {} must be at least one step ({}) after start = {}",
                Num(stop),
                Num(step),
                Num(start)
            ))
        })?;
        let end = start + steps as f64 * step;
        if !crate::signal::isclose(end, stop) {
            warnings.push(format!(
                "{}: stop = {} is not on the grid start + k step; the run ends at t = {}",
                scenario.name,
                Num(stop),
                Num(end)
            ));
        }
    }
    let algorithm = overrides
        .algorithm
        .or(e.algorithm)
        .unwrap_or(Algorithm::GaussSeidel);

    let order = match &e.order {
        None => (0..instances.len()).collect(),
        Some(list) => {
            let mut order = Vec::new();
            for name in list {
                let i = lookup
                    .instance(name)
                    .map_err(|m| scenario.invalid(format!("experiment order: {m}")))?;
                if order.contains(&i) {
                    return Err(
                        scenario.invalid(format!("experiment order names \"{name}\" twice"))
                    );
                }
                order.push(i);
            }
            let missing: Vec<&str> = (0..instances.len())
                .filter(|i| !order.contains(i))
                .map(|i| names[i])
                .collect();
            if !missing.is_empty() {
                return Err(scenario.invalid(format!(
                    "experiment order must list every instance; missing: {}",
                    missing.join(", ")
                )));
            }
            order
        }
    };

    let mut fmus: Vec<PathBuf> = Vec::new();
    let mut keys: Vec<PathBuf> = Vec::new();
    let mut system_instances = Vec::new();
    for ((spec, entry), md) in instances.iter().zip(&content.fmu).zip(descriptions) {
        let key = fmu_key(&spec.path);
        let fmu = match keys.iter().position(|k| *k == key) {
            Some(i) => i,
            None => {
                keys.push(key.clone());
                fmus.push(key);
                fmus.len() - 1
            }
        };
        let what = format!("{} ({})", spec.name, spec.path.display());
        let feedthrough = feedthrough(*md, &entry.no_feedthrough, &what, &mut warnings)
            .map_err(|m| scenario.invalid(format!("[[fmu]] {}: {m}", spec.name)))?;
        system_instances.push(Instance {
            name: spec.name.clone(),
            fmu,
            feedthrough,
            no_feedthrough: entry.no_feedthrough.clone(),
        });
    }

    let mut connections = Vec::new();
    for c in &content.connection {
        let what = format!("connection {} -> {}", c.from, c.to);
        let (from, from_var) = lookup
            .variable(&c.from)
            .map_err(|m| scenario.invalid(format!("{what}: {m}")))?;
        let (to, to_var) = lookup
            .variable(&c.to)
            .map_err(|m| scenario.invalid(format!("{what}: {m}")))?;
        if !from_var.is_output() {
            return Err(scenario.invalid(format!(
                "{what}: {} is {}, a connection must start at an output",
                c.from,
                from_var.causality_text()
            )));
        }
        if !to_var.is_input() {
            return Err(scenario.invalid(format!(
                "{what}: {} is {}, a connection must end at an input",
                c.to,
                to_var.causality_text()
            )));
        }
        match connect(&from_var, &to_var) {
            Ok(None) => {}
            Ok(Some(note)) => warnings.push(format!(
                "{}: {what}: {} is {} and {} is {}: {note}",
                scenario.name,
                c.from,
                from_var.type_text(),
                c.to,
                to_var.type_text()
            )),
            Err(Refusal::Binary(_)) => {
                return Err(scenario.invalid(format!(
                    "{what}: {} is {} and {} is {}: Binary variables cannot be connected",
                    c.from,
                    from_var.type_text(),
                    c.to,
                    to_var.type_text()
                )))
            }
            Err(Refusal::Types) => {
                return Err(scenario.invalid(format!(
                    "{what}: type mismatch, {} is {} but {} is {}",
                    c.from,
                    from_var.type_text(),
                    c.to,
                    to_var.type_text()
                )))
            }
        }
        let transform = match (c.factor, c.offset) {
            (None, None) => None,
            (factor, offset) => {
                if let Some((name, v)) = [(&c.from, &from_var), (&c.to, &to_var)]
                    .into_iter()
                    .find(|(_, v)| !v.is_float_scalar())
                {
                    return Err(scenario.invalid(format!(
                        "{what}: factor and offset apply to connections of floating-point \
                         scalars only (Real, Float32, Float64), {name} is {}",
                        v.type_text()
                    )));
                }
                Some(crate::system::Transform {
                    factor: factor.unwrap_or(1.0),
                    offset: offset.unwrap_or(0.0),
                })
            }
        };
        connections.push(Connection {
            from,
            to,
            transform,
        });
    }

    let mut stimuli = Vec::new();
    for (n, entry) in content.stimulus.iter().enumerate() {
        stimuli.push(stimulus(scenario, n, entry, &lookup)?);
    }

    // Fixed values: the file's parameters, then --set (a later value for the same variable
    // replaces an earlier one).
    let mut start_values: Vec<StartValue> = Vec::new();
    let mut put = |value: StartValue| match start_values.iter_mut().find(|f| f.port == value.port) {
        Some(slot) => *slot = value,
        None => start_values.push(value),
    };
    for f in &content.fmu {
        for (key, value) in &f.parameters {
            let full = format!("{}.{key}", f.name);
            let (port, v) = lookup
                .variable(&full)
                .map_err(|m| scenario.invalid(format!("[fmu.parameters] of {}: {m}", f.name)))?;
            let value = v
                .toml_value(value)
                .map_err(|m| scenario.invalid(format!("{full}: {m}")))?;
            let phase = v
                .settable()
                .map_err(|m| scenario.invalid(format!("{full}: {m}")))?;
            put(StartValue { port, value, phase });
        }
    }
    // The label of each variable's set so far, naming it in the refusal of a second.
    let mut set_before: Vec<(String, String)> = Vec::new();
    for set in &overrides.sets {
        let label = set.label();
        let bad = |m: String| scenario.invalid(format!("{label}: {m}"));
        let (name, given) = match set {
            Set::Text(text) => {
                let (name, text) = text
                    .split_once('=')
                    .ok_or_else(|| bad("expected instance.variable=value".into()))?;
                (name.trim().to_string(), Given::Text(text.trim()))
            }
            Set::Typed {
                instance,
                variable,
                value,
            } => (format!("{instance}.{variable}"), Given::Value(value)),
        };
        let (port, v) = lookup.variable(&name).map_err(bad)?;
        if let Some((_, earlier)) = set_before.iter().find(|(n, _)| *n == port.name) {
            return Err(bad(format!(
                "{} is already set by {earlier}; give each variable once",
                port.name
            )));
        }
        set_before.push((port.name.clone(), label.clone()));
        let value = v.given_value(given).map_err(bad)?;
        let phase = v.settable().map_err(bad)?;
        put(StartValue { port, value, phase });
    }

    let records = match &content.record.variables {
        Some(list) => list
            .iter()
            .map(|name| {
                lookup
                    .variable(name)
                    .map(|(v, _)| v)
                    .map_err(|m| scenario.invalid(format!("[record] variables: {m}")))
            })
            .collect::<Result<Vec<_>, _>>()?,
        None => descriptions
            .iter()
            .enumerate()
            .flat_map(|(i, d)| {
                let name = names[i];
                d.outputs().into_iter().map(move |v| v.port(i, name))
            })
            .collect(),
    };

    let system = System {
        fmus,
        instances: system_instances,
        experiment,
        algorithm,
        order,
        start_values,
        connections,
        stimuli,
        records,
    };
    system
        .validate()
        .map_err(|e| scenario.invalid(e.to_string()))?;
    Ok(Resolved { system, warnings })
}

fn stimulus(
    scenario: &Scenario,
    n: usize,
    entry: &StimulusEntry,
    lookup: &Lookup<'_>,
) -> Result<Stimulus, ScenarioError> {
    let input = &entry.input;
    let label = format!("stimulus #{} on {input}", n + 1);
    let (port, v) = lookup
        .variable(input)
        .map_err(|m| scenario.invalid(format!("{label}: {m}")))?;
    if !v.is_input() {
        return Err(scenario.invalid(format!(
            "{label}: {input} is {}, a stimulus drives an input",
            v.causality_text()
        )));
    }
    if v.is_string() {
        return Err(scenario.invalid(format!("{label}: {input} is a String input")));
    }
    let signal = match &entry.signal {
        Signal::Table(source) => {
            let path = scenario.path(&source.file);
            let columns =
                CsvColumns::read(&path).map_err(|e| scenario.invalid(format!("{label}: {e}")))?;
            let column = source
                .column
                .clone()
                .unwrap_or_else(|| v.name().to_string());
            let interpolation: Interpolation = source
                .interpolation
                .unwrap_or_else(|| v.default_interpolation());
            let table = columns.table(&column, interpolation).ok_or_else(|| {
                scenario.invalid(format!(
                    "{label}: {} has no column \"{column}\"{}",
                    path.display(),
                    suggest(&column, columns.columns.iter().map(|c| c.0.as_str()))
                ))
            })?;
            let absolute = std::path::absolute(&path).unwrap_or(path);
            Signal::Table(TableSource::read(absolute, column, table))
        }
        other => other.clone(),
    };
    Ok(Stimulus {
        port,
        signal,
        label,
    })
}

/// A resolved system as a file: absolute FMU and table paths, the algorithm, the order, every
/// start value under its instance's parameters, and the record list, all explicit. Reading it
/// back resolves to the same system. Refused: a start value TOML cannot hold
/// ([`super::values::to_toml`]).
pub fn to_file(system: &System) -> Result<SystemFile, String> {
    let e = &system.experiment;
    let name = |i: usize| system.instances[i].name.clone();
    let mut parameters = vec![toml::Table::new(); system.instances.len()];
    for s in &system.start_values {
        let value = to_toml(&s.value).map_err(|m| format!("{}: {m}", s.port.name))?;
        parameters[s.port.instance].insert(s.port.variable().to_string(), value);
    }
    Ok(SystemFile {
        experiment: ExperimentEntry {
            start: e.start,
            stop: e.stop,
            step: e.step,
            algorithm: Some(system.algorithm),
            order: Some(system.order.iter().map(|&i| name(i)).collect()),
            tolerance: e.tolerance,
        },
        fmu: system
            .instances
            .iter()
            .zip(parameters)
            .map(|(inst, parameters)| FmuEntry {
                name: inst.name.clone(),
                path: system.fmus[inst.fmu].clone(),
                no_feedthrough: inst.no_feedthrough.clone(),
                parameters,
            })
            .collect(),
        connection: system
            .connections
            .iter()
            .map(|c| ConnectionEntry {
                from: c.from.name.clone(),
                to: c.to.name.clone(),
                factor: c.transform.map(|t| t.factor),
                offset: c.transform.map(|t| t.offset),
            })
            .collect(),
        stimulus: system
            .stimuli
            .iter()
            .map(|s| StimulusEntry {
                input: s.port.name.clone(),
                signal: s.signal.clone(),
            })
            .collect(),
        record: RecordEntry {
            variables: Some(system.records.iter().map(|p| p.name.clone()).collect()),
        },
    })
}
