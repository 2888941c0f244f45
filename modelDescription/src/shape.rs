//! The shape of a model description against the FMI 2.0 schema, checked on the element tree
//! before the typed pass: an element the schema allows once and that appears twice is a
//! [`ReadError::Repeated`]; an attribute or a child element the schema does not define where
//! it appears is a [`ReadWarning`] (the typed pass ignores it, so a misspelt optional
//! attribute silently takes its default).
//!
//! Not warned about: attributes with a namespace prefix (`xmlns:xsi`, `xsi:*`), the
//! attributes of `VendorAnnotations` and `Tool`, and anything inside a `Tool` element, which
//! the standard leaves to the tool.

use crate::read::{Element, ReadError, ReadWarning};

/// What the schema allows on one element.
struct Spec {
    /// Attributes defined by FMI 2.0; `None` accepts any.
    attributes: Option<&'static [&'static str]>,
    /// Child elements defined by FMI 2.0; `None` accepts any (and checks nothing below).
    children: Option<&'static [Child]>,
}

struct Child {
    name: &'static str,
    /// At most one such child.
    once: bool,
    spec: &'static Spec,
}

const fn once(name: &'static str, spec: &'static Spec) -> Child {
    Child {
        name,
        once: true,
        spec,
    }
}

const fn many(name: &'static str, spec: &'static Spec) -> Child {
    Child {
        name,
        once: false,
        spec,
    }
}

const fn leaf(attributes: &'static [&'static str]) -> Spec {
    Spec {
        attributes: Some(attributes),
        children: Some(&[]),
    }
}

static ROOT: Spec = Spec {
    attributes: Some(&[
        "fmiVersion",
        "modelName",
        "guid",
        "description",
        "author",
        "version",
        "copyright",
        "license",
        "generationTool",
        "generationDateAndTime",
        "variableNamingConvention",
        "numberOfEventIndicators",
    ]),
    children: Some(&[
        once("ModelExchange", &MODEL_EXCHANGE),
        once("CoSimulation", &CO_SIMULATION),
        once("UnitDefinitions", &UNIT_DEFINITIONS),
        once("TypeDefinitions", &TYPE_DEFINITIONS),
        once("LogCategories", &LOG_CATEGORIES),
        once("DefaultExperiment", &DEFAULT_EXPERIMENT),
        once("VendorAnnotations", &ANNOTATIONS),
        once("ModelVariables", &MODEL_VARIABLES),
        once("ModelStructure", &MODEL_STRUCTURE),
    ]),
};

static MODEL_EXCHANGE: Spec = Spec {
    attributes: Some(&[
        "modelIdentifier",
        "needsExecutionTool",
        "completedIntegratorStepNotNeeded",
        "canBeInstantiatedOnlyOncePerProcess",
        "canNotUseMemoryManagementFunctions",
        "canGetAndSetFMUstate",
        "canSerializeFMUstate",
        "providesDirectionalDerivative",
    ]),
    children: Some(&[once("SourceFiles", &SOURCE_FILES)]),
};

static CO_SIMULATION: Spec = Spec {
    attributes: Some(&[
        "modelIdentifier",
        "needsExecutionTool",
        "canHandleVariableCommunicationStepSize",
        "canInterpolateInputs",
        "maxOutputDerivativeOrder",
        // The misspelling is the standard's attribute name.
        "canRunAsynchronuously",
        "canBeInstantiatedOnlyOncePerProcess",
        "canNotUseMemoryManagementFunctions",
        "canGetAndSetFMUstate",
        "canSerializeFMUstate",
        "providesDirectionalDerivative",
    ]),
    children: Some(&[once("SourceFiles", &SOURCE_FILES)]),
};

static SOURCE_FILES: Spec = Spec {
    attributes: Some(&[]),
    children: Some(&[many("File", &FILE)]),
};

static FILE: Spec = leaf(&["name"]);

static UNIT_DEFINITIONS: Spec = Spec {
    attributes: Some(&[]),
    children: Some(&[many("Unit", &UNIT)]),
};

static UNIT: Spec = Spec {
    attributes: Some(&["name"]),
    children: Some(&[
        once("BaseUnit", &BASE_UNIT),
        many("DisplayUnit", &DISPLAY_UNIT),
    ]),
};

static BASE_UNIT: Spec = leaf(&[
    "kg", "m", "s", "A", "K", "mol", "cd", "rad", "factor", "offset",
]);

static DISPLAY_UNIT: Spec = leaf(&["name", "factor", "offset"]);

static TYPE_DEFINITIONS: Spec = Spec {
    attributes: Some(&[]),
    children: Some(&[many("SimpleType", &SIMPLE_TYPE)]),
};

static SIMPLE_TYPE: Spec = Spec {
    attributes: Some(&["name", "description"]),
    children: Some(&[
        once("Real", &TYPE_REAL),
        once("Integer", &TYPE_INTEGER),
        once("Boolean", &EMPTY),
        once("String", &EMPTY),
        once("Enumeration", &TYPE_ENUMERATION),
    ]),
};

static TYPE_REAL: Spec = leaf(&[
    "quantity",
    "unit",
    "displayUnit",
    "relativeQuantity",
    "min",
    "max",
    "nominal",
    "unbounded",
]);

static TYPE_INTEGER: Spec = leaf(&["quantity", "min", "max"]);

static TYPE_ENUMERATION: Spec = Spec {
    attributes: Some(&["quantity"]),
    children: Some(&[many("Item", &ITEM)]),
};

static ITEM: Spec = leaf(&["name", "value", "description"]);

static EMPTY: Spec = leaf(&[]);

static LOG_CATEGORIES: Spec = Spec {
    attributes: Some(&[]),
    children: Some(&[many("Category", &CATEGORY)]),
};

static CATEGORY: Spec = leaf(&["name", "description"]);

static DEFAULT_EXPERIMENT: Spec = leaf(&["startTime", "stopTime", "tolerance", "stepSize"]);

/// `VendorAnnotations` and a variable's `Annotations`: a list of `Tool`s.
static ANNOTATIONS: Spec = Spec {
    attributes: None,
    children: Some(&[many("Tool", &TOOL)]),
};

static TOOL: Spec = Spec {
    attributes: None,
    children: None,
};

static MODEL_VARIABLES: Spec = Spec {
    attributes: Some(&[]),
    children: Some(&[many("ScalarVariable", &SCALAR_VARIABLE)]),
};

static SCALAR_VARIABLE: Spec = Spec {
    attributes: Some(&[
        "name",
        "valueReference",
        "description",
        "causality",
        "variability",
        "initial",
        "canHandleMultipleSetPerTimeInstant",
    ]),
    children: Some(&[
        once("Real", &VAR_REAL),
        once("Integer", &VAR_INTEGER),
        once("Boolean", &VAR_BOOLEAN),
        once("String", &VAR_STRING),
        once("Enumeration", &VAR_ENUMERATION),
        once("Annotations", &ANNOTATIONS),
    ]),
};

static VAR_REAL: Spec = leaf(&[
    "declaredType",
    "quantity",
    "unit",
    "displayUnit",
    "relativeQuantity",
    "min",
    "max",
    "nominal",
    "unbounded",
    "start",
    "derivative",
    "reinit",
]);

static VAR_INTEGER: Spec = leaf(&["declaredType", "quantity", "min", "max", "start"]);

static VAR_BOOLEAN: Spec = leaf(&["declaredType", "start"]);

static VAR_STRING: Spec = leaf(&["declaredType", "start"]);

static VAR_ENUMERATION: Spec = leaf(&["declaredType", "quantity", "min", "max", "start"]);

static MODEL_STRUCTURE: Spec = Spec {
    attributes: Some(&[]),
    children: Some(&[
        once("Outputs", &UNKNOWNS),
        once("Derivatives", &UNKNOWNS),
        once("InitialUnknowns", &UNKNOWNS),
    ]),
};

static UNKNOWNS: Spec = Spec {
    attributes: Some(&[]),
    children: Some(&[many("Unknown", &UNKNOWN)]),
};

static UNKNOWN: Spec = leaf(&["index", "dependencies", "dependenciesKind"]);

/// Checks the tree under an `fmiModelDescription` root (another root is left to the typed
/// pass, which names it).
pub(crate) fn check(root: &Element, warnings: &mut Vec<ReadWarning>) -> Result<(), ReadError> {
    if root.name != "fmiModelDescription" {
        return Ok(());
    }
    check_element(root, &ROOT, &format!("<{}>", root.name), warnings)
}

/// How an element is named in a warning: `<Real> of ScalarVariable "x"`.
fn label(el: &Element, parent: &str) -> String {
    let named = matches!(
        el.name.as_str(),
        "ScalarVariable" | "SimpleType" | "Unit" | "Category" | "Item" | "DisplayUnit"
    );
    match el.attributes.iter().find(|(k, _)| k == "name") {
        Some((_, name)) if named => format!("{} \"{name}\"", el.name),
        _ if parent.contains('"') => format!("<{}> of {parent}", el.name),
        _ => format!("<{}>", el.name),
    }
}

fn check_element(
    el: &Element,
    spec: &Spec,
    what: &str,
    warnings: &mut Vec<ReadWarning>,
) -> Result<(), ReadError> {
    if let Some(known) = spec.attributes {
        for (key, _) in &el.attributes {
            if key.contains(':') || key == "xmlns" || known.contains(&key.as_str()) {
                continue;
            }
            let hint = match closest(key, known) {
                Some(name) => format!(" (did you mean {name}?)"),
                None => String::new(),
            };
            warnings.push(ReadWarning {
                line: el.line,
                message: format!("{what} has no attribute {key} in FMI 2.0; it is ignored{hint}"),
            });
        }
    }
    let Some(children) = spec.children else {
        return Ok(());
    };
    let mut first_seen: Vec<(&str, usize)> = Vec::new();
    for child in &el.children {
        let Some(known) = children.iter().find(|c| c.name == child.name) else {
            let names: Vec<&str> = children.iter().map(|c| c.name).collect();
            let hint = match closest(&child.name, &names) {
                Some(name) => format!(" (did you mean <{name}>?)"),
                None => String::new(),
            };
            warnings.push(ReadWarning {
                line: child.line,
                message: format!(
                    "<{}> is not an element of {what} in FMI 2.0; it is ignored{hint}",
                    child.name
                ),
            });
            continue;
        };
        if known.once {
            if let Some(&(_, first_line)) = first_seen.iter().find(|(n, _)| *n == known.name) {
                return Err(ReadError::Repeated {
                    line: child.line,
                    element: child.name.clone(),
                    parent: el.name.clone(),
                    first_line,
                });
            }
            first_seen.push((known.name, child.line));
        }
        check_element(child, known.spec, &label(child, what), warnings)?;
    }
    Ok(())
}

/// The defined name closest to a misspelt one: at most a third of its letters off, or the
/// same but for case.
fn closest<'a>(name: &str, known: &[&'a str]) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    known
        .iter()
        .map(|k| (edit_distance(&name.to_lowercase(), &k.to_lowercase()), *k))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, _)| d)
        .map(|(_, k)| k)
}

/// Edit distance over characters, counting an insertion, a deletion, a substitution or a
/// swap of neighbours as one edit (optimal string alignment).
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut before: Vec<usize> = vec![0; b.len() + 1];
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    let mut current = vec![0; b.len() + 1];
    for i in 0..a.len() {
        current[0] = i + 1;
        for j in 0..b.len() {
            let mut d = (previous[j] + usize::from(a[i] != b[j]))
                .min(previous[j + 1] + 1)
                .min(current[j] + 1);
            if i > 0 && j > 0 && a[i] == b[j - 1] && a[i - 1] == b[j] {
                d = d.min(before[j - 1] + 1);
            }
            current[j + 1] = d;
        }
        std::mem::swap(&mut before, &mut previous);
        std::mem::swap(&mut previous, &mut current);
    }
    previous[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_single_edits() {
        assert_eq!(edit_distance("", ""), 0);
        assert_eq!(edit_distance("abc", "abc"), 0);
        assert_eq!(edit_distance("abc", "abd"), 1);
        assert_eq!(edit_distance("abc", "ab"), 1);
        assert_eq!(edit_distance("ab", "ba"), 1);
        assert_eq!(edit_distance("strat", "start"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn closest_finds_misspellings_only() {
        let known = ["startTime", "stopTime", "stepSize", "tolerance"];
        assert_eq!(closest("stopTim", &known), Some("stopTime"));
        assert_eq!(closest("StepSize", &known), Some("stepSize"));
        assert_eq!(closest("vendorFlag", &known), None);
    }
}
