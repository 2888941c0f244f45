//! The closed loop of the two maths crates called in process, with no FMI at all: the reference
//! the co-simulated loop must equal bit for bit (`tests/tests/closed_loop.rs`), and the floor a
//! master's cost is measured against (the "maths in process" row of `cargo xtask bench`).
//!
//! Why a crate of its own: it is neither maths of one side (the controller crate knows no plant,
//! the plant crate no controller) nor a test (the bench runs it as a measurement), and both the
//! workspace tests and xtask use it without depending on each other.
//!
//! The loop makes the same calls, in the same order, as a fixed-step master makes through FMI.
//!
//! With `t_k = t_0 + k H` (an integer step counter, never a running sum):
//!
//! - before the first step the controller's `theta` input is the plant's initial output
//!   (the initial exchange in initialisation mode);
//! - Gauss-Seidel, controller first: `tau_k = C(theta_ref(t_k), theta_k)`, then the plant
//!   steps over `[t_k, t_k + H]` with `tau_k` and `tau_ext(t_k)` held;
//! - Jacobi: both sample the other's output at `t_k` (the plant gets `tau_{k-1}`), then both
//!   step.
//!
//! `theta` and `tau` are recorded after every step, as a master records at `t_{k+1}`.

#![forbid(unsafe_code)]

use fsic::{Controller, ControllerParams};
use joint::{Plant, PlantParams, StepOutcome};

/// The master algorithm the direct loop follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algorithm {
    /// Controller first, the plant sees the new command.
    GaussSeidel,
    /// Both step on the outputs of `t_k`.
    Jacobi,
}

/// The stimuli, as the harness evaluates them: `theta_ref` a step, `tau_ext` a sine
/// `offset + amplitude sin(2 pi f (t - start) + phase)` from `start = 0`, offset 0, phase 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excitation {
    /// Step of the reference, rad.
    pub ref_step: f64,
    /// Time of that step, s (a communication point of the grid).
    pub ref_step_time: f64,
    /// Amplitude of the external torque, N m.
    pub push_amplitude: f64,
    /// Its frequency, Hz.
    pub push_frequency: f64,
}

impl Excitation {
    /// `theta_ref(t)`: the harness's step, switching when `t` reaches the step time.
    pub fn theta_ref(&self, t: f64) -> f64 {
        let reached = t >= self.ref_step_time
            || (t - self.ref_step_time).abs() <= 1e-9 * t.abs().max(self.ref_step_time.abs());
        if reached {
            self.ref_step
        } else {
            0.0
        }
    }

    /// `tau_ext(t)`.
    pub fn tau_ext(&self, t: f64) -> f64 {
        let (offset, phase, start) = (0.0, 0.0, 0.0);
        offset
            + self.push_amplitude
                * (2.0 * std::f64::consts::PI * self.push_frequency * (t - start) + phase).sin()
    }
}

/// One recorded step: the values at `t_{k+1}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub theta: f64,
    pub tau: f64,
}

/// Why the loop could not run.
#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    #[error("controller: {0}")]
    Controller(#[from] fsic::ParamError),
    #[error("plant: {0}")]
    Plant(#[from] joint::ParamError),
    #[error("plant step at t = {t}: {message}")]
    Step { t: f64, message: String },
}

/// Run `steps` steps of `h` from `t0`, recording into `out` (cleared first, so that a
/// caller measuring cost can reuse one allocation).
#[allow(clippy::too_many_arguments)]
pub fn run_into(
    controller: &ControllerParams,
    plant: &PlantParams,
    algorithm: Algorithm,
    excitation: &Excitation,
    t0: f64,
    h: f64,
    steps: u64,
    out: &mut Vec<Sample>,
) -> Result<(), LoopError> {
    let mut ctl = Controller::new(controller)?;
    let mut joint = Plant::new(plant)?;
    out.clear();
    for k in 0..steps {
        let t = t0 + k as f64 * h;
        let theta_ref = excitation.theta_ref(t);
        let tau_ext = excitation.tau_ext(t);
        let theta = joint.outputs().theta;
        let tau = match algorithm {
            Algorithm::GaussSeidel => ctl.step(theta_ref, theta).tau,
            Algorithm::Jacobi => {
                let held = ctl.output().tau;
                ctl.step(theta_ref, theta);
                held
            }
        };
        match joint.step(h, tau, tau_ext) {
            Ok(StepOutcome::Completed) => {}
            Ok(StepOutcome::Diverged { .. }) => {
                return Err(LoopError::Step {
                    t,
                    message: "the plant state stopped being finite".into(),
                })
            }
            Err(e) => {
                return Err(LoopError::Step {
                    t,
                    message: e.to_string(),
                })
            }
        }
        out.push(Sample {
            theta: joint.outputs().theta,
            tau: ctl.output().tau,
        });
    }
    Ok(())
}
