//! Results as CSV, streamed: one row per communication point goes through a `BufWriter` to
//! disk as soon as it is known, so memory does not grow with simulated time and the rows
//! written before a failure survive it.
//!
//! The layout is the one fmpy writes and reads (`fmpy.util.write_csv` / `read_csv`): a header
//! of double-quoted names starting with `"time"`, then comma-separated values. Reals are
//! written in the shortest text that parses back to the same `f64`, in Python's `repr` style
//! (`0.001`, `1e-05`, `1e+16`), so a value round-trips exactly, a file compares textually with
//! one fmpy wrote from the same numbers, and two runs give byte-identical files. Booleans are
//! written as `1`/`0` (fmpy's `read_csv` parses every field as a number).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// One recorded value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell<'a> {
    /// A Float64 (FMI 2.0's Real).
    Real(f64),
    /// A Float32, in the shortest digits that give back the same `f32`.
    Real32(f32),
    /// A signed integer of any width.
    Integer(i64),
    /// An unsigned integer of any width.
    Unsigned(u64),
    Boolean(bool),
    Text(&'a str),
}

/// Errors writing results.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("{file}: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}: {source}")]
    Csv {
        file: String,
        #[source]
        source: csv::Error,
    },
    #[error("{file}: a row has {found} values, the header has {expected} columns after time")]
    RowLength {
        file: String,
        found: usize,
        expected: usize,
    },
}

/// A CSV result file being written.
pub struct CsvRecorder<W: Write> {
    writer: BufWriter<W>,
    file: String,
    columns: usize,
    /// The row being laid out, written to `writer` in one call.
    line: String,
}

impl CsvRecorder<File> {
    /// Creates (or truncates) `path` and writes the header `"time","<name>",...`.
    pub fn create(path: &Path, names: &[String]) -> Result<Self, RecordError> {
        let file = path.display().to_string();
        let handle = File::create(path).map_err(|source| RecordError::Io {
            file: file.clone(),
            source,
        })?;
        CsvRecorder::new(handle, file, names)
    }
}

impl<W: Write> CsvRecorder<W> {
    /// Wraps `sink` (named `file` in errors) and writes the header.
    pub fn new(sink: W, file: String, names: &[String]) -> Result<Self, RecordError> {
        let mut writer = BufWriter::with_capacity(64 * 1024, sink);
        // The header is always quoted, as fmpy writes it; data fields are quoted only when
        // they need it (as the csv crate's `QuoteStyle::Necessary`), so numbers stay bare.
        let header: Vec<String> = std::iter::once("time")
            .chain(names.iter().map(String::as_str))
            .map(|n| format!("\"{}\"", n.replace('"', "\"\"")))
            .collect();
        writeln!(writer, "{}", header.join(",")).map_err(|source| RecordError::Io {
            file: file.clone(),
            source,
        })?;
        Ok(CsvRecorder {
            writer,
            file,
            columns: names.len(),
            line: String::with_capacity(32 * (names.len() + 1)),
        })
    }

    /// Appends one row: the time and one value per column.
    ///
    /// The row is laid out in a reused buffer and handed to the `BufWriter` whole: no
    /// allocation once the buffer has grown to the longest row.
    pub fn write_row(&mut self, time: f64, values: &[Cell<'_>]) -> Result<(), RecordError> {
        if values.len() != self.columns {
            return Err(RecordError::RowLength {
                file: self.file.clone(),
                found: values.len(),
                expected: self.columns,
            });
        }
        let line = &mut self.line;
        line.clear();
        format_real(time, line);
        for value in values {
            line.push(',');
            match value {
                Cell::Real(v) => format_real(*v, line),
                Cell::Real32(v) => format_real32(*v, line),
                Cell::Integer(v) => format_integer(*v, line),
                Cell::Unsigned(v) => format_unsigned(*v, line),
                Cell::Boolean(v) => line.push(if *v { '1' } else { '0' }),
                Cell::Text(s) => push_text_field(s, line),
            }
        }
        line.push('\n');
        self.writer
            .write_all(line.as_bytes())
            .map_err(|source| RecordError::Io {
                file: self.file.clone(),
                source,
            })
    }

    /// Flushes everything written so far to the sink.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        self.writer.flush().map_err(|source| RecordError::Io {
            file: self.file.clone(),
            source,
        })
    }
}

/// Writes `v` in decimal, as `{v}` does.
fn format_integer(v: i64, out: &mut String) {
    if v < 0 {
        out.push('-');
    }
    format_unsigned(v.unsigned_abs(), out);
}

/// Writes `n` in decimal, as `{n}` does.
fn format_unsigned(mut n: u64, out: &mut String) {
    let mut digits = [0u8; 20];
    let mut i = digits.len();
    loop {
        i -= 1;
        digits[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    for &d in &digits[i..] {
        out.push(d as char);
    }
}

/// A text field as the csv crate writes it with `QuoteStyle::Necessary`: in double quotes
/// (doubled inside) when it holds a comma, a double quote, CR or LF; bare otherwise.
fn push_text_field(s: &str, out: &mut String) {
    if s.bytes().any(|b| matches!(b, b',' | b'"' | b'\r' | b'\n')) {
        out.push('"');
        for c in s.chars() {
            if c == '"' {
                out.push('"');
            }
            out.push(c);
        }
        out.push('"');
    } else {
        out.push_str(s);
    }
}

/// Appends the shortest decimal text that parses back to `v`, laid out exactly as Python's
/// `repr(float)`: the digits are the shortest that round-trip, and of several such the one
/// nearest `v` (an exact tie goes to the even digit, as Python's `dtoa` does); positional
/// when the decimal exponent is in `-4..16`, otherwise scientific with a sign and at least
/// two exponent digits (`1e-05`, `1e+16`); `inf`, `-inf`, `nan` for the others.
pub fn format_real(v: f64, out: &mut String) {
    if !sign_and_specials(v, out) {
        return;
    }
    // ryu gives the shortest round-trip digits (ties to even), in a layout of its own
    // ("1e16", "1.5e-7", "0.001", "123.0").
    let a = v.abs();
    let mut buffer = ryu::Buffer::new();
    let text = buffer.format_finite(a);
    // In [1e-4, 1e16) the shortest digits have a decimal exponent in -4..=15, where ryu's
    // positional layout (it is positional for -5..=15) is Python's: the text is taken as it
    // is. Elsewhere it is laid out again from its digits.
    if (1e-4..1e16).contains(&a) {
        out.push_str(text);
        return;
    }
    let (digits, exponent) = Decimal::parse(text);
    lay_out(digits.as_str(), exponent, out);
}

/// The same for an `f32` (as numpy writes a float32): the shortest digits that give back the
/// same `f32`, in the layout of [`format_real`].
pub fn format_real32(v: f32, out: &mut String) {
    if !sign_and_specials(f64::from(v), out) {
        return;
    }
    // ryu's own layout of an f32 turns scientific earlier than Python's: always laid out
    // again from the digits.
    let mut buffer = ryu::Buffer::new();
    let (digits, exponent) = Decimal::parse(buffer.format_finite(v.abs()));
    lay_out(digits.as_str(), exponent, out);
}

/// Writes `nan`, `inf`, `-inf` or `0.0` (with its sign), or the sign of another number;
/// `false` when the number is written already.
fn sign_and_specials(v: f64, out: &mut String) -> bool {
    if v.is_nan() {
        out.push_str("nan");
        return false;
    }
    if v.is_infinite() {
        out.push_str(if v > 0.0 { "inf" } else { "-inf" });
        return false;
    }
    if v.is_sign_negative() {
        out.push('-');
    }
    if v == 0.0 {
        out.push_str("0.0");
        return false;
    }
    true
}

/// The significant digits of a decimal text (no leading or trailing zeros) and the decimal
/// exponent of the first one.
struct Decimal {
    bytes: [u8; 32],
    len: usize,
}

impl Decimal {
    fn parse(text: &str) -> (Decimal, i32) {
        let (mantissa, exp) = match text.split_once(['e', 'E']) {
            Some((m, e)) => (m, e.parse::<i32>().unwrap_or(0)),
            None => (text, 0),
        };
        let (integer, fraction) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        let mut d = Decimal {
            bytes: [0; 32],
            len: 0,
        };
        let mut leading = 0i32;
        for b in integer.bytes().chain(fraction.bytes()) {
            if d.len == 0 && b == b'0' {
                leading += 1;
                continue;
            }
            if d.len < d.bytes.len() {
                d.bytes[d.len] = b;
                d.len += 1;
            }
        }
        while d.len > 1 && d.bytes[d.len - 1] == b'0' {
            d.len -= 1;
        }
        let exponent = integer.len() as i32 - 1 - leading + exp;
        (d, exponent)
    }

    fn as_str(&self) -> &str {
        // Only ASCII digits are stored.
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or("0")
    }
}

/// Python's `float_repr_style = 'short'` layout of `digits` x 10^(`exponent` - digits + 1).
fn lay_out(digits: &str, exponent: i32, out: &mut String) {
    use std::fmt::Write as _;
    if (-4..16).contains(&exponent) {
        if exponent < 0 {
            out.push_str("0.");
            for _ in 0..(-exponent - 1) {
                out.push('0');
            }
            out.push_str(digits);
        } else {
            let point = exponent as usize + 1;
            if digits.len() <= point {
                out.push_str(digits);
                for _ in digits.len()..point {
                    out.push('0');
                }
                out.push_str(".0");
            } else {
                out.push_str(&digits[..point]);
                out.push('.');
                out.push_str(&digits[point..]);
            }
        }
    } else {
        out.push_str(&digits[..1]);
        if digits.len() > 1 {
            out.push('.');
            out.push_str(&digits[1..]);
        }
        // Writing to a String cannot fail.
        let _ = write!(
            out,
            "e{}{:02}",
            if exponent < 0 { '-' } else { '+' },
            exponent.abs()
        );
    }
}

/// `v` as Python's `repr` writes it ([`format_real`]): the form every number in a message of
/// the harness takes, so that `1e-300` is not printed with 300 digits.
pub fn repr(v: f64) -> String {
    let mut s = String::with_capacity(24);
    format_real(v, &mut s);
    s
}

/// Displays an `f64` as [`repr`] does: `format!("t = {}", Num(t))`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&repr(self.0))
    }
}

/// Displays an `f32` as [`format_real32`] writes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num32(pub f32);

impl std::fmt::Display for Num32 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut s = String::with_capacity(16);
        format_real32(self.0, &mut s);
        f.write_str(&s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmt(v: f64) -> String {
        let mut s = String::new();
        format_real(v, &mut s);
        s
    }

    #[test]
    fn the_edges_of_the_positional_range_are_pythons() {
        let cases = [
            (1e-4, "0.0001"),
            (0.00012, "0.00012"),
            (9.999999999999999e-05, "9.999999999999999e-05"),
            (1.5e-5, "1.5e-05"),
            (9999999999999998.0, "9999999999999998.0"),
            (1e16, "1e+16"),
            (-1e-4, "-0.0001"),
            (123.0, "123.0"),
        ];
        for (v, want) in cases {
            assert_eq!(fmt(v), want, "{v:e}");
        }
    }

    #[test]
    fn reals_are_formatted_like_python_repr() {
        let cases = [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (1.0, "1.0"),
            (100.0, "100.0"),
            (0.1, "0.1"),
            (0.001, "0.001"),
            (0.0001, "0.0001"),
            (1e-5, "1e-05"),
            (1.5e-7, "1.5e-07"),
            (123.456, "123.456"),
            (-2.5, "-2.5"),
            (1e15, "1000000000000000.0"),
            (1e16, "1e+16"),
            (1.2345e300, "1.2345e+300"),
            (5e-324, "5e-324"),
            (0.30000000000000004, "0.30000000000000004"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (f64::NAN, "nan"),
            (1e-300, "1e-300"),
            (123456789012345680.0, "1.2345678901234568e+17"),
            (9999999999999998.0, "9999999999999998.0"),
            (1e-4, "0.0001"),
            (0.00012345, "0.00012345"),
            (-1.5e-5, "-1.5e-05"),
            (f64::MAX, "1.7976931348623157e+308"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
            // Exact ties between two 17-digit candidates: Python keeps the even digit.
            (-(22776896235.0 + 5.0 / 128.0), "-22776896235.039062"),
            (22776896235.0 + 7.0 / 128.0, "22776896235.054688"),
        ];
        for (v, expected) in cases {
            assert_eq!(fmt(v), expected, "formatting {v:e}");
        }
    }

    #[test]
    fn reals_round_trip_exactly() {
        let mut x = 0.123_456_789_f64;
        for _ in 0..2000 {
            x = (x * 7.123_456_1).fract() * 10f64.powi(((x * 1000.0) as i32 % 40) - 20);
            let text = fmt(x);
            assert_eq!(
                text.parse::<f64>().unwrap().to_bits(),
                x.to_bits(),
                "{text}"
            );
        }
    }

    #[test]
    fn header_is_quoted_and_rows_are_bare() {
        let mut buffer = Vec::new();
        {
            let names = vec!["plant.theta".to_string(), "ctl.saturated".to_string()];
            let mut rec = CsvRecorder::new(&mut buffer, "mem".into(), &names).unwrap();
            rec.write_row(0.0, &[Cell::Real(0.5), Cell::Boolean(false)])
                .unwrap();
            rec.write_row(0.001, &[Cell::Real(-1e-9), Cell::Boolean(true)])
                .unwrap();
            rec.flush().unwrap();
        }
        let text = String::from_utf8(buffer).unwrap();
        assert_eq!(
            text,
            "\"time\",\"plant.theta\",\"ctl.saturated\"\n0.0,0.5,0\n0.001,-1e-09,1\n"
        );
    }

    #[test]
    fn row_with_wrong_length_is_refused() {
        let mut buffer = Vec::new();
        let mut rec = CsvRecorder::new(&mut buffer, "mem".into(), &["a".to_string()]).unwrap();
        let err = rec.write_row(0.0, &[]).unwrap_err();
        assert!(matches!(
            err,
            RecordError::RowLength {
                found: 0,
                expected: 1,
                ..
            }
        ));
    }

    #[test]
    fn text_and_integers_are_written() {
        let mut buffer = Vec::new();
        {
            let names = vec!["n".to_string(), "s".to_string()];
            let mut rec = CsvRecorder::new(&mut buffer, "mem".into(), &names).unwrap();
            rec.write_row(1.0, &[Cell::Integer(-3), Cell::Text("a,b")])
                .unwrap();
            rec.flush().unwrap();
        }
        let text = String::from_utf8(buffer).unwrap();
        assert_eq!(text, "\"time\",\"n\",\"s\"\n1.0,-3,\"a,b\"\n");
    }

    #[test]
    fn integers_of_every_width_and_float32_are_written() {
        let mut buffer = Vec::new();
        {
            let names: Vec<String> = ["a", "b", "c", "d", "e"].map(String::from).to_vec();
            let mut rec = CsvRecorder::new(&mut buffer, "mem".into(), &names).unwrap();
            rec.write_row(
                0.5,
                &[
                    Cell::Integer(i64::MIN),
                    Cell::Unsigned(u64::MAX),
                    Cell::Integer(i64::from(i32::MIN)),
                    Cell::Real32(0.1),
                    Cell::Real32(-1e-5),
                ],
            )
            .unwrap();
            rec.flush().unwrap();
        }
        let text = String::from_utf8(buffer).unwrap();
        assert_eq!(
            text.lines().nth(1).unwrap(),
            "0.5,-9223372036854775808,18446744073709551615,-2147483648,0.1,-1e-05"
        );
    }

    #[test]
    fn float32_has_the_shortest_digits_of_an_f32_in_the_layout_of_reals() {
        let fmt32 = |v: f32| {
            let mut s = String::new();
            format_real32(v, &mut s);
            s
        };
        for (v, expected) in [
            (0.1f32, "0.1"),
            (1.0, "1.0"),
            (-0.0, "-0.0"),
            (1e13, "10000000000000.0"),
            (1e16, "1e+16"),
            (3.4028235e38, "3.4028235e+38"),
            (1e-45, "1e-45"),
            (f32::NAN, "nan"),
            (f32::NEG_INFINITY, "-inf"),
            (16777217.0, "16777216.0"),
        ] {
            assert_eq!(fmt32(v), expected, "{v:e}");
        }
        // Every f32 text parses back to the same f32.
        let mut x = 0.123_456_78_f32;
        for _ in 0..2000 {
            x = (x * 7.123_456).fract() * 10f32.powi(((x * 1000.0) as i32 % 30) - 15);
            assert_eq!(fmt32(x).parse::<f32>().unwrap().to_bits(), x.to_bits());
        }
    }
}
