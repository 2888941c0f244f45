//! In-process tests of the instance logic with a small test model: an integrator
//! `x' = gain * u` with a fixed ranged parameter, a tunable gain, a ranged Integer mode and a Boolean
//! output; an input of 1e300 makes its state overflow (fmi2Discard), `u = -1` with mode 2 is a
//! model error, `u = -2` panics.

#![forbid(unsafe_code)]

use super::{Call, State, Status, Values, Variable};
use crate::fmi2::types::{FMI2_CO_SIMULATION, FMI2_LAST_SUCCESSFUL_TIME, FMI2_TERMINATED};
use crate::fmi2::value::{Boolean, Integer, Real};
use crate::fmi2::{Instance, InstantiateArgs, Snapshot};
use crate::{
    boolean, declare_variables, real, Model, ModelInfo, ParameterError, StepError, StepOutcome,
    Value,
};
use param_table::Range;

/// The typed calls of the C functions, in process, under their FMI 2.0 names.
trait Access {
    fn get_real(&self, vrs: &[u32], out: &mut [f64]) -> Status;
    fn get_integer(&self, vrs: &[u32], out: &mut [i32]) -> Status;
    fn get_boolean(&self, vrs: &[u32], out: &mut [i32]) -> Status;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status;
}

impl<M: Model> Access for Instance<M> {
    fn get_real(&self, vrs: &[u32], out: &mut [f64]) -> Status {
        self.get::<Real>(vrs, out)
    }
    fn get_integer(&self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get::<Integer>(vrs, out)
    }
    fn get_boolean(&self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get::<Boolean>(vrs, out)
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        self.set::<Real>(vrs, values)
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        self.set::<Integer>(vrs, values)
    }
}

param_table::params! {
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct TestParams {
        offset: real = 0.5, "offset", "rad", Range::closed(-10.0, 10.0), fixed, "fixed start offset";
        gain: real = 2.0, "gain", "1/s", Range::NON_NEGATIVE, tunable, "tunable gain";
        mode: integer = 1, "mode", "", Range::between(1, 2), fixed, "a mode";
        count: integer = 3, "count", "", Range::ANY_INTEGER, fixed, "an integer parameter";
    }
}

declare_variables! {
    pub mod vr;
    pub static TEST_VARIABLES;
    parameters: TestParams;
    U: f64 = Variable::input("u", real("", 0.0), "input"),
    X: f64 = Variable::output("x", real("rad", 0.0), "integrated state").computed_from(&["offset"]),
    POSITIVE: bool = Variable::output("positive", boolean(false), "x > 0"),
}

/// Value references of the parameters, in table order after the inputs and outputs.
pub mod pvr {
    use super::vr::PARAMETERS;
    pub const OFFSET: u32 = PARAMETERS;
    pub const GAIN: u32 = PARAMETERS + 1;
    pub const MODE: u32 = PARAMETERS + 2;
    pub const COUNT: u32 = PARAMETERS + 3;
}

/// The Real or Integer held at a raw value reference, as f64.
pub fn value(v: &Values, vr: u32) -> f64 {
    match v.get(vr) {
        Some(Value::Real(x)) => x,
        Some(Value::Integer(x)) => f64::from(x),
        other => panic!("value reference {vr}: {other:?}"),
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct TestModel {
    x: f64,
    gain: f64,
    mode: i32,
    steps: u64,
}

fn params(values: &Values) -> Result<TestParams, ParameterError> {
    let p: TestParams = values.params(vr::PARAMETERS).map_err(|e| ParameterError {
        variable: e.name,
        message: e.to_string(),
    })?;
    param_table::check(&p).map_err(|e| ParameterError {
        variable: e.name,
        message: e.to_string(),
    })?;
    if p.count < 0 {
        return Err(ParameterError {
            variable: "count",
            message: format!("count = {} must not be negative", p.count),
        });
    }
    Ok(p)
}

impl Model for TestModel {
    const INFO: ModelInfo = ModelInfo {
        model_name: "TestModel",
        model_identifier: "test_model",
        description: "integrator used by the export layer's tests",
        version: "0.1.0",
        can_handle_variable_communication_step_size: true,
        default_start_time: 0.0,
        default_stop_time: 1.0,
        default_step_size: 1e-3,
        build_id: "test+0000000000000000",
        documentation: "A test integrator.\n\nSecond paragraph.",
    };
    const VARIABLES: &'static [Variable] = &TEST_VARIABLES;
    type Tuning = f64;

    fn prepare(values: &Values) -> Result<Self, ParameterError> {
        let p = params(values)?;
        Ok(TestModel {
            x: p.offset,
            gain: p.gain,
            mode: p.mode,
            steps: 0,
        })
    }

    fn write_outputs(&self, values: &mut Values) {
        values.set_real(vr::X, self.x);
        values.set_boolean(vr::POSITIVE, self.x > 0.0);
    }

    fn prepare_retune(&self, values: &Values) -> Result<f64, ParameterError> {
        Ok(params(values)?.gain)
    }

    fn apply_retune(&mut self, gain: f64) {
        self.gain = gain;
    }

    fn do_step(&mut self, values: &mut Values, t: f64, h: f64) -> Result<StepOutcome, StepError> {
        let u = values.real(vr::U);
        if u == -2.0 {
            panic!("test panic");
        }
        if u == -1.0 && self.mode == 2 {
            return Err(StepError::Model("u = -1 is not allowed in mode two".into()));
        }
        if h > 10.0 {
            return Err(StepError::Usage(
                "steps longer than 10 s are refused".into(),
            ));
        }
        let next = self.x + self.gain * u * h * 1e300;
        if !next.is_finite() {
            return Ok(StepOutcome::Discard {
                last_successful_time: t,
                terminated: true,
                reason: "state overflow",
            });
        }
        self.x += self.gain * u * h;
        self.steps += 1;
        self.write_outputs(values);
        Ok(StepOutcome::Complete)
    }

    fn state_len(&self) -> usize {
        3
    }
    fn save_state(&self, out: &mut [f64]) {
        out.copy_from_slice(&[self.x, self.gain, self.steps as f64]);
    }
    fn load_state(&mut self, words: &[f64]) -> Result<(), String> {
        if words.len() != 3 {
            return Err(format!("expected 3 words, got {}", words.len()));
        }
        self.x = words[0];
        self.gain = words[1];
        self.steps = words[2] as u64;
        Ok(())
    }
}

pub fn guid() -> String {
    crate::fmi2::describe::<TestModel>(None).unwrap().guid
}

pub fn new_instance() -> Instance<TestModel> {
    let g = guid();
    Instance::instantiate(InstantiateArgs {
        instance_name: "t",
        fmu_type: FMI2_CO_SIMULATION,
        guid: Some(&g),
        expected_guid: Ok(&g),
        resource_location: Some("file:///tmp/x%20y/"),
        logger: None,
        visible: false,
        logging_on: false,
    })
    .unwrap()
}

pub fn initialized() -> Instance<TestModel> {
    let mut i = new_instance();
    assert_eq!(i.setup_experiment(None, 0.0, Some(1.0)), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    i
}

fn in_state(state: State) -> Instance<TestModel> {
    let mut i = initialized();
    i.state = state;
    i
}

#[test]
fn instantiate_checks_guid_type_and_resources() {
    let g: &'static str = Box::leak(guid().into_boxed_str());
    let base = |guid: Option<&'static str>, fmu_type| InstantiateArgs {
        instance_name: "t",
        fmu_type,
        guid,
        expected_guid: Ok(g),
        resource_location: None,
        logger: None,
        visible: false,
        logging_on: false,
    };
    let e = Instance::<TestModel>::instantiate(base(Some("{wrong}"), FMI2_CO_SIMULATION))
        .err()
        .unwrap();
    assert!(e.contains("{wrong}") && e.contains("does not match"), "{e}");
    let e = Instance::<TestModel>::instantiate(base(None, FMI2_CO_SIMULATION))
        .err()
        .unwrap();
    assert!(e.contains("NULL"), "{e}");
    let e = Instance::<TestModel>::instantiate(base(Some(g), 0))
        .err()
        .unwrap();
    assert!(e.contains("fmi2ModelExchange"), "{e}");
    let i = new_instance();
    assert_eq!(i.resources(), Some(std::path::Path::new("/tmp/x y/")));
    assert_eq!(i.state(), State::Instantiated);
}

/// fmi2Instantiate compares with the GUID it is handed (derived once per process by
/// `ModelGuid`), and never derives one from the model description itself.
#[test]
fn instantiate_compares_with_the_guid_it_is_given() {
    let args = |guid: &'static str, expected: Result<&'static str, &'static str>| InstantiateArgs {
        instance_name: "t",
        fmu_type: FMI2_CO_SIMULATION,
        guid: Some(guid),
        expected_guid: expected,
        resource_location: None,
        logger: None,
        visible: false,
        logging_on: false,
    };
    assert!(Instance::<TestModel>::instantiate(args("{given}", Ok("{given}"))).is_ok());
    let real: &'static str = Box::leak(guid().into_boxed_str());
    let e = Instance::<TestModel>::instantiate(args(real, Ok("{given}")))
        .err()
        .unwrap();
    assert!(e.contains("does not match") && e.contains("{given}"), "{e}");
    let e = Instance::<TestModel>::instantiate(args(real, Err("no units")))
        .err()
        .unwrap();
    assert!(e.contains("cannot be built: no units"), "{e}");
}

#[test]
fn the_guid_cell_derives_once_and_agrees_with_the_description() {
    let cell = crate::fmi2::ModelGuid::<TestModel>::new();
    assert_eq!(cell.derivations(), 0);
    for _ in 0..5 {
        assert_eq!(cell.get(), Ok(guid().as_str()));
    }
    assert_eq!(cell.derivations(), 1);
}

#[test]
fn instantiate_refuses_a_name_of_white_space_only() {
    let g: &'static str = Box::leak(guid().into_boxed_str());
    for name in ["", " ", "\t \n", "\u{3000}"] {
        let e = Instance::<TestModel>::instantiate(InstantiateArgs {
            instance_name: name,
            fmu_type: FMI2_CO_SIMULATION,
            guid: Some(g),
            expected_guid: Ok(g),
            resource_location: None,
            logger: None,
            visible: false,
            logging_on: false,
        })
        .err()
        .unwrap();
        assert!(
            e.contains("instanceName") && e.contains("white space"),
            "{e}"
        );
    }
}

#[test]
fn guid_is_deterministic_and_in_the_description() {
    assert_eq!(guid(), guid());
    let md = crate::fmi2::describe::<TestModel>(Some("2026-01-01T00:00:00Z")).unwrap();
    assert_eq!(md.guid, guid(), "generation time does not enter the GUID");
    assert!(md.guid.starts_with('{') && md.guid.ends_with('}'));
}

/// Every entry point in every state: legal calls do not fail on account of the state, illegal
/// ones return fmi2Error and leave the state as it was.
#[test]
fn every_function_in_every_state_follows_the_table() {
    type Probe = (Call, &'static str, fn(&mut Instance<TestModel>) -> Status);
    let probes: &[Probe] = &[
        (Call::SetDebugLogging, "fmi2SetDebugLogging", |i| {
            i.set_debug_logging(true, &[])
        }),
        (Call::Reset, "fmi2Reset", |i| i.reset()),
        (Call::SetupExperiment, "fmi2SetupExperiment", |i| {
            i.setup_experiment(None, 0.0, None)
        }),
        (
            Call::EnterInitializationMode,
            "fmi2EnterInitializationMode",
            |i| i.enter_initialization_mode(),
        ),
        (
            Call::ExitInitializationMode,
            "fmi2ExitInitializationMode",
            |i| i.exit_initialization_mode(),
        ),
        (Call::Terminate, "fmi2Terminate", |i| i.terminate()),
        (Call::GetValues, "fmi2GetReal", |i| {
            i.get_real(&[vr::X.get()], &mut [0.0])
        }),
        (Call::GetValues, "fmi2GetInteger", |i| {
            i.get_integer(&[pvr::MODE], &mut [0])
        }),
        (Call::GetValues, "fmi2GetBoolean", |i| {
            i.get_boolean(&[vr::POSITIVE.get()], &mut [0])
        }),
        (Call::GetValues, "fmi2GetString", |i| {
            i.absent_type_access("fmi2GetString", Call::GetValues, &[])
        }),
        (Call::SetValues, "fmi2SetReal", |i| {
            i.set_real(&[vr::U.get()], &[0.25])
        }),
        (Call::SetValues, "fmi2SetString", |i| {
            i.absent_type_access("fmi2SetString", Call::SetValues, &[])
        }),
        (Call::FmuState, "fmi2GetFMUstate", |i| {
            match i.get_fmu_state() {
                Ok(_) => Status::Ok,
                Err(s) => s,
            }
        }),
        (Call::DoStep, "fmi2DoStep", |i| {
            let t = i.time();
            i.do_step(t, 1e-3)
        }),
        (Call::GetStatus, "fmi2GetRealStatus", |i| {
            match i.get_real_status(FMI2_LAST_SUCCESSFUL_TIME) {
                Ok(_) => Status::Ok,
                Err(s) => s,
            }
        }),
    ];
    for state in State::ALL {
        for (call, name, probe) in probes {
            let mut inst = in_state(state);
            let status = probe(&mut inst);
            if crate::machine::allowed(*call, state) {
                assert_ne!(status, Status::Error, "{name} in {}", state.name());
            } else {
                assert_eq!(status, Status::Error, "{name} in {}", state.name());
                assert_eq!(
                    inst.state(),
                    state,
                    "{name} refused in {} changed the state",
                    state.name()
                );
            }
        }
        // The capabilities we do not claim fail in every state, without changing it.
        for (call, name) in [
            (
                Call::GetDirectionalDerivative,
                "fmi2GetDirectionalDerivative",
            ),
            (Call::SetRealInputDerivatives, "fmi2SetRealInputDerivatives"),
            (
                Call::GetRealOutputDerivatives,
                "fmi2GetRealOutputDerivatives",
            ),
            (Call::CancelStep, "fmi2CancelStep"),
        ] {
            let inst = in_state(state);
            assert_eq!(inst.unsupported(name, call, "x"), Status::Error);
            assert_eq!(inst.state(), state);
        }
    }
}

#[test]
fn set_calls_follow_causality_and_variability() {
    let mut i = new_instance();
    assert_eq!(
        i.set_real(&[pvr::OFFSET, pvr::GAIN, vr::U.get()], &[1.0, 3.0, 0.5]),
        Status::Ok
    );
    assert_eq!(
        i.set_real(&[vr::X.get()], &[1.0]),
        Status::Error,
        "outputs are never settable"
    );
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.values().real(vr::X), 1.0);
    // Fixed parameter after initialisation: refused, nothing stored.
    assert_eq!(i.set_real(&[pvr::OFFSET], &[2.0]), Status::Error);
    assert_eq!(value(i.values(), pvr::OFFSET), 1.0);
    // Tunable: accepted and handed to the model.
    assert_eq!(i.set_real(&[pvr::GAIN], &[4.0]), Status::Ok);
    assert_eq!(i.model().unwrap().gain, 4.0);
    // A tunable value the model refuses: nothing stored.
    assert_eq!(i.set_real(&[pvr::GAIN], &[-1.0]), Status::Error);
    assert_eq!(value(i.values(), pvr::GAIN), 4.0);
    assert_eq!(i.model().unwrap().gain, 4.0);
    assert_eq!(
        i.state(),
        State::StepComplete,
        "a usage error keeps the state"
    );
}

#[test]
fn set_real_refuses_non_finite_and_stores_nothing_of_a_refused_array() {
    let mut i = initialized();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(
            i.set_real(&[vr::U.get(), pvr::GAIN], &[0.75, bad]),
            Status::Error
        );
        assert_eq!(
            i.values().real(vr::U),
            0.0,
            "the valid first element was not stored"
        );
        assert_eq!(value(i.values(), pvr::GAIN), 2.0);
    }
}

#[test]
fn unknown_value_references_and_wrong_types_are_refused() {
    let mut i = initialized();
    assert_eq!(i.get_real(&[99], &mut [0.0]), Status::Error);
    assert_eq!(i.get_real(&[pvr::MODE], &mut [0.0]), Status::Error);
    assert_eq!(i.get_integer(&[vr::X.get()], &mut [0]), Status::Error);
    assert_eq!(i.set_integer(&[vr::U.get()], &[1]), Status::Error);
    assert_eq!(
        i.absent_type_access("fmi2GetString", Call::GetValues, &[0]),
        Status::Error
    );
    assert_eq!(i.reset(), Status::Ok);
    // Enumerations take only item values.
    assert_eq!(i.set_integer(&[pvr::MODE], &[7]), Status::Error);
    assert_eq!(i.set_integer(&[pvr::MODE], &[2]), Status::Ok);
    assert_eq!(value(i.values(), pvr::MODE), 2.0);
}

#[test]
fn do_step_checks_time_step_and_stop_time() {
    let mut i = initialized();
    assert_eq!(i.set_real(&[vr::U.get()], &[1.0]), Status::Ok);
    assert_eq!(
        i.do_step(0.1, 1e-3),
        Status::Error,
        "wrong communication point"
    );
    assert_eq!(i.do_step(0.0, 0.0), Status::Error, "zero step");
    assert_eq!(i.do_step(0.0, -1e-3), Status::Error, "negative step");
    assert_eq!(i.do_step(0.0, 1.5), Status::Error, "past stopTime");
    assert_eq!(i.do_step(0.0, 20.0), Status::Error, "model usage error");
    assert_eq!(i.time(), 0.0);
    assert_eq!(i.state(), State::StepComplete);
    // A grid t_k = k H with the FMU storing t + H passes to the end, the last step a few ULP past.
    let h = 0.1;
    for k in 0..10 {
        assert_eq!(i.do_step(k as f64 * h, h), Status::Ok, "step {k}");
    }
    assert!((i.values().real(vr::X) - (0.5 + 2.0)).abs() < 1e-12);
}

#[test]
fn discard_reports_last_successful_time_and_terminated() {
    let mut i = initialized();
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok);
    assert_eq!(i.set_real(&[vr::U.get()], &[1e300]), Status::Ok);
    assert_eq!(i.do_step(0.01, 0.01), Status::Discard);
    assert_eq!(i.state(), State::StepFailed);
    assert_eq!(i.get_real_status(FMI2_LAST_SUCCESSFUL_TIME), Ok(0.01));
    assert_eq!(i.get_boolean_status(FMI2_TERMINATED), Ok(true));
    assert_eq!(i.get_status(0), Ok(Status::Discard));
    assert_eq!(i.terminate(), Status::Ok);
}

#[test]
fn model_error_moves_to_error_and_reset_recovers() {
    let mut i = new_instance();
    assert_eq!(i.set_integer(&[pvr::MODE], &[2]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.set_real(&[vr::U.get()], &[-1.0]), Status::Ok);
    assert_eq!(i.do_step(0.0, 1e-3), Status::Error);
    assert_eq!(i.state(), State::Error);
    assert_eq!(
        i.terminate(),
        Status::Error,
        "fmi2Terminate is illegal in error"
    );
    assert_eq!(
        i.get_real(&[vr::X.get()], &mut [0.0]),
        Status::Ok,
        "Get* is legal in error"
    );
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.state(), State::Instantiated);
    assert_eq!(value(i.values(), pvr::MODE), 1.0, "start values restored");
}

#[test]
fn invalid_parameter_at_exit_initialization_is_a_model_error() {
    let mut i = new_instance();
    assert_eq!(i.set_integer(&[pvr::COUNT], &[-4]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Error);
    assert_eq!(i.state(), State::Error);
}

#[test]
fn fmu_state_restores_and_continues_bit_identically() {
    let mut a = initialized();
    assert_eq!(a.set_real(&[vr::U.get()], &[0.3]), Status::Ok);
    for k in 0..5 {
        assert_eq!(a.do_step(k as f64 * 1e-3, 1e-3), Status::Ok);
    }
    let snap = a.get_fmu_state().unwrap();
    let bytes = snap.serialize();
    let run = |i: &mut Instance<TestModel>| -> Vec<u64> {
        (5..50)
            .map(|k| {
                assert_eq!(i.set_real(&[vr::U.get()], &[(k as f64).sin()]), Status::Ok);
                assert_eq!(i.do_step(k as f64 * 1e-3, 1e-3), Status::Ok);
                i.values().real(vr::X).to_bits()
            })
            .collect()
    };
    let reference = run(&mut a);
    // In-memory snapshot into the same instance.
    assert_eq!(a.set_fmu_state(&snap), Status::Ok);
    assert_eq!(run(&mut a), reference);
    // Serialised snapshot into a fresh instance.
    let mut b = new_instance();
    let restored = Snapshot::<TestModel>::deserialize(&bytes).unwrap();
    assert_eq!(b.set_fmu_state(&restored), Status::Ok);
    assert_eq!(b.state(), State::StepComplete);
    assert_eq!(run(&mut b), reference);
}

#[test]
fn deserialize_refuses_bad_bytes() {
    let i = initialized();
    let bytes = i.get_fmu_state().unwrap().serialize();
    assert!(Snapshot::<TestModel>::deserialize(&bytes).is_ok());
    let short = Snapshot::<TestModel>::deserialize(&bytes[..bytes.len() - 1])
        .err()
        .unwrap();
    assert!(short.contains("bytes"), "{short}");
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(Snapshot::<TestModel>::deserialize(&longer).is_err());
    let foreign = Snapshot::<TestModel>::deserialize(&[0x42; 200])
        .err()
        .unwrap();
    assert!(foreign.contains("not a serialised"), "{foreign}");
    for pos in [8, 12, 30, bytes.len() / 2, bytes.len() - 1] {
        let mut flipped = bytes.clone();
        flipped[pos] ^= 0x10;
        assert!(
            Snapshot::<TestModel>::deserialize(&flipped).is_err(),
            "flipped byte {pos} accepted"
        );
    }
    assert!(Snapshot::<TestModel>::deserialize(&[]).is_err());
}

#[test]
fn instances_are_independent() {
    let mut a = initialized();
    let mut b = initialized();
    assert_eq!(a.set_real(&[vr::U.get()], &[1.0]), Status::Ok);
    assert_eq!(b.set_real(&[vr::U.get()], &[-0.5]), Status::Ok);
    assert_eq!(a.do_step(0.0, 0.1), Status::Ok);
    assert_eq!(b.do_step(0.0, 0.1), Status::Ok);
    assert!((a.values().real(vr::X) - 0.7).abs() < 1e-12);
    assert!((b.values().real(vr::X) - 0.4).abs() < 1e-12);
}

#[test]
fn poisoned_instance_accepts_only_reset_and_free() {
    let mut i = initialized();
    i.poison("fmi2DoStep", "test");
    assert!(i.poisoned());
    assert_eq!(i.get_real(&[vr::X.get()], &mut [0.0]), Status::Error);
    assert_eq!(i.set_debug_logging(true, &[]), Status::Error);
    assert_eq!(i.reset(), Status::Ok);
    assert!(!i.poisoned());
    assert_eq!(i.state(), State::Instantiated);
}

#[test]
fn status_queries_refuse_unknown_kinds() {
    let i = initialized();
    assert_eq!(i.get_real_status(FMI2_TERMINATED), Err(Status::Error));
    assert_eq!(
        i.get_boolean_status(FMI2_LAST_SUCCESSFUL_TIME),
        Err(Status::Error)
    );
    assert_eq!(i.get_status(1), Err(Status::Error));
    assert_eq!(i.other_status("fmi2GetIntegerStatus", 0), Status::Error);
}

/// Inside initialisation mode an output shows the value computed from the current start
/// values (as InitialUnknowns declares), not its declared start; while the parameters are
/// invalid it shows its declared start, and the refusal comes at fmi2ExitInitializationMode.
#[test]
fn outputs_in_initialisation_mode_follow_the_start_values() {
    let mut i = new_instance();
    assert_eq!(i.set_real(&[pvr::OFFSET], &[0.25]), Status::Ok);
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    let mut x = [0.0];
    let mut positive = [0];
    assert_eq!(i.get_real(&[vr::X.get()], &mut x), Status::Ok);
    assert_eq!(
        x,
        [0.25],
        "computed from offset at fmi2EnterInitializationMode"
    );
    assert_eq!(i.set_real(&[pvr::OFFSET], &[-0.75]), Status::Ok);
    assert_eq!(i.get_real(&[vr::X.get()], &mut x), Status::Ok);
    assert_eq!(
        i.get_boolean(&[vr::POSITIVE.get()], &mut positive),
        Status::Ok
    );
    assert_eq!((x, positive), ([-0.75], [0]), "recomputed after a Set");
    assert_eq!(i.set_integer(&[pvr::COUNT], &[-1]), Status::Ok);
    assert_eq!(i.get_real(&[vr::X.get()], &mut x), Status::Ok);
    assert_eq!(x, [0.0], "invalid parameters: the declared start");
    assert_eq!(i.set_integer(&[pvr::COUNT], &[1]), Status::Ok);
    assert_eq!(i.get_real(&[vr::X.get()], &mut x), Status::Ok);
    assert_eq!(x, [-0.75]);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.get_real(&[vr::X.get()], &mut x), Status::Ok);
    assert_eq!(x, [-0.75]);
}

#[test]
fn declared_ranges_are_written_into_the_description() {
    use model_description::VariableType;
    let md = crate::fmi2::describe::<TestModel>(None).unwrap();
    let ty = |name: &str| {
        &md.model_variables
            .iter()
            .find(|v| v.name == name)
            .unwrap()
            .ty
    };
    assert!(
        matches!(
            ty("mode"),
            VariableType::Integer {
                min: Some(1),
                max: Some(2),
                start: Some(1),
                ..
            }
        ),
        "{:?}",
        ty("mode")
    );
    assert!(
        matches!(ty("offset"), VariableType::Real { min: Some(lo), max: Some(hi), .. } if *lo == -10.0 && *hi == 10.0),
        "{:?}",
        ty("offset")
    );
    assert!(
        matches!(
            ty("count"),
            VariableType::Integer {
                min: None,
                max: None,
                ..
            }
        ),
        "{:?}",
        ty("count")
    );
    assert!(md.type_definitions.is_empty(), "no Enumeration types");
    assert_eq!(md.validate(), vec![]);
    let xml = md.to_xml();
    assert!(
        xml.contains(r#"<Integer min="1" max="2" start="1"/>"#),
        "{xml}"
    );
    let html = crate::fmi2::documentation_html::<TestModel>().unwrap();
    assert!(
        html.contains("<td>[1, 2]</td>") && html.contains("<td>[-10, 10]</td>"),
        "{html}"
    );
}

#[test]
fn sets_outside_a_declared_range_are_refused_and_store_nothing() {
    let mut i = new_instance();
    for bad in [0, 3, i32::MIN, i32::MAX] {
        assert_eq!(
            i.set_integer(&[pvr::COUNT, pvr::MODE], &[5, bad]),
            Status::Error,
            "mode = {bad}"
        );
        assert_eq!(
            value(i.values(), pvr::COUNT),
            3.0,
            "the valid first element was not stored"
        );
        assert_eq!(value(i.values(), pvr::MODE), 1.0);
    }
    for bad in [-10.5, 10.000001, 1e300] {
        assert_eq!(
            i.set_real(&[vr::U.get(), pvr::OFFSET], &[0.25, bad]),
            Status::Error
        );
        assert_eq!(
            i.values().real(vr::U),
            0.0,
            "the valid first element was not stored"
        );
        assert_eq!(value(i.values(), pvr::OFFSET), 0.5);
    }
    // The bounds themselves are inside; an Integer without a range takes any value.
    assert_eq!(
        i.set_integer(&[pvr::MODE, pvr::COUNT], &[2, i32::MAX]),
        Status::Ok
    );
    assert_eq!(i.set_real(&[pvr::OFFSET], &[-10.0]), Status::Ok);
    assert_eq!(i.set_real(&[pvr::OFFSET], &[10.0]), Status::Ok);
    assert_eq!(value(i.values(), pvr::MODE), 2.0);
    assert_eq!(value(i.values(), pvr::OFFSET), 10.0);
}
