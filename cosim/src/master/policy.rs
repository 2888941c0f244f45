//! The failure policy: what the master calls, and what it no longer calls, when a slave
//! fails or ends the run, and the report of a failure.
//!
//! As FMI allows a master to react:
//! - a discard (a step the slave refused, and asked not to be ended by): the run fails, and
//!   every slave is terminated and freed;
//! - an error: only the failing instance is freed (terminating it is illegal after an
//!   error); the others are terminated and freed;
//! - a fatal failure: nothing more is called on any instance of the same FMU, not even to
//!   free it; the others are terminated and freed;
//! - a refused call (it returned OK or a warning but broke the standard: a get that left
//!   values unwritten, a step that returned early): as a discard, reported as what it did;
//! - a step that asks to end the simulation ([`fmi_import::StepEnd::terminate`]) ends the
//!   run cleanly at its last successful time: with a single slave the row there is
//!   recorded, as fmpy does; with several, the others may already be at `t_{k+1}` and the
//!   last consistent row is the one at `t_k`.
//!
//! In every case the rows already given to the sink stay there, and the report names the
//! slave, the call (in the words of its FMI version), the time and the slave's last log
//! lines.

use std::fmt;

use fmi_import::{Failure, FailureKind, FmiVersion, SlaveResult, StepEnd};

use crate::recorder::Num;
use crate::sink::Sink;

use super::{EarlyEnd, End, Master, MasterError, Outcome};

/// Where an instance is in its life, as far as the policy needs to know.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Life {
    Instantiated,
    Initializing,
    Stepping,
    Freed,
    Abandoned,
}

/// A slave call that stopped the run.
#[derive(Debug, Clone, PartialEq)]
pub struct FailureReport {
    pub slave: String,
    /// The call, as the slave's FMI version names it (`fmi2DoStep`, `fmi2Set (stimulus)`).
    pub call: String,
    pub time: f64,
    pub kind: FailureKind,
    /// The slave's FMI version, which names the status.
    pub fmi: FmiVersion,
    pub message: String,
    /// Set when the call was a step that returned early, which this importer does not allow
    /// (it instantiates with `earlyReturnAllowed = false`): `kind` is Refused, the FMU's
    /// status was OK or a warning.
    pub early_return: Option<EarlyReturn>,
    pub log: Vec<String>,
    /// Time of the last row given to the observer, if any.
    pub last_recorded: Option<f64>,
    pub cleanup_warnings: Vec<String>,
}

/// What a step that returned early reported.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EarlyReturn {
    pub last_successful_time: f64,
    /// Its status was a warning, not OK.
    pub warning: bool,
}

impl fmt::Display for FailureReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.early_return {
            Some(e) => write!(
                f,
                "{}: {} from t = {} returned early (earlyReturn = true) at lastSuccessfulTime = \
                 {} though early return was not allowed; its status was {}{}",
                self.slave,
                self.call,
                Num(self.time),
                Num(e.last_successful_time),
                self.fmi.prefix(),
                if e.warning { "Warning" } else { "OK" }
            )?,
            None if self.kind == FailureKind::Refused => {
                write!(f, "{}: {} at t = {}", self.slave, self.call, Num(self.time))?
            }
            None => write!(
                f,
                "{}: {} returned {} at t = {}",
                self.slave,
                self.call,
                self.fmi.status(self.kind),
                Num(self.time)
            )?,
        }
        if !self.message.is_empty() {
            write!(f, ": {}", self.message)?;
        }
        match self.last_recorded {
            Some(t) => write!(f, " (results written up to t = {})", Num(t)),
            None => write!(f, " (no results written)"),
        }
    }
}

impl Master<'_, '_> {
    /// Applies the policy to a failed `call` (named without its version's prefix:
    /// `DoStep`, `Get (record)`) of slave `i`.
    pub(super) fn check_call(
        &mut self,
        i: usize,
        call: &'static str,
        t: f64,
        r: SlaveResult,
    ) -> Result<(), MasterError> {
        r.map_err(|f| self.fail(i, call, t, f))
    }

    /// A step of slave `i` from `t` asked to end the simulation at `time`: the run ends
    /// cleanly.
    pub(super) fn end_early(
        &mut self,
        i: usize,
        t: f64,
        time: f64,
        sink: &mut dyn Sink,
    ) -> Result<Outcome, MasterError> {
        let log = self.slaves[i].recent_log();
        if self.slaves.len() == 1 && time > t {
            self.record(time, sink)?;
        }
        let warnings = self.shutdown();
        Ok(Outcome {
            steps: self.steps,
            rows: self.rows,
            end_time: self.last_recorded.unwrap_or(t),
            end: End::Discarded(EarlyEnd {
                slave: self.slaves[i].name().to_string(),
                fmi: self.slaves[i].fmi_version(),
                time,
                step_start: t,
                log,
            }),
            warnings,
        })
    }

    /// Applies the failure policy and builds the report.
    pub(super) fn fail(&mut self, i: usize, call: &'static str, t: f64, f: Failure) -> MasterError {
        let log = self.slaves[i].recent_log();
        let slave = self.slaves[i].name().to_string();
        let fmi = self.slaves[i].fmi_version();
        match f.kind {
            FailureKind::Fatal => self.abandon_fmu_of(i),
            FailureKind::Error => {
                self.slaves[i].free_instance();
                self.life[i] = Life::Freed;
            }
            FailureKind::Discard | FailureKind::Refused => {}
        }
        let cleanup_warnings = self.shutdown();
        MasterError::Slave(Box::new(FailureReport {
            slave,
            call: format!("{}{call}", fmi.prefix()),
            time: t,
            kind: f.kind,
            fmi,
            message: f.message,
            early_return: None,
            log,
            last_recorded: self.last_recorded,
            cleanup_warnings,
        }))
    }

    /// A step of slave `i` from `t` returned early, which was not allowed: refused (the
    /// policy of a discard), with a report that says what the step did.
    pub(super) fn refuse_early_return(&mut self, i: usize, t: f64, end: StepEnd) -> MasterError {
        let refused = Failure {
            kind: FailureKind::Refused,
            message: String::new(),
        };
        let mut error = self.fail(i, "DoStep", t, refused);
        if let MasterError::Slave(report) = &mut error {
            report.early_return = Some(EarlyReturn {
                last_successful_time: end.last_successful_time,
                warning: end.warning,
            });
        }
        error
    }

    /// After a fatal failure of slave `i`: no call at all on any instance of its FMU.
    fn abandon_fmu_of(&mut self, i: usize) {
        let group = self.system.instances[i].fmu;
        for j in 0..self.slaves.len() {
            if self.system.instances[j].fmu == group && self.life[j] != Life::Freed {
                self.slaves[j].abandon();
                self.life[j] = Life::Abandoned;
            }
        }
    }

    /// Terminates the slaves that may be terminated, then frees every slave not yet freed or
    /// abandoned. Returns the problems met.
    pub(super) fn shutdown(&mut self) -> Vec<String> {
        let mut warnings = Vec::new();
        for &i in &self.system.order {
            if self.life[i] == Life::Stepping {
                if let Err(f) = self.slaves[i].terminate() {
                    let fmi = self.slaves[i].fmi_version();
                    warnings.push(format!(
                        "{}: {}Terminate returned {}: {}",
                        self.slaves[i].name(),
                        fmi.prefix(),
                        fmi.status(f.kind),
                        f.message
                    ));
                    if f.kind == FailureKind::Fatal {
                        self.abandon_fmu_of(i);
                    }
                }
            }
        }
        for &i in &self.system.order {
            if matches!(
                self.life[i],
                Life::Instantiated | Life::Initializing | Life::Stepping
            ) {
                self.slaves[i].free_instance();
                self.life[i] = Life::Freed;
            }
        }
        warnings
    }
}
