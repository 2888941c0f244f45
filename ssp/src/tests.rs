//! Writer-reader round trips, namespaces, refusals, `.ssv` sources and parameter sets.

use std::fs;
use std::path::Path;

use crate::*;

fn sample() -> SystemStructureDescription {
    let controller = Component {
        name: "controller".into(),
        source: "resources/controller.fmu".into(),
        component_type: FMU_TYPE.into(),
        implementation: Some(Implementation::CoSimulation),
        connectors: vec![
            Connector {
                name: "theta".into(),
                kind: ConnectorKind::Input,
                connector_type: Some(ConnectorType::Real {
                    unit: Some("rad".into()),
                }),
            },
            Connector {
                name: "tau".into(),
                kind: ConnectorKind::Output,
                connector_type: Some(ConnectorType::Real { unit: None }),
            },
            Connector {
                name: "q_mode".into(),
                kind: ConnectorKind::Parameter,
                connector_type: Some(ConnectorType::Integer),
            },
            Connector {
                name: "enabled".into(),
                kind: ConnectorKind::Parameter,
                connector_type: Some(ConnectorType::Boolean),
            },
            Connector {
                name: "label".into(),
                kind: ConnectorKind::CalculatedParameter,
                connector_type: Some(ConnectorType::String),
            },
            Connector {
                name: "untyped".into(),
                kind: ConnectorKind::InOut,
                connector_type: None,
            },
        ],
        parameter_bindings: vec![
            ParameterBinding {
                source: None,
                parameter_set: ParameterSet::new(
                    "fast",
                    vec![
                        Parameter::integer("q_mode", 3),
                        Parameter::boolean("enabled", true),
                        Parameter::string("label", "a \"quoted\" & <odd> label"),
                        Parameter::real("Kp", 0.1 + 0.2),
                    ],
                ),
            },
            ParameterBinding {
                source: Some("sets/slow.ssv".into()),
                parameter_set: ParameterSet::new(
                    "slow",
                    vec![
                        Parameter::integer("q_mode", -7),
                        Parameter {
                            name: "Kd".into(),
                            value: ParameterValue::Real {
                                value: 1e-300,
                                unit: Some("N.m.s/rad".into()),
                            },
                        },
                    ],
                ),
            },
        ],
    };
    let plant = Component {
        name: "plant".into(),
        source: "resources/plant.fmu".into(),
        component_type: FMU_TYPE.into(),
        implementation: None,
        connectors: vec![
            Connector {
                name: "tau".into(),
                kind: ConnectorKind::Input,
                connector_type: Some(ConnectorType::Real { unit: None }),
            },
            Connector {
                name: "theta".into(),
                kind: ConnectorKind::Output,
                connector_type: Some(ConnectorType::Real {
                    unit: Some("rad".into()),
                }),
            },
        ],
        parameter_bindings: vec![],
    };
    SystemStructureDescription {
        name: "sample".into(),
        version: SSP_VERSION.into(),
        system: System {
            name: "loop".into(),
            description: Some("a closed loop".into()),
            components: vec![controller, plant],
            connections: vec![
                Connection {
                    start_element: "controller".into(),
                    start_connector: "tau".into(),
                    end_element: "plant".into(),
                    end_connector: "tau".into(),
                    transformation: Some(LinearTransformation {
                        factor: -2.5,
                        offset: 1.0 / 3.0,
                    }),
                    suppress_unit_conversion: false,
                },
                Connection {
                    start_element: "plant".into(),
                    start_connector: "theta".into(),
                    end_element: "controller".into(),
                    end_connector: "theta".into(),
                    transformation: None,
                    suppress_unit_conversion: true,
                },
            ],
        },
        default_experiment: Some(DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(10.0),
            base_step_size: Some(1e-3),
        }),
    }
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    if let Some(parent) = path.parent() {
        fs::create_dir_all(parent).unwrap();
    }
    fs::write(&path, text).unwrap();
    path
}

/// The bytes of the archive entry a `source` of `loaded` names.
fn resource(loaded: &Loaded, source: &str) -> Vec<u8> {
    let mut resources = loaded.resources().unwrap();
    let Resource::Entry { name, label } = resources.find(source).unwrap() else {
        panic!("{source} is not in the archive");
    };
    assert!(label.ends_with(&format!(".ssp!/{name}")), "{label}");
    let mut bytes = Vec::new();
    resources.unpack(&name, &mut bytes).unwrap();
    bytes
}

#[test]
fn round_trip_through_an_archive() {
    let dir = tempfile::tempdir().unwrap();
    let ssd = sample();
    let mut variant = sample();
    variant.system.name = "variant".into();
    let archive = dir.path().join("sample.ssp");
    write_archive(
        &archive,
        &[(DEFAULT_SSD, &ssd), ("variants/other.ssd", &variant)],
        &[
            ("resources/controller.fmu", b"c"),
            ("resources/plant.fmu", b"p"),
        ],
    )
    .unwrap();
    let loaded = open(&archive).unwrap();
    assert_eq!(loaded.ssd, ssd);
    assert_eq!(
        loaded.origin,
        Origin::Archive {
            archive: archive.clone(),
            entry: DEFAULT_SSD.into()
        }
    );
    assert_eq!(resource(&loaded, "resources/plant.fmu"), b"p");
    // The variant in a subdirectory finds its .ssv beside it and its FMUs at the root.
    let other = open_in_archive(&archive, "variants/other.ssd").unwrap();
    assert_eq!(other.ssd, variant);
    assert_eq!(resource(&other, "resources/controller.fmu"), b"c");
    // Bits of every float survive.
    let t = other.ssd.system.connections[0].transformation.unwrap();
    assert_eq!(t.offset.to_bits(), (1.0f64 / 3.0).to_bits());
    let missing = open_in_archive(&archive, "nothing.ssd")
        .unwrap_err()
        .to_string();
    assert!(missing.contains("no entry nothing.ssd"), "{missing}");
    assert!(missing.contains("variants/other.ssd"), "{missing}");
}

#[test]
fn round_trip_through_files_and_a_directory() {
    let dir = tempfile::tempdir().unwrap();
    let ssd = sample();
    write(dir.path(), DEFAULT_SSD, &ssd.to_xml());
    let set = &ssd.system.components[0].parameter_bindings[1].parameter_set;
    write(dir.path(), "sets/slow.ssv", &set.to_ssv_xml());
    let from_dir = open(dir.path()).unwrap();
    assert_eq!(from_dir.ssd, ssd);
    let from_file = open(&dir.path().join(DEFAULT_SSD)).unwrap();
    assert_eq!(from_file.ssd, ssd);
    // Every part has its location, index by index; a parameter of a source binding is in
    // the .ssv file.
    let at = &from_file.locations;
    let ssd_file = dir.path().join(DEFAULT_SSD).display().to_string();
    assert_eq!(at.components.len(), ssd.system.components.len());
    assert_eq!(at.connections.len(), ssd.system.connections.len());
    assert_eq!(at.components[1].element, "ssd:Component");
    assert_eq!(at.components[1].file, ssd_file);
    assert!(at.components[1].line > at.components[0].line);
    assert_eq!(
        at.connectors[0].len(),
        ssd.system.components[0].connectors.len()
    );
    assert_eq!(at.connector(0, 1).unwrap().element, "ssd:Connector");
    assert_eq!(at.bindings[0].len(), 2);
    assert_eq!(at.parameters[0][0].len(), 4);
    let in_ssv = at.parameter(0, 1, 0).unwrap();
    assert_eq!(in_ssv.element, "ssv:Parameter");
    assert!(in_ssv.file.ends_with("slow.ssv"), "{in_ssv}");
    assert_eq!(at.parameter(0, 0, 3).unwrap().file, ssd_file);
    assert_eq!(at.connection(0).unwrap().element, "ssd:Connection");
    assert_eq!(
        at.default_experiment.as_ref().unwrap().element,
        "ssd:DefaultExperiment"
    );
    assert_eq!(from_file.origin, Origin::File(dir.path().join(DEFAULT_SSD)));
    let empty = tempfile::tempdir().unwrap();
    let e = open(empty.path()).unwrap_err().to_string();
    assert!(e.contains("holds no SystemStructure.ssd"), "{e}");
}

#[test]
fn writer_uses_exactly_the_four_prefixes_in_schema_order() {
    let xml = sample().to_xml();
    for tag in xml.split('<').skip(1) {
        let name: String = tag
            .trim_start_matches('/')
            .chars()
            .take_while(|c| !c.is_whitespace() && *c != '>' && *c != '/')
            .collect();
        if name.starts_with('?') {
            continue;
        }
        let prefix = name.split(':').next().unwrap();
        assert!(
            ["ssd", "ssc", "ssv", "osp"].contains(&prefix) && name.contains(':'),
            "element {name}"
        );
    }
    for (prefix, ns) in [
        ("ssd", NS_SSD),
        ("ssc", NS_SSC),
        ("ssv", NS_SSV),
        ("osp", NS_OSP),
    ] {
        assert!(
            xml.contains(&format!("xmlns:{prefix}=\"{ns}\"")),
            "{prefix}"
        );
    }
    // SSP 1.0 order: System before DefaultExperiment; Elements before Connections; Connectors
    // before ParameterBindings.
    let pos = |s: &str| xml.find(s).unwrap_or_else(|| panic!("{s} missing"));
    assert!(pos("<ssd:System ") < pos("<ssd:DefaultExperiment"));
    assert!(pos("<ssd:Elements>") < pos("<ssd:Connections>"));
    assert!(pos("<ssd:Connectors>") < pos("<ssd:ParameterBindings>"));
    // The OSP step, as libcosim reads it, and shortest floats.
    assert!(xml.contains(
        "<ssc:Annotation type=\"com.opensimulationplatform\">\n        <osp:Algorithm>\n          <osp:FixedStepAlgorithm baseStepSize=\"0.001\"/>"
    ), "{xml}");
    assert!(xml.contains("value=\"0.30000000000000004\""));
    assert!(xml.contains("factor=\"-2.5\" offset=\"0.3333333333333333\""));
    let ssv = sample().system.components[0].parameter_bindings[1]
        .parameter_set
        .to_ssv_xml();
    assert!(
        ssv.contains(&format!(
            "<ssv:ParameterSet xmlns:ssv=\"{NS_SSV}\" version=\"1.0\" name=\"slow\">"
        )),
        "{ssv}"
    );
    assert!(
        ssv.contains("<ssv:Real value=\"1e-300\" unit=\"N.m.s/rad\"/>"),
        "{ssv}"
    );
}

#[test]
fn foreign_prefixes_read_the_same() {
    let xml = sample().to_xml();
    // Rebind: ssd -> default namespace, ssc -> a, ssv -> b, osp -> c.
    let foreign = xml
        .replace("xmlns:ssd=", "xmlns=")
        .replace("<ssd:", "<")
        .replace("</ssd:", "</")
        .replace("xmlns:ssc=", "xmlns:a=")
        .replace("ssc:", "a:")
        .replace("xmlns:ssv=", "xmlns:b=")
        .replace("ssv:", "b:")
        .replace("xmlns:osp=", "xmlns:c=")
        .replace("osp:", "c:");
    assert!(
        !foreign.contains("ssd:") && foreign.contains("<a:Real"),
        "{foreign}"
    );
    let ssv = sample().system.components[0].parameter_bindings[1]
        .parameter_set
        .to_ssv_xml()
        .replace("ssv:", "x:")
        .replace("xmlns:ssv=", "xmlns:x=");
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), DEFAULT_SSD, &foreign);
    write(dir.path(), "sets/slow.ssv", &ssv);
    let loaded = open(dir.path()).unwrap();
    assert_eq!(loaded.ssd, sample());
    // An element of the right local name in another namespace is not an SSP element.
    let wrong = xml.replace(NS_SSC, "urn:not-ssp");
    write(dir.path(), DEFAULT_SSD, &wrong);
    let e = open(dir.path()).unwrap_err().to_string();
    assert!(
        e.contains("<ssc:Real>: unexpected element inside <ssd:Connector>"),
        "{e}"
    );
}

/// A small SSD with places to put a fragment: `@SYSTEM@` (child of the System), `@ELEMENT@`
/// (child of Elements), `@COMPONENT@` (child of the controller), `@CONNECTOR@` (child of the
/// controller's `theta` connector), `@CONNECTION@` (child of the first Connection), `@BINDING@`
/// (child of the plant's ParameterBinding), `@BINDINGS@` (after it), `@CONNECTIONS@` (child of
/// Connections), and
/// `@COMPONENT_ATTRS@` (attributes of the controller).
const TEMPLATE: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:ssm="http://ssp-standard.org/SSP1/SystemStructureParameterMapping"
    version="1.0" name="t">
  <ssd:System name="s">
    @SYSTEM@
    <ssd:Elements>
      @ELEMENT@
      <ssd:Component name="controller" source="c.fmu" @COMPONENT_ATTRS@>
        @COMPONENT@
        <ssd:Connectors>
          <ssd:Connector name="theta" kind="input">
            <ssc:Real unit="rad"/>
            @CONNECTOR@
          </ssd:Connector>
          <ssd:Connector name="tau" kind="output"><ssc:Real unit="N.m"/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="plant" source="p.fmu">
        <ssd:Connectors>
          <ssd:Connector name="tau" kind="input"><ssc:Real unit="N.m"/></ssd:Connector>
          <ssd:Connector name="theta" kind="output"><ssc:Real unit="rad"/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="p">
                <ssv:Parameters/>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
            @BINDING@
          </ssd:ParameterBinding>
          @BINDINGS@
        </ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="controller" startConnector="tau" endElement="plant" endConnector="tau">
        @CONNECTION@
      </ssd:Connection>
      @CONNECTIONS@
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"#;

/// The template with `fragment` at `place` (and every other place empty), and the line of the
/// fragment.
fn fill(place: &str, fragment: &str) -> (String, usize) {
    fill_all(&[(place, fragment)])
}

fn fill_all(fragments: &[(&str, &str)]) -> (String, usize) {
    let marker = format!("@{}@", fragments[0].0);
    let at = TEMPLATE.find(&marker).unwrap();
    let line = 1 + TEMPLATE[..at].matches('\n').count();
    let mut xml = TEMPLATE.to_owned();
    for (place, fragment) in fragments {
        xml = xml.replace(&format!("@{place}@"), fragment);
    }
    for other in [
        "SYSTEM",
        "ELEMENT",
        "COMPONENT_ATTRS",
        "COMPONENT",
        "CONNECTOR",
        "CONNECTIONS",
        "CONNECTION",
        "BINDINGS",
        "BINDING",
    ] {
        xml = xml.replace(&format!("@{other}@"), "");
    }
    (xml, line)
}

#[test]
fn the_template_reads() {
    let dir = tempfile::tempdir().unwrap();
    let (xml, _) = fill("SYSTEM", "");
    let path = write(dir.path(), "t.ssd", &xml);
    let loaded = open(&path).unwrap();
    assert_eq!(loaded.ssd.system.components.len(), 2);
    // Units that match are listed, not refused.
    assert!(
        loaded.ignored.iter().any(
            |i| i.what == "unit \"N.m\" on both ends (no conversion needed)" && i.at.line == 40
        ),
        "{:?}",
        loaded.ignored
    );
}

#[test]
fn refusals_name_the_file_the_line_and_the_element() {
    let cases: Vec<(&str, &str, &str, Refusal)> = vec![
        (
            "ELEMENT",
            r#"<ssd:System name="inner"/>"#,
            "ssd:System",
            Refusal::NestedSystem,
        ),
        (
            "SYSTEM",
            r#"<ssd:Connectors><ssd:Connector name="x" kind="input"/></ssd:Connectors>"#,
            "ssd:Connectors",
            Refusal::SystemConnectors,
        ),
        (
            "SYSTEM",
            r#"<ssd:ParameterBindings/>"#,
            "ssd:ParameterBindings",
            Refusal::SystemParameterBindings,
        ),
        (
            "BINDING",
            r#"<ssd:ParameterMapping/>"#,
            "ssd:ParameterMapping",
            Refusal::ParameterMapping,
        ),
        (
            "SYSTEM",
            r#"<ssd:SignalDictionaries/>"#,
            "ssd:SignalDictionaries",
            Refusal::SignalDictionary,
        ),
        (
            "ELEMENT",
            r#"<ssd:SignalDictionaryReference name="d" dictionary="x"/>"#,
            "ssd:SignalDictionaryReference",
            Refusal::SignalDictionary,
        ),
        (
            "CONNECTION",
            r#"<ssc:BooleanMappingTransformation/>"#,
            "ssc:BooleanMappingTransformation",
            Refusal::Transformation("ssc:BooleanMappingTransformation".into()),
        ),
        (
            "COMPONENT_ATTRS",
            r#"implementation="ModelExchange""#,
            "ssd:Component",
            Refusal::Implementation("ModelExchange".into()),
        ),
        (
            "CONNECTOR",
            r#"<ssc:Enumeration name="e"/>"#,
            "ssc:Enumeration",
            Refusal::Enumeration,
        ),
        (
            "CONNECTIONS",
            r#"<ssd:Connection startElement="ghost" startConnector="y" endElement="plant" endConnector="tau"/>"#,
            "ssd:Connection",
            Refusal::UndeclaredElement("ghost".into()),
        ),
        (
            "CONNECTIONS",
            r#"<ssd:Connection startElement="plant" startConnector="omega" endElement="controller" endConnector="theta"/>"#,
            "ssd:Connection",
            Refusal::UndeclaredConnector {
                element: "plant".into(),
                connector: "omega".into(),
            },
        ),
        (
            "CONNECTIONS",
            r#"<ssd:Connection startConnector="y" endElement="plant" endConnector="tau"/>"#,
            "ssd:Connection",
            Refusal::SystemConnection,
        ),
        (
            "COMPONENT_ATTRS",
            r#"type="application/x-ssp-package""#,
            "ssd:Component",
            Refusal::ComponentType("application/x-ssp-package".into()),
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (place, fragment, element, refusal) in cases {
        let (xml, line) = fill(place, fragment);
        let path = write(dir.path(), "case.ssd", &xml);
        let error = open(&path).unwrap_err();
        let message = error.to_string();
        let prefix = format!("{} line {line}: <{element}>: ", path.display());
        assert!(message.starts_with(&prefix), "{message}\nexpected {prefix}");
        match error {
            SspError::Refused { at, what } => {
                assert_eq!(what, refusal, "{message}");
                assert_eq!((at.line, at.element.as_str()), (line, element));
                assert_eq!(message, format!("{prefix}{what}"));
            }
            other => panic!("{fragment}: not a refusal: {other}"),
        }
    }
}

#[test]
fn refusals_inside_an_ssv_name_the_ssv() {
    let dir = tempfile::tempdir().unwrap();
    let (xml, _) = fill("BINDINGS", r#"<ssd:ParameterBinding source="e.ssv"/>"#);
    write(dir.path(), DEFAULT_SSD, &xml);
    write(
        dir.path(),
        "e.ssv",
        "<?xml version=\"1.0\"?>\n<v:ParameterSet xmlns:v=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"e\">\n<v:Parameters>\n<v:Parameter name=\"m\"><v:Enumeration value=\"x\"/></v:Parameter>\n</v:Parameters></v:ParameterSet>\n",
    );
    let e = open(dir.path()).unwrap_err().to_string();
    let expected = format!(
        "{} line 4: <v:Enumeration>: ",
        dir.path().join("e.ssv").display()
    );
    assert!(e.starts_with(&expected), "{e}");
}

#[test]
fn shape_errors_are_located_too() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "COMPONENT",
            "<ssd:Bogus/>",
            "ssd:Bogus",
            "unexpected element inside <ssd:Component>",
        ),
        (
            "CONNECTOR",
            "<ssc:Integer/>",
            "ssc:Integer",
            "a second type element of the connector",
        ),
        (
            "BINDING",
            r#"<ssd:ParameterValues><ssv:ParameterSet version="1.0" name="q"><ssv:Parameters/></ssv:ParameterSet></ssd:ParameterValues>"#,
            "ssd:ParameterValues",
            "a second <ssd:ParameterValues> in <ssd:ParameterBinding> (the first is on line 28); \
             SSP 1.0 allows one",
        ),
    ];
    for (place, fragment, element, message) in cases {
        let (xml, line) = fill(place, fragment);
        let path = write(dir.path(), "shape.ssd", &xml);
        let e = open(&path).unwrap_err().to_string();
        assert_eq!(
            e,
            format!("{} line {line}: <{element}>: {message}", path.display())
        );
    }
    let (xml, _) = fill("SYSTEM", "");
    let path = write(
        dir.path(),
        "shape.ssd",
        &xml.replace(r#" name="controller""#, ""),
    );
    let e = open(&path).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{} line 11: <ssd:Component>: required attribute name is missing",
            path.display()
        )
    );
    let path = write(dir.path(), "shape.ssd", &xml.replace("</ssd:Elements>", ""));
    let e = open(&path).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{} line 45: not well-formed XML", path.display())),
        "{e}"
    );
    let path = write(
        dir.path(),
        "shape.ssd",
        &xml.replace("<ssd:Elements>", "<q:Elements>"),
    );
    let e = open(&path).unwrap_err().to_string();
    assert!(
        e.contains("line 9: not well-formed XML: <q:Elements>: the prefix"),
        "{e}"
    );
}

#[test]
fn ignored_things_are_listed() {
    let dir = tempfile::tempdir().unwrap();
    let (xml, _) = fill(
        "COMPONENT",
        r#"<ssd:ElementGeometry x1="0" y1="0" x2="1" y2="1"/>
        <ssd:Annotations><ssc:Annotation type="org.example.tool"><x/></ssc:Annotation></ssd:Annotations>"#,
    );
    let xml = xml.replace(
        "  </ssd:System>",
        "    <ssd:GraphicalElements><ssd:Note x1=\"0\" y1=\"0\" x2=\"1\" y2=\"1\" text=\"hi\"/></ssd:GraphicalElements>\n  </ssd:System>",
    );
    let path = write(dir.path(), "i.ssd", &xml);
    let loaded = open(&path).unwrap();
    let whats: Vec<String> = loaded.ignored.iter().map(|i| i.to_string()).collect();
    let file = path.display().to_string();
    for expected in [
        format!("{file} line 12: <ssd:ElementGeometry>: ignored: geometry"),
        format!("{file} line 13: <ssc:Annotation>: ignored: annotation of type \"org.example.tool\""),
        format!("{file} line 46: <ssd:GraphicalElements>: ignored: graphical elements"),
        format!("{file} line 41: <ssd:Connection>: ignored: unit \"N.m\" on both ends (no conversion needed)"),
    ] {
        assert!(whats.contains(&expected), "{expected} not in {whats:#?}");
    }
}

#[test]
fn ssv_sources_relative_to_the_ssd_or_the_archive_root() {
    let dir = tempfile::tempdir().unwrap();
    let set = ParameterSet::new("s", vec![Parameter::real("theta0", 0.05)]);
    let (beside, _) = fill("BINDINGS", r#"<ssd:ParameterBinding source="s.ssv"/>"#);
    let at_root = beside.replace("s.ssv", "sets/root.ssv");
    let archive = dir.path().join("a.ssp");
    let file = fs::File::create(&archive).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default();
    for (name, text) in [
        ("sub/beside.ssd", beside.as_str()),
        ("sub/s.ssv", set.to_ssv_xml().as_str()),
        ("sub/root.ssd", at_root.as_str()),
        ("sets/root.ssv", set.to_ssv_xml().as_str()),
    ] {
        zip.start_file(name, opts).unwrap();
        std::io::Write::write_all(&mut zip, text.as_bytes()).unwrap();
    }
    zip.finish().unwrap();
    for entry in ["sub/beside.ssd", "sub/root.ssd"] {
        let loaded = open_in_archive(&archive, entry).unwrap();
        let plant = loaded.ssd.system.component("plant").unwrap();
        // The template's empty set "p", then the file's set "s".
        assert_eq!(plant.set_names(), ["p", "s"]);
        assert_eq!(plant.parameter_bindings[1].parameter_set, set);
    }
    let (missing, _) = fill("BINDINGS", r#"<ssd:ParameterBinding source="none.ssv"/>"#);
    let path = write(dir.path(), "m.ssd", &missing);
    let e = open(&path).unwrap_err().to_string();
    assert!(e.contains("source \"none.ssv\""), "{e}");
}

fn component_with_sets(sets: &[(&str, Vec<Parameter>)]) -> Component {
    Component {
        name: "c".into(),
        source: "c.fmu".into(),
        component_type: FMU_TYPE.into(),
        implementation: None,
        connectors: vec![],
        parameter_bindings: sets
            .iter()
            .map(|(name, parameters)| ParameterBinding {
                source: None,
                parameter_set: ParameterSet::new(*name, parameters.clone()),
            })
            .collect(),
    }
}

#[test]
fn later_bindings_win_and_a_set_name_selects() {
    let c = component_with_sets(&[
        (
            "a",
            vec![Parameter::real("x", 1.0), Parameter::integer("m", 1)],
        ),
        (
            "b",
            vec![Parameter::real("x", 2.0), Parameter::real("y", 5.0)],
        ),
        ("a", vec![Parameter::integer("m", 3)]),
    ]);
    assert_eq!(
        c.applied_parameters(None),
        vec![
            Parameter::real("x", 2.0),
            Parameter::integer("m", 3),
            Parameter::real("y", 5.0)
        ]
    );
    assert_eq!(
        c.applied_parameters(Some("a")),
        vec![Parameter::real("x", 1.0), Parameter::integer("m", 3)]
    );
    assert_eq!(
        c.applied_parameters(Some("b")),
        vec![Parameter::real("x", 2.0), Parameter::real("y", 5.0)]
    );
    assert!(c.applied_parameters(Some("none")).is_empty());
    assert_eq!(c.set_names(), ["a", "b"]);

    let mut ssd = sample();
    assert_eq!(
        ssd.mixed_set_names(),
        vec![MixedSetNames {
            component: "controller".into(),
            names: vec!["fast".into(), "slow".into()]
        }]
    );
    let slow = ssd.applied_parameters(Some("slow")).unwrap();
    assert_eq!(slow.len(), 1);
    assert_eq!(slow[0].0, "controller");
    assert_eq!(slow[0].1[0], Parameter::integer("q_mode", -7));
    let e = ssd
        .applied_parameters(Some("medium"))
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "no parameter set is named \"medium\" (the system has [\"fast\", \"slow\"])"
    );
    ssd.system.components[0].parameter_bindings.truncate(1);
    assert!(ssd.mixed_set_names().is_empty());
}

#[test]
fn precedence_survives_the_file() {
    // Document order is kept through writing and reading, so precedence is too.
    let dir = tempfile::tempdir().unwrap();
    let mut ssd = sample();
    ssd.system.components[1] = Component {
        name: "plant".into(),
        source: "resources/plant.fmu".into(),
        connectors: ssd.system.components[1].connectors.clone(),
        ..component_with_sets(&[
            ("base", vec![Parameter::real("theta0", 0.0)]),
            ("base", vec![Parameter::real("theta0", 0.05)]),
        ])
    };
    let archive = dir.path().join("p.ssp");
    write_archive(&archive, &[(DEFAULT_SSD, &ssd)], &[]).unwrap();
    let loaded = open(&archive).unwrap();
    let plant = loaded.ssd.system.component("plant").unwrap();
    assert_eq!(
        plant.applied_parameters(None),
        vec![Parameter::real("theta0", 0.05)]
    );
}

#[test]
fn an_archive_refuses_two_different_entries_of_one_name() {
    let dir = tempfile::tempdir().unwrap();
    let archive = dir.path().join("twice.ssp");
    let ssd = sample();
    let mut other = sample();
    other.system.components[0].parameter_bindings[1]
        .parameter_set
        .parameters
        .clear();
    // Both SSDs bind sets/slow.ssv, with different sets.
    let e = write_archive(&archive, &[(DEFAULT_SSD, &ssd), ("b.ssd", &other)], &[]).unwrap_err();
    assert!(matches!(e, SspError::Archive { .. }), "{e}");
    assert!(
        e.to_string()
            .ends_with("two different entries are named sets/slow.ssv"),
        "{e}"
    );
    // The same set twice is one entry.
    write_archive(&archive, &[(DEFAULT_SSD, &ssd), ("b.ssd", &ssd)], &[]).unwrap();
    assert_eq!(open_in_archive(&archive, "b.ssd").unwrap().ssd, ssd);
}

#[test]
fn control_characters_in_names_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (xml, _) = fill("SYSTEM", "");
    // A raw NUL, a raw ESC (which would colour a terminal, and passed into the CSV header),
    // and a tab by character reference, in the names of a component, a connector, a
    // parameter set and the system.
    let cases = [
        (
            r#"name="controller""#,
            "name=\"contr\0ller\"",
            11,
            "ssd:Component",
            "U+0000",
        ),
        (
            r#"name="controller""#,
            "name=\"\u{1b}[31mcontroller\"",
            11,
            "ssd:Component",
            "U+001B",
        ),
        (
            r#"name="tau" kind="output""#,
            r#"name="t&#9;au" kind="output""#,
            18,
            "ssd:Connector",
            "U+0009",
        ),
        (
            r#"name="p">"#,
            "name=\"p\u{7f}\">",
            29,
            "ssv:ParameterSet",
            "U+007F",
        ),
        (
            r#"<ssd:System name="s">"#,
            "<ssd:System name=\"s\u{85}\">",
            7,
            "ssd:System",
            "U+0085",
        ),
    ];
    for (from, to, line, element, code) in cases {
        let path = write(dir.path(), "names.ssd", &xml.replacen(from, to, 1));
        let e = open(&path).unwrap_err().to_string();
        let prefix = format!("{} line {line}: <{element}>: ", path.display());
        assert!(e.starts_with(&prefix), "{e:?}\nexpected {prefix}");
        assert!(
            e.contains(&format!("the control character {code}")),
            "{e:?}"
        );
        // The message itself holds no control character.
        assert!(!e.chars().any(char::is_control), "{e:?}");
    }
}

#[test]
fn an_element_ssp_allows_once_is_refused_the_second_time() {
    let dir = tempfile::tempdir().unwrap();
    let (xml, _) = fill("SYSTEM", "");
    let experiment = |algorithms: &str| {
        xml.replace(
            "  </ssd:System>\n",
            &format!(
                "  </ssd:System>\n  <ssd:DefaultExperiment stopTime=\"1\">\n    <ssd:Annotations>\n      <ssc:Annotation type=\"com.opensimulationplatform\">\n        <osp:Algorithm xmlns:osp=\"http://opensimulationplatform.com/SSP/OSPAnnotations\">{algorithms}\n        </osp:Algorithm>\n      </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>\n"
            ),
        )
    };
    let one = "\n          <osp:FixedStepAlgorithm baseStepSize=\"0.01\"/>";
    let path = write(dir.path(), "once.ssd", &experiment(one));
    let step = open(&path).unwrap().ssd.default_experiment.unwrap();
    assert_eq!(step.base_step_size, Some(0.01));
    let two = format!("{one}\n          <osp:FixedStepAlgorithm baseStepSize=\"0.02\"/>");
    let path = write(dir.path(), "twice.ssd", &experiment(&two));
    let e = open(&path).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{} line 51: <osp:FixedStepAlgorithm>: a second <osp:FixedStepAlgorithm> in \
             <osp:Algorithm> (the first is on line 50); SSP 1.0 allows one",
            path.display()
        )
    );
    let cases = [
        (
            "COMPONENT",
            "<ssd:Connectors/>",
            13,
            "ssd:Connectors",
            "ssd:Component",
            12,
        ),
        (
            "CONNECTION",
            r#"<ssc:LinearTransformation factor="2"/><ssc:LinearTransformation factor="3"/>"#,
            41,
            "ssc:LinearTransformation",
            "ssd:Connection",
            41,
        ),
        (
            "SYSTEM",
            "<ssd:Connections/>",
            39,
            "ssd:Connections",
            "ssd:System",
            8,
        ),
    ];
    for (place, fragment, line, element, parent, first) in cases {
        let (xml, _) = fill(place, fragment);
        let path = write(dir.path(), "case.ssd", &xml);
        let e = open(&path).unwrap_err().to_string();
        assert_eq!(
            e,
            format!(
                "{} line {line}: <{element}>: a second <{element}> in <{parent}> (the first \
                 is on line {first}); SSP 1.0 allows one",
                path.display()
            )
        );
    }
}

#[test]
fn elements_nested_beyond_the_limit_are_refused_at_their_line() {
    let dir = tempfile::tempdir().unwrap();
    let deep = format!(
        "<ssd:Annotations><ssc:Annotation type=\"x\">\n{}{}</ssc:Annotation></ssd:Annotations>",
        "<x>".repeat(MAX_DEPTH),
        "</x>".repeat(MAX_DEPTH)
    );
    let (xml, line) = fill("SYSTEM", &deep);
    let path = write(dir.path(), "deep.ssd", &xml);
    let e = open(&path).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{} line {}: not well-formed XML: elements nest more than {MAX_DEPTH} deep",
            path.display(),
            line + 1
        )
    );
}

#[test]
fn a_unit_conversion_is_read_and_left_to_the_caller_to_refuse() {
    let dir = tempfile::tempdir().unwrap();
    let converting = r#"<ssd:Connection startElement="plant" startConnector="theta" endElement="controller" endConnector="tau"/>"#;
    let (xml, _) = fill("CONNECTIONS", converting);
    let path = write(dir.path(), "units.ssd", &xml);
    let loaded = open(&path).unwrap();
    let system = &loaded.ssd.system;
    assert_eq!(system.unit_conversion(&system.connections[0]), None);
    assert_eq!(
        system.unit_conversion(&system.connections[1]),
        Some(Refusal::UnitConversion {
            start: "rad".into(),
            end: "N.m".into(),
        })
    );
    // Suppressed, it is no conversion, and it is listed.
    let (xml, _) = fill(
        "CONNECTIONS",
        &converting.replace("/>", r#" suppressUnitConversion="true"/>"#),
    );
    let path = write(dir.path(), "suppressed.ssd", &xml);
    let loaded = open(&path).unwrap();
    let system = &loaded.ssd.system;
    assert!(system.connections[1].suppress_unit_conversion);
    assert_eq!(system.unit_conversion(&system.connections[1]), None);
    assert!(
        loaded.ignored.iter().any(|i| i
            .what
            .starts_with("units \"rad\" and \"N.m\" (suppressUnitConversion")),
        "{:?}",
        loaded.ignored
    );
}
