//! Attribute access for the typed passes: an element with the description its errors name,
//! and the parsers of the attribute types.

use xml_base::xs::{parse_boolean, parse_double};
use xml_base::{excerpt, Element};

use super::ReadError;

/// An element together with the description used in error messages.
pub(crate) struct Ctx<'a> {
    pub(crate) el: &'a Element,
    pub(crate) what: String,
}

impl<'a> Ctx<'a> {
    pub(crate) fn new(el: &'a Element, what: String) -> Self {
        Ctx {
            el,
            what: format!("{what} (line {})", el.line),
        }
    }

    pub(crate) fn plain(el: &'a Element) -> Self {
        Ctx::new(el, format!("<{}>", el.name))
    }

    pub(crate) fn opt_str(&self, key: &str) -> Option<String> {
        self.el.attribute(key).map(str::to_owned)
    }

    pub(crate) fn req_str(&self, key: &'static str) -> Result<String, ReadError> {
        self.opt_str(key)
            .ok_or_else(|| ReadError::MissingAttribute {
                element: self.what.clone(),
                attribute: key,
            })
    }

    pub(crate) fn opt<T>(
        &self,
        key: &'static str,
        parse: fn(&str) -> Option<T>,
        expected: &'static str,
    ) -> Result<Option<T>, ReadError> {
        match self.el.attribute(key) {
            None => Ok(None),
            Some(text) => parse(text)
                .map(Some)
                .ok_or_else(|| ReadError::InvalidValue {
                    element: self.what.clone(),
                    attribute: key,
                    value: excerpt(text),
                    expected,
                }),
        }
    }

    pub(crate) fn req<T>(
        &self,
        key: &'static str,
        parse: fn(&str) -> Option<T>,
        expected: &'static str,
    ) -> Result<T, ReadError> {
        self.opt(key, parse, expected)?
            .ok_or_else(|| ReadError::MissingAttribute {
                element: self.what.clone(),
                attribute: key,
            })
    }

    pub(crate) fn opt_f64(&self, key: &'static str) -> Result<Option<f64>, ReadError> {
        self.opt(key, parse_double, "a number (xs:double)")
    }

    pub(crate) fn opt_i32(&self, key: &'static str) -> Result<Option<i32>, ReadError> {
        self.opt(key, parse_i32, "a 32-bit integer")
    }

    pub(crate) fn opt_u32(&self, key: &'static str) -> Result<Option<u32>, ReadError> {
        self.opt(key, parse_u32, "an unsigned 32-bit integer")
    }

    pub(crate) fn bool_or_false(&self, key: &'static str) -> Result<bool, ReadError> {
        Ok(self.opt(key, parse_boolean, BOOL)?.unwrap_or(false))
    }
}

pub(crate) const BOOL: &str = "a boolean (true, false, 1 or 0)";

// XML Schema values are whitespace-collapsed before they are interpreted, hence the trims.

pub(crate) fn parse_i32(s: &str) -> Option<i32> {
    s.trim().parse().ok()
}

pub(crate) fn parse_u32(s: &str) -> Option<u32> {
    s.trim().parse().ok()
}

pub(crate) fn parse_u32_list(s: &str) -> Option<Vec<u32>> {
    s.split_whitespace().map(|t| t.parse().ok()).collect()
}

pub(crate) fn parse_token_list(s: &str) -> Option<Vec<String>> {
    Some(s.split_whitespace().map(str::to_owned).collect())
}

#[cfg(test)]
mod tests {
    use super::super::test_support::*;
    use crate::{ModelDescription, VariableType};

    fn real_start(text: &str) -> String {
        with_variable(&format!(
            "<ScalarVariable name=\"x\" valueReference=\"1\"><Real start=\"{text}\"/></ScalarVariable>"
        ))
    }

    #[test]
    fn infinity_and_nan_read_only_as_xs_double_spells_them() {
        for (text, expected) in [
            ("INF", f64::INFINITY),
            ("-INF", f64::NEG_INFINITY),
            (" INF ", f64::INFINITY),
            ("NaN", f64::NAN),
        ] {
            let md = ModelDescription::from_xml(&real_start(text)).unwrap();
            let VariableType::Real { start: Some(x), .. } = md.model_variables[0].ty else {
                panic!("{text:?}: no start");
            };
            assert_eq!(x.is_nan(), expected.is_nan(), "{text:?}");
            if !expected.is_nan() {
                assert_eq!(x, expected, "{text:?}");
            }
        }
        // Rust's parser takes these; xs:double (and fmpy's schema check) does not.
        for text in [
            "inf",
            "-inf",
            "+inf",
            "Inf",
            "infinity",
            "-Infinity",
            "INFINITY",
            "+INF",
            "nan",
            "NAN",
            "-NaN",
            "+NaN",
        ] {
            let m = read_err(&real_start(text));
            assert_contains_all(
                &m,
                &[
                    "<Real> of ScalarVariable \"x\" (line 5)",
                    &format!("start=\"{text}\""),
                    "is not a number (xs:double)",
                ],
            );
        }
        // Every Real attribute reads through the same rule.
        let m = read_err(&with_children(&["<DefaultExperiment stopTime=\"nan\"/>"]));
        assert_contains_all(&m, &["<DefaultExperiment> (line 2)", "stopTime=\"nan\""]);
        let m = read_err(&with_children(&[
            "<UnitDefinitions><Unit name=\"u\"><BaseUnit factor=\"infinity\"/></Unit></UnitDefinitions>",
        ]));
        assert_contains_all(&m, &["<BaseUnit> of Unit \"u\"", "factor=\"infinity\""]);
    }

    #[test]
    fn long_offending_values_are_quoted_in_part() {
        let digits = "9".repeat(100_000);
        let m = read_err(&with_variable(&format!(
            "<ScalarVariable name=\"n\" valueReference=\"{digits}\"><Integer/></ScalarVariable>"
        )));
        assert_contains_all(&m, &["valueReference=\"9999", "...\"", "unsigned"]);
        assert!(m.len() < 300, "{m}");
    }

    #[test]
    fn bad_numbers_are_named_with_their_text() {
        let m = read_err(&with_variable(
            "<ScalarVariable name=\"speed\" valueReference=\"1\"><Real start=\"1,5\"/></ScalarVariable>",
        ));
        assert_contains_all(
            &m,
            &[
                "<Real> of ScalarVariable \"speed\"",
                "start=\"1,5\"",
                "number",
            ],
        );
        let m = read_err(&with_variable(
            "<ScalarVariable name=\"n\" valueReference=\"-1\"><Integer/></ScalarVariable>",
        ));
        assert_contains_all(
            &m,
            &["ScalarVariable \"n\"", "valueReference=\"-1\"", "unsigned"],
        );
        let m = read_err(&with_variable(
            "<ScalarVariable name=\"n\" valueReference=\"1\"><Integer max=\"3000000000\"/></ScalarVariable>",
        ));
        assert_contains_all(&m, &["max=\"3000000000\"", "32-bit integer"]);
        let m = read_err(&with_variable(
            "<ScalarVariable name=\"b\" valueReference=\"1\"><Boolean start=\"yes\"/></ScalarVariable>",
        ));
        assert_contains_all(&m, &["ScalarVariable \"b\"", "start=\"yes\"", "boolean"]);
    }
}
