//! Compiles the C shim that turns the FMU's printf-style, C-variadic logger call into a plain
//! call with a formatted message: stable Rust cannot define a variadic function.

fn main() {
    println!("cargo:rerun-if-changed=src/logger_shim.c");
    cc::Build::new()
        .file("src/logger_shim.c")
        .warnings(true)
        .extra_warnings(true)
        .compile("fmi_import_logger_shim");
}
