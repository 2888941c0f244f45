//! `cargo xtask package`: release build, model descriptions read from the binary, `.fmu` zips,
//! then the SSP archive of the closed loop (`ssp_export`).
//!
//! Each FMU library exports the functions of FMI 2.0 and of FMI 3.0 and the model description
//! of each, so one binary is zipped twice: into `target/fmu/<id>.fmu` with the FMI 2.0
//! description and `binaries/linux64/`, and into `target/fmu/fmi3/<id>.fmu` with the FMI 3.0
//! one and `binaries/x86_64-linux/`. Both archives run the same machine code, and each
//! description is the one its binary compares its GUID or token with. The SSP archive holds the
//! FMI 2.0 FMUs (libcosim, its main reader here, refuses FMI 3.0).

use std::ffi::c_char;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use model_description::{ModelDescription, Severity};
use serde_json::Value;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use crate::{cargo, run};

/// An FMU crate of the workspace.
struct FmuCrate {
    package: String,
    lib_name: String,
}

/// The workspace members with a `cdylib` library target, and the target directory. A member
/// whose manifest says `[package.metadata.xtask] fmu = false` (the Python extension module) is
/// a cdylib but no FMU.
fn fmu_crates() -> Result<(Vec<FmuCrate>, PathBuf)> {
    let out = cargo()
        .args(["metadata", "--no-deps", "--format-version", "1"])
        .output()
        .context("cannot run cargo metadata")?;
    if !out.status.success() {
        bail!(
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let meta: Value = serde_json::from_slice(&out.stdout).context("cargo metadata output")?;
    let target_dir = PathBuf::from(
        meta["target_directory"]
            .as_str()
            .context("cargo metadata has no target_directory")?,
    );
    let mut crates = Vec::new();
    for pkg in meta["packages"].as_array().into_iter().flatten() {
        if pkg["metadata"]["xtask"]["fmu"] == Value::Bool(false) {
            continue;
        }
        for t in pkg["targets"].as_array().into_iter().flatten() {
            let cdylib = t["crate_types"]
                .as_array()
                .is_some_and(|c| c.iter().any(|k| k == "cdylib"));
            if cdylib {
                crates.push(FmuCrate {
                    package: pkg["name"].as_str().unwrap_or_default().to_string(),
                    lib_name: t["name"].as_str().unwrap_or_default().replace('-', "_"),
                });
            }
        }
    }
    if crates.is_empty() {
        bail!("no workspace member has a cdylib target");
    }
    Ok((crates, target_dir))
}

/// Read a text the library exports through `fn(buf, len) -> needed_len`.
fn exported_text(lib: &libloading::Library, symbol: &[u8], so: &Path) -> Result<String> {
    type Export = unsafe extern "C" fn(*mut c_char, usize) -> usize;
    // SAFETY: the symbol is emitted by fmi_export::export_fmi2! or export_fmi3! with exactly
    // this signature.
    let f: libloading::Symbol<Export> = unsafe { lib.get(symbol) }.with_context(|| {
        format!(
            "{} does not export {}",
            so.display(),
            String::from_utf8_lossy(symbol)
        )
    })?;
    // SAFETY: a NULL buffer asks for the length only.
    let needed = unsafe { f(std::ptr::null_mut(), 0) };
    if needed == 0 {
        bail!(
            "{} could not build its {}",
            so.display(),
            String::from_utf8_lossy(symbol)
        );
    }
    let mut buf = vec![0u8; needed + 1];
    // SAFETY: `buf` has `needed + 1` writable bytes, room for the text and its NUL.
    let written = unsafe { f(buf.as_mut_ptr() as *mut c_char, buf.len()) };
    if written != needed {
        bail!(
            "{} changed its answer between two calls",
            String::from_utf8_lossy(symbol)
        );
    }
    buf.truncate(needed);
    String::from_utf8(buf).context("exported text is not UTF-8")
}

/// Build and package every FMU; returns the paths of the `.fmu` files.
pub fn package_all() -> Result<Vec<PathBuf>> {
    let (crates, target_dir) = fmu_crates()?;
    let mut build = cargo();
    build.args(["build", "--release"]);
    for c in &crates {
        build.args(["-p", &c.package]);
    }
    run(&mut build)?;
    let out_dir = target_dir.join("fmu");
    let fmi3_dir = out_dir.join(FMI3_DIR);
    for dir in [&out_dir, &fmi3_dir] {
        fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let mut packaged = Vec::new();
    let mut fmi3 = Vec::new();
    for c in &crates {
        let so = target_dir
            .join("release")
            .join(format!("lib{}.so", c.lib_name));
        let (path, md) = package_one(&so, &out_dir)?;
        fmi3.push(package_fmi3(&so, &fmi3_dir, &md)?);
        packaged.push((path, md));
    }
    let archive = crate::ssp_export::export(&out_dir, &packaged)?;
    let mut written: Vec<PathBuf> = packaged.into_iter().map(|(path, _)| path).collect();
    written.push(archive);
    written.extend(fmi3);
    Ok(written)
}

/// The directory of the FMI 3.0 archives, below the FMI 2.0 ones.
pub const FMI3_DIR: &str = "fmi3";

/// What the packager and the bench need of an FMI 3.0 model description, read from its
/// element tree (the typed FMI 3.0 reader is the importer's): the token, the model identifier
/// and each variable's value reference.
pub struct Fmi3Summary {
    pub instantiation_token: String,
    pub model_identifier: String,
    pub value_references: Vec<(String, u32)>,
}

/// Read an FMI 3.0 `modelDescription.xml` far enough for [`Fmi3Summary`], refusing one that
/// is not FMI 3.0 co-simulation.
pub fn fmi3_summary(xml: &str) -> Result<Fmi3Summary> {
    let root = xml_base::parse(xml, &xml_base::Options::default())
        .map_err(|e| anyhow::anyhow!("the FMI 3.0 model description: {e}"))?;
    if root.name != "fmiModelDescription" || root.attribute("fmiVersion") != Some("3.0") {
        bail!("not an FMI 3.0 model description");
    }
    let instantiation_token = root
        .attribute("instantiationToken")
        .filter(|t| !t.is_empty())
        .context("the FMI 3.0 model description has no instantiationToken")?
        .to_string();
    let model_identifier = root
        .child("CoSimulation")
        .and_then(|cs| cs.attribute("modelIdentifier"))
        .context("the FMI 3.0 model description has no CoSimulation modelIdentifier")?
        .to_string();
    let mut value_references = Vec::new();
    for v in &root
        .child("ModelVariables")
        .context("the FMI 3.0 model description has no ModelVariables")?
        .children
    {
        let name = v.attribute("name").context("a variable without a name")?;
        let vr = v
            .attribute("valueReference")
            .and_then(|r| r.parse().ok())
            .with_context(|| format!("variable {name} has no valueReference"))?;
        value_references.push((name.to_string(), vr));
    }
    Ok(Fmi3Summary {
        instantiation_token,
        model_identifier,
        value_references,
    })
}

/// Packages the FMI 3.0 archive of the library `so`, whose FMI 2.0 description is `md2`;
/// returns the `.fmu` path. The FMI 3.0 description must name the variables of the FMI 2.0 one
/// with the same value references (both come from one table), plus the independent `time`.
fn package_fmi3(so: &Path, out_dir: &Path, md2: &ModelDescription) -> Result<PathBuf> {
    // SAFETY: as in `package_one`: our own library, its initialisers empty, never unloaded.
    let lib = unsafe { libloading::Library::new(so) }
        .with_context(|| format!("cannot load {}", so.display()))?;
    let xml = exported_text(&lib, b"fmi3rs_model_description", so)?;
    let html = exported_text(&lib, b"fmi3rs_documentation", so)?;
    drop(lib);
    let summary = fmi3_summary(&xml).with_context(|| format!("exported by {}", so.display()))?;
    let id = summary.model_identifier.clone();
    let expected: Vec<(String, u32)> = md2
        .model_variables
        .iter()
        .map(|v| (v.name.clone(), v.value_reference))
        .chain([("time".to_string(), md2.model_variables.len() as u32)])
        .collect();
    if summary.value_references != expected {
        bail!(
            "the FMI 3.0 variables of {id} are not the FMI 2.0 ones with time after them:\n  \
             {:?}\n  {expected:?}",
            summary.value_references
        );
    }
    if summary.instantiation_token == md2.guid {
        bail!("the instantiation token of {id} is its FMI 2.0 GUID");
    }
    let binary = fs::read(so).with_context(|| format!("cannot read {}", so.display()))?;
    let path = out_dir.join(format!("{id}.fmu"));
    write_archive(
        &path,
        [
            ("modelDescription.xml".into(), xml.as_bytes(), 0o644),
            (format!("binaries/x86_64-linux/{id}.so"), &binary, 0o755),
            ("documentation/index.html".into(), html.as_bytes(), 0o644),
        ],
    )?;
    eprintln!(
        "xtask: packaged {} (FMI 3.0, {} variables, instantiation token {})",
        path.display(),
        summary.value_references.len(),
        summary.instantiation_token
    );
    Ok(path)
}

/// Writes a zip of `entries` (name, bytes, Unix mode), deflated with fixed timestamps, through
/// a temporary file renamed into place.
fn write_archive(path: &Path, entries: [(String, &[u8], u32); 3]) -> Result<()> {
    let tmp = path.with_extension("fmu.tmp");
    let file =
        fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    let mut zip = ZipWriter::new(file);
    let opts = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    for (name, data, mode) in entries {
        zip.start_file(name.as_str(), opts.unix_permissions(mode))
            .with_context(|| format!("{}: cannot add {name}", path.display()))?;
        zip.write_all(data)
            .with_context(|| format!("{}: cannot write {name}", path.display()))?;
    }
    zip.finish()
        .with_context(|| format!("cannot finish {}", path.display()))?;
    fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
}

/// Packages one FMU; returns the `.fmu` path and its model description.
fn package_one(so: &Path, out_dir: &Path) -> Result<(PathBuf, ModelDescription)> {
    // SAFETY: loading our own freshly built FMU library runs no code but its (empty) static
    // initialisers; it is linked with -z nodelete, so unloading is a no-op.
    let lib = unsafe { libloading::Library::new(so) }
        .with_context(|| format!("cannot load {}", so.display()))?;
    let xml = exported_text(&lib, b"fmi2rs_model_description", so)?;
    let html = exported_text(&lib, b"fmi2rs_documentation", so)?;
    drop(lib);

    let md = ModelDescription::from_xml(&xml)
        .with_context(|| format!("the model description exported by {}", so.display()))?;
    let problems = md.validate();
    if !problems.is_empty() {
        let list: Vec<String> = problems
            .iter()
            .map(|p| format!("{:?}: {}", p.severity, p.message))
            .collect();
        // Our own FMUs must be clean: a warning an importer would print fails packaging.
        bail!(
            "the model description of {} has {} problem(s) ({} errors):\n  {}",
            so.display(),
            list.len(),
            problems
                .iter()
                .filter(|p| p.severity == Severity::Error)
                .count(),
            list.join("\n  ")
        );
    }
    if md.guid != md.content_guid() {
        bail!("the GUID of {} is not its content GUID", so.display());
    }
    let id = md
        .co_simulation
        .as_ref()
        .map(|c| c.model_identifier.clone())
        .context("the model description has no CoSimulation element")?;
    let binary = fs::read(so).with_context(|| format!("cannot read {}", so.display()))?;

    let path = out_dir.join(format!("{id}.fmu"));
    write_archive(
        &path,
        [
            ("modelDescription.xml".into(), xml.as_bytes(), 0o644),
            (format!("binaries/linux64/{id}.so"), &binary, 0o755),
            ("documentation/index.html".into(), html.as_bytes(), 0o644),
        ],
    )?;
    eprintln!(
        "xtask: packaged {} ({} variables, GUID {})",
        path.display(),
        md.model_variables.len(),
        md.guid
    );
    Ok((path, md))
}
