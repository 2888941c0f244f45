//! The FMU's binary as a loaded library: `dlopen`, the function table resolved from it, and
//! the two text queries an importer makes before any instance exists. Kept apart from the
//! archive and model-description checks of [`crate::fmu`] so that those hold no `unsafe`.

use std::ffi::{c_char, CStr};
use std::path::Path;

use libloading::Library;

use crate::ffi::{self, Functions};

/// Loads the binary at `path`; the error text follows the chain of causes (dlerror's own
/// words are in the source, libloading's text is generic), with a hint to preload libpython
/// when the binary expects it (PythonFMU).
pub(crate) fn open(path: &Path) -> Result<Library, String> {
    // SAFETY: loading a shared library runs its initialisers; an FMU binary is trusted code
    // by the nature of co-simulation (the same trust fmpy and every importer give).
    let library = unsafe { Library::new(path) };
    library.map_err(|e| {
        let mut message = e.to_string();
        let mut cause = std::error::Error::source(&e);
        while let Some(c) = cause {
            message = format!("{message}: {c}");
            cause = c.source();
        }
        if message.contains("undefined symbol: Py") || message.contains("undefined symbol: _Py") {
            message.push_str(
                " (the binary expects libpython in the process: run with LD_PRELOAD set to the \
                 interpreter's libpython3.x.so)",
            );
        }
        message
    })
}

/// Looks up the fmi2 function table in `library`.
pub(crate) fn resolve(library: &Library) -> ffi::Resolution {
    // SAFETY: the library is the binary of an FMI 2.0 FMU (its model description says so); its
    // fmi2* symbols have the standard's signatures.
    unsafe { Functions::resolve(library) }
}

/// What fmi2GetTypesPlatform and fmi2GetVersion return.
pub(crate) fn types_platform_and_version(functions: &Functions) -> (String, String) {
    // SAFETY: both functions take no argument and return a static string (or NULL).
    let platform = unsafe { (functions.get_types_platform)() };
    // SAFETY: as above.
    let version = unsafe { (functions.get_version)() };
    (c_text(platform), c_text(version))
}

fn c_text(ptr: *const c_char) -> String {
    if ptr.is_null() {
        return String::new();
    }
    // SAFETY: a non-NULL pointer from the FMU is a NUL-terminated static string.
    unsafe { CStr::from_ptr(ptr) }
        .to_string_lossy()
        .into_owned()
}
