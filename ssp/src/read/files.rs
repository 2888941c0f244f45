//! The files an SSD and its `.ssv`s come from: on disk, or entries of an `.ssp` archive, and
//! the resources their relative `source`s name.
//!
//! Every file is read through `bounded_io`: a regular file only (a device or a FIFO is
//! refused, a FIFO without blocking), an SSD or SSV within [`Bound::SSP_DOCUMENT`], an
//! archive within the limits of the FMU unpacker (entries, bytes per entry and in all,
//! compression ratio, no name twice), its documents read into memory within their bound and
//! its resources streamed to disk.

use std::fs;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use bounded_io::archive::{Archive, Limits};
use bounded_io::{Bound, Opened};

use crate::write::{entry_dir, join_entry};
use crate::SspError;

pub(super) fn utf8(bytes: Vec<u8>, label: &str) -> Result<String, SspError> {
    String::from_utf8(bytes).map_err(|e| SspError::Xml {
        file: label.to_owned(),
        line: 1,
        message: format!("the file is not UTF-8: {e}"),
    })
}

/// What a path given to [`super::open`] is.
pub(super) enum Input {
    Directory,
    Archive(Archive),
    /// An SSD's bytes.
    Document(Vec<u8>),
}

/// Opens `path` once and tells a directory, a zip archive (by its signature) and a document
/// apart, on the opened file.
pub(super) fn open_input(path: &Path) -> Result<Input, SspError> {
    let label = path.display().to_string();
    let io = |source| SspError::Io {
        path: label.clone(),
        source,
    };
    let mut file = match bounded_io::open(path)? {
        Opened::Directory => return Ok(Input::Directory),
        Opened::File(file) => file,
    };
    let mut head = [0u8; 4];
    let n = read_head(&mut file, &mut head).map_err(io)?;
    file.seek(SeekFrom::Start(0)).map_err(io)?;
    if n == 4 && head == *b"PK\x03\x04" {
        return Ok(Input::Archive(Archive::from_file(
            file,
            &label,
            &Limits::default(),
        )?));
    }
    Ok(Input::Document(bounded_io::read_opened(
        file,
        &label,
        Bound::SSP_DOCUMENT,
    )?))
}

/// Up to `head.len()` bytes from the start of `file`.
fn read_head(file: &mut fs::File, head: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < head.len() {
        match file.read(&mut head[n..])? {
            0 => break,
            k => n += k,
        }
    }
    Ok(n)
}

/// Opens an `.ssp` archive within the default limits.
pub(super) fn open_zip(archive: &Path) -> Result<Archive, SspError> {
    Ok(Archive::open(
        archive,
        &archive.display().to_string(),
        &Limits::default(),
    )?)
}

/// An SSD or SSV of an archive, within [`Bound::SSP_DOCUMENT`].
pub(super) fn read_zip_entry(zip: &mut Archive, name: &str) -> Result<Vec<u8>, SspError> {
    let Some(index) = zip.index_for_name(name) else {
        let ssds: Vec<String> = zip
            .names()
            .into_iter()
            .filter(|n| n.ends_with(".ssd"))
            .collect();
        return Err(SspError::NotFound {
            path: zip.file().to_owned(),
            message: format!("the archive has no entry {name} (its SSDs: {ssds:?})"),
        });
    };
    Ok(zip.read(index, Bound::SSP_DOCUMENT)?)
}

/// The archive entry a `source` of the SSD `ssd_entry` names: relative to the SSD, else to
/// the archive's root.
pub(super) fn resolve_in_zip(
    zip: &Archive,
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
        path: format!("{}!/{ssd_entry}", zip.file()),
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
