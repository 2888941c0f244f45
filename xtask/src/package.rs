//! `cargo xtask package`: release build, model description read from the binary, `.fmu` zip,
//! then the SSP archive of the closed loop (`ssp_export`).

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
    // SAFETY: the symbol is emitted by fmi_export::export_fmi2! with exactly this signature.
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
    fs::create_dir_all(&out_dir).with_context(|| format!("cannot create {}", out_dir.display()))?;
    let mut packaged = Vec::new();
    for c in &crates {
        let so = target_dir
            .join("release")
            .join(format!("lib{}.so", c.lib_name));
        packaged.push(package_one(&so, &out_dir)?);
    }
    let archive = crate::ssp_export::export(&out_dir, &packaged)?;
    let mut written: Vec<PathBuf> = packaged.into_iter().map(|(path, _)| path).collect();
    written.push(archive);
    Ok(written)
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
    let tmp = out_dir.join(format!(".{id}.fmu.tmp"));
    let file =
        fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    let mut zip = ZipWriter::new(file);
    let opts = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    let entries: [(String, &[u8], u32); 3] = [
        ("modelDescription.xml".into(), xml.as_bytes(), 0o644),
        (format!("binaries/linux64/{id}.so"), &binary, 0o755),
        ("documentation/index.html".into(), html.as_bytes(), 0o644),
    ];
    for (name, data, mode) in entries {
        zip.start_file(name.as_str(), opts.unix_permissions(mode))
            .with_context(|| format!("{}: cannot add {name}", path.display()))?;
        zip.write_all(data)
            .with_context(|| format!("{}: cannot write {name}", path.display()))?;
    }
    zip.finish()
        .with_context(|| format!("cannot finish {}", path.display()))?;
    fs::rename(&tmp, &path).with_context(|| format!("cannot write {}", path.display()))?;
    eprintln!(
        "xtask: packaged {} ({} variables, GUID {})",
        path.display(),
        md.model_variables.len(),
        md.guid
    );
    Ok((path, md))
}
