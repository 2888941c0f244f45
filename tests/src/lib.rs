//! Workspace-level tests live in `tests/tests/*.rs` (Rust, against the packaged `.fmu` files in
//! `target/fmu/`) and `tests/python/` (fmpy, libcosim, ecos, PythonFMU). This crate exists
//! because a virtual workspace never compiles a root `tests/` folder; it has no code of its own.
//! The in-process loop the co-simulated one is compared with is the `direct_loop` crate.

#![forbid(unsafe_code)]
