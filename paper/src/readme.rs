//! The block of the documentation page `docs/paper.md` that the paper writes: everything between
//! [`BEGIN`] and [`END`] is rendered from the results ([`block`]), so that the page states
//! only numbers the current code computes. `cargo xtask paper` rewrites it; a test of
//! `cargo xtask test` recomputes it from the runs it needs ([`Config::readme`]) and fails when
//! the page differs.

use std::fmt::Write as _;

use fsic::analysis::LoopDelay;
use fsic::QMode;

use crate::cases::{Config, MapGrid};
use crate::error::PaperError;
use crate::experiments::window;
use crate::report::sig;
use crate::results::Results;

/// The line that opens the generated block.
pub const BEGIN: &str = "<!-- paper:begin -->";
/// The line that closes it.
pub const END: &str = "<!-- paper:end -->";

impl Config {
    /// The runs the generated block needs, and nothing else: the compliance experiment on both
    /// plants, FSIC's tracking at 1 Hz on the nominal plant, and the analytic stability
    /// ranges (no confirmation runs, no map, no multisine, no plots).
    pub fn readme() -> Config {
        Config {
            attribution: false,
            tracking_freqs: vec![1.0],
            tracking_inertia_ratios: vec![1.0],
            stability_runs: false,
            multisine: None,
            map: MapGrid {
                j_cells: 2,
                b_cells: 1,
                b_lines: 2,
                cosim_ratios: Vec::new(),
                cosim_b_ratios: Vec::new(),
                ..Config::paper().map
            },
            plots: false,
            progress: false,
            ..Config::paper()
        }
    }
}

fn compliance_of(results: &Results, c: QMode, f: f64) -> Option<f64> {
    results
        .compliance
        .iter()
        .find(|r| r.controller == c && r.freq == f)
        .map(|r| r.linear.compliance)
}

/// The generated block, without the marker lines.
pub fn block(config: &Config, results: &Results) -> Result<String, PaperError> {
    let missing = |what: &str| PaperError::Config(format!("the generated block needs {what}"));
    let mut t = String::new();
    let a = config.compliance_amplitude;
    let freqs = &config.compliance_freqs;
    let f0 = *freqs
        .first()
        .ok_or_else(|| missing("compliance frequencies"))?;
    let worst_d = results
        .compliance
        .iter()
        .map(|r| r.rel_diff_discrete().abs())
        .fold(0.0, f64::max);
    let worst_c = results
        .compliance
        .iter()
        .map(|r| r.rel_diff_continuous().abs())
        .fold(0.0, f64::max);
    let _ = writeln!(
        t,
        "Compliance `|theta/tau_ext|` in rad/(N m) under `tau_ext = {a} sin(2 pi f t)` N m, \
         measured by a least-squares sine fit over whole periods after {} s (Gauss-Seidel, \
         controller first, `H = Ts = 1 ms`). The analytic column is the paper's continuous-time \
         loop on the nominal plant; the rigid-plant co-simulation agrees with the sampled-loop \
         analysis to {:.0e} (relative) and with the continuous one within {} % (the difference \
         is the 1 kHz sampling).\n",
        window(config, f0).0,
        worst_d,
        sig(100.0 * worst_c, 2)
    );
    t.push_str(
        "| controller | f [Hz] | analytic (continuous) | co-simulated, rigid plant | difference | \
         co-simulated, two-inertia plant |\n|---|---:|---:|---:|---:|---:|\n",
    );
    for r in &results.compliance {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {:+.2} % | {} |",
            r.controller.label(),
            r.freq,
            sig(r.analytic.continuous.mag, 4),
            sig(r.linear.compliance, 4),
            100.0 * r.rel_diff_continuous(),
            r.nonlinear
                .as_ref()
                .map(|n| sig(n.compliance, 4))
                .unwrap_or_else(|| "-".into())
        );
    }
    t.push('\n');

    let mrad = |c: QMode, f: f64| compliance_of(results, c, f).map(|x| 1e3 * a * x);
    let over = |c: QMode, fs: &[f64]| -> Option<(f64, f64)> {
        let v: Vec<f64> = fs.iter().filter_map(|&f| mrad(c, f)).collect();
        (!v.is_empty()).then(|| {
            (
                v.iter().copied().fold(f64::INFINITY, f64::min),
                v.iter().copied().fold(0.0, f64::max),
            )
        })
    };
    let hand: Vec<f64> = freqs
        .iter()
        .copied()
        .filter(|f| (0.4..=0.7).contains(f))
        .collect();
    let pd0 = mrad(QMode::None, f0).ok_or_else(|| missing("PD only"))?;
    let (conv_lo, conv_hi) =
        over(QMode::Conventional, freqs).ok_or_else(|| missing("the conventional DOB"))?;
    let fsic0 = mrad(QMode::ImpedanceShaping, f0).ok_or_else(|| missing("FSIC"))?;
    let (fsic_lo, fsic_hi) = over(QMode::ImpedanceShaping, &hand).ok_or_else(|| missing("FSIC"))?;
    let times: Vec<f64> = hand
        .iter()
        .filter_map(|&f| Some(mrad(QMode::ImpedanceShaping, f)? / mrad(QMode::Conventional, f)?))
        .collect();
    let pd_hand = over(QMode::None, &hand).ok_or_else(|| missing("PD only"))?;
    let track = |ff: bool| {
        results
            .tracking
            .iter()
            .find(|r| {
                r.run.spec.j_ratio == 1.0 && r.run.spec.freq == 1.0 && r.run.spec.feedforward == ff
            })
            .map(|r| r.run.rms_error)
            .ok_or_else(|| missing("FSIC's tracking at 1 Hz"))
    };
    let upper = |c: QMode| {
        results
            .stability
            .iter()
            .find(|r| r.controller == c && r.algorithm == LoopDelay::GaussSeidel)
            .and_then(|r| r.ranges.gauss_seidel.upper)
            .ok_or_else(|| missing("the Gauss-Seidel stability ranges"))
    };
    let fspac0 = compliance_of(results, QMode::Fspac, f0).ok_or_else(|| missing("FSPAC"))?;
    let pd0c = compliance_of(results, QMode::None, f0).ok_or_else(|| missing("PD only"))?;
    let two: Vec<f64> = results
        .compliance
        .iter()
        .filter_map(|r| {
            r.nonlinear
                .as_ref()
                .map(|n| n.compliance / r.linear.compliance - 1.0)
        })
        .collect();
    let _ = writeln!(
        t,
        "In numbers: with PD only a {a} N m push at {f0} Hz moves the joint {} mrad. The \
         conventional observer holds it to {} .. {} mrad at {} .. {} Hz. FSIC moves it {} mrad \
         at {f0} Hz ({} % of PD's) and {} .. {} mrad at {} .. {} Hz (PD: {} .. {} mrad), {} .. {} \
         times the conventional observer. With the feedforward FSIC tracks a {} rad reference \
         at 1 Hz with a {} mrad RMS error ({} mrad without feedforward). The sampled loop at \
         1 kHz (Gauss-Seidel) stays stable up to {} times the nominal inertia with FSIC and {} \
         with the conventional observer (report table 3). FSPAC's compliance at {f0} Hz is {} \
         rad/(N m), {} times PD's. On the two-inertia plant the compliance differs from the \
         rigid plant's by {} % .. {} % (the report attributes it, run by run).",
        sig(pd0, 3),
        sig(conv_lo, 2),
        sig(conv_hi, 2),
        freqs.first().copied().unwrap_or(f0),
        freqs.last().copied().unwrap_or(f0),
        sig(fsic0, 3),
        sig(100.0 * fsic0 / pd0, 2),
        sig(fsic_lo, 3),
        sig(fsic_hi, 3),
        hand.first().copied().unwrap_or(f0),
        hand.last().copied().unwrap_or(f0),
        sig(pd_hand.0, 3),
        sig(pd_hand.1, 3),
        sig(times.iter().copied().fold(f64::INFINITY, f64::min), 2),
        sig(times.iter().copied().fold(0.0, f64::max), 2),
        config.tracking_amplitude,
        sig(1e3 * track(true)?, 2),
        sig(1e3 * track(false)?, 2),
        sig(upper(QMode::ImpedanceShaping)?, 3),
        sig(upper(QMode::Conventional)?, 3),
        sig(fspac0, 2),
        sig(fspac0 / pd0c, 2),
        sig(100.0 * two.iter().copied().fold(f64::INFINITY, f64::min), 2),
        sig(
            100.0 * two.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            2
        ),
    );
    Ok(t)
}

/// The text between the markers of `readme` (without the marker lines), if both are there in
/// order.
pub fn extract(readme: &str) -> Option<&str> {
    let start = readme.find(BEGIN)? + BEGIN.len();
    let end = start + readme[start..].find(END)?;
    Some(readme[start..end].trim_start_matches('\n'))
}

/// `readme` with the text between the markers replaced by `block`.
pub fn rewrite(readme: &str, block: &str) -> Result<String, PaperError> {
    let bad = || PaperError::Config(format!("the page has no {BEGIN} ... {END} block"));
    let start = readme.find(BEGIN).ok_or_else(bad)? + BEGIN.len();
    let end = start + readme[start..].find(END).ok_or_else(bad)?;
    Ok(format!("{}\n{block}{}", &readme[..start], &readme[end..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_block_is_replaced_and_read_back() {
        let readme = format!("intro\n{BEGIN}\nold\n{END}\nrest\n");
        let new = rewrite(&readme, "new text\n").unwrap();
        assert_eq!(new, format!("intro\n{BEGIN}\nnew text\n{END}\nrest\n"));
        assert_eq!(extract(&new), Some("new text\n"));
        assert!(rewrite("no markers", "x").is_err());
        assert_eq!(extract("no markers"), None);
    }

    #[test]
    fn the_readme_subset_is_valid() {
        let c = Config::readme();
        c.validate().unwrap();
        assert!(!c.stability_runs && c.multisine.is_none() && !c.attribution);
    }
}
