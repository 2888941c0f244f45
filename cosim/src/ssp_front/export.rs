//! Resolved [`System`]s written as an SSP 1.0 archive: `harness export-ssp` writes one, and
//! `cargo xtask package` writes `fsic_joint.ssp`, one SSD per configuration of the same FMUs,
//! through the same functions ([`to_ssd`], [`write_archive`]).
//!
//! An SSD has a component per instance (in execution order), the FMUs under `resources/`, the
//! connectors of every input, output and parameter of each FMU (typed; without units unless
//! [`ExportOptions::connector_units`] asks for the units the model descriptions declare: the
//! system's connections pass values unconverted, and units that differ on the two ends would
//! ask an SSP importer to convert), the connections with their linear transformations, one
//! inline parameter set per component holding the system's start values and named as the
//! system, the start and stop time, and the step as the Open Simulation Platform annotation
//! that libcosim reads.
//!
//! SSP cannot hold stimuli: they are refused, by name, unless [`ExportOptions::drop_stimuli`]
//! drops them (the inputs they drove then keep their start values). What SSP cannot hold but
//! does not change the values is warned about: Gauss-Seidel and its order (SSP importers run
//! Jacobi; the components are written in execution order, so `harness run --algorithm
//! gauss-seidel` runs the same system), the record list, the tolerance, `no_feedthrough`.

use std::path::{Path, PathBuf};

use model_description::fmi3::read::{Causality as Causality3, Type};
use model_description::{Causality, SimpleTypeKind, VariableType};
use ssp::{
    Component, Connection, Connector, ConnectorKind, ConnectorType, DefaultExperiment,
    Implementation, LinearTransformation, Parameter, ParameterBinding, ParameterSet, SspError,
    SystemStructureDescription, DEFAULT_SSD, FMU_TYPE, SSP_VERSION,
};

use crate::scenario::Described;
use crate::system::{Algorithm, System, Value};

/// How to export.
#[derive(Debug, Clone, Default)]
pub struct ExportOptions {
    /// Drop the stimuli (with a warning) instead of refusing them.
    pub drop_stimuli: bool,
    /// The name of the system and of every component's parameter set (and of the SSD unless
    /// [`ExportOptions::ssd_name`] names it).
    pub name: String,
    /// The SSD's own `name`, when it is not [`ExportOptions::name`] (an archive of several
    /// configurations gives all its SSDs one name and each system its own).
    pub ssd_name: Option<String>,
    /// The system's `description`.
    pub description: Option<String>,
    /// Write each Real connector's unit as its model description declares it (directly or
    /// through its declared type).
    pub connector_units: bool,
    /// The system file declared an explicit record list (`[record] variables`).
    pub explicit_records: bool,
}

/// What an export wrote.
#[derive(Debug, Clone)]
pub struct Exported {
    pub ssd: SystemStructureDescription,
    /// The archive entries of the FMUs, with the files they came from.
    pub resources: Vec<(String, PathBuf)>,
    pub warnings: Vec<String>,
}

/// Why a system cannot be exported.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error(
        "SSP 1.0 cannot hold stimuli, and the system has {}: {}; pass --drop-stimuli to export \
         without them (the inputs then keep their start values)",
        .0.len(), .0.join(", ")
    )]
    Stimuli(Vec<String>),
    #[error("{0}")]
    Unsupported(String),
    #[error(transparent)]
    Ssp(#[from] SspError),
    /// An FMU to copy into the archive is not a regular file, or larger than an archive.
    #[error(transparent)]
    Read(#[from] bounded_io::FileError),
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

/// A start value as an SSP 1.0 parameter, whose types are Real, Integer, Boolean and String:
/// a Float32 is written as the Real it widens to, an integer of any width as an Integer when
/// it fits one; a Binary or an array has no parameter type there.
fn parameter(name: &str, value: &Value) -> Result<Parameter, String> {
    let name = name.to_owned();
    let integer = |v: i64| {
        i32::try_from(v)
            .map(|v| Parameter::integer(name.clone(), v))
            .map_err(|_| format!("{name} = {v} does not fit an ssv:Integer"))
    };
    match value {
        Value::Float32(v) => Ok(Parameter::real(name, f64::from(*v))),
        Value::Float64(v) => Ok(Parameter::real(name, *v)),
        Value::Int8(v) => integer(i64::from(*v)),
        Value::UInt8(v) => integer(i64::from(*v)),
        Value::Int16(v) => integer(i64::from(*v)),
        Value::UInt16(v) => integer(i64::from(*v)),
        Value::Int32(v) => integer(i64::from(*v)),
        Value::UInt32(v) => integer(i64::from(*v)),
        Value::Int64(v) => integer(*v),
        Value::UInt64(v) => i64::try_from(*v)
            .map_err(|_| format!("{name} = {v} does not fit an ssv:Integer"))
            .and_then(integer),
        Value::Boolean(v) => Ok(Parameter::boolean(name, *v)),
        Value::String(v) => Ok(Parameter::string(name, v.clone())),
        Value::Binary(_) | Value::Array(_) => Err(format!(
            "{name} is a {} value{}, which SSP 1.0 parameters cannot hold",
            value.value_type().fmi3_name(),
            if value.elements().is_some() {
                " array"
            } else {
                ""
            }
        )),
    }
}

/// The SSD of a system: `descriptions` holds the model description of each of
/// [`System::fmus`] (of either FMI version).
pub fn to_ssd<'a, D: Copy + Into<Described<'a>>>(
    system: &System,
    descriptions: &[D],
    options: &ExportOptions,
) -> Result<Exported, ExportError> {
    let descriptions: Vec<Described<'a>> = descriptions.iter().map(|&d| d.into()).collect();
    let mut warnings = Vec::new();
    if !system.stimuli.is_empty() {
        let labels: Vec<String> = system.stimuli.iter().map(|s| s.label.clone()).collect();
        if !options.drop_stimuli {
            return Err(ExportError::Stimuli(labels));
        }
        warnings.push(format!(
            "dropped {} (SSP 1.0 holds no stimuli; the inputs keep their start values)",
            labels.join(", ")
        ));
    }
    if system.algorithm == Algorithm::GaussSeidel {
        let order: Vec<&str> = system
            .order
            .iter()
            .map(|&i| system.instances[i].name.as_str())
            .collect();
        warnings.push(format!(
            "the system runs Gauss-Seidel in the order {order:?}; SSP 1.0 holds no algorithm or \
             order, and libcosim, ecos and `harness run` run the archive with Jacobi (the \
             components are written in execution order: `harness run --algorithm gauss-seidel` \
             runs it as before)"
        ));
    }
    if options.explicit_records {
        warnings.push(
            "the record list is not carried (SSP 1.0 holds none): `harness run` of the archive \
             records every output"
                .into(),
        );
    }
    if let Some(tol) = system.experiment.tolerance {
        warnings.push(format!(
            "the tolerance {tol} is not carried (SSP 1.0 has none)"
        ));
    }
    for inst in system
        .instances
        .iter()
        .filter(|i| !i.no_feedthrough.is_empty())
    {
        warnings.push(format!(
            "{}: no_feedthrough {:?} is not carried (SSP 1.0 has no such declaration)",
            inst.name, inst.no_feedthrough
        ));
    }

    // One entry per FMU file, `resources/<file name>`, numbered when two share a name.
    let mut resources: Vec<(String, PathBuf)> = Vec::new();
    for (i, path) in system.fmus.iter().enumerate() {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| format!("fmu{i}.fmu"));
        let mut entry = format!("resources/{name}");
        if resources.iter().any(|(e, _)| *e == entry) {
            entry = format!("resources/{i}_{name}");
        }
        resources.push((entry, path.clone()));
    }
    if descriptions.len() != system.fmus.len() {
        return Err(ExportError::Unsupported(format!(
            "{} model descriptions for {} FMUs",
            descriptions.len(),
            system.fmus.len()
        )));
    }

    let mut components = Vec::new();
    for &i in &system.order {
        let inst = &system.instances[i];
        let md = descriptions[inst.fmu];
        // The parameters' values first, then the start values of inputs, each in the system's
        // order: a parameter set is first of all the component's parameters.
        let mut starts: Vec<_> = system
            .start_values
            .iter()
            .filter(|s| s.port.instance == i)
            .collect();
        starts.sort_by_key(|s| {
            md.variable(s.port.variable())
                .is_none_or(|v| v.causality() != Some(Causality::Parameter))
        });
        let parameters: Vec<Parameter> = starts
            .into_iter()
            .map(|s| parameter(s.port.variable(), &s.value).map_err(ExportError::Unsupported))
            .collect::<Result<_, _>>()?;
        for p in &parameters {
            if md.variable(&p.name).is_some_and(|v| v.is_enumeration()) {
                warnings.push(format!(
                    "{}.{} is an Enumeration, written as an ssv:Integer (libcosim ignores \
                     Enumeration variables)",
                    inst.name, p.name
                ));
            }
        }
        components.push(Component {
            name: inst.name.clone(),
            source: resources[inst.fmu].0.clone(),
            component_type: FMU_TYPE.to_owned(),
            implementation: Some(Implementation::CoSimulation),
            connectors: connectors(md, system, i, options.connector_units)?,
            parameter_bindings: if parameters.is_empty() {
                Vec::new()
            } else {
                vec![ParameterBinding {
                    source: None,
                    parameter_set: ParameterSet::new(options.name.clone(), parameters),
                }]
            },
        });
    }
    let connections = system
        .connections
        .iter()
        .map(|c| Connection {
            start_element: system.instances[c.from.instance].name.clone(),
            start_connector: c.from.variable().to_owned(),
            end_element: system.instances[c.to.instance].name.clone(),
            end_connector: c.to.variable().to_owned(),
            transformation: c.transform.map(|t| LinearTransformation {
                factor: t.factor,
                offset: t.offset,
            }),
            suppress_unit_conversion: false,
        })
        .collect();
    let e = &system.experiment;
    let ssd = SystemStructureDescription {
        name: options
            .ssd_name
            .clone()
            .unwrap_or_else(|| options.name.clone()),
        version: SSP_VERSION.to_owned(),
        system: ssp::System {
            name: options.name.clone(),
            description: options.description.clone(),
            components,
            connections,
        },
        default_experiment: Some(DefaultExperiment {
            start_time: Some(e.start),
            stop_time: Some(e.stop),
            base_step_size: Some(e.step),
        }),
    };
    Ok(Exported {
        ssd,
        resources,
        warnings,
    })
}

/// The connectors of instance `i`: every input, output, parameter and calculated parameter
/// of its FMU, Enumerations, Binaries and arrays left out unless the system connects them or
/// sets them (then refused by name: SSP importers refuse or ignore Enumeration connectors, and
/// SSP 1.0 has no Binary or array connector).
fn connectors(
    md: Described<'_>,
    system: &System,
    i: usize,
    units: bool,
) -> Result<Vec<Connector>, ExportError> {
    let inst = &system.instances[i];
    let connected = |vr: u32| {
        system.connections.iter().any(|c| {
            (c.from.instance == i && c.from.vr == vr) || (c.to.instance == i && c.to.vr == vr)
        })
    };
    let set = |vr: u32| {
        system
            .start_values
            .iter()
            .any(|s| s.port.instance == i && s.port.vr == vr)
    };
    let mut out = Vec::new();
    match md {
        Described::Fmi2(md) => {
            for v in &md.model_variables {
                let Some(kind) = connector_kind(v.causality) else {
                    continue;
                };
                let connector_type = match &v.ty {
                    VariableType::Real {
                        unit,
                        declared_type,
                        ..
                    } => ConnectorType::Real {
                        unit: units
                            .then(|| {
                                unit.clone().or_else(|| {
                                    declared_type
                                        .as_deref()
                                        .and_then(|t| md.simple_type(t))
                                        .and_then(|t| match &t.kind {
                                            SimpleTypeKind::Real { unit, .. } => unit.clone(),
                                            _ => None,
                                        })
                                })
                            })
                            .flatten(),
                    },
                    VariableType::Integer { .. } => ConnectorType::Integer,
                    VariableType::Boolean { .. } => ConnectorType::Boolean,
                    VariableType::String { .. } => ConnectorType::String,
                    VariableType::Enumeration { .. } => {
                        if connected(v.value_reference) {
                            return Err(enumeration_connected(&inst.name, &v.name));
                        }
                        continue;
                    }
                };
                out.push(Connector {
                    name: v.name.clone(),
                    kind,
                    connector_type: Some(connector_type),
                });
            }
        }
        Described::Fmi3(d) => {
            for v in &d.model_variables {
                let causality = match v.causality {
                    Causality3::Input => Causality::Input,
                    Causality3::Output => Causality::Output,
                    Causality3::Parameter => Causality::Parameter,
                    Causality3::CalculatedParameter => Causality::CalculatedParameter,
                    _ => continue,
                };
                let Some(kind) = connector_kind(causality) else {
                    continue;
                };
                let used = connected(v.value_reference) || set(v.value_reference);
                if v.is_array() {
                    if used {
                        return Err(ExportError::Unsupported(format!(
                            "{}.{} is an array ({}); SSP 1.0 has no array connectors or \
                             parameters, so a system that connects or sets an array variable \
                             cannot be exported",
                            inst.name,
                            v.name,
                            crate::scenario::values3::type_text(d, v)
                        )));
                    }
                    continue;
                }
                let connector_type = match v.ty {
                    Type::Float32 | Type::Float64 => ConnectorType::Real {
                        unit: if units { v.unit.clone() } else { None },
                    },
                    Type::Int8
                    | Type::UInt8
                    | Type::Int16
                    | Type::UInt16
                    | Type::Int32
                    | Type::UInt32
                    | Type::Int64
                    | Type::UInt64 => ConnectorType::Integer,
                    Type::Boolean => ConnectorType::Boolean,
                    Type::String => ConnectorType::String,
                    Type::Enumeration => {
                        if connected(v.value_reference) {
                            return Err(enumeration_connected(&inst.name, &v.name));
                        }
                        continue;
                    }
                    Type::Binary => continue,
                };
                out.push(Connector {
                    name: v.name.clone(),
                    kind,
                    connector_type: Some(connector_type),
                });
            }
        }
    }
    Ok(out)
}

/// The kind of the connector of a variable of this causality (`None`: not a connector).
fn connector_kind(causality: Causality) -> Option<ConnectorKind> {
    Some(match causality {
        Causality::Input => ConnectorKind::Input,
        Causality::Output => ConnectorKind::Output,
        Causality::Parameter => ConnectorKind::Parameter,
        Causality::CalculatedParameter => ConnectorKind::CalculatedParameter,
        _ => return None,
    })
}

fn enumeration_connected(instance: &str, variable: &str) -> ExportError {
    ExportError::Unsupported(format!(
        "{instance}.{variable} is an Enumeration in a connection; SSP importers refuse or \
         ignore Enumeration connectors (declare it as an Integer in the FMU)"
    ))
}

/// Writes SSDs made by [`to_ssd`] into the archive `out`, each under its entry name (the
/// first is the archive's default, `SystemStructure.ssd`, whatever it is called here), with the
/// FMUs they use once each: every SSD must name the same resources for the same files. The
/// archive is written beside `out` and renamed into place only once every SSD has read back as
/// it was written, with one parameter-set name per component.
pub fn write_archive(out: &Path, ssds: &[(String, Exported)]) -> Result<(), ExportError> {
    let unsupported = |message: String| Err(ExportError::Unsupported(message));
    let Some((_, first)) = ssds.first() else {
        return unsupported("an archive needs at least one SSD".into());
    };
    if let Some((entry, _)) = ssds.iter().find(|(_, e)| e.resources != first.resources) {
        return unsupported(format!(
            "{entry} uses other FMUs than the archive's first SSD; one archive holds one set \
             of resources"
        ));
    }
    let mut bytes = Vec::new();
    for (_, path) in &first.resources {
        bytes.push(bounded_io::read(path, bounded_io::Bound::ARCHIVE)?);
    }
    let files: Vec<(&str, &[u8])> = first
        .resources
        .iter()
        .zip(&bytes)
        .map(|((entry, _), b)| (entry.as_str(), b.as_slice()))
        .collect();
    let entries: Vec<(&str, &SystemStructureDescription)> =
        ssds.iter().map(|(e, x)| (e.as_str(), &x.ssd)).collect();
    let name = out.file_name().map_or_else(
        || "archive.ssp".into(),
        |n| n.to_string_lossy().into_owned(),
    );
    let tmp = out.with_file_name(format!(".{name}.part"));
    let checked = ssp::write_archive(&tmp, &entries, &files)
        .map_err(|e| ExportError::from(named_as(e, &tmp, out)))
        .and_then(|()| {
            read_back(&tmp, ssds).map_err(|e| match e {
                ExportError::Ssp(e) => ExportError::Ssp(named_as(e, &tmp, out)),
                other => other,
            })
        });
    match checked.and_then(|()| {
        std::fs::rename(&tmp, out).map_err(|source| ExportError::Io {
            path: out.display().to_string(),
            source,
        })
    }) {
        Ok(()) => Ok(()),
        Err(e) => {
            // The partial archive is ours; the earlier file at `out` is left as it was.
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// An error about the temporary archive `tmp`, told of the archive `out` it becomes.
fn named_as(e: SspError, tmp: &Path, out: &Path) -> SspError {
    let (tmp, out) = (tmp.display().to_string(), out.display().to_string());
    let rename = |path: String| if path == tmp { out.clone() } else { path };
    match e {
        SspError::Io { path, source } => SspError::Io {
            path: rename(path),
            source,
        },
        SspError::Zip { path, source } => SspError::Zip {
            path: rename(path),
            source,
        },
        SspError::Archive { path, message } => SspError::Archive {
            path: rename(path),
            message,
        },
        SspError::NotFound { path, message } => SspError::NotFound {
            path: rename(path),
            message,
        },
        other => other,
    }
}

/// Every SSD of `ssds` in the archive at `path` reads back as written, one set name a component.
fn read_back(path: &Path, ssds: &[(String, Exported)]) -> Result<(), ExportError> {
    for (entry, written) in ssds {
        let loaded = ssp::open_in_archive(path, entry)?;
        if loaded.ssd != written.ssd {
            return Err(ExportError::Unsupported(format!(
                "{entry} of the exported archive reads back differently from what was written"
            )));
        }
        if let Some(mixed) = loaded.ssd.mixed_set_names().first() {
            return Err(ExportError::Unsupported(format!(
                "{entry} of the exported archive: component {} has parameter sets of different \
                 names",
                mixed.component
            )));
        }
    }
    Ok(())
}

/// Exports a system to the archive `out` as its one SSD ([`to_ssd`], then [`write_archive`]).
pub fn export<'a, D: Copy + Into<Described<'a>>>(
    system: &System,
    descriptions: &[D],
    options: &ExportOptions,
    out: &Path,
) -> Result<Exported, ExportError> {
    let exported = to_ssd(system, descriptions, options)?;
    let ssds = [(DEFAULT_SSD.to_owned(), exported)];
    write_archive(out, &ssds)?;
    let [(_, exported)] = ssds;
    Ok(exported)
}

#[cfg(test)]
mod tests;
