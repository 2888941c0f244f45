//! Errors of reading and writing SSP files.

use std::fmt;

/// Where something is: the file (a path, or `archive.ssp!/entry` inside an archive), the line
/// and the element as the file spells it (with its prefix).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    pub file: String,
    pub line: usize,
    pub element: String,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} line {}: <{}>", self.file, self.line, self.element)
    }
}

/// What the reader refuses because it cannot honour it without changing the meaning of the
/// system.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Refusal {
    /// A `ssd:System` inside `ssd:Elements`.
    NestedSystem,
    /// `ssd:Connectors` of the system itself.
    SystemConnectors,
    /// `ssd:ParameterBindings` of the system itself.
    SystemParameterBindings,
    /// `ssd:ParameterMapping` in a binding.
    ParameterMapping,
    /// `ssd:SignalDictionaries` or a `ssd:SignalDictionaryReference`.
    SignalDictionary,
    /// A connection between connectors of different units (SSP converts between them).
    UnitConversion { start: String, end: String },
    /// A connection transformation other than `ssc:LinearTransformation`.
    Transformation(String),
    /// `implementation` other than `CoSimulation` or `any`.
    Implementation(String),
    /// An Enumeration connector or parameter.
    Enumeration,
    /// A Binary connector or parameter.
    Binary,
    /// A component `type` other than `application/x-fmu-sharedlibrary`.
    ComponentType(String),
    /// A binding `type` other than `application/x-ssp-parameter-set`.
    BindingType(String),
    /// `sourceBase="component"`: a parameter set inside the component's own source.
    BindingSourceBase,
    /// A binding `prefix` (names of the set are then not the names of the component).
    BindingPrefix(String),
    /// A connection end without `startElement`/`endElement`: a connector of the system.
    SystemConnection,
    /// A connection to an element that is not a component of the system.
    UndeclaredElement(String),
    /// A connection to a connector that the component does not declare.
    UndeclaredConnector { element: String, connector: String },
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Refusal::NestedSystem => write!(f, "nested systems are not supported"),
            Refusal::SystemConnectors => write!(f, "connectors of the system itself are not supported"),
            Refusal::SystemParameterBindings => {
                write!(f, "parameter bindings of the system itself are not supported")
            }
            Refusal::ParameterMapping => write!(f, "parameter mappings are not supported"),
            Refusal::SignalDictionary => write!(f, "signal dictionaries are not supported"),
            Refusal::UnitConversion { start, end } => write!(
                f,
                "the connection converts from unit {start:?} to unit {end:?}; unit conversions are not supported"
            ),
            Refusal::Transformation(name) => write!(
                f,
                "the transformation {name} is not supported (only ssc:LinearTransformation)"
            ),
            Refusal::Implementation(value) => write!(
                f,
                "implementation=\"{value}\" is not supported (only CoSimulation or any)"
            ),
            Refusal::Enumeration => write!(f, "Enumeration connectors and parameters are not supported"),
            Refusal::Binary => write!(f, "Binary connectors and parameters are not supported"),
            Refusal::ComponentType(t) => write!(
                f,
                "type=\"{t}\" is not supported (only {})",
                crate::FMU_TYPE
            ),
            Refusal::BindingType(t) => write!(
                f,
                "type=\"{t}\" is not supported (only application/x-ssp-parameter-set)"
            ),
            Refusal::BindingSourceBase => write!(
                f,
                "sourceBase=\"component\" is not supported (only parameter sets beside the SSD)"
            ),
            Refusal::BindingPrefix(p) => write!(f, "prefix=\"{p}\" is not supported"),
            Refusal::SystemConnection => write!(
                f,
                "a connection without startElement or endElement connects a connector of the system, which is not supported"
            ),
            Refusal::UndeclaredElement(e) => {
                write!(f, "the connection names the element {e:?}, which is not a component of the system")
            }
            Refusal::UndeclaredConnector { element, connector } => write!(
                f,
                "the connection names the connector {element}.{connector}, which the component does not declare"
            ),
        }
    }
}

/// Error reading or writing SSP files.
#[derive(Debug, thiserror::Error)]
pub enum SspError {
    /// A file or directory cannot be read or written.
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// A file is not a regular file (a device, a FIFO), or holds more than a document may.
    #[error(transparent)]
    Read(#[from] bounded_io::FileError),
    /// An archive is beyond its limits (a zip bomb, a name twice), or not a zip archive.
    #[error(transparent)]
    Unreadable(#[from] bounded_io::archive::ArchiveError),
    /// A zip archive cannot be written.
    #[error("{path}: {source}")]
    Zip {
        path: String,
        #[source]
        source: zip::result::ZipError,
    },
    /// The path is neither an `.ssd`, nor an archive, nor a directory holding
    /// `SystemStructure.ssd`; or the archive has no such entry.
    #[error("{path}: {message}")]
    NotFound { path: String, message: String },
    /// An archive cannot be written as asked (two different entries of one name, a binding
    /// source that leaves the archive).
    #[error("{path}: {message}")]
    Archive { path: String, message: String },
    /// The text is not well-formed XML, or a prefix is not bound.
    #[error("{file} line {line}: not well-formed XML: {message}")]
    Xml {
        file: String,
        line: usize,
        message: String,
    },
    /// A required attribute is absent.
    #[error("{at}: required attribute {attribute} is missing")]
    MissingAttribute {
        at: Box<Location>,
        attribute: String,
    },
    /// An attribute's text is not a value of its type.
    #[error("{at}: {attribute}=\"{value}\" is not {expected}")]
    InvalidValue {
        at: Box<Location>,
        attribute: String,
        value: String,
        expected: String,
    },
    /// The document does not have the shape SSP 1.0 gives it (a wrong root, a missing or
    /// unexpected element, a duplicate name).
    #[error("{at}: {message}")]
    Invalid { at: Box<Location>, message: String },
    /// Something the reader cannot honour without changing the system's meaning.
    #[error("{at}: {what}")]
    Refused { at: Box<Location>, what: Refusal },
    /// `--parameter-set NAME` names a set that no component has.
    #[error("no parameter set is named {name:?} (the system has {available:?})")]
    UnknownParameterSet {
        name: String,
        available: Vec<String>,
    },
}
