//! A system written back by the engine (`cosim::scenario::write`) runs through the binary to
//! the same bytes as the file it was resolved from.

mod support;

use cosim::runtime::{self, FmuCache};
use cosim::scenario::{self, Overrides};

const SYSTEM: &str = r#"
[experiment]
stop = 1.0
step = 0.01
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

#[test]
fn the_command_line_runs_a_written_back_system_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    support::fake_fmu(dir.path(), "a");
    let original = dir.path().join("s.toml");
    std::fs::write(&original, SYSTEM).unwrap();
    let cache = FmuCache::new();
    let (system, _) = runtime::load_system_file(&original, &Overrides::default(), &cache).unwrap();
    // Written elsewhere: every path in it is absolute.
    let other = tempfile::tempdir().unwrap();
    let written = other.path().join("written.toml");
    std::fs::write(&written, scenario::write(&system).unwrap()).unwrap();
    let out = |system_file: &std::path::Path, csv: &str| {
        let o = support::harness(
            &["run", system_file.to_str().unwrap(), "--output", csv],
            other.path(),
            &[],
        );
        assert!(o.status.success(), "{}", support::stderr(&o));
        std::fs::read(other.path().join(csv)).unwrap()
    };
    let first = out(&original, "1.csv");
    assert_eq!(first, out(&written, "2.csv"));
    assert!(first.len() > 1000, "{} bytes", first.len());
}
