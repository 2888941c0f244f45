//! Reader of `modelDescription.xml` files from any FMI 2.0 exporter.
//!
//! The reader works in two passes: the text is first read into `xml_base`'s element tree
//! (names as written, unescaped and normalised attributes, children, line numbers), which the
//! typed passes then turn into the model, one module per part of the file (the header, the
//! definitions, the variables, the structure). The tree makes the typed passes independent of
//! element order and lets them skip whatever they do not model (Annotations,
//! VendorAnnotations, DisplayUnit, SourceFiles, attributes such as `reinit` or `quantity` of a
//! variable) without tracking nesting depth by hand. Numbers and booleans are read as XML
//! Schema spells them (`xml_base::xs`): `INF`, `-INF` and `NaN`, never `inf` or `nan`.
//!
//! It is tolerant where the standard leaves room or other exporters are sloppy: absent
//! optional attributes take the standard's defaults (causality `local`, variability
//! `continuous`, CoSimulation flags `false`, `maxOutputDerivativeOrder` 0, BaseUnit factor 1
//! and offset 0), absent optional elements are empty. It is strict where guessing would hand
//! an importer wrong data: a missing required attribute, a value that does not parse, an
//! unknown enumeration string or a variable without a type element is a [`ReadError`] that
//! names the element (with its line), the attribute and the offending text. Rules of the
//! standard beyond the shape of the data are checked by
//! [`ModelDescription::validate`](crate::ModelDescription::validate), not here.
//!
//! Hostile or broken input is refused with the line it is on: a character XML 1.0 forbids
//! (NUL, most C0 controls), elements nested more than [`MAX_DEPTH`] deep, text or CDATA
//! between elements (allowed only inside the content of a vendor `Tool`), and a second
//! occurrence of an element the schema allows once (CoSimulation, ModelVariables,
//! ModelStructure, DefaultExperiment, UnitDefinitions, Outputs, BaseUnit, ...). Entities a
//! DOCTYPE declares are never expanded. Attributes and elements FMI 2.0 does not define
//! where they appear (a misspelt `canHandleVariableCommunicationStepSize`) are ignored but

pub(crate) mod context;
mod definitions;
pub(crate) mod header;
mod structure;
#[cfg(test)]
pub(crate) mod test_support;
mod variables;

use xml_base::quick_xml;
use xml_base::{Element, Options, TextPolicy, TreeError, TreeErrorKind};

use crate::ModelDescription;

/// Error reading a modelDescription.xml. Each variant names where the problem is: the
/// element (for a ScalarVariable its name or position, always the line) and, for attribute
/// problems, the attribute and the offending text.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The text is not well-formed XML.
    #[error("modelDescription.xml line {line}: not well-formed XML: {source}")]
    Xml {
        line: usize,
        #[source]
        source: quick_xml::Error,
    },
    /// The text is not well-formed XML (a structural defect found outside quick-xml).
    #[error("modelDescription.xml line {line}: not well-formed XML: {message}")]
    Malformed { line: usize, message: String },
    /// A character XML 1.0 does not allow anywhere in a document (NUL, the C0 controls but
    /// tab, line feed and carriage return, U+FFFE, U+FFFF).
    #[error("modelDescription.xml line {line}: character U+{code:04X} is not allowed in XML")]
    ForbiddenCharacter { line: usize, code: u32 },
    /// Elements nest deeper than [`MAX_DEPTH`].
    #[error("modelDescription.xml line {line}: elements nest more than {limit} deep")]
    TooDeep { line: usize, limit: usize },
    /// Character data where FMI 2.0 allows only elements (everywhere but inside the
    /// content of a vendor `Tool` element).
    #[error(
        "modelDescription.xml line {line}: text {text:?} {place}, where only elements are allowed"
    )]
    Text {
        line: usize,
        /// The text (its first characters for a long one).
        text: String,
        /// `inside <Parent>` or `outside the root element`.
        place: String,
    },
    /// A second occurrence of an element FMI 2.0 allows once in its parent.
    #[error("modelDescription.xml line {line}: a second <{element}> in <{parent}> (the first is on line {first_line}); the schema allows one")]
    Repeated {
        line: usize,
        element: String,
        parent: String,
        first_line: usize,
    },
    /// The root element is not `fmiModelDescription`.
    #[error("modelDescription.xml line {line}: the root element is <{found}>, expected <fmiModelDescription>")]
    WrongRoot { line: usize, found: String },
    /// `fmiVersion` is neither FMI 2.0 nor FMI 3.0 (FMI 3.0 only where the caller reads both,
    /// [`crate::AnyModelDescription::from_xml`]).
    #[error("modelDescription.xml: fmiVersion=\"{found}\" is not {expected}")]
    UnsupportedVersion {
        found: String,
        /// What the reader takes: `FMI 2.0 (expected "2.0")`.
        expected: &'static str,
    },
    /// Something of FMI 3.0 this importer cannot run: no co-simulation interface, a clock.
    #[error("modelDescription.xml line {line}: {what}")]
    Unsupported { line: usize, what: String },
    /// A required attribute is absent.
    #[error("modelDescription.xml: {element}: required attribute {attribute} is missing")]
    MissingAttribute {
        element: String,
        attribute: &'static str,
    },
    /// An attribute's text is not a value of its type.
    #[error("modelDescription.xml: {element}: {attribute}=\"{value}\" is not {expected}")]
    InvalidValue {
        element: String,
        attribute: &'static str,
        value: String,
        expected: &'static str,
    },
    /// A ScalarVariable or SimpleType has none of the type elements.
    #[error("modelDescription.xml: {element} has no type element (Real, Integer, Boolean, String or Enumeration)")]
    MissingTypeElement { element: String },
    /// A ScalarVariable or SimpleType has more than one type element.
    #[error(
        "modelDescription.xml: {element} has more than one type element (<{first}> and <{second}>)"
    )]
    SeveralTypeElements {
        element: String,
        first: String,
        second: String,
    },
}

/// Elements nested deeper than this are refused ([`ReadError::TooDeep`]). A model
/// description needs 7 levels (fmiModelDescription, TypeDefinitions, SimpleType,
/// Enumeration, Item; or ModelVariables, ScalarVariable, Annotations, Tool and vendor
/// content); the bound leaves vendor annotations room and keeps a hostile file from
/// exhausting the stack or memory with nesting.
pub const MAX_DEPTH: usize = 64;

/// Something the reader tolerated but an author probably did not mean: an attribute or an
/// element that FMI 2.0 does not define where it appears (a misspelling falls back to the
/// default). Attributes with a namespace prefix (`xmlns:*`, `xsi:*`) and the content of
/// vendor `Tool` elements are never warned about.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadWarning {
    pub line: usize,
    pub message: String,
}

impl std::fmt::Display for ReadWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "modelDescription.xml line {}: {}",
            self.line, self.message
        )
    }
}

impl ModelDescription {
    /// Reads a modelDescription.xml of FMI 2.0 (see the module documentation for what is
    /// tolerated and what is an error), dropping the warnings of
    /// [`ModelDescription::from_xml_with_warnings`].
    pub fn from_xml(xml: &str) -> Result<Self, ReadError> {
        Self::from_xml_with_warnings(xml).map(|(md, _)| md)
    }

    /// Reads a modelDescription.xml and lists the attributes and elements FMI 2.0 does not
    /// define where they appear, which the reader ignored.
    pub fn from_xml_with_warnings(xml: &str) -> Result<(Self, Vec<ReadWarning>), ReadError> {
        let root = xml_base::parse(xml, &TREE).map_err(tree_error)?;
        Self::from_tree(&root)
    }

    pub(crate) fn from_tree(root: &Element) -> Result<(Self, Vec<ReadWarning>), ReadError> {
        let mut warnings = Vec::new();
        crate::shape::check(root, &mut warnings)?;
        let md = header::model_description(root)?;
        cut_warnings(&mut warnings);
        Ok((md, warnings))
    }
}

/// Keeps the first [`MAX_WARNINGS`] warnings and one that counts the rest.
pub(crate) fn cut_warnings(warnings: &mut Vec<ReadWarning>) {
    if warnings.len() > MAX_WARNINGS {
        let more = warnings.len() - MAX_WARNINGS;
        let line = warnings[MAX_WARNINGS].line;
        warnings.truncate(MAX_WARNINGS);
        warnings.push(ReadWarning {
            line,
            message: format!("{more} more warnings from this line on are not listed"),
        });
    }
}

/// At most this many [`ReadWarning`]s are listed, then one that counts the rest: a file
/// full of unknown attributes must not flood the output.
const MAX_WARNINGS: usize = 50;

/// How a model description becomes a tree: FMI 2.0 has no namespaces, so names are matched as
/// written; hostile input is refused (see the module documentation).
pub(crate) const TREE: Options = Options {
    namespaces: false,
    max_depth: Some(MAX_DEPTH),
    forbid_characters: true,
    text: TextPolicy::ElementsOnly {
        allowed: inside_tool_content,
    },
};

/// The reader's error for what the tree builder refused: quick-xml's errors stay quick-xml's,
/// the other defects of well-formedness are [`ReadError::Malformed`].
pub(crate) fn tree_error(e: TreeError) -> ReadError {
    let line = e.line;
    match e.kind {
        TreeErrorKind::Syntax(source) | TreeErrorKind::AttributeValue { source, .. } => {
            ReadError::Xml { line, source }
        }
        TreeErrorKind::Attribute { source, .. } => ReadError::Xml {
            line,
            source: source.into(),
        },
        TreeErrorKind::ForbiddenCharacter { code } => ReadError::ForbiddenCharacter { line, code },
        TreeErrorKind::TooDeep { limit } => ReadError::TooDeep { line, limit },
        TreeErrorKind::Text { text, place } => ReadError::Text {
            line,
            text,
            place: place.to_string(),
        },
        other => ReadError::Malformed {
            line,
            message: other.to_string(),
        },
    }
}

/// Whether the innermost open element is inside the content of a vendor `Tool` element (below
/// `VendorAnnotations` or a variable's `Annotations`), the only place FMI 2.0 leaves text to.
fn inside_tool_content(stack: &[Element]) -> bool {
    let Some((_, ancestors)) = stack.split_last() else {
        return false;
    };
    ancestors.iter().enumerate().any(|(i, el)| {
        el.name == "Tool"
            && i > 0
            && matches!(
                stack[i - 1].name.as_str(),
                "VendorAnnotations" | "Annotations"
            )
    })
}

#[cfg(test)]
mod tests {
    use super::test_support::*;
    use super::*;
    use crate::test_support::{minimal_model, rich_model};
    use crate::{
        BaseUnit, Causality, CoSimulation, ModelStructure, Severity, SimpleType, SimpleTypeKind,
        Unit, Unknown, Variability, VariableType,
    };

    #[test]
    fn round_trip_is_lossless() {
        let mut md = rich_model();
        // displayUnit is carried although its DisplayUnit definition is not modelled.
        if let VariableType::Real { display_unit, .. } = &mut md.model_variables[1].ty {
            *display_unit = Some("kN.m/rad".into());
        }
        let xml = md.to_xml();
        let back = ModelDescription::from_xml(&xml).unwrap();
        assert_eq!(back, md);
        assert_eq!(back.to_xml(), xml);
    }

    #[test]
    fn round_trip_of_minimal_model_is_lossless() {
        let md = minimal_model();
        assert_eq!(ModelDescription::from_xml(&md.to_xml()).unwrap(), md);
    }

    #[test]
    fn round_trip_keeps_float_bits() {
        let mut md = rich_model();
        let values = [
            1e-3,
            0.15915494309189535,
            -0.0,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            1.0 / 3.0,
            123_456_789.123_456_79,
        ];
        for x in values {
            if let VariableType::Real { start, .. } = &mut md.model_variables[2].ty {
                *start = Some(x);
            }
            let back = ModelDescription::from_xml(&md.to_xml()).unwrap();
            let VariableType::Real { start: Some(y), .. } = back.model_variables[2].ty else {
                panic!("start lost for {x}");
            };
            assert_eq!(y.to_bits(), x.to_bits(), "{x}");
        }
    }

    #[test]
    fn third_party_file_reads_into_the_expected_model() {
        let md = ModelDescription::from_xml(THIRD_PARTY).unwrap();
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(md.model_name, "Vendor.Model");
        assert_eq!(md.guid, "{abc}");
        assert_eq!(md.generation_tool.as_deref(), Some("Vendor & Co"));
        assert_eq!(md.description, None);
        assert_eq!(md.number_of_event_indicators, Some(0));
        assert_eq!(md.model_exchange, None);
        assert_eq!(
            md.co_simulation,
            Some(CoSimulation {
                model_identifier: "Vendor_Model".into(),
                can_handle_variable_communication_step_size: true,
                can_get_and_set_fmu_state: true,
                ..CoSimulation::default()
            })
        );
        assert_eq!(
            md.unit_definitions,
            vec![
                Unit {
                    name: "rad".into(),
                    base_unit: Some(BaseUnit {
                        rad: 1,
                        ..BaseUnit::default()
                    }),
                },
                Unit {
                    name: "rpm".into(),
                    base_unit: Some(BaseUnit {
                        rad: 1,
                        s: -1,
                        factor: 0.10471975511965977,
                        ..BaseUnit::default()
                    }),
                },
            ]
        );
        assert_eq!(
            md.type_definitions,
            vec![SimpleType {
                name: "Angle".into(),
                description: None,
                kind: SimpleTypeKind::Real {
                    quantity: Some("Angle".into()),
                    unit: Some("rad".into()),
                    min: None,
                    max: None,
                },
            }]
        );
        assert!(md.log_categories.is_empty());
        assert_eq!(md.default_experiment, None);

        let names: Vec<&str> = md.model_variables.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["u", "y", "z", "p", "plain"]);
        let u = &md.model_variables[0];
        assert_eq!(u.description.as_deref(), Some("in <1>"));
        assert_eq!(u.causality, Causality::Input);
        assert_eq!(u.variability, Variability::Continuous);
        assert_eq!(u.initial, None);
        assert_eq!(u.can_handle_multiple_set_per_time_instant, None);
        assert_eq!(
            u.ty,
            VariableType::Real {
                declared_type: None,
                unit: None,
                display_unit: None,
                min: None,
                max: None,
                nominal: None,
                start: Some(0.0),
                derivative: None,
            }
        );
        let y = &md.model_variables[1];
        assert_eq!(
            y.ty,
            VariableType::Real {
                declared_type: Some("Angle".into()),
                unit: Some("rad".into()),
                display_unit: Some("deg".into()),
                min: None,
                max: None,
                nominal: None,
                start: None,
                derivative: None,
            }
        );
        let p = &md.model_variables[3];
        assert_eq!(p.value_reference, 3);
        assert_eq!(p.causality, Causality::Parameter);
        assert_eq!(p.variability, Variability::Fixed);
        assert_eq!(
            p.ty,
            VariableType::Integer {
                declared_type: None,
                min: None,
                max: None,
                start: Some(4),
            }
        );
        let plain = &md.model_variables[4];
        assert_eq!(plain.causality, Causality::Local);
        assert_eq!(plain.variability, Variability::Continuous);

        assert_eq!(
            md.model_structure,
            ModelStructure {
                outputs: vec![
                    Unknown {
                        index: 2,
                        dependencies: Some(vec![1]),
                        dependencies_kind: Some(vec!["dependent".into()]),
                    },
                    Unknown {
                        index: 3,
                        dependencies: Some(vec![1, 4]),
                        dependencies_kind: None,
                    },
                ],
                derivatives: vec![],
                initial_unknowns: vec![Unknown {
                    index: 2,
                    dependencies: None,
                    dependencies_kind: None,
                }],
            }
        );
    }

    #[test]
    fn third_party_file_with_initial_unknowns_omission_validates_with_warning_only() {
        let md = ModelDescription::from_xml(THIRD_PARTY).unwrap();
        let problems = md.validate();
        assert!(
            problems.iter().all(|p| p.severity == Severity::Warning),
            "{problems:#?}"
        );
        assert!(
            problems
                .iter()
                .any(|p| p.message.contains("InitialUnknowns") && p.message.contains("\"z\"")),
            "{problems:#?}"
        );
    }

    #[test]
    fn malformed_xml_is_reported_with_its_line() {
        let m = read_err("<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<ModelVariables>\n</ModelStructure>\n</fmiModelDescription>");
        assert_contains_all(&m, &["line 3", "not well-formed"]);
        let m = read_err(
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n<ModelVariables>",
        );
        assert_contains_all(&m, &["not well-formed", "<ModelVariables>", "line 2"]);
        let m = read_err(
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"/>\n<Extra/>",
        );
        assert_contains_all(&m, &["line 2", "<Extra>"]);
        let m = read_err(
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"a &bogus; b\" guid=\"g\"/>",
        );
        assert_contains_all(&m, &["line 1", "not well-formed"]);
        let m = read_err("<fmiModelDescription fmiVersion=\"2.0\" fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"/>");
        assert_contains_all(&m, &["line 1", "not well-formed"]);
        let m = read_err("   ");
        assert_contains_all(&m, &["no root element"]);
    }

    #[test]
    fn byte_order_mark_doctype_and_processing_instructions_are_skipped() {
        let xml = "\u{feff}<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!DOCTYPE fmiModelDescription>\n<?tool hint?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"> <!-- c --> \n</fmiModelDescription>";
        let md = ModelDescription::from_xml(xml).unwrap();
        assert_eq!(md.model_name, "m");
        assert!(md.model_variables.is_empty());
        assert_eq!(md.model_structure, ModelStructure::default());
    }

    #[test]
    fn nesting_deeper_than_the_limit_is_refused_with_its_line() {
        // 140 000 levels overflowed the stack in the recursive drop of the element tree.
        let m = read_err(&nested(140_000));
        assert_contains_all(&m, &["line 2", "nest more than 64 deep"]);
        let m = read_err(&nested(MAX_DEPTH + 1));
        assert_contains_all(&m, &["line 2", "more than 64"]);
        // Empty elements count as a level too.
        let mut xml = nested(MAX_DEPTH);
        xml.insert_str(xml.find("</a>").unwrap(), "<b/>");
        assert_contains_all(&read_err(&xml), &["more than 64"]);
        // At the limit, the document reads (the unknown element only warns).
        let (_, warnings) = ModelDescription::from_xml_with_warnings(&nested(MAX_DEPTH)).unwrap();
        assert_eq!(warnings.len(), 1, "{warnings:?}");
    }

    #[test]
    fn text_between_elements_is_refused_with_its_line() {
        let m = read_err(&with_children(&[
            "<ModelVariables>",
            "oops",
            "</ModelVariables>",
        ]));
        assert_contains_all(&m, &["line 3", "\"oops\"", "inside <ModelVariables>"]);
        let m = read_err(&with_children(&["<![CDATA[data]]>"]));
        assert_contains_all(&m, &["line 2", "\"data\"", "inside <fmiModelDescription>"]);
        let m = read_err(&with_children(&["&amp;"]));
        assert_contains_all(&m, &["line 2", "&amp;"]);
        let m = read_err(&format!("{}\ntrailing", with_children(&[])));
        assert_contains_all(&m, &["line 4", "trailing", "outside the root element"]);
        let long = "x".repeat(10_000);
        let m = read_err(&with_children(&[&long]));
        assert!(m.len() < 200, "{m}");
        // Text inside the content of a vendor Tool is the tool's business.
        let md = ModelDescription::from_xml(&with_children(&[
            "<VendorAnnotations><Tool name=\"t\"><Note>free &amp; text<![CDATA[<x>]]></Note></Tool></VendorAnnotations>",
            "<ModelVariables><ScalarVariable name=\"s\" valueReference=\"1\"><Real/>",
            "<Annotations><Tool name=\"t\"><n>1</n></Tool></Annotations></ScalarVariable></ModelVariables>",
        ]))
        .unwrap();
        assert_eq!(md.model_variables.len(), 1);
        // But not directly in Tool, nor in an element merely named Tool elsewhere.
        let m = read_err(&with_children(&[
            "<VendorAnnotations><Tool name=\"t\">text</Tool></VendorAnnotations>",
        ]));
        assert_contains_all(&m, &["\"text\"", "inside <Tool>"]);
        let m = read_err(&with_children(&["<Tool><x>text</x></Tool>"]));
        assert_contains_all(&m, &["\"text\"", "inside <x>"]);
    }

    #[test]
    fn nul_and_other_forbidden_characters_are_refused_with_their_line() {
        let m = read_err(&with_children(&["<ModelVariables/>", "\0"]));
        assert_contains_all(&m, &["line 3", "U+0000", "not allowed"]);
        let m = read_err(&with_children(&["<ModelVariables/>\u{1}"]));
        assert_contains_all(&m, &["line 2", "U+0001"]);
        let m = read_err("<fmiModelDescription fmiVersion=\"2.0\" modelName=\"a\0b\" guid=\"g\"/>");
        assert_contains_all(&m, &["line 1", "U+0000"]);
        let m = read_err(&with_children(&["<!-- \u{ffff} -->"]));
        assert_contains_all(&m, &["line 2", "U+FFFF"]);
    }

    #[test]
    fn a_flood_of_warnings_is_cut_short() {
        let attributes: String = (0..500).map(|i| format!(" x{i}=\"1\"")).collect();
        let w = read_warnings(&with_children(&[&format!(
            "<DefaultExperiment{attributes}/>"
        )]));
        assert_eq!(w.len(), 51, "{w:?}");
        assert_contains_all(&w[50], &["450 more warnings"]);
    }

    #[test]
    fn literal_newlines_in_attributes_are_normalised_but_references_are_kept() {
        let md = ModelDescription::from_xml(
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\" description=\"a\nb&#10;c&#9;d\"/>",
        )
        .unwrap();
        assert_eq!(md.description.as_deref(), Some("a b\nc\td"));
    }
}
