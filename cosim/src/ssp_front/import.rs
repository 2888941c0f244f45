//! An SSD, read by the `ssp` crate, resolved against the model descriptions of its FMUs into a
//! [`System`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use model_description::{Causality, VariableType};
use ssp::{
    ConnectorKind, ConnectorType, Loaded, Location, Origin, ParameterValue, Resource, Resources,
    SspError, SystemStructureDescription,
};

use crate::runtime::FmuCache;
use crate::scenario::resolve::feedthrough;
use crate::scenario::values::{within_range, Given};
use crate::scenario::variable::{connect, Described, Refusal, Var};
use crate::scenario::{suggest, Overrides, Set};
use crate::system::{
    Algorithm, Connection, Experiment, Instance, Port, StartValue, System, Transform, Value,
};
use fmi_import::{Fmu, LoadError};

/// How to read an SSP: the command-line overrides and the parameter set.
#[derive(Debug, Clone, Default)]
pub struct SspOptions {
    /// `--set` (wins over every parameter binding), `--stop-time`, `--step` (win over the
    /// SSD's stopTime and the OSP annotation's baseStepSize), `--algorithm` (default Jacobi).
    pub overrides: Overrides,
    /// `--parameter-set NAME`: apply only the sets of that name.
    pub parameter_set: Option<String>,
}

/// A resolved SSP: the system, the warnings, what the reader left aside, and the FMUs
/// unpacked from an archive (removed when this is dropped, so it must outlive the runs).
#[derive(Debug)]
pub struct SspInput {
    pub system: System,
    pub warnings: Vec<String>,
    /// What the reader ignored, one line each (`file line N: <element>: ignored: ...`).
    pub ignored: Vec<String>,
    /// The SSD as read.
    pub loaded: Loaded,
    resources: Option<tempfile::TempDir>,
}

impl SspInput {
    /// The directory the FMUs of an archive were unpacked into, if any.
    pub fn resource_dir(&self) -> Option<&Path> {
        self.resources.as_ref().map(|d| d.path())
    }
}

/// Why an SSP was refused.
#[derive(Debug, thiserror::Error)]
pub enum SspInputError {
    /// The reader refused the files (with file, line and element where it applies).
    #[error(transparent)]
    Ssp(#[from] SspError),
    /// The system does not fit its FMUs: a connector or a parameter that names no variable,
    /// a type mismatch, a missing FMU. Located at the element.
    #[error("{at}: {message}")]
    Located { at: Box<Location>, message: String },
    /// The run cannot be set up as asked: no step, no stop time, a bad `--set`, an invalid
    /// system.
    #[error("{file}: {message}")]
    Usage { file: String, message: String },
    /// An FMU was found but cannot be loaded.
    #[error(transparent)]
    Load(#[from] LoadError),
    /// An FMU of an archive cannot be unpacked.
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}

/// Reads an SSP ([`ssp::open`]) and resolves it ([`resolve`]).
pub fn load(
    path: &Path,
    options: &SspOptions,
    cache: &FmuCache,
) -> Result<SspInput, SspInputError> {
    resolve(ssp::open(path)?, options, cache)
}

/// The FMU of each component: a path on disk (unpacked from an archive into `resources`),
/// deduplicated so that components of one source share one FMU, and how messages name it.
struct Sources {
    paths: Vec<PathBuf>,
    keys: Vec<String>,
    /// The path, or for an FMU of an archive `archive.ssp!/entry (component name)`: the
    /// temporary file it was unpacked to means nothing to the user.
    labels: Vec<String>,
}

/// Resolves an SSD against its FMUs (loaded through `cache`).
pub fn resolve(
    loaded: Loaded,
    options: &SspOptions,
    cache: &FmuCache,
) -> Result<SspInput, SspInputError> {
    let file = loaded.origin.label();
    let ssd = &loaded.ssd;
    let at = |l: Option<&Location>| {
        Box::new(l.cloned().unwrap_or_else(|| Location {
            file: file.clone(),
            line: 1,
            element: "ssd:SystemStructureDescription".into(),
        }))
    };
    let located =
        |l: Option<&Location>, message: String| SspInputError::Located { at: at(l), message };
    let usage = |message: String| SspInputError::Usage {
        file: file.clone(),
        message,
    };
    let locations = &loaded.locations;
    let components = &ssd.system.components;
    let mut warnings = Vec::new();

    let set = options.parameter_set.as_deref();
    if let Some(name) = set {
        let names = ssd.set_names();
        if !names.contains(&name) {
            return Err(SspError::UnknownParameterSet {
                name: name.to_owned(),
                available: names.into_iter().map(str::to_owned).collect(),
            }
            .into());
        }
    } else {
        for mixed in ssd.mixed_set_names() {
            warnings.push(format!(
                "{file}: component {} has parameter sets of different names {:?}, and all of \
                 them apply in document order (later values win); pass --parameter-set NAME to \
                 apply one (libcosim applies the first by default, ecos none unless one is named)",
                mixed.component, mixed.names
            ));
        }
    }

    // The FMUs.
    let resources = match &loaded.origin {
        Origin::Archive { .. } => {
            Some(tempfile::tempdir().map_err(|source| SspInputError::Io {
                path: std::env::temp_dir().display().to_string(),
                source,
            })?)
        }
        Origin::File(_) => None,
    };
    let mut sources = Sources {
        paths: Vec::new(),
        keys: Vec::new(),
        labels: Vec::new(),
    };
    let mut instance_fmu = Vec::new();
    let mut fmus: Vec<Arc<Fmu>> = Vec::new();
    let mut files = loaded.resources()?;
    for (ci, c) in components.iter().enumerate() {
        let here = locations.component(ci);
        let missing = |message: String| {
            located(
                here,
                format!("component {}: source {:?}: {message}", c.name, c.source),
            )
        };
        let key = fmu_key(&files, &c.source).map_err(|e| match e {
            FmuFile::Missing(message) => missing(message),
            FmuFile::Other(e) => e,
        })?;
        let index = match sources.keys.iter().position(|k| *k == key.key) {
            Some(i) => i,
            None => {
                let (path, label) = fmu_file(
                    &mut files,
                    key.clone(),
                    &c.name,
                    resources.as_ref(),
                    sources.paths.len(),
                )
                .map_err(|e| match e {
                    FmuFile::Missing(message) => missing(message),
                    FmuFile::Other(e) => e,
                })?;
                let fmu = cache.get_as(&path, Some(&label))?;
                for w in fmu.warnings() {
                    warnings.push(w.clone());
                }
                fmus.push(fmu);
                sources.keys.push(key.key);
                sources.paths.push(path);
                sources.labels.push(label);
                sources.paths.len() - 1
            }
        };
        instance_fmu.push(index);
    }
    drop(files);
    let descriptions: Vec<Described<'_>> = instance_fmu
        .iter()
        .map(|&i| Described::of(&fmus[i]))
        .collect();

    // Connectors against the variables.
    for (ci, c) in components.iter().enumerate() {
        let md = descriptions[ci];
        for (k, connector) in c.connectors.iter().enumerate() {
            let here = locations.connector(ci, k);
            let Some(v) = md.variable(&connector.name) else {
                return Err(located(
                    here,
                    format!(
                        "component {}: the FMU {} has no variable {:?}{}",
                        c.name,
                        sources.labels[instance_fmu[ci]],
                        connector.name,
                        suggest(&connector.name, md.names())
                    ),
                ));
            };
            if let Some(ty) = &connector.connector_type {
                if !same_type(ty, &v) {
                    return Err(located(
                        here,
                        format!(
                            "component {}: connector {} is {}, but the FMU's variable is {}",
                            c.name,
                            connector.name,
                            connector_type_text(ty),
                            v.type_text()
                        ),
                    ));
                }
            }
            if !kind_matches(connector.kind, v.causality()) {
                let l = at(here);
                warnings.push(format!(
                    "{l}: component {}: connector {} is of kind {}, but the FMU's variable is {}",
                    c.name,
                    connector.name,
                    connector.kind.as_str(),
                    v.causality_text()
                ));
            }
        }
    }

    let port = |ci: usize, v: &Var<'_>| -> Port { v.port(ci, &components[ci].name) };
    let index_of = |name: &str| components.iter().position(|c| c.name == name);

    // Connections. The reader has checked that both ends are declared connectors.
    let mut connections = Vec::new();
    for (i, c) in ssd.system.connections.iter().enumerate() {
        let here = locations.connection(i);
        let what = format!(
            "connection {}.{} -> {}.{}",
            c.start_element, c.start_connector, c.end_element, c.end_connector
        );
        let ends = [
            (&c.start_element, &c.start_connector),
            (&c.end_element, &c.end_connector),
        ];
        let mut vars = Vec::new();
        for (element, connector) in ends {
            let ci = index_of(element)
                .ok_or_else(|| located(here, format!("{what}: no component {element:?}")))?;
            let v = descriptions[ci]
                .variable(connector)
                .ok_or_else(|| located(here, format!("{what}: no variable {connector:?}")))?;
            vars.push((ci, v));
        }
        let ((from_i, from_var), (to_i, to_var)) = (vars[0], vars[1]);
        if !from_var.is_output() {
            return Err(located(
                here,
                format!(
                    "{what}: {}.{} is {} of the FMU; a connection starts at an output",
                    c.start_element,
                    c.start_connector,
                    from_var.causality_text()
                ),
            ));
        }
        if !to_var.is_input() {
            return Err(located(
                here,
                format!(
                    "{what}: {}.{} is {} of the FMU; a connection ends at an input",
                    c.end_element,
                    c.end_connector,
                    to_var.causality_text()
                ),
            ));
        }
        match connect(&from_var, &to_var) {
            Ok(None) => {}
            Ok(Some(note)) => warnings.push(format!(
                "{}: {what}: a {} output drives a {} input: {note}",
                at(here),
                from_var.type_text(),
                to_var.type_text()
            )),
            Err(refusal) => {
                return Err(located(
                    here,
                    format!(
                        "{what}: a {} output cannot drive a {} input{}",
                        from_var.type_text(),
                        to_var.type_text(),
                        match refusal {
                            Refusal::Binary(_) => ": Binary variables cannot be connected",
                            Refusal::Types => "",
                        }
                    ),
                ))
            }
        }
        // Units after causality and type: a connection that could not be made in any unit
        // is wrong first.
        if let Some(refusal) = ssd.system.unit_conversion(c) {
            return Err(SspError::Refused {
                at: at(here),
                what: refusal,
            }
            .into());
        }
        let transform = match c.transformation {
            None => None,
            Some(t) => {
                if let Some(v) = [&from_var, &to_var]
                    .into_iter()
                    .find(|v| !v.is_float_scalar())
                {
                    return Err(located(
                        here,
                        format!(
                            "{what}: ssc:LinearTransformation applies to Real connections, not {}",
                            v.type_text()
                        ),
                    ));
                }
                if !(t.factor.is_finite() && t.offset.is_finite()) {
                    return Err(located(
                        here,
                        format!(
                            "{what}: factor = {} and offset = {} must be finite",
                            t.factor, t.offset
                        ),
                    ));
                }
                Some(Transform {
                    factor: t.factor,
                    offset: t.offset,
                })
            }
        };
        connections.push(Connection {
            from: port(from_i, &from_var),
            to: port(to_i, &to_var),
            transform,
        });
    }

    // Parameters: the bindings in document order (only the chosen set's), later values
    // winning; then --set.
    let mut start_values: Vec<StartValue> = Vec::new();
    let mut put = |value: StartValue| match start_values.iter_mut().find(|f| f.port == value.port) {
        Some(slot) => *slot = value,
        None => start_values.push(value),
    };
    for (ci, c) in components.iter().enumerate() {
        let md = descriptions[ci];
        for (bi, binding) in c.parameter_bindings.iter().enumerate() {
            if set.is_some_and(|name| binding.parameter_set.name != name) {
                continue;
            }
            for (pi, p) in binding.parameter_set.parameters.iter().enumerate() {
                let here = locations.parameter(ci, bi, pi);
                let what = format!(
                    "component {}: parameter {:?} of set {:?}",
                    c.name, p.name, binding.parameter_set.name
                );
                let Some(v) = md.variable(&p.name) else {
                    return Err(located(
                        here,
                        format!(
                            "{what}: the FMU {} has no variable of that name{}",
                            sources.labels[instance_fmu[ci]],
                            suggest(&p.name, md.names())
                        ),
                    ));
                };
                let value = parameter_value(&p.value, &v).map_err(|m| {
                    located(
                        here,
                        format!("{what}: {m} (the variable is {})", v.type_text()),
                    )
                })?;
                let phase = v
                    .settable()
                    .map_err(|m| located(here, format!("{what}: {m}")))?;
                put(StartValue {
                    port: port(ci, &v),
                    value,
                    phase,
                });
            }
        }
    }
    for set in &options.overrides.sets {
        let label = set.label();
        let bad = |m: String| usage(format!("{label}: {m}"));
        let (inst, var, given) = match set {
            Set::Text(text) => {
                let (name, value) = text
                    .split_once('=')
                    .ok_or_else(|| bad("expected instance.variable=value".into()))?;
                let (inst, var) = name
                    .trim()
                    .split_once('.')
                    .ok_or_else(|| bad(format!("{name:?} is not of the form instance.variable")))?;
                (inst, var, Given::Text(value.trim()))
            }
            Set::Typed {
                instance,
                variable,
                value,
            } => (instance.as_str(), variable.as_str(), Given::Value(value)),
        };
        let ci = index_of(inst).ok_or_else(|| {
            bad(format!(
                "unknown instance {inst:?}{}",
                suggest(inst, components.iter().map(|c| c.name.as_str()))
            ))
        })?;
        let md = descriptions[ci];
        let v = md.variable(var).ok_or_else(|| {
            bad(format!(
                "{inst} has no variable {var:?}{}",
                suggest(var, md.names())
            ))
        })?;
        let value = v.given_value(given).map_err(bad)?;
        let phase = v.settable().map_err(bad)?;
        put(StartValue {
            port: port(ci, &v),
            value,
            phase,
        });
    }

    let experiment = experiment(ssd, &options.overrides, &file, &mut warnings)?;

    let mut instances = Vec::new();
    for (ci, c) in components.iter().enumerate() {
        let what = format!("{} ({})", c.name, sources.labels[instance_fmu[ci]]);
        let feedthrough = feedthrough(descriptions[ci], &[], &what, &mut warnings)
            .map_err(|m| usage(format!("component {}: {m}", c.name)))?;
        instances.push(Instance {
            name: c.name.clone(),
            fmu: instance_fmu[ci],
            feedthrough,
            no_feedthrough: Vec::new(),
        });
    }
    let records = descriptions
        .iter()
        .enumerate()
        .flat_map(|(ci, md)| {
            md.outputs()
                .into_iter()
                .map(move |v| port(ci, &v))
                .collect::<Vec<_>>()
        })
        .collect();
    let system = System {
        fmus: sources.paths,
        instances,
        experiment,
        algorithm: options.overrides.algorithm.unwrap_or(Algorithm::Jacobi),
        order: (0..components.len()).collect(),
        start_values,
        connections,
        stimuli: Vec::new(),
        records,
    };
    system.validate().map_err(|e| usage(e.to_string()))?;
    let ignored = loaded.ignored.iter().map(|i| i.to_string()).collect();
    Ok(SspInput {
        system,
        warnings,
        ignored,
        loaded,
        resources,
    })
}

/// Start, stop and step: `--stop-time` over stopTime, `--step` over the OSP annotation's
/// baseStepSize; neither is optional.
fn experiment(
    ssd: &SystemStructureDescription,
    overrides: &Overrides,
    file: &str,
    warnings: &mut Vec<String>,
) -> Result<Experiment, SspInputError> {
    let usage = |message: String| SspInputError::Usage {
        file: file.to_owned(),
        message,
    };
    let de = ssd.default_experiment.unwrap_or_default();
    let start = de.start_time.unwrap_or(0.0);
    let stop = overrides.stop.or(de.stop_time).ok_or_else(|| {
        usage(
            "the SSD gives no stop time (ssd:DefaultExperiment stopTime): pass --stop-time".into(),
        )
    })?;
    let step = overrides.step.or(de.base_step_size).ok_or_else(|| {
        usage(
            "the SSD gives no communication step (SSP 1.0 has none; the Open Simulation \
             Platform annotation osp:FixedStepAlgorithm baseStepSize is absent): pass --step"
                .into(),
        )
    })?;
    for (what, v) in [("start", start), ("stop", stop), ("step", step)] {
        if !v.is_finite() {
            return Err(usage(format!("experiment {what} = {v} is not finite")));
        }
    }
    if step <= 0.0 {
        return Err(usage(format!("the step {step} must be > 0")));
    }
    let experiment = Experiment {
        start,
        stop,
        step,
        tolerance: None,
    };
    let steps = experiment.steps().ok_or_else(|| {
        usage(format!(
            "stop = {stop} must be at least one step ({step}) after start = {start}"
        ))
    })?;
    let end = start + steps as f64 * step;
    if !crate::signal::isclose(end, stop) {
        warnings.push(format!(
            "{file}: stop = {stop} is not on the grid start + k step; the run ends at t = {end}"
        ));
    }
    Ok(experiment)
}

enum FmuFile {
    /// The source names no file: located at the component by the caller.
    Missing(String),
    Other(SspInputError),
}

/// Where a component's FMU is: the deduplication key, and the resource.
#[derive(Clone)]
struct FmuKey {
    key: String,
    resource: Resource,
}

/// The FMU a `source` names, without reading it.
fn fmu_key(files: &Resources<'_>, source: &str) -> Result<FmuKey, FmuFile> {
    if source.contains("://") || source.starts_with("file:") {
        return Err(FmuFile::Missing(
            "only a path relative to the SSD (or to the archive's root) is supported".into(),
        ));
    }
    let resource = files.find(source).map_err(|e| match e {
        SspError::NotFound { message, .. } => FmuFile::Missing(message),
        other => FmuFile::Other(other.into()),
    })?;
    let key = match &resource {
        Resource::Entry { name, .. } => name.clone(),
        Resource::File(path) => {
            if !path.is_file() {
                return Err(FmuFile::Missing(format!(
                    "{} is not a file",
                    path.display()
                )));
            }
            std::fs::canonicalize(path)
                .unwrap_or_else(|_| path.clone())
                .display()
                .to_string()
        }
    };
    Ok(FmuKey { key, resource })
}

/// The FMU at `key` as (path on disk, label): a file beside the SSD as it is; an entry of an
/// archive streamed into `resources` as `<n>_<file name>`, named by the archive, the entry
/// and the component `component` in messages.
fn fmu_file(
    files: &mut Resources<'_>,
    key: FmuKey,
    component: &str,
    resources: Option<&tempfile::TempDir>,
    n: usize,
) -> Result<(PathBuf, String), FmuFile> {
    match (key.resource, resources) {
        (Resource::Entry { name, label }, Some(dir)) => {
            let file_name = Path::new(&name)
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_else(|| "component.fmu".into());
            let path = dir.path().join(format!("{n}_{file_name}"));
            let io = |source| {
                FmuFile::Other(SspInputError::Io {
                    path: path.display().to_string(),
                    source,
                })
            };
            let mut out = std::fs::File::create_new(&path).map_err(io)?;
            files
                .unpack(&name, &mut out)
                .map_err(|e| FmuFile::Other(e.into()))?;
            Ok((path, format!("{label} (component {component})")))
        }
        (Resource::Entry { label, .. }, None) => Err(FmuFile::Missing(format!(
            "{label}: an archive's FMUs need a directory to be unpacked into"
        ))),
        (Resource::File(path), _) => {
            let path = std::path::absolute(&path).unwrap_or(path);
            let label = path.display().to_string();
            Ok((path, label))
        }
    }
}

/// Whether a connector's type is the variable's: `ssc:Real` names a Real, Float32 or Float64
/// scalar, `ssc:Integer` an Integer or an integer of any width, or an Enumeration (all go
/// through integer get and set functions), `ssc:Boolean` and `ssc:String` theirs. SSP 1.0
/// has no array connector.
fn same_type(connector: &ConnectorType, v: &Var<'_>) -> bool {
    use crate::system::ValueType as T;
    if !v.dimensions().is_empty() {
        return false;
    }
    match (v, connector) {
        (Var::Fmi2 { sv, .. }, _) => matches!(
            (connector, &sv.ty),
            (ConnectorType::Real { .. }, VariableType::Real { .. })
                | (ConnectorType::Integer, VariableType::Integer { .. })
                | (ConnectorType::Integer, VariableType::Enumeration { .. })
                | (ConnectorType::Boolean, VariableType::Boolean { .. })
                | (ConnectorType::String, VariableType::String { .. })
        ),
        (Var::Fmi3 { .. }, ConnectorType::Real { .. }) => {
            matches!(v.value_type(), T::Float32 | T::Float64)
        }
        (Var::Fmi3 { .. }, ConnectorType::Integer) => matches!(
            v.value_type(),
            T::Int8 | T::UInt8 | T::Int16 | T::UInt16 | T::Int32 | T::UInt32 | T::Int64 | T::UInt64
        ),
        (Var::Fmi3 { .. }, ConnectorType::Boolean) => v.value_type() == T::Boolean,
        (Var::Fmi3 { .. }, ConnectorType::String) => v.value_type() == T::String,
    }
}

fn connector_type_text(ty: &ConnectorType) -> &'static str {
    match ty {
        ConnectorType::Real { .. } => "ssc:Real",
        ConnectorType::Integer => "ssc:Integer",
        ConnectorType::Boolean => "ssc:Boolean",
        ConnectorType::String => "ssc:String",
    }
}

fn kind_matches(kind: ConnectorKind, causality: Option<Causality>) -> bool {
    matches!(
        (kind, causality),
        (ConnectorKind::Input, Some(Causality::Input))
            | (ConnectorKind::Output, Some(Causality::Output))
            | (ConnectorKind::Parameter, Some(Causality::Parameter))
            | (
                ConnectorKind::CalculatedParameter,
                Some(Causality::CalculatedParameter)
            )
    )
}

/// The value of a parameter for its variable: the same base type (an `ssv:Integer` also sets
/// an Enumeration; an `ssv:Real` a Real, Float32 or Float64, an `ssv:Integer` an integer of
/// any width), finite when Real, and within the variable's type (300 does not set an Int8)
/// and, for FMI 2.0, its range.
fn parameter_value(value: &ParameterValue, v: &Var<'_>) -> Result<Value, String> {
    use VariableType as T;
    match *v {
        Var::Fmi2 { md, sv } => {
            let value = match (value, &sv.ty) {
                (ParameterValue::Real { value, .. }, T::Real { .. }) => {
                    if value.is_finite() {
                        Value::Float64(*value)
                    } else {
                        return Err(format!("the value {value} is not finite"));
                    }
                }
                (ParameterValue::Integer(v), T::Integer { .. } | T::Enumeration { .. }) => {
                    Value::Int32(*v)
                }
                (ParameterValue::Boolean(v), T::Boolean { .. }) => Value::Boolean(*v),
                (ParameterValue::String(v), T::String { .. }) => Value::String(v.clone()),
                (v, _) => return Err(format!("an ssv:{} value", v.type_name())),
            };
            within_range(md, sv, value)
        }
        Var::Fmi3 { .. } => {
            use crate::system::ValueType as VT;
            let ty = v.value_type();
            let given = match (value, ty) {
                (ParameterValue::Real { value, .. }, VT::Float32 | VT::Float64) => {
                    Value::Float64(*value)
                }
                (
                    ParameterValue::Integer(i),
                    VT::Int8
                    | VT::UInt8
                    | VT::Int16
                    | VT::UInt16
                    | VT::Int32
                    | VT::UInt32
                    | VT::Int64
                    | VT::UInt64,
                ) => Value::Int32(*i),
                (ParameterValue::Boolean(b), VT::Boolean) => Value::Boolean(*b),
                (ParameterValue::String(s), VT::String) => Value::String(s.clone()),
                (other, _) => return Err(format!("an ssv:{} value", other.type_name())),
            };
            if !v.dimensions().is_empty() {
                return Err("an array variable, which SSP 1.0 parameters cannot set".into());
            }
            v.given_value(Given::Value(&given))
        }
    }
}
