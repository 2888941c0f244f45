//! The rules of the model's header: its attributes, the texts XML must carry, and the default
//! experiment.

use xml_base::is_xml_char;
use xml_base::xs::is_date_time;

use super::{check_finite, Report, Shown};
use crate::{ModelDescription, SimpleTypeKind, VariableType};

impl ModelDescription {
    pub(super) fn check_header(&self, r: &mut Report) {
        if !self.fmi_version.starts_with("2.") {
            r.error(format!(
                "fmiVersion \"{}\" is not FMI 2.0",
                self.fmi_version
            ));
        }
        if self.model_name.is_empty() {
            r.error("modelName is empty".into());
        }
        if self.guid.is_empty() {
            r.error("guid is empty".into());
        }
        if self.co_simulation.is_none() && self.model_exchange.is_none() {
            r.error("there is neither a CoSimulation nor a ModelExchange element".into());
        }
        let identifiers = [
            (
                "CoSimulation",
                self.co_simulation.as_ref().map(|c| &c.model_identifier),
            ),
            (
                "ModelExchange",
                self.model_exchange.as_ref().map(|m| &m.model_identifier),
            ),
        ];
        for (element, identifier) in identifiers {
            if let Some(id) = identifier {
                if !is_c_identifier(id) {
                    r.error(format!(
                        "{element} modelIdentifier \"{id}\" is not a valid C identifier"
                    ));
                }
            }
        }
        if let Some(date) = &self.generation_date_and_time {
            if !is_date_time(date) {
                r.error(format!(
                    "generationDateAndTime \"{date}\" is not an xs:dateTime such as 2024-05-01T12:00:00Z"
                ));
            }
        }
        if let Some(convention) = &self.variable_naming_convention {
            if convention != "flat" && convention != "structured" {
                r.error(format!(
                    "variableNamingConvention \"{convention}\" is neither \"flat\" nor \"structured\""
                ));
            }
        }
    }

    /// Every text must be representable in XML 1.0 (the writer replaces what is not).
    pub(super) fn check_texts(&self, r: &mut Report) {
        let mut texts: Vec<(String, &str)> = vec![
            ("fmiVersion".into(), &self.fmi_version),
            ("modelName".into(), &self.model_name),
            ("guid".into(), &self.guid),
        ];
        let optional = [
            ("description", &self.description),
            ("author", &self.author),
            ("version", &self.version),
            ("copyright", &self.copyright),
            ("license", &self.license),
            ("generationTool", &self.generation_tool),
            ("generationDateAndTime", &self.generation_date_and_time),
            ("variableNamingConvention", &self.variable_naming_convention),
        ];
        for (what, text) in optional {
            if let Some(t) = text {
                texts.push((what.into(), t));
            }
        }
        for unit in &self.unit_definitions {
            texts.push(("a Unit name".into(), &unit.name));
        }
        for t in &self.type_definitions {
            texts.push((format!("SimpleType \"{}\"", t.name), &t.name));
            if let Some(d) = &t.description {
                texts.push((format!("the description of SimpleType \"{}\"", t.name), d));
            }
            match &t.kind {
                SimpleTypeKind::Real { quantity, unit, .. } => {
                    texts.extend(
                        quantity
                            .as_deref()
                            .map(|q| (format!("the quantity of SimpleType \"{}\"", t.name), q)),
                    );
                    texts.extend(
                        unit.as_deref()
                            .map(|u| (format!("the unit of SimpleType \"{}\"", t.name), u)),
                    );
                }
                SimpleTypeKind::Integer { quantity, .. } => {
                    texts.extend(
                        quantity
                            .as_deref()
                            .map(|q| (format!("the quantity of SimpleType \"{}\"", t.name), q)),
                    );
                }
                SimpleTypeKind::Enumeration { quantity, items } => {
                    texts.extend(
                        quantity
                            .as_deref()
                            .map(|q| (format!("the quantity of SimpleType \"{}\"", t.name), q)),
                    );
                    for item in items {
                        texts.push((
                            format!("an Item name of SimpleType \"{}\"", t.name),
                            &item.name,
                        ));
                        if let Some(d) = &item.description {
                            texts.push((format!("the description of Item \"{}\"", item.name), d));
                        }
                    }
                }
                SimpleTypeKind::Boolean | SimpleTypeKind::String => {}
            }
        }
        for c in &self.log_categories {
            texts.push(("a Category name".into(), &c.name));
            if let Some(d) = &c.description {
                texts.push((format!("the description of Category \"{}\"", c.name), d));
            }
        }
        for v in &self.model_variables {
            texts.push(("a variable name".into(), &v.name));
            if let Some(d) = &v.description {
                texts.push((format!("the description of variable \"{}\"", v.name), d));
            }
            let typed: [Option<&str>; 3] = match &v.ty {
                VariableType::Real {
                    unit, display_unit, ..
                } => [
                    v.ty.declared_type(),
                    unit.as_deref(),
                    display_unit.as_deref(),
                ],
                VariableType::String { start, .. } => {
                    [v.ty.declared_type(), start.as_deref(), None]
                }
                _ => [v.ty.declared_type(), None, None],
            };
            for text in typed.into_iter().flatten() {
                texts.push((format!("an attribute of variable \"{}\"", v.name), text));
            }
        }
        for (what, text) in texts {
            if let Some(c) = text.chars().find(|&c| !is_xml_char(c)) {
                r.error(format!(
                    "{what} contains U+{:04X}, which XML 1.0 cannot represent",
                    u32::from(c)
                ));
            }
        }
    }

    pub(super) fn check_default_experiment(&self, r: &mut Report) {
        let Some(de) = &self.default_experiment else {
            return;
        };
        let what = "DefaultExperiment";
        check_finite(
            r,
            what,
            &[
                ("startTime", de.start_time),
                ("stopTime", de.stop_time),
                ("tolerance", de.tolerance),
                ("stepSize", de.step_size),
            ],
        );
        if let (Some(start), Some(stop)) = (de.start_time, de.stop_time) {
            if stop < start {
                r.error(format!(
                    "{what}: stopTime {} is before startTime {}",
                    stop.shown(),
                    start.shown()
                ));
            }
        }
        for (name, value) in [("tolerance", de.tolerance), ("stepSize", de.step_size)] {
            if let Some(x) = value {
                if x <= 0.0 {
                    r.error(format!("{what}: {name} {} is not positive", x.shown()));
                }
            }
        }
    }
}

/// A C identifier, as the standard requires of modelIdentifier (it prefixes the C functions
/// and names the binary).
fn is_c_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

#[cfg(test)]
mod tests {
    use super::super::test_support::*;
    use super::super::Severity;
    use crate::test_support::minimal_model;

    #[test]
    fn header_problems() {
        let mut md = minimal_model();
        md.fmi_version = "3.0".into();
        assert_single(&md, Severity::Error, &["fmiVersion", "3.0"]);

        let mut md = minimal_model();
        md.model_name.clear();
        assert_single(&md, Severity::Error, &["modelName"]);

        let mut md = minimal_model();
        md.guid.clear();
        assert_single(&md, Severity::Error, &["guid"]);

        let mut md = minimal_model();
        md.co_simulation = None;
        assert_single(&md, Severity::Error, &["CoSimulation", "ModelExchange"]);

        let mut md = minimal_model();
        md.co_simulation.as_mut().unwrap().model_identifier = "my-model".into();
        assert_single(&md, Severity::Error, &["modelIdentifier", "my-model"]);

        let mut md = minimal_model();
        md.generation_date_and_time = Some("2024-05-01 12:00:00".into());
        assert_single(
            &md,
            Severity::Error,
            &["generationDateAndTime", "2024-05-01 12:00:00"],
        );

        let mut md = minimal_model();
        md.variable_naming_convention = Some("nested".into());
        assert_single(
            &md,
            Severity::Error,
            &["variableNamingConvention", "nested"],
        );

        let mut md = minimal_model();
        md.description = Some("bell\u{7}".into());
        assert_single(&md, Severity::Error, &["description", "U+0007"]);
    }
}
