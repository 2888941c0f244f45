//! The co-simulation state machine, written as one table: FMI 2.0's (section 4.2.4), whose
//! names the table uses. A surface maps each of its entry points onto a row ([`Call`]); the
//! rows are groups of operations, not C functions, so a later FMI version's entry points
//! land on the same rows where they mean the same.
//!
//! | call \ state                          | inst | init | done | fail | canc | term | err |
//! |---------------------------------------|------|------|------|------|------|------|-----|
//! | fmi2SetDebugLogging                   |  x   |  x   |  x   |  x   |  x   |  x   |  x  |
//! | fmi2FreeInstance, fmi2Reset           |  x   |  x   |  x   |  x   |  x   |  x   |  x  |
//! | fmi2SetupExperiment                   |  x   |      |      |      |      |      |     |
//! | fmi2EnterInitializationMode           |  x   |      |      |      |      |      |     |
//! | fmi2ExitInitializationMode            |      |  x   |      |      |      |      |     |
//! | fmi2Terminate                         |      |      |  x   |  x   |      |      |     |
//! | fmi2Get{Real,Integer,Boolean,String}  |      |  x   |  x   |  x   |  x   |  x   |  x  |
//! | fmi2Set{Real,Integer,Boolean,String}  |  x   |  x   |  x   |      |      |      |     |
//! | FMU state (get/set/free/serialise)    |  x   |  x   |  x   |  x   |  x   |  x   |  x  |
//! | fmi2GetDirectionalDerivative          |      |  x   |  x   |  x   |  x   |  x   |  x  |
//! | fmi2SetRealInputDerivatives           |  x   |  x   |  x   |      |      |      |     |
//! | fmi2GetRealOutputDerivatives          |      |      |  x   |  x   |  x   |  x   |  x  |
//! | fmi2DoStep                            |      |      |  x   |      |      |      |     |
//! | fmi2CancelStep                        |      |      |      |      |      |      |     |
//! | fmi2Get*Status                        |      |      |  x   |  x   |  x   |  x   |  x  |
//! | a capability not declared (FMI 3.0)   |  x   |  x   |  x   |  x   |  x   |  x   |  x  |
//!
//! (inst = instantiated, init = initializationMode, done = stepComplete, fail = stepFailed,
//! canc = stepCanceled, term = terminated, err = error.) fmi2CancelStep is legal only in
//! stepInProgress, which a synchronous FMU never enters. In `fatal` nothing is legal.
//!
//! Which of the standard's variables a set call may touch in a legal state is the second half
//! of the policy, decided per variable by [`settable`].
//!
//! Our error policy on top of the standard:
//! - a **usage error** (a call illegal in the current state, a bad argument, an unknown or
//!   unsettable variable, a NaN or infinite Real, a value outside a declared `min`/`max`)
//!   returns fmi2Error with a logged reason, stores nothing and leaves the state as it was;
//! - a **model error** (a non-physical parameter combination found at
//!   fmi2ExitInitializationMode, a failed computation inside a step) returns fmi2Error and
//!   moves the instance to `error`, from which fmi2SetFMUstate or fmi2Reset recover;
//! - a **panic** inside an entry point is a model error that also poisons the instance: from
//!   then on it accepts only fmi2Reset and fmi2FreeInstance;
//! - a step whose state stops being finite returns fmi2Discard and moves to `stepFailed` with
//!   fmi2Terminated = true.
//!
//! Get*Status are also legal in `error` (the standard leaves them out), so a master can always
//! ask why a run ended.
//!
//! FMI 3.0's entry points land on these rows: fmi3EnterInitializationMode on
//! SetupExperiment and EnterInitializationMode (it takes the start and stop times), the typed
//! get and set calls on Get/Set, stepMode and stepDiscarded on stepComplete and stepFailed.
//! The functions of the capabilities an FMI 3.0 FMU without events or clocks must export but
//! does not declare (model exchange, scheduled execution, event mode, clocks, configuration
//! mode) are one last row, legal wherever anything is, so that the answer is always why the
//! capability is missing.

#![forbid(unsafe_code)]

use crate::variable::{Causality, Variability, Variable};

/// The states of a co-simulation slave.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
}

impl State {
    /// Every state, for exhaustive tests.
    pub const ALL: [State; 8] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepFailed,
        State::StepCanceled,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    /// The standard's name of the state.
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::StepFailed => "stepFailed",
            State::StepCanceled => "stepCanceled",
            State::Terminated => "terminated",
            State::Error => "error",
            State::Fatal => "fatal",
        }
    }

    pub(crate) fn code(self) -> u8 {
        State::ALL.iter().position(|s| *s == self).unwrap_or(0) as u8
    }

    pub(crate) fn from_code(code: u8) -> Option<State> {
        State::ALL.get(code as usize).copied()
    }
}

/// The groups of entry points that share a row of the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    Reset,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    GetValues,
    SetValues,
    FmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    Unsupported,
}

impl Call {
    /// Every row of the table, for exhaustive tests.
    pub const ALL: [Call; 17] = [
        Call::SetDebugLogging,
        Call::FreeInstance,
        Call::Reset,
        Call::SetupExperiment,
        Call::EnterInitializationMode,
        Call::ExitInitializationMode,
        Call::Terminate,
        Call::GetValues,
        Call::SetValues,
        Call::FmuState,
        Call::GetDirectionalDerivative,
        Call::SetRealInputDerivatives,
        Call::GetRealOutputDerivatives,
        Call::DoStep,
        Call::CancelStep,
        Call::GetStatus,
        Call::Unsupported,
    ];
}

/// The states in which `call` is legal (the table above).
const fn legal_states(call: Call) -> &'static [State] {
    use State::*;
    match call {
        Call::SetDebugLogging
        | Call::FreeInstance
        | Call::Reset
        | Call::FmuState
        | Call::Unsupported => &[
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
        ],
        Call::SetupExperiment | Call::EnterInitializationMode => &[Instantiated],
        Call::ExitInitializationMode => &[InitializationMode],
        Call::Terminate => &[StepComplete, StepFailed],
        Call::GetValues | Call::GetDirectionalDerivative => &[
            InitializationMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
        ],
        Call::SetValues | Call::SetRealInputDerivatives => {
            &[Instantiated, InitializationMode, StepComplete]
        }
        Call::GetRealOutputDerivatives | Call::GetStatus => {
            &[StepComplete, StepFailed, StepCanceled, Terminated, Error]
        }
        Call::DoStep => &[StepComplete],
        Call::CancelStep => &[],
    }
}

/// Per call, one bit per state (bit `s` for the state of discriminant `s`) in which it is
/// legal: [`legal_states`] laid out once at compile time, so that the check of every FMI call
/// is a load and a shift. The `match` it replaces compiled to a jump table whose target
/// changes from one call to the next (set, get, step, of two FMUs), mispredicted about six
/// times a step of the closed loop under callgrind's branch simulation.
const LEGAL: [u8; Call::ALL.len()] = {
    let mut table = [0u8; Call::ALL.len()];
    let mut c = 0;
    while c < Call::ALL.len() {
        // The table is indexed by discriminant: ALL lists the calls in declaration order.
        assert!(Call::ALL[c] as usize == c);
        let states = legal_states(Call::ALL[c]);
        let mut s = 0;
        while s < states.len() {
            table[c] |= 1 << (states[s] as u8);
            s += 1;
        }
        c += 1;
    }
    table
};

/// Whether `call` is legal in `state` (the table above).
#[inline]
pub fn allowed(call: Call, state: State) -> bool {
    LEGAL[call as usize] & (1 << (state as u8)) != 0
}

/// Whether a poisoned (panicked) instance still accepts `call`.
pub fn allowed_when_poisoned(call: Call) -> bool {
    matches!(call, Call::FreeInstance | Call::Reset)
}

/// Why a set call may not touch a variable in a state where set calls are legal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refusal {
    /// Outputs, calculated parameters, locals, the independent variable and constants.
    NeverSettable,
    /// A fixed parameter after fmi2ExitInitializationMode.
    FixedAfterInitialization,
}

/// Whether `variable` may be set in `state` (one of the states where fmi2Set* is legal).
pub fn settable(variable: &Variable, state: State) -> Result<(), Refusal> {
    let before_exit = matches!(state, State::Instantiated | State::InitializationMode);
    match (variable.causality, variable.variability) {
        (_, Variability::Constant) => Err(Refusal::NeverSettable),
        (Causality::Input, _) => Ok(()),
        (Causality::Parameter, Variability::Tunable) => Ok(()),
        (Causality::Parameter, _) if before_exit => Ok(()),
        (Causality::Parameter, _) => Err(Refusal::FixedAfterInitialization),
        _ => Err(Refusal::NeverSettable),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variable::real;

    /// The table of the module documentation, transcribed independently as rows of 'x'.
    const EXPECTED: [(Call, &str); 17] = [
        (Call::SetDebugLogging, "xxxxxxx-"),
        (Call::FreeInstance, "xxxxxxx-"),
        (Call::Reset, "xxxxxxx-"),
        (Call::SetupExperiment, "x-------"),
        (Call::EnterInitializationMode, "x-------"),
        (Call::ExitInitializationMode, "-x------"),
        (Call::Terminate, "--xx----"),
        (Call::GetValues, "-xxxxxx-"),
        (Call::SetValues, "xxx-----"),
        (Call::FmuState, "xxxxxxx-"),
        (Call::GetDirectionalDerivative, "-xxxxxx-"),
        (Call::SetRealInputDerivatives, "xxx-----"),
        (Call::GetRealOutputDerivatives, "--xxxxx-"),
        (Call::DoStep, "--x-----"),
        (Call::CancelStep, "--------"),
        (Call::GetStatus, "--xxxxx-"),
        (Call::Unsupported, "xxxxxxx-"),
    ];

    #[test]
    fn every_call_in_every_state_matches_the_documented_table() {
        assert_eq!(EXPECTED.len(), Call::ALL.len());
        for (call, row) in EXPECTED {
            for (state, mark) in State::ALL.iter().zip(row.chars()) {
                assert_eq!(
                    allowed(call, *state),
                    mark == 'x',
                    "{call:?} in {}",
                    state.name()
                );
            }
        }
    }

    #[test]
    fn poisoned_instances_accept_only_free_and_reset() {
        for call in Call::ALL {
            assert_eq!(
                allowed_when_poisoned(call),
                matches!(call, Call::FreeInstance | Call::Reset)
            );
        }
    }

    #[test]
    fn settable_follows_causality_and_variability() {
        let fixed = Variable::parameter("p", real("", 0.0), "");
        let tunable = fixed.tunable();
        let input = Variable::input("u", real("", 0.0), "");
        let output = Variable::output("y", real("", 0.0), "");
        for state in [State::Instantiated, State::InitializationMode] {
            assert_eq!(settable(&fixed, state), Ok(()));
            assert_eq!(settable(&tunable, state), Ok(()));
            assert_eq!(settable(&input, state), Ok(()));
            assert_eq!(settable(&output, state), Err(Refusal::NeverSettable));
        }
        let s = State::StepComplete;
        assert_eq!(settable(&fixed, s), Err(Refusal::FixedAfterInitialization));
        assert_eq!(settable(&tunable, s), Ok(()));
        assert_eq!(settable(&input, s), Ok(()));
        assert_eq!(settable(&output, s), Err(Refusal::NeverSettable));
    }

    #[test]
    fn state_codes_round_trip() {
        for s in State::ALL {
            assert_eq!(State::from_code(s.code()), Some(s));
        }
        assert_eq!(State::from_code(200), None);
    }
}
