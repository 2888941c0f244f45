//! The C boundary: every `extern "C"` fmi2 function of an FMU forwards to one generic function
//! here (emitted by [`export_fmi2!`](crate::export_fmi2)), which
//! 1. reads the [`Header`] behind the component pointer with a raw, unaligned read before it
//!    forms any reference, and refuses (fmi2Error) NULL, a pointer whose header is not one of
//!    ours, and an instance or FMU state of another FMU built on this layer;
//! 2. turns C arrays and strings into slices (`nvr > 0` with a NULL array: fmi2Error),
//! 3. runs the safe [`Instance`] method inside a panic boundary: a panic becomes fmi2Error
//!    (NULL from fmi2Instantiate), is logged, and poisons the instance.
//!
//! # The header
//!
//! Every instance and every FMU state that an FMU built on this layer hands out starts with a
//! `#[repr(C)]` [`Header`]: a magic number common to all of them ([`HEADER_MAGIC`]), the
//! layout version of the headers ([`HEADER_LAYOUT`]), what the object is (instance or FMU
//! state) and a tag that differs per model (FNV-1a of the `modelIdentifier`, computed at
//! compile time). An instance's header ([`InstanceHeader`]) goes on with the importer's
//! logger callback, its `componentEnvironment` and the instance name (a NUL-terminated string
//! owned by the instance), so that *either* library can log through it.
//!
//! So when an importer passes the controller's instance to the plant's fmi2DoStep (both
//! libraries loaded in one process), the plant sees our magic and layout with another tag,
//! returns fmi2Error, and logs why through the callbacks of the instance the header names. A
//! pointer whose magic or layout version is not ours gets fmi2Error silently: there is nothing
//! to log through. An FMU state of another FMU is refused and logged through the instance it
//! was passed with.
//!
//! # What cannot be checked
//!
//! The header check needs a pointer to readable memory. A pointer to freed memory (an
//! instance after fmi2FreeInstance, a state after fmi2FreeFMUstate) or to anything that is
//! not an object of ours cannot be recognised: passing one is the caller's error, and what
//! then happens is undefined. The FMI 2.0 standard makes the same demand of the importer.
//!
//! In the `# Safety` sections below, "`c` a live instance" means what `instance_ptr` asks:
//! NULL, a live instance of any FMU built on this layer, or other readable memory of at least
//! the size of a [`Header`]; a state likewise (as `state_at`).
//!
//! All of the export side's `unsafe` is in this module (the export macro included); every
//! other module of the crate forbids it. Every `unsafe` block says why it is sound in a
//! `// SAFETY:` comment.

#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::marker::PhantomData;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use crate::describe::ModelGuid;
use crate::instance::{Instance, InstantiateArgs};
use crate::logger::{escape_percent, Category, Logger};
use crate::machine::Call;
use crate::snapshot::{fnv1a, Snapshot};
use crate::types::*;
use crate::Model;

/// The first eight bytes of every instance and FMU state of every FMU built on this layer.
pub const HEADER_MAGIC: u64 = u64::from_le_bytes(*b"fmi2rsHd");
/// The layout version of [`Header`] and [`InstanceHeader`]: a library with another layout is
/// treated as foreign (nothing of its headers beyond the magic is read).
pub const HEADER_LAYOUT: u32 = 1;

/// What a header heads.
const KIND_INSTANCE: u32 = 1;
const KIND_STATE: u32 = 2;

/// The per-model tag of the header: FNV-1a of the `modelIdentifier`, a compile-time constant.
struct Tag<M>(PhantomData<M>);

impl<M: Model> Tag<M> {
    const VALUE: u64 = fnv1a(M::INFO.model_identifier.as_bytes());
}

/// The tag of the model `M` in its headers.
pub fn model_tag<M: Model>() -> u64 {
    Tag::<M>::VALUE
}

/// The common first field of every [`Instance`] and [`Snapshot`].
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Header {
    magic: u64,
    layout: u32,
    kind: u32,
    tag: u64,
}

impl Header {
    fn new<M: Model>(kind: u32) -> Header {
        Header {
            magic: HEADER_MAGIC,
            layout: HEADER_LAYOUT,
            kind,
            tag: model_tag::<M>(),
        }
    }

    /// The header of an FMU state of `M`.
    pub fn state<M: Model>() -> Header {
        Header::new::<M>(KIND_STATE)
    }

    /// Whether the magic and layout version are ours, so that the rest can be read.
    fn is_ours(&self) -> bool {
        self.magic == HEADER_MAGIC && self.layout == HEADER_LAYOUT
    }
}

/// The first field of every [`Instance`]: the common [`Header`], then what any library of
/// ours needs to log through this instance's importer.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct InstanceHeader {
    header: Header,
    logger: Option<CallbackLogger>,
    environment: Fmi2ComponentEnvironment,
    /// Points to the NUL-terminated name owned by the instance's [`Logger`].
    instance_name: *const c_char,
}

// SAFETY: the pointers are only read by `log_through_header` and handed back to the
// importer's own callback; the FMI standard lets an importer call an instance from any
// thread, one call at a time.
unsafe impl Send for InstanceHeader {}

impl InstanceHeader {
    /// The header of an instance of `M` that logs through `logger`. The header points to the
    /// logger's instance name, so the logger must live as long as the header.
    pub fn new<M: Model>(logger: &Logger) -> InstanceHeader {
        let callback = logger.callback();
        InstanceHeader {
            header: Header::new::<M>(KIND_INSTANCE),
            logger: callback.map(|c| c.function),
            environment: callback.map_or(ptr::null_mut(), |c| c.environment),
            instance_name: logger.instance_name_c().as_ptr(),
        }
    }
}

/// The importer's `fmi2CallbackLogger` with its `componentEnvironment`: the one way the safe
/// code of the layer calls into the importer ([`Logger`] holds one). Only this module makes
/// one, from the callbacks the importer passed to fmi2Instantiate.
#[derive(Debug, Clone, Copy)]
pub struct LogCallback {
    function: CallbackLogger,
    environment: Fmi2ComponentEnvironment,
}

// SAFETY: the environment pointer is only handed back to the importer's own callback; the
// FMI standard lets the importer call an instance from any thread, one call at a time.
unsafe impl Send for LogCallback {}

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
    fn from_callbacks(callbacks: &CallbackFunctions) -> Option<LogCallback> {
        callbacks.logger.map(|function| LogCallback {
            function,
            environment: callbacks.component_environment,
        })
    }

    /// Pass one message on. The message is the printf format and should have every `%`
    /// doubled ([`escape_percent`]); one that still holds a conversion is passed as the
    /// argument of a `"%s"` format instead, so no variadic argument is ever read that was
    /// not passed.
    pub fn call(&self, instance_name: &CStr, status: Status, category: &CStr, message: &CStr) {
        if has_conversion(message) {
            // SAFETY: the callback is the importer's fmi2CallbackLogger, valid (by the FMI
            // calling contract) for the life of the instance, with its own environment; every
            // string is NUL-terminated and outlives the call; the format "%s" reads exactly
            // the one string argument passed.
            unsafe {
                (self.function)(
                    self.environment,
                    instance_name.as_ptr(),
                    status.to_c(),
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
                    status.to_c(),
                    category.as_ptr(),
                    message.as_ptr(),
                )
            }
        }
    }
}

/// The text of a panic payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// The common header behind a non-NULL component or FMU-state pointer, read without forming a
/// reference (the pointer need not be aligned for it).
///
/// # Safety
/// `p` must point to at least `size_of::<Header>()` readable bytes.
unsafe fn read_header(p: *const c_void) -> Header {
    // SAFETY: per the contract; `Header` is plain old data, valid for any bit pattern.
    unsafe { ptr::read_unaligned(p as *const Header) }
}

/// Log an fmi2Error through the callbacks that an instance header of another FMU names.
///
/// # Safety
/// `h` must be the header of a live instance of one of our libraries (same magic and layout).
unsafe fn log_through_header(h: &InstanceHeader, message: std::fmt::Arguments<'_>) {
    let Some(function) = h.logger else {
        return;
    };
    let callback = LogCallback {
        function,
        environment: h.environment,
    };
    let name = if h.instance_name.is_null() {
        c""
    } else {
        // SAFETY: per the contract, the name is the NUL-terminated string the live instance
        // owns.
        unsafe { CStr::from_ptr(h.instance_name) }
    };
    let text = CString::new(escape_percent(&message.to_string())).unwrap_or_default();
    let category = CString::new(Category::StatusError.name()).unwrap_or_default();
    callback.call(name, Status::Error, &category, &text);
}

/// The instance of `M` behind a component pointer, without forming a reference. `None` for
/// NULL, for a pointer whose header is not ours (silently) and for an instance of another
/// FMU built on this layer (logged through that instance's callbacks).
///
/// # Safety
/// `c` must be NULL or point to a live instance (of any FMU built on this layer) or to other
/// readable memory of at least the size of a [`Header`]. A freed instance is the caller's
/// error and cannot be detected.
unsafe fn instance_ptr<M: Model>(c: Fmi2Component, function: &str) -> Option<*mut Instance<M>> {
    if c.is_null() {
        return None;
    }
    // SAFETY: per the contract, `c` points to readable memory of at least a header.
    let h = unsafe { read_header(c) };
    if !h.is_ours() || h.kind != KIND_INSTANCE {
        return None;
    }
    if h.tag == model_tag::<M>() {
        return Some(c as *mut Instance<M>);
    }
    // SAFETY: magic, layout and kind say that `c` is an instance of one of our libraries, which
    // starts with an `InstanceHeader` of this layout.
    let ih = unsafe { ptr::read_unaligned(c as *const InstanceHeader) };
    // SAFETY: `ih` is the header of that live instance.
    unsafe {
        log_through_header(
            &ih,
            format_args!(
                "{function}: the component is an instance of another FMU, not of {}; the call is \
                 refused (pass each instance only to the functions of the FMU that created it)",
                M::INFO.model_identifier
            ),
        )
    };
    None
}

/// Run `body` on the instance behind `c` inside the panic boundary: the check of the pointer,
/// the body and the poisoning after a panic all run inside it.
///
/// # Safety
/// As `instance_ptr`.
unsafe fn guarded<M: Model, R>(
    c: Fmi2Component,
    function: &'static str,
    fail: R,
    body: impl FnOnce(&mut Instance<M>) -> R,
) -> R {
    let mut target: Option<*mut Instance<M>> = None;
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: forwarded contract of `instance_ptr`.
        let ptr = unsafe { instance_ptr::<M>(c, function) }?;
        target = Some(ptr);
        // SAFETY: `ptr` is a live instance of `M`; the importer makes one call at a time per
        // instance, so this is the only reference to it.
        Some(body(unsafe { &mut *ptr }))
    }));
    match result {
        Ok(Some(r)) => r,
        Ok(None) => fail,
        Err(payload) => {
            if let Some(ptr) = target {
                let _ = catch_unwind(AssertUnwindSafe(|| {
                    // SAFETY: the reference held by the body ended with the unwind.
                    unsafe { &mut *ptr }.poison(function, &panic_message(payload.as_ref()));
                }));
            }
            fail
        }
    }
}

/// A C array as a slice; `None` for a NULL pointer with `n > 0`.
///
/// # Safety
/// A non-NULL `p` must point to `n` valid elements for the duration of the call.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: per the contract, `p` points to `n` initialised elements.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// A mutable C array as a slice; `None` for a NULL pointer with `n > 0`.
///
/// # Safety
/// A non-NULL `p` must point to `n` writable elements for the duration of the call.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: per the contract, `p` points to `n` writable elements.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// A C string, `None` for NULL.
///
/// # Safety
/// A non-NULL `p` must point to a NUL-terminated string valid for the duration of the call.
unsafe fn string<'a>(p: *const c_char) -> Option<std::borrow::Cow<'a, str>> {
    if p.is_null() {
        None
    } else {
        // SAFETY: per the contract, `p` is NUL-terminated.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy())
    }
}

fn null_array<M: Model>(inst: &Instance<M>, function: &str, array: &str, n: usize) -> Status {
    inst.usage(
        function,
        format_args!("{array} is NULL while its length is {n}"),
    )
}

/// fmi2GetTypesPlatform.
pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion.
pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2Instantiate. `guid_cell` is the model's GUID, derived once per process (a `static`
/// emitted by [`export_fmi2!`](crate::export_fmi2)).
///
/// Refused with NULL (FMI 2.0, section 2.1.5): a NULL `functions` or `functions->logger`
/// (silently: there is nothing to log through), a NULL `instanceName` or one with no
/// character other than white space (logged), and everything [`Instance::instantiate`]
/// refuses (logged).
///
/// # Safety
/// The string arguments must be NULL or NUL-terminated; `functions` NULL or a valid struct.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<M: Model>(
    guid_cell: &ModelGuid<M>,
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const CallbackFunctions,
    visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return None;
        }
        // SAFETY: a non-NULL `functions` points to a valid struct (contract); it is copied,
        // because the importer's struct is only guaranteed for the duration of this call.
        let callbacks = unsafe { functions.read() };
        let logger = LogCallback::from_callbacks(&callbacks)?;
        // SAFETY: per the contract of this function.
        let Some(name) = (unsafe { string(instance_name) }) else {
            Logger::new(Some(logger), "", false).log(
                Status::Error,
                Category::StatusError,
                format_args!("fmi2Instantiate: instanceName is NULL; FMI 2.0 requires a name"),
            );
            return None;
        };
        // SAFETY: as above.
        let guid = unsafe { string(guid) };
        // SAFETY: as above.
        let resources = unsafe { string(resource_location) };
        let inst = Instance::<M>::instantiate(InstantiateArgs {
            instance_name: &name,
            fmu_type,
            guid: guid.as_deref(),
            expected_guid: guid_cell.get(),
            resource_location: resources.as_deref(),
            logger: Some(logger),
            visible: visible != 0,
            logging_on: logging_on != 0,
        })
        .ok()?;
        Some(Box::into_raw(Box::new(inst)) as Fmi2Component)
    }));
    result.ok().flatten().unwrap_or(ptr::null_mut())
}

/// fmi2FreeInstance, wholly inside the panic boundary: the check of the pointer, the state
/// check, the log line and the drop of the instance (a panic in the model's `Drop` is caught
/// and logged).
///
/// # Safety
/// `c` must be NULL or a live instance (as `instance_ptr`); it is invalid afterwards. A
/// second fmi2FreeInstance of the same pointer is a use of freed memory, the caller's error.
pub unsafe fn free_instance<M: Model>(c: Fmi2Component) {
    const F: &str = "fmi2FreeInstance";
    // The live instance until its drop begins, then a copy of its logger.
    let mut target: Option<*mut Instance<M>> = None;
    let mut logger: Option<Logger> = None;
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: forwarded contract.
        let Some(ptr) = (unsafe { instance_ptr::<M>(c, F) }) else {
            return;
        };
        target = Some(ptr);
        // SAFETY: `ptr` is a live instance of `M`, the only reference to it.
        let inst = unsafe { &mut *ptr };
        if inst.check(Call::FreeInstance, F).is_err() {
            return;
        }
        inst.event(format_args!("{F}"));
        logger = Some(inst.logger.clone());
        target = None;
        // SAFETY: `ptr` came from Box::into_raw in `instantiate`; by the contract it is freed
        // once, here, and not used afterwards.
        drop(unsafe { Box::from_raw(ptr) });
    }));
    if let Err(payload) = result {
        let _ = catch_unwind(AssertUnwindSafe(|| {
            let message = panic_message(payload.as_ref());
            if let Some(ptr) = target {
                // SAFETY: the drop had not begun, so the instance is alive; the reference
                // held by the closure ended with the unwind.
                unsafe { &mut *ptr }.poison(F, &message);
            } else if let Some(logger) = &logger {
                logger.log(
                    Status::Error,
                    Category::StatusError,
                    format_args!(
                        "{F}: internal error while freeing the instance (panic: {message})"
                    ),
                );
            }
        }));
    }
}

/// fmi2SetDebugLogging.
///
/// # Safety
/// `c` a live instance; `categories` NULL or `n` valid strings.
pub unsafe fn set_debug_logging<M: Model>(
    c: Fmi2Component,
    on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<M, _>(c, "fmi2SetDebugLogging", Status::Error, |inst| {
            let Some(list) = slice(categories, n) else {
                return null_array(inst, "fmi2SetDebugLogging", "categories[]", n);
            };
            let names: Vec<String> = list
                .iter()
                .map(|p| string(*p).map(|s| s.into_owned()).unwrap_or_default())
                .collect();
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            inst.set_debug_logging(on != 0, &refs)
        })
    }
}

/// fmi2SetupExperiment.
///
/// # Safety
/// `c` a live instance.
pub unsafe fn setup_experiment<M: Model>(
    c: Fmi2Component,
    tolerance_defined: Fmi2Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi2Boolean,
    stop_time: f64,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<M, _>(c, "fmi2SetupExperiment", Status::Error, |inst| {
            inst.setup_experiment(
                (tolerance_defined != 0).then_some(tolerance),
                start_time,
                (stop_time_defined != 0).then_some(stop_time),
            )
        })
    }
}

/// A function of one component argument (enter/exit initialisation, terminate, reset).
///
/// # Safety
/// `c` a live instance.
pub unsafe fn simple<M: Model>(
    c: Fmi2Component,
    function: &'static str,
    body: fn(&mut Instance<M>) -> Status,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe { guarded::<M, _>(c, function, Status::Error, body) }
}

/// The get and set functions of one base type: `$ptr` is the value array's pointer type and
/// `$slicer` turns it into a slice (`slice_mut` for get, `slice` for set).
macro_rules! access_fn {
    ($(#[$m:meta])* $name:ident, $ptr:ty, $slicer:ident, $method:ident, $fname:literal) => {
        $(#[$m])*
        /// # Safety
        /// `c` a live instance; `vr` and `value` NULL or `nvr` valid elements.
        pub unsafe fn $name<M: Model>(
            c: Fmi2Component,
            vr: *const Fmi2ValueReference,
            nvr: usize,
            value: $ptr,
        ) -> Status {
            // SAFETY: forwarded contract.
            unsafe {
                guarded::<M, _>(c, $fname, Status::Error, |inst| {
                    let Some(vrs) = slice(vr, nvr) else {
                        return null_array(inst, $fname, "vr[]", nvr);
                    };
                    let Some(values) = $slicer(value, nvr) else {
                        return null_array(inst, $fname, "value[]", nvr);
                    };
                    inst.$method(vrs, values)
                })
            }
        }
    };
}

access_fn!(
    /// fmi2GetReal.
    get_real, *mut f64, slice_mut, get_real, "fmi2GetReal"
);
access_fn!(
    /// fmi2GetInteger.
    get_integer, *mut c_int, slice_mut, get_integer, "fmi2GetInteger"
);
access_fn!(
    /// fmi2GetBoolean.
    get_boolean, *mut Fmi2Boolean, slice_mut, get_boolean, "fmi2GetBoolean"
);
access_fn!(
    /// fmi2SetReal.
    set_real, *const f64, slice, set_real, "fmi2SetReal"
);
access_fn!(
    /// fmi2SetInteger.
    set_integer, *const c_int, slice, set_integer, "fmi2SetInteger"
);
access_fn!(
    /// fmi2SetBoolean.
    set_boolean, *const Fmi2Boolean, slice, set_boolean, "fmi2SetBoolean"
);

/// fmi2GetString / fmi2SetString (no String variables: any value reference is refused).
///
/// # Safety
/// `c` a live instance; `vr` and `value` NULL or `nvr` valid elements.
pub unsafe fn string_access<M: Model>(
    c: Fmi2Component,
    function: &'static str,
    call: Call,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const c_void,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<M, _>(c, function, Status::Error, |inst| {
            let Some(vrs) = slice(vr, nvr) else {
                return null_array(inst, function, "vr[]", nvr);
            };
            if nvr > 0 && value.is_null() {
                return null_array(inst, function, "value[]", nvr);
            }
            inst.string_access(function, call, vrs)
        })
    }
}

/// fmi2DoStep.
///
/// # Safety
/// `c` a live instance.
pub unsafe fn do_step<M: Model>(
    c: Fmi2Component,
    t: f64,
    h: f64,
    _no_set_prior: Fmi2Boolean,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe { guarded::<M, _>(c, "fmi2DoStep", Status::Error, |inst| inst.do_step(t, h)) }
}

/// The shared body of the status queries: check the out-pointer, ask, write the answer.
///
/// # Safety
/// `c` a live instance; `value` NULL or writable.
unsafe fn status_query<M: Model, T>(
    c: Fmi2Component,
    function: &'static str,
    value: *mut T,
    query: impl FnOnce(&Instance<M>) -> Result<T, Status>,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<M, _>(c, function, Status::Error, |inst| {
            if value.is_null() {
                return null_array(inst, function, "value", 1);
            }
            match query(inst) {
                Ok(x) => {
                    // SAFETY: `value` is non-NULL and writable per the contract.
                    *value = x;
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// fmi2GetStatus.
///
/// # Safety
/// `c` a live instance; `value` NULL or writable.
pub unsafe fn get_status<M: Model>(c: Fmi2Component, kind: c_int, value: *mut c_int) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        status_query::<M, _>(c, "fmi2GetStatus", value, |i| {
            i.get_status(kind).map(|s| s as c_int)
        })
    }
}

/// fmi2GetRealStatus.
///
/// # Safety
/// `c` a live instance; `value` NULL or writable.
pub unsafe fn get_real_status<M: Model>(c: Fmi2Component, kind: c_int, value: *mut f64) -> Status {
    // SAFETY: forwarded contract.
    unsafe { status_query::<M, _>(c, "fmi2GetRealStatus", value, |i| i.get_real_status(kind)) }
}

/// fmi2GetBooleanStatus.
///
/// # Safety
/// `c` a live instance; `value` NULL or writable.
pub unsafe fn get_boolean_status<M: Model>(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Boolean,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        status_query::<M, _>(c, "fmi2GetBooleanStatus", value, |i| {
            i.get_boolean_status(kind).map(Fmi2Boolean::from)
        })
    }
}

/// fmi2GetIntegerStatus / fmi2GetStringStatus.
///
/// # Safety
/// `c` a live instance.
pub unsafe fn other_status<M: Model>(
    c: Fmi2Component,
    function: &'static str,
    kind: c_int,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<M, _>(c, function, Status::Error, |inst| {
            inst.other_status(function, kind)
        })
    }
}

/// The functions of capabilities the FMU does not claim.
///
/// # Safety
/// `c` a live instance.
pub unsafe fn unsupported<M: Model>(
    c: Fmi2Component,
    function: &'static str,
    call: Call,
    capability: &'static str,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<M, _>(c, function, Status::Error, |inst| {
            inst.unsupported(function, call, capability)
        })
    }
}

/// What the header behind an `fmi2FMUstate` says.
enum StateAt<'a, M: Model> {
    Null,
    /// A state of `M`.
    Ours(&'a mut Snapshot<M>),
    /// A state of another FMU built on this layer.
    OtherFmu,
    /// An instance (of any FMU built on this layer) passed as a state.
    Instance,
    /// Magic or layout version not ours.
    Unknown,
}

impl<M: Model> StateAt<'_, M> {
    /// The refusal of anything but a state of `M`, logged through `inst`.
    fn refuse(&self, inst: &Instance<M>, function: &str) -> Status {
        let why = match self {
            StateAt::Null => "is NULL".to_string(),
            StateAt::Ours(_) => "is a state of this FMU".to_string(),
            StateAt::OtherFmu => format!(
                "is a state of another FMU, not of {}",
                M::INFO.model_identifier
            ),
            StateAt::Instance => "is an instance (fmi2Component), not an FMU state".to_string(),
            StateAt::Unknown => "is not an FMU state of this FMU".to_string(),
        };
        inst.usage(function, format_args!("FMUstate {why}"))
    }
}

/// Look at the header behind an `fmi2FMUstate` before forming any reference.
///
/// # Safety
/// `s` must be NULL, a live state from [`get_fmu_state`] / [`deserialize_fmu_state`] of any
/// FMU built on this layer, or other readable memory of at least the size of a [`Header`]. A
/// freed state is the caller's error and cannot be detected.
unsafe fn state_at<'a, M: Model>(s: Fmi2FmuState) -> StateAt<'a, M> {
    if s.is_null() {
        return StateAt::Null;
    }
    // SAFETY: per the contract, `s` points to readable memory of at least a header.
    let h = unsafe { read_header(s) };
    if !h.is_ours() {
        return StateAt::Unknown;
    }
    match (h.kind, h.tag == model_tag::<M>()) {
        // SAFETY: magic, layout, kind and tag say that `s` is a live `Snapshot<M>` boxed by
        // this library; the importer makes one call at a time per instance and state.
        (KIND_STATE, true) => StateAt::Ours(unsafe { &mut *(s as *mut Snapshot<M>) }),
        (KIND_STATE, false) => StateAt::OtherFmu,
        (KIND_INSTANCE, _) => StateAt::Instance,
        _ => StateAt::Unknown,
    }
}

/// fmi2GetFMUstate: a new state, or an update of the state of this FMU that `*state` points
/// to (a state of another FMU there is refused).
///
/// # Safety
/// `c` a live instance; `state` NULL or a valid pointer to an `fmi2FMUstate` (NULL or as
/// `state_at`).
pub unsafe fn get_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Status {
    const F: &str = "fmi2GetFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<M, _>(c, F, Status::Error, |inst| {
            if state.is_null() {
                return null_array(inst, F, "FMUstate", 1);
            }
            match state_at::<M>(*state) {
                StateAt::Ours(existing) => inst.update_fmu_state(existing),
                StateAt::Null | StateAt::Unknown => match inst.get_fmu_state() {
                    Ok(snap) => {
                        *state = Box::into_raw(Box::new(snap)) as Fmi2FmuState;
                        Status::Ok
                    }
                    Err(s) => s,
                },
                other => other.refuse(inst, F),
            }
        })
    }
}

/// fmi2SetFMUstate.
///
/// # Safety
/// `c` a live instance; `state` as `state_at`.
pub unsafe fn set_fmu_state<M: Model>(c: Fmi2Component, state: Fmi2FmuState) -> Status {
    const F: &str = "fmi2SetFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<M, _>(c, F, Status::Error, |inst| match state_at::<M>(state) {
            StateAt::Ours(snap) => inst.set_fmu_state(snap),
            other => other.refuse(inst, F),
        })
    }
}

/// fmi2FreeFMUstate.
///
/// # Safety
/// `c` a live instance; `state` NULL or a valid pointer to NULL or a state (as `state_at`),
/// which is invalid afterwards.
pub unsafe fn free_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Status {
    const F: &str = "fmi2FreeFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<M, _>(c, F, Status::Error, |inst| {
            if let Err(s) = inst.check(Call::FmuState, F) {
                return s;
            }
            if state.is_null() {
                return Status::Ok;
            }
            match state_at::<M>(*state) {
                StateAt::Null => Status::Ok,
                StateAt::Ours(snap) => {
                    // SAFETY: the state was boxed by `get_fmu_state` / `deserialize_fmu_state`
                    // of this library and, by the contract, is freed once.
                    drop(Box::from_raw(snap as *mut Snapshot<M>));
                    *state = ptr::null_mut();
                    Status::Ok
                }
                other => other.refuse(inst, F),
            }
        })
    }
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// `c` a live instance; `state` as `state_at`; `size` NULL or writable.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<M, _>(c, F, Status::Error, |inst| {
            if let Err(s) = inst.check(Call::FmuState, F) {
                return s;
            }
            if size.is_null() {
                return null_array(inst, F, "size", 1);
            }
            match state_at::<M>(state) {
                StateAt::Ours(snap) => {
                    *size = snap.serialize().len();
                    Status::Ok
                }
                other => other.refuse(inst, F),
            }
        })
    }
}

/// fmi2SerializeFMUstate.
///
/// # Safety
/// `c` a live instance; `state` as `state_at`; `bytes` NULL or `size` writable bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: usize,
) -> Status {
    const F: &str = "fmi2SerializeFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<M, _>(c, F, Status::Error, |inst| {
            if let Err(s) = inst.check(Call::FmuState, F) {
                return s;
            }
            let snap = match state_at::<M>(state) {
                StateAt::Ours(snap) => snap,
                other => return other.refuse(inst, F),
            };
            let data = snap.serialize();
            if size < data.len() {
                return inst.usage(
                    F,
                    format_args!(
                        "the buffer holds {size} bytes, the state needs {} (ask \
                         fmi2SerializedFMUstateSize)",
                        data.len()
                    ),
                );
            }
            let Some(out) = slice_mut(bytes as *mut u8, data.len()) else {
                return null_array(inst, F, "serializedState[]", size);
            };
            out.copy_from_slice(&data);
            Status::Ok
        })
    }
}

/// fmi2DeSerializeFMUstate: into a new state, or into the state of this FMU that `*state`
/// points to (a state of another FMU there is refused).
///
/// # Safety
/// `c` a live instance; `bytes` NULL or `size` readable bytes; `state` NULL or a valid pointer
/// to NULL or a state (as `state_at`).
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<M, _>(c, F, Status::Error, |inst| {
            if let Err(s) = inst.check(Call::FmuState, F) {
                return s;
            }
            if state.is_null() {
                return null_array(inst, F, "FMUstate", 1);
            }
            let Some(data) = slice(bytes as *const u8, size) else {
                return null_array(inst, F, "serializedState[]", size);
            };
            let target = state_at::<M>(*state);
            if matches!(target, StateAt::OtherFmu | StateAt::Instance) {
                return target.refuse(inst, F);
            }
            match Snapshot::<M>::deserialize(data) {
                Ok(snap) => {
                    if let StateAt::Ours(existing) = target {
                        *existing = snap;
                    } else {
                        *state = Box::into_raw(Box::new(snap)) as Fmi2FmuState;
                    }
                    Status::Ok
                }
                Err(e) => inst.usage(F, format_args!("refused: {e}")),
            }
        })
    }
}

/// Copy `text` and a NUL into `buf` when it fits; return the text's length (0 on failure).
///
/// # Safety
/// `buf` NULL or `len` writable bytes.
unsafe fn export_text(text: Option<String>, buf: *mut c_char, len: usize) -> usize {
    let Some(text) = text else { return 0 };
    let bytes = text.as_bytes();
    if !buf.is_null() && len > bytes.len() {
        // SAFETY: `buf` has `len > bytes.len()` writable bytes per the contract.
        unsafe {
            std::ptr::copy_nonoverlapping(bytes.as_ptr(), buf as *mut u8, bytes.len());
            *buf.add(bytes.len()) = 0;
        }
    }
    bytes.len()
}

/// `fmi2rs_model_description`: the packager reads the XML out of the binary it ships. Writes
/// the NUL-terminated XML into `buf` when `len` is large enough and returns its length in
/// bytes (without the NUL); 0 if the description cannot be built.
///
/// # Safety
/// `buf` NULL or `len` writable bytes.
pub unsafe fn model_description_export<M: Model>(buf: *mut c_char, len: usize) -> usize {
    let now = crate::describe::generation_time_now();
    let text = catch_unwind(|| crate::describe::<M>(Some(&now)).ok().map(|md| md.to_xml()))
        .ok()
        .flatten();
    // SAFETY: forwarded contract.
    unsafe { export_text(text, buf, len) }
}

/// `fmi2rs_documentation`: `documentation/index.html`, as [`model_description_export`].
///
/// # Safety
/// `buf` NULL or `len` writable bytes.
pub unsafe fn documentation_export<M: Model>(buf: *mut c_char, len: usize) -> usize {
    let text = catch_unwind(|| {
        crate::describe::<M>(None)
            .ok()
            .map(|md| crate::describe::documentation_html::<M>(&md))
    })
    .ok()
    .flatten();
    // SAFETY: forwarded contract.
    unsafe { export_text(text, buf, len) }
}

/// Emit the 34 FMI 2.0 common and co-simulation functions (and the two functions the packager
/// reads the model description and documentation with) for the model type `$model`. Invoke
/// once, at the root of an FMU crate.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        /// The exported FMI 2.0 functions of this FMU (generated by `fmi2::export_fmi2!`).
        #[doc(hidden)]
        #[allow(non_snake_case, unsafe_code, clippy::missing_safety_doc)]
        pub mod fmi2_exports {
            #[allow(unused_imports)]
            use super::*;
            use ::std::ffi::{c_char, c_int, c_void};
            use $crate::ffi;
            use $crate::machine::Call;
            use $crate::types::*;
            type M = $model;

            /// The GUID of this binary, derived from its model description on the first
            /// fmi2Instantiate and kept for the life of the process.
            pub static FMI2_GUID: $crate::describe::ModelGuid<M> =
                $crate::describe::ModelGuid::new();

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                ffi::get_types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                ffi::get_version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: Fmi2Component,
                on: Fmi2Boolean,
                n: usize,
                categories: *const Fmi2String,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::set_debug_logging::<M>(c, on, n, categories) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: Fmi2String,
                fmu_type: c_int,
                guid: Fmi2String,
                resources: Fmi2String,
                functions: *const CallbackFunctions,
                visible: Fmi2Boolean,
                logging_on: Fmi2Boolean,
            ) -> Fmi2Component {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe {
                    ffi::instantiate::<M>(
                        &FMI2_GUID, name, fmu_type, guid, resources, functions, visible, logging_on,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::free_instance::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: Fmi2Component,
                tolerance_defined: Fmi2Boolean,
                tolerance: f64,
                start: f64,
                stop_defined: Fmi2Boolean,
                stop: f64,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe {
                    ffi::setup_experiment::<M>(
                        c,
                        tolerance_defined,
                        tolerance,
                        start,
                        stop_defined,
                        stop,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe {
                    ffi::simple::<M>(c, "fmi2EnterInitializationMode", |i| {
                        i.enter_initialization_mode()
                    })
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe {
                    ffi::simple::<M>(c, "fmi2ExitInitializationMode", |i| {
                        i.exit_initialization_mode()
                    })
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::simple::<M>(c, "fmi2Terminate", |i| i.terminate()) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::simple::<M>(c, "fmi2Reset", |i| i.reset()) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                nvr: usize,
                value: *mut f64,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::get_real::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                nvr: usize,
                value: *mut c_int,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::get_integer::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                nvr: usize,
                value: *mut Fmi2Boolean,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::get_boolean::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                nvr: usize,
                value: *mut Fmi2String,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe {
                    ffi::string_access::<M>(
                        c,
                        "fmi2GetString",
                        Call::GetValues,
                        vr,
                        nvr,
                        value as *const c_void,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                nvr: usize,
                value: *const f64,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::set_real::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                nvr: usize,
                value: *const c_int,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::set_integer::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                nvr: usize,
                value: *const Fmi2Boolean,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::set_boolean::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: Fmi2Component,
                vr: *const Fmi2ValueReference,
                nvr: usize,
                value: *const Fmi2String,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe {
                    ffi::string_access::<M>(
                        c,
                        "fmi2SetString",
                        Call::SetValues,
                        vr,
                        nvr,
                        value as *const c_void,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: Fmi2Component,
                state: *mut Fmi2FmuState,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::get_fmu_state::<M>(c, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: Fmi2Component,
                state: Fmi2FmuState,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::set_fmu_state::<M>(c, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: Fmi2Component,
                state: *mut Fmi2FmuState,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::free_fmu_state::<M>(c, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: Fmi2Component,
                state: Fmi2FmuState,
                size: *mut usize,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::serialized_fmu_state_size::<M>(c, state, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: Fmi2Component,
                state: Fmi2FmuState,
                bytes: *mut Fmi2Byte,
                size: usize,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::serialize_fmu_state::<M>(c, state, bytes, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: Fmi2Component,
                bytes: *const Fmi2Byte,
                size: usize,
                state: *mut Fmi2FmuState,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::deserialize_fmu_state::<M>(c, bytes, size, state) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: Fmi2Component,
                _unknown: *const Fmi2ValueReference,
                _n_unknown: usize,
                _known: *const Fmi2ValueReference,
                _n_known: usize,
                _dv_known: *const f64,
                _dv_unknown: *mut f64,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        "fmi2GetDirectionalDerivative",
                        Call::GetDirectionalDerivative,
                        "providesDirectionalDerivative=\"false\"",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: Fmi2Component,
                _vr: *const Fmi2ValueReference,
                _nvr: usize,
                _order: *const c_int,
                _value: *const f64,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        "fmi2SetRealInputDerivatives",
                        Call::SetRealInputDerivatives,
                        "canInterpolateInputs=\"false\"",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: Fmi2Component,
                _vr: *const Fmi2ValueReference,
                _nvr: usize,
                _order: *const c_int,
                _value: *mut f64,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        "fmi2GetRealOutputDerivatives",
                        Call::GetRealOutputDerivatives,
                        "maxOutputDerivativeOrder=\"0\"",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: Fmi2Component,
                t: f64,
                h: f64,
                no_set_prior: Fmi2Boolean,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::do_step::<M>(c, t, h, no_set_prior) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe {
                    ffi::unsupported::<M>(
                        c,
                        "fmi2CancelStep",
                        Call::CancelStep,
                        "canRunAsynchronuously=\"false\" (steps never stay in progress)",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: Fmi2Component,
                kind: c_int,
                value: *mut c_int,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::get_status::<M>(c, kind, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: Fmi2Component,
                kind: c_int,
                value: *mut f64,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::get_real_status::<M>(c, kind, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: Fmi2Component,
                kind: c_int,
                _value: *mut c_int,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::other_status::<M>(c, "fmi2GetIntegerStatus", kind) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: Fmi2Component,
                kind: c_int,
                value: *mut Fmi2Boolean,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::get_boolean_status::<M>(c, kind, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: Fmi2Component,
                kind: c_int,
                _value: *mut Fmi2String,
            ) -> Status {
                // SAFETY: the importer upholds the FMI calling contract.
                unsafe { ffi::other_status::<M>(c, "fmi2GetStringStatus", kind) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2rs_model_description(
                buf: *mut c_char,
                len: usize,
            ) -> usize {
                // SAFETY: the packager passes a buffer of `len` bytes or NULL.
                unsafe { ffi::model_description_export::<M>(buf, len) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2rs_documentation(buf: *mut c_char, len: usize) -> usize {
                // SAFETY: the packager passes a buffer of `len` bytes or NULL.
                unsafe { ffi::documentation_export::<M>(buf, len) }
            }
        }
    };
}
