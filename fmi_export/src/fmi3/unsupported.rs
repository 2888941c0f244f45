//! The FMI 3.0 functions of interfaces and capabilities the model description does not
//! declare. The standard requires a co-simulation FMU to export the common and co-simulation
//! functions, and fmpy's `FMU3Slave` looks up all 75 when it loads the library; so every one
//! exists, and each of these checks its instance (header and state, as every function does),
//! logs which capability the description does not declare and returns fmi3Error, whatever its
//! other arguments:
//! - model exchange and scheduled execution;
//! - event mode: fmi3EnterEventMode, fmi3UpdateDiscreteStates, fmi3EvaluateDiscreteStates and
//!   fmi3EnterStepMode (there is no event mode to leave);
//! - fmi3GetOutputDerivatives, and the variable-dependency functions (the dependencies are
//!   those of ModelStructure);
//! - clocks and intervals, configuration mode, and the get and set of Binary and Clock;
//! - the adjoint and the directional derivative.

use super::ffi::status;
use super::types::{
    Fmi3Binary, Fmi3Boolean, Fmi3Clock, Fmi3DependencyKind, Fmi3Float64, Fmi3Instance, Fmi3Int32,
    Fmi3IntervalQualifier, Fmi3UInt64, Fmi3ValueReference, Status,
};
use crate::machine::Call;
use crate::Model;

const MODEL_EXCHANGE: &str = "no <ModelExchange> interface (co-simulation only)";
const SCHEDULED_EXECUTION: &str = "no <ScheduledExecution> interface (co-simulation only)";
const EVENT_MODE: &str = "hasEventMode=\"false\"";
const CLOCKS: &str = "no Clock variables";
const CONFIGURATION: &str = "no structural parameters (no configuration mode)";

/// One refusing function per line: `name(argument types) => row, "fmi3Name", capability;`.
macro_rules! unsupported {
    ($($(#[$doc:meta])* $name:ident($($ty:ty),*) => $call:ident, $fname:literal, $capability:expr;)+) => {$(
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` a live instance.
        #[allow(clippy::too_many_arguments)]
        pub unsafe fn $name<M: Model>(c: Fmi3Instance, $(_: $ty),*) -> Status {
            // SAFETY: forwarded contract.
            unsafe {
                status::<M>(c, $fname, |inst| inst.unsupported($fname, Call::$call, $capability))
            }
        }
    )+};
}

unsupported! {
    /// fmi3EnterEventMode.
    enter_event_mode() => Unsupported, "fmi3EnterEventMode", EVENT_MODE;
    /// fmi3GetBinary.
    get_binary(*const Fmi3ValueReference, usize, *mut usize, *mut Fmi3Binary, usize)
        => Unsupported, "fmi3GetBinary", "no Binary variables";
    /// fmi3SetBinary.
    set_binary(*const Fmi3ValueReference, usize, *const usize, *const Fmi3Binary, usize)
        => Unsupported, "fmi3SetBinary", "no Binary variables";
    /// fmi3GetClock.
    get_clock(*const Fmi3ValueReference, usize, *mut Fmi3Clock)
        => Unsupported, "fmi3GetClock", CLOCKS;
    /// fmi3SetClock.
    set_clock(*const Fmi3ValueReference, usize, *const Fmi3Clock)
        => Unsupported, "fmi3SetClock", CLOCKS;
    /// fmi3GetNumberOfVariableDependencies.
    get_number_of_variable_dependencies(Fmi3ValueReference, *mut usize)
        => Unsupported, "fmi3GetNumberOfVariableDependencies",
        "its dependencies in ModelStructure only";
    /// fmi3GetVariableDependencies.
    get_variable_dependencies(Fmi3ValueReference, *mut usize, *mut Fmi3ValueReference,
        *mut usize, *mut Fmi3DependencyKind, usize)
        => Unsupported, "fmi3GetVariableDependencies", "its dependencies in ModelStructure only";
    /// fmi3GetDirectionalDerivative.
    get_directional_derivative(*const Fmi3ValueReference, usize, *const Fmi3ValueReference,
        usize, *const Fmi3Float64, usize, *mut Fmi3Float64, usize)
        => GetDirectionalDerivative, "fmi3GetDirectionalDerivative",
        "providesDirectionalDerivatives=\"false\"";
    /// fmi3GetAdjointDerivative.
    get_adjoint_derivative(*const Fmi3ValueReference, usize, *const Fmi3ValueReference,
        usize, *const Fmi3Float64, usize, *mut Fmi3Float64, usize)
        => Unsupported, "fmi3GetAdjointDerivative", "providesAdjointDerivatives=\"false\"";
    /// fmi3EnterConfigurationMode.
    enter_configuration_mode() => Unsupported, "fmi3EnterConfigurationMode", CONFIGURATION;
    /// fmi3ExitConfigurationMode.
    exit_configuration_mode() => Unsupported, "fmi3ExitConfigurationMode", CONFIGURATION;
    /// fmi3GetIntervalDecimal.
    get_interval_decimal(*const Fmi3ValueReference, usize, *mut Fmi3Float64,
        *mut Fmi3IntervalQualifier) => Unsupported, "fmi3GetIntervalDecimal", CLOCKS;
    /// fmi3GetIntervalFraction.
    get_interval_fraction(*const Fmi3ValueReference, usize, *mut Fmi3UInt64, *mut Fmi3UInt64,
        *mut Fmi3IntervalQualifier) => Unsupported, "fmi3GetIntervalFraction", CLOCKS;
    /// fmi3GetShiftDecimal.
    get_shift_decimal(*const Fmi3ValueReference, usize, *mut Fmi3Float64)
        => Unsupported, "fmi3GetShiftDecimal", CLOCKS;
    /// fmi3GetShiftFraction.
    get_shift_fraction(*const Fmi3ValueReference, usize, *mut Fmi3UInt64, *mut Fmi3UInt64)
        => Unsupported, "fmi3GetShiftFraction", CLOCKS;
    /// fmi3SetIntervalDecimal.
    set_interval_decimal(*const Fmi3ValueReference, usize, *const Fmi3Float64)
        => Unsupported, "fmi3SetIntervalDecimal", CLOCKS;
    /// fmi3SetIntervalFraction.
    set_interval_fraction(*const Fmi3ValueReference, usize, *const Fmi3UInt64,
        *const Fmi3UInt64) => Unsupported, "fmi3SetIntervalFraction", CLOCKS;
    /// fmi3SetShiftDecimal.
    set_shift_decimal(*const Fmi3ValueReference, usize, *const Fmi3Float64)
        => Unsupported, "fmi3SetShiftDecimal", CLOCKS;
    /// fmi3SetShiftFraction.
    set_shift_fraction(*const Fmi3ValueReference, usize, *const Fmi3UInt64, *const Fmi3UInt64)
        => Unsupported, "fmi3SetShiftFraction", CLOCKS;
    /// fmi3EvaluateDiscreteStates.
    evaluate_discrete_states() => Unsupported, "fmi3EvaluateDiscreteStates", EVENT_MODE;
    /// fmi3UpdateDiscreteStates.
    update_discrete_states(*mut Fmi3Boolean, *mut Fmi3Boolean, *mut Fmi3Boolean,
        *mut Fmi3Boolean, *mut Fmi3Boolean, *mut Fmi3Float64)
        => Unsupported, "fmi3UpdateDiscreteStates", EVENT_MODE;
    /// fmi3EnterContinuousTimeMode.
    enter_continuous_time_mode()
        => Unsupported, "fmi3EnterContinuousTimeMode", MODEL_EXCHANGE;
    /// fmi3CompletedIntegratorStep.
    completed_integrator_step(Fmi3Boolean, *mut Fmi3Boolean, *mut Fmi3Boolean)
        => Unsupported, "fmi3CompletedIntegratorStep", MODEL_EXCHANGE;
    /// fmi3SetTime.
    set_time(Fmi3Float64) => Unsupported, "fmi3SetTime", MODEL_EXCHANGE;
    /// fmi3SetContinuousStates.
    set_continuous_states(*const Fmi3Float64, usize)
        => Unsupported, "fmi3SetContinuousStates", MODEL_EXCHANGE;
    /// fmi3GetContinuousStateDerivatives.
    get_continuous_state_derivatives(*mut Fmi3Float64, usize)
        => Unsupported, "fmi3GetContinuousStateDerivatives", MODEL_EXCHANGE;
    /// fmi3GetEventIndicators.
    get_event_indicators(*mut Fmi3Float64, usize)
        => Unsupported, "fmi3GetEventIndicators", MODEL_EXCHANGE;
    /// fmi3GetContinuousStates.
    get_continuous_states(*mut Fmi3Float64, usize)
        => Unsupported, "fmi3GetContinuousStates", MODEL_EXCHANGE;
    /// fmi3GetNominalsOfContinuousStates.
    get_nominals_of_continuous_states(*mut Fmi3Float64, usize)
        => Unsupported, "fmi3GetNominalsOfContinuousStates", MODEL_EXCHANGE;
    /// fmi3GetNumberOfEventIndicators.
    get_number_of_event_indicators(*mut usize)
        => Unsupported, "fmi3GetNumberOfEventIndicators", MODEL_EXCHANGE;
    /// fmi3GetNumberOfContinuousStates.
    get_number_of_continuous_states(*mut usize)
        => Unsupported, "fmi3GetNumberOfContinuousStates", MODEL_EXCHANGE;
    /// fmi3EnterStepMode.
    enter_step_mode() => Unsupported, "fmi3EnterStepMode",
        "hasEventMode=\"false\" (there is no event mode to leave)";
    /// fmi3GetOutputDerivatives.
    get_output_derivatives(*const Fmi3ValueReference, usize, *const Fmi3Int32,
        *mut Fmi3Float64, usize)
        => GetRealOutputDerivatives, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder=\"0\"";
    /// fmi3ActivateModelPartition.
    activate_model_partition(Fmi3ValueReference, Fmi3Float64)
        => Unsupported, "fmi3ActivateModelPartition", SCHEDULED_EXECUTION;
}
