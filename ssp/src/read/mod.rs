//! Reader of `.ssd` and `.ssv` files, alone, in a directory or inside an `.ssp` archive.
//!
//! The text is first read into `xml_base`'s element tree with every element's namespace
//! resolved (so `a:System` bound to the SSD namespace is a System whatever the prefix), its
//! unprefixed attributes and its line; the typed passes (the system in `system`, the parameter
//! bindings in `parameters`) then walk the tree. Every child element is either understood,
//! refused ([`Refusal`](crate::Refusal)), left aside and listed ([`Ignored`]), or an error:
//! nothing is skipped silently. Where the files come from (disk, archive) is `files`' business.

mod doc;
mod files;
mod parameters;
mod system;

use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};

use crate::{Location, SspError, SystemStructureDescription, DEFAULT_SSD};
use doc::SsvLoader;
use files::{is_zip, open_zip, read_zip_entry, resolve_in_zip, resolve_on_disk, utf8};

/// Something the reader left aside because it does not change the simulation, for a caller's
/// `--verbose` listing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ignored {
    pub at: Location,
    pub what: String,
}

impl fmt::Display for Ignored {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: ignored: {}", self.at, self.what)
    }
}

/// Where an SSD was read from, and so what its relative `source`s are relative to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// An `.ssd` file on disk (opened directly or as `SystemStructure.ssd` of a directory).
    File(PathBuf),
    /// An entry of an `.ssp` archive.
    Archive { archive: PathBuf, entry: String },
}

/// An SSD as read: the system, what was left aside, where it came from, and where each part
/// of the system is in its files.
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    pub ssd: SystemStructureDescription,
    pub ignored: Vec<Ignored>,
    pub origin: Origin,
    pub locations: Locations,
}

/// Where the reader found each part of the system (file, line, element), index by index with
/// the typed model, so that a caller checking the system against its FMUs (a connector or a
/// parameter that names no variable, a source that is not there) can point at the element.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Locations {
    /// The root element.
    pub root: Option<Location>,
    /// One per component (`ssd:Component`).
    pub components: Vec<Location>,
    /// Per component, one per connector (`ssd:Connector`).
    pub connectors: Vec<Vec<Location>>,
    /// Per component, one per parameter binding (`ssd:ParameterBinding`).
    pub bindings: Vec<Vec<Location>>,
    /// Per component, per binding, one per parameter (`ssv:Parameter`, in the `.ssv` file of a
    /// `source` binding).
    pub parameters: Vec<Vec<Vec<Location>>>,
    /// One per connection (`ssd:Connection`).
    pub connections: Vec<Location>,
    /// The `ssd:DefaultExperiment`.
    pub default_experiment: Option<Location>,
}

impl Locations {
    /// The component `c`, or the root when it is not known.
    pub fn component(&self, c: usize) -> Option<&Location> {
        self.components.get(c).or(self.root.as_ref())
    }

    /// Connector `k` of component `c`, else the component.
    pub fn connector(&self, c: usize, k: usize) -> Option<&Location> {
        self.connectors
            .get(c)
            .and_then(|l| l.get(k))
            .or_else(|| self.component(c))
    }

    /// Parameter `p` of binding `b` of component `c`, else the binding, else the component.
    pub fn parameter(&self, c: usize, b: usize, p: usize) -> Option<&Location> {
        self.parameters
            .get(c)
            .and_then(|l| l.get(b))
            .and_then(|l| l.get(p))
            .or_else(|| self.bindings.get(c).and_then(|l| l.get(b)))
            .or_else(|| self.component(c))
    }

    /// Connection `i`, else the root.
    pub fn connection(&self, i: usize) -> Option<&Location> {
        self.connections.get(i).or(self.root.as_ref())
    }
}

impl Origin {
    /// The file as error messages name it: a path, or `archive.ssp!/entry`.
    pub fn label(&self) -> String {
        match self {
            Origin::File(p) => p.display().to_string(),
            Origin::Archive { archive, entry } => format!("{}!/{entry}", archive.display()),
        }
    }
}

impl Loaded {
    /// The bytes of a file the SSD refers to (a component's FMU), relative to the SSD, else to
    /// the archive's root.
    pub fn read_resource(&self, source: &str) -> Result<Vec<u8>, SspError> {
        match &self.origin {
            Origin::File(ssd) => {
                let path = resolve_on_disk(ssd, source)?;
                fs::read(&path).map_err(|source| SspError::Io {
                    path: path.display().to_string(),
                    source,
                })
            }
            Origin::Archive { archive, entry } => {
                let mut zip = open_zip(archive)?;
                let name = resolve_in_zip(&zip, archive, entry, source)?;
                read_zip_entry(&mut zip, archive, &name)
            }
        }
    }
}

/// Reads an SSP: an `.ssp` archive (its `SystemStructure.ssd`), a directory holding a
/// `SystemStructure.ssd`, or an `.ssd` file.
pub fn open(path: &Path) -> Result<Loaded, SspError> {
    let label = path.display().to_string();
    let meta = fs::metadata(path).map_err(|source| SspError::Io {
        path: label.clone(),
        source,
    })?;
    if meta.is_dir() {
        let ssd = path.join(DEFAULT_SSD);
        if !ssd.is_file() {
            return Err(SspError::NotFound {
                path: label,
                message: format!("the directory holds no {DEFAULT_SSD}"),
            });
        }
        return open_file(&ssd);
    }
    if is_zip(path)? {
        return open_in_archive(path, DEFAULT_SSD);
    }
    open_file(path)
}

/// Reads the SSD `entry` (e.g. `SystemStructure.ssd`, `variant.ssd`) of an `.ssp` archive.
pub fn open_in_archive(archive: &Path, entry: &str) -> Result<Loaded, SspError> {
    let mut zip = open_zip(archive)?;
    let entry = entry.trim_start_matches("./").to_owned();
    let bytes = read_zip_entry(&mut zip, archive, &entry)?;
    let origin = Origin::Archive {
        archive: archive.to_path_buf(),
        entry: entry.clone(),
    };
    let label = origin.label();
    let xml = utf8(bytes, &label)?;
    let mut load_ssv = |source: &str| -> Result<(String, String), SspError> {
        let name = resolve_in_zip(&zip, archive, &entry, source)?;
        let bytes = read_zip_entry(&mut zip, archive, &name)?;
        let label = format!("{}!/{name}", archive.display());
        Ok((label.clone(), utf8(bytes, &label)?))
    };
    load(&xml, origin, &mut load_ssv)
}

fn open_file(path: &Path) -> Result<Loaded, SspError> {
    let label = path.display().to_string();
    let bytes = fs::read(path).map_err(|source| SspError::Io {
        path: label.clone(),
        source,
    })?;
    let xml = utf8(bytes, &label)?;
    let mut load_ssv = |source: &str| -> Result<(String, String), SspError> {
        let file = resolve_on_disk(path, source)?;
        let label = file.display().to_string();
        let bytes = fs::read(&file).map_err(|source| SspError::Io {
            path: label.clone(),
            source,
        })?;
        Ok((label.clone(), utf8(bytes, &label)?))
    };
    load(&xml, Origin::File(path.to_path_buf()), &mut load_ssv)
}

/// Reads the SSD text of `origin`; `load_ssv` reads the `.ssv` files of `source` bindings.
fn load(xml: &str, origin: Origin, load_ssv: &mut SsvLoader<'_>) -> Result<Loaded, SspError> {
    let mut ignored = Vec::new();
    let mut locations = Locations::default();
    let ssd = system::read_ssd(xml, &origin.label(), load_ssv, &mut ignored, &mut locations)?;
    Ok(Loaded {
        ssd,
        ignored,
        origin,
        locations,
    })
}
