//! Link flags of an FMU cdylib: importers such as fmpy dlclose the library after every run, and
//! `-z nodelete` keeps the image mapped so that no thread-local destructor or static is ever
//! torn down under a live process.
fn main() {
    println!("cargo:rustc-cdylib-link-arg=-Wl,-z,nodelete");
}
