//! Where `unsafe` may be written. On the export side it is confined to the FMI 2.0 C surface
//! of `fmi_export` (`fmi_export/src/fmi2/`), and there to the files listed in
//! [`SURFACE_UNSAFE`] (the `export_fmi2!` macro included): every module of the version-free
//! core, every other file of the surface, and `fmi2_types` forbid it with a module-level
//! `#![forbid(unsafe_code)]`, the crate root denies it and allows it for the `fmi2` module
//! alone, and every `unsafe` block or `unsafe impl` in the listed files says why it is sound
//! in a `// SAFETY:` comment right above it. The FMU crates hold no `unsafe` of their own:
//! their C functions come from the macro invocation. The controller's C library `fsic_c` has
//! its `unsafe` in one module, `ffi.rs` (the crate root denies it and allows it for that module
//! alone, every other module forbids it), and the maths crates under it (`fsic`, `param_table`)
//! forbid it. The counting allocator of the no-allocation tests (`alloc_count`) documents each
//! of its `unsafe` blocks.
//!
//! On the import side it is confined to the four FFI modules of `fmi_import` (`ffi`,
//! `library`, `instance`, `log`): its crate root denies it and allows it for those alone, every
//! other module forbids it, and every block says why it is sound. The engine (`cosim`) and the
//! measurements (`measure`) forbid it at their roots and write none; the command line
//! (`harness`) holds only its signal handlers' (`interrupt.rs`), under the same rules.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// Every `.rs` file under `dir`, recursively, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    assert!(!out.is_empty(), "no Rust files in {}", dir.display());
    out
}

/// The code of a line without its `//` comment (string literals holding `//` do not occur in
/// the files checked).
fn code(line: &str) -> &str {
    line.find("//").map_or(line, |i| &line[..i])
}

/// Whether `text` holds the word `unsafe`.
fn has_unsafe_word(text: &str) -> bool {
    text.match_indices("unsafe").any(|(i, _)| {
        let before = text[..i].chars().next_back();
        let after = text[i + "unsafe".len()..].chars().next();
        let ident = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
        !ident(before) && !ident(after)
    })
}

/// Lines (1-based) whose code holds the word `unsafe`.
fn unsafe_lines(source: &str) -> Vec<usize> {
    source
        .lines()
        .enumerate()
        .filter(|(_, l)| has_unsafe_word(code(l)))
        .map(|(i, _)| i + 1)
        .collect()
}

/// The files of the FMI 2.0 surface that may hold `unsafe` code; every other file of the
/// export layer forbids it.
const SURFACE_UNSAFE: [&str; 5] = [
    "fmi2/export.rs",
    "fmi2/ffi.rs",
    "fmi2/logger.rs",
    "fmi2/raw.rs",
    "fmi2/state.rs",
];

/// The path of `file` below the export layer's `src/`, with forward slashes.
fn export_name(file: &Path) -> String {
    file.strip_prefix(root().join("fmi_export/src"))
        .unwrap()
        .to_string_lossy()
        .replace('\\', "/")
}

#[test]
fn the_core_forbids_unsafe_code_and_lets_only_the_fmi2_surface_have_it() {
    let mut checked = 0;
    for file in rust_files(&root().join("fmi_export/src")) {
        let name = export_name(&file);
        if name.starts_with("fmi2/") {
            continue;
        }
        let text = std::fs::read_to_string(&file).unwrap();
        if name == "lib.rs" {
            assert!(text.contains("\n#![deny(unsafe_code)]\n"), "lib.rs");
            assert_eq!(
                text.matches("#[allow(unsafe_code)]").count(),
                1,
                "lib.rs allows unsafe code for one module"
            );
            assert!(
                text.contains("#[allow(unsafe_code)]\npub mod fmi2;"),
                "lib.rs allows unsafe code for the fmi2 surface only"
            );
        } else {
            assert!(
                text.lines().any(|l| l == "#![forbid(unsafe_code)]"),
                "{name} lacks #![forbid(unsafe_code)]"
            );
        }
        assert_eq!(unsafe_lines(&text), Vec::<usize>::new(), "unsafe in {name}");
        checked += 1;
    }
    assert!(checked >= 12, "only {checked} core modules checked");
    // fmi2_types names `unsafe extern "C" fn` types, and holds no unsafe code.
    let types = std::fs::read_to_string(root().join("fmi2_types/src/lib.rs")).unwrap();
    assert!(types.lines().any(|l| l == "#![forbid(unsafe_code)]"));
}

#[test]
fn inside_the_fmi2_surface_only_the_named_files_have_unsafe_code() {
    let mut safe = 0;
    let mut with_unsafe = Vec::new();
    for file in rust_files(&root().join("fmi_export/src/fmi2")) {
        let name = export_name(&file);
        let text = std::fs::read_to_string(&file).unwrap();
        if SURFACE_UNSAFE.contains(&name.as_str()) {
            assert_ne!(
                unsafe_lines(&text),
                Vec::<usize>::new(),
                "{name} holds no unsafe code: make it forbid unsafe and drop it from the list"
            );
            with_unsafe.push(name);
            continue;
        }
        if name == "fmi2/mod.rs" {
            // The module root cannot forbid what its children need; it denies unsafe
            // operations outside blocks and undocumented blocks for all of them.
            assert!(
                text.contains(
                    "\n#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]\n"
                ),
                "fmi2/mod.rs"
            );
        } else {
            assert!(
                text.lines().any(|l| l == "#![forbid(unsafe_code)]"),
                "{name} lacks #![forbid(unsafe_code)]"
            );
        }
        assert_eq!(unsafe_lines(&text), Vec::<usize>::new(), "unsafe in {name}");
        safe += 1;
    }
    with_unsafe.sort();
    assert_eq!(with_unsafe, SURFACE_UNSAFE, "every listed file exists");
    assert!(safe >= 6, "only {safe} safe surface modules checked");
}

/// The `unsafe` blocks and impls of `file`, each of which must have a `// SAFETY:` comment in
/// the comment lines right above it.
fn documented_unsafe_blocks(file: &Path) -> usize {
    let text = std::fs::read_to_string(file).unwrap();
    let name = file
        .strip_prefix(root())
        .unwrap_or(file)
        .display()
        .to_string();
    let lines: Vec<&str> = text.lines().collect();
    let mut blocks = 0;
    for (i, line) in lines.iter().enumerate() {
        let c = code(line);
        let opens = c.contains("unsafe {") || c.contains("unsafe impl");
        if !opens {
            continue;
        }
        blocks += 1;
        // The comment lines directly above; one of them starts the SAFETY comment.
        let documented = lines[..i]
            .iter()
            .rev()
            .take_while(|l| l.trim_start().starts_with("//"))
            .any(|l| l.trim_start().starts_with("// SAFETY:"));
        assert!(
            documented,
            "{name}:{}: `{}` has no // SAFETY: comment above it",
            i + 1,
            line.trim()
        );
    }
    blocks
}

#[test]
fn every_unsafe_block_on_the_export_side_has_a_safety_comment() {
    let blocks: usize = SURFACE_UNSAFE
        .iter()
        .map(|name| documented_unsafe_blocks(&root().join("fmi_export/src").join(name)))
        .sum();
    assert!(
        blocks > 50,
        "only {blocks} unsafe blocks found: is the check broken?"
    );
}

/// The import side's FFI modules: the only files of `fmi_import` that may hold `unsafe`.
const IMPORT_FFI: [&str; 4] = ["ffi.rs", "instance.rs", "library.rs", "log.rs"];

#[test]
fn unsafe_on_the_import_side_is_in_the_ffi_modules_of_fmi_import_only() {
    let src = root().join("fmi_import/src");
    let mut checked = 0;
    for file in rust_files(&src) {
        let name = file
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let text = std::fs::read_to_string(&file).unwrap();
        if IMPORT_FFI.contains(&name.as_str()) {
            continue;
        }
        if name == "lib.rs" {
            assert!(
                text.contains("\n#![deny(unsafe_code)]\n"),
                "fmi_import lib.rs"
            );
            assert_eq!(
                text.matches("#[allow(unsafe_code)]").count(),
                IMPORT_FFI.len(),
                "fmi_import allows unsafe code for its FFI modules only"
            );
            for module in IMPORT_FFI {
                let module = module.trim_end_matches(".rs");
                assert!(
                    text.contains(&format!("#[allow(unsafe_code)]\nmod {module};"))
                        || text.contains(&format!("#[allow(unsafe_code)]\npub mod {module};")),
                    "fmi_import lib.rs allows unsafe code for {module}"
                );
            }
        } else {
            assert!(
                text.lines().any(|l| l == "#![forbid(unsafe_code)]"),
                "fmi_import/src/{name} lacks #![forbid(unsafe_code)]"
            );
        }
        assert_eq!(
            unsafe_lines(&text),
            Vec::<usize>::new(),
            "unsafe in fmi_import/src/{name}"
        );
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} modules checked");
    let blocks: usize = IMPORT_FFI
        .iter()
        .map(|m| documented_unsafe_blocks(&src.join(m)))
        .sum();
    assert!(
        blocks > 40,
        "only {blocks} unsafe blocks found in the import side's FFI modules"
    );
}

#[test]
fn the_engine_the_measurements_and_the_command_line_hold_no_unsafe_but_the_signal_handlers() {
    for krate in ["cosim", "measure"] {
        let lib = std::fs::read_to_string(root().join(krate).join("src/lib.rs")).unwrap();
        assert!(
            lib.lines().any(|l| l == "#![forbid(unsafe_code)]"),
            "{krate} forbids unsafe code at its root"
        );
        for file in rust_files(&root().join(krate).join("src")) {
            let text = std::fs::read_to_string(&file).unwrap();
            assert_eq!(
                unsafe_lines(&text),
                Vec::<usize>::new(),
                "unsafe in {}",
                file.display()
            );
        }
    }
    let src = root().join("harness/src");
    let main = std::fs::read_to_string(src.join("main.rs")).unwrap();
    assert!(
        main.contains("\n#![deny(unsafe_code)]\n"),
        "harness main.rs"
    );
    assert_eq!(main.matches("#[allow(unsafe_code)]").count(), 1);
    assert!(main.contains("#[allow(unsafe_code)]\nmod interrupt;"));
    for file in rust_files(&src) {
        let name = file
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let text = std::fs::read_to_string(&file).unwrap();
        if name == "interrupt.rs" {
            assert!(documented_unsafe_blocks(&file) >= 2, "the handlers' blocks");
            continue;
        }
        if name != "main.rs" {
            assert!(
                text.lines().any(|l| l == "#![forbid(unsafe_code)]"),
                "harness/src/{name} lacks #![forbid(unsafe_code)]"
            );
        }
        assert_eq!(
            unsafe_lines(&text),
            Vec::<usize>::new(),
            "unsafe in harness/src/{name}"
        );
    }
}

#[test]
fn the_fmu_crates_have_no_unsafe_code_but_the_export_macro() {
    for krate in ["fmu", "plant_fmu"] {
        let src = root().join(krate).join("src");
        let mut invocations = 0;
        for file in rust_files(&src) {
            let text = std::fs::read_to_string(&file).unwrap();
            assert_eq!(
                unsafe_lines(&text),
                Vec::<usize>::new(),
                "unsafe in {}",
                file.display()
            );
            invocations += text
                .lines()
                .filter(|l| {
                    code(l)
                        .trim_start()
                        .starts_with("fmi_export::export_fmi2!(")
                })
                .count();
        }
        assert_eq!(invocations, 1, "{krate}: one export_fmi2! invocation");
    }
}

#[test]
fn the_c_library_has_unsafe_code_in_its_ffi_module_only() {
    let src = root().join("fsic_c/src");
    let mut safe = 0;
    for file in rust_files(&src) {
        let name = file
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        let text = std::fs::read_to_string(&file).unwrap();
        match name.as_str() {
            "ffi.rs" => {
                assert!(
                    text.contains(
                        "\n#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]\n"
                    ),
                    "ffi.rs denies unsafe operations outside blocks and undocumented blocks"
                );
                assert_ne!(unsafe_lines(&text), Vec::<usize>::new(), "ffi.rs");
                assert!(documented_unsafe_blocks(&file) >= 10);
            }
            "lib.rs" => {
                assert!(text.contains("\n#![deny(unsafe_code)]\n"), "lib.rs");
                assert_eq!(text.matches("#[allow(unsafe_code)]").count(), 1, "lib.rs");
                assert!(
                    text.contains("#[allow(unsafe_code)]\npub mod ffi;"),
                    "lib.rs allows unsafe code for the ffi module only"
                );
                assert_eq!(unsafe_lines(&text), Vec::<usize>::new(), "unsafe in lib.rs");
                safe += 1;
            }
            _ => {
                assert!(
                    text.lines().any(|l| l == "#![forbid(unsafe_code)]"),
                    "fsic_c/src/{name} lacks #![forbid(unsafe_code)]"
                );
                assert_eq!(unsafe_lines(&text), Vec::<usize>::new(), "unsafe in {name}");
                safe += 1;
            }
        }
    }
    assert!(safe >= 4, "only {safe} safe modules of fsic_c checked");
}

#[test]
fn the_counting_allocator_documents_its_unsafe_code() {
    let text = std::fs::read_to_string(root().join("alloc_count/src/lib.rs")).unwrap();
    assert!(
        text.contains("\n#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]\n")
    );
    assert_eq!(
        documented_unsafe_blocks(&root().join("alloc_count/src/lib.rs")),
        5
    );
}

#[test]
fn the_controller_maths_forbids_unsafe_code() {
    for krate in ["control", "param_table"] {
        let src = root().join(krate).join("src");
        let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
        assert!(
            lib.lines().any(|l| l == "#![forbid(unsafe_code)]"),
            "{krate}/src/lib.rs lacks #![forbid(unsafe_code)]"
        );
        for file in rust_files(&src) {
            let text = std::fs::read_to_string(&file).unwrap();
            assert_eq!(
                unsafe_lines(&text),
                Vec::<usize>::new(),
                "unsafe in {}",
                file.display()
            );
        }
    }
}

#[test]
fn the_scanner_sees_unsafe() {
    assert_eq!(
        unsafe_lines("let x = 1;\nunsafe { f() }\n// unsafe\n"),
        vec![2]
    );
    assert!(has_unsafe_word("pub unsafe fn f()"));
    assert!(!has_unsafe_word("unsafe_code"));
    assert!(!has_unsafe_word("not_unsafe"));
}
