//! Communication steps that are whole multiples of `Ts`, through the controller's FMI 2.0 and
//! FMI 3.0 functions in process: one step of `n Ts` gives, bit for bit, what `n` steps of `Ts`
//! with the same inputs held give (every output and the FMU's time), for `n = 1, 2, 20` and
//! every `q_mode`; the FMI 3.0 surface gives the FMI 2.0 bits; any other step is refused with
//! the message that says why, and changes nothing.

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::null;
use std::sync::Mutex;

use fmi_export::fmi2::types::{Status as S2, FMI2_CO_SIMULATION};
use fmi_export::fmi3::types::Status as S3;
use fsic_controller::fmu::vr;
use fsic_controller::{fmi2_exports as f2, fmi3_exports as f3, FsicControllerFmu};

const TS: f64 = 1e-3;
const REALS: [u32; 6] = [
    vr::TAU.get(),
    vr::D_HAT.get(),
    vr::OMEGA_HAT.get(),
    vr::ERROR.get(),
    vr::U_FB.get(),
    vr::U_FF.get(),
];

fn q_mode_vr() -> u32 {
    fmi_export::variable::value_reference(&fsic_controller::fmu::VARIABLES, "q_mode").unwrap()
}

/// The messages an FMI 3.0 instance logs; its address is the `instanceEnvironment`.
#[derive(Default)]
struct Log(Mutex<Vec<String>>);

unsafe extern "C" fn log_message(
    env: *mut c_void,
    _status: c_int,
    _category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the environment is a live `Log`; the message is the FMU's NUL-terminated text.
    unsafe {
        let text = CStr::from_ptr(message).to_string_lossy().into_owned();
        (*(env as *const Log)).0.lock().unwrap().push(text);
    }
}

/// A controller instance through one surface, initialised with `q_mode`, and how to step it
/// and read it.
trait Controller {
    fn step(&mut self, t: f64, h: f64) -> bool;
    fn set_inputs(&mut self, theta_ref: f64, theta: f64);
    /// The six Real outputs and `saturated`, as bits.
    fn outputs(&self) -> ([u64; 6], bool);
}

struct Two(*mut c_void);
struct Three(*mut c_void, Box<Log>);

impl Two {
    fn new(q_mode: i32) -> Two {
        let guid = CString::new(
            fmi_export::fmi2::describe::<FsicControllerFmu>(None)
                .unwrap()
                .guid,
        )
        .unwrap();
        // SAFETY: valid strings and callbacks; arrays of length 1.
        unsafe {
            let c = f2::fmi2Instantiate(
                c"two".as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                null(),
                &fmi_import::ffi::silent_callbacks(),
                0,
                0,
            );
            assert!(!c.is_null());
            assert_eq!(f2::fmi2SetInteger(c, &q_mode_vr(), 1, &q_mode), S2::Ok);
            assert_eq!(f2::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), S2::Ok);
            assert_eq!(f2::fmi2EnterInitializationMode(c), S2::Ok);
            assert_eq!(f2::fmi2ExitInitializationMode(c), S2::Ok);
            Two(c)
        }
    }
}

impl Three {
    fn new(q_mode: i32) -> Three {
        let token = CString::new(
            fmi_export::fmi3::describe::<FsicControllerFmu>(None)
                .unwrap()
                .instantiation_token,
        )
        .unwrap();
        let log = Box::<Log>::default();
        // SAFETY: valid strings and logger; the log lives in the returned value, beside the
        // instance; arrays of length 1.
        unsafe {
            let c = f3::fmi3InstantiateCoSimulation(
                c"three".as_ptr(),
                token.as_ptr(),
                null(),
                0,
                0,
                0,
                0,
                null(),
                0,
                &*log as *const Log as *mut c_void,
                Some(log_message),
                None,
            );
            assert!(!c.is_null());
            assert_eq!(f3::fmi3SetInt32(c, &q_mode_vr(), 1, &q_mode, 1), S3::Ok);
            assert_eq!(
                f3::fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0),
                S3::Ok
            );
            assert_eq!(f3::fmi3ExitInitializationMode(c), S3::Ok);
            Three(c, log)
        }
    }

    fn time(&self) -> f64 {
        let mut t = f64::NAN;
        let time_vr = fmi_export::variable::time_value_reference(&fsic_controller::fmu::VARIABLES);
        // SAFETY: a live instance; arrays of length 1.
        let s = unsafe { f3::fmi3GetFloat64(self.0, &time_vr, 1, &mut t, 1) };
        assert_eq!(s, S3::Ok);
        t
    }
}

impl Controller for Two {
    fn step(&mut self, t: f64, h: f64) -> bool {
        // SAFETY: a live instance.
        unsafe { f2::fmi2DoStep(self.0, t, h, 1) == S2::Ok }
    }
    fn set_inputs(&mut self, theta_ref: f64, theta: f64) {
        let vrs = [vr::THETA_REF.get(), vr::THETA.get()];
        // SAFETY: a live instance; arrays of length 2.
        let s = unsafe { f2::fmi2SetReal(self.0, vrs.as_ptr(), 2, [theta_ref, theta].as_ptr()) };
        assert_eq!(s, S2::Ok);
    }
    fn outputs(&self) -> ([u64; 6], bool) {
        let (mut x, mut sat) = ([0.0; 6], [0]);
        // SAFETY: a live instance; arrays of the lengths passed.
        unsafe {
            assert_eq!(
                f2::fmi2GetReal(self.0, REALS.as_ptr(), 6, x.as_mut_ptr()),
                S2::Ok
            );
            let s = [vr::SATURATED.get()];
            assert_eq!(
                f2::fmi2GetBoolean(self.0, s.as_ptr(), 1, sat.as_mut_ptr()),
                S2::Ok
            );
        }
        (x.map(f64::to_bits), sat[0] != 0)
    }
}

impl Controller for Three {
    fn step(&mut self, t: f64, h: f64) -> bool {
        let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        // SAFETY: a live instance; the out-arguments are locals.
        let s = unsafe {
            f3::fmi3DoStep(
                self.0,
                t,
                h,
                1,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        assert_eq!(last.to_bits(), self.time().to_bits(), "lastSuccessfulTime");
        s == S3::Ok
    }
    fn set_inputs(&mut self, theta_ref: f64, theta: f64) {
        let vrs = [vr::THETA_REF.get(), vr::THETA.get()];
        // SAFETY: a live instance; arrays of length 2.
        let s =
            unsafe { f3::fmi3SetFloat64(self.0, vrs.as_ptr(), 2, [theta_ref, theta].as_ptr(), 2) };
        assert_eq!(s, S3::Ok);
    }
    fn outputs(&self) -> ([u64; 6], bool) {
        let (mut x, mut sat) = ([0.0; 6], [0u8]);
        // SAFETY: a live instance; arrays of the lengths passed.
        unsafe {
            assert_eq!(
                f3::fmi3GetFloat64(self.0, REALS.as_ptr(), 6, x.as_mut_ptr(), 6),
                S3::Ok
            );
            let s = [vr::SATURATED.get()];
            assert_eq!(
                f3::fmi3GetBoolean(self.0, s.as_ptr(), 1, sat.as_mut_ptr(), 1),
                S3::Ok
            );
        }
        (x.map(f64::to_bits), sat[0] != 0)
    }
}

impl Drop for Two {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once.
        unsafe { f2::fmi2FreeInstance(self.0) }
    }
}

impl Drop for Three {
    fn drop(&mut self) {
        // SAFETY: a live instance, freed once (before its log).
        unsafe { f3::fmi3FreeInstance(self.0) }
    }
}

/// The inputs held over window `w`: a reference step and a moving measurement, enough to
/// move every filter.
fn inputs(w: u32) -> (f64, f64) {
    let w = f64::from(w);
    (0.1 * (w > 1.0) as u8 as f64, 0.02 * (0.7 * w).sin())
}

/// Windows of `n Ts`: `long` takes one step of `n Ts`, `short` `n` steps of `Ts`, with the
/// same inputs; after each window their outputs are equal bit for bit.
fn windows(long: &mut dyn Controller, short: &mut dyn Controller, n: u32) -> Vec<([u64; 6], bool)> {
    let mut seen = Vec::new();
    let mut k = 0u32;
    for w in 0..6 {
        let (r, y) = inputs(w);
        long.set_inputs(r, y);
        short.set_inputs(r, y);
        assert!(long.step(f64::from(k) * TS, f64::from(n) * TS), "n = {n}");
        for i in 0..n {
            assert!(short.step(f64::from(k + i) * TS, TS));
        }
        k += n;
        let out = long.outputs();
        assert_eq!(out, short.outputs(), "n = {n}, window {w}");
        seen.push(out);
    }
    seen
}

#[test]
fn a_step_of_n_ts_is_n_steps_of_ts_with_held_inputs_in_both_versions() {
    for q_mode in 0..4 {
        for n in [1, 2, 20] {
            let fmi2 = windows(&mut Two::new(q_mode), &mut Two::new(q_mode), n);
            let (mut long, mut short) = (Three::new(q_mode), Three::new(q_mode));
            let fmi3 = windows(&mut long, &mut short, n);
            assert_eq!(
                fmi2, fmi3,
                "FMI 3.0 gives the FMI 2.0 bits (q_mode {q_mode}, n {n})"
            );
            // Each reached the master's last communication point plus its step.
            let last = |k: u32, h: f64| (f64::from(k) * TS + h).to_bits();
            assert_eq!(long.time().to_bits(), last(5 * n, f64::from(n) * TS));
            assert_eq!(short.time().to_bits(), last(6 * n - 1, TS));
            // The loop moved: the outputs changed between windows.
            assert!(fmi2.windows(2).any(|p| p[0] != p[1]), "q_mode {q_mode}");
        }
    }
}

#[test]
fn other_steps_are_refused_with_the_reason_and_change_nothing() {
    let mut c = Three::new(2);
    c.set_inputs(0.1, 0.0);
    let before = c.outputs();
    for h in [0.5e-3, 1.5e-3, 0.02 * (1.0 + 1e-8), 0.0205] {
        assert!(!c.step(0.0, h), "h = {h}");
    }
    assert_eq!(c.outputs(), before, "a refused step changed nothing");
    assert_eq!(c.time(), 0.0);
    let lines = std::mem::take(&mut *c.1 .0.lock().unwrap());
    assert_eq!(lines.len(), 4, "{lines:?}");
    for line in &lines {
        assert!(
            line.contains("is not the sample period Ts = 0.001 s nor a whole multiple of it"),
            "{line}"
        );
    }
    assert!(
        lines[0].starts_with("fmi3DoStep: at t = 0: the communication step 0.0005 s"),
        "{lines:?}"
    );
    // Within 1e-9 relative of a multiple, as fmpy's t_{k+1} - t_k is: accepted.
    assert!(c.step(0.0, 0.02 * (1.0 + 1e-12)));
    // More ticks than one step may run are refused.
    assert!(!c.step(c.time(), 1e5));
    let lines = std::mem::take(&mut *c.1 .0.lock().unwrap());
    assert!(
        lines[0].contains("ticks of Ts = 0.001 s, more than 10000000"),
        "{lines:?}"
    );
}
