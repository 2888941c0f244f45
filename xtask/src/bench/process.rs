//! The `harness-run` rows of `cargo xtask bench`: the command line as a user runs it, against
//! the native C loop run the same way, both as whole processes.
//!
//! Method: each figure is the user plus system CPU time of a child process (its
//! `RUSAGE_CHILDREN` share, so the unzip, the XML, the dlopen and the instantiation are in it),
//! pinned to `--core` with `taskset`, over `--process-steps` steps (1e6 by default, 1000 s of
//! simulated time), less the CPU time of the same command over one step, divided by the
//! steps between the two. Both runs of every configuration are interleaved with those of the
//! others, run 1 of each, then run 2, ..., and the table holds the medians of `--runs` runs.
//! `harness run` is the release binary of crate `harness` on `scenarios/compliance.toml`
//! (written again with absolute FMU paths and the recorded variables of the row):
//!
//! - nothing recorded: the six variables of the scenario at `--record-every` 1e12 (only the
//!   first and the last row are written);
//! - one recorded variable: the time and `plant.theta` written each step;
//! - six recorded variables: the time and the scenario's six variables each step.
//!
//! Per recorded value is (six - one) / 5: the cost of a column of a row, its read from the FMU
//! included. The native C loop is `bench/native_loop.c` over the same binaries and the same
//! sine, recording nothing, in two rows: one call a variable (as fmpy makes them; the targets
//! are ratios to it), and each FMU's two inputs in one call, as the harness sets them (its
//! ratio is the harness's overhead over the FMI calls it makes).

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};

use super::{load_average, machine, median, Env};
use crate::workspace_root;

/// The key of these rows in `--only`.
pub const KEY: &str = "harness-run";

/// `--record-every` of the row that records nothing but the first and the last row.
const RECORD_NEVER: u64 = 1_000_000_000_000;

/// The recorded variables of the six-column row: the scenario's own.
const SIX: [&str; 6] = [
    "plant.tau_ext",
    "plant.theta",
    "plant.theta_link",
    "controller.tau",
    "controller.d_hat",
    "controller.saturated",
];

/// One row: its key, its label, the scenario file and `--record-every` (`None` for the C loop),
/// and for the C loop whether it batches the inputs as the harness does.
struct Row {
    key: &'static str,
    label: &'static str,
    scenario: Option<(PathBuf, u64)>,
    batch: bool,
}

/// The user plus system CPU time of the children of this process waited for so far [s].
fn children_cpu() -> f64 {
    // SAFETY: rusage is plain data, for which all zero bytes are a valid value.
    let mut r: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage only writes the struct it is given.
    unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut r) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(r.ru_utime) + tv(r.ru_stime)
}

/// Runs `cmd` to its end; its CPU time [s].
fn cpu_of(mut cmd: Command) -> Result<f64> {
    let before = children_cpu();
    let out = cmd
        .output()
        .with_context(|| format!("cannot start {cmd:?}"))?;
    let cpu = children_cpu() - before;
    if !out.status.success() {
        bail!(
            "{cmd:?} failed with {}: {}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
    }
    Ok(cpu)
}

/// `scenarios/compliance.toml` with absolute FMU paths and `records` as its recorded
/// variables, written to `path`.
fn scenario(path: &Path, records: &[&str]) -> Result<()> {
    let root = workspace_root();
    let source = root.join("scenarios/compliance.toml");
    let text =
        fs::read_to_string(&source).with_context(|| format!("cannot read {}", source.display()))?;
    let mut doc: toml::Table = text.parse()?;
    for fmu in doc
        .get_mut("fmu")
        .and_then(toml::Value::as_array_mut)
        .context("the scenario has no [[fmu]]")?
    {
        let entry = fmu.as_table_mut().context("an [[fmu]] is not a table")?;
        let relative = entry
            .get("path")
            .and_then(toml::Value::as_str)
            .context("an [[fmu]] has no path")?;
        let absolute = root.join("scenarios").join(relative);
        entry.insert("path".into(), absolute.display().to_string().into());
    }
    let record = doc
        .get_mut("record")
        .and_then(toml::Value::as_table_mut)
        .context("the scenario has no [record]")?;
    record.insert(
        "variables".into(),
        toml::Value::Array(records.iter().map(|&r| r.into()).collect()),
    );
    fs::write(path, toml::to_string(&doc)?)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The rows' commands over `steps` steps of plant `model`.
fn command(env: &Env, harness: &Path, row: &Row, model: i32, steps: u64) -> Command {
    let mut cmd = Command::new("taskset");
    cmd.arg("-c").arg(env.core.to_string());
    match &row.scenario {
        None => {
            let native = env.native_command(model, steps, false, row.batch);
            cmd.arg(native.get_program()).args(native.get_args());
            for (k, v) in native.get_envs() {
                if let Some(v) = v {
                    cmd.env(k, v);
                }
            }
        }
        Some((file, every)) => {
            cmd.arg(harness)
                .arg("run")
                .arg(file)
                .arg("--set")
                .arg(format!("plant.model={model}"))
                .arg("--stop-time")
                .arg(format!("{}", steps as f64 * super::STEP))
                .arg("--record-every")
                .arg(every.to_string())
                .arg("--output")
                .arg(env.work.join(format!("{}.csv", row.key)));
        }
    }
    cmd
}

/// The `harness-run` rows, for every plant model of `models`.
pub fn bench(env: &Env, models: &[i32], runs: usize, steps: u64) -> Result<()> {
    if steps < 2 {
        bail!("--process-steps must be at least 2 (the setup run takes one step)");
    }
    crate::run(crate::cargo().args(["build", "--release", "-p", "harness"]))?;
    let harness = workspace_root().join("target/release/harness");
    let dir = env.work.join("process");
    fs::create_dir_all(&dir)?;
    let (one, six) = (dir.join("one.toml"), dir.join("six.toml"));
    scenario(&one, &["plant.theta"])?;
    scenario(&six, &SIX)?;
    let rows = [
        Row {
            key: "native",
            label: "native C loop, a process",
            scenario: None,
            batch: false,
        },
        Row {
            key: "batched",
            label: "native C loop, inputs batched",
            scenario: None,
            batch: true,
        },
        Row {
            key: "nothing",
            label: "harness run, nothing recorded",
            scenario: Some((six.clone(), RECORD_NEVER)),
            batch: false,
        },
        Row {
            key: "one",
            label: "harness run, time + plant.theta",
            scenario: Some((one, 1)),
            batch: false,
        },
        Row {
            key: "six",
            label: "harness run, time + 6 variables",
            scenario: Some((six, 1)),
            batch: false,
        },
    ];
    let load_before = load_average();
    // per_step[model][row][run], us
    let mut per_step = vec![vec![Vec::new(); rows.len()]; models.len()];
    for run in 0..runs {
        for (m, &model) in models.iter().enumerate() {
            for (r, row) in rows.iter().enumerate() {
                let full = cpu_of(command(env, &harness, row, model, steps))?;
                let setup = cpu_of(command(env, &harness, row, model, 1))?;
                let us = (full - setup) / (steps - 1) as f64 * 1e6;
                eprintln!(
                    "xtask: bench run {}/{runs} model {model} harness-run {:<8} {us:>9.3} us/step \
                     (setup {:.3} s)",
                    run + 1,
                    row.key,
                    setup
                );
                per_step[m][r].push(us);
            }
        }
    }
    let _ = fs::remove_file(env.work.join("six.csv"));
    let _ = fs::remove_file(env.work.join("one.csv"));
    let load_after = load_average();
    println!();
    println!(
        "harness run as a process: {}; load average {load_before} before, {load_after} after; \
         user + system CPU per step over {steps} steps less a one-step run, median of {runs} \
         interleaved runs, pinned to core {}",
        machine(),
        env.core
    );
    let mut csv =
        String::from("load_before,load_after,model,configuration,us_per_step,vs_c,vs_batched_c\n");
    for (m, &model) in models.iter().enumerate() {
        let med: Vec<f64> = per_step[m].iter().map(|v| median(v.clone())).collect();
        println!();
        println!(
            "model = {model} | {:<38} | {:>10} | {:>9} | {:>9} | {:>7}",
            "configuration", "us/step", "vs C", "vs batch", "target"
        );
        println!("{}", "-".repeat(94));
        // The targets are ratios to the C loop of one call a variable (the first row).
        let targets = ["", "", "1.3", "1.6", ""];
        for ((row, us), target) in rows.iter().zip(&med).zip(targets) {
            println!(
                "          | {:<38} | {us:>10.3} | {:>9.2} | {:>9.2} | {target:>7}",
                row.label,
                us / med[0],
                us / med[1]
            );
            csv.push_str(&format!(
                "{load_before},{load_after},{model},{},{us:.4},{:.4},{:.4}\n",
                row.key,
                us / med[0],
                us / med[1]
            ));
        }
        let per_value = (med[4] - med[3]) / 5.0 * 1e3;
        println!(
            "          | {:<38} | {:>7.1} ns | {:>9} | {:>9} | {:>7}",
            "per recorded value, (six - one) / 5", per_value, "", "", "40 ns"
        );
        csv.push_str(&format!(
            "{load_before},{load_after},{model},per-value,{:.4},,\n",
            per_value / 1e3
        ));
    }
    let out = env.work.join("process.csv");
    fs::write(&out, csv).with_context(|| format!("cannot write {}", out.display()))?;
    println!();
    println!("written: {}", out.display());
    Ok(())
}
