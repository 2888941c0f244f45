//! Loading a co-simulation FMU: unpack, read the model description, dlopen the binary
//! ([`crate::library`]), resolve the functions, and create safe [`Instance`]s. An FMI 3.0 FMU
//! is loaded by [`Fmu3`] and sits behind the same type: its model description is its FMI
//! 2.0 view, through which the engine resolves names, and [`Fmu::slave`] gives its slave.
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
use model_description::fmi3::read::Description;
use model_description::{AnyModelDescription, ModelDescription, ProblemKind, ReadError, Severity};

use crate::archive::{self, ArchiveError, Limits};
use crate::fmi2::Fmi2Slave;
use crate::fmu3::Fmu3;
use crate::instance::{CallResult, Instance, InstanceError, InstanceOptions};
use crate::slave::{FmiVersion, Slave};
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
    #[error("{file}: {binary} does not export {}: {}", count(.missing.len(), .prefix), .missing.join(", "))]
    MissingFunctions {
        file: String,
        binary: String,
        /// `fmi2` or `fmi3`.
        prefix: &'static str,
        missing: Vec<String>,
    },
    /// The binary's fmiVersion is one this importer does not load this way (an FMI 3.0 FMU
    /// given to the FMI 2.0 loader, or the other way round).
    #[error("{file}: the FMU is {found}, not {expected}")]
    OtherVersion {
        file: String,
        found: &'static str,
        expected: &'static str,
    },
}

fn count(n: usize, prefix: &str) -> String {
    if n == 1 {
        format!("1 required {prefix} function")
    } else {
        format!("{n} required {prefix} functions")
    }
}

/// The loaded binary, by version.
enum Imp {
    Fmi2(Arc<Shared>),
    Fmi3(Fmu3),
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
    imp: Imp,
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
    /// An FMI 3.0 FMU is described by its FMI 2.0 view ([`Description::fmi2_view`]).
    pub fn describe(path: &Path) -> Result<(ModelDescription, Vec<String>), LoadError> {
        match Unpacked::open(path, &LoadOptions::default())? {
            Opened::Fmi2(unpacked) => Ok((unpacked.model_description, unpacked.warnings)),
            Opened::Fmi3 {
                description,
                warnings,
                ..
            } => Ok((description.fmi2_view().model_description, warnings)),
        }
    }

    /// Unpacks, reads, checks, dlopens and resolves, an FMU of either version.
    pub fn load_with(path: &Path, options: &LoadOptions) -> Result<Fmu, LoadError> {
        match Unpacked::open(path, options)? {
            Opened::Fmi2(unpacked) => unpacked.load_binary(),
            Opened::Fmi3 {
                file,
                dir,
                description,
                warnings,
            } => Ok(Fmu::of_fmi3(Fmu3::from_unpacked(
                file,
                path,
                dir,
                description,
                warnings,
            )?)),
        }
    }

    /// An FMI 3.0 FMU behind this type: its FMI 2.0 view is its model description.
    fn of_fmi3(fmu: Fmu3) -> Fmu {
        let view = fmu.description().fmi2_view();
        Fmu {
            model_description: Arc::new(view.model_description),
            warnings: fmu.warnings().to_vec(),
            aliases: Vec::new(),
            source: fmu.source().to_path_buf(),
            unpacked: fmu.unpacked_dir().to_path_buf(),
            resource_uri: fmu.resource_path().to_string(),
            binary: fmu.binary().to_string(),
            types_platform: String::new(),
            version: fmu.version().to_string(),
            instantiated: AtomicBool::new(false),
            imp: Imp::Fmi3(fmu),
        }
    }

    /// The FMI version of the FMU.
    pub fn fmi_version(&self) -> FmiVersion {
        match self.imp {
            Imp::Fmi2(_) => FmiVersion::Fmi2,
            Imp::Fmi3(_) => FmiVersion::Fmi3,
        }
    }

    /// The FMI 3.0 FMU, with its full description, when the FMU is one.
    pub fn fmi3(&self) -> Option<&Fmu3> {
        match &self.imp {
            Imp::Fmi3(f) => Some(f),
            Imp::Fmi2(_) => None,
        }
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
        match &self.imp {
            Imp::Fmi2(shared) => &shared.label,
            Imp::Fmi3(fmu) => fmu.label(),
        }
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
        match &self.imp {
            Imp::Fmi2(shared) => shared.fatal.load(Ordering::SeqCst),
            Imp::Fmi3(fmu) => fmu.is_fatal(),
        }
    }

    /// fmi2Instantiate as a co-simulation slave, with the GUID of the model description.
    pub fn instantiate(&self, name: &str, options: &InstanceOptions) -> CallResult<Instance> {
        let Imp::Fmi2(shared) = &self.imp else {
            return Err(InstanceError::Argument {
                instance: name.to_string(),
                function: "fmi2Instantiate",
                reason: "the FMU is FMI 3.0 (its slave is made by Fmu::slave)".into(),
            });
        };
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
            shared.clone(),
            name,
            &self.model_description.guid,
            &self.resource_uri,
            options,
        )
    }

    /// fmi2Instantiate ([`Fmu::instantiate`]), the instance wrapped as a co-simulation
    /// [`crate::Slave`].
    /// An FMI 3.0 FMU gives an [`crate::Fmi3Slave`].
    pub fn slave(&self, name: &str, options: &InstanceOptions) -> CallResult<Box<dyn Slave>> {
        if let Imp::Fmi3(fmu) = &self.imp {
            return Ok(Box::new(fmu.slave(name, options)?));
        }
        let instance = self.instantiate(name, options)?;
        Ok(Box::new(Fmi2Slave::new(
            instance,
            self.model_description.clone(),
        )))
    }
}

/// Unpacks the archive into a private temporary directory and reads its
/// `modelDescription.xml`: the file's name for messages, the directory and the text.
pub(crate) fn unpack(
    path: &Path,
    options: &LoadOptions,
) -> Result<(String, tempfile::TempDir, String), LoadError> {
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
    Ok((file, dir, xml))
}

/// The platforms under `binaries/` of an unpacked archive, sorted, for a missing binary's
/// message.
pub(crate) fn platforms(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir.join("binaries"))
        .map(|entries| {
            let mut names: Vec<String> = entries
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            names
        })
        .unwrap_or_default()
}

/// An archive unpacked and its description read: FMI 2.0's checked, FMI 3.0's as read.
enum Opened {
    Fmi2(Unpacked),
    Fmi3 {
        file: String,
        dir: tempfile::TempDir,
        description: Description,
        warnings: Vec<String>,
    },
}

/// An FMI 2.0 archive unpacked and its model description read and checked.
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
    /// Unpacks and reads the description: FMI 2.0 checked into an [`Unpacked`], FMI 3.0 read
    /// by its own reader.
    fn open(path: &Path, options: &LoadOptions) -> Result<Opened, LoadError> {
        let (file, dir, xml) = unpack(path, options)?;
        let (model_description, read_warnings) =
            match AnyModelDescription::from_xml_with_warnings(&xml) {
                Ok((AnyModelDescription::Fmi2(md), warnings)) => (md, warnings),
                Ok((AnyModelDescription::Fmi3(d), warnings)) => {
                    let warnings = warnings.iter().map(|w| format!("{file}: {w}")).collect();
                    return Ok(Opened::Fmi3 {
                        file,
                        dir,
                        description: d,
                        warnings,
                    });
                }
                Err(source) => return Err(LoadError::ModelDescription { file, source }),
            };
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
        Ok(Opened::Fmi2(Unpacked {
            file,
            source: path.to_path_buf(),
            dir,
            model_description,
            warnings,
            aliases,
        }))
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
            return Err(LoadError::NoBinary {
                file,
                expected: binary_rel,
                found: platforms(dir.path()),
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
                    prefix: "fmi2",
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
            imp: Imp::Fmi2(Arc::new(Shared {
                functions,
                label: Arc::from(file.as_str()),
                _library: library,
                fatal: AtomicBool::new(false),
                _dir: dir,
            })),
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
