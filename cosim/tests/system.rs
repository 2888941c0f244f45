//! The in-memory run API with the C test FMU: a system written back out runs bit for bit the
//! same, FMUs are loaded once across runs, the cancel flag, the limits, and `no_feedthrough`
//! against a model description that declares dependencies.

#[path = "../../fmi_import/tests/support/mod.rs"]
mod support;

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use cosim::master::MasterError;
use cosim::runtime::{self, FmuCache, Limits, RunError, RunOptions, Simulation};
use cosim::scenario::{self, Overrides, Set};
use cosim::sink::{RunStatus, SinkError};
use cosim::system::Algorithm;
use cosim::system::Value;

const SYSTEM: &str = r#"
[experiment]
stop = 1.0
step = 0.01
tolerance = 1e-6
order = ["b", "a"]

[[fmu]]
name = "a"
path = "a.fmu"
[fmu.parameters]
k = 2.0

[[fmu]]
name = "b"
path = "a.fmu"
[fmu.parameters]
mode = "on"
label = "x y"

[[connection]]
from = "a.x"
to = "b.u"

[[stimulus]]
input = "a.u"
kind = "chirp"
amplitude = 0.7
f0 = 0.1
f1 = 3.0
duration = 0.8
offset = 0.1

[record]
variables = ["a.x", "a.y", "b.x", "b.n", "a.u"]
"#;

fn setup(text: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    support::fake_fmu(dir.path(), "a");
    std::fs::write(dir.path().join("s.toml"), text).unwrap();
    dir
}

fn bits(r: &cosim::sink::Recording) -> Vec<Vec<u64>> {
    std::iter::once(&r.time[..])
        .chain(r.columns.iter().map(|c| r.values(&c.name).unwrap()))
        .map(|v| v.iter().map(|x| x.to_bits()).collect())
        .collect()
}

#[test]
fn a_system_written_back_runs_bit_for_bit_the_same() {
    let dir = setup(SYSTEM);
    std::fs::write(dir.path().join("in.csv"), "time,u\n0,0\n0.5,2\n1,-1\n").unwrap();
    // A third instance whose free input follows a table.
    let text = format!(
        "{SYSTEM}\n[[fmu]]\nname = \"c\"\npath = \"a.fmu\"\n\n[[stimulus]]\ninput = \"c.u\"\nkind = \"table\"\nfile = \"in.csv\"\n"
    )
    .replace(
        "variables = [\"a.x\", \"a.y\", \"b.x\", \"b.n\", \"a.u\"]",
        "variables = [\"a.x\", \"a.y\", \"b.x\", \"b.n\", \"a.u\", \"c.y\"]",
    )
    .replace("order = [\"b\", \"a\"]", "order = [\"b\", \"a\", \"c\"]");
    std::fs::write(dir.path().join("s.toml"), &text).unwrap();
    let cache = FmuCache::new();
    let overrides = Overrides {
        sets: vec![
            Set::typed("a", "k", Value::Float64(3.5)),
            Set::typed("c", "mode", Value::String("off".into())),
        ],
        algorithm: Some(Algorithm::Jacobi),
        ..Overrides::default()
    };
    let (system, warnings) =
        runtime::load_system_file(&dir.path().join("s.toml"), &overrides, &cache).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    let written = scenario::write(&system).unwrap();
    // Written elsewhere: every path in it is absolute.
    let other = tempfile::tempdir().unwrap();
    let path = other.path().join("written.toml");
    std::fs::write(&path, &written).unwrap();
    let (again, _) = runtime::load_system_file(&path, &Overrides::default(), &cache).unwrap();
    assert_eq!(again.algorithm, Algorithm::Jacobi);
    assert_eq!(again.order, vec![1, 0, 2]);
    assert_eq!(again.connections, system.connections);
    assert_eq!(again.stimuli, system.stimuli);
    assert_eq!(again.records, system.records);
    assert_eq!(again.experiment, system.experiment);
    // The same start values, perhaps in another order.
    assert_eq!(again.start_values.len(), system.start_values.len());
    for s in &system.start_values {
        assert!(again.start_values.contains(s), "{s:?} lost in\n{written}");
    }
    // And writing it again gives the same text.
    assert_eq!(scenario::write(&again).unwrap(), written);

    let options = RunOptions::default();
    let first = Simulation::new(system.clone(), &cache)
        .unwrap()
        .run_in_memory(&options)
        .unwrap();
    let second = Simulation::new(again.clone(), &cache)
        .unwrap()
        .run_in_memory(&options)
        .unwrap();
    assert_eq!(first.status, RunStatus::Completed);
    assert_eq!(first.time.len(), 101);
    assert_eq!(bits(&first), bits(&second));
    // The run is not trivial: the overrides and the stimuli reached the FMUs.
    assert!(first.values("a.y").unwrap().iter().any(|&v| v != 0.0));
    assert!(first.values("c.y").unwrap().iter().any(|&v| v != 0.0));
    // Both write the same CSV bytes too (the command line's side: harness/tests/written.rs).
    let csv = |system: &cosim::system::System, name: &str| {
        let file = other.path().join(name);
        Simulation::new(system.clone(), &cache)
            .unwrap()
            .run_to_csv(&options, &file)
            .unwrap();
        std::fs::read(file).unwrap()
    };
    assert_eq!(csv(&system, "1.csv"), csv(&again, "2.csv"));
}

#[test]
fn each_fmu_is_loaded_once_across_runs() {
    let dir = setup(SYSTEM);
    let cache = FmuCache::new();
    let (system, _) =
        runtime::load_system_file(&dir.path().join("s.toml"), &Overrides::default(), &cache)
            .unwrap();
    // Two instances of one file are one FMU.
    assert_eq!(system.fmus.len(), 1);
    assert_eq!(cache.loads(), 1);
    let simulation = Simulation::new(system, &cache).unwrap();
    let runs: Vec<_> = (0..3)
        .map(|_| simulation.run_in_memory(&RunOptions::default()).unwrap())
        .collect();
    for (k, sys) in [0, 1]
        .iter()
        .map(|_| {
            runtime::load_system_file(&dir.path().join("s.toml"), &Overrides::default(), &cache)
        })
        .enumerate()
    {
        let r = Simulation::new(sys.unwrap().0, &cache)
            .unwrap()
            .run_in_memory(&RunOptions::default())
            .unwrap();
        assert_eq!(bits(&r), bits(&runs[0]), "run {k}");
    }
    assert_eq!(cache.loads(), 1);
    assert_eq!(bits(&runs[1]), bits(&runs[2]));
}

#[test]
fn a_cancelled_run_returns_its_rows_with_a_status_that_says_so() {
    let dir = setup(SYSTEM);
    let cache = FmuCache::new();
    let (system, _) =
        runtime::load_system_file(&dir.path().join("s.toml"), &Overrides::default(), &cache)
            .unwrap();
    let simulation = Simulation::new(system, &cache).unwrap();
    let flag = Arc::new(AtomicBool::new(true));
    let options = RunOptions {
        cancel: Some(flag.clone()),
        ..RunOptions::default()
    };
    let r = simulation.run_in_memory(&options).unwrap();
    assert_eq!(r.status, RunStatus::Cancelled { time: 0.0 });
    assert_eq!(
        r.time,
        vec![0.0],
        "the row at t_0 was recorded before the first step"
    );
    assert!(r.end_text().contains("cancelled"), "{}", r.end_text());
    // Cleared, the same simulation runs to its end.
    flag.store(false, std::sync::atomic::Ordering::SeqCst);
    let r = simulation.run_in_memory(&options).unwrap();
    assert_eq!(r.status, RunStatus::Completed);
    assert_eq!(r.time.len(), 101);
}

#[test]
fn limits_refuse_a_run_in_the_api_too() {
    let dir = setup(SYSTEM);
    let cache = FmuCache::new();
    let (system, _) =
        runtime::load_system_file(&dir.path().join("s.toml"), &Overrides::default(), &cache)
            .unwrap();
    let simulation = Simulation::new(system, &cache).unwrap();
    let limited = |limits: Limits| RunOptions {
        limits,
        ..RunOptions::default()
    };
    let e = simulation
        .run_in_memory(&limited(Limits {
            max_memory_bytes: 1000,
            ..Limits::default()
        }))
        .unwrap_err();
    assert!(
        matches!(
            &e,
            RunError::Master(MasterError::SinkCheck(SinkError::Limit(l))) if l.field == "Limits::max_memory_bytes"
        ),
        "{e}"
    );
    let e = simulation
        .run_in_memory(&limited(Limits {
            max_steps: 99,
            ..Limits::default()
        }))
        .unwrap_err();
    assert!(e.to_string().contains("100 steps"), "{e}");
    let csv = dir.path().join("x.csv");
    let e = simulation
        .run_to_csv(
            &limited(Limits {
                max_csv_bytes: 1000,
                ..Limits::default()
            }),
            &csv,
        )
        .unwrap_err();
    assert!(e.to_string().contains("--max-output-bytes"), "{e}");
    assert!(!csv.exists());
    // Every 10th step fits where every step does not.
    let options = RunOptions {
        record_every: 10,
        ..limited(Limits {
            max_memory_bytes: 1000,
            ..Limits::default()
        })
    };
    let r = simulation.run_in_memory(&options).unwrap();
    assert_eq!(r.time.len(), 11);
}

#[test]
fn declared_dependencies_win_over_no_feedthrough_with_a_warning() {
    // y = k u declares dependencies="2" (on u): listing it in no_feedthrough changes nothing.
    let text = r#"
[experiment]
stop = 1.0
step = 0.1

[[fmu]]
name = "a"
path = "a.fmu"
no_feedthrough = ["y", "x"]

[[fmu]]
name = "b"
path = "a.fmu"
no_feedthrough = ["y"]

[[connection]]
from = "a.y"
to = "b.u"

[[connection]]
from = "b.y"
to = "a.u"
"#;
    let dir = setup(text);
    let cache = FmuCache::new();
    let (system, warnings) =
        runtime::load_system_file(&dir.path().join("s.toml"), &Overrides::default(), &cache)
            .unwrap();
    // Also for x, whose declared dependencies="" agree with the key: it is the model
    // description that decides.
    assert_eq!(warnings.len(), 3, "{warnings:?}");
    assert!(warnings[1].contains("\"x\"") && warnings[1].contains("dependencies=\"\""));
    assert!(warnings[2].starts_with("b ("), "{warnings:?}");
    assert!(
        warnings[0].starts_with("a (")
            && warnings[0].contains("a.fmu")
            && warnings[0].contains("\"y\"")
            && warnings[0].contains("dependencies=\"2\" (u)")
            && warnings[0].contains("model description wins"),
        "{warnings:?}"
    );
    let e = Simulation::new(system, &cache)
        .unwrap()
        .run_in_memory(&RunOptions::default())
        .unwrap_err();
    assert!(
        matches!(e, RunError::Master(MasterError::AlgebraicLoop { .. })),
        "{e}"
    );
    // A name that is not an output is refused.
    std::fs::write(
        dir.path().join("s.toml"),
        text.replace(
            "no_feedthrough = [\"y\", \"x\"]",
            "no_feedthrough = [\"k\"]",
        ),
    )
    .unwrap();
    let e = runtime::load_system_file(&dir.path().join("s.toml"), &Overrides::default(), &cache)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no_feedthrough: k is a parameter, not an output"),
        "{e}"
    );
}

/// A system of FMI 3.0 Reference FMUs written back resolves to the same system: start values
/// of FMI 3.0 types (a Float32, an Int8, a UInt64, an Enumeration as its Int64, an array of a
/// StateSpace sized by its structural parameters), the connections and the records.
#[test]
fn an_fmi3_system_written_back_resolves_to_the_same_system() {
    let reference = |name: &str| {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../testdata/reference-fmus-3.0")
            .join(format!("{name}.fmu"))
    };
    let text = format!(
        "[experiment]\nstop = 0.2\nstep = 0.1\n\n[[fmu]]\nname = \"f\"\npath = \"{}\"\n\
         [fmu.parameters]\nFloat32_continuous_input = 0.1\nInt8_input = -3\n\
         UInt64_input = 9000000000000000000\nEnumeration_input = \"Option 2\"\n\n\
         [[fmu]]\nname = \"s\"\npath = \"{}\"\n[fmu.parameters]\nu = [0.5, 1.5, -2.0]\n\
         A = [[-1, 0, 0], [0, -1, 0], [0, 0, -1]]\n",
        reference("Feedthrough").display(),
        reference("StateSpace").display()
    );
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), &text).unwrap();
    let cache = FmuCache::new();
    let (system, _) =
        runtime::load_system_file(&dir.path().join("s.toml"), &Overrides::default(), &cache)
            .unwrap();
    assert!(system
        .start_values
        .iter()
        .any(|s| s.value == Value::Float32(0.1)));
    let written = scenario::write(&system).unwrap();
    std::fs::write(dir.path().join("w.toml"), &written).unwrap();
    let (again, _) =
        runtime::load_system_file(&dir.path().join("w.toml"), &Overrides::default(), &cache)
            .unwrap();
    assert_eq!(again.records, system.records);
    assert!(again
        .records
        .iter()
        .any(|p| p.name == "s.y" && p.dimensions == [3]));
    assert_eq!(again.start_values.len(), system.start_values.len());
    for s in &system.start_values {
        assert!(again.start_values.contains(s), "{s:?} lost in\n{written}");
    }
    let r = Simulation::new(again, &cache)
        .unwrap()
        .run_in_memory(&RunOptions::default())
        .unwrap();
    assert_eq!(r.status, RunStatus::Completed);
    assert_eq!(r.values("f.Int8_output").unwrap().last(), Some(&-3.0));
    assert!(r.values("s.y[3]").is_some());
}
