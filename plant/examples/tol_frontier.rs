//! The `tol` frontier of the adaptive integrator: for each tolerance given, the largest
//! `theta_link` error against the RK4 reference at 625 ns on the accuracy chirp of
//! `tests/accuracy.rs`, at its 16 corners and over the 89 parameter sets of `DEFAULT_TOL`'s
//! table (`J_l`, `k_belt`, `Fc_m` and `backlash` at 0.5x, 1x and 1.5x in every combination,
//! `J_m`, `c_belt`, `eps` and `Fc_l` alone at 0.5x and 1.5x), with the worst set, and the
//! steps the integrator took (accepted, rejected and cut at an event), a cost that is the same
//! on every run, where a timing moves with the machine's load.
//!
//! `cargo run --release -p joint --example tol_frontier -- 5e-9 1e-8 2e-8 3e-8` prints the
//! table in markdown (no argument: `DEFAULT_TOL` alone). The 89 references take most of the
//! time, each computed once for all tolerances, on as many threads as the machine has cores:
//! about a minute on two.

#[path = "../tests/common/mod.rs"]
mod common;

use std::fmt::Write as _;

use anyhow::{anyhow, bail, Context, Result};
use common::accuracy::{
    corner_factors, errors, fine, reference, scaled, set_factors, set_name, Run,
};
use joint::{PlantParams, StepWork, DEFAULT_TOL};

/// The accuracy target of the study, rad.
const TARGET: f64 = 1e-6;

fn main() -> Result<()> {
    let tols = parse_tols(std::env::args().skip(1))?;
    let factors = set_factors();
    let threads = std::thread::available_parallelism().map_or(2, usize::from);
    let runs = study(&factors, threads, |f| runs_of_set(f, &tols))?;
    let rows = rows(&tols, &factors, &runs)?;
    print!("{}", table(factors.len(), &rows));
    Ok(())
}

/// The tolerances of the arguments, each a positive finite number; `DEFAULT_TOL` when there
/// are none.
fn parse_tols(args: impl Iterator<Item = String>) -> Result<Vec<f64>> {
    let mut tols = Vec::new();
    for (i, arg) in args.enumerate() {
        let tol: f64 = arg
            .parse()
            .with_context(|| format!("argument {}: tol {arg:?} is not a number", i + 1))?;
        if !(tol.is_finite() && tol > 0.0) {
            bail!(
                "argument {}: tol {arg} is not a positive finite number",
                i + 1
            );
        }
        tols.push(tol);
    }
    if tols.is_empty() {
        tols.push(DEFAULT_TOL);
    }
    Ok(tols)
}

/// `run_set` of every set, in the order of `factors`, the sets dealt out to `threads` threads
/// in turn; the first error stops the study.
fn study<T: Send>(
    factors: &[[f64; 8]],
    threads: usize,
    run_set: impl Fn([f64; 8]) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let threads = threads.clamp(1, factors.len().max(1));
    let run_set = &run_set;
    let per_thread: Vec<Vec<(usize, Result<T>)>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|first| {
                s.spawn(move || {
                    (first..factors.len())
                        .step_by(threads)
                        .map(|i| (i, run_set(factors[i])))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().map_err(|_| anyhow!("a study thread panicked")))
            .collect::<Result<_>>()
    })?;
    let mut results: Vec<Option<T>> = factors.iter().map(|_| None).collect();
    for (i, result) in per_thread.into_iter().flatten() {
        results[i] = Some(result?);
    }
    results
        .into_iter()
        .enumerate()
        .map(|(i, r)| r.ok_or_else(|| anyhow!("set {} was not run", set_name(factors[i]))))
        .collect()
}

/// One set's runs, one per tolerance, against its reference.
fn runs_of_set(factors: [f64; 8], tols: &[f64]) -> Result<Vec<Run>> {
    let p = scaled(factors);
    let r = reference(&p, fine(16));
    tols.iter()
        .map(|&tol| {
            errors(&PlantParams { tol, ..p }, &r)
                .with_context(|| format!("set {}, tol {tol:e}", set_name(factors)))
        })
        .collect()
}

/// One line of the table.
#[derive(Debug, Clone, PartialEq)]
struct Row {
    tol: f64,
    /// The default set's error, rad.
    chirp: f64,
    /// The worst corner's error, rad.
    corners: f64,
    /// The worst set's error, rad, and its name.
    worst: f64,
    worst_set: String,
    /// The steps over the chirp on the default set.
    chirp_work: StepWork,
    /// The steps over the chirp on every set, summed.
    all_work: StepWork,
}

/// The table's rows from `runs[set][tol]`.
fn rows(tols: &[f64], factors: &[[f64; 8]], runs: &[Vec<Run>]) -> Result<Vec<Row>> {
    let default = factors
        .iter()
        .position(|f| *f == [1.0; 8])
        .ok_or_else(|| anyhow!("the default set is not among the sets"))?;
    let corners = corner_factors();
    tols.iter()
        .enumerate()
        .map(|(j, &tol)| {
            let run = |i: usize| -> Result<&Run> {
                runs.get(i)
                    .and_then(|r| r.get(j))
                    .ok_or_else(|| anyhow!("no run of set {} at tol {tol:e}", set_name(factors[i])))
            };
            let mut row = Row {
                tol,
                chirp: run(default)?.link,
                corners: 0.0,
                worst: 0.0,
                worst_set: String::new(),
                chirp_work: run(default)?.work,
                all_work: StepWork::default(),
            };
            for (i, f) in factors.iter().enumerate() {
                let r = run(i)?;
                if corners.contains(f) {
                    row.corners = row.corners.max(r.link);
                }
                if r.link > row.worst || row.worst_set.is_empty() {
                    row.worst = r.link;
                    row.worst_set = set_name(*f);
                }
                row.all_work += r.work;
            }
            Ok(row)
        })
        .collect()
}

/// The rows as a markdown table, over `sets` sets.
fn table(sets: usize, rows: &[Row]) -> String {
    let mut out = format!(
        "| `tol` | chirp [rad] | 16 corners [rad] | {sets} sets [rad] | worst set | margin on \
         1e-6 rad | chirp steps (accepted + rejected + cut) | {sets} sets' steps |\n\
         |---|---:|---:|---:|---|---:|---:|---:|\n"
    );
    for r in rows {
        let w = r.chirp_work;
        // Writing to a String cannot fail.
        let _ = writeln!(
            out,
            "| {:e} | {:.1e} | {:.1e} | {:.1e} | {} | {:.2} | {} ({} + {} + {}) | {} |",
            r.tol,
            r.chirp,
            r.corners,
            r.worst,
            r.worst_set,
            TARGET / r.worst,
            grouped(w.attempted()),
            grouped(w.accepted),
            grouped(w.rejected),
            grouped(w.cut),
            grouped(r.all_work.attempted()),
        );
    }
    out
}

/// `n` with its digits in groups of three, `12 345`.
fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(list: &[&str]) -> impl Iterator<Item = String> {
        list.iter()
            .map(|s| (*s).to_owned())
            .collect::<Vec<_>>()
            .into_iter()
    }

    #[test]
    fn tolerances_are_positive_numbers_named_by_position() {
        assert_eq!(parse_tols(args(&[])).unwrap(), [DEFAULT_TOL]);
        assert_eq!(
            parse_tols(args(&["5e-9", "1.5e-8"])).unwrap(),
            [5e-9, 1.5e-8]
        );
        for (bad, says) in [
            ("abc", "argument 2: tol \"abc\" is not a number"),
            ("0", "argument 2: tol 0 is not a positive finite number"),
            (
                "-1e-8",
                "argument 2: tol -1e-8 is not a positive finite number",
            ),
            ("inf", "argument 2: tol inf is not a positive finite number"),
        ] {
            let e = parse_tols(args(&["1e-8", bad])).unwrap_err();
            assert_eq!(e.to_string(), says);
        }
    }

    #[test]
    fn digits_are_grouped_by_three() {
        assert_eq!(grouped(0), "0");
        assert_eq!(grouped(999), "999");
        assert_eq!(grouped(1000), "1 000");
        assert_eq!(grouped(12_345_678), "12 345 678");
    }

    /// Made-up runs, set `i` erring by `(i + 1) 1e-9` at the first tolerance and twice that at
    /// the second: the chirp is the default set's, the corners' worst the largest corner's,
    /// the worst set the last one, and the steps are summed.
    #[test]
    fn rows_pick_the_default_the_corners_and_the_worst_set() {
        let factors = set_factors();
        let work = |i: usize| StepWork {
            accepted: 10 + i as u64,
            rejected: 2,
            cut: 1,
        };
        let runs: Vec<Vec<Run>> = (0..factors.len())
            .map(|i| {
                [1.0, 2.0]
                    .map(|scale| Run {
                        link: scale * (i + 1) as f64 * 1e-9,
                        theta: 0.0,
                        travel: 1.0,
                        work: work(i),
                    })
                    .to_vec()
            })
            .collect();
        let rows = rows(&[1e-8, 2e-8], &factors, &runs).unwrap();
        let default = factors.iter().position(|f| *f == [1.0; 8]).unwrap();
        let corners = corner_factors();
        let last_corner = factors.iter().rposition(|f| corners.contains(f)).unwrap();
        assert_eq!(rows[0].chirp, (default + 1) as f64 * 1e-9);
        assert_eq!(rows[1].corners, 2.0 * (last_corner + 1) as f64 * 1e-9);
        assert_eq!(rows[1].worst, 2.0 * factors.len() as f64 * 1e-9);
        assert_eq!(rows[1].worst_set, "Fc_l 1.5x");
        assert_eq!(rows[0].chirp_work, work(default));
        let n = factors.len() as u64;
        assert_eq!(rows[0].all_work.accepted, 10 * n + n * (n - 1) / 2);
        assert_eq!(rows[0].all_work.attempted(), 13 * n + n * (n - 1) / 2);

        let text = table(factors.len(), &rows);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 4);
        assert!(lines[0].starts_with("| `tol` | chirp [rad] | 16 corners [rad] | 89 sets [rad] |"));
        assert_eq!(
            lines[3],
            "| 2e-8 | 8.2e-8 | 1.6e-7 | 1.8e-7 | Fc_l 1.5x | 5.62 | 53 (50 + 2 + 1) | 5 073 |"
        );

        // Runs missing a tolerance are refused, naming the set.
        let short: Vec<Vec<Run>> = runs.iter().map(|r| r[..1].to_vec()).collect();
        let e = super::rows(&[1e-8, 2e-8], &factors, &short).unwrap_err();
        assert_eq!(e.to_string(), "no run of set default at tol 2e-8");
    }

    /// The study deals the sets to the threads and puts each result back in its place; a
    /// set's error comes out.
    #[test]
    fn study_keeps_each_set_in_its_place() {
        let factors = set_factors();
        for threads in [1, 2, 3, 200] {
            let names = study(&factors, threads, |f| Ok(set_name(f))).unwrap();
            let expected: Vec<String> = factors.iter().map(|f| set_name(*f)).collect();
            assert_eq!(names, expected, "{threads} threads");
        }
        let e = study(&factors, 2, |f| {
            if f[6] == 0.5 {
                bail!("set {} failed", set_name(f))
            }
            Ok(())
        })
        .unwrap_err();
        assert_eq!(e.to_string(), "set eps 0.5x failed");
    }
}
