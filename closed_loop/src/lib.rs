//! The paper's closed loop, defined once: the controller FMU and the plant FMU connected
//! `controller.tau -> plant.tau` and `plant.theta -> controller.theta`, `controller.theta_ref`
//! and `plant.tau_ext` driven by stimuli, as the system file the engine reads
//! ([`cosim::scenario::SystemFile`]).
//!
//! Why a crate of its own: the loop is the project's, not the engine's (the engine runs any
//! FMUs), and several users need the same one: the committed scenario files
//! (`scenarios/*.toml`, written from here and held to it by a test), the Python package
//! (`fsic_cosim.examples`) and whoever builds a system around our two FMUs. A [`Loop`] has
//! public fields: an example is a starting point to change, not a closed recipe.

use std::path::{Path, PathBuf};

use cosim::scenario::{
    ConnectionEntry, ExperimentEntry, FmuEntry, RecordEntry, StimulusEntry, SystemFile,
};
use cosim::signal::Signal;
use cosim::system::Algorithm;
use param_table::vocabulary::{PlantModel, QMode};

/// The communication step and the controller's sample period `Ts`, s (the paper's 1 kHz).
pub const STEP: f64 = 1e-3;

/// The controller and the plant in a loop.
#[derive(Debug, Clone, PartialEq)]
pub struct Loop {
    /// The controller FMU (relative paths are relative to the system file).
    pub controller: PathBuf,
    /// The plant FMU.
    pub plant: PathBuf,
    /// The controller's Q filter (`controller.q_mode`).
    pub q_mode: QMode,
    /// The plant's equations (`plant.model`).
    pub model: PlantModel,
    /// Gauss-Seidel (controller first) or Jacobi.
    pub algorithm: Algorithm,
    /// The run's end, s (it starts at 0, with steps of [`STEP`]).
    pub stop: f64,
    /// Drives `controller.theta_ref`, rad.
    pub theta_ref: Signal,
    /// Drives `plant.tau_ext`, N m.
    pub tau_ext: Signal,
    /// Further controller parameters, after `q_mode` and `Ts`.
    pub controller_params: Vec<(String, toml::Value)>,
    /// Further plant parameters, after `model`.
    pub plant_params: Vec<(String, toml::Value)>,
    /// The recorded variables, `instance.variable`.
    pub record: Vec<String>,
}

impl Loop {
    /// The loop of FSIC on the rigid plant, at rest: the reference and the push at 0, over
    /// 20 s, under Gauss-Seidel, recording the joint angle and the torque.
    pub fn new(controller: impl Into<PathBuf>, plant: impl Into<PathBuf>) -> Loop {
        Loop {
            controller: controller.into(),
            plant: plant.into(),
            q_mode: QMode::ImpedanceShaping,
            model: PlantModel::RigidLinear,
            algorithm: Algorithm::GaussSeidel,
            stop: 20.0,
            theta_ref: Signal::Constant { value: 0.0 },
            tau_ext: Signal::Constant { value: 0.0 },
            controller_params: Vec::new(),
            plant_params: Vec::new(),
            record: ["plant.theta", "controller.tau"].map(String::from).to_vec(),
        }
    }

    /// The system file: sections in the order of `scenarios/*.toml`, the controller first.
    pub fn system_file(&self) -> SystemFile {
        let params = |first: Vec<(&str, toml::Value)>, more: &[(String, toml::Value)]| {
            first
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .chain(more.iter().cloned())
                .collect::<toml::Table>()
        };
        let controller = params(
            vec![
                ("q_mode", toml::Value::Integer(self.q_mode.code().into())),
                ("Ts", toml::Value::Float(STEP)),
            ],
            &self.controller_params,
        );
        let plant = params(
            vec![("model", toml::Value::Integer(self.model.code().into()))],
            &self.plant_params,
        );
        let fmu = |name: &str, path: &Path, parameters: toml::Table| FmuEntry {
            name: name.into(),
            path: path.to_path_buf(),
            no_feedthrough: Vec::new(),
            parameters,
        };
        let connection = |from: &str, to: &str| ConnectionEntry {
            from: from.into(),
            to: to.into(),
            factor: None,
            offset: None,
        };
        SystemFile {
            experiment: ExperimentEntry {
                start: 0.0,
                stop: self.stop,
                step: STEP,
                algorithm: Some(self.algorithm),
                order: Some(vec!["controller".into(), "plant".into()]),
                tolerance: None,
            },
            fmu: vec![
                fmu("controller", &self.controller, controller),
                fmu("plant", &self.plant, plant),
            ],
            connection: vec![
                connection("controller.tau", "plant.tau"),
                connection("plant.theta", "controller.theta"),
            ],
            stimulus: vec![
                StimulusEntry {
                    input: "controller.theta_ref".into(),
                    signal: self.theta_ref.clone(),
                },
                StimulusEntry {
                    input: "plant.tau_ext".into(),
                    signal: self.tau_ext.clone(),
                },
            ],
            record: RecordEntry {
                variables: Some(self.record.clone()),
            },
        }
    }

    /// The system file as an SSP 1.0 system can hold it (for `cosim::ssp_front`'s export):
    /// SSP has no stimuli, so `theta_ref` and `tau_ext` stay unconnected at their start values
    /// (a plant parameter `tau_ext` sets the push), and no record list; the controller's `Ts`
    /// is left at the FMU's start value, the step the SSD's annotation carries, so that each
    /// parameter set holds only what the loop changes.
    pub fn ssp_system_file(&self) -> SystemFile {
        let mut file = self.system_file();
        file.stimulus.clear();
        file.record.variables = None;
        file.fmu[0].parameters.remove("Ts");
        file
    }

    /// The system file's TOML text.
    pub fn to_toml(&self) -> String {
        self.system_file()
            .to_toml()
            .expect("a system file of finite numbers, strings and tables is TOML")
    }
}

/// A sine of `amplitude` at `frequency` Hz, from 0, without phase or offset.
pub fn sine(amplitude: f64, frequency: f64) -> Signal {
    Signal::Sine {
        amplitude,
        frequency,
        phase: 0.0,
        offset: 0.0,
        start_time: 0.0,
    }
}

/// The compliance experiment (paper Fig. 9, FSIC-MATH section 6): the joint holds
/// `theta_ref = 0` while `tau_ext = amplitude sin(2 pi f t)` pushes it; the steady-state
/// amplitude of `theta` over `tau_ext` is the compliance `|Y/D|` at `f`.
pub fn compliance(
    controller: impl Into<PathBuf>,
    plant: impl Into<PathBuf>,
    frequency: f64,
    amplitude: f64,
) -> Loop {
    Loop {
        tau_ext: sine(amplitude, frequency),
        record: [
            "plant.tau_ext",
            "plant.theta",
            "plant.theta_link",
            "controller.tau",
            "controller.d_hat",
            "controller.saturated",
        ]
        .map(String::from)
        .to_vec(),
        ..Loop::new(controller, plant)
    }
}

/// The tracking experiment (paper Fig. 10): `theta_ref = amplitude sin(2 pi f t)` without a
/// push, with the feedforward on.
pub fn tracking(
    controller: impl Into<PathBuf>,
    plant: impl Into<PathBuf>,
    frequency: f64,
    amplitude: f64,
) -> Loop {
    Loop {
        theta_ref: sine(amplitude, frequency),
        controller_params: vec![("feedforward".into(), toml::Value::Boolean(true))],
        record: [
            "controller.theta_ref",
            "plant.theta",
            "controller.error",
            "controller.tau",
            "controller.u_ff",
            "controller.saturated",
        ]
        .map(String::from)
        .to_vec(),
        ..Loop::new(controller, plant)
    }
}

/// The stability experiment: the joint released from `theta0` rad with the reference and the
/// push at 0; a stable loop brings it back to rest (judged by the envelope of `theta` over the
/// run's end, with the controller's saturation flag beside it).
pub fn stability(controller: impl Into<PathBuf>, plant: impl Into<PathBuf>, theta0: f64) -> Loop {
    Loop {
        plant_params: vec![("theta0".into(), toml::Value::Float(theta0))],
        record: ["plant.tau_ext", "plant.theta", "controller.saturated"]
            .map(String::from)
            .to_vec(),
        ..Loop::new(controller, plant)
    }
}

/// The committed scenario files, `scenarios/<name>.toml`: their name, what their comment
/// header says, and their loop (FMU paths relative to `scenarios/`). `cargo xtask scenarios`
/// writes them from here, and a test holds the committed files to [`scenario_file`].
pub const SCENARIOS: [&str; 2] = ["compliance", "tracking"];

/// The text of the committed scenario file `name` (one of [`SCENARIOS`]): its comment header,
/// then the loop's TOML.
pub fn scenario_file(name: &str) -> Option<String> {
    let controller = "../target/fmu/fsic_controller.fmu";
    let plant = "../target/fmu/joint_plant.fmu";
    let (header, example) = match name {
        "compliance" => (COMPLIANCE_HEADER, compliance(controller, plant, 0.4, 0.5)),
        "tracking" => (TRACKING_HEADER, tracking(controller, plant, 0.4, 0.5)),
        _ => return None,
    };
    Some(format!(
        "{header}#\n# Written by `cargo xtask scenarios` from the crate closed_loop (`closed_loop::{name}`).\n\n{}",
        example.to_toml()
    ))
}

const COMPLIANCE_HEADER: &str = "\
# Compliance experiment (paper Fig. 9, FSIC-MATH section 6): the joint holds theta_ref = 0
# while an external torque tau_ext = 0.5 sin(2 pi f t) N m pushes it. The steady-state
# amplitude of theta over tau_ext is the compliance |Y/D| at f (for the rigid plant with the
# paper's parameters: PD only 0.2516, conventional DOB 0.03325, FSIC 0.3263 rad/(N m) at
# 0.4 Hz). FSIC (q_mode = 2) on the rigid plant (model = 0), Gauss-Seidel with the controller
# first, H = Ts = 1 ms.
#
# Other cases: --set controller.q_mode=0|1|2|3 (none, conventional DOB, FSIC, FSPAC),
# --set plant.model=1 (two-inertia); other frequencies: the stimulus's `frequency` (0.1, 0.4,
# 0.7, 1 and 2 Hz in the paper), with a stop that holds whole periods after settling.
#
#   harness run scenarios/compliance.toml --output compliance.csv
";

const TRACKING_HEADER: &str = "\
# Tracking experiment (paper Fig. 10, FSIC-MATH section 6): no external torque, the reference
# theta_ref = 0.5 sin(2 pi f t) rad; FSIC (q_mode = 2) with feedforward on the rigid plant
# (model = 0), Gauss-Seidel with the controller first, H = Ts = 1 ms. On the nominal rigid
# plant the continuous-time |e/r| is 0.0007 at 0.4 Hz with feedforward and |S_fb| = 0.0420
# without.
#
# Other cases: --set controller.feedforward=false, --set plant.J=0.01784 (twice J_n: model
# mismatch is what makes the feedforward matter), --set plant.model=1 (two-inertia); other
# frequencies: the stimulus's `frequency` (0.1, 0.4, 0.7 and 1 Hz in the paper).
#
#   harness run scenarios/tracking.toml --output tracking.csv
";

#[cfg(test)]
mod tests;
