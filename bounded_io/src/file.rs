//! Regular files, opened without blocking and read within a bound.

#![forbid(unsafe_code)]

use std::fmt;
use std::fs;
use std::io::{self, Read};
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
use std::path::Path;

/// What a path turned out to be, as `fstat` tells it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    File,
    Directory,
    Fifo,
    CharDevice,
    BlockDevice,
    Socket,
    Other,
}

impl Kind {
    fn of(ty: fs::FileType) -> Kind {
        if ty.is_file() {
            Kind::File
        } else if ty.is_dir() {
            Kind::Directory
        } else if ty.is_fifo() {
            Kind::Fifo
        } else if ty.is_char_device() {
            Kind::CharDevice
        } else if ty.is_block_device() {
            Kind::BlockDevice
        } else if ty.is_socket() {
            Kind::Socket
        } else {
            Kind::Other
        }
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Kind::File => "a regular file",
            Kind::Directory => "a directory",
            Kind::Fifo => "a FIFO (named pipe)",
            Kind::CharDevice => "a character device",
            Kind::BlockDevice => "a block device",
            Kind::Socket => "a socket",
            Kind::Other => "neither a regular file nor a directory",
        })
    }
}

/// The most bytes a file of one kind may hold, and what the kind is called in the message of
/// a file beyond it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bound {
    /// What the file is meant to be, e.g. `a system file`.
    pub what: &'static str,
    pub limit: u64,
}

impl Bound {
    /// A TOML system file: 16 MiB (a system written back with thousands of start values takes
    /// a few hundred KiB).
    pub const SYSTEM_FILE: Bound = Bound {
        what: "a system file",
        limit: 16 << 20,
    };
    /// An SSD or an SSV: 64 MiB.
    pub const SSP_DOCUMENT: Bound = Bound {
        what: "an SSD or SSV",
        limit: 64 << 20,
    };
    /// A CSV table of a stimulus or of `simulate`'s input: 256 MiB, some 30 million values.
    pub const TABLE: Bound = Bound {
        what: "a CSV table",
        limit: 256 << 20,
    };
    /// An archive (an FMU) read into memory whole: 1 GiB, the archive limit of all its entries
    /// together ([`crate::archive::Limits::max_total_size`]).
    pub const ARCHIVE: Bound = Bound {
        what: "an archive read into memory",
        limit: 1 << 30,
    };
}

/// Why a file was not read.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: io::Error,
    },
    /// The path is a device, a FIFO, a socket, or a directory where a file is meant.
    #[error("{path} is {found}, not {expected}")]
    NotAFile {
        path: String,
        found: Kind,
        expected: &'static str,
    },
    #[error("{path}: more than {limit} bytes, the limit of {what}")]
    TooLarge {
        path: String,
        what: &'static str,
        limit: u64,
    },
    #[error("{path}: not UTF-8 text: {source}")]
    NotUtf8 {
        path: String,
        #[source]
        source: std::string::FromUtf8Error,
    },
}

/// An opened path: a regular file, or a directory.
#[derive(Debug)]
pub enum Opened {
    File(fs::File),
    Directory,
}

/// Opens `path` for reading without blocking (`O_NONBLOCK`: a FIFO opens at once instead of
/// waiting for a writer; `O_NOCTTY`: a terminal does not become the process's), then asks
/// the opened file what it is.
fn open_kind(path: &Path) -> Result<(fs::File, Kind), FileError> {
    let io = |source| FileError::Io {
        path: path.display().to_string(),
        source,
    };
    let file = fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY)
        .open(path)
        .map_err(|e| match e.raw_os_error() {
            // A socket cannot be opened at all: say what it is rather than "no such device".
            Some(libc::ENXIO) => match fs::metadata(path) {
                Ok(meta) => not_a(path, Kind::of(meta.file_type()), "a regular file"),
                Err(_) => io(e),
            },
            _ => io(e),
        })?;
    let meta = file.metadata().map_err(io)?;
    Ok((file, Kind::of(meta.file_type())))
}

fn not_a(path: &Path, found: Kind, expected: &'static str) -> FileError {
    FileError::NotAFile {
        path: path.display().to_string(),
        found,
        expected,
    }
}

/// Opens a path that must be a regular file or a directory; anything else is refused. The
/// file is the one checked: nothing can replace the path between the check and the open.
/// (`O_NONBLOCK` stays set on the file, which changes nothing for a regular file.)
pub fn open(path: &Path) -> Result<Opened, FileError> {
    match open_kind(path)? {
        (file, Kind::File) => Ok(Opened::File(file)),
        (_, Kind::Directory) => Ok(Opened::Directory),
        (_, other) => Err(not_a(path, other, "a regular file or a directory")),
    }
}

/// Opens a path that must be a regular file.
pub fn open_file(path: &Path) -> Result<fs::File, FileError> {
    match open_kind(path)? {
        (file, Kind::File) => Ok(file),
        (_, other) => Err(not_a(path, other, "a regular file")),
    }
}

/// The bytes of the regular file at `path`, at most `bound.limit` of them.
pub fn read(path: &Path, bound: Bound) -> Result<Vec<u8>, FileError> {
    let file = open_file(path)?;
    read_opened(file, &path.display().to_string(), bound)
}

/// The UTF-8 text of the regular file at `path`, at most `bound.limit` bytes of it.
pub fn read_text(path: &Path, bound: Bound) -> Result<String, FileError> {
    let bytes = read(path, bound)?;
    String::from_utf8(bytes).map_err(|source| FileError::NotUtf8 {
        path: path.display().to_string(),
        source,
    })
}

/// Reads an opened regular file (named `label`, from [`open`] or [`open_file`]) to its end,
/// refusing more than `bound.limit` bytes: the size `fstat` gives is checked first, and the
/// bytes read too, since a file may grow while it is read.
pub fn read_opened(file: fs::File, label: &str, bound: Bound) -> Result<Vec<u8>, FileError> {
    let io = |source| FileError::Io {
        path: label.to_owned(),
        source,
    };
    let too_large = || FileError::TooLarge {
        path: label.to_owned(),
        what: bound.what,
        limit: bound.limit,
    };
    let size = file.metadata().map_err(io)?.len();
    if size > bound.limit {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    bytes
        .try_reserve_exact(usize::try_from(size).unwrap_or(usize::MAX))
        .map_err(|e| io(io::Error::new(io::ErrorKind::OutOfMemory, e.to_string())))?;
    file.take(bound.limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > bound.limit {
        return Err(too_large());
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::process::Command;

    const SMALL: Bound = Bound {
        what: "a test file",
        limit: 8,
    };

    #[test]
    fn a_regular_file_is_read_within_its_bound() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        std::fs::write(&path, "12345678").unwrap();
        assert_eq!(read_text(&path, SMALL).unwrap(), "12345678");
        std::fs::write(&path, "123456789").unwrap();
        let e = read(&path, SMALL).unwrap_err().to_string();
        assert_eq!(
            e,
            format!(
                "{}: more than 8 bytes, the limit of a test file",
                path.display()
            )
        );
        std::fs::write(&path, [0xff, 0xfe]).unwrap();
        let e = read_text(&path, SMALL).unwrap_err().to_string();
        assert!(e.contains("not UTF-8 text"), "{e}");
    }

    #[test]
    fn devices_fifos_and_directories_are_refused_without_blocking() {
        let e = read(Path::new("/dev/zero"), Bound::TABLE)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "/dev/zero is a character device, not a regular file");
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("f");
        assert!(Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success());
        // Without O_NONBLOCK this open would wait for a writer for ever.
        let e = read(&fifo, SMALL).unwrap_err();
        assert!(
            matches!(
                e,
                FileError::NotAFile {
                    found: Kind::Fifo,
                    ..
                }
            ),
            "{e}"
        );
        assert!(matches!(open(&fifo), Err(FileError::NotAFile { .. })));
        let e = open_file(dir.path()).unwrap_err().to_string();
        assert!(e.ends_with("is a directory, not a regular file"), "{e}");
        assert!(matches!(open(dir.path()), Ok(Opened::Directory)));
        let e = read(&dir.path().join("missing"), SMALL).unwrap_err();
        assert!(matches!(e, FileError::Io { .. }), "{e}");
    }

    #[test]
    fn a_socket_is_named_as_one() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s");
        let _listener = std::os::unix::net::UnixListener::bind(&path).unwrap();
        let e = read(&path, SMALL).unwrap_err().to_string();
        assert!(e.ends_with("is a socket, not a regular file"), "{e}");
    }
}
