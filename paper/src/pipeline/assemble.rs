//! The tables' rows from the measured runs: each run found by its spec and set beside the
//! analysis of the same case, in the order of the tables.

use fsic::analysis::LoopDelay;

use super::map::map_point;
use crate::analytic::{self, StabilityRanges};
use crate::cases::Config;
use crate::error::PaperError;
use crate::experiments::{ComplianceRun, PlantKind, StabilityRole, StabilityRun, TrackingRun};
use crate::results::{ComplianceRow, MapPoint, StabilityRow, TrackingRow};
use fsic::QMode;

/// Table 1: every compliance controller at every frequency, its rigid-plant run beside the
/// analysis, and its two-inertia runs if made.
pub(super) fn compliance_rows(
    config: &Config,
    runs: &[ComplianceRun],
) -> Result<Vec<ComplianceRow>, PaperError> {
    let mut compliance = Vec::new();
    for &c in &config.compliance_controllers {
        for &freq in &config.compliance_freqs {
            let find = |plant: PlantKind| {
                runs.iter()
                    .find(|r| {
                        r.spec.controller == c && r.spec.freq == freq && r.spec.plant == plant
                    })
                    .cloned()
            };
            let linear = find(PlantKind::Rigid).ok_or_else(|| {
                PaperError::Config(format!("no rigid-plant run of {} at {freq} Hz", c.label()))
            })?;
            compliance.push(ComplianceRow {
                controller: c,
                freq,
                analytic: analytic::compliance(c, freq)?,
                linear,
                nonlinear: find(PlantKind::TwoInertia),
                attribution: PlantKind::ATTRIBUTION
                    .iter()
                    .filter_map(|&k| find(k))
                    .collect(),
            });
        }
    }
    Ok(compliance)
}

/// Table 2: every tracking run beside its analysis, by inertia, feedforward first, frequency.
pub(super) fn tracking_rows(runs: Vec<TrackingRun>) -> Result<Vec<TrackingRow>, PaperError> {
    let mut tracking = Vec::new();
    for run in runs {
        let s = &run.spec;
        tracking.push(TrackingRow {
            analytic: analytic::tracking(s.feedforward, s.j_ratio, s.freq)?,
            run,
        });
    }
    tracking.sort_by(|a, b| {
        let key = |r: &TrackingRow| (r.run.spec.j_ratio, !r.run.spec.feedforward, r.run.spec.freq);
        let (ka, kb) = (key(a), key(b));
        ka.0.total_cmp(&kb.0)
            .then(ka.1.cmp(&kb.1))
            .then(ka.2.total_cmp(&kb.2))
    });
    Ok(tracking)
}

/// Table 3: every controller under every master, its ranges, its confirming runs by `J/J_n`, and
/// the critical modes at its boundaries.
pub(super) fn stability_rows(
    config: &Config,
    ranges: &[(QMode, StabilityRanges)],
    runs: &[StabilityRun],
) -> Result<Vec<StabilityRow>, PaperError> {
    let mut stability = Vec::new();
    for &(c, r) in ranges {
        for &alg in &config.stability_algorithms {
            let mut rs: Vec<StabilityRun> = runs
                .iter()
                .filter(|s| {
                    s.spec.controller == c
                        && s.spec.algorithm == alg
                        && matches!(s.spec.role, StabilityRole::Boundary { .. })
                })
                .cloned()
                .collect();
            rs.sort_by(|a, b| a.spec.j_ratio.total_cmp(&b.spec.j_ratio));
            let d = r.discrete(alg);
            let mode = |bound: Option<f64>| {
                bound
                    .map(|b| analytic::critical_mode(c, b, alg))
                    .transpose()
            };
            stability.push(StabilityRow {
                controller: c,
                algorithm: alg,
                ranges: r,
                runs: rs,
                lower_mode: mode(d.lower)?,
                upper_mode: mode(d.upper)?,
                upper_efold_steps: match d.upper {
                    Some(u) => {
                        let steps = |j: f64| {
                            analytic::critical_mode(c, j, alg).map(|m| 1.0 / m.0.ln().abs())
                        };
                        Some((steps(0.9 * u)?, steps(1.1 * u)?))
                    }
                    None => None,
                },
            });
        }
    }
    Ok(stability)
}

/// The co-simulated map: the map runs by controller, master, `B/B_n` and `J/J_n`, each placed
/// against the sampled loop's boundaries.
pub(super) fn map_points(runs: Vec<StabilityRun>) -> Result<Vec<MapPoint>, PaperError> {
    let mut map_runs: Vec<StabilityRun> = runs
        .into_iter()
        .filter(|s| s.spec.role == StabilityRole::Map)
        .collect();
    map_runs.sort_by(|a, b| {
        (a.spec.controller, a.spec.algorithm == LoopDelay::Jacobi)
            .cmp(&(b.spec.controller, b.spec.algorithm == LoopDelay::Jacobi))
            .then(a.spec.b_ratio.total_cmp(&b.spec.b_ratio))
            .then(a.spec.j_ratio.total_cmp(&b.spec.j_ratio))
    });
    map_runs.into_iter().map(map_point).collect()
}
