//! Reader of `modelDescription.xml` files from any FMI 2.0 exporter.
//!
//! The reader works in two passes: quick-xml events are first collected into a small element
//! tree (names, unescaped and normalised attributes, children, line numbers), which is then
//! turned into the typed model. The tree makes the typed pass independent of element order
//! and lets it skip whatever it does not model (Annotations, VendorAnnotations, DisplayUnit,
//! SourceFiles, attributes such as `reinit` or `quantity` of a variable) without tracking
//! nesting depth by hand.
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
//! reported by [`ModelDescription::from_xml_with_warnings`].

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

use crate::write::is_xml_char;
use crate::{
    BaseUnit, Causality, CoSimulation, DefaultExperiment, EnumerationItem, Initial, LogCategory,
    ModelDescription, ModelExchange, ModelStructure, ScalarVariable, SimpleType, SimpleTypeKind,
    Unit, Unknown, Variability, VariableType,
};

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
    #[error("modelDescription.xml line {line}: a second <{element}> in <{parent}> (the first is on line {first_line}); FMI 2.0 allows one")]
    Repeated {
        line: usize,
        element: String,
        parent: String,
        first_line: usize,
    },
    /// The root element is not `fmiModelDescription`.
    #[error("modelDescription.xml line {line}: the root element is <{found}>, expected <fmiModelDescription>")]
    WrongRoot { line: usize, found: String },
    /// `fmiVersion` is not an FMI 2.0 version.
    #[error("modelDescription.xml: fmiVersion=\"{found}\" is not FMI 2.0 (expected \"2.0\")")]
    UnsupportedVersion { found: String },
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
        check_characters(xml)?;
        let root = parse_tree(xml)?;
        let mut warnings = Vec::new();
        crate::shape::check(&root, &mut warnings)?;
        let md = model_description(&root)?;
        if warnings.len() > MAX_WARNINGS {
            let more = warnings.len() - MAX_WARNINGS;
            let line = warnings[MAX_WARNINGS].line;
            warnings.truncate(MAX_WARNINGS);
            warnings.push(ReadWarning {
                line,
                message: format!("{more} more warnings from this line on are not listed"),
            });
        }
        Ok((md, warnings))
    }
}

/// At most this many [`ReadWarning`]s are listed, then one that counts the rest: a file
/// full of unknown attributes must not flood the output.
const MAX_WARNINGS: usize = 50;

/// The first character XML 1.0 does not allow ([`ReadError::ForbiddenCharacter`]).
fn check_characters(xml: &str) -> Result<(), ReadError> {
    match xml.char_indices().find(|&(_, c)| !is_xml_char(c)) {
        None => Ok(()),
        Some((offset, c)) => Err(ReadError::ForbiddenCharacter {
            line: 1 + xml.as_bytes()[..offset]
                .iter()
                .filter(|&&b| b == b'\n')
                .count(),
            code: u32::from(c),
        }),
    }
}

/// At most this many characters of an offending text are quoted in a message.
const QUOTED_CHARS: usize = 40;

/// `text`, cut to [`QUOTED_CHARS`] characters with `...` when longer.
pub(crate) fn excerpt(text: &str) -> String {
    match text.char_indices().nth(QUOTED_CHARS) {
        None => text.to_owned(),
        Some((cut, _)) => format!("{}...", &text[..cut]),
    }
}

/// One element of the document, with attribute values unescaped and normalised. Its depth
/// is bounded by [`MAX_DEPTH`], so the recursive drop cannot exhaust the stack.
pub(crate) struct Element {
    pub(crate) name: String,
    pub(crate) attributes: Vec<(String, String)>,
    pub(crate) children: Vec<Element>,
    pub(crate) line: usize,
}

impl Element {
    fn attribute(&self, key: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }

    fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
}

/// Line numbers from byte offsets, counted incrementally as the reader moves forward.
struct LineCounter<'a> {
    bytes: &'a [u8],
    offset: usize,
    line: usize,
}

impl LineCounter<'_> {
    fn line_at(&mut self, offset: u64) -> usize {
        let target = usize::try_from(offset)
            .unwrap_or(usize::MAX)
            .min(self.bytes.len());
        if target >= self.offset {
            self.line += self.bytes[self.offset..target]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
        } else {
            self.line = 1 + self.bytes[..target].iter().filter(|&&b| b == b'\n').count();
        }
        self.offset = target;
        self.line
    }
}

fn parse_tree(xml: &str) -> Result<Element, ReadError> {
    let mut reader = Reader::from_str(xml);
    let mut lines = LineCounter {
        bytes: xml.as_bytes(),
        offset: 0,
        line: 1,
    };
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let start = reader.buffer_position();
        let event = match reader.read_event() {
            Ok(event) => event,
            Err(source) => {
                let line = lines.line_at(reader.error_position());
                return Err(ReadError::Xml { line, source });
            }
        };
        match event {
            Event::Start(e) | Event::Empty(e) if root.is_some() => {
                let line = lines.line_at(start);
                return Err(ReadError::Malformed {
                    line,
                    message: format!(
                        "element <{}> after the end of the root element",
                        e.name().as_ref()
                    ),
                });
            }
            Event::Start(e) => {
                let line = lines.line_at(start);
                if stack.len() >= MAX_DEPTH {
                    return Err(ReadError::TooDeep {
                        line,
                        limit: MAX_DEPTH,
                    });
                }
                stack.push(element(&e, line)?);
            }
            Event::Empty(e) => {
                let line = lines.line_at(start);
                if stack.len() >= MAX_DEPTH {
                    return Err(ReadError::TooDeep {
                        line,
                        limit: MAX_DEPTH,
                    });
                }
                let el = element(&e, line)?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(el),
                    None => root = Some(el),
                }
            }
            Event::End(_) => {
                // quick-xml checks that end names match their start tags.
                if let Some(el) = stack.pop() {
                    match stack.last_mut() {
                        Some(parent) => parent.children.push(el),
                        None => root = Some(el),
                    }
                }
            }
            Event::Eof => break,
            Event::Text(t) => check_text(&stack, &t, &mut lines, start)?,
            // The text of a CDATA section starts after `<![CDATA[`.
            Event::CData(t) => check_text(&stack, &t, &mut lines, start + 9)?,
            Event::GeneralRef(r) => {
                check_text(&stack, &format!("&{};", &*r), &mut lines, start)?;
            }
            // Comments, processing instructions, the declaration and DOCTYPE carry nothing a
            // model description stores. quick-xml does not expand the entities a DOCTYPE
            // declares: a reference to one in an attribute is an error, not an expansion.
            Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
        }
    }
    if let Some(open) = stack.last() {
        let line = lines.line_at(xml.len() as u64);
        return Err(ReadError::Malformed {
            line,
            message: format!(
                "the document ends inside <{}> opened on line {}",
                open.name, open.line
            ),
        });
    }
    root.ok_or(ReadError::Malformed {
        line: lines.line_at(xml.len() as u64),
        message: "there is no root element".to_owned(),
    })
}

/// Refuses character data other than whitespace, except inside the content of a vendor
/// `Tool` element (below `VendorAnnotations` or a variable's `Annotations`), which the
/// standard leaves to the tool.
fn check_text(
    stack: &[Element],
    text: &str,
    lines: &mut LineCounter<'_>,
    start: u64,
) -> Result<(), ReadError> {
    let blank = text.chars().all(|c| matches!(c, ' ' | '\t' | '\r' | '\n'));
    if blank || inside_tool_content(stack) {
        return Ok(());
    }
    let skipped = text.len() - text.trim_start().len();
    let line = lines.line_at(start + skipped as u64);
    Err(ReadError::Text {
        line,
        text: excerpt(text.trim()),
        place: match stack.last() {
            Some(parent) => format!("inside <{}>", parent.name),
            None => "outside the root element".to_owned(),
        },
    })
}

/// Whether the innermost open element is a descendant of a `Tool` element.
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

fn element(e: &BytesStart<'_>, line: usize) -> Result<Element, ReadError> {
    let name = e.name().as_ref().to_owned();
    let mut attributes = Vec::new();
    for attribute in e.attributes() {
        let attribute = attribute.map_err(|err| ReadError::Xml {
            line,
            source: err.into(),
        })?;
        let key = attribute.key.as_ref().to_owned();
        let value = attribute
            .normalized_value(XmlVersion::Implicit1_0)
            .map_err(|source| ReadError::Xml { line, source })?
            .into_owned();
        attributes.push((key, value));
    }
    Ok(Element {
        name,
        attributes,
        children: Vec::new(),
        line,
    })
}

/// An element together with the description used in error messages.
struct Ctx<'a> {
    el: &'a Element,
    what: String,
}

impl<'a> Ctx<'a> {
    fn new(el: &'a Element, what: String) -> Self {
        Ctx {
            el,
            what: format!("{what} (line {})", el.line),
        }
    }

    fn plain(el: &'a Element) -> Self {
        Ctx::new(el, format!("<{}>", el.name))
    }

    fn opt_str(&self, key: &str) -> Option<String> {
        self.el.attribute(key).map(str::to_owned)
    }

    fn req_str(&self, key: &'static str) -> Result<String, ReadError> {
        self.opt_str(key)
            .ok_or_else(|| ReadError::MissingAttribute {
                element: self.what.clone(),
                attribute: key,
            })
    }

    fn opt<T>(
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

    fn req<T>(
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

    fn opt_f64(&self, key: &'static str) -> Result<Option<f64>, ReadError> {
        self.opt(key, parse_f64, "a number (xs:double)")
    }

    fn opt_i32(&self, key: &'static str) -> Result<Option<i32>, ReadError> {
        self.opt(key, parse_i32, "a 32-bit integer")
    }

    fn opt_u32(&self, key: &'static str) -> Result<Option<u32>, ReadError> {
        self.opt(key, parse_u32, "an unsigned 32-bit integer")
    }

    fn bool_or_false(&self, key: &'static str) -> Result<bool, ReadError> {
        Ok(self.opt(key, parse_bool, BOOL)?.unwrap_or(false))
    }
}

const BOOL: &str = "a boolean (true, false, 1 or 0)";

// XML Schema values are whitespace-collapsed before they are interpreted, hence the trims.

fn parse_f64(s: &str) -> Option<f64> {
    s.trim().parse().ok()
}

fn parse_i32(s: &str) -> Option<i32> {
    s.trim().parse().ok()
}

fn parse_u32(s: &str) -> Option<u32> {
    s.trim().parse().ok()
}

fn parse_bool(s: &str) -> Option<bool> {
    match s.trim() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

fn parse_u32_list(s: &str) -> Option<Vec<u32>> {
    s.split_whitespace().map(|t| t.parse().ok()).collect()
}

fn parse_token_list(s: &str) -> Option<Vec<String>> {
    Some(s.split_whitespace().map(str::to_owned).collect())
}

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

fn model_description(root: &Element) -> Result<ModelDescription, ReadError> {
    if root.name != "fmiModelDescription" {
        return Err(ReadError::WrongRoot {
            line: root.line,
            found: root.name.clone(),
        });
    }
    let c = Ctx::plain(root);
    let fmi_version = c.req_str("fmiVersion")?;
    if !fmi_version.trim().starts_with("2.") {
        return Err(ReadError::UnsupportedVersion { found: fmi_version });
    }
    let model_exchange = root
        .child("ModelExchange")
        .map(|el| {
            Ok::<_, ReadError>(ModelExchange {
                model_identifier: Ctx::plain(el).req_str("modelIdentifier")?,
            })
        })
        .transpose()?;
    Ok(ModelDescription {
        fmi_version,
        model_name: c.req_str("modelName")?,
        guid: c.req_str("guid")?,
        description: c.opt_str("description"),
        author: c.opt_str("author"),
        version: c.opt_str("version"),
        copyright: c.opt_str("copyright"),
        license: c.opt_str("license"),
        generation_tool: c.opt_str("generationTool"),
        generation_date_and_time: c.opt_str("generationDateAndTime"),
        variable_naming_convention: c.opt_str("variableNamingConvention"),
        number_of_event_indicators: c.opt_u32("numberOfEventIndicators")?,
        model_exchange,
        co_simulation: root.child("CoSimulation").map(co_simulation).transpose()?,
        unit_definitions: match root.child("UnitDefinitions") {
            Some(list) => list
                .children_named("Unit")
                .map(unit)
                .collect::<Result<_, _>>()?,
            None => Vec::new(),
        },
        type_definitions: match root.child("TypeDefinitions") {
            Some(list) => list
                .children_named("SimpleType")
                .map(simple_type)
                .collect::<Result<_, _>>()?,
            None => Vec::new(),
        },
        log_categories: match root.child("LogCategories") {
            Some(list) => list
                .children_named("Category")
                .map(|el| {
                    let c = Ctx::plain(el);
                    Ok(LogCategory {
                        name: c.req_str("name")?,
                        description: c.opt_str("description"),
                    })
                })
                .collect::<Result<_, ReadError>>()?,
            None => Vec::new(),
        },
        default_experiment: root
            .child("DefaultExperiment")
            .map(|el| {
                let c = Ctx::plain(el);
                Ok::<_, ReadError>(DefaultExperiment {
                    start_time: c.opt_f64("startTime")?,
                    stop_time: c.opt_f64("stopTime")?,
                    tolerance: c.opt_f64("tolerance")?,
                    step_size: c.opt_f64("stepSize")?,
                })
            })
            .transpose()?,
        model_variables: match root.child("ModelVariables") {
            Some(list) => list
                .children_named("ScalarVariable")
                .enumerate()
                .map(|(i, el)| scalar_variable(el, i + 1))
                .collect::<Result<_, _>>()?,
            None => Vec::new(),
        },
        model_structure: match root.child("ModelStructure") {
            Some(el) => model_structure(el)?,
            None => ModelStructure::default(),
        },
    })
}

fn co_simulation(el: &Element) -> Result<CoSimulation, ReadError> {
    let c = Ctx::plain(el);
    Ok(CoSimulation {
        model_identifier: c.req_str("modelIdentifier")?,
        needs_execution_tool: c.bool_or_false("needsExecutionTool")?,
        can_handle_variable_communication_step_size: c
            .bool_or_false("canHandleVariableCommunicationStepSize")?,
        can_interpolate_inputs: c.bool_or_false("canInterpolateInputs")?,
        max_output_derivative_order: c.opt_u32("maxOutputDerivativeOrder")?.unwrap_or(0),
        // The misspelling is the standard's attribute name.
        can_run_asynchronuously: c.bool_or_false("canRunAsynchronuously")?,
        can_be_instantiated_only_once_per_process: c
            .bool_or_false("canBeInstantiatedOnlyOncePerProcess")?,
        can_not_use_memory_management_functions: c
            .bool_or_false("canNotUseMemoryManagementFunctions")?,
        can_get_and_set_fmu_state: c.bool_or_false("canGetAndSetFMUstate")?,
        can_serialize_fmu_state: c.bool_or_false("canSerializeFMUstate")?,
        provides_directional_derivative: c.bool_or_false("providesDirectionalDerivative")?,
    })
}

fn unit(el: &Element) -> Result<Unit, ReadError> {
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

const TYPE_ELEMENTS: [&str; 5] = ["Real", "Integer", "Boolean", "String", "Enumeration"];

/// The single type element among the children of `el`.
fn type_element<'a>(el: &'a Element, what: &str) -> Result<&'a Element, ReadError> {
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

fn simple_type(el: &Element) -> Result<SimpleType, ReadError> {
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

fn scalar_variable(el: &Element, index: usize) -> Result<ScalarVariable, ReadError> {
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
        c.opt("canHandleMultipleSetPerTimeInstant", parse_bool, BOOL)?;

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
            start: tc.opt("start", parse_bool, BOOL)?,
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

fn model_structure(el: &Element) -> Result<ModelStructure, ReadError> {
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
    use super::*;
    use crate::test_support::{minimal_model, rich_model};
    use crate::Severity;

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

    /// The kind of file other exporters write: comments, Annotations in several places,
    /// vendor extensions, DisplayUnits, SourceFiles, no optional attributes, attribute values
    /// with entity and character references and surrounding whitespace, and an InitialUnknowns
    /// list that misses an output.
    const THIRD_PARTY: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<!-- generated by some tool -->
<fmiModelDescription xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    fmiVersion="2.0" modelName="Vendor.Model" guid="{abc}"
    generationTool="Vendor &amp; Co" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Vendor_Model" canHandleVariableCommunicationStepSize="1"
      canGetAndSetFMUstate="true" vendorFlag="yes">
    <SourceFiles><File name="a.c"/></SourceFiles>
  </CoSimulation>
  <UnitDefinitions>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rpm"><BaseUnit rad="1" s="-1" factor=" 0.10471975511965977 "/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Angle"><Real quantity="Angle" unit="rad" relativeQuantity="false"/></SimpleType>
  </TypeDefinitions>
  <VendorAnnotations>
    <Tool name="Vendor"><Settings><Value x="1"/></Settings></Tool>
  </VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" description="in &#x3C;1&#62;">
      <Real start="0" reinit="false"/>
      <Annotations><Tool name="Vendor"><Thing/></Tool></Annotations>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output">
      <Annotations/>
      <Real declaredType="Angle" unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="2" causality="output">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="p" valueReference=" 3 " causality="parameter" variability="fixed">
      <Integer start="+4"/>
    </ScalarVariable>
    <ScalarVariable name="plain" valueReference="4">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="1" dependenciesKind="dependent"/>
      <Unknown index="3"
        dependencies="  1
           4 "/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#;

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

    fn read_err(xml: &str) -> String {
        match ModelDescription::from_xml(xml) {
            Ok(md) => panic!("read without error: {md:?}"),
            Err(e) => e.to_string(),
        }
    }

    /// A valid document with one ScalarVariable whose start tag and child are given.
    fn with_variable(variable: &str) -> String {
        format!(
            "<?xml version=\"1.0\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n\
             <CoSimulation modelIdentifier=\"m\"/>\n<ModelVariables>\n{variable}\n</ModelVariables>\n\
             <ModelStructure/>\n</fmiModelDescription>"
        )
    }

    fn assert_contains_all(message: &str, parts: &[&str]) {
        for part in parts {
            assert!(message.contains(part), "{message:?} lacks {part:?}");
        }
    }

    #[test]
    fn wrong_fmi_version_is_named() {
        let m = read_err(r#"<fmiModelDescription fmiVersion="1.0" modelName="m" guid="g"/>"#);
        assert_contains_all(&m, &["fmiVersion", "\"1.0\"", "2.0"]);
        let m = read_err(r#"<fmiModelDescription fmiVersion="3.0-beta" modelName="m" guid="g"/>"#);
        assert_contains_all(&m, &["fmiVersion", "3.0-beta"]);
        let m = read_err(r#"<fmiModelDescription modelName="m" guid="g"/>"#);
        assert_contains_all(&m, &["fmiModelDescription", "fmiVersion", "missing"]);
    }

    #[test]
    fn missing_model_name_or_guid_is_named() {
        let m = read_err(r#"<fmiModelDescription fmiVersion="2.0" guid="g"/>"#);
        assert_contains_all(
            &m,
            &["fmiModelDescription", "line 1", "modelName", "missing"],
        );
        let m = read_err(r#"<fmiModelDescription fmiVersion="2.0" modelName="m"/>"#);
        assert_contains_all(&m, &["guid", "missing"]);
    }

    #[test]
    fn wrong_root_is_named() {
        let m = read_err("<?xml version=\"1.0\"?>\n<fmiModelDescriptio fmiVersion=\"2.0\"/>");
        assert_contains_all(
            &m,
            &["line 2", "<fmiModelDescriptio>", "fmiModelDescription"],
        );
    }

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

    #[test]
    fn other_required_attributes_are_named() {
        let doc = |body: &str| {
            format!("<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">{body}</fmiModelDescription>")
        };
        let m = read_err(&doc("<CoSimulation/>"));
        assert_contains_all(&m, &["<CoSimulation>", "modelIdentifier"]);
        let m = read_err(&doc("<ModelExchange/>"));
        assert_contains_all(&m, &["<ModelExchange>", "modelIdentifier"]);
        let m = read_err(&doc(
            "<CoSimulation modelIdentifier=\"m\" canInterpolateInputs=\"maybe\"/>",
        ));
        assert_contains_all(&m, &["canInterpolateInputs=\"maybe\""]);
        let m = read_err(&doc(
            "<UnitDefinitions><Unit><BaseUnit/></Unit></UnitDefinitions>",
        ));
        assert_contains_all(&m, &["<Unit>", "name"]);
        let m = read_err(&doc(
            "<UnitDefinitions><Unit name=\"N\"><BaseUnit kg=\"one\"/></Unit></UnitDefinitions>",
        ));
        assert_contains_all(&m, &["<BaseUnit> of Unit \"N\"", "kg=\"one\""]);
        let m = read_err(&doc(
            "<TypeDefinitions><SimpleType name=\"T\"/></TypeDefinitions>",
        ));
        assert_contains_all(&m, &["SimpleType \"T\"", "no type element"]);
        let m = read_err(&doc(
            "<TypeDefinitions><SimpleType name=\"T\"><Enumeration><Item name=\"a\"/></Enumeration></SimpleType></TypeDefinitions>",
        ));
        assert_contains_all(&m, &["Item #1 of SimpleType \"T\"", "value", "missing"]);
        let m = read_err(&doc("<LogCategories><Category/></LogCategories>"));
        assert_contains_all(&m, &["<Category>", "name"]);
        let m = read_err(&doc("<DefaultExperiment stopTime=\"ten\"/>"));
        assert_contains_all(&m, &["<DefaultExperiment>", "stopTime=\"ten\""]);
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

    /// A valid document with these children of the root, each on its own line from line 2.
    fn with_children(children: &[&str]) -> String {
        format!(
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n{}\n</fmiModelDescription>",
            children.join("\n")
        )
    }

    /// `depth` nested elements as the only child of the root.
    fn nested(depth: usize) -> String {
        let mut xml =
            String::from("<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\">\n");
        for _ in 1..depth {
            xml.push_str("<a>");
        }
        for _ in 1..depth {
            xml.push_str("</a>");
        }
        xml.push_str("\n</fmiModelDescription>");
        xml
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
    fn long_offending_values_are_quoted_in_part() {
        let digits = "9".repeat(100_000);
        let m = read_err(&with_variable(&format!(
            "<ScalarVariable name=\"n\" valueReference=\"{digits}\"><Integer/></ScalarVariable>"
        )));
        assert_contains_all(&m, &["valueReference=\"9999", "...\"", "unsigned"]);
        assert!(m.len() < 300, "{m}");
    }

    fn read_warnings(xml: &str) -> Vec<String> {
        let (_, warnings) = ModelDescription::from_xml_with_warnings(xml).unwrap();
        warnings.iter().map(ToString::to_string).collect()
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
