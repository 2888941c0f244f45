//! The checks of the job: each compares a measured number with the bound it must meet, and
//! `cargo xtask paper` fails, naming them, when any fails. The report lists them all.
//!
//! Why a module of its own: a check is a verdict on the results, not a sentence of the report
//! and not a finding (a finding is stated whatever its value; a check can fail the job).

use crate::cases::{algorithm_name, Config};
use crate::experiments::{PlantKind, StabilityRun};
use crate::findings::{self, MapOutcome};
use crate::report::sig;
use crate::results::{ComplianceRow, Results};

/// The tolerance of the linear compliance: co-simulated within 2 % of the analytic value.
pub const COMPLIANCE_TOLERANCE: f64 = 0.02;

/// One named check of the pipeline: the job fails when any fails.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// Short name, printed when it fails.
    pub name: String,
    /// Passed.
    pub passed: bool,
    /// What was measured against what bound.
    pub detail: String,
}

impl Check {
    /// A check from its outcome.
    pub fn new(name: impl Into<String>, passed: bool, detail: impl Into<String>) -> Check {
        Check {
            name: name.into(),
            passed,
            detail: detail.into(),
        }
    }
}

/// The names of the failed checks.
pub fn failed(checks: &[Check]) -> Vec<&str> {
    checks
        .iter()
        .filter(|c| !c.passed)
        .map(|c| c.name.as_str())
        .collect()
}

/// The relative tolerance of the rigid-plant compliance against the sampled-loop analysis.
pub const SAMPLED_TOLERANCE: f64 = 1e-5;

/// The checks of the job, by name.
pub fn checks(config: &Config, results: &Results) -> Vec<Check> {
    let mut out = Vec::new();
    let mismatches = results.controller_defaults.mismatches();
    out.push(Check::new(
        "controller FMU parameters are the analysis's",
        mismatches.is_empty(),
        if mismatches.is_empty() {
            "every start value equals the analysis's parameter".to_string()
        } else {
            mismatches
                .iter()
                .map(|(n, f, a)| format!("{n}: FMU {f}, analysis {a}"))
                .collect::<Vec<_>>()
                .join("; ")
        },
    ));
    let worst = |f: &dyn Fn(&ComplianceRow) -> f64| {
        results
            .compliance
            .iter()
            .map(|r| (f(r).abs(), r))
            .max_by(|a, b| a.0.total_cmp(&b.0))
    };
    if let Some((w, r)) = worst(&|r| r.rel_diff_continuous()) {
        out.push(Check::new(
            "rigid-plant compliance within 2 % of the continuous analysis",
            w <= COMPLIANCE_TOLERANCE,
            format!(
                "largest |difference| {:.3} % ({} at {} Hz), limit {} %",
                100.0 * w,
                r.controller.label(),
                r.freq,
                100.0 * COMPLIANCE_TOLERANCE
            ),
        ));
    }
    if let Some((w, r)) = worst(&|r| r.rel_diff_discrete()) {
        out.push(Check::new(
            "rigid-plant compliance within 1e-5 of the sampled analysis",
            w <= SAMPLED_TOLERANCE,
            format!(
                "largest |relative difference| {w:.1e} ({} at {} Hz), limit {SAMPLED_TOLERANCE:.0e}",
                r.controller.label(),
                r.freq
            ),
        ));
    }
    let confirmations: Vec<&StabilityRun> = results
        .stability
        .iter()
        .flat_map(|r| r.runs.iter())
        .collect();
    if !confirmations.is_empty() {
        let bad: Vec<String> = confirmations
            .iter()
            .filter(|r| !r.agrees())
            .map(|r| {
                format!(
                    "{} {} J/J_n = {}: {}",
                    r.spec.controller.label(),
                    algorithm_name(r.spec.algorithm),
                    sig(r.spec.j_ratio, 4),
                    r.verdict.word()
                )
            })
            .collect();
        out.push(Check::new(
            "every stability confirmation agrees with the analysis",
            bad.is_empty(),
            format!(
                "{} of {} agree{}",
                confirmations.len() - bad.len(),
                confirmations.len(),
                if bad.is_empty() {
                    String::new()
                } else {
                    format!("; not: {}", bad.join(", "))
                }
            ),
        ));
    }
    if !results.map_runs.is_empty() {
        let count = |o: MapOutcome| results.map_runs.iter().filter(|p| p.outcome == o).count();
        let bad: Vec<String> = results
            .map_runs
            .iter()
            .filter(|p| matches!(p.outcome, MapOutcome::Disagrees | MapOutcome::UndecidedFar))
            .map(|p| {
                format!(
                    "{} {} J/J_n = {}, B/B_n = {}: {}",
                    p.run.spec.controller.label(),
                    algorithm_name(p.run.spec.algorithm),
                    sig(p.run.spec.j_ratio, 3),
                    sig(p.run.spec.b_ratio, 3),
                    p.run.verdict.word()
                )
            })
            .collect();
        out.push(Check::new(
            "every decided point of the stability map agrees with the analysis",
            bad.is_empty(),
            format!(
                "{} agree, {} disagree, {} undecided within {} % of a boundary, {} undecided \
                 farther{}",
                count(MapOutcome::Agrees),
                count(MapOutcome::Disagrees),
                count(MapOutcome::UndecidedNearBoundary),
                100.0 * findings::MAP_MARGIN,
                count(MapOutcome::UndecidedFar),
                if bad.is_empty() {
                    String::new()
                } else {
                    format!("; {}", bad.join(", "))
                }
            ),
        ));
    }
    if let (Some(m), Some(mc)) = (&results.multisine, &config.multisine) {
        let target = mc.spec.crest_target;
        out.push(Check::new(
            "multisine crest factor at most its target",
            m.crest_sampled <= target,
            format!(
                "{} as the plant receives it (Schroeder phases: {}), target {target}",
                sig(m.crest_sampled, 3),
                sig(m.design.crest_schroeder, 3)
            ),
        ));
        let (tol_mag, tol_phase) = mc.tolerance;
        for row in m
            .rows
            .iter()
            .filter(|r| r.run.spec.plant == PlantKind::Rigid)
        {
            let (dm, dp) = row.worst_vs_sampled();
            out.push(Check::new(
                format!(
                    "multisine identification of {} on the rigid plant",
                    row.run.spec.controller.label()
                ),
                dm <= tol_mag && dp <= tol_phase && row.run.saturated_at.is_none(),
                format!(
                    "largest differences from the sampled analysis over {} lines: {:.1e} in \
                     magnitude (limit {}), {:.1e} degrees in phase (limit {}){}",
                    row.run.estimate.lines.len(),
                    dm,
                    tol_mag,
                    dp,
                    tol_phase,
                    if row.run.saturated_at.is_some() {
                        "; the command saturated"
                    } else {
                        ""
                    }
                ),
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_checks_are_named() {
        let checks = [
            Check::new("a", true, ""),
            Check::new("b", false, "x"),
            Check::new("c", false, "y"),
        ];
        assert_eq!(failed(&checks), vec!["b", "c"]);
    }
}
