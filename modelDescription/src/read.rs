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

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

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

impl ModelDescription {
    /// Reads a modelDescription.xml of FMI 2.0 (see the module documentation for what is
    /// tolerated and what is an error).
    pub fn from_xml(xml: &str) -> Result<Self, ReadError> {
        let root = parse_tree(xml)?;
        model_description(&root)
    }
}

/// One element of the document, with attribute values unescaped and normalised.
struct Element {
    name: String,
    attributes: Vec<(String, String)>,
    children: Vec<Element>,
    line: usize,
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
                stack.push(element(&e, line)?);
            }
            Event::Empty(e) => {
                let line = lines.line_at(start);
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
            // Text, CDATA, comments, processing instructions, the declaration, DOCTYPE and
            // entity references carry nothing a model description stores.
            _ => {}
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
                    value: text.to_owned(),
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
        let xml = "\u{feff}<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!DOCTYPE fmiModelDescription>\n<?tool hint?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"m\" guid=\"g\"><![CDATA[ignored]]>text</fmiModelDescription>";
        let md = ModelDescription::from_xml(xml).unwrap();
        assert_eq!(md.model_name, "m");
        assert!(md.model_variables.is_empty());
        assert_eq!(md.model_structure, ModelStructure::default());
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
