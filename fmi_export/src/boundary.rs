//! The panic boundary. Since Rust 1.81 a panic that leaves an `extern "C"` function aborts
//! the host process, so every entry point runs its body through [`guard`]: a panic is caught,
//! the surface's recovery runs (it poisons the instance and logs why, see
//! [`crate::Instance::poison`]), and the entry point returns its return type's declared
//! [`Failure`] value. The recovery itself runs inside a second boundary, so a panic while
//! logging cannot escape either.
//!
//! Nothing here is tied to an FMI version: each surface declares the failure value of its
//! own C return types (FMI 2.0's `fmi2Error`), the generic ones are declared below.

#![forbid(unsafe_code)]

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// What an entry point returns when it cannot do what was asked: a panic, a NULL or foreign
/// instance pointer.
pub trait Failure {
    fn failure() -> Self;
}

/// An operation of the core: Error.
impl Failure for crate::Status {
    fn failure() -> Self {
        crate::Status::Error
    }
}

/// Functions without a result.
impl Failure for () {
    fn failure() {}
}

/// A pointer handed out (an instance): NULL.
impl<T> Failure for *mut T {
    fn failure() -> Self {
        std::ptr::null_mut()
    }
}

/// Something built inside the boundary: nothing.
impl<T> Failure for Option<T> {
    fn failure() -> Self {
        None
    }
}

/// A length written (the text exports): 0, nothing written.
impl Failure for usize {
    fn failure() -> Self {
        0
    }
}

/// The text of a panic payload.
pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// Run `body` inside the panic boundary. After a panic `recover` gets the panic's text, and
/// the failure value is returned.
#[inline]
pub fn guard<R: Failure>(body: impl FnOnce() -> R, recover: impl FnOnce(&str)) -> R {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(r) => r,
        Err(payload) => {
            let _ = catch_unwind(AssertUnwindSafe(|| {
                recover(&panic_message(payload.as_ref()));
            }));
            R::failure()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_the_failure_value_after_recovery() {
        let mut seen = String::new();
        let n: usize = guard(|| panic!("boom {}", 7), |m| seen = m.to_string());
        assert_eq!((n, seen.as_str()), (0, "boom 7"));
        assert_eq!(guard(|| 5usize, |_| unreachable!()), 5);
        let p: *mut u8 = guard(|| panic!("static"), |_| panic!("and again"));
        assert!(p.is_null(), "a panicking recovery is caught too");
    }
}
