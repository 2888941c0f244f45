//! Computes the crate's build id (version plus a hash of its source), compiled in as `BUILD_ID`.
fn main() {
    if let Err(e) = build_id::emit("BUILD_ID") {
        println!("cargo:warning=cannot compute the build id: {e}");
        std::process::exit(1);
    }
}
