//! The typed pass over ModelStructure: the Unknowns of Outputs, Derivatives and
//! InitialUnknowns.

use xml_base::Element;

use super::context::{parse_token_list, parse_u32, parse_u32_list, Ctx};
use super::ReadError;
use crate::{ModelStructure, Unknown};

pub(super) fn model_structure(el: &Element) -> Result<ModelStructure, ReadError> {
    let unknowns = |list: &str| -> Result<Vec<Unknown>, ReadError> {
        let Some(list_el) = el.child(list) else {
            return Ok(Vec::new());
        };
        list_el
            .children_named("Unknown")
            .enumerate()
            .map(|(i, u)| {
                let c = Ctx::new(u, format!("ModelStructure/{list}/Unknown #{}", i + 1));
                Ok(Unknown {
                    index: c.req("index", parse_u32, "an unsigned 32-bit integer")?,
                    dependencies: c.opt(
                        "dependencies",
                        parse_u32_list,
                        "a list of unsigned 32-bit integers",
                    )?,
                    dependencies_kind: c.opt("dependenciesKind", parse_token_list, "a list")?,
                })
            })
            .collect()
    };
    Ok(ModelStructure {
        outputs: unknowns("Outputs")?,
        derivatives: unknowns("Derivatives")?,
        initial_unknowns: unknowns("InitialUnknowns")?,
    })
}

#[cfg(test)]
mod tests {
    use super::super::test_support::*;

    #[test]
    fn bad_model_structure_entries_are_named() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g">
<ModelStructure><Outputs><Unknown index="1"/><Unknown index="2" dependencies="1 x"/></Outputs></ModelStructure>
</fmiModelDescription>"#;
        let m = read_err(xml);
        assert_contains_all(
            &m,
            &[
                "ModelStructure/Outputs/Unknown #2",
                "line 2",
                "dependencies=\"1 x\"",
            ],
        );
        let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g">
<ModelStructure><InitialUnknowns><Unknown/></InitialUnknowns></ModelStructure>
</fmiModelDescription>"#;
        let m = read_err(xml);
        assert_contains_all(
            &m,
            &[
                "ModelStructure/InitialUnknowns/Unknown #1",
                "index",
                "missing",
            ],
        );
    }
}
