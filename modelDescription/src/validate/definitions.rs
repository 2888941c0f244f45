//! The rules of the definitions: UnitDefinitions, TypeDefinitions and LogCategories.

use std::collections::HashSet;

use super::{check_finite, check_range, Report, Shown};
use crate::{ModelDescription, SimpleTypeKind};

impl ModelDescription {
    pub(super) fn check_units_and_types(&self, r: &mut Report) {
        let mut unit_names = HashSet::new();
        for unit in &self.unit_definitions {
            if !unit_names.insert(unit.name.as_str()) {
                r.error(format!("Unit \"{}\" is defined more than once", unit.name));
            }
            if let Some(b) = &unit.base_unit {
                if !b.factor.is_finite() || b.factor == 0.0 {
                    r.error(format!(
                        "Unit \"{}\": BaseUnit factor {} is not a finite nonzero number",
                        unit.name,
                        b.factor.shown()
                    ));
                }
                if !b.offset.is_finite() {
                    r.error(format!(
                        "Unit \"{}\": BaseUnit offset is not finite",
                        unit.name
                    ));
                }
            }
        }
        let mut type_names = HashSet::new();
        for t in &self.type_definitions {
            let what = format!("SimpleType \"{}\"", t.name);
            if !type_names.insert(t.name.as_str()) {
                r.error(format!("{what} is defined more than once"));
            }
            match &t.kind {
                SimpleTypeKind::Real { unit, min, max, .. } => {
                    if let Some(u) = unit {
                        if !unit_names.contains(u.as_str()) {
                            r.error(format!(
                                "{what}: unit \"{u}\" is not defined in UnitDefinitions"
                            ));
                        }
                    }
                    check_finite(r, &what, &[("min", *min), ("max", *max)]);
                    check_range(r, &what, *min, *max, None);
                }
                SimpleTypeKind::Integer { min, max, .. } => check_range(r, &what, *min, *max, None),
                SimpleTypeKind::Enumeration { items, .. } => {
                    if items.is_empty() {
                        r.error(format!("{what}: an Enumeration needs at least one Item"));
                    }
                    let mut names = HashSet::new();
                    let mut values = HashSet::new();
                    for item in items {
                        if !names.insert(item.name.as_str()) {
                            r.error(format!("{what}: Item name \"{}\" is not unique", item.name));
                        }
                        if !values.insert(item.value) {
                            r.error(format!("{what}: Item value {} is not unique", item.value));
                        }
                    }
                }
                SimpleTypeKind::Boolean | SimpleTypeKind::String => {}
            }
        }
        let mut categories = HashSet::new();
        for c in &self.log_categories {
            if !categories.insert(c.name.as_str()) {
                r.error(format!(
                    "log category \"{}\" is defined more than once",
                    c.name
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
    use crate::{BaseUnit, EnumerationItem, SimpleType, SimpleTypeKind, Unit};

    #[test]
    fn definitions_must_be_unique_and_sound() {
        let mut md = rich_model();
        md.unit_definitions.push(Unit {
            name: "deg".into(),
            base_unit: Some(BaseUnit {
                factor: 0.0,
                ..BaseUnit::default()
            }),
        });
        let e = errors(&md);
        assert_eq!(e.len(), 2, "{e:?}");
        assert!(e
            .iter()
            .any(|m| m.contains("Unit \"deg\" is defined more than once")));
        assert!(e.iter().any(|m| m.contains("factor 0")));

        let mut md = rich_model();
        md.type_definitions.push(SimpleType {
            name: "Empty".into(),
            description: None,
            kind: SimpleTypeKind::Enumeration {
                quantity: None,
                items: vec![],
            },
        });
        assert_single(
            &md,
            Severity::Error,
            &["SimpleType \"Empty\"", "at least one Item"],
        );

        let mut md = rich_model();
        if let SimpleTypeKind::Enumeration { items, .. } = &mut md.type_definitions[4].kind {
            items.push(EnumerationItem {
                name: "off".into(),
                value: 3,
                description: None,
            });
        }
        let e = errors(&md);
        assert!(e.iter().any(|m| m.contains("Item name \"off\"")), "{e:?}");
        assert!(e.iter().any(|m| m.contains("Item value 3")), "{e:?}");

        let mut md = rich_model();
        let first = md.type_definitions[0].clone();
        md.type_definitions.push(first);
        assert_single(
            &md,
            Severity::Error,
            &["SimpleType \"Stiffness\" is defined more than once"],
        );

        let mut md = rich_model();
        let first = md.log_categories[0].clone();
        md.log_categories.push(first);
        assert_single(&md, Severity::Error, &["log category \"logAll\""]);
    }
}
