//! The SSD of a system resolved against a model description written as XML, and archives of
//! several SSDs.

use super::*;
use crate::scenario::{Overrides, Scenario};
use model_description::ModelDescription;

/// One FMU: an input `a_in` (in rad), an output `y`, a parameter `z_gain`.
const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="gain" guid="{g}" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="gain"/>
  <UnitDefinitions><Unit name="rad"/></UnitDefinitions>
  <ModelVariables>
    <ScalarVariable name="a_in" valueReference="0" causality="input" variability="continuous"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="z_gain" valueReference="2" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2"/></Outputs></ModelStructure>
</fmiModelDescription>
"#;

fn system(dir: &Path) -> (System, ModelDescription) {
    let md = ModelDescription::from_xml(XML).unwrap();
    let fmu = dir.join("gain.fmu");
    std::fs::write(&fmu, b"not read by the export").unwrap();
    let toml = format!(
        "[experiment]\nstop = 1.0\nstep = 0.5\nalgorithm = \"jacobi\"\n\n[[fmu]]\nname = \"g\"\n\
         path = {:?}\n[fmu.parameters]\na_in = 0.25\nz_gain = 3.0\n",
        fmu.display().to_string()
    );
    let scenario = Scenario::parse(&toml, "gain.toml", dir).unwrap();
    let resolved = scenario.resolve(&[&md], &Overrides::default()).unwrap();
    (resolved.system, md)
}

fn options(name: &str) -> ExportOptions {
    ExportOptions {
        name: name.into(),
        ..ExportOptions::default()
    }
}

#[test]
fn a_parameter_set_holds_the_parameters_before_the_start_values_of_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let (system, md) = system(dir.path());
    let exported = to_ssd(&system, &[&md], &options("s")).unwrap();
    let set = &exported.ssd.system.components[0].parameter_bindings[0].parameter_set;
    let names: Vec<&str> = set.parameters.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["z_gain", "a_in"]);
}

#[test]
fn names_description_and_units_are_written_as_the_options_say() {
    let dir = tempfile::tempdir().unwrap();
    let (system, md) = system(dir.path());
    let plain = to_ssd(&system, &[&md], &options("s")).unwrap().ssd;
    assert_eq!(
        (plain.name.as_str(), plain.system.name.as_str()),
        ("s", "s")
    );
    assert_eq!(plain.system.description, None);
    let unit_of = |ssd: &SystemStructureDescription| match &ssd.system.components[0].connectors[0]
        .connector_type
    {
        Some(ConnectorType::Real { unit }) => unit.clone(),
        other => panic!("{other:?}"),
    };
    assert_eq!(unit_of(&plain), None);
    let full = to_ssd(
        &system,
        &[&md],
        &ExportOptions {
            name: "one".into(),
            ssd_name: Some("archive".into()),
            description: Some("what it is".into()),
            connector_units: true,
            ..ExportOptions::default()
        },
    )
    .unwrap()
    .ssd;
    assert_eq!(
        (full.name.as_str(), full.system.name.as_str()),
        ("archive", "one")
    );
    assert_eq!(full.system.description.as_deref(), Some("what it is"));
    assert_eq!(unit_of(&full).as_deref(), Some("rad"));
    let set = &full.system.components[0].parameter_bindings[0].parameter_set;
    assert_eq!(set.name, "one");
}

#[test]
fn an_archive_holds_every_ssd_and_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let (system, md) = system(dir.path());
    let ssds: Vec<(String, Exported)> = ["first", "second"]
        .iter()
        .map(|n| {
            let e = to_ssd(&system, &[&md], &options(n)).unwrap();
            (format!("{n}.ssd"), e)
        })
        .collect();
    let out = dir.path().join("two.ssp");
    write_archive(&out, &ssds).unwrap();
    for (entry, e) in &ssds {
        assert_eq!(ssp::open_in_archive(&out, entry).unwrap().ssd, e.ssd);
    }
    assert!(!dir.path().join(".two.ssp.part").exists());
}

#[test]
fn ssds_of_other_fmus_are_refused_and_the_earlier_archive_stays() {
    let dir = tempfile::tempdir().unwrap();
    let (system, md) = system(dir.path());
    let first = to_ssd(&system, &[&md], &options("a")).unwrap();
    let mut other = to_ssd(&system, &[&md], &options("b")).unwrap();
    other.resources[0].1 = dir.path().join("elsewhere.fmu");
    let out = dir.path().join("x.ssp");
    std::fs::write(&out, b"the earlier archive").unwrap();
    let e = write_archive(&out, &[("a.ssd".into(), first), ("b.ssd".into(), other)]).unwrap_err();
    assert!(e.to_string().contains("b.ssd uses other FMUs"), "{e}");
    assert_eq!(std::fs::read(&out).unwrap(), b"the earlier archive");
    assert!(write_archive(&out, &[]).is_err());
}

#[test]
fn a_failed_write_names_the_archive_and_leaves_no_partial_file() {
    let dir = tempfile::tempdir().unwrap();
    let (system, md) = system(dir.path());
    let mut e = to_ssd(&system, &[&md], &options("a")).unwrap();
    e.resources[0].1 = dir.path().join("missing.fmu");
    let out = dir.path().join("y.ssp");
    let err = write_archive(&out, &[("a.ssd".into(), e)]).unwrap_err();
    assert!(err.to_string().contains("missing.fmu"), "{err}");
    assert!(!out.exists() && !dir.path().join(".y.ssp.part").exists());
}
