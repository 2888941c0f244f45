//! The typed pass over the definitions a model's variables refer to: UnitDefinitions and
//! TypeDefinitions.

use xml_base::Element;

use super::context::{parse_i32, Ctx};
use super::variables::type_element;
use super::ReadError;
use crate::{BaseUnit, EnumerationItem, SimpleType, SimpleTypeKind, Unit};

pub(super) fn unit(el: &Element) -> Result<Unit, ReadError> {
    let name = Ctx::plain(el).req_str("name")?;
    let base_unit = el
        .child("BaseUnit")
        .map(|b| {
            let c = Ctx::new(b, format!("<BaseUnit> of Unit \"{name}\""));
            let exponent = |key| Ok::<_, ReadError>(c.opt_i32(key)?.unwrap_or(0));
            Ok::<_, ReadError>(BaseUnit {
                kg: exponent("kg")?,
                m: exponent("m")?,
                s: exponent("s")?,
                a: exponent("A")?,
                k: exponent("K")?,
                mol: exponent("mol")?,
                cd: exponent("cd")?,
                rad: exponent("rad")?,
                factor: c.opt_f64("factor")?.unwrap_or(1.0),
                offset: c.opt_f64("offset")?.unwrap_or(0.0),
            })
        })
        .transpose()?;
    Ok(Unit { name, base_unit })
}

pub(super) fn simple_type(el: &Element) -> Result<SimpleType, ReadError> {
    let c = Ctx::plain(el);
    let name = c.req_str("name")?;
    let what = format!("SimpleType \"{name}\" (line {})", el.line);
    let t = type_element(el, &what)?;
    let tc = Ctx::new(t, format!("<{}> of SimpleType \"{name}\"", t.name));
    let kind = match t.name.as_str() {
        "Real" => SimpleTypeKind::Real {
            quantity: tc.opt_str("quantity"),
            unit: tc.opt_str("unit"),
            min: tc.opt_f64("min")?,
            max: tc.opt_f64("max")?,
        },
        "Integer" => SimpleTypeKind::Integer {
            quantity: tc.opt_str("quantity"),
            min: tc.opt_i32("min")?,
            max: tc.opt_i32("max")?,
        },
        "Boolean" => SimpleTypeKind::Boolean,
        "String" => SimpleTypeKind::String,
        _ => SimpleTypeKind::Enumeration {
            quantity: tc.opt_str("quantity"),
            items: t
                .children_named("Item")
                .enumerate()
                .map(|(i, item)| {
                    let ic = Ctx::new(item, format!("Item #{} of SimpleType \"{name}\"", i + 1));
                    Ok(EnumerationItem {
                        name: ic.req_str("name")?,
                        value: ic.req("value", parse_i32, "a 32-bit integer")?,
                        description: ic.opt_str("description"),
                    })
                })
                .collect::<Result<_, ReadError>>()?,
        },
    };
    Ok(SimpleType {
        name,
        description: c.opt_str("description"),
        kind,
    })
}
