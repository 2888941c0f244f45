//! The FMU-state functions behind their C pointers: get, set, free, serialised size,
//! serialise, deserialise. Generic over the [`Surface`] (for the names in messages and the
//! tag) and over the surface's C status `R` and byte type `B`, since FMI 2.0 and FMI 3.0 agree
//! on everything else: an FMU state is an opaque pointer to a boxed
//! [`Snapshot`], headed by the common [`crate::header::Header`],
//! and a serialised state is the core's byte format.
//!
//! A state of another FMU built on this layer, or one saved through another surface, is
//! refused and logged through the instance it was passed with.

use std::ffi::c_void;
use std::ptr;

use super::raw::{guarded, null_array, read_header, slice, slice_mut};
use crate::header::{Object, Seen};
use crate::machine::Call;
use crate::snapshot::Snapshot;
use crate::surface::Surface;
use crate::{Instance, Model, Status};

/// A byte of a serialised state in a surface's C type (`fmi2Byte` is `char`, `fmi3Byte`
/// `uint8_t`): one byte, any bit pattern valid, so a byte array is read as `u8`.
pub trait Byte: Copy + sealed::Sealed {}
impl Byte for u8 {}
impl Byte for i8 {}

mod sealed {
    pub trait Sealed {}
    impl Sealed for u8 {}
    impl Sealed for i8 {}
}

/// What the header behind an FMU-state pointer says.
pub enum StateAt<'a, M: Model, S: Surface> {
    Null,
    /// A state of `M` saved through `S`.
    Ours(&'a mut Snapshot<M, S>),
    /// A state of another FMU built on this layer, or saved through another surface.
    OtherFmu,
    /// An instance (of any FMU built on this layer) passed as a state.
    Instance,
    /// Magic or layout version not ours.
    Unknown,
}

impl<M: Model, S: Surface> StateAt<'_, M, S> {
    /// The refusal of anything but a state of `M`, logged through `inst`.
    fn refuse(&self, inst: &Instance<M, S>, function: &str) -> Status {
        let names = &S::NAMES;
        let why = match self {
            StateAt::Null => "is NULL".to_string(),
            StateAt::Ours(_) => "is a state of this FMU".to_string(),
            StateAt::OtherFmu => format!(
                "is a state of another FMU, not of {} through {}",
                M::INFO.model_identifier,
                names.standard
            ),
            StateAt::Instance => format!("is an instance ({}), not an FMU state", names.component),
            StateAt::Unknown => "is not an FMU state of this FMU".to_string(),
        };
        inst.usage(function, format_args!("{} {why}", names.fmu_state))
    }
}

/// Look at the header behind an FMU-state pointer before forming any reference.
///
/// # Safety
/// `s` must be NULL, a live state from [`get_fmu_state`] / [`deserialize_fmu_state`] of any
/// FMU built on this layer, or other readable memory of at least the size of a header. A
/// freed state is the caller's error and cannot be detected.
pub unsafe fn state_at<'a, M: Model, S: Surface>(s: *mut c_void) -> StateAt<'a, M, S> {
    if s.is_null() {
        return StateAt::Null;
    }
    // SAFETY: per the contract, `s` points to readable memory of at least a header.
    match unsafe { read_header(s) }.seen::<M, S>(Object::State) {
        // SAFETY: magic, layout, kind and tag say that `s` is a live `Snapshot<M, S>` boxed
        // by this library; the importer makes one call at a time per instance and state.
        Seen::Ours => StateAt::Ours(unsafe { &mut *(s as *mut Snapshot<M, S>) }),
        Seen::OtherModel => StateAt::OtherFmu,
        Seen::OtherKind => StateAt::Instance,
        Seen::Foreign => StateAt::Unknown,
    }
}

/// A snapshot as the importer's pointer.
fn into_raw<M: Model, S: Surface>(snapshot: Snapshot<M, S>) -> *mut c_void {
    Box::into_raw(Box::new(snapshot)) as *mut c_void
}

/// GetFMUstate: a new state, or an update of the state of this FMU that `*state` points to
/// (a state of another FMU there is refused).
///
/// # Safety
/// `c` a live instance; `state` NULL or a valid pointer to an FMU state (NULL or as
/// [`state_at`]).
pub unsafe fn get_fmu_state<M: Model, S: Surface, R: From<Status>>(
    c: *mut c_void,
    state: *mut *mut c_void,
) -> R {
    let f = S::NAMES.get_fmu_state;
    // SAFETY: forwarded contract.
    let status = unsafe {
        guarded::<M, S, Status>(c, f, |inst| {
            if state.is_null() {
                return null_array(inst, f, S::NAMES.fmu_state, 1);
            }
            match state_at::<M, S>(*state) {
                StateAt::Ours(existing) => inst.update_fmu_state(existing),
                StateAt::Null | StateAt::Unknown => match inst.get_fmu_state() {
                    Ok(snap) => {
                        *state = into_raw(snap);
                        Status::Ok
                    }
                    Err(s) => s,
                },
                other => other.refuse(inst, f),
            }
        })
    };
    R::from(status)
}

/// SetFMUstate.
///
/// # Safety
/// `c` a live instance; `state` as [`state_at`].
pub unsafe fn set_fmu_state<M: Model, S: Surface, R: From<Status>>(
    c: *mut c_void,
    state: *mut c_void,
) -> R {
    let f = S::NAMES.set_fmu_state;
    // SAFETY: forwarded contract.
    let status = unsafe {
        guarded::<M, S, Status>(c, f, |inst| match state_at::<M, S>(state) {
            StateAt::Ours(snap) => inst.set_fmu_state(snap),
            other => other.refuse(inst, f),
        })
    };
    R::from(status)
}

/// FreeFMUstate.
///
/// # Safety
/// `c` a live instance; `state` NULL or a valid pointer to NULL or a state (as
/// [`state_at`]), which is invalid afterwards.
pub unsafe fn free_fmu_state<M: Model, S: Surface, R: From<Status>>(
    c: *mut c_void,
    state: *mut *mut c_void,
) -> R {
    let f = S::NAMES.free_fmu_state;
    // SAFETY: forwarded contract.
    let status = unsafe {
        guarded::<M, S, Status>(c, f, |inst| {
            if let Err(s) = inst.check(Call::FmuState, f) {
                return s;
            }
            if state.is_null() {
                return Status::Ok;
            }
            match state_at::<M, S>(*state) {
                StateAt::Null => Status::Ok,
                StateAt::Ours(snap) => {
                    // SAFETY: the state was boxed by `get_fmu_state` / `deserialize_fmu_state`
                    // of this library and, by the contract, is freed once.
                    drop(Box::from_raw(snap as *mut Snapshot<M, S>));
                    *state = ptr::null_mut();
                    Status::Ok
                }
                other => other.refuse(inst, f),
            }
        })
    };
    R::from(status)
}

/// SerializedFMUstateSize.
///
/// # Safety
/// `c` a live instance; `state` as [`state_at`]; `size` NULL or writable.
pub unsafe fn serialized_fmu_state_size<M: Model, S: Surface, R: From<Status>>(
    c: *mut c_void,
    state: *mut c_void,
    size: *mut usize,
) -> R {
    let f = S::NAMES.serialized_fmu_state_size;
    // SAFETY: forwarded contract.
    let status = unsafe {
        guarded::<M, S, Status>(c, f, |inst| {
            if let Err(s) = inst.check(Call::FmuState, f) {
                return s;
            }
            if size.is_null() {
                return null_array(inst, f, "size", 1);
            }
            match state_at::<M, S>(state) {
                StateAt::Ours(snap) => {
                    *size = snap.serialize().len();
                    Status::Ok
                }
                other => other.refuse(inst, f),
            }
        })
    };
    R::from(status)
}

/// SerializeFMUstate.
///
/// # Safety
/// `c` a live instance; `state` as [`state_at`]; `bytes` NULL or `size` writable bytes.
pub unsafe fn serialize_fmu_state<M: Model, S: Surface, R: From<Status>, B: Byte>(
    c: *mut c_void,
    state: *mut c_void,
    bytes: *mut B,
    size: usize,
) -> R {
    let f = S::NAMES.serialize_fmu_state;
    // SAFETY: forwarded contract.
    let status = unsafe {
        guarded::<M, S, Status>(c, f, |inst| {
            if let Err(s) = inst.check(Call::FmuState, f) {
                return s;
            }
            let snap = match state_at::<M, S>(state) {
                StateAt::Ours(snap) => snap,
                other => return other.refuse(inst, f),
            };
            let data = snap.serialize();
            if size < data.len() {
                return inst.usage(
                    f,
                    format_args!(
                        "the buffer holds {size} bytes, the state needs {} (ask {})",
                        data.len(),
                        S::NAMES.serialized_fmu_state_size
                    ),
                );
            }
            let Some(out) = slice_mut(bytes as *mut u8, data.len()) else {
                return null_array(inst, f, "serializedState[]", size);
            };
            out.copy_from_slice(&data);
            Status::Ok
        })
    };
    R::from(status)
}

/// DeSerializeFMUstate: into a new state, or into the state of this FMU that `*state` points
/// to (a state of another FMU there is refused).
///
/// # Safety
/// `c` a live instance; `bytes` NULL or `size` readable bytes; `state` NULL or a valid pointer
/// to NULL or a state (as [`state_at`]).
pub unsafe fn deserialize_fmu_state<M: Model, S: Surface, R: From<Status>, B: Byte>(
    c: *mut c_void,
    bytes: *const B,
    size: usize,
    state: *mut *mut c_void,
) -> R {
    let f = S::NAMES.deserialize_fmu_state;
    // SAFETY: forwarded contract.
    let status = unsafe {
        guarded::<M, S, Status>(c, f, |inst| {
            if let Err(s) = inst.check(Call::FmuState, f) {
                return s;
            }
            if state.is_null() {
                return null_array(inst, f, S::NAMES.fmu_state, 1);
            }
            let Some(data) = slice(bytes as *const u8, size) else {
                return null_array(inst, f, "serializedState[]", size);
            };
            let target = state_at::<M, S>(*state);
            if matches!(target, StateAt::OtherFmu | StateAt::Instance) {
                return target.refuse(inst, f);
            }
            match Snapshot::<M, S>::deserialize(data) {
                Ok(snap) => {
                    if let StateAt::Ours(existing) = target {
                        *existing = snap;
                    } else {
                        *state = into_raw(snap);
                    }
                    Status::Ok
                }
                Err(e) => inst.usage(f, format_args!("refused: {e}")),
            }
        })
    };
    R::from(status)
}
