//! The C names of the parameters mean what the FMU's names mean: a C program generated from
//! the parameter table sets each field of `FsicParams` by its name to a value out of range and
//! must get that parameter's code and a text naming it, and reads each default by its name,
//! which must be the FMU's start value. A field wired to another parameter of the maths fails
//! here, whatever the two defaults are.

mod support;

use std::fmt::Write;
use std::process::Command;

use fsic::{ControllerParams, ParamSet};
use param_table::{Field, Value};

/// The C program: one block per parameter, in the table's order.
fn source() -> String {
    let mut c = String::from(
        "#include <math.h>\n#include <stdalign.h>\n#include <stdio.h>\n#include \"fsic.h\"\n\
         static alignas(16) unsigned char memory[8192];\n\
         int main(void) {\n    FsicParams d, p;\n    if (fsic_params_default(&d) != FSIC_OK) return 2;\n",
    );
    for param in ControllerParams::TABLE {
        let name = param.name;
        let (bad, default) = match param.field {
            Field::Real { .. } => (
                "NAN",
                format!("printf(\"default {name} %.17g\\n\", d.{name});"),
            ),
            Field::Integer { .. } => (
                "99",
                format!("printf(\"default {name} %d\\n\", (int)d.{name});"),
            ),
            Field::Boolean { .. } => (
                "2",
                format!("printf(\"default {name} %d\\n\", (int)d.{name});"),
            ),
        };
        writeln!(
            c,
            "    p = d; p.{name} = {bad};\n    {{ int32_t code = fsic_init(memory, &p); \
             printf(\"refused {name} %d %s\\n\", (int)code, fsic_error_text(code)); }}\n    {default}"
        )
        .unwrap();
    }
    c.push_str("    return 0;\n}\n");
    c
}

#[test]
fn every_field_is_the_parameter_of_its_name() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("fields.c");
    std::fs::write(&src, source()).unwrap();
    for build in support::BUILDS {
        let exe = dir.path().join(format!("fields_{build:?}"));
        support::compile(std::slice::from_ref(&src), build, &exe);
        let out = String::from_utf8(support::run(&mut Command::new(&exe)).stdout).unwrap();
        let mut checked = 0;
        for (i, param) in ControllerParams::TABLE.iter().enumerate() {
            let name = param.name;
            let refused = out
                .lines()
                .find_map(|l| l.strip_prefix(&format!("refused {name} ")))
                .unwrap_or_else(|| panic!("{build:?}: no refusal of {name}"));
            let (code, text) = refused.split_once(' ').unwrap();
            assert_eq!(
                code.parse::<i32>().unwrap(),
                fsic_c::FSIC_E_PARAM - i as i32,
                "{build:?}: {name} refused as another parameter: {text}"
            );
            assert!(
                text.starts_with(&format!("{name} is out of range")),
                "{text}"
            );
            let default = out
                .lines()
                .find_map(|l| l.strip_prefix(&format!("default {name} ")))
                .unwrap();
            let want = match param.default_value() {
                Value::Real(x) => x,
                Value::Integer(x) => f64::from(x),
                Value::Boolean(x) => f64::from(u8::from(x)),
            };
            assert_eq!(
                default.parse::<f64>().unwrap().to_bits(),
                want.to_bits(),
                "{build:?}: default of {name}"
            );
            checked += 1;
        }
        assert_eq!(checked, 18);
    }
}
