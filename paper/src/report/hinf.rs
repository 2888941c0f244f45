//! Table 4, the H-infinity norms on the nominal plant.

use std::fmt::Write as _;

use fsic::QMode;

use super::format::sig;
use crate::results::Results;

/// The section of table 4.
pub(super) fn table4(results: &Results) -> String {
    let mut t = String::new();
    t.push_str("## Table 4: H-infinity norms on the nominal plant\n\n");
    t.push_str(&hinf_table(results));
    t.push('\n');

    t
}

/// Where a norm peaks: a frequency, or one end of the range.
fn peak_at(p: &fsic::analysis::Peak, f_min: f64, f_max: f64) -> String {
    if p.freq_hz >= 0.99 * f_max {
        "f -> inf".into()
    } else if p.freq_hz <= 1.01 * f_min {
        "f -> 0".into()
    } else {
        format!("{} Hz", sig(p.freq_hz, 3))
    }
}

/// The table of the norms and what it shows.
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
