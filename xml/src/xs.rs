//! Values of XML Schema's built-in types as both schemas use them, read by the lexical spaces
//! of XML Schema 1.0 (Part 2: Datatypes, second edition), the version the FMI 2.0 and SSP 1.0
//! schemas are written in and schema checkers (libxml2, and through it fmpy) implement.
//!
//! **Whitespace.** These types have the facet `whiteSpace="collapse"`: a schema checker strips
//! leading and trailing whitespace before it reads the value, so `" 1.5 "` is a double and
//! `"1 5"` is not. The readers here strip with [`str::trim`], which takes Unicode whitespace
//! (a no-break space too), not only XML's four characters: that is what both readers of this
//! project have always done, and refusing values they accept is not this crate's call.
//!
//! **xs:double** ([`parse_double`]) is a decimal numeral with an optional sign, optional
//! fraction and optional exponent (`1`, `-1.5`, `+.5`, `2.`, `1e-7`, `6.02E+23`), or one of the
//! three special values spelt exactly `INF`, `-INF` and `NaN`. XML Schema 1.1 added `+INF`;
//! 1.0 does not have it, so neither does this reader. Rust's own `f64` parser also takes `inf`,
//! `infinity` and `nan` in any case and with any sign: those are refused. The value of a
//! numeral is the nearest `f64` (Rust's parser, correctly rounded), a magnitude beyond the
//! range of `f64` becoming an infinity or a zero of its sign, as IEEE 754 rounds.
//!
//! **xs:boolean** ([`parse_boolean`]) is `true`, `false`, `1` or `0`.
//!
//! **xs:dateTime** ([`is_date_time`]) is checked, not converted: nothing here computes with
//! dates.

/// The value of an `xs:double` text, `None` for a text that is not one.
pub fn parse_double(text: &str) -> Option<f64> {
    match text.trim() {
        "INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        numeral if is_double_numeral(numeral) => numeral.parse().ok(),
        _ => None,
    }
}

/// `(+|-)? (digits (. digits?)? | . digits) ((e|E) (+|-)? digits)?`
fn is_double_numeral(text: &str) -> bool {
    let b = text.as_bytes();
    let digits_from = |i: usize| b[i..].iter().take_while(|c| c.is_ascii_digit()).count();
    let mut i = usize::from(matches!(b.first(), Some(b'+' | b'-')));
    let whole = digits_from(i);
    i += whole;
    let mut fraction = 0;
    if b.get(i) == Some(&b'.') {
        fraction = digits_from(i + 1);
        i += 1 + fraction;
    }
    if whole == 0 && fraction == 0 {
        return false;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        i += 1;
        i += usize::from(matches!(b.get(i), Some(b'+' | b'-')));
        let exponent = digits_from(i);
        if exponent == 0 {
            return false;
        }
        i += exponent;
    }
    i == b.len()
}

/// The value of an `xs:boolean` text, `None` for a text that is not one.
pub fn parse_boolean(text: &str) -> Option<bool> {
    match text.trim() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

/// Whether `s` is an `xs:dateTime`: `-?YYYY-MM-DDThh:mm:ss(.s+)?(Z|(+|-)hh:mm)?` with the ranges
/// of XML Schema (a year of more than four digits has no leading zero, year 0000 does not
/// exist, `24:00:00` is the only hour 24, time zones within ±14:00). Unlike the readers above,
/// this takes the text as it stands: no whitespace around it.
pub fn is_date_time(s: &str) -> bool {
    let s = s.strip_prefix('-').unwrap_or(s);
    let year_len = s.bytes().take_while(u8::is_ascii_digit).count();
    let (year, rest) = s.split_at(year_len);
    if year.len() < 4
        || (year.len() > 4 && year.starts_with('0'))
        || year.bytes().all(|b| b == b'0')
    {
        return false;
    }
    let b = rest.as_bytes();
    if b.len() < 15 {
        return false;
    }
    let two = |i: usize| -> Option<u32> {
        let (h, l) = (b[i], b[i + 1]);
        (h.is_ascii_digit() && l.is_ascii_digit())
            .then(|| u32::from(h - b'0') * 10 + u32::from(l - b'0'))
    };
    let separators = [(0, b'-'), (3, b'-'), (6, b'T'), (9, b':'), (12, b':')];
    if separators.iter().any(|&(i, c)| b[i] != c) {
        return false;
    }
    let (Some(month), Some(day), Some(hour), Some(minute), Some(second)) =
        (two(1), two(4), two(7), two(10), two(13))
    else {
        return false;
    };
    let mut i = 15;
    let mut fraction_is_zero = true;
    if b.get(i) == Some(&b'.') {
        let digits = b[i + 1..].iter().take_while(|c| c.is_ascii_digit()).count();
        if digits == 0 {
            return false;
        }
        fraction_is_zero = b[i + 1..i + 1 + digits].iter().all(|&c| c == b'0');
        i += 1 + digits;
    }
    match b.get(i) {
        None => {}
        Some(b'Z') if i + 1 == b.len() => {}
        Some(b'+' | b'-') if i + 6 == b.len() && b[i + 3] == b':' => {
            let (Some(tz_hour), Some(tz_minute)) = (two(i + 1), two(i + 4)) else {
                return false;
            };
            if tz_minute > 59 || tz_hour > 14 || (tz_hour == 14 && tz_minute != 0) {
                return false;
            }
        }
        _ => return false,
    }
    // The year only matters for February; its last four digits decide leap years.
    let year_mod_400: u32 = year[year.len() - 4..].parse::<u32>().unwrap_or(1) % 400;
    let leap = year_mod_400 % 4 == 0 && (year_mod_400 % 100 != 0 || year_mod_400 == 0);
    let days = match month {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        2 if leap => 29,
        2 => 28,
        _ => return false,
    };
    let end_of_day = hour == 24 && minute == 0 && second == 0 && fraction_is_zero;
    (1..=days).contains(&day) && (hour < 24 || end_of_day) && minute < 60 && second < 60
}

#[cfg(test)]
mod tests;
