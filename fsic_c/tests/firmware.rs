//! The firmware build, checked on this machine's target: the `no_std` core builds alone
//! (`cargo build -p fsic --no-default-features`), the library built without `std` (no
//! allocator, `panic = "abort"`) needs nothing of the system but the memory functions, formats
//! no float on any path from its entry points, and its code and stack stay small. The figures
//! are printed (`cargo test -p fsic_c --test firmware -- --nocapture`) and are those of
//! `docs/firmware.md`.
//!
//! What the library needs is found as a linker sees it: a relocatable link
//! (`ld -r --gc-sections`) of the static library that keeps only what the nine entry points
//! reach; its undefined symbols are what firmware must provide, and its sections are the code
//! and data a firmware image gets.

mod support;

use std::path::Path;
use std::process::Command;

use support::Build;

const ENTRY_POINTS: [&str; 9] = [
    "fsic_params_default",
    "fsic_size",
    "fsic_align",
    "fsic_init",
    "fsic_error_text",
    "fsic_step",
    "fsic_retune",
    "fsic_reset",
    "fsic_build_id",
];

/// What the firmware build may ask of its environment: the memory functions the compiler
/// calls for copies and comparisons, and the firmware's own `fsic_panic`. On this target the
/// prebuilt `core` (built with unwinding) also names the personality routine of its unwind
/// tables, from code that `--gc-sections` drops in a final link (`closed_loop.rs` links the
/// C program so); a Cortex-M `core` is built with `panic = "abort"` and has no such reference.
const MAY_NEED: [&str; 7] = [
    "memcpy",
    "memmove",
    "memset",
    "memcmp",
    "bcmp",
    "fsic_panic",
    "rust_eh_personality",
];

/// The part of the firmware build that the entry points reach, as one relocatable object.
fn reachable_object(dir: &Path) -> std::path::PathBuf {
    let out = dir.join("fsic_reachable.o");
    let mut ld = Command::new(std::env::var_os("LD").unwrap_or_else(|| "ld".into()));
    ld.args(["-r", "--gc-sections"]);
    for e in ENTRY_POINTS {
        ld.args(["-u", e]);
    }
    ld.arg("-o")
        .arg(&out)
        .arg(support::staticlib(Build::Firmware));
    support::run(&mut ld);
    out
}

/// The symbol table of an object: (undefined?, name) per symbol.
fn symbols(object: &Path) -> Vec<(bool, String)> {
    let out = support::run(Command::new("readelf").arg("-sW").arg(object));
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            // Num: Value Size Type Bind Vis Ndx Name
            (f.len() == 8 && f[0].ends_with(':')).then(|| (f[6] == "UND", f[7].to_string()))
        })
        .collect()
}

/// `size` of a file: text, data, bss in bytes.
fn size(file: &Path) -> (u64, u64, u64) {
    let out = support::run(Command::new("size").arg(file));
    let text = String::from_utf8(out.stdout).unwrap();
    let f: Vec<u64> = text
        .lines()
        .nth(1)
        .unwrap()
        .split_whitespace()
        .take(3)
        .map(|v| v.parse().unwrap())
        .collect();
    (f[0], f[1], f[2])
}

#[test]
fn the_core_builds_alone_without_std() {
    support::run(&mut support::nested_cargo(&[
        "build",
        "--release",
        "-p",
        "fsic",
        "--no-default-features",
    ]));
}

#[test]
fn the_firmware_build_needs_only_memory_functions_and_formats_no_float() {
    let dir = tempfile::tempdir().unwrap();
    let object = reachable_object(dir.path());
    let symbols = symbols(&object);
    let defined: Vec<&str> = symbols
        .iter()
        .filter(|(und, _)| !und)
        .map(|(_, n)| n.as_str())
        .collect();
    for e in ENTRY_POINTS {
        assert!(defined.contains(&e), "{e} is not defined");
    }
    let needed: Vec<&str> = symbols
        .iter()
        .filter(|(und, name)| *und && !name.is_empty())
        .map(|(_, n)| n.as_str())
        .collect();
    let unexpected: Vec<&&str> = needed.iter().filter(|n| !MAY_NEED.contains(n)).collect();
    assert!(
        unexpected.is_empty(),
        "the firmware build needs {unexpected:?} (no allocator, no system call may be needed)"
    );
    // Float formatting lives in core::fmt::float and core::num::flt2dec (mangled names keep
    // the module path).
    let formatting: Vec<&&str> = defined
        .iter()
        .filter(|n| n.contains("flt2dec") || n.contains("5float"))
        .collect();
    assert!(
        formatting.is_empty(),
        "a path from the entry points formats floats: {formatting:?}"
    );
    let (text, data, bss) = size(&object);
    println!(
        "firmware build, what the entry points reach (x86-64, opt-level 3): text {text} B, \
         data {data} B, bss {bss} B; needs {needed:?}"
    );
    assert_eq!(bss, 0, "no static state");
    assert!(text < 256 * 1024, "text {text} B");
}

#[test]
fn stack_use_of_each_entry_point() {
    let dir = tempfile::tempdir().unwrap();
    for build in support::BUILDS {
        let exe = dir.path().join(format!("stack_{build:?}"));
        support::compile(&[support::c_source("stack.c")], build, &exe);
        let out = support::run(&mut Command::new(&exe));
        let text = String::from_utf8(out.stdout).unwrap();
        println!("stack use, {build:?} build (x86-64), bytes:\n{text}");
        let use_of = |name: &str| -> u64 {
            text.lines()
                .find_map(|l| l.strip_prefix(name)?.trim().parse().ok())
                .unwrap_or_else(|| panic!("no figure for {name}"))
        };
        // The step is what runs in the control interrupt: a small fixed frame.
        let step = use_of("fsic_step");
        assert!(
            step > 0 && step <= 1024,
            "{build:?}: fsic_step uses {step} B"
        );
        // Initialisation and retuning build the filters (matrix exponentials, Gramians).
        for name in ["fsic_init", "fsic_retune"] {
            let bytes = use_of(name);
            assert!(
                bytes > step && bytes <= 32 * 1024,
                "{build:?}: {name} uses {bytes} B"
            );
        }
    }
}
