//! Seeded mutations of whole systems through the command line: the packaged `fsic_joint.ssp`
//! (its entries, the XML of its SSD, its numbers and its paths) and a TOML system file over the
//! same FMUs (its lines, values and paths). Every case runs the binary with its address space
//! capped and a deadline ([`support::harness_capped`]) over an earlier result, and must:
//!
//! - end with an exit code of the harness's classes (no abort, no panic, no signal);
//! - leave its TMPDIR empty;
//! - when it is refused (exit code 2, 3 or 5), leave the earlier result as it was, and name
//!   the system file in its error (a run beyond a limit names the limit instead);
//! - when an FMU fails part-way (exit code 4), leave either the earlier result or a whole CSV.
//!
//! Deterministic (a case is a function of its seed) and bounded: at most [`CASES`] cases of
//! each kind, within [`BUDGET`] each.

mod support;

#[path = "../../modelDescription/tests/support/mutate.rs"]
mod mutate;

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use cosim::signal::{Signal, TableSource};
use mutate::{mutate, Rng};
use support::{harness_capped, stderr};

const SEED: u64 = 0x55b0_f022;
const CASES: u64 = 300;
/// The time of each kind (SSP, TOML); the whole test stays within a minute in release.
const BUDGET: Duration = Duration::from_secs(25);
/// The steps a case may run: a mutated stop time is refused by this limit, not waited for.
const MAX_STEPS: &str = "30000";
const EARLIER: &str = "\"time\",\"x\"\n0.0,1.0\n";

/// The packaged FMUs and archive (`cargo xtask package`; `FSIC_FMU_DIR`, default target/fmu).
fn packaged(name: &str) -> PathBuf {
    let dir = std::env::var_os("FSIC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu"));
    let path = dir.join(name);
    assert!(
        path.is_file(),
        "{} is missing: run `cargo xtask package` (or set FSIC_FMU_DIR)",
        path.display()
    );
    path
}

/// The entries of a zip archive, in order.
fn entries(archive: &Path) -> Vec<(String, Vec<u8>)> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(archive).unwrap()).unwrap();
    (0..zip.len())
        .map(|i| {
            let mut e = zip.by_index(i).unwrap();
            let name = e.name().unwrap().into_owned();
            let mut bytes = Vec::new();
            e.read_to_end(&mut bytes).unwrap();
            (name, bytes)
        })
        .collect()
}

fn write_zip(path: &Path, entries: &[(String, Vec<u8>)], rng: &mut Rng) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let method = if rng.below(2) == 0 {
        zip::CompressionMethod::Stored
    } else {
        zip::CompressionMethod::Deflated
    };
    let options = zip::write::SimpleFileOptions::default().compression_method(method);
    for (name, bytes) in entries {
        // A duplicated name is refused by the writer; the archive then holds it once.
        if zip.start_file(name.as_str(), options).is_ok() {
            zip.write_all(bytes).unwrap();
        }
    }
    zip.finish().unwrap();
}

/// Values that are not, or barely, what a field holds.
const ODD_NUMBERS: &[&str] = &[
    "NaN",
    "-inf",
    "1e999",
    "-1",
    "0",
    "-0",
    "1e-300",
    "1e300",
    "",
    " ",
    "1,5",
    "0x10",
    "1e",
    "99999999999999999999",
    "-2147483649",
    "4294967296",
    "2.5",
    "7",
];

/// Paths a `source` or a `path` may hold.
const ODD_PATHS: &[&str] = &[
    "/dev/zero",
    "/dev/null",
    "/",
    ".",
    "resources/",
    "resources",
    "../../../../etc/passwd",
    "/etc/passwd",
    "resources/missing.fmu",
    "resources/joint_plant.fmu/../fsic_controller.fmu",
    "./resources/joint_plant.fmu",
    "resources\\joint_plant.fmu",
    "file:///dev/zero",
    "%2e%2e/x.fmu",
    "SystemStructure.ssd",
    "fsic_joint.ssp",
    "r.csv",
    "",
];

/// The byte ranges of the values of the attributes named `name` (`name="..."`).
fn attribute_values(doc: &[u8], name: &str) -> Vec<(usize, usize)> {
    let needle = format!("{name}=\"");
    let text = String::from_utf8_lossy(doc);
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(at) = text[from..].find(&needle) {
        let start = from + at + needle.len();
        match text[start..].find('"') {
            Some(len) => out.push((start, start + len)),
            None => break,
        }
        from = start;
    }
    out
}

/// Replaces the value of one attribute among `names` with one of `values`.
fn replace_attribute(doc: &mut Vec<u8>, names: &[&str], values: &[&str], rng: &mut Rng) -> bool {
    let ranges: Vec<(usize, usize)> = names
        .iter()
        .flat_map(|n| attribute_values(doc, n))
        .collect();
    if ranges.is_empty() {
        return false;
    }
    let (a, b) = *rng.pick(&ranges);
    doc.splice(a..b, rng.pick(values).bytes());
    true
}

/// One mutation of the archive's entries; its name.
fn mutate_archive(entries: &mut Vec<(String, Vec<u8>)>, rng: &mut Rng) -> String {
    let ssd = entries
        .iter()
        .position(|(n, _)| n == "SystemStructure.ssd")
        .unwrap_or(0);
    match rng.below(8) {
        0 | 1 => {
            let (doc, names) = mutate(&entries[ssd].1, rng);
            entries[ssd].1 = doc;
            format!("SSD XML: {names:?}")
        }
        2 => {
            let numbers = [
                "startTime",
                "stopTime",
                "baseStepSize",
                "value",
                "factor",
                "offset",
            ];
            replace_attribute(&mut entries[ssd].1, &numbers, ODD_NUMBERS, rng);
            "SSD number".into()
        }
        3 => {
            replace_attribute(&mut entries[ssd].1, &["source"], ODD_PATHS, rng);
            "SSD source".into()
        }
        4 => {
            let i = rng.below(entries.len());
            let name = entries.remove(i).0;
            format!("entry {name} dropped")
        }
        5 => {
            let i = rng.below(entries.len());
            let names = [
                "../escaped.fmu",
                "/absolute.fmu",
                "resources/../../x.fmu",
                "resources/",
                "SystemStructure.ssd",
                "resources/fsic_controller.fmu",
            ];
            let to = rng.pick(&names).to_string();
            let from = std::mem::replace(&mut entries[i].0, to.clone());
            format!("entry {from} renamed {to}")
        }
        6 => {
            // An FMU entry truncated, emptied or replaced.
            let fmus: Vec<usize> = (0..entries.len())
                .filter(|&i| entries[i].0.ends_with(".fmu"))
                .collect();
            if fmus.is_empty() {
                return "no FMU entry".into();
            }
            let i = *rng.pick(&fmus);
            let bytes = &mut entries[i].1;
            match rng.below(3) {
                0 => bytes.truncate(rng.below(bytes.len().max(1))),
                1 => bytes.clear(),
                _ => {
                    let at = rng.below(bytes.len().max(1));
                    if at < bytes.len() {
                        bytes[at] ^= 1 << rng.below(8);
                    }
                }
            }
            format!("entry {} damaged", entries[i].0)
        }
        _ => {
            let i = rng.below(entries.len());
            let copy = entries[i].clone();
            entries.push(copy);
            format!("entry {} twice", entries[i].0)
        }
    }
}

/// The TOML system file over `fmus/` and `table.csv`: the paper's loop (`closed_loop::Loop`)
/// for 2 s, its reference read from the table, a 0.5 N m push at 0.4 Hz.
fn system_text() -> String {
    closed_loop::Loop {
        stop: 2.0,
        theta_ref: Signal::Table(TableSource {
            file: "table.csv".into(),
            column: Some("u".into()),
            interpolation: None,
            samples: None,
        }),
        tau_ext: closed_loop::sine(0.5, 0.4),
        ..closed_loop::Loop::new("fmus/fsic_controller.fmu", "fmus/joint_plant.fmu")
    }
    .to_toml()
}

/// Values a TOML key may be given.
const ODD_VALUES: &[&str] = &[
    "nan",
    "-inf",
    "1e308",
    "-1",
    "0",
    "99999999999999999999",
    "\"\"",
    "\"/dev/zero\"",
    "\"fmus\"",
    "\"../../../etc/passwd\"",
    "\"table.csv\"",
    "\"s.toml\"",
    "\"r.csv\"",
    "\"a\\u0000b\"",
    "\"\\u001b[31m\"",
    "[]",
    "[1, \"x\"]",
    "{}",
    "true",
    "\"gauss\"",
    "\"controller.nope\"",
];

/// One to three mutations of the TOML text; their names.
fn mutate_toml(text: &str, rng: &mut Rng) -> (Vec<u8>, Vec<&'static str>) {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let mut names = Vec::new();
    for _ in 0..1 + rng.below(3) {
        let i = rng.below(lines.len());
        let name = match rng.below(6) {
            0 => {
                lines.remove(i);
                "line dropped"
            }
            1 => {
                let copy = lines[i].clone();
                lines.insert(i, copy);
                "line twice"
            }
            2 | 3 => match lines[i].split_once(" = ") {
                Some((key, _)) => {
                    lines[i] = format!("{key} = {}", rng.pick(ODD_VALUES));
                    "value replaced"
                }
                None => "no value",
            },
            4 => {
                let j = rng.below(lines.len());
                lines.swap(i, j);
                "lines swapped"
            }
            _ => {
                let junk = [
                    "[[fmu]]",
                    "[[stimulus]]",
                    "[fmu.parameters]",
                    "name = \"plant\"",
                    "path = \"/dev/zero\"",
                    "file = \"/dev/zero\"",
                    "kind = \"table\"",
                    "x = 1",
                    "[experiment",
                    "\u{1}",
                ];
                lines.insert(i, rng.pick(&junk).to_string());
                "line inserted"
            }
        };
        names.push(name);
    }
    (lines.join("\n").into_bytes(), names)
}

/// Runs one case in `dir` (with `tmp` its TMPDIR) over an earlier `r.csv`, and checks it.
fn check(dir: &Path, tmp: &Path, system: &str, describe: &dyn Fn() -> String) -> Option<i32> {
    let out = dir.join("r.csv");
    std::fs::write(&out, EARLIER).unwrap();
    let o = harness_capped(
        &["run", system, "--output", "r.csv", "--max-steps", MAX_STEPS],
        dir,
        tmp,
    );
    let err = stderr(&o);
    let code = o.status.code();
    assert!(
        matches!(code, Some(0 | 2 | 3 | 4 | 5)),
        "{}: exit {:?}: {err}",
        describe(),
        o.status
    );
    assert!(!err.contains("panicked"), "{}: {err}", describe());
    let left: Vec<_> = std::fs::read_dir(tmp).unwrap().collect();
    assert!(
        left.is_empty(),
        "{}: TMPDIR keeps {left:?}: {err}",
        describe()
    );
    let now = std::fs::read_to_string(&out).unwrap_or_default();
    match code {
        Some(0) => {}
        Some(4) => assert!(
            now == EARLIER || (now.starts_with("\"time\"") && now.ends_with('\n')),
            "{}: {now:.200}: {err}",
            describe()
        ),
        _ => {
            assert_eq!(
                now,
                EARLIER,
                "{}: the earlier result changed: {err}",
                describe()
            );
            let error = err
                .lines()
                .find(|l| l.starts_with("error: "))
                .unwrap_or_default();
            assert!(
                error.contains(system)
                    || error.contains("more than the limit")
                    || error.starts_with("error: --output r.csv is the "),
                "{}: the error names neither {system} nor a limit: {err}",
                describe()
            );
        }
    }
    let parts: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".part"))
        .collect();
    assert!(parts.is_empty(), "{}: {parts:?}", describe());
    code
}

/// Counts the exit codes of a kind's cases, for the report.
fn tally(codes: &[Option<i32>]) -> String {
    let mut counts = std::collections::BTreeMap::new();
    for c in codes {
        *counts.entry(c.unwrap_or(-1)).or_insert(0) += 1;
    }
    format!("{counts:?}")
}

#[test]
fn mutated_ssp_archives_are_run_or_refused_cleanly() {
    let base = entries(&packaged("fsic_joint.ssp"));
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let started = Instant::now();
    let mut codes = Vec::new();
    for case in 0..CASES {
        if started.elapsed() > BUDGET {
            break;
        }
        let seed = SEED.wrapping_add(case);
        let mut rng = Rng::new(seed);
        let mut archive = base.clone();
        let mutations: Vec<String> = (0..1 + rng.below(2))
            .map(|_| mutate_archive(&mut archive, &mut rng))
            .collect();
        write_zip(&dir.path().join("case.ssp"), &archive, &mut rng);
        let describe = || format!("SSP case {case} (seed {seed:#x}): {mutations:?}");
        codes.push(check(dir.path(), &tmp, "case.ssp", &describe));
    }
    eprintln!(
        "{} SSP cases in {:.1?}: exit codes {}",
        codes.len(),
        started.elapsed(),
        tally(&codes)
    );
    assert!(codes.len() >= 20, "too few cases in the budget");
    assert!(codes.contains(&Some(0)) && codes.iter().any(|c| *c != Some(0)));
}

#[test]
fn mutated_toml_system_files_are_run_or_refused_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    std::fs::create_dir(dir.path().join("fmus")).unwrap();
    for name in ["fsic_controller.fmu", "joint_plant.fmu"] {
        std::fs::copy(packaged(name), dir.path().join("fmus").join(name)).unwrap();
    }
    std::fs::write(dir.path().join("table.csv"), "time,u\n0,0\n1,0.1\n2,0\n").unwrap();
    let system = system_text();
    let started = Instant::now();
    let mut codes = Vec::new();
    for case in 0..CASES {
        if started.elapsed() > BUDGET {
            break;
        }
        let seed = SEED.wrapping_add(case);
        let mut rng = Rng::new(seed);
        let (text, mutations) = mutate_toml(&system, &mut rng);
        std::fs::write(dir.path().join("s.toml"), &text).unwrap();
        let describe = || {
            format!(
                "TOML case {case} (seed {seed:#x}): {mutations:?}:\n{}",
                String::from_utf8_lossy(&text)
            )
        };
        codes.push(check(dir.path(), &tmp, "s.toml", &describe));
    }
    eprintln!(
        "{} TOML cases in {:.1?}: exit codes {}",
        codes.len(),
        started.elapsed(),
        tally(&codes)
    );
    assert!(codes.len() >= 20, "too few cases in the budget");
    assert!(codes.contains(&Some(0)) && codes.iter().any(|c| *c != Some(0)));
}
