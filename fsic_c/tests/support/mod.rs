//! What the tests of the C library share: where the two builds of the static library are, how
//! a C program is compiled against one, and the packaged FMUs.
//!
//! The two builds:
//!
//! - the `std` build, the staticlib this `cargo test` built beside the test binaries
//!   (`<profile>/deps/libfsic_c.a`, the same features as the FMUs: `fsic` with `std`);
//! - the firmware build: `no_std`, no allocator, `panic = "abort"`, built here by a nested
//!   cargo (`cargo rustc -p fsic_c --no-default-features --crate-type staticlib`) into a target
//!   directory of its own (the outer cargo holds the lock of this one). If the core or any of
//!   its dependencies used `std`, this build would fail: with `std` linked in, the library's own
//!   panic handler would be a second one.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

pub fn include_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("include")
}

pub fn c_source(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/c")
        .join(name)
}

/// `<target>/<profile>/deps`, where this test binary and the std build of the library are.
fn deps_dir() -> PathBuf {
    std::env::current_exe()
        .unwrap()
        .parent()
        .unwrap()
        .to_path_buf()
}

/// `<target>/<profile>`, where `cargo test --workspace` puts the `harness` binary.
pub fn profile_dir() -> PathBuf {
    deps_dir().parent().unwrap().to_path_buf()
}

/// The `harness` binary of this build (`cargo test --workspace --release` builds it for the
/// harness's own CLI tests).
pub fn harness_exe() -> PathBuf {
    let exe = profile_dir().join("harness");
    assert!(
        exe.is_file(),
        "{} is missing: run `cargo test --workspace --release` (or `cargo build --release -p \
         harness` first)",
        exe.display()
    );
    exe
}

/// A packaged FMU, from `$FSIC_FMU_DIR` (set by `cargo xtask test`), else `target/fmu`.
pub fn fmu(id: &str) -> PathBuf {
    let dir = std::env::var_os("FSIC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target/fmu"));
    let p = dir.join(format!("{id}.fmu"));
    assert!(
        p.is_file(),
        "{} is missing: run `cargo xtask package` first (or `cargo xtask test`)",
        p.display()
    );
    p
}

/// Which build of the static library a C program links.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Build {
    /// With `std`, as the FMU is built.
    Std,
    /// `no_std`, `panic = "abort"`: what firmware links.
    Firmware,
}

pub const BUILDS: [Build; 2] = [Build::Std, Build::Firmware];

/// Runs `cmd`, failing with its output when it fails.
pub fn run(cmd: &mut Command) -> Output {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot start {cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "{cmd:?} failed with {}:\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A cargo command at the workspace root, building into the firmware target directory.
pub fn nested_cargo(args: &[&str]) -> Command {
    let mut cmd = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    cmd.current_dir(workspace_root())
        .args(args)
        .arg("--target-dir")
        .arg(firmware_target_dir())
        .args(["--config", "profile.release.panic=\"abort\""]);
    cmd
}

pub fn firmware_target_dir() -> PathBuf {
    profile_dir().parent().unwrap().join("fsic_c_firmware")
}

/// The static library of `build` (the firmware build is made once per test binary).
pub fn staticlib(build: Build) -> PathBuf {
    match build {
        Build::Std => {
            let lib = deps_dir().join("libfsic_c.a");
            assert!(lib.is_file(), "{} is missing", lib.display());
            lib
        }
        Build::Firmware => {
            static BUILT: OnceLock<PathBuf> = OnceLock::new();
            BUILT
                .get_or_init(|| {
                    run(&mut nested_cargo(&[
                        "rustc",
                        "--release",
                        "-p",
                        "fsic_c",
                        "--no-default-features",
                        "--crate-type",
                        "staticlib",
                    ]));
                    firmware_target_dir().join("release/libfsic_c.a")
                })
                .clone()
        }
    }
}

/// Compiles the C `sources` into the executable `exe`, linked with the library of `build`.
/// Strict C11 with warnings as errors; no contraction of `a * b + c` into a fused
/// multiply-add, so that C computes the stimuli exactly as the harness does.
pub fn compile(sources: &[PathBuf], build: Build, exe: &Path) {
    let mut cmd = Command::new(std::env::var_os("CC").unwrap_or_else(|| "cc".into()));
    cmd.args([
        "-std=c11",
        "-D_GNU_SOURCE",
        "-O2",
        "-ffp-contract=off",
        "-Wall",
        "-Wextra",
        "-Werror",
    ])
    .arg("-I")
    .arg(include_dir())
    .args(sources)
    .arg(staticlib(build))
    .arg("-o")
    .arg(exe);
    match build {
        // What a std staticlib needs of the system (rustc --print native-static-libs).
        Build::Std => cmd.args([
            "-lgcc_s",
            "-lutil",
            "-lrt",
            "-lpthread",
            "-lm",
            "-ldl",
            "-lc",
        ]),
        // The firmware's side of the contract, its fsic_panic; and unused sections dropped,
        // as a firmware link does: the prebuilt x86-64 `core` refers to the unwinder's
        // personality routine from code the library never calls (a Cortex-M `core` is built
        // with panic = "abort" and has no such reference).
        Build::Firmware => {
            cmd.arg(c_source("fsic_panic.c"))
                .args(["-Wl,--gc-sections", "-lm", "-ldl"])
        }
    };
    run(&mut cmd);
}

/// One file of an FMU archive.
pub fn fmu_file(fmu: &Path, name: &str) -> Vec<u8> {
    use std::io::Read;
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut f = zip.by_name(name).unwrap();
    let mut bytes = Vec::new();
    f.read_to_end(&mut bytes).unwrap();
    bytes
}

/// The model description of an FMU.
pub fn model_description(fmu: &Path) -> model_description::ModelDescription {
    let xml = String::from_utf8(fmu_file(fmu, "modelDescription.xml")).unwrap();
    model_description::ModelDescription::from_xml(&xml).unwrap()
}
