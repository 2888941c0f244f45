//! The C mechanics every surface needs, whatever its FMI version: C arrays and strings as
//! slices, the boxed instance with its header, the check of an instance pointer, the guarded
//! access to the instance behind it, its release, and the text the packager reads out of the
//! binary. Generic over the [`Surface`], so an FMI 3.0 surface uses them as they are.
//!
//! # The instance header
//!
//! An instance handed to an importer is a [`Component`]: a `#[repr(C)]` [`InstanceHeader`]
//! (the common [`Header`], then one function that logs through this instance), then the core
//! [`Instance`]. When an importer passes the instance of one FMU built on this layer to the
//! functions of another (both libraries loaded in one process), the receiving library reads
//! the header with a raw, unaligned read before it forms any reference, sees our magic and
//! layout with another tag, refuses the call and logs why through that function, which the
//! *creating* library compiled: it knows its own instance and its importer's logger, so
//! neither library needs to know how the other's instance or logger is laid out. A pointer
//! whose magic or layout version is not ours gets the failure value silently: there is
//! nothing to log through.

use std::cell::Cell;
use std::ffi::{c_char, c_void, CStr};
use std::ptr;

use crate::boundary::{self, Failure};
use crate::header::{Header, Object, Seen};
use crate::logger::plain_text;
use crate::machine::Call;
use crate::surface::Surface;
use crate::{Category, Instance, Model, Status};

/// The function an instance's header carries: log an Error `message` (NUL-terminated, not yet
/// encoded for the importer) through the instance `component`. Compiled by the library that
/// made the instance.
pub type LogThrough = unsafe extern "C" fn(component: *const c_void, message: *const c_char);

/// The first field of every instance.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct InstanceHeader {
    header: Header,
    log_through: LogThrough,
}

/// An instance as handed to the importer: the header first, then the instance.
#[repr(C)]
pub struct Component<M: Model, S: Surface> {
    header: InstanceHeader,
    pub instance: Instance<M, S>,
}

impl<M: Model, S: Surface> Component<M, S> {
    /// The boxed instance, as the importer's pointer.
    pub fn into_raw(instance: Instance<M, S>) -> *mut c_void {
        let component = Component {
            header: InstanceHeader {
                header: Header::new::<M, S>(Object::Instance),
                log_through: log_through::<M, S>,
            },
            instance,
        };
        Box::into_raw(Box::new(component)) as *mut c_void
    }
}

/// [`LogThrough`] for a [`Component`] of `M` through `S`.
///
/// # Safety
/// `component` must be a live `Component<M, S>` of this library (the function is reached only
/// through that component's header), `message` NUL-terminated.
unsafe extern "C" fn log_through<M: Model, S: Surface>(
    component: *const c_void,
    message: *const c_char,
) {
    boundary::guard(
        || {
            // SAFETY: per the contract; logging reads the instance only.
            let component = unsafe { &*(component as *const Component<M, S>) };
            // SAFETY: per the contract, `message` is NUL-terminated.
            let message = unsafe { CStr::from_ptr(message) }.to_string_lossy();
            component.instance.logger().log(
                Status::Error,
                Category::StatusError,
                format_args!("{message}"),
            );
        },
        |_| {},
    )
}

/// The common header behind a non-NULL instance or FMU-state pointer, read without forming a
/// reference (the pointer need not be aligned for it).
///
/// # Safety
/// `p` must point to at least `size_of::<Header>()` readable bytes.
pub unsafe fn read_header(p: *const c_void) -> Header {
    // SAFETY: per the contract; `Header` is plain old data, valid for any bit pattern.
    unsafe { ptr::read_unaligned(p as *const Header) }
}

/// Log an Error through the instance `c` of another FMU built on this layer.
///
/// # Safety
/// `c` must be a live instance of one of our libraries (same magic, layout and kind).
pub unsafe fn log_through_instance(c: *const c_void, message: std::fmt::Arguments<'_>) {
    // SAFETY: magic, layout and kind say that `c` starts with an `InstanceHeader` of this
    // layout.
    let header = unsafe { ptr::read_unaligned(c as *const InstanceHeader) };
    let text = plain_text(&message.to_string());
    // SAFETY: the function is that live instance's own, and the text is NUL-terminated.
    unsafe { (header.log_through)(c, text.as_ptr()) }
}

/// The component of `M` behind an instance pointer, without forming a reference. `None` for
/// NULL, for a pointer whose header is not ours (silently) and for an instance of another
/// FMU built on this layer, or one made through another FMI version (logged through that
/// instance).
///
/// # Safety
/// `c` must be NULL or point to a live instance (of any FMU built on this layer) or to other
/// readable memory of at least the size of a [`Header`]. A freed instance is the caller's
/// error and cannot be detected.
pub unsafe fn instance_ptr<M: Model, S: Surface>(
    c: *mut c_void,
    function: &str,
) -> Option<*mut Component<M, S>> {
    if c.is_null() {
        return None;
    }
    // SAFETY: per the contract, `c` points to readable memory of at least a header.
    match unsafe { read_header(c) }.seen::<M, S>(Object::Instance) {
        Seen::Ours => Some(c as *mut Component<M, S>),
        Seen::OtherModel => {
            // SAFETY: `c` is a live instance of one of our libraries.
            unsafe {
                log_through_instance(
                    c,
                    format_args!(
                        "{function}: the component is an instance of another FMU, not of {} \
                         through {}; the call is refused (pass each instance only to the \
                         functions of the FMU and FMI version that created it)",
                        M::INFO.model_identifier,
                        S::NAMES.standard
                    ),
                )
            };
            None
        }
        Seen::OtherKind | Seen::Foreign => None,
    }
}

/// Run `body` on the instance behind `c` inside the panic boundary: the check of the pointer,
/// the body and the poisoning after a panic all run inside it. A pointer refused by
/// [`instance_ptr`] gets the failure value.
///
/// # Safety
/// As [`instance_ptr`].
pub unsafe fn guarded<M: Model, S: Surface, R: Failure>(
    c: *mut c_void,
    function: &'static str,
    body: impl FnOnce(&mut Instance<M, S>) -> R,
) -> R {
    // The closures take what they use by value (`move`), so the forwarder hands the boundary
    // its arguments rather than pointers to them: the real-time path stays as short as a
    // hand-written one.
    let target: &Cell<Option<*mut Component<M, S>>> = &Cell::new(None);
    boundary::guard(
        move || {
            // SAFETY: forwarded contract of `instance_ptr`.
            let Some(ptr) = (unsafe { instance_ptr::<M, S>(c, function) }) else {
                return R::failure();
            };
            target.set(Some(ptr));
            // SAFETY: `ptr` is a live component of `M`; the importer makes one call at a
            // time per instance, so this is the only reference to it.
            body(unsafe { &mut (*ptr).instance })
        },
        move |message| {
            if let Some(ptr) = target.get() {
                // SAFETY: the reference held by the body ended with the unwind.
                unsafe { &mut (*ptr).instance }.poison(function, message);
            }
        },
    )
}

/// The FreeInstance of every surface, wholly inside the panic boundary: the check of the
/// pointer, the state check, the log line and the drop of the instance (a panic in the
/// model's `Drop` is caught and logged).
///
/// # Safety
/// `c` must be NULL or a live instance (as [`instance_ptr`]); it is invalid afterwards. A
/// second FreeInstance of the same pointer is a use of freed memory, the caller's error.
pub unsafe fn free_instance<M: Model, S: Surface>(c: *mut c_void) {
    let f = S::NAMES.free_instance;
    // The live component until its drop begins, then a copy of its logger.
    let target: Cell<Option<*mut Component<M, S>>> = Cell::new(None);
    let logger = Cell::new(None);
    boundary::guard(
        || {
            // SAFETY: forwarded contract.
            let Some(ptr) = (unsafe { instance_ptr::<M, S>(c, f) }) else {
                return;
            };
            target.set(Some(ptr));
            // SAFETY: `ptr` is a live component of `M`, the only reference to it.
            let inst = unsafe { &mut (*ptr).instance };
            if inst.check(Call::FreeInstance, f).is_err() {
                return;
            }
            inst.event(format_args!("{f}"));
            logger.set(Some(inst.logger().clone()));
            target.set(None);
            // SAFETY: `ptr` came from Box::into_raw in `Component::into_raw`; by the contract
            // it is freed once, here, and not used afterwards.
            drop(unsafe { Box::from_raw(ptr) });
        },
        |message| {
            if let Some(ptr) = target.get() {
                // SAFETY: the drop had not begun, so the instance is alive; the reference
                // held by the closure ended with the unwind.
                unsafe { &mut (*ptr).instance }.poison(f, message);
            } else if let Some(logger) = logger.take() {
                logger.log(
                    Status::Error,
                    Category::StatusError,
                    format_args!(
                        "{f}: internal error while freeing the instance (panic: {message})"
                    ),
                );
            }
        },
    )
}

/// A C array as a slice; `None` for a NULL pointer with `n > 0`.
///
/// # Safety
/// A non-NULL `p` must point to `n` valid elements for the duration of the call.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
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
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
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
pub unsafe fn string<'a>(p: *const c_char) -> Option<std::borrow::Cow<'a, str>> {
    if p.is_null() {
        None
    } else {
        // SAFETY: per the contract, `p` is NUL-terminated.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy())
    }
}

/// The refusal of a NULL array whose length is not 0.
pub fn null_array<M: Model, S: Surface>(
    inst: &Instance<M, S>,
    function: &str,
    array: &str,
    n: usize,
) -> Status {
    inst.usage(
        function,
        format_args!("{array} is NULL while its length is {n}"),
    )
}

/// Copy the text `make` builds and a NUL into `buf` when it fits; return the text's length
/// (0 when it cannot be built, or `make` panics).
///
/// # Safety
/// `buf` NULL or `len` writable bytes.
pub unsafe fn export_text(
    make: impl FnOnce() -> Option<String>,
    buf: *mut c_char,
    len: usize,
) -> usize {
    let Some(text) = boundary::guard(make, |_| {}) else {
        return 0;
    };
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
