//! One FMU instance: the state machine, the values, the model and the logger, driven through
//! safe methods, one per kind of entry point. A C surface ([`crate::fmi2`]) turns C arguments
//! into these calls; the in-process tests call them directly. The instance knows no FMI
//! version: the names its messages give come from its surface `S` ([`Surface::NAMES`]), and
//! the typed get and set calls convert each element between the slot and the surface's C
//! type with a function the surface passes.
//!
//! Every method checks the state table first ([`crate::machine::allowed`]); a refused call
//! logs which call and which state and changes nothing. Set calls validate every value before
//! storing any, so a refused array stores nothing.

#![forbid(unsafe_code)]

use std::marker::PhantomData;
use std::path::PathBuf;

use crate::logger::{Category, Logger};
use crate::machine::{self, Call, Refusal, State};
use crate::snapshot::Snapshot;
use crate::surface::{Surface, ValueType};
use crate::variable::{
    time_value_reference, Causality, SlotType, Value, Values, Variability, Variable, TIME,
};
use crate::{Model, Status, StepError, StepOutcome};

/// Relative tolerance on communication points: `|t - t_fmu| <= TIME_TOLERANCE * max(1, |t|)`.
/// Masters compute `t_k = t0 + k H` while the FMU stores `t_{k-1} + H`; the two differ by a
/// few ULP, and fmpy's last step often ends a few ULP past stopTime.
pub const TIME_TOLERANCE: f64 = 1e-9;

/// What the last DoStep reported: its status, the time it reached and whether the simulation
/// can go on (FMI 2.0's status queries, FMI 3.0's DoStep out-arguments).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LastStep {
    pub status: Status,
    pub last_successful_time: f64,
    pub terminated: bool,
}

/// One instance of the model `M`, exported through the surface `S`.
pub struct Instance<M: Model, S: Surface> {
    pub(crate) logger: Logger<S::Callback>,
    pub(crate) state: State,
    pub(crate) poisoned: bool,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) values: Values,
    scratch: Values,
    /// The model, built at ExitInitializationMode (none before: no default model is
    /// built that the parameters would replace).
    pub(crate) model: Option<M>,
    pub(crate) last: LastStep,
    resources: Option<PathBuf>,
    surface: PhantomData<fn() -> S>,
}

/// The arguments of an instantiation, as the surface understood its C arguments. The surface
/// has refused what it cannot even log about (no logger to log through) before; in process,
/// `logger: None` makes an instance that logs nothing. They are checked in this order: the
/// name, the interface, the token, the resources.
pub struct InstantiateArgs<'a, C> {
    /// The entry point called, as messages name it (FMI 3.0 has one per interface).
    pub function: &'a str,
    pub instance_name: &'a str,
    /// The surface's verdict on the interface asked for (FMI 2.0's `fmuType`): why it is
    /// refused, if it is.
    pub interface: Result<(), String>,
    /// The token the importer passed (FMI 2.0's `fmuGUID`), if any.
    pub token: Option<&'a str>,
    /// The token of this binary, or why it cannot be derived.
    pub expected_token: Result<&'a str, &'a str>,
    /// The resource directory, or why the argument naming it is not understood (logged as a
    /// warning: these FMUs carry no resources, so instantiation goes on without).
    pub resources: Result<Option<PathBuf>, String>,
    /// The importer's logger.
    pub logger: Option<C>,
    pub visible: bool,
    pub logging_on: bool,
}

fn tolerance(t: f64) -> f64 {
    TIME_TOLERANCE * t.abs().max(1.0)
}

impl<M: Model, S: Surface> Instance<M, S> {
    /// Instantiate. On failure the reason has been logged through the importer's logger
    /// (when it gave one) and is returned.
    pub fn new(args: InstantiateArgs<'_, S::Callback>) -> Result<Self, String> {
        let names = &S::NAMES;
        let logger = Logger::new(args.logger, args.instance_name, args.logging_on);
        let fail = |msg: String| {
            logger.log(
                Status::Error,
                Category::StatusError,
                format_args!("{}: {msg}", args.function),
            );
            Err(msg)
        };
        if args.instance_name.trim().is_empty() {
            return fail(format!(
                "instanceName \"{}\" has no character other than white space; {} requires \
                 a non-empty name",
                args.instance_name, names.standard
            ));
        }
        if let Err(why) = args.interface {
            return fail(why);
        }
        let expected = match args.expected_token {
            Ok(g) => g,
            Err(e) => return fail(format!("the model description cannot be built: {e}")),
        };
        match args.token {
            Some(g) if g == expected => {}
            Some(g) => {
                return fail(format!(
                    "{} \"{g}\" does not match this binary's {} \"{expected}\"; the \
                     modelDescription.xml comes from another build of {}",
                    names.token,
                    names.token_kind,
                    M::INFO.model_identifier
                ))
            }
            None => return fail(format!("{} is NULL", names.token)),
        }
        let resources = match args.resources {
            Ok(p) => p,
            Err(e) => {
                logger.log(
                    Status::Warning,
                    Category::StatusWarning,
                    format_args!("{}: {e}; continuing without resources", args.function),
                );
                None
            }
        };
        let values = Values::start(M::VARIABLES);
        let inst = Instance {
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
            surface: PhantomData,
        };
        inst.event(format_args!(
            "{}: {} instance \"{}\" created (visible = {})",
            args.function,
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
    pub fn logger(&self) -> &Logger<S::Callback> {
        &self.logger
    }

    /// What the last DoStep reported.
    pub fn last_step(&self) -> LastStep {
        self.last
    }

    pub(crate) fn event(&self, args: std::fmt::Arguments<'_>) {
        self.logger.log(Status::Ok, Category::Events, args);
    }

    /// Log an Error for a usage error and return the status.
    pub(crate) fn usage(&self, function: &str, args: std::fmt::Arguments<'_>) -> Status {
        self.logger.log(
            Status::Error,
            Category::StatusError,
            format_args!("{function}: {args}"),
        );
        Status::Error
    }

    /// Log an Error for a model error, move to the error state and return the status.
    pub(crate) fn model_error(&mut self, function: &str, args: std::fmt::Arguments<'_>) -> Status {
        self.logger.log(
            Status::Error,
            Category::StatusError,
            format_args!(
                "{function}: {args} (instance now in the error state; {} or {} recover)",
                S::NAMES.reset,
                S::NAMES.set_fmu_state
            ),
        );
        self.state = State::Error;
        Status::Error
    }

    /// Called by the panic boundary after an entry point panicked.
    pub fn poison(&mut self, function: &str, message: &str) {
        self.poisoned = true;
        self.state = State::Error;
        self.logger.log(
            Status::Error,
            Category::StatusError,
            format_args!(
                "{function}: internal error (panic: {message}); the instance accepts only {} \
                 and {} now",
                S::NAMES.reset,
                S::NAMES.free_instance
            ),
        );
    }

    /// The state-table check shared by every entry point.
    pub fn check(&self, call: Call, function: &str) -> Result<(), Status> {
        if self.poisoned && !machine::allowed_when_poisoned(call) {
            return Err(self.usage(
                function,
                format_args!(
                    "not allowed: the instance panicked earlier and accepts only {} and {}",
                    S::NAMES.reset,
                    S::NAMES.free_instance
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

    /// SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        let f = S::NAMES.set_debug_logging;
        if let Err(s) = self.check(Call::SetDebugLogging, f) {
            return s;
        }
        match self
            .logger
            .set_debug_logging(on, categories.iter().copied())
        {
            Ok(()) => Status::Ok,
            Err(e) => self.usage(f, format_args!("{e}")),
        }
    }

    /// SetupExperiment: start time, stop time and tolerance (FMI 3.0 passes them to
    /// EnterInitializationMode). The tolerance is accepted and unused (fixed-step models).
    pub fn setup_experiment(
        &mut self,
        _tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        let f = S::NAMES.setup_experiment;
        if let Err(s) = self.check(Call::SetupExperiment, f) {
            return s;
        }
        if !start_time.is_finite() {
            return self.usage(f, format_args!("startTime {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return self.usage(
                    f,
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

    /// EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.check(
            Call::EnterInitializationMode,
            S::NAMES.enter_initialization_mode,
        ) {
            return s;
        }
        self.state = State::InitializationMode;
        self.refresh_initial_outputs();
        Status::Ok
    }

    /// Inside initialisation mode, the outputs are those computed from the current start
    /// values (as the InitialUnknowns declare): prepare a model from them and let it write its
    /// outputs. While the parameters are invalid (the refusal comes at
    /// ExitInitializationMode) the outputs show their declared start values.
    fn refresh_initial_outputs(&mut self) {
        if self.state != State::InitializationMode {
            return;
        }
        match M::prepare(&self.values) {
            Ok(model) => model.write_outputs(&mut self.values),
            Err(_) => {
                for (slot, var) in self.values.slots_mut().iter_mut().zip(M::VARIABLES) {
                    if var.causality == Causality::Output {
                        *slot = var.kind.start_value();
                    }
                }
            }
        }
    }

    /// ExitInitializationMode: check every parameter, then build the model. A bad parameter
    /// is a model error naming it.
    pub fn exit_initialization_mode(&mut self) -> Status {
        let f = S::NAMES.exit_initialization_mode;
        if let Err(s) = self.check(Call::ExitInitializationMode, f) {
            return s;
        }
        let model = match M::prepare(&self.values) {
            Ok(m) => m,
            Err(e) => return self.model_error(f, format_args!("invalid parameter: {e}")),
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
        self.event(format_args!("{f}: initialised at t = {}", self.start_time));
        Status::Ok
    }

    /// Terminate.
    pub fn terminate(&mut self) -> Status {
        let f = S::NAMES.terminate;
        if let Err(s) = self.check(Call::Terminate, f) {
            return s;
        }
        self.state = State::Terminated;
        self.event(format_args!("{f} at t = {}", self.time));
        Status::Ok
    }

    /// Reset: back to the state right after instantiation (start values, time 0). The logging
    /// switches are kept. Also clears a poisoned instance.
    pub fn reset(&mut self) -> Status {
        let f = S::NAMES.reset;
        if let Err(s) = self.check(Call::Reset, f) {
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
        self.event(format_args!("{f}"));
        Status::Ok
    }

    /// The variable of a value reference: one of the table, or the independent variable of a
    /// surface that declares it (looked for only past the table, off the real-time path).
    #[inline]
    fn variable(&self, function: &str, vr: u32) -> Result<&'static Variable, Status> {
        match M::VARIABLES.get(vr as usize) {
            Some(v) => Ok(v),
            None if S::DECLARES_TIME && vr == time_value_reference(M::VARIABLES) => Ok(&TIME),
            None => Err(self.unknown_value_reference(function, vr)),
        }
    }

    #[cold]
    fn unknown_value_reference(&self, function: &str, vr: u32) -> Status {
        let count = M::VARIABLES.len() + usize::from(S::DECLARES_TIME);
        self.usage(
            function,
            format_args!(
                "unknown value reference {vr} ({} has {count} variables, 0 to {})",
                M::INFO.model_identifier,
                count.saturating_sub(1)
            ),
        )
    }

    /// The value of a known value reference (the time for the independent variable).
    #[inline]
    fn value_of(&self, vr: u32) -> Option<Value> {
        match self.values.get(vr) {
            None if S::DECLARES_TIME && vr == time_value_reference(M::VARIABLES) => {
                Some(Value::Real(self.time))
            }
            value => value,
        }
    }

    fn type_mismatch(&self, function: &str, vr: u32, var: &Variable) -> Status {
        self.usage(
            function,
            format_args!(
                "variable \"{}\" (value reference {vr}) is of type {}",
                var.name,
                S::type_name(&var.kind)
            ),
        )
    }

    /// A typed get (`function` names the entry point): the value of each variable of `vrs`
    /// into `out`, through `to_c`. A variable of another type than `T` is refused.
    pub fn get_values<T: SlotType, C>(
        &self,
        function: &str,
        vrs: &[u32],
        out: &mut [C],
        to_c: impl Fn(T) -> C,
    ) -> Status {
        if let Err(s) = self.check(Call::GetValues, function) {
            return s;
        }
        for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
            match self.values.get(*vr).and_then(T::of) {
                Some(x) => *slot = to_c(x),
                None => match self.get_other::<T>(function, *vr) {
                    Ok(x) => *slot = to_c(x),
                    Err(s) => return s,
                },
            }
        }
        Status::Ok
    }

    /// A get of what is not a slot of type `T`: the independent variable, or the refusal of a
    /// variable of another type or an unknown value reference. Off the real-time path, so that
    /// a get of the table costs the same through every surface.
    #[cold]
    fn get_other<T: SlotType>(&self, function: &str, vr: u32) -> Result<T, Status> {
        let var = self.variable(function, vr)?;
        self.value_of(vr)
            .and_then(T::of)
            .ok_or_else(|| self.type_mismatch(function, vr, var))
    }

    /// A typed set (`function` names the entry point): each element of `values`, through
    /// `from_c`, into the variable of `vrs` at the same position, as [`SlotType::accept`]
    /// allows. Nothing is stored unless every element is accepted.
    pub fn set_values<T: SlotType, C: Copy>(
        &mut self,
        function: &str,
        vrs: &[u32],
        values: &[C],
        from_c: impl Fn(C) -> T,
    ) -> Status {
        self.set_slots(function, vrs, |i, var| {
            T::accept(&var.kind, from_c(values[i]))
        })
    }

    /// The get function of the surface's value type `V`, under its name.
    pub fn get<V: ValueType>(&self, vrs: &[u32], out: &mut [V::C]) -> Status {
        self.get_values(V::GET, vrs, out, V::to_c)
    }

    /// The set function of the surface's value type `V`, under its name.
    pub fn set<V: ValueType>(&mut self, vrs: &[u32], values: &[V::C]) -> Status {
        self.set_values(V::SET, vrs, values, V::from_c)
    }

    /// A get or set of a type that no variable of these models has (String; in FMI 3.0 also
    /// Float32 and the integer types other than Int32): any value reference is refused, naming
    /// the variable's own type, and an empty request succeeds.
    pub fn absent_type_access(&self, function: &str, call: Call, vrs: &[u32]) -> Status {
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
    /// first ([`Model::prepare_retune`]) and then applied ([`Model::apply_retune`]).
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
            // Only the table holds settable variables (the independent one never is).
            let var = match M::VARIABLES.get(*vr as usize) {
                Some(v) => v,
                None => return self.set_past_the_table(function, *vr),
            };
            if let Err(refusal) = machine::settable(var, self.state) {
                return self.set_refused(function, *vr, var, refusal);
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

    /// The refusal of a set of a value reference past the table: of the independent variable,
    /// which cannot be set, or of an unknown one.
    #[cold]
    fn set_past_the_table(&self, function: &str, vr: u32) -> Status {
        match self.variable(function, vr) {
            Ok(var) => self.set_refused(function, vr, var, Refusal::NeverSettable),
            Err(s) => s,
        }
    }

    /// Log why `var` may not be set now, and return the usage error.
    #[cold]
    fn set_refused(&self, function: &str, vr: u32, var: &Variable, refusal: Refusal) -> Status {
        let why = match refusal {
            Refusal::NeverSettable => format!(
                "variable \"{}\" (value reference {vr}) has causality {:?} and variability {:?} \
                 and cannot be set",
                var.name, var.causality, var.variability
            ),
            Refusal::FixedAfterInitialization => format!(
                "parameter \"{}\" (value reference {vr}) is fixed and can be set only before {} \
                 (state is {})",
                var.name,
                S::NAMES.exit_initialization_mode,
                self.state.name()
            ),
        };
        self.usage(function, format_args!("{why}"))
    }

    /// DoStep.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        let f = S::NAMES.do_step;
        if let Err(s) = self.check(Call::DoStep, f) {
            return s;
        }
        if !(h > 0.0 && h.is_finite()) {
            return self.usage(
                f,
                format_args!("communicationStepSize {h} at t = {t} is not a positive finite step"),
            );
        }
        if !t.is_finite() || (t - self.time).abs() > tolerance(self.time) {
            return self.usage(
                f,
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
                    f,
                    format_args!(
                        "a step from t = {t} by {h} ends at {} past the stopTime {stop}",
                        t + h
                    ),
                );
            }
        }
        let Some(model) = self.model.as_mut() else {
            return self.model_error(f, format_args!("the model was not initialised"));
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
                        "{f}: step from t = {t} by {h} discarded at t = {last_successful_time}: \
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
            Err(StepError::Usage(msg)) => self.usage(f, format_args!("at t = {t}: {msg}")),
            Err(StepError::Model(msg)) => {
                self.last = LastStep {
                    status: Status::Error,
                    last_successful_time: self.time,
                    terminated: true,
                };
                self.model_error(f, format_args!("at t = {t}: {msg}"))
            }
        }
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

    /// GetFMUstate: a copy of everything that defines the instance's future.
    pub fn get_fmu_state(&self) -> Result<Snapshot<M, S>, Status> {
        self.check(Call::FmuState, S::NAMES.get_fmu_state)?;
        Ok(Snapshot::capture(self))
    }

    /// GetFMUstate into an existing snapshot (no allocation).
    pub fn update_fmu_state(&self, snapshot: &mut Snapshot<M, S>) -> Status {
        if let Err(s) = self.check(Call::FmuState, S::NAMES.get_fmu_state) {
            return s;
        }
        snapshot.update(self);
        Status::Ok
    }

    /// SetFMUstate: the instance continues exactly as from the moment of the snapshot.
    pub fn set_fmu_state(&mut self, snapshot: &Snapshot<M, S>) -> Status {
        if let Err(s) = self.check(Call::FmuState, S::NAMES.set_fmu_state) {
            return s;
        }
        snapshot.restore(self);
        Status::Ok
    }
}

#[cfg(test)]
pub(crate) mod tests;
