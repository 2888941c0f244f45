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

use crate::cases::{algorithm_name, Config, Controller};
use crate::cosim::STEP;
use crate::error::PaperError;
use crate::experiments::{window, StabilityRole, StabilityRun, Verdict};
use crate::experiments::{ComplianceRun, PlantKind};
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

    let mut w = Csv::create(out, &name("stability_map_runs.csv"), &STABILITY_RUN_HEADER)?;
    for r in &results.map_runs {
        w.row(stability_run_cells(r))?;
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

/// The attribution table: two-inertia `theta` with each nonlinearity taken out, over the
/// rigid plant's.
fn attribution_table(rows: &[ComplianceRow]) -> String {
    let mut t = String::from(
        "| controller | f [Hz] | rigid | two-inertia | without friction | without backlash | \
         without both | theta_link/theta - 1, two-inertia | without both |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let Some(n) = &r.nonlinear else { continue };
        let find = |k: PlantKind| r.attribution.iter().find(|a| a.spec.plant == k);
        let cell = |k: PlantKind| {
            find(k)
                .map(|a| sig(a.compliance, 4))
                .unwrap_or_else(|| "-".into())
        };
        let gap = |a: &ComplianceRun| 100.0 * (a.compliance_link / a.compliance - 1.0);
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} | {} | {:+.1} % | {} |",
            r.controller.label(),
            r.freq,
            sig(r.linear.compliance, 4),
            sig(n.compliance, 4),
            cell(PlantKind::NoFriction),
            cell(PlantKind::NoBacklash),
            cell(PlantKind::NoFrictionNoBacklash),
            gap(n),
            find(PlantKind::NoFrictionNoBacklash)
                .map(|a| format!("{:+.1} %", gap(a)))
                .unwrap_or_else(|| "-".into()),
        );
    }
    t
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

fn departures(results: &Results) -> String {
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
    let variant = |r: &ComplianceRow, k: PlantKind| {
        r.attribution
            .iter()
            .find(|a| a.spec.plant == k)
            .map(|a| (a.compliance, a.compliance_link))
    };
    let _ = writeln!(
        t,
        "The two-inertia plant (`model = 1`) is a motor and a link coupled by a belt \
         with {} mrad of backlash and stiffness {} N m/rad, with Coulomb friction {} N m on the \
         motor and {} N m on the link ({} times that at rest, falling off above the Stribeck \
         velocity {} rad/s), a current loop with saturation and torque droop, and an encoder on \
         the motor. Its total inertia and viscous damping equal the nominal `J_n`, `B_n`, so \
         the linear analysis would predict the rigid plant's numbers. Table 1 shows it does \
         not: the ratio of the two-inertia `theta` to the rigid one ranges from {} to {}. To \
         find out why, the same runs were repeated with the friction taken out (`Fc_m = Fc_l = \
         0`), with the backlash taken out (`backlash = 0`), and with both:\n",
        sig(1e3 * d.backlash, 3),
        sig(d.k_belt, 4),
        d.fc_m,
        d.fc_l,
        d.fs_ratio,
        d.v_s,
        sig(
            rows.iter()
                .map(|r| full(r) / r.linear.compliance)
                .fold(f64::INFINITY, f64::min),
            3
        ),
        sig(
            rows.iter()
                .map(|r| full(r) / r.linear.compliance)
                .fold(0.0, f64::max),
            3
        ),
    );
    t.push_str(&attribution_table(&results.compliance));
    t.push('\n');
    let dev_full = max_dev(rows.iter().map(|r| full(r) / r.linear.compliance));
    let nofric: Vec<f64> = rows
        .iter()
        .filter_map(|r| variant(r, PlantKind::NoFriction).map(|v| v.0 / r.linear.compliance))
        .collect();
    let nobl: Vec<f64> = rows
        .iter()
        .filter_map(|r| variant(r, PlantKind::NoBacklash).map(|v| v.0 / full(r)))
        .collect();
    if !nofric.is_empty() && !nobl.is_empty() {
        let dev_nofric = max_dev(nofric.iter().copied());
        let dev_nobl = max_dev(nobl.iter().copied());
        let verdict = if dev_nofric < 0.2 * dev_full && dev_nobl < 0.2 * dev_full {
            "Friction is what moves `theta` away from the linear analysis."
        } else if dev_nofric < dev_full {
            "Friction accounts for most of the departure of `theta`; the rest comes from the \
             other nonlinearities."
        } else {
            "Friction alone does not account for the departure of `theta`."
        };
        let _ = writeln!(
            t,
            "Without friction the two-inertia `theta` is within {:.2} % of the rigid plant's for \
             every controller and frequency (with it: up to {:.0} %); without backlash it stays \
             within {:.1} % of the full two-inertia value. {verdict}\n",
            100.0 * dev_nofric,
            100.0 * dev_full,
            100.0 * dev_nobl
        );
    }
    // Where the joint moves more, not less.
    let larger: Vec<&&ComplianceRow> = rows
        .iter()
        .filter(|r| full(r) / r.linear.compliance > 1.05)
        .collect();
    let smaller = rows
        .iter()
        .filter(|r| full(r) / r.linear.compliance < 1.0)
        .count();
    let at_rest = d.fs_ratio * (d.fc_m + d.fc_l);
    let _ = write!(
        t,
        "In {smaller} of the {} runs the joint moves less than on the rigid plant: friction \
         absorbs part of the 0.5 N m push (up to {} N m at rest), and the motion is no longer a \
         sine (flat tops where the joint sticks at its turning points, Fig. 9; the sine fit \
         leaves a residual of up to {:.0} % of the amplitude).",
        rows.len(),
        sig(at_rest, 2),
        100.0
            * rows
                .iter()
                .filter_map(|r| r.nonlinear.as_ref())
                .map(|n| n.theta.residual_rms / n.theta.amplitude)
                .fold(0.0, f64::max)
    );
    if larger.is_empty() {
        t.push_str("\n\n");
    } else {
        let cases: Vec<String> = larger
            .iter()
            .map(|r| {
                let v = 2.0 * std::f64::consts::PI * r.freq * r.linear.theta.amplitude;
                format!(
                    "{} at {} Hz ({:+.0} %, peak velocity {} rad/s)",
                    r.controller.label(),
                    r.freq,
                    100.0 * (full(r) / r.linear.compliance - 1.0),
                    sig(v, 2)
                )
            })
            .collect();
        let slow = larger
            .iter()
            .all(|r| 2.0 * std::f64::consts::PI * r.freq * r.linear.theta.amplitude < d.v_s);
        let _ = writeln!(
            t,
            " It moves more, by over 5 %, in: {}.{}\n",
            cases.join("; "),
            if slow {
                format!(
                    " These are the slowest motions of controllers with an observer, all below \
                     the Stribeck velocity {} rad/s, where friction falls as speed rises: the \
                     joint sticks, and while it is stuck the observer, which sees no motion but a \
                     command, integrates (`1/(1 - Q)` has infinite gain at DC) and raises the \
                     torque until the static friction breaks; the joint then jumps as the \
                     friction drops to its Coulomb value and overshoots. That stick-slip is the \
                     staircase of FSIC at 0.1 Hz in Fig. 9, and its fundamental is larger than the \
                     linear response. PD only has no integrating action and just sticks.",
                    d.v_s
                )
            } else {
                String::new()
            }
        );
    }
    let gaps = |k: Option<PlantKind>| -> f64 {
        rows.iter()
            .filter_map(|r| match k {
                None => r
                    .nonlinear
                    .as_ref()
                    .map(|n| (n.compliance, n.compliance_link)),
                Some(k) => variant(r, k),
            })
            .map(|(th, tl)| (tl / th - 1.0).abs())
            .fold(0.0, f64::max)
    };
    let by_amplitude = |r: &&&ComplianceRow| r.linear.theta.amplitude;
    let smallest = rows
        .iter()
        .min_by(|a, b| by_amplitude(a).total_cmp(&by_amplitude(b)));
    let largest = rows
        .iter()
        .max_by(|a, b| by_amplitude(a).total_cmp(&by_amplitude(b)));
    let share = |r: Option<&&ComplianceRow>| {
        r.map(|r| {
            format!(
                "{} % of the {} mrad of {} at {} Hz",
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
        "The backlash and the belt show in the gap between `theta` (the motor encoder, what the \
         controller sees) and `theta_link`: up to {:.1} % with the backlash, {:.1} % without it, \
         and {:.1} % without friction and backlash, which is the belt's stretch `tau_s/k`. The \
         gap matters where the motion is small: the {} mrad backlash is {}, the smallest motion, \
         and {}, the largest.{} None of this is in the linear analysis: on this plant the \
         analytic columns of table 1 are a reference, not an oracle, and the rigid-plant column \
         is the one held to 2 %.\n",
        100.0 * gaps(None),
        100.0 * gaps(Some(PlantKind::NoBacklash)),
        100.0 * gaps(Some(PlantKind::NoFrictionNoBacklash)),
        sig(1e3 * d.backlash, 2),
        share(smallest),
        share(largest),
        rest_text(&rows),
    );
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
    let get = |c: Controller| {
        results
            .hinf
            .iter()
            .find(|r| r.controller == c)
            .map(|r| r.norms)
    };
    if let (Some(f), Some(c)) = (get(Controller::Fsic), get(Controller::Conventional)) {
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
                "; every sampled loop's `|S|` peaks above 1 above 100 Hz, an effect of the \
                 sampling, not of the Q filter"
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
    let mut ratios: Vec<f64> = results
        .tracking
        .iter()
        .map(|r| r.run.spec.j_ratio)
        .collect();
    ratios.sort_by(f64::total_cmp);
    ratios.dedup();
    for ratio in ratios {
        let pairs: Vec<(f64, f64, f64)> = results
            .tracking
            .iter()
            .filter(|r| r.run.spec.j_ratio == ratio && r.run.spec.feedforward)
            .filter_map(|ff| {
                results
                    .tracking
                    .iter()
                    .find(|n| {
                        n.run.spec.j_ratio == ratio
                            && !n.run.spec.feedforward
                            && n.run.spec.freq == ff.run.spec.freq
                    })
                    .map(|n| (ff.run.spec.freq, ff.run.rms_error, n.run.rms_error))
            })
            .collect();
        if pairs.is_empty() {
            continue;
        }
        let lo = pairs
            .iter()
            .map(|p| p.1 / p.2)
            .fold(f64::INFINITY, f64::min);
        let hi = pairs.iter().map(|p| p.1 / p.2).fold(0.0, f64::max);
        let always = pairs.iter().all(|p| p.1 < p.2);
        let _ = write!(
            out,
            " At `J = {ratio} J_n` the feedforward leaves {} % .. {} % of the RMS error without it{}.",
            sig(100.0 * lo, 2),
            sig(100.0 * hi, 2),
            if always {
                " at every frequency"
            } else {
                ", and at some frequency more than without it"
            }
        );
    }
    out.push_str(
        " Without feedforward the error is the feedback's (`|e/r| = |S_fb|` on the nominal plant); \
         with it the error is what the feedforward's nominal model gets wrong, which is nearly \
         nothing on the nominal plant and grows with frequency when the inertia is twice the \
         model's: model mismatch is what makes the feedforward matter.",
    );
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
             (Nyquist: 500 Hz): a light joint with the derivative gain at 1 kHz; just below it \
             the command saturates within a fraction of a second and stays in a limit cycle. ",
            sig(lo, 3),
            sig(hi, 3)
        );
    }
    let (n, lo, hi) = modes(|r| r.upper_mode);
    if n > 0 {
        let _ = write!(
            t,
            "At an upper boundary it is a slow oscillation at {} .. {} Hz that grows or decays by \
             a factor e only over tens of thousands of steps, which is why the runs last 60 s. ",
            sig(lo, 3),
            sig(hi, 3)
        );
    }
    let mut narrower = Vec::new();
    for c in Controller::ALL {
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
    let _ = writeln!(
        t,
        "- Controller: the paper's parameters (`J_n = 0.00892`, `B_n = 0.0625`, `K_p = 3`, \
         `K_d = 1`, `tau_q = 1/(2 pi 3)`, `tau_l = 1/(2 pi 0.7)`, `tau_u = 1/(2 pi 0.5)`, \
         `Ts = {} s`); only `q_mode` and `feedforward` vary.",
        STEP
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
    let _ = writeln!(
        t,
        "- Robust stability (table 3, stability map): {} s from `theta0 = {}` rad with nothing \
         driving the loop, rigid plant `B = B_n`, at 0.9x and 1.1x of each analytic `J/J_n` \
         boundary and at `J/J_n` in {:?}, under {}. Stable if `max |theta|` over the last 5 s \
         is below 0.1x the offset; unstable if `|theta|` exceeds 10x the offset, `saturated` \
         becomes true, or the run ends early or fails.",
        config.stability_stop,
        config.stability_offset,
        config.map.cosim_ratios,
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
    let map_agree = results.map_runs.iter().filter(|r| r.agrees()).count();
    let _ = writeln!(
        t,
        "The stability map (`stability_map.svg`) also co-simulates {} further points at `B = B_n`; \
         {} of them agree with the analysis.\n",
        results.map_runs.len(),
        map_agree
    );

    // Table 4
    t.push_str("## Table 4: H-infinity norms on the nominal plant\n\n");
    t.push_str(&hinf_table(results));
    t.push('\n');

    t.push_str("## Where the nonlinear plant departs from the linear analysis, and why\n\n");
    t.push_str(&departures(results));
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

/// A few lines for the console: the checks of tables 1 and 3.
pub fn summary(results: &Results) -> String {
    let worst = results
        .compliance
        .iter()
        .map(|r| {
            r.rel_diff_discrete()
                .abs()
                .max(r.rel_diff_continuous().abs())
        })
        .fold(0.0, f64::max);
    let runs: Vec<&StabilityRun> = results
        .stability
        .iter()
        .flat_map(|r| r.runs.iter())
        .collect();
    let agree = runs.iter().filter(|r| r.agrees()).count();
    let map_agree = results.map_runs.iter().filter(|r| r.agrees()).count();
    format!(
        "table 1: rigid-plant compliance within {:.3} % of the analysis ({} points, limit {} %)\n\
         table 3: {agree}/{} boundary confirmations agree; stability map {map_agree}/{} points \
         agree\n\
         {} co-simulations in {:.1} s, analysis {:.1} s, output {:.1} s",
        100.0 * worst,
        results.compliance.len(),
        100.0 * COMPLIANCE_TOLERANCE,
        runs.len(),
        results.map_runs.len(),
        results.timings.runs,
        results.timings.cosim.as_secs_f64(),
        results.timings.analysis.as_secs_f64(),
        results.timings.output.as_secs_f64(),
    )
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
