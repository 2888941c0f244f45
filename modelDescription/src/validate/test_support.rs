//! Helpers of the validation tests.

use super::{Problem, Severity};
use crate::{ModelDescription, ScalarVariable, VariableType};

pub(super) fn errors(md: &ModelDescription) -> Vec<String> {
    md.validate()
        .into_iter()
        .filter(Problem::is_error)
        .map(|p| p.message)
        .collect()
}

pub(super) fn warnings(md: &ModelDescription) -> Vec<String> {
    md.validate()
        .into_iter()
        .filter(|p| p.severity == Severity::Warning)
        .map(|p| p.message)
        .collect()
}

/// Exactly one problem, of this severity, whose message contains every part.
#[track_caller]
pub(super) fn assert_single(md: &ModelDescription, severity: Severity, parts: &[&str]) {
    let problems = md.validate();
    assert_eq!(problems.len(), 1, "{problems:#?}");
    assert_eq!(problems[0].severity, severity, "{problems:#?}");
    for part in parts {
        assert!(
            problems[0].message.contains(part),
            "{:?} lacks {part:?}",
            problems[0].message
        );
    }
}

pub(super) fn set_real_start(v: &mut ScalarVariable, value: Option<f64>) {
    if let VariableType::Real { start, .. } = &mut v.ty {
        *start = value;
    }
}
