use super::*;

fn same(a: Option<f64>, b: Option<f64>) -> bool {
    a.map(f64::to_bits) == b.map(f64::to_bits)
}

#[test]
fn the_three_special_values_read_as_spelt_by_the_schema() {
    assert_eq!(parse_double("INF"), Some(f64::INFINITY));
    assert_eq!(parse_double("-INF"), Some(f64::NEG_INFINITY));
    assert!(parse_double("NaN").is_some_and(f64::is_nan));
    assert_eq!(parse_double(" INF\t"), Some(f64::INFINITY));
    assert!(parse_double("\nNaN ").is_some_and(f64::is_nan));
}

#[test]
fn other_spellings_of_infinity_and_nan_are_refused() {
    for text in [
        "+INF",
        "inf",
        "-inf",
        "+inf",
        "Inf",
        "iNf",
        "infinity",
        "Infinity",
        "INFINITY",
        "-infinity",
        "+Infinity",
        "nan",
        "NAN",
        "nAn",
        "-NaN",
        "+NaN",
        "-nan",
        "- INF",
        "IN F",
        "INFx",
        "NaN0",
    ] {
        assert_eq!(parse_double(text), None, "{text:?}");
    }
}

#[test]
fn numerals_read_as_their_nearest_double() {
    for (text, value) in [
        ("0", 0.0),
        ("-0", -0.0),
        ("+0", 0.0),
        ("1", 1.0),
        ("+1", 1.0),
        ("-1.5", -1.5),
        ("2.", 2.0),
        (".5", 0.5),
        ("-.5", -0.5),
        ("00012", 12.0),
        ("1e5", 1e5),
        ("1E5", 1e5),
        ("1e+05", 1e5),
        ("1.5E-3", 1.5e-3),
        ("6.02214076e23", 6.02214076e23),
        ("0.15915494309189535", 0.15915494309189535),
        ("5e-324", 5e-324),
        ("1.7976931348623157e308", f64::MAX),
        (" 1 ", 1.0),
        ("\t2\n", 2.0),
        // Beyond the range of f64, IEEE 754 rounding.
        ("1e999", f64::INFINITY),
        ("-1e999", f64::NEG_INFINITY),
        ("1e-999", 0.0),
    ] {
        assert!(same(parse_double(text), Some(value)), "{text:?}");
    }
}

#[test]
fn what_is_not_a_numeral_is_refused() {
    for text in [
        "", " ", "+", "-", ".", "+.", "-.e5", "e5", "E5", "1e", "1e+", "1e-", "1e5.0", "1.5.5",
        "1,5", "1 2", "1_000", "0x10", "1d5", "1f", "١", "&#48;", "true", "1e5e5", "--1", "+-1",
    ] {
        assert_eq!(parse_double(text), None, "{text:?}");
    }
}

/// The rule of the SSP reader before this crate: the three special spellings, else Rust's
/// parser on a text without letters other than `e` and `E` (Rust's numerals are xs:double's,
/// its other spellings all contain other letters).
fn letters_rule(text: &str) -> Option<f64> {
    match text.trim() {
        "INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        t if t
            .chars()
            .any(|c| c.is_ascii_alphabetic() && c != 'e' && c != 'E') =>
        {
            None
        }
        t => t.parse().ok(),
    }
}

/// Every text of up to `len` characters from `alphabet`.
fn texts(alphabet: &[char], len: usize) -> Vec<String> {
    let mut all = vec![String::new()];
    let mut last = vec![String::new()];
    for _ in 0..len {
        last = last
            .iter()
            .flat_map(|t| alphabet.iter().map(move |c| format!("{t}{c}")))
            .collect();
        all.extend(last.iter().cloned());
    }
    all
}

#[test]
fn the_grammar_accepts_exactly_rusts_numerals() {
    let wide = [
        '0', '1', '.', 'e', 'E', '+', '-', ' ', 'I', 'N', 'F', 'a', 'i', 'n', 'f', 'x',
    ];
    let numeric = ['0', '7', '.', 'e', 'E', '+', '-'];
    let mut checked = 0;
    for text in texts(&wide, 4).iter().chain(&texts(&numeric, 6)) {
        assert!(
            same(parse_double(text), letters_rule(text)),
            "{text:?}: {:?} against {:?}",
            parse_double(text),
            letters_rule(text)
        );
        checked += 1;
    }
    assert!(checked > 100_000, "{checked}");
}

#[test]
fn booleans_are_true_false_one_or_zero() {
    for (text, value) in [
        ("true", true),
        ("1", true),
        (" true ", true),
        ("false", false),
        ("0", false),
        ("\n0\t", false),
    ] {
        assert_eq!(parse_boolean(text), Some(value), "{text:?}");
    }
    for text in ["", "TRUE", "True", "yes", "no", "01", "00", "t", "1.0"] {
        assert_eq!(parse_boolean(text), None, "{text:?}");
    }
}

#[test]
fn date_time_forms() {
    for ok in [
        "2024-05-01T12:00:00Z",
        "2024-05-01T12:00:00",
        "2024-05-01T12:00:00.123456+01:00",
        "2024-02-29T00:00:00-14:00",
        "2000-02-29T23:59:59Z",
        "1999-12-31T24:00:00Z",
        "-0044-03-15T12:00:00Z",
        "12024-01-01T00:00:00Z",
    ] {
        assert!(is_date_time(ok), "{ok}");
    }
    for bad in [
        "",
        "2024-05-01",
        "2024-05-01 12:00:00",
        "24-05-01T12:00:00Z",
        "2024-13-01T12:00:00Z",
        "2024-00-01T12:00:00Z",
        "2023-02-29T12:00:00Z",
        "1900-02-29T12:00:00Z",
        "2024-04-31T12:00:00Z",
        "2024-05-01T25:00:00Z",
        "2024-05-01T24:00:01Z",
        "2024-05-01T12:60:00Z",
        "2024-05-01T12:00:60Z",
        "2024-05-01T12:00:00.Z",
        "2024-05-01T12:00:00+15:00",
        "2024-05-01T12:00:00+1:00",
        "2024-05-01T12:00:00ZZ",
        "0000-01-01T00:00:00Z",
        "02024-01-01T00:00:00Z",
        "2024-05-01T12:00:00 ",
        "2024-5-01T12:00:00Z",
    ] {
        assert!(!is_date_time(bad), "{bad}");
    }
}
