//! Table 2, the tracking of FSIC with and without feedforward, and what the feedforward does.

use std::fmt::Write as _;

use super::format::sig;
use crate::cases::Config;
use crate::results::Results;

/// The section of table 2.
pub(super) fn table2(config: &Config, results: &Results) -> String {
    let mut t = String::new();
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

    t
}

/// What the feedforward does, from the findings.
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
