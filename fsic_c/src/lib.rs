//! The FSIC controller as a C library for firmware and real-time loops: the same control law
//! as the controller FMU, from the same `fsic` code, with a C API that allocates nothing and
//! keeps no global state. The header is `include/fsic.h`; `docs/firmware.md` shows a loop.
//!
//! Why it is shaped this way:
//!
//! - The maths is `fsic`'s `no_std` core, unchanged: this crate only converts C structs and
//!   pointers, so a C loop and a co-simulation of the FMU compute the same bits (a test runs
//!   the closed loop in C against the plant FMU and compares every step with `harness run`).
//! - The caller provides the memory (`fsic_size`, `fsic_align`, `fsic_init`), so that firmware
//!   can place the controller in a static buffer; every entry point checks its pointers and
//!   arguments and returns a status code ([`status`]), never aborting on bad input.
//! - `unsafe` is confined to one module, [`ffi`] (the `extern "C"` functions); the C structs
//!   ([`params`]), the codes and the logic ([`instance`]) are safe code.
//! - The header is generated from these declarations by cbindgen and committed; a test
//!   generates it again and fails when the committed one differs, so that they cannot drift.
//! - Builds: with the default feature `std` (a Linux real-time loop, and the tests), a panic is
//!   caught at the boundary and returned as a code. Without it (firmware: `no_std`, no
//!   allocator, built with `panic = "abort"` since unwinding needs std) the crate brings its
//!   own panic handler, which calls the firmware's `fsic_panic` (see [`ffi`]).

#![cfg_attr(not(any(feature = "std", test)), no_std)]
#![deny(unsafe_code)]

#[allow(unsafe_code)]
pub mod ffi;
pub mod instance;
pub mod params;
pub mod status;

pub use params::{FsicOutputs, FsicParams};
pub use status::*;
