//! The element tree: quick-xml's events collected into [`Element`]s with their lines.
//!
//! What a tree keeps of an element is what the typed passes above read: its name as written
//! (prefix included), its namespace and local name, its attributes unescaped and normalised
//! (XML 1.0 attribute-value normalisation: a literal tab or line break becomes a space, a
//! character reference stays what it says), its children in document order and the line its
//! start tag is on. Comments, processing instructions, the XML declaration and a DOCTYPE carry
//! nothing either format stores and are skipped; text between elements is left to the
//! [`TextPolicy`].
//!
//! Everything quick-xml finds malformed is an error with its line, and so is what it lets
//! through but a document cannot be: an element after the root, an element left open at the
//! end, no root at all.

use std::borrow::Cow;
use std::fmt;

use quick_xml::events::attributes::{AttrError, Attribute};
use quick_xml::events::{BytesStart, Event};
use quick_xml::name::ResolveResult;
use quick_xml::reader::NsReader;
use quick_xml::{Reader, XmlVersion};

use crate::{excerpt, is_xml_char};

/// One element of a document. Dropping a tree recurses once per level: [`Options::max_depth`]
/// bounds that for a caller whose stack is small; without it, only quick-xml's own nesting limit
/// (65 535 levels) does.
#[derive(Debug)]
pub struct Element {
    /// The name as the document writes it, prefix included (`ssd:System`).
    pub name: String,
    /// The name without its prefix (`System`).
    pub local: String,
    /// The namespace the element's prefix, or the default namespace, binds it to; `None` when
    /// there is none, and always in a tree built without [`Options::namespaces`].
    pub namespace: Option<String>,
    /// The attributes in document order, values unescaped and normalised. With namespaces,
    /// only the unprefixed ones, by name; without, every one (namespace declarations too) by
    /// its name as written.
    pub attributes: Vec<(String, String)>,
    pub children: Vec<Element>,
    /// The line (1-based) of the start tag's `<`.
    pub line: usize,
}

impl Element {
    /// The value of the attribute `key`.
    pub fn attribute(&self, key: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// The first child named `name` (as written).
    pub fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }

    /// The children named `name` (as written), in document order.
    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// Whether this is the element `local` of the namespace `namespace`, whatever its prefix.
    pub fn is(&self, namespace: &str, local: &str) -> bool {
        self.namespace.as_deref() == Some(namespace) && self.local == local
    }
}

/// How strictly [`parse`] reads. The default is the most permissive reading: no namespaces, no
/// depth limit, no character check, text skipped.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Resolve namespaces: every element gets the namespace its prefix (or the default
    /// namespace) is bound to, a prefix bound to none is an error, and only unprefixed
    /// attributes are kept (namespace declarations and attributes of other namespaces, such
    /// as `xsi:schemaLocation`, are not). Without, names are kept as written and nothing is
    /// resolved, which is what a format without namespaces wants: `x:Unit` is not `Unit`.
    pub namespaces: bool,
    /// Refuse elements nested deeper than this ([`TreeErrorKind::TooDeep`]).
    pub max_depth: Option<usize>,
    /// Refuse, before anything else, the first character XML 1.0 does not allow anywhere
    /// ([`TreeErrorKind::ForbiddenCharacter`], see [`crate::is_xml_char`]).
    pub forbid_characters: bool,
    /// What to do with text, CDATA sections and entity references between elements.
    pub text: TextPolicy,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            namespaces: false,
            max_depth: None,
            forbid_characters: false,
            text: TextPolicy::Skip,
        }
    }
}

/// What [`parse`] does with character data between elements.
#[derive(Debug, Clone, Copy)]
pub enum TextPolicy {
    /// Skip it: the format keeps everything in attributes.
    Skip,
    /// Refuse all but whitespace ([`TreeErrorKind::Text`]), except where `allowed` says text
    /// is the business of someone else (a vendor's annotation). It is given the open elements,
    /// the root first.
    ElementsOnly { allowed: fn(&[Element]) -> bool },
}

/// Where refused text is, for the message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TextPlace {
    /// Inside the element of this name (as written).
    Inside(String),
    /// Before or after the root element.
    OutsideRoot,
}

impl fmt::Display for TextPlace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TextPlace::Inside(name) => write!(f, "inside <{name}>"),
            TextPlace::OutsideRoot => write!(f, "outside the root element"),
        }
    }
}

/// A document [`parse`] refuses, with the line the problem is on.
#[derive(Debug, thiserror::Error)]
#[error("line {line}: {kind}")]
pub struct TreeError {
    pub line: usize,
    pub kind: TreeErrorKind,
}

/// What is wrong with a document. The messages name no line and no file, so that a caller can
/// put them in its own frame.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TreeErrorKind {
    /// quick-xml found the text malformed.
    #[error("{0}")]
    Syntax(#[source] quick_xml::Error),
    /// An attribute of the element is malformed (no `=`, no quotes, given twice).
    #[error("<{element}>: {source}")]
    Attribute {
        element: String,
        #[source]
        source: AttrError,
    },
    /// An attribute value does not unescape (an unknown entity, a character reference to no
    /// character).
    #[error("<{element}>: {source}")]
    AttributeValue {
        element: String,
        #[source]
        source: quick_xml::Error,
    },
    /// The element's prefix is bound to no namespace.
    #[error("<{element}>: the prefix {prefix:?} is not bound to a namespace")]
    UnboundPrefix { element: String, prefix: String },
    /// The prefix of one of the element's attributes is bound to no namespace.
    #[error("<{element}>: the prefix {prefix:?} of an attribute is not bound to a namespace")]
    UnboundAttributePrefix { element: String, prefix: String },
    /// An element after the end of the root element.
    #[error("element <{element}> after the end of the root element")]
    AfterRoot { element: String },
    /// The document ends with an element open.
    #[error("the document ends inside <{element}> opened on line {opened}")]
    Unclosed { element: String, opened: usize },
    /// There is no element at all.
    #[error("there is no root element")]
    NoRoot,
    /// A character XML 1.0 does not allow ([`Options::forbid_characters`]).
    #[error("character U+{code:04X} is not allowed in XML")]
    ForbiddenCharacter { code: u32 },
    /// Elements nest deeper than [`Options::max_depth`].
    #[error("elements nest more than {limit} deep")]
    TooDeep { limit: usize },
    /// Text where [`TextPolicy::ElementsOnly`] allows none.
    #[error("text {text:?} {place}, where only elements are allowed")]
    Text {
        /// The text, trimmed (its first characters for a long one, see [`crate::excerpt`]).
        text: String,
        place: TextPlace,
    },
}

impl TreeErrorKind {
    fn at(self, line: usize) -> TreeError {
        TreeError { line, kind: self }
    }
}

/// Reads `xml` into its root element (see the module documentation).
pub fn parse(xml: &str, options: &Options) -> Result<Element, TreeError> {
    if options.forbid_characters {
        check_characters(xml)?;
    }
    if options.namespaces {
        build(Source::Namespaced(NsReader::from_str(xml)), xml, options)
    } else {
        build(Source::Plain(Reader::from_str(xml)), xml, options)
    }
}

/// The first character XML 1.0 does not allow.
fn check_characters(xml: &str) -> Result<(), TreeError> {
    match xml.char_indices().find(|&(_, c)| !is_xml_char(c)) {
        None => Ok(()),
        Some((offset, c)) => Err(TreeErrorKind::ForbiddenCharacter { code: u32::from(c) }
            .at(LineCounter::new(xml).line_at(offset as u64))),
    }
}

/// quick-xml's reader, without or with namespace resolution.
enum Source<'a> {
    Plain(Reader<&'a [u8]>),
    Namespaced(NsReader<&'a [u8]>),
}

impl<'a> Source<'a> {
    fn next_event(&mut self) -> quick_xml::Result<Event<'a>> {
        match self {
            Source::Plain(r) => r.read_event(),
            Source::Namespaced(r) => r.read_event(),
        }
    }

    /// The reader under either, which knows the byte positions.
    fn positions(&self) -> &Reader<&'a [u8]> {
        match self {
            Source::Plain(r) => r,
            Source::Namespaced(r) => r,
        }
    }

    /// The element of a start tag just read.
    fn element(&self, e: &BytesStart<'_>, line: usize) -> Result<Element, TreeErrorKind> {
        let Source::Namespaced(r) = self else {
            let local = e.local_name().as_ref().to_owned();
            return element(e, line, local, None, |attribute, _| {
                Ok(Some(attribute.key.as_ref().to_owned()))
            });
        };
        let (resolved, local) = r.resolver().resolve_element(e.name());
        let namespace = match resolved {
            ResolveResult::Bound(ns) => Some(ns.as_ref().to_owned()),
            ResolveResult::Unbound => None,
            ResolveResult::Unknown(prefix) => {
                return Err(TreeErrorKind::UnboundPrefix {
                    element: e.name().as_ref().to_owned(),
                    prefix,
                })
            }
        };
        let local = local.as_ref().to_owned();
        element(e, line, local, namespace, |attribute, name| {
            if attribute.key.as_namespace_binding().is_some() {
                return Ok(None);
            }
            let (resolved, key) = r.resolver().resolve_attribute(attribute.key);
            match resolved {
                ResolveResult::Unbound => Ok(Some(key.as_ref().to_owned())),
                ResolveResult::Bound(_) => Ok(None),
                ResolveResult::Unknown(prefix) => Err(TreeErrorKind::UnboundAttributePrefix {
                    element: name.to_owned(),
                    prefix,
                }),
            }
        })
    }
}

/// The element of a start tag, with the attributes that `key` keeps under the name it gives
/// them (`None` drops one).
fn element(
    e: &BytesStart<'_>,
    line: usize,
    local: String,
    namespace: Option<String>,
    mut key: impl FnMut(&Attribute<'_>, &str) -> Result<Option<String>, TreeErrorKind>,
) -> Result<Element, TreeErrorKind> {
    let name = e.name().as_ref().to_owned();
    let mut attributes = Vec::new();
    for attribute in e.attributes() {
        let attribute = attribute.map_err(|source| TreeErrorKind::Attribute {
            element: name.clone(),
            source,
        })?;
        if let Some(key) = key(&attribute, &name)? {
            let value = attribute_value(&attribute, &name)?;
            attributes.push((key, value));
        }
    }
    Ok(Element {
        name,
        local,
        namespace,
        attributes,
        children: Vec::new(),
        line,
    })
}

fn attribute_value(attribute: &Attribute<'_>, element: &str) -> Result<String, TreeErrorKind> {
    attribute
        .normalized_value(XmlVersion::Implicit1_0)
        .map(Cow::into_owned)
        .map_err(|source| TreeErrorKind::AttributeValue {
            element: element.to_owned(),
            source,
        })
}

fn build<'a>(
    mut reader: Source<'a>,
    xml: &'a str,
    options: &Options,
) -> Result<Element, TreeError> {
    let mut lines = LineCounter::new(xml);
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let start = reader.positions().buffer_position();
        let event = match reader.next_event() {
            Ok(event) => event,
            Err(source) => {
                // Most errors say where they are; one that does not (quick-xml's own nesting
                // limit leaves the error position at 0) is where the reader stopped.
                let positions = reader.positions();
                let at = match positions.error_position() {
                    at if at >= start => at,
                    _ => positions.buffer_position(),
                };
                return Err(TreeErrorKind::Syntax(source).at(lines.line_at(at)));
            }
        };
        match event {
            Event::Start(e) | Event::Empty(e) if root.is_some() => {
                let element = e.name().as_ref().to_owned();
                return Err(TreeErrorKind::AfterRoot { element }.at(lines.line_at(start)));
            }
            Event::Start(e) => {
                let line = lines.line_at(start);
                check_depth(stack.len(), options, line)?;
                let el = reader.element(&e, line).map_err(|kind| kind.at(line))?;
                stack.push(el);
            }
            Event::Empty(e) => {
                let line = lines.line_at(start);
                check_depth(stack.len(), options, line)?;
                let el = reader.element(&e, line).map_err(|kind| kind.at(line))?;
                close(el, &mut stack, &mut root);
            }
            Event::End(_) => {
                // quick-xml checks that end names match their start tags.
                if let Some(el) = stack.pop() {
                    close(el, &mut stack, &mut root);
                }
            }
            Event::Eof => break,
            Event::Text(t) => check_text(options.text, &stack, &t, start, &mut lines)?,
            // The text of a CDATA section starts after `<![CDATA[`.
            Event::CData(t) => check_text(options.text, &stack, &t, start + 9, &mut lines)?,
            Event::GeneralRef(r) => {
                if let TextPolicy::ElementsOnly { .. } = options.text {
                    let text = format!("&{};", &*r);
                    check_text(options.text, &stack, &text, start, &mut lines)?;
                }
            }
            // quick-xml does not expand the entities a DOCTYPE declares: a reference to one in
            // an attribute is an error, between elements it is text.
            Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
        }
    }
    let end = lines.line_at(xml.len() as u64);
    if let Some(open) = stack.last() {
        return Err(TreeErrorKind::Unclosed {
            element: open.name.clone(),
            opened: open.line,
        }
        .at(end));
    }
    root.ok_or(TreeErrorKind::NoRoot.at(end))
}

fn check_depth(open: usize, options: &Options, line: usize) -> Result<(), TreeError> {
    match options.max_depth {
        Some(limit) if open >= limit => Err(TreeErrorKind::TooDeep { limit }.at(line)),
        _ => Ok(()),
    }
}

/// Hands a finished element to its parent, or makes it the root.
fn close(el: Element, stack: &mut [Element], root: &mut Option<Element>) {
    match stack.last_mut() {
        Some(parent) => parent.children.push(el),
        None => *root = Some(el),
    }
}

/// Applies the text policy to text that starts at byte `start`.
fn check_text(
    policy: TextPolicy,
    open: &[Element],
    text: &str,
    start: u64,
    lines: &mut LineCounter<'_>,
) -> Result<(), TreeError> {
    let TextPolicy::ElementsOnly { allowed } = policy else {
        return Ok(());
    };
    let blank = text.chars().all(|c| matches!(c, ' ' | '\t' | '\r' | '\n'));
    if blank || allowed(open) {
        return Ok(());
    }
    let skipped = text.len() - text.trim_start().len();
    let line = lines.line_at(start + skipped as u64);
    let place = match open.last() {
        Some(parent) => TextPlace::Inside(parent.name.clone()),
        None => TextPlace::OutsideRoot,
    };
    Err(TreeErrorKind::Text {
        text: excerpt(text.trim()),
        place,
    }
    .at(line))
}

/// Line numbers from byte offsets, counted incrementally as the reader moves forward. A line
/// ends at a line feed, at a carriage return before a line feed, or at a carriage return
/// alone: the line ends XML 1.0 (2.11) normalises to a line feed.
struct LineCounter<'a> {
    bytes: &'a [u8],
    offset: usize,
    line: usize,
}

impl<'a> LineCounter<'a> {
    fn new(text: &'a str) -> Self {
        LineCounter {
            bytes: text.as_bytes(),
            offset: 0,
            line: 1,
        }
    }

    fn line_at(&mut self, offset: u64) -> usize {
        let target = usize::try_from(offset)
            .unwrap_or(usize::MAX)
            .min(self.bytes.len());
        if target >= self.offset {
            self.line += self.line_ends(self.offset, target);
        } else {
            self.line = 1 + self.line_ends(0, target);
        }
        self.offset = target;
        self.line
    }

    /// The line ends in `bytes[from..to]`: a CR counts unless a LF follows it (which is then
    /// counted itself, whether or not it is before `to`).
    fn line_ends(&self, from: usize, to: usize) -> usize {
        (from..to)
            .filter(|&i| match self.bytes[i] {
                b'\n' => true,
                b'\r' => self.bytes.get(i + 1) != Some(&b'\n'),
                _ => false,
            })
            .count()
    }
}

#[cfg(test)]
mod tests;
