//! Mutation test of the reader and the validator: thousands of deterministic mutations of
//! valid model descriptions (truncations; deletions of bytes, lines and elements; repeated
//! elements; bad numbers; deep nesting; invalid UTF-8; billion-laughs entities; stray text,
//! NUL and markup; misspelt attributes; huge values and element floods). Each case must
//! neither panic, nor take more than [`CASE_TIME`], nor allocate more than
//! [`case_allocation_cap`] bytes at its peak. What is read must be written and read back.
//!
//! Seeds: `tests/data/rich.xml`, the FMI 3.0 Reference FMUs' descriptions in
//! `tests/data/fmi3/`, and the modelDescription.xml of every .fmu in `FSIC_FMU_DIR` (FMI 2.0
//! and FMI 3.0) when that is set. Each case is read by the reader of its `fmiVersion`.

#[path = "support/mutate.rs"]
mod mutate;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::io::Read;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use model_description::fmi3::read::{Description, MAX_ARRAY_SIZE};
use model_description::{AnyModelDescription, ModelDescription};
use mutate::{mutate, Rng};

/// Cases per run, and the seed of the first.
const CASES: u64 = 20_000;
const SEED: u64 = 0x5eed_f00d;

/// Bound on one case (the slowest take a few milliseconds in release mode).
const CASE_TIME: Duration = Duration::from_secs(5);

/// Bound on the peak of live allocations during one case: the element tree and the model are
/// linear in the input.
fn case_allocation_cap(input_len: usize) -> usize {
    (8 << 20) + 64 * input_len
}

/// Counts the bytes the current thread holds, and their peak, while `COUNTING` is set.
struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static LIVE: Cell<usize> = const { Cell::new(0) };
    static PEAK: Cell<usize> = const { Cell::new(0) };
}

fn on_alloc(size: usize) {
    let _ = COUNTING.try_with(|counting| {
        if counting.get() {
            let live = LIVE.with(|l| {
                l.set(l.get() + size);
                l.get()
            });
            PEAK.with(|p| p.set(p.get().max(live)));
        }
    });
}

fn on_dealloc(size: usize) {
    let _ = COUNTING.try_with(|counting| {
        if counting.get() {
            LIVE.with(|l| l.set(l.get().saturating_sub(size)));
        }
    });
}

// SAFETY: every call is forwarded to the system allocator unchanged; the bookkeeping only
// touches const-initialised thread-locals, which never allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        on_alloc(layout.size());
        // SAFETY: forwarded with the caller's layout.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        on_dealloc(layout.size());
        // SAFETY: `ptr` was allocated by `System` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        on_dealloc(layout.size());
        on_alloc(new_size);
        // SAFETY: forwarded with the caller's pointer, layout and size.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Reads, validates, writes and reads back; returns the peak of live allocations and whether
/// the document was read.
fn run_case(doc: &[u8]) -> (usize, bool) {
    LIVE.with(|l| l.set(0));
    PEAK.with(|p| p.set(0));
    COUNTING.with(|c| c.set(true));
    let text = String::from_utf8_lossy(doc);
    let read = AnyModelDescription::from_xml_with_warnings(&text);
    let ok = read.is_ok();
    match read {
        Ok((AnyModelDescription::Fmi2(md), _warnings)) => {
            let _ = md.validate();
            let written = md.to_xml();
            if let Err(e) = ModelDescription::from_xml(&written) {
                panic!("what was read does not read back after writing: {e}\n{written}");
            }
        }
        Ok((AnyModelDescription::Fmi3(d), _warnings)) => check_fmi3(&d),
        Err(_) => {}
    }
    COUNTING.with(|c| c.set(false));
    (PEAK.with(Cell::get), ok)
}

/// What the FMI 3.0 reader promises of what it accepts: every variable has a size, within
/// the bound, and a start value of that size.
fn check_fmi3(d: &Description) {
    for v in &d.model_variables {
        let size = d
            .size(v)
            .unwrap_or_else(|| panic!("{} was read without a size", v.name));
        assert!(size <= MAX_ARRAY_SIZE);
        if let Some(start) = &v.start {
            if v.is_array() {
                assert_eq!(start.len(), size, "{}", v.name);
            }
        }
    }
}

/// The FMI 3.0 Reference FMUs' descriptions (BSD-2-Clause, `tests/data/fmi3/LICENSE.txt`).
const FMI3_SEEDS: [(&str, &[u8]); 4] = [
    (
        "tests/data/fmi3/BouncingBall.xml",
        include_bytes!("data/fmi3/BouncingBall.xml"),
    ),
    (
        "tests/data/fmi3/Dahlquist.xml",
        include_bytes!("data/fmi3/Dahlquist.xml"),
    ),
    (
        "tests/data/fmi3/Feedthrough.xml",
        include_bytes!("data/fmi3/Feedthrough.xml"),
    ),
    (
        "tests/data/fmi3/StateSpace.xml",
        include_bytes!("data/fmi3/StateSpace.xml"),
    ),
];

/// The seed documents: the built-in samples and the packaged FMUs' descriptions.
fn seeds() -> Vec<(String, Vec<u8>)> {
    let mut seeds = vec![(
        "tests/data/rich.xml".to_owned(),
        include_bytes!("data/rich.xml").to_vec(),
    )];
    seeds.extend(
        FMI3_SEEDS
            .iter()
            .map(|(name, xml)| (name.to_string(), xml.to_vec())),
    );
    if let Some(dir) = std::env::var_os("FSIC_FMU_DIR").filter(|d| !d.is_empty()) {
        let mut paths: Vec<_> = std::fs::read_dir(&dir)
            .expect("read FSIC_FMU_DIR")
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "fmu"))
            .collect();
        paths.sort();
        for path in paths {
            let mut zip = zip::ZipArchive::new(std::fs::File::open(&path).unwrap()).unwrap();
            let mut xml = Vec::new();
            zip.by_name("modelDescription.xml")
                .unwrap()
                .read_to_end(&mut xml)
                .unwrap();
            seeds.push((path.display().to_string(), xml));
        }
    }
    for (name, xml) in &seeds {
        let text = std::str::from_utf8(xml).unwrap();
        let (md, warnings) = AnyModelDescription::from_xml_with_warnings(text)
            .unwrap_or_else(|e| panic!("seed {name} does not read: {e}"));
        assert!(warnings.is_empty(), "seed {name}: {warnings:?}");
        if let AnyModelDescription::Fmi2(md) = md {
            assert!(
                md.validate().iter().all(|p| !p.is_error()),
                "seed {name} does not validate"
            );
        }
    }
    seeds
}

#[test]
fn mutated_model_descriptions_never_panic_hang_or_allocate_without_bound() {
    let seeds = seeds();
    let (to_worker, cases) = mpsc::channel::<(u64, Vec<u8>)>();
    let (to_main, results) = mpsc::channel::<(u64, std::thread::Result<(usize, bool)>)>();
    let worker = std::thread::spawn(move || {
        for (seed, doc) in cases {
            let result = std::panic::catch_unwind(|| run_case(&doc));
            COUNTING.with(|c| c.set(false));
            if to_main.send((seed, result)).is_err() {
                break;
            }
        }
    });

    let started = Instant::now();
    let mut slowest = Duration::ZERO;
    let mut largest_ratio = 0.0f64;
    let mut read = 0u64;
    // Cases from FMI 3.0 seeds, and how many of those were read.
    let (mut fmi3_cases, mut fmi3_read) = (0u64, 0u64);
    for case in 0..CASES {
        let seed = SEED.wrapping_add(case);
        let mut rng = Rng::new(seed);
        let (name, base) = &seeds[rng.below(seeds.len())];
        let (doc, mutations) = mutate(base, &mut rng);
        let describe = || format!("case {case} (seed {seed:#x}) of {name}: {mutations:?}");
        let len = doc.len();
        let t = Instant::now();
        to_worker.send((seed, doc)).unwrap();
        let (done, result) = results
            .recv_timeout(CASE_TIME)
            .unwrap_or_else(|_| panic!("{} takes more than {CASE_TIME:?}", describe()));
        assert_eq!(done, seed);
        let elapsed = t.elapsed();
        slowest = slowest.max(elapsed);
        let peak = match result {
            Ok((peak, ok)) => {
                read += u64::from(ok);
                if name.contains("/fmi3/") {
                    fmi3_cases += 1;
                    fmi3_read += u64::from(ok);
                }
                peak
            }
            Err(_) => panic!("{} panics (message above)", describe()),
        };
        assert!(
            peak <= case_allocation_cap(len),
            "{} holds {peak} bytes at its peak for {len} bytes of input",
            describe()
        );
        largest_ratio = largest_ratio.max(peak as f64 / len.max(1) as f64);
    }
    drop(to_worker);
    worker.join().unwrap();
    eprintln!(
        "{CASES} cases from {} seeds in {:.2?}: {read} read, {} refused (slowest {slowest:.2?}, peak allocation at most {largest_ratio:.0} bytes per input byte)",
        seeds.len(),
        started.elapsed(),
        CASES - read
    );
    // The mutations reach both sides of the reader.
    assert!(
        read > CASES / 10 && read < CASES * 9 / 10,
        "{read} of {CASES} read"
    );
    assert!(
        fmi3_read > fmi3_cases / 10 && fmi3_read < fmi3_cases * 9 / 10,
        "{fmi3_read} of {fmi3_cases} FMI 3.0 cases read"
    );
}

#[test]
fn billion_laughs_entities_are_not_expanded() {
    let base = std::str::from_utf8(include_bytes!("data/rich.xml")).unwrap();
    let doc = base.replacen(
        "?>\n",
        &format!("?>\n{}", mutate::billion_laughs_doctype()),
        1,
    );
    // The DOCTYPE alone is skipped.
    assert!(ModelDescription::from_xml(&doc).is_ok());
    // A reference to its entities is an error, in an attribute or as text.
    let attribute = doc.replacen("modelName=\"RichModel\"", "modelName=\"&lol9;\"", 1);
    let text = doc.replacen("<ModelVariables>", "<ModelVariables>&lol9;", 1);
    for doc in [attribute, text] {
        let t = Instant::now();
        let (peak, read) = run_case(doc.as_bytes());
        assert!(!read && peak < case_allocation_cap(doc.len()));
        let err = ModelDescription::from_xml(&doc).unwrap_err().to_string();
        assert!(err.contains("line "), "{err}");
        assert!(t.elapsed() < Duration::from_secs(1));
    }
}
