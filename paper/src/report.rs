//! The CSV files behind every table and figure, and `report.md`.
//!
//! The CSV files hold full precision (Rust's shortest round-trip formatting) so that any number
//! in the report can be recomputed from them; the report rounds for reading. Each table in the
//! report states the analytic value next to the co-simulated one and their difference, relative
//! for compliance (the 2 % requirement) and absolute for tracking (where the nominal error is
//! nearly zero and a relative difference would mean nothing).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use fsic::analysis::StabilityRange;
use fsic::QMode;

use crate::cases::{algorithm_name, Config, ControllerCase};
use crate::cosim::STEP;
use crate::error::PaperError;
use crate::experiments::{window, StabilityRole, StabilityRun, Verdict};
use crate::experiments::{ComplianceRun, PlantKind};
use crate::findings::{self, Cause, MapOutcome};
use crate::pipeline::{ComplianceRow, Results};

/// The tolerance of the linear compliance: co-simulated within 2 % of the analytic value.
pub const COMPLIANCE_TOLERANCE: f64 = 0.02;

/// `x` rounded to `n` significant digits (at least 1): `sig(1234.4, 2)` is "1200", and a
/// value that rounds up to the next power of ten keeps `n` digits (`sig(9.96, 2)` is "10").
pub fn sig(x: f64, n: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let n = n.max(1) as i32;
    let exponent = |v: f64| v.abs().log10().floor() as i32;
    let round_at = |digits: i32| {
        let scale = 10f64.powi(digits);
        (x * scale).round() / scale
    };
    let mut digits = n - 1 - exponent(x);
    let rounded = round_at(digits);
    if rounded != 0.0 && exponent(rounded) > exponent(x) {
        digits -= 1;
    }
    if digits >= 0 {
        format!("{:.*}", digits as usize, round_at(digits))
    } else {
        format!("{:.0}", round_at(digits))
    }
}

fn opt(x: Option<f64>) -> String {
    x.map(|v| v.to_string()).unwrap_or_default()
}

fn range_text(r: &StabilityRange, digits: usize) -> String {
    match (r.lower, r.upper) {
        (None, None) => "all J".into(),
        (Some(l), None) => format!("> {}", sig(l, digits)),
        (None, Some(u)) => format!("< {}", sig(u, digits)),
        (Some(l), Some(u)) => format!("{} .. {}", sig(l, digits), sig(u, digits)),
    }
}

struct Csv {
    path: PathBuf,
    writer: csv::Writer<std::fs::File>,
}

impl Csv {
    fn create(out: &Path, name: &str, header: &[&str]) -> Result<Csv, PaperError> {
        let path = out.join(name);
        let mut writer = csv::Writer::from_path(&path).map_err(|e| PaperError::csv(&path, e))?;
        writer
            .write_record(header)
            .map_err(|e| PaperError::csv(&path, e))?;
        Ok(Csv { path, writer })
    }

    fn row<I, S>(&mut self, cells: I) -> Result<(), PaperError>
    where
        I: IntoIterator<Item = S>,
        S: AsRef<[u8]>,
    {
        self.writer
            .write_record(cells)
            .map_err(|e| PaperError::csv(&self.path, e))
    }

    fn finish(mut self) -> Result<(), PaperError> {
        self.writer
            .flush()
            .map_err(|e| PaperError::io(&self.path, e))
    }
}

fn bode_csv(out: &Path, name: &str, curves: &[crate::analytic::Bode]) -> Result<(), PaperError> {
    let mut header = vec!["freq_hz".to_string()];
    for c in curves {
        header.push(format!("{} |H|", c.name));
        header.push(format!("{} phase_deg", c.name));
    }
    let header_refs: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut w = Csv::create(out, name, &header_refs)?;
    let n = curves.first().map(|c| c.freq.len()).unwrap_or(0);
    for i in 0..n {
        let mut row = vec![curves[0].freq[i].to_string()];
        for c in curves {
            row.push(c.mag[i].to_string());
            row.push(c.phase_deg[i].to_string());
        }
        w.row(&row)?;
    }
    w.finish()
}

fn stability_run_cells(r: &StabilityRun) -> Vec<String> {
    let (boundary, bound, factor) = match r.spec.role {
        StabilityRole::Boundary {
            upper,
            bound,
            factor,
        } => (
            if upper { "upper" } else { "lower" }.to_string(),
            bound.to_string(),
            factor.to_string(),
        ),
        StabilityRole::Map => ("map".into(), String::new(), String::new()),
    };
    vec![
        r.spec.controller.key().to_string(),
        algorithm_name(r.spec.algorithm).to_string(),
        boundary,
        bound,
        factor,
        r.spec.j_ratio.to_string(),
        if r.spec.expected_stable {
            "stable"
        } else {
            "unstable"
        }
        .to_string(),
        r.verdict.word().to_string(),
        r.agrees().to_string(),
        r.max_abs.to_string(),
        r.tail_envelope.to_string(),
        opt(r.saturated_at),
        r.end_time.to_string(),
        r.reason.clone(),
    ]
}

const STABILITY_RUN_HEADER: [&str; 14] = [
    "controller",
    "algorithm",
    "boundary",
    "analytic_bound_j_ratio",
    "factor",
    "j_ratio",
    "analytic",
    "cosim",
    "agrees",
    "max_abs_theta",
    "last_5s_envelope",
    "saturated_at",
    "end_time",
    "reason",
];

/// Writes the CSV files; returns their names.
pub fn write_tables(
    config: &Config,
    results: &Results,
    out: &Path,
) -> Result<Vec<PathBuf>, PaperError> {
    let mut files = Vec::new();
    let mut name = |n: &str| {
        files.push(PathBuf::from(n));
        n.to_string()
    };

    let mut w = Csv::create(
        out,
        &name("table1_compliance.csv"),
        &[
            "controller",
            "freq_hz",
            "analytic_continuous",
            "analytic_discrete",
            "cosim_rigid",
            "rel_diff_vs_discrete",
            "rel_diff_vs_continuous",
            "phase_analytic_discrete_deg",
            "phase_cosim_rigid_deg",
            "two_inertia_theta",
            "two_inertia_theta_link",
            "two_inertia_theta_over_rigid",
            "two_inertia_theta_distortion",
            "saturated",
        ],
    )?;
    for r in &results.compliance {
        let nl = r.nonlinear.as_ref();
        let saturated =
            r.linear.saturated_at.is_some() || nl.is_some_and(|n| n.saturated_at.is_some());
        w.row([
            r.controller.key().to_string(),
            r.freq.to_string(),
            r.analytic.continuous.mag.to_string(),
            r.analytic.discrete.mag.to_string(),
            r.linear.compliance.to_string(),
            r.rel_diff_discrete().to_string(),
            r.rel_diff_continuous().to_string(),
            r.analytic.discrete.phase_deg.to_string(),
            r.linear.theta.phase.to_degrees().to_string(),
            opt(nl.map(|n| n.compliance)),
            opt(nl.map(|n| n.compliance_link)),
            opt(nl.map(|n| n.compliance / r.linear.compliance)),
            opt(nl.map(|n| n.theta.residual_rms / n.theta.amplitude)),
            saturated.to_string(),
        ])?;
    }
    w.finish()?;

    if results.compliance.iter().any(|r| r.nonlinear.is_some()) {
        let mut w = Csv::create(
            out,
            &name("table1_two_inertia_attribution.csv"),
            &[
                "controller",
                "freq_hz",
                "plant",
                "theta",
                "theta_link",
                "theta_over_rigid",
                "theta_distortion",
            ],
        )?;
        for r in &results.compliance {
            for run in r.nonlinear.iter().chain(&r.attribution) {
                w.row([
                    r.controller.key().to_string(),
                    r.freq.to_string(),
                    run.spec.plant.key().to_string(),
                    run.compliance.to_string(),
                    run.compliance_link.to_string(),
                    (run.compliance / r.linear.compliance).to_string(),
                    (run.theta.residual_rms / run.theta.amplitude).to_string(),
                ])?;
            }
        }
        w.finish()?;
    }

    let mut w = Csv::create(
        out,
        &name("table2_tracking.csv"),
        &[
            "j_ratio",
            "feedforward",
            "freq_hz",
            "ratio_analytic_continuous",
            "ratio_analytic_discrete",
            "ratio_cosim",
            "ratio_abs_diff",
            "phase_analytic_continuous_deg",
            "phase_analytic_discrete_deg",
            "phase_cosim_deg",
            "phase_abs_diff_deg",
            "rms_error_analytic_continuous",
            "rms_error_analytic_discrete",
            "rms_error_cosim",
            "rms_error_abs_diff",
            "e_over_r_analytic_continuous",
            "saturated",
        ],
    )?;
    let a = config.tracking_amplitude;
    for r in &results.tracking {
        let s = &r.run.spec;
        let t = &r.analytic.tracking;
        w.row([
            s.j_ratio.to_string(),
            s.feedforward.to_string(),
            s.freq.to_string(),
            t.continuous.mag.to_string(),
            t.discrete.mag.to_string(),
            r.run.ratio.to_string(),
            (r.run.ratio - t.discrete.mag).abs().to_string(),
            t.continuous.phase_deg.to_string(),
            t.discrete.phase_deg.to_string(),
            r.run.phase_deg.to_string(),
            crate::fit::wrap_deg(r.run.phase_deg - t.discrete.phase_deg)
                .abs()
                .to_string(),
            r.analytic_rms(a, false).to_string(),
            r.analytic_rms(a, true).to_string(),
            r.run.rms_error.to_string(),
            (r.run.rms_error - r.analytic_rms(a, true))
                .abs()
                .to_string(),
            r.analytic.error.continuous.mag.to_string(),
            r.run.saturated_at.is_some().to_string(),
        ])?;
    }
    w.finish()?;

    let mut w = Csv::create(
        out,
        &name("table3_stability_bounds.csv"),
        &[
            "controller",
            "algorithm",
            "continuous_lower",
            "continuous_upper",
            "discrete_lower",
            "discrete_upper",
            "small_gain_lower",
            "small_gain_upper",
            "confirmations",
            "confirmations_agreeing",
        ],
    )?;
    for r in &results.stability {
        let d = r.ranges.discrete(r.algorithm);
        w.row([
            r.controller.key().to_string(),
            algorithm_name(r.algorithm).to_string(),
            opt(r.ranges.continuous.lower),
            opt(r.ranges.continuous.upper),
            opt(d.lower),
            opt(d.upper),
            opt(r.ranges.small_gain.lower),
            opt(r.ranges.small_gain.upper),
            r.runs.len().to_string(),
            r.runs.iter().filter(|x| x.agrees()).count().to_string(),
        ])?;
    }
    w.finish()?;

    let mut w = Csv::create(
        out,
        &name("table3_stability_runs.csv"),
        &STABILITY_RUN_HEADER,
    )?;
    for r in results.stability.iter().flat_map(|r| r.runs.iter()) {
        w.row(stability_run_cells(r))?;
    }
    w.finish()?;

    let mut header = STABILITY_RUN_HEADER.to_vec();
    header.extend(["b_ratio", "boundary_distance", "outcome"]);
    let mut w = Csv::create(out, &name("stability_map_runs.csv"), &header)?;
    for p in &results.map_runs {
        let mut cells = stability_run_cells(&p.run);
        cells.push(p.run.spec.b_ratio.to_string());
        cells.push(opt(p.boundary_distance));
        cells.push(outcome_word(p.outcome).to_string());
        w.row(cells)?;
    }
    w.finish()?;

    if let Some(m) = &results.multisine {
        let mut w = Csv::create(
            out,
            &name("multisine_lines.csv"),
            &[
                "plant",
                "controller",
                "freq_hz",
                "cosim_mag",
                "cosim_phase_deg",
                "analytic_continuous_mag",
                "analytic_continuous_phase_deg",
                "analytic_discrete_mag",
                "analytic_discrete_phase_deg",
                "rel_diff_mag_vs_discrete",
                "diff_phase_vs_discrete_deg",
            ],
        )?;
        for row in &m.rows {
            for (l, a) in row.run.estimate.lines.iter().zip(&row.analytic) {
                w.row([
                    row.run.spec.plant.key().to_string(),
                    row.run.spec.controller.key().to_string(),
                    l.freq.to_string(),
                    l.mag.to_string(),
                    l.phase_deg.to_string(),
                    a.continuous.mag.to_string(),
                    a.continuous.phase_deg.to_string(),
                    a.discrete.mag.to_string(),
                    a.discrete.phase_deg.to_string(),
                    (l.mag / a.discrete.mag - 1.0).to_string(),
                    crate::fit::wrap_deg(l.phase_deg - a.discrete.phase_deg).to_string(),
                ])?;
            }
        }
        w.finish()?;
        let mut w = Csv::create(
            out,
            &name("multisine_design.csv"),
            &["harmonic_k", "freq_hz", "amplitude", "phase_rad"],
        )?;
        for (k, phi) in m.design.harmonics.iter().zip(&m.design.phases) {
            w.row([
                k.to_string(),
                (*k as f64 / m.design.period).to_string(),
                m.design.amplitude.to_string(),
                phi.to_string(),
            ])?;
        }
        w.finish()?;
    }

    let mut w = Csv::create(out, &name("checks.csv"), &["check", "passed", "detail"])?;
    for c in &results.checks {
        w.row([c.name.clone(), c.passed.to_string(), c.detail.clone()])?;
    }
    w.finish()?;

    let mut w = Csv::create(
        out,
        &name("stability_map_cells.csv"),
        &[
            "controller",
            "j_ratio",
            "b_ratio",
            "stable_gauss_seidel",
            "stable_jacobi",
        ],
    )?;
    for p in &results.map {
        for (bi, row) in p.cells.iter().enumerate() {
            let b = (p.b_edges[bi] * p.b_edges[bi + 1]).sqrt();
            for (ji, &(gs, jac)) in row.iter().enumerate() {
                let j = (p.j_edges[ji] * p.j_edges[ji + 1]).sqrt();
                w.row([
                    p.controller.key().to_string(),
                    j.to_string(),
                    b.to_string(),
                    gs.to_string(),
                    jac.to_string(),
                ])?;
            }
        }
    }
    w.finish()?;

    let mut w = Csv::create(
        out,
        &name("stability_map_lines.csv"),
        &[
            "controller",
            "b_ratio",
            "gauss_seidel_lower",
            "gauss_seidel_upper",
            "jacobi_lower",
            "jacobi_upper",
            "small_gain_lower",
            "small_gain_upper",
        ],
    )?;
    for p in &results.map {
        for l in &p.lines {
            let lo = |r: Option<StabilityRange>| opt(r.and_then(|r| r.lower));
            let hi = |r: Option<StabilityRange>| opt(r.and_then(|r| r.upper));
            w.row([
                p.controller.key().to_string(),
                l.b_ratio.to_string(),
                lo(l.gauss_seidel),
                hi(l.gauss_seidel),
                lo(l.jacobi),
                hi(l.jacobi),
                lo(l.small_gain),
                hi(l.small_gain),
            ])?;
        }
    }
    w.finish()?;

    let mut w = Csv::create(
        out,
        &name("table4_hinf.csv"),
        &[
            "controller",
            "s_continuous",
            "s_continuous_freq_hz",
            "t_continuous",
            "t_continuous_freq_hz",
            "s_discrete",
            "s_discrete_freq_hz",
            "t_discrete",
            "t_discrete_freq_hz",
        ],
    )?;
    for r in &results.hinf {
        let n = &r.norms;
        w.row([
            r.controller.key().to_string(),
            n.s_continuous.value.to_string(),
            n.s_continuous.freq_hz.to_string(),
            n.t_continuous.value.to_string(),
            n.t_continuous.freq_hz.to_string(),
            n.s_discrete.value.to_string(),
            n.s_discrete.freq_hz.to_string(),
            n.t_discrete.value.to_string(),
            n.t_discrete.freq_hz.to_string(),
        ])?;
    }
    w.finish()?;

    bode_csv(out, &name("fig4_q_filters.csv"), &results.q_filters)?;
    bode_csv(out, &name("fig5_sensitivity.csv"), &results.sensitivities)?;
    bode_csv(out, &name("fig7_complementary.csv"), &results.complementary)?;
    bode_csv(
        out,
        &name("compliance_curves.csv"),
        &results.compliance_curves,
    )?;

    let mut w = Csv::create(
        out,
        &name("fig9_compliance_time.csv"),
        &[
            "plant",
            "controller",
            "freq_hz",
            "time",
            "tau_ext",
            "theta",
            "theta_link",
        ],
    )?;
    for r in &results.compliance {
        for run in std::iter::once(&r.linear).chain(r.nonlinear.as_ref()) {
            let s = &run.series;
            let (Some(tau), Some(th), Some(tl)) = (
                s.column("tau_ext"),
                s.column("theta"),
                s.column("theta_link"),
            ) else {
                continue;
            };
            for i in 0..s.time.len() {
                w.row([
                    run.spec.plant.key().to_string(),
                    r.controller.key().to_string(),
                    r.freq.to_string(),
                    s.time[i].to_string(),
                    tau[i].to_string(),
                    th[i].to_string(),
                    tl[i].to_string(),
                ])?;
            }
        }
    }
    w.finish()?;

    let mut w = Csv::create(
        out,
        &name("fig10_tracking_time.csv"),
        &[
            "j_ratio",
            "feedforward",
            "freq_hz",
            "time",
            "theta_ref",
            "theta",
            "error",
        ],
    )?;
    for r in &results.tracking {
        let s = &r.run.series;
        let (Some(rf), Some(th), Some(er)) =
            (s.column("theta_ref"), s.column("theta"), s.column("error"))
        else {
            continue;
        };
        for i in 0..s.time.len() {
            w.row([
                r.run.spec.j_ratio.to_string(),
                r.run.spec.feedforward.to_string(),
                r.run.spec.freq.to_string(),
                s.time[i].to_string(),
                rf[i].to_string(),
                th[i].to_string(),
                er[i].to_string(),
            ])?;
        }
    }
    w.finish()?;
    Ok(files)
}

/// The markdown table of compliance (also embedded in the README).
pub fn compliance_table(results: &Results) -> String {
    let mut t = String::new();
    let nonlinear = results.compliance.iter().any(|r| r.nonlinear.is_some());
    t.push_str(
        "| controller | f [Hz] | analytic, continuous | analytic, sampled | co-sim, rigid | \
         diff. vs sampled | diff. vs continuous |",
    );
    if nonlinear {
        t.push_str(" co-sim, two-inertia: theta | two-inertia: theta_link |");
    }
    t.push('\n');
    t.push_str("|---|---:|---:|---:|---:|---:|---:|");
    if nonlinear {
        t.push_str("---:|---:|");
    }
    t.push('\n');
    for r in &results.compliance {
        let _ = write!(
            t,
            "| {} | {} | {} | {} | {} | {:+.3} % | {:+.2} % |",
            r.controller.label(),
            r.freq,
            sig(r.analytic.continuous.mag, 4),
            sig(r.analytic.discrete.mag, 4),
            sig(r.linear.compliance, 4),
            100.0 * r.rel_diff_discrete(),
            100.0 * r.rel_diff_continuous(),
        );
        if nonlinear {
            match &r.nonlinear {
                Some(n) => {
                    let _ = write!(
                        t,
                        " {} | {} |",
                        sig(n.compliance, 4),
                        sig(n.compliance_link, 4)
                    );
                }
                None => t.push_str(" | |"),
            }
        }
        t.push('\n');
    }
    t
}

/// `max |x - 1|` over the values, 0 for none.
fn max_dev(values: impl Iterator<Item = f64>) -> f64 {
    values.map(|x| (x - 1.0).abs()).fold(0.0, f64::max)
}

/// What is left of the departure with friction and backlash both taken out.
fn rest_text(rows: &[&ComplianceRow]) -> String {
    let rest: Vec<f64> = rows
        .iter()
        .filter_map(|r| {
            r.attribution
                .iter()
                .find(|a| a.spec.plant == PlantKind::NoFrictionNoBacklash)
                .map(|a| a.compliance / r.linear.compliance)
        })
        .collect();
    if rest.is_empty() {
        return String::new();
    }
    format!(
        " With both taken out, what remains of the two-inertia plant (the belt's compliance and \
         its resonance, the current-loop lag, the torque droop, the encoder) moves `theta` by at \
         most {:.2} % from the rigid plant at these frequencies.",
        100.0 * max_dev(rest.into_iter())
    )
}

fn outcome_word(o: MapOutcome) -> &'static str {
    match o {
        MapOutcome::Agrees => "agrees",
        MapOutcome::Disagrees => "disagrees",
        MapOutcome::UndecidedNearBoundary => "undecided near a boundary",
        MapOutcome::UndecidedFar => "undecided far from a boundary",
    }
}

/// `"a, b and c"`.
fn list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

fn departures(config: &Config, results: &Results) -> String {
    let mut t = String::new();
    let rows: Vec<&ComplianceRow> = results
        .compliance
        .iter()
        .filter(|r| r.nonlinear.is_some())
        .collect();
    let (Some(d), false) = (results.plant_defaults, rows.is_empty()) else {
        t.push_str("The two-inertia plant was not run in this configuration.\n");
        return t;
    };
    let full = |r: &ComplianceRow| {
        r.nonlinear
            .as_ref()
            .map(|n| n.compliance)
            .unwrap_or(f64::NAN)
    };
    let ratios: Vec<f64> = rows.iter().map(|r| full(r) / r.linear.compliance).collect();
    let _ = writeln!(
        t,
        "The two-inertia plant (`model = 1`, its start values read from `joint_plant.fmu`): a \
         motor and a link coupled by a belt with {} mrad of backlash and stiffness {} N m/rad, \
         Coulomb friction {} N m on the motor and {} N m on the link ({} times that at rest, \
         falling off above the Stribeck velocity {} rad/s), a current loop with saturation and \
         torque droop, and an encoder on the motor. Its total inertia and viscous damping equal \
         the nominal `J_n`, `B_n`. Under the {} N m sine of table 1 the ratio of its `theta` to \
         the rigid plant's ranges from {} to {}; the sine fit leaves a residual of up to {} % \
         of the amplitude.\n",
        sig(1e3 * d.backlash, 3),
        sig(d.k_belt, 4),
        d.fc_m,
        d.fc_l,
        d.fs_ratio,
        d.v_s,
        config.compliance_amplitude,
        sig(ratios.iter().copied().fold(f64::INFINITY, f64::min), 3),
        sig(ratios.iter().copied().fold(0.0, f64::max), 3),
        sig(
            100.0
                * rows
                    .iter()
                    .filter_map(|r| r.nonlinear.as_ref())
                    .map(|n| n.theta.residual_rms / n.theta.amplitude)
                    .fold(0.0, f64::max),
            2
        ),
    );

    // Attribution.
    let f = &results.findings;
    if !f.attribution.is_empty() {
        let thr = 100.0 * findings::ATTRIBUTION_THRESHOLD;
        let _ = writeln!(
            t,
            "### Friction or backlash\n\nEach two-inertia run was repeated with the friction \
             taken out (`Fc_m = Fc_l = 0`: compliance `C_nf`), with the backlash taken out \
             (`backlash = 0`: `C_nb`), and with both (`C_nfb`). With `C` the full plant's \
             compliance, `e_f = |C - C_nf|/C`, `e_b = |C - C_nb|/C`, `e_fb = |C - C_nfb|/C`; a \
             nonlinearity matters where its `e` exceeds {thr} %. The verdict is friction (only \
             `e_f` exceeds it), backlash (only `e_b`), both, an interaction (neither alone, but \
             `e_fb` does), or neither.\n"
        );
        t.push_str(
            "| controller | f [Hz] | rigid | C | C_nf | C_nb | C_nfb | e_f | e_b | e_fb | verdict |\n\
             |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n",
        );
        for a in &f.attribution {
            let Some(r) = rows
                .iter()
                .find(|r| r.controller == a.controller && r.freq == a.freq)
            else {
                continue;
            };
            let cell = |k: PlantKind| {
                r.attribution
                    .iter()
                    .find(|x| x.spec.plant == k)
                    .map(|x| sig(x.compliance, 4))
                    .unwrap_or_default()
            };
            let x = &a.attribution;
            let _ = writeln!(
                t,
                "| {} | {} | {} | {} | {} | {} | {} | {:.2} % | {:.2} % | {:.2} % | {} |",
                a.controller.label(),
                a.freq,
                sig(r.linear.compliance, 4),
                sig(full(r), 4),
                cell(PlantKind::NoFriction),
                cell(PlantKind::NoBacklash),
                cell(PlantKind::NoFrictionNoBacklash),
                100.0 * x.e_f,
                100.0 * x.e_b,
                100.0 * x.e_fb,
                x.cause.word()
            );
        }
        let n = f.attribution.len();
        let counts: Vec<String> = Cause::ALL
            .iter()
            .filter_map(|&c| {
                let k = f
                    .attribution
                    .iter()
                    .filter(|a| a.attribution.cause == c)
                    .count();
                (k > 0).then(|| format!("{} in {k}", c.word()))
            })
            .collect();
        let _ = writeln!(t, "\nOf the {n} values the verdict is {}.", list(&counts));
        for c in [Cause::Backlash, Cause::Both, Cause::Interaction] {
            let cases: Vec<String> = f
                .attribution
                .iter()
                .filter(|a| a.attribution.cause == c)
                .map(|a| format!("{} at {} Hz", a.controller.label(), a.freq))
                .collect();
            if !cases.is_empty() {
                let _ = writeln!(t, "Verdict {}: {}.", c.word(), list(&cases));
            }
        }
        t.push('\n');
    }

    // Stick-slip.
    if !f.stick_slip.is_empty() {
        let _ = writeln!(
            t,
            "### Stick-slip\n\nThe link counts as stuck while `|omega_link| < {} eps` ({} rad/s) \
             and the net non-friction torque on it, `|tau_belt + tau_ext|`, is below its static \
             friction `Fs_ratio Fc_l` = {} N m. Stick-slip holds in a run where the link is \
             stuck for more than {} % of the fit window.\n",
            findings::STUCK_VELOCITY_EPS,
            sig(findings::STUCK_VELOCITY_EPS * d.eps, 2),
            sig(d.fs_ratio * d.fc_l, 3),
            100.0 * findings::STICK_THRESHOLD
        );
        t.push_str("| controller | f [Hz] | stuck | two-inertia / rigid |\n|---|---:|---:|---:|\n");
        for s in &f.stick_slip {
            let ratio = rows
                .iter()
                .find(|r| r.controller == s.controller && r.freq == s.freq)
                .map(|r| sig(full(r) / r.linear.compliance, 3))
                .unwrap_or_default();
            let _ = writeln!(
                t,
                "| {} | {} | {:.1} % | {} |",
                s.controller.label(),
                s.freq,
                100.0 * s.stuck_fraction,
                ratio
            );
        }
        let sticking: Vec<String> = f
            .stick_slip
            .iter()
            .filter(|s| s.sticks())
            .map(|s| format!("{} at {} Hz", s.controller.label(), s.freq))
            .collect();
        if sticking.is_empty() {
            let _ = writeln!(
                t,
                "\nIn no run is the link stuck for more than {} % of the window: no stick-slip \
                 by this measure.\n",
                100.0 * findings::STICK_THRESHOLD
            );
        } else {
            let _ = writeln!(
                t,
                "\nStick-slip holds in {} of the {} runs: {}.\n",
                sticking.len(),
                f.stick_slip.len(),
                list(&sticking)
            );
        }
    }

    // The gap between motor and link, and the belt's stretch.
    let belt_rows: Vec<(&ComplianceRow, &ComplianceRun)> = rows
        .iter()
        .flat_map(|r| {
            r.nonlinear
                .iter()
                .chain(&r.attribution)
                .filter(|run| run.belt.is_some())
                .map(move |run| (*r, run))
        })
        .collect();
    if !belt_rows.is_empty() {
        t.push_str(
            "### Motor and link\n\nThe gap between `theta` (the motor encoder, what the \
             controller sees) and `theta_link`, and the belt's stretch `tau_belt/k`, both as \
             fitted amplitudes at the excitation frequency:\n\n",
        );
        let gap_of = |k: PlantKind| -> Option<(f64, f64, f64)> {
            // Largest gap, largest stretch, largest |gap/stretch - 1| over the rows.
            let v: Vec<(f64, f64)> = belt_rows
                .iter()
                .filter(|(_, run)| run.spec.plant == k)
                .filter_map(|(_, run)| {
                    run.belt.map(|b| {
                        (
                            b.gap.amplitude / run.theta.amplitude,
                            b.stretch.amplitude / run.theta.amplitude,
                        )
                    })
                })
                .collect();
            (!v.is_empty()).then(|| {
                (
                    v.iter().map(|x| x.0).fold(0.0, f64::max),
                    v.iter().map(|x| x.1).fold(0.0, f64::max),
                    v.iter()
                        .map(|x| (x.0 / x.1 - 1.0).abs())
                        .fold(0.0, f64::max),
                )
            })
        };
        t.push_str(
            "| plant | largest gap / theta | largest stretch / theta | largest \\|gap/stretch - 1\\| |\n\
             |---|---:|---:|---:|\n",
        );
        for k in [
            PlantKind::TwoInertia,
            PlantKind::NoFriction,
            PlantKind::NoBacklash,
            PlantKind::NoFrictionNoBacklash,
        ] {
            if let Some((g, st, dev)) = gap_of(k) {
                let _ = writeln!(
                    t,
                    "| {} | {:.2} % | {:.2} % | {:.1} % |",
                    k.label(),
                    100.0 * g,
                    100.0 * st,
                    100.0 * dev
                );
            }
        }
        if let Some((_, _, dev)) = gap_of(PlantKind::NoBacklash) {
            let with = gap_of(PlantKind::TwoInertia).map(|x| x.2).unwrap_or(0.0);
            let _ = writeln!(
                t,
                "\nWithout backlash the gap is the belt's stretch `tau_belt/k` to {:.1e} \
                 (relative, at every controller and frequency); with the backlash the gap \
                 departs from the stretch by up to {:.0} %.",
                dev,
                100.0 * with
            );
        }
        let by_amplitude = |r: &&ComplianceRow| r.linear.theta.amplitude;
        let smallest = rows
            .iter()
            .min_by(|a, b| by_amplitude(a).total_cmp(&by_amplitude(b)));
        let largest = rows
            .iter()
            .max_by(|a, b| by_amplitude(a).total_cmp(&by_amplitude(b)));
        let share = |r: Option<&&ComplianceRow>| {
            r.map(|r| {
                format!(
                    "{} % of the {} mrad amplitude of {} at {} Hz",
                    sig(100.0 * d.backlash / r.linear.theta.amplitude, 2),
                    sig(1e3 * r.linear.theta.amplitude, 2),
                    r.controller.label(),
                    r.freq
                )
            })
            .unwrap_or_default()
        };
        let _ = writeln!(
            t,
            "\nThe {} mrad backlash is {} (the smallest motion on the rigid plant), and {} \
             (the largest).{}\n",
            sig(1e3 * d.backlash, 2),
            share(smallest),
            share(largest),
            rest_text(&rows),
        );
    }
    let _ = writeln!(
        t,
        "None of this is in the linear analysis: on this plant the analytic columns of table 1 \
         are a reference, not an oracle, and the rigid-plant column is the one held to {} %.",
        100.0 * COMPLIANCE_TOLERANCE
    );
    t
}

/// Q(0) of a controller from its parameters: 0 without an observer, 1 for the conventional
/// and the impedance-shaping Q, `1 - A/D` for FSPAC.
pub fn q_at_dc(c: QMode, p: &fsic::controller::ControllerParams) -> f64 {
    match c {
        QMode::None => 0.0,
        QMode::Conventional | QMode::ImpedanceShaping => 1.0,
        QMode::Fspac => 1.0 - p.fspac_a / p.fspac_d,
    }
}

/// Explanations of what the runs show that no run measures.
fn interpretation(config: &Config, results: &Results) -> String {
    let mut t = String::from(
        "The mechanisms below are offered to explain the measured numbers above; they are \
         not measured here.\n\n",
    );
    let p = &results.controller_defaults.params;
    if let Some(d) = results.plant_defaults {
        let _ = writeln!(
            t,
            "- Where the two-inertia joint moves less than the rigid one, friction (up to {} N m \
             at rest on both sides together) takes part of the {} N m push.",
            sig(d.fs_ratio * (d.fc_m + d.fc_l), 2),
            config.compliance_amplitude
        );
        let mut by_q: Vec<(String, f64)> = Vec::new();
        for c in QMode::ALL {
            if results
                .findings
                .stick_slip
                .iter()
                .any(|s| s.controller == c && s.sticks())
            {
                by_q.push((c.label().to_string(), q_at_dc(c, p)));
            }
        }
        let with = |q: f64| -> Vec<String> {
            by_q.iter()
                .filter(|x| x.1 == q)
                .map(|x| x.0.clone())
                .collect()
        };
        let (integrating, none) = (with(1.0), with(0.0));
        let others: Vec<&(String, f64)> =
            by_q.iter().filter(|x| x.1 != 1.0 && x.1 != 0.0).collect();
        if !integrating.is_empty() {
            let _ = writeln!(
                t,
                "- With stick-slip and `Q(0) = 1` ({}), a stuck link gives the observer a \
                 command without motion; its loop `1/(1 - Q)` has infinite gain at DC, so it \
                 integrates that disturbance estimate and raises the torque until static \
                 friction breaks, and the joint then slips as friction falls to its Coulomb \
                 value.",
                list(&integrating)
            );
        }
        for (name, q) in others {
            let _ = writeln!(
                t,
                "- {name} sticks too, but its `Q(0) = {}` (from the FMU's start values) gives \
                 `1/(1 - Q(0)) = {}`: a finite gain at DC, no integration.",
                sig(*q, 2),
                sig(1.0 / (1.0 - q), 2)
            );
        }
        if !none.is_empty() {
            let _ = writeln!(
                t,
                "- {} has no observer (`Q = 0`): its sticking is held by the PD feedback alone, \
                 with nothing integrating.",
                list(&none)
            );
        }
    }
    t.push_str(
        "- Without feedforward the tracking error is the feedback's (`|e/r| = |S_fb|` on the \
         nominal plant); with it the error is what the feedforward's nominal model gets wrong, \
         so model mismatch is what makes the feedforward matter.\n",
    );
    t.push_str(
        "- At a lower stability boundary the mode that leaves the unit circle is fast: a light \
         joint against the derivative gain at 1 kHz.\n",
    );
    if results.multisine.is_some() && results.plant_defaults.is_some() {
        t.push_str(
            "- On the two-inertia plant the multisine's response is a best linear approximation: \
             friction and backlash respond to the whole signal, so it depends on the excitation \
             and differs from the single-sine values at the same RMS.\n",
        );
    }
    t
}

fn peak_at(p: &fsic::analysis::Peak, f_min: f64, f_max: f64) -> String {
    if p.freq_hz >= 0.99 * f_max {
        "f -> inf".into()
    } else if p.freq_hz <= 1.01 * f_min {
        "f -> 0".into()
    } else {
        format!("{} Hz", sig(p.freq_hz, 3))
    }
}

fn hinf_table(results: &Results) -> String {
    let (lo, hi) = crate::analytic::COMPLIANT_BAND;
    let mut t = format!(
        "`S = S_tdof`, `T = T_tdof` (for PD only `S_fb`, `T_fb`). Continuous: over 1e-3 .. 1e3 Hz; \
         sampled: the loop at 1 kHz under Gauss-Seidel, up to the Nyquist frequency. The last \
         column is the largest continuous `|S|` in the compliant band {lo} .. {hi} Hz.\n\n\
         | controller | \\|\\|S\\|\\| continuous | \\|\\|T\\|\\| continuous | \\|\\|S\\|\\| sampled | \
         \\|\\|T\\|\\| sampled | max \\|S\\|, {lo} .. {hi} Hz |\n|---|---|---|---|---|---|\n"
    );
    for r in &results.hinf {
        let n = &r.norms;
        let _ = writeln!(
            t,
            "| {} | {} ({}) | {} ({}) | {} ({}) | {} ({}) | {} ({} Hz) |",
            r.controller.label(),
            sig(n.s_continuous.value, 4),
            peak_at(&n.s_continuous, 1e-3, 1e3),
            sig(n.t_continuous.value, 4),
            peak_at(&n.t_continuous, 1e-3, 1e3),
            sig(n.s_discrete.value, 4),
            peak_at(&n.s_discrete, 1e-3, 0.999 * 500.0),
            sig(n.t_discrete.value, 4),
            peak_at(&n.t_discrete, 1e-3, 0.999 * 500.0),
            sig(n.s_band.value, 3),
            sig(n.s_band.freq_hz, 3),
        );
    }
    let get = |c: QMode| {
        results
            .hinf
            .iter()
            .find(|r| r.controller == c)
            .map(|r| r.norms)
    };
    if let (Some(f), Some(c)) = (get(QMode::ImpedanceShaping), get(QMode::Conventional)) {
        let s_max = results
            .hinf
            .iter()
            .map(|r| r.norms.s_continuous.value)
            .fold(0.0, f64::max);
        let sampled_high = results
            .hinf
            .iter()
            .all(|r| r.norms.s_discrete.value > 1.0 && r.norms.s_discrete.freq_hz > 100.0);
        let _ = writeln!(
            t,
            "\nIn continuous time no controller's `|S|` exceeds {} (it tends to 1 at high \
             frequency){}. In the compliant band FSIC's `|S|` reaches {} against {} for the \
             conventional DOB: that larger sensitivity is the compliance. FSIC's `||T||` is {} at \
             {} Hz, {} the conventional DOB's {} at {} Hz.",
            sig(s_max, 4),
            if sampled_high {
                "; every sampled loop's `|S|`, PD only's included, peaks above 1 above 100 Hz, \
                 so that peak does not come from a Q filter"
            } else {
                ""
            },
            sig(f.s_band.value, 3),
            sig(c.s_band.value, 3),
            sig(f.t_continuous.value, 4),
            sig(f.t_continuous.freq_hz, 3),
            if f.t_continuous.value < c.t_continuous.value {
                "below"
            } else {
                "above"
            },
            sig(c.t_continuous.value, 4),
            sig(c.t_continuous.freq_hz, 3),
        );
    }
    t
}

fn tracking_text(results: &Results) -> String {
    let mut out = String::new();
    let ff = &results.findings.feedforward;
    for e in ff {
        let (lo, hi) = e.share_range();
        let _ = write!(
            out,
            " At `J = {} J_n` the feedforward leaves {} % .. {} % of the RMS error without it{}",
            e.j_ratio,
            sig(100.0 * lo, 2),
            sig(100.0 * hi, 2),
            if e.lowers_everywhere() {
                " (lower at every frequency)"
            } else {
                " (at some frequency more than without it)"
            }
        );
        let _ = write!(
            out,
            "; with it the RMS error {} with frequency ({} .. {} mrad).",
            if e.error_rises_with_frequency() {
                "rises"
            } else {
                "does not rise steadily"
            },
            sig(
                1e3 * e.points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min),
                2
            ),
            sig(1e3 * e.points.iter().map(|p| p.1).fold(0.0, f64::max), 2),
        );
    }
    if let (Some(a), Some(b)) = (ff.first(), ff.last()) {
        if a.j_ratio != b.j_ratio {
            match crate::findings::share_larger_everywhere(a, b) {
                Some(true) => {
                    let _ = write!(
                        out,
                        " At every frequency the share left at `J = {} J_n` is larger than at \
                         `J = {} J_n`.",
                        b.j_ratio, a.j_ratio
                    );
                }
                Some(false) => {
                    let _ = write!(
                        out,
                        " The share left at `J = {} J_n` is not larger than at `J = {} J_n` at \
                         every frequency.",
                        b.j_ratio, a.j_ratio
                    );
                }
                None => {}
            }
        }
    }
    out
}

fn stability_text(results: &Results) -> String {
    let modes = |pick: fn(&crate::pipeline::StabilityRow) -> Option<(f64, f64)>| {
        let f: Vec<f64> = results
            .stability
            .iter()
            .filter_map(pick)
            .map(|m| m.1)
            .collect();
        let lo = f.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = f.iter().copied().fold(0.0, f64::max);
        (f.len(), lo, hi)
    };
    let mut t = String::new();
    let (n, lo, hi) = modes(|r| r.lower_mode);
    if n > 0 {
        let _ = write!(
            t,
            "At a lower boundary the mode that leaves the unit circle oscillates at {} .. {} Hz \
             (Nyquist: 500 Hz). ",
            sig(lo, 3),
            sig(hi, 3)
        );
        let below: Vec<f64> = results
            .stability
            .iter()
            .flat_map(|r| r.runs.iter())
            .filter(|r| {
                matches!(r.spec.role, StabilityRole::Boundary { upper: false, factor, .. } if factor < 1.0)
            })
            .filter_map(|r| r.saturated_at)
            .collect();
        if !below.is_empty() {
            let _ = write!(
                t,
                "At 0.9x of a lower boundary the command saturated in {} of the runs, at \
                 t = {} .. {} s. ",
                below.len(),
                sig(below.iter().copied().fold(f64::INFINITY, f64::min), 2),
                sig(below.iter().copied().fold(0.0, f64::max), 2)
            );
        }
    }
    let (n, lo, hi) = modes(|r| r.upper_mode);
    if n > 0 {
        let steps: Vec<f64> = results
            .stability
            .iter()
            .filter_map(|r| r.upper_efold_steps)
            .flat_map(|(a, b)| [a, b])
            .collect();
        let _ = write!(
            t,
            "At an upper boundary it is an oscillation at {} .. {} Hz; at 0.9x and 1.1x of the \
             boundary it decays or grows by a factor e every {} .. {} steps, which is why the \
             runs last {} s. ",
            sig(lo, 3),
            sig(hi, 3),
            sig(steps.iter().copied().fold(f64::INFINITY, f64::min), 2),
            sig(steps.iter().copied().fold(0.0, f64::max), 2),
            results
                .stability
                .iter()
                .flat_map(|r| r.runs.iter())
                .map(|r| r.end_time)
                .fold(0.0, f64::max)
                .round()
        );
    }
    let mut narrower = Vec::new();
    for c in QMode::ALL {
        let gs = results
            .stability
            .iter()
            .find(|r| r.controller == c && r.algorithm == fsic::analysis::LoopDelay::GaussSeidel);
        let jac = results
            .stability
            .iter()
            .find(|r| r.controller == c && r.algorithm == fsic::analysis::LoopDelay::Jacobi);
        if let (Some(g), Some(j)) = (gs, jac) {
            let (g, j) = (g.ranges.gauss_seidel, j.ranges.jacobi);
            let inside = j.lower.unwrap_or(0.0) >= g.lower.unwrap_or(0.0)
                && j.upper.unwrap_or(f64::INFINITY) <= g.upper.unwrap_or(f64::INFINITY);
            narrower.push((c, inside));
        }
    }
    if !narrower.is_empty() {
        if narrower.iter().all(|x| x.1) {
            t.push_str("Jacobi's one-sample delay narrows the range of every controller. ");
        } else {
            let names: Vec<&str> = narrower
                .iter()
                .filter(|x| !x.1)
                .map(|x| x.0.label())
                .collect();
            let _ = write!(
                t,
                "Jacobi does not narrow the range of {}. ",
                names.join(", ")
            );
        }
    }
    // The small-gain condition is about the continuous loop: compare with that range.
    let mut sg = Vec::new();
    for r in results
        .stability
        .iter()
        .filter(|r| r.algorithm == fsic::analysis::LoopDelay::GaussSeidel)
    {
        let (s, c) = (r.ranges.small_gain, r.ranges.continuous);
        let inside = s.lower.unwrap_or(0.0) >= c.lower.unwrap_or(0.0)
            && s.upper.unwrap_or(f64::INFINITY) <= c.upper.unwrap_or(f64::INFINITY) * (1.0 + 1e-9);
        let meets = matches!((s.upper, c.upper), (Some(a), Some(b)) if (a / b - 1.0).abs() < 1e-3);
        // Upper bounds of the sampled loops (both masters) below the small-gain one.
        let sampled_below: Vec<f64> = results
            .stability
            .iter()
            .filter(|x| x.controller == r.controller)
            .filter_map(|x| x.ranges.discrete(x.algorithm).upper)
            .filter(|&u| s.upper.is_some_and(|su| u < su))
            .collect();
        sg.push((r.controller, inside, meets, s.upper, sampled_below));
    }
    if !sg.is_empty() {
        let all_inside = sg.iter().all(|x| x.1);
        let meets: Vec<&str> = sg.iter().filter(|x| x.2).map(|x| x.0.label()).collect();
        let _ = write!(
            t,
            "The small-gain bound `||T Delta||_inf < 1` is only sufficient{}{}.",
            if all_inside {
                ": for every controller its range lies inside the continuous-time range"
            } else {
                ""
            },
            if meets.is_empty() {
                String::new()
            } else {
                format!(
                    ", and for {} its upper bound meets the continuous boundary",
                    meets.join(", ")
                )
            }
        );
        for (c, _, _, upper, below) in &sg {
            if let (Some(u), false) = (upper, below.is_empty()) {
                let b: Vec<String> = below.iter().map(|x| sig(*x, 4)).collect();
                let _ = write!(
                    t,
                    " It is a statement about the continuous loop: {}'s small-gain upper bound {} \
                     lies above the sampled loop's boundaries {}, so at 1 kHz it does not \
                     guarantee stability near its edge.",
                    c.label(),
                    sig(*u, 4),
                    b.join(" and ")
                );
            }
        }
    }
    t
}

/// Writes `report.md`; returns its name.
pub fn write_report(
    config: &Config,
    results: &Results,
    files: &[PathBuf],
    out: &Path,
) -> Result<PathBuf, PaperError> {
    let mut t = String::new();
    let tm = &results.timings;
    t.push_str("# The paper's analysis and experiments, reproduced with the two FMUs\n\n");
    t.push_str(
        "Generated by `cargo xtask paper` (the `paper` binary). Every co-simulation ran the \
         packaged `fsic_controller.fmu` against the packaged `joint_plant.fmu` through the Rust \
         master's in-memory run API (`harness::runtime`: each FMU unpacked and loaded once, \
         instantiated per run, the rows kept in memory and measured with `harness::metrics`). \
         The resolved system of every run is written to `scenarios/` of this directory as a \
         system file that reruns it as it is (`harness run <file>`). The analytic values come \
         from `fsic::analysis`: the continuous loop of the paper, and the sampled loop \
         exactly as the FMUs run it (plant discretised exactly, the controller's own filters, \
         the master algorithm's delay).\n\n",
    );
    t.push_str("## What was run\n\n");
    let cp = &results.controller_defaults.params;
    let hz = |tau: f64| sig(1.0 / (2.0 * std::f64::consts::PI * tau), 4);
    let _ = writeln!(
        t,
        "- Controller: the start values of `fsic_controller.fmu` (`J_n = {}`, `B_n = {}`, \
         `K_p = {}`, `K_d = {}`, `tau_q = 1/(2 pi {})`, `tau_l = 1/(2 pi {})`, \
         `tau_u = 1/(2 pi {})`, FSPAC `A = {}`, `M = {}`, `D = {}`, `Ts = {} s`); only \
         `q_mode` and `feedforward` vary.",
        cp.jn,
        cp.bn,
        cp.kp,
        cp.kd,
        hz(cp.tau_q),
        hz(cp.tau_l),
        hz(cp.tau_u),
        cp.fspac_a,
        cp.fspac_m,
        cp.fspac_d,
        cp.ts
    );
    let w0 = window(
        config,
        config.compliance_freqs.first().copied().unwrap_or(1.0),
    );
    let _ = writeln!(
        t,
        "- Compliance (table 1, Fig. 9): `theta_ref = 0`, `tau_ext = {} sin(2 pi f t)` N m, \
         Gauss-Seidel (controller first), `H = Ts`; rigid plant `J = J_n`, `B = B_n`{}. The \
         amplitude of `theta` comes from a least-squares sine fit over whole periods after \
         {} s of settling (the smallest number of periods lasting at least {} s; e.g. {} s to \
         {} s at {} Hz).",
        config.compliance_amplitude,
        if config.nonlinear {
            ", and the two-inertia plant with its defaults"
        } else {
            ""
        },
        config.settle,
        config.fit_min,
        w0.0,
        sig(w0.1, 4),
        config.compliance_freqs.first().copied().unwrap_or(1.0)
    );
    let _ = writeln!(
        t,
        "- Tracking (table 2, Fig. 10): `tau_ext = 0`, `theta_ref = {} sin(2 pi f t)` rad, FSIC \
         with and without feedforward, rigid plant with `J/J_n` in {:?}; same fit window. The \
         error is `theta_ref(t_k) - theta(t_k)`.",
        config.tracking_amplitude, config.tracking_inertia_ratios
    );
    let _ =
        writeln!(
        t,
        "- Robust stability (table 3, stability map): {} s from `theta0 = {}` rad with nothing \
         driving the loop, rigid plant, at 0.9x and 1.1x of each analytic `J/J_n` boundary at \
         `B = B_n`, and on the grid of `J/J_n` in {{{}}} by `B/B_n` in {{{}}}, under {}. Stable \
         if `max |theta|` over the last 5 s is below 0.1x the offset; unstable if `|theta|` \
         exceeds 10x the offset, `saturated` becomes true, or the run ends early or fails.",
        config.stability_stop,
        config.stability_offset,
        config.map.cosim_ratios.iter().map(|x| sig(*x, 3)).collect::<Vec<_>>().join(", "),
        config.map.cosim_b_ratios.iter().map(|x| sig(*x, 3)).collect::<Vec<_>>().join(", "),
        config
            .stability_algorithms
            .iter()
            .map(|a| algorithm_name(*a))
            .collect::<Vec<_>>()
            .join(" and ")
    );
    let _ = writeln!(
        t,
        "- {} co-simulations ({} simulated seconds, {} steps) on {} worker threads: {:.1} s \
         ({} FMU loads). Analysis {:.1} s; tables, CSV files and plots {:.1} s.\n",
        tm.runs,
        sig(tm.simulated, 4),
        (tm.simulated / STEP).round(),
        config.workers,
        tm.cosim.as_secs_f64(),
        tm.fmu_loads,
        tm.analysis.as_secs_f64(),
        tm.output.as_secs_f64()
    );

    t.push_str(
        "## Checks\n\n`cargo xtask paper` exits with an error, naming them, when any fails.\n\n",
    );
    t.push_str("| check | result | measured |\n|---|---|---|\n");
    for c in &results.checks {
        let _ = writeln!(
            t,
            "| {} | {} | {} |",
            c.name,
            if c.passed { "pass" } else { "**FAIL**" },
            c.detail.replace('|', "\\|")
        );
    }
    t.push('\n');

    // Table 1
    t.push_str("## Table 1: compliance |theta/tau_ext| [rad/(N m)]\n\n");
    t.push_str(&compliance_table(results));
    let worst = results
        .compliance
        .iter()
        .map(|r| {
            r.rel_diff_discrete()
                .abs()
                .max(r.rel_diff_continuous().abs())
        })
        .fold(0.0, f64::max);
    let worst_d = results
        .compliance
        .iter()
        .map(|r| r.rel_diff_discrete().abs())
        .fold(0.0, f64::max);
    let most = results.compliance.iter().max_by(|a, b| {
        a.rel_diff_continuous()
            .abs()
            .total_cmp(&b.rel_diff_continuous().abs())
    });
    let _ =
        writeln!(
        t,
        "\nOn the rigid plant the co-simulated compliance is within {:.1e} % of the sampled-loop \
         analysis and within {:.2} % of the continuous one (required: {} %). The sampled \
         analysis describes exactly what the co-simulation computes, so its difference is the \
         error of the sine fit; the continuous one differs by the sampling at 1 kHz{}. {}\n",
        100.0 * worst_d,
        100.0 * worst,
        100.0 * COMPLIANCE_TOLERANCE,
        most.map(|r| format!(
            ", most for {} at {} Hz ({:+.2} %)",
            r.controller.label(),
            r.freq,
            100.0 * r.rel_diff_continuous()
        ))
        .unwrap_or_default(),
        if results
            .compliance
            .iter()
            .any(|r| r.linear.saturated_at.is_some()
                || r.nonlinear.as_ref().is_some_and(|n| n.saturated_at.is_some()))
        {
            "Some runs saturated the command (see table1_compliance.csv)."
        } else {
            "No compliance run saturated the command."
        }
    );

    // Table 2
    t.push_str("## Table 2: tracking, FSIC\n\n");
    t.push_str(
        "Analytic = the sampled loop (Gauss-Seidel); the last column is the continuous \
         `|e/r|` of FSIC-MATH section 6. Differences are absolute.\n\n",
    );
    t.push_str(
        "| J/J_n | feedforward | f [Hz] | amplitude ratio: analytic | co-sim | diff. | phase [deg]: \
         analytic | co-sim | diff. | RMS error [mrad]: analytic | co-sim | diff. | continuous \\|e/r\\| |\n",
    );
    t.push_str("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    let a = config.tracking_amplitude;
    let mut worst_ratio = 0.0f64;
    let mut worst_phase = 0.0f64;
    let mut worst_rms = 0.0f64;
    for r in &results.tracking {
        let s = &r.run.spec;
        let an = &r.analytic.tracking.discrete;
        let dphase = crate::fit::wrap_deg(r.run.phase_deg - an.phase_deg).abs();
        let drms = (r.run.rms_error - r.analytic_rms(a, true)).abs();
        let dratio = (r.run.ratio - an.mag).abs();
        worst_ratio = worst_ratio.max(dratio);
        worst_phase = worst_phase.max(dphase);
        worst_rms = worst_rms.max(drms);
        let _ = writeln!(
            t,
            "| {} | {} | {} | {:.5} | {:.5} | {:.1e} | {:.3} | {:.3} | {:.1e} | {:.4} | {:.4} | {:.1e} | {:.4} |",
            s.j_ratio,
            if s.feedforward { "yes" } else { "no" },
            s.freq,
            an.mag,
            r.run.ratio,
            dratio,
            an.phase_deg,
            r.run.phase_deg,
            dphase,
            1e3 * r.analytic_rms(a, true),
            1e3 * r.run.rms_error,
            1e3 * drms,
            r.analytic.error.continuous.mag
        );
    }
    let _ = writeln!(
        t,
        "\nLargest absolute differences: amplitude ratio {:.1e}, phase {:.1e} degrees, RMS error \
         {:.1e} mrad.{}\n",
        worst_ratio,
        worst_phase,
        1e3 * worst_rms,
        tracking_text(results)
    );

    // Table 3
    t.push_str("## Table 3: robust stability against the plant inertia J/J_n (B = B_n)\n\n");
    t.push_str(
        "| controller | master | continuous | sampled, this master | small-gain (sufficient) | \
         confirmations agreeing |\n|---|---|---|---|---|---:|\n",
    );
    for r in &results.stability {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {}/{} |",
            r.controller.label(),
            algorithm_name(r.algorithm),
            range_text(&r.ranges.continuous, 4),
            range_text(&r.ranges.discrete(r.algorithm), 4),
            range_text(&r.ranges.small_gain, 3),
            r.runs.iter().filter(|x| x.agrees()).count(),
            r.runs.len()
        );
    }
    t.push_str(
        "\nThe confirming co-simulations (0.9x and 1.1x of each boundary of the sampled loop \
         under the same master):\n\n| controller | master | boundary | J/J_n | analysis | \
         co-simulation | why |\n|---|---|---|---:|---|---|---|\n",
    );
    for r in results.stability.iter().flat_map(|r| r.runs.iter()) {
        let (which, factor) = match r.spec.role {
            StabilityRole::Boundary { upper, factor, .. } => {
                (if upper { "upper" } else { "lower" }, factor)
            }
            StabilityRole::Map => ("map", 1.0),
        };
        let _ = writeln!(
            t,
            "| {} | {} | {}x {} | {} | {} | {}{} | {} |",
            r.spec.controller.label(),
            algorithm_name(r.spec.algorithm),
            factor,
            which,
            sig(r.spec.j_ratio, 4),
            if r.spec.expected_stable {
                "stable"
            } else {
                "unstable"
            },
            r.verdict.word(),
            if r.agrees() { "" } else { " (disagrees)" },
            // A table cell: its own pipes would end it.
            r.reason.replace('|', "\\|")
        );
    }
    let all: Vec<&StabilityRun> = results
        .stability
        .iter()
        .flat_map(|r| r.runs.iter())
        .collect();
    let agree = all.iter().filter(|r| r.agrees()).count();
    let undecided = all
        .iter()
        .filter(|r| r.verdict == Verdict::Undecided)
        .count();
    let _ = writeln!(
        t,
        "\n{agree} of {} confirmations agree with the analysis{}. {}\n",
        all.len(),
        if undecided > 0 {
            format!("; {undecided} stayed undecided by the criterion")
        } else {
            String::new()
        },
        stability_text(results)
    );
    if !results.map_runs.is_empty() {
        t.push_str(&map_text(config, results));
    }

    // Table 4
    t.push_str("## Table 4: H-infinity norms on the nominal plant\n\n");
    t.push_str(&hinf_table(results));
    t.push('\n');

    if let Some(m) = &results.multisine {
        t.push_str(&multisine_text(config, results, m));
    }

    t.push_str("## Where the nonlinear plant departs from the linear analysis\n\n");
    t.push_str(&departures(config, results));
    t.push('\n');

    t.push_str("## Interpretation\n\n");
    t.push_str(&interpretation(config, results));
    t.push('\n');

    t.push_str("## Files\n\n");
    for f in files {
        let _ = writeln!(t, "- [`{0}`]({0})", f.display());
    }
    t.push_str("- `scenarios/`: the system file of every co-simulation\n");
    if config.keep_runs {
        t.push_str(
            "- `runs/`: the CSV result of every co-simulation, as `harness run` writes it\n",
        );
    }
    if config.plots {
        t.push_str("\n## Figures\n\n");
        for f in files
            .iter()
            .filter(|f| f.extension().is_some_and(|e| e == "svg"))
        {
            let _ = writeln!(t, "![{0}]({0})\n", f.display());
        }
    }
    let name = PathBuf::from("report.md");
    let path = out.join(&name);
    std::fs::write(&path, t).map_err(|e| PaperError::io(&path, e))?;
    Ok(name)
}

/// A few lines for the console: every check, and the times.
pub fn summary(results: &Results) -> String {
    let mut out = String::new();
    for c in &results.checks {
        let _ = writeln!(
            out,
            "{}: {} ({})",
            if c.passed { "pass" } else { "FAIL" },
            c.name,
            c.detail
        );
    }
    let _ = write!(
        out,
        "{} co-simulations in {:.1} s, analysis {:.1} s, output {:.1} s",
        results.timings.runs,
        results.timings.cosim.as_secs_f64(),
        results.timings.analysis.as_secs_f64(),
        results.timings.output.as_secs_f64(),
    );
    out
}

/// The co-simulated stability map over `J/J_n` and `B/B_n`.
fn map_text(config: &Config, results: &Results) -> String {
    let mut t = String::from("## The stability map, co-simulated\n\n");
    let m = &config.map;
    let count = |o: MapOutcome| results.map_runs.iter().filter(|p| p.outcome == o).count();
    let _ =
        writeln!(
        t,
        "The rigid plant at every `J/J_n` in {{{}}} and `B/B_n` in {{{}}}, for {} under {}, by \
         the criterion of table 3; each point is compared with the sampled-loop analysis at its \
         `J` and `B`. A point within {} % of a boundary of the sampled loop (`|J/J_boundary - \
         1| <= {}`) may stay undecided, and is counted as such. Of {} points {} agree, {} \
         disagree, {} are undecided near a boundary and {} undecided farther from one \
         (`stability_map_runs.csv`, `stability_map.svg`).\n",
        m.cosim_ratios.iter().map(|x| sig(*x, 3)).collect::<Vec<_>>().join(", "),
        m.cosim_b_ratios.iter().map(|x| sig(*x, 3)).collect::<Vec<_>>().join(", "),
        list(
            &config
                .stability_controllers
                .iter()
                .map(|c| c.label().to_string())
                .collect::<Vec<_>>()
        ),
        list(
            &config
                .stability_algorithms
                .iter()
                .map(|a| algorithm_name(*a).to_string())
                .collect::<Vec<_>>()
        ),
        100.0 * findings::MAP_MARGIN,
        findings::MAP_MARGIN,
        results.map_runs.len(),
        count(MapOutcome::Agrees),
        count(MapOutcome::Disagrees),
        count(MapOutcome::UndecidedNearBoundary),
        count(MapOutcome::UndecidedFar),
    );
    let odd: Vec<&crate::pipeline::MapPoint> = results
        .map_runs
        .iter()
        .filter(|p| p.outcome != MapOutcome::Agrees)
        .collect();
    if !odd.is_empty() {
        t.push_str(
            "| controller | master | J/J_n | B/B_n | analysis | co-simulation | distance to a boundary | outcome |\n\
             |---|---|---:|---:|---|---|---:|---|\n",
        );
        for p in odd {
            let r = &p.run;
            let _ = writeln!(
                t,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                r.spec.controller.label(),
                algorithm_name(r.spec.algorithm),
                sig(r.spec.j_ratio, 3),
                sig(r.spec.b_ratio, 3),
                if r.spec.expected_stable {
                    "stable"
                } else {
                    "unstable"
                },
                r.verdict.word(),
                p.boundary_distance
                    .map(|d| format!("{:.1} %", 100.0 * d))
                    .unwrap_or_else(|| "none".into()),
                outcome_word(p.outcome)
            );
        }
        t.push('\n');
    }
    t
}

/// Interpolates a response between the excited lines at `f`: magnitude on log-log axes,
/// phase linearly in log f. `None` outside the lines.
fn interpolate(lines: &[crate::multisine::Line], f: f64) -> Option<(f64, f64)> {
    let i = lines
        .windows(2)
        .position(|w| w[0].freq <= f && f <= w[1].freq)?;
    let (a, b) = (&lines[i], &lines[i + 1]);
    let x = (f.ln() - a.freq.ln()) / (b.freq.ln() - a.freq.ln());
    let mag = (a.mag.ln() + x * (b.mag.ln() - a.mag.ln())).exp();
    let dphi = crate::fit::wrap_deg(b.phase_deg - a.phase_deg);
    Some((mag, crate::fit::wrap_deg(a.phase_deg + x * dphi)))
}

/// The frequency-response identification section.
fn multisine_text(
    config: &Config,
    results: &Results,
    m: &crate::pipeline::MultisineResults,
) -> String {
    let d = &m.design;
    let f = d.frequencies();
    let mut t = String::from("## Frequency response by co-simulation: an odd multisine\n\n");
    let slowest = m
        .slowest
        .iter()
        .map(|(c, tau)| format!("{} {} s", c.label(), sig(*tau, 3)))
        .collect::<Vec<_>>();
    let _ =
        writeln!(
        t,
        "One co-simulation per controller and plant, `tau_ext` a multisine of period `T = {} s`: \
         {} lines at odd multiples of `1/T`, log-spread from {} Hz (k = {}) to {} Hz (k = {}); \
         the even lines and the odd lines between the excited ones carry nothing, and measure \
         distortion. Every line has amplitude {} N m, so that the RMS, {} N m, is that of the {} \
         N m sine of table 1. Phases: Schroeder's (crest factor {}), then {} iterations of \
         clipping, giving a crest factor of {} on the design grid and {} at the 1 kHz samples \
         the plant receives (`multisine_design.csv`; the system files in `scenarios/` carry \
         every line's frequency, amplitude and phase). The slowest closed-loop time constant of \
         the sampled loop on the nominal plant is {}; the runs settle for {} s (at least {} of \
         the slowest), then {} whole period{} of {} s are fitted: the response at each line is \
         the ratio of the discrete Fourier coefficients of `theta` and `tau_ext`.\n",
        d.period,
        d.harmonics.len(),
        sig(f[0], 3),
        d.harmonics[0],
        sig(*f.last().unwrap_or(&0.0), 4),
        d.harmonics.last().copied().unwrap_or(0),
        sig(d.amplitude, 4),
        sig(d.rms(), 4),
        config.compliance_amplitude,
        sig(d.crest_schroeder, 3),
        config.multisine.as_ref().map(|c| c.spec.iterations).unwrap_or(0),
        sig(d.crest_design, 3),
        sig(m.crest_sampled, 3),
        list(&slowest),
        m.settle,
        config.multisine.as_ref().map(|c| c.settle_time_constants).unwrap_or(0.0),
        m.periods,
        if m.periods == 1 { "" } else { "s" },
        d.period
    );
    t.push_str(
        "On the rigid plant, against the sampled-loop analysis at every line:\n\n\
         | controller | lines | largest \\|mag/sampled - 1\\| | largest \\|phase difference\\| [deg] | odd unexcited / excited | even unexcited / excited |\n\
         |---|---:|---:|---:|---:|---:|\n",
    );
    for row in m
        .rows
        .iter()
        .filter(|r| r.run.spec.plant == PlantKind::Rigid)
    {
        let (dm, dp) = row.worst_vs_sampled();
        let e = &row.run.estimate;
        let _ = writeln!(
            t,
            "| {} | {} | {:.1e} | {:.1e} | {:.1e} | {:.1e} |",
            row.run.spec.controller.label(),
            e.lines.len(),
            dm,
            dp,
            e.odd_distortion,
            e.even_distortion
        );
    }
    let two: Vec<&crate::pipeline::MultisineRow> = m
        .rows
        .iter()
        .filter(|r| r.run.spec.plant == PlantKind::TwoInertia)
        .collect();
    if !two.is_empty() {
        t.push_str(
            "\nOn the two-inertia plant the same excitation gives a best linear approximation \
             (BLA), which depends on the excitation; `multisine_two_inertia.svg` shows it with \
             the single-sine values of table 1 and the analytic curves. At the single-sine \
             frequencies (the BLA interpolated between its neighbouring lines):\n\n\
             | controller | f [Hz] | single sine | BLA | analytic, sampled | BLA / single sine - 1 | BLA / analytic - 1 | odd unexcited / excited |\n\
             |---|---:|---:|---:|---:|---:|---:|---:|\n",
        );
        for row in &two {
            let c = row.run.spec.controller;
            for r in results.compliance.iter().filter(|r| r.controller == c) {
                let (Some(n), Some((bla, _))) = (
                    r.nonlinear.as_ref(),
                    interpolate(&row.run.estimate.lines, r.freq),
                ) else {
                    continue;
                };
                let _ = writeln!(
                    t,
                    "| {} | {} | {} | {} | {} | {:+.1} % | {:+.1} % | {:.1e} |",
                    c.label(),
                    r.freq,
                    sig(n.compliance, 4),
                    sig(bla, 4),
                    sig(r.analytic.discrete.mag, 4),
                    100.0 * (bla / n.compliance - 1.0),
                    100.0 * (bla / r.analytic.discrete.mag - 1.0),
                    row.run.estimate.odd_distortion
                );
            }
        }
        t.push_str("\nEvery line of every run is in `multisine_lines.csv`.\n");
    }
    t.push('\n');
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(sig(0.010853, 4), "0.01085");
        assert_eq!(sig(56.18, 3), "56.2");
        assert_eq!(sig(1234.4, 2), "1200");
        assert_eq!(sig(324.4, 2), "320");
        assert_eq!(sig(-1250.0, 2), "-1300");
        assert_eq!(sig(9.96, 2), "10");
        assert_eq!(sig(0.0996, 2), "0.10");
        assert_eq!(sig(99.5, 3), "99.5");
        assert_eq!(sig(0.0, 3), "0");
    }

    #[test]
    fn range_texts() {
        let r = |lower, upper| StabilityRange { lower, upper };
        assert_eq!(range_text(&r(None, None), 3), "all J");
        assert_eq!(range_text(&r(Some(0.05136), None), 3), "> 0.0514");
        assert_eq!(range_text(&r(None, Some(56.18)), 3), "< 56.2");
        assert_eq!(
            range_text(&r(Some(0.0607), Some(54.77)), 4),
            "0.06070 .. 54.77"
        );
    }
}
