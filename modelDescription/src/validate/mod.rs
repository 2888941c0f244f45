//! Rules of FMI 2.0 that the data model and the schema do not enforce.
//!
//! Each problem is an [`Severity::Error`] when the standard forbids it and an importer could
//! act wrongly on it (an index out of range, an undefined unit, a start value where none is
//! allowed), and a [`Severity::Warning`] when files from established exporters commonly have
//! it and an importer can still proceed safely (an output missing from Outputs or
//! InitialUnknowns, an input without start value, value references shared by aliases).
//! Our own FMUs are held to an empty list.
//!
//! The causality/variability/initial rules follow the table of FMI 2.0 section 2.2.7, the
//! ModelStructure rules section 2.2.8.
//!
//! The rules are grouped by the part of the file they are about, one module each: the header
//! (with the texts and the default experiment), the definitions, the variables and the
//! structure. This module holds the entry point and what they share: the report and the
//! checks of numbers.

mod definitions;
mod header;
mod structure;
#[cfg(test)]
mod test_support;
mod variables;

use std::fmt;

use crate::ModelDescription;

/// How bad a [`Problem`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Severity {
    /// The standard is broken in a way importers usually tolerate.
    Warning,
    /// The standard is broken in a way that can make an importer act wrongly.
    Error,
}

/// What a [`Problem`] is about, for an importer that reports some kinds apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ProblemKind {
    /// Any rule but the ones below.
    #[default]
    General,
    /// Two variables of one base type share a value reference: aliases, legal in FMI 2.0
    /// and common (a 20-sim FMU has hundreds), reported so that a reader knows.
    Alias,
}

/// One finding of [`ModelDescription::validate`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    pub severity: Severity,
    pub kind: ProblemKind,
    pub message: String,
}

impl Problem {
    /// Whether this is a [`Severity::Error`].
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let label = match self.severity {
            Severity::Warning => "warning",
            Severity::Error => "error",
        };
        write!(f, "{label}: {}", self.message)
    }
}

impl ModelDescription {
    /// Checks the rules of the standard that an importer and our tests rely on; an empty list
    /// means none is broken. See the module documentation for what is an error and what a
    /// warning.
    pub fn validate(&self) -> Vec<Problem> {
        let mut report = Report(Vec::new());
        self.check_header(&mut report);
        self.check_texts(&mut report);
        self.check_units_and_types(&mut report);
        self.check_default_experiment(&mut report);
        self.check_variables(&mut report);
        self.check_model_structure(&mut report);
        report.0
    }
}

/// The problems found so far.
struct Report(Vec<Problem>);

impl Report {
    fn error(&mut self, message: String) {
        self.0.push(Problem {
            severity: Severity::Error,
            kind: ProblemKind::General,
            message,
        });
    }

    fn warning(&mut self, message: String) {
        self.0.push(Problem {
            severity: Severity::Warning,
            kind: ProblemKind::General,
            message,
        });
    }

    fn alias(&mut self, message: String) {
        self.0.push(Problem {
            severity: Severity::Warning,
            kind: ProblemKind::Alias,
            message,
        });
    }
}

fn check_finite(r: &mut Report, what: &str, values: &[(&str, Option<f64>)]) {
    for &(name, value) in values {
        if let Some(x) = value {
            if !x.is_finite() {
                r.error(format!(
                    "{what}: {name} is {}, not a finite number",
                    x.shown()
                ));
            }
        }
    }
}

/// min <= max, and min <= start <= max where given.
fn check_range<T: PartialOrd + Shown + Copy>(
    r: &mut Report,
    what: &str,
    min: Option<T>,
    max: Option<T>,
    start: Option<T>,
) {
    if let (Some(lo), Some(hi)) = (min, max) {
        if lo > hi {
            r.error(format!(
                "{what}: min {} is greater than max {}",
                lo.shown(),
                hi.shown()
            ));
        }
    }
    if let Some(s) = start {
        if min.is_some_and(|lo| s < lo) || max.is_some_and(|hi| s > hi) {
            let lo = min.map_or("-".to_owned(), Shown::shown);
            let hi = max.map_or("-".to_owned(), Shown::shown);
            r.error(format!(
                "{what}: start {} is outside [{lo}, {hi}]",
                s.shown()
            ));
        }
    }
}

/// A number as messages show it: integers in full, floats in their shortest round-trip form
/// with an exponent for very large and very small magnitudes (`1e300`, `5e-324`, never
/// hundreds of digits) and without a trailing `.0` (`2`, `0.5`, `-0`, `NaN`, `inf`).
trait Shown {
    fn shown(self) -> String;
}

impl Shown for i32 {
    fn shown(self) -> String {
        self.to_string()
    }
}

impl Shown for f64 {
    fn shown(self) -> String {
        // `Debug` is the shortest round-trip form and switches to an exponent outside
        // 1e-5..1e16; `Display` writes every digit of 1e300 or 5e-324.
        let text = format!("{self:?}");
        match text.strip_suffix(".0") {
            Some(whole) => whole.to_owned(),
            None => text,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::test_support::*;
    use super::*;
    use crate::test_support::{minimal_model, rich_model};
    use crate::VariableType;

    #[test]
    fn rich_and_minimal_models_are_clean() {
        assert_eq!(rich_model().validate(), vec![]);
        assert_eq!(minimal_model().validate(), vec![]);
    }

    #[test]
    fn problem_displays_its_severity() {
        let p = Problem {
            severity: Severity::Error,
            kind: ProblemKind::General,
            message: "m".into(),
        };
        assert_eq!(p.to_string(), "error: m");
        assert!(p.is_error());
        let p = Problem {
            severity: Severity::Warning,
            kind: ProblemKind::Alias,
            message: "w".into(),
        };
        assert_eq!(p.to_string(), "warning: w");
        assert!(!p.is_error());
    }

    #[test]
    fn value_ranges_and_finite_numbers() {
        let mut md = rich_model();
        if let VariableType::Integer { start, .. } = &mut md.model_variables[11].ty {
            *start = Some(11);
        }
        assert_single(&md, Severity::Error, &["\"count\"", "start 11", "[0, 10]"]);

        let mut md = rich_model();
        if let VariableType::Real { min, .. } = &mut md.model_variables[1].ty {
            *min = Some(2e6);
        }
        let e = errors(&md);
        assert!(
            e.iter()
                .any(|m| m.contains("min 2000000 is greater than max 1000000")),
            "{e:?}"
        );

        let mut md = rich_model();
        set_real_start(&mut md.model_variables[2], Some(f64::NAN));
        assert_single(&md, Severity::Error, &["\"u\"", "start is NaN"]);

        let mut md = rich_model();
        md.default_experiment.as_mut().unwrap().step_size = Some(0.0);
        assert_single(&md, Severity::Error, &["DefaultExperiment", "stepSize"]);

        let mut md = rich_model();
        md.default_experiment.as_mut().unwrap().stop_time = Some(-1.0);
        assert_single(&md, Severity::Error, &["stopTime -1 is before startTime 0"]);
    }

    #[test]
    fn numbers_in_messages_are_short() {
        assert_eq!(1e300.shown(), "1e300");
        assert_eq!(5e-324.shown(), "5e-324");
        assert_eq!((-1e300).shown(), "-1e300");
        assert_eq!(2e6.shown(), "2000000");
        assert_eq!(0.5.shown(), "0.5");
        assert_eq!((-0.0).shown(), "-0");
        assert_eq!(f64::NAN.shown(), "NaN");
        assert_eq!(f64::INFINITY.shown(), "inf");
        assert_eq!(0.1.shown().parse::<f64>().unwrap(), 0.1);

        let mut md = rich_model();
        if let VariableType::Real { min, max, .. } = &mut md.model_variables[1].ty {
            *min = Some(1e300);
            *max = Some(5e-324);
        }
        set_real_start(&mut md.model_variables[1], None);
        let e = errors(&md);
        assert!(
            e.iter()
                .any(|m| m.contains("min 1e300 is greater than max 5e-324")),
            "{e:?}"
        );
        assert!(e.iter().all(|m| m.len() < 200), "{e:?}");

        let mut md = rich_model();
        let de = md.default_experiment.as_mut().unwrap();
        de.start_time = Some(1e300);
        de.stop_time = Some(-1e300);
        let e = errors(&md);
        assert!(
            e.iter()
                .any(|m| m.contains("stopTime -1e300 is before startTime 1e300")),
            "{e:?}"
        );
    }
}
