//! Scenario files: which FMUs to instantiate, how they are connected, what drives the free
//! inputs, what to record, and the experiment (TOML, read with serde).
//!
//! A scenario is read in two steps because names can only be checked against the model
//! descriptions: [`Scenario::read`] parses the file (unknown keys refused by serde), the
//! caller loads the FMUs it names, and [`Scenario::resolve`] turns every `instance.variable`
//! into a value reference and type, producing a [`Plan`]. Resolution refuses, with the
//! closest valid name suggested, an unknown instance, variable, enumeration item or
//! stimulus kind; it refuses a connection that does not go from an output to an input of a
//! compatible type, an input driven twice (two connections, a connection and a stimulus, or
//! either and a fixed value), and a value for a variable that cannot be set.
//!
//! ```toml
//! [experiment]
//! start = 0.0               # s, default 0
//! stop = 10.0               # s
//! step = 0.001              # s, communication step H
//! algorithm = "gauss-seidel" # or "jacobi"; default gauss-seidel
//! order = ["controller", "plant"]   # optional; default: the order of the [[fmu]] entries
//! # tolerance = 1e-6        # optional, passed to fmi2SetupExperiment
//!
//! [[fmu]]
//! name = "controller"       # instance name
//! path = "../target/fmu/fsic_controller.fmu"   # relative to this file
//! [fmu.parameters]          # any settable variable: parameters, start values, free inputs
//! q_mode = 1                # an Integer (here 1 = conventional DOB)
//! Kp = 3.0
//! # mode = "fast"           # an Enumeration (other exporters' FMUs): item name or integer
//!
//! [[connection]]
//! from = "controller.tau"   # an output
//! to = "plant.tau"          # an input
//!
//! [[stimulus]]
//! input = "plant.tau_ext"
//! kind = "sine"             # constant | step | ramp | sine | chirp | table
//! amplitude = 0.5
//! frequency = 0.4
//!
//! [record]
//! variables = ["plant.theta", "controller.tau"]   # default: every output of every instance
//! ```
//!
//! Stimulus parameters (all optional unless marked required; times in s, frequencies in Hz,
//! phases in rad):
//! - `constant`: `value` (required);
//! - `step`: `time` (required), `before` = 0, `after` (required);
//! - `ramp`: `start_time` = 0, `duration` (required), `height` (required), `offset` = 0;
//! - `sine`: `amplitude` (required), `frequency` (required), `phase` = 0, `offset` = 0,
//!   `start_time` = 0;
//! - `chirp`: `amplitude` (required), `f0`, `f1`, `duration` (required), `phase` = 0,
//!   `offset` = 0, `start_time` = 0;
//! - `table`: `file` (required, CSV with a first column `time`, relative to the scenario),
//!   `column` = the input's variable name, `interpolation` = `linear` for continuous Real
//!   inputs and `hold` otherwise.
//!
//! The run has `n` steps with `t_n = start + n step` the last grid point not after `stop`
//! (a `stop` within 1e-9 relative of a grid point counts as on it).

use std::collections::{HashMap, HashSet};
use std::fmt;
use std::path::{Path, PathBuf};

use model_description::{
    BaseType, Causality, Initial, ModelDescription, ScalarVariable, SimpleTypeKind, Variability,
    VariableType,
};
use serde::Deserialize;

use crate::signal::{CsvColumns, Interpolation, Signal};

/// The master algorithm named in a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    GaussSeidel,
    Jacobi,
}

impl std::str::FromStr for Algorithm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "gauss-seidel" => Ok(Algorithm::GaussSeidel),
            "jacobi" => Ok(Algorithm::Jacobi),
            other => Err(format!(
                "unknown algorithm \"{other}\"{}",
                suggest(other, ["gauss-seidel", "jacobi"])
            )),
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Experiment {
    #[serde(default)]
    start: f64,
    stop: f64,
    step: f64,
    #[serde(default)]
    algorithm: Option<Algorithm>,
    #[serde(default)]
    order: Option<Vec<String>>,
    #[serde(default)]
    tolerance: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct FmuEntry {
    name: String,
    path: PathBuf,
    #[serde(default)]
    parameters: toml::Table,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConnectionEntry {
    from: String,
    to: String,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RecordEntry {
    #[serde(default)]
    variables: Option<Vec<String>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    experiment: Experiment,
    #[serde(default)]
    fmu: Vec<FmuEntry>,
    #[serde(default)]
    connection: Vec<ConnectionEntry>,
    #[serde(default)]
    stimulus: Vec<toml::Table>,
    #[serde(default)]
    record: RecordEntry,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConstantSpec {
    value: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StepSpec {
    time: f64,
    #[serde(default)]
    before: f64,
    after: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RampSpec {
    #[serde(default)]
    start_time: f64,
    duration: f64,
    height: f64,
    #[serde(default)]
    offset: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SineSpec {
    amplitude: f64,
    frequency: f64,
    #[serde(default)]
    phase: f64,
    #[serde(default)]
    offset: f64,
    #[serde(default)]
    start_time: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ChirpSpec {
    amplitude: f64,
    f0: f64,
    f1: f64,
    duration: f64,
    #[serde(default)]
    phase: f64,
    #[serde(default)]
    offset: f64,
    #[serde(default)]
    start_time: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TableSpec {
    file: PathBuf,
    #[serde(default)]
    column: Option<String>,
    #[serde(default)]
    interpolation: Option<InterpolationSpec>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
enum InterpolationSpec {
    Linear,
    Hold,
}

const STIMULUS_KINDS: [&str; 6] = ["constant", "step", "ramp", "sine", "chirp", "table"];

/// Why a scenario was refused.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{file}: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: {message}")]
    Syntax { file: String, message: String },
    #[error("{file}: {message}")]
    Invalid { file: String, message: String },
}

/// A parsed scenario file, names not yet checked.
#[derive(Debug, Clone)]
pub struct Scenario {
    file: String,
    dir: PathBuf,
    content: File,
}

/// One FMU instance of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct InstanceSpec {
    pub name: String,
    /// The .fmu path, resolved against the scenario's directory.
    pub path: PathBuf,
}

/// The base type of a resolved variable as the fmi2Get/Set functions see it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
    String,
}

/// A resolved `instance.variable`.
#[derive(Debug, Clone, PartialEq)]
pub struct VarRef {
    pub instance: usize,
    pub vr: u32,
    pub kind: Kind,
    /// `instance.variable`.
    pub name: String,
}

/// A value for a variable.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// When a fixed value can be set: the FMI 2.0 rules fmpy applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SetPhase {
    /// Before fmi2EnterInitializationMode: inputs, and non-constant variables with
    /// `initial` exact or approx.
    Instantiated,
    /// Inside initialisation mode only: non-parameter tunable variables.
    Initialization,
}

/// A value fixed before the first step.
#[derive(Debug, Clone, PartialEq)]
pub struct FixedValue {
    pub var: VarRef,
    pub value: Value,
    pub phase: SetPhase,
}

/// A signal driving an input.
#[derive(Debug, Clone, PartialEq)]
pub struct Stimulus {
    pub input: VarRef,
    pub signal: Signal,
}

/// Command-line overrides of a scenario.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// `instance.variable=value`, applied after the file's parameters.
    pub sets: Vec<String>,
    pub stop: Option<f64>,
    pub step: Option<f64>,
    pub algorithm: Option<Algorithm>,
}

/// A scenario with every name resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub instances: Vec<InstanceSpec>,
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    pub steps: u64,
    pub tolerance: Option<f64>,
    pub algorithm: Algorithm,
    /// Instance indices in execution order.
    pub order: Vec<usize>,
    pub fixed: Vec<FixedValue>,
    /// (output, input) pairs.
    pub connections: Vec<(VarRef, VarRef)>,
    pub stimuli: Vec<Stimulus>,
    pub records: Vec<VarRef>,
    pub warnings: Vec<String>,
}

impl Scenario {
    /// Reads and parses a scenario file.
    pub fn read(path: &Path) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            file: file.clone(),
            source,
        })?;
        let dir = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        Scenario::parse(&text, &file, &dir)
    }

    /// Parses scenario text; `file` names it in errors, relative paths resolve against `dir`.
    pub fn parse(text: &str, file: &str, dir: &Path) -> Result<Scenario, ScenarioError> {
        let content: File = toml::from_str(text).map_err(|e| ScenarioError::Syntax {
            file: file.to_string(),
            message: e.to_string().trim_end().replace('\n', " "),
        })?;
        let mut seen = HashSet::new();
        for f in &content.fmu {
            if f.name.is_empty() || f.name.contains('.') {
                return Err(ScenarioError::Invalid {
                    file: file.to_string(),
                    message: format!(
                        "instance name \"{}\" must be non-empty and contain no '.'",
                        f.name
                    ),
                });
            }
            if !seen.insert(f.name.clone()) {
                return Err(ScenarioError::Invalid {
                    file: file.to_string(),
                    message: format!("two [[fmu]] entries are named \"{}\"", f.name),
                });
            }
        }
        if content.fmu.is_empty() {
            return Err(ScenarioError::Invalid {
                file: file.to_string(),
                message: "no [[fmu]] entry".into(),
            });
        }
        Ok(Scenario {
            file: file.to_string(),
            dir: dir.to_path_buf(),
            content,
        })
    }

    /// The instances, with their FMU paths resolved against the scenario's directory.
    pub fn instances(&self) -> Vec<InstanceSpec> {
        self.content
            .fmu
            .iter()
            .map(|f| InstanceSpec {
                name: f.name.clone(),
                path: if f.path.is_absolute() {
                    f.path.clone()
                } else {
                    self.dir.join(&f.path)
                },
            })
            .collect()
    }

    fn invalid(&self, message: String) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.file.clone(),
            message,
        }
    }

    /// Resolves every name against the model descriptions (one per instance, in the order of
    /// [`Scenario::instances`]) and applies the overrides.
    pub fn resolve(
        &self,
        descriptions: &[&ModelDescription],
        overrides: &Overrides,
    ) -> Result<Plan, ScenarioError> {
        let instances = self.instances();
        if descriptions.len() != instances.len() {
            return Err(self.invalid(format!(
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
        let e = &self.content.experiment;
        let mut warnings = Vec::new();

        let start = e.start;
        let stop = overrides.stop.unwrap_or(e.stop);
        let step = overrides.step.unwrap_or(e.step);
        for (what, v) in [("start", start), ("stop", stop), ("step", step)] {
            if !v.is_finite() {
                return Err(self.invalid(format!("experiment {what} = {v} is not finite")));
            }
        }
        if step <= 0.0 {
            return Err(self.invalid(format!("experiment step = {step} must be > 0")));
        }
        let steps = grid_steps(start, stop, step).ok_or_else(|| {
            self.invalid(format!(
                "experiment stop = {stop} must be at least one step ({step}) after start = {start}"
            ))
        })?;
        let end = start + steps as f64 * step;
        if !crate::signal::isclose(end, stop) {
            warnings.push(format!(
                "{}: stop = {stop} is not on the grid start + k step; the run ends at t = {end}",
                self.file
            ));
        }
        if let Some(tol) = e.tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(self.invalid(format!("experiment tolerance = {tol} must be > 0")));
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
                        .map_err(|m| self.invalid(format!("experiment order: {m}")))?;
                    if order.contains(&i) {
                        return Err(
                            self.invalid(format!("experiment order names \"{name}\" twice"))
                        );
                    }
                    order.push(i);
                }
                let missing: Vec<&str> = (0..instances.len())
                    .filter(|i| !order.contains(i))
                    .map(|i| names[i])
                    .collect();
                if !missing.is_empty() {
                    return Err(self.invalid(format!(
                        "experiment order must list every instance; missing: {}",
                        missing.join(", ")
                    )));
                }
                order
            }
        };

        // Who drives each input, for the "driven twice" check.
        let mut drivers: HashMap<(usize, u32), String> = HashMap::new();
        let mut claim = |var: &VarRef, by: String| -> Result<(), ScenarioError> {
            match drivers.get(&(var.instance, var.vr)) {
                Some(first) => Err(self.invalid(format!(
                    "input {} is driven twice: by {first} and by {by}",
                    var.name
                ))),
                None => {
                    drivers.insert((var.instance, var.vr), by);
                    Ok(())
                }
            }
        };

        let mut connections = Vec::new();
        for c in &self.content.connection {
            let what = format!("connection {} -> {}", c.from, c.to);
            let (from, from_var) = lookup
                .variable(&c.from)
                .map_err(|m| self.invalid(format!("{what}: {m}")))?;
            let (to, to_var) = lookup
                .variable(&c.to)
                .map_err(|m| self.invalid(format!("{what}: {m}")))?;
            if from_var.causality != Causality::Output {
                return Err(self.invalid(format!(
                    "{what}: {} is {}, a connection must start at an output",
                    c.from,
                    causality_text(from_var.causality)
                )));
            }
            if to_var.causality != Causality::Input {
                return Err(self.invalid(format!(
                    "{what}: {} is {}, a connection must end at an input",
                    c.to,
                    causality_text(to_var.causality)
                )));
            }
            if !compatible(&from_var.ty, &to_var.ty) {
                return Err(self.invalid(format!(
                    "{what}: type mismatch, {} is {} but {} is {}",
                    c.from,
                    type_text(&from_var.ty),
                    c.to,
                    type_text(&to_var.ty)
                )));
            }
            claim(&to, format!("the connection from {}", c.from))?;
            connections.push((from, to));
        }

        let mut stimuli = Vec::new();
        for (n, table) in self.content.stimulus.iter().enumerate() {
            let stimulus = self.stimulus(n, table, &lookup)?;
            claim(&stimulus.input, format!("stimulus #{}", n + 1))?;
            stimuli.push(stimulus);
        }

        // Fixed values: the file's parameters, then --set (a later value for the same
        // variable replaces an earlier one).
        let mut fixed: Vec<FixedValue> = Vec::new();
        let mut put =
            |fixed_value: FixedValue| match fixed.iter_mut().find(|f| f.var == fixed_value.var) {
                Some(slot) => *slot = fixed_value,
                None => fixed.push(fixed_value),
            };
        for (entry, f) in self.content.fmu.iter().enumerate() {
            for (key, value) in &f.parameters {
                let full = format!("{}.{key}", f.name);
                let (var, sv) = lookup
                    .variable(&full)
                    .map_err(|m| self.invalid(format!("[fmu.parameters] of {}: {m}", f.name)))?;
                debug_assert_eq!(var.instance, entry);
                let value = toml_value(descriptions[entry], sv, value)
                    .map_err(|m| self.invalid(format!("{full}: {m}")))?;
                let phase = settable(sv).map_err(|m| self.invalid(format!("{full}: {m}")))?;
                put(FixedValue { var, value, phase });
            }
        }
        for set in &overrides.sets {
            let (name, text) = set.split_once('=').ok_or_else(|| {
                self.invalid(format!("--set {set}: expected instance.variable=value"))
            })?;
            let (var, sv) = lookup
                .variable(name.trim())
                .map_err(|m| self.invalid(format!("--set {set}: {m}")))?;
            let value = text_value(descriptions[var.instance], sv, text.trim())
                .map_err(|m| self.invalid(format!("--set {set}: {m}")))?;
            let phase = settable(sv).map_err(|m| self.invalid(format!("--set {set}: {m}")))?;
            put(FixedValue { var, value, phase });
        }
        for f in &fixed {
            let sv = lookup.variable(&f.var.name).map(|(_, sv)| sv).ok();
            if sv.is_some_and(|sv| sv.causality == Causality::Input) {
                claim(&f.var, "a fixed value".to_string())?;
            }
        }

        let records = match &self.content.record.variables {
            Some(list) => list
                .iter()
                .map(|name| {
                    lookup
                        .variable(name)
                        .map(|(v, _)| v)
                        .map_err(|m| self.invalid(format!("[record] variables: {m}")))
                })
                .collect::<Result<Vec<_>, _>>()?,
            None => {
                let mut all = Vec::new();
                for (i, md) in descriptions.iter().enumerate() {
                    for sv in md
                        .model_variables
                        .iter()
                        .filter(|v| v.causality == Causality::Output)
                    {
                        all.push(var_ref(i, names[i], sv));
                    }
                }
                all
            }
        };
        let mut seen = HashSet::new();
        for r in &records {
            if !seen.insert(r.name.clone()) {
                return Err(self.invalid(format!("[record] names {} twice", r.name)));
            }
        }

        Ok(Plan {
            instances,
            start,
            stop,
            step,
            steps,
            tolerance: e.tolerance,
            algorithm,
            order,
            fixed,
            connections,
            stimuli,
            records,
            warnings,
        })
    }

    fn stimulus(
        &self,
        n: usize,
        table: &toml::Table,
        lookup: &Lookup<'_>,
    ) -> Result<Stimulus, ScenarioError> {
        let label = format!("stimulus #{}", n + 1);
        let mut rest = table.clone();
        let input = match rest.remove("input") {
            Some(toml::Value::String(s)) => s,
            Some(_) => return Err(self.invalid(format!("{label}: input must be a string"))),
            None => return Err(self.invalid(format!("{label}: missing key `input`"))),
        };
        let label = format!("stimulus #{} on {input}", n + 1);
        let kind = match rest.remove("kind") {
            Some(toml::Value::String(s)) => s,
            Some(_) => return Err(self.invalid(format!("{label}: kind must be a string"))),
            None => {
                return Err(self.invalid(format!(
                    "{label}: missing key `kind` (one of {})",
                    STIMULUS_KINDS.join(", ")
                )))
            }
        };
        let (var, sv) = lookup
            .variable(&input)
            .map_err(|m| self.invalid(format!("{label}: {m}")))?;
        if sv.causality != Causality::Input {
            return Err(self.invalid(format!(
                "{label}: {input} is {}, a stimulus drives an input",
                causality_text(sv.causality)
            )));
        }
        if var.kind == Kind::String {
            return Err(self.invalid(format!("{label}: {input} is a String input")));
        }
        let spec = |e: toml::de::Error| {
            self.invalid(format!(
                "{label}: {}",
                e.to_string().trim().replace('\n', " ")
            ))
        };
        let value = toml::Value::Table(rest);
        let signal = match kind.as_str() {
            "constant" => {
                let s: ConstantSpec = value.try_into().map_err(spec)?;
                Signal::Constant { value: s.value }
            }
            "step" => {
                let s: StepSpec = value.try_into().map_err(spec)?;
                Signal::Step {
                    time: s.time,
                    before: s.before,
                    after: s.after,
                }
            }
            "ramp" => {
                let s: RampSpec = value.try_into().map_err(spec)?;
                Signal::Ramp {
                    start_time: s.start_time,
                    duration: s.duration,
                    height: s.height,
                    offset: s.offset,
                }
            }
            "sine" => {
                let s: SineSpec = value.try_into().map_err(spec)?;
                Signal::Sine {
                    amplitude: s.amplitude,
                    frequency: s.frequency,
                    phase: s.phase,
                    offset: s.offset,
                    start_time: s.start_time,
                }
            }
            "chirp" => {
                let s: ChirpSpec = value.try_into().map_err(spec)?;
                Signal::Chirp {
                    amplitude: s.amplitude,
                    f0: s.f0,
                    f1: s.f1,
                    duration: s.duration,
                    phase: s.phase,
                    offset: s.offset,
                    start_time: s.start_time,
                }
            }
            "table" => {
                let s: TableSpec = value.try_into().map_err(spec)?;
                let path = if s.file.is_absolute() {
                    s.file.clone()
                } else {
                    self.dir.join(&s.file)
                };
                let columns =
                    CsvColumns::read(&path).map_err(|e| self.invalid(format!("{label}: {e}")))?;
                let column = s.column.clone().unwrap_or_else(|| sv.name.clone());
                let interpolation = match s.interpolation {
                    Some(InterpolationSpec::Linear) => Interpolation::Linear,
                    Some(InterpolationSpec::Hold) => Interpolation::Hold,
                    None => default_interpolation(sv),
                };
                let table = columns.table(&column, interpolation).ok_or_else(|| {
                    self.invalid(format!(
                        "{label}: {} has no column \"{column}\"{}",
                        path.display(),
                        suggest(&column, columns.columns.iter().map(|c| c.0.as_str()))
                    ))
                })?;
                Signal::Table(table)
            }
            other => {
                return Err(self.invalid(format!(
                    "{label}: unknown kind \"{other}\"{}",
                    suggest(other, STIMULUS_KINDS)
                )))
            }
        };
        signal
            .validate(&label)
            .map_err(|e| self.invalid(e.to_string()))?;
        Ok(Stimulus { input: var, signal })
    }
}

/// The number of steps of the grid `start + k step` up to `stop`: `stop` within 1e-9
/// relative of a grid point counts as on it. `None` when not even one step fits.
pub fn grid_steps(start: f64, stop: f64, step: f64) -> Option<u64> {
    let n = (stop - start) / step;
    if !(0.0..=9.0e15).contains(&n) {
        return None;
    }
    let rounded = n.round();
    let steps = if (n - rounded).abs() <= 1e-9 * rounded.max(1.0) {
        rounded
    } else {
        n.floor()
    };
    if steps < 1.0 {
        None
    } else {
        Some(steps as u64)
    }
}

/// Fmpy's choice for a table: linear for continuous Real inputs, hold for the others.
pub fn default_interpolation(sv: &ScalarVariable) -> Interpolation {
    match (&sv.ty, sv.variability) {
        (VariableType::Real { .. }, Variability::Continuous) => Interpolation::Linear,
        _ => Interpolation::Hold,
    }
}

/// When a variable can be given a value before the first step (the rules fmpy applies:
/// settable in the instantiated state, else in initialisation mode, else not at all).
pub fn settable(sv: &ScalarVariable) -> Result<SetPhase, String> {
    let initial = sv.effective_initial();
    let non_constant = sv.variability != Variability::Constant;
    if sv.causality == Causality::Input
        || (non_constant && matches!(initial, Some(Initial::Exact | Initial::Approx)))
    {
        return Ok(SetPhase::Instantiated);
    }
    if (sv.causality != Causality::Parameter && sv.variability == Variability::Tunable)
        || (non_constant && initial == Some(Initial::Exact))
    {
        return Ok(SetPhase::Initialization);
    }
    Err(format!(
        "cannot be set: it is {} with variability {}{}",
        causality_text(sv.causality),
        variability_text(sv.variability),
        match initial {
            Some(Initial::Calculated) => " and initial=\"calculated\"",
            _ => "",
        }
    ))
}

fn causality_text(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "a parameter",
        Causality::CalculatedParameter => "a calculated parameter",
        Causality::Input => "an input",
        Causality::Output => "an output",
        Causality::Local => "a local variable",
        Causality::Independent => "the independent variable",
    }
}

fn variability_text(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn type_text(ty: &VariableType) -> String {
    match ty {
        VariableType::Real { .. } => "Real".into(),
        VariableType::Integer { .. } => "Integer".into(),
        VariableType::Boolean { .. } => "Boolean".into(),
        VariableType::String { .. } => "String".into(),
        VariableType::Enumeration { declared_type, .. } => {
            format!("Enumeration {declared_type}")
        }
    }
}

/// Whether an output of type `from` may drive an input of type `to`: the same base type;
/// Integer and Enumeration mix (both go through fmi2Get/SetInteger), two Enumerations only
/// of the same declared type.
fn compatible(from: &VariableType, to: &VariableType) -> bool {
    use VariableType as T;
    match (from, to) {
        (T::Real { .. }, T::Real { .. })
        | (T::Boolean { .. }, T::Boolean { .. })
        | (T::String { .. }, T::String { .. })
        | (T::Integer { .. }, T::Integer { .. })
        | (T::Integer { .. }, T::Enumeration { .. })
        | (T::Enumeration { .. }, T::Integer { .. }) => true,
        (
            T::Enumeration {
                declared_type: a, ..
            },
            T::Enumeration {
                declared_type: b, ..
            },
        ) => a == b,
        _ => false,
    }
}

fn kind_of(sv: &ScalarVariable) -> Kind {
    match sv.ty.base_type() {
        BaseType::Real => Kind::Real,
        BaseType::Integer | BaseType::Enumeration => Kind::Integer,
        BaseType::Boolean => Kind::Boolean,
        BaseType::String => Kind::String,
    }
}

fn var_ref(instance: usize, instance_name: &str, sv: &ScalarVariable) -> VarRef {
    VarRef {
        instance,
        vr: sv.value_reference,
        kind: kind_of(sv),
        name: format!("{instance_name}.{}", sv.name),
    }
}

struct Lookup<'a> {
    names: &'a [&'a str],
    descriptions: &'a [&'a ModelDescription],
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

    fn variable(&self, full: &str) -> Result<(VarRef, &'a ScalarVariable), String> {
        let (inst, var) = full
            .split_once('.')
            .ok_or_else(|| format!("\"{full}\" is not of the form instance.variable"))?;
        let i = self.instance(inst)?;
        let md = self.descriptions[i];
        match md.variable(var) {
            Some(sv) => Ok((var_ref(i, inst, sv), sv)),
            None => Err(format!(
                "{inst} has no variable \"{var}\"{}",
                suggest(var, md.model_variables.iter().map(|v| v.name.as_str()))
            )),
        }
    }
}

/// `; did you mean "x"?` for the candidate closest to `name` by edit distance, when it is
/// close enough to be a plausible typo (at most 2 edits, or a third of the name's length).
pub fn suggest<'c>(name: &str, candidates: impl IntoIterator<Item = &'c str>) -> String {
    let limit = (name.chars().count() / 3).max(2);
    candidates
        .into_iter()
        .map(|c| (edit_distance(name, c), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| format!("; did you mean \"{c}\"?"))
        .unwrap_or_default()
}

/// Levenshtein distance over characters.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    let mut current = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        current[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let substitution = previous[j] + usize::from(ca != *cb);
            current[j + 1] = substitution.min(previous[j + 1] + 1).min(current[j] + 1);
        }
        std::mem::swap(&mut previous, &mut current);
    }
    previous[b.len()]
}

/// The items of the Enumeration type of `sv`, if it is one.
fn enumeration_items<'m>(
    md: &'m ModelDescription,
    sv: &ScalarVariable,
) -> Option<&'m [model_description::EnumerationItem]> {
    let VariableType::Enumeration { declared_type, .. } = &sv.ty else {
        return None;
    };
    match md.simple_type(declared_type).map(|t| &t.kind) {
        Some(SimpleTypeKind::Enumeration { items, .. }) => Some(items),
        _ => None,
    }
}

fn enumeration_value(
    md: &ModelDescription,
    sv: &ScalarVariable,
    item: &str,
) -> Result<Value, String> {
    let items = enumeration_items(md, sv).unwrap_or(&[]);
    items
        .iter()
        .find(|i| i.name == item)
        .map(|i| Value::Integer(i.value))
        .ok_or_else(|| {
            format!(
                "\"{item}\" is not an item of {}{}{}",
                type_text(&sv.ty),
                suggest(item, items.iter().map(|i| i.name.as_str())),
                if items.is_empty() {
                    String::new()
                } else {
                    format!(
                        " (items: {})",
                        items
                            .iter()
                            .map(|i| format!("{}={}", i.name, i.value))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                }
            )
        })
}

/// Checks an Enumeration integer against the items of its type.
fn enumeration_integer(
    md: &ModelDescription,
    sv: &ScalarVariable,
    v: i64,
) -> Result<Value, String> {
    let items = enumeration_items(md, sv).unwrap_or(&[]);
    let v = i32::try_from(v).map_err(|_| format!("{v} is out of the Integer range"))?;
    if !items.is_empty() && !items.iter().any(|i| i.value == v) {
        return Err(format!(
            "{v} is not a value of {} (items: {})",
            type_text(&sv.ty),
            items
                .iter()
                .map(|i| format!("{}={}", i.name, i.value))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(Value::Integer(v))
}

/// A TOML value for a variable, checked against its type.
fn toml_value(
    md: &ModelDescription,
    sv: &ScalarVariable,
    value: &toml::Value,
) -> Result<Value, String> {
    use toml::Value as T;
    let wrong = |expected: &str| {
        Err(format!(
            "expected {expected} for a {} variable, found {}",
            type_text(&sv.ty),
            value.type_str()
        ))
    };
    match (&sv.ty, value) {
        (VariableType::Real { .. }, T::Float(f)) => finite(*f),
        (VariableType::Real { .. }, T::Integer(i)) => finite(*i as f64),
        (VariableType::Real { .. }, _) => wrong("a number"),
        (VariableType::Integer { .. }, T::Integer(i)) => i32::try_from(*i)
            .map(Value::Integer)
            .map_err(|_| format!("{i} is out of the Integer range")),
        (VariableType::Integer { .. }, _) => wrong("an integer"),
        (VariableType::Enumeration { .. }, T::Integer(i)) => enumeration_integer(md, sv, *i),
        (VariableType::Enumeration { .. }, T::String(s)) => enumeration_value(md, sv, s),
        (VariableType::Enumeration { .. }, _) => wrong("an item name or an integer"),
        (VariableType::Boolean { .. }, T::Boolean(b)) => Ok(Value::Boolean(*b)),
        (VariableType::Boolean { .. }, _) => wrong("true or false"),
        (VariableType::String { .. }, T::String(s)) => Ok(Value::String(s.clone())),
        (VariableType::String { .. }, _) => wrong("a string"),
    }
}

fn finite(v: f64) -> Result<Value, String> {
    if v.is_finite() {
        Ok(Value::Real(v))
    } else {
        Err(format!("{v} is not finite"))
    }
}

/// A command-line value for a variable (`--set`, `--start-values`), checked against its type.
pub fn text_value(md: &ModelDescription, sv: &ScalarVariable, text: &str) -> Result<Value, String> {
    match &sv.ty {
        VariableType::Real { .. } => text
            .parse::<f64>()
            .map_err(|_| format!("\"{text}\" is not a number"))
            .and_then(finite),
        VariableType::Integer { .. } => text
            .parse::<i32>()
            .map(Value::Integer)
            .map_err(|_| format!("\"{text}\" is not an Integer")),
        VariableType::Enumeration { .. } => match text.parse::<i64>() {
            Ok(i) => enumeration_integer(md, sv, i),
            Err(_) => enumeration_value(md, sv, text),
        },
        VariableType::Boolean { .. } => match text {
            "true" | "True" | "1" => Ok(Value::Boolean(true)),
            "false" | "False" | "0" => Ok(Value::Boolean(false)),
            _ => Err(format!("\"{text}\" is not a Boolean (true/false)")),
        },
        VariableType::String { .. } => Ok(Value::String(text.to_string())),
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(v) => write!(f, "{v}"),
            Value::Integer(v) => write!(f, "{v}"),
            Value::Boolean(v) => write!(f, "{v}"),
            Value::String(v) => write!(f, "\"{v}\""),
        }
    }
}

#[cfg(test)]
mod tests;
