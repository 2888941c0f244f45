//! Co-simulation runs through the harness, on the packaged FMUs, two at a time.
//!
//! A [`Case`] is one run of the controller FMU against the plant FMU: the master algorithm,
//! the stop time, the parameters of each instance and the two stimuli (`theta_ref`,
//! `tau_ext`). It becomes a system file ([`cosim::scenario::SystemFile`]: the closed loop of
//! the crate `closed_loop` with the case's fields), which the harness resolves against the
//! FMUs of one [`FmuCache`] (each FMU is unpacked and loaded once for all runs) and runs in
//! memory ([`cosim::runtime::Simulation`]): the numbers are read from the [`Recording`], never
//! from a file. The resolved system is also
//! written back as a file (absolute paths to the .fmu files, every default explicit), the
//! artefact that reruns the case with `harness run <file>`.
//!
//! [`run_parallel`] spreads independent jobs over a fixed number of scoped threads that pull
//! the next job index from an atomic counter (the longest jobs should come first, so that the
//! two workers finish together), and returns the results in job order.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use closed_loop::Loop;
use cosim::runtime::{self, FmuCache, RunOptions, Simulation};
use cosim::scenario::{Overrides, Scenario, SystemFile};
use cosim::signal::Signal;
use cosim::sink::Recording;
use cosim::system::{Algorithm, System};
use cosim::value::Value;
use fsic::analysis::LoopDelay;
use indicatif::ProgressBar;
use param_table::vocabulary::{PlantModel, QMode};

use crate::cases::Fmus;
use crate::error::PaperError;

/// The communication step and controller sample period, s: the closed loop's.
pub const STEP: f64 = closed_loop::STEP;

/// A parameter value in a case: the engine's typed value and, for an Integer mode parameter
/// (`q_mode`, `model`), the label of the mode it selects, written as a comment beside it.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// The value set.
    pub value: Value,
    /// What the value selects, for a mode parameter.
    pub mode: Option<&'static str>,
}

impl Param {
    /// A Real.
    pub fn real(x: f64) -> Param {
        Param {
            value: Value::Float64(x),
            mode: None,
        }
    }

    /// A Boolean.
    pub fn boolean(b: bool) -> Param {
        Param {
            value: Value::Boolean(b),
            mode: None,
        }
    }

    /// An Integer mode parameter: its code, and the label of the mode it selects.
    pub fn mode(code: i32, label: &'static str) -> Param {
        Param {
            value: Value::Int32(code),
            mode: Some(label),
        }
    }
}

/// A stimulus of one input.
#[derive(Debug, Clone, PartialEq)]
pub enum Stimulus {
    /// A constant.
    Constant(f64),
    /// `amplitude sin(2 pi frequency t)`.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Hz.
        frequency: f64,
    },
    /// A designed multisine, every line explicit.
    Multisine(std::sync::Arc<crate::multisine::Multisine>),
}

impl Stimulus {
    /// The value at `t`, as the harness computes it.
    pub fn value(&self, t: f64) -> f64 {
        match self {
            Stimulus::Constant(v) => *v,
            Stimulus::Sine {
                amplitude,
                frequency,
            } => amplitude * (2.0 * std::f64::consts::PI * frequency * t).sin(),
            Stimulus::Multisine(_) => self.signal().value(t),
        }
    }

    /// The values at the times `t` (the signal built once).
    pub fn values(&self, t: &[f64]) -> Vec<f64> {
        let signal = self.signal();
        t.iter().map(|&t| signal.value(t)).collect()
    }
}

/// One co-simulation.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Name: the file stem of the scenario and result files.
    pub id: String,
    /// Master algorithm (controller first for Gauss-Seidel).
    pub algorithm: LoopDelay,
    /// Stop time, s (the step is [`STEP`]).
    pub stop: f64,
    /// Controller parameters (besides the FMU's defaults, which are the paper's).
    pub controller: Vec<(&'static str, Param)>,
    /// Plant parameters.
    pub plant: Vec<(&'static str, Param)>,
    /// Drives `controller.theta_ref`.
    pub theta_ref: Stimulus,
    /// Drives `plant.tau_ext`.
    pub tau_ext: Stimulus,
    /// Recorded variables, `instance.variable`.
    pub record: Vec<&'static str>,
}

fn param_value(p: &Param) -> Result<toml::Value, String> {
    cosim::scenario::values::to_toml(&p.value)
}

/// Text for a one-line TOML comment: no line breaks.
fn comment(s: &str) -> String {
    s.replace(['\n', '\r'], " ")
}

impl Stimulus {
    /// The harness signal.
    pub fn signal(&self) -> Signal {
        match *self {
            Stimulus::Multisine(ref m) => m.signal(),
            Stimulus::Constant(value) => Signal::Constant { value },
            Stimulus::Sine {
                amplitude,
                frequency,
            } => Signal::Sine {
                amplitude,
                frequency,
                phase: 0.0,
                offset: 0.0,
                start_time: 0.0,
            },
        }
    }
}

impl Case {
    /// The system file of the case: the closed loop of the crate `closed_loop` with the
    /// case's fields. The Integer modes of the parameter lists (`controller.q_mode`,
    /// `plant.model`) become the loop's modes, every other parameter is passed on.
    pub fn system_file(&self, fmus: &Fmus) -> Result<SystemFile, PaperError> {
        let error = |message: String| PaperError::Scenario {
            case: self.id.clone(),
            message,
        };
        for (key, _) in self.controller.iter().chain(&self.plant) {
            if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(error(format!(
                    "parameter name \"{key}\" is not a plain TOML key"
                )));
            }
        }
        let mut l = Loop {
            algorithm: match self.algorithm {
                LoopDelay::GaussSeidel => Algorithm::GaussSeidel,
                LoopDelay::Jacobi => Algorithm::Jacobi,
            },
            stop: self.stop,
            theta_ref: self.theta_ref.signal(),
            tau_ext: self.tau_ext.signal(),
            record: self.record.iter().map(|v| v.to_string()).collect(),
            ..Loop::new(&fmus.controller, &fmus.plant)
        };
        for (key, p) in &self.controller {
            match (*key, &p.value) {
                ("q_mode", Value::Int32(code)) => {
                    l.q_mode = QMode::try_from(*code).map_err(|e| error(e.to_string()))?
                }
                _ => l
                    .controller_params
                    .push((key.to_string(), param_value(p).map_err(error)?)),
            }
        }
        for (key, p) in &self.plant {
            match (*key, &p.value) {
                ("model", Value::Int32(code)) => {
                    l.model = PlantModel::try_from(*code).map_err(|e| error(e.to_string()))?
                }
                _ => l
                    .plant_params
                    .push((key.to_string(), param_value(p).map_err(error)?)),
            }
        }
        Ok(l.system_file())
    }

    /// The comment heading the case's system file: how to rerun it, and what the Integer
    /// modes select.
    pub fn header(&self) -> String {
        let mut out = format!(
            "# Generated by the paper pipeline; rerun with `harness run {}.toml`.\n",
            self.id
        );
        for (instance, params) in [("controller", &self.controller), ("plant", &self.plant)] {
            for (k, v) in params.iter() {
                if let Some(name) = v.mode {
                    out.push_str(&format!(
                        "# {instance}.{k} = {}: {}\n",
                        v.value,
                        comment(name)
                    ));
                }
            }
        }
        out.push('\n');
        out
    }

    /// Resolves the case against the FMUs of `cache`.
    pub fn resolve(&self, fmus: &Fmus, cache: &FmuCache) -> Result<System, PaperError> {
        let harness_error = |e: runtime::RunError| PaperError::Harness {
            case: self.id.clone(),
            details: e.details(),
            source: Box::new(e),
        };
        let scenario = Scenario::new(
            self.system_file(fmus)?,
            &format!("{}.toml", self.id),
            Path::new("/"),
        )
        .map_err(|e| harness_error(e.into()))?;
        let (system, _) = runtime::resolve_scenario(&scenario, &Overrides::default(), cache)
            .map_err(harness_error)?;
        Ok(system)
    }
}

/// Where the artefacts of the runs go.
#[derive(Debug, Clone)]
pub struct RunDirs {
    /// System files (kept): one per case, which reruns it.
    pub scenarios: PathBuf,
    /// With `--keep-runs`, the CSV result of every case, as `harness run` writes it.
    pub results: Option<PathBuf>,
}

/// Resolves `case`, writes its system file, and runs it in memory through the harness. An
/// FMU that fails part-way is not an error here: the recording says so, and keeps the rows
/// before the failure.
pub fn run_case(
    case: &Case,
    fmus: &Fmus,
    cache: &FmuCache,
    dirs: &RunDirs,
) -> Result<Recording, PaperError> {
    let harness_error = |e: runtime::RunError| PaperError::Harness {
        case: case.id.clone(),
        details: e.details(),
        source: Box::new(e),
    };
    let system = case.resolve(fmus, cache)?;
    let text = cosim::scenario::write(&system).map_err(|e| PaperError::Scenario {
        case: case.id.clone(),
        message: e.to_string(),
    })?;
    let path = dirs.scenarios.join(format!("{}.toml", case.id));
    std::fs::write(&path, format!("{}{text}", case.header()))
        .map_err(|e| PaperError::io(&path, e))?;
    let simulation = Simulation::new(system, cache).map_err(harness_error)?;
    let options = RunOptions::default();
    let recording = simulation.run_in_memory(&options).map_err(harness_error)?;
    if let Some(dir) = &dirs.results {
        let csv = dir.join(format!("{}.csv", case.id));
        match simulation.run_to_csv(&options, &csv) {
            Ok(_) | Err(runtime::RunError::Master(cosim::master::MasterError::Slave(_))) => {}
            Err(e) => return Err(harness_error(e)),
        }
    }
    Ok(recording)
}

/// Runs `job` on every item of `jobs` with `workers` threads; results in job order. The bar
/// advances by one per finished job.
pub fn run_parallel<J: Sync, R: Send>(
    jobs: &[J],
    workers: usize,
    bar: &ProgressBar,
    job: impl Fn(&J) -> R + Sync,
) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let mut done: Vec<(usize, R)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers.max(1))
            .map(|_| {
                scope.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(j) = jobs.get(i) else { break };
                        mine.push((i, job(j)));
                        bar.inc(1);
                    }
                    mine
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| match h.join() {
                Ok(v) => v,
                // A panicking job is a bug; hand the panic on rather than hide it.
                Err(payload) => std::panic::resume_unwind(payload),
            })
            .collect()
    });
    done.sort_by_key(|(i, _)| *i);
    done.into_iter().map(|(_, r)| r).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmus() -> Fmus {
        Fmus {
            controller: PathBuf::from("/x/fsic_controller.fmu"),
            plant: PathBuf::from("/x/joint plant.fmu"),
        }
    }

    #[test]
    fn the_system_file_is_a_harness_system_file() {
        let case = Case {
            id: "c1".into(),
            algorithm: LoopDelay::Jacobi,
            stop: 2.5,
            controller: vec![
                ("q_mode", Param::mode(2, "FSIC")),
                ("feedforward", Param::boolean(false)),
            ],
            plant: vec![("J", Param::real(0.5)), ("model", Param::mode(0, "rigid"))],
            theta_ref: Stimulus::Constant(0.0),
            tau_ext: Stimulus::Sine {
                amplitude: 0.5,
                frequency: 0.4,
            },
            record: vec!["plant.theta", "controller.saturated"],
        };
        let text = case.system_file(&fmus()).unwrap().to_toml().unwrap();
        let dir = tempfile::tempdir().unwrap();
        // The harness's own reader accepts it and finds both instances at the given paths.
        let parsed = Scenario::parse(&text, "c1.toml", dir.path()).unwrap();
        let instances = parsed.instances();
        assert_eq!(instances.len(), 2);
        assert_eq!(instances[1].path, PathBuf::from("/x/joint plant.fmu"));
        let value: toml::Table = text.parse().unwrap();
        assert_eq!(value["fmu"][1]["path"].as_str(), Some("/x/joint plant.fmu"));
        assert_eq!(value["fmu"][1]["parameters"]["J"].as_float(), Some(0.5));
        assert_eq!(value["experiment"]["algorithm"].as_str(), Some("jacobi"));
        assert_eq!(value["experiment"]["stop"].as_float(), Some(2.5));
        assert_eq!(value["fmu"][0]["parameters"]["Ts"].as_float(), Some(0.001));
        assert_eq!(
            value["fmu"][0]["parameters"]["feedforward"].as_bool(),
            Some(false)
        );
        // The modes are Integers; the header names them.
        assert_eq!(
            value["fmu"][0]["parameters"]["q_mode"].as_integer(),
            Some(2)
        );
        assert_eq!(value["fmu"][1]["parameters"]["model"].as_integer(), Some(0));
        let header = case.header();
        assert!(header.starts_with("# Generated"));
        assert!(
            header.contains("# controller.q_mode = 2: FSIC\n"),
            "{header}"
        );
        assert!(header.contains("# plant.model = 0: rigid\n"), "{header}");
        assert_eq!(value["stimulus"][1]["kind"].as_str(), Some("sine"));
        assert_eq!(value["stimulus"][1]["frequency"].as_float(), Some(0.4));
        assert_eq!(
            value["record"]["variables"][1].as_str(),
            Some("controller.saturated")
        );
        // A parameter name that would need quoting is refused, naming it.
        let bad = Case {
            plant: vec![("J x", Param::real(1.0))],
            ..case
        };
        let e = bad.system_file(&fmus()).unwrap_err().to_string();
        assert!(e.contains("\"J x\""), "{e}");
        // So is a mode code the FMU does not have.
        let bad = Case {
            controller: vec![("q_mode", Param::mode(7, "?"))],
            plant: Vec::new(),
            ..bad
        };
        let e = bad.system_file(&fmus()).unwrap_err().to_string();
        assert!(e.contains("q_mode 7"), "{e}");
    }

    #[test]
    fn stimulus_values_and_signals() {
        let s = Stimulus::Sine {
            amplitude: 2.0,
            frequency: 0.25,
        };
        assert!((s.value(1.0) - 2.0).abs() < 1e-15);
        assert_eq!(Stimulus::Constant(3.0).value(7.0), 3.0);
        // The harness evaluates the same formula.
        for t in [0.0, 0.3, 1.7, 12.345] {
            assert_eq!(s.signal().value(t).to_bits(), s.value(t).to_bits());
        }
        assert_eq!(Stimulus::Constant(3.0).signal().value(1.0), 3.0);
    }

    #[test]
    fn parallel_results_keep_job_order() {
        let jobs: Vec<u64> = (0..50).collect();
        let bar = ProgressBar::hidden();
        let out = run_parallel(&jobs, 2, &bar, |&j| {
            // Uneven work, so that the workers interleave.
            std::thread::sleep(std::time::Duration::from_micros((j % 7) * 100));
            j * j
        });
        assert_eq!(out, jobs.iter().map(|j| j * j).collect::<Vec<_>>());
        assert_eq!(bar.position(), 50);
        assert!(run_parallel(&Vec::<u64>::new(), 2, &bar, |&j| j).is_empty());
    }
}
