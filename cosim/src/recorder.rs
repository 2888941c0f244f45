//! Results as CSV, streamed: each row is laid out in a buffer of 64 KiB as soon as it is known
//! and the buffer goes to disk whenever it is full, so memory does not grow with simulated
//! time and the rows written before a failure survive it.
//!
//! The layout is the one fmpy writes and reads (`fmpy.util.write_csv` / `read_csv`): a header
//! of double-quoted names starting with `"time"`, then comma-separated values. Reals are
//! written in the shortest text that parses back to the same `f64`, in Python's `repr` style
//! (`0.001`, `1e-05`, `1e+16`), so a value round-trips exactly, a file compares textually with
//! one fmpy wrote from the same numbers, and two runs give byte-identical files. Booleans are
//! written as `1`/`0` (fmpy's `read_csv` parses every field as a number).

use std::fs::File;
use std::io::Write;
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

/// Bytes of laid-out rows held before they are handed to the writer in one call.
const BUFFER: usize = 64 * 1024;

/// A CSV result file being written.
///
/// Rows are laid out straight into one byte buffer, each value formatted in place after the
/// previous one, and the buffer goes to the writer in one `write_all` once it holds
/// [`BUFFER`] bytes: no copy of a row or a value on the way, and no allocation once the buffer
/// has grown to [`BUFFER`] plus the longest row. What is held is written when the recorder is
/// flushed or dropped, so the rows before a failure reach the file.
pub struct CsvRecorder<W: Write> {
    sink: W,
    file: String,
    columns: usize,
    /// Rows laid out and not yet written.
    buffer: Vec<u8>,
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
        let mut recorder = CsvRecorder {
            sink,
            file,
            columns: names.len(),
            buffer: Vec::with_capacity(BUFFER + 32 * (names.len() + 1)),
        };
        // The header is always quoted, as fmpy writes it; data fields are quoted only when
        // they need it (as the csv crate's `QuoteStyle::Necessary`), so numbers stay bare.
        let out = &mut recorder.buffer;
        for (i, name) in std::iter::once("time")
            .chain(names.iter().map(String::as_str))
            .enumerate()
        {
            if i > 0 {
                out.push(b',');
            }
            out.push(b'"');
            out.extend_from_slice(name.replace('"', "\"\"").as_bytes());
            out.push(b'"');
        }
        out.push(b'\n');
        recorder.write_out()?;
        Ok(recorder)
    }

    /// Appends one row: the time and one value per column, laid out in the buffer.
    pub fn write_row(&mut self, time: f64, values: &[Cell<'_>]) -> Result<(), RecordError> {
        self.write_cells(time, values.iter().copied())
    }

    /// [`CsvRecorder::write_row`] from cells made as the row is laid out.
    pub fn write_cells<'a>(
        &mut self,
        time: f64,
        values: impl ExactSizeIterator<Item = Cell<'a>>,
    ) -> Result<(), RecordError> {
        if values.len() != self.columns {
            return Err(RecordError::RowLength {
                file: self.file.clone(),
                found: values.len(),
                expected: self.columns,
            });
        }
        let out = &mut self.buffer;
        put_real(time, out);
        for value in values {
            out.push(b',');
            match value {
                Cell::Real(v) => put_real(v, out),
                Cell::Real32(v) => put_real32(v, out),
                Cell::Integer(v) => put_integer(v, out),
                Cell::Unsigned(v) => put_unsigned(v, out),
                Cell::Boolean(v) => out.push(if v { b'1' } else { b'0' }),
                Cell::Text(s) => put_text_field(s, out),
            }
        }
        out.push(b'\n');
        if out.len() >= BUFFER {
            self.write_out()?;
        }
        Ok(())
    }

    /// Hands the laid-out rows to the writer.
    fn write_out(&mut self) -> Result<(), RecordError> {
        let written = self.sink.write_all(&self.buffer);
        self.buffer.clear();
        written.map_err(|source| RecordError::Io {
            file: self.file.clone(),
            source,
        })
    }

    /// Writes everything laid out so far and flushes the writer.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        self.write_out()?;
        self.sink.flush().map_err(|source| RecordError::Io {
            file: self.file.clone(),
            source,
        })
    }
}

impl<W: Write> Drop for CsvRecorder<W> {
    fn drop(&mut self) {
        // As a BufWriter's drop: the rows laid out reach the writer, an error is not seen.
        if !self.buffer.is_empty() {
            let _ = self.sink.write_all(&self.buffer);
        }
    }
}

/// Text being laid out: the recorder's bytes, or a `String` (for [`repr`] and the `Num`
/// displays). Only ASCII is ever put.
trait Out {
    fn put(&mut self, bytes: &[u8]);
    fn put_byte(&mut self, b: u8);
    /// The shortest round-trip text of the finite, non-negative `v`, in zmij's layout (which
    /// is ryu's, and positional in `[1e-4, 1e16)`).
    fn put_shortest(&mut self, v: f64);
}

impl Out for Vec<u8> {
    #[inline]
    fn put(&mut self, bytes: &[u8]) {
        self.extend_from_slice(bytes);
    }
    #[inline]
    fn put_byte(&mut self, b: u8) {
        self.push(b);
    }
    #[inline]
    fn put_shortest(&mut self, v: f64) {
        self.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
    }
}

impl Out for String {
    fn put(&mut self, bytes: &[u8]) {
        self.extend(bytes.iter().map(|&b| char::from(b)));
    }
    fn put_byte(&mut self, b: u8) {
        self.push(char::from(b));
    }
    fn put_shortest(&mut self, v: f64) {
        self.push_str(zmij::Buffer::new().format_finite(v));
    }
}

/// Writes `v` in decimal, as `{v}` does.
fn put_integer(v: i64, out: &mut Vec<u8>) {
    if v < 0 {
        out.push(b'-');
    }
    put_unsigned(v.unsigned_abs(), out);
}

/// Writes `n` in decimal, as `{n}` does.
fn put_unsigned(mut n: u64, out: &mut Vec<u8>) {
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
    out.extend_from_slice(&digits[i..]);
}

/// A text field as the csv crate writes it with `QuoteStyle::Necessary`: in double quotes
/// (doubled inside) when it holds a comma, a double quote, CR or LF; bare otherwise.
fn put_text_field(s: &str, out: &mut Vec<u8>) {
    if s.bytes().any(|b| matches!(b, b',' | b'"' | b'\r' | b'\n')) {
        out.push(b'"');
        for b in s.bytes() {
            if b == b'"' {
                out.push(b'"');
            }
            out.push(b);
        }
        out.push(b'"');
    } else {
        out.extend_from_slice(s.as_bytes());
    }
}

/// Appends the shortest decimal text that parses back to `v`, laid out exactly as Python's
/// `repr(float)`: the digits are the shortest that round-trip, and of several such the one
/// nearest `v` (an exact tie goes to the even digit, as Python's `dtoa` does); positional
/// when the decimal exponent is in `-4..16`, otherwise scientific with a sign and at least
/// two exponent digits (`1e-05`, `1e+16`); `inf`, `-inf`, `nan` for the others.
pub fn format_real(v: f64, out: &mut String) {
    put_real(v, out);
}

/// [`format_real`] into the recorder's bytes.
#[inline]
fn put_real(v: f64, out: &mut impl Out) {
    if !sign_and_specials(v, out) {
        return;
    }
    // zmij gives the shortest round-trip digits (ties to even), in ryu's layout but for the
    // `+` of a positive exponent ("1e+16", "1.5e-7", "0.001", "123.0"). In [1e-4, 1e16) the shortest digits have a decimal
    // exponent in -4..=15, where that positional layout (it is positional for -5..=15) is
    // Python's: the text is written as it is. Elsewhere it is laid out again from its digits.
    let a = v.abs();
    if (1e-4..1e16).contains(&a) {
        out.put_shortest(a);
        return;
    }
    let mut buffer = zmij::Buffer::new();
    let (digits, exponent) = Decimal::parse(buffer.format_finite(a));
    lay_out(digits.as_bytes(), exponent, out);
}

/// The same for an `f32` (as numpy writes a float32): the shortest digits that give back the
/// same `f32`, in the layout of [`format_real`].
pub fn format_real32(v: f32, out: &mut String) {
    put_real32(v, out);
}

fn put_real32(v: f32, out: &mut impl Out) {
    if !sign_and_specials(f64::from(v), out) {
        return;
    }
    // zmij's own layout of an f32 turns scientific earlier than Python's: always laid out
    // again from the digits.
    let mut buffer = zmij::Buffer::new();
    let (digits, exponent) = Decimal::parse(buffer.format_finite(v.abs()));
    lay_out(digits.as_bytes(), exponent, out);
}

/// Writes `nan`, `inf`, `-inf` or `0.0` (with its sign), or the sign of another number;
/// `false` when the number is written already.
#[inline]
fn sign_and_specials(v: f64, out: &mut impl Out) -> bool {
    if v.is_nan() {
        out.put(b"nan");
        return false;
    }
    if v.is_infinite() {
        out.put(if v > 0.0 { b"inf" } else { b"-inf" });
        return false;
    }
    if v.is_sign_negative() {
        out.put_byte(b'-');
    }
    if v == 0.0 {
        out.put(b"0.0");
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

    fn as_bytes(&self) -> &[u8] {
        &self.bytes[..self.len]
    }
}

/// Python's `float_repr_style = 'short'` layout of `digits` x 10^(`exponent` - digits + 1).
fn lay_out(digits: &[u8], exponent: i32, out: &mut impl Out) {
    if digits.is_empty() {
        out.put(b"0.0");
        return;
    }
    if (-4..16).contains(&exponent) {
        if exponent < 0 {
            out.put(b"0.");
            for _ in 0..(-exponent - 1) {
                out.put_byte(b'0');
            }
            out.put(digits);
        } else {
            let point = exponent as usize + 1;
            if digits.len() <= point {
                out.put(digits);
                for _ in digits.len()..point {
                    out.put_byte(b'0');
                }
                out.put(b".0");
            } else {
                out.put(&digits[..point]);
                out.put_byte(b'.');
                out.put(&digits[point..]);
            }
        }
    } else {
        out.put(&digits[..1]);
        if digits.len() > 1 {
            out.put_byte(b'.');
            out.put(&digits[1..]);
        }
        out.put_byte(b'e');
        out.put_byte(if exponent < 0 { b'-' } else { b'+' });
        let e = exponent.unsigned_abs();
        if e >= 100 {
            out.put_byte(b'0' + (e / 100) as u8);
        }
        out.put_byte(b'0' + (e / 10 % 10) as u8);
        out.put_byte(b'0' + (e % 10) as u8);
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
    fn the_row_bytes_hold_the_text_of_format_real() {
        let mut row = Vec::new();
        let mut expected = String::new();
        let mut x = 0.123_456_789_f64;
        for _ in 0..5000 {
            x = (x * 7.123_456_1).fract() * 10f64.powi(((x * 1000.0) as i32 % 40) - 20);
            for v in [x, -x] {
                put_real(v, &mut row);
                row.push(b',');
                format_real(v, &mut expected);
                expected.push(',');
            }
        }
        assert_eq!(String::from_utf8(row).unwrap(), expected);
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
    fn rows_held_in_the_buffer_reach_the_writer_on_drop() {
        let mut buffer = Vec::new();
        {
            let mut rec = CsvRecorder::new(&mut buffer, "mem".into(), &["x".to_string()]).unwrap();
            rec.write_row(0.0, &[Cell::Real(0.25)]).unwrap();
        }
        assert_eq!(
            String::from_utf8(buffer).unwrap(),
            "\"time\",\"x\"\n0.0,0.25\n"
        );
    }

    #[test]
    fn rows_across_many_buffers_are_written_whole_and_in_order() {
        let mut buffer = Vec::new();
        let mut expected = String::from("\"time\",\"a\",\"b\"\n");
        {
            let names = vec!["a".to_string(), "b".to_string()];
            let mut rec = CsvRecorder::new(&mut buffer, "mem".into(), &names).unwrap();
            let mut x = 0.123_456_789_f64;
            for k in 0..20_000u32 {
                x = (x * 7.123_456_1).fract() * 10f64.powi(((x * 1000.0) as i32 % 40) - 20);
                let t = f64::from(k) * 1e-3;
                rec.write_row(t, &[Cell::Real(-x), Cell::Integer(i64::from(k))])
                    .unwrap();
                expected.push_str(&format!("{},{},{k}\n", fmt(t), fmt(-x)));
            }
            rec.flush().unwrap();
        }
        assert!(buffer.len() > 4 * BUFFER);
        assert_eq!(String::from_utf8(buffer).unwrap(), expected);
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
