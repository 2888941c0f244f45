//! The plant as a co-simulation slave sees it: built from validated parameters, advanced by
//! whole communication steps with the inputs held, read through its outputs, and saved and
//! restored as a flat vector of reals.
//!
//! Every refusal (bad step size, non-finite input, too many substeps, wrong state vector)
//! happens before anything changes. A step whose state stops being finite keeps the last finite
//! substep and reports how far it got, so that the caller can report the last successful time.

use thiserror::Error;

use crate::adaptive::{AdaptiveAdvance, Work};
use crate::nonlinear::{flush, Advance, TwoInertia};
use crate::params::{ParamError, PlantModel, PlantParams};
use crate::rigid::Rigid;

/// Most substeps one step may take; a step needing more is refused. The adaptive integrator
/// also stops (as [`StepOutcome::Diverged`], at the time reached) after this many attempted
/// steps within one step, which no physical parameter set comes near.
pub const MAX_SUBSTEPS: u64 = 10_000_000;

/// Longest state vector of any model ([`Plant::state_len`] of the two-inertia model).
pub const MAX_STATE_LEN: usize = 6;

/// Plant outputs at the end of the last step (no direct feedthrough: none depends on the
/// inputs of the step to come).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantOutputs {
    /// Measured angle (rad): the motor encoder in link units, quantised to `2 pi/counts`
    /// (model 1); the joint angle (model 0).
    pub theta: f64,
    /// Motor-side velocity, rad/s (model 0: the joint velocity).
    pub omega: f64,
    /// Link angle, rad (model 0: equal to `theta`).
    pub theta_link: f64,
    /// Link velocity, rad/s (model 0: equal to `omega`).
    pub omega_link: f64,
    /// Belt torque `tau_s`, N m (model 0: 0, there is no belt).
    pub tau_belt: f64,
    /// Applied motor torque (N m): after current lag, saturation and droop (model 1); the
    /// command `tau` held over the last step (model 0). 0 before the first step.
    pub tau_motor: f64,
    /// Total friction torque (N m), viscous plus Stribeck on both sides (model 1); the viscous
    /// torque `B omega` (model 0), so that model 1 tends to model 0 in the rigid limit. Positive
    /// when it opposes positive motion.
    pub tau_friction: f64,
}

/// The steps one or more communication steps took ([`Plant::step_counted`]): the work of the
/// integrator as a count, which is the same on every run and every machine, where a timing
/// moves with the load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StepWork {
    /// Steps kept: the fixed-step RK4's substeps, the adaptive integrator's steps that passed
    /// the error test, the one exact step of model 0.
    pub accepted: u64,
    /// Steps of the adaptive integrator refused by the error test (or whose state was not
    /// finite) and taken again shorter.
    pub rejected: u64,
    /// Steps of the adaptive integrator that crossed a switch of the belt law and were taken
    /// again to just past it.
    pub cut: u64,
}

impl StepWork {
    /// Every step computed: accepted, rejected and cut.
    pub fn attempted(&self) -> u64 {
        self.accepted + self.rejected + self.cut
    }
}

impl std::ops::AddAssign for StepWork {
    fn add_assign(&mut self, other: Self) {
        self.accepted += other.accepted;
        self.rejected += other.rejected;
        self.cut += other.cut;
    }
}

/// How a step ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// The plant advanced by the whole step.
    Completed,
    /// The state stopped being finite inside the step. The plant stays at the last finite
    /// substep, `advanced` seconds after the start of the step (a whole number of substeps of
    /// the fixed-step RK4, the end of the last accepted step of the adaptive integrator;
    /// possibly 0).
    Diverged {
        /// Time actually integrated (s).
        advanced: f64,
    },
}

/// A step refused before any change to the plant.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StepError {
    /// The step size is zero, negative or not finite.
    #[error("step size h = {h} s is not a positive finite number")]
    InvalidStepSize {
        /// The step size given (s).
        h: f64,
    },
    /// An input is NaN or infinite.
    #[error("input {name} = {value} is not finite")]
    NonFiniteInput {
        /// FMU name of the input (`tau` or `tau_ext`).
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// The step would need more substeps than [`MAX_SUBSTEPS`].
    #[error("the step needs {needed} substeps, more than the limit of {limit}")]
    TooManySubsteps {
        /// Substeps the step would need (saturated at `u64::MAX`).
        needed: u64,
        /// The limit, [`MAX_SUBSTEPS`].
        limit: u64,
    },
}

/// A state vector refused by [`Plant::load_state`] or a buffer refused by
/// [`Plant::save_state`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StateError {
    /// The slice has the wrong length for this plant's model.
    #[error("plant state has {got} values, this model has {expected}")]
    Length {
        /// [`Plant::state_len`].
        expected: usize,
        /// Length of the slice given.
        got: usize,
    },
    /// A state value is NaN or infinite.
    #[error("plant state value {index} ({name}) = {value} is not finite")]
    NotFinite {
        /// Position in the state vector.
        index: usize,
        /// Name of the state at that position.
        name: &'static str,
        /// The value given.
        value: f64,
    },
}

// One per plant, built at instantiation and reset and never moved in the step: boxing the
// two-inertia model to even the variants out would only make reset allocate.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
enum Core {
    Rigid(Rigid),
    TwoInertia(TwoInertia),
}

impl Core {
    fn new(p: &PlantParams) -> Self {
        match p.model {
            PlantModel::RigidLinear => Self::Rigid(Rigid::new(p.j, p.b, p.theta0, p.omega0)),
            PlantModel::TwoInertia => Self::TwoInertia(TwoInertia::new(p)),
        }
    }
}

/// Names of the state values of the rigid model, in [`Plant::save_state`] order.
pub const RIGID_STATE_NAMES: [&str; 3] = ["theta", "omega", "tau_motor"];
/// Names of the state values of the two-inertia model, in [`Plant::save_state`] order
/// (`h_next`: the first step the adaptive integrator proposes for the next communication
/// step, s; a value not above 0 means none).
pub const TWO_INERTIA_STATE_NAMES: [&str; 6] = [
    "theta_m",
    "omega_m",
    "theta_link",
    "omega_link",
    "tau_i",
    "h_next",
];

/// The joint plant.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    params: PlantParams,
    core: Core,
}

impl Plant {
    /// Validates the parameters and builds the plant at its start state: model 0 at
    /// `(theta0, omega0)`; model 1 with the motor at `theta0`, the link at `theta0 - delta0`,
    /// both at `omega0`, and the current loop at rest (`tau_i = 0`).
    pub fn new(p: &PlantParams) -> Result<Self, ParamError> {
        p.validate()?;
        Ok(Self {
            params: *p,
            core: Core::new(p),
        })
    }

    /// The parameters the plant was built with.
    pub fn params(&self) -> &PlantParams {
        &self.params
    }

    /// Returns the plant to its start state.
    pub fn reset(&mut self) {
        self.core = Core::new(&self.params);
    }

    /// Largest substep the plant takes (s): in model 1 `min(h_max, 2.5/rate_bound)` with the
    /// fixed-step RK4 and the cap `0.95/spring` of the adaptive integrator, the stability bound
    /// of the belt's oscillation (see [`crate::Integrator::Adaptive`]); infinite in model 0
    /// (exact for any step).
    pub fn max_substep(&self) -> f64 {
        match &self.core {
            Core::Rigid(_) => f64::INFINITY,
            Core::TwoInertia(m) => m.adaptive.map_or(m.co.h_sub, |a| a.h_cap),
        }
    }

    /// Number of equal substeps a step of `h` seconds takes with the fixed-step RK4:
    /// `n = max(1, ceil(h/max_substep - 1e-9))` (the `1e-9` keeps the last bits of `h` from
    /// changing `n`); the same formula gives the least number of steps the adaptive
    /// integrator takes (it takes more near contacts and where the error test asks for it);
    /// always 1 in model 0. A step for which this exceeds [`MAX_SUBSTEPS`] is refused.
    pub fn substeps_for(&self, h: f64) -> Result<u64, StepError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(StepError::InvalidStepSize { h });
        }
        match &self.core {
            Core::Rigid(_) => Ok(1),
            Core::TwoInertia(_) => {
                let needed = (h / self.max_substep() - 1e-9).ceil().max(1.0);
                // `as` saturates, so an astronomically long step reports u64::MAX.
                if needed > MAX_SUBSTEPS as f64 {
                    Err(StepError::TooManySubsteps {
                        needed: needed as u64,
                        limit: MAX_SUBSTEPS,
                    })
                } else {
                    Ok(needed as u64)
                }
            }
        }
    }

    /// Advances the plant by `h` seconds with the command `tau` and the external link torque
    /// `tau_ext` held constant. Allocation-free.
    #[inline]
    pub fn step(&mut self, h: f64, tau: f64, tau_ext: f64) -> Result<StepOutcome, StepError> {
        self.step_counted(h, tau, tau_ext)
            .map(|(outcome, _)| outcome)
    }

    /// [`Plant::step`], with the steps it took (up to where it stopped when it diverged).
    pub fn step_counted(
        &mut self,
        h: f64,
        tau: f64,
        tau_ext: f64,
    ) -> Result<(StepOutcome, StepWork), StepError> {
        let n = self.substeps_for(h)?;
        for (name, value) in [("tau", tau), ("tau_ext", tau_ext)] {
            if !value.is_finite() {
                return Err(StepError::NonFiniteInput { name, value });
            }
        }
        match &mut self.core {
            Core::Rigid(r) => {
                let (theta, omega) = r.advance(h, tau + tau_ext);
                if theta.is_finite() && omega.is_finite() {
                    // Flushed as the two-inertia state is (see `FLUSH_BELOW`): a rigid loop at
                    // rest otherwise settles on subnormal numbers from about 245 s on.
                    r.theta = flush(theta);
                    r.omega = flush(omega);
                    r.tau_applied = tau;
                    let work = StepWork {
                        accepted: 1,
                        ..StepWork::default()
                    };
                    Ok((StepOutcome::Completed, work))
                } else {
                    Ok((StepOutcome::Diverged { advanced: 0.0 }, StepWork::default()))
                }
            }
            Core::TwoInertia(m) => {
                let mut work = StepWork::default();
                if let Some(adaptive) = m.adaptive {
                    let state = Work {
                        co: &m.co,
                        x: &mut m.x,
                        tau_i: &mut m.tau_i,
                        h_next: &mut m.h_next,
                        work: &mut work,
                    };
                    let outcome = match adaptive.advance(state, h, tau, tau_ext) {
                        AdaptiveAdvance::Completed => StepOutcome::Completed,
                        AdaptiveAdvance::Diverged { advanced } => {
                            StepOutcome::Diverged { advanced }
                        }
                    };
                    return Ok((outcome, work));
                }
                let hs = h / n as f64;
                Ok(match m.advance(n, hs, tau, tau_ext) {
                    Advance::Completed => {
                        work.accepted = n;
                        (StepOutcome::Completed, work)
                    }
                    Advance::Diverged { good } => {
                        work.accepted = good;
                        let advanced = good as f64 * hs;
                        (StepOutcome::Diverged { advanced }, work)
                    }
                })
            }
        }
    }

    /// The outputs at the current state.
    pub fn outputs(&self) -> PlantOutputs {
        match &self.core {
            Core::Rigid(r) => PlantOutputs {
                theta: r.theta,
                omega: r.omega,
                theta_link: r.theta,
                omega_link: r.omega,
                tau_belt: 0.0,
                tau_motor: r.tau_applied,
                tau_friction: r.viscous(),
            },
            Core::TwoInertia(m) => PlantOutputs {
                theta: m.co.quantise(m.x[0]),
                omega: m.x[1],
                theta_link: m.x[2],
                omega_link: m.x[3],
                tau_belt: m.tau_belt(),
                tau_motor: m.co.droop(m.tau_i),
                tau_friction: m.tau_friction(),
            },
        }
    }

    /// Length of the state vector: 3 in model 0 (`theta, omega, tau_motor`), 6 in model 1
    /// (`theta_m, omega_m, theta_link, omega_link, tau_i, h_next`, the last the first step the
    /// adaptive integrator proposes for the next communication step, 0 before the first step
    /// and under the fixed-step RK4). The outputs are functions of these values, so saving them saves the
    /// outputs too, and with `h_next` a restored plant continues bit-identically.
    pub fn state_len(&self) -> usize {
        self.state_names().len()
    }

    /// Names of the state values, in order.
    pub fn state_names(&self) -> &'static [&'static str] {
        match self.core {
            Core::Rigid(_) => &RIGID_STATE_NAMES,
            Core::TwoInertia(_) => &TWO_INERTIA_STATE_NAMES,
        }
    }

    /// Writes the state into `out`, which must be [`Plant::state_len`] long.
    pub fn save_state(&self, out: &mut [f64]) -> Result<(), StateError> {
        self.check_len(out.len())?;
        match &self.core {
            Core::Rigid(r) => out.copy_from_slice(&[r.theta, r.omega, r.tau_applied]),
            Core::TwoInertia(m) => {
                out[..4].copy_from_slice(&m.x);
                out[4] = m.tau_i;
                out[5] = m.h_next;
            }
        }
        Ok(())
    }

    /// Restores a state written by [`Plant::save_state`] of a plant with the same parameters;
    /// the plant then continues bit-identically. Refused (nothing changed) when the length is
    /// wrong or a value is not finite.
    pub fn load_state(&mut self, s: &[f64]) -> Result<(), StateError> {
        self.check_len(s.len())?;
        let names = self.state_names();
        if let Some((index, &value)) = s.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(StateError::NotFinite {
                index,
                name: names[index],
                value,
            });
        }
        match &mut self.core {
            Core::Rigid(r) => {
                r.theta = s[0];
                r.omega = s[1];
                r.tau_applied = s[2];
            }
            Core::TwoInertia(m) => {
                m.x.copy_from_slice(&s[..4]);
                m.tau_i = s[4];
                m.h_next = s[5];
            }
        }
        Ok(())
    }

    fn check_len(&self, got: usize) -> Result<(), StateError> {
        let expected = self.state_len();
        if got == expected {
            Ok(())
        } else {
            Err(StateError::Length { expected, got })
        }
    }
}
