//! The C side of FMI 3.0 co-simulation as seen by this importer: the types of
//! `fmi3PlatformTypes.h` (re-exported from `fmi3_types`, shared with the export layer) and
//! the table of the functions a co-simulation run calls, resolved from the binary by the
//! FMI 2.0 table's macro.
//!
//! Which functions must be there: the ones this importer calls, all of them required, every
//! missing one named in one error. The standard asks an FMU to export all 75 functions of
//! `fmi3Functions.h`, but one that lacks, say, fmi3GetClock still runs here, where no clock
//! is ever read. A status is a plain `c_int` in every signature and is decoded with
//! `Status::from_c`, so an out-of-range value is no UB.

use std::ffi::c_char;

use libloading::Library;

use crate::ffi::function_table;
pub use fmi3_types::{
    Fmi3Binary, Fmi3Boolean, Fmi3Instance, Fmi3InstanceEnvironment, Fmi3StatusC, Fmi3String,
    IntermediateUpdateCallback, LogMessageCallback, Status, FMI3_FALSE, FMI3_TRUE,
};

type I = Fmi3Instance;
type S = Fmi3StatusC;
type Vr = *const u32;

function_table! {
    required {
        get_version: "fmi3GetVersion": fn() -> *const c_char;
        set_debug_logging: "fmi3SetDebugLogging":
            fn(I, Fmi3Boolean, usize, *const Fmi3String) -> S;
        instantiate_co_simulation: "fmi3InstantiateCoSimulation": fn(
            Fmi3String, Fmi3String, Fmi3String, Fmi3Boolean, Fmi3Boolean, Fmi3Boolean,
            Fmi3Boolean, Vr, usize, Fmi3InstanceEnvironment, Option<LogMessageCallback>,
            Option<IntermediateUpdateCallback>
        ) -> I;
        free_instance: "fmi3FreeInstance": fn(I);
        enter_initialization_mode: "fmi3EnterInitializationMode":
            fn(I, Fmi3Boolean, f64, f64, Fmi3Boolean, f64) -> S;
        exit_initialization_mode: "fmi3ExitInitializationMode": fn(I) -> S;
        terminate: "fmi3Terminate": fn(I) -> S;
        get_float32: "fmi3GetFloat32": fn(I, Vr, usize, *mut f32, usize) -> S;
        get_float64: "fmi3GetFloat64": fn(I, Vr, usize, *mut f64, usize) -> S;
        get_int8: "fmi3GetInt8": fn(I, Vr, usize, *mut i8, usize) -> S;
        get_uint8: "fmi3GetUInt8": fn(I, Vr, usize, *mut u8, usize) -> S;
        get_int16: "fmi3GetInt16": fn(I, Vr, usize, *mut i16, usize) -> S;
        get_uint16: "fmi3GetUInt16": fn(I, Vr, usize, *mut u16, usize) -> S;
        get_int32: "fmi3GetInt32": fn(I, Vr, usize, *mut i32, usize) -> S;
        get_uint32: "fmi3GetUInt32": fn(I, Vr, usize, *mut u32, usize) -> S;
        get_int64: "fmi3GetInt64": fn(I, Vr, usize, *mut i64, usize) -> S;
        get_uint64: "fmi3GetUInt64": fn(I, Vr, usize, *mut u64, usize) -> S;
        get_boolean: "fmi3GetBoolean": fn(I, Vr, usize, *mut Fmi3Boolean, usize) -> S;
        get_string: "fmi3GetString": fn(I, Vr, usize, *mut Fmi3String, usize) -> S;
        get_binary: "fmi3GetBinary": fn(I, Vr, usize, *mut usize, *mut Fmi3Binary, usize) -> S;
        set_float32: "fmi3SetFloat32": fn(I, Vr, usize, *const f32, usize) -> S;
        set_float64: "fmi3SetFloat64": fn(I, Vr, usize, *const f64, usize) -> S;
        set_int8: "fmi3SetInt8": fn(I, Vr, usize, *const i8, usize) -> S;
        set_uint8: "fmi3SetUInt8": fn(I, Vr, usize, *const u8, usize) -> S;
        set_int16: "fmi3SetInt16": fn(I, Vr, usize, *const i16, usize) -> S;
        set_uint16: "fmi3SetUInt16": fn(I, Vr, usize, *const u16, usize) -> S;
        set_int32: "fmi3SetInt32": fn(I, Vr, usize, *const i32, usize) -> S;
        set_uint32: "fmi3SetUInt32": fn(I, Vr, usize, *const u32, usize) -> S;
        set_int64: "fmi3SetInt64": fn(I, Vr, usize, *const i64, usize) -> S;
        set_uint64: "fmi3SetUInt64": fn(I, Vr, usize, *const u64, usize) -> S;
        set_boolean: "fmi3SetBoolean": fn(I, Vr, usize, *const Fmi3Boolean, usize) -> S;
        set_string: "fmi3SetString": fn(I, Vr, usize, *const Fmi3String, usize) -> S;
        set_binary: "fmi3SetBinary":
            fn(I, Vr, usize, *const usize, *const Fmi3Binary, usize) -> S;
        do_step: "fmi3DoStep": fn(
            I, f64, f64, Fmi3Boolean, *mut Fmi3Boolean, *mut Fmi3Boolean, *mut Fmi3Boolean,
            *mut f64
        ) -> S;
    }
    optional {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_names_functions_of_the_standard_once_each() {
        let mut names = ALL_FUNCTIONS.to_vec();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), ALL_FUNCTIONS.len());
        assert_eq!(ALL_FUNCTIONS.len(), 34);
        assert!(OPTIONAL_FUNCTIONS.is_empty());
        for name in ALL_FUNCTIONS {
            assert!(fmi3_types::FUNCTIONS.contains(name), "{name}");
        }
    }
}
