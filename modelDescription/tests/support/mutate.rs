//! Mutations of a valid modelDescription.xml for the mutation tests of the reader (this
//! crate's `tests/mutations.rs`) and of the harness loader (`harness/tests/mutations.rs`,
//! which includes this file by path). Deterministic: a case is a function of its seed.

#![allow(dead_code)]

/// SplitMix64: small, fast and good enough to pick mutations.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// Attribute values that are not, or barely, numbers.
const BAD_NUMBERS: &[&str] = &[
    "NaN",
    "nan",
    "INF",
    "-INF",
    "inf",
    "1e999",
    "-1e999",
    "1e-999",
    "-0",
    "-0.0",
    "+0",
    "99999999999999999999999999999999",
    "-2147483649",
    "4294967296",
    "18446744073709551616",
    "",
    " ",
    "-",
    "+",
    ".",
    "e5",
    "1e",
    "0x10",
    "1,5",
    "1.5.5",
    " 1 ",
    "\t2\n",
    "1_000",
    "١",
    "&#48;",
    "&#0;",
    "&#x110000;",
    "&lol9;",
];

/// A DOCTYPE declaring the "billion laughs" entities (10^9 `lol`s if expanded).
pub fn billion_laughs_doctype() -> String {
    let mut d = String::from("<!DOCTYPE fmiModelDescription [\n  <!ENTITY lol \"lol\">\n");
    for i in 1..=9 {
        let previous = if i == 1 {
            "lol".to_owned()
        } else {
            format!("lol{}", i - 1)
        };
        d.push_str(&format!(
            "  <!ENTITY lol{i} \"{}\">\n",
            format!("&{previous};").repeat(10)
        ));
    }
    d.push_str("]>\n");
    d
}

/// Byte offsets of every `<` that opens a start or empty tag.
fn start_tags(doc: &[u8]) -> Vec<usize> {
    (0..doc.len())
        .filter(|&i| doc[i] == b'<' && doc.get(i + 1).is_some_and(|c| c.is_ascii_alphabetic()))
        .collect()
}

/// The end (exclusive) of the tag that starts at `at`.
fn tag_end(doc: &[u8], at: usize) -> usize {
    doc[at..]
        .iter()
        .position(|&b| b == b'>')
        .map_or(doc.len(), |p| at + p + 1)
}

/// The range of the element whose start tag is at `at`: to its end tag if one follows,
/// else the tag alone.
fn element_range(doc: &[u8], at: usize) -> (usize, usize) {
    let end = tag_end(doc, at);
    if doc[..end].ends_with(b"/>") {
        return (at, end);
    }
    let name_len = doc[at + 1..]
        .iter()
        .position(|b| !(b.is_ascii_alphanumeric() || *b == b'_'))
        .unwrap_or(0);
    let close = [b"</", &doc[at + 1..at + 1 + name_len], b">"].concat();
    match doc[end..].windows(close.len()).position(|w| w == close) {
        Some(p) => (at, end + p + close.len()),
        None => (at, end),
    }
}

/// Byte ranges of attribute values (between the quotes).
fn attribute_values(doc: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i + 1 < doc.len() {
        if doc[i] == b'=' && doc[i + 1] == b'"' {
            let start = i + 2;
            if let Some(p) = doc[start..].iter().position(|&b| b == b'"') {
                out.push((start, start + p));
                i = start + p;
            }
        }
        i += 1;
    }
    out
}

fn line_starts(doc: &[u8]) -> Vec<usize> {
    std::iter::once(0)
        .chain((0..doc.len()).filter(|&i| doc[i] == b'\n').map(|i| i + 1))
        .collect()
}

/// One mutation of `doc`, and its name.
pub fn mutate_once(doc: &mut Vec<u8>, rng: &mut Rng) -> &'static str {
    let len = doc.len().max(1);
    match rng.below(16) {
        0 => {
            doc.truncate(rng.below(len));
            "truncate"
        }
        1 => {
            let at = rng.below(len);
            let n = 1 + rng.below(16);
            doc.drain(at.min(doc.len())..(at + n).min(doc.len()));
            "delete bytes"
        }
        2 => {
            let lines = line_starts(doc);
            let first = rng.below(lines.len());
            let count = 1 + rng.below(3);
            let end = lines.get(first + count).copied().unwrap_or(doc.len());
            doc.drain(lines[first]..end);
            "delete lines"
        }
        3 | 4 => {
            let tags = start_tags(doc);
            if tags.is_empty() {
                return "no element";
            }
            let (a, b) = element_range(doc, *rng.pick(&tags));
            if rng.below(2) == 0 {
                doc.drain(a..b);
                "delete element"
            } else {
                let copy = doc[a..b].to_vec();
                doc.splice(b..b, copy);
                "repeat element"
            }
        }
        5 | 6 => {
            let values = attribute_values(doc);
            if values.is_empty() {
                return "no attribute";
            }
            let (a, b) = *rng.pick(&values);
            doc.splice(a..b, rng.pick(BAD_NUMBERS).bytes());
            "bad number"
        }
        7 => {
            let tags = start_tags(doc);
            if tags.is_empty() {
                return "no element";
            }
            let at = tag_end(doc, *rng.pick(&tags));
            let depth = *rng.pick(&[30, 63, 64, 65, 1_000, 140_000]);
            let mut nest = "<a>".repeat(depth);
            if rng.below(4) != 0 {
                nest.push_str(&"</a>".repeat(depth));
            }
            doc.splice(at..at, nest.into_bytes());
            "deep nesting"
        }
        8 => {
            let at = rng.below(len).min(doc.len());
            let n = 1 + rng.below(4);
            let bytes: Vec<u8> = (0..n).map(|_| 0x80 | rng.below(0x80) as u8).collect();
            doc.splice(at..at, bytes);
            "invalid UTF-8"
        }
        9 => {
            let at = doc.windows(2).position(|w| w == b"?>").map_or(0, |p| p + 2);
            doc.splice(at..at, billion_laughs_doctype().into_bytes());
            let values = attribute_values(doc);
            if let Some(&(a, b)) = values.get(rng.below(values.len().max(1))) {
                doc.splice(a..b, b"&lol9;".iter().copied());
            }
            "billion laughs"
        }
        10 => {
            let at = rng.below(len).min(doc.len());
            let special: &[&[u8]] = &[
                b"<",
                b">",
                b"&",
                b"\"",
                b"\0",
                b"]]>",
                b"<!--",
                b"<![CDATA[",
                b"x",
                b"&#0;",
                b"&#1;",
                b"\x01",
                b"</a>",
                b"<?pi?>",
                b"\r",
                b"\xef\xbf\xbe",
            ];
            doc.splice(at..at, rng.pick(special).iter().copied());
            "special bytes"
        }
        11 => {
            // Misspell an attribute name: change one of its letters.
            let values = attribute_values(doc);
            if values.is_empty() {
                return "no attribute";
            }
            let (a, _) = *rng.pick(&values);
            let eq = a - 2;
            let name_start = doc[..eq]
                .iter()
                .rposition(|b| b.is_ascii_whitespace())
                .map_or(0, |p| p + 1);
            if name_start < eq {
                let i = name_start + rng.below(eq - name_start);
                doc[i] = b'a' + rng.below(26) as u8;
            }
            "misspelt attribute"
        }
        12 => {
            // Text between elements.
            let tags = start_tags(doc);
            if tags.is_empty() {
                return "no element";
            }
            let at = tag_end(doc, *rng.pick(&tags));
            doc.splice(at..at, b"stray text".iter().copied());
            "text"
        }
        13 => {
            let at = rng.below(len).min(doc.len());
            if at < doc.len() {
                doc[at] = rng.next_u64() as u8;
            }
            "flip byte"
        }
        14 => {
            // Long runs: a huge attribute value or many repetitions of one element.
            let values = attribute_values(doc);
            if values.is_empty() {
                return "no attribute";
            }
            let (a, b) = *rng.pick(&values);
            doc.splice(a..b, "9".repeat(100_000).into_bytes());
            "long value"
        }
        _ => {
            let tags = start_tags(doc);
            if tags.is_empty() {
                return "no element";
            }
            let (a, b) = element_range(doc, *rng.pick(&tags));
            let copy = doc[a..b].to_vec();
            let times = 1 + rng.below(200);
            let repeated: Vec<u8> = copy
                .iter()
                .copied()
                .cycle()
                .take(copy.len() * times)
                .collect();
            doc.splice(b..b, repeated);
            "repeat element many times"
        }
    }
}

/// One to three mutations of `base`, with their names.
pub fn mutate(base: &[u8], rng: &mut Rng) -> (Vec<u8>, Vec<&'static str>) {
    let mut doc = base.to_vec();
    let count = 1 + rng.below(3);
    let names = (0..count).map(|_| mutate_once(&mut doc, rng)).collect();
    (doc, names)
}
