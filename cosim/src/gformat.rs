//! Numbers as C's `%.16g` writes them, which is what fmpy's `write_csv` writes for each
//! element of an array column (`f'{v:.16g}'`): 16 significant digits, trailing zeros and a
//! trailing point dropped, fixed notation for exponents from -4 to 15, else `d.ddde+XX`.

use std::fmt::Write;

use crate::system::Array;

/// Appends `v` as `%.16g` to `out`, using `scratch` for the digits (no allocation once both
/// have grown).
pub fn format_g16(v: f64, out: &mut String, scratch: &mut String) {
    if v.is_nan() {
        out.push_str("nan");
        return;
    }
    if v.is_infinite() {
        out.push_str(if v > 0.0 { "inf" } else { "-inf" });
        return;
    }
    scratch.clear();
    // 16 significant digits: one before the point, 15 after, and the decimal exponent.
    let _ = write!(scratch, "{v:.15e}");
    let (mantissa, exponent) = scratch.split_once('e').unwrap_or((scratch.as_str(), "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    let (sign, digits) = match mantissa.strip_prefix('-') {
        Some(rest) => ("-", rest),
        None => ("", mantissa),
    };
    // The 16 digits without the point, on the stack.
    let mut buffer = [b'0'; 16];
    for (slot, b) in buffer
        .iter_mut()
        .zip(digits.bytes().filter(u8::is_ascii_digit))
    {
        *slot = b;
    }
    let digits = std::str::from_utf8(&buffer).unwrap_or("0");
    out.push_str(sign);
    if (-4..16).contains(&exponent) {
        if exponent < 0 {
            out.push_str("0.");
            for _ in 0..(-exponent - 1) {
                out.push('0');
            }
            out.push_str(digits.trim_end_matches('0'));
        } else {
            let point = exponent as usize + 1;
            let (int, frac) = digits.split_at(point.min(digits.len()));
            out.push_str(int);
            let frac = frac.trim_end_matches('0');
            if !frac.is_empty() {
                out.push('.');
                out.push_str(frac);
            }
        }
    } else {
        let (first, rest) = digits.split_at(1);
        out.push_str(first);
        let rest = rest.trim_end_matches('0');
        if !rest.is_empty() {
            out.push('.');
            out.push_str(rest);
        }
        let _ = write!(
            out,
            "e{}{:02}",
            if exponent < 0 { '-' } else { '+' },
            exponent.abs()
        );
    }
}

/// An array's elements as `%.16g`, separated by spaces (a Float32 widened as numpy widens
/// it, an integer exactly, a Boolean as 1 or 0). Strings and Binary are never recorded.
pub fn format_array(a: &Array, out: &mut String, scratch: &mut String) {
    fn each<T: Copy>(values: &[T], out: &mut String, scratch: &mut String, f: impl Fn(T) -> f64) {
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                out.push(' ');
            }
            format_g16(f(*v), out, scratch);
        }
    }
    fn ints<T: std::fmt::Display>(values: &[T], out: &mut String) {
        for (i, v) in values.iter().enumerate() {
            if i > 0 {
                out.push(' ');
            }
            let _ = write!(out, "{v}");
        }
    }
    match a {
        Array::Float32(v) => each(v, out, scratch, f64::from),
        Array::Float64(v) => each(v, out, scratch, |x| x),
        Array::Int8(v) => ints(v, out),
        Array::UInt8(v) => ints(v, out),
        Array::Int16(v) => ints(v, out),
        Array::UInt16(v) => ints(v, out),
        Array::Int32(v) => ints(v, out),
        Array::UInt32(v) => ints(v, out),
        Array::Int64(v) => ints(v, out),
        Array::UInt64(v) => ints(v, out),
        Array::Boolean(v) => each(v, out, scratch, |b| f64::from(u8::from(b))),
        Array::String(_) | Array::Binary(_) => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(v: f64) -> String {
        let (mut out, mut scratch) = (String::new(), String::new());
        format_g16(v, &mut out, &mut scratch);
        out
    }

    #[test]
    fn numbers_are_written_as_c_writes_them_with_percent_16g() {
        // Python's f'{v:.16g}' of each.
        assert_eq!(g(1.0), "1");
        assert_eq!(g(0.0), "0");
        assert_eq!(g(-0.0), "-0");
        assert_eq!(g(2.716923932235892), "2.716923932235892");
        assert_eq!(g(0.1), "0.1");
        assert_eq!(g(f64::from(0.1f32)), "0.1000000014901161");
        assert_eq!(g(1.0 / 3.0), "0.3333333333333333");
        assert_eq!(g(1e-5), "1e-05");
        assert_eq!(g(0.0001234), "0.0001234");
        assert_eq!(g(1e16), "1e+16");
        assert_eq!(g(123456789012345.6), "123456789012345.6");
        assert_eq!(g(-2.5e-300), "-2.5e-300");
        assert_eq!(g(f64::NAN), "nan");
        assert_eq!(g(f64::NEG_INFINITY), "-inf");
        let (mut out, mut scratch) = (String::new(), String::new());
        format_array(&Array::Float64(vec![1.0, 2.0, 3.0]), &mut out, &mut scratch);
        assert_eq!(out, "1 2 3");
    }
}
