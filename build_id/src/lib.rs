//! The build id of a maths crate, computed by its build script: the crate version plus the
//! first 16 hex digits of a SHA-256 over the crate's `Cargo.toml` and every file under `src/`
//! (relative path and content, in sorted path order).
//!
//! Why: the paper and the benches link the maths crates for analysis and co-simulate the
//! packaged `.fmu` files, whose binaries were built from the same maths crates. The id is
//! compiled into the maths crate (`BUILD_ID`) and written by each FMU into `generationTool`,
//! so a consumer can refuse an `.fmu` that came from other maths than the ones it links. It
//! is a build script helper only: it reads files and emits `cargo:` lines, nothing else.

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
    let id = compute(&dir, &version)?;
    println!("cargo:rerun-if-changed=Cargo.toml");
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rustc-env={name}={id}");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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
