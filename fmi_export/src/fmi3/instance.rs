//! What an FMI 3.0 instance does beyond the core, in safe Rust: the arguments of the three
//! Instantiate functions (the interface asked for, `eventModeUsed`, the resource path),
//! fmi3EnterInitializationMode with its start and stop times, fmi3DoStep's out-arguments, and
//! the `nValues` of the get and set functions.

#![forbid(unsafe_code)]

use std::path::PathBuf;

use super::value::ValueType;
use super::{Instance, LogCallback};
use crate::{Model, Status};

/// The interface an Instantiate function asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    /// fmi3InstantiateCoSimulation, with its `eventModeUsed`.
    CoSimulation { event_mode_used: bool },
    /// fmi3InstantiateModelExchange.
    ModelExchange,
    /// fmi3InstantiateScheduledExecution.
    ScheduledExecution,
}

impl Interface {
    /// The Instantiate function of this interface, for messages.
    pub fn function(self) -> &'static str {
        match self {
            Interface::CoSimulation { .. } => "fmi3InstantiateCoSimulation",
            Interface::ModelExchange => "fmi3InstantiateModelExchange",
            Interface::ScheduledExecution => "fmi3InstantiateScheduledExecution",
        }
    }

    /// The verdict on an interface: only co-simulation without event mode is provided.
    fn verdict<M: Model>(self) -> Result<(), String> {
        let id = M::INFO.model_identifier;
        match self {
            Interface::CoSimulation {
                event_mode_used: false,
            } => Ok(()),
            Interface::CoSimulation {
                event_mode_used: true,
            } => Err(format!(
                "eventModeUsed = true, but {id} has no event mode (hasEventMode=\"false\")"
            )),
            Interface::ModelExchange => Err(format!(
                "{id} supports co-simulation only; model exchange was requested"
            )),
            Interface::ScheduledExecution => Err(format!(
                "{id} supports co-simulation only; scheduled execution was requested"
            )),
        }
    }
}

/// The arguments of an FMI 3.0 Instantiate function, already converted from C. The C
/// function has refused a NULL `instanceName` before (logged, when there is a logger); in
/// process, `logger: None` makes an instance that logs nothing, as a NULL `logMessage` does.
pub struct InstantiateArgs<'a> {
    pub instance_name: &'a str,
    pub interface: Interface,
    pub token: Option<&'a str>,
    /// The instantiation token of this binary ([`super::ModelToken`]), or why it cannot be
    /// derived.
    pub expected_token: Result<&'a str, &'a str>,
    pub resource_path: Option<&'a str>,
    /// The importer's `logMessage` and `instanceEnvironment`.
    pub logger: Option<LogCallback>,
    pub visible: bool,
    pub logging_on: bool,
}

/// `resourcePath`: an absolute file path ending in a separator (FMI 3.0 passes a path, not
/// FMI 2.0's URI). Anything else is reported as a warning (these FMUs carry no resources).
pub fn resource_dir(path: &str) -> Result<PathBuf, String> {
    if path.starts_with("file:") {
        return Err(format!(
            "resourcePath \"{path}\" is a URI; FMI 3.0 passes a file path"
        ));
    }
    if !path.starts_with('/') {
        return Err(format!("resourcePath \"{path}\" is not an absolute path"));
    }
    if !path.ends_with('/') {
        return Err(format!(
            "resourcePath \"{path}\" does not end with a path separator"
        ));
    }
    Ok(PathBuf::from(path))
}

/// What fmi3DoStep writes into its out-arguments besides `earlyReturn` and
/// `eventHandlingNeeded`, which are always false (no early return, no event mode).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// True only after a discarded step the model cannot continue from.
    pub terminate_simulation: bool,
    /// The time the FMU reached: `t + h` after a completed step, the last good time after a
    /// discarded one, the time it stood at when the step was refused or failed.
    pub last_successful_time: f64,
}

impl<M: Model> Instance<M> {
    /// An FMI 3.0 Instantiate function. On failure the reason has been logged through the
    /// importer's logger (when it gave one) and is returned.
    pub fn instantiate(args: InstantiateArgs<'_>) -> Result<Self, String> {
        crate::Instance::new(crate::InstantiateArgs {
            function: args.interface.function(),
            instance_name: args.instance_name,
            interface: args.interface.verdict::<M>(),
            token: args.token,
            expected_token: args.expected_token,
            resources: match args.resource_path {
                None | Some("") => Ok(None),
                Some(path) => resource_dir(path).map(Some),
            },
            logger: args.logger,
            visible: args.visible,
            logging_on: args.logging_on,
        })
    }

    /// fmi3EnterInitializationMode: the experiment's start, stop and tolerance (FMI 2.0's
    /// fmi2SetupExperiment), then initialisation mode. A refused experiment changes nothing.
    pub fn enter_initialization_mode_at(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        match self.setup_experiment(tolerance, start_time, stop_time) {
            Status::Ok => self.enter_initialization_mode(),
            refused => refused,
        }
    }

    /// fmi3DoStep: the step, and what its out-arguments say.
    #[inline]
    pub fn do_step_reporting(&mut self, t: f64, h: f64) -> (Status, StepReport) {
        let status = self.do_step(t, h);
        let report = StepReport {
            terminate_simulation: status == Status::Discard && self.last_step().terminated,
            last_successful_time: self.time(),
        };
        (status, report)
    }

    /// A typed get with FMI 3.0's `nValues`: every variable here is a scalar, so `out` must
    /// hold one element per value reference.
    #[inline]
    pub fn get_scalars<V: ValueType>(&self, vrs: &[u32], out: &mut [V::C]) -> Status {
        match self.scalars(V::GET, vrs.len(), out.len()) {
            Ok(()) => self.get::<V>(vrs, out),
            Err(s) => s,
        }
    }

    /// A typed set with FMI 3.0's `nValues`, as [`Instance::get_scalars`].
    #[inline]
    pub fn set_scalars<V: ValueType>(&mut self, vrs: &[u32], values: &[V::C]) -> Status {
        match self.scalars(V::SET, vrs.len(), values.len()) {
            Ok(()) => self.set::<V>(vrs, values),
            Err(s) => s,
        }
    }

    /// The refusal of an `nValues` other than the number of value references.
    #[inline]
    pub(crate) fn scalars(
        &self,
        function: &str,
        nvr: usize,
        n_values: usize,
    ) -> Result<(), Status> {
        if nvr == n_values {
            Ok(())
        } else {
            Err(self.scalars_refused(function, nvr, n_values))
        }
    }

    /// Log why an `nValues` other than the number of value references is refused.
    #[cold]
    pub(crate) fn scalars_refused(&self, function: &str, nvr: usize, n_values: usize) -> Status {
        self.usage(
            function,
            format_args!(
                "nValues = {n_values}, but the {nvr} value references name {nvr} values \
                 ({} has scalar variables only)",
                M::INFO.model_identifier
            ),
        )
    }
}
