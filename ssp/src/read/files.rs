//! The files an SSD and its `.ssv`s come from: on disk, or entries of an `.ssp` archive, and
//! the resources their relative `source`s name.

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};

use crate::write::{entry_dir, join_entry};
use crate::SspError;

pub(super) fn utf8(bytes: Vec<u8>, label: &str) -> Result<String, SspError> {
    String::from_utf8(bytes).map_err(|e| SspError::Xml {
        file: label.to_owned(),
        line: 1,
        message: format!("the file is not UTF-8: {e}"),
    })
}

pub(super) fn is_zip(path: &Path) -> Result<bool, SspError> {
    let mut head = [0u8; 4];
    let mut file = fs::File::open(path).map_err(|source| SspError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let n = file.read(&mut head).map_err(|source| SspError::Io {
        path: path.display().to_string(),
        source,
    })?;
    Ok(n == 4 && head == *b"PK\x03\x04")
}

pub(super) fn open_zip(archive: &Path) -> Result<zip::ZipArchive<fs::File>, SspError> {
    let label = archive.display().to_string();
    let file = fs::File::open(archive).map_err(|source| SspError::Io {
        path: label.clone(),
        source,
    })?;
    zip::ZipArchive::new(file).map_err(|source| SspError::Zip {
        path: label,
        source,
    })
}

pub(super) fn read_zip_entry(
    zip: &mut zip::ZipArchive<fs::File>,
    archive: &Path,
    name: &str,
) -> Result<Vec<u8>, SspError> {
    let label = format!("{}!/{name}", archive.display());
    if zip.index_for_name(name).is_none() {
        {
            let ssds: Vec<String> = zip
                .file_names()
                .filter_map(Result::ok)
                .filter(|n| n.ends_with(".ssd"))
                .map(|n| n.into_owned())
                .collect();
            return Err(SspError::NotFound {
                path: archive.display().to_string(),
                message: format!("the archive has no entry {name} (its SSDs: {ssds:?})"),
            });
        }
    }
    let mut entry = zip.by_name(name).map_err(|source| SspError::Zip {
        path: label.clone(),
        source,
    })?;
    let mut bytes = Vec::new();
    entry
        .read_to_end(&mut bytes)
        .map_err(|source| SspError::Io {
            path: label,
            source,
        })?;
    Ok(bytes)
}

/// The archive entry a `source` of the SSD `ssd_entry` names: relative to the SSD, else to
/// the archive's root.
pub(super) fn resolve_in_zip(
    zip: &zip::ZipArchive<fs::File>,
    archive: &Path,
    ssd_entry: &str,
    source: &str,
) -> Result<String, SspError> {
    let candidates = [
        join_entry(entry_dir(ssd_entry), source),
        join_entry("", source),
    ];
    for name in candidates.into_iter().flatten() {
        if zip.index_for_name(&name).is_some() {
            return Ok(name);
        }
    }
    Err(SspError::NotFound {
        path: format!("{}!/{ssd_entry}", archive.display()),
        message: format!(
            "source {source:?} is in the archive neither beside the SSD nor at its root"
        ),
    })
}

/// The file a `source` of the SSD at `ssd` names, relative to the SSD's directory.
pub(super) fn resolve_on_disk(ssd: &Path, source: &str) -> Result<PathBuf, SspError> {
    let source = source.strip_prefix("./").unwrap_or(source);
    let path = ssd.parent().unwrap_or(Path::new(".")).join(source);
    if path.exists() {
        Ok(path)
    } else {
        Err(SspError::NotFound {
            path: ssd.display().to_string(),
            message: format!("source {source:?} ({}) does not exist", path.display()),
        })
    }
}
