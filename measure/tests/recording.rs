//! The engine's recording as the measurements read it: a run of the C test FMU through the
//! in-memory run API, measured, and the way the run ended.

#[path = "../../fmi_import/tests/support/mod.rs"]
mod support;

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use cosim::runtime::{self, FmuCache, RunOptions, Simulation};
use cosim::scenario::Overrides;
use measure::{MaxAbs, Recorded, RunEnd, Window};

const SYSTEM: &str = r#"
[experiment]
stop = 1.0
step = 0.01

[[fmu]]
name = "a"
path = "a.fmu"
[fmu.parameters]
k = 2.0

[[fmu]]
name = "b"
path = "a.fmu"

[[connection]]
from = "a.x"
to = "b.u"

[[stimulus]]
input = "a.u"
kind = "sine"
amplitude = 0.7
frequency = 2.0

[record]
variables = ["a.x", "a.y", "b.n"]
"#;

fn simulation(dir: &std::path::Path) -> Simulation {
    support::fake_fmu(dir, "a");
    std::fs::write(dir.join("s.toml"), SYSTEM).unwrap();
    let cache = FmuCache::new();
    let (system, _) =
        runtime::load_system_file(&dir.join("s.toml"), &Overrides::default(), &cache).unwrap();
    Simulation::new(system, &cache).unwrap()
}

#[test]
fn a_recording_is_what_the_metrics_read() {
    let dir = tempfile::tempdir().unwrap();
    let r = simulation(dir.path())
        .run_in_memory(&RunOptions::default())
        .unwrap();
    assert_eq!(r.end(), RunEnd::Completed);
    let y = r.values("a.y").unwrap();
    let expected = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let max = MaxAbs {
        variable: "a.y".into(),
        window: Window::ALL,
    }
    .evaluate(&r)
    .unwrap();
    assert_eq!(max, expected);
    assert!(max > 0.0);
    // Integers are numbers too: b.n counts the steps.
    assert_eq!(*r.column("b.n").unwrap().last().unwrap(), 100.0);
    assert_eq!(r.time(), &r.time[..]);
}

#[test]
fn a_cancelled_run_ends_early_for_the_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let options = RunOptions {
        cancel: Some(Arc::new(AtomicBool::new(true))),
        ..RunOptions::default()
    };
    let r = simulation(dir.path()).run_in_memory(&options).unwrap();
    assert!(matches!(r.end(), RunEnd::Early { reason } if reason.contains("cancelled")));
}
