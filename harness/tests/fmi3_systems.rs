//! Systems of FMI 3.0 FMUs run by `harness run`: every connectable type between two
//! Feedthrough Reference FMUs, arrays sized by structural parameters between two StateSpace
//! ones (a column per element), FMI 2.0 meeting FMI 3.0 (Real and Float32 with a warning),
//! and the refusals, each naming what was wrong.

mod support;

use std::path::Path;

use support::{harness, reference_fmu, stderr};

/// Writes `name.toml` in `dir` and runs it; returns the output and the CSV (empty on failure).
fn run(dir: &Path, name: &str, toml: &str) -> (std::process::Output, String) {
    let file = format!("{name}.toml");
    std::fs::write(dir.join(&file), toml).unwrap();
    let csv = format!("{name}.csv");
    let o = harness(&["run", &file, "--output", &csv], dir, &[]);
    let text = std::fs::read_to_string(dir.join(&csv)).unwrap_or_default();
    (o, text)
}

fn last_row(csv: &str) -> Vec<(String, String)> {
    let mut lines = csv.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|h| h.trim_matches('"').to_string())
        .collect();
    let last: Vec<String> = lines
        .last()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    header.into_iter().zip(last).collect()
}

/// The Feedthrough outputs and inputs of each connectable type, with the value `a` is given.
const TYPES: [(&str, &str, &str, &str); 13] = [
    (
        "Float32_continuous_output",
        "Float32_continuous_input",
        "0.1",
        "0.1",
    ),
    (
        "Float64_continuous_output",
        "Float64_continuous_input",
        "1.5",
        "1.5",
    ),
    ("Int8_output", "Int8_input", "-100", "-100"),
    ("UInt8_output", "UInt8_input", "200", "200"),
    ("Int16_output", "Int16_input", "-30000", "-30000"),
    ("UInt16_output", "UInt16_input", "60000", "60000"),
    ("Int32_output", "Int32_input", "-2000000000", "-2000000000"),
    ("UInt32_output", "UInt32_input", "4000000000", "4000000000"),
    (
        "Int64_output",
        "Int64_input",
        "-9000000000000000001",
        "-9000000000000000001",
    ),
    (
        "UInt64_output",
        "UInt64_input",
        "9000000000000000001",
        "9000000000000000001",
    ),
    ("Boolean_output", "Boolean_input", "true", "1"),
    (
        "String_output",
        "String_input",
        "\"two words\"",
        "two words",
    ),
    (
        "Enumeration_output",
        "Enumeration_input",
        "\"Option 2\"",
        "2",
    ),
];

fn feedthrough_pair(parameters: &str, connections: &str, record: &str) -> String {
    let fmu = reference_fmu("Feedthrough");
    format!(
        "[experiment]\nstop = 0.2\nstep = 0.1\n\n[[fmu]]\nname = \"a\"\npath = \"{}\"\n\
         [fmu.parameters]\n{parameters}\n[[fmu]]\nname = \"b\"\npath = \"{}\"\n\n{connections}\n\
         [record]\nvariables = [{record}]\n",
        fmu.display(),
        fmu.display()
    )
}

#[test]
fn every_connectable_type_passes_between_two_fmi3_fmus() {
    let dir = tempfile::tempdir().unwrap();
    let parameters: String = TYPES
        .iter()
        .map(|(_, input, value, _)| format!("{input} = {value}\n"))
        .collect();
    let connections: String = TYPES
        .iter()
        .map(|(output, input, _, _)| {
            format!("[[connection]]\nfrom = \"a.{output}\"\nto = \"b.{input}\"\n")
        })
        .collect();
    let record: Vec<String> = TYPES
        .iter()
        .map(|(output, _, _, _)| format!("\"b.{output}\""))
        .collect();
    let (o, csv) = run(
        dir.path(),
        "all",
        &feedthrough_pair(&parameters, &connections, &record.join(", ")),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let row = last_row(&csv);
    assert_eq!(row[0], ("time".to_string(), "0.2".to_string()));
    for ((output, _, _, expected), (name, value)) in TYPES.iter().zip(&row[1..]) {
        assert_eq!(name, &format!("b.{output}"));
        assert_eq!(value, expected, "{output}");
    }
}

#[test]
fn values_that_do_not_fit_their_fmi3_type_are_refused_naming_instance_variable_and_value() {
    let dir = tempfile::tempdir().unwrap();
    for (parameter, message) in [
        (
            "Int8_input = 300",
            "a.Int8_input: 300 is out of the Int8 range [-128, 127]",
        ),
        (
            "Int32_input = 1.5",
            "a.Int32_input: expected an integer for a Int32 variable, found 1.5",
        ),
        (
            "UInt64_input = -1",
            "a.UInt64_input: -1 is out of the UInt64 range",
        ),
        (
            "Float32_continuous_input = 1e39",
            "a.Float32_continuous_input: 1e+39 is out of the Float32 range",
        ),
        (
            "Enumeration_input = \"Option 3\"",
            "a.Enumeration_input: \"Option 3\" is not an item of Enumeration Option",
        ),
        (
            "Boolean_input = [true]",
            "a.Boolean_input: expected one value for a Boolean variable, found a list of 1",
        ),
        (
            "Binary_input = \"00\"",
            "a.Binary_input: a Binary variable is not set by a system",
        ),
    ] {
        let (o, _) = run(
            dir.path(),
            "bad",
            &feedthrough_pair(parameter, "", "\"a.Int8_output\""),
        );
        assert!(!o.status.success(), "{parameter}");
        assert!(stderr(&o).contains(message), "{parameter}: {}", stderr(&o));
    }
}

#[test]
fn fmi3_connections_of_other_types_binaries_and_transforms_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    for (connection, message) in [
        (
            "from = \"a.Int8_output\"\nto = \"b.Int16_input\"",
            "connection a.Int8_output -> b.Int16_input: type mismatch, a.Int8_output is Int8 but \
             b.Int16_input is Int16",
        ),
        (
            "from = \"a.Float32_continuous_output\"\nto = \"b.Float64_continuous_input\"",
            "type mismatch, a.Float32_continuous_output is Float32 but \
             b.Float64_continuous_input is Float64",
        ),
        (
            "from = \"a.Binary_output\"\nto = \"b.Binary_input\"",
            "a.Binary_output is Binary and b.Binary_input is Binary: Binary variables cannot \
             be connected",
        ),
        (
            "from = \"a.Int32_output\"\nto = \"b.Int32_input\"\nfactor = 2.0",
            "factor and offset apply to connections of floating-point scalars only (Real, \
             Float32, Float64), a.Int32_output is Int32",
        ),
    ] {
        let (o, _) = run(
            dir.path(),
            "bad",
            &feedthrough_pair(
                "",
                &format!("[[connection]]\n{connection}\n"),
                "\"b.Int8_output\"",
            ),
        );
        assert!(!o.status.success(), "{connection}");
        assert!(stderr(&o).contains(message), "{connection}: {}", stderr(&o));
    }
    // A transformation of a Float32 connection is applied in f64 and rounded to Float32.
    let (o, csv) = run(
        dir.path(),
        "scaled",
        &feedthrough_pair(
            "Float32_continuous_input = 0.5",
            "[[connection]]\nfrom = \"a.Float32_continuous_output\"\n\
             to = \"b.Float32_continuous_input\"\nfactor = 3.0\noffset = 0.25\n",
            "\"b.Float32_continuous_output\"",
        ),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(last_row(&csv)[1].1, "1.75");
}

/// Two StateSpace FMUs (m = n = r = 3 at their start values): `a.y` (Float64[3]) drives
/// `b.u`; `A` (Float64[3,3]) is set as a list; the arrays are a column per element.
#[test]
fn arrays_sized_by_structural_parameters_connect_set_and_record_per_element() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = reference_fmu("StateSpace");
    // D = I and A = B = C = 0 with x0 = 0: y = u, so b.y = a.y = a.u.
    let zeros = "[0, 0, 0, 0, 0, 0, 0, 0, 0]";
    let b_params = format!("A = {zeros}\nB = {zeros}\nC = {zeros}");
    let system = |a_params: &str, record: &str| {
        format!(
            "[experiment]\nstop = 0.1\nstep = 0.1\n\n[[fmu]]\nname = \"a\"\npath = \"{f}\"\n\
             [fmu.parameters]\n{a_params}\n\n[[fmu]]\nname = \"b\"\npath = \"{f}\"\n\
             [fmu.parameters]\n{b_params}\n\n[[connection]]\nfrom = \"a.y\"\nto = \"b.u\"\n\n[record]\nvariables = [{record}]\n",
            f = fmu.display()
        )
    };
    let params = format!(
        "u = [0.5, -2.0, 4.0]\nA = {zeros}\nB = {zeros}\nC = [[0, 0, 0], [0, 0, 0], [0, 0, 0]]"
    );
    let (o, csv) = run(dir.path(), "ss", &system(&params, "\"b.y\", \"a.u\""));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        csv.lines().next().unwrap(),
        "\"time\",\"b.y[1]\",\"b.y[2]\",\"b.y[3]\",\"a.u[1]\",\"a.u[2]\",\"a.u[3]\""
    );
    assert_eq!(csv.lines().last().unwrap(), "0.1,0.5,-2.0,4.0,0.5,-2.0,4.0");
    // On the command line an array's values are separated by spaces.
    let o = harness(
        &[
            "run",
            "ss.toml",
            "--set",
            "a.u=1 -1 0.25",
            "--output",
            "set.csv",
        ],
        dir.path(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.path().join("set.csv")).unwrap();
    assert_eq!(
        text.lines().last().unwrap(),
        "0.1,1.0,-1.0,0.25,1.0,-1.0,0.25"
    );
    for (params, message) in [
        (
            "u = [1.0, 2.0]",
            "a.u: expected 3 values for a Float64[3] variable, found 2",
        ),
        (
            "u = 1.0",
            "a.u: expected a list of 3 values for a Float64[3] variable, found 1.0",
        ),
        (
            "A = [1, 2, 3]",
            "a.A: expected 9 values for a Float64[3,3] variable, found 3",
        ),
        (
            "u = [1.0, true, 3.0]",
            "a.u: element 2: expected a number for a Float64[3] variable, found true",
        ),
        ("m = 2", "a.m: cannot be set: it is a structural parameter"),
    ] {
        let (o, _) = run(dir.path(), "bad", &system(params, "\"b.y\""));
        assert!(!o.status.success(), "{params}");
        assert!(stderr(&o).contains(message), "{params}: {}", stderr(&o));
    }
}

/// An FMI 2.0 FMU's Real output (the test FMU's `y`) drives FMI 3.0 inputs: a Float64 as it
/// is, a Float32 rounded with a warning on stderr; an Int32 input is refused naming both.
#[test]
fn fmi2_reals_meet_fmi3_float64_and_float32_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    support::fake_fmu(dir.path(), "two");
    let fmu = reference_fmu("Feedthrough");
    let system = |to: &str| {
        format!(
            "[experiment]\nstop = 0.2\nstep = 0.1\n\n[[fmu]]\nname = \"two\"\npath = \"two.fmu\"\n\n\
             [[fmu]]\nname = \"f\"\npath = \"{}\"\n\n[[connection]]\nfrom = \"two.y\"\n\
             to = \"f.{to}\"\n\n[record]\nvariables = [\"two.y\", \"f.Float32_continuous_output\", \
             \"f.Float64_continuous_output\"]\n",
            fmu.display()
        )
    };
    let (o, csv) = run(dir.path(), "f64", &system("Float64_continuous_input"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("rounded"), "{}", stderr(&o));
    let row = last_row(&csv);
    assert_eq!(row[1].1, row[3].1);
    let (o, csv) = run(dir.path(), "f32", &system("Float32_continuous_input"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "connection two.y -> f.Float32_continuous_input: two.y is Real and \
             f.Float32_continuous_input is Float32: the Real values are rounded to Float32"
        ),
        "{}",
        stderr(&o)
    );
    let row = last_row(&csv);
    let y: f64 = row[1].1.parse().unwrap();
    let rounded: f32 = row[2].1.parse().unwrap();
    assert_eq!(rounded, y as f32, "{row:?}");
    let (o, _) = run(dir.path(), "i32", &system("Int32_input"));
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("type mismatch, two.y is Real but f.Int32_input is Int32"),
        "{}",
        stderr(&o)
    );
}

/// The C FMI 3.0 test FMU recorded without a record list: every output of a type a result
/// holds, its Float32[3] array `v` a column per element.
#[test]
fn the_default_records_of_an_fmi3_fmu_hold_its_arrays_per_element() {
    let dir = tempfile::tempdir().unwrap();
    support::fake_fmu3(dir.path(), "three", &[]);
    let (o, csv) = run(
        dir.path(),
        "all",
        "[experiment]\nstop = 0.2\nstep = 0.1\n\n[[fmu]]\nname = \"f\"\npath = \"three.fmu\"\n",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        csv.lines().next().unwrap(),
        "\"time\",\"f.y\",\"f.x\",\"f.v[1]\",\"f.v[2]\",\"f.v[3]\",\"f.positive\",\"f.n\""
    );
    assert_eq!(csv.lines().count(), 4);
}
