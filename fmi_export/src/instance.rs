//! One FMU instance: the state machine, the values, the model and the logger, driven through
//! safe methods that mirror the fmi2 functions one to one. [`crate::ffi`] turns C arguments
//! into these calls; the in-process tests call them directly.
//!
//! Every method checks the state table first ([`crate::machine::allowed`]); a refused call
//! logs which call and which state and changes nothing. Set calls validate every value before
//! storing any, so a refused array stores nothing.
//!
//! An [`Instance`] is `#[repr(C)]` and starts with the [`InstanceHeader`] of [`crate::ffi`]:
//! the common magic, the layout version, the model's tag, and the importer's logger with the
//! instance name, so that an instance handed to another FMU built on this layer is recognised,
//! refused, and the refusal logged through this instance's own logger.

#![forbid(unsafe_code)]

use std::ffi::c_int;
use std::path::PathBuf;

use crate::ffi::{InstanceHeader, LogCallback};
use crate::logger::{Category, Logger};
use crate::machine::{self, Call, Refusal, State};
use crate::snapshot::Snapshot;
use crate::types::{self, Status};
use crate::variable::{Causality, Kind, Value, Values, Variability, Variable};
use crate::{Model, StepError, StepOutcome};

/// Relative tolerance on communication points: `|t - t_fmu| <= TIME_TOLERANCE * max(1, |t|)`.
/// Masters compute `t_k = t0 + k H` while the FMU stores `t_{k-1} + H`; the two differ by a
/// few ULP, and fmpy's last step often ends a few ULP past stopTime.
pub const TIME_TOLERANCE: f64 = 1e-9;

/// What the status queries report about the last fmi2DoStep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LastStep {
    pub status: Status,
    pub last_successful_time: f64,
    pub terminated: bool,
}

/// One instance of the model `M`. `#[repr(C)]` with the header first: [`crate::ffi`] reads
/// the header through the raw component pointer before it forms any reference.
#[repr(C)]
pub struct Instance<M: Model> {
    /// Built from `logger` and pointing into it (the instance name); the logger is never
    /// replaced for the life of the instance.
    header: InstanceHeader,
    pub(crate) logger: Logger,
    pub(crate) state: State,
    pub(crate) poisoned: bool,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) values: Values,
    scratch: Values,
    /// The model, built at fmi2ExitInitializationMode (none before: no default model is
    /// built that the parameters would replace).
    pub(crate) model: Option<M>,
    pub(crate) last: LastStep,
    resources: Option<PathBuf>,
}

/// The arguments of fmi2Instantiate, already converted from C. [`crate::ffi`] has refused a
/// NULL `instanceName`, a NULL `functions` and a NULL `functions->logger` before; in process,
/// `logger: None` makes an instance that logs nothing.
pub struct InstantiateArgs<'a> {
    pub instance_name: &'a str,
    pub fmu_type: c_int,
    pub guid: Option<&'a str>,
    /// The GUID of this binary ([`crate::describe::ModelGuid`]), or why it cannot be derived.
    pub expected_guid: Result<&'a str, &'a str>,
    pub resource_location: Option<&'a str>,
    /// The importer's `functions->logger` and `componentEnvironment`.
    pub logger: Option<LogCallback>,
    pub visible: bool,
    pub logging_on: bool,
}

fn tolerance(t: f64) -> f64 {
    TIME_TOLERANCE * t.abs().max(1.0)
}

impl<M: Model> Instance<M> {
    /// fmi2Instantiate. On failure the reason has been logged through the importer's logger
    /// (when it gave one) and is returned.
    pub fn instantiate(args: InstantiateArgs<'_>) -> Result<Self, String> {
        let logger = Logger::new(args.logger, args.instance_name, args.logging_on);
        let fail = |msg: String| {
            logger.log(
                Status::Error,
                Category::StatusError,
                format_args!("fmi2Instantiate: {msg}"),
            );
            Err(msg)
        };
        if args.instance_name.trim().is_empty() {
            return fail(format!(
                "instanceName \"{}\" has no character other than white space; FMI 2.0 requires \
                 a non-empty name",
                args.instance_name
            ));
        }
        if args.fmu_type != types::FMI2_CO_SIMULATION {
            let what = if args.fmu_type == types::FMI2_MODEL_EXCHANGE {
                "fmi2ModelExchange".to_string()
            } else {
                format!("the unknown fmuType {}", args.fmu_type)
            };
            return fail(format!(
                "{} supports co-simulation only; {what} was requested",
                M::INFO.model_identifier
            ));
        }
        let expected = match args.expected_guid {
            Ok(g) => g,
            Err(e) => return fail(format!("the model description cannot be built: {e}")),
        };
        match args.guid {
            Some(g) if g == expected => {}
            Some(g) => {
                return fail(format!(
                    "fmuGUID \"{g}\" does not match this binary's GUID \"{expected}\"; the \
                     modelDescription.xml comes from another build of {}",
                    M::INFO.model_identifier
                ))
            }
            None => return fail("fmuGUID is NULL".to_string()),
        }
        let resources = match args.resource_location {
            None | Some("") => None,
            Some(uri) => match crate::uri::resource_path(uri) {
                Ok(p) => Some(p),
                Err(e) => {
                    logger.log(
                        Status::Warning,
                        Category::StatusWarning,
                        format_args!("fmi2Instantiate: {e}; continuing without resources"),
                    );
                    None
                }
            },
        };
        let values = Values::start(M::VARIABLES);
        let inst = Instance {
            header: InstanceHeader::new::<M>(&logger),
            logger,
            state: State::Instantiated,
            poisoned: false,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            scratch: values.clone(),
            values,
            model: None,
            last: LastStep {
                status: Status::Ok,
                last_successful_time: 0.0,
                terminated: false,
            },
            resources,
        };
        inst.event(format_args!(
            "fmi2Instantiate: {} instance \"{}\" created (visible = {})",
            M::INFO.model_identifier,
            args.instance_name,
            args.visible
        ));
        Ok(inst)
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The FMU's current time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The values of every variable.
    pub fn values(&self) -> &Values {
        &self.values
    }

    /// The model, once initialised.
    pub fn model(&self) -> Option<&M> {
        self.model.as_ref()
    }

    /// The resource directory from fmuResourceLocation, if one was given and understood.
    pub fn resources(&self) -> Option<&std::path::Path> {
        self.resources.as_deref()
    }

    /// Whether a panic has poisoned the instance.
    pub fn poisoned(&self) -> bool {
        self.poisoned
    }

    /// The instance's logger.
    pub fn logger(&self) -> &Logger {
        &self.logger
    }

    pub(crate) fn event(&self, args: std::fmt::Arguments<'_>) {
        self.logger.log(Status::Ok, Category::Events, args);
    }

    /// Log an fmi2Error for a usage error and return the status.
    pub(crate) fn usage(&self, function: &str, args: std::fmt::Arguments<'_>) -> Status {
        self.logger.log(
            Status::Error,
            Category::StatusError,
            format_args!("{function}: {args}"),
        );
        Status::Error
    }

    /// Log an fmi2Error for a model error, move to the error state and return the status.
    pub(crate) fn model_error(&mut self, function: &str, args: std::fmt::Arguments<'_>) -> Status {
        self.logger.log(
            Status::Error,
            Category::StatusError,
            format_args!(
                "{function}: {args} (instance now in the error state; fmi2Reset or \
                 fmi2SetFMUstate recover)"
            ),
        );
        self.state = State::Error;
        Status::Error
    }

    /// Called by the panic boundary after an entry point panicked.
    pub(crate) fn poison(&mut self, function: &str, message: &str) {
        self.poisoned = true;
        self.state = State::Error;
        self.logger.log(
            Status::Error,
            Category::StatusError,
            format_args!(
                "{function}: internal error (panic: {message}); the instance accepts only \
                 fmi2Reset and fmi2FreeInstance now"
            ),
        );
    }

    /// The state-table check shared by every entry point.
    pub fn check(&self, call: Call, function: &str) -> Result<(), Status> {
        if self.poisoned && !machine::allowed_when_poisoned(call) {
            return Err(self.usage(
                function,
                format_args!(
                    "not allowed: the instance panicked earlier and accepts only fmi2Reset and \
                     fmi2FreeInstance"
                ),
            ));
        }
        if !self.poisoned && !machine::allowed(call, self.state) {
            return Err(self.usage(
                function,
                format_args!("not allowed in state {}", self.state.name()),
            ));
        }
        Ok(())
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        if let Err(s) = self.check(Call::SetDebugLogging, "fmi2SetDebugLogging") {
            return s;
        }
        match self
            .logger
            .set_debug_logging(on, categories.iter().copied())
        {
            Ok(()) => Status::Ok,
            Err(e) => self.usage("fmi2SetDebugLogging", format_args!("{e}")),
        }
    }

    /// fmi2SetupExperiment. The tolerance is accepted and unused (fixed-step models).
    pub fn setup_experiment(
        &mut self,
        _tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        const F: &str = "fmi2SetupExperiment";
        if let Err(s) = self.check(Call::SetupExperiment, F) {
            return s;
        }
        if !start_time.is_finite() {
            return self.usage(F, format_args!("startTime {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return self.usage(
                    F,
                    format_args!(
                        "stopTime {stop} is not a finite time after startTime {start_time}"
                    ),
                );
            }
        }
        self.start_time = start_time;
        self.time = start_time;
        self.stop_time = stop_time;
        Status::Ok
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.check(Call::EnterInitializationMode, "fmi2EnterInitializationMode") {
            return s;
        }
        self.state = State::InitializationMode;
        self.refresh_initial_outputs();
        Status::Ok
    }

    /// Inside initialisation mode, the outputs are those computed from the current start
    /// values (as the InitialUnknowns declare): prepare a model from them and let it write its
    /// outputs. While the parameters are invalid (the refusal comes at
    /// fmi2ExitInitializationMode) the outputs show their declared start values.
    fn refresh_initial_outputs(&mut self) {
        if self.state != State::InitializationMode {
            return;
        }
        match M::prepare(&self.values) {
            Ok(model) => model.write_outputs(&mut self.values),
            Err(_) => {
                for (slot, var) in self.values.slots_mut().iter_mut().zip(M::VARIABLES) {
                    if var.causality == Causality::Output {
                        *slot = Value::start(&var.kind);
                    }
                }
            }
        }
    }

    /// fmi2ExitInitializationMode: check every parameter, then build the model. A bad
    /// parameter is a model error naming it.
    pub fn exit_initialization_mode(&mut self) -> Status {
        const F: &str = "fmi2ExitInitializationMode";
        if let Err(s) = self.check(Call::ExitInitializationMode, F) {
            return s;
        }
        let model = match M::prepare(&self.values) {
            Ok(m) => m,
            Err(e) => return self.model_error(F, format_args!("invalid parameter: {e}")),
        };
        model.write_outputs(&mut self.values);
        self.model = Some(model);
        self.time = self.start_time;
        self.last = LastStep {
            status: Status::Ok,
            last_successful_time: self.start_time,
            terminated: false,
        };
        self.state = State::StepComplete;
        self.event(format_args!("{F}: initialised at t = {}", self.start_time));
        Status::Ok
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.check(Call::Terminate, "fmi2Terminate") {
            return s;
        }
        self.state = State::Terminated;
        self.event(format_args!("fmi2Terminate at t = {}", self.time));
        Status::Ok
    }

    /// fmi2Reset: back to the state right after fmi2Instantiate (start values, time 0). The
    /// logging switches are kept. Also clears a poisoned instance.
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.check(Call::Reset, "fmi2Reset") {
            return s;
        }
        self.values = Values::start(M::VARIABLES);
        self.scratch.copy_from(&self.values);
        self.model = None;
        self.poisoned = false;
        self.state = State::Instantiated;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.last = LastStep {
            status: Status::Ok,
            last_successful_time: 0.0,
            terminated: false,
        };
        self.event(format_args!("fmi2Reset"));
        Status::Ok
    }

    fn variable(&self, function: &str, vr: u32) -> Result<&'static Variable, Status> {
        M::VARIABLES.get(vr as usize).ok_or_else(|| {
            self.usage(
                function,
                format_args!(
                    "unknown value reference {vr} ({} has {} variables, 0 to {})",
                    M::INFO.model_identifier,
                    M::VARIABLES.len(),
                    M::VARIABLES.len().saturating_sub(1)
                ),
            )
        })
    }

    fn type_mismatch(&self, function: &str, vr: u32, var: &Variable) -> Status {
        let actual = match var.kind {
            Kind::Real { .. } => "Real",
            Kind::Integer { .. } => "Integer",
            Kind::Boolean { .. } => "Boolean",
        };
        self.usage(
            function,
            format_args!(
                "variable \"{}\" (value reference {vr}) is of type {actual}",
                var.name
            ),
        )
    }

    fn get_slots<T>(
        &self,
        call_name: &str,
        vrs: &[u32],
        out: &mut [T],
        pick: impl Fn(Value) -> Option<T>,
    ) -> Status {
        if let Err(s) = self.check(Call::GetValues, call_name) {
            return s;
        }
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            let var = match self.variable(call_name, *vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            match self.values.get(*vr).and_then(&pick) {
                Some(x) => *slot = x,
                None => return self.type_mismatch(call_name, *vr, var),
            }
        }
        Status::Ok
    }

    /// fmi2GetReal.
    pub fn get_real(&self, vrs: &[u32], out: &mut [f64]) -> Status {
        self.get_slots("fmi2GetReal", vrs, out, |v| match v {
            Value::Real(x) => Some(x),
            _ => None,
        })
    }

    /// fmi2GetInteger.
    pub fn get_integer(&self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get_slots("fmi2GetInteger", vrs, out, |v| match v {
            Value::Integer(x) => Some(x),
            _ => None,
        })
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&self, vrs: &[u32], out: &mut [c_int]) -> Status {
        self.get_slots("fmi2GetBoolean", vrs, out, |v| match v {
            Value::Boolean(x) => Some(x as c_int),
            _ => None,
        })
    }

    /// fmi2GetString and fmi2SetString: these models have no String variables, so any value
    /// reference is refused (an empty request succeeds).
    pub fn string_access(&self, function: &str, call: Call, vrs: &[u32]) -> Status {
        if let Err(s) = self.check(call, function) {
            return s;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => match self.variable(function, *vr) {
                Err(s) => s,
                Ok(var) => self.type_mismatch(function, *vr, var),
            },
        }
    }

    /// The shared body of the set calls: check every (vr, value) pair, then store them all.
    /// A change of tunable parameters between steps is checked by the model on a scratch copy
    /// first and then handed to [`Model::retune`].
    fn set_slots(
        &mut self,
        function: &str,
        vrs: &[u32],
        new: impl Fn(usize, &Variable) -> Result<Value, String>,
    ) -> Status {
        if let Err(s) = self.check(Call::SetValues, function) {
            return s;
        }
        let mut tuning = false;
        for (i, vr) in vrs.iter().enumerate() {
            let var = match self.variable(function, *vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if let Err(refusal) = machine::settable(var, self.state) {
                let why = match refusal {
                    Refusal::NeverSettable => format!(
                        "variable \"{}\" (value reference {vr}) has causality {:?} and \
                         variability {:?} and cannot be set",
                        var.name, var.causality, var.variability
                    ),
                    Refusal::FixedAfterInitialization => format!(
                        "parameter \"{}\" (value reference {vr}) is fixed and can be set only \
                         before fmi2ExitInitializationMode (state is {})",
                        var.name,
                        self.state.name()
                    ),
                };
                return self.usage(function, format_args!("{why}"));
            }
            if let Err(e) = new(i, var) {
                return self.usage(
                    function,
                    format_args!("variable \"{}\" (value reference {vr}): {e}", var.name),
                );
            }
            tuning |= self.state == State::StepComplete
                && var.causality == Causality::Parameter
                && var.variability == Variability::Tunable;
        }
        // Every pair is valid: store (on the scratch copy first when tuning).
        let target = if tuning {
            self.scratch.copy_from(&self.values);
            &mut self.scratch
        } else {
            &mut self.values
        };
        for (i, vr) in vrs.iter().enumerate() {
            let var = &M::VARIABLES[*vr as usize];
            if let Ok(v) = new(i, var) {
                target.slots_mut()[*vr as usize] = v;
            }
        }
        if tuning {
            let prepared = match self.model.as_ref() {
                Some(model) => model.prepare_retune(&self.scratch),
                None => return self.model_error(function, format_args!("no model to retune")),
            };
            let tuning = match prepared {
                Ok(t) => t,
                Err(e) => return self.usage(function, format_args!("refused: {e}")),
            };
            self.values.copy_from(&self.scratch);
            if let Some(model) = self.model.as_mut() {
                model.apply_retune(tuning);
            }
            self.event(format_args!(
                "{function}: parameters retuned at t = {}",
                self.time
            ));
        }
        self.refresh_initial_outputs();
        Status::Ok
    }

    /// fmi2SetReal. NaN, infinities and values outside a declared `[min, max]` are refused.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        self.set_slots("fmi2SetReal", vrs, |i, var| match var.kind {
            Kind::Real { .. } if !values[i].is_finite() => {
                Err(format!("{} is not a finite value", values[i]))
            }
            Kind::Real { .. } => match var.kind.real_out_of_range(values[i]) {
                Some(why) => Err(why),
                None => Ok(Value::Real(values[i])),
            },
            _ => Err(format!("is not a Real ({:?})", var.kind)),
        })
    }

    /// fmi2SetInteger. Values outside a declared `[min, max]` are refused.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.set_slots("fmi2SetInteger", vrs, |i, var| match var.kind {
            Kind::Integer { .. } => match var.kind.integer_out_of_range(values[i]) {
                Some(why) => Err(why),
                None => Ok(Value::Integer(values[i])),
            },
            _ => Err(format!("is not an Integer ({:?})", var.kind)),
        })
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[c_int]) -> Status {
        self.set_slots("fmi2SetBoolean", vrs, |i, var| match var.kind {
            Kind::Boolean { .. } => Ok(Value::Boolean(values[i] != 0)),
            _ => Err(format!("is not a Boolean ({:?})", var.kind)),
        })
    }

    /// fmi2DoStep.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        const F: &str = "fmi2DoStep";
        if let Err(s) = self.check(Call::DoStep, F) {
            return s;
        }
        if !(h > 0.0 && h.is_finite()) {
            return self.usage(
                F,
                format_args!("communicationStepSize {h} at t = {t} is not a positive finite step"),
            );
        }
        if !t.is_finite() || (t - self.time).abs() > tolerance(self.time) {
            return self.usage(
                F,
                format_args!(
                    "currentCommunicationPoint {t} does not match the FMU's time {} (tolerance \
                     {:e})",
                    self.time,
                    tolerance(self.time)
                ),
            );
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + tolerance(stop) {
                return self.usage(
                    F,
                    format_args!(
                        "a step from t = {t} by {h} ends at {} past the stopTime {stop}",
                        t + h
                    ),
                );
            }
        }
        let Some(model) = self.model.as_mut() else {
            return self.model_error(F, format_args!("the model was not initialised"));
        };
        match model.do_step(&mut self.values, t, h) {
            Ok(StepOutcome::Complete) => {
                self.time = t + h;
                self.last = LastStep {
                    status: Status::Ok,
                    last_successful_time: self.time,
                    terminated: false,
                };
                Status::Ok
            }
            Ok(StepOutcome::Discard {
                last_successful_time,
                terminated,
                reason,
            }) => {
                self.time = last_successful_time;
                self.last = LastStep {
                    status: Status::Discard,
                    last_successful_time,
                    terminated,
                };
                self.state = State::StepFailed;
                self.logger.log(
                    Status::Discard,
                    Category::StatusDiscard,
                    format_args!(
                        "{F}: step from t = {t} by {h} discarded at t = {last_successful_time}: \
                         {reason}{}",
                        if terminated {
                            " (terminated: the simulation cannot go on)"
                        } else {
                            ""
                        }
                    ),
                );
                Status::Discard
            }
            Err(StepError::Usage(msg)) => self.usage(F, format_args!("at t = {t}: {msg}")),
            Err(StepError::Model(msg)) => {
                self.last = LastStep {
                    status: Status::Error,
                    last_successful_time: self.time,
                    terminated: true,
                };
                self.model_error(F, format_args!("at t = {t}: {msg}"))
            }
        }
    }

    /// fmi2GetStatus(fmi2DoStepStatus). fmi2PendingStatus is refused (no asynchronous steps).
    pub fn get_status(&self, kind: c_int) -> Result<Status, Status> {
        const F: &str = "fmi2GetStatus";
        self.check(Call::GetStatus, F)?;
        match kind {
            types::FMI2_DO_STEP_STATUS => Ok(self.last.status),
            _ => Err(self.status_kind_error(F, kind)),
        }
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn get_real_status(&self, kind: c_int) -> Result<f64, Status> {
        const F: &str = "fmi2GetRealStatus";
        self.check(Call::GetStatus, F)?;
        match kind {
            types::FMI2_LAST_SUCCESSFUL_TIME => Ok(self.last.last_successful_time),
            _ => Err(self.status_kind_error(F, kind)),
        }
    }

    /// fmi2GetBooleanStatus(fmi2Terminated).
    pub fn get_boolean_status(&self, kind: c_int) -> Result<bool, Status> {
        const F: &str = "fmi2GetBooleanStatus";
        self.check(Call::GetStatus, F)?;
        match kind {
            types::FMI2_TERMINATED => Ok(self.last.terminated),
            _ => Err(self.status_kind_error(F, kind)),
        }
    }

    /// fmi2GetIntegerStatus and fmi2GetStringStatus: the standard defines no status kind for
    /// them in a synchronous FMU.
    pub fn other_status(&self, function: &str, kind: c_int) -> Status {
        if let Err(s) = self.check(Call::GetStatus, function) {
            return s;
        }
        self.status_kind_error(function, kind)
    }

    fn status_kind_error(&self, function: &str, kind: c_int) -> Status {
        let name = match kind {
            types::FMI2_DO_STEP_STATUS => "fmi2DoStepStatus",
            types::FMI2_PENDING_STATUS => "fmi2PendingStatus",
            types::FMI2_LAST_SUCCESSFUL_TIME => "fmi2LastSuccessfulTime",
            types::FMI2_TERMINATED => "fmi2Terminated",
            _ => "an unknown fmi2StatusKind",
        };
        self.usage(
            function,
            format_args!("{name} ({kind}) is not available from this function"),
        )
    }

    /// The functions for capabilities the model description does not claim.
    pub fn unsupported(&self, function: &str, call: Call, capability: &str) -> Status {
        if let Err(s) = self.check(call, function) {
            return s;
        }
        self.usage(
            function,
            format_args!("not supported: the model description declares {capability}"),
        )
    }

    /// fmi2GetFMUstate: a copy of everything that defines the instance's future.
    pub fn get_fmu_state(&self) -> Result<Snapshot<M>, Status> {
        self.check(Call::FmuState, "fmi2GetFMUstate")?;
        Ok(Snapshot::capture(self))
    }

    /// fmi2GetFMUstate into an existing snapshot (no allocation).
    pub fn update_fmu_state(&self, snapshot: &mut Snapshot<M>) -> Status {
        if let Err(s) = self.check(Call::FmuState, "fmi2GetFMUstate") {
            return s;
        }
        snapshot.update(self);
        Status::Ok
    }

    /// fmi2SetFMUstate: the instance continues exactly as from the moment of the snapshot.
    pub fn set_fmu_state(&mut self, snapshot: &Snapshot<M>) -> Status {
        if let Err(s) = self.check(Call::FmuState, "fmi2SetFMUstate") {
            return s;
        }
        snapshot.restore(self);
        Status::Ok
    }
}

#[cfg(test)]
pub(crate) mod tests;
