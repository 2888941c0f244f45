//! The hand-written SSP system of the SSP tests, shared by the test files that run it.
//!
//! Two instances of the test FMU (`x += k u h` per step, `y = k u`), `a.x -> b.u` through
//! `ssc:LinearTransformation factor="2" offset="0.5"` and `b.x -> a.u`; `a.k = 0.5` bound
//! inline, `b.k = -1` from `params.ssv`; so `a.x' = 0.5 b.x` and `b.x' = -(2 a.x + 0.5)`, an
//! oscillation. The SSD binds the SSD namespace to the prefix `s` and the common one to `c`,
//! so only a reader that resolves namespaces reads it.

use std::io::Write;
use std::path::{Path, PathBuf};

pub const SSV: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<v:ParameterSet xmlns:v="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="base">
  <v:Parameters>
    <v:Parameter name="k"><v:Real value="-1"/></v:Parameter>
  </v:Parameters>
</v:ParameterSet>
"#;

/// The SSD, with `{A_BINDINGS}`, `{B_BINDINGS}`, `{TRANSFORM}`, `{EXPERIMENT}`,
/// `{A_SOURCE}`, `{EXTRA_CONNECTION}` and `{EXTRA_CONNECTOR}` to fill.
pub const SSD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<s:SystemStructureDescription xmlns:s="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:c="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:v="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:o="http://opensimulationplatform.com/SSP/OSPAnnotations"
    version="1.0" name="pair">
  <s:System name="pair">
    <s:Elements>
      <s:Component name="a" source="{A_SOURCE}">
        <s:Connectors>
          <s:Connector name="u" kind="input"><c:Real/></s:Connector>
          <s:Connector name="x" kind="output"><c:Real/></s:Connector>{EXTRA_CONNECTOR}
        </s:Connectors>
        <s:ParameterBindings>{A_BINDINGS}
        </s:ParameterBindings>
        <s:ElementGeometry x1="0" y1="0" x2="1" y2="1"/>
      </s:Component>
      <s:Component name="b" source="resources/b.fmu" type="application/x-fmu-sharedlibrary">
        <s:Connectors>
          <s:Connector name="u" kind="input"><c:Real/></s:Connector>
          <s:Connector name="x" kind="output"><c:Real/></s:Connector>
        </s:Connectors>
        <s:ParameterBindings>{B_BINDINGS}
        </s:ParameterBindings>
      </s:Component>
    </s:Elements>
    <s:Connections>
      <s:Connection startElement="a" startConnector="x" endElement="b" endConnector="u">{TRANSFORM}
      </s:Connection>
      <s:Connection startElement="b" startConnector="x" endElement="a" endConnector="u"/>{EXTRA_CONNECTION}
    </s:Connections>
    <s:Annotations>
      <c:Annotation type="org.example.editor"><layout/></c:Annotation>
    </s:Annotations>
  </s:System>
  <s:DefaultExperiment {EXPERIMENT}>
    <s:Annotations>
      <c:Annotation type="com.opensimulationplatform">
        <o:Algorithm><o:FixedStepAlgorithm baseStepSize="0.01"/></o:Algorithm>
      </c:Annotation>
    </s:Annotations>
  </s:DefaultExperiment>
</s:SystemStructureDescription>
"#;

pub const A_BINDINGS: &str = r#"
          <s:ParameterBinding>
            <s:ParameterValues>
              <v:ParameterSet version="1.0" name="base">
                <v:Parameters><v:Parameter name="k"><v:Real value="0.5"/></v:Parameter></v:Parameters>
              </v:ParameterSet>
            </s:ParameterValues>
          </s:ParameterBinding>"#;
pub const B_BINDINGS: &str = r#"
          <s:ParameterBinding source="params.ssv"/>"#;
pub const TRANSFORM: &str = r#"
        <c:LinearTransformation factor="2" offset="0.5"/>"#;
pub const EXPERIMENT: &str = r#"startTime="0" stopTime="1""#;

pub struct Ssd {
    pub text: String,
}

impl Ssd {
    pub fn new() -> Ssd {
        Ssd {
            text: SSD
                .replace("{A_BINDINGS}", A_BINDINGS)
                .replace("{B_BINDINGS}", B_BINDINGS)
                .replace("{TRANSFORM}", TRANSFORM)
                .replace("{EXPERIMENT}", EXPERIMENT)
                .replace("{A_SOURCE}", "resources/a.fmu")
                .replace("{EXTRA_CONNECTION}", "<!--extra connection-->")
                .replace("{EXTRA_CONNECTOR}", "<!--extra connector-->"),
        }
    }

    pub fn with(mut self, from: &str, to: &str) -> Ssd {
        assert!(self.text.contains(from), "{from} not in the SSD");
        self.text = self.text.replacen(from, to, 1);
        self
    }

    /// The line of the first occurrence of `needle`.
    pub fn line_of(&self, needle: &str) -> usize {
        let at = self.text.find(needle).expect("needle in the SSD");
        1 + self.text[..at].matches('\n').count()
    }
}

/// A directory with `resources/a.fmu`, `resources/b.fmu` (two builds of the test FMU),
/// `params.ssv` and the SSD as `SystemStructure.ssd`.
pub fn system_dir(root: &Path, name: &str, ssd: &Ssd) -> PathBuf {
    let dir = root.join(name);
    std::fs::create_dir_all(dir.join("resources")).unwrap();
    let fmus = fmus(root);
    std::fs::copy(&fmus[0], dir.join("resources/a.fmu")).unwrap();
    std::fs::copy(&fmus[1], dir.join("resources/b.fmu")).unwrap();
    std::fs::write(dir.join("params.ssv"), SSV).unwrap();
    std::fs::write(dir.join("SystemStructure.ssd"), &ssd.text).unwrap();
    dir
}

/// The two FMUs, built once per test directory.
pub fn fmus(root: &Path) -> [PathBuf; 2] {
    let a = root.join("a.fmu");
    let b = root.join("b.fmu");
    if !a.exists() {
        let so = super::compile(root, "fake_a", &[]);
        super::pack(&a, &super::xml(super::GUID, "fake"), Some(&so), "fake", &[]);
        let so = super::compile(root, "fake_b", &[]);
        super::pack(
            &b,
            &super::xml(super::GUID, "fake_b"),
            Some(&so),
            "fake_b",
            &[],
        );
    }
    [a, b]
}

/// Zips a directory into an archive.
pub fn zip_dir(dir: &Path, archive: &Path) {
    let file = std::fs::File::create(archive).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default();
    for name in [
        "SystemStructure.ssd",
        "params.ssv",
        "resources/a.fmu",
        "resources/b.fmu",
    ] {
        zip.start_file(name, options).unwrap();
        zip.write_all(&std::fs::read(dir.join(name)).unwrap())
            .unwrap();
    }
    zip.finish().unwrap();
}
