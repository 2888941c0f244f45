//! The `fsic_step` rows of `cargo xtask bench`: the cost of one tick of the C library, call by
//! call, so that a real-time loop can budget for it (the median, the 99th percentile and the
//! worst of 1e6 calls, each timed alone), in both builds of the static library: with `std`
//! (what a Linux real-time loop links) and the firmware build (`no_std`, `panic = "abort"`),
//! for the default FSIC mode and FSPAC, the mode with the largest filters.
//!
//! Method: `bench/fsic_step.c` runs a closed loop with a joint simulated in C, timing each
//! `fsic_step` with `clock_gettime` (the timer's own cost, the median of an empty bracket, is
//! reported beside and included in every figure), then replays the same ticks untimed for the
//! mean. Pinned to `--core` with `taskset`. The worst of a million calls on a shared machine
//! is the scheduler's as much as the controller's: the load average is printed with it.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result};

use crate::workspace_root;

/// The key of these rows in `--only`.
pub const KEY: &str = "fsic-step";

/// Calls per configuration.
const CALLS: u64 = 1_000_000;

/// (label, q_mode) of the modes measured.
const MODES: [(&str, i32); 2] = [("FSIC", 2), ("FSPAC", 3)];

/// One build of the static library: its label, and how to link it into a C program.
struct Build {
    label: &'static str,
    lib: PathBuf,
    /// The C sources the build asks of its caller (the firmware's `fsic_panic`).
    hooks: Vec<PathBuf>,
    link: &'static [&'static str],
}

/// Builds both static libraries.
fn builds(target: &Path) -> Result<[Build; 2]> {
    crate::run(crate::cargo().args(["build", "--release", "-p", "fsic_c"]))?;
    let firmware_target = target.join("fsic_c_firmware");
    crate::run(
        crate::cargo()
            .args([
                "rustc",
                "--release",
                "-p",
                "fsic_c",
                "--no-default-features",
                "--crate-type",
                "staticlib",
                "--config",
                "profile.release.panic=\"abort\"",
                "--target-dir",
            ])
            .arg(&firmware_target),
    )?;
    Ok([
        Build {
            label: "std",
            lib: target.join("release/libfsic_c.a"),
            hooks: Vec::new(),
            // What a std staticlib needs of the system (rustc --print native-static-libs).
            link: &[
                "-lgcc_s",
                "-lutil",
                "-lrt",
                "-lpthread",
                "-lm",
                "-ldl",
                "-lc",
            ],
        },
        Build {
            label: "firmware",
            lib: firmware_target.join("release/libfsic_c.a"),
            hooks: vec![workspace_root().join("fsic_c/tests/c/fsic_panic.c")],
            // A firmware link drops unused sections (x86-64's prebuilt core names the unwinder
            // from code the library never calls).
            link: &["-Wl,--gc-sections", "-lm"],
        },
    ])
}

/// `MEDIAN P99 WORST MEAN TIMER` in ns.
struct Figures([f64; 5]);

/// `cargo xtask bench --only fsic-step`, and the end of a full `cargo xtask bench`.
pub fn bench(core: usize) -> Result<()> {
    let root = workspace_root();
    let target = root.join("target");
    let work = target.join("bench");
    fs::create_dir_all(&work)?;
    let builds = builds(&target)?;
    let load_before = super::load_average();
    let mut rows = Vec::new();
    for build in &builds {
        let exe = work.join(format!("fsic_step_{}", build.label));
        let mut cc = Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()));
        cc.args(["-std=c11", "-D_GNU_SOURCE", "-O2", "-I"])
            .arg(root.join("fsic_c/include"))
            .arg(root.join("xtask/bench/fsic_step.c"))
            .args(&build.hooks)
            .arg(&build.lib)
            .args(build.link)
            .arg("-o")
            .arg(&exe);
        crate::run(&mut cc)?;
        for (mode, q_mode) in MODES {
            let out = Command::new("taskset")
                .args(["-c", &core.to_string()])
                .arg(&exe)
                .args([CALLS.to_string(), q_mode.to_string()])
                .output()
                .with_context(|| format!("cannot run {}", exe.display()))?;
            anyhow::ensure!(
                out.status.success(),
                "{} failed: {}",
                exe.display(),
                String::from_utf8_lossy(&out.stderr)
            );
            let text = String::from_utf8(out.stdout)?;
            let values: Vec<f64> = text
                .split_whitespace()
                .map(str::parse)
                .collect::<Result<_, _>>()
                .with_context(|| format!("fsic_step printed {text:?}"))?;
            let figures: [f64; 5] = values
                .try_into()
                .map_err(|v| anyhow::anyhow!("fsic_step printed {v:?}"))?;
            rows.push((build.label, mode, Figures(figures)));
        }
    }
    let load_after = super::load_average();
    let machine = super::machine();
    println!();
    println!(
        "fsic_step of the C library: {CALLS} calls each, timed one by one, pinned to core \
         {core}; {machine}; load average {load_before} before, {load_after} after"
    );
    println!(
        "  {:<9} {:<6} | {:>10} | {:>10} | {:>10} | {:>12} | {:>9}",
        "build", "mode", "median ns", "p99 ns", "worst ns", "mean ns", "timer ns"
    );
    println!("  {}", "-".repeat(82));
    let mut csv = String::from(
        "machine,cores,load_before,load_after,build,q_mode,calls,median_ns,p99_ns,worst_ns,\
         mean_untimed_ns,timer_ns\n",
    );
    for (build, mode, Figures([median, p99, worst, mean, timer])) in &rows {
        println!(
            "  {build:<9} {mode:<6} | {median:>10.0} | {p99:>10.0} | {worst:>10.0} | {mean:>12.1} | \
             {timer:>9.0}"
        );
        csv.push_str(&format!(
            "\"{machine}\",{},{load_before},{load_after},{build},{mode},{CALLS},{median},{p99},\
             {worst},{mean},{timer}\n",
            super::cores()
        ));
    }
    println!(
        "  (median, p99 and worst include one timer read; the mean is of the same ticks untimed)"
    );
    let out = work.join("fsic_step.csv");
    fs::write(&out, csv).with_context(|| format!("cannot write {}", out.display()))?;
    println!("written: {}", out.display());
    Ok(())
}
