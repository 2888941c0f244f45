//! The C API called through its `extern "C"` functions: every entry point checks its pointers
//! and arguments and answers with a code, a refusal changes nothing, and the outputs are those
//! of `fsic::Controller` bit for bit, retunes and resets included.

use std::ffi::{c_void, CStr};
use std::mem::MaybeUninit;

use fsic::{Controller, ControllerParams, QMode};
use fsic_c::ffi::*;
use fsic_c::*;

/// Memory for one controller, aligned as fsic_align() asks (checked in the first test).
#[repr(C, align(16))]
struct Memory([u8; 8192]);

impl Memory {
    fn new() -> Box<Memory> {
        Box::new(Memory([0; 8192]))
    }

    fn ptr(&mut self) -> *mut c_void {
        self.0.as_mut_ptr().cast()
    }
}

fn defaults() -> FsicParams {
    let mut p = MaybeUninit::<FsicParams>::uninit();
    // SAFETY: a valid pointer to writable memory for one FsicParams.
    assert_eq!(unsafe { fsic_params_default(p.as_mut_ptr()) }, FSIC_OK);
    // SAFETY: fsic_params_default wrote every field.
    unsafe { p.assume_init() }
}

fn init(mem: &mut Memory, p: &FsicParams) -> i32 {
    // SAFETY: mem is fsic_size() bytes (checked below) aligned to 16, p a valid FsicParams.
    unsafe { fsic_init(mem.ptr(), p) }
}

fn step(mem: &mut Memory, r: f64, theta: f64) -> (i32, FsicOutputs) {
    let mut out = FsicOutputs::default();
    // SAFETY: mem holds a controller (or bytes that are refused), out is a valid FsicOutputs.
    let code = unsafe { fsic_step(mem.ptr(), r, theta, &mut out) };
    (code, out)
}

fn text(code: i32) -> String {
    // SAFETY: fsic_error_text returns a static NUL-terminated string.
    unsafe { CStr::from_ptr(fsic_error_text(code)) }
        .to_str()
        .unwrap()
        .to_string()
}

fn same(o: &FsicOutputs, c: &fsic::ControllerOutput) -> bool {
    let bits = |x: f64| x.to_bits();
    [o.tau, o.d_hat, o.omega_hat, o.error, o.u_fb, o.u_ff].map(bits)
        == [c.tau, c.d_hat, c.omega_hat, c.error, c.u_fb, c.u_ff].map(bits)
        && o.saturated == i32::from(c.saturated)
}

#[test]
fn size_alignment_defaults_and_build_id() {
    assert!(fsic_size() <= 8192 && fsic_size() > 1000, "{}", fsic_size());
    assert!(fsic_align() <= 16 && fsic_align().is_power_of_two());
    assert_eq!(
        defaults(),
        FsicParams::from_params(&ControllerParams::DEFAULT)
    );
    // SAFETY: fsic_build_id returns a static NUL-terminated string.
    let id = unsafe { CStr::from_ptr(fsic_build_id()) };
    assert_eq!(id.to_str(), Ok(fsic::BUILD_ID));
}

#[test]
fn bad_pointers_are_refused_with_a_code() {
    let p = defaults();
    let mut mem = Memory::new();
    let mut out = FsicOutputs::default();
    let null = std::ptr::null_mut::<c_void>();
    // SAFETY: every pointer is NULL, misaligned or valid; the functions check them first.
    unsafe {
        assert_eq!(fsic_params_default(std::ptr::null_mut()), FSIC_E_NULL);
        assert_eq!(fsic_init(null, &p), FSIC_E_NULL);
        assert_eq!(fsic_init(mem.ptr(), std::ptr::null()), FSIC_E_NULL);
        assert_eq!(fsic_init(mem.ptr().byte_add(4), &p), FSIC_E_ALIGN);
        assert_eq!(fsic_step(null, 0.0, 0.0, &mut out), FSIC_E_NULL);
        assert_eq!(fsic_retune(null, &p), FSIC_E_NULL);
        assert_eq!(fsic_reset(null), FSIC_E_NULL);
        // Zeroed memory is not a controller.
        assert_eq!(
            fsic_step(mem.ptr(), 0.0, 0.0, &mut out),
            FSIC_E_NOT_INITIALISED
        );
        assert_eq!(fsic_retune(mem.ptr(), &p), FSIC_E_NOT_INITIALISED);
        assert_eq!(fsic_reset(mem.ptr()), FSIC_E_NOT_INITIALISED);
        assert_eq!(fsic_init(mem.ptr(), &p), FSIC_OK);
        assert_eq!(
            fsic_step(mem.ptr(), 0.0, 0.0, std::ptr::null_mut()),
            FSIC_E_NULL
        );
        assert_eq!(fsic_retune(mem.ptr(), std::ptr::null()), FSIC_E_NULL);
        assert_eq!(
            fsic_step(mem.ptr().byte_add(1), 0.0, 0.0, &mut out),
            FSIC_E_ALIGN
        );
    }
    assert_eq!(text(FSIC_E_NULL), "a pointer argument is NULL");
}

#[test]
fn refused_parameters_name_the_field_and_change_nothing() {
    let p = defaults();
    let mut mem = Memory::new();
    assert_eq!(
        init(&mut mem, &FsicParams { Ts: -1.0, ..p }),
        FSIC_E_PARAM - 17
    );
    assert_eq!(
        text(FSIC_E_PARAM - 17),
        "Ts is out of range: it must be finite and > 0"
    );
    // A refusal leaves the memory as it was: still no controller.
    assert_eq!(step(&mut mem, 0.0, 0.0).0, FSIC_E_NOT_INITIALISED);
    assert_eq!(
        init(&mut mem, &FsicParams { q_mode: 4, ..p }),
        FSIC_E_PARAM - 4
    );
    assert_eq!(
        init(
            &mut mem,
            &FsicParams {
                feedforward: -1,
                ..p
            }
        ),
        FSIC_E_PARAM - 13
    );
    assert_eq!(
        init(&mut mem, &FsicParams { tau_q: 1e-300, ..p }),
        FSIC_E_FILTER_G_Y
    );
    assert_eq!(init(&mut mem, &p), FSIC_OK);
    let (_, first) = step(&mut mem, 0.5, 0.1);
    let before = mem.0;
    // SAFETY: mem holds a controller; the parameters are valid FsicParams.
    unsafe {
        assert_eq!(
            fsic_retune(mem.ptr(), &FsicParams { q_mode: 1, ..p }),
            FSIC_E_FIXED_Q_MODE
        );
        assert_eq!(
            fsic_retune(mem.ptr(), &FsicParams { Ts: 2e-3, ..p }),
            FSIC_E_FIXED_TS
        );
        assert_eq!(
            fsic_retune(mem.ptr(), &FsicParams { Kp: f64::NAN, ..p }),
            FSIC_E_PARAM - 2
        );
    }
    assert_eq!(step(&mut mem, f64::NAN, 0.0).0, FSIC_E_INPUT);
    assert_eq!(step(&mut mem, 0.0, f64::INFINITY).0, FSIC_E_INPUT);
    assert!(mem.0 == before, "a refusal changed the controller");
    let mut untouched = FsicOutputs { tau: 7.0, ..first };
    // SAFETY: as above.
    assert_eq!(
        unsafe { fsic_step(mem.ptr(), f64::NAN, 0.0, &mut untouched) },
        FSIC_E_INPUT
    );
    assert_eq!(untouched.tau, 7.0, "a refused tick wrote the outputs");
}

#[test]
fn outputs_retunes_and_resets_are_the_controllers() {
    for q_mode in QMode::ALL {
        let p = FsicParams {
            q_mode: q_mode.code(),
            tau_max: 2.0,
            ..defaults()
        };
        let tuned = FsicParams {
            Kp: 4.0,
            tau_q: p.tau_q * 1.3,
            tau_qi: p.tau_qi * 0.7,
            tau_f: p.tau_f * 2.0,
            tau_v: 2e-3,
            feedforward: 0,
            ..p
        };
        let params = ControllerParams {
            q_mode,
            tau_max: 2.0,
            ..ControllerParams::DEFAULT
        };
        let params_tuned = ControllerParams {
            kp: 4.0,
            tau_q: params.tau_q * 1.3,
            tau_qi: params.tau_qi * 0.7,
            tau_f: params.tau_f * 2.0,
            tau_v: 2e-3,
            feedforward: false,
            ..params
        };
        let mut mem = Memory::new();
        assert_eq!(init(&mut mem, &p), FSIC_OK);
        let mut ctl = Controller::new(&params).unwrap();
        let mut saturated = 0;
        for k in 0..3000 {
            let t = k as f64 * 1e-3;
            let (r, theta) = ((2.0 * t).sin(), 0.8 * (2.0 * t - 0.2).sin());
            if k == 1000 {
                // SAFETY: mem holds a controller; tuned is a valid FsicParams.
                assert_eq!(unsafe { fsic_retune(mem.ptr(), &tuned) }, FSIC_OK);
                ctl.retune(&params_tuned).unwrap();
            }
            if k == 2000 {
                // SAFETY: mem holds a controller.
                assert_eq!(unsafe { fsic_reset(mem.ptr()) }, FSIC_OK);
                ctl.reset();
            }
            let (code, out) = step(&mut mem, r, theta);
            assert_eq!(code, FSIC_OK);
            let want = ctl.step(r, theta);
            assert!(
                same(&out, &want),
                "{q_mode:?} tick {k}: {out:?} vs {want:?}"
            );
            saturated += out.saturated;
        }
        assert!(saturated > 0, "{q_mode:?}: the clamp was never reached");
        // A byte copy of the memory is a controller that continues identically.
        let mut copy = Memory::new();
        copy.0 = mem.0;
        assert_eq!(step(&mut copy, 0.3, 0.2).1, step(&mut mem, 0.3, 0.2).1);
    }
}

#[test]
fn a_diverged_state_is_reported_with_its_outputs() {
    let mut mem = Memory::new();
    assert_eq!(init(&mut mem, &defaults()), FSIC_OK);
    assert_eq!(step(&mut mem, 0.0, 0.0).0, FSIC_OK);
    // An angle of 1e308 is finite, but its velocity estimate overflows.
    let (code, out) = step(&mut mem, 0.0, 1e308);
    assert_eq!(code, FSIC_E_DIVERGED);
    assert!(!out.d_hat.is_finite() || !out.tau.is_finite(), "{out:?}");
    // SAFETY: mem holds a controller.
    assert_eq!(unsafe { fsic_reset(mem.ptr()) }, FSIC_OK);
    assert_eq!(step(&mut mem, 0.0, 0.0).0, FSIC_OK);
}
