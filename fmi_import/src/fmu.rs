//! Loading an FMI 2.0 co-simulation FMU: unpack, read the model description, dlopen the
//! binary ([`crate::library`]), resolve the functions, and create safe [`Instance`]s.
//!
//! Shape. An [`Fmu`] owns an `Arc` of the loaded library, its function table and the private
//! temporary directory it was unpacked into; each [`Instance`] holds another clone of that
//! `Arc`, so the library stays mapped and the `resources/` directory stays on disk until the
//! last instance has been freed. The shared part drops the library before the directory.
//!
//! What is refused, and what only warned about:
//! - refused: an unsafe or oversized archive ([`archive`]), no `modelDescription.xml`, XML
//!   the reader rejects, problems [`ModelDescription::validate`] classes as errors, no
//!   `CoSimulation` element, no `binaries/linux64/<modelIdentifier>.so`, a binary that does
//!   not load, a missing required function, or a missing optional function whose
//!   capability the model description claims ([`ffi`] has the table);
//! - warned about: attributes and elements FMI 2.0 does not define where they appear
//!   (a misspelt optional attribute, which would otherwise silently take its default),
//!   validation warnings (known defects of other exporters, such as an InitialUnknowns list
//!   that omits outputs), missing optional functions for capabilities
//!   not claimed, an fmi2GetVersion other than 2.0, an fmi2GetTypesPlatform other than
//!   "default".
//!
//! Only linux64 binaries are looked for: that is the one platform this project builds and
//! tests.

#![forbid(unsafe_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use libloading::Library;
use model_description::{ModelDescription, ProblemKind, ReadError, Severity};

use crate::archive::{self, ArchiveError, Limits};
use crate::fmi2::Fmi2Slave;
use crate::instance::{CallResult, Instance, InstanceError, InstanceOptions};
use crate::{ffi, library};

/// The platform directory under `binaries/`.
pub const PLATFORM: &str = "linux64";

/// The library and directory shared by an FMU and its instances. Fields drop in order: the
/// library is closed before the directory is removed.
pub(crate) struct Shared {
    pub(crate) functions: ffi::Functions,
    /// The FMU's file name, naming it in unattributed log messages.
    pub(crate) label: Arc<str>,
    _library: Library,
    /// Set once any instance returned fmi2Fatal: no call may follow on any instance.
    pub(crate) fatal: AtomicBool,
    _dir: tempfile::TempDir,
}

/// Why an FMU could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    #[error("{file}: cannot create a temporary directory: {source}")]
    TempDir {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: no modelDescription.xml at the root of the archive")]
    NoModelDescription { file: String },
    #[error("{file}: modelDescription.xml: {source}")]
    ReadXml {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: {source}")]
    ModelDescription {
        file: String,
        #[source]
        source: ReadError,
    },
    #[error("{file}: modelDescription.xml breaks the standard: {}", .problems.join("; "))]
    Invalid { file: String, problems: Vec<String> },
    #[error("{file}: not a co-simulation FMU (no CoSimulation element in modelDescription.xml)")]
    NotCoSimulation { file: String },
    #[error("{file}: no binary {expected} (platforms in the archive: {})", if .found.is_empty() { "none".to_string() } else { .found.join(", ") })]
    NoBinary {
        file: String,
        expected: String,
        found: Vec<String>,
    },
    #[error("{file}: cannot load {binary}: {message}")]
    Dlopen {
        file: String,
        binary: String,
        message: String,
    },
    #[error("{file}: {binary} does not export {}: {}", count(.missing.len()), .missing.join(", "))]
    MissingFunctions {
        file: String,
        binary: String,
        missing: Vec<String>,
    },
}

fn count(n: usize) -> String {
    if n == 1 {
        "1 required fmi2 function".to_string()
    } else {
        format!("{n} required fmi2 functions")
    }
}

/// How to load.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    pub limits: Limits,
    /// How messages name the FMU; default its path. An FMU unpacked from an SSP archive into
    /// a temporary file is named by the archive and its entry instead, which the user knows.
    pub label: Option<String>,
}

/// A loaded co-simulation FMU.
pub struct Fmu {
    shared: Arc<Shared>,
    /// Shared with the FMU's slaves, which name variables in their messages.
    model_description: Arc<ModelDescription>,
    warnings: Vec<String>,
    aliases: Vec<String>,
    source: PathBuf,
    unpacked: PathBuf,
    resource_uri: String,
    binary: String,
    types_platform: String,
    version: String,
    instantiated: AtomicBool,
}

impl Fmu {
    /// Loads with the default [`Limits`].
    pub fn load(path: &Path) -> Result<Fmu, LoadError> {
        Fmu::load_with(path, &LoadOptions::default())
    }

    /// Unpacks and reads the model description without loading the binary: the archive and
    /// XML checks of [`Fmu::load`], for showing an FMU whose binary cannot be loaded here.
    /// The warnings hold one line for all aliases, as [`Fmu::warnings`] does.
    pub fn describe(path: &Path) -> Result<(ModelDescription, Vec<String>), LoadError> {
        let unpacked = Unpacked::open(path, &LoadOptions::default())?;
        Ok((unpacked.model_description, unpacked.warnings))
    }

    /// Unpacks, reads, checks, dlopens and resolves.
    pub fn load_with(path: &Path, options: &LoadOptions) -> Result<Fmu, LoadError> {
        Unpacked::open(path, options)?.load_binary()
    }

    /// The parsed model description.
    pub fn model_description(&self) -> &ModelDescription {
        &self.model_description
    }

    /// Problems tolerated while loading. Aliases (value references shared by variables of
    /// one type, legal in FMI 2.0) are one line with their count here; [`Fmu::aliases`] has
    /// one line for each.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// One line per alias of the model description (see [`Fmu::warnings`]).
    pub fn aliases(&self) -> &[String] {
        &self.aliases
    }

    /// The .fmu file this was loaded from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// How messages name the FMU: its path, or the label it was loaded with
    /// ([`LoadOptions::label`]).
    pub fn label(&self) -> &str {
        &self.shared.label
    }

    /// Where the archive was unpacked (removed when the FMU and its instances are dropped).
    pub fn unpacked_dir(&self) -> &Path {
        &self.unpacked
    }

    /// The `fmuResourceLocation` passed to fmi2Instantiate: a `file:///` URI of `resources/`.
    pub fn resource_uri(&self) -> &str {
        &self.resource_uri
    }

    /// The binary inside the archive, e.g. `binaries/linux64/m.so`.
    pub fn binary(&self) -> &str {
        &self.binary
    }

    /// What fmi2GetTypesPlatform returned.
    pub fn types_platform(&self) -> &str {
        &self.types_platform
    }

    /// What fmi2GetVersion returned.
    pub fn version(&self) -> &str {
        &self.version
    }

    /// Whether an instance returned fmi2Fatal.
    pub fn is_fatal(&self) -> bool {
        self.shared.fatal.load(Ordering::SeqCst)
    }

    /// fmi2Instantiate as a co-simulation slave, with the GUID of the model description.
    pub fn instantiate(&self, name: &str, options: &InstanceOptions) -> CallResult<Instance> {
        let once = self
            .model_description
            .co_simulation
            .as_ref()
            .is_some_and(|cs| cs.can_be_instantiated_only_once_per_process);
        if once && self.instantiated.swap(true, Ordering::SeqCst) {
            return Err(InstanceError::OnlyOnce {
                instance: name.to_string(),
            });
        }
        self.instantiated.store(true, Ordering::SeqCst);
        Instance::instantiate(
            self.shared.clone(),
            name,
            &self.model_description.guid,
            &self.resource_uri,
            options,
        )
    }

    /// fmi2Instantiate ([`Fmu::instantiate`]), the instance wrapped as a co-simulation
    /// [`crate::Slave`].
    pub fn slave(&self, name: &str, options: &InstanceOptions) -> CallResult<Fmi2Slave> {
        let instance = self.instantiate(name, options)?;
        Ok(Fmi2Slave::new(instance, self.model_description.clone()))
    }
}

/// An archive unpacked and its model description read and checked.
struct Unpacked {
    file: String,
    source: PathBuf,
    dir: tempfile::TempDir,
    model_description: ModelDescription,
    warnings: Vec<String>,
    aliases: Vec<String>,
}

/// The one warning line for `count` aliases of an FMU.
fn alias_summary(file: &str, count: usize) -> String {
    let (n, verb) = if count == 1 {
        ("1 variable".to_string(), "shares")
    } else {
        (format!("{count} variables"), "share")
    };
    format!(
        "{file}: {n} {verb} the value reference of another variable of the same type \
         (aliases, legal in FMI 2.0; --verbose lists them)"
    )
}

impl Unpacked {
    fn open(path: &Path, options: &LoadOptions) -> Result<Unpacked, LoadError> {
        let file = options
            .label
            .clone()
            .unwrap_or_else(|| path.display().to_string());
        let dir = tempfile::Builder::new()
            .prefix("harness-fmu-")
            .tempdir()
            .map_err(|source| LoadError::TempDir {
                file: file.clone(),
                source,
            })?;
        archive::unpack(path, &file, dir.path(), &options.limits)?;

        let xml_path = dir.path().join("modelDescription.xml");
        if !xml_path.is_file() {
            return Err(LoadError::NoModelDescription { file });
        }
        let xml = std::fs::read_to_string(&xml_path).map_err(|source| LoadError::ReadXml {
            file: file.clone(),
            source,
        })?;
        let (model_description, read_warnings) = ModelDescription::from_xml_with_warnings(&xml)
            .map_err(|source| LoadError::ModelDescription {
                file: file.clone(),
                source,
            })?;
        let mut warnings: Vec<String> = read_warnings
            .iter()
            .map(|w| format!("{file}: {w}"))
            .collect();
        let mut errors = Vec::new();
        let mut aliases = Vec::new();
        for problem in model_description.validate() {
            match (problem.severity, problem.kind) {
                (Severity::Warning, ProblemKind::Alias) => {
                    aliases.push(format!("{file}: {}", problem.message))
                }
                (Severity::Warning, _) => warnings.push(format!("{file}: {}", problem.message)),
                (Severity::Error, _) => errors.push(problem.message),
            }
        }
        if !aliases.is_empty() {
            warnings.push(alias_summary(&file, aliases.len()));
        }
        if !errors.is_empty() {
            return Err(LoadError::Invalid {
                file,
                problems: errors,
            });
        }
        Ok(Unpacked {
            file,
            source: path.to_path_buf(),
            dir,
            model_description,
            warnings,
            aliases,
        })
    }

    fn load_binary(self) -> Result<Fmu, LoadError> {
        let Unpacked {
            file,
            source,
            dir,
            model_description,
            mut warnings,
            aliases,
        } = self;
        let Some(cs) = model_description.co_simulation.clone() else {
            return Err(LoadError::NotCoSimulation { file });
        };
        let binary_rel = format!("binaries/{PLATFORM}/{}.so", cs.model_identifier);
        let binary_path = dir.path().join(&binary_rel);
        if !binary_path.is_file() {
            let found = std::fs::read_dir(dir.path().join("binaries"))
                .map(|entries| {
                    let mut names: Vec<String> = entries
                        .filter_map(|e| e.ok())
                        .map(|e| e.file_name().to_string_lossy().into_owned())
                        .collect();
                    names.sort();
                    names
                })
                .unwrap_or_default();
            return Err(LoadError::NoBinary {
                file,
                expected: binary_rel,
                found,
            });
        }

        let library = library::open(&binary_path).map_err(|message| LoadError::Dlopen {
            file: file.clone(),
            binary: binary_rel.clone(),
            message,
        })?;
        let resolution = library::resolve(&library);
        let mut missing: Vec<String> = resolution
            .missing_required
            .iter()
            .map(|s| s.to_string())
            .collect();
        for (function, capability) in &resolution.missing_optional {
            if ffi::capability_claimed(&cs, capability) {
                missing.push(format!("{function} (needed for {capability}=\"true\")"));
            } else {
                warnings.push(format!(
                    "{file}: {binary_rel} does not export {function} (the FMU does not claim \
                     {capability}, so it is never called)"
                ));
            }
        }
        let functions = match resolution.functions {
            Some(functions) if missing.is_empty() => functions,
            _ => {
                return Err(LoadError::MissingFunctions {
                    file,
                    binary: binary_rel,
                    missing,
                })
            }
        };
        let (types_platform, version) = library::types_platform_and_version(&functions);
        if version != "2.0" {
            warnings.push(format!(
                "{file}: fmi2GetVersion returns \"{version}\", expected \"2.0\""
            ));
        }
        if types_platform != "default" {
            warnings.push(format!(
                "{file}: fmi2GetTypesPlatform returns \"{types_platform}\", expected \"default\""
            ));
        }
        let unpacked = dir.path().to_path_buf();
        let resource_uri = file_uri(&unpacked.join("resources"));
        Ok(Fmu {
            shared: Arc::new(Shared {
                functions,
                label: Arc::from(file.as_str()),
                _library: library,
                fatal: AtomicBool::new(false),
                _dir: dir,
            }),
            model_description: Arc::new(model_description),
            warnings,
            aliases,
            source,
            unpacked,
            resource_uri,
            binary: binary_rel,
            types_platform,
            version,
            instantiated: AtomicBool::new(false),
        })
    }
}

/// `file:///` URI of an absolute path, percent-encoding every byte outside the unreserved
/// set and `/` (what Python's `pathlib.Path.as_uri` gives, which fmpy passes).
pub fn file_uri(path: &Path) -> String {
    use std::os::unix::ffi::OsStrExt;
    let mut uri = String::from("file://");
    for &b in path.as_os_str().as_bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uri_is_percent_encoded() {
        assert_eq!(
            file_uri(Path::new("/tmp/a b/résources")),
            "file:///tmp/a%20b/r%C3%A9sources"
        );
    }
}
