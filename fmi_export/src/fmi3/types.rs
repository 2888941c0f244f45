//! The C types of the FMI 3.0 headers, re-exported from the workspace's one definition in
//! [`fmi3_types`] (shared with the importer, so exporter and importer cannot drift), and the
//! conversion of the core's [`crate::Status`] into `fmi3Status`. Arguments that are C `bool`
//! arrive as their byte ([`Fmi3Boolean`]) and enumerations as plain `c_int`, so that a value
//! outside the standard's is an error, not undefined behaviour.

#![forbid(unsafe_code)]

pub use fmi3_types::{
    ClockUpdateCallback, Fmi3Binary, Fmi3Boolean, Fmi3Byte, Fmi3Clock, Fmi3DependencyKind,
    Fmi3Float32, Fmi3Float64, Fmi3FmuState, Fmi3Instance, Fmi3InstanceEnvironment, Fmi3Int16,
    Fmi3Int32, Fmi3Int64, Fmi3Int8, Fmi3IntervalQualifier, Fmi3String, Fmi3UInt16, Fmi3UInt32,
    Fmi3UInt64, Fmi3UInt8, Fmi3ValueReference, IntermediateUpdateCallback, LockPreemptionCallback,
    LogMessageCallback, Status, UnlockPreemptionCallback, FMI3_FALSE, FMI3_TRUE, FMI3_VERSION,
};

use crate::boundary::Failure;

impl From<crate::Status> for Status {
    fn from(s: crate::Status) -> Status {
        match s {
            crate::Status::Ok => Status::Ok,
            crate::Status::Warning => Status::Warning,
            crate::Status::Discard => Status::Discard,
            crate::Status::Error => Status::Error,
            crate::Status::Fatal => Status::Fatal,
        }
    }
}

/// What a function that returns `fmi3Status` returns when it cannot run: fmi3Error.
impl Failure for Status {
    fn failure() -> Status {
        Status::Error
    }
}

/// An `fmi3Boolean` argument: any byte but 0 is true.
pub fn is_true(b: Fmi3Boolean) -> bool {
    b != FMI3_FALSE
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn core_statuses_keep_their_c_values_and_any_non_zero_byte_is_true() {
        for s in (0..5).filter_map(crate::Status::from_code) {
            assert_eq!(Status::from(s).to_c(), s as i32);
        }
        assert!(is_true(FMI3_TRUE) && is_true(2) && is_true(255));
        assert!(!is_true(FMI3_FALSE));
    }
}
