//! Number and list formatting for the report's prose and tables: significant digits, ranges
//! of `J`, lists in words.

use fsic::analysis::StabilityRange;

/// `x` rounded to `n` significant digits (at least 1): `sig(1234.4, 2)` is "1200", and a
/// value that rounds up to the next power of ten keeps `n` digits (`sig(9.96, 2)` is "10").
pub fn sig(x: f64, n: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let n = n.max(1) as i32;
    let exponent = |v: f64| v.abs().log10().floor() as i32;
    let round_at = |digits: i32| {
        let scale = 10f64.powi(digits);
        (x * scale).round() / scale
    };
    let mut digits = n - 1 - exponent(x);
    let rounded = round_at(digits);
    if rounded != 0.0 && exponent(rounded) > exponent(x) {
        digits -= 1;
    }
    if digits >= 0 {
        format!("{:.*}", digits as usize, round_at(digits))
    } else {
        format!("{:.0}", round_at(digits))
    }
}

pub(super) fn range_text(r: &StabilityRange, digits: usize) -> String {
    match (r.lower, r.upper) {
        (None, None) => "all J".into(),
        (Some(l), None) => format!("> {}", sig(l, digits)),
        (None, Some(u)) => format!("< {}", sig(u, digits)),
        (Some(l), Some(u)) => format!("{} .. {}", sig(l, digits), sig(u, digits)),
    }
}

/// `"a, b and c"`.
pub(super) fn list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// `max |x - 1|` over the values, 0 for none.
pub(super) fn max_dev(values: impl Iterator<Item = f64>) -> f64 {
    values.map(|x| (x - 1.0).abs()).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(sig(0.010853, 4), "0.01085");
        assert_eq!(sig(56.18, 3), "56.2");
        assert_eq!(sig(1234.4, 2), "1200");
        assert_eq!(sig(324.4, 2), "320");
        assert_eq!(sig(-1250.0, 2), "-1300");
        assert_eq!(sig(9.96, 2), "10");
        assert_eq!(sig(0.0996, 2), "0.10");
        assert_eq!(sig(99.5, 3), "99.5");
        assert_eq!(sig(0.0, 3), "0");
    }

    #[test]
    fn range_texts() {
        let r = |lower, upper| StabilityRange { lower, upper };
        assert_eq!(range_text(&r(None, None), 3), "all J");
        assert_eq!(range_text(&r(Some(0.05136), None), 3), "> 0.0514");
        assert_eq!(range_text(&r(None, Some(56.18)), 3), "< 56.2");
        assert_eq!(
            range_text(&r(Some(0.0607), Some(54.77)), 4),
            "0.06070 .. 54.77"
        );
    }
}
