//! No allocation in the stepping loop: a counting global allocator, and runs of the closed
//! loop of the packaged FMUs (`cargo xtask package` into `FSIC_FMU_DIR`, default `target/fmu`),
//! of FMI 2.0 and of FMI 3.0 (`fmi3/` there), through the run API, with no sink, with a sink that only counts, and with the CSV sink. The
//! sink wraps the real one and reads the allocator's counter at two rows of the steady state,
//! so setup, initialisation, the first rows (the CSV file's header), shutdown and the rename are
//! outside the window.

use std::alloc::{GlobalAlloc, Layout, System as SystemAlloc};
use std::cell::Cell;
use std::path::{Path, PathBuf};

use cosim::runtime::{self, FmuCache, RunOptions, Simulation};
use cosim::scenario::{Overrides, Set};
use cosim::sink::{CsvSink, Sink, SinkError, DEFAULT_MAX_CSV_BYTES};
use cosim::system::{Port, Value};

/// Counts the allocations of each thread (the tests run in parallel, each on its thread; the
/// FMUs are called on the thread of the run).
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: every call is forwarded to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { SystemAlloc.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { SystemAlloc.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { SystemAlloc.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { SystemAlloc.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Rows of the window: the counter is read at row `FROM` and at row `TO`.
const FROM: u64 = 100;
const TO: u64 = 1_900;
const STEPS: u64 = 2_000;

/// Forwards to `inner` (if any) and reads the counter at rows `FROM` and `TO`.
struct Window<'s> {
    inner: Option<&'s mut dyn Sink>,
    rows: u64,
    at_from: u64,
    at_to: u64,
}

impl Sink for Window<'_> {
    fn check(&self, columns: &[Port], rows: u64) -> Result<(), SinkError> {
        self.inner
            .as_ref()
            .map_or(Ok(()), |s| s.check(columns, rows))
    }
    fn begin(&mut self, columns: &[Port], rows: u64) -> Result<(), SinkError> {
        self.inner
            .as_mut()
            .map_or(Ok(()), |s| s.begin(columns, rows))
    }
    fn row(&mut self, time: f64, values: &[Value]) -> Result<(), SinkError> {
        if self.rows == FROM {
            self.at_from = allocations();
        }
        if self.rows == TO {
            self.at_to = allocations();
        }
        self.rows += 1;
        self.inner.as_mut().map_or(Ok(()), |s| s.row(time, values))
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        self.inner.as_mut().map_or(Ok(()), |s| s.finish())
    }
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The FMU directories under `FSIC_FMU_DIR` of the two versions.
const VERSIONS: [&str; 2] = ["", "fmi3"];

fn simulation(version: &str, model: i32, record: bool) -> Simulation {
    let dir = std::env::var_os("FSIC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target/fmu"))
        .join(version);
    for name in ["fsic_controller", "joint_plant"] {
        let path = dir.join(format!("{name}.fmu"));
        assert!(
            path.is_file(),
            "{} is missing: run `cargo xtask package` (or set FSIC_FMU_DIR)",
            path.display()
        );
    }
    // The scenario with its FMU paths pointed at `dir`.
    let text = std::fs::read_to_string(root().join("scenarios/compliance.toml"))
        .unwrap()
        .replace("../target/fmu", &dir.display().to_string());
    let scenario =
        cosim::scenario::Scenario::parse(&text, "compliance.toml", &root().join("scenarios"))
            .unwrap();
    let cache = FmuCache::new();
    let overrides = Overrides {
        sets: vec![Set::typed("plant", "model", Value::Int32(model))],
        stop: Some(STEPS as f64 * 0.001),
        ..Default::default()
    };
    let (mut system, _) = runtime::resolve_scenario(&scenario, &overrides, &cache).unwrap();
    if !record {
        system.records.clear();
    }
    Simulation::new(system, &cache).unwrap()
}

fn allocations_in_window(version: &str, model: i32, record: bool, csv: Option<&Path>) -> u64 {
    let sim = simulation(version, model, record);
    let mut file_sink = csv.map(|p| CsvSink::new(p, DEFAULT_MAX_CSV_BYTES));
    let mut window = Window {
        inner: file_sink.as_mut().map(|s| s as &mut dyn Sink),
        rows: 0,
        at_from: 0,
        at_to: 0,
    };
    let outcome = sim.run(&RunOptions::default(), &mut window).unwrap();
    assert_eq!(outcome.steps, STEPS);
    assert!(window.rows > TO, "{} rows", window.rows);
    window.at_to - window.at_from
}

#[test]
fn stepping_allocates_nothing_without_a_sink() {
    for (version, model) in VERSIONS.iter().flat_map(|v| [(v, 0), (v, 1)]) {
        assert_eq!(
            allocations_in_window(version, model, false, None),
            0,
            "{version} model {model}: allocations in {} steps with nothing recorded",
            TO - FROM
        );
    }
}

#[test]
fn stepping_allocates_nothing_while_recording() {
    for (version, model) in VERSIONS.iter().flat_map(|v| [(v, 0), (v, 1)]) {
        assert_eq!(
            allocations_in_window(version, model, true, None),
            0,
            "{version} model {model}: allocations in {} steps recording 6 outputs",
            TO - FROM
        );
    }
}

#[test]
fn stepping_allocates_nothing_with_the_csv_sink() {
    let dir = tempfile::tempdir().unwrap();
    for (version, model) in VERSIONS.iter().flat_map(|v| [(v, 0), (v, 1)]) {
        let path = dir.path().join(format!("no_alloc_{version}{model}.csv"));
        assert_eq!(
            allocations_in_window(version, model, true, Some(&path)),
            0,
            "{version} model {model}: allocations in {} steps recording 6 outputs to CSV",
            TO - FROM
        );
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text.lines().count() as u64,
            1 + STEPS + 1,
            "header and rows"
        );
    }
}

/// A run of FMI 3.0 arrays and conversions: two StateSpace Reference FMUs, `a.y`
/// (Float64[3]) driving `b.u`, and the FMI 2.0 plant's Real `theta` driving a Feedthrough's
/// Float32 input (converted at each exchange), the arrays recorded a column per element.
fn arrays_and_conversions(csv: Option<&Path>) -> u64 {
    let reference = |name: &str| root().join(format!("testdata/reference-fmus-3.0/{name}.fmu"));
    let fmus = std::env::var_os("FSIC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target/fmu"));
    let text = std::fs::read_to_string(root().join("scenarios/compliance.toml"))
        .unwrap()
        .replace("../target/fmu", &fmus.display().to_string())
        .replace(
            "order = [\"controller\", \"plant\"]",
            "order = [\"controller\", \"plant\", \"a\", \"b\", \"f\"]",
        )
        .replace(
            "[record]\nvariables = [",
            &format!(
                "[[fmu]]\nname = \"a\"\npath = \"{ss}\"\n\n[[fmu]]\nname = \"b\"\npath = \"{ss}\"\n\n\
                 [[fmu]]\nname = \"f\"\npath = \"{ft}\"\n\n\
                 [[connection]]\nfrom = \"a.y\"\nto = \"b.u\"\n\n\
                 [[connection]]\nfrom = \"plant.theta\"\nto = \"f.Float32_continuous_input\"\n\n\
                 [record]\nvariables = [\"b.y\", \"a.x\", \"f.Float32_continuous_output\", ",
                ss = reference("StateSpace").display(),
                ft = reference("Feedthrough").display()
            ),
        );
    assert!(
        text.contains("b.u"),
        "the record list of compliance.toml moved"
    );
    let scenario =
        cosim::scenario::Scenario::parse(&text, "arrays.toml", &root().join("scenarios")).unwrap();
    let cache = FmuCache::new();
    let overrides = Overrides {
        stop: Some(STEPS as f64 * 0.001),
        ..Default::default()
    };
    let (system, warnings) = runtime::resolve_scenario(&scenario, &overrides, &cache).unwrap();
    assert!(
        warnings.iter().any(|w| w.contains("rounded to Float32")),
        "{warnings:?}"
    );
    let sim = Simulation::new(system, &cache).unwrap();
    let mut file_sink = csv.map(|p| CsvSink::new(p, DEFAULT_MAX_CSV_BYTES));
    let mut window = Window {
        inner: file_sink.as_mut().map(|s| s as &mut dyn Sink),
        rows: 0,
        at_from: 0,
        at_to: 0,
    };
    let outcome = sim.run(&RunOptions::default(), &mut window).unwrap();
    assert_eq!(outcome.steps, STEPS);
    window.at_to - window.at_from
}

#[test]
fn stepping_allocates_nothing_with_array_connections_and_conversions() {
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(arrays_and_conversions(None), 0, "without a sink");
    let path = dir.path().join("arrays.csv");
    assert_eq!(arrays_and_conversions(Some(&path)), 0, "to CSV");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.lines()
            .next()
            .unwrap()
            .starts_with("\"time\",\"b.y[1]\",\"b.y[2]\",\"b.y[3]\",\"a.x[1]\","),
        "{}",
        text.lines().next().unwrap()
    );
    assert_eq!(text.lines().count() as u64, 1 + STEPS + 1);
}

#[test]
fn the_counter_sees_an_allocation() {
    let before = allocations();
    let v: Vec<u64> = std::hint::black_box(Vec::with_capacity(4));
    assert_eq!(allocations() - before, 1);
    drop(v);
}
