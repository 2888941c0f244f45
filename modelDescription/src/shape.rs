//! The shape of a model description against the FMI 2.0 schema, checked on the element tree
//! before the typed pass: an element the schema allows once and that appears twice is a
//! [`ReadError::Repeated`]; an attribute or a child element the schema does not define where
//! it appears is a [`ReadWarning`] (the typed pass ignores it, so a misspelt optional
//! attribute silently takes its default).
//!
//! Not warned about: attributes with a namespace prefix (`xmlns:xsi`, `xsi:*`), the
//! attributes of `VendorAnnotations` and `Tool`, and anything inside a `Tool` element, which
//! the standard leaves to the tool.

use xml_base::Element;

use crate::read::{ReadError, ReadWarning};

/// What the schema allows on one element.
pub(crate) struct Spec {
    /// Attributes defined by FMI 2.0; `None` accepts any.
    pub(crate) attributes: Option<&'static [&'static str]>,
    /// Child elements defined by FMI 2.0; `None` accepts any (and checks nothing below).
    pub(crate) children: Option<&'static [Child]>,
}

pub(crate) struct Child {
    name: &'static str,
    /// At most one such child.
    once: bool,
    spec: &'static Spec,
}

pub(crate) const fn once(name: &'static str, spec: &'static Spec) -> Child {
    Child {
        name,
        once: true,
        spec,
    }
}

pub(crate) const fn many(name: &'static str, spec: &'static Spec) -> Child {
    Child {
        name,
        once: false,
        spec,
    }
}

pub(crate) const fn leaf(attributes: &'static [&'static str]) -> Spec {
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

pub(crate) static UNIT_DEFINITIONS: Spec = Spec {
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

pub(crate) static LOG_CATEGORIES: Spec = Spec {
    attributes: Some(&[]),
    children: Some(&[many("Category", &CATEGORY)]),
};

static CATEGORY: Spec = leaf(&["name", "description"]);

static DEFAULT_EXPERIMENT: Spec = leaf(&["startTime", "stopTime", "tolerance", "stepSize"]);

/// `VendorAnnotations` and a variable's `Annotations`: a list of `Tool`s.
pub(crate) static ANNOTATIONS: Spec = Spec {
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
    check_against(root, &ROOT, "FMI 2.0", warnings)
}

/// Checks the tree under a root element against `spec`, the schema of `version` (`FMI 2.0`,
/// `FMI 3.0`, which the warnings name).
pub(crate) fn check_against(
    root: &Element,
    spec: &Spec,
    version: &str,
    warnings: &mut Vec<ReadWarning>,
) -> Result<(), ReadError> {
    check_element(root, spec, &format!("<{}>", root.name), version, warnings)
}

/// How an element is named in a warning: `<Real> of ScalarVariable "x"`.
fn label(el: &Element, parent: &str) -> String {
    let named = matches!(
        el.name.as_str(),
        "ScalarVariable"
            | "SimpleType"
            | "Unit"
            | "Category"
            | "Item"
            | "DisplayUnit"
            | "Float32"
            | "Float64"
            | "Int8"
            | "UInt8"
            | "Int16"
            | "UInt16"
            | "Int32"
            | "UInt32"
            | "Int64"
            | "UInt64"
            | "Boolean"
            | "String"
            | "Binary"
            | "Enumeration"
            | "Clock"
            | "EnumerationType"
            | "Float64Type"
            | "Float32Type"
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
    version: &str,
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
                message: format!("{what} has no attribute {key} in {version}; it is ignored{hint}"),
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
                    "<{}> is not an element of {what} in {version}; it is ignored{hint}",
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
        check_element(child, known.spec, &label(child, what), version, warnings)?;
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
    use crate::read::test_support::*;
    use crate::test_support::rich_model;
    use crate::ModelDescription;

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

    #[test]
    fn a_second_singleton_element_is_refused_with_both_lines() {
        for name in [
            "CoSimulation modelIdentifier=\"m\"",
            "ModelExchange modelIdentifier=\"m\"",
            "UnitDefinitions",
            "TypeDefinitions",
            "LogCategories",
            "DefaultExperiment",
            "VendorAnnotations",
            "ModelVariables",
            "ModelStructure",
        ] {
            let element = format!("<{name}/>");
            let m = read_err(&with_children(&[&element, "<!-- between -->", &element]));
            let tag = name.split(' ').next().unwrap();
            assert_contains_all(
                &m,
                &[
                    "line 4",
                    &format!("second <{tag}> in <fmiModelDescription>"),
                    "first is on line 2",
                ],
            );
        }
        let m = read_err(&with_children(&[
            "<ModelStructure><Outputs/><InitialUnknowns/>",
            "<Outputs/></ModelStructure>",
        ]));
        assert_contains_all(&m, &["line 3", "second <Outputs> in <ModelStructure>"]);
        let m = read_err(&with_children(&[
            "<UnitDefinitions><Unit name=\"N\"><BaseUnit kg=\"1\"/>",
            "<BaseUnit m=\"1\"/></Unit></UnitDefinitions>",
        ]));
        assert_contains_all(&m, &["line 3", "second <BaseUnit> in <Unit>"]);
        let m = read_err(&with_variable(
            "<ScalarVariable name=\"s\" valueReference=\"1\"><Real/><Annotations/><Annotations/></ScalarVariable>",
        ));
        assert_contains_all(&m, &["second <Annotations> in <ScalarVariable>"]);
        // Repeatable elements stay repeatable.
        let md = ModelDescription::from_xml(&with_children(&[
            "<LogCategories><Category name=\"a\"/><Category name=\"b\"/></LogCategories>",
            "<VendorAnnotations><Tool name=\"x\"/><Tool name=\"y\"/></VendorAnnotations>",
        ]))
        .unwrap();
        assert_eq!(md.log_categories.len(), 2);
    }

    #[test]
    fn misspelt_attributes_warn_with_element_line_and_suggestion() {
        let xml = with_children(&[
            "<CoSimulation modelIdentifier=\"m\"",
            "  canHandleVariableCommunicationStepSise=\"true\"/>",
        ]);
        let (md, warnings) = ModelDescription::from_xml_with_warnings(&xml).unwrap();
        assert!(
            !md.co_simulation
                .unwrap()
                .can_handle_variable_communication_step_size
        );
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert_eq!(warnings[0].line, 2);
        assert_contains_all(
            &warnings[0].to_string(),
            &[
                "line 2",
                "<CoSimulation>",
                "canHandleVariableCommunicationStepSise",
                "did you mean canHandleVariableCommunicationStepSize?",
            ],
        );
        let w = read_warnings(&with_variable(
            "<ScalarVariable name=\"s\" valueReference=\"1\" causalty=\"output\"><Real strat=\"1\"/></ScalarVariable>",
        ));
        assert_eq!(w.len(), 2, "{w:?}");
        assert_contains_all(
            &w[0],
            &["line 5", "ScalarVariable \"s\"", "causalty", "causality?"],
        );
        assert_contains_all(
            &w[1],
            &["<Real> of ScalarVariable \"s\"", "strat", "start?"],
        );
        let w = read_warnings(&with_children(&["<DefaultExperiment stoptime=\"1\"/>"]));
        assert_contains_all(&w[0], &["<DefaultExperiment>", "stoptime", "stopTime?"]);
        // A misspelt element is warned about too.
        let w = read_warnings(&with_children(&["<ModelVariable/>"]));
        assert_contains_all(
            &w[0],
            &[
                "line 2",
                "<ModelVariable>",
                "<fmiModelDescription>",
                "<ModelVariables>?",
            ],
        );
    }

    #[test]
    fn attributes_the_standard_defines_and_vendor_content_do_not_warn() {
        let xml = r#"<fmiModelDescription xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="fmi2ModelDescription.xsd" fmiVersion="2.0" modelName="m"
    guid="g" description="d" author="a" version="1" copyright="c" license="l"
    generationTool="t" generationDateAndTime="2020-01-01T00:00:00Z"
    variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="m" needsExecutionTool="false" completedIntegratorStepNotNeeded="true"
      canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false"
      canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false">
    <SourceFiles><File name="a.c"/></SourceFiles>
  </ModelExchange>
  <CoSimulation modelIdentifier="m" needsExecutionTool="false"
      canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false"
      maxOutputDerivativeOrder="0" canRunAsynchronuously="false"
      canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false"
      canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="rad"><BaseUnit kg="0" m="0" s="0" A="0" K="0" mol="0" cd="0" rad="1" factor="1" offset="0"/>
      <DisplayUnit name="deg" factor="57.29577951308232" offset="0"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="A" description="d"><Real quantity="q" unit="rad" displayUnit="deg"
        relativeQuantity="false" min="0" max="1" nominal="1" unbounded="false"/></SimpleType>
    <SimpleType name="I"><Integer quantity="q" min="0" max="1"/></SimpleType>
    <SimpleType name="B"><Boolean/></SimpleType>
    <SimpleType name="S"><String/></SimpleType>
    <SimpleType name="E"><Enumeration quantity="q"><Item name="a" value="1" description="d"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <LogCategories><Category name="c" description="d"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" tolerance="1e-6" stepSize="0.1"/>
  <VendorAnnotations myFlag="1">
    <Tool name="t" version="3"><Anything at="all"><Deep/></Anything></Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="r" valueReference="0" description="d" causality="local"
        variability="continuous" initial="exact" canHandleMultipleSetPerTimeInstant="false">
      <Real declaredType="A" quantity="q" unit="rad" displayUnit="deg" relativeQuantity="false"
          min="0" max="1" nominal="1" unbounded="false" start="0" derivative="1" reinit="false"/>
      <Annotations><Tool name="t" x="y"><z w="v"/></Tool></Annotations>
    </ScalarVariable>
    <ScalarVariable name="i" valueReference="1"><Integer declaredType="I" quantity="q" min="0" max="1" start="0"/></ScalarVariable>
    <ScalarVariable name="b" valueReference="2"><Boolean declaredType="B" start="true"/></ScalarVariable>
    <ScalarVariable name="s" valueReference="3"><String declaredType="S" start="x"/></ScalarVariable>
    <ScalarVariable name="e" valueReference="4"><Enumeration declaredType="E" quantity="q" min="1" max="1" start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs/>
    <Derivatives><Unknown index="1" dependencies="" dependenciesKind=""/></Derivatives>
    <InitialUnknowns/>
  </ModelStructure>
</fmiModelDescription>"#;
        assert_eq!(read_warnings(xml), Vec::<String>::new());
        assert_eq!(read_warnings(THIRD_PARTY).len(), 1);
        assert_eq!(read_warnings(&rich_model().to_xml()), Vec::<String>::new());
    }
}
