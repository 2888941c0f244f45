//! The element tree of an SSD or SSV, and the document the typed passes walk it in: the file
//! it comes from, what is left aside, where each part is, and the errors that name an element.

use xml_base::xs::{parse_boolean, parse_double};
use xml_base::{Element, Options, TextPolicy, TreeError};

use super::{Ignored, Locations};
use crate::{Location, Refusal, SspError};

/// How an SSD or SSV becomes a tree: namespaces resolved, so that an element is found by its
/// namespace whatever prefix the file binds; text skipped (SSP 1.0 keeps everything in
/// attributes).
const TREE: Options = Options {
    namespaces: true,
    max_depth: Some(crate::MAX_DEPTH),
    forbid_characters: false,
    text: TextPolicy::Skip,
};

/// The root element of the SSD or SSV text of `file`.
pub(super) fn parse(xml: &str, file: &str) -> Result<Element, SspError> {
    xml_base::parse(xml, &TREE).map_err(|TreeError { line, kind }| SspError::Xml {
        file: file.to_owned(),
        line,
        message: kind.to_string(),
    })
}

/// An element's namespace and local name, which is what the typed passes match on.
pub(super) fn qualified(el: &Element) -> (Option<&str>, &str) {
    (el.namespace.as_deref(), el.local.as_str())
}

/// Reads the `source` of a binding: (file label, text).
pub(super) type SsvLoader<'a> = dyn FnMut(&str) -> Result<(String, String), SspError> + 'a;

pub(super) struct Doc<'a> {
    pub(super) file: String,
    pub(super) ignored: &'a mut Vec<Ignored>,
    pub(super) locations: &'a mut Locations,
}

impl Doc<'_> {
    pub(super) fn location(&self, el: &Element) -> Location {
        Location {
            file: self.file.clone(),
            line: el.line,
            element: el.name.clone(),
        }
    }

    pub(super) fn at(&self, el: &Element) -> Box<Location> {
        Box::new(self.location(el))
    }

    pub(super) fn ignore(&mut self, el: &Element, what: impl Into<String>) {
        let at = self.location(el);
        self.ignored.push(Ignored {
            at,
            what: what.into(),
        });
    }

    pub(super) fn refuse<T>(&self, el: &Element, what: Refusal) -> Result<T, SspError> {
        Err(SspError::Refused {
            at: self.at(el),
            what,
        })
    }

    pub(super) fn invalid<T>(
        &self,
        el: &Element,
        message: impl Into<String>,
    ) -> Result<T, SspError> {
        Err(SspError::Invalid {
            at: self.at(el),
            message: message.into(),
        })
    }

    pub(super) fn unexpected<T>(&self, parent: &Element, child: &Element) -> Result<T, SspError> {
        self.invalid(
            child,
            format!("unexpected element inside <{}>", parent.name),
        )
    }

    pub(super) fn req<'e>(&self, el: &'e Element, key: &str) -> Result<&'e str, SspError> {
        el.attribute(key).ok_or_else(|| SspError::MissingAttribute {
            at: self.at(el),
            attribute: key.to_owned(),
        })
    }

    /// A required name attribute (of the system, a component, a connector, a parameter set, a
    /// parameter, or one a connection refers to): a name holds no control character, which
    /// would reach an FMU's C string (NUL), a terminal (ESC) or the header of the results.
    pub(super) fn name<'e>(&self, el: &'e Element, key: &str) -> Result<&'e str, SspError> {
        let value = self.req(el, key)?;
        match value.chars().find(|c| c.is_control()) {
            None => Ok(value),
            Some(c) => self.invalid(
                el,
                format!(
                    "{key}={value:?} holds the control character U+{:04X}; names may not hold \
                     control characters",
                    u32::from(c)
                ),
            ),
        }
    }

    /// Refuses a second child of `el` that SSP 1.0 allows once (one of `singletons`, by
    /// namespace and local name), as the model-description reader refuses a second element of
    /// its own schema's singletons.
    pub(super) fn once(&self, el: &Element, singletons: &[(&str, &str)]) -> Result<(), SspError> {
        for (i, child) in el.children.iter().enumerate() {
            let single = singletons
                .iter()
                .any(|&(namespace, local)| child.is(namespace, local));
            if !single {
                continue;
            }
            if let Some(first) = el.children[..i]
                .iter()
                .find(|c| c.namespace == child.namespace && c.local == child.local)
            {
                return self.second(el, child, first.line);
            }
        }
        Ok(())
    }

    /// The error of `child`, a second element where `el` allows one, the first on line
    /// `first`.
    pub(super) fn second<T>(
        &self,
        el: &Element,
        child: &Element,
        first: usize,
    ) -> Result<T, SspError> {
        self.invalid(
            child,
            format!(
                "a second <{}> in <{}> (the first is on line {first}); SSP 1.0 allows one",
                child.name, el.name
            ),
        )
    }

    pub(super) fn invalid_value(
        &self,
        el: &Element,
        key: &str,
        value: &str,
        expected: &str,
    ) -> SspError {
        SspError::InvalidValue {
            at: self.at(el),
            attribute: key.to_owned(),
            value: value.to_owned(),
            expected: expected.to_owned(),
        }
    }

    pub(super) fn f64_attr(&self, el: &Element, key: &str) -> Result<Option<f64>, SspError> {
        el.attribute(key)
            .map(|v| parse_double(v).ok_or_else(|| self.invalid_value(el, key, v, "an xs:double")))
            .transpose()
    }

    pub(super) fn bool_attr(&self, el: &Element, key: &str) -> Result<Option<bool>, SspError> {
        el.attribute(key)
            .map(|v| {
                parse_boolean(v).ok_or_else(|| self.invalid_value(el, key, v, "an xs:boolean"))
            })
            .transpose()
    }

    /// Lists an annotations element: one entry per annotation, with its type.
    pub(super) fn ignore_annotations(&mut self, el: &Element) {
        if el.children.is_empty() {
            self.ignore(el, "empty annotations");
        }
        for a in &el.children {
            let what = match a.attribute("type") {
                Some(t) => format!("annotation of type {t:?}"),
                None => "annotation without a type".to_owned(),
            };
            self.ignore(a, what);
        }
    }
}
