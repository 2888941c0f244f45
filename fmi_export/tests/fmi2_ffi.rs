//! The C boundary as an importer sees it: the functions emitted by `export_fmi2!` for a small
//! model, called through their `extern "C"` symbols in this test binary. Covers NULL
//! component and arrays, the arguments fmi2Instantiate refuses, the header check of component
//! and state pointers, the panic boundary (fmi2Error, then only reset/free; fmi2FreeInstance
//! included), the FMU-state functions through pointers, and the platform strings. The logger
//! is the harness's C shim (the callback is C-variadic), feeding a [`Capture`].

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::{Arc, Mutex};

use fmi_import::{LogLine, LogTap};

use fmi_export::fmi2::types::*;
use fmi_export::{
    real, Model, ModelInfo, ParameterError, StepError, StepOutcome, Values, Variable,
};

fmi_export::declare_variables! {
    mod vr;
    static VARS;
    parameters: ();
    U: f64 = Variable::input("u", real("", 0.0), "input; 13 makes the step panic"),
    Y: f64 = Variable::output("y", real("", 0.0), "running sum of u"),
}

#[derive(Clone)]
struct Summer {
    sum: f64,
}

impl Model for Summer {
    const INFO: ModelInfo = ModelInfo {
        model_name: "summer",
        model_identifier: "summer",
        description: "sums its input",
        version: "1",
        can_handle_variable_communication_step_size: true,
        default_start_time: 0.0,
        default_stop_time: 1.0,
        default_step_size: 0.1,
        build_id: "1+0000000000000000",
        documentation: "",
    };
    const VARIABLES: &'static [Variable] = &VARS;
    type Tuning = ();
    fn prepare(_: &Values) -> Result<Self, ParameterError> {
        Ok(Summer { sum: 0.0 })
    }
    fn write_outputs(&self, v: &mut Values) {
        v.set_real(vr::Y, self.sum);
    }
    fn prepare_retune(&self, _: &Values) -> Result<(), ParameterError> {
        Ok(())
    }
    fn apply_retune(&mut self, _: ()) {}
    fn do_step(&mut self, v: &mut Values, _t: f64, _h: f64) -> Result<StepOutcome, StepError> {
        let u = v.real(vr::U);
        assert!(u != 13.0, "unlucky input");
        self.sum += u;
        v.set_real(vr::Y, self.sum);
        Ok(StepOutcome::Complete)
    }
    fn state_len(&self) -> usize {
        1
    }
    fn save_state(&self, out: &mut [f64]) {
        out[0] = self.sum;
    }
    fn load_state(&mut self, w: &[f64]) -> Result<(), String> {
        match w {
            [s] => {
                self.sum = *s;
                Ok(())
            }
            _ => Err(format!("expected 1 word, got {}", w.len())),
        }
    }
}

/// A sum of 77 makes the model's `Drop` panic (fmi2FreeInstance must catch it).
impl Drop for Summer {
    fn drop(&mut self) {
        if self.sum == 77.0 && !std::thread::panicking() {
            panic!("a model that cannot be dropped");
        }
    }
}

fmi_export::export_fmi2!(Summer);
use fmi2_exports::*;

/// Log lines received through the harness's C logger shim, as `[instance] status category:
/// Log lines received through the harness's logger, as `[instance] status category:
/// message`. The tap is the `componentEnvironment` the FMU keeps: it must outlive the
/// instances that log to it.
struct Capture {
    tap: LogTap,
    lines: Arc<Mutex<Vec<String>>>,
}

impl Capture {
    fn new() -> Box<Capture> {
        let lines: Arc<Mutex<Vec<String>>> = Arc::default();
        let sink = lines.clone();
        Box::new(Capture {
            tap: LogTap::new(
                0,
                Some(Arc::new(move |l: &LogLine| {
                    sink.lock().unwrap().push(l.to_string())
                })),
            ),
            lines,
        })
    }

    /// The callbacks an importer passes: the C shim as logger, this capture as environment.
    fn callbacks(&self) -> CallbackFunctions {
        self.tap.callbacks()
    }

    fn lines(&self) -> Vec<String> {
        self.lines.lock().unwrap().clone()
    }

    fn take(&self) -> Vec<String> {
        std::mem::take(&mut *self.lines.lock().unwrap())
    }
}

/// Callbacks whose logger drops every message.
fn quiet() -> CallbackFunctions {
    fmi_import::ffi::silent_callbacks()
}

fn guid() -> CString {
    CString::new(fmi_export::fmi2::describe::<Summer>(None).unwrap().guid).unwrap()
}

/// fmi2Instantiate with these callbacks and a valid GUID.
fn instantiate_with(name: *const c_char, functions: *const CallbackFunctions) -> Fmi2Component {
    let guid = guid();
    // SAFETY: `name` is NULL or NUL-terminated (the callers' literals); `functions` NULL or a
    // struct alive for the call.
    unsafe {
        fmi2Instantiate(
            name,
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            c"file:///tmp".as_ptr(),
            functions,
            0,
            0,
        )
    }
}

/// An initialised instance logging to `capture`.
fn initialized(capture: &Capture) -> Fmi2Component {
    let c = instantiate_with(c"i".as_ptr(), &capture.callbacks());
    assert!(!c.is_null());
    // SAFETY: `c` is a live instance.
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
    }
    c
}

fn instantiate() -> Fmi2Component {
    let guid = guid();
    // SAFETY: valid strings and callbacks.
    let c = unsafe {
        fmi2Instantiate(
            c"i".as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            c"file:///tmp".as_ptr(),
            &quiet(),
            0,
            0,
        )
    };
    assert!(!c.is_null());
    // SAFETY: `c` is a live instance.
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
    }
    c
}

#[test]
fn platform_and_version_strings() {
    // SAFETY: the functions return static NUL-terminated strings.
    unsafe {
        assert_eq!(
            CStr::from_ptr(fmi2GetTypesPlatform()).to_str(),
            Ok("default")
        );
        assert_eq!(CStr::from_ptr(fmi2GetVersion()).to_str(), Ok("2.0"));
    }
}

#[test]
fn null_component_and_null_arrays_are_errors() {
    let vr = [vr::Y.get()];
    let mut out = [0.0];
    // SAFETY: NULL component and NULL arrays are exactly what is being tested.
    unsafe {
        assert_eq!(
            fmi2GetReal(null_mut(), vr.as_ptr(), 1, out.as_mut_ptr()),
            Status::Error
        );
        assert_eq!(fmi2DoStep(null_mut(), 0.0, 0.1, 1), Status::Error);
        fmi2FreeInstance(null_mut());
        let c = instantiate();
        assert_eq!(fmi2GetReal(c, null(), 1, out.as_mut_ptr()), Status::Error);
        assert_eq!(fmi2GetReal(c, vr.as_ptr(), 1, null_mut()), Status::Error);
        assert_eq!(fmi2SetReal(c, null(), 1, null()), Status::Error);
        assert_eq!(
            fmi2GetReal(c, null(), 0, null_mut()),
            Status::Ok,
            "nvr = 0 is fine"
        );
        assert_eq!(
            fmi2GetReal(c, [7].as_ptr(), 1, out.as_mut_ptr()),
            Status::Error
        );
        assert_eq!(
            fmi2GetStatus(c, FMI2_DO_STEP_STATUS, null_mut()),
            Status::Error
        );
        fmi2FreeInstance(c);
    }
}

#[test]
fn wrong_guid_and_model_exchange_give_null() {
    let capture = Capture::new();
    // SAFETY: valid strings and callbacks.
    unsafe {
        let c = fmi2Instantiate(
            c"i".as_ptr(),
            FMI2_CO_SIMULATION,
            c"{0}".as_ptr(),
            null(),
            &capture.callbacks(),
            0,
            0,
        );
        assert!(c.is_null());
        let lines = capture.take();
        assert!(
            lines.len() == 1 && lines[0].contains("{0}") && lines[0].contains("does not match"),
            "{lines:?}"
        );
        let guid = guid();
        let c = fmi2Instantiate(
            c"i".as_ptr(),
            FMI2_MODEL_EXCHANGE,
            guid.as_ptr(),
            null(),
            &capture.callbacks(),
            0,
            0,
        );
        assert!(c.is_null());
        let lines = capture.take();
        assert!(
            lines.len() == 1 && lines[0].contains("fmi2ModelExchange"),
            "{lines:?}"
        );
    }
}

/// FMI 2.0, section 2.1.5: instanceName must be non-NULL with a character that is not white
/// space, `functions` and `functions->logger` non-NULL. Each is refused with NULL, and the
/// reason is logged when there is a logger.
#[test]
fn instantiate_refuses_a_missing_name_or_logger() {
    let capture = Capture::new();
    let callbacks = capture.callbacks();
    // A NULL name and names with nothing but white space.
    assert!(instantiate_with(null(), &callbacks).is_null());
    let lines = capture.take();
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(
        lines[0].contains("fmi2Error logStatusError: fmi2Instantiate: instanceName is NULL"),
        "{lines:?}"
    );
    for blank in [c"", c" ", c" \t\r\n "] {
        assert!(instantiate_with(blank.as_ptr(), &callbacks).is_null());
        let lines = capture.take();
        assert_eq!(lines.len(), 1, "{blank:?}: {lines:?}");
        assert!(
            lines[0].contains("fmi2Instantiate: instanceName") && lines[0].contains("white space"),
            "{lines:?}"
        );
    }
    // No callbacks, or callbacks without a logger: NULL, and nothing to log through.
    assert!(instantiate_with(c"i".as_ptr(), null()).is_null());
    let no_logger = CallbackFunctions {
        logger: None,
        ..capture.callbacks()
    };
    assert!(instantiate_with(c"i".as_ptr(), &no_logger).is_null());
    assert!(instantiate_with(null(), &no_logger).is_null());
    assert_eq!(capture.lines(), Vec::<String>::new());
    // A name with one visible character, spaces around it, is fine.
    let c = instantiate_with(c" x ".as_ptr(), &callbacks);
    assert!(!c.is_null());
    // SAFETY: `c` is a live instance, freed once.
    unsafe { fmi2FreeInstance(c) };
}

/// The header check: an FMU state passed as a component, memory that is not one of our
/// objects, and a component passed as an FMU state are refused with fmi2Error, without a
/// crash; a foreign pointer as component is refused silently (there is no logger to use), a
/// wrong state through the instance's own logger.
#[test]
fn pointers_that_are_not_ours_are_refused() {
    let capture = Capture::new();
    let c = initialized(&capture);
    let zeros = [0u64; 16];
    let garbage = zeros.as_ptr() as *mut c_void;
    let vr = [vr::Y.get()];
    let mut y = [0.0];
    // SAFETY: `c` is a live instance; `s` a live state of it; `garbage` points to 128
    // readable bytes that no header starts; every array has the length passed.
    unsafe {
        let mut s: Fmi2FmuState = null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), Status::Ok);
        capture.take();
        for not_an_instance in [s, garbage] {
            assert_eq!(fmi2DoStep(not_an_instance, 0.0, 0.1, 1), Status::Error);
            assert_eq!(
                fmi2GetReal(not_an_instance, vr.as_ptr(), 1, y.as_mut_ptr()),
                Status::Error
            );
            assert_eq!(fmi2SetFMUstate(not_an_instance, s), Status::Error);
            fmi2FreeInstance(not_an_instance);
        }
        assert_eq!(capture.take(), Vec::<String>::new(), "no logger to use");
        assert_eq!(zeros, [0; 16], "nothing was written");
        // A component or other memory as a state, through the instance's own logger.
        assert_eq!(fmi2SetFMUstate(c, c), Status::Error);
        assert_eq!(fmi2SetFMUstate(c, garbage), Status::Error);
        let mut as_state = c;
        assert_eq!(fmi2FreeFMUstate(c, &mut as_state), Status::Error);
        assert_eq!(as_state, c, "not freed");
        let lines = capture.take();
        assert_eq!(lines.len(), 3, "{lines:?}");
        assert!(lines[0].contains("fmi2SetFMUstate: FMUstate is an instance"));
        assert!(lines[1].contains("fmi2SetFMUstate: FMUstate is not an FMU state"));
        assert!(lines[2].contains("fmi2FreeFMUstate: FMUstate is an instance"));
        // The instance and its state are unharmed.
        assert_eq!(fmi2SetFMUstate(c, s), Status::Ok);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), Status::Ok);
        assert_eq!(fmi2FreeFMUstate(c, &mut s), Status::Ok);
        fmi2FreeInstance(c);
    }
}

/// fmi2FreeInstance runs wholly inside the panic boundary: a model whose `Drop` panics is
/// freed without unwinding into the importer, and the panic is logged.
#[test]
fn a_panic_while_freeing_is_caught_and_logged() {
    let capture = Capture::new();
    let c = initialized(&capture);
    // SAFETY: `c` is a live instance, freed once; arrays of length 1.
    unsafe {
        assert_eq!(
            fmi2SetReal(c, [vr::U.get()].as_ptr(), 1, [77.0].as_ptr()),
            Status::Ok
        );
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), Status::Ok);
        capture.take();
        fmi2FreeInstance(c);
    }
    let lines = capture.take();
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(
        lines[0].contains("fmi2FreeInstance: internal error")
            && lines[0].contains("a model that cannot be dropped"),
        "{lines:?}"
    );
}

/// fmi2Instantiate takes the GUID from the `static` that `export_fmi2!` emits: it is derived
/// from the model description once, however many instances are created.
#[test]
fn the_guid_is_derived_once_per_process() {
    let instances: Vec<Fmi2Component> = (0..4).map(|_| instantiate()).collect();
    assert_eq!(FMI2_GUID.derivations(), 1);
    assert_eq!(
        FMI2_GUID.get(),
        Ok(fmi_export::fmi2::describe::<Summer>(None)
            .unwrap()
            .guid
            .as_str())
    );
    for c in instances {
        // SAFETY: `c` is a live instance, freed once.
        unsafe { fmi2FreeInstance(c) };
    }
    assert_eq!(FMI2_GUID.derivations(), 1);
}

#[test]
fn a_panic_becomes_fmi2_error_and_poisons_the_instance() {
    let c = instantiate();
    // SAFETY: `c` is a live instance; arrays of length 1.
    unsafe {
        assert_eq!(
            fmi2SetReal(c, [vr::U.get()].as_ptr(), 1, [13.0].as_ptr()),
            Status::Ok
        );
        assert_eq!(
            fmi2DoStep(c, 0.0, 0.1, 1),
            Status::Error,
            "the panic was caught"
        );
        let mut y = [0.0];
        assert_eq!(
            fmi2GetReal(c, [vr::Y.get()].as_ptr(), 1, y.as_mut_ptr()),
            Status::Error
        );
        assert_eq!(fmi2Reset(c), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), Status::Ok, "reset recovers");
        fmi2FreeInstance(c);
    }
}

#[test]
fn fmu_state_functions_through_pointers() {
    let c = instantiate();
    // SAFETY: `c` is a live instance; every buffer has the length passed with it.
    unsafe {
        assert_eq!(
            fmi2SetReal(c, [vr::U.get()].as_ptr(), 1, [1.5].as_ptr()),
            Status::Ok
        );
        assert_eq!(fmi2DoStep(c, 0.0, 0.1, 1), Status::Ok);
        let mut s: Fmi2FmuState = null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), Status::Ok);
        assert!(!s.is_null());
        let mut size = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut size), Status::Ok);
        let mut bytes = vec![0 as Fmi2Byte; size];
        assert_eq!(
            fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), size - 1),
            Status::Error
        );
        assert_eq!(
            fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), size),
            Status::Ok
        );
        assert_eq!(fmi2DoStep(c, 0.1, 0.1, 1), Status::Ok);
        let mut s2: Fmi2FmuState = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size, &mut s2),
            Status::Ok
        );
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr(), size - 3, &mut s2),
            Status::Error
        );
        assert_eq!(fmi2SetFMUstate(c, s2), Status::Ok);
        let mut y = [0.0];
        assert_eq!(
            fmi2GetReal(c, [vr::Y.get()].as_ptr(), 1, y.as_mut_ptr()),
            Status::Ok
        );
        assert_eq!(y[0], 1.5, "restored to the state after one step");
        assert_eq!(fmi2SetFMUstate(c, null_mut()), Status::Error);
        assert_eq!(fmi2FreeFMUstate(c, &mut s), Status::Ok);
        assert!(s.is_null());
        assert_eq!(fmi2FreeFMUstate(c, &mut s2), Status::Ok);
        assert_eq!(
            fmi2FreeFMUstate(c, &mut s2),
            Status::Ok,
            "freeing NULL is fine"
        );
        fmi2FreeInstance(c);
    }
}

#[test]
fn status_and_unsupported_functions_never_crash() {
    let c = instantiate();
    // SAFETY: `c` is a live instance; out-pointers are valid.
    unsafe {
        let mut t = 0.0;
        assert_eq!(fmi2DoStep(c, 0.0, 0.25, 1), Status::Ok);
        assert_eq!(
            fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, &mut t),
            Status::Ok
        );
        assert_eq!(t, 0.25);
        let mut b: c_int = 1;
        assert_eq!(fmi2GetBooleanStatus(c, FMI2_TERMINATED, &mut b), Status::Ok);
        assert_eq!(b, 0);
        assert_eq!(fmi2CancelStep(c), Status::Error);
        assert_eq!(
            fmi2GetDirectionalDerivative(c, null(), 0, null(), 0, null(), null_mut()),
            Status::Error
        );
        assert_eq!(
            fmi2SetRealInputDerivatives(c, null(), 0, null(), null()),
            Status::Error
        );
        assert_eq!(
            fmi2GetRealOutputDerivatives(c, null(), 0, null(), null_mut()),
            Status::Error
        );
        let mut i: c_int = 0;
        assert_eq!(fmi2GetIntegerStatus(c, 0, &mut i), Status::Error);
        assert_eq!(
            fmi2SetDebugLogging(c, 1, 1, [c"logNope".as_ptr()].as_ptr()),
            Status::Error
        );
        assert_eq!(
            fmi2SetDebugLogging(c, 1, 1, [c"logEvents".as_ptr()].as_ptr()),
            Status::Ok
        );
        assert_eq!(fmi2Terminate(c), Status::Ok);
        fmi2FreeInstance(c);
    }
}

#[test]
fn exported_model_description_is_the_described_one() {
    let mut buf = vec![0 as std::ffi::c_char; 1];
    // SAFETY: NULL asks for the length; then a buffer of that length plus NUL.
    unsafe {
        let n = fmi2rs_model_description(null_mut(), 0);
        assert!(n > 100);
        buf.resize(n + 1, 0);
        assert_eq!(fmi2rs_model_description(buf.as_mut_ptr(), buf.len()), n);
        let xml = CStr::from_ptr(buf.as_ptr()).to_str().unwrap();
        let md = model_description::ModelDescription::from_xml(xml).unwrap();
        assert_eq!(
            md.guid,
            fmi_export::fmi2::describe::<Summer>(None).unwrap().guid
        );
        assert!(md.generation_date_and_time.is_some());
        assert!(fmi2rs_documentation(null_mut(), 0) > 100);
    }
}
