//! The XML that the model-description crate (FMI 2.0 `modelDescription.xml`) and the SSP crate
//! (`.ssd`, `.ssv`) share, so that the two read and write XML the same way instead of each with
//! a toolkit of its own that drifts from the other.
//!
//! Why it is shaped so:
//!
//! - **A tree, not an event stream.** [`tree::parse`] turns the text into a small tree of
//!   [`Element`]s (name as written, namespace, attributes unescaped and normalised, children,
//!   line), which each crate above then walks into its typed model. The typed passes can then
//!   look children up by name whatever their order and skip what they do not model without
//!   counting nesting by hand. The documents are small (kilobytes, a few megabytes at most), so
//!   holding them as a tree costs nothing that matters.
//! - **One builder, two strictnesses.** The two formats want different things of the same
//!   builder, so it takes [`tree::Options`] instead of hard-wiring either: a model description
//!   has no namespaces (names are matched as written), and hostile input is refused (forbidden
//!   characters, nesting beyond a limit, stray text); an SSD is read with its namespaces resolved,
//!   whatever prefixes the file binds, and text between elements carries nothing.
//! - **Typed errors that keep quick-xml's.** A [`TreeError`] has the line and a
//!   [`TreeErrorKind`] that carries quick-xml's own error where there is one, so each crate
//!   above words its messages as its users know them.
//! - **XML Schema values in one place.** Both schemas type their attributes as `xs:double`,
//!   `xs:boolean` and `xs:dateTime`; [`xs`] reads them once, by the lexical spaces of XML
//!   Schema 1.0, because two readers of their own had come to disagree on what a double is.
//! - **Writing stays with quick-xml's builder**, re-exported as [`quick_xml`] so that readers and
//!   writers above use one version of it; this crate adds only what both writers need on top:
//!   the number form ([`format_double`]) and the document frame ([`write::document`]).
//!
//! Entities a DOCTYPE declares are never expanded (quick-xml does not): a reference to one is an
//! error in an attribute value and, between elements, text that the tree's text policy refuses
//! or skips.

#![forbid(unsafe_code)]

pub mod tree;
pub mod write;
pub mod xs;

pub use quick_xml;
pub use tree::{parse, Element, Options, TextPlace, TextPolicy, TreeError, TreeErrorKind};
pub use write::format_double;

/// Whether XML 1.0 can carry this character at all (production `Char`): not NUL, not the C0
/// controls but tab, line feed and carriage return, not the surrogates, U+FFFE or U+FFFF.
pub fn is_xml_char(c: char) -> bool {
    matches!(c, '\t' | '\n' | '\r' | '\u{20}'..='\u{D7FF}' | '\u{E000}'..='\u{FFFD}' | '\u{10000}'..)
}

/// At most this many characters of a document's text are quoted in a message.
pub const QUOTED_CHARS: usize = 40;

/// `text`, cut to [`QUOTED_CHARS`] characters with `...` when longer: a message quotes what it
/// complains about without copying a megabyte of it.
pub fn excerpt(text: &str) -> String {
    match text.char_indices().nth(QUOTED_CHARS) {
        None => text.to_owned(),
        Some((cut, _)) => format!("{}...", &text[..cut]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xml_chars_are_those_of_xml_1_0() {
        for c in [
            '\t',
            '\n',
            '\r',
            ' ',
            'a',
            '\u{D7FF}',
            '\u{E000}',
            '\u{FFFD}',
            '\u{10000}',
        ] {
            assert!(is_xml_char(c), "{c:?}");
        }
        for c in [
            '\0', '\u{1}', '\u{B}', '\u{C}', '\u{1F}', '\u{FFFE}', '\u{FFFF}',
        ] {
            assert!(!is_xml_char(c), "{c:?}");
        }
    }

    #[test]
    fn excerpts_cut_long_text_on_a_character_boundary() {
        assert_eq!(excerpt("short"), "short");
        let exact = "x".repeat(QUOTED_CHARS);
        assert_eq!(excerpt(&exact), exact);
        let long = "é".repeat(QUOTED_CHARS + 1);
        assert_eq!(excerpt(&long), format!("{}...", "é".repeat(QUOTED_CHARS)));
    }
}
