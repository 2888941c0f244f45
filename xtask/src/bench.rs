//! `cargo xtask bench`: the cost of one communication step of the closed loop (controller
//! and plant, H = 1 ms, Gauss-Seidel, scenarios/compliance.toml) in every engine at hand,
//! side by side, printed as one table and written as CSV.
//!
//! Method: every figure is the CPU time of the stepping loop alone (getrusage), measured
//! inside a child process of its own pinned to one core (`taskset`), divided by the steps;
//! the median of `--runs` runs, interleaved (run 1 of every configuration, then run 2, ...),
//! so that a change of load hits all configurations alike. Peak memory is the child's
//! peak resident memory (`VmHWM`, the `ru_maxrss` of that process image alone). The
//! configurations:
//!
//! - `direct`: the maths crates in process ([`direct_loop::run_into`]), the floor;
//! - `native C`: `bench/native_loop.c`, compiled here with `cc`, dlopens both FMU binaries and
//!   makes the FMI calls the harness makes, with no master at all; `native C, + 6 fmi2Get`
//!   also reads the six recorded outputs every step (the cost of the calls of recording);
//!   `native C, inputs batched` sets each FMU's two inputs in one fmi2SetReal, as the harness's
//!   master does, where the others make one call a variable, as fmpy does: the harness's
//!   overhead over the FMI calls it makes is its ratio to this row;
//! - `native C, FMI 3.0` and its `+ 6 fmi3Get`: `bench/native_loop3.c`, the same loops through
//!   the FMI 3.0 functions of the same binaries (from the FMI 3.0 archives), compiled against
//!   the standard's header, in the same interleaved runs as their FMI 2.0 twins, so that the two
//!   surfaces are compared under the same load (their ratio is printed after the table);
//! - `harness`: the run API on the packaged FMUs with nothing recorded and a sink that
//!   discards; `harness csv6`: the six recorded outputs of the scenario to CSV every step;
//!   `harness, FMI 3.0`: the `harness` row over the FMI 3.0 archives of the same binaries;
//! - `fmpy loop`: a Python loop over fmpy's `FMU2Slave` making the same calls;
//! - `libcosim`, `ecos`: the engines through libcosimpy and ecospy, recording nothing (no
//!   stimuli either: their inputs keep their start values).
//!
//! Ratios are taken against the `harness` row of the same model. `--memory` adds runs of the
//! harness rows over ten times the simulated time, to show that peak memory does not grow.
//!
//! The `harness-run` rows (module [`process`]) follow: `harness run` and the native C loop as
//! whole processes, CPU per step less a one-step run.
//!
//! The `fsic-step` rows (module [`fsic_step`]) come last: the cost of one tick of the C
//! library, the median and the worst of a million calls.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};

use crate::workspace_root;

mod fsic_step;
mod process;

/// H of every configuration.
const STEP: f64 = 0.001;

/// Options of `cargo xtask bench`.
#[derive(clap::Args, Debug, Clone)]
pub struct BenchArgs {
    /// Steps of each timed run (1e5 = 100 s of simulated time).
    #[arg(long, default_value_t = 100_000)]
    pub steps: u64,
    /// Interleaved runs per configuration; the table holds their medians.
    #[arg(long, default_value_t = 5)]
    pub runs: usize,
    /// The core every child is pinned to.
    #[arg(long, default_value_t = 1)]
    pub core: usize,
    /// The CSV file to write (default target/bench/bench.csv).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Python with fmpy, libcosimpy and ecospy (default: $FSIC_PYTHON, else .venv/bin/python).
    #[arg(long)]
    pub python: Option<PathBuf>,
    /// Only these configurations (comma-separated keys: direct, native, native-batched,
    /// native3, native-get6,
    /// native3-get6, harness, harness-csv, harness3, fmpy, libcosim, ecos; harness-run for
    /// `harness run` and the C loop as processes; fsic-step for the C library's tick alone).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Plant models to run (0 rigid, 1 two-inertia).
    #[arg(long, value_delimiter = ',', default_values_t = [0, 1])]
    pub models: Vec<i32>,
    /// Steps of each run of the `harness-run` rows, `harness run` and the C loop as processes.
    #[arg(long, default_value_t = 1_000_000)]
    pub process_steps: u64,
}

/// One configuration of the table.
struct Config {
    key: &'static str,
    label: &'static str,
}

const CONFIGS: &[Config] = &[
    Config {
        key: "direct",
        label: "maths in process (direct loop)",
    },
    Config {
        key: "native",
        label: "native C loop over the FMU binaries",
    },
    Config {
        key: "native-batched",
        label: "native C loop, inputs batched",
    },
    Config {
        key: "native3",
        label: "native C loop, FMI 3.0",
    },
    Config {
        key: "native-get6",
        label: "native C loop, + 6 fmi2Get per step",
    },
    Config {
        key: "native3-get6",
        label: "native C loop, FMI 3.0, + 6 fmi3Get",
    },
    Config {
        key: "harness",
        label: "harness, no sink",
    },
    Config {
        key: "harness-csv",
        label: "harness, 6 outputs to CSV",
    },
    Config {
        key: "harness3",
        label: "harness, no sink, FMI 3.0 FMUs",
    },
    Config {
        key: "fmpy",
        label: "Python loop over fmpy FMU2Slave",
    },
    Config {
        key: "libcosim",
        label: "libcosim (libcosimpy)",
    },
    Config {
        key: "ecos",
        label: "ecos (ecospy)",
    },
];

/// What one child reports.
#[derive(Debug, Clone, Copy)]
struct Sample {
    cpu_s: f64,
    maxrss_kb: f64,
}

/// The FMI 3.0 twin of the FMI 2.0 binaries, for the native FMI 3.0 loop.
struct Fmi3Env {
    native: PathBuf,
    controller: Unpacked,
    plant: Unpacked,
    vrs: String,
}

struct Env {
    exe: PathBuf,
    native: PathBuf,
    fmi3: Fmi3Env,
    python: PathBuf,
    script: PathBuf,
    controller_fmu: PathBuf,
    plant_fmu: PathBuf,
    controller_so: PathBuf,
    plant_so: PathBuf,
    controller_uri: String,
    plant_uri: String,
    controller_guid: String,
    plant_guid: String,
    vrs: String,
    work: PathBuf,
    core: usize,
}

/// `cargo xtask bench`.
pub fn bench(args: &BenchArgs) -> Result<()> {
    let step_rows = args.only.is_empty() || args.only.iter().any(|o| o == fsic_step::KEY);
    if step_rows && args.only.iter().all(|o| o == fsic_step::KEY) && !args.only.is_empty() {
        return fsic_step::bench(args.core);
    }
    let fmus = crate::package::package_all()?;
    let find = |stem: &str| {
        fmus.iter()
            .find(|p| p.file_stem().is_some_and(|s| s == stem))
            .cloned()
            .with_context(|| format!("{stem}.fmu was not packaged"))
    };
    let controller_fmu = find("fsic_controller")?;
    let plant_fmu = find("joint_plant")?;
    let root = workspace_root();
    let work = root.join("target").join("bench");
    fs::create_dir_all(&work)?;
    let (controller_so, controller_uri, controller_guid, cvars) =
        unpack(&controller_fmu, &work.join("fsic_controller"))?;
    let (plant_so, plant_uri, plant_guid, pvars) = unpack(&plant_fmu, &work.join("joint_plant"))?;
    let vrs = bench_vrs(&cvars, &pvars)?;
    let fmi3_of = |stem: &str| {
        fmus.iter()
            .find(|p| {
                p.file_stem().is_some_and(|s| s == stem)
                    && p.parent().and_then(Path::file_name)
                        == Some(crate::package::FMI3_DIR.as_ref())
            })
            .with_context(|| format!("the FMI 3.0 {stem}.fmu was not packaged"))
    };
    let controller3 = unpack3(
        fmi3_of("fsic_controller")?,
        &work.join("fmi3/fsic_controller"),
    )?;
    let plant3 = unpack3(fmi3_of("joint_plant")?, &work.join("fmi3/joint_plant"))?;
    let vrs3 = bench_vrs(&controller3.3, &plant3.3)?;
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let native = work.join("native_loop");
    crate::run(
        Command::new(&cc)
            .args(["-O2", "-o"])
            .arg(&native)
            .arg(root.join("xtask/bench/native_loop.c"))
            .args(["-ldl", "-lm"]),
    )?;
    let native3 = work.join("native_loop3");
    crate::run(
        Command::new(&cc)
            .args(["-O2", "-I"])
            .arg(fmi3_types::standard_dir().join("headers"))
            .arg("-o")
            .arg(&native3)
            .arg(root.join("xtask/bench/native_loop3.c"))
            .args(["-ldl", "-lm"]),
    )?;
    let python = match &args.python {
        Some(p) => p.clone(),
        None => std::env::var_os("FSIC_PYTHON")
            .map(PathBuf::from)
            .unwrap_or_else(|| root.join(".venv/bin/python")),
    };
    let env = Env {
        exe: std::env::current_exe()?,
        native,
        fmi3: Fmi3Env {
            native: native3,
            controller: controller3,
            plant: plant3,
            vrs: vrs3,
        },
        python,
        script: root.join("xtask/bench/engines_bench.py"),
        controller_fmu,
        plant_fmu,
        controller_so,
        plant_so,
        controller_uri,
        plant_uri,
        controller_guid,
        plant_guid,
        vrs,
        work: work.clone(),
        core: args.core,
    };
    let configs: Vec<&Config> = CONFIGS
        .iter()
        .filter(|c| args.only.is_empty() || args.only.iter().any(|o| o == c.key))
        .collect();
    let process_rows = args.only.is_empty() || args.only.iter().any(|o| o == process::KEY);
    if configs.is_empty() {
        if process_rows {
            process::bench(&env, &args.models, args.runs, args.process_steps)?;
        }
        if step_rows {
            fsic_step::bench(args.core)?;
        }
        return Ok(());
    }
    let load_before = load_average();
    // samples[model][config][run]
    let mut samples: Vec<Vec<Vec<Sample>>> =
        vec![vec![Vec::new(); configs.len()]; args.models.len()];
    for run in 0..args.runs {
        for (m, &model) in args.models.iter().enumerate() {
            for (c, config) in configs.iter().enumerate() {
                let s = measure(&env, config.key, model, args.steps)
                    .with_context(|| format!("{} (model {model}, run {run})", config.key))?;
                eprintln!(
                    "xtask: bench run {}/{} model {model} {:<12} {:>9.3} us/step {:>8.0} kB",
                    run + 1,
                    args.runs,
                    config.key,
                    s.cpu_s / args.steps as f64 * 1e6,
                    s.maxrss_kb
                );
                samples[m][c].push(s);
            }
        }
    }
    // Peak memory over ten times the simulated time, for the rows of the harness.
    let mut growth: Vec<(i32, &'static str, f64, f64)> = Vec::new();
    for &model in &args.models {
        for key in ["harness", "harness-csv"] {
            if !configs.iter().any(|c| c.key == key) {
                continue;
            }
            let short = measure(&env, key, model, args.steps)?;
            let long = measure(&env, key, model, args.steps * 10)?;
            growth.push((model, key, short.maxrss_kb, long.maxrss_kb));
        }
    }
    // The last CSV file of the harness rows is not needed (and large).
    let _ = fs::remove_file(work.join("harness-csv.csv"));
    let load_after = load_average();
    let machine = machine();
    let mut csv = String::from(
        "machine,cores,load_before,load_after,model,configuration,us_per_step,real_time_factor,\
         peak_memory_kb,time_vs_harness,memory_vs_harness,runs,steps\n",
    );
    println!(
        "machine: {machine}; load average {load_before} before, {load_after} after; \
         {} runs of {} steps (H = 1 ms), CPU time of the stepping loop, median, pinned to core {}",
        args.runs, args.steps, args.core
    );
    for (m, &model) in args.models.iter().enumerate() {
        let med: Vec<(f64, f64)> = samples[m]
            .iter()
            .map(|runs| {
                (
                    median(
                        runs.iter()
                            .map(|s| s.cpu_s / args.steps as f64 * 1e6)
                            .collect(),
                    ),
                    median(runs.iter().map(|s| s.maxrss_kb).collect()),
                )
            })
            .collect();
        let reference = configs.iter().position(|c| c.key == "harness");
        println!();
        println!(
            "model = {model} | {:<38} | {:>10} | {:>11} | {:>10} | {:>9} | {:>9}",
            "configuration", "us/step", "real-time", "peak MB", "time/h", "mem/h"
        );
        println!("{}", "-".repeat(112));
        for (c, config) in configs.iter().enumerate() {
            let (us, kb) = med[c];
            let rtf = STEP * 1e6 / us;
            let (tr, mr) = match reference {
                Some(r) => (us / med[r].0, kb / med[r].1),
                None => (f64::NAN, f64::NAN),
            };
            println!(
                "          | {:<38} | {:>10.3} | {:>10.0}x | {:>10.1} | {:>9.2} | {:>9.2}",
                config.label,
                us,
                rtf,
                kb / 1024.0,
                tr,
                mr
            );
            csv.push_str(&format!(
                "\"{machine}\",{},{load_before},{load_after},{model},{},{us:.4},{rtf:.1},{kb:.0},{tr:.4},{mr:.4},{},{}\n",
                cores(),
                config.key,
                args.runs,
                args.steps
            ));
        }
    }
    // FMI 3.0 against FMI 2.0, the same loop over the same binaries, run for run interleaved.
    for (m, &model) in args.models.iter().enumerate() {
        let med = |key: &str| {
            configs.iter().position(|c| c.key == key).map(|c| {
                median(
                    samples[m][c]
                        .iter()
                        .map(|s| s.cpu_s / args.steps as f64 * 1e6)
                        .collect(),
                )
            })
        };
        for (two, three) in [("native", "native3"), ("native-get6", "native3-get6")] {
            if let (Some(a), Some(b)) = (med(two), med(three)) {
                println!(
                    "model = {model}: {three} / {two} = {:.3} ({b:.3} us against {a:.3} us a step)",
                    b / a
                );
            }
        }
    }
    if !growth.is_empty() {
        println!();
        println!(
            "peak memory of the harness over {} and {} steps:",
            args.steps,
            args.steps * 10
        );
        for (model, key, short, long) in &growth {
            println!(
                "  model = {model} {key:<12} {:>8.1} MB -> {:>8.1} MB ({:+.1} %)",
                short / 1024.0,
                long / 1024.0,
                (long / short - 1.0) * 100.0
            );
            csv.push_str(&format!(
                "\"{machine}\",{},{load_before},{load_after},{model},{key} x10 steps,,,{long:.0},,{:.4},1,{}\n",
                cores(),
                long / short,
                args.steps * 10
            ));
        }
    }
    let out = args.out.clone().unwrap_or_else(|| work.join("bench.csv"));
    fs::write(&out, csv).with_context(|| format!("cannot write {}", out.display()))?;
    println!();
    println!("written: {}", out.display());
    if process_rows {
        process::bench(&env, &args.models, args.runs, args.process_steps)?;
    }
    if step_rows {
        fsic_step::bench(args.core)?;
    }
    Ok(())
}

/// An unzipped FMU: its linux64 binary, the resources URI, the GUID and the value
/// references by name.
type Unpacked = (PathBuf, String, String, Vec<(String, u32)>);

/// Unzips an FMU.
fn unpack(fmu: &Path, dir: &Path) -> Result<Unpacked> {
    if dir.exists() {
        fs::remove_dir_all(dir)?;
    }
    let file = fs::File::open(fmu).with_context(|| format!("cannot open {}", fmu.display()))?;
    zip::ZipArchive::new(file)?.extract(dir)?;
    let xml = fs::read_to_string(dir.join("modelDescription.xml"))?;
    let md = model_description::ModelDescription::from_xml(&xml)
        .map_err(|e| anyhow::anyhow!("{}: {e:?}", fmu.display()))?;
    let id = md
        .co_simulation
        .as_ref()
        .context("not a co-simulation FMU")?
        .model_identifier
        .clone();
    let so = dir.join("binaries/linux64").join(format!("{id}.so"));
    let uri = format!("file://{}", dir.join("resources").display());
    let vars = md
        .model_variables
        .iter()
        .map(|v| (v.name.clone(), v.value_reference))
        .collect();
    Ok((so, uri, md.guid.clone(), vars))
}

/// The value references native_loop.c and native_loop3.c read from `FSIC_BENCH_VRS`, in their
/// order, from the variables of the controller and the plant.
fn bench_vrs(cvars: &[(String, u32)], pvars: &[(String, u32)]) -> Result<String> {
    let vr = |vars: &[(String, u32)], name: &str| -> Result<String> {
        vars.iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.to_string())
            .with_context(|| format!("no variable {name}"))
    };
    Ok([
        vr(cvars, "theta")?,
        vr(cvars, "theta_ref")?,
        vr(cvars, "tau")?,
        vr(cvars, "d_hat")?,
        vr(cvars, "saturated")?,
        vr(cvars, "q_mode")?,
        vr(cvars, "Ts")?,
        vr(pvars, "tau")?,
        vr(pvars, "tau_ext")?,
        vr(pvars, "theta")?,
        vr(pvars, "theta_link")?,
        vr(pvars, "model")?,
    ]
    .join(" "))
}

/// Unzips an FMI 3.0 FMU: its x86_64-linux binary, the resource path (a directory path with a
/// trailing separator, as FMI 3.0 passes it), the instantiation token and the value references
/// by name.
fn unpack3(fmu: &Path, dir: &Path) -> Result<Unpacked> {
    if dir.exists() {
        fs::remove_dir_all(dir)?;
    }
    let file = fs::File::open(fmu).with_context(|| format!("cannot open {}", fmu.display()))?;
    zip::ZipArchive::new(file)?.extract(dir)?;
    let xml = fs::read_to_string(dir.join("modelDescription.xml"))?;
    let md = crate::package::fmi3_summary(&xml).with_context(|| fmu.display().to_string())?;
    let so = dir
        .join("binaries/x86_64-linux")
        .join(format!("{}.so", md.model_identifier));
    let resources = format!("{}/", dir.join("resources").display());
    Ok((so, resources, md.instantiation_token, md.value_references))
}

impl Env {
    /// The FMI 2.0 native C loop over `steps` steps of plant `model`, reading the six recorded
    /// outputs each step if `get6`; its value references in `FSIC_BENCH_VRS`.
    fn native_command(&self, model: i32, steps: u64, get6: bool, batch: bool) -> Command {
        let mut cmd = Command::new(&self.native);
        cmd.arg(&self.controller_so)
            .arg(&self.controller_uri)
            .arg(&self.controller_guid)
            .arg(&self.plant_so)
            .arg(&self.plant_uri)
            .arg(&self.plant_guid)
            .args([
                model.to_string(),
                steps.to_string(),
                if get6 { "1" } else { "0" }.into(),
                if batch { "1" } else { "0" }.into(),
            ])
            .env("FSIC_BENCH_VRS", &self.vrs);
        cmd
    }
}

/// One child run of `key`.
fn measure(env: &Env, key: &str, model: i32, steps: u64) -> Result<Sample> {
    let mut cmd = Command::new("taskset");
    cmd.arg("-c").arg(env.core.to_string());
    match key {
        "direct" | "harness" | "harness-csv" | "harness3" => {
            cmd.arg(&env.exe)
                .args(["bench-child", key, &model.to_string(), &steps.to_string()])
                .arg(env.work.join(format!("{key}.csv")));
        }
        "native3" | "native3-get6" => {
            let (c, p) = (&env.fmi3.controller, &env.fmi3.plant);
            cmd.arg(&env.fmi3.native)
                .args([&c.0, Path::new(&c.1), Path::new(&c.2)])
                .args([&p.0, Path::new(&p.1), Path::new(&p.2)])
                .args([
                    model.to_string(),
                    steps.to_string(),
                    if key == "native3" { "0" } else { "1" }.into(),
                ])
                .env("FSIC_BENCH_VRS", &env.fmi3.vrs);
        }
        "native" | "native-get6" | "native-batched" => {
            let native =
                env.native_command(model, steps, key == "native-get6", key == "native-batched");
            cmd.arg(native.get_program()).args(native.get_args());
            cmd.env("FSIC_BENCH_VRS", &env.vrs);
        }
        "fmpy" | "libcosim" | "ecos" => {
            let spec = env.work.join(format!("spec_{key}.json"));
            fs::write(
                &spec,
                format!(
                    "{{\"controller\": {:?}, \"plant\": {:?}, \"step\": {STEP}, \"steps\": {steps}, \
                     \"model\": {model}, \"q_mode\": {}}}",
                    env.controller_fmu.display().to_string(),
                    env.plant_fmu.display().to_string(),
                    fsic::QMode::ImpedanceShaping.code()
                ),
            )?;
            cmd.arg(&env.python).arg(&env.script).arg(key).arg(&spec);
        }
        _ => bail!("unknown configuration {key}"),
    }
    let out = cmd
        .output()
        .with_context(|| format!("cannot start {cmd:?}"))?;
    if !out.status.success() {
        bail!(
            "{cmd:?} failed with {}: {}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().last().unwrap_or("").trim().to_string();
    if line.starts_with('{') {
        // {"cpu_s": x, "maxrss_kb": y, ...}
        let v: serde_json::Value = serde_json::from_str(&line)?;
        return Ok(Sample {
            cpu_s: v["cpu_s"].as_f64().context("cpu_s")?,
            maxrss_kb: v["maxrss_kb"].as_f64().context("maxrss_kb")?,
        });
    }
    let mut it = line.split_whitespace();
    let cpu_s = it.next().context("no output")?.parse()?;
    let maxrss_kb = it.next().context("no peak memory")?.parse()?;
    Ok(Sample { cpu_s, maxrss_kb })
}

/// CPU time of this process, user plus system.
fn cpu_seconds() -> f64 {
    // SAFETY: rusage is plain data, for which all zero bytes are a valid value.
    let mut r: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: getrusage only writes the struct it is given.
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut r) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(r.ru_utime) + tv(r.ru_stime)
}

/// Peak resident memory of this process image, kB: `VmHWM` of /proc/self/status. Not
/// `ru_maxrss`, which Linux carries over a fork and an exec, so that every child would report
/// at least the resident size of the parent that started it.
fn maxrss_kb() -> u64 {
    fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|v| v.parse().ok())
        })
        .unwrap_or(0)
}

/// `xtask bench-child KEY MODEL STEPS CSV`: one timed run in this process; prints
/// "CPU_SECONDS MAXRSS_KB".
pub fn child(key: &str, model: i32, steps: u64, csv: &Path) -> Result<()> {
    let cpu = match key {
        "direct" => {
            use direct_loop::{Algorithm, Excitation};
            let plant = joint::PlantParams {
                model: joint::PlantModel::try_from(model)?,
                ..joint::PlantParams::DEFAULT
            };
            let excitation = Excitation {
                ref_step: 0.0,
                ref_step_time: 0.0,
                push_amplitude: 0.5,
                push_frequency: 0.4,
            };
            let mut out = Vec::with_capacity(steps as usize);
            let start = cpu_seconds();
            direct_loop::run_into(
                &fsic::ControllerParams::DEFAULT,
                &plant,
                Algorithm::GaussSeidel,
                &excitation,
                0.0,
                STEP,
                steps,
                &mut out,
            )?;
            let cpu = cpu_seconds() - start;
            std::hint::black_box(&out);
            cpu
        }
        "harness" | "harness-csv" | "harness3" => {
            use cosim::runtime::{self, FmuCache, RunOptions, Simulation};
            let cache = FmuCache::new();
            let overrides = cosim::scenario::Overrides {
                sets: vec![cosim::scenario::Set::typed(
                    "plant",
                    "model",
                    cosim::system::Value::Int32(model),
                )],
                stop: Some(steps as f64 * STEP),
                ..Default::default()
            };
            let mut scenario = workspace_root().join("scenarios/compliance.toml");
            if key == "harness3" {
                // The same scenario over the FMI 3.0 twins of the FMUs.
                let fmi3 = workspace_root().join("target/fmu/fmi3");
                let text = fs::read_to_string(&scenario)?
                    .replace(
                        "\"../target/fmu/fsic_controller.fmu\"",
                        &format!(
                            "{:?}",
                            fmi3.join("fsic_controller.fmu").display().to_string()
                        ),
                    )
                    .replace(
                        "\"../target/fmu/joint_plant.fmu\"",
                        &format!("{:?}", fmi3.join("joint_plant.fmu").display().to_string()),
                    );
                scenario = csv.with_extension("toml");
                fs::write(&scenario, text)?;
            }
            let (mut system, _) = runtime::load_system_file(&scenario, &overrides, &cache)?;
            let record = key == "harness-csv";
            if !record {
                system.records.clear();
            }
            let sim = Simulation::new(system, &cache)?;
            let options = RunOptions::default();
            let start = cpu_seconds();
            let outcome = if record {
                sim.run_to_csv(&options, csv)?
            } else {
                sim.run(&options, &mut Discard)?
            };
            let cpu = cpu_seconds() - start;
            if outcome.steps != steps {
                bail!("{} steps instead of {steps}", outcome.steps);
            }
            cpu
        }
        _ => bail!("unknown configuration {key}"),
    };
    println!("{cpu:.9} {}", maxrss_kb());
    Ok(())
}

/// A sink that keeps nothing.
struct Discard;

impl cosim::sink::Sink for Discard {
    fn check(&self, _: &[cosim::system::Port], _: u64) -> Result<(), cosim::sink::SinkError> {
        Ok(())
    }
    fn begin(&mut self, _: &[cosim::system::Port], _: u64) -> Result<(), cosim::sink::SinkError> {
        Ok(())
    }
    fn row(&mut self, _: f64, _: &[cosim::system::Value]) -> Result<(), cosim::sink::SinkError> {
        Ok(())
    }
    fn finish(&mut self) -> Result<(), cosim::sink::SinkError> {
        Ok(())
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

fn load_average() -> String {
    fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into())
}

fn cores() -> usize {
    std::thread::available_parallelism().map_or(0, |n| n.get())
}

/// The CPU model from /proc/cpuinfo and the number of cores.
fn machine() -> String {
    let model = fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown cpu".into());
    format!("{model}, {} cores", cores())
}
