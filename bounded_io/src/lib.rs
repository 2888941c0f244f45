//! Reading what a user names without trusting it: the files of a system (TOML system files,
//! SSDs, SSVs, CSV tables, FMUs) and the zip archives (`.fmu`, `.ssp`) they come in.
//!
//! - [`open`], [`open_file`], [`read`] and [`read_text`] accept a regular file (or, for
//!   [`open`], a directory) and nothing else: a device such as `/dev/zero` would be read until
//!   memory runs out, and a FIFO would block in `open()` for ever. The path is opened with
//!   `O_NONBLOCK` (a FIFO then opens at once) and the *opened* file is checked with `fstat`,
//!   so that nothing can replace the path between a check and the open. What is read is
//!   bounded ([`Bound`]): a regular file that grows without end is cut off at its bound with an
//!   error that names the file, the bound and what the file was meant to be.
//! - [`archive::Archive`] reads a zip archive within [`archive::Limits`] (entries, bytes per
//!   entry, bytes in all, compression ratio), checked against the sizes the archive declares
//!   before anything is read and against the bytes actually produced while reading; entries
//!   are read into memory within a bound of their own or streamed to a file, never whole
//!   into memory.
//!
//! Why a crate of its own. Its users are the importer (`fmi_import`: the `.fmu` archive), the
//! SSP reader (`ssp`: `.ssp` archives, SSDs and SSVs), the engine (`cosim`: system files and
//! tables) and the Python package (a system's files as bytes). The rules must be the same for
//! all of them, so they are written once, in the one place all of them can depend on: below
//! `ssp`, which must not depend on the importer, and below `fmi_import`, which must not depend
//! on an SSP or XML crate for opening a file. So it depends on no crate of the workspace, and
//! it knows nothing of what the bytes mean.

#![forbid(unsafe_code)]

pub mod archive;
mod file;

pub use file::{open, open_file, read, read_opened, read_text, Bound, FileError, Kind, Opened};
