//! The FMI 3.0 value types of the variables these FMUs have, as the get and set functions see
//! them ([`ValueType`]): `fmi3Float64` (Real slots), `fmi3Int32` (Integer slots: modes and
//! counts are `Int32` with `min`/`max`, never Enumerations, which FMI 3.0 reads through
//! `Int64`) and `fmi3Boolean`. The export macro generates the functions of each from one line
//! naming the type here ([`crate::__fmi3_getset!`]).
//!
//! `fmi3Boolean` is C `bool`, one byte: a value given to fmi3SetBoolean is read as its byte,
//! any non-zero byte being true (a Rust `bool` holding another byte than 0 or 1 would be
//! undefined behaviour), and a value got is written as 1 or 0.
//!
//! The other types (Float32, the integer types but Int32, String) have no variables here; their
//! functions refuse every value reference through [`crate::Instance::absent_type_access`].

#![forbid(unsafe_code)]

use super::types::{is_true, Fmi3Boolean, Fmi3Float64, Fmi3Int32, FMI3_FALSE, FMI3_TRUE};
pub use crate::surface::ValueType;

/// `fmi3Float64`: `f64` as it is.
pub enum Float64 {}
/// `fmi3Int32`: `i32` as it is.
pub enum Int32 {}
/// `fmi3Boolean`: C `bool`, carried as its byte.
pub enum Boolean {}

impl ValueType for Float64 {
    type C = Fmi3Float64;
    type Slot = f64;
    const GET: &'static str = "fmi3GetFloat64";
    const SET: &'static str = "fmi3SetFloat64";
    fn to_c(x: f64) -> Fmi3Float64 {
        x
    }
    fn from_c(x: Fmi3Float64) -> f64 {
        x
    }
}

impl ValueType for Int32 {
    type C = Fmi3Int32;
    type Slot = i32;
    const GET: &'static str = "fmi3GetInt32";
    const SET: &'static str = "fmi3SetInt32";
    fn to_c(x: i32) -> Fmi3Int32 {
        x
    }
    fn from_c(x: Fmi3Int32) -> i32 {
        x
    }
}

impl ValueType for Boolean {
    type C = Fmi3Boolean;
    type Slot = bool;
    const GET: &'static str = "fmi3GetBoolean";
    const SET: &'static str = "fmi3SetBoolean";
    fn to_c(x: bool) -> Fmi3Boolean {
        if x {
            FMI3_TRUE
        } else {
            FMI3_FALSE
        }
    }
    fn from_c(x: Fmi3Boolean) -> bool {
        is_true(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn booleans_are_bytes_and_any_non_zero_byte_is_true() {
        assert_eq!((Boolean::to_c(true), Boolean::to_c(false)), (1, 0));
        for byte in [1u8, 2, 0x80, 0xff] {
            assert!(Boolean::from_c(byte), "{byte}");
        }
        assert!(!Boolean::from_c(0));
        const { assert!(crate::surface::same_name("fmi3GetFloat64", Float64::GET)) };
    }
}
