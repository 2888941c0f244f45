//! The resolved system: which FMUs, which instances of them, how they are connected, what
//! drives the free inputs, what is recorded, and the experiment. Every name is resolved to a
//! value reference and a type.
//!
//! This is the one description of a co-simulation in the crate. The front-ends produce it
//! (the TOML system file, [`crate::scenario`]; an SSP, [`crate::ssp_front`]; one FMU,
//! [`crate::simulate`]), the master ([`crate::master`]) runs it over the slave trait, and
//! [`crate::scenario::to_file`] writes it back out as a file that runs identically. It knows no
//! file format and no FMU: ports are indices, value references, types and (for FMI 3.0
//! arrays) dimensions, and [`System::validate`] is the one place where the structure is
//! checked (indices, types and shapes, an input driven twice, the experiment, stimuli that
//! stay finite over the run).

use std::collections::HashMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::recorder::Num;
use crate::signal::{Signal, SignalError};

pub use crate::value::{Array, Value, ValueType};

/// One variable of one instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Port {
    /// Index into [`System::instances`].
    pub instance: usize,
    pub vr: u32,
    /// The type the slave's get and set functions use (an FMI 2.0 Enumeration is an Int32).
    pub ty: ValueType,
    /// The sizes of an array variable's dimensions (FMI 3.0), row-major; empty for a scalar.
    pub dimensions: Vec<usize>,
    /// `instance.variable`, for messages and column names.
    pub name: String,
}

impl Port {
    /// A scalar port.
    pub fn scalar(instance: usize, vr: u32, ty: ValueType, name: impl Into<String>) -> Port {
        Port {
            instance,
            vr,
            ty,
            dimensions: Vec::new(),
            name: name.into(),
        }
    }

    /// The number of elements of an array port (`None` for a scalar).
    pub fn elements(&self) -> Option<usize> {
        if self.dimensions.is_empty() {
            None
        } else {
            Some(self.dimensions.iter().product())
        }
    }

    /// The type as messages name it: `Real`, or `Real[3]` for an array.
    pub fn type_text(&self) -> String {
        match self.elements() {
            None => self.ty.to_string(),
            Some(_) => format!(
                "{}[{}]",
                self.ty,
                self.dimensions
                    .iter()
                    .map(|d| d.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }

    /// The names of its recorded columns: the port's name for a scalar; for an array one
    /// per element, row-major with 1-based indices, `a.y[1]`, `a.y[2]`, and for more
    /// dimensions `a.A[1,1]`, `a.A[1,2]`, ... (Modelica's and FMI 3.0's structured naming).
    pub fn column_names(&self) -> Vec<String> {
        let Some(n) = self.elements() else {
            return vec![self.name.clone()];
        };
        let mut index = vec![1usize; self.dimensions.len()];
        let mut names = Vec::with_capacity(n);
        for _ in 0..n {
            let text: Vec<String> = index.iter().map(|i| i.to_string()).collect();
            names.push(format!("{}[{}]", self.name, text.join(",")));
            // The last index runs fastest.
            for (i, &size) in index.iter_mut().zip(&self.dimensions).rev() {
                if *i < size {
                    *i += 1;
                    break;
                }
                *i = 1;
            }
        }
        names
    }

    /// The number of recorded columns: 1 for a scalar, the elements of an array.
    pub fn columns(&self) -> usize {
        self.elements().unwrap_or(1)
    }

    /// The variable's name without the instance: `theta` of `plant.theta`.
    pub fn variable(&self) -> &str {
        self.name
            .split_once('.')
            .map_or(self.name.as_str(), |(_, v)| v)
    }
}

/// The master algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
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
                crate::scenario::suggest(other, ["gauss-seidel", "jacobi"])
            )),
        }
    }
}

/// When a start value is set: the FMI 2.0 rules fmpy applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// After fmi2SetupExperiment, before fmi2EnterInitializationMode: inputs, and
    /// non-constant variables with `initial` exact or approx.
    Instantiated,
    /// Inside initialisation mode only: non-parameter tunable variables.
    Initialization,
}

/// A value set once, before the first step.
#[derive(Debug, Clone, PartialEq)]
pub struct StartValue {
    pub port: Port,
    pub value: Value,
    pub phase: Phase,
}

/// An output driving an input.
#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    pub from: Port,
    pub to: Port,
    /// A linear transformation of the value on its way (SSP's `ssc:LinearTransformation`);
    /// floating-point scalars only (Real, Float32, Float64). `None` passes the value
    /// unchanged.
    pub transform: Option<Transform>,
}

/// `input = factor * output + offset`, applied wherever the master passes a connected value:
/// the initial exchange and every Gauss-Seidel or Jacobi exchange.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    pub factor: f64,
    pub offset: f64,
}

impl Transform {
    /// The input value for an output value.
    pub fn apply(&self, output: f64) -> f64 {
        self.factor * output + self.offset
    }
}

impl Connection {
    /// An untransformed connection.
    pub fn new(from: Port, to: Port) -> Connection {
        Connection {
            from,
            to,
            transform: None,
        }
    }

    /// The value the input takes for the output's value `v` when it is not `v` itself:
    /// transformed when the connection says so, and converted between Float64 and Float32
    /// when the ends differ (an FMI 2.0 Real meeting an FMI 3.0 Float32; Float64 to Float32
    /// rounds to nearest). `None` when the input takes `v` itself. Scalars only
    /// ([`System::validate`] refuses the other cases).
    pub fn transformed(&self, v: &Value) -> Option<Value> {
        let x = match (self.transform, v) {
            (None, _) if self.from.ty == self.to.ty => return None,
            (Some(t), Value::Float64(x)) => t.apply(*x),
            (Some(t), Value::Float32(x)) => t.apply(f64::from(*x)),
            (None, Value::Float64(x)) => *x,
            (None, Value::Float32(x)) => f64::from(*x),
            _ => return None,
        };
        Some(match self.to.ty {
            ValueType::Float32 => Value::Float32(x as f32),
            _ => Value::Float64(x),
        })
    }

    /// Whether the input takes the output's value as it is read (no transform, one type).
    pub fn passes_unchanged(&self) -> bool {
        self.transform.is_none() && self.from.ty == self.to.ty
    }
}

/// An input driven by a signal of time, set at `t_0` before fmi2ExitInitializationMode and at
/// each `t_k` before the step from `t_k`. The signal's value is converted to the port's type:
/// Integer truncates toward zero (as numpy's cast does), Boolean is `value != 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct Stimulus {
    pub port: Port,
    pub signal: Signal,
    /// How messages name it, e.g. `stimulus #1 on plant.tau_ext`.
    pub label: String,
}

/// The inputs an output depends on directly (ModelStructure `dependencies`).
#[derive(Debug, Clone, PartialEq)]
pub enum Dependencies {
    /// Attribute omitted: the output may depend on every input.
    All,
    /// Value references of the inputs it depends on (empty: no direct feedthrough).
    Inputs(Vec<u32>),
}

/// Direct feedthrough of one output of an instance.
#[derive(Debug, Clone, PartialEq)]
pub struct Feedthrough {
    pub output: u32,
    pub dependencies: Dependencies,
}

/// One instance of an FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Instance {
    /// The instance name (non-empty, no `.`).
    pub name: String,
    /// Index into [`System::fmus`]: instances of the same FMU share one loaded binary, and
    /// after fmi2Fatal nothing more is called on any of them.
    pub fmu: usize,
    /// The direct feedthrough of its outputs; an output not listed depends on every input.
    pub feedthrough: Vec<Feedthrough>,
    /// Outputs the system file declared without direct feedthrough (`no_feedthrough`), as
    /// written there; already applied to `feedthrough`.
    pub no_feedthrough: Vec<String>,
}

/// Start, stop, step and tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    pub start: f64,
    /// Passed to fmi2SetupExperiment as the stop time.
    pub stop: f64,
    /// The communication step `H`.
    pub step: f64,
    /// Passed to fmi2SetupExperiment.
    pub tolerance: Option<f64>,
}

impl Experiment {
    /// The number of steps of the grid `start + k step` up to `stop` ([`grid_steps`]).
    pub fn steps(&self) -> Option<u64> {
        grid_steps(self.start, self.stop, self.step)
    }

    /// The last communication point, `start + n step`, or `stop` when no step fits.
    pub fn end(&self) -> f64 {
        match self.steps() {
            Some(n) => self.start + n as f64 * self.step,
            None => self.stop,
        }
    }
}

/// A co-simulation with every name resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    /// The distinct FMU files, absolute.
    pub fmus: Vec<PathBuf>,
    pub instances: Vec<Instance>,
    pub experiment: Experiment,
    pub algorithm: Algorithm,
    /// Instance indices in execution order.
    pub order: Vec<usize>,
    pub start_values: Vec<StartValue>,
    pub connections: Vec<Connection>,
    pub stimuli: Vec<Stimulus>,
    /// The recorded columns, in order.
    pub records: Vec<Port>,
}

/// Why a system is not valid.
#[derive(Debug, thiserror::Error)]
pub enum SystemError {
    #[error("{0}")]
    Invalid(String),
    #[error(transparent)]
    Stimulus(#[from] SignalError),
}

/// Refuses a name with a control character (`what` names it in the message): a NUL would
/// end an FMU's C string, an ESC would reach a terminal, and either the header of the results.
pub fn name_without_controls(what: &str, name: &str) -> Result<(), String> {
    match name.chars().find(|c| c.is_control()) {
        None => Ok(()),
        Some(c) => Err(format!(
            "{what} holds the control character U+{:04X}; names may not hold control characters",
            u32::from(c)
        )),
    }
}

impl System {
    /// Checks the structure: instance names and indices, the execution order, the types of
    /// connections and start values, that no input is driven twice (two connections, a
    /// connection and a stimulus, or either and a start value), the experiment, and that every
    /// stimulus is finite over `[start, end of the grid]`.
    pub fn validate(&self) -> Result<(), SystemError> {
        let bad = |m: String| Err(SystemError::Invalid(m));
        let n = self.instances.len();
        if n == 0 {
            return bad("the system has no instance".into());
        }
        let mut names = std::collections::HashSet::new();
        for inst in &self.instances {
            name_without_controls(&format!("instance name {:?}", inst.name), &inst.name)
                .or_else(bad)?;
            if inst.name.is_empty() || inst.name.contains('.') {
                return bad(format!(
                    "instance name \"{}\" must be non-empty and contain no '.'",
                    inst.name
                ));
            }
            if !names.insert(inst.name.as_str()) {
                return bad(format!("two instances are named \"{}\"", inst.name));
            }
            if inst.fmu >= self.fmus.len() {
                return bad(format!(
                    "instance {} refers to FMU {} of {}",
                    inst.name,
                    inst.fmu,
                    self.fmus.len()
                ));
            }
        }
        let mut seen = vec![false; n];
        for &i in &self.order {
            if i >= n || seen[i] {
                return bad(format!(
                    "order {:?} is not a permutation of 0..{n}",
                    self.order
                ));
            }
            seen[i] = true;
        }
        if self.order.len() != n {
            return bad(format!(
                "order {:?} is not a permutation of 0..{n}",
                self.order
            ));
        }
        let ports = self
            .connections
            .iter()
            .flat_map(|c| [&c.from, &c.to])
            .chain(self.stimuli.iter().map(|s| &s.port))
            .chain(self.records.iter())
            .chain(self.start_values.iter().map(|s| &s.port));
        for p in ports {
            name_without_controls(&format!("{:?}", p.name), &p.name).or_else(bad)?;
            if p.instance >= n {
                return bad(format!(
                    "{} refers to instance {} of {n}",
                    p.name, p.instance
                ));
            }
        }
        let float = |p: &Port| {
            matches!(p.ty, ValueType::Float32 | ValueType::Float64) && p.elements().is_none()
        };
        for c in &self.connections {
            let converted = float(&c.from) && float(&c.to);
            if !converted && (c.from.ty != c.to.ty || c.from.dimensions != c.to.dimensions) {
                return bad(format!(
                    "connection {} -> {}: a {} output cannot drive a {} input",
                    c.from.name,
                    c.to.name,
                    c.from.type_text(),
                    c.to.type_text()
                ));
            }
            if let Some(t) = c.transform {
                if let Some(p) = [&c.from, &c.to].into_iter().find(|p| !float(p)) {
                    return bad(format!(
                        "connection {} -> {}: a linear transformation needs Real ends, not {}",
                        c.from.name,
                        c.to.name,
                        p.type_text()
                    ));
                }
                if !(t.factor.is_finite() && t.offset.is_finite()) {
                    return bad(format!(
                        "connection {} -> {}: factor = {} and offset = {} must be finite",
                        c.from.name, c.to.name, t.factor, t.offset
                    ));
                }
            }
        }
        for s in &self.stimuli {
            if matches!(s.port.ty, ValueType::String | ValueType::Binary) {
                return bad(format!(
                    "{}: {} is a {} input",
                    s.label, s.port.name, s.port.ty
                ));
            }
            if s.port.elements().is_some() {
                return bad(format!(
                    "{}: {} is a {} input; a stimulus drives a scalar",
                    s.label,
                    s.port.name,
                    s.port.type_text()
                ));
            }
        }
        for s in &self.start_values {
            if s.value.value_type() != s.port.ty || s.value.elements() != s.port.elements() {
                let given = match s.value.elements() {
                    None => s.value.value_type().to_string(),
                    Some(n) => format!("{}[{n}]", s.value.value_type()),
                };
                return bad(format!(
                    "{}: a {given} value for a {} variable",
                    s.port.name,
                    s.port.type_text()
                ));
            }
        }
        let mut driven: HashMap<(usize, u32), String> = HashMap::new();
        let targets = self
            .connections
            .iter()
            .map(|c| (&c.to, format!("the connection from {}", c.from.name)))
            .chain(self.stimuli.iter().map(|s| (&s.port, s.label.clone())));
        for (port, by) in targets {
            if let Some(first) = driven.get(&(port.instance, port.vr)) {
                return bad(format!(
                    "input {} is driven twice: by {first} and by {by}",
                    port.name
                ));
            }
            driven.insert((port.instance, port.vr), by);
        }
        let mut fixed = std::collections::HashSet::new();
        for s in &self.start_values {
            let key = (s.port.instance, s.port.vr, s.port.ty);
            if !fixed.insert(key) {
                return bad(format!("{} has two start values", s.port.name));
            }
            // Connections and stimuli end at inputs, so a start value on one of their targets
            // is a start value on a driven input.
            if let Some(first) = driven.get(&(s.port.instance, s.port.vr)) {
                return bad(format!(
                    "input {} is driven twice: by {first} and by a fixed value",
                    s.port.name
                ));
            }
        }
        let mut recorded = std::collections::HashSet::new();
        for r in &self.records {
            if !recorded.insert(r.name.as_str()) {
                return bad(format!("{} is recorded twice", r.name));
            }
        }
        let e = &self.experiment;
        for (what, v) in [("start", e.start), ("stop", e.stop), ("step", e.step)] {
            if !v.is_finite() {
                return bad(format!("experiment {what} = {} is not finite", Num(v)));
            }
        }
        if e.step <= 0.0 {
            return bad(format!("experiment step = {} must be > 0", e.step));
        }
        if let Some(tol) = e.tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return bad(format!("experiment tolerance = {tol} must be > 0"));
            }
        }
        let end = e.end().max(e.stop);
        for s in &self.stimuli {
            s.signal.validate_over(&s.label, e.start, end)?;
        }
        Ok(())
    }

    /// The port recorded as `name` (`instance.variable`).
    pub fn record(&self, name: &str) -> Option<&Port> {
        self.records.iter().find(|p| p.name == name)
    }
}

/// The number of steps of the grid `start + k step` up to `stop`: `stop` within 1e-9
/// relative of a grid point counts as on it. `None` when not even one step fits; a count
/// beyond `u64` saturates (the step limit refuses it).
pub fn grid_steps(start: f64, stop: f64, step: f64) -> Option<u64> {
    let n = (stop - start) / step;
    if n.is_nan() || n < 0.0 {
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
        // `as` saturates at u64::MAX (and for an infinite count).
        Some(steps as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn real(instance: usize, vr: u32, name: &str) -> Port {
        Port::scalar(instance, vr, ValueType::Float64, name)
    }

    fn two() -> System {
        System {
            fmus: vec![PathBuf::from("/a.fmu")],
            instances: ["a", "b"]
                .iter()
                .map(|n| Instance {
                    name: n.to_string(),
                    fmu: 0,
                    feedthrough: Vec::new(),
                    no_feedthrough: Vec::new(),
                })
                .collect(),
            experiment: Experiment {
                start: 0.0,
                stop: 1.0,
                step: 0.1,
                tolerance: None,
            },
            algorithm: Algorithm::GaussSeidel,
            order: vec![0, 1],
            start_values: Vec::new(),
            connections: vec![Connection::new(real(0, 1, "a.y"), real(1, 0, "b.u"))],
            stimuli: Vec::new(),
            records: vec![real(1, 1, "b.y")],
        }
    }

    fn sine(frequency: f64) -> Stimulus {
        Stimulus {
            port: real(0, 0, "a.u"),
            signal: Signal::Sine {
                amplitude: 1.0,
                frequency,
                phase: 0.0,
                offset: 0.0,
                start_time: 0.0,
            },
            label: "stimulus #1 on a.u".into(),
        }
    }

    #[test]
    fn a_valid_system_passes() {
        two().validate().unwrap();
        let mut s = two();
        s.stimuli.push(sine(0.4));
        s.validate().unwrap();
    }

    #[test]
    fn control_characters_in_instance_and_variable_names_are_refused() {
        let mut s = two();
        s.instances[1].name = "b\u{1b}[31m".into();
        let e = s.validate().unwrap_err().to_string();
        assert_eq!(
            e,
            "instance name \"b\\u{1b}[31m\" holds the control character U+001B; names may not \
             hold control characters"
        );
        // A variable name from a model description, on its way into the CSV header.
        let mut s = two();
        s.records = vec![real(1, 1, "b.y\0")];
        let e = s.validate().unwrap_err().to_string();
        assert!(
            e.starts_with("\"b.y\\0\" holds the control character U+0000"),
            "{e}"
        );
        assert!(!e.chars().any(char::is_control), "{e:?}");
    }

    #[test]
    fn a_stimulus_that_is_not_finite_over_the_run_is_refused_by_name() {
        let mut s = two();
        s.stimuli.push(sine(1e308));
        let e = s.validate().unwrap_err().to_string();
        assert!(
            e.contains("stimulus #1 on a.u") && e.contains("not finite"),
            "{e}"
        );
        // A chirp whose phase overflows only late in the run.
        let mut s = two();
        s.experiment.stop = 1e300;
        s.experiment.step = 1e299;
        s.stimuli.push(Stimulus {
            signal: Signal::Chirp {
                amplitude: 1.0,
                f0: 0.0,
                f1: 1e10,
                duration: 1.0,
                phase: 0.0,
                offset: 0.0,
                start_time: 0.0,
            },
            ..sine(1.0)
        });
        assert!(s.validate().is_err());
        // An offset and an amplitude that add up past f64::MAX.
        let mut s = two();
        s.stimuli.push(Stimulus {
            signal: Signal::Sine {
                amplitude: 1.5e308,
                frequency: 1.0,
                phase: 0.0,
                offset: 1.5e308,
                start_time: 0.0,
            },
            ..sine(1.0)
        });
        assert!(s.validate().is_err());
    }

    #[test]
    fn structural_problems_are_named() {
        let mut s = two();
        s.stimuli.push(Stimulus {
            port: real(1, 0, "b.u"),
            ..sine(1.0)
        });
        let e = s.validate().unwrap_err().to_string();
        assert!(
            e.contains("b.u is driven twice: by the connection from a.y and by stimulus #1"),
            "{e}"
        );
        let mut s = two();
        s.start_values.push(StartValue {
            port: real(1, 0, "b.u"),
            value: Value::Float64(1.0),
            phase: Phase::Instantiated,
        });
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("fixed value"));
        let mut s = two();
        s.order = vec![0, 0];
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("permutation"));
        let mut s = two();
        s.connections[0].to.ty = ValueType::Int32;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("cannot drive"));
        let mut s = two();
        s.start_values.push(StartValue {
            port: real(0, 5, "a.k"),
            value: Value::Int32(1),
            phase: Phase::Instantiated,
        });
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("Integer value"));
        let mut s = two();
        s.experiment.step = 0.0;
        assert!(s.validate().unwrap_err().to_string().contains("step"));
        let mut s = two();
        s.instances[1].name = "a".into();
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("two instances"));
        let mut s = two();
        s.records.push(real(1, 1, "b.y"));
        assert!(s.validate().unwrap_err().to_string().contains("twice"));
        let mut s = two();
        s.connections[0].transform = Some(Transform {
            factor: 2.0,
            offset: f64::NAN,
        });
        assert!(s.validate().unwrap_err().to_string().contains("finite"));
        let mut s = two();
        s.connections[0].from.ty = ValueType::Int32;
        s.connections[0].to.ty = ValueType::Int32;
        s.connections[0].transform = Some(Transform {
            factor: 2.0,
            offset: 0.0,
        });
        assert!(s.validate().unwrap_err().to_string().contains("Real ends"));
    }

    #[test]
    fn grid_steps_round_near_grid_points_and_saturate() {
        assert_eq!(grid_steps(0.0, 1.0, 0.1), Some(10));
        assert_eq!(grid_steps(0.0, 1.05, 0.1), Some(10));
        assert_eq!(grid_steps(0.0, 0.05, 0.1), None);
        assert_eq!(grid_steps(0.0, 1.0, 1e-300), Some(u64::MAX));
        assert_eq!(grid_steps(1.0, 0.0, 0.1), None);
    }

    #[test]
    fn arrays_and_types_beyond_fmi2_are_checked_by_shape() {
        let array = |instance, vr, name: &str, n| Port {
            dimensions: vec![n],
            ..real(instance, vr, name)
        };
        let mut s = two();
        s.connections[0] = Connection::new(array(0, 1, "a.y", 3), array(1, 0, "b.u", 3));
        s.validate().unwrap();
        s.connections[0].to.dimensions = vec![2];
        let e = s.validate().unwrap_err().to_string();
        assert!(
            e.contains("a Real[3] output cannot drive a Real[2] input"),
            "{e}"
        );
        s.connections[0].to.dimensions = vec![3];
        s.connections[0].transform = Some(Transform {
            factor: 2.0,
            offset: 0.0,
        });
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("needs Real ends, not Real[3]"), "{e}");
        let mut s = two();
        s.stimuli.push(Stimulus {
            port: array(0, 0, "a.u", 2),
            ..sine(1.0)
        });
        let e = s.validate().unwrap_err().to_string();
        assert!(
            e.contains("a.u is a Real[2] input; a stimulus drives a scalar"),
            "{e}"
        );
        let mut s = two();
        s.stimuli.push(Stimulus {
            port: Port::scalar(0, 0, ValueType::Binary, "a.u"),
            ..sine(1.0)
        });
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("is a Binary input"));
        let mut s = two();
        s.start_values.push(StartValue {
            port: array(0, 5, "a.k", 2),
            value: Value::Array(Array::Float64(vec![1.0, 2.0, 3.0])),
            phase: Phase::Instantiated,
        });
        let e = s.validate().unwrap_err().to_string();
        assert!(
            e.contains("a.k: a Real[3] value for a Real[2] variable"),
            "{e}"
        );
        s.start_values[0].value = Value::Array(Array::Float64(vec![1.0, 2.0]));
        s.validate().unwrap();
    }
}
