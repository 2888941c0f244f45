//! Unpacking an .fmu (a zip archive) into a private directory, refusing what could escape it
//! or exhaust the disk.
//!
//! Every entry name is checked before anything is written: no `..` component, no absolute
//! path (`/x`, `\x`, `C:`), no NUL, no symlink entry. Sizes are checked twice, against the
//! sizes the archive declares (cheap, before decompressing) and against the bytes actually
//! produced (a lying header cannot get past [`Limits`]), and an entry that decompresses to
//! more than [`Limits::max_ratio`] times its compressed size is refused as a zip bomb.
//!
//! Two entries may not unpack to the same file: neither two entries with exactly the same
//! name (the zip reader indexes entries by name and would silently keep only the last, so
//! the central directory is walked to find them) nor two names for one path (`a/x` and
//! `a/./x`, found when the second file is created).

#![forbid(unsafe_code)]

use std::fs;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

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
    #[error("{file}: {source}")]
    Open {
        file: String,
        #[source]
        source: io::Error,
    },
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

/// Unpacks the archive at `archive` into `dest` (an existing, empty directory).
pub fn unpack(archive: &Path, dest: &Path, limits: &Limits) -> Result<(), ArchiveError> {
    let file = archive.display().to_string();
    let handle = fs::File::open(archive).map_err(|source| ArchiveError::Open {
        file: file.clone(),
        source,
    })?;
    let mut zip =
        zip::ZipArchive::new(io::BufReader::new(handle)).map_err(|source| ArchiveError::Zip {
            file: file.clone(),
            source,
        })?;
    if zip.len() > limits.max_entries {
        return Err(ArchiveError::TooManyEntries {
            file,
            count: zip.len(),
            limit: limits.max_entries,
        });
    }
    if zip.has_duplicate_names() {
        return Err(
            match first_repeated_name(archive, zip.central_directory_start()) {
                Some(entry) => ArchiveError::Duplicate { file, entry },
                None => ArchiveError::DuplicateNames { file },
            },
        );
    }

    // First pass: names, kinds and declared sizes, before anything is written.
    let mut plan = Vec::with_capacity(zip.len());
    let mut declared_total: u64 = 0;
    for index in 0..zip.len() {
        let entry = zip
            .by_index_raw(index)
            .map_err(|source| ArchiveError::Zip {
                file: file.clone(),
                source,
            })?;
        let name = String::from_utf8_lossy(entry.name_raw()).into_owned();
        let relative = safe_relative_path(&name).map_err(|reason| ArchiveError::UnsafePath {
            file: file.clone(),
            entry: name.clone(),
            reason,
        })?;
        if entry.is_symlink() {
            return Err(ArchiveError::Symlink { file, entry: name });
        }
        if entry.encrypted() {
            return Err(ArchiveError::Encrypted { file, entry: name });
        }
        let size = entry.size();
        let compressed = entry.compressed_size();
        if size > limits.max_entry_size {
            return Err(ArchiveError::EntryTooLarge {
                file,
                entry: name,
                limit: limits.max_entry_size,
            });
        }
        declared_total = declared_total.saturating_add(size);
        if declared_total > limits.max_total_size {
            return Err(ArchiveError::TotalTooLarge {
                file,
                entry: name,
                limit: limits.max_total_size,
            });
        }
        check_ratio(&file, &name, size, compressed, limits)?;
        plan.push((name, relative, entry.is_dir(), compressed));
    }

    // Second pass: write, counting the bytes actually produced.
    let mut total: u64 = 0;
    for (index, (name, relative, is_dir, compressed)) in plan.into_iter().enumerate() {
        let target = dest.join(&relative);
        let entry_err = |source: io::Error| ArchiveError::Entry {
            file: file.clone(),
            entry: name.clone(),
            source,
        };
        if is_dir || relative.as_os_str().is_empty() {
            fs::create_dir_all(&target).map_err(entry_err)?;
            continue;
        }
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent).map_err(entry_err)?;
        }
        let mut out = match fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&target)
        {
            Ok(out) => out,
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                return Err(ArchiveError::Duplicate { file, entry: name });
            }
            Err(e) => return Err(entry_err(e)),
        };
        let mut entry = zip.by_index(index).map_err(|source| ArchiveError::Zip {
            file: file.clone(),
            source,
        })?;
        let budget = limits
            .max_entry_size
            .min(limits.max_total_size.saturating_sub(total));
        let mut limited = (&mut entry).take(budget.saturating_add(1));
        let written = copy(&mut limited, &mut out).map_err(entry_err)?;
        if written > budget {
            return Err(if written > limits.max_entry_size {
                ArchiveError::EntryTooLarge {
                    file,
                    entry: name,
                    limit: limits.max_entry_size,
                }
            } else {
                ArchiveError::TotalTooLarge {
                    file,
                    entry: name,
                    limit: limits.max_total_size,
                }
            });
        }
        check_ratio(&file, &name, written, compressed, limits)?;
        total += written;
    }
    Ok(())
}

/// The first entry name the central directory at `start` lists a second time. The zip
/// reader has already parsed this directory; `None` if it cannot be read again.
fn first_repeated_name(archive: &Path, start: u64) -> Option<String> {
    use std::collections::HashSet;
    use std::io::{Seek, SeekFrom};
    const SIGNATURE: [u8; 4] = [0x50, 0x4b, 0x01, 0x02];
    let mut reader = io::BufReader::new(fs::File::open(archive).ok()?);
    reader.seek(SeekFrom::Start(start)).ok()?;
    let mut seen: HashSet<Vec<u8>> = HashSet::new();
    loop {
        // A central file header: signature, 24 bytes, name, extra and comment lengths, 12
        // bytes, then the name, the extra field and the comment.
        let mut header = [0u8; 46];
        reader.read_exact(&mut header).ok()?;
        if header[..4] != SIGNATURE {
            return None;
        }
        let length = |at: usize| usize::from(u16::from_le_bytes([header[at], header[at + 1]]));
        let mut name = vec![0u8; length(28)];
        reader.read_exact(&mut name).ok()?;
        let skip = length(30) + length(32);
        reader.seek_relative(i64::try_from(skip).ok()?).ok()?;
        if !seen.insert(name.clone()) {
            return Some(String::from_utf8_lossy(&name).into_owned());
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
fn copy(from: &mut impl Read, to: &mut fs::File) -> io::Result<u64> {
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
mod tests {
    use super::*;
    use zip::write::SimpleFileOptions;

    fn make(entries: &[(&str, &[u8])]) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.fmu");
        let mut w = zip::ZipWriter::new(fs::File::create(&path).unwrap());
        for (name, data) in entries {
            w.start_file(*name, SimpleFileOptions::default()).unwrap();
            w.write_all(data).unwrap();
        }
        w.finish().unwrap();
        (dir, path)
    }

    fn unpack_to_temp(path: &Path, limits: &Limits) -> Result<tempfile::TempDir, ArchiveError> {
        let dest = tempfile::tempdir().unwrap();
        unpack(path, dest.path(), limits).map(|_| dest)
    }

    #[test]
    fn entry_names_are_checked() {
        assert_eq!(
            safe_relative_path("binaries/linux64/m.so").unwrap(),
            PathBuf::from("binaries/linux64/m.so")
        );
        assert_eq!(safe_relative_path("./a//b").unwrap(), PathBuf::from("a/b"));
        assert!(safe_relative_path("../evil").is_err());
        assert!(safe_relative_path("a/../../evil").is_err());
        assert!(safe_relative_path("a\\..\\evil").is_err());
        assert!(safe_relative_path("/etc/passwd").is_err());
        assert!(safe_relative_path("\\x").is_err());
        assert!(safe_relative_path("C:/x").is_err());
        assert!(safe_relative_path("a\0b").is_err());
    }

    #[test]
    fn a_good_archive_unpacks() {
        let (_d, path) = make(&[
            ("modelDescription.xml", b"<x/>"),
            ("binaries/linux64/m.so", b"ELF"),
        ]);
        let out = unpack_to_temp(&path, &Limits::default()).unwrap();
        assert_eq!(
            fs::read(out.path().join("binaries/linux64/m.so")).unwrap(),
            b"ELF"
        );
    }

    #[test]
    fn parent_dir_entry_is_refused_by_name_and_nothing_escapes() {
        let (d, path) = make(&[("ok.txt", b"1"), ("../escaped.txt", b"2")]);
        let dest = d.path().join("dest");
        fs::create_dir(&dest).unwrap();
        let err = unpack(&path, &dest, &Limits::default()).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("\"../escaped.txt\"") && text.contains(".."),
            "{text}"
        );
        assert!(!d.path().join("escaped.txt").exists());
        assert!(
            !dest.join("ok.txt").exists(),
            "nothing is written before all names are checked"
        );
    }

    #[test]
    fn symlink_entry_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("l.fmu");
        let mut w = zip::ZipWriter::new(fs::File::create(&path).unwrap());
        w.add_symlink(
            "resources/link",
            "/etc/passwd",
            SimpleFileOptions::default(),
        )
        .unwrap();
        w.finish().unwrap();
        let err = unpack_to_temp(&path, &Limits::default()).unwrap_err();
        assert!(matches!(&err, ArchiveError::Symlink { entry, .. } if entry == "resources/link"));
    }

    #[test]
    fn size_limits_name_the_entry() {
        let big = vec![0u8; 4096];
        let (_d, path) = make(&[("small", b"x"), ("resources/big.bin", &big)]);
        let limits = Limits {
            max_entry_size: 1000,
            ..Limits::default()
        };
        let err = unpack_to_temp(&path, &limits).unwrap_err();
        assert!(
            matches!(&err, ArchiveError::EntryTooLarge { entry, .. } if entry == "resources/big.bin"),
            "{err}"
        );
        let limits = Limits {
            max_total_size: 3000,
            ..Limits::default()
        };
        let (_d2, path2) = make(&[("a", &big[..2000]), ("b", &big[..2000])]);
        let err = unpack_to_temp(&path2, &limits).unwrap_err();
        assert!(
            matches!(&err, ArchiveError::TotalTooLarge { entry, .. } if entry == "b"),
            "{err}"
        );
        let limits = Limits {
            max_entries: 1,
            ..Limits::default()
        };
        assert!(matches!(
            unpack_to_temp(&path2, &limits),
            Err(ArchiveError::TooManyEntries { count: 2, .. })
        ));
    }

    #[test]
    fn a_zip_bomb_is_refused_by_ratio() {
        let zeros = vec![0u8; 2 << 20];
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bomb.fmu");
        let mut w = zip::ZipWriter::new(fs::File::create(&path).unwrap());
        let deflated =
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        w.start_file("resources/zeros", deflated).unwrap();
        w.write_all(&zeros).unwrap();
        w.finish().unwrap();
        let err = unpack_to_temp(&path, &Limits::default()).unwrap_err();
        assert!(
            matches!(&err, ArchiveError::RatioTooHigh { entry, .. } if entry == "resources/zeros"),
            "{err}"
        );
        // The same data within a looser ratio unpacks.
        let loose = Limits {
            max_ratio: 1_000_000,
            ..Limits::default()
        };
        assert!(unpack_to_temp(&path, &loose).is_ok());
    }

    #[test]
    fn duplicate_entries_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("dup.fmu");
        let mut w = zip::ZipWriter::new(fs::File::create(&path).unwrap());
        w.start_file("a/x", SimpleFileOptions::default()).unwrap();
        w.write_all(b"1").unwrap();
        // The same file reached through "./": a different name, the same path on disk.
        w.start_file("a/./x", SimpleFileOptions::default()).unwrap();
        w.write_all(b"2").unwrap();
        w.finish().unwrap();
        let err = unpack_to_temp(&path, &Limits::default()).unwrap_err();
        assert!(
            matches!(&err, ArchiveError::Duplicate { entry, .. } if entry == "a/./x"),
            "{err}"
        );
    }

    #[test]
    fn entries_with_exactly_the_same_name_are_refused() {
        // The zip writer refuses a name twice, so the second name is patched into the first
        // in the local headers and the central directory (names of the same length).
        let (d, path) = make(&[
            ("modelDescription.xml", b"<x/>"),
            ("resources/one", b"first"),
            ("resources/two", b"second"),
        ]);
        let bytes = fs::read(&path).unwrap();
        let mut patched = Vec::with_capacity(bytes.len());
        let mut rest = &bytes[..];
        while let Some(at) = rest.windows(13).position(|w| w == b"resources/two") {
            patched.extend_from_slice(&rest[..at]);
            patched.extend_from_slice(b"resources/one");
            rest = &rest[at + 13..];
        }
        patched.extend_from_slice(rest);
        assert_ne!(patched, bytes);
        fs::write(&path, &patched).unwrap();

        let dest = d.path().join("dest");
        fs::create_dir(&dest).unwrap();
        let err = unpack(&path, &dest, &Limits::default()).unwrap_err();
        assert!(
            matches!(&err, ArchiveError::Duplicate { entry, .. } if entry == "resources/one"),
            "{err}"
        );
        assert!(err.to_string().contains("appears twice"), "{err}");
        assert!(
            fs::read_dir(&dest).unwrap().next().is_none(),
            "nothing is written"
        );
    }

    #[test]
    fn not_a_zip_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.fmu");
        fs::write(&path, b"not a zip").unwrap();
        assert!(matches!(
            unpack_to_temp(&path, &Limits::default()),
            Err(ArchiveError::Zip { .. })
        ));
    }
}
