//! The findings the report states, as typed values computed from the runs, and the rules
//! that compute them.
//!
//! Every sentence of `report.md` that reads as a finding is rendered from one of these values
//! ([`crate::report`]); a rule decides a verdict from measured numbers with one stated
//! threshold, and each verdict it can reach has a unit test on synthetic numbers below;
//! [`compute`] applies the rules to the runs of a [`Results`].
//! Explanations of a mechanism that no run measures are not here: the report prints them
//! under a heading that says they are interpretation.

use crate::experiments::PlantKind;
use crate::results::{AttributionRow, Findings, Results, StickRow};

/// A nonlinearity matters to a compliance value when taking it out changes the value by
/// more than this, relative.
pub const ATTRIBUTION_THRESHOLD: f64 = 0.02;

/// Stick-slip holds in a run where the link is stuck for more than this fraction of the fit
/// window.
pub const STICK_THRESHOLD: f64 = 0.10;

/// The link counts as stuck while `|omega_link|` is below this many times the friction's
/// regularisation velocity `eps` (and the net non-friction torque is below static friction).
pub const STUCK_VELOCITY_EPS: f64 = 2.0;

/// Which nonlinearity moves the two-inertia compliance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Cause {
    /// Taking out friction changes it; taking out backlash does not.
    Friction,
    /// Taking out backlash changes it; taking out friction does not.
    Backlash,
    /// Taking out either changes it.
    Both,
    /// Neither alone changes it, but taking out both does.
    Interaction,
    /// Nothing changes it.
    Neither,
}

impl Cause {
    /// All verdicts, in the order the report lists them.
    pub const ALL: [Cause; 5] = [
        Cause::Friction,
        Cause::Backlash,
        Cause::Both,
        Cause::Interaction,
        Cause::Neither,
    ];

    /// The verdict in words.
    pub fn word(self) -> &'static str {
        match self {
            Cause::Friction => "friction",
            Cause::Backlash => "backlash",
            Cause::Both => "friction and backlash",
            Cause::Interaction => "an interaction of friction and backlash",
            Cause::Neither => "neither",
        }
    }
}

/// The attribution of one two-inertia compliance value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attribution {
    /// `|C - C_nofriction| / C`.
    pub e_f: f64,
    /// `|C - C_nobacklash| / C`.
    pub e_b: f64,
    /// `|C - C_nofriction_nobacklash| / C`.
    pub e_fb: f64,
    /// The verdict.
    pub cause: Cause,
}

/// Attributes the two-inertia compliance `c` from the runs with friction, backlash and both
/// taken out, with the relative `threshold`.
pub fn attribute(
    c: f64,
    no_friction: f64,
    no_backlash: f64,
    no_both: f64,
    threshold: f64,
) -> Attribution {
    let rel = |x: f64| ((c - x) / c).abs();
    let (e_f, e_b, e_fb) = (rel(no_friction), rel(no_backlash), rel(no_both));
    let cause = match (e_f > threshold, e_b > threshold) {
        (true, true) => Cause::Both,
        (true, false) => Cause::Friction,
        (false, true) => Cause::Backlash,
        (false, false) if e_fb > threshold => Cause::Interaction,
        (false, false) => Cause::Neither,
    };
    Attribution {
        e_f,
        e_b,
        e_fb,
        cause,
    }
}

/// The fraction of samples in which the link is stuck: `|omega_link| < 2 eps` while the net
/// non-friction torque on it, `|tau_belt + tau_ext|`, is below its static friction
/// `static_friction`. The slices hold the same samples; none gives 0.
pub fn stuck_fraction(
    omega_link: &[f64],
    net_torque: &[f64],
    eps: f64,
    static_friction: f64,
) -> f64 {
    let n = omega_link.len().min(net_torque.len());
    if n == 0 {
        return 0.0;
    }
    let stuck = omega_link
        .iter()
        .zip(net_torque)
        .filter(|(w, tau)| w.abs() < STUCK_VELOCITY_EPS * eps && tau.abs() < static_friction)
        .count();
    stuck as f64 / n as f64
}

/// Whether a run shows stick-slip by the measured stuck fraction.
pub fn sticks(stuck_fraction: f64) -> bool {
    stuck_fraction > STICK_THRESHOLD
}

/// What the feedforward does at one plant inertia, from the co-simulated RMS errors with and
/// without it at each frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedforwardEffect {
    /// `J/J_n`.
    pub j_ratio: f64,
    /// `(f, RMS with, RMS without)`, by increasing frequency.
    pub points: Vec<(f64, f64, f64)>,
}

impl FeedforwardEffect {
    /// `RMS with / RMS without` at each frequency.
    pub fn shares(&self) -> Vec<f64> {
        self.points.iter().map(|p| p.1 / p.2).collect()
    }

    /// Smallest and largest share.
    pub fn share_range(&self) -> (f64, f64) {
        let s = self.shares();
        (
            s.iter().copied().fold(f64::INFINITY, f64::min),
            s.iter().copied().fold(0.0, f64::max),
        )
    }

    /// The feedforward lowers the RMS error at every frequency.
    pub fn lowers_everywhere(&self) -> bool {
        self.points.iter().all(|p| p.1 < p.2)
    }

    /// The RMS error with feedforward rises with frequency at every step of the grid.
    pub fn error_rises_with_frequency(&self) -> bool {
        self.points.len() >= 2 && self.points.windows(2).all(|w| w[1].1 > w[0].1)
    }
}

/// At every frequency both inertias share, the feedforward leaves a larger share of the error
/// on the plant `b` than on the plant `a`; `None` when they share no frequency.
pub fn share_larger_everywhere(a: &FeedforwardEffect, b: &FeedforwardEffect) -> Option<bool> {
    let mut any = false;
    for pa in &a.points {
        if let Some(pb) = b.points.iter().find(|p| p.0 == pa.0) {
            any = true;
            if pb.1 / pb.2 <= pa.1 / pa.2 {
                return Some(false);
            }
        }
    }
    any.then_some(true)
}

/// How a point of the co-simulated stability map compares with the sampled-loop analysis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MapOutcome {
    /// Decided, as the analysis says.
    Agrees,
    /// Decided, against the analysis.
    Disagrees,
    /// Undecided within the margin of a boundary: allowed, and counted.
    UndecidedNearBoundary,
    /// Undecided far from any boundary.
    UndecidedFar,
}

impl MapOutcome {
    /// The outcome in words.
    pub fn word(self) -> &'static str {
        match self {
            MapOutcome::Agrees => "agrees",
            MapOutcome::Disagrees => "disagrees",
            MapOutcome::UndecidedNearBoundary => "undecided near a boundary",
            MapOutcome::UndecidedFar => "undecided far from a boundary",
        }
    }
}

/// Relative distance from a boundary within which a map point may stay undecided.
pub const MAP_MARGIN: f64 = 0.10;

/// Classifies a map point: `decided` is `Some(stable)` for a decided run, `expected_stable`
/// the analysis's verdict, `distance` the relative distance `|J/J_boundary - 1|` to the
/// nearest boundary of the sampled loop at the point's `B` (`None`: no boundary).
pub fn map_outcome(
    decided: Option<bool>,
    expected_stable: bool,
    distance: Option<f64>,
) -> MapOutcome {
    match decided {
        Some(stable) if stable == expected_stable => MapOutcome::Agrees,
        Some(_) => MapOutcome::Disagrees,
        None if distance.is_some_and(|d| d <= MAP_MARGIN) => MapOutcome::UndecidedNearBoundary,
        None => MapOutcome::UndecidedFar,
    }
}

/// The findings of the runs in `results`.
pub fn compute(results: &Results) -> Findings {
    let mut attribution = Vec::new();
    let mut stick_slip = Vec::new();
    for r in &results.compliance {
        let Some(n) = &r.nonlinear else { continue };
        if let Some(b) = &n.belt {
            stick_slip.push(StickRow {
                controller: r.controller,
                freq: r.freq,
                stuck_fraction: b.stuck_fraction,
            });
        }
        let find = |k: PlantKind| {
            r.attribution
                .iter()
                .find(|a| a.spec.plant == k)
                .map(|a| a.compliance)
        };
        if let (Some(nf), Some(nb), Some(nfb)) = (
            find(PlantKind::NoFriction),
            find(PlantKind::NoBacklash),
            find(PlantKind::NoFrictionNoBacklash),
        ) {
            attribution.push(AttributionRow {
                controller: r.controller,
                freq: r.freq,
                attribution: attribute(n.compliance, nf, nb, nfb, ATTRIBUTION_THRESHOLD),
            });
        }
    }
    let mut ratios: Vec<f64> = results
        .tracking
        .iter()
        .map(|r| r.run.spec.j_ratio)
        .collect();
    ratios.sort_by(f64::total_cmp);
    ratios.dedup();
    let feedforward = ratios
        .into_iter()
        .filter_map(|j_ratio| {
            let mut points: Vec<(f64, f64, f64)> = results
                .tracking
                .iter()
                .filter(|r| r.run.spec.j_ratio == j_ratio && r.run.spec.feedforward)
                .filter_map(|ff| {
                    results
                        .tracking
                        .iter()
                        .find(|n| {
                            n.run.spec.j_ratio == j_ratio
                                && !n.run.spec.feedforward
                                && n.run.spec.freq == ff.run.spec.freq
                        })
                        .map(|n| (ff.run.spec.freq, ff.run.rms_error, n.run.rms_error))
                })
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            (!points.is_empty()).then_some(FeedforwardEffect { j_ratio, points })
        })
        .collect();
    Findings {
        attribution,
        stick_slip,
        feedforward,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attribution_reaches_every_verdict() {
        let t = ATTRIBUTION_THRESHOLD;
        // Friction: taking it out moves C by 10 %, backlash by 1 %.
        let a = attribute(1.0, 0.9, 0.99, 0.9, t);
        assert_eq!(a.cause, Cause::Friction);
        assert!((a.e_f - 0.1).abs() < 1e-12 && (a.e_b - 0.01).abs() < 1e-12);
        assert_eq!(attribute(1.0, 0.995, 1.05, 1.06, t).cause, Cause::Backlash);
        assert_eq!(attribute(1.0, 0.9, 1.05, 0.95, t).cause, Cause::Both);
        // Neither alone matters, both together do.
        let a = attribute(1.0, 1.01, 0.99, 0.95, t);
        assert_eq!(a.cause, Cause::Interaction);
        assert!((a.e_fb - 0.05).abs() < 1e-12);
        assert_eq!(attribute(1.0, 1.01, 0.99, 1.015, t).cause, Cause::Neither);
        // Exactly at the threshold does not count as mattering.
        assert_eq!(
            attribute(1.0, 0.98, 1.0, 1.0, 0.02 + 1e-12).cause,
            Cause::Neither
        );
    }

    #[test]
    fn stuck_fraction_counts_slow_and_held_samples() {
        let eps = 1e-3;
        let fs = 0.12;
        // Slow and held, slow but pushed past static friction, fast, slow and held.
        let w = [0.0, 1e-3, 0.5, -1.5e-3];
        let tau = [0.05, 0.2, 0.0, -0.1];
        assert!((stuck_fraction(&w, &tau, eps, fs) - 0.5).abs() < 1e-15);
        // No friction: never stuck.
        assert_eq!(stuck_fraction(&w, &tau, eps, 0.0), 0.0);
        assert_eq!(stuck_fraction(&[], &[], eps, fs), 0.0);
        assert!(sticks(0.5));
        assert!(!sticks(0.1));
        assert!(!sticks(0.0));
    }

    #[test]
    fn feedforward_effect_rules() {
        let nominal = FeedforwardEffect {
            j_ratio: 1.0,
            points: vec![(0.1, 1e-5, 1e-3), (0.4, 2e-5, 2e-3), (1.0, 5e-5, 5e-3)],
        };
        assert!(nominal.lowers_everywhere());
        assert!(nominal.error_rises_with_frequency());
        let (lo, hi) = nominal.share_range();
        assert!((lo - 0.01).abs() < 1e-12 && (hi - 0.01).abs() < 1e-12);
        let heavy = FeedforwardEffect {
            j_ratio: 2.0,
            points: vec![(0.1, 5e-4, 1e-3), (0.4, 3e-3, 2e-3), (1.0, 2e-3, 5e-3)],
        };
        assert!(!heavy.lowers_everywhere());
        assert!(!heavy.error_rises_with_frequency());
        assert_eq!(share_larger_everywhere(&nominal, &heavy), Some(true));
        assert_eq!(share_larger_everywhere(&heavy, &nominal), Some(false));
        let other = FeedforwardEffect {
            j_ratio: 3.0,
            points: vec![(0.7, 1.0, 1.0)],
        };
        assert_eq!(share_larger_everywhere(&nominal, &other), None);
    }

    #[test]
    fn map_outcomes() {
        assert_eq!(map_outcome(Some(true), true, None), MapOutcome::Agrees);
        assert_eq!(
            map_outcome(Some(false), true, Some(0.5)),
            MapOutcome::Disagrees
        );
        assert_eq!(
            map_outcome(None, true, Some(0.05)),
            MapOutcome::UndecidedNearBoundary
        );
        assert_eq!(
            map_outcome(None, false, Some(0.3)),
            MapOutcome::UndecidedFar
        );
        assert_eq!(map_outcome(None, false, None), MapOutcome::UndecidedFar);
    }
}
