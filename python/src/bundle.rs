//! A system as bytes, and its FMUs loaded once per process.
//!
//! A [`Bundle`] is a system file's text and the bytes of every file it names: the FMUs and
//! the CSV tables of its stimuli, each under the path as the file writes it. It is what a
//! `System` pickles to, so a system travels to a worker that shares no file with the caller.
//!
//! Each process keeps one [`State`]: the FMUs it has loaded and the tables it has written, by
//! the SHA-256 of their bytes. [`materialize`] writes an FMU it has not seen to a private
//! directory, loads it through the harness's [`FmuCache`] (which unpacks it and dlopens its
//! binary) and deletes the written copy; every later system with the same bytes reuses it.
//! `unpack_counts()` tells how many times each FMU was loaded in this process, so that a test
//! can check that a sweep loaded each FMU once per worker.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};

use cosim::runtime::FmuCache;
use cosim::scenario::{Scenario, SystemFile};
use cosim::signal::Signal;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::{FmuLoadError, UsageError};

/// What a file of a bundle is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    Fmu,
    Table,
}

/// One file a system file names.
#[derive(Debug, Clone)]
pub struct BundleFile {
    /// The path as the system file writes it.
    pub key: String,
    pub role: Role,
    pub data: Vec<u8>,
    pub sha: [u8; 32],
}

/// A system file and the files it names, as bytes.
#[derive(Debug)]
pub struct Bundle {
    /// The file's name, for messages.
    pub name: String,
    /// The system file's text.
    pub text: String,
    /// The SSP parameter set asked for (none for a TOML file).
    pub parameter_set: Option<String>,
    pub files: Vec<BundleFile>,
    /// The encoded bundle ([`Bundle::encode`]) and its SHA-256.
    pub encoded: Vec<u8>,
    pub sha: [u8; 32],
}

const MAGIC: &[u8; 8] = b"FSICSYS1";

#[derive(Serialize, Deserialize)]
struct Header {
    name: String,
    text: String,
    parameter_set: Option<String>,
    files: Vec<FileHeader>,
}

#[derive(Serialize, Deserialize)]
struct FileHeader {
    key: String,
    role: Role,
    len: usize,
    sha256: String,
}

pub fn hex(sha: &[u8; 32]) -> String {
    sha.iter().map(|b| format!("{b:02x}")).collect()
}

fn sha256(data: &[u8]) -> [u8; 32] {
    Sha256::digest(data).into()
}

fn usage(message: impl Into<String>) -> PyErr {
    UsageError::new_err(message.into())
}

impl Bundle {
    fn new(
        name: String,
        text: String,
        parameter_set: Option<String>,
        files: Vec<BundleFile>,
    ) -> Bundle {
        let header = Header {
            name: name.clone(),
            text: text.clone(),
            parameter_set: parameter_set.clone(),
            files: files
                .iter()
                .map(|f| FileHeader {
                    key: f.key.clone(),
                    role: f.role,
                    len: f.data.len(),
                    sha256: hex(&f.sha),
                })
                .collect(),
        };
        let header = serde_json::to_vec(&header).expect("a header is always serialisable");
        let mut encoded = Vec::with_capacity(
            16 + header.len() + files.iter().map(|f| f.data.len()).sum::<usize>(),
        );
        encoded.extend_from_slice(MAGIC);
        encoded.extend_from_slice(&(header.len() as u64).to_le_bytes());
        encoded.extend_from_slice(&header);
        for f in &files {
            encoded.extend_from_slice(&f.data);
        }
        let sha = sha256(&encoded);
        Bundle {
            name,
            text,
            parameter_set,
            files,
            encoded,
            sha,
        }
    }

    /// Reads a system file and every file it names. A TOML file is kept as it is. An SSP (an
    /// `.ssp` archive, an `.ssd`, or a directory holding a `SystemStructure.ssd`) is resolved
    /// by the harness's SSP front-end, with `parameter_set` applied, and kept as the resolved
    /// system written back as TOML (which runs identically) with the FMUs it uses.
    pub fn read(path: &Path, parameter_set: Option<String>) -> PyResult<Bundle> {
        if cosim::ssp_front::is_ssp_input(path) {
            return Self::read_ssp(path, parameter_set);
        }
        if let Some(set) = &parameter_set {
            return Err(usage(format!(
                "{}: parameter_set = \"{set}\" selects a parameter set of an SSP file; a TOML \
                 system file has none (set values with run(set=...))",
                path.display()
            )));
        }
        let name = path.display().to_string();
        let text = bounded_io::read_text(path, bounded_io::Bound::SYSTEM_FILE)
            .map_err(|e| usage(e.to_string()))?;
        let dir = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        Self::from_text(name, text, &dir, None)
    }

    /// An SSP resolved into a system, written back as TOML, with the bytes of its FMUs (read
    /// while the archive's unpacked FMUs still exist).
    fn read_ssp(path: &Path, parameter_set: Option<String>) -> PyResult<Bundle> {
        let name = path.display().to_string();
        let cache = FmuCache::new();
        let options = cosim::ssp_front::SspOptions {
            parameter_set: parameter_set.clone(),
            ..Default::default()
        };
        let input = cosim::ssp_front::load(path, &options, &cache).map_err(|e| match e {
            cosim::ssp_front::SspInputError::Load(e) => FmuLoadError::new_err(e.to_string()),
            other => usage(other.to_string()),
        })?;
        let text =
            cosim::scenario::write(&input.system).map_err(|e| usage(format!("{name}: {e}")))?;
        // The set is applied in the written system; it is kept only to be reported.
        let bundle = Self::from_text(name, text, Path::new("/"), parameter_set)?;
        drop(input);
        Ok(bundle)
    }

    /// A TOML system file's text, with every file it names read relative to `dir`.
    fn from_text(
        name: String,
        text: String,
        dir: &Path,
        parameter_set: Option<String>,
    ) -> PyResult<Bundle> {
        let dir = dir.to_path_buf();
        let scenario = Scenario::parse(&text, &name, &dir).map_err(|e| usage(e.to_string()))?;
        let content = scenario.content();
        let mut files: Vec<BundleFile> = Vec::new();
        let mut add = |key: &Path, role: Role| -> PyResult<()> {
            let key_text = key.to_string_lossy().into_owned();
            if files.iter().any(|f| f.key == key_text) {
                return Ok(());
            }
            let full = if key.is_absolute() {
                key.to_path_buf()
            } else {
                dir.join(key)
            };
            let bound = match role {
                Role::Fmu => bounded_io::Bound::ARCHIVE,
                Role::Table => bounded_io::Bound::TABLE,
            };
            let data = bounded_io::read(&full, bound).map_err(|e| {
                let message = format!("{name}: cannot read {e}");
                match role {
                    Role::Fmu => FmuLoadError::new_err(message),
                    Role::Table => usage(message),
                }
            })?;
            let sha = sha256(&data);
            files.push(BundleFile {
                key: key_text,
                role,
                data,
                sha,
            });
            Ok(())
        };
        for f in &content.fmu {
            add(&f.path, Role::Fmu)?;
        }
        for s in &content.stimulus {
            if let Signal::Table(source) = &s.signal {
                add(&source.file, Role::Table)?;
            }
        }
        Ok(Bundle::new(name, text, parameter_set, files))
    }

    /// Decodes [`Bundle::encode`]d bytes, checking every file's SHA-256.
    pub fn decode(data: &[u8]) -> PyResult<Bundle> {
        let bad = |what: &str| usage(format!("not a fsic_cosim system: {what}"));
        if data.len() < 16 || &data[..8] != MAGIC {
            return Err(bad("wrong magic"));
        }
        let len = u64::from_le_bytes(data[8..16].try_into().expect("8 bytes")) as usize;
        let end = 16usize
            .checked_add(len)
            .filter(|&e| e <= data.len())
            .ok_or_else(|| bad("truncated header"))?;
        let header: Header =
            serde_json::from_slice(&data[16..end]).map_err(|e| bad(&e.to_string()))?;
        let mut at = end;
        let mut files = Vec::with_capacity(header.files.len());
        for f in header.files {
            let stop = at
                .checked_add(f.len)
                .filter(|&e| e <= data.len())
                .ok_or_else(|| bad("truncated file"))?;
            let bytes = data[at..stop].to_vec();
            at = stop;
            let sha = sha256(&bytes);
            if hex(&sha) != f.sha256 {
                return Err(bad(&format!("{}: SHA-256 mismatch", f.key)));
            }
            files.push(BundleFile {
                key: f.key,
                role: f.role,
                data: bytes,
                sha,
            });
        }
        if at != data.len() {
            return Err(bad("trailing bytes"));
        }
        Ok(Bundle::new(
            header.name,
            header.text,
            header.parameter_set,
            files,
        ))
    }

    /// The parsed system file, paths as written.
    pub fn parse(&self) -> PyResult<SystemFile> {
        let scenario = Scenario::parse(&self.text, &self.name, Path::new("."))
            .map_err(|e| usage(e.to_string()))?;
        Ok(scenario.content().clone())
    }
}

/// The FMUs loaded and the tables written in this process.
struct State {
    dir: tempfile::TempDir,
    cache: Arc<FmuCache>,
    /// Canonical path of each loaded FMU by SHA-256 (its written copy is deleted once loaded).
    fmus: HashMap<[u8; 32], PathBuf>,
    tables: HashMap<[u8; 32], PathBuf>,
    /// Loads of each FMU.
    counts: HashMap<[u8; 32], usize>,
}

static STATE: Mutex<Option<State>> = Mutex::new(None);

fn state() -> PyResult<MutexGuard<'static, Option<State>>> {
    let mut guard = STATE.lock().unwrap_or_else(|p| p.into_inner());
    if guard.is_none() {
        let dir = tempfile::Builder::new()
            .prefix("fsic_cosim-")
            .tempdir()
            .map_err(|e| {
                FmuLoadError::new_err(format!("cannot create a temporary directory: {e}"))
            })?;
        *guard = Some(State {
            dir,
            cache: Arc::new(FmuCache::new()),
            fmus: HashMap::new(),
            tables: HashMap::new(),
            counts: HashMap::new(),
        });
    }
    Ok(guard)
}

/// A file name for a written copy: the SHA-256 and the original file name.
fn file_name(key: &str) -> String {
    Path::new(key)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "file".into())
}

/// The system file of `bundle` with every path replaced by this process's copy, its FMUs
/// loaded into the cache that is returned with it.
pub fn materialize(bundle: &Bundle, content: &SystemFile) -> PyResult<(SystemFile, Arc<FmuCache>)> {
    let mut guard = state()?;
    let st = guard.as_mut().expect("state() fills it");
    let mut paths: HashMap<&str, PathBuf> = HashMap::new();
    for f in &bundle.files {
        let known = match f.role {
            Role::Fmu => st.fmus.get(&f.sha),
            Role::Table => st.tables.get(&f.sha),
        };
        if let Some(p) = known {
            paths.insert(f.key.as_str(), p.clone());
            continue;
        }
        let sub = st.dir.path().join(hex(&f.sha));
        std::fs::create_dir_all(&sub)
            .map_err(|e| FmuLoadError::new_err(format!("{}: {e}", sub.display())))?;
        let written = sub.join(file_name(&f.key));
        std::fs::write(&written, &f.data)
            .map_err(|e| FmuLoadError::new_err(format!("{}: {e}", written.display())))?;
        let written = std::fs::canonicalize(&written)
            .map_err(|e| FmuLoadError::new_err(format!("{}: {e}", written.display())))?;
        match f.role {
            Role::Fmu => {
                let before = st.cache.loads();
                let loaded = st.cache.get(&written);
                // The loader has unpacked the archive into a directory of its own.
                let _ = std::fs::remove_file(&written);
                loaded.map_err(|e| FmuLoadError::new_err(format!("{}: {e}", f.key)))?;
                if st.cache.loads() > before {
                    *st.counts.entry(f.sha).or_insert(0) += 1;
                }
                st.fmus.insert(f.sha, written.clone());
            }
            Role::Table => {
                st.tables.insert(f.sha, written.clone());
            }
        }
        paths.insert(f.key.as_str(), written);
    }
    let mut content = content.clone();
    let lookup = |p: &Path, paths: &HashMap<&str, PathBuf>| -> PyResult<PathBuf> {
        let key = p.to_string_lossy();
        paths.get(key.as_ref()).cloned().ok_or_else(|| {
            usage(format!(
                "{}: {} is not part of the system's files",
                bundle.name, key
            ))
        })
    };
    for f in &mut content.fmu {
        f.path = lookup(&f.path, &paths)?;
    }
    for s in &mut content.stimulus {
        if let Signal::Table(source) = &mut s.signal {
            if let Ok(p) = lookup(&source.file, &paths) {
                source.file = p;
            } else {
                // A table given at run time: read where the run happens.
                source.file = std::path::absolute(&source.file).unwrap_or(source.file.clone());
            }
        }
    }
    Ok((content, st.cache.clone()))
}

/// How many times each FMU was unpacked and loaded in this process, by SHA-256 (hex).
#[pyfunction]
fn unpack_counts(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let guard = STATE.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(st) = guard.as_ref() {
        for (sha, n) in &st.counts {
            d.set_item(hex(sha), *n)?;
        }
    }
    Ok(d)
}

/// Unloads every FMU of this process and removes its written files (run at exit). Systems
/// stay usable: their FMUs are loaded again on their next run.
#[pyfunction]
fn _cleanup(py: Python<'_>) {
    let taken = STATE.lock().unwrap_or_else(|p| p.into_inner()).take();
    py.detach(move || drop(taken));
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(unpack_counts, m)?)?;
    m.add_function(wrap_pyfunction!(_cleanup, m)?)?;
    Ok(())
}
