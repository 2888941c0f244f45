//! The C types of the FMI 3.0 headers (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`) spelled as
//! Rust, once for the whole workspace, and the names of the 75 functions of `fmi3Functions.h`.
//!
//! Why a crate of its own, the sibling of `fmi2_types`: both sides of the C boundary need these
//! types, the export layer (`fmi_export`) that implements the functions and an importer that
//! calls them. Two copies of a callback's signature or of the status codes could drift apart
//! without any compiler noticing, because each side would still agree with itself; with one
//! definition the exporter and the importer are checked against the same declaration. The
//! standard's own headers and schema, which these types transcribe, sit beside the crate in
//! `fmi-3.0.2/` with their license, and the tests below check the transcription against them.
//!
//! Two rules keep foreign values from becoming undefined behaviour in Rust:
//! - a value that arrives from foreign code is never taken as a Rust enum: a status a callback
//!   receives or a C function returns is a plain `c_int` ([`Fmi3StatusC`]) that
//!   [`Status::from_c`] decodes; [`Status`] itself is `#[repr(C)]` and may be *returned* to C;
//! - `fmi3Boolean` and `fmi3Clock` are C `bool` (one byte), carried as `u8`
//!   ([`Fmi3Boolean`]): a Rust `bool` holding a byte other than 0 or 1 is undefined behaviour,
//!   and an importer may pass any byte. Read one as "non-zero is true"; write [`FMI3_TRUE`] or
//!   [`FMI3_FALSE`].
//!
//! The crate has no dependencies and no `unsafe` code: it declares types only.

#![forbid(unsafe_code)]

use std::ffi::{c_char, c_int, c_void};
use std::fmt;

/// `fmi3Instance`: the opaque instance pointer an FMU hands to the importer.
pub type Fmi3Instance = *mut c_void;
/// `fmi3InstanceEnvironment`: the importer's pointer, handed back to its callbacks.
pub type Fmi3InstanceEnvironment = *mut c_void;
/// `fmi3FMUState`.
pub type Fmi3FmuState = *mut c_void;
/// `fmi3ValueReference`.
pub type Fmi3ValueReference = u32;
/// `fmi3Float32`.
pub type Fmi3Float32 = f32;
/// `fmi3Float64`.
pub type Fmi3Float64 = f64;
/// `fmi3Int8`.
pub type Fmi3Int8 = i8;
/// `fmi3UInt8`.
pub type Fmi3UInt8 = u8;
/// `fmi3Int16`.
pub type Fmi3Int16 = i16;
/// `fmi3UInt16`.
pub type Fmi3UInt16 = u16;
/// `fmi3Int32`.
pub type Fmi3Int32 = i32;
/// `fmi3UInt32`.
pub type Fmi3UInt32 = u32;
/// `fmi3Int64`.
pub type Fmi3Int64 = i64;
/// `fmi3UInt64`.
pub type Fmi3UInt64 = u64;
/// `fmi3Boolean`: C `bool`, one byte, carried as its byte (see the crate comment): non-zero is
/// true.
pub type Fmi3Boolean = u8;
/// `fmi3Char`.
pub type Fmi3Char = c_char;
/// `fmi3String`: NUL-terminated UTF-8.
pub type Fmi3String = *const c_char;
/// `fmi3Byte`.
pub type Fmi3Byte = u8;
/// `fmi3Binary`: bytes whose length travels beside the pointer.
pub type Fmi3Binary = *const Fmi3Byte;
/// `fmi3Clock`: C `bool`, carried as its byte like [`Fmi3Boolean`].
pub type Fmi3Clock = u8;
/// `fmi3Status` as it crosses the boundary from foreign code; decode with [`Status::from_c`].
pub type Fmi3StatusC = c_int;
/// `fmi3DependencyKind` (`fmi3Independent` = 0 to `fmi3Dependent` = 5), as a plain `c_int`.
pub type Fmi3DependencyKind = c_int;
/// `fmi3IntervalQualifier` (`fmi3IntervalNotYetKnown` = 0 to `fmi3IntervalChanged` = 2), as a
/// plain `c_int`.
pub type Fmi3IntervalQualifier = c_int;

/// `fmi3True`.
pub const FMI3_TRUE: Fmi3Boolean = 1;
/// `fmi3False`.
pub const FMI3_FALSE: Fmi3Boolean = 0;

/// The value of `fmi3Version` (`fmi3GetVersion`).
pub const FMI3_VERSION: &str = "3.0";

/// `fmi3Status`. FMI 3.0 dropped FMI 2.0's `fmi2Pending`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

impl Status {
    /// Every status, in the order of their C values.
    pub const ALL: [Status; 5] = [
        Status::Ok,
        Status::Warning,
        Status::Discard,
        Status::Error,
        Status::Fatal,
    ];

    /// Decode a status received from foreign code; `None` for a value outside the standard's
    /// enumeration.
    pub fn from_c(raw: c_int) -> Option<Status> {
        usize::try_from(raw)
            .ok()
            .and_then(|i| Status::ALL.get(i))
            .copied()
    }

    /// The C value.
    pub fn to_c(self) -> c_int {
        self as c_int
    }

    /// The name the standard gives this status.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "fmi3OK",
            Status::Warning => "fmi3Warning",
            Status::Discard => "fmi3Discard",
            Status::Error => "fmi3Error",
            Status::Fatal => "fmi3Fatal",
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// `fmi3LogMessageCallback`: not variadic, the message is the text itself, and there is no
/// instance name (the environment tells instances apart). The status is the FMU's, received by
/// the importer as a plain `c_int`.
pub type LogMessageCallback = unsafe extern "C" fn(
    environment: Fmi3InstanceEnvironment,
    status: Fmi3StatusC,
    category: Fmi3String,
    message: Fmi3String,
);

/// `fmi3IntermediateUpdateCallback`.
pub type IntermediateUpdateCallback = unsafe extern "C" fn(
    environment: Fmi3InstanceEnvironment,
    intermediate_update_time: Fmi3Float64,
    intermediate_variable_set_requested: Fmi3Boolean,
    intermediate_variable_get_allowed: Fmi3Boolean,
    intermediate_step_finished: Fmi3Boolean,
    can_return_early: Fmi3Boolean,
    early_return_requested: *mut Fmi3Boolean,
    early_return_time: *mut Fmi3Float64,
);

/// `fmi3ClockUpdateCallback`.
pub type ClockUpdateCallback = unsafe extern "C" fn(environment: Fmi3InstanceEnvironment);

/// `fmi3LockPreemptionCallback`.
pub type LockPreemptionCallback = unsafe extern "C" fn();

/// `fmi3UnlockPreemptionCallback`.
pub type UnlockPreemptionCallback = unsafe extern "C" fn();

/// The 75 functions of `fmi3Functions.h`, in the header's order. An FMU exports all of them
/// whatever interfaces it implements: fmpy's `FMU3Slave` looks each one up when it loads the
/// library, so a missing symbol fails the load.
pub const FUNCTIONS: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

/// The directory of the standard's files copied into the workspace (`headers/`, `schema/`,
/// `LICENSE.txt`).
pub fn standard_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fmi-3.0.2")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(name: &str) -> String {
        std::fs::read_to_string(standard_dir().join("headers").join(name)).unwrap()
    }

    #[test]
    fn the_function_list_is_the_headers() {
        // `#define fmi3GetVersion fmi3FullName(fmi3GetVersion)`, one line per function.
        let declared: Vec<String> = header("fmi3Functions.h")
            .lines()
            .filter_map(|l| {
                let mut words = l.split_whitespace();
                match (words.next(), words.next(), words.next()) {
                    (Some("#define"), Some(name), Some(full))
                        if full == format!("fmi3FullName({name})") =>
                    {
                        Some(name.to_string())
                    }
                    _ => None,
                }
            })
            .collect();
        assert_eq!(declared, FUNCTIONS);
        let types = header("fmi3FunctionTypes.h");
        for f in FUNCTIONS {
            assert!(types.contains(&format!(" {f}TYPE")), "{f} has no TYPE");
        }
    }

    #[test]
    fn statuses_are_the_headers_and_decode_from_their_c_values_only() {
        let types = header("fmi3FunctionTypes.h");
        let block =
            &types[types.find("typedef enum {").unwrap()..types.find("} fmi3Status;").unwrap()];
        let names: Vec<&str> = block
            .lines()
            .skip(1)
            .map(|l| l.trim().trim_end_matches(','))
            .filter(|l| !l.is_empty())
            .collect();
        assert_eq!(names, Status::ALL.map(Status::name));
        for s in Status::ALL {
            assert_eq!(Status::from_c(s.to_c()), Some(s));
        }
        for raw in [-1, 5, 17, c_int::MIN, c_int::MAX] {
            assert_eq!(Status::from_c(raw), None, "{raw}");
        }
        assert_eq!(Status::Discard.to_string(), "fmi3Discard");
    }

    #[test]
    fn booleans_and_clocks_are_one_byte_and_the_version_is_the_headers() {
        assert_eq!(
            std::mem::size_of::<Fmi3Boolean>(),
            std::mem::size_of::<bool>()
        );
        assert_eq!(std::mem::size_of::<Fmi3Clock>(), 1);
        assert!(header("fmi3PlatformTypes.h").contains("typedef            bool fmi3Boolean;"));
        assert!(
            header("fmi3Functions.h").contains(&format!("#define fmi3Version \"{FMI3_VERSION}\""))
        );
        assert_eq!(std::mem::size_of::<Status>(), std::mem::size_of::<c_int>());
        assert_eq!(
            std::mem::size_of::<Option<LogMessageCallback>>(),
            std::mem::size_of::<*const c_void>()
        );
    }
}
