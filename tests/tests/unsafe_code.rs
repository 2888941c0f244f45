//! Where `unsafe` may be written. On the export side it is confined to the C modules of
//! `fmi_export` ([`C_MODULES`]: the C mechanics both surfaces share in `fmi_export/src/c/`, the
//! FMI 2.0 surface in `fmi_export/src/fmi2/` and the FMI 3.0 surface in `fmi_export/src/fmi3/`),
//! and there to the files listed in [`SURFACE_UNSAFE`] (the export macros included): every
//! module of the version-free core, every other file of those modules, `fmi2_types` and
//! `fmi3_types` forbid it with a module-level `#![forbid(unsafe_code)]`, the crate root denies
//! it and allows it for the C modules alone, and every `unsafe` block or `unsafe impl` in the
//! listed files says why it is sound in a `// SAFETY:` comment right above it. The FMU crates
//! hold no `unsafe` of their own: their C functions come from the macro invocations. The
//! controller's C library `fsic_c` has its `unsafe` in one module, `ffi.rs` (the crate root
//! denies it and allows it for that module alone, every other module forbids it), and the
//! maths crates under it (`fsic`, `param_table`) forbid it. The counting allocator of the
//! no-allocation tests (`alloc_count`) documents each of its `unsafe` blocks.
//!
//! On the import side it is confined to the six FFI modules of `fmi_import` (`ffi`, `ffi3`,
//! `library`, `instance`, `instance3`, `log`): its crate root denies it and allows it for those
//! alone, every other module forbids it, and every block says why it is sound. The engine
//! (`cosim`) and the measurements (`measure`) forbid it and write none; the command line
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

/// The modules of the export layer that may hold `unsafe` code, below `fmi_export/src/`.
const C_MODULES: [&str; 3] = ["c", "fmi2", "fmi3"];

/// The files of the C modules that may hold `unsafe` code; every other file of the export
/// layer forbids it.
const SURFACE_UNSAFE: [&str; 8] = [
    "c/forward.rs",
    "c/raw.rs",
    "c/state.rs",
    "fmi2/ffi.rs",
    "fmi2/logger.rs",
    "fmi3/ffi.rs",
    "fmi3/logger.rs",
    "fmi3/unsupported.rs",
];

/// The C module a file below `fmi_export/src/` belongs to, if any.
fn c_module(name: &str) -> Option<&'static str> {
    C_MODULES
        .into_iter()
        .find(|m| name.starts_with(&format!("{m}/")))
}

/// The path of `file` below the export layer's `src/`, with forward slashes.
fn export_name(file: &Path) -> String {
    file.strip_prefix(root().join("fmi_export/src"))
        .unwrap()
        .to_string_lossy()
        .replace('\\', "/")
}

#[test]
fn the_core_forbids_unsafe_code_and_lets_only_the_c_modules_have_it() {
    let mut checked = 0;
    for file in rust_files(&root().join("fmi_export/src")) {
        let name = export_name(&file);
        if c_module(&name).is_some() {
            continue;
        }
        let text = std::fs::read_to_string(&file).unwrap();
        if name == "lib.rs" {
            assert!(text.contains("\n#![deny(unsafe_code)]\n"), "lib.rs");
            assert_eq!(
                text.matches("#[allow(unsafe_code)]").count(),
                C_MODULES.len(),
                "lib.rs allows unsafe code for the C modules only"
            );
            for module in C_MODULES {
                assert!(
                    text.contains(&format!("#[allow(unsafe_code)]\npub mod {module};")),
                    "lib.rs does not allow unsafe code for {module}"
                );
            }
        } else {
            assert!(
                text.lines().any(|l| l == "#![forbid(unsafe_code)]"),
                "{name} lacks #![forbid(unsafe_code)]"
            );
        }
        assert_eq!(unsafe_lines(&text), Vec::<usize>::new(), "unsafe in {name}");
        checked += 1;
    }
    assert!(checked >= 13, "only {checked} core modules checked");
    // The types crates name `unsafe extern "C" fn` types, and hold no unsafe code.
    for krate in ["fmi2_types", "fmi3_types"] {
        let types = std::fs::read_to_string(root().join(krate).join("src/lib.rs")).unwrap();
        assert!(
            types.lines().any(|l| l == "#![forbid(unsafe_code)]"),
            "{krate}"
        );
    }
}

#[test]
fn inside_the_c_modules_only_the_named_files_have_unsafe_code() {
    let mut safe = 0;
    let mut with_unsafe = Vec::new();
    let files = C_MODULES
        .into_iter()
        .flat_map(|m| rust_files(&root().join("fmi_export/src").join(m)));
    for file in files {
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
        if c_module(&name).is_some_and(|m| name == format!("{m}/mod.rs")) {
            // A module root cannot forbid what its children need; it denies unsafe operations
            // outside blocks and undocumented blocks for all of them.
            assert!(
                text.contains(
                    "\n#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]\n"
                ),
                "{name}"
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
    assert!(safe >= 12, "only {safe} safe surface modules checked");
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
const IMPORT_FFI: [&str; 6] = [
    "ffi.rs",
    "ffi3.rs",
    "instance.rs",
    "instance3.rs",
    "library.rs",
    "log.rs",
];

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
fn the_engine_and_the_measurements_hold_no_unsafe_and_the_command_line_one_module() {
    for krate in ["cosim", "measure"] {
        let lib = std::fs::read_to_string(root().join(krate).join("src/lib.rs")).unwrap();
        assert!(
            lib.lines().any(|l| l == "#![forbid(unsafe_code)]"),
            "{krate} forbids unsafe code at its root"
        );
        for file in rust_files(&root().join(krate).join("src")) {
            let text = std::fs::read_to_string(&file).unwrap();
            assert!(!text.contains("allow(unsafe_code)"), "{}", file.display());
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
fn the_fmu_crates_have_no_unsafe_code_but_the_export_macros() {
    for krate in ["fmu", "plant_fmu"] {
        let src = root().join(krate).join("src");
        let mut invocations = [0; 2];
        for file in rust_files(&src) {
            let text = std::fs::read_to_string(&file).unwrap();
            assert_eq!(
                unsafe_lines(&text),
                Vec::<usize>::new(),
                "unsafe in {}",
                file.display()
            );
            for (count, name) in invocations.iter_mut().zip(["export_fmi2", "export_fmi3"]) {
                *count += text
                    .lines()
                    .filter(|l| {
                        code(l)
                            .trim_start()
                            .starts_with(&format!("fmi_export::{name}!("))
                    })
                    .count();
            }
        }
        assert_eq!(
            invocations,
            [1, 1],
            "{krate}: one export_fmi2! and one export_fmi3! invocation"
        );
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
