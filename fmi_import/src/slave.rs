//! The co-simulation slave: what a master needs from one FMU instance, whatever its FMI
//! version, and the vocabulary the master's messages take from it.
//!
//! The trait follows FMI 3.0, the larger of the two interfaces, so that an FMI 3.0 slave
//! implements it as it stands and an FMI 2.0 slave ([`crate::Fmi2Slave`]) maps onto it:
//!
//! - values are got and set by value references and a slice of values for every FMI 3.0
//!   type; `values.len()` is FMI 3.0's `nValues`, so an array variable is one value reference
//!   and many values. A type the slave's version lacks is refused ([`Slave::unsupported`],
//!   the provided methods' answer), naming the type and the variables;
//! - initialisation takes the tolerance, start and stop, as `fmi3EnterInitializationMode`
//!   does. FMI 2.0 gives them to `fmi2SetupExperiment` before any start value is set, and
//!   only then enters initialisation mode; [`Slave::setup_experiment`] is that earlier call,
//!   which an FMI 3.0 slave leaves to its default (nothing);
//! - a step reports what `fmi3DoStep`'s out-arguments do ([`StepEnd`]): whether the slave
//!   asks to end the simulation, whether it returned early, and the last successful time.
//!   An FMI 2.0 slave derives them from fmi2Discard and its status queries.
//!
//! Failures carry a [`FailureKind`], the three classes a master's failure policy tells apart
//! (discard, error, fatal); [`FmiVersion`] names calls and statuses as the slave's version
//! spells them, so that the master's messages need not know it.

#![forbid(unsafe_code)]

use std::fmt;

/// The FMI version a slave speaks: it names the C functions and the statuses in messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum FmiVersion {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

impl FmiVersion {
    /// The prefix of the C functions and statuses: `fmi2` (`fmi2DoStep`, `fmi2Error`).
    pub fn prefix(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "fmi2",
            FmiVersion::Fmi3 => "fmi3",
        }
    }

    /// The status a failure of `kind` has: `fmi2Discard`, `fmi2Error`, `fmi2Fatal`.
    pub fn status(self, kind: FailureKind) -> StatusName {
        StatusName {
            version: self,
            kind,
        }
    }

    /// How a slave of this version says, from a step, that the simulation should end.
    pub fn termination(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "fmi2Discard with fmi2Terminated = true",
            FmiVersion::Fmi3 => "terminateSimulation = true",
        }
    }

    /// The version as the standard writes it, `FMI 2.0`.
    pub fn name(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "FMI 2.0",
            FmiVersion::Fmi3 => "FMI 3.0",
        }
    }
}

/// A failure's status as its FMI version writes it (`fmi2Error`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StatusName {
    version: FmiVersion,
    kind: FailureKind,
}

impl fmt::Display for StatusName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", self.version.prefix(), self.kind.word())
    }
}

/// The value types of FMI 3.0, which the slave interface passes. FMI 2.0 has four of them:
/// its Real is Float64, its Integer (and Enumeration) Int32, and Boolean and String.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ValueType {
    Float32,
    Float64,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Binary,
}

impl ValueType {
    /// FMI 3.0's name of the type (`Float64`, `Int32`, `Binary`).
    pub fn fmi3_name(self) -> &'static str {
        match self {
            ValueType::Float32 => "Float32",
            ValueType::Float64 => "Float64",
            ValueType::Int8 => "Int8",
            ValueType::UInt8 => "UInt8",
            ValueType::Int16 => "Int16",
            ValueType::UInt16 => "UInt16",
            ValueType::Int32 => "Int32",
            ValueType::UInt32 => "UInt32",
            ValueType::Int64 => "Int64",
            ValueType::UInt64 => "UInt64",
            ValueType::Boolean => "Boolean",
            ValueType::String => "String",
            ValueType::Binary => "Binary",
        }
    }
}

/// The name messages give a type: FMI 2.0's for the four types it has (`Real`, `Integer`,
/// `Boolean`, `String`), so that messages about FMI 2.0 systems read in its words, and FMI
/// 3.0's for the others.
impl fmt::Display for ValueType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ValueType::Float64 => "Real",
            ValueType::Int32 => "Integer",
            other => other.fmi3_name(),
        })
    }
}

/// How a slave call failed, in the classes of the master's failure policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailureKind {
    /// The call was refused, the instance is intact (a discarded step).
    Discard,
    /// The instance is broken: only freeing it is allowed.
    Error,
    /// Every instance of the FMU is broken: nothing more may be called on any of them.
    Fatal,
    /// The call returned OK or a warning, but what it did breaks the standard (a get that
    /// left values unwritten): the run fails as after a discard, and the report says what
    /// happened rather than a status the FMU did not return.
    Refused,
}

impl FailureKind {
    /// The status without its version's prefix: `Discard`, `Error`, `Fatal`.
    pub fn word(self) -> &'static str {
        match self {
            FailureKind::Discard => "Discard",
            FailureKind::Error => "Error",
            FailureKind::Fatal => "Fatal",
            // Not a status: the call's own status was OK or a warning.
            FailureKind::Refused => "Refused",
        }
    }
}

/// A failed slave call.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    pub kind: FailureKind,
    /// What went wrong beyond the status, if anything (empty when the FMU only returned it).
    pub message: String,
}

/// The result of a slave call.
pub type SlaveResult<T = ()> = Result<T, Failure>;

/// How a step that did not fail ended: what `fmi3DoStep` reports in its out-arguments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepEnd {
    /// The slave asks the master to end the simulation (FMI 3.0 `terminateSimulation`;
    /// FMI 2.0: fmi2Discard, then fmi2Terminated = true).
    pub terminate: bool,
    /// The step stopped before `t + h` (FMI 3.0 `earlyReturn`; FMI 2.0: a discarded step).
    pub early_return: bool,
    /// Where the slave's time stands: `t + h` after a full step, else the last successful
    /// time it reported (FMI 2.0 fmi2LastSuccessfulTime, or `t` when it cannot say).
    pub last_successful_time: f64,
    /// The step's status was a warning (fmi2Warning, fmi3Warning), not OK: a step refused for
    /// its out-arguments (an early return) is reported with the status it had.
    pub warning: bool,
}

impl StepEnd {
    /// A full step to `end`.
    pub fn complete(end: f64) -> StepEnd {
        StepEnd {
            terminate: false,
            early_return: false,
            last_successful_time: end,
            warning: false,
        }
    }
}

/// The typed get and set methods of [`Slave`], one per FMI 3.0 type, each provided with a body
/// that refuses its type through [`Slave::unsupported`]: a slave overrides the types its FMI
/// version has.
macro_rules! refused_by_default {
    (
        get $get_doc:literal: $($get:ident($gt:ty) $gty:ident),+;
        set $set_doc:literal: $($set:ident($st:ty) $sty:ident),+;
    ) => {
        $(
            #[doc = $get_doc]
            fn $get(&mut self, vrs: &[u32], values: &mut [$gt]) -> SlaveResult {
                let _ = values;
                Err(self.unsupported(ValueType::$gty, vrs))
            }
        )+
        $(
            #[doc = $set_doc]
            fn $set(&mut self, vrs: &[u32], values: &[$st]) -> SlaveResult {
                let _ = values;
                Err(self.unsupported(ValueType::$sty, vrs))
            }
        )+
    };
}

/// What the master needs from one co-simulation slave (an FMU instance, or a fake).
///
/// The typed get and set methods are provided: each refuses its type with
/// [`Slave::unsupported`], so that a slave implements the types its version has.
pub trait Slave {
    /// The instance name, for messages.
    fn name(&self) -> &str;
    /// The FMI version, which names the calls and statuses in messages.
    fn fmi_version(&self) -> FmiVersion;
    /// Once, right after instantiation and before any value is set. FMI 2.0 passes the
    /// experiment to fmi2SetupExperiment here; FMI 3.0 has no such call, so by default it
    /// does nothing.
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> SlaveResult {
        let _ = (tolerance, start, stop);
        Ok(())
    }
    /// Initialisation mode for the experiment, as `fmi3EnterInitializationMode(tolerance,
    /// start, stop)`; an FMI 2.0 slave had its fmi2SetupExperiment and calls
    /// fmi2EnterInitializationMode.
    fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> SlaveResult;
    fn exit_initialization_mode(&mut self) -> SlaveResult;

    refused_by_default! {
        get "Reads `values.len()` values of the variables `vrs` (an array variable is as many \
             values as it has elements): FMI 3.0's `nValues`.": get_float32(f32) Float32, get_float64(f64) Float64, get_int8(i8) Int8,
            get_uint8(u8) UInt8, get_int16(i16) Int16, get_uint16(u16) UInt16,
            get_int32(i32) Int32, get_uint32(u32) UInt32, get_int64(i64) Int64,
            get_uint64(u64) UInt64, get_boolean(bool) Boolean, get_string(String) String,
            get_binary(Vec<u8>) Binary;
        set "Writes the values to the variables `vrs`, `values.len()` of them.": set_float32(f32) Float32, set_float64(f64) Float64, set_int8(i8) Int8,
            set_uint8(u8) UInt8, set_int16(i16) Int16, set_uint16(u16) UInt16,
            set_int32(i32) Int32, set_uint32(u32) UInt32, set_int64(i64) Int64,
            set_uint64(u64) UInt64, set_boolean(bool) Boolean, set_string(&str) String,
            set_binary(&[u8]) Binary;
    }

    /// One step from `t` to `t + h` (with noSetFMUStatePriorToCurrentPoint = true).
    fn do_step(&mut self, t: f64, h: f64) -> SlaveResult<StepEnd>;
    fn terminate(&mut self) -> SlaveResult;
    /// Frees the instance now; no call follows.
    fn free_instance(&mut self);
    /// After a fatal failure: never call the FMU again, not even to free the instance.
    fn abandon(&mut self);
    /// The slave's most recent log lines, oldest first, for error reports.
    fn recent_log(&self) -> Vec<String>;

    /// The failure of a get or set of a type the slave does not have, naming the type and
    /// the value references.
    fn unsupported(&self, ty: ValueType, vrs: &[u32]) -> Failure {
        Failure {
            kind: FailureKind::Error,
            message: format!(
                "{} has no {} values (value references {vrs:?})",
                self.fmi_version().name(),
                ty.fmi3_name()
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn types_are_named_in_the_words_of_the_version_that_has_them() {
        assert_eq!(ValueType::Float64.to_string(), "Real");
        assert_eq!(ValueType::Int32.to_string(), "Integer");
        assert_eq!(ValueType::Boolean.to_string(), "Boolean");
        assert_eq!(ValueType::UInt16.to_string(), "UInt16");
        assert_eq!(ValueType::Float64.fmi3_name(), "Float64");
        assert_eq!(
            FmiVersion::Fmi2.status(FailureKind::Discard).to_string(),
            "fmi2Discard"
        );
    }

    /// A slave of no type at all: every typed call is refused by the provided methods.
    struct Bare;

    impl Slave for Bare {
        fn name(&self) -> &str {
            "bare"
        }
        fn fmi_version(&self) -> FmiVersion {
            FmiVersion::Fmi2
        }
        fn enter_initialization_mode(
            &mut self,
            _: Option<f64>,
            _: f64,
            _: Option<f64>,
        ) -> SlaveResult {
            Ok(())
        }
        fn exit_initialization_mode(&mut self) -> SlaveResult {
            Ok(())
        }
        fn do_step(&mut self, t: f64, h: f64) -> SlaveResult<StepEnd> {
            Ok(StepEnd::complete(t + h))
        }
        fn terminate(&mut self) -> SlaveResult {
            Ok(())
        }
        fn free_instance(&mut self) {}
        fn abandon(&mut self) {}
        fn recent_log(&self) -> Vec<String> {
            Vec::new()
        }
    }

    #[test]
    fn the_provided_methods_refuse_their_type_by_name() {
        let mut s = Bare;
        assert_eq!(s.setup_experiment(None, 0.0, None), Ok(()));
        let e = s.set_float32(&[3, 4], &[1.0, 2.0]).unwrap_err();
        assert_eq!(e.kind, FailureKind::Error);
        assert_eq!(
            e.message,
            "FMI 2.0 has no Float32 values (value references [3, 4])"
        );
        let e = s.get_binary(&[7], &mut [Vec::new()]).unwrap_err();
        assert!(e.message.contains("Binary"), "{}", e.message);
    }
}
