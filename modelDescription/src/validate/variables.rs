//! The rules of each variable: names and value references, causality, variability, initial
//! and start, declared types and units, value ranges.

use std::collections::{HashMap, HashSet};

use super::{check_finite, check_range, Report};
use crate::write::{causality_name, initial_name, variability_name};
use crate::{
    allowed_initials, is_legal_combination, BaseType, Causality, Initial, ModelDescription,
    ScalarVariable, SimpleTypeKind, Variability, VariableType,
};

impl ModelDescription {
    pub(super) fn check_variables(&self, r: &mut Report) {
        let units: HashSet<&str> = self
            .unit_definitions
            .iter()
            .map(|u| u.name.as_str())
            .collect();
        let mut names: HashMap<&str, usize> = HashMap::new();
        let mut references: HashMap<(u32, BaseType), &str> = HashMap::new();
        let mut independents = 0;
        for (position, v) in self.model_variables.iter().enumerate() {
            let index = position + 1;
            let what = format!("variable \"{}\"", v.name);
            if v.name.is_empty() {
                r.error(format!("variable {index} has an empty name"));
            }
            if let Some(first) = names.insert(&v.name, index) {
                r.error(format!(
                    "variable name \"{}\" is used by variables {first} and {index}",
                    v.name
                ));
            }
            let base = v.ty.base_type();
            match references.get(&(v.value_reference, base)) {
                Some(other) => r.alias(format!(
                    "variables \"{other}\" and \"{}\" share valueReference {} of type {base:?} (aliases)",
                    v.name, v.value_reference
                )),
                None => {
                    references.insert((v.value_reference, base), &v.name);
                }
            }
            if v.causality == Causality::Independent {
                independents += 1;
                if base != BaseType::Real {
                    r.error(format!("{what} is independent and must be of type Real"));
                }
            }
            self.check_causality_variability_initial(r, v, &what);
            self.check_declared_type(r, v, &what, &units);
            check_values(r, v, &what, self.model_variables.len());
        }
        if independents > 1 {
            r.error(format!(
                "{independents} variables have causality=\"independent\"; at most one may"
            ));
        }
    }

    pub(super) fn check_causality_variability_initial(
        &self,
        r: &mut Report,
        v: &ScalarVariable,
        what: &str,
    ) {
        let (c, va) = (v.causality, v.variability);
        if !is_legal_combination(c, va) {
            r.error(format!(
                "{what}: causality=\"{}\" with variability=\"{}\" is not allowed",
                causality_name(c),
                variability_name(va)
            ));
        }
        if v.ty.base_type() != BaseType::Real && va == Variability::Continuous {
            r.error(format!(
                "{what} is of type {:?} and must not have variability=\"continuous\" (the default when the attribute is absent)",
                v.ty.base_type()
            ));
        }
        if let Some(initial) = v.initial {
            let allowed = allowed_initials(c, va);
            if is_legal_combination(c, va) && !allowed.contains(&initial) {
                let allowed_text = if allowed.is_empty() {
                    "no initial attribute".to_owned()
                } else {
                    let names: Vec<&str> = allowed.iter().map(|&i| initial_name(i)).collect();
                    format!("initial {}", names.join(" or "))
                };
                r.error(format!(
                    "{what}: initial=\"{}\" is not allowed with causality=\"{}\" and variability=\"{}\" (allowed: {allowed_text})",
                    initial_name(initial),
                    causality_name(c),
                    variability_name(va)
                ));
            }
        }
        let has_start = v.ty.has_start();
        match (c, v.effective_initial()) {
            (Causality::Input, _) if !has_start => {
                r.warning(format!("input {what} has no start value"));
            }
            (Causality::Independent, _) if has_start => {
                r.error(format!(
                    "{what} is independent and must not have a start value"
                ));
            }
            (_, Some(initial @ (Initial::Exact | Initial::Approx))) if !has_start => {
                r.error(format!(
                    "{what} has initial=\"{}\"{} but no start value",
                    initial_name(initial),
                    if v.initial.is_none() {
                        " (default)"
                    } else {
                        ""
                    }
                ));
            }
            (_, Some(Initial::Calculated)) if has_start => {
                r.error(format!(
                    "{what} has initial=\"calculated\"{} and must not have a start value",
                    if v.initial.is_none() {
                        " (default)"
                    } else {
                        ""
                    }
                ));
            }
            _ => {}
        }
    }

    pub(super) fn check_declared_type(
        &self,
        r: &mut Report,
        v: &ScalarVariable,
        what: &str,
        units: &HashSet<&str>,
    ) {
        let declared = v.ty.declared_type().and_then(|name| {
            let found = self.simple_type(name);
            match found {
                None => r.error(format!(
                    "{what}: declaredType \"{name}\" is not defined in TypeDefinitions"
                )),
                Some(t) if t.kind.base_type() != v.ty.base_type() => r.error(format!(
                    "{what}: declaredType \"{name}\" is a {:?} type, but the variable is {:?}",
                    t.kind.base_type(),
                    v.ty.base_type()
                )),
                Some(_) => {}
            }
            found
        });
        match &v.ty {
            VariableType::Real {
                unit, display_unit, ..
            } => {
                let inherited = match declared.map(|t| &t.kind) {
                    Some(SimpleTypeKind::Real { unit, .. }) => unit.as_deref(),
                    _ => None,
                };
                if let Some(u) = unit.as_deref().or(inherited) {
                    if !units.contains(u) {
                        r.error(format!(
                            "{what}: unit \"{u}\" is not defined in UnitDefinitions"
                        ));
                    }
                }
                if let Some(d) = display_unit {
                    r.warning(format!(
                        "{what}: displayUnit \"{d}\" cannot be checked, DisplayUnit definitions are not kept"
                    ));
                }
            }
            VariableType::Enumeration {
                start: Some(start), ..
            } => {
                if let Some(SimpleTypeKind::Enumeration { items, .. }) = declared.map(|t| &t.kind) {
                    if !items.iter().any(|i| i.value == *start) {
                        r.error(format!(
                            "{what}: start {start} is not the value of an Item of \"{}\"",
                            v.ty.declared_type().unwrap_or_default()
                        ));
                    }
                }
            }
            _ => {}
        }
    }
}

fn check_values(r: &mut Report, v: &ScalarVariable, what: &str, n: usize) {
    match &v.ty {
        VariableType::Real {
            min,
            max,
            nominal,
            start,
            derivative,
            ..
        } => {
            check_finite(
                r,
                what,
                &[
                    ("min", *min),
                    ("max", *max),
                    ("nominal", *nominal),
                    ("start", *start),
                ],
            );
            check_range(r, what, *min, *max, *start);
            if let Some(d) = derivative {
                if *d == 0 || usize::try_from(*d).map_or(true, |d| d > n) {
                    r.error(format!("{what}: derivative {d} is out of range 1..={n}"));
                }
            }
        }
        VariableType::Integer {
            min, max, start, ..
        }
        | VariableType::Enumeration {
            min, max, start, ..
        } => check_range(r, what, *min, *max, *start),
        VariableType::Boolean { .. } | VariableType::String { .. } => {}
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::*;
    use super::super::{ProblemKind, Severity};
    use crate::test_support::{minimal_model, real, real_variable, rich_model};
    use crate::{Causality, Initial, Variability, VariableType};

    #[test]
    fn duplicate_names_are_errors_and_shared_value_references_are_alias_warnings() {
        let mut md = minimal_model();
        md.model_variables = vec![real_variable("a", 0), real_variable("a", 1)];
        assert_single(&md, Severity::Error, &["\"a\"", "1 and 2"]);

        let mut md = minimal_model();
        md.model_variables = vec![real_variable("a", 7), real_variable("b", 7)];
        assert_single(&md, Severity::Warning, &["\"a\"", "\"b\"", "7", "alias"]);
        assert_eq!(md.validate()[0].kind, ProblemKind::Alias);

        // The same value reference with different base types is not an alias.
        let mut md = rich_model();
        md.model_variables[4].value_reference = 3;
        assert_eq!(md.validate(), vec![]);
    }

    #[test]
    fn input_start_and_initial_rules() {
        let mut md = rich_model();
        set_real_start(&mut md.model_variables[2], None);
        assert_single(
            &md,
            Severity::Warning,
            &["input", "\"u\"", "no start value"],
        );

        let mut md = rich_model();
        md.model_variables[2].initial = Some(Initial::Exact);
        assert_single(
            &md,
            Severity::Error,
            &[
                "\"u\"",
                "initial=\"exact\"",
                "input",
                "no initial attribute",
            ],
        );
    }

    #[test]
    fn start_value_rules_of_the_initial_table() {
        // initial=calculated must not have a start.
        let mut md = rich_model();
        set_real_start(&mut md.model_variables[3], Some(1.0));
        assert_single(
            &md,
            Severity::Error,
            &["\"y\"", "calculated", "must not have a start"],
        );

        // The default initial of an output is calculated too.
        let mut md = minimal_model();
        md.model_variables = vec![real(
            "o",
            0,
            Causality::Output,
            Variability::Continuous,
            None,
            Some(1.0),
        )];
        md.model_structure =
            crate::ModelStructure::derive(&md.model_variables, |_| Some(vec![]), |_| None);
        assert_single(
            &md,
            Severity::Error,
            &["\"o\"", "calculated\" (default)", "must not have a start"],
        );

        // A parameter needs a start, also with initial exact by default.
        let mut md = rich_model();
        set_real_start(&mut md.model_variables[1], None);
        assert_single(
            &md,
            Severity::Error,
            &["\"k\"", "initial=\"exact\"", "no start value"],
        );
        let mut md = rich_model();
        if let VariableType::Integer { start, .. } = &mut md.model_variables[11].ty {
            *start = None;
        }
        assert_single(
            &md,
            Severity::Error,
            &["\"count\"", "exact\" (default)", "no start value"],
        );

        // approx needs a start as well.
        let mut md = rich_model();
        md.model_variables[3].initial = Some(Initial::Approx);
        assert_single(&md, Severity::Error, &["\"y\"", "approx", "no start value"]);

        // A parameter allows only initial exact.
        let mut md = rich_model();
        md.model_variables[1].initial = Some(Initial::Approx);
        assert_single(
            &md,
            Severity::Error,
            &[
                "\"k\"",
                "initial=\"approx\"",
                "parameter",
                "allowed: initial exact",
            ],
        );

        // A constant needs a start.
        let mut md = minimal_model();
        md.model_variables = vec![real(
            "c",
            0,
            Causality::Local,
            Variability::Constant,
            None,
            None,
        )];
        assert_single(&md, Severity::Error, &["\"c\"", "no start value"]);

        // The independent variable has no start.
        let mut md = rich_model();
        set_real_start(&mut md.model_variables[0], Some(0.0));
        assert_single(
            &md,
            Severity::Error,
            &["\"time\"", "independent", "must not have a start"],
        );
    }

    #[test]
    fn illegal_causality_variability_combinations() {
        let mut md = rich_model();
        md.model_variables[1].variability = Variability::Continuous;
        let e = errors(&md);
        assert!(
            e.iter().any(|m| m.contains("\"k\"")
                && m.contains("causality=\"parameter\" with variability=\"continuous\"")),
            "{e:?}"
        );

        let mut md = minimal_model();
        md.model_variables = vec![
            real(
                "t1",
                0,
                Causality::Independent,
                Variability::Continuous,
                None,
                None,
            ),
            real(
                "t2",
                1,
                Causality::Independent,
                Variability::Continuous,
                None,
                None,
            ),
        ];
        assert_single(&md, Severity::Error, &["2 variables", "independent"]);
    }

    #[test]
    fn non_real_continuous_is_an_error() {
        let mut md = rich_model();
        md.model_variables[4].variability = Variability::Continuous;
        assert_single(&md, Severity::Error, &["\"n\"", "Integer", "continuous"]);

        let mut md = rich_model();
        md.model_variables[0].ty = VariableType::Integer {
            declared_type: None,
            min: None,
            max: None,
            start: None,
        };
        let e = errors(&md);
        assert!(
            e.iter()
                .any(|m| m.contains("\"time\"") && m.contains("must be of type Real")),
            "{e:?}"
        );
    }

    #[test]
    fn units_must_be_defined() {
        let mut md = rich_model();
        if let VariableType::Real { unit, .. } = &mut md.model_variables[3].ty {
            *unit = Some("furlong".into());
        }
        assert_single(
            &md,
            Severity::Error,
            &["\"y\"", "unit \"furlong\"", "UnitDefinitions"],
        );

        // A unit inherited from the declared type counts too.
        let mut md = rich_model();
        md.unit_definitions.retain(|u| u.name != "N.m/rad");
        if let VariableType::Real { unit, .. } = &mut md.model_variables[1].ty {
            *unit = None;
        }
        let e = errors(&md);
        assert_eq!(e.len(), 2, "{e:?}");
        assert!(e
            .iter()
            .any(|m| m.contains("SimpleType \"Stiffness\"") && m.contains("N.m/rad")));
        assert!(e
            .iter()
            .any(|m| m.contains("variable \"k\"") && m.contains("N.m/rad")));

        let mut md = rich_model();
        if let VariableType::Real { display_unit, .. } = &mut md.model_variables[1].ty {
            *display_unit = Some("kN.m/rad".into());
        }
        assert_single(
            &md,
            Severity::Warning,
            &["\"k\"", "displayUnit \"kN.m/rad\""],
        );
    }

    #[test]
    fn enumeration_declared_type_must_exist_and_be_an_enumeration() {
        let mut md = rich_model();
        if let VariableType::Enumeration { declared_type, .. } = &mut md.model_variables[7].ty {
            *declared_type = "Modes".into();
        }
        assert_single(
            &md,
            Severity::Error,
            &["\"mode\"", "declaredType \"Modes\"", "not defined"],
        );

        let mut md = rich_model();
        if let VariableType::Enumeration { declared_type, .. } = &mut md.model_variables[7].ty {
            *declared_type = "Count".into();
        }
        assert_single(
            &md,
            Severity::Error,
            &["\"mode\"", "\"Count\"", "Integer type", "Enumeration"],
        );

        let mut md = rich_model();
        if let VariableType::Enumeration { start, max, .. } = &mut md.model_variables[7].ty {
            *start = Some(4);
            *max = None;
        }
        assert_single(&md, Severity::Error, &["\"mode\"", "start 4", "Item"]);
    }
}
