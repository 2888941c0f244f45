//! The three experiments of FSIC-MATH section 6 as co-simulation cases, and what is measured
//! from each run.
//!
//! - Compliance: `theta_ref = 0`, `tau_ext = A sin(2 pi f t)`; the amplitude of `theta` (and of
//!   `theta_link` on the two-inertia plant) over `A` by a sine fit over whole periods after
//!   settling.
//! - Tracking: `tau_ext = 0`, `theta_ref = A sin(2 pi f t)`; amplitude ratio and phase of
//!   `theta` against the reference, and the RMS of `e = theta_ref - theta` over the same window.
//! - Robust stability: 60 s from `theta0 = offset` with nothing driving the loop. Stable if the
//!   envelope `max |theta|` over the last 5 s is below `0.1 offset`; unstable if `|theta|`
//!   exceeds `10 offset`, `saturated` becomes true, or the run ends early (or fails); neither
//!   is reported as undecided rather than forced either way. The saturation test is what sees
//!   an unstable lower boundary: the clamp turns the growing mode into a bounded limit cycle
//!   within a fraction of a second.
//!
//! Everything is measured with `measure` on the in-memory recording: the amplitude
//! ratio and phase with [`Compliance`] (which fits the recorded input column too, shifted by
//! one row, so the cases record `plant.tau_ext` and `controller.theta_ref`), the tracking
//! error with [`RmsError`] over a derived column, and the verdict with [`Stability`].
//!
//! The tracking error is `theta_ref(t) - theta(t)` with the reference evaluated from its
//! formula at the row times, because a row at `t_k` holds `theta_k` while the controller's
//! input columns still hold the samples of the step before; the sampled-loop analysis relates
//! exactly these sequences.

use fsic::analysis::LoopDelay;
use fsic::QMode;
use measure::{
    self as metrics, Compliance, MetricError, Recorded, RmsError, Rows, RunEnd, Stability,
    Thresholds, Window,
};
use param_table::vocabulary::PlantModel;

use crate::cases::{algorithm_name, Config, ControllerCase, PlantDefaults};
use crate::cosim::{Case, Param, Stimulus, STEP};
use crate::error::PaperError;
use crate::fit::SineFit;

pub use measure::Verdict;

/// Rows kept for the plots: one every this many steps (10 ms).
pub const DECIMATE: usize = 10;

/// Which plant a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PlantKind {
    /// The rigid linear model `J = J_n`, `B = B_n`.
    Rigid,
    /// The two-inertia belt drive with friction and backlash (its defaults).
    TwoInertia,
    /// The two-inertia plant without Coulomb and static friction (`Fc_m = Fc_l = 0`).
    NoFriction,
    /// The two-inertia plant without backlash (`backlash = 0`).
    NoBacklash,
    /// The two-inertia plant without either.
    NoFrictionNoBacklash,
}

impl PlantKind {
    /// The two-inertia variants that take one nonlinearity out at a time, to attribute the
    /// departure from the linear analysis.
    pub const ATTRIBUTION: [PlantKind; 3] = [
        PlantKind::NoFriction,
        PlantKind::NoBacklash,
        PlantKind::NoFrictionNoBacklash,
    ];

    /// The plant FMU's model this plant runs.
    pub fn plant_model(self) -> PlantModel {
        match self {
            PlantKind::Rigid => PlantModel::RigidLinear,
            _ => PlantModel::TwoInertia,
        }
    }

    /// What this plant takes out of its model's defaults, in file names and in prose.
    fn without(self) -> Option<(&'static str, &'static str)> {
        match self {
            PlantKind::Rigid | PlantKind::TwoInertia => None,
            PlantKind::NoFriction => Some(("_no_friction", " without friction")),
            PlantKind::NoBacklash => Some(("_no_backlash", " without backlash")),
            PlantKind::NoFrictionNoBacklash => {
                Some(("_no_friction_no_backlash", " without friction and backlash"))
            }
        }
    }

    /// Name in files and tables: the model's name, then what is taken out.
    pub fn key(self) -> String {
        let without = self.without().map_or("", |(key, _)| key);
        format!("{}{without}", self.plant_model().name())
    }

    /// Name in the report: the model's label, then what is taken out.
    pub fn label(self) -> String {
        let without = self.without().map_or("", |(_, label)| label);
        format!("{}{without}", self.plant_model().label())
    }

    /// The link's static friction `Fs_ratio Fc_l` of this plant, N m (0 without friction and
    /// on the rigid plant).
    pub fn link_static_friction(self, d: &PlantDefaults) -> f64 {
        match self {
            PlantKind::Rigid | PlantKind::NoFriction | PlantKind::NoFrictionNoBacklash => 0.0,
            PlantKind::TwoInertia | PlantKind::NoBacklash => d.fs_ratio * d.fc_l,
        }
    }

    /// The plant FMU's Integer parameter `model`: 0 = rigid linear, 1 = two-inertia.
    pub fn model(self) -> (&'static str, Param) {
        let model = self.plant_model();
        ("model", Param::mode(model.code(), model.label()))
    }

    /// The plant FMU's parameters (besides its defaults).
    pub fn params(self) -> Vec<(&'static str, Param)> {
        let p = QMode::ImpedanceShaping.params(true);
        let no_friction = [("Fc_m", Param::real(0.0)), ("Fc_l", Param::real(0.0))];
        let no_backlash = [("backlash", Param::real(0.0))];
        let mut v = vec![self.model()];
        match self {
            PlantKind::Rigid => {
                v.push(("J", Param::real(p.jn)));
                v.push(("B", Param::real(p.bn)));
            }
            PlantKind::TwoInertia => {}
            PlantKind::NoFriction => v.extend(no_friction),
            PlantKind::NoBacklash => v.extend(no_backlash),
            PlantKind::NoFrictionNoBacklash => {
                v.extend(no_friction);
                v.extend(no_backlash);
            }
        }
        v
    }
}

/// The controller FMU's Integer parameter `q_mode` for this controller.
fn q_mode(controller: QMode) -> (&'static str, Param) {
    ("q_mode", Param::mode(controller.code(), controller.label()))
}

/// Text of a number for a file name: `0.4` -> `0p4`.
pub fn tag(x: f64) -> String {
    format!("{x}").replace('.', "p").replace('-', "m")
}

/// The fit window `[start, stop)` and the stop time of a sine experiment at `f`: the smallest
/// number of whole periods that lasts at least `fit_min` and also spans a whole number of
/// steps (so that the samples cover each phase of the sine equally, which the RMS of the error
/// needs; 0.7 Hz takes 7 periods = 10 s), or, if none within 64 periods does, the smallest
/// number of periods lasting `fit_min`.
pub fn window(config: &Config, f: f64) -> (f64, f64) {
    let first = (config.fit_min * f - 1e-9).ceil().max(1.0);
    let whole_steps = |n: f64| {
        let steps = n / (f * STEP);
        (steps - steps.round()).abs() < 1e-6
    };
    let periods = (0..64)
        .map(|k| first + k as f64)
        .find(|&n| whole_steps(n))
        .unwrap_or(first);
    (config.settle, config.settle + periods / f)
}

/// A down-sampled copy of some columns, for the plots and their CSV files.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Times.
    pub time: Vec<f64>,
    /// `(name, values)`.
    pub columns: Vec<(String, Vec<f64>)>,
}

impl Series {
    fn of(time: &[f64], columns: Vec<(String, Vec<f64>)>) -> Series {
        let pick = |v: &[f64]| v.iter().step_by(DECIMATE).copied().collect::<Vec<_>>();
        Series {
            time: pick(time),
            columns: columns.into_iter().map(|(n, v)| (n, pick(&v))).collect(),
        }
    }

    /// A column by name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }
}

fn column<'r>(run: &'r dyn Recorded, case: &str, name: &str) -> Result<&'r [f64], PaperError> {
    run.column(name).ok_or_else(|| PaperError::Fit {
        case: case.to_string(),
        signal: name.to_string(),
        message: "not recorded".into(),
    })
}

fn metric_error(case: &Case, signal: &str, e: MetricError) -> PaperError {
    PaperError::Fit {
        case: case.id.clone(),
        signal: signal.to_string(),
        message: e.to_string(),
    }
}

/// A completed run, or the error that names how it ended.
fn finished(run: &dyn Recorded, case: &Case) -> Result<(), PaperError> {
    let message = match run.end() {
        RunEnd::Completed => return Ok(()),
        RunEnd::Early { reason } => format!(
            "the run ended early at t = {} ({reason})",
            run.time().last().copied().unwrap_or(0.0)
        ),
        RunEnd::Failed { message } => format!("the run failed: {message}"),
    };
    Err(PaperError::Fit {
        case: case.id.clone(),
        signal: "plant.theta".into(),
        message,
    })
}

/// The steady-state response of `output` to the sine `input` at `f`.
fn compliance(
    run: &dyn Recorded,
    case: &Case,
    output: &str,
    input: &str,
    f: f64,
    settle: f64,
) -> Result<metrics::ComplianceValue, PaperError> {
    Compliance {
        output: output.into(),
        input: input.into(),
        f,
        settle,
    }
    .evaluate(run)
    .map_err(|e| metric_error(case, output, e))
}

fn any_saturated(run: &dyn Recorded, case: &Case) -> Result<Option<f64>, PaperError> {
    let s = column(run, &case.id, "controller.saturated")?;
    Ok(run
        .time()
        .iter()
        .zip(s)
        .find(|(_, &v)| v != 0.0)
        .map(|(&t, _)| t))
}

/// A compliance run.
#[derive(Debug, Clone, PartialEq)]
pub struct ComplianceSpec {
    /// Controller.
    pub controller: QMode,
    /// Plant.
    pub plant: PlantKind,
    /// Frequency of `tau_ext`, Hz.
    pub freq: f64,
}

/// What a compliance run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct ComplianceRun {
    /// What was run.
    pub spec: ComplianceSpec,
    /// Fit of `theta` (amplitude in rad).
    pub theta: SineFit,
    /// Fit of `theta_link`.
    pub theta_link: SineFit,
    /// `|theta|/|tau_ext|`, rad/(N m).
    pub compliance: f64,
    /// `|theta_link|/|tau_ext|`, rad/(N m).
    pub compliance_link: f64,
    /// First time `saturated` was true.
    pub saturated_at: Option<f64>,
    /// On a two-inertia plant: the belt and the friction, measured over the fit window.
    pub belt: Option<BeltMeasure>,
    /// Down-sampled `theta`, `theta_link`, `tau_ext`.
    pub series: Series,
}

/// What a two-inertia compliance run measured of the belt and of the link's friction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeltMeasure {
    /// Sine fit of the gap `theta - theta_link`, rad.
    pub gap: SineFit,
    /// Sine fit of the belt's stretch `tau_belt / k_belt`, rad.
    pub stretch: SineFit,
    /// Fraction of the fit window in which the link is stuck
    /// ([`crate::findings::stuck_fraction`]).
    pub stuck_fraction: f64,
}

/// The case of a compliance run.
pub fn compliance_case(config: &Config, spec: &ComplianceSpec) -> Case {
    let (_, stop) = window(config, spec.freq);
    let plant = spec.plant.params();
    Case {
        id: format!(
            "compliance_{}_{}_{}hz",
            spec.plant.key(),
            spec.controller.key(),
            tag(spec.freq)
        ),
        algorithm: LoopDelay::GaussSeidel,
        stop,
        controller: vec![q_mode(spec.controller)],
        plant,
        theta_ref: Stimulus::Constant(0.0),
        tau_ext: Stimulus::Sine {
            amplitude: config.compliance_amplitude,
            frequency: spec.freq,
        },
        record: {
            let mut r = vec![
                "plant.theta",
                "plant.theta_link",
                "plant.tau_ext",
                "controller.tau",
                "controller.d_hat",
                "controller.saturated",
            ];
            if spec.plant != PlantKind::Rigid {
                r.extend(["plant.omega_link", "plant.tau_belt"]);
            }
            r
        },
    }
}

/// Measures a compliance run: [`Compliance`] of `theta` and of `theta_link` against the
/// recorded `tau_ext`; on a two-inertia plant also the [`BeltMeasure`], with the plant's
/// friction and belt parameters `plant`.
pub fn measure_compliance(
    config: &Config,
    spec: &ComplianceSpec,
    case: &Case,
    run: &dyn Recorded,
    plant: Option<&PlantDefaults>,
) -> Result<ComplianceRun, PaperError> {
    finished(run, case)?;
    let (settle, _) = window(config, spec.freq);
    let theta = compliance(run, case, "plant.theta", "plant.tau_ext", spec.freq, settle)?;
    let theta_link = compliance(
        run,
        case,
        "plant.theta_link",
        "plant.tau_ext",
        spec.freq,
        settle,
    )?;
    let time = run.time();
    let belt = match (spec.plant, plant) {
        (PlantKind::Rigid, _) | (_, None) => None,
        (kind, Some(d)) => Some(measure_belt(run, case, kind, d, spec.freq, settle)?),
    };
    let tau_ext: Vec<f64> = time.iter().map(|&t| case.tau_ext.value(t)).collect();
    let series = Series::of(
        time,
        vec![
            (
                "theta".into(),
                column(run, &case.id, "plant.theta")?.to_vec(),
            ),
            (
                "theta_link".into(),
                column(run, &case.id, "plant.theta_link")?.to_vec(),
            ),
            ("tau_ext".into(), tau_ext),
        ],
    );
    Ok(ComplianceRun {
        spec: spec.clone(),
        compliance: theta.amplitude,
        compliance_link: theta_link.amplitude,
        theta: theta.output,
        theta_link: theta_link.output,
        saturated_at: any_saturated(run, case)?,
        belt,
        series,
    })
}

/// The gap `theta - theta_link`, the belt's stretch `tau_belt/k` and the stuck fraction of
/// the link over the fit window from `settle`.
fn measure_belt(
    run: &dyn Recorded,
    case: &Case,
    kind: PlantKind,
    d: &PlantDefaults,
    f: f64,
    settle: f64,
) -> Result<BeltMeasure, PaperError> {
    let time = run.time();
    let end = Compliance {
        output: String::new(),
        input: String::new(),
        f,
        settle,
    }
    .window(time.last().copied().unwrap_or(0.0))
    .map_err(|e| metric_error(case, "plant.theta", e))?;
    let theta = column(run, &case.id, "plant.theta")?;
    let link = column(run, &case.id, "plant.theta_link")?;
    let omega = column(run, &case.id, "plant.omega_link")?;
    let belt = column(run, &case.id, "plant.tau_belt")?;
    let tau_ext = column(run, &case.id, "plant.tau_ext")?;
    let gap: Vec<f64> = theta.iter().zip(link).map(|(a, b)| a - b).collect();
    let stretch: Vec<f64> = belt.iter().map(|t| t / d.k_belt).collect();
    let fit = |v: &[f64], name: &str| {
        crate::fit::fit_sine(time, v, f, end.0, end.1).map_err(|e| PaperError::Fit {
            case: case.id.clone(),
            signal: name.to_string(),
            message: e.to_string(),
        })
    };
    // Row i holds the state at t_i and the external torque applied over the step to t_i.
    let inside: Vec<usize> = (0..time.len())
        .filter(|&i| time[i] >= end.0 - 1e-9 && time[i] < end.1 - 1e-9)
        .collect();
    let w: Vec<f64> = inside.iter().map(|&i| omega[i]).collect();
    let net: Vec<f64> = inside.iter().map(|&i| belt[i] + tau_ext[i]).collect();
    Ok(BeltMeasure {
        gap: fit(&gap, "theta - theta_link")?,
        stretch: fit(&stretch, "tau_belt/k_belt")?,
        stuck_fraction: crate::findings::stuck_fraction(
            &w,
            &net,
            d.eps,
            kind.link_static_friction(d),
        ),
    })
}

/// A tracking run (FSIC).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingSpec {
    /// With the feedforward `F`.
    pub feedforward: bool,
    /// Plant inertia over `J_n`.
    pub j_ratio: f64,
    /// Frequency of `theta_ref`, Hz.
    pub freq: f64,
}

/// What a tracking run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackingRun {
    /// What was run.
    pub spec: TrackingSpec,
    /// Fit of `theta`.
    pub theta: SineFit,
    /// `|theta|/|theta_ref|`.
    pub ratio: f64,
    /// Phase of `theta` against `theta_ref`, degrees.
    pub phase_deg: f64,
    /// RMS of `theta_ref - theta` over the fit window, rad.
    pub rms_error: f64,
    /// First time `saturated` was true.
    pub saturated_at: Option<f64>,
    /// Down-sampled `theta_ref`, `theta`, `error`.
    pub series: Series,
}

/// The case of a tracking run.
pub fn tracking_case(config: &Config, spec: &TrackingSpec) -> Case {
    let (_, stop) = window(config, spec.freq);
    let p = QMode::ImpedanceShaping.params(spec.feedforward);
    Case {
        id: format!(
            "tracking_j{}_{}_{}hz",
            tag(spec.j_ratio),
            if spec.feedforward { "ff" } else { "noff" },
            tag(spec.freq)
        ),
        algorithm: LoopDelay::GaussSeidel,
        stop,
        controller: vec![
            q_mode(QMode::ImpedanceShaping),
            ("feedforward", Param::boolean(spec.feedforward)),
        ],
        plant: vec![
            PlantKind::Rigid.model(),
            ("J", Param::real(spec.j_ratio * p.jn)),
            ("B", Param::real(p.bn)),
        ],
        theta_ref: Stimulus::Sine {
            amplitude: config.tracking_amplitude,
            frequency: spec.freq,
        },
        tau_ext: Stimulus::Constant(0.0),
        record: vec![
            "plant.theta",
            "controller.theta_ref",
            "controller.tau",
            "controller.u_ff",
            "controller.saturated",
        ],
    }
}

/// Measures a tracking run: [`Compliance`] of `theta` against the recorded `theta_ref`, and
/// [`RmsError`] of `e = theta_ref(t) - theta(t)` at the row times over the fit window.
pub fn measure_tracking(
    config: &Config,
    spec: &TrackingSpec,
    case: &Case,
    run: &dyn Recorded,
) -> Result<TrackingRun, PaperError> {
    finished(run, case)?;
    let w = window(config, spec.freq);
    let response = compliance(
        run,
        case,
        "plant.theta",
        "controller.theta_ref",
        spec.freq,
        w.0,
    )?;
    let th = column(run, &case.id, "plant.theta")?;
    let time = run.time();
    let reference: Vec<f64> = time.iter().map(|&t| case.theta_ref.value(t)).collect();
    let error: Vec<f64> = reference.iter().zip(th).map(|(r, y)| r - y).collect();
    let derived = Rows {
        time: time.to_vec(),
        columns: vec![("error".into(), error)],
        ended: None,
    };
    let rms_error = RmsError {
        variable: "error".into(),
        window: Window {
            start: w.0,
            end: Some(w.1),
        },
    }
    .evaluate(&derived)
    .map_err(|e| metric_error(case, "error", e))?;
    let Rows { columns, .. } = derived;
    let error = columns
        .into_iter()
        .next()
        .map(|(_, v)| v)
        .unwrap_or_default();
    let series = Series::of(
        time,
        vec![
            ("theta_ref".into(), reference),
            ("theta".into(), th.to_vec()),
            ("error".into(), error),
        ],
    );
    Ok(TrackingRun {
        spec: spec.clone(),
        ratio: response.amplitude,
        phase_deg: response.phase_deg,
        theta: response.output,
        rms_error,
        saturated_at: any_saturated(run, case)?,
        series,
    })
}

/// Why a stability run is made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StabilityRole {
    /// Confirms an analytic boundary from one side: `J/J_n = factor * bound`.
    Boundary {
        /// The upper or the lower boundary.
        upper: bool,
        /// The analytic boundary, `J/J_n`.
        bound: f64,
        /// 0.9 or 1.1.
        factor: f64,
    },
    /// A point of the co-simulated stability map.
    Map,
}

/// A stability run.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilitySpec {
    /// Controller.
    pub controller: QMode,
    /// Master algorithm.
    pub algorithm: LoopDelay,
    /// Plant inertia over `J_n`.
    pub j_ratio: f64,
    /// Plant viscous friction over `B_n`.
    pub b_ratio: f64,
    /// Why.
    pub role: StabilityRole,
    /// The sampled-loop analysis says stable.
    pub expected_stable: bool,
}

impl StabilitySpec {
    /// What the sampled-loop analysis says, in words: `stable` or `unstable`.
    pub fn expected_word(&self) -> &'static str {
        if self.expected_stable {
            "stable"
        } else {
            "unstable"
        }
    }
}

/// What a stability run showed.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityRun {
    /// What was run.
    pub spec: StabilitySpec,
    /// The verdict.
    pub verdict: Verdict,
    /// Why, in words (the first event that decided it).
    pub reason: String,
    /// `max |theta|` over the run.
    pub max_abs: f64,
    /// `max |theta|` over the last 5 s.
    pub tail_envelope: f64,
    /// First time `saturated` was true.
    pub saturated_at: Option<f64>,
    /// Last recorded time.
    pub end_time: f64,
}

impl StabilityRun {
    /// The verdict is the analysis's.
    pub fn agrees(&self) -> bool {
        match self.verdict {
            Verdict::Stable => self.spec.expected_stable,
            Verdict::Unstable => !self.spec.expected_stable,
            Verdict::Undecided => false,
        }
    }
}

/// The case of a stability run.
pub fn stability_case(config: &Config, spec: &StabilitySpec) -> Case {
    let p = spec.controller.params(true);
    let role = match spec.role {
        StabilityRole::Boundary { upper, factor, .. } => {
            format!("{}{}", if upper { "upper" } else { "lower" }, tag(factor))
        }
        StabilityRole::Map => "map".to_string(),
    };
    let b = if spec.b_ratio == 1.0 {
        String::new()
    } else {
        format!("_b{}", tag((spec.b_ratio * 1e6).round() / 1e6))
    };
    Case {
        id: format!(
            "stability_{}_{}_{}_j{}{b}",
            algorithm_name(spec.algorithm),
            spec.controller.key(),
            role,
            tag((spec.j_ratio * 1e6).round() / 1e6)
        ),
        algorithm: spec.algorithm,
        stop: config.stability_stop,
        controller: vec![q_mode(spec.controller)],
        plant: vec![
            PlantKind::Rigid.model(),
            ("J", Param::real(spec.j_ratio * p.jn)),
            ("B", Param::real(spec.b_ratio * p.bn)),
            ("theta0", Param::real(config.stability_offset)),
        ],
        theta_ref: Stimulus::Constant(0.0),
        tau_ext: Stimulus::Constant(0.0),
        record: vec!["plant.theta", "controller.saturated"],
    }
}

/// The criterion of FSIC-MATH section 6 as the harness's [`Stability`] metric: `plant.theta`
/// from the offset, 10x the offset unstable, a tail envelope over the last 5 s below 0.1x the
/// offset stable, `controller.saturated` unstable, an early end or a failure unstable.
pub fn stability_metric(config: &Config) -> Stability {
    Stability {
        variable: "plant.theta".into(),
        offset: config.stability_offset,
        window: 5.0,
        thresholds: Thresholds::default(),
        saturation: Some("controller.saturated".into()),
    }
}

/// Applies the criterion to a stability run.
pub fn judge_stability(
    config: &Config,
    spec: &StabilitySpec,
    case: &Case,
    run: &dyn Recorded,
) -> Result<StabilityRun, PaperError> {
    let v = stability_metric(config)
        .evaluate(run)
        .map_err(|e| metric_error(case, "plant.theta", e))?;
    Ok(StabilityRun {
        spec: spec.clone(),
        verdict: v.verdict,
        reason: v.reason,
        max_abs: v.max_abs,
        tail_envelope: v.envelope,
        saturated_at: v.saturated_at,
        end_time: v.end_time,
    })
}

/// A frequency-response identification run: one controller on one plant under the multisine.
#[derive(Debug, Clone, PartialEq)]
pub struct MultisineSpec {
    /// Controller.
    pub controller: QMode,
    /// Plant (rigid or two-inertia).
    pub plant: PlantKind,
}

/// What a multisine run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct MultisineRun {
    /// What was run.
    pub spec: MultisineSpec,
    /// The response `theta/tau_ext` at each excited line and the distortion.
    pub estimate: crate::multisine::Estimate,
    /// First time `saturated` was true.
    pub saturated_at: Option<f64>,
}

/// The case of a multisine run: `tau_ext` is the multisine, settled for `settle` s, then
/// `periods` whole periods.
pub fn multisine_case(
    spec: &MultisineSpec,
    ms: &std::sync::Arc<crate::multisine::Multisine>,
    settle: f64,
    periods: usize,
) -> Case {
    Case {
        id: format!("multisine_{}_{}", spec.plant.key(), spec.controller.key()),
        algorithm: LoopDelay::GaussSeidel,
        stop: settle + periods as f64 * ms.period,
        controller: vec![q_mode(spec.controller)],
        plant: spec.plant.params(),
        theta_ref: Stimulus::Constant(0.0),
        tau_ext: Stimulus::Multisine(ms.clone()),
        record: vec!["plant.theta", "controller.saturated"],
    }
}

/// Measures a multisine run: the response of `theta` to `tau_ext` (evaluated at the row
/// times: the samples the plant received) over the whole periods after `settle`.
pub fn measure_multisine(
    spec: &MultisineSpec,
    case: &Case,
    ms: &crate::multisine::Multisine,
    settle: f64,
    periods: usize,
    run: &dyn Recorded,
) -> Result<MultisineRun, PaperError> {
    finished(run, case)?;
    let time = run.time();
    let theta = column(run, &case.id, "plant.theta")?;
    let u = case.tau_ext.values(time);
    let estimate = crate::multisine::estimate(ms, time, theta, &u, settle, STEP, periods).map_err(
        |message| PaperError::Fit {
            case: case.id.clone(),
            signal: "plant.theta".into(),
            message,
        },
    )?;
    Ok(MultisineRun {
        spec: spec.clone(),
        estimate,
        saturated_at: any_saturated(run, case)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(stop: f64, theta: impl Fn(f64) -> f64, saturated_from: Option<f64>) -> Rows {
        let n = (stop / STEP).round() as usize;
        let time: Vec<f64> = (0..=n).map(|k| k as f64 * STEP).collect();
        let th = time.iter().map(|&t| theta(t)).collect();
        let sat = time
            .iter()
            .map(|&t| f64::from(u8::from(saturated_from.is_some_and(|s| t >= s))))
            .collect();
        Rows {
            time,
            columns: vec![
                ("plant.theta".into(), th),
                ("controller.saturated".into(), sat),
            ],
            ended: None,
        }
    }

    fn spec(expected_stable: bool) -> StabilitySpec {
        StabilitySpec {
            controller: QMode::ImpedanceShaping,
            algorithm: LoopDelay::GaussSeidel,
            j_ratio: 1.0,
            b_ratio: 1.0,
            role: StabilityRole::Map,
            expected_stable,
        }
    }

    #[test]
    fn the_stability_criterion() {
        let config = Config {
            stability_stop: 20.0,
            ..Config::paper()
        };
        let case = stability_case(&config, &spec(true));
        assert_eq!(case.stop, 20.0);
        let judge = |t: Rows| judge_stability(&config, &spec(true), &case, &t).unwrap();
        // Decaying from the offset: stable.
        let r = judge(trace(20.0, |t| 0.01 * (-t).exp(), None));
        assert_eq!(r.verdict, Verdict::Stable, "{r:?}");
        assert!(r.agrees());
        // A slow decay that is still at 0.2x the offset at the end: undecided.
        let r = judge(trace(20.0, |t| 0.01 * (-t / 12.0).exp(), None));
        assert_eq!(r.verdict, Verdict::Undecided, "{r:?}");
        assert!(!r.agrees());
        // A limit cycle held by the clamp: unstable as soon as it saturates.
        let r = judge(trace(20.0, |t| 0.02 * (50.0 * t).sin(), Some(0.2)));
        assert_eq!(r.verdict, Verdict::Unstable);
        assert!(r.reason.contains("saturated at t = 0.200"), "{}", r.reason);
        // Growth past 10x the offset.
        let r = judge(trace(20.0, |t| 0.01 * (0.2 * t).exp(), None));
        assert_eq!(r.verdict, Verdict::Unstable);
        assert!(r.reason.contains("10x"), "{}", r.reason);
        // An early end (an FMU discarded a step and asked to terminate).
        let mut early = trace(12.0, |_| 0.0, None);
        early.ended = Some(Ok("plant discarded the step from t = 12".into()));
        let r = judge(early);
        assert_eq!(r.verdict, Verdict::Unstable);
        assert!(r.reason.contains("ended early"), "{}", r.reason);
        // A failed run.
        let mut failed = trace(3.0, |_| 0.0, None);
        failed.ended = Some(Err("plant: fmi2DoStep failed".into()));
        let r = judge_stability(&config, &spec(false), &case, &failed).unwrap();
        assert_eq!(r.verdict, Verdict::Unstable);
        assert!(
            r.agrees() && r.reason.contains("fmi2DoStep"),
            "{}",
            r.reason
        );
    }

    #[test]
    fn windows_hold_whole_periods() {
        let c = Config::paper();
        assert_eq!(window(&c, 0.1), (5.0, 15.0));
        assert_eq!(window(&c, 2.0), (5.0, 10.0));
        let (a, b) = window(&c, 0.7);
        assert!((b - a - 10.0).abs() < 1e-12, "{b}");
        // No whole number of steps within 64 periods: the shortest whole-period window.
        let (a, b) = window(&c, 0.3001);
        assert!((b - a - 2.0 / 0.3001).abs() < 1e-12, "{b}");
        assert_eq!(window(&c, 0.4), (5.0, 10.0));
    }

    #[test]
    fn case_names_and_parameters() {
        let c = Config::paper();
        let case = compliance_case(
            &c,
            &ComplianceSpec {
                controller: QMode::Conventional,
                plant: PlantKind::TwoInertia,
                freq: 0.4,
            },
        );
        assert_eq!(case.id, "compliance_two_inertia_conventional_0p4hz");
        let two_inertia = ("model", Param::mode(1, "two-inertia"));
        assert_eq!(case.plant, vec![two_inertia.clone()]);
        assert_eq!(
            case.controller,
            vec![("q_mode", Param::mode(1, "conventional DOB"))]
        );
        assert_eq!(
            PlantKind::NoFrictionNoBacklash.params(),
            vec![
                two_inertia,
                ("Fc_m", Param::real(0.0)),
                ("Fc_l", Param::real(0.0)),
                ("backlash", Param::real(0.0)),
            ]
        );
        assert_eq!(
            PlantKind::Rigid.params()[0],
            ("model", Param::mode(0, "rigid"))
        );
        let case = tracking_case(
            &c,
            &TrackingSpec {
                feedforward: false,
                j_ratio: 2.0,
                freq: 1.0,
            },
        );
        assert_eq!(case.id, "tracking_j2_noff_1hz");
        assert!(case.plant.contains(&("J", Param::real(2.0 * 0.00892))));
        assert!(case
            .controller
            .contains(&("feedforward", Param::boolean(false))));
        let s = StabilitySpec {
            role: StabilityRole::Boundary {
                upper: false,
                bound: 0.0514,
                factor: 0.9,
            },
            j_ratio: 0.9 * 0.0514,
            ..spec(false)
        };
        let case = stability_case(&c, &s);
        assert_eq!(case.id, "stability_gauss-seidel_fsic_lower0p9_j0p04626");
        assert!(case.plant.contains(&("theta0", Param::real(0.01))));
        let s = StabilitySpec {
            b_ratio: 0.25,
            j_ratio: 0.02,
            ..spec(true)
        };
        let case = stability_case(&c, &s);
        assert_eq!(case.id, "stability_gauss-seidel_fsic_map_j0p02_b0p25");
        assert!(case.plant.contains(&("B", Param::real(0.25 * 0.0625))));
    }

    #[test]
    fn tags() {
        assert_eq!(tag(0.4), "0p4");
        assert_eq!(tag(2.0), "2");
        assert_eq!(tag(-1.5), "m1p5");
    }
}
