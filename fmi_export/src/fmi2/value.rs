//! The FMI 2.0 value types as the get and set functions see them: for each, the C element
//! type, the slot type it reads and writes, the names of its two functions, and the
//! conversion between C element and slot ([`ValueType`]). The export macro generates the functions of each
//! type from one line naming the type here ([`crate::__fmi2_getset!`]); the conversion is the
//! only thing that differs between them.
//!
//! `fmi2Boolean` is a C `int`: any non-zero value is true, and true is written as 1.

#![forbid(unsafe_code)]

use super::types::{Fmi2Boolean, Fmi2Integer, Fmi2Real};
pub use crate::surface::ValueType;

/// `fmi2Real`: `f64` as it is.
pub enum Real {}
/// `fmi2Integer`: `i32` as it is.
pub enum Integer {}
/// `fmi2Boolean`: a C `int`, non-zero for true.
pub enum Boolean {}

impl ValueType for Real {
    type C = Fmi2Real;
    type Slot = f64;
    const GET: &'static str = "fmi2GetReal";
    const SET: &'static str = "fmi2SetReal";
    fn to_c(x: f64) -> Fmi2Real {
        x
    }
    fn from_c(x: Fmi2Real) -> f64 {
        x
    }
}

impl ValueType for Integer {
    type C = Fmi2Integer;
    type Slot = i32;
    const GET: &'static str = "fmi2GetInteger";
    const SET: &'static str = "fmi2SetInteger";
    fn to_c(x: i32) -> Fmi2Integer {
        x
    }
    fn from_c(x: Fmi2Integer) -> i32 {
        x
    }
}

impl ValueType for Boolean {
    type C = Fmi2Boolean;
    type Slot = bool;
    const GET: &'static str = "fmi2GetBoolean";
    const SET: &'static str = "fmi2SetBoolean";
    fn to_c(x: bool) -> Fmi2Boolean {
        Fmi2Boolean::from(x)
    }
    fn from_c(x: Fmi2Boolean) -> bool {
        x != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn booleans_are_ints_and_any_non_zero_is_true() {
        assert_eq!(Boolean::to_c(true), 1);
        assert_eq!(Boolean::to_c(false), 0);
        assert!(Boolean::from_c(-7));
        assert!(!Boolean::from_c(0));
    }

    #[test]
    fn names_compare_at_compile_time() {
        use crate::surface::same_name;
        const { assert!(same_name("fmi2GetReal", Real::GET)) };
        assert!(!same_name("fmi2GetReal", Integer::GET));
        assert!(!same_name("fmi2GetRea", "fmi2GetReal"));
    }
}
