//! Table 1, the compliance, and the section on where the two-inertia plant departs from the
//! linear analysis (friction or backlash, stick-slip, motor and link).

use std::fmt::Write as _;

use super::format::{list, max_dev, sig};
use crate::cases::Config;
use crate::checks::COMPLIANCE_TOLERANCE;
use crate::experiments::{ComplianceRun, PlantKind};
use crate::findings::{self, Cause};
use crate::results::{ComplianceRow, Results};

/// The section of table 1.
pub(super) fn table1(results: &Results) -> String {
    let mut t = String::new();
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

    t
}

/// The markdown table of compliance (also embedded in `docs/paper.md`).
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

/// The section on where the two-inertia plant departs from the linear analysis.
pub(super) fn departures(config: &Config, results: &Results) -> String {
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
