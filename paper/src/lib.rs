//! The paper's analysis and experiments ("Stability and Robustness Analysis of
//! Frequency-shaped Impedance Control for Reference Tracking and Compliant Interaction"),
//! reproduced with the two FMUs of this repository: the tables, figures and report that
//! `cargo xtask paper` writes to `results/paper/`.
//!
//! The crate is a pipeline of small layers so that each step can be tested alone:
//!
//! - [`cases`]: the controllers, the FMU paths and the grid of experiments ([`Config`]);
//! - [`analytic`]: every analytic number, from `fsic::analysis`;
//! - [`cosim`]: one co-simulation = one scenario file run by the harness library on the
//!   packaged .fmu files (never an in-process model), and a two-thread job pool;
//! - [`fit`]: least-squares sine fits of the recorded signals (from `harness::metrics`);
//! - [`experiments`]: the compliance, tracking and stability experiments as cases, and what
//!   is measured from each run (including the stability criterion);
//! - [`multisine`]: the odd multisine of the frequency-response identification and the
//!   estimate of a response from one run with it;
//! - [`findings`]: the findings the report states, as typed values, and the rules and checks
//!   that compute them;
//! - [`pipeline`]: runs all of it and collects [`Results`];
//! - [`report`], [`plots`]: the CSV files, `report.md` and the SVG figures;
//! - [`readme`]: the README block the paper generates.
//!
//! The analysis comes from the controller crate's rlib; the plant crate is not linked (both
//! rlibs export the `fmi2*` symbols), and it is not needed: the plant is only ever run as its
//! FMU.

pub mod analytic;
pub mod cases;
pub mod cosim;
pub mod error;
pub mod experiments;
pub mod findings;
pub use measure::fit;
pub mod multisine;
pub mod pipeline;
pub mod plots;
pub mod readme;
pub mod report;

pub use cases::{Config, Controller};
pub use error::PaperError;
pub use pipeline::{run, Results};
