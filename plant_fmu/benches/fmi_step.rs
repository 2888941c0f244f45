//! Cost of one 1 ms communication step of the plant through its exported C functions, in
//! process: fmi2SetReal of both inputs, fmi2DoStep, fmi2GetReal of every output, printed as a
//! table. The cost of the dynamics alone is the `step` bench of crate `joint`.
//!
//! Two workloads:
//! - the chirp of the accuracy test (`tau = 0.5 sin(2 pi (0.2 t + 0.8 t^2))` N m, a 0.3 N m
//!   `tau_ext` pulse from 1.0 to 1.3 s), 3 s;
//! - the closed-loop compliance run of FSIC at 0.4 Hz (`scenarios/compliance.toml` with
//!   `model = 1`: `theta_ref = 0`, `tau_ext = 0.5 sin(2 pi 0.4 t)` N m, Gauss-Seidel with the
//!   controller first), 20 s; the controller runs in process (crate `fsic`: a second FMU
//!   cannot be linked into this binary) and only the plant's three calls are timed.
//!
//! CPU time of this thread (`CLOCK_THREAD_CPUTIME_ID`), which time spent by other processes
//! on a loaded machine does not inflate. Each step is timed on its own [`REPEATS`] times from
//! the same FMU state (fmi2GetFMUstate before it, fmi2SetFMUstate before each repeat, both
//! outside the timing) and its least time kept, so that an interrupt or a preemption inside one
//! timing does not pass for the cost of a step. The table gives the mean of these per-step
//! times, the worst of them (the worst single step) and where it happened. Each timing
//! includes two clock reads (about 2 x 25 ns).

use std::f64::consts::PI;
use std::hint::black_box;

use fmi_export::fmi2::types::{Status, FMI2_CO_SIMULATION};
use fsic::{Controller, ControllerParams, QMode};
use joint_plant::fmi2_exports::*;
use joint_plant::fmu::vr;
use joint_plant::JointPlantFmu;

const H: f64 = 1e-3;
/// Timings of each step, from the same state; the least is kept.
const REPEATS: usize = 5;

/// CPU time of this thread, ns.
fn cpu_ns() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec to write into.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 * 1e9 + ts.tv_nsec as f64
}

/// The value reference of a parameter, by its FMI name.
fn pvr(name: &str) -> u32 {
    fmi_export::variable::value_reference(&joint_plant::fmu::VARIABLES, name).expect("declared")
}

const OUTPUTS: [u32; 7] = [
    vr::THETA.get(),
    vr::OMEGA.get(),
    vr::THETA_LINK.get(),
    vr::OMEGA_LINK.get(),
    vr::TAU_BELT.get(),
    vr::TAU_MOTOR.get(),
    vr::TAU_FRICTION.get(),
];

/// The plant in process through its C functions.
struct Instance(fmi_export::fmi2::types::Fmi2Component);

impl Instance {
    fn new(model: i32, integrator: i32) -> Self {
        let guid = std::ffi::CString::new(
            fmi_export::fmi2::describe::<JointPlantFmu>(None)
                .unwrap()
                .guid,
        )
        .unwrap();
        // SAFETY: valid strings and callbacks, arrays of the lengths passed.
        unsafe {
            let c = fmi2Instantiate(
                c"bench".as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                std::ptr::null(),
                &fmi_import::ffi::silent_callbacks(),
                0,
                0,
            );
            assert!(!c.is_null());
            let ints = [pvr("model"), pvr("integrator")];
            assert_eq!(
                fmi2SetInteger(c, ints.as_ptr(), 2, [model, integrator].as_ptr()),
                Status::Ok
            );
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
            assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
            assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
            Self(c)
        }
    }

    /// Saves the FMU state into `state` (allocated on the first call, updated after).
    fn save(&self, state: &mut fmi_export::fmi2::types::Fmi2FmuState) {
        // SAFETY: a live instance; `state` is null or a state of this instance.
        unsafe { assert_eq!(fmi2GetFMUstate(self.0, state), Status::Ok) }
    }

    fn restore(&mut self, state: fmi_export::fmi2::types::Fmi2FmuState) {
        // SAFETY: a live instance and a state it saved.
        unsafe { assert_eq!(fmi2SetFMUstate(self.0, state), Status::Ok) }
    }

    fn free(&mut self, state: &mut fmi_export::fmi2::types::Fmi2FmuState) {
        // SAFETY: a live instance and a state it saved, not used after this.
        unsafe { assert_eq!(fmi2FreeFMUstate(self.0, state), Status::Ok) }
    }

    /// fmi2SetReal of both inputs, fmi2DoStep, fmi2GetReal of every output.
    fn step(&mut self, t: f64, tau: f64, tau_ext: f64, out: &mut [f64; 7]) {
        let inputs = [vr::TAU.get(), vr::TAU_EXT.get()];
        // SAFETY: a live instance; arrays of the lengths passed.
        unsafe {
            fmi2SetReal(self.0, inputs.as_ptr(), 2, [tau, tau_ext].as_ptr());
            assert_eq!(fmi2DoStep(self.0, t, black_box(H), 1), Status::Ok);
            fmi2GetReal(self.0, OUTPUTS.as_ptr(), 7, out.as_mut_ptr());
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: the instance is live and not used after this.
        unsafe { fmi2FreeInstance(self.0) }
    }
}

#[derive(Clone, Copy)]
enum Workload {
    Chirp,
    Fsic04,
}

impl Workload {
    fn steps(self) -> u64 {
        match self {
            Self::Chirp => 3000,
            Self::Fsic04 => 20_000,
        }
    }
}

/// Mean CPU time per step (ns), the worst single step (ns) and its time (s).
fn run(workload: Workload, model: i32, integrator: i32) -> (f64, f64, f64) {
    let mut plant = Instance::new(model, integrator);
    let mut ctl = Controller::new(&ControllerParams {
        q_mode: QMode::ImpedanceShaping,
        ..ControllerParams::default()
    })
    .expect("default controller");
    let mut out = [0.0; 7];
    // The outputs after initialisation: theta0 = 0.
    let mut theta = 0.0;
    let (mut total, mut worst, mut worst_t) = (0.0f64, 0.0f64, 0.0f64);
    let mut state = std::ptr::null_mut();
    for k in 0..workload.steps() {
        let t = k as f64 * H;
        let (tau, tau_ext) = match workload {
            Workload::Chirp => (
                0.5 * (2.0 * PI * (0.2 * t + 0.8 * t * t)).sin(),
                if (1000..1300).contains(&k) { 0.3 } else { 0.0 },
            ),
            Workload::Fsic04 => (ctl.step(0.0, theta).tau, 0.5 * (2.0 * PI * 0.4 * t).sin()),
        };
        plant.save(&mut state);
        let mut spent = f64::INFINITY;
        for repeat in 0..REPEATS {
            if repeat > 0 {
                plant.restore(state);
            }
            let start = cpu_ns();
            plant.step(t, tau, tau_ext, &mut out);
            spent = spent.min(cpu_ns() - start);
        }
        total += spent;
        if spent > worst {
            (worst, worst_t) = (spent, t);
        }
        theta = black_box(out)[0];
    }
    plant.free(&mut state);
    (total / workload.steps() as f64, worst, worst_t)
}

fn main() {
    println!(
        "one 1 ms step through the C functions (fmi2SetReal + fmi2DoStep + fmi2GetReal), CPU \
         time of this thread, each step the least of {REPEATS} timings from the same state"
    );
    println!(
        "{:<38} {:<22} {:>10} {:>11} {:>8}",
        "configuration", "workload", "mean [us]", "worst [us]", "at [s]"
    );
    for (name, model, integrator) in [
        ("model 0 (rigid, exact)", 0, 1),
        ("model 1, fixed-step RK4 (h_max 10 us)", 1, 0),
        ("model 1, adaptive (default)", 1, 1),
    ] {
        for (label, workload) in [
            ("chirp, 3 s", Workload::Chirp),
            ("FSIC 0.4 Hz loop, 20 s", Workload::Fsic04),
        ] {
            let (mean, worst, at) = run(workload, model, integrator);
            println!(
                "{name:<38} {label:<22} {:>10.2} {:>11.2} {at:>8.3}",
                mean / 1e3,
                worst / 1e3
            );
        }
    }
}
