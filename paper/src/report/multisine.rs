//! The frequency-response identification by an odd multisine.

use std::fmt::Write as _;

use super::format::{list, sig};
use crate::cases::Config;
use crate::experiments::PlantKind;
use crate::multisine::Line;
use crate::results::{MultisineResults, MultisineRow, Results};

/// Interpolates a response between the excited lines at `f`: magnitude on log-log axes,
/// phase linearly in log f. `None` outside the lines.
fn interpolate(lines: &[Line], f: f64) -> Option<(f64, f64)> {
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
pub(super) fn multisine_text(config: &Config, results: &Results, m: &MultisineResults) -> String {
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
    let two: Vec<&MultisineRow> = m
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
