//! The FMI 3.0 shape of the importer's logger: `fmi3LogMessageCallback(instanceEnvironment,
//! status, category, message)`, not variadic, without an instance name, the message passed as
//! the text it is (no `%` doubling). Which messages are passed on, and in what words, is the
//! core's [`crate::Logger`]; this module makes the one `unsafe` call. An importer may pass a
//! NULL logger (the instance then logs nothing) and a NULL environment (handed back as it is).

use std::ffi::{c_void, CStr, CString};

use super::types::{LogMessageCallback, Status};

/// The importer's `fmi3LogMessageCallback` with its `instanceEnvironment`: the one way the
/// safe code of the layer calls into an FMI 3.0 importer ([`crate::Logger`] holds one).
#[derive(Debug, Clone, Copy)]
pub struct LogCallback {
    function: LogMessageCallback,
    environment: *mut c_void,
}

// SAFETY: the environment pointer is only handed back to the importer's own callback; the
// FMI standard lets the importer call an instance from any thread, one call at a time.
unsafe impl Send for LogCallback {}

impl LogCallback {
    /// The logger the importer passed to an Instantiate function, `None` when it is NULL.
    pub(crate) fn new(
        function: Option<LogMessageCallback>,
        environment: *mut c_void,
    ) -> Option<LogCallback> {
        function.map(|function| LogCallback {
            function,
            environment,
        })
    }
}

impl crate::LogCallback for LogCallback {
    /// The text as it is, without NUL bytes.
    fn encode(message: &str) -> CString {
        crate::logger::plain_text(message)
    }

    /// Pass one message on; FMI 3.0's callback has no instance name.
    fn call(&self, _instance_name: &CStr, status: crate::Status, category: &CStr, message: &CStr) {
        // SAFETY: the callback is the importer's fmi3LogMessageCallback, valid (by the FMI
        // calling contract) for the life of the instance, with its own environment; both
        // strings are NUL-terminated and outlive the call, which is not variadic.
        unsafe {
            (self.function)(
                self.environment,
                Status::from(status).to_c(),
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Category, Logger};

    #[test]
    fn messages_are_passed_as_they_are() {
        let l = Logger::<LogCallback>::new(None, "ctl", false);
        let (cat, msg) = l
            .render(Category::StatusError, format_args!("bad {}% of %d\0", 5))
            .unwrap();
        assert_eq!(cat.to_str().unwrap(), "logStatusError");
        assert_eq!(msg.to_str().unwrap(), "bad 5% of %d");
        assert!(LogCallback::new(None, std::ptr::null_mut()).is_none());
    }
}
