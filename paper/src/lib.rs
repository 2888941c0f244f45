//! The paper's analysis and experiments.
pub mod analytic;
pub mod cases;
pub mod cosim;
pub mod error;
pub mod experiments;
pub mod fit;
