//! The typed pass over ModelVariables: each ScalarVariable with its single type element.

use xml_base::xs::parse_boolean;
use xml_base::Element;

use super::context::{parse_u32, Ctx, BOOL};
use super::ReadError;
use crate::{Causality, Initial, ScalarVariable, Variability, VariableType};

fn parse_causality(s: &str) -> Option<Causality> {
    Some(match s.trim() {
        "parameter" => Causality::Parameter,
        "calculatedParameter" => Causality::CalculatedParameter,
        "input" => Causality::Input,
        "output" => Causality::Output,
        "local" => Causality::Local,
        "independent" => Causality::Independent,
        _ => return None,
    })
}

fn parse_variability(s: &str) -> Option<Variability> {
    Some(match s.trim() {
        "constant" => Variability::Constant,
        "fixed" => Variability::Fixed,
        "tunable" => Variability::Tunable,
        "discrete" => Variability::Discrete,
        "continuous" => Variability::Continuous,
        _ => return None,
    })
}

fn parse_initial(s: &str) -> Option<Initial> {
    Some(match s.trim() {
        "exact" => Initial::Exact,
        "approx" => Initial::Approx,
        "calculated" => Initial::Calculated,
        _ => return None,
    })
}

const TYPE_ELEMENTS: [&str; 5] = ["Real", "Integer", "Boolean", "String", "Enumeration"];

/// The single type element among the children of `el`.
pub(super) fn type_element<'a>(el: &'a Element, what: &str) -> Result<&'a Element, ReadError> {
    let mut found = el
        .children
        .iter()
        .filter(|c| TYPE_ELEMENTS.contains(&c.name.as_str()));
    let first = found.next().ok_or_else(|| ReadError::MissingTypeElement {
        element: what.to_owned(),
    })?;
    if let Some(second) = found.next() {
        return Err(ReadError::SeveralTypeElements {
            element: what.to_owned(),
            first: first.name.clone(),
            second: second.name.clone(),
        });
    }
    Ok(first)
}

pub(super) fn scalar_variable(el: &Element, index: usize) -> Result<ScalarVariable, ReadError> {
    let label = match el.attribute("name") {
        Some(name) => format!("ScalarVariable \"{name}\""),
        None => format!("ScalarVariable #{index}"),
    };
    let c = Ctx::new(el, label.clone());
    let name = c.req_str("name")?;
    let value_reference = c.req("valueReference", parse_u32, "an unsigned 32-bit integer")?;
    let causality = c
        .opt(
            "causality",
            parse_causality,
            "a causality (parameter, calculatedParameter, input, output, local, independent)",
        )?
        .unwrap_or(Causality::Local);
    let variability = c
        .opt(
            "variability",
            parse_variability,
            "a variability (constant, fixed, tunable, discrete, continuous)",
        )?
        .unwrap_or(Variability::Continuous);
    let initial = c.opt(
        "initial",
        parse_initial,
        "an initial (exact, approx, calculated)",
    )?;
    let can_handle_multiple_set_per_time_instant =
        c.opt("canHandleMultipleSetPerTimeInstant", parse_boolean, BOOL)?;

    let t = type_element(el, &c.what)?;
    let tc = Ctx::new(t, format!("<{}> of {label}", t.name));
    let ty = match t.name.as_str() {
        "Real" => VariableType::Real {
            declared_type: tc.opt_str("declaredType"),
            unit: tc.opt_str("unit"),
            display_unit: tc.opt_str("displayUnit"),
            min: tc.opt_f64("min")?,
            max: tc.opt_f64("max")?,
            nominal: tc.opt_f64("nominal")?,
            start: tc.opt_f64("start")?,
            derivative: tc.opt_u32("derivative")?,
        },
        "Integer" => VariableType::Integer {
            declared_type: tc.opt_str("declaredType"),
            min: tc.opt_i32("min")?,
            max: tc.opt_i32("max")?,
            start: tc.opt_i32("start")?,
        },
        "Boolean" => VariableType::Boolean {
            declared_type: tc.opt_str("declaredType"),
            start: tc.opt("start", parse_boolean, BOOL)?,
        },
        "String" => VariableType::String {
            declared_type: tc.opt_str("declaredType"),
            start: tc.opt_str("start"),
        },
        _ => VariableType::Enumeration {
            declared_type: tc.req_str("declaredType")?,
            min: tc.opt_i32("min")?,
            max: tc.opt_i32("max")?,
            start: tc.opt_i32("start")?,
        },
    };
    Ok(ScalarVariable {
        name,
        value_reference,
        description: c.opt_str("description"),
        causality,
        variability,
        initial,
        can_handle_multiple_set_per_time_instant,
        ty,
    })
}

#[cfg(test)]
mod tests {
    use super::super::test_support::*;

    #[test]
    fn variable_without_name_is_named_by_position_and_line() {
        let m = read_err(&with_variable(
            "<ScalarVariable valueReference=\"1\"><Real/></ScalarVariable>",
        ));
        assert_contains_all(&m, &["ScalarVariable #1", "line 5", "name", "missing"]);
    }

    #[test]
    fn variable_without_value_reference_is_named() {
        let m = read_err(&with_variable(
            "<ScalarVariable name=\"speed\"><Real/></ScalarVariable>",
        ));
        assert_contains_all(
            &m,
            &["ScalarVariable \"speed\"", "valueReference", "missing"],
        );
    }

    #[test]
    fn variable_without_type_element_is_named() {
        let m = read_err(&with_variable(
            "<ScalarVariable name=\"speed\" valueReference=\"1\"><Annotations/></ScalarVariable>",
        ));
        assert_contains_all(&m, &["ScalarVariable \"speed\"", "no type element"]);
        let m = read_err(&with_variable(
            "<ScalarVariable name=\"speed\" valueReference=\"1\"><Real/><Integer/></ScalarVariable>",
        ));
        assert_contains_all(&m, &["ScalarVariable \"speed\"", "<Real>", "<Integer>"]);
    }

    #[test]
    fn unknown_causality_variability_initial_are_named() {
        let m = read_err(&with_variable(
            "<ScalarVariable name=\"s\" valueReference=\"1\" causality=\"outptu\"><Real/></ScalarVariable>",
        ));
        assert_contains_all(
            &m,
            &["ScalarVariable \"s\"", "causality=\"outptu\"", "output"],
        );
        let m = read_err(&with_variable(
            "<ScalarVariable name=\"s\" valueReference=\"1\" variability=\"sometimes\"><Real/></ScalarVariable>",
        ));
        assert_contains_all(&m, &["variability=\"sometimes\""]);
        let m = read_err(&with_variable(
            "<ScalarVariable name=\"s\" valueReference=\"1\" initial=\"guess\"><Real/></ScalarVariable>",
        ));
        assert_contains_all(&m, &["initial=\"guess\""]);
    }

    #[test]
    fn enumeration_without_declared_type_is_named() {
        let m = read_err(&with_variable(
            "<ScalarVariable name=\"e\" valueReference=\"1\" variability=\"discrete\"><Enumeration/></ScalarVariable>",
        ));
        assert_contains_all(
            &m,
            &[
                "<Enumeration> of ScalarVariable \"e\"",
                "declaredType",
                "missing",
            ],
        );
    }
}
