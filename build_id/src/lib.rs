//! The build id of a maths crate: its format, how a build script computes it, and how a
//! consumer reads it back out of an FMU's `generationTool`.
//!
//! The id is the crate version plus the first 16 hex digits of a SHA-256 over the crate's
//! `Cargo.toml` and every file under `src/` (relative path and content, in sorted path order).
//!
//! Why: the paper and the benches analyse with the maths crates and co-simulate the packaged
//! `.fmu` files, whose binaries were built from the same maths crates. The id is compiled into
//! the maths crate (`BUILD_ID`) and written by each FMU into `generationTool`, so a consumer
//! can refuse an `.fmu` that came from other maths than the ones it analyses with. Writer and
//! reader of that attribute both live here ([`generation_tool`]), so that the crate that reads
//! it needs neither the export layer that writes it nor the maths crate it names: a build
//! script can compute any crate's id from its sources ([`emit_of`]), as the paper's does for
//! the plant, which it only ever runs as an FMU.

#![forbid(unsafe_code)]

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

/// Every file under `dir`, recursively, sorted by path.
fn files(dir: &Path, out: &mut Vec<PathBuf>) -> io::Result<()> {
    for entry in fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            files(&path, out)?;
        } else {
            out.push(path);
        }
    }
    Ok(())
}

/// The id of the crate at `manifest_dir` with version `version`: `"{version}+{hash16}"`.
pub fn compute(manifest_dir: &Path, version: &str) -> io::Result<String> {
    let mut paths = vec![manifest_dir.join("Cargo.toml")];
    files(&manifest_dir.join("src"), &mut paths)?;
    paths.sort();
    let mut hash = Sha256::new();
    for p in &paths {
        let rel = p.strip_prefix(manifest_dir).unwrap_or(p);
        let rel = rel.to_string_lossy().replace('\\', "/");
        hash.update((rel.len() as u64).to_le_bytes());
        hash.update(rel.as_bytes());
        let content = fs::read(p)?;
        hash.update((content.len() as u64).to_le_bytes());
        hash.update(&content);
    }
    let digest = hash.finalize();
    let hex: String = digest[..8].iter().map(|b| format!("{b:02x}")).collect();
    Ok(format!("{version}+{hex}"))
}

/// For a build script: compute the id of the crate being built, export it as the compile-time
/// environment variable `name`, and ask Cargo to rerun when the sources change.
pub fn emit(name: &str) -> io::Result<()> {
    let dir = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    emit_of(name, &dir, &version)
}

/// For a build script: compute the id of the crate at `manifest_dir` (the crate being built or
/// another one) with version `version`, export it as the compile-time environment variable
/// `name`, and ask Cargo to rerun when that crate's sources change.
pub fn emit_of(name: &str, manifest_dir: &Path, version: &str) -> io::Result<()> {
    let id = compute(manifest_dir, version)?;
    println!(
        "cargo:rerun-if-changed={}",
        manifest_dir.join("Cargo.toml").display()
    );
    println!(
        "cargo:rerun-if-changed={}",
        manifest_dir.join("src").display()
    );
    println!("cargo:rustc-env={name}={id}");
    Ok(())
}

/// How an FMU states its maths crate's build id in `generationTool`: the export layer's name
/// and version, then the id, e.g. `fmi2 export layer 0.1.0; maths build 0.1.0+0123456789abcdef`.
pub mod generation_tool {
    /// The start of `generationTool`: the layer that exports the FMU.
    pub const EXPORT_LAYER: &str = "fmi2 export layer";
    /// What separates the export layer's version from the build id.
    pub const BUILD_ID_MARK: &str = "; maths build ";

    /// `generationTool` of an FMU exported by version `layer_version` of the export layer over
    /// the maths build `build_id`.
    pub fn format(layer_version: &str, build_id: &str) -> String {
        format!("{EXPORT_LAYER} {layer_version}{BUILD_ID_MARK}{build_id}")
    }

    /// The maths crate's build id in a `generationTool` written by [`format`], if it is one.
    pub fn build_id_of(generation_tool: &str) -> Option<&str> {
        generation_tool
            .strip_prefix(EXPORT_LAYER)?
            .split_once(BUILD_ID_MARK)
            .map(|(_, id)| id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generation_tool_reads_back_its_build_id() {
        let tool = generation_tool::format("0.1.0", "0.1.0+0123456789abcdef");
        assert_eq!(
            tool,
            "fmi2 export layer 0.1.0; maths build 0.1.0+0123456789abcdef"
        );
        assert_eq!(
            generation_tool::build_id_of(&tool),
            Some("0.1.0+0123456789abcdef")
        );
        assert_eq!(
            generation_tool::build_id_of("fmi2 export layer 0.1.0"),
            None
        );
        assert_eq!(
            generation_tool::build_id_of("another tool; maths build 0.1.0+0123456789abcdef"),
            None,
            "only the export layer's own attribute"
        );
    }

    #[test]
    fn the_id_follows_the_source() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().to_path_buf();
        fs::create_dir_all(dir.join("src/sub")).unwrap();
        fs::write(dir.join("Cargo.toml"), "[package]\n").unwrap();
        fs::write(dir.join("src/lib.rs"), "pub fn f() {}\n").unwrap();
        fs::write(dir.join("src/sub/m.rs"), "x\n").unwrap();
        let a = compute(&dir, "1.2.3").unwrap();
        assert!(
            a.starts_with("1.2.3+") && a.len() == "1.2.3+".len() + 16,
            "{a}"
        );
        assert_eq!(compute(&dir, "1.2.3").unwrap(), a, "deterministic");
        fs::write(dir.join("src/sub/m.rs"), "y\n").unwrap();
        let b = compute(&dir, "1.2.3").unwrap();
        assert_ne!(a, b, "an edit changes the id");
        fs::rename(dir.join("src/sub/m.rs"), dir.join("src/sub/n.rs")).unwrap();
        assert_ne!(
            compute(&dir, "1.2.3").unwrap(),
            b,
            "a rename changes the id"
        );
    }
}
