//! The packaged `.fmu` files (written by `cargo xtask package`) are what importers get: the zip
//! layout of the standard, a model description without any problem, a binary that exports all
//! 34 functions and whose own model description is the one in the archive (so XML and binary
//! cannot drift), and documentation listing every variable; and the same of the FMI 3.0
//! archives in `fmi3/`, around the very same binary, with their committed instantiation tokens.
//! (fmpy's validator and the FMI 3.0 schema check those descriptions in
//! `tests/python/test_fmi3.py`.)
//!
//! The FMUs are looked up in `$FSIC_FMU_DIR` (set by `cargo xtask test`), else in
//! `target/fmu/` of the workspace.

use std::ffi::c_char;
use std::io::Read;
use std::path::PathBuf;

use model_description::ModelDescription;

const FMUS: [&str; 2] = ["fsic_controller", "joint_plant"];

const FMI2_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

fn fmu_dir() -> PathBuf {
    std::env::var_os("FSIC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu"))
}

fn fmu_path(id: &str) -> PathBuf {
    archive_path(&fmu_dir(), id)
}

fn archive_path(dir: &std::path::Path, id: &str) -> PathBuf {
    let p = dir.join(format!("{id}.fmu"));
    assert!(
        p.is_file(),
        "{} is missing: run `cargo xtask package` first (or `cargo xtask test`)",
        p.display()
    );
    p
}

struct Unpacked {
    entries: Vec<(String, Option<u32>, Vec<u8>)>,
}

impl Unpacked {
    fn open(id: &str) -> Unpacked {
        Unpacked::open_at(&fmu_path(id))
    }

    /// The FMI 3.0 archive of `id`.
    fn open3(id: &str) -> Unpacked {
        Unpacked::open_at(&archive_path(&fmu_dir().join("fmi3"), id))
    }

    fn open_at(path: &std::path::Path) -> Unpacked {
        let file = std::fs::File::open(path).unwrap();
        let mut zip = zip::ZipArchive::new(file).unwrap();
        let mut entries = Vec::new();
        for i in 0..zip.len() {
            let mut e = zip.by_index(i).unwrap();
            let mut data = Vec::new();
            e.read_to_end(&mut data).unwrap();
            entries.push((e.name().unwrap().to_string(), e.unix_mode(), data));
        }
        Unpacked { entries }
    }

    fn get(&self, name: &str) -> &[u8] {
        &self
            .entries
            .iter()
            .find(|e| e.0 == name)
            .unwrap_or_else(|| panic!("{name} is not in the archive"))
            .2
    }
}

fn without_date(md: &ModelDescription) -> ModelDescription {
    let mut md = md.clone();
    md.generation_date_and_time = None;
    md
}

#[test]
fn archives_have_the_standard_layout() {
    for id in FMUS {
        let u = Unpacked::open(id);
        let mut names: Vec<&str> = u.entries.iter().map(|e| e.0.as_str()).collect();
        names.sort();
        let so = format!("binaries/linux64/{id}.so");
        let mut expected = vec![
            "modelDescription.xml",
            so.as_str(),
            "documentation/index.html",
        ];
        expected.sort();
        assert_eq!(names, expected, "{id}");
        for (name, mode, _) in &u.entries {
            assert!(!name.contains('\\') && !name.contains("..") && !name.starts_with('/'));
            if let Some(mode) = mode {
                assert_ne!(mode & 0o170000, 0o120000, "{id}: {name} is a symlink");
            }
        }
    }
}

/// The committed GUIDs of the packaged FMUs. The GUID is derived from the interface
/// (variables, capabilities, defaults, descriptions; not the build id of the maths), so a
/// change that alters it by accident fails here. When the interface changes on purpose, the
/// new GUID goes here in the same commit.
const GOLDEN_GUIDS: [(&str, &str); 2] = [
    ("fsic_controller", "{9a12c027-ff9c-5cec-b212-f0a9c63dbcc4}"),
    ("joint_plant", "{a6caee58-9946-590f-91d7-c710a991e525}"),
];

#[test]
fn guids_are_the_committed_ones() {
    for (id, golden) in GOLDEN_GUIDS {
        let u = Unpacked::open(id);
        let xml = std::str::from_utf8(u.get("modelDescription.xml")).unwrap();
        let md = ModelDescription::from_xml(xml).unwrap();
        assert_eq!(
            md.guid, golden,
            "{id}: the GUID changed, so the interface did; if that was meant, commit the new GUID \
             in GOLDEN_GUIDS"
        );
    }
}

#[test]
fn model_descriptions_are_clean_and_content_addressed() {
    for id in FMUS {
        let u = Unpacked::open(id);
        let xml = std::str::from_utf8(u.get("modelDescription.xml")).unwrap();
        let md = ModelDescription::from_xml(xml).unwrap();
        assert_eq!(md.validate(), vec![], "{id}");
        assert_eq!(md.guid, md.content_guid(), "{id}");
        let cs = md.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, id);
        assert!(cs.can_not_use_memory_management_functions);
        assert!(cs.can_get_and_set_fmu_state && cs.can_serialize_fmu_state);
        assert!(md.model_exchange.is_none());
        // Every output has dependencies="" (no direct feedthrough).
        for o in &md.model_structure.outputs {
            assert_eq!(o.dependencies, Some(vec![]), "{id}: output {}", o.index);
        }
        for cat in ["logEvents", "logStatusWarning", "logStatusError", "logAll"] {
            assert!(
                md.log_categories.iter().any(|c| c.name == cat),
                "{id}: {cat}"
            );
        }
    }
}

#[test]
fn the_binary_exports_every_function_and_its_own_model_description() {
    type Export = unsafe extern "C" fn(*mut c_char, usize) -> usize;
    for id in FMUS {
        let u = Unpacked::open(id);
        let dir = tempfile::tempdir().unwrap();
        let so = dir.path().join(format!("{id}.so"));
        std::fs::write(&so, u.get(&format!("binaries/linux64/{id}.so"))).unwrap();
        // SAFETY: loading our own FMU library runs no initialiser with side effects.
        let lib = unsafe { libloading::Library::new(&so) }.unwrap();
        for f in FMI2_FUNCTIONS {
            // SAFETY: only the symbol's presence is checked; it is not called.
            let sym = unsafe { lib.get::<unsafe extern "C" fn()>(f.as_bytes()) };
            assert!(sym.is_ok(), "{id} does not export {f}");
        }
        // SAFETY: the symbol has this signature (fmi_export::export_fmi2!); the buffer is large
        // enough for the length it reported, plus the NUL.
        let xml = unsafe {
            let f: libloading::Symbol<Export> = lib.get(b"fmi2rs_model_description").unwrap();
            let n = f(std::ptr::null_mut(), 0);
            let mut buf = vec![0u8; n + 1];
            assert_eq!(f(buf.as_mut_ptr() as *mut c_char, buf.len()), n);
            buf.truncate(n);
            String::from_utf8(buf).unwrap()
        };
        let from_binary = ModelDescription::from_xml(&xml).unwrap();
        let packaged =
            ModelDescription::from_xml(std::str::from_utf8(u.get("modelDescription.xml")).unwrap())
                .unwrap();
        assert_eq!(without_date(&from_binary), without_date(&packaged), "{id}");
    }
}

#[test]
fn documentation_lists_every_variable() {
    for id in FMUS {
        let u = Unpacked::open(id);
        let html = std::str::from_utf8(u.get("documentation/index.html")).unwrap();
        let md =
            ModelDescription::from_xml(std::str::from_utf8(u.get("modelDescription.xml")).unwrap())
                .unwrap();
        for v in &md.model_variables {
            assert!(
                html.contains(&format!("<code>{}</code>", v.name)),
                "{id}: {} missing from the documentation",
                v.name
            );
        }
        assert!(html.contains(&md.guid));
    }
}

/// The committed instantiation tokens of the FMI 3.0 archives, derived from the FMI 3.0
/// description as the GUIDs are from the FMI 2.0 one (so the two differ). When the interface
/// changes on purpose, the new tokens go here in the same commit.
const GOLDEN_TOKENS: [(&str, &str); 2] = [
    ("fsic_controller", "{62449e2a-efb5-566f-8f83-cbe7d2b12e49}"),
    ("joint_plant", "{ba931c34-2d7e-5e58-8b6a-06a48a08b8f0}"),
];

/// The value of `name="..."` in the first element of `xml` that carries it.
fn attribute<'a>(xml: &'a str, name: &str) -> &'a str {
    let key = format!(" {name}=\"");
    let start = xml.find(&key).unwrap_or_else(|| panic!("no {name}")) + key.len();
    &xml[start..start + xml[start..].find('"').unwrap()]
}

/// The description without its `generationDateAndTime` line.
fn without_date_line(xml: &str) -> String {
    xml.lines()
        .filter(|l| !l.trim_start().starts_with("generationDateAndTime="))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn fmi3_archives_have_the_standard_layout_around_the_fmi2_binary() {
    for id in FMUS {
        let u = Unpacked::open3(id);
        let mut names: Vec<&str> = u.entries.iter().map(|e| e.0.as_str()).collect();
        names.sort();
        let so = format!("binaries/x86_64-linux/{id}.so");
        let mut expected = vec![
            "modelDescription.xml",
            so.as_str(),
            "documentation/index.html",
        ];
        expected.sort();
        assert_eq!(names, expected, "{id}");
        assert_eq!(
            u.get(&so),
            Unpacked::open(id).get(&format!("binaries/linux64/{id}.so")),
            "{id}: one binary serves both archives"
        );
    }
}

#[test]
fn fmi3_tokens_are_the_committed_ones_and_not_the_guids() {
    for ((id, golden), (_, guid)) in GOLDEN_TOKENS.iter().zip(GOLDEN_GUIDS) {
        let u = Unpacked::open3(id);
        let xml = std::str::from_utf8(u.get("modelDescription.xml")).unwrap();
        assert_eq!(attribute(xml, "fmiVersion"), "3.0");
        assert_eq!(
            attribute(xml, "instantiationToken"),
            *golden,
            "{id}: the token changed, so the FMI 3.0 interface did; if that was meant, commit \
             the new token in GOLDEN_TOKENS"
        );
        assert_ne!(*golden, guid);
    }
}

#[test]
fn the_binary_exports_its_own_fmi3_model_description() {
    type Export = unsafe extern "C" fn(*mut c_char, usize) -> usize;
    for id in FMUS {
        let u = Unpacked::open3(id);
        let dir = tempfile::tempdir().unwrap();
        let so = dir.path().join(format!("{id}.so"));
        std::fs::write(&so, u.get(&format!("binaries/x86_64-linux/{id}.so"))).unwrap();
        // SAFETY: loading our own FMU library runs no initialiser with side effects.
        let lib = unsafe { libloading::Library::new(&so) }.unwrap();
        // SAFETY: the symbol has this signature (fmi_export::export_fmi3!); the buffer is large
        // enough for the length it reported, plus the NUL.
        let xml = unsafe {
            let f: libloading::Symbol<Export> = lib.get(b"fmi3rs_model_description").unwrap();
            let n = f(std::ptr::null_mut(), 0);
            let mut buf = vec![0u8; n + 1];
            assert_eq!(f(buf.as_mut_ptr() as *mut c_char, buf.len()), n);
            buf.truncate(n);
            String::from_utf8(buf).unwrap()
        };
        let packaged = std::str::from_utf8(u.get("modelDescription.xml")).unwrap();
        assert_eq!(without_date_line(&xml), without_date_line(packaged), "{id}");
        assert!(xml.contains("generationDateAndTime=\""));
    }
}

#[test]
fn fmi3_documentation_lists_every_variable_and_the_token() {
    for id in FMUS {
        let u = Unpacked::open3(id);
        let html = std::str::from_utf8(u.get("documentation/index.html")).unwrap();
        let xml = std::str::from_utf8(u.get("modelDescription.xml")).unwrap();
        let mut variables = 0;
        for line in xml.lines().map(str::trim_start) {
            if ["<Float64 ", "<Int32 ", "<Boolean "]
                .iter()
                .any(|e| line.starts_with(e))
            {
                let name = attribute(line, "name");
                assert!(
                    html.contains(&format!("<code>{name}</code>")),
                    "{id}: {name}"
                );
                variables += 1;
            }
        }
        assert_eq!(
            variables,
            ModelDescription::from_xml(
                std::str::from_utf8(Unpacked::open(id).get("modelDescription.xml")).unwrap()
            )
            .unwrap()
            .model_variables
            .len()
                + 1,
            "{id}: the FMI 2.0 variables and time"
        );
        assert!(html.contains(attribute(xml, "instantiationToken")) && html.contains("FMI 3.0"));
    }
}
