//! What both writers need beyond quick-xml's element builder: one way to write a number, and
//! one frame around a document.
//!
//! Both files are written as functions of their data alone (a model description's GUID is a
//! hash of its text), so the frame and the number form are fixed: UTF-8 with an XML
//! declaration, two-space indentation, a final line feed; numbers in the shortest text that
//! reads back to the same bits.

use std::io;

use quick_xml::events::{BytesDecl, Event};

/// A writer of one document into memory.
pub type XmlWriter = quick_xml::Writer<Vec<u8>>;

/// The shortest text that reads back to the same `f64` bit for bit, as an `xs:double`:
/// Rust's shortest round-trip form (`0.001`, `1.0`, `-9.81`), switching to an exponent for
/// very small and very large magnitudes (`1e-7`, `6.02214076e23`), which is valid `xs:double`;
/// the non-finite values in the schema's spelling, `INF`, `-INF` and `NaN`, so that a file
/// holding one stays readable (whether such a value is allowed where it stands is for the
/// format's rules to say).
pub fn format_double(x: f64) -> String {
    if x.is_nan() {
        "NaN".to_owned()
    } else if x.is_infinite() {
        if x > 0.0 { "INF" } else { "-INF" }.to_owned()
    } else {
        // `Debug` is the shortest round-trip form and uses an exponent outside 1e-5..1e16,
        // where `Display` would write every digit of 1e300 or 5e-324.
        format!("{x:?}")
    }
}

/// The text of a whole document: the XML declaration (version 1.0, UTF-8), then what `body`
/// writes, indented by two spaces, then a line feed.
pub fn document(body: impl FnOnce(&mut XmlWriter) -> io::Result<()>) -> String {
    let mut writer = quick_xml::Writer::new_with_indent(Vec::new(), b' ', 2);
    let written = writer
        .write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .and_then(|()| body(&mut writer));
    if let Err(e) = written {
        // The sink is a Vec<u8>, whose io::Write implementation never fails.
        unreachable!("writing XML into memory failed: {e}");
    }
    let mut bytes = writer.into_inner();
    bytes.push(b'\n');
    // Every byte written comes from a `&str` or ASCII literals, so this is lossless.
    String::from_utf8_lossy(&bytes).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::xs::parse_double;

    #[test]
    fn numbers_are_written_in_shortest_round_trip_form() {
        for (x, text) in [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (1e-3, "0.001"),
            (0.15915494309189535, "0.15915494309189535"),
            (1.0, "1.0"),
            (-9.81, "-9.81"),
            (0.05, "0.05"),
            (1e-5, "1e-5"),
            (1e-7, "1e-7"),
            (1e15, "1000000000000000.0"),
            (1e16, "1e16"),
            (6.02214076e23, "6.02214076e23"),
            (f64::MAX, "1.7976931348623157e308"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
            (5e-324, "5e-324"),
            (f64::INFINITY, "INF"),
            (f64::NEG_INFINITY, "-INF"),
        ] {
            let written = format_double(x);
            assert_eq!(written, text);
            assert_eq!(parse_double(&written).map(f64::to_bits), Some(x.to_bits()));
        }
        assert_eq!(format_double(f64::NAN), "NaN");
        assert_eq!(format_double(-f64::NAN), "NaN");
    }

    #[test]
    fn every_written_number_reads_back_to_its_bits() {
        // SplitMix64 over the whole bit space: every sign, exponent and mantissa pattern.
        let mut state = 0x1234_5678_9abc_def0_u64;
        for _ in 0..200_000 {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            let x = f64::from_bits(z ^ (z >> 31));
            let back = parse_double(&format_double(x)).unwrap();
            if x.is_nan() {
                assert!(back.is_nan());
            } else {
                assert_eq!(back.to_bits(), x.to_bits(), "{x:?}");
            }
        }
    }

    #[test]
    fn a_document_has_the_declaration_indentation_and_a_final_line_feed() {
        let text = document(|w| {
            w.create_element("r")
                .with_attribute(("a", "1"))
                .write_inner_content(|w| w.create_element("c").write_empty().map(|_| ()))
                .map(|_| ())
        });
        assert_eq!(
            text,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<r a=\"1\">\n  <c/>\n</r>\n"
        );
    }
}
