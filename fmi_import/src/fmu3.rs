//! Loading an FMI 3.0 co-simulation FMU: unpack (the FMI 2.0 loader's archive checks), read
//! the FMI 3.0 model description, dlopen `binaries/x86_64-linux/<modelIdentifier>.so`,
//! resolve the functions of [`crate::ffi3`], and create safe [`Instance3`]s and
//! [`Fmi3Slave`]s.
//!
//! The shape is [`crate::Fmu`]'s: an [`Fmu3`] and each of its instances hold an `Arc` of the
//! library, the function table and the unpacked directory, which drops the library before
//! removing the directory.
//!
//! Refused, naming the file: what the archive checks refuse, no `modelDescription.xml`, a
//! description the FMI 3.0 reader refuses (no co-simulation interface, clocks, a version
//! other than 3.0), a description of FMI 2.0, no binary for x86_64-linux, a binary that does
//! not load, a missing function this importer calls. Warned about: attributes and elements
//! FMI 3.0 does not define where they appear, an fmi3GetVersion other than 3.0.

#![forbid(unsafe_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use libloading::Library;
use model_description::fmi3::read::Description;
use model_description::AnyModelDescription;

use crate::fmi3::Fmi3Slave;
use crate::fmu::{platforms, unpack, LoadError, LoadOptions};
use crate::instance::{CallResult, InstanceError, InstanceOptions};
use crate::instance3::Instance3;
use crate::{ffi3, library};

/// The platform directory under `binaries/` of FMI 3.0.
pub const PLATFORM3: &str = "x86_64-linux";

/// The library and directory shared by an FMU and its instances; fields drop in order.
pub(crate) struct Shared3 {
    pub(crate) functions: ffi3::Functions,
    pub(crate) label: Arc<str>,
    _library: Library,
    pub(crate) fatal: AtomicBool,
    _dir: tempfile::TempDir,
}

/// A loaded FMI 3.0 co-simulation FMU.
pub struct Fmu3 {
    shared: Arc<Shared3>,
    description: Arc<Description>,
    warnings: Vec<String>,
    source: PathBuf,
    unpacked: PathBuf,
    resource_path: String,
    binary: String,
    version: String,
    instantiated: AtomicBool,
}

/// Reads an unpacked archive's FMI 3.0 description, refusing FMI 2.0 by name.
fn read(file: &str, xml: &str) -> Result<(Description, Vec<String>), LoadError> {
    match AnyModelDescription::from_xml_with_warnings(xml) {
        Ok((AnyModelDescription::Fmi3(d), warnings)) => {
            Ok((d, warnings.iter().map(|w| format!("{file}: {w}")).collect()))
        }
        Ok((AnyModelDescription::Fmi2(_), _)) => Err(LoadError::OtherVersion {
            file: file.to_string(),
            found: "FMI 2.0",
            expected: "FMI 3.0",
        }),
        Err(source) => Err(LoadError::ModelDescription {
            file: file.to_string(),
            source,
        }),
    }
}

impl Fmu3 {
    /// Loads with the default limits.
    pub fn load(path: &Path) -> Result<Fmu3, LoadError> {
        Fmu3::load_with(path, &LoadOptions::default())
    }

    /// Unpacks and reads the model description without loading the binary.
    pub fn describe(path: &Path) -> Result<(Description, Vec<String>), LoadError> {
        let (file, _dir, xml) = unpack(path, &LoadOptions::default())?;
        read(&file, &xml)
    }

    /// Unpacks, reads, dlopens and resolves.
    pub fn load_with(path: &Path, options: &LoadOptions) -> Result<Fmu3, LoadError> {
        let (file, dir, xml) = unpack(path, options)?;
        let (description, warnings) = read(&file, &xml)?;
        Fmu3::from_unpacked(file, path, dir, description, warnings)
    }

    /// Loads the binary of an archive unpacked into `dir` whose description was read.
    pub(crate) fn from_unpacked(
        file: String,
        path: &Path,
        dir: tempfile::TempDir,
        description: Description,
        mut warnings: Vec<String>,
    ) -> Result<Fmu3, LoadError> {
        let binary = format!(
            "binaries/{PLATFORM3}/{}.so",
            description.co_simulation.model_identifier
        );
        let binary_path = dir.path().join(&binary);
        if !binary_path.is_file() {
            return Err(LoadError::NoBinary {
                file,
                expected: binary,
                found: platforms(dir.path()),
            });
        }
        let library = library::open(&binary_path).map_err(|message| LoadError::Dlopen {
            file: file.clone(),
            binary: binary.clone(),
            message,
        })?;
        let resolution = library::resolve3(&library);
        let functions = match resolution.functions {
            Some(functions) => functions,
            None => {
                return Err(LoadError::MissingFunctions {
                    file,
                    binary,
                    prefix: "fmi3",
                    missing: resolution
                        .missing_required
                        .iter()
                        .map(|s| s.to_string())
                        .collect(),
                })
            }
        };
        let version = library::version3(&functions);
        if version != "3.0" {
            warnings.push(format!(
                "{file}: fmi3GetVersion returns \"{version}\", expected \"3.0\""
            ));
        }
        // fmpy passes the directory with a trailing separator, as the standard's examples do.
        let unpacked = dir.path().to_path_buf();
        let resource_path = format!("{}/", unpacked.join("resources").display());
        Ok(Fmu3 {
            shared: Arc::new(Shared3 {
                functions,
                label: Arc::from(file.as_str()),
                _library: library,
                fatal: AtomicBool::new(false),
                _dir: dir,
            }),
            description: Arc::new(description),
            warnings,
            source: path.to_path_buf(),
            unpacked,
            resource_path,
            binary,
            version,
            instantiated: AtomicBool::new(false),
        })
    }

    /// The parsed model description.
    pub fn description(&self) -> &Description {
        &self.description
    }

    /// Problems tolerated while loading.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// How messages name the FMU: its path, or the label it was loaded with
    /// ([`LoadOptions::label`]).
    pub fn label(&self) -> &str {
        &self.shared.label
    }

    /// The .fmu file this was loaded from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// Where the archive was unpacked (removed when the FMU and its instances are dropped).
    pub fn unpacked_dir(&self) -> &Path {
        &self.unpacked
    }

    /// The `resourcePath` passed to fmi3InstantiateCoSimulation.
    pub fn resource_path(&self) -> &str {
        &self.resource_path
    }

    /// The binary inside the archive, `binaries/x86_64-linux/m.so`.
    pub fn binary(&self) -> &str {
        &self.binary
    }

    /// What fmi3GetVersion returned.
    pub fn version(&self) -> &str {
        &self.version
    }

    /// Whether an instance returned fmi3Fatal.
    pub fn is_fatal(&self) -> bool {
        self.shared.fatal.load(Ordering::SeqCst)
    }

    /// fmi3InstantiateCoSimulation with the description's instantiation token.
    pub fn instantiate(&self, name: &str, options: &InstanceOptions) -> CallResult<Instance3> {
        let once = self
            .description
            .co_simulation
            .can_be_instantiated_only_once_per_process;
        if once && self.instantiated.swap(true, Ordering::SeqCst) {
            return Err(InstanceError::OnlyOnce {
                instance: name.to_string(),
            });
        }
        self.instantiated.store(true, Ordering::SeqCst);
        Instance3::instantiate(
            self.shared.clone(),
            name,
            &self.description.instantiation_token,
            &self.resource_path,
            options,
        )
    }

    /// An instance ([`Fmu3::instantiate`]) as a co-simulation [`crate::Slave`].
    pub fn slave(&self, name: &str, options: &InstanceOptions) -> CallResult<Fmi3Slave> {
        let instance = self.instantiate(name, options)?;
        Ok(Fmi3Slave::new(instance))
    }
}
