//! The FSIC controller: frequency-shaped impedance control (TDOF control with an
//! impedance-shaping disturbance observer) for a single joint.
//!
//! The crate keeps the mathematics free of any FMI type, so that the controller can be tested,
//! analysed and reused in process, and the FMI layer is a thin shell around it:
//!
//! - [`lti`]: transfer functions, canonical realisations, ZOH and Tustin discretisation, and the
//!   fixed-size real-time filter every part of the controller is built from;
//! - [`controller`]: the control law at one sample period, its parameters, tuning and state;
//! - [`analysis`]: continuous and sampled-data frequency responses, H-infinity norms and
//!   robust-stability boundaries of the closed loop, built from the same filters the controller
//!   runs;
//! - [`fmu`]: the FMI 2.0 variable table and the mapping onto [`controller::Controller`];
//!   `fmi2::export_fmi2!` emits the C functions of the cdylib.

pub mod analysis;
pub mod controller;
pub mod fmu;
pub mod lti;

pub use fmu::FsicControllerFmu;

fmi2::export_fmi2!(fmu::FsicControllerFmu);
