//! Writer of `modelDescription.xml`.
//!
//! The output is a function of the data alone (fixed element and attribute order, fixed
//! indentation, fixed number formatting), because the content GUID is a hash of it: two builds
//! of the same model must produce the same bytes.
//!
//! Numbers are written so that reading them back gives the same `f64` bit for bit: Rust's
//! shortest round-trip formatting, in the exponent form where it is shorter (`1e-7`), which is
//! valid `xs:double`. Non-finite values have no place in a valid model description
//! ([`ModelDescription::validate`] reports them); if present they are written in the
//! `xs:double` spelling (`INF`, `-INF`, `NaN`) so that the file stays parseable.
//!
//! Attribute text is escaped for `&`, `<`, `>` and `"`; tab, line feed and carriage return are
//! written as character references because a parser replaces them by spaces otherwise
//! (attribute-value normalisation). Characters XML 1.0 cannot carry at all (other C0 controls,
//! U+FFFE, U+FFFF) are written as U+FFFD; [`ModelDescription::validate`] reports them.

use std::borrow::Cow;
use std::io;

use xml_base::is_xml_char;
use xml_base::quick_xml::events::attributes::Attribute;
use xml_base::quick_xml::events::{BytesText, Event};
use xml_base::quick_xml::name::QName;
use xml_base::write::{document, format_double, XmlWriter};

use crate::{
    BaseUnit, Causality, CoSimulation, DefaultExperiment, Initial, LogCategory, ModelDescription,
    ModelStructure, ScalarVariable, SimpleType, SimpleTypeKind, Unit, Unknown, Variability,
    VariableType,
};

/// Writes the children of an element.
type Inner<'a> = &'a dyn Fn(&mut XmlWriter) -> io::Result<()>;

impl ModelDescription {
    /// The complete `modelDescription.xml` (UTF-8, with XML declaration, indented by two
    /// spaces). Empty lists are omitted; `ModelStructure` is always written.
    pub fn to_xml(&self) -> String {
        document(|w| write_document(w, self))
    }
}

/// Attributes of one element, in the order they are written.
pub(crate) struct Attrs(Vec<(&'static str, String)>);

impl Attrs {
    pub(crate) fn new() -> Self {
        Attrs(Vec::new())
    }

    pub(crate) fn str(&mut self, key: &'static str, value: &str) -> &mut Self {
        self.0.push((key, value.to_owned()));
        self
    }

    pub(crate) fn opt_str(&mut self, key: &'static str, value: &Option<String>) -> &mut Self {
        if let Some(v) = value {
            self.str(key, v);
        }
        self
    }

    pub(crate) fn f64(&mut self, key: &'static str, value: f64) -> &mut Self {
        self.0.push((key, format_double(value)));
        self
    }

    pub(crate) fn opt_f64(&mut self, key: &'static str, value: Option<f64>) -> &mut Self {
        if let Some(v) = value {
            self.f64(key, v);
        }
        self
    }

    pub(crate) fn display(
        &mut self,
        key: &'static str,
        value: impl std::fmt::Display,
    ) -> &mut Self {
        self.0.push((key, value.to_string()));
        self
    }

    pub(crate) fn opt_display<T: std::fmt::Display>(
        &mut self,
        key: &'static str,
        value: Option<T>,
    ) -> &mut Self {
        if let Some(v) = value {
            self.display(key, v);
        }
        self
    }

    pub(crate) fn bool(&mut self, key: &'static str, value: bool) -> &mut Self {
        self.str(key, if value { "true" } else { "false" })
    }

    pub(crate) fn opt_list<T: std::fmt::Display>(
        &mut self,
        key: &'static str,
        value: &Option<Vec<T>>,
    ) -> &mut Self {
        if let Some(items) = value {
            let text: Vec<String> = items.iter().map(ToString::to_string).collect();
            self.str(key, &text.join(" "));
        }
        self
    }
}

/// How the attributes of an element are laid out.
#[derive(Clone, Copy, PartialEq)]
pub(crate) enum Layout {
    /// All on the line of the tag.
    Inline,
    /// One attribute a line (root element, CoSimulation: long lists of flags).
    OnePerLine,
}

/// Writes `<name attrs/>` or, when `inner` is given, `<name attrs>inner</name>`.
pub(crate) fn element(
    w: &mut XmlWriter,
    name: &str,
    attrs: &Attrs,
    layout: Layout,
    inner: Option<Inner<'_>>,
) -> io::Result<()> {
    let mut e = w.create_element(name);
    for (key, value) in &attrs.0 {
        if layout == Layout::OnePerLine {
            e = e.new_line();
        }
        e = e.with_attribute(Attribute {
            key: QName(key),
            value: escape_attribute(value),
        });
    }
    match inner {
        Some(f) => e.write_inner_content(|w| f(w)).map(|_| ()),
        None => e.write_empty().map(|_| ()),
    }
}

/// Writes `<name>` with the children written by `inner`, or nothing when `is_empty`.
fn list(w: &mut XmlWriter, name: &str, is_empty: bool, inner: Inner<'_>) -> io::Result<()> {
    if is_empty {
        return Ok(());
    }
    element(w, name, &Attrs::new(), Layout::Inline, Some(inner))
}

fn write_document(w: &mut XmlWriter, md: &ModelDescription) -> io::Result<()> {
    let mut a = Attrs::new();
    a.str("fmiVersion", &md.fmi_version)
        .str("modelName", &md.model_name)
        .str("guid", &md.guid)
        .opt_str("description", &md.description)
        .opt_str("author", &md.author)
        .opt_str("version", &md.version)
        .opt_str("copyright", &md.copyright)
        .opt_str("license", &md.license)
        .opt_str("generationTool", &md.generation_tool)
        .opt_str("generationDateAndTime", &md.generation_date_and_time)
        .opt_str("variableNamingConvention", &md.variable_naming_convention)
        .opt_display("numberOfEventIndicators", md.number_of_event_indicators);
    element(
        w,
        "fmiModelDescription",
        &a,
        Layout::OnePerLine,
        Some(&|w| write_body(w, md)),
    )
}

fn write_body(w: &mut XmlWriter, md: &ModelDescription) -> io::Result<()> {
    if let Some(me) = &md.model_exchange {
        let mut a = Attrs::new();
        a.str("modelIdentifier", &me.model_identifier);
        element(w, "ModelExchange", &a, Layout::Inline, None)?;
    }
    if let Some(cs) = &md.co_simulation {
        element(
            w,
            "CoSimulation",
            &co_simulation_attrs(cs),
            Layout::OnePerLine,
            None,
        )?;
    }
    write_units(w, &md.unit_definitions)?;
    list(w, "TypeDefinitions", md.type_definitions.is_empty(), &|w| {
        md.type_definitions
            .iter()
            .try_for_each(|t| write_simple_type(w, t))
    })?;
    write_log_categories(w, &md.log_categories)?;
    write_default_experiment(w, md.default_experiment.as_ref())?;
    list(w, "ModelVariables", md.model_variables.is_empty(), &|w| {
        for (position, variable) in md.model_variables.iter().enumerate() {
            // The 1-based index that ModelStructure refers to, for the reader of the file.
            let comment = format!(" {} ", position + 1);
            w.write_event(Event::Comment(BytesText::from_escaped(comment)))?;
            write_variable(w, variable)?;
        }
        Ok(())
    })?;
    write_model_structure(w, &md.model_structure)
}

/// `UnitDefinitions`, which FMI 2.0 and FMI 3.0 write alike (omitted when empty).
pub(crate) fn write_units(w: &mut XmlWriter, units: &[Unit]) -> io::Result<()> {
    list(w, "UnitDefinitions", units.is_empty(), &|w| {
        for unit in units {
            let mut a = Attrs::new();
            a.str("name", &unit.name);
            match &unit.base_unit {
                Some(base) => element(
                    w,
                    "Unit",
                    &a,
                    Layout::Inline,
                    Some(&|w| element(w, "BaseUnit", &base_unit_attrs(base), Layout::Inline, None)),
                )?,
                None => element(w, "Unit", &a, Layout::Inline, None)?,
            }
        }
        Ok(())
    })
}

/// `LogCategories`, which FMI 2.0 and FMI 3.0 write alike (omitted when empty).
pub(crate) fn write_log_categories(
    w: &mut XmlWriter,
    categories: &[LogCategory],
) -> io::Result<()> {
    list(w, "LogCategories", categories.is_empty(), &|w| {
        for category in categories {
            let mut a = Attrs::new();
            a.str("name", &category.name)
                .opt_str("description", &category.description);
            element(w, "Category", &a, Layout::Inline, None)?;
        }
        Ok(())
    })
}

/// `DefaultExperiment`, which FMI 2.0 and FMI 3.0 write alike (when there is one).
pub(crate) fn write_default_experiment(
    w: &mut XmlWriter,
    experiment: Option<&DefaultExperiment>,
) -> io::Result<()> {
    match experiment {
        Some(de) => element(
            w,
            "DefaultExperiment",
            &default_experiment_attrs(de),
            Layout::Inline,
            None,
        ),
        None => Ok(()),
    }
}

fn co_simulation_attrs(cs: &CoSimulation) -> Attrs {
    let mut a = Attrs::new();
    a.str("modelIdentifier", &cs.model_identifier)
        .bool("needsExecutionTool", cs.needs_execution_tool)
        .bool(
            "canHandleVariableCommunicationStepSize",
            cs.can_handle_variable_communication_step_size,
        )
        .bool("canInterpolateInputs", cs.can_interpolate_inputs)
        .display("maxOutputDerivativeOrder", cs.max_output_derivative_order)
        // The misspelling is the standard's attribute name.
        .bool("canRunAsynchronuously", cs.can_run_asynchronuously)
        .bool(
            "canBeInstantiatedOnlyOncePerProcess",
            cs.can_be_instantiated_only_once_per_process,
        )
        .bool(
            "canNotUseMemoryManagementFunctions",
            cs.can_not_use_memory_management_functions,
        )
        .bool("canGetAndSetFMUstate", cs.can_get_and_set_fmu_state)
        .bool("canSerializeFMUstate", cs.can_serialize_fmu_state)
        .bool(
            "providesDirectionalDerivative",
            cs.provides_directional_derivative,
        );
    a
}

fn base_unit_attrs(b: &BaseUnit) -> Attrs {
    let mut a = Attrs::new();
    let exponents = [
        ("kg", b.kg),
        ("m", b.m),
        ("s", b.s),
        ("A", b.a),
        ("K", b.k),
        ("mol", b.mol),
        ("cd", b.cd),
        ("rad", b.rad),
    ];
    for (key, exponent) in exponents {
        if exponent != 0 {
            a.display(key, exponent);
        }
    }
    if b.factor != 1.0 {
        a.f64("factor", b.factor);
    }
    if b.offset != 0.0 {
        a.f64("offset", b.offset);
    }
    a
}

fn default_experiment_attrs(de: &DefaultExperiment) -> Attrs {
    let mut a = Attrs::new();
    a.opt_f64("startTime", de.start_time)
        .opt_f64("stopTime", de.stop_time)
        .opt_f64("tolerance", de.tolerance)
        .opt_f64("stepSize", de.step_size);
    a
}

fn write_simple_type(w: &mut XmlWriter, t: &SimpleType) -> io::Result<()> {
    let mut a = Attrs::new();
    a.str("name", &t.name)
        .opt_str("description", &t.description);
    element(
        w,
        "SimpleType",
        &a,
        Layout::Inline,
        Some(&|w| {
            let mut k = Attrs::new();
            match &t.kind {
                SimpleTypeKind::Real {
                    quantity,
                    unit,
                    min,
                    max,
                } => {
                    k.opt_str("quantity", quantity)
                        .opt_str("unit", unit)
                        .opt_f64("min", *min)
                        .opt_f64("max", *max);
                    element(w, "Real", &k, Layout::Inline, None)
                }
                SimpleTypeKind::Integer { quantity, min, max } => {
                    k.opt_str("quantity", quantity)
                        .opt_display("min", *min)
                        .opt_display("max", *max);
                    element(w, "Integer", &k, Layout::Inline, None)
                }
                SimpleTypeKind::Boolean => element(w, "Boolean", &k, Layout::Inline, None),
                SimpleTypeKind::String => element(w, "String", &k, Layout::Inline, None),
                SimpleTypeKind::Enumeration { quantity, items } => {
                    k.opt_str("quantity", quantity);
                    let write_items = |w: &mut XmlWriter| -> io::Result<()> {
                        for item in items {
                            let mut i = Attrs::new();
                            i.str("name", &item.name)
                                .display("value", item.value)
                                .opt_str("description", &item.description);
                            element(w, "Item", &i, Layout::Inline, None)?;
                        }
                        Ok(())
                    };
                    if items.is_empty() {
                        element(w, "Enumeration", &k, Layout::Inline, None)
                    } else {
                        element(w, "Enumeration", &k, Layout::Inline, Some(&write_items))
                    }
                }
            }
        }),
    )
}

fn write_variable(w: &mut XmlWriter, v: &ScalarVariable) -> io::Result<()> {
    let mut a = Attrs::new();
    a.str("name", &v.name)
        .display("valueReference", v.value_reference)
        .opt_str("description", &v.description)
        .str("causality", causality_name(v.causality))
        .str("variability", variability_name(v.variability));
    if let Some(initial) = v.initial {
        a.str("initial", initial_name(initial));
    }
    if let Some(flag) = v.can_handle_multiple_set_per_time_instant {
        a.bool("canHandleMultipleSetPerTimeInstant", flag);
    }
    element(
        w,
        "ScalarVariable",
        &a,
        Layout::Inline,
        Some(&|w| write_variable_type(w, &v.ty)),
    )
}

fn write_variable_type(w: &mut XmlWriter, ty: &VariableType) -> io::Result<()> {
    let mut a = Attrs::new();
    let name = match ty {
        VariableType::Real {
            declared_type,
            unit,
            display_unit,
            min,
            max,
            nominal,
            start,
            derivative,
        } => {
            a.opt_str("declaredType", declared_type)
                .opt_str("unit", unit)
                .opt_str("displayUnit", display_unit)
                .opt_f64("min", *min)
                .opt_f64("max", *max)
                .opt_f64("nominal", *nominal)
                .opt_f64("start", *start)
                .opt_display("derivative", *derivative);
            "Real"
        }
        VariableType::Integer {
            declared_type,
            min,
            max,
            start,
        } => {
            a.opt_str("declaredType", declared_type)
                .opt_display("min", *min)
                .opt_display("max", *max)
                .opt_display("start", *start);
            "Integer"
        }
        VariableType::Boolean {
            declared_type,
            start,
        } => {
            a.opt_str("declaredType", declared_type);
            if let Some(s) = start {
                a.bool("start", *s);
            }
            "Boolean"
        }
        VariableType::String {
            declared_type,
            start,
        } => {
            a.opt_str("declaredType", declared_type)
                .opt_str("start", start);
            "String"
        }
        VariableType::Enumeration {
            declared_type,
            min,
            max,
            start,
        } => {
            a.str("declaredType", declared_type)
                .opt_display("min", *min)
                .opt_display("max", *max)
                .opt_display("start", *start);
            "Enumeration"
        }
    };
    element(w, name, &a, Layout::Inline, None)
}

fn write_model_structure(w: &mut XmlWriter, ms: &ModelStructure) -> io::Result<()> {
    let is_empty =
        ms.outputs.is_empty() && ms.derivatives.is_empty() && ms.initial_unknowns.is_empty();
    let unknowns = |w: &mut XmlWriter, name: &str, list_: &[Unknown]| -> io::Result<()> {
        list(w, name, list_.is_empty(), &|w| {
            for u in list_ {
                let mut a = Attrs::new();
                a.display("index", u.index)
                    .opt_list("dependencies", &u.dependencies)
                    .opt_list("dependenciesKind", &u.dependencies_kind);
                element(w, "Unknown", &a, Layout::Inline, None)?;
            }
            Ok(())
        })
    };
    if is_empty {
        return element(w, "ModelStructure", &Attrs::new(), Layout::Inline, None);
    }
    element(
        w,
        "ModelStructure",
        &Attrs::new(),
        Layout::Inline,
        Some(&|w| {
            unknowns(w, "Outputs", &ms.outputs)?;
            unknowns(w, "Derivatives", &ms.derivatives)?;
            unknowns(w, "InitialUnknowns", &ms.initial_unknowns)
        }),
    )
}

pub(crate) fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

pub(crate) fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

pub(crate) fn initial_name(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

/// Escapes attribute text (see the module comment for the rules).
pub(crate) fn escape_attribute(text: &str) -> Cow<'_, str> {
    let needs =
        |c: char| matches!(c, '&' | '<' | '>' | '"' | '\t' | '\n' | '\r') || !is_xml_char(c);
    if !text.chars().any(needs) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 16);
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\t' => out.push_str("&#9;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            c if !is_xml_char(c) => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    Cow::Owned(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{minimal_model, real_variable, rich_model};

    #[test]
    fn floats_are_written_in_shortest_round_trip_form() {
        for (x, text) in [
            (1e-3, "0.001"),
            (0.15915494309189535, "0.15915494309189535"),
            (1.0, "1.0"),
            (-9.81, "-9.81"),
            (1e-7, "1e-7"),
            (6.02214076e23, "6.02214076e23"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
            (5e-324, "5e-324"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "INF"),
            (f64::NEG_INFINITY, "-INF"),
        ] {
            let mut md = minimal_model();
            md.default_experiment = Some(DefaultExperiment {
                tolerance: Some(x),
                ..DefaultExperiment::default()
            });
            let xml = md.to_xml();
            assert!(xml.contains(&format!("tolerance=\"{text}\"")), "{xml}");
        }
    }

    #[test]
    fn attribute_text_is_escaped() {
        assert_eq!(escape_attribute("plain"), Cow::Borrowed("plain"));
        assert_eq!(
            escape_attribute("a<b & \"c\" > d"),
            "a&lt;b &amp; &quot;c&quot; &gt; d"
        );
        assert_eq!(escape_attribute("x\ty\nz\r"), "x&#9;y&#10;z&#13;");
        assert_eq!(escape_attribute("bell\u{7}"), "bell\u{FFFD}");
        assert_eq!(escape_attribute("'single'"), "'single'");
    }

    #[test]
    fn document_has_declaration_root_attributes_and_explicit_cosimulation_flags() {
        let xml = rich_model().to_xml();
        assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription"));
        for attr in [
            "fmiVersion=\"2.0\"",
            "modelName=\"RichModel\"",
            "guid=\"{00000000-0000-0000-0000-000000000000}\"",
            "generationDateAndTime=\"2024-05-01T12:00:00Z\"",
            "variableNamingConvention=\"structured\"",
            "numberOfEventIndicators=\"2\"",
            "needsExecutionTool=\"false\"",
            "canHandleVariableCommunicationStepSize=\"true\"",
            "canInterpolateInputs=\"false\"",
            "maxOutputDerivativeOrder=\"0\"",
            "canRunAsynchronuously=\"false\"",
            "canBeInstantiatedOnlyOncePerProcess=\"false\"",
            "canNotUseMemoryManagementFunctions=\"true\"",
            "canGetAndSetFMUstate=\"true\"",
            "canSerializeFMUstate=\"false\"",
            "providesDirectionalDerivative=\"false\"",
        ] {
            assert!(xml.contains(attr), "missing {attr} in\n{xml}");
        }
        assert!(xml.ends_with("</fmiModelDescription>\n"));
    }

    #[test]
    fn base_unit_writes_only_nonzero_exponents_and_non_default_factor_offset() {
        let xml = rich_model().to_xml();
        assert!(
            xml.contains("<BaseUnit kg=\"1\" m=\"2\" s=\"-2\"/>"),
            "{xml}"
        );
        assert!(
            xml.contains("<BaseUnit rad=\"1\" factor=\"0.017453292519943295\"/>"),
            "{xml}"
        );
        assert!(
            xml.contains("<BaseUnit K=\"1\" offset=\"273.15\"/>"),
            "{xml}"
        );
        assert!(
            xml.contains("<Unit name=\"1\">\n      <BaseUnit/>"),
            "{xml}"
        );
        assert!(xml.contains("<Unit name=\"bare\"/>"), "{xml}");
    }

    #[test]
    fn empty_lists_are_omitted_but_model_structure_is_written() {
        let xml = minimal_model().to_xml();
        for absent in [
            "UnitDefinitions",
            "TypeDefinitions",
            "LogCategories",
            "DefaultExperiment",
            "ModelVariables",
            "Outputs",
            "InitialUnknowns",
            "ModelExchange",
        ] {
            assert!(!xml.contains(absent), "{absent} written in\n{xml}");
        }
        assert!(xml.contains("<ModelStructure/>"), "{xml}");
    }

    #[test]
    fn dependencies_empty_and_absent_are_distinguished() {
        let mut md = minimal_model();
        md.model_variables = vec![real_variable("a", 0), real_variable("b", 1)];
        md.model_structure.outputs = vec![
            Unknown {
                index: 1,
                dependencies: Some(vec![]),
                dependencies_kind: Some(vec![]),
            },
            Unknown {
                index: 2,
                dependencies: None,
                dependencies_kind: None,
            },
        ];
        let xml = md.to_xml();
        assert!(
            xml.contains("<Unknown index=\"1\" dependencies=\"\" dependenciesKind=\"\"/>"),
            "{xml}"
        );
        assert!(xml.contains("<Unknown index=\"2\"/>"), "{xml}");
    }

    #[test]
    fn variables_carry_their_index_as_comment_and_typed_child() {
        let xml = rich_model().to_xml();
        assert!(
            xml.contains("<!-- 1 -->\n    <ScalarVariable name=\"time\""),
            "{xml}"
        );
        assert!(xml.contains(
            "<ScalarVariable name=\"k\" valueReference=\"1\" description=\"gain &amp; &quot;stiffness&quot; &lt;N/m&gt;\" causality=\"parameter\" variability=\"fixed\" initial=\"exact\">\n      <Real declaredType=\"Stiffness\" unit=\"N.m/rad\" min=\"0.0\" max=\"1000000.0\" nominal=\"100.0\" start=\"0.15915494309189535\"/>"
        ), "{xml}");
    }

    #[test]
    fn output_is_deterministic() {
        assert_eq!(rich_model().to_xml(), rich_model().to_xml());
    }
}
