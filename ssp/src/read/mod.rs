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
use std::path::{Path, PathBuf};

use bounded_io::archive::Archive;
use bounded_io::Bound;

use crate::{Location, SspError, SystemStructureDescription, DEFAULT_SSD};
use doc::SsvLoader;
use files::{open_input, open_zip, read_zip_entry, resolve_in_zip, resolve_on_disk, utf8, Input};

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

/// An SSD as read: the system, what was left aside, where it came from, where each part of
/// the system is in its files, and the files on disk it was read from.
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    pub ssd: SystemStructureDescription,
    pub ignored: Vec<Ignored>,
    pub origin: Origin,
    pub locations: Locations,
    /// Every file on disk the reader read: the SSD and its `.ssv`s, or the archive. A caller
    /// that writes results must not overwrite any of them.
    pub files: Vec<PathBuf>,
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
    /// The files the components' `source`s name, for unpacking the FMUs of an archive.
    pub fn resources(&self) -> Result<Resources<'_>, SspError> {
        let archive = match &self.origin {
            Origin::File(_) => None,
            Origin::Archive { archive, .. } => Some(open_zip(archive)?),
        };
        Ok(Resources {
            loaded: self,
            archive,
        })
    }
}

/// Where the resources of a loaded SSD are: beside it on disk, or entries of its archive,
/// which [`Resources::unpack`] streams to files within the archive's limits (the bytes of
/// every entry unpacked through one `Resources` count against the archive's total).
pub struct Resources<'a> {
    loaded: &'a Loaded,
    archive: Option<Archive>,
}

/// A resource a `source` names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Resource {
    /// A file on disk.
    File(PathBuf),
    /// An entry of the archive: its name, and how messages name it (`archive.ssp!/entry`).
    Entry { name: String, label: String },
}

impl Resources<'_> {
    /// The resource `source` names: relative to the SSD, else (in an archive) to the
    /// archive's root.
    pub fn find(&self, source: &str) -> Result<Resource, SspError> {
        match (&self.loaded.origin, &self.archive) {
            (Origin::Archive { entry, .. }, Some(zip)) => {
                let name = resolve_in_zip(zip, entry, source)?;
                let label = format!("{}!/{name}", zip.file());
                Ok(Resource::Entry { name, label })
            }
            (Origin::File(ssd), _) | (Origin::Archive { archive: ssd, .. }, None) => {
                resolve_on_disk(ssd, source).map(Resource::File)
            }
        }
    }

    /// Writes the archive entry `name` to `out`, streamed; returns the bytes written.
    pub fn unpack(&mut self, name: &str, out: &mut impl std::io::Write) -> Result<u64, SspError> {
        let zip = self.archive.as_mut().ok_or_else(|| SspError::NotFound {
            path: self.loaded.origin.label(),
            message: format!("{name}: the SSD is not in an archive"),
        })?;
        let index = zip.index_for_name(name).ok_or_else(|| SspError::NotFound {
            path: zip.file().to_owned(),
            message: format!("the archive has no entry {name}"),
        })?;
        Ok(zip.copy(index, out)?)
    }
}

/// Reads an SSP: an `.ssp` archive (its `SystemStructure.ssd`), a directory holding a
/// `SystemStructure.ssd`, or an `.ssd` file. The path is opened once: a directory or a
/// regular file, never a device or a FIFO.
pub fn open(path: &Path) -> Result<Loaded, SspError> {
    match open_input(path)? {
        Input::Directory => {
            let ssd = path.join(DEFAULT_SSD);
            if !ssd.exists() {
                return Err(SspError::NotFound {
                    path: path.display().to_string(),
                    message: format!("the directory holds no {DEFAULT_SSD}"),
                });
            }
            let bytes = bounded_io::read(&ssd, Bound::SSP_DOCUMENT)?;
            from_file(&ssd, bytes)
        }
        Input::Archive(zip) => from_archive(path, zip, DEFAULT_SSD),
        Input::Document(bytes) => from_file(path, bytes),
    }
}

/// Reads the SSD `entry` (e.g. `SystemStructure.ssd`, `variant.ssd`) of an `.ssp` archive.
pub fn open_in_archive(archive: &Path, entry: &str) -> Result<Loaded, SspError> {
    from_archive(archive, open_zip(archive)?, entry)
}

fn from_archive(archive: &Path, mut zip: Archive, entry: &str) -> Result<Loaded, SspError> {
    let entry = entry.trim_start_matches("./").to_owned();
    let bytes = read_zip_entry(&mut zip, &entry)?;
    let origin = Origin::Archive {
        archive: archive.to_path_buf(),
        entry: entry.clone(),
    };
    let label = origin.label();
    let xml = utf8(bytes, &label)?;
    let mut load_ssv = |source: &str| -> Result<(String, String), SspError> {
        let name = resolve_in_zip(&zip, &entry, source)?;
        let bytes = read_zip_entry(&mut zip, &name)?;
        let label = format!("{}!/{name}", archive.display());
        Ok((label.clone(), utf8(bytes, &label)?))
    };
    load(&xml, origin, vec![archive.to_path_buf()], &mut load_ssv)
}

/// An SSD read from the file at `path`, whose bytes are `bytes`.
fn from_file(path: &Path, bytes: Vec<u8>) -> Result<Loaded, SspError> {
    let label = path.display().to_string();
    let xml = utf8(bytes, &label)?;
    let mut files = vec![path.to_path_buf()];
    let mut load_ssv = |source: &str| -> Result<(String, String), SspError> {
        let file = resolve_on_disk(path, source)?;
        let label = file.display().to_string();
        let bytes = bounded_io::read(&file, Bound::SSP_DOCUMENT)?;
        files.push(file);
        Ok((label.clone(), utf8(bytes, &label)?))
    };
    let mut loaded = load(
        &xml,
        Origin::File(path.to_path_buf()),
        Vec::new(),
        &mut load_ssv,
    )?;
    loaded.files = files;
    Ok(loaded)
}

/// Reads the SSD text of `origin`; `load_ssv` reads the `.ssv` files of `source` bindings.
fn load(
    xml: &str,
    origin: Origin,
    files: Vec<PathBuf>,
    load_ssv: &mut SsvLoader<'_>,
) -> Result<Loaded, SspError> {
    let mut ignored = Vec::new();
    let mut locations = Locations::default();
    let ssd = system::read_ssd(xml, &origin.label(), load_ssv, &mut ignored, &mut locations)?;
    Ok(Loaded {
        ssd,
        ignored,
        origin,
        locations,
        files,
    })
}
