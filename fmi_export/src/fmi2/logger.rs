//! The FMI 2.0 shape of the importer's logger: `fmi2CallbackLogger`, printf-style and
//! C-variadic.
//!
//! We always pass a fully formatted message as the format string with every `%` doubled
//! ([`escape_percent`]), and no further arguments, so no importer can misinterpret a value as a
//! conversion. Which messages are passed on, and in what words, is the core's
//! [`crate::Logger`]; this module encodes them and makes the one `unsafe` call.

use std::ffi::{CStr, CString};

use super::types::{CallbackFunctions, CallbackLogger, Fmi2ComponentEnvironment, Status};

/// The importer's `fmi2CallbackLogger` with its `componentEnvironment`: the one way the safe
/// code of the layer calls into an FMI 2.0 importer ([`crate::Logger`] holds one). Made only
/// from the callbacks the importer passed to fmi2Instantiate.
#[derive(Debug, Clone, Copy)]
pub struct LogCallback {
    function: CallbackLogger,
    environment: Fmi2ComponentEnvironment,
}

// SAFETY: the environment pointer is only handed back to the importer's own callback; the
// FMI standard lets the importer call an instance from any thread, one call at a time.
unsafe impl Send for LogCallback {}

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

/// Whether a printf format holds a conversion: a `%` that is not part of `%%`.
fn has_conversion(format: &CStr) -> bool {
    let mut bytes = format.to_bytes().iter();
    while let Some(b) = bytes.next() {
        if *b == b'%' && bytes.next() != Some(&b'%') {
            return true;
        }
    }
    false
}

impl LogCallback {
    /// The logger of the importer's callback struct, `None` when `functions->logger` is NULL.
    pub(crate) fn from_callbacks(callbacks: &CallbackFunctions) -> Option<LogCallback> {
        callbacks.logger.map(|function| LogCallback {
            function,
            environment: callbacks.component_environment,
        })
    }
}

impl crate::LogCallback for LogCallback {
    /// The printf format that prints `message` as it is.
    fn encode(message: &str) -> CString {
        CString::new(escape_percent(message)).unwrap_or_default()
    }

    /// Pass one message on. The message is the printf format and should have every `%`
    /// doubled ([`escape_percent`]); one that still holds a conversion is passed as the
    /// argument of a `"%s"` format instead, so no variadic argument is ever read that was not
    /// passed.
    fn call(&self, instance_name: &CStr, status: crate::Status, category: &CStr, message: &CStr) {
        let status = Status::from(status).to_c();
        if has_conversion(message) {
            // SAFETY: the callback is the importer's fmi2CallbackLogger, valid (by the FMI
            // calling contract) for the life of the instance, with its own environment; every
            // string is NUL-terminated and outlives the call; the format "%s" reads exactly
            // the one string argument passed.
            unsafe {
                (self.function)(
                    self.environment,
                    instance_name.as_ptr(),
                    status,
                    category.as_ptr(),
                    c"%s".as_ptr(),
                    message.as_ptr(),
                )
            }
        } else {
            // SAFETY: as above; the message holds no conversion (checked), so the callback
            // reads no variadic argument.
            unsafe {
                (self.function)(
                    self.environment,
                    instance_name.as_ptr(),
                    status,
                    category.as_ptr(),
                    message.as_ptr(),
                )
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Category, Logger};

    #[test]
    fn percent_is_doubled_and_nul_dropped() {
        assert_eq!(escape_percent("100% of 5%d"), "100%% of 5%%d");
        assert_eq!(escape_percent("a\0b"), "ab");
        assert_eq!(escape_percent("plain"), "plain");
    }

    #[test]
    fn a_conversion_is_found_unless_doubled() {
        assert!(has_conversion(c"5%d"));
        assert!(has_conversion(c"100%"));
        assert!(!has_conversion(c"100%% of 5%%d"));
        assert!(!has_conversion(c"plain"));
    }

    #[test]
    fn messages_are_rendered_escaped() {
        let l = Logger::<LogCallback>::new(None, "ctl", false);
        let (cat, msg) = l
            .render(Category::StatusError, format_args!("bad {}%", 5))
            .unwrap();
        assert_eq!(cat.to_str().unwrap(), "logStatusError");
        assert_eq!(msg.to_str().unwrap(), "bad 5%%");
    }
}
