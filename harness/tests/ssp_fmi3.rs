//! SSP with FMI 3.0 FMUs, end to end through the binary on the Feedthrough and StateSpace
//! Reference FMUs: `export-ssp` types each connector from the FMU's description (Float32 and
//! Float64 as ssc:Real, integers of any width as ssc:Integer), the archive runs as the TOML
//! system does, a parameter value that does not fit its variable's type is refused, and an
//! array in a connection is refused by name.

mod support;

use std::io::{Read, Write};
use std::path::Path;

use support::{harness, reference_fmu, stderr};

/// Two Feedthrough FMUs, `a`'s outputs of several types driving `b`'s inputs.
fn feedthrough_system(dir: &Path) -> std::path::PathBuf {
    let fmu = reference_fmu("Feedthrough");
    let pairs = [
        ("Float32_continuous_output", "Float32_continuous_input"),
        ("Float64_continuous_output", "Float64_continuous_input"),
        ("Int8_output", "Int8_input"),
        ("UInt32_output", "UInt32_input"),
        ("Boolean_output", "Boolean_input"),
        ("String_output", "String_input"),
    ];
    let connections: String = pairs
        .iter()
        .map(|(o, i)| format!("[[connection]]\nfrom = \"a.{o}\"\nto = \"b.{i}\"\n"))
        .collect();
    let text = format!(
        "[experiment]\nstop = 0.2\nstep = 0.1\nalgorithm = \"jacobi\"\n\n[[fmu]]\nname = \"a\"\n\
         path = \"{f}\"\n[fmu.parameters]\nFloat32_continuous_input = 0.25\n\
         Float64_continuous_input = 1.5\nInt8_input = -7\nUInt32_input = 7\n\
         Boolean_input = true\nString_input = \"s\"\n\n[[fmu]]\nname = \"b\"\npath = \"{f}\"\n\n\
         {connections}",
        f = fmu.display()
    );
    let path = dir.join("ft.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn run(dir: &Path, input: &Path, csv: &str) -> (std::process::Output, String) {
    let o = harness(&["run", input.to_str().unwrap(), "--output", csv], dir, &[]);
    let text = std::fs::read_to_string(dir.join(csv)).unwrap_or_default();
    (o, text)
}

/// The archive with its SSD's text changed by `edit`.
fn edited(archive: &Path, out: &Path, edit: impl Fn(String) -> String) {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(archive).unwrap()).unwrap();
    let mut writer = zip::ZipWriter::new(std::fs::File::create(out).unwrap());
    for k in 0..zip.len() {
        let mut entry = zip.by_index(k).unwrap();
        let name = entry.name().unwrap().to_string();
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).unwrap();
        if name.ends_with(".ssd") {
            bytes = edit(String::from_utf8(bytes).unwrap()).into_bytes();
        }
        writer
            .start_file(name, zip::write::SimpleFileOptions::default())
            .unwrap();
        writer.write_all(&bytes).unwrap();
    }
    writer.finish().unwrap();
}

#[test]
fn an_fmi3_system_exports_typed_connectors_and_runs_as_its_toml() {
    let dir = tempfile::tempdir().unwrap();
    let toml = feedthrough_system(dir.path());
    let archive = dir.path().join("ft.ssp");
    let o = harness(
        &[
            "export-ssp",
            toml.to_str().unwrap(),
            archive.to_str().unwrap(),
        ],
        dir.path(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let loaded = ssp::open(&archive).unwrap();
    let a = &loaded.ssd.system.components[0];
    let kind = |name: &str| {
        a.connectors
            .iter()
            .find(|c| c.name == name)
            .unwrap_or_else(|| panic!("no connector {name}"))
            .connector_type
            .clone()
    };
    assert_eq!(
        kind("Float32_continuous_input"),
        Some(ssp::ConnectorType::Real { unit: None })
    );
    assert_eq!(
        kind("Float64_continuous_output"),
        Some(ssp::ConnectorType::Real { unit: None })
    );
    for name in ["Int8_input", "UInt64_output", "UInt16_input"] {
        assert_eq!(kind(name), Some(ssp::ConnectorType::Integer), "{name}");
    }
    assert_eq!(kind("Boolean_output"), Some(ssp::ConnectorType::Boolean));
    assert_eq!(kind("String_input"), Some(ssp::ConnectorType::String));
    // Binary and unconnected Enumeration variables are no connectors.
    assert!(a
        .connectors
        .iter()
        .all(|c| !c.name.starts_with("Binary") && !c.name.starts_with("Enumeration")));
    // The archive runs (Jacobi) as the system file does.
    let (o, from_ssp) = run(dir.path(), &archive, "ssp.csv");
    assert!(o.status.success(), "{}", stderr(&o));
    let (o, from_toml) = run(dir.path(), &toml, "toml.csv");
    assert!(o.status.success(), "{}", stderr(&o));
    let b_columns = |csv: &str| -> Vec<Vec<String>> {
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        csv.lines()
            .map(|l| {
                l.split(',')
                    .zip(&header)
                    .filter(|(_, h)| h.starts_with("\"b."))
                    .map(|(v, _)| v.to_string())
                    .collect()
            })
            .collect()
    };
    assert_eq!(b_columns(&from_ssp), b_columns(&from_toml));
    assert!(
        from_ssp.lines().last().unwrap().contains(",0.25,"),
        "{from_ssp}"
    );
    // A parameter value beyond its variable's type is refused, naming component, parameter
    // and value.
    let bad = dir.path().join("bad.ssp");
    edited(&archive, &bad, |ssd| {
        let from = "<ssv:Integer value=\"-7\"/>";
        assert!(ssd.contains(from), "{ssd}");
        ssd.replace(from, "<ssv:Integer value=\"300\"/>")
    });
    let (o, _) = run(dir.path(), &bad, "bad.csv");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("component a: parameter \"Int8_input\"")
            && stderr(&o).contains("300 is out of the Int8 range [-128, 127]"),
        "{}",
        stderr(&o)
    );
    edited(&archive, &bad, |ssd| {
        ssd.replace("<ssv:Integer value=\"-7\"/>", "<ssv:Real value=\"-7.5\"/>")
    });
    let (o, _) = run(dir.path(), &bad, "bad.csv");
    assert!(
        stderr(&o).contains("an ssv:Real value (the variable is Int8)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn an_array_in_a_connection_is_refused_by_export_ssp_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = reference_fmu("StateSpace");
    let toml = dir.path().join("ss.toml");
    std::fs::write(
        &toml,
        format!(
            "[experiment]\nstop = 0.1\nstep = 0.1\n\n[[fmu]]\nname = \"a\"\npath = \"{f}\"\n\n\
             [[fmu]]\nname = \"b\"\npath = \"{f}\"\n\n[[connection]]\nfrom = \"a.y\"\nto = \"b.u\"\n",
            f = fmu.display()
        ),
    )
    .unwrap();
    let archive = dir.path().join("ss.ssp");
    let o = harness(
        &[
            "export-ssp",
            toml.to_str().unwrap(),
            archive.to_str().unwrap(),
        ],
        dir.path(),
        &[],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "a.y is an array (Float64[3]); SSP 1.0 has no array connectors or parameters"
        ),
        "{}",
        stderr(&o)
    );
    assert!(!archive.exists());
}
