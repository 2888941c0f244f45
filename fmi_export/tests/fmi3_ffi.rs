//! The FMI 3.0 C boundary of a small model, in process: the functions emitted by
//! `export_fmi3!` (beside those of `export_fmi2!`, as in the FMU crates) called through their
//! `extern "C"` symbols in this test binary. Covers what needs a model of its own: the panic
//! boundary (fmi3Error, then only reset and free; fmi3FreeInstance included), a Boolean byte
//! other than 0 and 1, NULL arrays and out-arguments, an instance and a state of the model made
//! through FMI 2.0 handed to the FMI 3.0 functions, the token cell and the text exports. The
//! importer's view of the packaged binaries is `tests/tests/fmi3_probe.rs`.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

use fmi_export::fmi3::types::{Fmi3Instance, Status as S3};
use fmi_export::{
    boolean, real, Model, ModelInfo, ParameterError, StepError, StepOutcome, Values, Variable,
};

fmi_export::declare_variables! {
    mod vr;
    static VARS;
    parameters: ();
    U: f64 = Variable::input("u", real("", 0.0), "input; 13 makes the step panic"),
    B: bool = Variable::input("b", boolean(false), "a Boolean input, copied to y_b"),
    Y: f64 = Variable::output("y", real("", 0.0), "running sum of u"),
    YB: bool = Variable::output("y_b", boolean(false), "b at the last step"),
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
        v.set_boolean(vr::YB, v.boolean(vr::B));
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

/// A sum of 77 makes the model's `Drop` panic (fmi3FreeInstance must catch it).
impl Drop for Summer {
    fn drop(&mut self) {
        if self.sum == 77.0 && !std::thread::panicking() {
            panic!("a model that cannot be dropped");
        }
    }
}

fmi_export::export_fmi2!(Summer);
fmi_export::export_fmi3!(Summer);
use fmi3_exports::*;

/// The messages an instance logs, as `status category: message`; its address is the
/// `instanceEnvironment`.
#[derive(Default)]
struct Log(Mutex<Vec<String>>);

impl Log {
    fn env(&self) -> *mut c_void {
        self as *const Log as *mut c_void
    }
    fn take(&self) -> Vec<String> {
        std::mem::take(&mut *self.0.lock().unwrap())
    }
}

/// An `fmi3LogMessageCallback` into the [`Log`] behind the environment.
unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the environment is a live `Log` (each test keeps it beside its instance) and the
    // strings are the FMU's NUL-terminated ones.
    unsafe {
        let log = &*(env as *const Log);
        let text = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
        log.0
            .lock()
            .unwrap()
            .push(format!("{status} {}: {}", text(category), text(message)));
    }
}

fn token() -> CString {
    CString::new(
        fmi_export::fmi3::describe::<Summer>(None)
            .unwrap()
            .instantiation_token,
    )
    .unwrap()
}

/// An instance logging to `log`, initialised.
fn initialized(log: &Log) -> Fmi3Instance {
    let token = token();
    // SAFETY: valid strings and logger; the log outlives the instance.
    unsafe {
        let c = fmi3InstantiateCoSimulation(
            c"i".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            log.env(),
            Some(log_message),
            None,
        );
        assert!(!c.is_null());
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), S3::Ok);
        assert_eq!(fmi3ExitInitializationMode(c), S3::Ok);
        c
    }
}

/// One fmi3DoStep; the status and what `lastSuccessfulTime` says.
///
/// # Safety
/// `c` a live instance (or NULL).
unsafe fn step(c: Fmi3Instance, t: f64, h: f64) -> (S3, f64, u8) {
    let (mut event, mut terminate, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
    // SAFETY: per the contract; the out-arguments are locals.
    let s = unsafe {
        fmi3DoStep(
            c,
            t,
            h,
            1,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
    };
    if !c.is_null() && s != S3::Error {
        assert_eq!((event, early), (0, 0), "no events and no early return");
    }
    (s, last, terminate)
}

#[test]
fn version_and_interface_functions() {
    let log = Log::default();
    let token = token();
    // SAFETY: static strings; valid arguments.
    unsafe {
        assert_eq!(CStr::from_ptr(fmi3GetVersion()).to_str(), Ok("3.0"));
        let me = fmi3InstantiateModelExchange(
            c"me".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            log.env(),
            Some(log_message),
        );
        assert!(me.is_null());
        let se = fmi3InstantiateScheduledExecution(
            c"se".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            log.env(),
            Some(log_message),
            None,
            None,
            None,
        );
        assert!(se.is_null());
    }
    let lines = log.take();
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(lines[0].starts_with("3 logStatusError: fmi3InstantiateModelExchange: summer supports co-simulation only; model exchange"), "{lines:?}");
    assert!(
        lines[1].starts_with("3 logStatusError: fmi3InstantiateScheduledExecution: summer"),
        "{lines:?}"
    );
}

/// A panic inside a step becomes fmi3Error and poisons the instance; fmi3Reset recovers.
/// fmi3FreeInstance runs wholly inside the boundary: a model whose `Drop` panics is freed
/// without unwinding into the importer, and the panic is logged.
#[test]
fn panics_become_fmi3_error_and_are_logged() {
    let log = Log::default();
    let c = initialized(&log);
    let u = [vr::U.get()];
    // SAFETY: `c` is a live instance, freed once; arrays of the lengths passed.
    unsafe {
        assert_eq!(fmi3SetFloat64(c, u.as_ptr(), 1, [13.0].as_ptr(), 1), S3::Ok);
        let (s, last, _) = step(c, 0.0, 0.1);
        assert_eq!((s, last), (S3::Error, 0.0));
        let mut y = [0.0];
        assert_eq!(
            fmi3GetFloat64(c, [vr::Y.get()].as_ptr(), 1, y.as_mut_ptr(), 1),
            S3::Error,
            "poisoned"
        );
        assert_eq!(fmi3Reset(c), S3::Ok);
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), S3::Ok);
        assert_eq!(fmi3ExitInitializationMode(c), S3::Ok);
        assert_eq!(step(c, 0.0, 0.1).0, S3::Ok, "reset recovers");
        log.take();
        assert_eq!(fmi3SetFloat64(c, u.as_ptr(), 1, [77.0].as_ptr(), 1), S3::Ok);
        assert_eq!(step(c, 0.1, 0.1).0, S3::Ok);
        fmi3FreeInstance(c);
    }
    let lines = log.take();
    assert_eq!(lines.len(), 1, "{lines:?}");
    assert!(
        lines[0].contains("fmi3FreeInstance: internal error")
            && lines[0].contains("a model that cannot be dropped"),
        "{lines:?}"
    );
}

#[test]
fn booleans_are_read_as_bytes_and_null_arrays_are_refused() {
    let log = Log::default();
    let c = initialized(&log);
    let (b, yb) = ([vr::B.get()], [vr::YB.get()]);
    // SAFETY: `c` is a live instance; NULL arrays are what is tested.
    unsafe {
        // A byte that is no Rust `bool` (2) is true, as any non-zero byte.
        assert_eq!(fmi3SetBoolean(c, b.as_ptr(), 1, [2u8].as_ptr(), 1), S3::Ok);
        assert_eq!(step(c, 0.0, 0.1).0, S3::Ok);
        let mut out = [7u8];
        assert_eq!(
            fmi3GetBoolean(c, yb.as_ptr(), 1, out.as_mut_ptr(), 1),
            S3::Ok
        );
        assert_eq!(out, [1]);
        assert_eq!(fmi3GetBoolean(c, null(), 1, out.as_mut_ptr(), 1), S3::Error);
        assert_eq!(fmi3GetBoolean(c, yb.as_ptr(), 1, null_mut(), 1), S3::Error);
        assert_eq!(fmi3GetBoolean(c, null(), 0, null_mut(), 0), S3::Ok);
        // A NULL out-argument of fmi3DoStep: refused, nothing stepped.
        let mut last = f64::NAN;
        let (mut e, mut t) = (0u8, 0u8);
        assert_eq!(
            fmi3DoStep(c, 0.1, 0.1, 1, &mut e, &mut t, null_mut(), &mut last),
            S3::Error
        );
        assert!(last.is_nan());
        assert_eq!(step(c, 0.1, 0.1), (S3::Ok, 0.2, 0));
        fmi3FreeInstance(c);
    }
    let lines = log.take();
    assert!(
        lines
            .iter()
            .any(|l| l.contains("valueReferences[] is NULL")),
        "{lines:?}"
    );
    assert!(
        lines.iter().any(|l| l.contains("values[] is NULL")),
        "{lines:?}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.contains("fmi3DoStep: earlyReturn is NULL")),
        "{lines:?}"
    );
}

/// The instance and an FMU state of the same model made through FMI 2.0, handed to the FMI
/// 3.0 functions (and the reverse), are refused and change nothing.
#[test]
fn objects_of_the_other_fmi_version_are_refused() {
    let log = Log::default();
    let c3 = initialized(&log);
    let guid = CString::new(fmi_export::fmi2::describe::<Summer>(None).unwrap().guid).unwrap();
    // SAFETY: valid strings and callbacks; each object is used only while alive.
    unsafe {
        let c2 = fmi2_exports::fmi2Instantiate(
            c"two".as_ptr(),
            fmi_export::fmi2::types::FMI2_CO_SIMULATION,
            guid.as_ptr(),
            null(),
            &fmi_import::ffi::silent_callbacks(),
            0,
            0,
        );
        assert!(!c2.is_null());
        assert_eq!(step(c2, 0.0, 0.1).0, S3::Error, "an FMI 2.0 instance");
        let mut s2 = null_mut();
        assert_eq!(
            fmi2_exports::fmi2GetFMUstate(c2, &mut s2),
            fmi_export::fmi2::types::Status::Ok
        );
        log.take();
        assert_eq!(fmi3SetFMUState(c3, s2), S3::Error);
        let mut s3 = null_mut();
        assert_eq!(fmi3GetFMUState(c3, &mut s3), S3::Ok);
        assert_eq!(
            fmi2_exports::fmi2SetFMUstate(c2, s3),
            fmi_export::fmi2::types::Status::Error
        );
        // Serialised: FMI 2.0 bytes are refused by fmi3DeserializeFMUState.
        let mut size = 0;
        assert_eq!(
            fmi2_exports::fmi2SerializedFMUstateSize(c2, s2, &mut size),
            fmi_export::fmi2::types::Status::Ok
        );
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(
            fmi2_exports::fmi2SerializeFMUstate(c2, s2, bytes.as_mut_ptr(), size),
            fmi_export::fmi2::types::Status::Ok
        );
        let mut from2 = null_mut();
        assert_eq!(
            fmi3DeserializeFMUState(c3, bytes.as_ptr() as *const u8, size, &mut from2),
            S3::Error
        );
        assert!(from2.is_null());
        assert_eq!(fmi3FreeFMUState(c3, &mut s3), S3::Ok);
        assert_eq!(
            fmi2_exports::fmi2FreeFMUstate(c2, &mut s2),
            fmi_export::fmi2::types::Status::Ok
        );
        fmi2_exports::fmi2FreeInstance(c2);
        assert_eq!(
            step(c3, 0.0, 0.1).0,
            S3::Ok,
            "the FMI 3.0 instance is untouched"
        );
        fmi3FreeInstance(c3);
    }
    let lines = log.take();
    assert!(
        lines.iter().any(|l| l.contains(
            "fmi3SetFMUState: FMUState is a state of another FMU, not of summer through FMI 3.0"
        )),
        "{lines:?}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.contains("fmi3DeserializeFMUState: refused")),
        "{lines:?}"
    );
}

#[test]
fn the_token_is_derived_once_and_the_texts_are_exported() {
    let log = Log::default();
    let instances: Vec<Fmi3Instance> = (0..3).map(|_| initialized(&log)).collect();
    assert_eq!(FMI3_TOKEN.derivations(), 1);
    assert_eq!(FMI3_TOKEN.get(), Ok(token().to_str().unwrap()));
    for c in instances {
        // SAFETY: `c` is a live instance, freed once.
        unsafe { fmi3FreeInstance(c) };
    }
    // SAFETY: NULL asks for the length; then a buffer of that length plus NUL.
    unsafe {
        let n = fmi3rs_model_description(null_mut(), 0);
        let mut buf = vec![0 as c_char; n + 1];
        assert_eq!(fmi3rs_model_description(buf.as_mut_ptr(), buf.len()), n);
        let xml = CStr::from_ptr(buf.as_ptr()).to_str().unwrap();
        assert!(xml.contains("fmiVersion=\"3.0\"") && xml.contains(token().to_str().unwrap()));
        assert!(xml.contains("generationDateAndTime="));
        assert!(fmi3rs_documentation(null_mut(), 0) > 100);
    }
}
