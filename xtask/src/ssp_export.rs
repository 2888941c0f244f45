//! The SSP export of `cargo xtask package`: `target/fmu/fsic_joint.ssp`, the closed loop of the
//! two FMUs as an SSP 1.0 archive that libcosim and ecos run as it stands.
//!
//! The loop is `controller.tau -> plant.tau` and `plant.theta -> controller.theta`; the
//! controller's `theta_ref` and the plant's `tau_ext` stay unconnected (at their start values).
//! SSP carries no stimuli, so every parameter set excites the loop through the plant's start
//! angle `theta0 = 0.05` rad, and gives the unconnected `tau_ext` the start value -0.1 N m, a
//! constant push it keeps through the run: the disturbance that tells the controller modes
//! apart (on the rigid plant, which is the controller's nominal model, the observer of every
//! mode has nothing else to estimate).
//!
//! There is one SSD per configuration, a controller mode (`q_mode`) and a plant model
//! (`model`): `SystemStructure.ssd` holds the FMUs' defaults (FSIC on the rigid plant), each
//! other configuration is `<mode>-<model>.ssd` beside it. In every SSD each component has exactly
//! one parameter binding, a set named after the configuration (`fsic-rigid`), so that every
//! engine applies the same values whatever it does with several sets (libcosim applies the first
//! by default, ecos only a set it is asked for by name).
//!
//! Connectors, their types and units, the modes' ranges and defaults and the step (the
//! controller's `Ts`) are read from the FMUs' model descriptions, so the export follows the FMUs;
//! the archive is read back with the `ssp` crate's reader before it is kept.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{bail, ensure, Context, Result};
use fsic::QMode;
use joint::PlantModel;
use model_description::{Causality, ModelDescription, SimpleTypeKind, VariableType};
use ssp::{
    Component, Connection, Connector, ConnectorKind, ConnectorType, DefaultExperiment,
    Implementation, Parameter, ParameterBinding, ParameterSet, System, SystemStructureDescription,
    DEFAULT_SSD, FMU_TYPE, SSP_VERSION,
};

/// The archive's file name in the FMU directory.
pub const ARCHIVE: &str = "fsic_joint.ssp";
/// Model identifiers of the two FMUs.
const CONTROLLER_ID: &str = "fsic_controller";
const PLANT_ID: &str = "joint_plant";
/// Instance names in the system.
const CONTROLLER: &str = "controller";
const PLANT: &str = "plant";
/// The plant's start angle in every set, rad.
const THETA0: f64 = 0.05;
/// The constant external torque on the plant in every set, N m: the start value of the
/// unconnected input `tau_ext`, which it keeps through the run. Without a disturbance the
/// observer of every controller mode has nothing to estimate on the rigid plant (the nominal
/// model), and the four modes would run within 6e-5 rad of each other.
const TAU_EXT: f64 = -0.1;
/// The experiment's stop time, s.
const STOP_TIME: f64 = 10.0;

/// One configuration: a mode of each FMU and its name, `<mode>-<model>`.
struct Configuration {
    q_mode: QMode,
    model: PlantModel,
    name: String,
}

/// Writes `fsic_joint.ssp` into `out_dir` from the packaged FMUs (path, model description);
/// returns its path.
pub fn export(out_dir: &Path, fmus: &[(PathBuf, ModelDescription)]) -> Result<PathBuf> {
    let find = |id: &str| {
        fmus.iter()
            .find(|(_, md)| {
                md.co_simulation
                    .as_ref()
                    .is_some_and(|c| c.model_identifier == id)
            })
            .with_context(|| format!("no packaged FMU has the model identifier {id}"))
    };
    let (controller_fmu, controller) = find(CONTROLLER_ID)?;
    let (plant_fmu, plant) = find(PLANT_ID)?;

    // The variables the system uses, with the kinds and types it relies on.
    expect(controller, "theta_ref", Causality::Input, "Real")?;
    expect(controller, "theta", Causality::Input, "Real")?;
    expect(controller, "tau", Causality::Output, "Real")?;
    expect(plant, "tau", Causality::Input, "Real")?;
    expect(plant, "tau_ext", Causality::Input, "Real")?;
    expect(plant, "theta", Causality::Output, "Real")?;
    expect(plant, "theta0", Causality::Parameter, "Real")?;
    let step = match &expect(controller, "Ts", Causality::Parameter, "Real")? {
        VariableType::Real {
            start: Some(ts), ..
        } => *ts,
        _ => bail!("{CONTROLLER_ID}: Ts has no start value"),
    };
    // The FMUs' ranges must be exactly the modes the maths crates name.
    let q_default = integer_mode(controller, "q_mode", QMode::ALL.map(QMode::code))?;
    let m_default = integer_mode(plant, "model", PlantModel::ALL.map(PlantModel::code))?;
    let configurations: Vec<Configuration> = QMode::ALL
        .into_iter()
        .flat_map(|q_mode| {
            PlantModel::ALL.into_iter().map(move |model| Configuration {
                q_mode,
                model,
                name: format!("{q_mode}-{model}"),
            })
        })
        .collect();

    let controller_source = format!("resources/{CONTROLLER_ID}.fmu");
    let plant_source = format!("resources/{PLANT_ID}.fmu");
    let controller_connectors = connectors(controller)?;
    let plant_connectors = connectors(plant)?;
    let ssd_of = |c: &Configuration| SystemStructureDescription {
        name: "fsic_joint".to_owned(),
        version: SSP_VERSION.to_owned(),
        system: System {
            name: c.name.clone(),
            description: Some(format!(
                "FSIC controller (q_mode = {} {}) on the joint (model = {} {}), started at \
                 theta0 = {THETA0} rad, under a constant tau_ext = {TAU_EXT} N.m; theta_ref \
                 (0) and tau_ext unconnected",
                c.q_mode.code(),
                c.q_mode,
                c.model.code(),
                c.model
            )),
            components: vec![
                Component {
                    name: CONTROLLER.to_owned(),
                    source: controller_source.clone(),
                    component_type: FMU_TYPE.to_owned(),
                    implementation: Some(Implementation::CoSimulation),
                    connectors: controller_connectors.clone(),
                    parameter_bindings: vec![ParameterBinding {
                        source: None,
                        parameter_set: ParameterSet::new(
                            c.name.clone(),
                            vec![Parameter::integer("q_mode", c.q_mode.code())],
                        ),
                    }],
                },
                Component {
                    name: PLANT.to_owned(),
                    source: plant_source.clone(),
                    component_type: FMU_TYPE.to_owned(),
                    implementation: Some(Implementation::CoSimulation),
                    connectors: plant_connectors.clone(),
                    parameter_bindings: vec![ParameterBinding {
                        source: None,
                        parameter_set: ParameterSet::new(
                            c.name.clone(),
                            vec![
                                Parameter::integer("model", c.model.code()),
                                Parameter::real("theta0", THETA0),
                                Parameter::real("tau_ext", TAU_EXT),
                            ],
                        ),
                    }],
                },
            ],
            connections: vec![
                connection(CONTROLLER, "tau", PLANT, "tau"),
                connection(PLANT, "theta", CONTROLLER, "theta"),
            ],
        },
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(STOP_TIME),
            base_step_size: Some(step),
        }),
    };

    let mut ssds: Vec<(String, SystemStructureDescription)> = Vec::new();
    for c in &configurations {
        let entry = if c.q_mode.code() == q_default && c.model.code() == m_default {
            DEFAULT_SSD.to_owned()
        } else {
            format!("{}.ssd", c.name)
        };
        ssds.push((entry, ssd_of(c)));
    }
    // The default first.
    ssds.sort_by_key(|(entry, _)| entry != DEFAULT_SSD);
    let controller_bytes = fs::read(controller_fmu)
        .with_context(|| format!("cannot read {}", controller_fmu.display()))?;
    let plant_bytes =
        fs::read(plant_fmu).with_context(|| format!("cannot read {}", plant_fmu.display()))?;

    let path = out_dir.join(ARCHIVE);
    let tmp = out_dir.join(format!(".{ARCHIVE}.tmp"));
    let refs: Vec<(&str, &SystemStructureDescription)> =
        ssds.iter().map(|(e, s)| (e.as_str(), s)).collect();
    ssp::write_archive(
        &tmp,
        &refs,
        &[
            (controller_source.as_str(), &controller_bytes),
            (plant_source.as_str(), &plant_bytes),
        ],
    )?;
    // Read every SSD back: nothing refused, nothing lost.
    for (entry, written) in &ssds {
        let loaded = ssp::open_in_archive(&tmp, entry)
            .with_context(|| format!("reading back {entry} of the exported archive"))?;
        ensure!(
            loaded.ssd == *written,
            "{entry} of the exported archive reads back differently"
        );
        ensure!(
            loaded.ssd.mixed_set_names().is_empty(),
            "{entry}: a component with differently named sets"
        );
    }
    fs::rename(&tmp, &path).with_context(|| format!("cannot write {}", path.display()))?;
    eprintln!(
        "xtask: exported {} ({} configurations, default {}, step {step} s)",
        path.display(),
        ssds.len(),
        ssds[0].1.system.name
    );
    Ok(path)
}

fn connection(from: &str, output: &str, to: &str, input: &str) -> Connection {
    Connection {
        start_element: from.to_owned(),
        start_connector: output.to_owned(),
        end_element: to.to_owned(),
        end_connector: input.to_owned(),
        transformation: None,
    }
}

fn id(md: &ModelDescription) -> &str {
    md.co_simulation
        .as_ref()
        .map_or(md.model_name.as_str(), |c| c.model_identifier.as_str())
}

/// The type of variable `name`, which must have this causality and base type.
fn expect(
    md: &ModelDescription,
    name: &str,
    causality: Causality,
    base: &str,
) -> Result<VariableType> {
    let v = md
        .variable(name)
        .with_context(|| format!("{} has no variable {name}", id(md)))?;
    ensure!(
        v.causality == causality,
        "{}: {name} has causality {:?}, the SSP export expects {causality:?}",
        id(md),
        v.causality
    );
    let actual = format!("{:?}", v.ty.base_type());
    ensure!(
        actual == base,
        "{}: {name} is {actual}, the SSP export expects {base}",
        id(md)
    );
    Ok(v.ty.clone())
}

/// The start value of an Integer mode parameter, whose range must be `codes` (consecutive, from
/// the first to the last).
fn integer_mode<const N: usize>(md: &ModelDescription, name: &str, codes: [i32; N]) -> Result<i32> {
    let (first, last) = (codes[0], codes[N - 1]);
    match expect(md, name, Causality::Parameter, "Integer")? {
        VariableType::Integer {
            min: Some(min),
            max: Some(max),
            start: Some(start),
            ..
        } if min == first && max == last => Ok(start),
        other => bail!(
            "{}: {name} is {other:?}; the SSP export names the modes {first}..={last} and needs \
             them as min, max and start",
            id(md),
        ),
    }
}

/// A connector for every input, output and parameter, typed as the model description types it.
fn connectors(md: &ModelDescription) -> Result<Vec<Connector>> {
    let mut out = Vec::new();
    for v in &md.model_variables {
        let kind = match v.causality {
            Causality::Input => ConnectorKind::Input,
            Causality::Output => ConnectorKind::Output,
            Causality::Parameter => ConnectorKind::Parameter,
            Causality::CalculatedParameter => ConnectorKind::CalculatedParameter,
            _ => continue,
        };
        let connector_type = match &v.ty {
            VariableType::Real {
                unit,
                declared_type,
                ..
            } => ConnectorType::Real {
                unit: unit.clone().or_else(|| {
                    declared_type
                        .as_deref()
                        .and_then(|t| md.simple_type(t))
                        .and_then(|t| match &t.kind {
                            SimpleTypeKind::Real { unit, .. } => unit.clone(),
                            _ => None,
                        })
                }),
            },
            VariableType::Integer { .. } => ConnectorType::Integer,
            VariableType::Boolean { .. } => ConnectorType::Boolean,
            VariableType::String { .. } => ConnectorType::String,
            VariableType::Enumeration { .. } => bail!(
                "{}: {} is an Enumeration, which libcosim ignores and SSP importers refuse; \
                 declare it as an Integer with min/max",
                id(md),
                v.name
            ),
        };
        out.push(Connector {
            name: v.name.clone(),
            kind,
            connector_type: Some(connector_type),
        });
    }
    Ok(out)
}
