//! Writer of `.ssd` and `.ssv` files and of `.ssp` archives.
//!
//! The prefixes are exactly `ssd`, `ssc`, `ssv` and `osp`, all declared on the root element:
//! libcosim and ecos look elements up by their literal prefixed names, and libcosim iterates
//! the children of `osp:Algorithm` as algorithms (a namespace declaration there would count as
//! one). Elements come in the order of the SSP 1.0 schema; every connection's
//! `ssc:LinearTransformation` carries both `factor` and `offset` (ecos reads an omitted one as
//! 0). Numbers are written in their shortest round-trip form, so reading gives the same bits.

use std::io::{self, Seek, Write};
use std::path::Path;

use xml_base::write::{document, format_double, XmlWriter};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use crate::{
    Component, Connection, Connector, ConnectorType, DefaultExperiment, ParameterBinding,
    ParameterSet, ParameterValue, SspError, SystemStructureDescription, NS_OSP, NS_SSC, NS_SSD,
    NS_SSV, OSP_ANNOTATION_TYPE,
};

impl SystemStructureDescription {
    /// The `.ssd` text (UTF-8, with XML declaration, indented by two spaces). Bindings with a
    /// `source` are written as references only; [`write_archive`] writes their `.ssv` files.
    pub fn to_xml(&self) -> String {
        document(|w| write_ssd(w, self))
    }
}

impl ParameterSet {
    /// The `.ssv` text of this set as a file of its own.
    pub fn to_ssv_xml(&self) -> String {
        document(|w| write_parameter_set(w, self, true))
    }
}

fn write_ssd(w: &mut XmlWriter, ssd: &SystemStructureDescription) -> io::Result<()> {
    w.create_element("ssd:SystemStructureDescription")
        .with_attributes([
            ("xmlns:ssd", NS_SSD),
            ("xmlns:ssc", NS_SSC),
            ("xmlns:ssv", NS_SSV),
            ("xmlns:osp", NS_OSP),
            ("version", ssd.version.as_str()),
            ("name", ssd.name.as_str()),
        ])
        .write_inner_content(|w| {
            let system = &ssd.system;
            let mut e = w
                .create_element("ssd:System")
                .with_attribute(("name", system.name.as_str()));
            if let Some(d) = &system.description {
                e = e.with_attribute(("description", d.as_str()));
            }
            e.write_inner_content(|w| {
                if !system.components.is_empty() {
                    w.create_element("ssd:Elements").write_inner_content(|w| {
                        system
                            .components
                            .iter()
                            .try_for_each(|c| write_component(w, c))
                    })?;
                }
                if !system.connections.is_empty() {
                    w.create_element("ssd:Connections")
                        .write_inner_content(|w| {
                            system
                                .connections
                                .iter()
                                .try_for_each(|c| write_connection(w, c))
                        })?;
                }
                Ok(())
            })?;
            if let Some(de) = &ssd.default_experiment {
                write_default_experiment(w, de)?;
            }
            Ok(())
        })?;
    Ok(())
}

fn write_default_experiment(w: &mut XmlWriter, de: &DefaultExperiment) -> io::Result<()> {
    let start = de.start_time.map(format_double);
    let stop = de.stop_time.map(format_double);
    let mut e = w.create_element("ssd:DefaultExperiment");
    if let Some(s) = &start {
        e = e.with_attribute(("startTime", s.as_str()));
    }
    if let Some(s) = &stop {
        e = e.with_attribute(("stopTime", s.as_str()));
    }
    match de.base_step_size {
        None => e.write_empty().map(|_| ()),
        Some(step) => e
            .write_inner_content(|w| {
                w.create_element("ssd:Annotations")
                    .write_inner_content(|w| {
                        w.create_element("ssc:Annotation")
                            .with_attribute(("type", OSP_ANNOTATION_TYPE))
                            .write_inner_content(|w| {
                                w.create_element("osp:Algorithm").write_inner_content(|w| {
                                    w.create_element("osp:FixedStepAlgorithm")
                                        .with_attribute((
                                            "baseStepSize",
                                            format_double(step).as_str(),
                                        ))
                                        .write_empty()
                                        .map(|_| ())
                                })?;
                                Ok(())
                            })?;
                        Ok(())
                    })?;
                Ok(())
            })
            .map(|_| ()),
    }
}

fn write_component(w: &mut XmlWriter, c: &Component) -> io::Result<()> {
    let mut e = w.create_element("ssd:Component").with_attributes([
        ("name", c.name.as_str()),
        ("type", c.component_type.as_str()),
        ("source", c.source.as_str()),
    ]);
    if let Some(i) = c.implementation {
        e = e.with_attribute(("implementation", i.as_str()));
    }
    if c.connectors.is_empty() && c.parameter_bindings.is_empty() {
        return e.write_empty().map(|_| ());
    }
    e.write_inner_content(|w| {
        if !c.connectors.is_empty() {
            w.create_element("ssd:Connectors")
                .write_inner_content(|w| {
                    c.connectors.iter().try_for_each(|k| write_connector(w, k))
                })?;
        }
        if !c.parameter_bindings.is_empty() {
            w.create_element("ssd:ParameterBindings")
                .write_inner_content(|w| {
                    c.parameter_bindings
                        .iter()
                        .try_for_each(|b| write_binding(w, b))
                })?;
        }
        Ok(())
    })
    .map(|_| ())
}

fn write_connector(w: &mut XmlWriter, c: &Connector) -> io::Result<()> {
    let e = w
        .create_element("ssd:Connector")
        .with_attributes([("name", c.name.as_str()), ("kind", c.kind.as_str())]);
    match &c.connector_type {
        None => e.write_empty().map(|_| ()),
        Some(t) => e
            .write_inner_content(|w| {
                let (name, unit) = match t {
                    ConnectorType::Real { unit } => ("ssc:Real", unit.as_deref()),
                    ConnectorType::Integer => ("ssc:Integer", None),
                    ConnectorType::Boolean => ("ssc:Boolean", None),
                    ConnectorType::String => ("ssc:String", None),
                };
                let mut t = w.create_element(name);
                if let Some(u) = unit {
                    t = t.with_attribute(("unit", u));
                }
                t.write_empty().map(|_| ())
            })
            .map(|_| ()),
    }
}

fn write_binding(w: &mut XmlWriter, b: &ParameterBinding) -> io::Result<()> {
    match &b.source {
        Some(source) => w
            .create_element("ssd:ParameterBinding")
            .with_attribute(("source", source.as_str()))
            .write_empty()
            .map(|_| ()),
        None => w
            .create_element("ssd:ParameterBinding")
            .write_inner_content(|w| {
                w.create_element("ssd:ParameterValues")
                    .write_inner_content(|w| write_parameter_set(w, &b.parameter_set, false))?;
                Ok(())
            })
            .map(|_| ()),
    }
}

/// `ssv:ParameterSet`; `root` declares the `ssv` namespace for a file of its own.
fn write_parameter_set(w: &mut XmlWriter, set: &ParameterSet, root: bool) -> io::Result<()> {
    let mut e = w.create_element("ssv:ParameterSet");
    if root {
        e = e.with_attribute(("xmlns:ssv", NS_SSV));
    }
    e.with_attributes([
        ("version", set.version.as_str()),
        ("name", set.name.as_str()),
    ])
    .write_inner_content(|w| {
        let parameters = w.create_element("ssv:Parameters");
        if set.parameters.is_empty() {
            return parameters.write_empty().map(|_| ());
        }
        parameters.write_inner_content(|w| {
            for p in &set.parameters {
                w.create_element("ssv:Parameter")
                    .with_attribute(("name", p.name.as_str()))
                    .write_inner_content(|w| {
                        let (name, value, unit) = match &p.value {
                            ParameterValue::Real { value, unit } => {
                                ("ssv:Real", format_double(*value), unit.as_deref())
                            }
                            ParameterValue::Integer(v) => ("ssv:Integer", v.to_string(), None),
                            ParameterValue::Boolean(v) => ("ssv:Boolean", v.to_string(), None),
                            ParameterValue::String(v) => ("ssv:String", v.clone(), None),
                        };
                        let mut t = w
                            .create_element(name)
                            .with_attribute(("value", value.as_str()));
                        if let Some(u) = unit {
                            t = t.with_attribute(("unit", u));
                        }
                        t.write_empty().map(|_| ())
                    })?;
            }
            Ok(())
        })?;
        Ok(())
    })
    .map(|_| ())
}

fn write_connection(w: &mut XmlWriter, c: &Connection) -> io::Result<()> {
    let mut e = w.create_element("ssd:Connection").with_attributes([
        ("startElement", c.start_element.as_str()),
        ("startConnector", c.start_connector.as_str()),
        ("endElement", c.end_element.as_str()),
        ("endConnector", c.end_connector.as_str()),
    ]);
    if c.suppress_unit_conversion {
        e = e.with_attribute(("suppressUnitConversion", "true"));
    }
    match &c.transformation {
        None => e.write_empty().map(|_| ()),
        Some(t) => e
            .write_inner_content(|w| {
                w.create_element("ssc:LinearTransformation")
                    .with_attributes([
                        ("factor", format_double(t.factor).as_str()),
                        ("offset", format_double(t.offset).as_str()),
                    ])
                    .write_empty()
                    .map(|_| ())
            })
            .map(|_| ()),
    }
}

/// Joins a relative `source` to the directory of an archive entry, with `.` and `..` resolved;
/// `None` when it leaves the archive.
pub(crate) fn join_entry(dir: &str, source: &str) -> Option<String> {
    let mut parts: Vec<&str> = dir.split('/').filter(|p| !p.is_empty()).collect();
    for part in source.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop()?;
            }
            p => parts.push(p),
        }
    }
    Some(parts.join("/"))
}

/// The directory part of an archive entry name (`""` at the root).
pub(crate) fn entry_dir(entry: &str) -> &str {
    entry.rfind('/').map_or("", |i| &entry[..i])
}

/// Writes an `.ssp` archive: each SSD at its entry name (the first one normally
/// `SystemStructure.ssd`), the `.ssv` file of every binding with a `source` (relative to its
/// SSD; two SSDs may share one only with the same set), then the `files` (entry name, bytes),
/// e.g. the FMUs under `resources/`. Entries carry a fixed time stamp, so the bytes are a
/// function of the content.
pub fn write_archive(
    path: &Path,
    ssds: &[(&str, &SystemStructureDescription)],
    files: &[(&str, &[u8])],
) -> Result<(), SspError> {
    let label = path.display().to_string();
    let mut entries: Vec<(String, Vec<u8>)> = Vec::new();
    let invalid = |message: String| SspError::Archive {
        path: label.clone(),
        message,
    };
    for (name, ssd) in ssds {
        push_entry(&mut entries, name, ssd.to_xml().into_bytes()).map_err(invalid)?;
        for c in &ssd.system.components {
            for b in &c.parameter_bindings {
                let Some(source) = &b.source else { continue };
                let entry = join_entry(entry_dir(name), source).ok_or_else(|| {
                    invalid(format!(
                        "{name}: the binding source {source:?} leaves the archive"
                    ))
                })?;
                push_entry(
                    &mut entries,
                    &entry,
                    b.parameter_set.to_ssv_xml().into_bytes(),
                )
                .map_err(invalid)?;
            }
        }
    }
    for (name, bytes) in files {
        push_entry(&mut entries, name, bytes.to_vec()).map_err(invalid)?;
    }
    let file = std::fs::File::create(path).map_err(|source| SspError::Io {
        path: label.clone(),
        source,
    })?;
    zip_entries(file, &entries).map_err(|source| SspError::Zip {
        path: label.clone(),
        source,
    })
}

/// Adds an entry; the same name twice is an error unless the bytes are the same.
fn push_entry(
    entries: &mut Vec<(String, Vec<u8>)>,
    name: &str,
    bytes: Vec<u8>,
) -> Result<(), String> {
    match entries.iter().find(|(n, _)| n == name) {
        Some((_, old)) if *old == bytes => Ok(()),
        Some(_) => Err(format!("two different entries are named {name}")),
        None => {
            entries.push((name.to_owned(), bytes));
            Ok(())
        }
    }
}

fn zip_entries<W: Write + Seek>(
    sink: W,
    entries: &[(String, Vec<u8>)],
) -> zip::result::ZipResult<()> {
    let mut zip = ZipWriter::new(sink);
    let opts = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), opts)?;
        zip.write_all(bytes)?;
    }
    zip.finish()?;
    Ok(())
}
