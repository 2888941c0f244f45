//! The generated block of docs/paper.md is what the current code computes: the runs the block needs
//! ([`Config::readme`]) are made again on the packaged FMUs and the block rendered from them
//! must equal the one in `docs/paper.md`. After a change that moves a number, `cargo xtask paper`
//! rewrites the block.
//!
//! The FMUs are looked up in `$FSIC_FMU_DIR` (set by `cargo xtask test`), else in
//! `<workspace>/target/fmu`.

use std::path::PathBuf;

use paper::Config;

#[test]
fn the_readme_block_is_what_the_code_computes() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let fmu_dir = std::env::var_os("FSIC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/fmu"));
    assert!(
        fmu_dir.join("joint_plant.fmu").is_file(),
        "no packaged FMUs in {}: run `cargo xtask package` first",
        fmu_dir.display()
    );
    let out = tempfile::TempDir::new().unwrap();
    let config = Config::readme();
    let results = paper::run(&config, &fmu_dir, out.path()).unwrap();
    let expected = paper::readme::block(&config, &results).unwrap();
    let readme = std::fs::read_to_string(root.join("docs/paper.md")).unwrap();
    let found = paper::readme::extract(&readme).expect("docs/paper.md has the paper block");
    assert!(
        found == expected,
        "docs/paper.md's generated block is stale: run `cargo xtask paper`.\n--- docs/paper.md:\n{found}\n--- computed:\n{expected}"
    );
}
