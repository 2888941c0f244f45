//! The TOML system file: the front-end that turns a file into a resolved [`System`], and
//! writes a [`System`] back out.
//!
//! A file is read in two steps because names can only be checked against the model
//! descriptions: [`Scenario::read`] parses it ([`file`], serde, unknown keys refused), the
//! caller loads the FMUs it names, and [`Scenario::resolve`] turns every `instance.variable`
//! into a value reference and type ([`resolve`]), checks values against their variables
//! ([`values`]), and validates the result ([`System::validate`]). Resolution refuses, with the
//! closest valid name suggested, an unknown instance, variable, enumeration item or stimulus
//! kind; it refuses a connection that does not go from an output to an input of a compatible
//! type, an input driven twice (two connections, a connection and a stimulus, or either and a
//! fixed value), a value for a variable that cannot be set, and a stimulus that is not finite
//! over the run.
//!
//! [`to_file`] writes a resolved system back as a [`SystemFile`] with absolute paths and every
//! default made explicit: it resolves to the same system and runs identically.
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
//! # no_feedthrough = ["tau"] # outputs that depend on no input within a step
//! [fmu.parameters]          # any settable variable: parameters, start values, free inputs
//! q_mode = 1                # an Integer (here 1 = conventional DOB)
//! Kp = 3.0
//!
//! [[connection]]
//! from = "controller.tau"   # an output
//! to = "plant.tau"          # an input
//! # factor = 1.0            # optional: the input takes factor * output + offset (float ends only)
//! # offset = 0.0
//!
//! [[stimulus]]
//! input = "plant.tau_ext"
//! kind = "sine"             # constant | step | ramp | sine | chirp | multisine | table
//! amplitude = 0.5
//! frequency = 0.4
//!
//! [record]
//! variables = ["plant.theta", "controller.tau"]   # default: every output of every instance
//! ```
//!
//! The stimulus keys are those of [`crate::signal::Signal`]. The run has `n` steps with
//! `t_n = start + n step` the last grid point not after `stop` (a `stop` within 1e-9 relative
//! of a grid point counts as on it).

pub mod file;
pub mod resolve;
pub mod values;
pub(crate) mod values3;
pub mod variable;

use std::path::{Path, PathBuf};

pub use file::{
    ConnectionEntry, ExperimentEntry, FmuEntry, RecordEntry, StimulusEntry, SystemFile,
};
pub use resolve::{to_file, Resolved};
pub use values::{
    default_interpolation, edit_distance, settable, suggest, text_value, typed_value,
};
pub use variable::{Described, Var};

use crate::system::{Algorithm, System, Value};

/// Why a system file was refused.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file is not a regular file, not UTF-8, or larger than a system file may be.
    #[error(transparent)]
    Read(#[from] bounded_io::FileError),
    #[error("{file}: {message}")]
    Syntax { file: String, message: String },
    #[error("{file}: {message}")]
    Invalid { file: String, message: String },
}

/// A parsed system file, names not yet checked.
#[derive(Debug, Clone)]
pub struct Scenario {
    name: String,
    dir: PathBuf,
    content: SystemFile,
}

/// One instance of a system file.
#[derive(Debug, Clone, PartialEq)]
pub struct InstanceSpec {
    pub name: String,
    /// The .fmu path, resolved against the file's directory.
    pub path: PathBuf,
}

/// What a caller changes of a system file (the command line's options, a library call's
/// arguments).
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// Variables set after the file's own values, in order; a variable set twice is refused.
    pub sets: Vec<Set>,
    pub stop: Option<f64>,
    pub step: Option<f64>,
    pub algorithm: Option<Algorithm>,
}

/// A variable set from outside the system file.
///
/// Typed: `(instance, variable, value)`. The command line's `--set` is text, and only the
/// front-ends can parse it, since a value's type is the variable's, which only the model
/// description they resolve against says (and an SSP's FMUs are loaded while it is resolved);
/// so the text travels as it was given, and its messages quote it.
#[derive(Debug, Clone, PartialEq)]
pub enum Set {
    /// A typed value for `instance.variable`, checked against the variable's type with the
    /// rules of a value in the system file: any number sets a Real, an integer of any width
    /// an Integer whose range holds it, an integer or an item name an Enumeration.
    Typed {
        instance: String,
        variable: String,
        value: Value,
    },
    /// `instance.variable=value` as the command line gives it (`--set`): the front-end splits
    /// it and parses the value against the variable's type (an Enumeration by item name or
    /// integer).
    Text(String),
}

impl Set {
    /// A typed set.
    pub fn typed(instance: impl Into<String>, variable: impl Into<String>, value: Value) -> Set {
        Set::Typed {
            instance: instance.into(),
            variable: variable.into(),
            value,
        }
    }

    /// How messages name it: `--set a.k=3` as given, or `set a.k`.
    pub fn label(&self) -> String {
        match self {
            Set::Typed {
                instance, variable, ..
            } => format!("set {instance}.{variable}"),
            Set::Text(text) => format!("--set {text}"),
        }
    }
}

impl Scenario {
    /// Reads and parses a system file: a regular file of at most
    /// [`bounded_io::Bound::SYSTEM_FILE`] bytes (a device or a FIFO is refused before
    /// anything is read).
    pub fn read(path: &Path) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = bounded_io::read_text(path, bounded_io::Bound::SYSTEM_FILE)?;
        let dir = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        Scenario::parse(&text, &file, &dir)
    }

    /// Parses system-file text; `file` names it in errors, relative paths resolve against
    /// `dir`.
    pub fn parse(text: &str, file: &str, dir: &Path) -> Result<Scenario, ScenarioError> {
        let content: SystemFile = toml::from_str(text).map_err(|e| ScenarioError::Syntax {
            file: file.to_string(),
            message: e.to_string().trim_end().replace('\n', " "),
        })?;
        Scenario::new(content, file, dir)
    }

    /// A system file given as a value (built in code); `file` names it in errors.
    pub fn new(content: SystemFile, file: &str, dir: &Path) -> Result<Scenario, ScenarioError> {
        let invalid = |message: String| ScenarioError::Invalid {
            file: file.to_string(),
            message,
        };
        let mut seen = std::collections::HashSet::new();
        for f in &content.fmu {
            crate::system::name_without_controls(&format!("instance name {:?}", f.name), &f.name)
                .map_err(invalid)?;
            if f.name.is_empty() || f.name.contains('.') {
                return Err(invalid(format!(
                    "instance name \"{}\" must be non-empty and contain no '.'",
                    f.name
                )));
            }
            if !seen.insert(f.name.clone()) {
                return Err(invalid(format!(
                    "two [[fmu]] entries are named \"{}\"",
                    f.name
                )));
            }
        }
        if content.fmu.is_empty() {
            return Err(invalid("no [[fmu]] entry".into()));
        }
        Ok(Scenario {
            name: file.to_string(),
            dir: dir.to_path_buf(),
            content,
        })
    }

    /// How messages name the file (its path as given).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The parsed content.
    pub fn content(&self) -> &SystemFile {
        &self.content
    }

    /// The instances, with their FMU paths resolved against the file's directory.
    pub fn instances(&self) -> Vec<InstanceSpec> {
        self.content
            .fmu
            .iter()
            .map(|f| InstanceSpec {
                name: f.name.clone(),
                path: self.path(&f.path),
            })
            .collect()
    }

    /// A path of the file, resolved against its directory.
    fn path(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.dir.join(p)
        }
    }

    fn invalid(&self, message: String) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.name.clone(),
            message,
        }
    }

    /// Resolves every name against the model descriptions (one per instance, in the order of
    /// [`Scenario::instances`]), applies the overrides and validates the system.
    pub fn resolve<'a, D: Copy + Into<variable::Described<'a>>>(
        &self,
        descriptions: &[D],
        overrides: &Overrides,
    ) -> Result<Resolved, ScenarioError> {
        let described: Vec<variable::Described<'a>> =
            descriptions.iter().map(|&d| d.into()).collect();
        resolve::resolve(self, &described, overrides)
    }
}

/// Writes a resolved system as TOML ([`to_file`]).
pub fn write(system: &System) -> Result<String, ScenarioError> {
    let syntax = |message: String| ScenarioError::Syntax {
        file: "(written system)".into(),
        message,
    };
    to_file(system)
        .map_err(syntax)?
        .to_toml()
        .map_err(|e| syntax(e.to_string()))
}

#[cfg(test)]
mod tests;
