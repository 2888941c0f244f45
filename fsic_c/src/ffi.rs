//! The C entry points: the crate's only `unsafe` code. Each function checks its pointers (not
//! NULL, aligned, and for a controller the tag that `fsic_init` writes), copies what C gave it
//! into Rust values, calls the safe [`crate::instance`] code and copies the results back; no
//! reference to C memory outlives the call, none is made before its checks pass.
//!
//! Panics: the code behind these functions is written not to panic (fixed-size arithmetic on
//! checked values). With the `std` feature every call also runs inside `catch_unwind`, so that
//! a panic would come back as `FSIC_E_INTERNAL` (and mark the controller uninitialised)
//! instead of crossing into C. Without `std` (the firmware build, with `panic = "abort"`:
//! unwinding needs std) there is nothing to catch a panic with; this crate's panic handler
//! calls `fsic_panic`, which the firmware defines to put the drive into a safe state, and
//! which does not return.

#![deny(unsafe_op_in_unsafe_fn, clippy::undocumented_unsafe_blocks)]

use core::ffi::{c_char, c_void};

use crate::instance::{default_params, Instance, TAG};
use crate::params::{FsicOutputs, FsicParams};
use crate::status::{
    text, FSIC_E_ALIGN, FSIC_E_INTERNAL, FSIC_E_NOT_INITIALISED, FSIC_E_NULL, FSIC_OK,
};

/// Runs an entry point's body, a panic turned into `FSIC_E_INTERNAL`.
#[cfg(feature = "std")]
fn guard(body: impl FnOnce() -> i32) -> i32 {
    std::panic::catch_unwind(core::panic::AssertUnwindSafe(body)).unwrap_or(FSIC_E_INTERNAL)
}

/// Runs an entry point's body (a panic goes to the panic handler below).
#[cfg(not(feature = "std"))]
fn guard(body: impl FnOnce() -> i32) -> i32 {
    body()
}

#[cfg(all(not(feature = "std"), not(test)))]
#[panic_handler]
fn on_panic(_: &core::panic::PanicInfo<'_>) -> ! {
    extern "C" {
        fn fsic_panic() -> !;
    }
    // SAFETY: the firmware that links this build defines `fsic_panic` (the header declares it
    // for this build); it takes nothing and does not return, as declared.
    unsafe { fsic_panic() }
}

/// `Err(code)` when `p` is NULL or not aligned for `T`.
fn check<T>(p: *const T) -> Result<(), i32> {
    if p.is_null() {
        Err(FSIC_E_NULL)
    } else if !p.is_aligned() {
        Err(FSIC_E_ALIGN)
    } else {
        Ok(())
    }
}

/// The instance at `ctl`, once its pointer and tag are checked.
///
/// # Safety
/// `ctl` is NULL, or points to `fsic_size()` readable and writable bytes that are either an
/// instance written by `fsic_init` (or a byte copy of one) or any other initialised bytes, and
/// no other reference to them is alive for `'a`.
unsafe fn instance<'a>(ctl: *mut c_void) -> Result<&'a mut Instance, i32> {
    let ctl = ctl.cast::<Instance>();
    check(ctl)?;
    // SAFETY: `ctl` is non-null and aligned for Instance, so for its first field, the u64 tag
    // (the struct is repr(C)); the caller guarantees the bytes are readable and initialised.
    let tag = unsafe { ctl.cast::<u64>().read() };
    if tag != TAG {
        return Err(FSIC_E_NOT_INITIALISED);
    }
    // SAFETY: only fsic_init writes TAG, after a complete Instance, so the bytes are a valid
    // Instance; the caller guarantees that nothing else refers to them during the call.
    Ok(unsafe { &mut *ctl })
}

/// After a caught panic, marks the instance at `ctl` uninitialised (its state may be torn), so
/// that every later call but `fsic_init` refuses it; passes `code` on.
///
/// # Safety
/// `ctl` is NULL or points to `fsic_size()` writable bytes that no reference is alive to.
unsafe fn poison(ctl: *mut c_void, code: i32) -> i32 {
    if code == FSIC_E_INTERNAL && check(ctl.cast::<Instance>()).is_ok() {
        // SAFETY: checked non-null and aligned (for Instance, so for its first field, the tag);
        // the caller guarantees the bytes are writable and unreferenced.
        unsafe { ctl.cast::<u64>().write(0) };
    }
    code
}

/// Writes the FMU's default parameters (its start values) into `*p`.
///
/// Returns `FSIC_OK`, or `FSIC_E_NULL` / `FSIC_E_ALIGN` for a bad pointer.
///
/// # Safety
/// `p` is NULL or points to a writable `FsicParams`.
#[no_mangle]
pub unsafe extern "C" fn fsic_params_default(p: *mut FsicParams) -> i32 {
    guard(|| {
        if let Err(code) = check(p) {
            return code;
        }
        // SAFETY: checked non-null and aligned; the caller guarantees it is writable.
        unsafe { p.write(default_params()) };
        FSIC_OK
    })
}

/// The number of bytes of memory a controller takes (give `fsic_init` at least this many).
#[no_mangle]
pub extern "C" fn fsic_size() -> usize {
    core::mem::size_of::<Instance>()
}

/// The alignment, in bytes, that the controller's memory must have.
#[no_mangle]
pub extern "C" fn fsic_align() -> usize {
    core::mem::align_of::<Instance>()
}

/// Sets up a controller in `mem` (`fsic_size()` bytes aligned to `fsic_align()`) from `*p`:
/// checks every parameter and builds the discrete filters at `p->Ts`, before the first tick
/// (`tau = 0`). Call it again to start over with other fixed parameters.
///
/// Returns `FSIC_OK`, or a negative code (`fsic_error_text` names the parameter and its range);
/// on a refusal `mem` is left as it was.
///
/// # Safety
/// `mem` is NULL or points to `fsic_size()` writable bytes not in use by anything else; `p` is
/// NULL or points to a readable `FsicParams`.
#[no_mangle]
pub unsafe extern "C" fn fsic_init(mem: *mut c_void, p: *const FsicParams) -> i32 {
    guard(|| {
        let mem = mem.cast::<Instance>();
        if let Err(code) = check(mem).and(check(p)) {
            return code;
        }
        // SAFETY: checked non-null and aligned; the caller guarantees it is readable, and every
        // bit pattern of its f64 and i32 fields is a valid value.
        let params = unsafe { p.read() };
        match Instance::new(&params) {
            Ok(instance) => {
                // SAFETY: checked non-null and aligned; the caller guarantees fsic_size()
                // writable bytes; write does not read or drop what was there.
                unsafe { mem.write(instance) };
                FSIC_OK
            }
            Err(code) => code,
        }
    })
}

/// The text of a status code: for a refused parameter, its name and its range. Never NULL; the
/// text is static.
#[no_mangle]
pub extern "C" fn fsic_error_text(code: i32) -> *const c_char {
    text(code).as_ptr()
}

/// One tick of the control law at the samples `theta_ref` and `theta` (rad) taken now; writes
/// the outputs, whose `tau` (N m) is to be applied until the next tick, `Ts` later.
///
/// Returns `FSIC_OK`; `FSIC_E_INPUT` for a NaN or infinite input (nothing changes, `*out` is
/// not written); `FSIC_E_DIVERGED` when the state stopped being finite (`*out` is written);
/// or a code for a bad pointer.
///
/// # Safety
/// `ctl` is NULL or points to `fsic_size()` bytes set up by `fsic_init` (or other initialised
/// bytes, which are refused), used by nothing else during the call; `out` is NULL or points to
/// a writable `FsicOutputs` outside that memory.
#[no_mangle]
pub unsafe extern "C" fn fsic_step(
    ctl: *mut c_void,
    theta_ref: f64,
    theta: f64,
    out: *mut FsicOutputs,
) -> i32 {
    let code = guard(|| {
        if let Err(code) = check(out) {
            return code;
        }
        // SAFETY: the caller's guarantee is the one `instance` needs.
        let instance = match unsafe { instance(ctl) } {
            Ok(instance) => instance,
            Err(code) => return code,
        };
        let (code, outputs) = instance.step(theta_ref, theta);
        if let Some(outputs) = outputs {
            // SAFETY: checked non-null and aligned; the caller guarantees it is writable and
            // outside the instance, whose reference is not used any more.
            unsafe { out.write(outputs) };
        }
        code
    });
    // SAFETY: the caller's guarantee covers `ctl`, and the closure's borrow has ended.
    unsafe { poison(ctl, code) }
}

/// Changes the tunable parameters between two ticks, under the FMU's rules: everything but
/// `q_mode` and `Ts`, which must stay as they are; the filters that change take over so that
/// their outputs continue. No allocation.
///
/// Returns `FSIC_OK`, or a negative code (nothing changes then).
///
/// # Safety
/// As for `fsic_step`; `p` is NULL or points to a readable `FsicParams`.
#[no_mangle]
pub unsafe extern "C" fn fsic_retune(ctl: *mut c_void, p: *const FsicParams) -> i32 {
    let code = guard(|| {
        if let Err(code) = check(p) {
            return code;
        }
        // SAFETY: checked non-null and aligned; the caller guarantees it is readable, and every
        // bit pattern of its fields is a valid value. Read before the instance is borrowed.
        let params = unsafe { p.read() };
        // SAFETY: the caller's guarantee is the one `instance` needs.
        match unsafe { instance(ctl) } {
            Ok(instance) => instance.retune(&params),
            Err(code) => code,
        }
    });
    // SAFETY: the caller's guarantee covers `ctl`, and the closure's borrow has ended.
    unsafe { poison(ctl, code) }
}

/// Puts the controller back to its state before the first tick, parameters kept.
///
/// Returns `FSIC_OK`, or a code for a bad pointer.
///
/// # Safety
/// As for `fsic_step`.
#[no_mangle]
pub unsafe extern "C" fn fsic_reset(ctl: *mut c_void) -> i32 {
    let code = guard(|| {
        // SAFETY: the caller's guarantee is the one `instance` needs.
        match unsafe { instance(ctl) } {
            Ok(instance) => {
                instance.reset();
                FSIC_OK
            }
            Err(code) => code,
        }
    });
    // SAFETY: the caller's guarantee covers `ctl`, and the closure's borrow has ended.
    unsafe { poison(ctl, code) }
}

/// The build id of the controller maths, the one the controller FMU states in its
/// `generationTool` ("maths build ..."): the same id means the same control law. Static.
#[no_mangle]
pub extern "C" fn fsic_build_id() -> *const c_char {
    fsic::BUILD_ID_C.as_ptr()
}
