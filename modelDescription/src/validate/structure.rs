//! The rules of ModelStructure (FMI 2.0 section 2.2.8): indices in range and listed once,
//! every output in Outputs, the unknowns of initialization in InitialUnknowns.

use std::collections::HashSet;

use super::Report;
use crate::structure::is_required_initial_unknown;
use crate::{Causality, Initial, ModelDescription, ScalarVariable, Unknown, VariableType};

impl ModelDescription {
    pub(super) fn check_model_structure(&self, r: &mut Report) {
        let vars = &self.model_variables;
        let ms = &self.model_structure;
        let lists: [(&str, &[Unknown]); 3] = [
            ("Outputs", &ms.outputs),
            ("Derivatives", &ms.derivatives),
            ("InitialUnknowns", &ms.initial_unknowns),
        ];
        for (list, unknowns) in lists {
            let mut seen = HashSet::new();
            for u in unknowns {
                check_unknown(r, list, u, vars.len());
                if !seen.insert(u.index) {
                    r.error(format!(
                        "ModelStructure/{list} lists index {} more than once",
                        u.index
                    ));
                }
            }
        }
        let at = |index: u32| self.variable_at(index);

        for u in &ms.outputs {
            if let Some(v) = at(u.index) {
                if v.causality != Causality::Output {
                    r.error(format!(
                        "ModelStructure/Outputs lists index {} (\"{}\"), which is not an output",
                        u.index, v.name
                    ));
                }
            }
        }
        let listed: HashSet<u32> = ms.outputs.iter().map(|u| u.index).collect();
        for (index, v) in (1u32..).zip(vars) {
            if v.causality == Causality::Output && !listed.contains(&index) {
                r.warning(format!(
                    "output \"{}\" (index {index}) is not listed in ModelStructure/Outputs",
                    v.name
                ));
            }
        }

        // States and state derivatives of ModelExchange join the required InitialUnknowns
        // when their initial is approx or calculated (section 2.2.8).
        let mut required: Vec<(u32, &str)> = (1u32..)
            .zip(vars)
            .filter(|(_, v)| is_required_initial_unknown(v))
            .map(|(i, v)| {
                let why = if v.causality == Causality::Output {
                    "an output with initial approx or calculated"
                } else {
                    "a calculatedParameter"
                };
                (i, why)
            })
            .collect();
        let solved = |v: &ScalarVariable| {
            matches!(
                v.effective_initial(),
                Some(Initial::Approx | Initial::Calculated)
            )
        };
        for u in &ms.derivatives {
            let Some(v) = at(u.index) else { continue };
            match &v.ty {
                VariableType::Real {
                    derivative: Some(state),
                    ..
                } => {
                    if solved(v) {
                        required.push((u.index, "a state derivative with initial approx or calculated"));
                    }
                    if at(*state).is_some_and(solved) {
                        required.push((*state, "a state with initial approx or calculated"));
                    }
                }
                _ => r.error(format!(
                    "ModelStructure/Derivatives lists index {} (\"{}\"), which has no derivative attribute",
                    u.index, v.name
                )),
            }
        }
        required.sort_by_key(|&(i, _)| i);
        required.dedup_by_key(|&mut (i, _)| i);
        let listed: HashSet<u32> = ms.initial_unknowns.iter().map(|u| u.index).collect();
        for &(index, why) in &required {
            if !listed.contains(&index) {
                let name = at(index).map_or("", |v| v.name.as_str());
                r.warning(format!(
                    "variable \"{name}\" (index {index}) is {why} and must be listed in ModelStructure/InitialUnknowns"
                ));
            }
        }
        for u in &ms.initial_unknowns {
            if let Some(v) = at(u.index) {
                if !required.iter().any(|&(i, _)| i == u.index) {
                    r.warning(format!(
                        "ModelStructure/InitialUnknowns lists index {} (\"{}\"), which is not an unknown of initialization",
                        u.index, v.name
                    ));
                }
            }
        }
        if ms
            .initial_unknowns
            .windows(2)
            .any(|w| w[0].index > w[1].index)
        {
            r.warning("ModelStructure/InitialUnknowns is not sorted by index".into());
        }
    }
}

/// The dependencies kinds of FMI 2.0 section 2.2.8.
const DEPENDENCIES_KINDS: [&str; 5] = ["dependent", "constant", "fixed", "tunable", "discrete"];

fn check_unknown(r: &mut Report, list: &str, u: &Unknown, n: usize) {
    let in_range = |i: u32| i >= 1 && usize::try_from(i).is_ok_and(|i| i <= n);
    if !in_range(u.index) {
        r.error(format!(
            "ModelStructure/{list}: Unknown index {} is out of range 1..={n}",
            u.index
        ));
    }
    if let Some(deps) = &u.dependencies {
        for &d in deps {
            if !in_range(d) {
                r.error(format!(
                    "ModelStructure/{list}: Unknown {} has dependency {d} out of range 1..={n}",
                    u.index
                ));
            }
        }
    }
    if let Some(kinds) = &u.dependencies_kind {
        match &u.dependencies {
            None => r.error(format!(
                "ModelStructure/{list}: Unknown {} has dependenciesKind without dependencies",
                u.index
            )),
            Some(deps) if deps.len() != kinds.len() => r.error(format!(
                "ModelStructure/{list}: Unknown {} has {} dependencies but {} dependenciesKind",
                u.index,
                deps.len(),
                kinds.len()
            )),
            Some(_) => {}
        }
        for kind in kinds {
            if !DEPENDENCIES_KINDS.contains(&kind.as_str()) {
                r.error(format!(
                    "ModelStructure/{list}: Unknown {} has dependenciesKind \"{kind}\", not one of {}",
                    u.index,
                    DEPENDENCIES_KINDS.join(", ")
                ));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::*;
    use super::super::Severity;
    use crate::test_support::rich_model;
    use crate::{Unknown, VariableType};

    #[test]
    fn outputs_must_be_listed_once_and_only_outputs() {
        let mut md = rich_model();
        md.model_structure.outputs.remove(1);
        assert_single(&md, Severity::Warning, &["\"n\"", "index 5", "Outputs"]);

        let mut md = rich_model();
        let extra = md.model_structure.outputs[0].clone();
        md.model_structure.outputs.push(extra);
        assert_single(
            &md,
            Severity::Error,
            &["Outputs", "index 4", "more than once"],
        );

        let mut md = rich_model();
        md.model_structure.outputs[1].index = 3;
        let e = errors(&md);
        assert!(
            e.iter()
                .any(|m| m.contains("\"u\"") && m.contains("not an output")),
            "{e:?}"
        );
    }

    #[test]
    fn initial_unknowns_must_hold_calculated_outputs_and_calculated_parameters() {
        let mut md = rich_model();
        md.model_structure
            .initial_unknowns
            .retain(|u| u.index != 11);
        assert_single(
            &md,
            Severity::Warning,
            &["\"cp\"", "calculatedParameter", "InitialUnknowns"],
        );

        let mut md = rich_model();
        md.model_structure.initial_unknowns.retain(|u| u.index != 4);
        assert_single(
            &md,
            Severity::Warning,
            &["\"y\"", "output", "InitialUnknowns"],
        );

        let mut md = rich_model();
        md.model_structure.initial_unknowns.retain(|u| u.index != 7);
        assert_single(
            &md,
            Severity::Warning,
            &["\"der(x)\"", "state derivative", "InitialUnknowns"],
        );

        let mut md = rich_model();
        md.model_structure.initial_unknowns.push(Unknown {
            index: 3,
            dependencies: None,
            dependencies_kind: None,
        });
        let w = warnings(&md);
        assert!(
            w.iter()
                .any(|m| m.contains("\"u\"") && m.contains("not an unknown")),
            "{w:?}"
        );
        assert!(w.iter().any(|m| m.contains("not sorted")), "{w:?}");
        assert!(errors(&md).is_empty());
    }

    #[test]
    fn unknown_and_dependency_indices_must_be_in_range() {
        let mut md = rich_model();
        md.model_structure.initial_unknowns.push(Unknown {
            index: 13,
            dependencies: None,
            dependencies_kind: None,
        });
        assert_single(
            &md,
            Severity::Error,
            &["InitialUnknowns", "index 13", "1..=12"],
        );

        let mut md = rich_model();
        md.model_structure.outputs[0].index = 0;
        let e = errors(&md);
        assert!(
            e.iter()
                .any(|m| m.contains("Outputs") && m.contains("index 0")),
            "{e:?}"
        );

        let mut md = rich_model();
        md.model_structure.initial_unknowns[0].dependencies = Some(vec![2, 99]);
        assert_single(
            &md,
            Severity::Error,
            &["InitialUnknowns", "dependency 99", "1..=12"],
        );

        let mut md = rich_model();
        md.model_structure.outputs[0].dependencies_kind = Some(vec!["dependent".into()]);
        assert_single(
            &md,
            Severity::Error,
            &["2 dependencies but 1 dependenciesKind"],
        );

        let mut md = rich_model();
        md.model_structure.outputs[0].dependencies_kind =
            Some(vec!["dependent".into(), "sometimes".into()]);
        assert_single(&md, Severity::Error, &["\"sometimes\""]);

        let mut md = rich_model();
        md.model_structure.outputs[1].dependencies = None;
        md.model_structure.outputs[1].dependencies_kind = Some(vec![]);
        assert_single(
            &md,
            Severity::Error,
            &["dependenciesKind without dependencies"],
        );
    }

    #[test]
    fn derivatives_must_have_a_derivative_attribute_in_range() {
        let mut md = rich_model();
        md.model_structure.derivatives[0].index = 6;
        let e = errors(&md);
        assert!(
            e.iter()
                .any(|m| m.contains("\"x\"") && m.contains("no derivative attribute")),
            "{e:?}"
        );

        let mut md = rich_model();
        if let VariableType::Real { derivative, .. } = &mut md.model_variables[6].ty {
            *derivative = Some(40);
        }
        let e = errors(&md);
        assert!(e.iter().any(|m| m.contains("derivative 40")), "{e:?}");
    }
}
