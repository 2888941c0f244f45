//! Logging through the importer's `fmi2CallbackLogger`.
//!
//! The callback is printf-style and C-variadic; we always pass a fully formatted message as the
//! format string with every `%` doubled, and no further arguments, so no importer can
//! misinterpret a value as a conversion. Messages are formatted only when their category is
//! enabled, so a disabled log costs a branch on the real-time path and never allocates.
//!
//! Categories (declared in the model description's LogCategories):
//! - `logEvents`: lifecycle events (instantiation, initialisation, tuning, termination);
//! - `logStatusWarning`, `logStatusDiscard`, `logStatusError`, `logStatusFatal`: messages that
//!   accompany a returned status of that kind;
//! - `logAll`: every message.
//!
//! Switching: `loggingOn` of fmi2Instantiate enables every category; fmi2SetDebugLogging with
//! no categories switches all of them on or off, with a list it switches just those. The
//! messages that explain an fmi2Error or fmi2Fatal are always passed on, whatever the
//! settings: the standard requires the reason of an error to reach the importer.
//!
//! The call into the importer's C function is [`crate::ffi::LogCallback::call`]: this module
//! decides what to say and when, and has no `unsafe` code.

#![forbid(unsafe_code)]

use std::ffi::{CStr, CString};
use std::fmt;

use crate::ffi::LogCallback;
use crate::types::Status;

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

/// Name and description of every category, in declaration order.
pub const CATEGORIES: [(Category, &str, &str); 6] = [
    (
        Category::Events,
        "logEvents",
        "Lifecycle events: instantiation, initialisation, parameter changes, termination",
    ),
    (
        Category::StatusWarning,
        "logStatusWarning",
        "Messages that accompany fmi2Warning",
    ),
    (
        Category::StatusDiscard,
        "logStatusDiscard",
        "Messages that accompany fmi2Discard",
    ),
    (
        Category::StatusError,
        "logStatusError",
        "Messages that accompany fmi2Error (always passed on)",
    ),
    (
        Category::StatusFatal,
        "logStatusFatal",
        "Messages that accompany fmi2Fatal (always passed on)",
    ),
    (Category::All, "logAll", "Every message"),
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
            Status::Ok | Status::Pending => Category::Events,
        }
    }
}

const ALL_BITS: u32 = (1 << CATEGORIES.len()) - 1;

/// Double every `%` so that a printf-style consumer prints the text as is, and drop interior
/// NUL bytes, which would cut the C string short.
pub fn escape_percent(message: &str) -> String {
    let mut out = String::with_capacity(message.len() + 8);
    for c in message.chars() {
        match c {
            '%' => out.push_str("%%"),
            '\0' => {}
            c => out.push(c),
        }
    }
    out
}

/// A copy of the importer's logger and the instance's category switches.
#[derive(Debug, Clone)]
pub struct Logger {
    callback: Option<LogCallback>,
    instance_name: CString,
    enabled: u32,
}

impl Logger {
    /// A logger that calls `callback` (if any) with the instance name.
    pub fn new(callback: Option<LogCallback>, instance_name: &str, logging_on: bool) -> Logger {
        let instance_name = CString::new(instance_name.replace('\0', "")).unwrap_or_default();
        Logger {
            callback,
            instance_name,
            enabled: if logging_on { ALL_BITS } else { 0 },
        }
    }

    /// The importer's callback, if it gave one.
    pub fn callback(&self) -> Option<LogCallback> {
        self.callback
    }

    /// The instance name as the NUL-terminated string handed to the callback; it lives as long
    /// as the logger (the instance header points to it).
    pub fn instance_name_c(&self) -> &CStr {
        &self.instance_name
    }

    /// The instance name as given to fmi2Instantiate.
    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("")
    }

    /// Whether a message of `category` would be passed on.
    pub fn enabled(&self, category: Category) -> bool {
        matches!(category, Category::StatusError | Category::StatusFatal)
            || self.enabled & (category.bit() | Category::All.bit()) != 0
    }

    /// fmi2SetDebugLogging: with no categories switch all; otherwise just the named ones.
    /// An unknown name changes nothing and is returned as the error.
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

    /// The (category, message) C strings that [`Logger::log`] hands to the callback, or `None`
    /// when the category is switched off.
    pub fn render(
        &self,
        category: Category,
        message: fmt::Arguments<'_>,
    ) -> Option<(CString, CString)> {
        if !self.enabled(category) {
            return None;
        }
        let text = CString::new(escape_percent(&message.to_string())).unwrap_or_default();
        let category = CString::new(category.name()).unwrap_or_default();
        Some((category, text))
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

    #[test]
    fn percent_is_doubled_and_nul_dropped() {
        assert_eq!(escape_percent("100% of 5%d"), "100%% of 5%%d");
        assert_eq!(escape_percent("a\0b"), "ab");
        assert_eq!(escape_percent("plain"), "plain");
    }

    #[test]
    fn categories_switch_as_documented() {
        let mut l = Logger::new(None, "x", false);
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
    fn messages_are_rendered_escaped_and_filtered() {
        let mut l = Logger::new(None, "ctl", false);
        assert!(l.render(Category::Events, format_args!("hidden")).is_none());
        let (cat, msg) = l
            .render(Category::StatusError, format_args!("bad {}%", 5))
            .unwrap();
        assert_eq!(cat.to_str().unwrap(), "logStatusError");
        assert_eq!(msg.to_str().unwrap(), "bad 5%%");
        l.set_debug_logging(true, ["logEvents"]).unwrap();
        let (cat, msg) = l.render(Category::Events, format_args!("shown")).unwrap();
        assert_eq!(
            (cat.to_str().unwrap(), msg.to_str().unwrap()),
            ("logEvents", "shown")
        );
        assert_eq!(l.instance_name(), "ctl");
    }
}
