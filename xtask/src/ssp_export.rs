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
//! Each configuration is the closed loop of the crate `closed_loop` (its
//! `Loop::ssp_system_file`, the loop as SSP holds it) resolved against the FMUs' model
//! descriptions by the engine's TOML front-end, and the archive is written by the engine's SSP
//! export (`cosim::ssp_front`), the one `harness export-ssp` uses: connectors, their types and
//! units, and the parameter sets come from there. The modes' ranges and defaults are read from
//! the model descriptions, so the export follows the FMUs, and the controller's `Ts` must start
//! at the loop's step; every SSD is read back with the `ssp` crate's reader before the archive
//! is kept.

use std::path::{Path, PathBuf};

use anyhow::{bail, ensure, Context, Result};
use cosim::scenario::{Overrides, Scenario, SystemFile};
use cosim::ssp_front::{self, ExportOptions};
use cosim::system::Algorithm;
use fsic::QMode;
use joint::PlantModel;
use model_description::{Causality, ModelDescription, VariableType};
use ssp::DEFAULT_SSD;

/// The archive's file name in the FMU directory.
pub const ARCHIVE: &str = "fsic_joint.ssp";
/// The name of every SSD of the archive (each system is named after its configuration).
const SSD_NAME: &str = "fsic_joint";
/// Model identifiers of the two FMUs.
const CONTROLLER_ID: &str = "fsic_controller";
const PLANT_ID: &str = "joint_plant";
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

impl Configuration {
    /// The closed loop of this configuration (`closed_loop::Loop`, as SSP holds it: no
    /// stimuli, no record list, `Ts` at the FMU's start value): the two FMUs with the
    /// configuration's modes and the start of every set, from 0 to [`STOP_TIME`], Jacobi
    /// with the controller written first.
    fn system_file(&self, controller: &Path, plant: &Path) -> SystemFile {
        closed_loop::Loop {
            q_mode: self.q_mode,
            model: self.model,
            // What SSP importers run.
            algorithm: Algorithm::Jacobi,
            stop: STOP_TIME,
            plant_params: vec![
                ("theta0".into(), THETA0.into()),
                ("tau_ext".into(), TAU_EXT.into()),
            ],
            ..closed_loop::Loop::new(controller, plant)
        }
        .ssp_system_file()
    }

    /// What the SSD says its system is.
    fn description(&self) -> String {
        format!(
            "FSIC controller (q_mode = {} {}) on the joint (model = {} {}), started at theta0 = \
             {THETA0} rad, under a constant tau_ext = {TAU_EXT} N.m; theta_ref (0) and tau_ext \
             unconnected",
            self.q_mode.code(),
            self.q_mode,
            self.model.code(),
            self.model
        )
    }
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
    // The loop's step is its controller's sample period: the FMU's Ts, which the parameter
    // sets leave at its start value, must be that step.
    let step = match &expect(controller, "Ts", Causality::Parameter, "Real")? {
        VariableType::Real {
            start: Some(ts), ..
        } => *ts,
        _ => bail!("{CONTROLLER_ID}: Ts has no start value"),
    };
    ensure!(
        step == closed_loop::STEP,
        "{CONTROLLER_ID}: Ts starts at {step} s, the closed loop steps at {} s",
        closed_loop::STEP
    );
    // The FMUs' ranges must be exactly the modes the maths crates name.
    let q_default = integer_mode(controller, "q_mode", QMode::ALL.map(QMode::code))?;
    let m_default = integer_mode(plant, "model", PlantModel::ALL.map(PlantModel::code))?;
    let configurations = QMode::ALL.into_iter().flat_map(|q_mode| {
        PlantModel::ALL.into_iter().map(move |model| Configuration {
            q_mode,
            model,
            name: format!("{q_mode}-{model}"),
        })
    });

    let descriptions = [controller, plant];
    let mut ssds = Vec::new();
    for c in configurations {
        let file = format!("{}.toml", c.name);
        let scenario = Scenario::new(c.system_file(controller_fmu, plant_fmu), &file, out_dir)?;
        let resolved = scenario.resolve(&descriptions, &Overrides::default())?;
        let options = ExportOptions {
            name: c.name.clone(),
            ssd_name: Some(SSD_NAME.to_owned()),
            description: Some(c.description()),
            connector_units: true,
            ..ExportOptions::default()
        };
        let exported = ssp_front::to_ssd(&resolved.system, &descriptions, &options)?;
        ensure!(
            resolved.warnings.is_empty() && exported.warnings.is_empty(),
            "{}: {:?}",
            c.name,
            resolved
                .warnings
                .iter()
                .chain(&exported.warnings)
                .collect::<Vec<_>>()
        );
        let entry = if c.q_mode.code() == q_default && c.model.code() == m_default {
            DEFAULT_SSD.to_owned()
        } else {
            format!("{}.ssd", c.name)
        };
        ssds.push((entry, exported));
    }
    // The default first.
    ssds.sort_by_key(|(entry, _)| entry != DEFAULT_SSD);
    let path = out_dir.join(ARCHIVE);
    ssp_front::write_archive(&path, &ssds)?;
    eprintln!(
        "xtask: exported {} ({} configurations, default {}, step {step} s)",
        path.display(),
        ssds.len(),
        ssds[0].1.ssd.system.name
    );
    Ok(path)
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
