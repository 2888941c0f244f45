//! The importer's end of the FMI logger: where a message the FMU logs goes.
//!
//! The FMI 2.0 logger is C-variadic, so a C shim (`logger_shim.c`) formats the message and
//! hands the finished text to [`dispatch`]. The FMI 3.0 logger is not variadic and passes no
//! instance name: [`log_message3`] is that logger itself, and the instance a line is
//! attributed to is the one its environment belongs to. The FMU passes back the `componentEnvironment` it was
//! given, and that is the only way to tell which instance a message belongs to. An FMU may
//! get that wrong (an old cppfmu passes its own component pointer there), so the pointer is
//! never trusted: every environment this importer hands out is a [`LogContext`] registered in
//! [`LIVE`] by address, and a message is delivered to a context only when its environment is
//! a live registered address. The registry's lock is held while the message is delivered, so
//! a context cannot be freed under a message being written to it.
//!
//! A message with any other environment is printed as *unattributed* on stderr, naming the FMU
//! whose call was in progress on this thread when it arrived (each FMI call marks its FMU in
//! a thread-local, [`Calling`]), never guessed from the instance name the FMU passed: many
//! instances share a name in a sweep.

use std::cell::Cell;
use std::collections::{HashSet, VecDeque};
use std::ffi::{c_char, c_int, c_void, CStr};
use std::fmt;
use std::ptr::NonNull;
use std::sync::{Arc, Mutex, MutexGuard, Once};

use fmi2_types::Status;

use crate::ffi;
use crate::slave::FmiVersion;

/// One message the FMU logged.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogLine {
    pub instance: String,
    /// The status, in FMI 2.0's enumeration (FMI 3.0's is the same but for fmi2Pending).
    pub status: Status,
    /// The version of the FMU that logged it, which spells the status.
    pub version: FmiVersion,
    pub category: String,
    pub message: String,
}

impl fmt::Display for LogLine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let status = self.status.name();
        let word = status.strip_prefix("fmi2").unwrap_or(status);
        write!(
            f,
            "[{}] {}{word} {}: {}",
            self.instance,
            self.version.prefix(),
            self.category,
            self.message
        )
    }
}

/// Called for every log line as it arrives (for example to print it).
pub type LineHandler = Arc<dyn Fn(&LogLine) + Send + Sync>;

/// Maps a status the FMU returned or logged; a value outside the standard's enumeration is
/// taken as fmi2Error.
pub(crate) fn decode_status(raw: c_int) -> Status {
    Status::from_c(raw).unwrap_or(Status::Error)
}

/// What `componentEnvironment` points to: where one instance's messages go.
pub(crate) struct LogContext {
    /// The FMU (its file name), for unattributed messages raised during its calls.
    fmu: Arc<str>,
    /// The instance, which FMI 3.0's logger does not name.
    instance: String,
    lines: Mutex<VecDeque<LogLine>>,
    keep: usize,
    on_line: Option<LineHandler>,
}

/// Addresses of the live contexts.
static LIVE: Mutex<Option<HashSet<usize>>> = Mutex::new(None);

fn live() -> MutexGuard<'static, Option<HashSet<usize>>> {
    // A panic while holding the lock cannot leave the set inconsistent (inserts and removes
    // are single operations), so a poisoned lock is taken over.
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

thread_local! {
    /// The context of the instance whose FMI call is in progress on this thread.
    static CALLING: Cell<*const LogContext> = const { Cell::new(std::ptr::null()) };
}

/// Marks the FMU of an FMI call in progress on this thread, for the duration of the value.
pub(crate) struct Calling {
    previous: *const LogContext,
}

impl Calling {
    pub(crate) fn new(context: &OwnedContext) -> Calling {
        let previous = CALLING.with(|c| c.replace(context.ptr.as_ptr()));
        Calling { previous }
    }
}

impl Drop for Calling {
    fn drop(&mut self) {
        CALLING.with(|c| c.set(self.previous));
    }
}

/// A registered context, freed (after unregistering) when dropped. Its address is what the
/// FMU gets as `componentEnvironment`; it must outlive every call that may log through it,
/// which for an instance means until fmi2FreeInstance has returned.
pub(crate) struct OwnedContext {
    ptr: NonNull<LogContext>,
}

// SAFETY: the context is only read through `&LogContext` (its mutable parts are behind a
// Mutex) and its handler is Send + Sync, so it may be used and dropped from any thread.
unsafe impl Send for OwnedContext {}
// SAFETY: as above; shared references only read through the Mutex.
unsafe impl Sync for OwnedContext {}

impl OwnedContext {
    pub(crate) fn new(fmu: Arc<str>, keep: usize, on_line: Option<LineHandler>) -> OwnedContext {
        OwnedContext::for_instance(fmu, "", keep, on_line)
    }

    /// A context whose lines are attributed to `instance` when the logger does not name it.
    pub(crate) fn for_instance(
        fmu: Arc<str>,
        instance: &str,
        keep: usize,
        on_line: Option<LineHandler>,
    ) -> OwnedContext {
        install_dispatch();
        let boxed = Box::new(LogContext {
            fmu,
            instance: instance.to_string(),
            lines: Mutex::new(VecDeque::with_capacity(keep)),
            keep,
            on_line,
        });
        let ptr = NonNull::from(Box::leak(boxed));
        live()
            .get_or_insert_with(HashSet::new)
            .insert(ptr.as_ptr() as usize);
        OwnedContext { ptr }
    }

    /// The value to pass as `componentEnvironment`.
    pub(crate) fn environment(&self) -> *mut c_void {
        self.ptr.as_ptr() as *mut c_void
    }

    fn context(&self) -> &LogContext {
        // SAFETY: the pointer came from Box::leak and is freed only in Drop.
        unsafe { self.ptr.as_ref() }
    }

    /// The most recent line logged with an error status (fmi2Discard, fmi2Error, fmi2Fatal).
    pub(crate) fn last_error(&self) -> Option<LogLine> {
        let lines = self.context().lines.lock().ok()?;
        lines
            .iter()
            .rev()
            .find(|l| matches!(l.status, Status::Discard | Status::Error | Status::Fatal))
            .cloned()
    }

    /// The most recent lines, oldest first.
    pub(crate) fn recent(&self) -> Vec<LogLine> {
        self.context()
            .lines
            .lock()
            .map(|l| l.iter().cloned().collect())
            .unwrap_or_default()
    }
}

impl Drop for OwnedContext {
    fn drop(&mut self) {
        // Unregister first, under the lock, so that no message can be on its way to it.
        if let Some(set) = live().as_mut() {
            set.remove(&(self.ptr.as_ptr() as usize));
        }
        // SAFETY: leaked in `new`, no longer reachable through the registry, freed once.
        drop(unsafe { Box::from_raw(self.ptr.as_ptr()) });
    }
}

pub(crate) fn text(ptr: *const c_char) -> String {
    if ptr.is_null() {
        return String::new();
    }
    // SAFETY: the caller (the shim, or the FMU through a Get) passes a NUL-terminated string
    // valid for the duration of the call.
    unsafe { CStr::from_ptr(ptr) }
        .to_string_lossy()
        .into_owned()
}

/// Hands the shim its dispatcher, once per process, before the first environment exists.
fn install_dispatch() {
    static INSTALL: Once = Once::new();
    // SAFETY: `dispatch` has the signature the shim declares and lives for the process.
    INSTALL.call_once(|| unsafe { ffi::fmi_import_set_log_dispatch(Some(dispatch)) });
}

/// The Rust end of the logger: the shim calls it with the formatted message and the
/// `componentEnvironment` the FMU passed, which is checked against the registry before use.
unsafe extern "C" fn dispatch(
    env: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // A panic must not unwind into C; a lost log line is the lesser harm.
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let line = LogLine {
            instance: text(instance_name),
            status: decode_status(status),
            version: FmiVersion::Fmi2,
            category: text(category),
            message: text(message),
        };
        route(env, line, false);
    }));
}

/// The FMI 3.0 logger (`fmi3LogMessageCallback`), passed to fmi3InstantiateCoSimulation: the
/// line goes where its environment says, with that context's instance name. A status outside
/// fmi3Status (FMI 2.0's fmi2Pending included) is taken as fmi3Error.
pub(crate) unsafe extern "C" fn log_message3(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // A panic must not unwind into C; a lost log line is the lesser harm.
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let status = match fmi3_types::Status::from_c(status) {
            Some(s) => decode_status(s.to_c()),
            None => Status::Error,
        };
        let line = LogLine {
            instance: String::new(),
            status,
            version: FmiVersion::Fmi3,
            category: text(category),
            message: text(message),
        };
        route(env, line, true);
    }));
}

/// Delivers a line to the live context `env` points to (naming its instance when `named_by_env`),
/// or prints it as unattributed.
fn route(env: *mut c_void, mut line: LogLine, named_by_env: bool) {
    let guard = live();
    if guard
        .as_ref()
        .is_some_and(|set| set.contains(&(env as usize)))
    {
        // SAFETY: a registered address is a live context; the lock held here keeps it
        // from being unregistered and freed while the line is delivered.
        let context = unsafe { &*(env as *const LogContext) };
        if named_by_env {
            line.instance = context.instance.clone();
        }
        deliver(context, line);
        return;
    }
    let calling = CALLING.with(Cell::get);
    let fmu = if calling.is_null() {
        "an FMU outside any call of this importer".to_string()
    } else if guard
        .as_ref()
        .is_some_and(|set| set.contains(&(calling as usize)))
    {
        // SAFETY: registered, hence live, while the lock is held.
        format!("FMU {}", unsafe { &*calling }.fmu)
    } else {
        "an FMU whose instance is gone".to_string()
    };
    drop(guard);
    let what = if named_by_env {
        "instanceEnvironment"
    } else {
        "componentEnvironment"
    };
    eprintln!(
        "warning: unattributed log message from {fmu} (its {what} {env:p} is not one this \
             importer passed): {line}"
    );
}

fn deliver(context: &LogContext, line: LogLine) {
    if let Some(handler) = &context.on_line {
        handler(&line);
    }
    if context.keep == 0 {
        return;
    }
    if let Ok(mut lines) = context.lines.lock() {
        if lines.len() == context.keep {
            lines.pop_front();
        }
        lines.push_back(line);
    }
}

/// A registered log environment for callers that call FMU functions themselves (tests,
/// benches): pass [`LogTap::callbacks`] to fmi2Instantiate, read what was logged with
/// [`LogTap::lines`]. Keep it alive until fmi2FreeInstance has returned.
pub struct LogTap {
    owned: OwnedContext,
}

impl LogTap {
    /// Keeps the last `keep` lines, and calls `on_line` for each.
    pub fn new(keep: usize, on_line: Option<LineHandler>) -> LogTap {
        LogTap {
            owned: OwnedContext::new(Arc::from("(tap)"), keep, on_line),
        }
    }

    /// fmi2CallbackFunctions whose logger writes into this tap.
    pub fn callbacks(&self) -> ffi::CallbackFunctions {
        ffi::CallbackFunctions {
            logger: Some(ffi::fmi_import_fmi2_logger),
            allocate_memory: Some(ffi::fmi_import_fmi2_allocate_memory),
            free_memory: Some(ffi::fmi_import_fmi2_free_memory),
            step_finished: None,
            component_environment: self.owned.environment(),
        }
    }

    /// The lines kept so far, oldest first.
    pub fn lines(&self) -> Vec<LogLine> {
        self.owned.recent()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CString;

    #[test]
    fn statuses_map_from_c_values() {
        assert_eq!(decode_status(0), Status::Ok);
        assert_eq!(decode_status(1), Status::Warning);
        assert_eq!(decode_status(2), Status::Discard);
        assert_eq!(decode_status(3), Status::Error);
        assert_eq!(decode_status(4), Status::Fatal);
        assert_eq!(decode_status(5), Status::Pending);
        assert_eq!(decode_status(17), Status::Error);
        assert_eq!(Status::Discard.to_string(), "fmi2Discard");
    }

    #[test]
    fn the_shim_formats_printf_arguments_and_keeps_the_last_lines() {
        let seen: Arc<Mutex<Vec<String>>> = Arc::default();
        let sink = seen.clone();
        let tap = LogTap::new(
            2,
            Some(Arc::new(move |l: &LogLine| {
                sink.lock().unwrap().push(l.to_string())
            })),
        );
        let env = tap.owned.environment();
        let long = "y".repeat(3000);
        let c_long = CString::new(long.clone()).unwrap();
        for i in 0..3 {
            // SAFETY: the format matches its arguments; every string is NUL-terminated.
            unsafe {
                ffi::fmi_import_fmi2_logger(
                    env,
                    c"inst".as_ptr(),
                    1,
                    c"logStatusWarning".as_ptr(),
                    c"step %d of %s: %.3f%%".as_ptr(),
                    i as c_int,
                    c"three".as_ptr(),
                    12.5f64,
                );
            }
        }
        // SAFETY: as above; a message longer than the shim's stack buffer.
        unsafe {
            ffi::fmi_import_fmi2_logger(
                env,
                c"inst".as_ptr(),
                3,
                c"logError".as_ptr(),
                c"%s".as_ptr(),
                c_long.as_ptr(),
            );
        }
        let printed = seen.lock().unwrap().clone();
        assert_eq!(printed.len(), 4);
        assert_eq!(
            printed[0],
            "[inst] fmi2Warning logStatusWarning: step 0 of three: 12.500%"
        );
        let lines = tap.lines();
        assert_eq!(lines.len(), 2, "only the last two lines are kept");
        assert_eq!(lines[0].message, "step 2 of three: 12.500%");
        assert_eq!(lines[1].message, long);
        assert_eq!(lines[1].status, Status::Error);
        assert_eq!(lines[1].category, "logError");
    }

    /// An environment that is not a live registered context is never dereferenced: here a
    /// pointer to memory laid out like the old environment struct (a function pointer first),
    /// a dangling address and NULL. Nothing reaches a tap.
    #[test]
    fn unknown_environments_are_never_dereferenced() {
        let tap = LogTap::new(4, None);
        let bogus: [usize; 2] = [
            ffi::fmi_import_fmi2_allocate_memory as *const () as usize,
            0,
        ];
        for env in [
            bogus.as_ptr() as *mut c_void,
            0x10 as *mut c_void,
            std::ptr::null_mut(),
        ] {
            // SAFETY: the format has no conversions; every string is NUL-terminated.
            unsafe {
                ffi::fmi_import_fmi2_logger(
                    env,
                    c"inst".as_ptr(),
                    3,
                    c"logError".as_ptr(),
                    c"FMI function not supported: fmi2GetBooleanStatus".as_ptr(),
                );
            }
        }
        assert!(tap.lines().is_empty());
    }
}
