//! Table 3, the robust stability against the plant inertia, the critical modes and the
//! small-gain bound, and the co-simulated stability map.

use std::fmt::Write as _;

use fsic::QMode;

use super::format::{list, range_text, sig};
use crate::cases::{algorithm_name, Config};
use crate::experiments::{StabilityRole, StabilityRun, Verdict};
use crate::findings::{self, MapOutcome};
use crate::results::Results;

/// The section of table 3, with the stability map when it was co-simulated.
pub(super) fn table3(config: &Config, results: &Results) -> String {
    let mut t = String::new();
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
            r.spec.expected_word(),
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
    if !results.map_runs.is_empty() {
        t.push_str(&map_text(config, results));
    }

    t
}

/// The critical modes, the effect of the master and the small-gain bound.
fn stability_text(results: &Results) -> String {
    let modes = |pick: fn(&crate::results::StabilityRow) -> Option<(f64, f64)>| {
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
             (Nyquist: 500 Hz). ",
            sig(lo, 3),
            sig(hi, 3)
        );
        let below: Vec<f64> = results
            .stability
            .iter()
            .flat_map(|r| r.runs.iter())
            .filter(|r| {
                matches!(r.spec.role, StabilityRole::Boundary { upper: false, factor, .. } if factor < 1.0)
            })
            .filter_map(|r| r.saturated_at)
            .collect();
        if !below.is_empty() {
            let _ = write!(
                t,
                "At 0.9x of a lower boundary the command saturated in {} of the runs, at \
                 t = {} .. {} s. ",
                below.len(),
                sig(below.iter().copied().fold(f64::INFINITY, f64::min), 2),
                sig(below.iter().copied().fold(0.0, f64::max), 2)
            );
        }
    }
    let (n, lo, hi) = modes(|r| r.upper_mode);
    if n > 0 {
        let steps: Vec<f64> = results
            .stability
            .iter()
            .filter_map(|r| r.upper_efold_steps)
            .flat_map(|(a, b)| [a, b])
            .collect();
        let _ = write!(
            t,
            "At an upper boundary it is an oscillation at {} .. {} Hz; at 0.9x and 1.1x of the \
             boundary it decays or grows by a factor e every {} .. {} steps, which is why the \
             runs last {} s. ",
            sig(lo, 3),
            sig(hi, 3),
            sig(steps.iter().copied().fold(f64::INFINITY, f64::min), 2),
            sig(steps.iter().copied().fold(0.0, f64::max), 2),
            results
                .stability
                .iter()
                .flat_map(|r| r.runs.iter())
                .map(|r| r.end_time)
                .fold(0.0, f64::max)
                .round()
        );
    }
    let mut narrower = Vec::new();
    for c in QMode::ALL {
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

/// The co-simulated stability map over `J/J_n` and `B/B_n`.
fn map_text(config: &Config, results: &Results) -> String {
    let mut t = String::from("## The stability map, co-simulated\n\n");
    let m = &config.map;
    let count = |o: MapOutcome| results.map_runs.iter().filter(|p| p.outcome == o).count();
    let _ =
        writeln!(
        t,
        "The rigid plant at every `J/J_n` in {{{}}} and `B/B_n` in {{{}}}, for {} under {}, by \
         the criterion of table 3; each point is compared with the sampled-loop analysis at its \
         `J` and `B`. A point within {} % of a boundary of the sampled loop (`|J/J_boundary - \
         1| <= {}`) may stay undecided, and is counted as such. Of {} points {} agree, {} \
         disagree, {} are undecided near a boundary and {} undecided farther from one \
         (`stability_map_runs.csv`, `stability_map.svg`).\n",
        m.cosim_ratios.iter().map(|x| sig(*x, 3)).collect::<Vec<_>>().join(", "),
        m.cosim_b_ratios.iter().map(|x| sig(*x, 3)).collect::<Vec<_>>().join(", "),
        list(
            &config
                .stability_controllers
                .iter()
                .map(|c| c.label().to_string())
                .collect::<Vec<_>>()
        ),
        list(
            &config
                .stability_algorithms
                .iter()
                .map(|a| algorithm_name(*a).to_string())
                .collect::<Vec<_>>()
        ),
        100.0 * findings::MAP_MARGIN,
        findings::MAP_MARGIN,
        results.map_runs.len(),
        count(MapOutcome::Agrees),
        count(MapOutcome::Disagrees),
        count(MapOutcome::UndecidedNearBoundary),
        count(MapOutcome::UndecidedFar),
    );
    let odd: Vec<&crate::results::MapPoint> = results
        .map_runs
        .iter()
        .filter(|p| p.outcome != MapOutcome::Agrees)
        .collect();
    if !odd.is_empty() {
        t.push_str(
            "| controller | master | J/J_n | B/B_n | analysis | co-simulation | distance to a boundary | outcome |\n\
             |---|---|---:|---:|---|---|---:|---|\n",
        );
        for p in odd {
            let r = &p.run;
            let _ = writeln!(
                t,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                r.spec.controller.label(),
                algorithm_name(r.spec.algorithm),
                sig(r.spec.j_ratio, 3),
                sig(r.spec.b_ratio, 3),
                r.spec.expected_word(),
                r.verdict.word(),
                p.boundary_distance
                    .map(|d| format!("{:.1} %", 100.0 * d))
                    .unwrap_or_else(|| "none".into()),
                p.outcome.word()
            );
        }
        t.push('\n');
    }
    t
}
