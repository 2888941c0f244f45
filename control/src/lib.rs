//! The FSIC controller's mathematics: frequency-shaped impedance control (TDOF control with an
//! impedance-shaping disturbance observer) for a single joint, with no FMI type and no
//! `unsafe`.
//!
//! Why a crate of its own: the controller FMU (`fmu/`) is a thin FMI shell over this crate,
//! and the paper, the benches and the cross-crate tests link this crate for analysis while they
//! co-simulate the packaged `.fmu`. An FMU crate cannot be a library of another binary (each
//! exports the `fmi2*` symbols, so two of them cannot be linked together), and analysis that
//! links the FMU crate cannot tell whether it is the same build as the `.fmu` it runs. So the
//! maths lives here, and [`BUILD_ID`] (the crate version plus a hash of this crate's source)
//! is compiled both into this crate and, through the FMU crate, into the FMU's
//! `generationTool`, where a consumer can check that the two match.
//!
//! Why a `no_std` core: the same control law runs on a motor drive as a C library (crate
//! `fsic_c`), so the realisation, the discretisation at initialisation, the step and the retune
//! need nothing but `core`: no allocator, no operating system, no float formatting on their
//! paths. The default feature `std` adds the design-time side ([`analysis`], the frequency
//! responses of [`lti`], the parse of a [`QMode`] from its name). The core computes the same
//! bits in every build: its only transcendental function (the prewarped Tustin map's `tan`)
//! is the `libm` crate's whatever the features, and its matrix exponential is written over
//! exact IEEE operations ([`lti`]). `cargo build -p fsic --no-default-features` builds the core
//! alone, which a workspace test checks.
//!
//! - [`lti`]: transfer functions, canonical realisations, ZOH and Tustin discretisation, and the
//!   fixed-size real-time filter every part of the controller is built from;
//! - [`QMode`]: the observer's Q filter as one vocabulary (variant, FMU integer, name, label),
//!   declared in `param_table` beside the plant's models and re-exported here;
//! - [`controller`]: the control law at one sample period, its parameters (declared once, in a
//!   const table with defaults, units, ranges and documentation), tuning and state;
//! - [`analysis`] (with `std`): continuous and sampled-data frequency responses, H-infinity
//!   norms and robust-stability boundaries of the closed loop, built from the same filters the
//!   controller runs.

#![cfg_attr(not(any(feature = "std", test)), no_std)]
#![forbid(unsafe_code)]

#[cfg(feature = "std")]
pub mod analysis;
pub mod controller;
pub mod lti;

pub use controller::{Controller, ControllerOutput, ControllerParams, ParamError, Prepared};
#[cfg(feature = "std")]
pub use param_table::vocabulary::QModeNameError;
pub use param_table::vocabulary::{QMode, QModeError};
pub use param_table::ParamSet;

/// This crate's build id: `"{version}+{16 hex digits of a SHA-256 of its source}"`.
pub const BUILD_ID: &str = env!("BUILD_ID");

/// [`BUILD_ID`] with a terminating NUL, for C callers (the C library's `fsic_build_id`).
pub const BUILD_ID_C: &core::ffi::CStr =
    match core::ffi::CStr::from_bytes_with_nul(concat!(env!("BUILD_ID"), "\0").as_bytes()) {
        Ok(id) => id,
        Err(_) => panic!("the build id holds a NUL byte"),
    };
