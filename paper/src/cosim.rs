//! Co-simulation runs through the harness, on the packaged FMUs, two at a time.
//!
//! A [`Case`] is one run of the controller FMU against the plant FMU: the master algorithm,
//! the stop time, the parameters of each instance and the two stimuli (`theta_ref`,
//! `tau_ext`). It is written as an ordinary scenario file (the format of `scenarios/*.toml`,
//! with absolute paths to the .fmu files, so a user can rerun any case with
//! `harness run <file>`) and run by [`harness::app::run`], the same code path as the `harness`
//! binary; the result CSV is read back into a [`Trace`]. Nothing is simulated in process.
//!
//! [`run_parallel`] spreads independent jobs over a fixed number of scoped threads that pull
//! the next job index from an atomic counter (the longest jobs should come first, so that the
//! two workers finish together), and returns the results in job order.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use fsic::analysis::LoopDelay;
use harness::app::{self, RunOptions};
use indicatif::ProgressBar;

use crate::cases::{algorithm_name, Fmus};
use crate::error::PaperError;

/// The communication step and controller sample period, s.
pub const STEP: f64 = 1e-3;

/// A parameter value in a scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum Param {
    /// A Real.
    Real(f64),
    /// A Boolean.
    Bool(bool),
    /// An Integer mode parameter (`q_mode`, `model`): its value, and the mode's name, written
    /// as a comment beside it.
    Mode {
        /// The Integer value.
        value: i32,
        /// What the value selects.
        name: &'static str,
    },
}

/// A stimulus of one input.
#[derive(Debug, Clone, Copy, PartialEq)]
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
}

impl Stimulus {
    /// The value at `t`, as the harness computes it.
    pub fn value(&self, t: f64) -> f64 {
        match *self {
            Stimulus::Constant(v) => v,
            Stimulus::Sine {
                amplitude,
                frequency,
            } => amplitude * (2.0 * std::f64::consts::PI * frequency * t).sin(),
        }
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

fn param_value(p: &Param) -> toml::Value {
    match p {
        Param::Real(x) => toml::Value::Float(*x),
        Param::Bool(b) => toml::Value::Boolean(*b),
        Param::Mode { value, .. } => toml::Value::Integer((*value).into()),
    }
}

/// Text for a one-line TOML comment: no line breaks.
fn comment(s: &str) -> String {
    s.replace(['\n', '\r'], " ")
}

/// A TOML string literal (quoted and escaped by the toml crate).
fn quoted(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

fn stimulus_text(out: &mut String, input: &str, s: &Stimulus) {
    let _ = writeln!(out, "\n[[stimulus]]\ninput = {}", quoted(input));
    match *s {
        Stimulus::Constant(v) => {
            let _ = writeln!(
                out,
                "kind = \"constant\"\nvalue = {}",
                toml::Value::Float(v)
            );
        }
        Stimulus::Sine {
            amplitude,
            frequency,
        } => {
            let _ = writeln!(
                out,
                "kind = \"sine\"\namplitude = {}\nfrequency = {}",
                toml::Value::Float(amplitude),
                toml::Value::Float(frequency)
            );
        }
    }
}

impl Case {
    /// The scenario file text, in the section order of `scenarios/*.toml`. Keys are plain
    /// identifiers; every value is written by the toml crate, so paths and names are quoted
    /// and escaped correctly.
    pub fn scenario(&self, fmus: &Fmus) -> Result<String, PaperError> {
        for (key, _) in self.controller.iter().chain(&self.plant) {
            if key.is_empty() || !key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(PaperError::Scenario {
                    case: self.id.clone(),
                    message: format!("parameter name \"{key}\" is not a plain TOML key"),
                });
            }
        }
        let mut out = String::new();
        let _ = writeln!(
            out,
            "# Generated by the paper pipeline; rerun with `harness run {}.toml`.\n",
            self.id
        );
        let _ = writeln!(
            out,
            "[experiment]\nstart = 0.0\nstop = {}\nstep = {}\nalgorithm = {}\norder = [\"controller\", \"plant\"]",
            toml::Value::Float(self.stop),
            toml::Value::Float(STEP),
            quoted(algorithm_name(self.algorithm))
        );
        let mut controller_params = vec![("Ts", Param::Real(STEP))];
        controller_params.extend(self.controller.iter().cloned());
        for (name, path, params) in [
            ("controller", &fmus.controller, &controller_params),
            ("plant", &fmus.plant, &self.plant),
        ] {
            let _ = writeln!(
                out,
                "\n[[fmu]]\nname = {}\npath = {}\n[fmu.parameters]",
                quoted(name),
                quoted(&path.display().to_string())
            );
            for (k, v) in params.iter() {
                match v {
                    Param::Mode { name, .. } => {
                        let _ = writeln!(out, "{k} = {}  # {}", param_value(v), comment(name));
                    }
                    _ => {
                        let _ = writeln!(out, "{k} = {}", param_value(v));
                    }
                }
            }
        }
        for (from, to) in [
            ("controller.tau", "plant.tau"),
            ("plant.theta", "controller.theta"),
        ] {
            let _ = writeln!(
                out,
                "\n[[connection]]\nfrom = {}\nto = {}",
                quoted(from),
                quoted(to)
            );
        }
        stimulus_text(&mut out, "controller.theta_ref", &self.theta_ref);
        stimulus_text(&mut out, "plant.tau_ext", &self.tau_ext);
        let vars: Vec<String> = self.record.iter().map(|v| quoted(v)).collect();
        let _ = writeln!(out, "\n[record]\nvariables = [{}]", vars.join(", "));
        Ok(out)
    }
}

/// The recorded signals of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Row times, s.
    pub time: Vec<f64>,
    /// `(name, values)` in header order.
    pub columns: Vec<(String, Vec<f64>)>,
    /// Last recorded time.
    pub end_time: f64,
    /// Warnings of the run (an early end is one).
    pub warnings: Vec<String>,
}

impl Trace {
    /// A recorded column by `instance.variable`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
}

/// How a run ended.
#[derive(Debug)]
pub enum RunOutcome {
    /// The run reached its stop time or ended early with fmi2Terminated.
    Finished(Trace),
    /// An FMU failed during the simulation (an fmi2Error or fmi2Fatal in a step); the rows
    /// written before the failure are kept.
    Failed {
        /// The rows before the failure.
        trace: Trace,
        /// The harness's message.
        message: String,
    },
}

/// Where the scenario and result files of the runs go.
#[derive(Debug, Clone)]
pub struct RunDirs {
    /// Scenario files (kept).
    pub scenarios: PathBuf,
    /// Raw result CSVs.
    pub results: PathBuf,
}

/// Named columns of a result file, in header order.
pub type Columns = Vec<(String, Vec<f64>)>;

/// Reads a harness result file: the times and the other columns.
pub fn read_csv(path: &Path) -> Result<(Vec<f64>, Columns), PaperError> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| PaperError::csv(path, e))?;
    let headers = reader
        .headers()
        .map_err(|e| PaperError::csv(path, e))?
        .clone();
    if headers.get(0) != Some("time") {
        return Err(PaperError::ResultFile {
            path: path.to_path_buf(),
            message: "the first column is not \"time\"".into(),
        });
    }
    let mut time = Vec::new();
    let mut columns: Vec<(String, Vec<f64>)> = headers
        .iter()
        .skip(1)
        .map(|h| (h.to_string(), Vec::new()))
        .collect();
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(|e| PaperError::csv(path, e))?;
        for (i, field) in record.iter().enumerate() {
            let v: f64 = field.parse().map_err(|_| PaperError::ResultFile {
                path: path.to_path_buf(),
                message: format!(
                    "row {}, column {}: \"{field}\" is not a number",
                    row + 1,
                    headers.get(i).unwrap_or("?")
                ),
            })?;
            if i == 0 {
                time.push(v);
            } else if let Some(c) = columns.get_mut(i - 1) {
                c.1.push(v);
            }
        }
    }
    Ok((time, columns))
}

/// Writes the scenario of `case`, runs it through the harness and reads the result.
pub fn run_case(case: &Case, fmus: &Fmus, dirs: &RunDirs) -> Result<RunOutcome, PaperError> {
    let scenario = dirs.scenarios.join(format!("{}.toml", case.id));
    std::fs::write(&scenario, case.scenario(fmus)?).map_err(|e| PaperError::io(&scenario, e))?;
    let output = dirs.results.join(format!("{}.csv", case.id));
    let options = RunOptions {
        output: Some(output.clone()),
        ..RunOptions::default()
    };
    match app::run(&scenario, &options) {
        Ok(report) => {
            let (time, columns) = read_csv(&output)?;
            Ok(RunOutcome::Finished(Trace {
                time,
                columns,
                end_time: report.end_time,
                warnings: report.warnings,
            }))
        }
        Err(e @ app::AppError::Master(harness::master::MasterError::Slave(_))) => {
            let (time, columns) = read_csv(&output)?;
            let end_time = time.last().copied().unwrap_or(0.0);
            Ok(RunOutcome::Failed {
                trace: Trace {
                    time,
                    columns,
                    end_time,
                    warnings: Vec::new(),
                },
                message: e.to_string(),
            })
        }
        Err(source) => Err(PaperError::Harness {
            case: case.id.clone(),
            details: source.details(),
            source: Box::new(source),
        }),
    }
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
    fn scenario_text_is_a_harness_scenario() {
        let case = Case {
            id: "c1".into(),
            algorithm: LoopDelay::Jacobi,
            stop: 2.5,
            controller: vec![
                (
                    "q_mode",
                    Param::Mode {
                        value: 2,
                        name: "FSIC",
                    },
                ),
                ("feedforward", Param::Bool(false)),
            ],
            plant: vec![
                ("J", Param::Real(0.5)),
                (
                    "model",
                    Param::Mode {
                        value: 0,
                        name: "rigid",
                    },
                ),
            ],
            theta_ref: Stimulus::Constant(0.0),
            tau_ext: Stimulus::Sine {
                amplitude: 0.5,
                frequency: 0.4,
            },
            record: vec!["plant.theta", "controller.saturated"],
        };
        let text = case.scenario(&fmus()).unwrap();
        assert!(text.starts_with("# Generated"));
        let dir = tempfile::tempdir().unwrap();
        // The harness's own reader accepts it and finds both instances at the given paths.
        let parsed = harness::scenario::Scenario::parse(&text, "c1.toml", dir.path()).unwrap();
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
        // The modes are Integers, each with a comment naming it.
        assert_eq!(
            value["fmu"][0]["parameters"]["q_mode"].as_integer(),
            Some(2)
        );
        assert_eq!(value["fmu"][1]["parameters"]["model"].as_integer(), Some(0));
        assert!(text.contains("\nq_mode = 2  # FSIC\n"), "{text}");
        assert!(text.contains("\nmodel = 0  # rigid\n"), "{text}");
        assert_eq!(value["stimulus"][1]["kind"].as_str(), Some("sine"));
        assert_eq!(
            value["record"]["variables"][1].as_str(),
            Some("controller.saturated")
        );
        // A parameter name that would need quoting is refused, naming it.
        let bad = Case {
            plant: vec![("J x", Param::Real(1.0))],
            ..case
        };
        let e = bad.scenario(&fmus()).unwrap_err().to_string();
        assert!(e.contains("\"J x\""), "{e}");
    }

    #[test]
    fn stimulus_values() {
        let s = Stimulus::Sine {
            amplitude: 2.0,
            frequency: 0.25,
        };
        assert!((s.value(1.0) - 2.0).abs() < 1e-15);
        assert_eq!(Stimulus::Constant(3.0).value(7.0), 3.0);
    }

    #[test]
    fn result_files_are_read_and_bad_ones_named() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("good.csv");
        std::fs::write(
            &good,
            "\"time\",\"plant.theta\",\"controller.saturated\"\n0,0.5,0\n0.001,1e-05,1\n",
        )
        .unwrap();
        let (t, cols) = read_csv(&good).unwrap();
        assert_eq!(t, vec![0.0, 0.001]);
        assert_eq!(cols[0], ("plant.theta".to_string(), vec![0.5, 1e-5]));
        assert_eq!(cols[1].1, vec![0.0, 1.0]);

        let bad = dir.path().join("bad.csv");
        std::fs::write(&bad, "\"time\",\"plant.theta\"\n0,abc\n").unwrap();
        let e = read_csv(&bad).unwrap_err().to_string();
        assert!(e.contains("plant.theta") && e.contains("abc"), "{e}");
        let no_time = dir.path().join("no_time.csv");
        std::fs::write(&no_time, "\"t\",\"x\"\n0,1\n").unwrap();
        assert!(read_csv(&no_time).unwrap_err().to_string().contains("time"));
        assert!(read_csv(&dir.path().join("absent.csv")).is_err());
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
