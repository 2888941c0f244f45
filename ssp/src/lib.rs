//! A typed model of SSP 1.0 (System Structure and Parameterization, Modelica Association) as far
//! as a fixed-step co-simulation of FMUs needs it: one flat system of FMU components, their
//! connectors, parameter sets bound inline or from `.ssv` files, and connections with an
//! optional linear transformation.
//!
//! - [`SystemStructureDescription::to_xml`] and [`ParameterSet::to_ssv_xml`] write an `.ssd` and
//!   an `.ssv` with exactly the prefixes `ssd`, `ssc`, `ssv` and `osp` (some readers, libcosim
//!   and ecos among them, match the literal prefixes instead of the namespaces) in the element
//!   order of the SSP 1.0 schema, numbers in their shortest round-trip form.
//!   [`write_archive`] zips one or more SSDs, the `.ssv` files of their `source` bindings and
//!   the resources (FMUs) into an `.ssp`.
//! - [`open`] (a `.ssp` archive, a `SystemStructure.ssd`, a directory holding one) and
//!   [`open_in_archive`] (another `.ssd` inside an archive) read with the namespaces resolved,
//!   whatever prefixes the file binds. The reader refuses, with an [`SspError`] naming the file,
//!   the line and the element, whatever it cannot honour without changing the meaning of the
//!   system ([`Refusal`]), and returns in [`Loaded::ignored`] what it leaves aside because it
//!   does not change the simulation: annotations of other tools, geometry, graphical elements,
//!   units that need no conversion. A connection between connectors of different units is the
//!   one refusal it leaves to its caller ([`System::unit_conversion`]): the caller knows the
//!   FMUs, and a connection that does not go from an output to an input is wrong first.
//!
//! Parameter bindings are kept in document order. SSP 1.0 applies them in that order, a later
//! value of a parameter replacing an earlier one ([`Component::applied_parameters`]); a caller
//! can restrict the application to the sets of one name, the way a `--parameter-set NAME`
//! option would, and [`SystemStructureDescription::mixed_set_names`] tells when a component's
//! sets carry different names, the case where applying all of them is probably not what the
//! author meant.

mod error;
mod read;
mod write;

#[cfg(test)]
mod tests;

pub use error::{Location, Refusal, SspError};
pub use read::{open, open_in_archive, Ignored, Loaded, Locations, Origin, Resource, Resources};
pub use write::write_archive;

/// Namespace of System Structure Description files (`ssd:`).
pub const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
/// Namespace of the common elements (`ssc:`).
pub const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
/// Namespace of parameter values (`ssv:`).
pub const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// Namespace of the Open Simulation Platform annotations (`osp:`).
pub const NS_OSP: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";
/// Namespace of parameter mappings (refused by the reader).
pub const NS_SSM: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterMapping";
/// Namespace of signal dictionaries (refused by the reader).
pub const NS_SSB: &str = "http://ssp-standard.org/SSP1/SystemStructureSignalDictionary";

/// The annotation type under which libcosim reads the co-simulation algorithm.
pub const OSP_ANNOTATION_TYPE: &str = "com.opensimulationplatform";
/// The component type of an FMU (the default of SSP 1.0 when `type` is omitted).
pub const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";
/// The name of the SSD an `.ssp` archive or a directory is opened at.
pub const DEFAULT_SSD: &str = "SystemStructure.ssd";
/// How deep the reader lets elements nest (an SSD nests some ten levels; the annotations of
/// other tools a few more): a tree of unbounded depth could exhaust the stack of the thread
/// that drops it.
pub const MAX_DEPTH: usize = 256;
/// The SSP version this crate writes and reads.
pub const SSP_VERSION: &str = "1.0";

/// A `ssd:SystemStructureDescription`: the root of an `.ssd` file.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemStructureDescription {
    /// `name` (required).
    pub name: String,
    /// `version`, `"1.0"` for SSP 1.0.
    pub version: String,
    pub system: System,
    pub default_experiment: Option<DefaultExperiment>,
}

/// `ssd:DefaultExperiment`, with the step of the Open Simulation Platform annotation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DefaultExperiment {
    /// `startTime` in s.
    pub start_time: Option<f64>,
    /// `stopTime` in s.
    pub stop_time: Option<f64>,
    /// `osp:FixedStepAlgorithm baseStepSize` in s, inside the `ssc:Annotation` of type
    /// `com.opensimulationplatform` (SSP 1.0 itself has no step).
    pub base_step_size: Option<f64>,
}

/// `ssd:System`: one flat system (nested systems are refused by the reader).
#[derive(Debug, Clone, PartialEq)]
pub struct System {
    /// `name` (required).
    pub name: String,
    pub description: Option<String>,
    /// The `ssd:Component`s of `ssd:Elements`, in document order.
    pub components: Vec<Component>,
    /// `ssd:Connections`, in document order.
    pub connections: Vec<Connection>,
}

/// `ssd:Component`.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// `name` (required, unique in the system).
    pub name: String,
    /// `source` (required): the FMU, relative to the SSD.
    pub source: String,
    /// `type`, [`FMU_TYPE`] when omitted.
    pub component_type: String,
    /// `implementation`: `any` (the default when omitted), `CoSimulation` or `ModelExchange`.
    pub implementation: Option<Implementation>,
    pub connectors: Vec<Connector>,
    /// `ssd:ParameterBindings`, in document order.
    pub parameter_bindings: Vec<ParameterBinding>,
}

/// `implementation` of a component.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Implementation {
    Any,
    CoSimulation,
    ModelExchange,
}

/// `ssd:Connector` of a component.
#[derive(Debug, Clone, PartialEq)]
pub struct Connector {
    pub name: String,
    pub kind: ConnectorKind,
    /// The typed child (`ssc:Real` etc.); SSP 1.0 lets it be omitted, the type then being the
    /// component's.
    pub connector_type: Option<ConnectorType>,
}

/// `kind` of a connector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConnectorKind {
    Input,
    Output,
    InOut,
    Parameter,
    CalculatedParameter,
}

/// The typed child of a connector.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ConnectorType {
    /// `ssc:Real` with its optional `unit`.
    Real {
        unit: Option<String>,
    },
    Integer,
    Boolean,
    String,
}

/// `ssd:ParameterBinding`: one parameter set, inline or from an `.ssv` file.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterBinding {
    /// `source`: the `.ssv` file, relative to the SSD; `None` for an inline
    /// `ssd:ParameterValues`.
    pub source: Option<String>,
    pub parameter_set: ParameterSet,
}

/// `ssv:ParameterSet`.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterSet {
    /// `name` (required).
    pub name: String,
    /// `version`, `"1.0"`.
    pub version: String,
    pub parameters: Vec<Parameter>,
}

/// `ssv:Parameter`.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    pub name: String,
    pub value: ParameterValue,
}

/// The typed value of a parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum ParameterValue {
    /// `ssv:Real`, with its optional `unit` (no conversion is made).
    Real {
        value: f64,
        unit: Option<String>,
    },
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// `ssd:Connection` from an output (or parameter) of one component to an input of another.
#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    pub start_element: String,
    pub start_connector: String,
    pub end_element: String,
    pub end_connector: String,
    /// `ssc:LinearTransformation`: `end = factor * start + offset`.
    pub transformation: Option<LinearTransformation>,
    /// `suppressUnitConversion`: the value passes unconverted between connectors of other
    /// units.
    pub suppress_unit_conversion: bool,
}

/// `ssc:LinearTransformation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearTransformation {
    /// `factor`, 1 when omitted.
    pub factor: f64,
    /// `offset`, 0 when omitted.
    pub offset: f64,
}

impl Default for LinearTransformation {
    fn default() -> Self {
        LinearTransformation {
            factor: 1.0,
            offset: 0.0,
        }
    }
}

impl ConnectorKind {
    /// The spelling of `kind`.
    pub fn as_str(self) -> &'static str {
        match self {
            ConnectorKind::Input => "input",
            ConnectorKind::Output => "output",
            ConnectorKind::InOut => "inout",
            ConnectorKind::Parameter => "parameter",
            ConnectorKind::CalculatedParameter => "calculatedParameter",
        }
    }

    /// The kind of a `kind` text, `None` for any other text.
    pub fn parse(text: &str) -> Option<Self> {
        Some(match text {
            "input" => ConnectorKind::Input,
            "output" => ConnectorKind::Output,
            "inout" => ConnectorKind::InOut,
            "parameter" => ConnectorKind::Parameter,
            "calculatedParameter" => ConnectorKind::CalculatedParameter,
            _ => return None,
        })
    }
}

impl Implementation {
    /// The spelling of `implementation`.
    pub fn as_str(self) -> &'static str {
        match self {
            Implementation::Any => "any",
            Implementation::CoSimulation => "CoSimulation",
            Implementation::ModelExchange => "ModelExchange",
        }
    }
}

impl ParameterValue {
    /// `Real`, `Integer`, `Boolean` or `String`.
    pub fn type_name(&self) -> &'static str {
        match self {
            ParameterValue::Real { .. } => "Real",
            ParameterValue::Integer(_) => "Integer",
            ParameterValue::Boolean(_) => "Boolean",
            ParameterValue::String(_) => "String",
        }
    }
}

impl ParameterSet {
    /// An SSP 1.0 parameter set of this name.
    pub fn new(name: impl Into<String>, parameters: Vec<Parameter>) -> Self {
        ParameterSet {
            name: name.into(),
            version: SSP_VERSION.to_owned(),
            parameters,
        }
    }
}

impl Parameter {
    pub fn real(name: impl Into<String>, value: f64) -> Self {
        Parameter {
            name: name.into(),
            value: ParameterValue::Real { value, unit: None },
        }
    }

    pub fn integer(name: impl Into<String>, value: i32) -> Self {
        Parameter {
            name: name.into(),
            value: ParameterValue::Integer(value),
        }
    }

    pub fn boolean(name: impl Into<String>, value: bool) -> Self {
        Parameter {
            name: name.into(),
            value: ParameterValue::Boolean(value),
        }
    }

    pub fn string(name: impl Into<String>, value: impl Into<String>) -> Self {
        Parameter {
            name: name.into(),
            value: ParameterValue::String(value.into()),
        }
    }
}

/// A component whose parameter sets carry more than one name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MixedSetNames {
    pub component: String,
    /// The distinct set names, in document order.
    pub names: Vec<String>,
}

impl Component {
    /// The parameters as SSP 1.0 applies them: the bindings in document order, a later value of
    /// a parameter replacing an earlier one. With `set = Some(name)`, only the sets of that name
    /// are applied. Each parameter appears once, at the place of its first binding, with its last
    /// value.
    pub fn applied_parameters(&self, set: Option<&str>) -> Vec<Parameter> {
        let mut out: Vec<Parameter> = Vec::new();
        let chosen = self
            .parameter_bindings
            .iter()
            .filter(|b| set.is_none_or(|name| b.parameter_set.name == name));
        for binding in chosen {
            for p in &binding.parameter_set.parameters {
                match out.iter_mut().find(|q| q.name == p.name) {
                    Some(q) => q.value = p.value.clone(),
                    None => out.push(p.clone()),
                }
            }
        }
        out
    }

    /// The distinct names of the component's parameter sets, in document order.
    pub fn set_names(&self) -> Vec<&str> {
        let mut names: Vec<&str> = Vec::new();
        for b in &self.parameter_bindings {
            if !names.contains(&b.parameter_set.name.as_str()) {
                names.push(&b.parameter_set.name);
            }
        }
        names
    }

    /// The connector of this name.
    pub fn connector(&self, name: &str) -> Option<&Connector> {
        self.connectors.iter().find(|c| c.name == name)
    }
}

impl System {
    /// The component of this name.
    pub fn component(&self, name: &str) -> Option<&Component> {
        self.components.iter().find(|c| c.name == name)
    }

    /// The unit conversion `connection` asks for, as the refusal of a reader that converts
    /// no units: its ends are Real connectors of different units, and it does not suppress
    /// the conversion.
    ///
    /// [`open`] leaves this to its caller: a caller that checks the connection against the
    /// FMUs (an output to an input?) can then say what is wrong with it first, rather than
    /// that its units differ.
    pub fn unit_conversion(&self, connection: &Connection) -> Option<Refusal> {
        let unit = |element: &str, connector: &str| match &self
            .component(element)?
            .connector(connector)?
            .connector_type
        {
            Some(ConnectorType::Real { unit }) => unit.clone(),
            _ => None,
        };
        let start = unit(&connection.start_element, &connection.start_connector)?;
        let end = unit(&connection.end_element, &connection.end_connector)?;
        (start != end && !connection.suppress_unit_conversion)
            .then_some(Refusal::UnitConversion { start, end })
    }
}

impl SystemStructureDescription {
    /// The distinct parameter-set names of every component, in document order.
    pub fn set_names(&self) -> Vec<&str> {
        let mut names: Vec<&str> = Vec::new();
        for c in &self.system.components {
            for n in c.set_names() {
                if !names.contains(&n) {
                    names.push(n);
                }
            }
        }
        names
    }

    /// The components whose parameter sets carry different names: applying every set of such
    /// a component (SSP 1.0's rule when no set is chosen) mixes what were probably meant as
    /// alternatives, so a caller warns when no set name was chosen.
    pub fn mixed_set_names(&self) -> Vec<MixedSetNames> {
        self.system
            .components
            .iter()
            .filter_map(|c| {
                let names = c.set_names();
                (names.len() > 1).then(|| MixedSetNames {
                    component: c.name.clone(),
                    names: names.into_iter().map(str::to_owned).collect(),
                })
            })
            .collect()
    }

    /// The parameters of every component (in component order) as
    /// [`Component::applied_parameters`] applies them; components without a parameter are
    /// left out. A set name that no component carries is an error listing the names there are.
    pub fn applied_parameters(
        &self,
        set: Option<&str>,
    ) -> Result<Vec<(String, Vec<Parameter>)>, SspError> {
        if let Some(name) = set {
            let names = self.set_names();
            if !names.contains(&name) {
                return Err(SspError::UnknownParameterSet {
                    name: name.to_owned(),
                    available: names.into_iter().map(str::to_owned).collect(),
                });
            }
        }
        Ok(self
            .system
            .components
            .iter()
            .map(|c| (c.name.clone(), c.applied_parameters(set)))
            .filter(|(_, p)| !p.is_empty())
            .collect())
    }
}
