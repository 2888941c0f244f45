//! The interpretation: mechanisms offered to explain the measured numbers, which no run
//! measures, under a heading that says so.

use std::fmt::Write as _;

use fsic::controller::ControllerParams;
use fsic::QMode;

use super::format::{list, sig};
use crate::cases::Config;
use crate::results::Results;

/// Q(0) of a controller from its parameters: 0 without an observer, 1 for the conventional
/// and the impedance-shaping Q, `1 - A/D` for FSPAC.
pub fn q_at_dc(c: QMode, p: &ControllerParams) -> f64 {
    match c {
        QMode::None => 0.0,
        QMode::Conventional | QMode::ImpedanceShaping => 1.0,
        QMode::Fspac => 1.0 - p.fspac_a / p.fspac_d,
    }
}

/// Explanations of what the runs show that no run measures.
pub(super) fn interpretation(config: &Config, results: &Results) -> String {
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
