//! Computes the build id the plant FMU must carry, `PLANT_BUILD_ID`: the id of the plant crate
//! (`plant/`, crate `joint`) from its sources, as its own build script computes it. Both crates
//! take the workspace's version (`version.workspace = true`), so this crate's version is the
//! plant's.
fn main() {
    let manifest =
        std::path::PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let version = std::env::var("CARGO_PKG_VERSION").unwrap_or_default();
    if let Err(e) = build_id::emit_of("PLANT_BUILD_ID", &manifest.join("../plant"), &version) {
        println!("cargo:warning=cannot compute the plant's build id: {e}");
        std::process::exit(1);
    }
}
