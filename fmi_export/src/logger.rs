//! Logging: which messages go to the importer, and in what words.
//!
//! Messages are formatted only when their category is enabled, so a disabled log costs a
//! branch on the real-time path and never allocates.
//!
//! Categories (declared in the model description's LogCategories):
//! - `logEvents`: lifecycle events (instantiation, initialisation, tuning, termination);
//! - `logStatusWarning`, `logStatusDiscard`, `logStatusError`, `logStatusFatal`: messages that
//!   accompany a returned status of that kind;
//! - `logAll`: every message.
//!
//! Switching: `loggingOn` at instantiation enables every category; SetDebugLogging with no
//! categories switches all of them on or off, with a list it switches just those. The
//! messages that explain an Error or Fatal are always passed on, whatever the settings: the
//! standard requires the reason of an error to reach the importer.
//!
//! What the importer's callback looks like is the surface's business: a [`LogCallback`] says
//! how a message is encoded for it (FMI 2.0's is printf-style and needs every `%` doubled) and
//! makes the call. This module decides what to say and when, and has no `unsafe` code.

#![forbid(unsafe_code)]

use std::ffi::{CStr, CString};
use std::fmt;

use crate::surface::Surface;
use crate::Status;

/// The importer's logging callback as a surface copied it at instantiation.
pub trait LogCallback: Copy + Send + fmt::Debug + 'static {
    /// The message as this callback must receive it, without interior NUL bytes (which would
    /// cut a C string short).
    fn encode(message: &str) -> CString;

    /// Pass one message, already encoded, on to the importer.
    fn call(&self, instance_name: &CStr, status: Status, category: &CStr, message: &CStr);
}

/// `message` without its NUL bytes, as a C string: the encoding of a callback that takes the
/// text as it is.
pub fn plain_text(message: &str) -> CString {
    CString::new(message.replace('\0', "")).unwrap_or_default()
}

/// A log category.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Events,
    StatusWarning,
    StatusDiscard,
    StatusError,
    StatusFatal,
    All,
}

/// Every category with its declared name, in declaration order.
pub const CATEGORIES: [(Category, &str); 6] = [
    (Category::Events, "logEvents"),
    (Category::StatusWarning, "logStatusWarning"),
    (Category::StatusDiscard, "logStatusDiscard"),
    (Category::StatusError, "logStatusError"),
    (Category::StatusFatal, "logStatusFatal"),
    (Category::All, "logAll"),
];

impl Category {
    fn bit(self) -> u32 {
        1 << (self as u32)
    }

    /// The declared name of the category.
    pub fn name(self) -> &'static str {
        CATEGORIES[self as usize].1
    }

    /// The category with this declared name.
    pub fn from_name(name: &str) -> Option<Category> {
        CATEGORIES.iter().find(|c| c.1 == name).map(|c| c.0)
    }

    /// The category that goes with a returned status.
    pub fn for_status(status: Status) -> Category {
        match status {
            Status::Warning => Category::StatusWarning,
            Status::Discard => Category::StatusDiscard,
            Status::Error => Category::StatusError,
            Status::Fatal => Category::StatusFatal,
            Status::Ok => Category::Events,
        }
    }

    /// The description of the model description's LogCategories, in the words of the
    /// surface `S` (which names the statuses).
    pub fn description<S: Surface>(self) -> String {
        let accompany =
            |status: Status| format!("Messages that accompany {}", S::status_name(status));
        match self {
            Category::Events => {
                "Lifecycle events: instantiation, initialisation, parameter changes, termination"
                    .to_string()
            }
            Category::StatusWarning => accompany(Status::Warning),
            Category::StatusDiscard => accompany(Status::Discard),
            Category::StatusError => format!("{} (always passed on)", accompany(Status::Error)),
            Category::StatusFatal => format!("{} (always passed on)", accompany(Status::Fatal)),
            Category::All => "Every message".to_string(),
        }
    }
}

const ALL_BITS: u32 = (1 << CATEGORIES.len()) - 1;

/// A copy of the importer's logger and the instance's category switches.
#[derive(Debug, Clone)]
pub struct Logger<C: LogCallback> {
    callback: Option<C>,
    instance_name: CString,
    enabled: u32,
}

impl<C: LogCallback> Logger<C> {
    /// A logger that calls `callback` (if any) with the instance name.
    pub fn new(callback: Option<C>, instance_name: &str, logging_on: bool) -> Self {
        Logger {
            callback,
            instance_name: plain_text(instance_name),
            enabled: if logging_on { ALL_BITS } else { 0 },
        }
    }

    /// The importer's callback, if it gave one.
    pub fn callback(&self) -> Option<C> {
        self.callback
    }

    /// The instance name as given at instantiation.
    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("")
    }

    /// Whether a message of `category` would be passed on.
    pub fn enabled(&self, category: Category) -> bool {
        matches!(category, Category::StatusError | Category::StatusFatal)
            || self.enabled & (category.bit() | Category::All.bit()) != 0
    }

    /// SetDebugLogging: with no categories switch all; otherwise just the named ones. An
    /// unknown name changes nothing and is returned as the error.
    pub fn set_debug_logging<'a>(
        &mut self,
        on: bool,
        categories: impl IntoIterator<Item = &'a str> + Clone,
    ) -> Result<(), String> {
        let mut mask = 0;
        let mut any = false;
        for name in categories.clone() {
            any = true;
            match Category::from_name(name) {
                Some(c) => mask |= c.bit(),
                None => {
                    let known: Vec<&str> = CATEGORIES.iter().map(|c| c.1).collect();
                    return Err(format!(
                        "unknown log category \"{name}\"; the categories are {}",
                        known.join(", ")
                    ));
                }
            }
        }
        if !any {
            mask = ALL_BITS;
        }
        if on {
            self.enabled |= mask;
        } else {
            self.enabled &= !mask;
        }
        Ok(())
    }

    /// The (category, message) C strings that [`Logger::log`] hands to the callback, the
    /// message encoded for it, or `None` when the category is switched off.
    pub fn render(
        &self,
        category: Category,
        message: fmt::Arguments<'_>,
    ) -> Option<(CString, CString)> {
        if !self.enabled(category) {
            return None;
        }
        let text = C::encode(&message.to_string());
        Some((plain_text(category.name()), text))
    }

    /// Pass a message on if its category is enabled. Formatting happens only then.
    pub fn log(&self, status: Status, category: Category, message: fmt::Arguments<'_>) {
        let Some(callback) = self.callback else {
            return;
        };
        let Some((category, text)) = self.render(category, message) else {
            return;
        };
        callback.call(&self.instance_name, status, &category, &text);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A callback that takes text as it is and is never called here.
    #[derive(Debug, Clone, Copy)]
    struct Plain;

    impl LogCallback for Plain {
        fn encode(message: &str) -> CString {
            plain_text(message)
        }
        fn call(&self, _: &CStr, _: Status, _: &CStr, _: &CStr) {}
    }

    #[test]
    fn categories_switch_as_documented() {
        let mut l = Logger::<Plain>::new(None, "x", false);
        assert!(!l.enabled(Category::Events));
        assert!(l.enabled(Category::StatusError), "errors always pass");
        l.set_debug_logging(true, ["logEvents"]).unwrap();
        assert!(l.enabled(Category::Events));
        assert!(!l.enabled(Category::StatusWarning));
        l.set_debug_logging(true, ["logAll"]).unwrap();
        assert!(l.enabled(Category::StatusWarning));
        l.set_debug_logging(false, std::iter::empty()).unwrap();
        assert!(!l.enabled(Category::Events));
        l.set_debug_logging(true, std::iter::empty()).unwrap();
        assert!(l.enabled(Category::StatusDiscard));
        let err = l.set_debug_logging(false, ["logNothing"]).unwrap_err();
        assert!(err.contains("logNothing"), "{err}");
        assert!(l.enabled(Category::Events), "unknown name changed nothing");
    }

    #[test]
    fn messages_are_rendered_encoded_and_filtered() {
        let mut l = Logger::<Plain>::new(None, "c\0tl", false);
        assert!(l.render(Category::Events, format_args!("hidden")).is_none());
        let (cat, msg) = l
            .render(Category::StatusError, format_args!("bad {}%\0", 5))
            .unwrap();
        assert_eq!(cat.to_str().unwrap(), "logStatusError");
        assert_eq!(msg.to_str().unwrap(), "bad 5%", "encoded by the callback");
        l.set_debug_logging(true, ["logEvents"]).unwrap();
        let (cat, msg) = l.render(Category::Events, format_args!("shown")).unwrap();
        assert_eq!(
            (cat.to_str().unwrap(), msg.to_str().unwrap()),
            ("logEvents", "shown")
        );
        assert_eq!(l.instance_name(), "ctl", "NUL bytes dropped");
    }
}
