//! Unpacking an .fmu (a zip archive) into a private directory, refusing what could escape it
//! or exhaust the disk.
//!
//! The archive is read through `bounded_io`'s checked [`Archive`]: the limits of
//! [`Limits`] (entries, bytes per entry and in all, compression ratio) on the declared sizes
//! before anything is written and on the bytes actually produced while writing, and no name
//! twice (but a directory's: two entries of one directory are harmless). Every entry name is then checked before anything is written: no `..` component, no
//! absolute path (`/x`, `\x`, `C:`), no NUL, no symlink entry. Two entries may not unpack to
//! the same file: two names for one path (`a/x` and `a/./x`) are found when the second file
//! is created.

#![forbid(unsafe_code)]

use std::fs;
use std::io;
use std::path::Path;

pub use bounded_io::archive::{safe_relative_path, Archive, ArchiveError, Limits};

/// Unpacks the archive at `archive` (named `file` in messages) into `dest` (an existing,
/// empty directory).
pub fn unpack(
    archive: &Path,
    file: &str,
    dest: &Path,
    limits: &Limits,
) -> Result<(), ArchiveError> {
    let mut zip = Archive::open(archive, file, limits)?;
    let file = file.to_owned();

    // First pass: every name and kind, before anything is written.
    let mut plan = Vec::with_capacity(zip.entries().len());
    for entry in zip.entries() {
        let relative =
            safe_relative_path(&entry.name).map_err(|reason| ArchiveError::UnsafePath {
                file: file.clone(),
                entry: entry.name.clone(),
                reason,
            })?;
        if entry.is_symlink {
            return Err(ArchiveError::Symlink {
                file,
                entry: entry.name.clone(),
            });
        }
        plan.push((entry.name.clone(), relative, entry.is_dir));
    }

    // Second pass: write, the archive counting the bytes actually produced.
    for (index, (name, relative, is_dir)) in plan.into_iter().enumerate() {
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
        zip.copy(index, &mut out)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;
    use std::path::PathBuf;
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
        unpack(path, "a.fmu", dest.path(), limits).map(|_| dest)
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
        let err = unpack(&path, "a.fmu", &dest, &Limits::default()).unwrap_err();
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
    fn a_directory_listed_twice_is_accepted_a_file_listed_twice_is_not() {
        let dir_twice = |extra_file: bool| {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("a.fmu");
            let mut w = zip::ZipWriter::new(fs::File::create(&path).unwrap());
            w.start_file("modelDescription.xml", SimpleFileOptions::default())
                .unwrap();
            w.write_all(b"<x/>").unwrap();
            w.add_directory("extra/", SimpleFileOptions::default())
                .unwrap();
            w.add_directory("extrb/", SimpleFileOptions::default())
                .unwrap();
            w.start_file("extra/notes.txt", SimpleFileOptions::default())
                .unwrap();
            w.write_all(b"notes").unwrap();
            if extra_file {
                w.start_file("extrb/notes.txt", SimpleFileOptions::default())
                    .unwrap();
                w.write_all(b"other").unwrap();
            }
            w.finish().unwrap();
            // The zip writer refuses a name twice: the second directory's name is patched
            // into the first's (same length) in the local headers and the central directory.
            let bytes = fs::read(&path).unwrap();
            let mut out = Vec::new();
            let mut rest = &bytes[..];
            while let Some(at) = rest.windows(6).position(|w| w == b"extrb/") {
                out.extend_from_slice(&rest[..at]);
                out.extend_from_slice(b"extra/");
                rest = &rest[at + 6..];
            }
            out.extend_from_slice(rest);
            fs::write(&path, &out).unwrap();
            (dir, path)
        };
        let (_d, path) = dir_twice(false);
        let dest = unpack_to_temp(&path, &Limits::default()).unwrap();
        assert_eq!(
            fs::read(dest.path().join("extra/notes.txt")).unwrap(),
            b"notes"
        );
        let (_d, path) = dir_twice(true);
        let err = unpack_to_temp(&path, &Limits::default()).unwrap_err();
        assert!(
            matches!(&err, ArchiveError::Duplicate { entry, .. } if entry == "extra/notes.txt"),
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
        let err = unpack(&path, "a.fmu", &dest, &Limits::default()).unwrap_err();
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
