//! The FMI 2.0 co-simulation slave: an [`Instance`] behind the version-neutral [`Slave`]
//! trait.
//!
//! FMI 2.0 has four of FMI 3.0's types (Real as Float64, Integer and Enumeration as Int32,
//! Boolean, String); a get or set of any other is refused, naming the type and the variables
//! of those value references. The experiment goes to fmi2SetupExperiment before any start
//! value is set ([`Slave::setup_experiment`]), as fmpy does, and initialisation mode is
//! entered afterwards.
//!
//! A step's end is derived as the master's failure policy needs it ([`step_end`]): a
//! discarded step ends the run cleanly only when fmi2GetBooleanStatus(fmi2Terminated) says
//! so, at fmi2GetRealStatus(fmi2LastSuccessfulTime); without fmi2Terminated it is a failure
//! (fmpy would retry the step for ever).

#![forbid(unsafe_code)]

use std::sync::Arc;

use model_description::ModelDescription;

use crate::instance::{Instance, InstanceError, Status};
use crate::slave::{Failure, FailureKind, FmiVersion, Slave, SlaveResult, StepEnd, ValueType};

/// An FMI 2.0 instance as a master's slave.
pub struct Fmi2Slave {
    name: String,
    instance: Option<Instance>,
    /// The log lines, kept when the instance goes away.
    last_log: Vec<String>,
    /// Names the variables of a refused type.
    description: Arc<ModelDescription>,
}

impl Fmi2Slave {
    /// Wraps an instance of the FMU whose model description is `description`.
    pub fn new(instance: Instance, description: Arc<ModelDescription>) -> Fmi2Slave {
        Fmi2Slave {
            name: instance.name().to_string(),
            instance: Some(instance),
            last_log: Vec::new(),
            description,
        }
    }

    fn with<T>(
        &mut self,
        f: impl FnOnce(&mut Instance) -> Result<T, InstanceError>,
    ) -> SlaveResult<T> {
        let instance = self.instance.as_mut().ok_or_else(|| Failure {
            kind: FailureKind::Error,
            message: "the instance was already freed".into(),
        })?;
        match f(instance) {
            Ok(v) => Ok(v),
            // A refusal of the FMU says why only in its log: its last error line goes with it.
            Err(e) => {
                let mut failure = failure(e);
                if failure.message.is_empty() {
                    if let Some(line) = instance.last_error_log() {
                        failure.message = format!("the FMU logged: {}", line.message);
                    }
                }
                Err(failure)
            }
        }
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

/// The master's view of a failed call: its class, and a message when the instance wrapper
/// refused it itself (a call after fmi2Fatal, a bad argument).
pub(crate) fn failure(e: InstanceError) -> Failure {
    let kind = match &e {
        InstanceError::Call { status, .. } => match status {
            Status::Discard => FailureKind::Discard,
            Status::Fatal => FailureKind::Fatal,
            _ => FailureKind::Error,
        },
        InstanceError::Call3 { status, .. } => match status {
            fmi3_types::Status::Discard => FailureKind::Discard,
            fmi3_types::Status::Fatal => FailureKind::Fatal,
            _ => FailureKind::Error,
        },
        InstanceError::AfterFatal { .. } | InstanceError::AfterFatal3 { .. } => FailureKind::Fatal,
        InstanceError::Unwritten { .. } => FailureKind::Refused,
        _ => FailureKind::Error,
    };
    let message = match &e {
        InstanceError::Call { .. } | InstanceError::Call3 { .. } => String::new(),
        other => other.to_string(),
    };
    Failure { kind, message }
}

/// fmi2Pending is a failure here: this importer makes no asynchronous steps.
pub(crate) fn ok(status: Status) -> SlaveResult {
    match status {
        Status::Pending => Err(Failure {
            kind: FailureKind::Error,
            message: "fmi2Pending: asynchronous steps are not supported".into(),
        }),
        _ => Ok(()),
    }
}

/// `first; second`, or `second` alone when `first` is empty.
fn join_message(first: &str, second: &str) -> String {
    if first.is_empty() {
        second.trim().to_string()
    } else {
        format!("{first}; {}", second.trim())
    }
}

/// The end of a step from `t` to `end` whose fmi2DoStep gave `status`, asking `slave`'s
/// status queries only after a discard: first fmi2GetBooleanStatus(fmi2Terminated), then,
/// when it is true, fmi2GetRealStatus(fmi2LastSuccessfulTime) (`t` when that query fails).
pub(crate) fn step_end<S>(
    status: SlaveResult,
    t: f64,
    end: f64,
    slave: &mut S,
    terminated: impl FnOnce(&mut S) -> SlaveResult<bool>,
    last_successful_time: impl FnOnce(&mut S) -> SlaveResult<f64>,
) -> SlaveResult<StepEnd> {
    let discard = match status {
        Ok(()) => return Ok(StepEnd::complete(end)),
        Err(f) if f.kind == FailureKind::Discard => f,
        Err(f) => return Err(f),
    };
    match terminated(slave) {
        Ok(true) => Ok(StepEnd {
            terminate: true,
            early_return: true,
            last_successful_time: last_successful_time(slave).unwrap_or(t),
            warning: false,
        }),
        Ok(false) => Err(Failure {
            kind: FailureKind::Discard,
            message: join_message(&discard.message, "fmi2Terminated is false"),
        }),
        Err(g) => Err(Failure {
            kind: FailureKind::Discard,
            message: join_message(
                &discard.message,
                &format!(
                    "then fmi2GetBooleanStatus(fmi2Terminated) returned {} {}",
                    FmiVersion::Fmi2.status(g.kind),
                    g.message
                ),
            ),
        }),
    }
}

impl Slave for Fmi2Slave {
    fn name(&self) -> &str {
        &self.name
    }
    fn fmi_version(&self) -> FmiVersion {
        FmiVersion::Fmi2
    }
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> SlaveResult {
        self.with(|i| i.setup_experiment(tolerance, start, stop))
            .and_then(ok)
    }
    fn enter_initialization_mode(
        &mut self,
        _tolerance: Option<f64>,
        _start: f64,
        _stop: Option<f64>,
    ) -> SlaveResult {
        // The experiment went to fmi2SetupExperiment already.
        self.with(|i| i.enter_initialization_mode()).and_then(ok)
    }
    fn exit_initialization_mode(&mut self) -> SlaveResult {
        self.with(|i| i.exit_initialization_mode()).and_then(ok)
    }
    fn get_float64(&mut self, vrs: &[u32], values: &mut [f64]) -> SlaveResult {
        self.with(|i| i.get_real(vrs, values)).and_then(ok)
    }
    fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> SlaveResult {
        self.with(|i| i.set_real(vrs, values)).and_then(ok)
    }
    fn get_int32(&mut self, vrs: &[u32], values: &mut [i32]) -> SlaveResult {
        self.with(|i| i.get_integer(vrs, values)).and_then(ok)
    }
    fn set_int32(&mut self, vrs: &[u32], values: &[i32]) -> SlaveResult {
        self.with(|i| i.set_integer(vrs, values)).and_then(ok)
    }
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> SlaveResult {
        self.with(|i| i.get_boolean(vrs, values)).and_then(ok)
    }
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> SlaveResult {
        self.with(|i| i.set_boolean(vrs, values)).and_then(ok)
    }
    fn get_string(&mut self, vrs: &[u32], values: &mut [String]) -> SlaveResult {
        self.with(|i| i.get_string(vrs, values)).and_then(ok)
    }
    fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> SlaveResult {
        self.with(|i| i.set_string(vrs, values)).and_then(ok)
    }
    fn do_step(&mut self, t: f64, h: f64) -> SlaveResult<StepEnd> {
        let status = self.with(|i| i.do_step(t, h, true)).and_then(ok);
        if status.is_ok() {
            return Ok(StepEnd::complete(t + h));
        }
        step_end(
            status,
            t,
            t + h,
            self,
            |s| s.with(|i| i.terminated()),
            |s| s.with(|i| i.last_successful_time()),
        )
    }
    fn terminate(&mut self) -> SlaveResult {
        self.with(|i| i.terminate()).and_then(ok)
    }
    fn free_instance(&mut self) {
        self.keep_log();
        // Dropping the instance calls fmi2FreeInstance (unless the FMU went fatal).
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
    fn unsupported(&self, ty: ValueType, vrs: &[u32]) -> Failure {
        let named: Vec<String> = vrs
            .iter()
            .map(|vr| {
                let names: Vec<&str> = self
                    .description
                    .model_variables
                    .iter()
                    .filter(|v| v.value_reference == *vr)
                    .map(|v| v.name.as_str())
                    .collect();
                if names.is_empty() {
                    format!("value reference {vr}")
                } else {
                    format!("value reference {vr} ({})", names.join(", "))
                }
            })
            .collect();
        Failure {
            kind: FailureKind::Error,
            message: format!(
                "FMI 2.0 has no {} type (its types are Real, Integer, Boolean and String): {} \
                 cannot be read or written as one",
                ty.fmi3_name(),
                named.join(", ")
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failures_map_to_master_kinds() {
        let call = |status| InstanceError::Call {
            instance: "i".into(),
            function: "fmi2DoStep",
            status,
        };
        assert_eq!(failure(call(Status::Discard)).kind, FailureKind::Discard);
        assert_eq!(failure(call(Status::Error)).kind, FailureKind::Error);
        assert_eq!(failure(call(Status::Fatal)).kind, FailureKind::Fatal);
        let after = InstanceError::AfterFatal {
            instance: "i".into(),
            function: "fmi2GetReal",
        };
        assert_eq!(failure(after).kind, FailureKind::Fatal);
        assert!(ok(Status::Pending).is_err());
        assert!(ok(Status::Warning).is_ok());
    }

    /// The FMU's answers to the status queries, and the queries asked, in order.
    struct Queries {
        terminated: SlaveResult<bool>,
        last_successful_time: SlaveResult<f64>,
        asked: Vec<&'static str>,
    }

    impl Queries {
        fn new(terminated: SlaveResult<bool>) -> Queries {
            Queries {
                terminated,
                last_successful_time: Ok(2.5),
                asked: Vec::new(),
            }
        }

        fn end(&mut self, status: SlaveResult) -> SlaveResult<StepEnd> {
            step_end(
                status,
                2.0,
                3.0,
                self,
                |q| {
                    q.asked.push("terminated?");
                    q.terminated.clone()
                },
                |q| {
                    q.asked.push("last_successful_time");
                    q.last_successful_time.clone()
                },
            )
        }
    }

    fn discard(message: &str) -> SlaveResult {
        Err(Failure {
            kind: FailureKind::Discard,
            message: message.into(),
        })
    }

    #[test]
    fn a_full_step_asks_nothing() {
        let mut q = Queries::new(Ok(true));
        assert_eq!(q.end(Ok(())), Ok(StepEnd::complete(3.0)));
        let error = Failure {
            kind: FailureKind::Error,
            message: "singular".into(),
        };
        assert_eq!(q.end(Err(error.clone())), Err(error));
        assert!(q.asked.is_empty());
    }

    #[test]
    fn discard_with_terminated_ends_at_the_last_successful_time() {
        let mut q = Queries::new(Ok(true));
        let end = q.end(discard("terminate please")).unwrap();
        assert_eq!(
            end,
            StepEnd {
                terminate: true,
                early_return: true,
                last_successful_time: 2.5,
                warning: false,
            }
        );
        assert_eq!(q.asked, ["terminated?", "last_successful_time"]);
        // An FMU that cannot say when it stopped stopped at the step's start.
        let mut q = Queries::new(Ok(true));
        q.last_successful_time = Err(Failure {
            kind: FailureKind::Error,
            message: String::new(),
        });
        assert_eq!(q.end(discard("")).unwrap().last_successful_time, 2.0);
    }

    #[test]
    fn discard_without_terminated_is_a_failure_that_says_so() {
        let mut q = Queries::new(Ok(false));
        let f = q.end(discard("too stiff")).unwrap_err();
        assert_eq!(f.kind, FailureKind::Discard);
        assert_eq!(f.message, "too stiff; fmi2Terminated is false");
        assert_eq!(q.asked, ["terminated?"]);
        let mut q = Queries::new(Ok(false));
        assert_eq!(
            q.end(discard("")).unwrap_err().message,
            "fmi2Terminated is false"
        );
        let mut q = Queries::new(Err(Failure {
            kind: FailureKind::Error,
            message: "not supported".into(),
        }));
        let f = q.end(discard("too stiff")).unwrap_err();
        assert_eq!(f.kind, FailureKind::Discard);
        assert_eq!(
            f.message,
            "too stiff; then fmi2GetBooleanStatus(fmi2Terminated) returned fmi2Error not supported"
        );
        assert_eq!(q.asked, ["terminated?"]);
    }
}
