//! The FMI 3.0 co-simulation slave: an [`Instance3`] behind the version-neutral [`Slave`]
//! trait, which follows FMI 3.0 already, so that every call maps onto one C function.
//!
//! A step's end comes from fmi3DoStep's out-arguments ([`step_end`]):
//! - `terminateSimulation` ends the run, as FMI 2.0's discard with fmi2Terminated does, at
//!   `t + h`, or at `lastSuccessfulTime` when the step also returned early;
//! - `earlyReturn` without it is reported as an early return, which the master refuses
//!   (this importer instantiates with `earlyReturnAllowed = false`);
//! - `lastSuccessfulTime` is read only when `earlyReturn` is set, as fmpy does: the Reference
//!   FMUs write `startTime + n` times their fixed step there, which falls short of `t + h`
//!   whenever `h` is not a multiple of it;
//! - fmi3Discard without `terminateSimulation` is a failure that says so, as FMI 2.0's
//!   discard without fmi2Terminated is.

#![forbid(unsafe_code)]

use fmi3_types::Status;

use crate::fmi2::failure;
use crate::instance::InstanceError;
use crate::instance3::{Instance3, StepOut};
use crate::slave::{Failure, FailureKind, FmiVersion, Slave, SlaveResult, StepEnd};

/// An FMI 3.0 instance as a master's slave.
pub struct Fmi3Slave {
    name: String,
    instance: Option<Instance3>,
    /// The log lines, kept when the instance goes away.
    last_log: Vec<String>,
}

impl Fmi3Slave {
    /// Wraps an instance.
    pub fn new(instance: Instance3) -> Fmi3Slave {
        Fmi3Slave {
            name: instance.name().to_string(),
            instance: Some(instance),
            last_log: Vec::new(),
        }
    }

    fn with<T>(
        &mut self,
        f: impl FnOnce(&mut Instance3) -> Result<T, InstanceError>,
    ) -> SlaveResult<T> {
        let instance = self.instance.as_mut().ok_or_else(|| Failure {
            kind: FailureKind::Error,
            message: "the instance was already freed".into(),
        })?;
        f(instance).map_err(failure)
    }

    fn keep_log(&mut self) {
        if let Some(instance) = &self.instance {
            self.last_log = instance
                .recent_log()
                .iter()
                .map(|l| l.to_string())
                .collect();
        }
    }
}

/// The end of a step from `t` to `t + h` whose fmi3DoStep gave `status` (when not a failure,
/// whether it was fmi3Warning) and `out`.
pub(crate) fn step_end(
    status: SlaveResult<bool>,
    out: StepOut,
    t: f64,
    h: f64,
) -> SlaveResult<StepEnd> {
    let at = if out.early_return {
        out.last_successful_time
    } else {
        t + h
    };
    let end = StepEnd {
        terminate: out.terminate_simulation,
        early_return: out.early_return,
        last_successful_time: at,
        warning: matches!(status, Ok(true)),
    };
    match status {
        Ok(_) => Ok(end),
        Err(f) if f.kind == FailureKind::Discard && out.terminate_simulation => Ok(end),
        Err(f) if f.kind == FailureKind::Discard => Err(Failure {
            kind: FailureKind::Discard,
            message: if f.message.is_empty() {
                "terminateSimulation is false".to_string()
            } else {
                format!("{}; terminateSimulation is false", f.message)
            },
        }),
        Err(f) => Err(f),
    }
}

/// The get and set methods of the slave, each forwarding to the instance's of the same name.
macro_rules! forward {
    ($($get:ident $set:ident $gt:ty, $st:ty;)+) => {
        $(
            fn $get(&mut self, vrs: &[u32], values: &mut [$gt]) -> SlaveResult {
                self.with(|i| i.$get(vrs, values))
            }
            fn $set(&mut self, vrs: &[u32], values: &[$st]) -> SlaveResult {
                self.with(|i| i.$set(vrs, values))
            }
        )+
    };
}

impl Slave for Fmi3Slave {
    fn name(&self) -> &str {
        &self.name
    }
    fn fmi_version(&self) -> FmiVersion {
        FmiVersion::Fmi3
    }
    fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> SlaveResult {
        self.with(|i| i.enter_initialization_mode(tolerance, start, stop))
    }
    fn exit_initialization_mode(&mut self) -> SlaveResult {
        self.with(|i| i.exit_initialization_mode())
    }
    forward! {
        get_float32 set_float32 f32, f32;
        get_float64 set_float64 f64, f64;
        get_int8 set_int8 i8, i8;
        get_uint8 set_uint8 u8, u8;
        get_int16 set_int16 i16, i16;
        get_uint16 set_uint16 u16, u16;
        get_int32 set_int32 i32, i32;
        get_uint32 set_uint32 u32, u32;
        get_int64 set_int64 i64, i64;
        get_uint64 set_uint64 u64, u64;
        get_boolean set_boolean bool, bool;
        get_string set_string String, &str;
        get_binary set_binary Vec<u8>, &[u8];
    }
    fn do_step(&mut self, t: f64, h: f64) -> SlaveResult<StepEnd> {
        let instance = self.instance.as_mut().ok_or_else(|| Failure {
            kind: FailureKind::Error,
            message: "the instance was already freed".into(),
        })?;
        let (status, out) = instance.do_step(t, h);
        let status = status.map(|s| s == Status::Warning).map_err(failure);
        step_end(status, out, t, h)
    }
    fn terminate(&mut self) -> SlaveResult {
        self.with(|i| i.terminate())
    }
    fn free_instance(&mut self) {
        self.keep_log();
        // Dropping the instance calls fmi3FreeInstance (unless the FMU went fatal).
        self.instance = None;
    }
    fn abandon(&mut self) {
        self.keep_log();
        if let Some(instance) = self.instance.take() {
            instance.mark_fatal();
            drop(instance);
        }
    }
    fn recent_log(&self) -> Vec<String> {
        match &self.instance {
            Some(i) => i.recent_log().iter().map(|l| l.to_string()).collect(),
            None => self.last_log.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn out(terminate: bool, early: bool) -> StepOut {
        StepOut {
            event_handling_needed: false,
            terminate_simulation: terminate,
            early_return: early,
            last_successful_time: 2.25,
        }
    }

    fn failed(kind: FailureKind) -> SlaveResult<bool> {
        Err(Failure {
            kind,
            message: String::new(),
        })
    }

    #[test]
    fn the_last_successful_time_counts_only_after_an_early_return() {
        assert_eq!(
            step_end(Ok(false), out(false, false), 2.0, 0.5),
            Ok(StepEnd::complete(2.5))
        );
        let end = step_end(Ok(false), out(true, false), 2.0, 0.5).unwrap();
        assert_eq!((end.terminate, end.last_successful_time), (true, 2.5));
        let end = step_end(Ok(false), out(true, true), 2.0, 0.5).unwrap();
        assert_eq!(
            (end.terminate, end.early_return, end.last_successful_time),
            (true, true, 2.25)
        );
        let end = step_end(Ok(false), out(false, true), 2.0, 0.5).unwrap();
        assert_eq!(
            (end.terminate, end.early_return, end.last_successful_time),
            (false, true, 2.25)
        );
    }

    #[test]
    fn a_discard_ends_the_run_only_with_terminate_simulation() {
        let end = step_end(failed(FailureKind::Discard), out(true, false), 2.0, 0.5).unwrap();
        assert!(end.terminate);
        let f = step_end(failed(FailureKind::Discard), out(false, false), 2.0, 0.5).unwrap_err();
        assert_eq!(f.kind, FailureKind::Discard);
        assert_eq!(f.message, "terminateSimulation is false");
        let f = step_end(failed(FailureKind::Error), out(true, false), 2.0, 0.5).unwrap_err();
        assert_eq!(f.kind, FailureKind::Error);
    }
}
