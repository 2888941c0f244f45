//! The committed header `include/fsic.h` is the one cbindgen generates from `src/`, so that
//! the C declarations cannot drift from the Rust ones; and its `FsicParams` has one field per
//! controller parameter, named and ordered as the FMU's parameters, of the C type of its kind.
//!
//! After a change of the API: `FSIC_C_WRITE_HEADER=1 cargo test -p fsic_c --test header`
//! writes the header, which is then committed with the change.

use std::path::{Path, PathBuf};

use fsic::{ControllerParams, ParamSet};
use param_table::Field;

fn dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn committed_path() -> PathBuf {
    dir().join("include/fsic.h")
}

fn generated() -> String {
    let config = cbindgen::Config::from_file(dir().join("cbindgen.toml")).unwrap();
    let mut out = Vec::new();
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir().join("src/lib.rs"))
        .generate()
        .expect("cbindgen cannot read src/")
        .write(&mut out);
    String::from_utf8(out).unwrap()
}

#[test]
fn the_committed_header_is_the_generated_one() {
    let generated = generated();
    if std::env::var_os("FSIC_C_WRITE_HEADER").is_some() {
        std::fs::write(committed_path(), &generated).unwrap();
    }
    let committed = std::fs::read_to_string(committed_path()).unwrap();
    if committed != generated {
        let line = committed
            .lines()
            .zip(generated.lines())
            .position(|(a, b)| a != b)
            .map_or(
                committed.lines().count().min(generated.lines().count()),
                |i| i,
            );
        panic!(
            "include/fsic.h differs from the header generated from src/ from line {}: \
             committed {:?}, generated {:?}; regenerate it with \
             FSIC_C_WRITE_HEADER=1 cargo test -p fsic_c --test header",
            line + 1,
            committed.lines().nth(line),
            generated.lines().nth(line)
        );
    }
}

/// `text` without its `/* ... */` comments.
fn without_comments(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(open) = rest.find("/*") {
        out.push_str(&rest[..open]);
        let close = rest[open..].find("*/").expect("an unclosed comment") + open;
        rest = &rest[close + 2..];
    }
    out.push_str(rest);
    out
}

/// The fields of `typedef struct NAME { ... } NAME;` in `header`, as (C type, name).
fn fields(header: &str, name: &str) -> Vec<(String, String)> {
    let start = header
        .find(&format!("typedef struct {name} {{"))
        .unwrap_or_else(|| panic!("no struct {name}"));
    let body = &header[start..];
    let body = without_comments(&body[body.find('{').unwrap() + 1..body.find('}').unwrap()]);
    body.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(|l| {
            let decl = l.strip_suffix(';').unwrap_or_else(|| panic!("{l}"));
            let (ty, field) = decl.rsplit_once(' ').unwrap();
            (ty.trim().to_string(), field.to_string())
        })
        .collect()
}

#[test]
fn fsic_params_has_the_fields_of_the_parameter_table() {
    let header = std::fs::read_to_string(committed_path()).unwrap();
    let want: Vec<(String, String)> = ControllerParams::TABLE
        .iter()
        .map(|p| {
            let ty = match p.field {
                Field::Real { .. } => "double",
                Field::Integer { .. } | Field::Boolean { .. } => "int32_t",
            };
            (ty.to_string(), p.name.to_string())
        })
        .collect();
    assert_eq!(fields(&header, "FsicParams"), want);
    let outputs: Vec<String> = fields(&header, "FsicOutputs")
        .into_iter()
        .map(|(_, name)| name)
        .collect();
    assert_eq!(
        outputs,
        [
            "tau",
            "d_hat",
            "omega_hat",
            "error",
            "u_fb",
            "u_ff",
            "saturated"
        ]
    );
}

#[test]
fn the_header_declares_every_entry_point_and_the_firmware_hook() {
    let header = std::fs::read_to_string(committed_path()).unwrap();
    for decl in [
        "int32_t fsic_params_default(struct FsicParams *p);",
        "size_t fsic_size(void);",
        "size_t fsic_align(void);",
        "int32_t fsic_init(void *mem, const struct FsicParams *p);",
        "const char *fsic_error_text(int32_t code);",
        "int32_t fsic_step(void *ctl, double theta_ref, double theta, struct FsicOutputs *out);",
        "int32_t fsic_retune(void *ctl, const struct FsicParams *p);",
        "int32_t fsic_reset(void *ctl);",
        "const char *fsic_build_id(void);",
        "void fsic_panic(void);",
        "#define FSIC_OK 0",
        "#define FSIC_E_PARAM -100",
    ] {
        assert!(header.contains(decl), "the header lacks `{decl}`");
    }
}
