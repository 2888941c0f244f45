//! The typed pass over parameter bindings: inline parameter sets, and `.ssv` files named by a
//! `source`.

use xml_base::xs::{parse_boolean, parse_double};
use xml_base::Element;

use super::doc::{parse, qualified, Doc, SsvLoader};
use crate::{
    Parameter, ParameterBinding, ParameterSet, ParameterValue, Refusal, SspError, NS_SSD, NS_SSV,
};

pub(super) fn read_binding(
    doc: &mut Doc<'_>,
    el: &Element,
    load_ssv: &mut SsvLoader<'_>,
) -> Result<ParameterBinding, SspError> {
    if let Some(t) = el.attribute("type") {
        if t != "application/x-ssp-parameter-set" {
            return doc.refuse(el, Refusal::BindingType(t.to_owned()));
        }
    }
    match el.attribute("sourceBase") {
        None | Some("SSD") => {}
        Some("component") => return doc.refuse(el, Refusal::BindingSourceBase),
        Some(other) => return Err(doc.invalid_value(el, "sourceBase", other, "SSD or component")),
    }
    if let Some(p) = el.attribute("prefix").filter(|p| !p.is_empty()) {
        return doc.refuse(el, Refusal::BindingPrefix(p.to_owned()));
    }
    doc.once(
        el,
        &[
            (NS_SSD, "ParameterValues"),
            (NS_SSD, "ParameterMapping"),
            (NS_SSD, "Annotations"),
        ],
    )?;
    let source = el.attribute("source").map(str::to_owned);
    let mut inline = None;
    for child in &el.children {
        match qualified(child) {
            (Some(NS_SSD), "ParameterValues") if inline.is_none() => {
                let mut sets = child.children.iter();
                let (Some(set), None) = (sets.next(), sets.next()) else {
                    return doc.invalid(
                        child,
                        "ssd:ParameterValues must hold exactly one ssv:ParameterSet",
                    );
                };
                if !set.is(NS_SSV, "ParameterSet") {
                    return doc.unexpected(child, set);
                }
                inline = Some(read_parameter_set(doc, set)?);
            }
            (Some(NS_SSD), "ParameterMapping") => {
                return doc.refuse(child, Refusal::ParameterMapping)
            }
            (Some(NS_SSD), "Annotations") => doc.ignore_annotations(child),
            _ => return doc.unexpected(el, child),
        }
    }
    let parameter_set = match (inline, &source) {
        (Some(set), None) => set,
        (Some(_), Some(_)) => {
            return doc.invalid(
                el,
                "a binding with both a source and inline ssd:ParameterValues",
            )
        }
        (None, None) => {
            return doc.invalid(
                el,
                "a binding with neither a source nor ssd:ParameterValues",
            )
        }
        (None, Some(source)) => {
            let (file, xml) = load_ssv(source)?;
            let root = parse(&xml, &file)?;
            let mut ssv = Doc {
                file,
                ignored: &mut *doc.ignored,
                locations: &mut *doc.locations,
            };
            if !root.is(NS_SSV, "ParameterSet") {
                return ssv.invalid(
                    &root,
                    format!("the root element is not ssv:ParameterSet (namespace {NS_SSV})"),
                );
            }
            read_parameter_set(&mut ssv, &root)?
        }
    };
    Ok(ParameterBinding {
        source,
        parameter_set,
    })
}

fn read_parameter_set(doc: &mut Doc<'_>, el: &Element) -> Result<ParameterSet, SspError> {
    doc.once(
        el,
        &[
            (NS_SSV, "Enumerations"),
            (NS_SSV, "Units"),
            (NS_SSV, "Parameters"),
            (NS_SSV, "Annotations"),
        ],
    )?;
    let mut set = ParameterSet {
        name: doc.name(el, "name")?.to_owned(),
        version: doc.req(el, "version")?.to_owned(),
        parameters: Vec::new(),
    };
    let mut seen_parameters = false;
    for child in &el.children {
        match qualified(child) {
            (Some(NS_SSV), "Parameters") if !seen_parameters => {
                seen_parameters = true;
                for p in &child.children {
                    if !p.is(NS_SSV, "Parameter") {
                        return doc.unexpected(child, p);
                    }
                    set.parameters.push(read_parameter(doc, p)?);
                }
            }
            (Some(NS_SSV), "Units") => {
                doc.ignore(child, "unit definitions (no conversion is made)")
            }
            (Some(NS_SSV), "Enumerations") => doc.ignore(
                child,
                "enumeration definitions (Enumeration parameters are refused)",
            ),
            (Some(NS_SSV), "Annotations") => doc.ignore_annotations(child),
            _ => return doc.unexpected(el, child),
        }
    }
    if !seen_parameters {
        return doc.invalid(el, "the parameter set has no ssv:Parameters");
    }
    Ok(set)
}

fn read_parameter(doc: &mut Doc<'_>, el: &Element) -> Result<Parameter, SspError> {
    let name = doc.name(el, "name")?.to_owned();
    doc.once(el, &[(NS_SSV, "Annotations")])?;
    let at = doc.location(el);
    if let Some(list) = doc
        .locations
        .parameters
        .last_mut()
        .and_then(|bindings| bindings.last_mut())
    {
        list.push(at);
    }
    let mut value = None;
    for child in &el.children {
        let v = match qualified(child) {
            (Some(NS_SSV), "Real") => {
                let text = doc.req(child, "value")?;
                let v = parse_double(text)
                    .ok_or_else(|| doc.invalid_value(child, "value", text, "an xs:double"))?;
                let unit = child.attribute("unit").map(str::to_owned);
                if let Some(u) = &unit {
                    doc.ignore(
                        child,
                        format!(
                            "unit {u:?} of the value (applied as it stands, without conversion)"
                        ),
                    );
                }
                ParameterValue::Real { value: v, unit }
            }
            (Some(NS_SSV), "Integer") => {
                let text = doc.req(child, "value")?;
                ParameterValue::Integer(
                    text.trim()
                        .parse()
                        .map_err(|_| doc.invalid_value(child, "value", text, "an xs:int"))?,
                )
            }
            (Some(NS_SSV), "Boolean") => {
                let text = doc.req(child, "value")?;
                ParameterValue::Boolean(
                    parse_boolean(text)
                        .ok_or_else(|| doc.invalid_value(child, "value", text, "an xs:boolean"))?,
                )
            }
            (Some(NS_SSV), "String") => ParameterValue::String(doc.req(child, "value")?.to_owned()),
            (Some(NS_SSV), "Enumeration") => return doc.refuse(child, Refusal::Enumeration),
            (Some(NS_SSV), "Binary") => return doc.refuse(child, Refusal::Binary),
            (Some(NS_SSV), "Annotations") => {
                doc.ignore_annotations(child);
                continue;
            }
            _ => return doc.unexpected(el, child),
        };
        if value.is_some() {
            return doc.invalid(child, "a second value of the parameter");
        }
        value = Some(v);
    }
    match value {
        Some(value) => Ok(Parameter { name, value }),
        None => doc.invalid(
            el,
            "the parameter has no value (ssv:Real, ssv:Integer, ssv:Boolean or ssv:String)",
        ),
    }
}
