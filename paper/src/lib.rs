//! The paper's analysis and experiments.
