//! Reader of `.ssd` and `.ssv` files, alone, in a directory or inside an `.ssp` archive.
//!
//! The text is first collected into a small element tree with every element's namespace
//! resolved by quick-xml's `NsReader` (so `a:System` bound to the SSD namespace is a System
//! whatever the prefix), its unprefixed attributes and its line; the typed pass then walks the
//! tree. Every child element is either understood, refused ([`Refusal`]), left aside and listed
//! ([`Ignored`]), or an error: nothing is skipped silently.

use std::fmt;
use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};

use quick_xml::events::{BytesStart, Event};
use quick_xml::name::ResolveResult;
use quick_xml::reader::NsReader;
use quick_xml::XmlVersion;

use crate::write::{entry_dir, join_entry};
use crate::{
    Component, Connection, Connector, ConnectorKind, ConnectorType, DefaultExperiment,
    Implementation, LinearTransformation, Location, Parameter, ParameterBinding, ParameterSet,
    ParameterValue, Refusal, SspError, System, SystemStructureDescription, DEFAULT_SSD, FMU_TYPE,
    NS_OSP, NS_SSB, NS_SSC, NS_SSD, NS_SSM, NS_SSV, OSP_ANNOTATION_TYPE,
};

/// Something the reader left aside because it does not change the simulation, for a caller's
/// `--verbose` listing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ignored {
    pub at: Location,
    pub what: String,
}

impl fmt::Display for Ignored {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: ignored: {}", self.at, self.what)
    }
}

/// Where an SSD was read from, and so what its relative `source`s are relative to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// An `.ssd` file on disk (opened directly or as `SystemStructure.ssd` of a directory).
    File(PathBuf),
    /// An entry of an `.ssp` archive.
    Archive { archive: PathBuf, entry: String },
}

/// An SSD as read: the system, what was left aside, where it came from, and where each part
/// of the system is in its files.
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    pub ssd: SystemStructureDescription,
    pub ignored: Vec<Ignored>,
    pub origin: Origin,
    pub locations: Locations,
}

/// Where the reader found each part of the system (file, line, element), index by index with
/// the typed model, so that a caller checking the system against its FMUs (a connector or a
/// parameter that names no variable, a source that is not there) can point at the element.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Locations {
    /// The root element.
    pub root: Option<Location>,
    /// One per component (`ssd:Component`).
    pub components: Vec<Location>,
    /// Per component, one per connector (`ssd:Connector`).
    pub connectors: Vec<Vec<Location>>,
    /// Per component, one per parameter binding (`ssd:ParameterBinding`).
    pub bindings: Vec<Vec<Location>>,
    /// Per component, per binding, one per parameter (`ssv:Parameter`, in the `.ssv` file of a
    /// `source` binding).
    pub parameters: Vec<Vec<Vec<Location>>>,
    /// One per connection (`ssd:Connection`).
    pub connections: Vec<Location>,
    /// The `ssd:DefaultExperiment`.
    pub default_experiment: Option<Location>,
}

impl Locations {
    /// The component `c`, or the root when it is not known.
    pub fn component(&self, c: usize) -> Option<&Location> {
        self.components.get(c).or(self.root.as_ref())
    }

    /// Connector `k` of component `c`, else the component.
    pub fn connector(&self, c: usize, k: usize) -> Option<&Location> {
        self.connectors
            .get(c)
            .and_then(|l| l.get(k))
            .or_else(|| self.component(c))
    }

    /// Parameter `p` of binding `b` of component `c`, else the binding, else the component.
    pub fn parameter(&self, c: usize, b: usize, p: usize) -> Option<&Location> {
        self.parameters
            .get(c)
            .and_then(|l| l.get(b))
            .and_then(|l| l.get(p))
            .or_else(|| self.bindings.get(c).and_then(|l| l.get(b)))
            .or_else(|| self.component(c))
    }

    /// Connection `i`, else the root.
    pub fn connection(&self, i: usize) -> Option<&Location> {
        self.connections.get(i).or(self.root.as_ref())
    }
}

impl Origin {
    /// The file as error messages name it: a path, or `archive.ssp!/entry`.
    pub fn label(&self) -> String {
        match self {
            Origin::File(p) => p.display().to_string(),
            Origin::Archive { archive, entry } => format!("{}!/{entry}", archive.display()),
        }
    }
}

impl Loaded {
    /// The bytes of a file the SSD refers to (a component's FMU), relative to the SSD, else to
    /// the archive's root.
    pub fn read_resource(&self, source: &str) -> Result<Vec<u8>, SspError> {
        match &self.origin {
            Origin::File(ssd) => {
                let path = resolve_on_disk(ssd, source)?;
                fs::read(&path).map_err(|source| SspError::Io {
                    path: path.display().to_string(),
                    source,
                })
            }
            Origin::Archive { archive, entry } => {
                let mut zip = open_zip(archive)?;
                let name = resolve_in_zip(&zip, archive, entry, source)?;
                read_zip_entry(&mut zip, archive, &name)
            }
        }
    }
}

/// Reads an SSP: an `.ssp` archive (its `SystemStructure.ssd`), a directory holding a
/// `SystemStructure.ssd`, or an `.ssd` file.
pub fn open(path: &Path) -> Result<Loaded, SspError> {
    let label = path.display().to_string();
    let meta = fs::metadata(path).map_err(|source| SspError::Io {
        path: label.clone(),
        source,
    })?;
    if meta.is_dir() {
        let ssd = path.join(DEFAULT_SSD);
        if !ssd.is_file() {
            return Err(SspError::NotFound {
                path: label,
                message: format!("the directory holds no {DEFAULT_SSD}"),
            });
        }
        return open_file(&ssd);
    }
    if is_zip(path)? {
        return open_in_archive(path, DEFAULT_SSD);
    }
    open_file(path)
}

/// Reads the SSD `entry` (e.g. `SystemStructure.ssd`, `variant.ssd`) of an `.ssp` archive.
pub fn open_in_archive(archive: &Path, entry: &str) -> Result<Loaded, SspError> {
    let mut zip = open_zip(archive)?;
    let entry = entry.trim_start_matches("./").to_owned();
    let bytes = read_zip_entry(&mut zip, archive, &entry)?;
    let origin = Origin::Archive {
        archive: archive.to_path_buf(),
        entry: entry.clone(),
    };
    let label = origin.label();
    let xml = utf8(bytes, &label)?;
    let mut load_ssv = |source: &str| -> Result<(String, String), SspError> {
        let name = resolve_in_zip(&zip, archive, &entry, source)?;
        let bytes = read_zip_entry(&mut zip, archive, &name)?;
        let label = format!("{}!/{name}", archive.display());
        Ok((label.clone(), utf8(bytes, &label)?))
    };
    let mut ignored = Vec::new();
    let mut locations = Locations::default();
    let ssd = read_ssd(&xml, &label, &mut load_ssv, &mut ignored, &mut locations)?;
    Ok(Loaded {
        ssd,
        ignored,
        origin,
        locations,
    })
}

fn open_file(path: &Path) -> Result<Loaded, SspError> {
    let label = path.display().to_string();
    let bytes = fs::read(path).map_err(|source| SspError::Io {
        path: label.clone(),
        source,
    })?;
    let xml = utf8(bytes, &label)?;
    let mut load_ssv = |source: &str| -> Result<(String, String), SspError> {
        let file = resolve_on_disk(path, source)?;
        let label = file.display().to_string();
        let bytes = fs::read(&file).map_err(|source| SspError::Io {
            path: label.clone(),
            source,
        })?;
        Ok((label.clone(), utf8(bytes, &label)?))
    };
    let mut ignored = Vec::new();
    let mut locations = Locations::default();
    let ssd = read_ssd(&xml, &label, &mut load_ssv, &mut ignored, &mut locations)?;
    Ok(Loaded {
        ssd,
        ignored,
        origin: Origin::File(path.to_path_buf()),
        locations,
    })
}

fn utf8(bytes: Vec<u8>, label: &str) -> Result<String, SspError> {
    String::from_utf8(bytes).map_err(|e| SspError::Xml {
        file: label.to_owned(),
        line: 1,
        message: format!("the file is not UTF-8: {e}"),
    })
}

fn is_zip(path: &Path) -> Result<bool, SspError> {
    let mut head = [0u8; 4];
    let mut file = fs::File::open(path).map_err(|source| SspError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let n = file.read(&mut head).map_err(|source| SspError::Io {
        path: path.display().to_string(),
        source,
    })?;
    Ok(n == 4 && head == *b"PK\x03\x04")
}

fn open_zip(archive: &Path) -> Result<zip::ZipArchive<fs::File>, SspError> {
    let label = archive.display().to_string();
    let file = fs::File::open(archive).map_err(|source| SspError::Io {
        path: label.clone(),
        source,
    })?;
    zip::ZipArchive::new(file).map_err(|source| SspError::Zip {
        path: label,
        source,
    })
}

fn read_zip_entry(
    zip: &mut zip::ZipArchive<fs::File>,
    archive: &Path,
    name: &str,
) -> Result<Vec<u8>, SspError> {
    let label = format!("{}!/{name}", archive.display());
    if zip.index_for_name(name).is_none() {
        {
            let ssds: Vec<String> = zip
                .file_names()
                .filter_map(Result::ok)
                .filter(|n| n.ends_with(".ssd"))
                .map(|n| n.into_owned())
                .collect();
            return Err(SspError::NotFound {
                path: archive.display().to_string(),
                message: format!("the archive has no entry {name} (its SSDs: {ssds:?})"),
            });
        }
    }
    let mut entry = zip.by_name(name).map_err(|source| SspError::Zip {
        path: label.clone(),
        source,
    })?;
    let mut bytes = Vec::new();
    entry
        .read_to_end(&mut bytes)
        .map_err(|source| SspError::Io {
            path: label,
            source,
        })?;
    Ok(bytes)
}

/// The archive entry a `source` of the SSD `ssd_entry` names: relative to the SSD, else to
/// the archive's root.
fn resolve_in_zip(
    zip: &zip::ZipArchive<fs::File>,
    archive: &Path,
    ssd_entry: &str,
    source: &str,
) -> Result<String, SspError> {
    let candidates = [
        join_entry(entry_dir(ssd_entry), source),
        join_entry("", source),
    ];
    for name in candidates.into_iter().flatten() {
        if zip.index_for_name(&name).is_some() {
            return Ok(name);
        }
    }
    Err(SspError::NotFound {
        path: format!("{}!/{ssd_entry}", archive.display()),
        message: format!(
            "source {source:?} is in the archive neither beside the SSD nor at its root"
        ),
    })
}

/// The file a `source` of the SSD at `ssd` names, relative to the SSD's directory.
fn resolve_on_disk(ssd: &Path, source: &str) -> Result<PathBuf, SspError> {
    let source = source.strip_prefix("./").unwrap_or(source);
    let path = ssd.parent().unwrap_or(Path::new(".")).join(source);
    if path.exists() {
        Ok(path)
    } else {
        Err(SspError::NotFound {
            path: ssd.display().to_string(),
            message: format!("source {source:?} ({}) does not exist", path.display()),
        })
    }
}

// ---------------------------------------------------------------------------------------------
// The element tree.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ns {
    Ssd,
    Ssc,
    Ssv,
    Osp,
    Ssm,
    Ssb,
    /// No namespace.
    None,
    /// Any other namespace.
    Other,
}

struct El {
    ns: Ns,
    local: String,
    /// The name as the file writes it, prefix included.
    qname: String,
    /// Unprefixed attributes by name (namespace declarations and attributes of other
    /// namespaces, e.g. `xsi:schemaLocation`, are not kept).
    attrs: Vec<(String, String)>,
    children: Vec<El>,
    line: usize,
}

impl El {
    fn is(&self, ns: Ns, local: &str) -> bool {
        self.ns == ns && self.local == local
    }

    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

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

fn parse_tree(xml: &str, file: &str) -> Result<El, SspError> {
    let mut reader = NsReader::from_str(xml);
    let mut lines = LineCounter {
        bytes: xml.as_bytes(),
        offset: 0,
        line: 1,
    };
    let xml_error = |line: usize, message: String| SspError::Xml {
        file: file.to_owned(),
        line,
        message,
    };
    let mut stack: Vec<El> = Vec::new();
    let mut root: Option<El> = None;
    loop {
        let start = reader.buffer_position();
        let event = match reader.read_event() {
            Ok(event) => event,
            Err(e) => {
                let line = lines.line_at(reader.error_position());
                return Err(xml_error(line, e.to_string()));
            }
        };
        match event {
            Event::Start(e) | Event::Empty(e) if root.is_some() => {
                let line = lines.line_at(start);
                let name = e.name().as_ref().to_owned();
                return Err(xml_error(
                    line,
                    format!("element <{name}> after the end of the root element"),
                ));
            }
            Event::Start(e) => {
                let line = lines.line_at(start);
                let el = element(&reader, &e, line).map_err(|m| xml_error(line, m))?;
                stack.push(el);
            }
            Event::Empty(e) => {
                let line = lines.line_at(start);
                let el = element(&reader, &e, line).map_err(|m| xml_error(line, m))?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(el),
                    None => root = Some(el),
                }
            }
            Event::End(_) => {
                if let Some(el) = stack.pop() {
                    match stack.last_mut() {
                        Some(parent) => parent.children.push(el),
                        None => root = Some(el),
                    }
                }
            }
            Event::Eof => break,
            // Text, comments, processing instructions and the declaration carry nothing an
            // SSD or SSV stores (SSP 1.0 keeps everything in attributes).
            _ => {}
        }
    }
    let end = lines.line_at(xml.len() as u64);
    if let Some(open) = stack.last() {
        return Err(xml_error(
            end,
            format!(
                "the document ends inside <{}> opened on line {}",
                open.qname, open.line
            ),
        ));
    }
    root.ok_or_else(|| xml_error(end, "there is no root element".to_owned()))
}

fn element(reader: &NsReader<&[u8]>, e: &BytesStart<'_>, line: usize) -> Result<El, String> {
    let qname = e.name().as_ref().to_owned();
    let (resolved, local) = reader.resolver().resolve_element(e.name());
    let ns = match resolved {
        ResolveResult::Bound(ns) => match ns.as_ref() {
            NS_SSD => Ns::Ssd,
            NS_SSC => Ns::Ssc,
            NS_SSV => Ns::Ssv,
            NS_OSP => Ns::Osp,
            NS_SSM => Ns::Ssm,
            NS_SSB => Ns::Ssb,
            _ => Ns::Other,
        },
        ResolveResult::Unbound => Ns::None,
        ResolveResult::Unknown(prefix) => {
            return Err(format!(
                "<{qname}>: the prefix {prefix:?} is not bound to a namespace"
            ))
        }
    };
    let local = local.as_ref().to_owned();
    let mut attrs = Vec::new();
    for attribute in e.attributes() {
        let attribute = attribute.map_err(|err| format!("<{qname}>: {err}"))?;
        if attribute.key.as_namespace_binding().is_some() {
            continue;
        }
        let (resolved, key) = reader.resolver().resolve_attribute(attribute.key);
        match resolved {
            ResolveResult::Unbound => {}
            ResolveResult::Bound(_) => continue,
            ResolveResult::Unknown(prefix) => {
                return Err(format!(
                    "<{qname}>: the prefix {prefix:?} of an attribute is not bound to a namespace"
                ))
            }
        }
        let value = attribute
            .normalized_value(XmlVersion::Implicit1_0)
            .map_err(|err| format!("<{qname}>: {err}"))?
            .into_owned();
        attrs.push((key.as_ref().to_owned(), value));
    }
    Ok(El {
        ns,
        local,
        qname,
        attrs,
        children: Vec::new(),
        line,
    })
}

// ---------------------------------------------------------------------------------------------
// The typed pass.

/// Reads the `source` of a binding: (file label, text).
type SsvLoader<'a> = dyn FnMut(&str) -> Result<(String, String), SspError> + 'a;

struct Doc<'a> {
    file: String,
    ignored: &'a mut Vec<Ignored>,
    locations: &'a mut Locations,
}

impl Doc<'_> {
    fn location(&self, el: &El) -> Location {
        Location {
            file: self.file.clone(),
            line: el.line,
            element: el.qname.clone(),
        }
    }

    fn at(&self, el: &El) -> Box<Location> {
        Box::new(self.location(el))
    }

    fn ignore(&mut self, el: &El, what: impl Into<String>) {
        let at = self.location(el);
        self.ignored.push(Ignored {
            at,
            what: what.into(),
        });
    }

    fn refuse<T>(&self, el: &El, what: Refusal) -> Result<T, SspError> {
        Err(SspError::Refused {
            at: self.at(el),
            what,
        })
    }

    fn invalid<T>(&self, el: &El, message: impl Into<String>) -> Result<T, SspError> {
        Err(SspError::Invalid {
            at: self.at(el),
            message: message.into(),
        })
    }

    fn unexpected<T>(&self, parent: &El, child: &El) -> Result<T, SspError> {
        self.invalid(
            child,
            format!("unexpected element inside <{}>", parent.qname),
        )
    }

    fn req<'e>(&self, el: &'e El, key: &str) -> Result<&'e str, SspError> {
        el.attr(key).ok_or_else(|| SspError::MissingAttribute {
            at: self.at(el),
            attribute: key.to_owned(),
        })
    }

    fn invalid_value(&self, el: &El, key: &str, value: &str, expected: &str) -> SspError {
        SspError::InvalidValue {
            at: self.at(el),
            attribute: key.to_owned(),
            value: value.to_owned(),
            expected: expected.to_owned(),
        }
    }

    fn f64_attr(&self, el: &El, key: &str) -> Result<Option<f64>, SspError> {
        el.attr(key)
            .map(|v| parse_f64(v).ok_or_else(|| self.invalid_value(el, key, v, "an xs:double")))
            .transpose()
    }

    fn bool_attr(&self, el: &El, key: &str) -> Result<Option<bool>, SspError> {
        el.attr(key)
            .map(|v| parse_bool(v).ok_or_else(|| self.invalid_value(el, key, v, "an xs:boolean")))
            .transpose()
    }

    /// Lists an annotations element: one entry per annotation, with its type.
    fn ignore_annotations(&mut self, el: &El) {
        if el.children.is_empty() {
            self.ignore(el, "empty annotations");
        }
        for a in &el.children {
            let what = match a.attr("type") {
                Some(t) => format!("annotation of type {t:?}"),
                None => "annotation without a type".to_owned(),
            };
            self.ignore(a, what);
        }
    }
}

fn parse_f64(text: &str) -> Option<f64> {
    match text.trim() {
        "INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        // Rust also accepts "inf", "infinity" and "nan", which xs:double does not.
        t if t
            .chars()
            .any(|c| c.is_ascii_alphabetic() && c != 'e' && c != 'E') =>
        {
            None
        }
        t => t.parse().ok(),
    }
}

fn parse_bool(text: &str) -> Option<bool> {
    match text.trim() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

/// Reads an SSD text; `load_ssv` reads the `.ssv` files of `source` bindings.
fn read_ssd(
    xml: &str,
    file: &str,
    load_ssv: &mut SsvLoader<'_>,
    ignored: &mut Vec<Ignored>,
    locations: &mut Locations,
) -> Result<SystemStructureDescription, SspError> {
    let root = parse_tree(xml, file)?;
    let mut doc = Doc {
        file: file.to_owned(),
        ignored,
        locations,
    };
    doc.locations.root = Some(doc.location(&root));
    if !root.is(Ns::Ssd, "SystemStructureDescription") {
        return doc.invalid(
            &root,
            format!("the root element is not ssd:SystemStructureDescription (namespace {NS_SSD})"),
        );
    }
    let name = doc.req(&root, "name")?.to_owned();
    let version = doc.req(&root, "version")?.to_owned();
    let mut system = None;
    let mut default_experiment = None;
    for child in &root.children {
        match (child.ns, child.local.as_str()) {
            (Ns::Ssd, "System") if system.is_none() => {
                system = Some(read_system(&mut doc, child, load_ssv)?)
            }
            (Ns::Ssd, "DefaultExperiment") if default_experiment.is_none() => {
                doc.locations.default_experiment = Some(doc.location(child));
                default_experiment = Some(read_default_experiment(&mut doc, child)?)
            }
            (Ns::Ssd, "Units") => doc.ignore(
                child,
                "unit definitions (unit conversions are refused where they would apply)",
            ),
            (Ns::Ssd, "Enumerations") => doc.ignore(
                child,
                "enumeration definitions (Enumeration connectors are refused)",
            ),
            (Ns::Ssd, "Annotations") => doc.ignore_annotations(child),
            _ => return doc.unexpected(&root, child),
        }
    }
    let Some(system) = system else {
        return doc.invalid(&root, "the system structure description has no ssd:System");
    };
    check_connections(&mut doc, &root, &system)?;
    Ok(SystemStructureDescription {
        name,
        version,
        system,
        default_experiment,
    })
}

fn read_default_experiment(doc: &mut Doc<'_>, el: &El) -> Result<DefaultExperiment, SspError> {
    let mut de = DefaultExperiment {
        start_time: doc.f64_attr(el, "startTime")?,
        stop_time: doc.f64_attr(el, "stopTime")?,
        base_step_size: None,
    };
    for child in &el.children {
        if !child.is(Ns::Ssd, "Annotations") {
            return doc.unexpected(el, child);
        }
        for annotation in &child.children {
            if !annotation.is(Ns::Ssc, "Annotation") {
                return doc.unexpected(child, annotation);
            }
            if annotation.attr("type") != Some(OSP_ANNOTATION_TYPE) {
                let what = format!(
                    "annotation of type {:?}",
                    annotation.attr("type").unwrap_or_default()
                );
                doc.ignore(annotation, what);
                continue;
            }
            for item in &annotation.children {
                if !item.is(Ns::Osp, "Algorithm") {
                    doc.ignore(
                        item,
                        "Open Simulation Platform annotation other than osp:Algorithm",
                    );
                    continue;
                }
                for algorithm in &item.children {
                    if !algorithm.is(Ns::Osp, "FixedStepAlgorithm") {
                        return doc.invalid(
                            algorithm,
                            "unknown Open Simulation Platform algorithm (only osp:FixedStepAlgorithm)",
                        );
                    }
                    let step = doc.req(algorithm, "baseStepSize")?;
                    let step = parse_f64(step)
                        .filter(|h| h.is_finite() && *h > 0.0)
                        .ok_or_else(|| {
                            doc.invalid_value(
                                algorithm,
                                "baseStepSize",
                                step,
                                "a positive xs:double",
                            )
                        })?;
                    de.base_step_size = Some(step);
                    if algorithm.attr("numWorkerThreads").is_some() {
                        doc.ignore(algorithm, "numWorkerThreads (a matter of the engine)");
                    }
                }
            }
        }
    }
    Ok(de)
}

fn read_system(
    doc: &mut Doc<'_>,
    el: &El,
    load_ssv: &mut SsvLoader<'_>,
) -> Result<System, SspError> {
    let mut system = System {
        name: doc.req(el, "name")?.to_owned(),
        description: el.attr("description").map(str::to_owned),
        components: Vec::new(),
        connections: Vec::new(),
    };
    for child in &el.children {
        match (child.ns, child.local.as_str()) {
            (Ns::Ssd, "Connectors") => return doc.refuse(child, Refusal::SystemConnectors),
            (Ns::Ssd, "ParameterBindings") => {
                return doc.refuse(child, Refusal::SystemParameterBindings)
            }
            (Ns::Ssd, "SignalDictionaries") => return doc.refuse(child, Refusal::SignalDictionary),
            (Ns::Ssd, "Elements") => {
                for e in &child.children {
                    match (e.ns, e.local.as_str()) {
                        (Ns::Ssd, "Component") => {
                            let c = read_component(doc, e, load_ssv)?;
                            if system.component(&c.name).is_some() {
                                return doc
                                    .invalid(e, format!("a second element named {:?}", c.name));
                            }
                            system.components.push(c);
                        }
                        (Ns::Ssd, "System") => return doc.refuse(e, Refusal::NestedSystem),
                        (Ns::Ssd, "SignalDictionaryReference") => {
                            return doc.refuse(e, Refusal::SignalDictionary)
                        }
                        _ => return doc.unexpected(child, e),
                    }
                }
            }
            (Ns::Ssd, "Connections") => {
                for c in &child.children {
                    if !c.is(Ns::Ssd, "Connection") {
                        return doc.unexpected(child, c);
                    }
                    system.connections.push(read_connection(doc, c)?);
                    let at = doc.location(c);
                    doc.locations.connections.push(at);
                }
            }
            (Ns::Ssd, "ElementGeometry") | (Ns::Ssd, "SystemGeometry") => {
                doc.ignore(child, "geometry")
            }
            (Ns::Ssd, "GraphicalElements") => doc.ignore(child, "graphical elements"),
            (Ns::Ssd, "Annotations") => doc.ignore_annotations(child),
            _ => return doc.unexpected(el, child),
        }
    }
    Ok(system)
}

fn read_component(
    doc: &mut Doc<'_>,
    el: &El,
    load_ssv: &mut SsvLoader<'_>,
) -> Result<Component, SspError> {
    let name = doc.req(el, "name")?.to_owned();
    let source = doc.req(el, "source")?.to_owned();
    let component_type = el.attr("type").unwrap_or(FMU_TYPE).to_owned();
    if component_type != FMU_TYPE {
        return doc.refuse(el, Refusal::ComponentType(component_type));
    }
    let implementation = match el.attr("implementation") {
        None => None,
        Some("any") => Some(Implementation::Any),
        Some("CoSimulation") => Some(Implementation::CoSimulation),
        Some("ModelExchange") => {
            return doc.refuse(el, Refusal::Implementation("ModelExchange".to_owned()))
        }
        Some(other) => {
            return Err(doc.invalid_value(
                el,
                "implementation",
                other,
                "any, CoSimulation or ModelExchange",
            ))
        }
    };
    let mut component = Component {
        name,
        source,
        component_type,
        implementation,
        connectors: Vec::new(),
        parameter_bindings: Vec::new(),
    };
    let at = doc.location(el);
    doc.locations.components.push(at);
    doc.locations.connectors.push(Vec::new());
    doc.locations.bindings.push(Vec::new());
    doc.locations.parameters.push(Vec::new());
    for child in &el.children {
        match (child.ns, child.local.as_str()) {
            (Ns::Ssd, "Connectors") => {
                for c in &child.children {
                    if !c.is(Ns::Ssd, "Connector") {
                        return doc.unexpected(child, c);
                    }
                    let connector = read_connector(doc, c)?;
                    if component.connector(&connector.name).is_some() {
                        return doc
                            .invalid(c, format!("a second connector named {:?}", connector.name));
                    }
                    component.connectors.push(connector);
                    let at = doc.location(c);
                    if let Some(list) = doc.locations.connectors.last_mut() {
                        list.push(at);
                    }
                }
            }
            (Ns::Ssd, "ParameterBindings") => {
                for b in &child.children {
                    if !b.is(Ns::Ssd, "ParameterBinding") {
                        return doc.unexpected(child, b);
                    }
                    let at = doc.location(b);
                    if let Some(list) = doc.locations.bindings.last_mut() {
                        list.push(at);
                    }
                    if let Some(list) = doc.locations.parameters.last_mut() {
                        list.push(Vec::new());
                    }
                    let binding = read_binding(doc, b, load_ssv)?;
                    component.parameter_bindings.push(binding);
                }
            }
            (Ns::Ssd, "ElementGeometry") => doc.ignore(child, "geometry"),
            (Ns::Ssd, "Annotations") => doc.ignore_annotations(child),
            _ => return doc.unexpected(el, child),
        }
    }
    Ok(component)
}

fn read_connector(doc: &mut Doc<'_>, el: &El) -> Result<Connector, SspError> {
    let name = doc.req(el, "name")?.to_owned();
    let kind_text = doc.req(el, "kind")?;
    let kind = ConnectorKind::parse(kind_text).ok_or_else(|| {
        doc.invalid_value(
            el,
            "kind",
            kind_text,
            "input, output, inout, parameter or calculatedParameter",
        )
    })?;
    let mut connector_type: Option<ConnectorType> = None;
    for child in &el.children {
        let ty = match (child.ns, child.local.as_str()) {
            (Ns::Ssc, "Real") => ConnectorType::Real {
                unit: child.attr("unit").map(str::to_owned),
            },
            (Ns::Ssc, "Integer") => ConnectorType::Integer,
            (Ns::Ssc, "Boolean") => ConnectorType::Boolean,
            (Ns::Ssc, "String") => ConnectorType::String,
            (Ns::Ssc, "Enumeration") => return doc.refuse(child, Refusal::Enumeration),
            (Ns::Ssc, "Binary") => return doc.refuse(child, Refusal::Binary),
            (Ns::Ssd, "ConnectorGeometry") => {
                doc.ignore(child, "geometry");
                continue;
            }
            (Ns::Ssd, "Annotations") => {
                doc.ignore_annotations(child);
                continue;
            }
            _ => return doc.unexpected(el, child),
        };
        if connector_type.is_some() {
            return doc.invalid(child, "a second type element of the connector");
        }
        connector_type = Some(ty);
    }
    Ok(Connector {
        name,
        kind,
        connector_type,
    })
}

fn read_binding(
    doc: &mut Doc<'_>,
    el: &El,
    load_ssv: &mut SsvLoader<'_>,
) -> Result<ParameterBinding, SspError> {
    if let Some(t) = el.attr("type") {
        if t != "application/x-ssp-parameter-set" {
            return doc.refuse(el, Refusal::BindingType(t.to_owned()));
        }
    }
    match el.attr("sourceBase") {
        None | Some("SSD") => {}
        Some("component") => return doc.refuse(el, Refusal::BindingSourceBase),
        Some(other) => return Err(doc.invalid_value(el, "sourceBase", other, "SSD or component")),
    }
    if let Some(p) = el.attr("prefix").filter(|p| !p.is_empty()) {
        return doc.refuse(el, Refusal::BindingPrefix(p.to_owned()));
    }
    let source = el.attr("source").map(str::to_owned);
    let mut inline = None;
    for child in &el.children {
        match (child.ns, child.local.as_str()) {
            (Ns::Ssd, "ParameterValues") if inline.is_none() => {
                let mut sets = child.children.iter();
                let (Some(set), None) = (sets.next(), sets.next()) else {
                    return doc.invalid(
                        child,
                        "ssd:ParameterValues must hold exactly one ssv:ParameterSet",
                    );
                };
                if !set.is(Ns::Ssv, "ParameterSet") {
                    return doc.unexpected(child, set);
                }
                inline = Some(read_parameter_set(doc, set)?);
            }
            (Ns::Ssd, "ParameterMapping") => return doc.refuse(child, Refusal::ParameterMapping),
            (Ns::Ssd, "Annotations") => doc.ignore_annotations(child),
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
            let root = parse_tree(&xml, &file)?;
            let mut ssv = Doc {
                file,
                ignored: &mut *doc.ignored,
                locations: &mut *doc.locations,
            };
            if !root.is(Ns::Ssv, "ParameterSet") {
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

fn read_parameter_set(doc: &mut Doc<'_>, el: &El) -> Result<ParameterSet, SspError> {
    let mut set = ParameterSet {
        name: doc.req(el, "name")?.to_owned(),
        version: doc.req(el, "version")?.to_owned(),
        parameters: Vec::new(),
    };
    let mut seen_parameters = false;
    for child in &el.children {
        match (child.ns, child.local.as_str()) {
            (Ns::Ssv, "Parameters") if !seen_parameters => {
                seen_parameters = true;
                for p in &child.children {
                    if !p.is(Ns::Ssv, "Parameter") {
                        return doc.unexpected(child, p);
                    }
                    set.parameters.push(read_parameter(doc, p)?);
                }
            }
            (Ns::Ssv, "Units") => doc.ignore(child, "unit definitions (no conversion is made)"),
            (Ns::Ssv, "Enumerations") => doc.ignore(
                child,
                "enumeration definitions (Enumeration parameters are refused)",
            ),
            (Ns::Ssv, "Annotations") => doc.ignore_annotations(child),
            _ => return doc.unexpected(el, child),
        }
    }
    if !seen_parameters {
        return doc.invalid(el, "the parameter set has no ssv:Parameters");
    }
    Ok(set)
}

fn read_parameter(doc: &mut Doc<'_>, el: &El) -> Result<Parameter, SspError> {
    let name = doc.req(el, "name")?.to_owned();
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
        let v = match (child.ns, child.local.as_str()) {
            (Ns::Ssv, "Real") => {
                let text = doc.req(child, "value")?;
                let v = parse_f64(text)
                    .ok_or_else(|| doc.invalid_value(child, "value", text, "an xs:double"))?;
                let unit = child.attr("unit").map(str::to_owned);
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
            (Ns::Ssv, "Integer") => {
                let text = doc.req(child, "value")?;
                ParameterValue::Integer(
                    text.trim()
                        .parse()
                        .map_err(|_| doc.invalid_value(child, "value", text, "an xs:int"))?,
                )
            }
            (Ns::Ssv, "Boolean") => {
                let text = doc.req(child, "value")?;
                ParameterValue::Boolean(
                    parse_bool(text)
                        .ok_or_else(|| doc.invalid_value(child, "value", text, "an xs:boolean"))?,
                )
            }
            (Ns::Ssv, "String") => ParameterValue::String(doc.req(child, "value")?.to_owned()),
            (Ns::Ssv, "Enumeration") => return doc.refuse(child, Refusal::Enumeration),
            (Ns::Ssv, "Binary") => return doc.refuse(child, Refusal::Binary),
            (Ns::Ssv, "Annotations") => {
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

/// A connection as read, with the line of its element kept for the checks against the
/// components.
fn read_connection(doc: &mut Doc<'_>, el: &El) -> Result<Connection, SspError> {
    let (Some(start_element), Some(end_element)) = (el.attr("startElement"), el.attr("endElement"))
    else {
        return doc.refuse(el, Refusal::SystemConnection);
    };
    let mut connection = Connection {
        start_element: start_element.to_owned(),
        start_connector: doc.req(el, "startConnector")?.to_owned(),
        end_element: end_element.to_owned(),
        end_connector: doc.req(el, "endConnector")?.to_owned(),
        transformation: None,
    };
    for child in &el.children {
        match (child.ns, child.local.as_str()) {
            (Ns::Ssc, "LinearTransformation") if connection.transformation.is_none() => {
                connection.transformation = Some(LinearTransformation {
                    factor: doc.f64_attr(child, "factor")?.unwrap_or(1.0),
                    offset: doc.f64_attr(child, "offset")?.unwrap_or(0.0),
                });
            }
            (Ns::Ssc, name) if name.ends_with("Transformation") => {
                return doc.refuse(child, Refusal::Transformation(child.qname.clone()))
            }
            (Ns::Ssd, "ConnectionGeometry") => doc.ignore(child, "geometry"),
            (Ns::Ssd, "Annotations") => doc.ignore_annotations(child),
            _ => return doc.unexpected(el, child),
        }
    }
    Ok(connection)
}

/// Every connection joins declared connectors of components, without a unit conversion.
fn check_connections(doc: &mut Doc<'_>, root: &El, system: &System) -> Result<(), SspError> {
    // The connection elements, in the order of `system.connections`.
    let elements: Vec<&El> = root
        .children
        .iter()
        .filter(|c| c.is(Ns::Ssd, "System"))
        .take(1)
        .flat_map(|s| s.children.iter().filter(|c| c.is(Ns::Ssd, "Connections")))
        .flat_map(|c| c.children.iter())
        .collect();
    for (connection, el) in system.connections.iter().zip(elements) {
        let mut ends = Vec::new();
        for (element, connector) in [
            (&connection.start_element, &connection.start_connector),
            (&connection.end_element, &connection.end_connector),
        ] {
            let Some(component) = system.component(element) else {
                return doc.refuse(el, Refusal::UndeclaredElement(element.clone()));
            };
            let Some(c) = component.connector(connector) else {
                return doc.refuse(
                    el,
                    Refusal::UndeclaredConnector {
                        element: element.clone(),
                        connector: connector.clone(),
                    },
                );
            };
            ends.push(c);
        }
        let unit = |c: &Connector| match &c.connector_type {
            Some(ConnectorType::Real { unit }) => unit.clone(),
            _ => None,
        };
        let suppressed = doc
            .bool_attr(el, "suppressUnitConversion")?
            .unwrap_or(false);
        match (unit(ends[0]), unit(ends[1])) {
            (Some(a), Some(b)) if a != b && !suppressed => {
                return doc.refuse(el, Refusal::UnitConversion { start: a, end: b })
            }
            (Some(a), Some(b)) if a != b => doc.ignore(
                el,
                format!(
                    "units {a:?} and {b:?} (suppressUnitConversion: the value passes unconverted)"
                ),
            ),
            (Some(a), Some(_)) => doc.ignore(
                el,
                format!("unit {a:?} on both ends (no conversion needed)"),
            ),
            (Some(a), None) | (None, Some(a)) => doc.ignore(
                el,
                format!("unit {a:?} on one end only (no conversion is made)"),
            ),
            (None, None) => {}
        }
    }
    Ok(())
}
