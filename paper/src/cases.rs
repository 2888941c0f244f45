//! What is run: the four controllers, the packaged FMUs, and the grid of experiments.
//!
//! Everything the pipeline computes is a function of a [`Config`]; [`Config::paper`] is the
//! paper's grid (FSIC-MATH section 6), and a test builds a smaller one. The controller
//! parameters are [`ControllerParams::DEFAULT`] (the paper's values) with only `q_mode` and
//! `feedforward` varied, so the analytic side and the FMU (whose start values come from the
//! same constant) describe the same controller.

use std::path::{Path, PathBuf};

use fsic::analysis::LoopDelay;
use fsic::controller::{ControllerParams, QMode};

use crate::error::PaperError;

/// The three controllers the paper's figures compare.
pub const FIGURES: [QMode; 3] = [QMode::None, QMode::Conventional, QMode::ImpedanceShaping];

/// What the paper attaches to a controller, which is a Q filter of the controller crate
/// ([`QMode`]: its FMU code, its name and its label in the tables come from there).
pub trait ControllerCase: Copy {
    /// The controller in file names and CSV cells: the mode's name, but `pd` for PD only,
    /// which the paper's tables and scenario files have spelled so from the start.
    fn key(self) -> &'static str;

    /// The paper's parameters with this Q filter.
    fn params(self, feedforward: bool) -> ControllerParams;
}

impl ControllerCase for QMode {
    fn key(self) -> &'static str {
        match self {
            QMode::None => "pd",
            other => other.name(),
        }
    }

    fn params(self, feedforward: bool) -> ControllerParams {
        ControllerParams {
            q_mode: self,
            feedforward,
            ..ControllerParams::DEFAULT
        }
    }
}

/// The master algorithm's name in a scenario file and in the tables.
pub fn algorithm_name(delay: LoopDelay) -> &'static str {
    match delay {
        LoopDelay::GaussSeidel => "gauss-seidel",
        LoopDelay::Jacobi => "jacobi",
    }
}

/// The two packaged FMUs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fmus {
    /// `fsic_controller.fmu`, absolute.
    pub controller: PathBuf,
    /// `joint_plant.fmu`, absolute.
    pub plant: PathBuf,
}

impl Fmus {
    /// The FMUs in `dir` (as `cargo xtask package` writes them), made absolute because the
    /// scenario files that name them live elsewhere.
    pub fn in_dir(dir: &Path) -> Result<Fmus, PaperError> {
        let find = |name: &str| -> Result<PathBuf, PaperError> {
            let path = dir.join(name);
            if !path.is_file() {
                return Err(PaperError::MissingFmu { path });
            }
            std::fs::canonicalize(&path).map_err(|e| PaperError::io(&path, e))
        };
        let fmus = Fmus {
            controller: find("fsic_controller.fmu")?,
            plant: find("joint_plant.fmu")?,
        };
        check_build(&fmus.controller, fsic::BUILD_ID)?;
        check_build(&fmus.plant, PLANT_BUILD_ID)?;
        Ok(fmus)
    }
}

/// The build id the plant FMU must carry: that of the plant crate's sources beside this crate,
/// computed by this crate's build script (the plant is only ever run as its FMU, so it is not
/// linked).
pub const PLANT_BUILD_ID: &str = env!("PLANT_BUILD_ID");

/// Refuse an `.fmu` whose maths is not the build this binary was built against: the analysis
/// comes from the linked controller crate, the co-simulation from the `.fmu`, and both halves of
/// every table must describe the same controller and plant. The FMU states its maths crate's
/// build id in `generationTool`.
pub fn check_build(fmu: &Path, expected: &str) -> Result<(), PaperError> {
    let (md, _) = fmi_import::Fmu::describe(fmu).map_err(|e| PaperError::ResultFile {
        path: fmu.to_path_buf(),
        message: e.to_string(),
    })?;
    let found = md
        .generation_tool
        .as_deref()
        .and_then(build_id::generation_tool::build_id_of);
    if found == Some(expected) {
        return Ok(());
    }
    Err(PaperError::BuildMismatch {
        path: fmu.to_path_buf(),
        found: found.unwrap_or("none").to_string(),
        expected: expected.to_string(),
    })
}

/// Start values of the two-inertia plant that the report quotes, read from the packaged
/// plant's model description (so the report follows the FMU, not a copy of its defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantDefaults {
    /// Motor-side Coulomb friction, N m.
    pub fc_m: f64,
    /// Link-side Coulomb friction, N m.
    pub fc_l: f64,
    /// Static over Coulomb friction.
    pub fs_ratio: f64,
    /// Stribeck velocity, rad/s.
    pub v_s: f64,
    /// Total backlash, rad.
    pub backlash: f64,
    /// Belt stiffness, N m/rad.
    pub k_belt: f64,
    /// Velocity of the friction's `tanh` regularisation, rad/s.
    pub eps: f64,
}

impl PlantDefaults {
    /// Reads the start values from `plant` (a `joint_plant.fmu`).
    pub fn read(plant: &Path) -> Result<PlantDefaults, PaperError> {
        let (md, _) = fmi_import::Fmu::describe(plant).map_err(|e| PaperError::ResultFile {
            path: plant.to_path_buf(),
            message: e.to_string(),
        })?;
        let start = |name: &str| -> Result<f64, PaperError> {
            match md.variable(name).map(|v| &v.ty) {
                Some(model_description::VariableType::Real { start: Some(x), .. }) => Ok(*x),
                _ => Err(PaperError::ResultFile {
                    path: plant.to_path_buf(),
                    message: format!("no Real variable \"{name}\" with a start value"),
                }),
            }
        };
        Ok(PlantDefaults {
            fc_m: start("Fc_m")?,
            fc_l: start("Fc_l")?,
            fs_ratio: start("Fs_ratio")?,
            v_s: start("v_s")?,
            backlash: start("backlash")?,
            k_belt: start("k_belt")?,
            eps: start("eps")?,
        })
    }
}

/// The start value of the Real variable `name` in the model description of `fmu`.
fn real_start(
    md: &model_description::ModelDescription,
    fmu: &Path,
    name: &str,
) -> Result<f64, PaperError> {
    match md.variable(name).map(|v| &v.ty) {
        Some(model_description::VariableType::Real { start: Some(x), .. }) => Ok(*x),
        _ => Err(PaperError::ResultFile {
            path: fmu.to_path_buf(),
            message: format!("no Real variable \"{name}\" with a start value"),
        }),
    }
}

/// The controller's parameters as the packaged controller FMU states them (the start values
/// of its model description), which the report quotes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerDefaults {
    /// The parameters read; `q_mode` and `feedforward` as the paper's defaults.
    pub params: ControllerParams,
}

impl ControllerDefaults {
    /// Reads the start values from `controller` (a `fsic_controller.fmu`).
    pub fn read(controller: &Path) -> Result<ControllerDefaults, PaperError> {
        let (md, _) =
            fmi_import::Fmu::describe(controller).map_err(|e| PaperError::ResultFile {
                path: controller.to_path_buf(),
                message: e.to_string(),
            })?;
        let r = |name: &str| real_start(&md, controller, name);
        Ok(ControllerDefaults {
            params: ControllerParams {
                jn: r("Jn")?,
                bn: r("Bn")?,
                kp: r("Kp")?,
                kd: r("Kd")?,
                tau_q: r("tau_q")?,
                tau_u: r("tau_u")?,
                tau_l: r("tau_l")?,
                tau_qi: r("tau_qi")?,
                tau_qo: r("tau_qo")?,
                fspac_a: r("fspac_A")?,
                fspac_m: r("fspac_M")?,
                fspac_d: r("fspac_D")?,
                tau_f: r("tau_f")?,
                tau_v: r("tau_v")?,
                tau_max: r("tau_max")?,
                ts: r("Ts")?,
                ..ControllerParams::DEFAULT
            },
        })
    }

    /// The parameters whose FMU start value differs from the one the analysis uses
    /// ([`ControllerParams::DEFAULT`]): `(name, FMU, analysis)`.
    pub fn mismatches(&self) -> Vec<(&'static str, f64, f64)> {
        let (a, d) = (&self.params, &ControllerParams::DEFAULT);
        [
            ("Jn", a.jn, d.jn),
            ("Bn", a.bn, d.bn),
            ("Kp", a.kp, d.kp),
            ("Kd", a.kd, d.kd),
            ("tau_q", a.tau_q, d.tau_q),
            ("tau_u", a.tau_u, d.tau_u),
            ("tau_l", a.tau_l, d.tau_l),
            ("tau_qi", a.tau_qi, d.tau_qi),
            ("tau_qo", a.tau_qo, d.tau_qo),
            ("fspac_A", a.fspac_a, d.fspac_a),
            ("fspac_M", a.fspac_m, d.fspac_m),
            ("fspac_D", a.fspac_d, d.fspac_d),
            ("tau_f", a.tau_f, d.tau_f),
            ("tau_v", a.tau_v, d.tau_v),
            ("tau_max", a.tau_max, d.tau_max),
            ("Ts", a.ts, d.ts),
        ]
        .into_iter()
        .filter(|(_, x, y)| x != y)
        .collect()
    }
}

/// The stability-map grid of the analytic shading and the co-simulated sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct MapGrid {
    /// `J/J_n` range of the plot (log axis).
    pub j_range: (f64, f64),
    /// Cells along `J/J_n` of the analytic shading.
    pub j_cells: usize,
    /// `B/B_n` range of the plot (log axis).
    pub b_range: (f64, f64),
    /// Cells along `B/B_n` of the analytic shading.
    pub b_cells: usize,
    /// `B/B_n` values at which the boundary lines are computed.
    pub b_lines: usize,
    /// `J/J_n` values co-simulated for the map, besides the 0.9x/1.1x confirmations of the
    /// boundaries; each at every value of [`MapGrid::cosim_b_ratios`].
    pub cosim_ratios: Vec<f64>,
    /// `B/B_n` values co-simulated for the map.
    pub cosim_b_ratios: Vec<f64>,
}

/// The frequency-response identification by co-simulation with an odd multisine.
#[derive(Debug, Clone, PartialEq)]
pub struct MultisineConfig {
    /// The multisine (its RMS is that of a sine of `compliance_amplitude`).
    pub spec: crate::multisine::MultisineSpec,
    /// Settling before the fit, in the slowest closed-loop time constants (at least).
    pub settle_time_constants: f64,
    /// Whole periods fitted after settling.
    pub periods: usize,
    /// Bounds on the rigid plant at every line: relative magnitude and phase in degrees,
    /// against the sampled-loop analysis.
    pub tolerance: (f64, f64),
    /// Also run it on the two-inertia plant (the best linear approximation).
    pub two_inertia: bool,
}

/// Everything the pipeline runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Compliance experiment: controllers.
    pub compliance_controllers: Vec<QMode>,
    /// Compliance experiment: frequencies of `tau_ext`, Hz.
    pub compliance_freqs: Vec<f64>,
    /// Amplitude of `tau_ext`, N m.
    pub compliance_amplitude: f64,
    /// Also run the compliance experiment on the two-inertia plant.
    pub nonlinear: bool,
    /// Also run it on the two-inertia plant without friction, without backlash and without
    /// both, to attribute its departure from the linear analysis.
    pub attribution: bool,
    /// Tracking experiment: frequencies of `theta_ref`, Hz.
    pub tracking_freqs: Vec<f64>,
    /// Amplitude of `theta_ref`, rad.
    pub tracking_amplitude: f64,
    /// Tracking experiment: plant inertias `J/J_n`.
    pub tracking_inertia_ratios: Vec<f64>,
    /// Settling time before the sine fit, s.
    pub settle: f64,
    /// Shortest fit window, s; the window is the smallest whole number of periods not
    /// shorter than this.
    pub fit_min: f64,
    /// Controllers of the robust-stability experiment.
    pub stability_controllers: Vec<QMode>,
    /// Master algorithms of the robust-stability experiment.
    pub stability_algorithms: Vec<LoopDelay>,
    /// Length of a stability run, s (FSIC-MATH section 6: 60 s).
    pub stability_stop: f64,
    /// Initial angle offset `theta0` of a stability run, rad.
    pub stability_offset: f64,
    /// Stability map.
    pub map: MapGrid,
    /// Run the 0.9x/1.1x boundary confirmations (and the map's co-simulated points).
    pub stability_runs: bool,
    /// The frequency-response identification, if run.
    pub multisine: Option<MultisineConfig>,
    /// Parallel co-simulation workers.
    pub workers: usize,
    /// Show progress bars.
    pub progress: bool,
    /// Keep every raw harness result file under `<out>/runs/`.
    pub keep_runs: bool,
    /// Draw the SVG plots.
    pub plots: bool,
}

impl Config {
    /// The paper's experiments (FSIC-MATH section 6).
    pub fn paper() -> Config {
        Config {
            compliance_controllers: QMode::ALL.to_vec(),
            compliance_freqs: vec![0.1, 0.4, 0.7, 1.0, 2.0],
            compliance_amplitude: 0.5,
            nonlinear: true,
            attribution: true,
            tracking_freqs: vec![0.1, 0.4, 0.7, 1.0],
            tracking_amplitude: 0.5,
            tracking_inertia_ratios: vec![1.0, 2.0],
            settle: 5.0,
            fit_min: 5.0,
            stability_controllers: FIGURES.to_vec(),
            stability_algorithms: vec![LoopDelay::GaussSeidel, LoopDelay::Jacobi],
            stability_stop: 60.0,
            stability_offset: 0.01,
            map: MapGrid {
                j_range: (0.01, 100.0),
                j_cells: 80,
                b_range: (0.25, 4.0),
                b_cells: 24,
                b_lines: 13,
                cosim_ratios: log_space(0.02, 100.0, 6),
                cosim_b_ratios: log_space(0.25, 4.0, 5),
            },
            stability_runs: true,
            multisine: Some(MultisineConfig {
                spec: crate::multisine::MultisineSpec {
                    period: 100.0,
                    band: (0.05, 10.0),
                    lines: 30,
                    sine_amplitude: 0.5,
                    crest_target: 3.0,
                    design_samples: 20_000,
                    iterations: 200,
                },
                settle_time_constants: 10.0,
                periods: 1,
                tolerance: (0.005, 0.5),
                two_inertia: true,
            }),
            workers: 2,
            progress: true,
            keep_runs: false,
            plots: true,
        }
    }

    /// Checks the grid for values the pipeline cannot use.
    pub fn validate(&self) -> Result<(), PaperError> {
        let bad = |m: String| Err(PaperError::Config(m));
        let positive = |name: &str, v: f64| -> Result<(), PaperError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                bad(format!("{name} = {v} must be positive and finite"))
            }
        };
        for &f in self.compliance_freqs.iter().chain(&self.tracking_freqs) {
            positive("frequency", f)?;
            if f >= 50.0 {
                return bad(format!(
                    "frequency {f} Hz is too high for a 1 kHz loop and a sine fit"
                ));
            }
        }
        for &r in self
            .tracking_inertia_ratios
            .iter()
            .chain(&self.map.cosim_ratios)
            .chain(&self.map.cosim_b_ratios)
        {
            positive("J/J_n and B/B_n", r)?;
        }
        if let Some(m) = &self.multisine {
            let s = &m.spec;
            positive("multisine period", s.period)?;
            positive("multisine crest_target", s.crest_target)?;
            if !(s.band.0 > 0.0 && s.band.1 > s.band.0 && s.band.1 < 50.0) {
                return bad(format!(
                    "multisine band {:?} must be increasing, positive and below 50 Hz",
                    s.band
                ));
            }
            if s.lines == 0 || m.periods == 0 || s.design_samples < 16 {
                return bad("the multisine needs lines, periods and design samples".into());
            }
            if s.period * s.band.0 < 1.0 {
                return bad(format!(
                    "multisine band starts below the first line 1/T = {} Hz",
                    1.0 / s.period
                ));
            }
        }
        positive("compliance_amplitude", self.compliance_amplitude)?;
        positive("tracking_amplitude", self.tracking_amplitude)?;
        positive("settle", self.settle)?;
        positive("fit_min", self.fit_min)?;
        positive("stability_offset", self.stability_offset)?;
        if !(self.stability_stop.is_finite() && self.stability_stop > 5.0) {
            return bad(format!(
                "stability_stop = {} must exceed the 5 s envelope window",
                self.stability_stop
            ));
        }
        if self.workers == 0 {
            return bad("workers must be at least 1".into());
        }
        let m = &self.map;
        for (name, (lo, hi)) in [("j_range", m.j_range), ("b_range", m.b_range)] {
            if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
                return bad(format!(
                    "map {name} = ({lo}, {hi}) must be positive and increasing"
                ));
            }
        }
        if m.j_cells < 2 || m.b_cells < 1 || m.b_lines < 2 {
            return bad("the map needs at least 2 J cells, 1 B cell and 2 B lines".into());
        }
        Ok(())
    }
}

/// `n` points from `lo` to `hi` evenly spaced on a log axis (both ends included).
pub fn log_space(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![lo],
        _ => (0..n)
            .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controllers_map_to_the_fmu_and_the_analysis() {
        let keys: Vec<&str> = QMode::ALL.iter().map(|c| c.key()).collect();
        assert_eq!(keys, ["pd", "conventional", "fsic", "fspac"]);
        let values: Vec<i32> = QMode::ALL.iter().map(|c| c.code()).collect();
        assert_eq!(values, [0, 1, 2, 3]);
        let p = QMode::Conventional.params(false);
        assert_eq!(p.q_mode, QMode::Conventional);
        assert!(!p.feedforward);
        assert_eq!(p.kp, ControllerParams::DEFAULT.kp);
    }

    #[test]
    fn the_paper_grid_is_valid_and_bad_grids_are_named() {
        Config::paper().validate().unwrap();
        let mut c = Config::paper();
        c.compliance_freqs.push(-1.0);
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("frequency = -1"), "{e}");
        let mut c = Config::paper();
        c.stability_stop = 4.0;
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("stability_stop"));
        let mut c = Config::paper();
        c.workers = 0;
        assert!(c.validate().unwrap_err().to_string().contains("workers"));
        let mut c = Config::paper();
        c.map.b_range = (2.0, 1.0);
        assert!(c.validate().unwrap_err().to_string().contains("b_range"));
    }

    #[test]
    fn log_space_ends_and_ratio() {
        let v = log_space(0.01, 100.0, 5);
        assert_eq!(v.len(), 5);
        assert!((v[0] - 0.01).abs() < 1e-15 && (v[4] - 100.0).abs() < 1e-9);
        assert!((v[2] - 1.0).abs() < 1e-12);
        assert!(log_space(1.0, 2.0, 0).is_empty());
        assert_eq!(log_space(3.0, 9.0, 1), vec![3.0]);
    }

    #[test]
    fn missing_fmus_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let e = Fmus::in_dir(dir.path()).unwrap_err();
        assert!(e.to_string().contains("fsic_controller.fmu"), "{e}");
        std::fs::write(dir.path().join("fsic_controller.fmu"), b"x").unwrap();
        let e = Fmus::in_dir(dir.path()).unwrap_err();
        assert!(e.to_string().contains("joint_plant.fmu"), "{e}");
    }
}
