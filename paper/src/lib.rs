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
//! - [`fit`]: least-squares sine fits of the recorded signals (from `measure`);
//! - [`experiments`]: the compliance, tracking and stability experiments as cases, and what
//!   is measured from each run (including the stability criterion);
//! - [`multisine`]: the odd multisine of the frequency-response identification and the
//!   estimate of a response from one run with it;
//! - [`pipeline`]: runs all of it and collects [`Results`];
//! - [`results`]: everything computed, as typed values (one row type per table);
//! - [`findings`]: the findings the report states, and the rules that compute them;
//! - [`checks`]: the checks that fail the job, each a measured number against its bound;
//! - [`tables`]: the CSV files, one list of column definitions per file;
//! - [`report`]: `report.md`, its outline and its text, section by section;
//! - [`plots`]: the SVG figures;
//! - [`readme`]: the generated block of `docs/paper.md`.
//!
//! The analysis comes from the controller crate; the plant crate is not linked, as it is not
//! needed: the plant is only ever run as its FMU. Each FMU's maths build is checked against the
//! sources this crate was built with: the controller's `fsic::BUILD_ID`, and the plant's id that
//! the build script computes over `plant/` ([`cases::PLANT_BUILD_ID`]), read back with
//! `build_id`, which knows the format of `generationTool`; neither the export layer nor the plant
//! crate is a dependency.

pub mod analytic;
pub mod cases;
pub mod checks;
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
pub mod results;
pub mod tables;

pub use cases::{Config, ControllerCase};
pub use error::PaperError;
pub use pipeline::run;
pub use results::Results;
