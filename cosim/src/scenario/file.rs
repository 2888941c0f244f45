//! The TOML form of a system file, read and written with serde.
//!
//! Names are not checked here (that needs the model descriptions, [`super::resolve`]); serde
//! refuses unknown keys and values of the wrong shape. Writing a [`SystemFile`] gives TOML that
//! reads back into the same value.

use std::path::PathBuf;

use serde::de::Error as _;
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::signal::Signal;
use crate::system::Algorithm;

use super::values::suggest;

/// The stimulus kinds, as `kind` names them.
pub const STIMULUS_KINDS: [&str; 7] = [
    "constant",
    "step",
    "ramp",
    "sine",
    "chirp",
    "multisine",
    "table",
];

/// `[experiment]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentEntry {
    /// s, default 0.
    #[serde(default)]
    pub start: f64,
    /// s.
    pub stop: f64,
    /// The communication step, s.
    pub step: f64,
    /// Default gauss-seidel.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub algorithm: Option<Algorithm>,
    /// Execution order by instance name; default: the order of the `[[fmu]]` entries.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub order: Option<Vec<String>>,
    /// Passed to fmi2SetupExperiment.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
}

/// `[[fmu]]`: one instance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuEntry {
    /// Instance name (non-empty, no `.`).
    pub name: String,
    /// The .fmu, relative to the system file.
    pub path: PathBuf,
    /// Outputs that depend on no input within a step, for FMUs that omit `dependencies`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub no_feedthrough: Vec<String>,
    /// Values of settable variables by name.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub parameters: toml::Table,
}

/// `[[connection]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectionEntry {
    /// An output, `instance.variable`.
    pub from: String,
    /// An input.
    pub to: String,
    /// The input takes `factor * output + offset` (floating-point ends only: Real, Float32,
    /// Float64); default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub factor: Option<f64>,
    /// Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}

/// `[[stimulus]]`: `input = "instance.variable"` and the keys of a [`Signal`] (tagged by
/// `kind`), in one table.
#[derive(Debug, Clone, PartialEq)]
pub struct StimulusEntry {
    pub input: String,
    pub signal: Signal,
}

impl<'de> Deserialize<'de> for StimulusEntry {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let mut table = toml::Table::deserialize(deserializer)?;
        let input = match table.remove("input") {
            Some(toml::Value::String(s)) => s,
            Some(_) => return Err(D::Error::custom("stimulus: input must be a string")),
            None => return Err(D::Error::custom("stimulus: missing key `input`")),
        };
        match table.get("kind") {
            Some(toml::Value::String(kind)) if !STIMULUS_KINDS.contains(&kind.as_str()) => {
                return Err(D::Error::custom(format!(
                    "stimulus on {input}: unknown kind \"{kind}\"{}",
                    suggest(kind, STIMULUS_KINDS)
                )))
            }
            Some(toml::Value::String(_)) => {}
            Some(_) => {
                return Err(D::Error::custom(format!(
                    "stimulus on {input}: kind must be a string"
                )))
            }
            None => {
                return Err(D::Error::custom(format!(
                    "stimulus on {input}: missing key `kind` (one of {})",
                    STIMULUS_KINDS.join(", ")
                )))
            }
        }
        let signal: Signal = toml::Value::Table(table).try_into().map_err(|e| {
            D::Error::custom(format!(
                "stimulus on {input}: {}",
                e.to_string().trim().replace('\n', " ")
            ))
        })?;
        Ok(StimulusEntry { input, signal })
    }
}

impl Serialize for StimulusEntry {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::Error as _;
        let value = toml::Value::try_from(&self.signal).map_err(S::Error::custom)?;
        let toml::Value::Table(table) = value else {
            return Err(S::Error::custom("a signal is written as a table"));
        };
        let mut map = serializer.serialize_map(Some(table.len() + 1))?;
        map.serialize_entry("input", &self.input)?;
        if let Some(kind) = table.get("kind") {
            map.serialize_entry("kind", kind)?;
        }
        for (k, v) in table.iter().filter(|(k, _)| *k != "kind") {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// `[record]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordEntry {
    /// `instance.variable` names; default: every output of every instance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variables: Option<Vec<String>>,
}

impl RecordEntry {
    fn is_default(&self) -> bool {
        self.variables.is_none()
    }
}

/// A whole system file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemFile {
    pub experiment: ExperimentEntry,
    #[serde(default)]
    pub fmu: Vec<FmuEntry>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub connection: Vec<ConnectionEntry>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stimulus: Vec<StimulusEntry>,
    #[serde(default, skip_serializing_if = "RecordEntry::is_default")]
    pub record: RecordEntry,
}

impl SystemFile {
    /// The TOML text.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string(self)
    }
}
