//! Builders for the integration tests of the importer, the engine and the command line (the
//! latter two include this file by path): compile the C test FMU (`fake_fmu.c`) with the
//! system compiler, write its model description, pack .fmu archives, good and bad, and read
//! what the FMU and the runs wrote.

#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

pub const GUID: &str = "{fake-0000-guid}";

/// Compiles `fake_fmu.c` into `dir/<name>.so` with extra `-D` defines.
pub fn compile(dir: &Path, name: &str, defines: &[&str]) -> PathBuf {
    // Relative to the including crate, a sibling of this one.
    let source =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../fmi_import/tests/support/fake_fmu.c");
    let out = dir.join(format!("{name}.so"));
    let mut cc = Command::new("cc");
    cc.args(["-shared", "-fPIC", "-O1", "-fvisibility=hidden", "-o"])
        .arg(&out)
        .arg(&source);
    for d in defines {
        cc.arg(format!("-D{d}"));
    }
    let status = cc.status().expect("run the C compiler (cc)");
    assert!(status.success(), "cc failed on {}", source.display());
    out
}

/// The model description of the test FMU.
pub fn xml(guid: &str, model_identifier: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="fake" guid="{guid}" generationTool="harness tests" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="{model_identifier}" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <TypeDefinitions>
    <SimpleType name="Mode">
      <Enumeration>
        <Item name="off" value="0"/>
        <Item name="on" value="1"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" causality="parameter" variability="fixed" initial="exact"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="y" valueReference="3" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="n" valueReference="4" causality="output" variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="5" causality="parameter" variability="fixed" initial="exact"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
    <ScalarVariable name="fail_at" valueReference="6" causality="parameter" variability="fixed" initial="exact"><Real start="1e300"/></ScalarVariable>
    <ScalarVariable name="fail_status" valueReference="7" causality="parameter" variability="fixed" initial="exact"><Integer start="3"/></ScalarVariable>
    <ScalarVariable name="discard_terminates" valueReference="8" causality="parameter" variability="fixed" initial="exact"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="9" causality="parameter" variability="fixed" initial="exact"><String start="a"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies="2"/>
      <Unknown index="5" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#
    )
}

/// Writes an .fmu: the XML at the root, the binary (if any) at
/// `binaries/linux64/<model_identifier>.so`, and extra entries.
pub fn pack(
    path: &Path,
    xml: &str,
    binary: Option<&Path>,
    model_identifier: &str,
    extra: &[(&str, &[u8])],
) {
    let file = std::fs::File::create(path).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(xml.as_bytes()).unwrap();
    if let Some(binary) = binary {
        zip.start_file(format!("binaries/linux64/{model_identifier}.so"), options)
            .unwrap();
        zip.write_all(&std::fs::read(binary).unwrap()).unwrap();
    }
    for (name, data) in extra {
        zip.start_file(*name, options).unwrap();
        zip.write_all(data).unwrap();
    }
    zip.finish().unwrap();
}

/// The good test FMU as `dir/<name>.fmu`.
pub fn fake_fmu(dir: &Path, name: &str) -> PathBuf {
    fake_fmu_with(dir, name, &[])
}

/// The test FMU compiled with `defines` (the misbehaviours of `fake_fmu.c`) as
/// `dir/<name>.fmu`, with the good FMU's description.
pub fn fake_fmu_with(dir: &Path, name: &str, defines: &[&str]) -> PathBuf {
    let so = compile(dir, &format!("{name}_bin"), defines);
    let path = dir.join(format!("{name}.fmu"));
    pack(&path, &xml(GUID, "fake"), Some(&so), "fake", &[]);
    path
}

/// The model description without any `dependencies` attribute, as OSP's quarter truck and
/// the 20-sim crane ship theirs: every output then seems to depend on every input.
pub fn xml_without_dependencies(guid: &str, model_identifier: &str) -> String {
    let mut text = xml(guid, model_identifier);
    while let Some(start) = text.find(" dependencies=\"") {
        let rest = &text[start + " dependencies=\"".len()..];
        let end = rest.find('"').expect("a closing quote");
        text.replace_range(start..start + " dependencies=\"".len() + end + 1, "");
    }
    text
}

/// The test FMU as `dir/<name>.fmu` with no `dependencies` in its model description and `x`
/// starting at 1.
pub fn fake_fmu_without_dependencies(dir: &Path, name: &str) -> PathBuf {
    let so = compile(dir, &format!("{name}_bin"), &["X_START=1.0"]);
    let path = dir.join(format!("{name}.fmu"));
    pack(
        &path,
        &xml_without_dependencies(GUID, "fake"),
        Some(&so),
        "fake",
        &[],
    );
    path
}

/// Reads a CSV written by the harness: header names and rows of numbers.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(|h| h.trim_matches('"').to_string())
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The lines of a trace file written by the test FMU.
pub fn trace(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .map(str::to_string)
        .collect()
}

pub const TOKEN3: &str = "{fake3-token}";

/// Compiles `fake_fmu3.c` into `dir/<name>.so` with extra `-D` defines.
pub fn compile3(dir: &Path, name: &str, defines: &[&str]) -> PathBuf {
    let source =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../fmi_import/tests/support/fake_fmu3.c");
    let out = dir.join(format!("{name}.so"));
    let mut cc = Command::new("cc");
    cc.args(["-shared", "-fPIC", "-O1", "-fvisibility=hidden", "-o"])
        .arg(&out)
        .arg(&source);
    for d in defines {
        cc.arg(format!("-D{d}"));
    }
    let status = cc.status().expect("run the C compiler (cc)");
    assert!(status.success(), "cc failed on {}", source.display());
    out
}

/// The FMI 3.0 model description of the FMI 3.0 test FMU.
pub fn xml3(token: &str, model_identifier: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="fake3" instantiationToken="{token}" generationTool="harness tests">
  <CoSimulation modelIdentifier="{model_identifier}" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="1" causality="input" start="0"/>
    <Float64 name="y" valueReference="2" causality="output"/>
    <Float64 name="x" valueReference="3" causality="output"/>
    <Float64 name="k" valueReference="4" causality="parameter" variability="fixed" start="1"/>
    <Int32 name="behaviour" valueReference="5" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="fail_at" valueReference="6" causality="parameter" variability="fixed" start="1e300"/>
    <Int32 name="fail_status" valueReference="7" causality="parameter" variability="fixed" start="3"/>
    <Float32 name="v" valueReference="8" causality="output"><Dimension start="3"/></Float32>
    <Boolean name="positive" valueReference="9" causality="output"/>
    <UInt16 name="n" valueReference="10" causality="output"/>
    <String name="label" valueReference="11" causality="parameter" variability="fixed"><Start value="a"/></String>
    <Binary name="blob" valueReference="12" causality="parameter" variability="fixed"><Start value="0102"/></Binary>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies="1"/>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
"#
    )
}

/// Writes an FMI 3.0 .fmu: the XML at the root, the binary (if any) at
/// `binaries/<platform>/<model_identifier>.so`.
pub fn pack3(path: &Path, xml: &str, binary: Option<(&Path, &str)>, model_identifier: &str) {
    let file = std::fs::File::create(path).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(xml.as_bytes()).unwrap();
    if let Some((binary, platform)) = binary {
        zip.start_file(
            format!("binaries/{platform}/{model_identifier}.so"),
            options,
        )
        .unwrap();
        zip.write_all(&std::fs::read(binary).unwrap()).unwrap();
    }
    zip.finish().unwrap();
}

/// The FMI 3.0 test FMU as `dir/<name>.fmu`, compiled with `defines`.
pub fn fake_fmu3(dir: &Path, name: &str, defines: &[&str]) -> PathBuf {
    let so = compile3(dir, &format!("{name}_bin"), defines);
    let path = dir.join(format!("{name}.fmu"));
    pack3(
        &path,
        &xml3(TOKEN3, "fake3"),
        Some((&so, "x86_64-linux")),
        "fake3",
    );
    path
}

/// One of the FMI 3.0 Reference FMUs copied into the project's test data (BSD-2-Clause,
/// `testdata/reference-fmus-3.0/LICENSE.txt`).
pub fn reference_fmu(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../testdata/reference-fmus-3.0")
        .join(format!("{name}.fmu"))
}
