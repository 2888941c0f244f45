//! Zip archives (`.fmu`, `.ssp`) read within limits, so that a zip bomb or an absurd archive
//! is refused before it fills the memory or the disk.
//!
//! [`Archive::open`] checks what the archive declares before anything is decompressed: the
//! number of entries, every entry's size and their total, the compression ratio of each
//! ([`Limits`]), encryption, and that no name appears twice (the zip reader indexes entries
//! by name and would silently keep only the last of two, so the central directory is walked
//! to find them). Reading an entry ([`Archive::read`], into memory, within a bound of the
//! caller's; [`Archive::copy`], streamed to a writer) counts the bytes actually produced
//! against the same limits, so a header that lies cannot get past them, and the bytes of all
//! entries read from one [`Archive`] count against its total.
//!
//! [`safe_relative_path`] is for a caller that unpacks entries by their names: no `..`
//! component, no absolute path, no NUL.

#![forbid(unsafe_code)]

use std::fs;
use std::io::{self, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::FileError;

/// Bounds on an archive, to refuse zip bombs and absurd files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Number of entries (files and directories).
    pub max_entries: usize,
    /// Uncompressed bytes of one entry.
    pub max_entry_size: u64,
    /// Uncompressed bytes of all entries together.
    pub max_total_size: u64,
    /// Uncompressed over compressed size of one entry, checked for entries of at least
    /// [`Limits::ratio_floor`] uncompressed bytes (tiny files compress arbitrarily well).
    pub max_ratio: u64,
    pub ratio_floor: u64,
}

impl Default for Limits {
    /// 10 000 entries, 512 MiB per entry, 1 GiB in all, ratio 1000:1 above 1 MiB.
    fn default() -> Self {
        Limits {
            max_entries: 10_000,
            max_entry_size: 512 << 20,
            max_total_size: 1 << 30,
            max_ratio: 1000,
            ratio_floor: 1 << 20,
        }
    }
}

/// Why an archive was refused.
#[derive(Debug, thiserror::Error)]
pub enum ArchiveError {
    /// The archive is not a regular file, or cannot be opened.
    #[error(transparent)]
    Open(#[from] FileError),
    #[error("{file}: not a readable zip archive: {source}")]
    Zip {
        file: String,
        #[source]
        source: zip::result::ZipError,
    },
    #[error("{file}: {count} entries, more than the limit of {limit}")]
    TooManyEntries {
        file: String,
        count: usize,
        limit: usize,
    },
    #[error("{file}: entry \"{entry}\" {reason}; refusing to unpack")]
    UnsafePath {
        file: String,
        entry: String,
        reason: &'static str,
    },
    #[error("{file}: entry \"{entry}\" is a symbolic link; refusing to unpack")]
    Symlink { file: String, entry: String },
    #[error("{file}: entry \"{entry}\" is encrypted")]
    Encrypted { file: String, entry: String },
    #[error("{file}: entry \"{entry}\" appears twice")]
    Duplicate { file: String, entry: String },
    /// The zip reader saw a name twice, but the central directory could not be walked again
    /// to say which.
    #[error("{file}: the central directory lists an entry name twice")]
    DuplicateNames { file: String },
    #[error("{file}: entry \"{entry}\" unpacks to more than {limit} bytes (limit per entry)")]
    EntryTooLarge {
        file: String,
        entry: String,
        limit: u64,
    },
    #[error("{file}: unpacking entry \"{entry}\" passes {limit} bytes in all (limit per archive)")]
    TotalTooLarge {
        file: String,
        entry: String,
        limit: u64,
    },
    #[error("{file}: entry \"{entry}\" expands {size} bytes from {compressed} compressed, more than {limit}:1")]
    RatioTooHigh {
        file: String,
        entry: String,
        size: u64,
        compressed: u64,
        limit: u64,
    },
    /// An entry read into memory holds more than the bound of what it is meant to be.
    #[error("{file}: entry \"{entry}\" holds more than {limit} bytes, the limit of {what}")]
    EntryBound {
        file: String,
        entry: String,
        what: &'static str,
        limit: u64,
    },
    #[error("{file}: entry \"{entry}\": {source}")]
    Entry {
        file: String,
        entry: String,
        #[source]
        source: io::Error,
    },
}

/// Checks an entry name and returns the relative path it unpacks to, or why it is unsafe.
pub fn safe_relative_path(name: &str) -> Result<PathBuf, &'static str> {
    if name.contains('\0') {
        return Err("contains a NUL character");
    }
    if name.starts_with('/') || name.starts_with('\\') {
        return Err("is an absolute path");
    }
    let mut path = PathBuf::new();
    for (i, component) in name.split(['/', '\\']).enumerate() {
        match component {
            "" | "." => {}
            ".." => return Err("contains a \"..\" component"),
            c => {
                if i == 0 && c.len() >= 2 && c.as_bytes()[1] == b':' {
                    return Err("is an absolute path (drive letter)");
                }
                path.push(c);
            }
        }
    }
    Ok(path)
}

/// What the central directory says of one entry.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    /// The name as stored (bytes that are not UTF-8 replaced), for messages and paths.
    pub name: String,
    pub is_dir: bool,
    pub is_symlink: bool,
    /// Declared uncompressed bytes.
    pub size: u64,
    /// Declared compressed bytes.
    pub compressed: u64,
}

/// A zip archive whose declared sizes are within its [`Limits`]; reading from it keeps the
/// bytes actually produced within them too.
pub struct Archive {
    zip: zip::ZipArchive<io::BufReader<fs::File>>,
    /// The archive as messages name it.
    file: String,
    limits: Limits,
    entries: Vec<Entry>,
    /// Uncompressed bytes produced by reads so far, against [`Limits::max_total_size`].
    produced: u64,
}

impl Archive {
    /// Opens the regular file at `path` ([`crate::open_file`]: never a device or a FIFO) and
    /// checks it; `file` names it in messages (a path, or where an archive came from).
    pub fn open(path: &Path, file: &str, limits: &Limits) -> Result<Archive, ArchiveError> {
        Archive::from_file(crate::open_file(path)?, file, limits)
    }

    /// Checks an archive already opened (a regular file, see [`crate::open`]).
    pub fn from_file(
        handle: fs::File,
        file: &str,
        limits: &Limits,
    ) -> Result<Archive, ArchiveError> {
        let file = file.to_owned();
        // A second handle on the same file, for walking the central directory again.
        let again = handle.try_clone().ok();
        let zip_error = |source| ArchiveError::Zip {
            file: file.clone(),
            source,
        };
        let mut zip = zip::ZipArchive::new(io::BufReader::new(handle)).map_err(zip_error)?;
        if zip.len() > limits.max_entries {
            return Err(ArchiveError::TooManyEntries {
                file,
                count: zip.len(),
                limit: limits.max_entries,
            });
        }
        // Two entries of one directory are harmless (exporters write them: a Reference FMUs
        // build lists `extra/` twice), two of one file are not: which copy would win?
        if zip.has_duplicate_names() {
            let start = zip.central_directory_start();
            match again.and_then(|f| first_repeated_name(f, start)) {
                Some(Some(entry)) => return Err(ArchiveError::Duplicate { file, entry }),
                Some(None) => {}
                None => return Err(ArchiveError::DuplicateNames { file }),
            }
        }
        let mut entries = Vec::with_capacity(zip.len());
        let mut declared_total: u64 = 0;
        for index in 0..zip.len() {
            let raw = zip.by_index_raw(index).map_err(zip_error)?;
            let entry = Entry {
                name: String::from_utf8_lossy(raw.name_raw()).into_owned(),
                is_dir: raw.is_dir(),
                is_symlink: raw.is_symlink(),
                size: raw.size(),
                compressed: raw.compressed_size(),
            };
            if raw.encrypted() {
                return Err(ArchiveError::Encrypted {
                    file,
                    entry: entry.name,
                });
            }
            if entry.size > limits.max_entry_size {
                return Err(ArchiveError::EntryTooLarge {
                    file,
                    entry: entry.name,
                    limit: limits.max_entry_size,
                });
            }
            declared_total = declared_total.saturating_add(entry.size);
            if declared_total > limits.max_total_size {
                return Err(ArchiveError::TotalTooLarge {
                    file,
                    entry: entry.name,
                    limit: limits.max_total_size,
                });
            }
            check_ratio(&file, &entry.name, entry.size, entry.compressed, limits)?;
            entries.push(entry);
        }
        Ok(Archive {
            zip,
            file,
            limits: *limits,
            entries,
            produced: 0,
        })
    }

    /// The archive as messages name it.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The entries, in the order of the central directory.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The index of the entry of this name (as the zip reader decodes names).
    pub fn index_for_name(&self, name: &str) -> Option<usize> {
        self.zip.index_for_name(name)
    }

    /// The names of the entries, as the zip reader decodes them.
    pub fn names(&self) -> Vec<String> {
        self.zip
            .file_names()
            .filter_map(Result::ok)
            .map(|n| n.into_owned())
            .collect()
    }

    /// The bytes of entry `index`, refused when there are more than `bound.limit` of them
    /// (or than the archive's limits allow).
    pub fn read(&mut self, index: usize, bound: crate::Bound) -> Result<Vec<u8>, ArchiveError> {
        let entry = self.entry(index)?;
        if entry.size > bound.limit {
            return Err(self.beyond_bound(&entry.name, bound));
        }
        let mut bytes = Vec::new();
        let written = self.transfer(index, &mut bytes, Some(bound))?;
        if written > bound.limit {
            return Err(self.beyond_bound(&entry.name, bound));
        }
        Ok(bytes)
    }

    /// Streams entry `index` to `to`; returns the bytes written.
    pub fn copy(&mut self, index: usize, to: &mut impl Write) -> Result<u64, ArchiveError> {
        self.transfer(index, to, None)
    }

    fn entry(&self, index: usize) -> Result<Entry, ArchiveError> {
        self.entries
            .get(index)
            .cloned()
            .ok_or_else(|| ArchiveError::Zip {
                file: self.file.clone(),
                source: zip::result::ZipError::FileNotFound,
            })
    }

    fn beyond_bound(&self, entry: &str, bound: crate::Bound) -> ArchiveError {
        ArchiveError::EntryBound {
            file: self.file.clone(),
            entry: entry.to_owned(),
            what: bound.what,
            limit: bound.limit,
        }
    }

    /// Decompresses entry `index` into `to`, counting the bytes produced against the limits
    /// (and `bound`, when given, so that at most one byte beyond it is read).
    fn transfer(
        &mut self,
        index: usize,
        to: &mut impl Write,
        bound: Option<crate::Bound>,
    ) -> Result<u64, ArchiveError> {
        let entry = self.entry(index)?;
        let entry_error = |source: io::Error| ArchiveError::Entry {
            file: self.file.clone(),
            entry: entry.name.clone(),
            source,
        };
        let budget = self
            .limits
            .max_entry_size
            .min(self.limits.max_total_size.saturating_sub(self.produced));
        let cap = bound.map_or(budget, |b| budget.min(b.limit));
        let mut reader = self
            .zip
            .by_index(index)
            .map_err(|source| ArchiveError::Zip {
                file: self.file.clone(),
                source,
            })?;
        let mut limited = (&mut reader).take(cap.saturating_add(1));
        let written = copy(&mut limited, to).map_err(entry_error)?;
        drop(reader);
        if written > budget {
            return Err(if written > self.limits.max_entry_size {
                ArchiveError::EntryTooLarge {
                    file: self.file.clone(),
                    entry: entry.name,
                    limit: self.limits.max_entry_size,
                }
            } else {
                ArchiveError::TotalTooLarge {
                    file: self.file.clone(),
                    entry: entry.name,
                    limit: self.limits.max_total_size,
                }
            });
        }
        check_ratio(
            &self.file,
            &entry.name,
            written,
            entry.compressed,
            &self.limits,
        )?;
        self.produced += written;
        Ok(written)
    }
}

/// The first entry name the central directory at `start` of `file` lists a second time that
/// is not a directory's (`Some(None)` when only directories repeat). The zip reader has
/// already parsed this directory; `None` if it cannot be read again.
fn first_repeated_name(file: fs::File, start: u64) -> Option<Option<String>> {
    use std::collections::HashSet;
    const SIGNATURE: [u8; 4] = [0x50, 0x4b, 0x01, 0x02];
    let mut reader = io::BufReader::new(file);
    reader.seek(SeekFrom::Start(start)).ok()?;
    let mut seen: HashSet<Vec<u8>> = HashSet::new();
    loop {
        // A central file header: signature, 24 bytes, name, extra and comment lengths, 12
        // bytes, then the name, the extra field and the comment.
        let mut header = [0u8; 46];
        if reader.read_exact(&mut header).is_err() || header[..4] != SIGNATURE {
            // The end of the central directory: every repeat seen was a directory's.
            return (!seen.is_empty()).then_some(None);
        }
        let length = |at: usize| usize::from(u16::from_le_bytes([header[at], header[at + 1]]));
        let mut name = vec![0u8; length(28)];
        reader.read_exact(&mut name).ok()?;
        let skip = length(30) + length(32);
        reader.seek_relative(i64::try_from(skip).ok()?).ok()?;
        let directory = name.ends_with(b"/");
        if !seen.insert(name.clone()) && !directory {
            return Some(Some(String::from_utf8_lossy(&name).into_owned()));
        }
    }
}

fn check_ratio(
    file: &str,
    entry: &str,
    size: u64,
    compressed: u64,
    limits: &Limits,
) -> Result<(), ArchiveError> {
    if size >= limits.ratio_floor && size > compressed.saturating_mul(limits.max_ratio) {
        return Err(ArchiveError::RatioTooHigh {
            file: file.to_string(),
            entry: entry.to_string(),
            size,
            compressed,
            limit: limits.max_ratio,
        });
    }
    Ok(())
}

/// `io::copy` that also works on the zip reader's error surface (corrupt data, CRC).
fn copy(from: &mut impl Read, to: &mut impl Write) -> io::Result<u64> {
    let mut buffer = [0u8; 64 * 1024];
    let mut written = 0u64;
    loop {
        let n = from.read(&mut buffer)?;
        if n == 0 {
            break;
        }
        to.write_all(&buffer[..n])?;
        written += n as u64;
    }
    to.flush()?;
    Ok(written)
}

#[cfg(test)]
mod tests;
