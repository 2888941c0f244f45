//! The FSIC control law at one sample period: TDOF control (PD feedback and feedforward) with a
//! disturbance observer whose Q filter selects the behaviour (none, conventional, impedance
//! shaping, FSPAC).
//!
//! The law, one tick at `t_k` with the samples `theta_ref_k`, `theta_k`:
//!
//! ```text
//! omega_hat_k = V[(theta_k - theta_{k-1})/Ts]            V = 1/(tau_v s + 1) by Tustin, or 1
//! d_hat_k     = G_y[omega_hat]_k - Q[u_sat]_k            G_y = Q (J_n s + B_n) by Tustin,
//!                                                        Q by ZOH, fed u_sat up to k-1
//! e_k         = theta_ref_k - theta_k
//! u_fb_k      = K_p e_k + K_d (e_k - e_{k-1})/Ts
//! u_ff_k      = F[theta_ref]_k                           F = (J_n s^2 + B_n s)/(tau_f s + 1)^2
//!                                                        by Tustin; 0 when feedforward is off
//! u_k         = u_fb_k + u_ff_k - d_hat_k,  tau_k = u_sat_k = clamp(u_k, -tau_max, tau_max)
//! ```
//!
//! `Q` is strictly proper and discretised by ZOH, so its output at tick `k` depends on the applied
//! torque up to `k - 1` only and the observer has no algebraic loop; `G_y` is biproper and acts on
//! the velocity estimate, which is what makes `Q P_n^-1` realisable from an angle measurement.
//!
//! Why the code is shaped this way: a controller inside an FMU is stepped and retuned from a
//! real-time loop, so [`Controller::step`] and [`Controller::retune`] only do fixed-size
//! arithmetic on the [`crate::lti`] filters (no allocation), and every filter is built by one
//! function ([`ControllerParams::discrete_filters`]) that the analysis reuses, so that what is
//! analysed is what runs.
//!
//! Bumpless start: at the first tick `theta_{-1} = theta_0` and `e_{-1} = e_0`, and each filter
//! starts in the steady state of its first input: `V` and `G_y` of the zero first velocity, `F` of
//! `theta_ref_0` (so `u_ff_0 = F(1) theta_ref_0 = 0`), and `Q` of the torque applied before the
//! first tick, which is the output `tau = 0` the controller shows before it is stepped.
//!
//! Retuning re-seats only the filters whose discrete coefficients changed, each so that its output
//! continues from its current value ([`crate::lti::DiscreteFilter::reseat_from`]): the new filter
//! takes over the input's level, slope and curvature (the forced state of the quadratic through
//! its last three inputs) and as much of the old filter's memory of earlier inputs as its own
//! dynamics can reproduce, with its next output equal to the old one's. The quadratic matters for
//! `F`, a double differentiator with a direct gain of about 660 N m/rad: seated in the steady
//! state of its last input it would take the next increment of a moving reference for a step and
//! kick by up to a newton-metre. Filters whose coefficients did not change keep their state bit for
//! bit, so a change of `K_p` moves the next command by exactly `delta K_p e`, and a changed time
//! constant of the strictly proper `Q` moves nothing at all at the next tick.

use crate::lti::{
    DiscreteFilter, Discretisation, LtiError, StateVector, TransferFunction, MAX_ORDER,
};
use core::f64::consts::PI;
pub use param_table::vocabulary::{QMode, QModeError};
use param_table::{ParamSet, Range, RangeError};
use thiserror::Error;

/// A refused parameter set; `name` is the parameter's FMI name.
#[derive(Debug, Error, Clone, Copy, PartialEq)]
pub enum ParamError {
    /// Outside its declared range, or not finite ([`ControllerParams`]'s table says which).
    #[error(transparent)]
    Range(#[from] RangeError),
    /// `q_mode` or `Ts` differ from the running controller's (they fix the filter structure).
    #[error("parameter {name} is fixed once the controller exists (it is {old}, {new} was asked)")]
    Fixed {
        /// FMI name.
        name: &'static str,
        /// The running value.
        old: f64,
        /// The value asked for.
        new: f64,
    },
    /// The values are individually valid but give a filter that cannot be realised at `Ts`
    /// (time constants so extreme that the discretisation overflows or loses an order).
    #[error("the {filter} filter cannot be built from these parameters: {source}")]
    Filter {
        /// Which filter: `"velocity"`, `"G_y"`, `"Q"` or `"F"`.
        filter: &'static str,
        /// Why.
        source: LtiError,
    },
    /// A filter lost an order because a leading coefficient underflowed to zero.
    #[error(
        "the {filter} filter has order {found}, {expected} expected (a time constant underflowed)"
    )]
    Order {
        /// Which filter.
        filter: &'static str,
        /// Order the structure needs.
        expected: usize,
        /// Order found.
        found: usize,
    },
}

impl ParamError {
    /// The FMI name of the parameter at fault, where one parameter is.
    pub fn parameter(&self) -> Option<&'static str> {
        match self {
            ParamError::Range(e) => Some(e.name),
            ParamError::Fixed { name, .. } => Some(name),
            ParamError::Filter { .. } | ParamError::Order { .. } => None,
        }
    }
}

/// A refused saved state.
#[derive(Debug, Error, Clone, Copy, PartialEq)]
pub enum StateError {
    /// Wrong number of words.
    #[error("controller state has {found} words, {expected} expected")]
    Length {
        /// [`Controller::STATE_LEN`].
        expected: usize,
        /// Words given.
        found: usize,
    },
    /// A word is NaN or infinite.
    #[error("controller state word {index} is not finite ({value})")]
    NonFinite {
        /// Position.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A Boolean word is neither 0 nor 1.
    #[error("controller state word {index} is a flag and must be 0 or 1, not {value}")]
    Flag {
        /// Position.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A word of an unused filter state is not zero: the state belongs to other filter orders
    /// (another `q_mode` or velocity filter setting).
    #[error("controller state word {index} belongs to an unused filter state and must be 0, not {value}")]
    UnusedState {
        /// Position.
        index: usize,
        /// The value.
        value: f64,
    },
}

/// The paper's `tau_q = 1/(2 pi 3)` s, also the default of both FSPAC filters.
const TAU_Q: f64 = 1.0 / (2.0 * PI * 3.0);
/// The paper's nominal inertia `J_n` (kg m^2), also the default FSPAC model inertia `M`.
const JN: f64 = 0.00892;
/// The paper's nominal viscous friction `B_n` (N m s/rad), also the default FSPAC `D`.
const BN: f64 = 0.0625;

param_table::params! {
    /// Parameters of the controller, one line each: field, kind, default, FMI name, unit,
    /// range, tunable or fixed, documentation. The defaults are the paper's values (`J_n`,
    /// `B_n`, `K_p`, `K_d`, `tau_q`, `tau_u`, `tau_l`) and, where it is silent, the
    /// specification's choices: FSPAC `tau_qi = tau_qo = tau_q`, `M = J_n`, `D = B_n`,
    /// `A = 2 B_n`; `tau_f = 1/(2 pi 50)`, `tau_v = 0` (off), `tau_max = 44.6`, `Ts = 1 ms`,
    /// FSIC with feedforward. The FMU's parameters and their start values come from this table.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct ControllerParams {
        jn: real = JN, "Jn", "kg.m2", Range::POSITIVE, tunable,
            "Nominal inertia J_n of P_n = 1/(J_n s^2 + B_n s)";
        bn: real = BN, "Bn", "N.m.s/rad", Range::NON_NEGATIVE, tunable,
            "Nominal viscous friction B_n";
        kp: real = 3.0, "Kp", "N.m/rad", Range::NON_NEGATIVE, tunable,
            "Proportional gain of C(s) = Kp + Kd s";
        kd: real = 1.0, "Kd", "N.m.s/rad", Range::NON_NEGATIVE, tunable,
            "Derivative gain of C(s) = Kp + Kd s";
        q_mode: mode(QMode) = QMode::ImpedanceShaping, "q_mode", "", Range::between(0, 3), fixed,
            "Q filter of the disturbance observer: 0 = none (PD only), 1 = conventional DOB 1/(tau_q s + 1), 2 = FSIC impedance shaping (-tau_u s + 1)/((tau_l s + 1)(tau_q s + 1)), 3 = FSPAC Q_i - A Q_o P_M";
        tau_q: real = TAU_Q, "tau_q", "s", Range::POSITIVE, tunable,
            "Cut-off time constant of the conventional and impedance-shaping Q (paper: 1/(2 pi 3))";
        tau_u: real = 1.0 / (2.0 * PI * 0.5), "tau_u", "s", Range::POSITIVE, tunable,
            "Right-half-plane zero 1/tau_u of the impedance-shaping Q (paper: 1/(2 pi 0.5))";
        tau_l: real = 1.0 / (2.0 * PI * 0.7), "tau_l", "s", Range::POSITIVE, tunable,
            "Lag 1/tau_l of the impedance-shaping Q (paper: 1/(2 pi 0.7)); tau_l = tau_u is all-pass";
        tau_qi: real = TAU_Q, "tau_qi", "s", Range::POSITIVE, tunable,
            "FSPAC inner Q_i = 1/(tau_qi s + 1)";
        tau_qo: real = TAU_Q, "tau_qo", "s", Range::POSITIVE, tunable,
            "FSPAC outer Q_o = 1/(tau_qo s + 1)";
        fspac_a: real = 2.0 * BN, "fspac_A", "N.m.s/rad", Range::ANY, tunable,
            "FSPAC assist gain A in Q = Q_i - A Q_o P_M";
        fspac_m: real = JN, "fspac_M", "kg.m2", Range::POSITIVE, tunable,
            "FSPAC model inertia M of P_M = 1/(M s + D)";
        // P_M = 1/(M s + D) needs D > 0 for a finite DC gain: with D = 0 the equivalent Q
        // integrates and the observer has no steady state to start from.
        fspac_d: real = BN, "fspac_D", "N.m.s/rad", Range::POSITIVE, tunable,
            "FSPAC model damping D of P_M = 1/(M s + D)";
        feedforward: boolean = true, "feedforward", "", (), tunable,
            "Add the feedforward F[theta_ref] to the command";
        tau_f: real = 1.0 / (2.0 * PI * 50.0), "tau_f", "s", Range::POSITIVE, tunable,
            "Time constant of the feedforward filter (1/(2 pi 50) s)";
        tau_v: real = 0.0, "tau_v", "s", Range::NON_NEGATIVE, tunable,
            "Time constant of the velocity low-pass (0 = off)";
        tau_max: real = 44.6, "tau_max", "N.m", Range::POSITIVE, tunable, "Command saturation";
        ts: real = 1e-3, "Ts", "s", Range::POSITIVE, fixed,
            "Sample period; the communication step must equal it";
    }
}

impl ControllerParams {
    /// The defaults (see the type's documentation).
    pub const DEFAULT: ControllerParams = <ControllerParams as ParamSet>::DEFAULT;
}

impl Default for ControllerParams {
    /// [`ControllerParams::DEFAULT`].
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The continuous filters of the law (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterDesign {
    /// Velocity low-pass `V(s)`, `1` when `tau_v = 0`.
    pub velocity: TransferFunction,
    /// `G_y(s) = Q(s) (J_n s + B_n)`.
    pub g_y: TransferFunction,
    /// `Q(s)` (zero for [`QMode::None`]).
    pub q: TransferFunction,
    /// Feedforward `F(s)`.
    pub f: TransferFunction,
}

/// The discrete filters of the law at `Ts`: `V`, `G_y`, `F` by Tustin, `Q` by ZOH.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteFilters {
    /// Velocity low-pass (order 0 when off).
    pub velocity: DiscreteFilter,
    /// Observer on the velocity estimate.
    pub g_y: DiscreteFilter,
    /// Q filter on the applied torque, strictly proper.
    pub q: DiscreteFilter,
    /// Feedforward on the reference.
    pub f: DiscreteFilter,
}

impl ControllerParams {
    /// Checks every parameter by itself against its declared range ([`ParamSet::TABLE`]):
    /// finite; `Jn`, time constants (except `tau_v`), `fspac_M`, `fspac_D`, `tau_max`, `Ts`
    /// positive; `Bn`, `Kp`, `Kd`, `tau_v` not negative (`tau_v = 0` switches the velocity
    /// low-pass off); `fspac_A` any finite value.
    pub fn validate(&self) -> Result<(), ParamError> {
        Ok(param_table::check(self)?)
    }

    /// `Q(s)` of the observer for `q_mode` (zero for [`QMode::None`]).
    fn q_tf(&self) -> Result<TransferFunction, LtiError> {
        match self.q_mode {
            QMode::None => TransferFunction::gain(0.0),
            QMode::Conventional => TransferFunction::lag(self.tau_q),
            QMode::ImpedanceShaping => {
                let lead = TransferFunction::new(&[1.0, -self.tau_u], &[1.0, self.tau_l])?;
                lead.mul(&TransferFunction::lag(self.tau_q)?)
            }
            QMode::Fspac => {
                let q_i = TransferFunction::lag(self.tau_qi)?;
                let q_o = TransferFunction::lag(self.tau_qo)?;
                let p_m = TransferFunction::new(&[1.0], &[self.fspac_d, self.fspac_m])?;
                q_i.sub(&q_o.mul(&p_m)?.scale(self.fspac_a))
            }
        }
    }

    /// The continuous filters; `FSPAC`'s `Q = Q_i - A Q_o P_M` is kept third order over the
    /// common denominator `(tau_qi s + 1)(tau_qo s + 1)(M s + D)` (no cancellation, so that its
    /// order does not depend on the values).
    pub fn design(&self) -> Result<FilterDesign, ParamError> {
        self.validate()?;
        let lti =
            |filter: &'static str| move |source: LtiError| ParamError::Filter { filter, source };
        let velocity = if self.tau_v == 0.0 {
            TransferFunction::gain(1.0)
        } else {
            TransferFunction::lag(self.tau_v)
        }
        .map_err(lti("velocity"))?;
        let q = self.q_tf().map_err(lti("Q"))?;
        let g_y = q.mul_poly(&[self.bn, self.jn]).map_err(lti("G_y"))?;
        let f = TransferFunction::new(
            &[0.0, self.bn, self.jn],
            &[1.0, 2.0 * self.tau_f, self.tau_f * self.tau_f],
        )
        .map_err(lti("F"))?;
        Ok(FilterDesign {
            velocity,
            g_y,
            q,
            f,
        })
    }

    /// The discrete filters at `Ts`, checked for the orders the structure needs. With its
    /// denominator of full order, every `Q` here has a numerator of lower degree, so the ZOH `Q`
    /// has no direct feedthrough and the observer no algebraic loop.
    pub fn discrete_filters(&self) -> Result<DiscreteFilters, ParamError> {
        let design = self.design()?;
        let tustin = Discretisation::Tustin { prewarp: None };
        let build = |filter: &'static str, tf: &TransferFunction, method, expected: usize| {
            let d = DiscreteFilter::from_tf(tf, method, self.ts)
                .map_err(|source| ParamError::Filter { filter, source })?;
            if d.order() != expected {
                return Err(ParamError::Order {
                    filter,
                    expected,
                    found: d.order(),
                });
            }
            if !d.has_steady_state() {
                return Err(ParamError::Filter {
                    filter,
                    source: LtiError::NonFiniteResult("steady state"),
                });
            }
            Ok(d)
        };
        let q_order = match self.q_mode {
            QMode::None => 0,
            QMode::Conventional => 1,
            QMode::ImpedanceShaping => 2,
            QMode::Fspac => 3,
        };
        let velocity = build(
            "velocity",
            &design.velocity,
            tustin,
            usize::from(self.tau_v > 0.0),
        )?;
        let g_y = build("G_y", &design.g_y, tustin, q_order)?;
        let q = build("Q", &design.q, Discretisation::Zoh, q_order)?;
        let f = build("F", &design.f, tustin, 2)?;
        Ok(DiscreteFilters {
            velocity,
            g_y,
            q,
            f,
        })
    }
}

/// A parameter set that passed every check, with the discrete filters it defines: what a
/// model builds once at initialisation and at each retune, then applies without checking or
/// building anything again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prepared {
    params: ControllerParams,
    filters: DiscreteFilters,
}

impl Prepared {
    /// The parameters.
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }
}

impl ControllerParams {
    /// Validate and build the discrete filters, once.
    pub fn prepare(&self) -> Result<Prepared, ParamError> {
        Ok(Prepared {
            params: *self,
            filters: self.discrete_filters()?,
        })
    }
}

/// The controller's outputs after a tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControllerOutput {
    /// `tau` (N m), the command `u_sat_k`.
    pub tau: f64,
    /// `d_hat` (N m), estimated external torque.
    pub d_hat: f64,
    /// `omega_hat` (rad/s), velocity estimate.
    pub omega_hat: f64,
    /// `error` (rad), `theta_ref - theta`.
    pub error: f64,
    /// `u_fb` (N m), PD feedback.
    pub u_fb: f64,
    /// `u_ff` (N m), feedforward (0 when off).
    pub u_ff: f64,
    /// `saturated`, `u_k != u_sat_k`.
    pub saturated: bool,
}

/// The FSIC controller with its state; see the module documentation for the law.
#[derive(Debug, Clone)]
pub struct Controller {
    params: ControllerParams,
    filters: DiscreteFilters,
    started: bool,
    theta_prev: f64,
    e_prev: f64,
    /// The last three inputs `[u_k, u_{k-1}, u_{k-2}]` of each filter, in the order velocity,
    /// `G_y`, `Q`, `F`, for re-seating on a retune.
    history: [[f64; 3]; N_FILTERS],
    out: ControllerOutput,
}

/// Filter indices (state layout and input histories).
const VELOCITY: usize = 0;
const G_Y: usize = 1;
const Q: usize = 2;
const F: usize = 3;
const N_FILTERS: usize = 4;

// Layout of the saved state words.
const W_STARTED: usize = 0;
const W_THETA_PREV: usize = 1;
const W_E_PREV: usize = 2;
const W_HISTORY: usize = 3;
const W_OUT: usize = W_HISTORY + 3 * N_FILTERS;
const N_OUT: usize = 7;
const W_SATURATED: usize = W_OUT + 6;
const W_FILTERS: usize = W_OUT + N_OUT;

fn push(history: &mut [f64; 3], u: f64) {
    *history = [u, history[0], history[1]];
}

impl Controller {
    /// Number of `f64` words of [`Controller::save_state`]: the first-tick flag, the previous
    /// samples, the three last inputs of each filter, the outputs and `MAX_ORDER` states for
    /// each of the four filters.
    pub const STATE_LEN: usize = W_FILTERS + N_FILTERS * MAX_ORDER;

    /// A controller before its first tick (`tau = 0`).
    pub fn new(p: &ControllerParams) -> Result<Self, ParamError> {
        Ok(Self::from_prepared(p.prepare()?))
    }

    /// A controller before its first tick from a prepared parameter set: nothing is checked or
    /// built again.
    pub fn from_prepared(prepared: Prepared) -> Self {
        let Prepared { params, filters } = prepared;
        Controller {
            params,
            filters,
            started: false,
            theta_prev: 0.0,
            e_prev: 0.0,
            history: [[0.0; 3]; N_FILTERS],
            out: ControllerOutput::default(),
        }
    }

    /// The parameters in force.
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// The discrete filters in force (with their states).
    pub fn filters(&self) -> &DiscreteFilters {
        &self.filters
    }

    /// `true` once the first tick has run.
    pub fn started(&self) -> bool {
        self.started
    }

    /// Changes the tunable parameters between two ticks without allocating. `q_mode` and `Ts`
    /// must stay as they are. A filter whose coefficients do not change keeps its state bit for
    /// bit; one whose coefficients change takes over by [`DiscreteFilter::reseat_from`] so that its
    /// output continues (module documentation). On error nothing changes.
    pub fn retune(&mut self, p: &ControllerParams) -> Result<(), ParamError> {
        let prepared = self.prepare_retune(p)?;
        self.apply_retune(prepared);
        Ok(())
    }

    /// The checking half of [`Controller::retune`]: validate `p`, refuse a change of `q_mode`
    /// or `Ts`, and build the new filters. Changes nothing.
    pub fn prepare_retune(&self, p: &ControllerParams) -> Result<Prepared, ParamError> {
        p.validate()?;
        if p.q_mode != self.params.q_mode {
            return Err(ParamError::Fixed {
                name: "q_mode",
                old: f64::from(i32::from(self.params.q_mode)),
                new: f64::from(i32::from(p.q_mode)),
            });
        }
        if p.ts != self.params.ts {
            return Err(ParamError::Fixed {
                name: "Ts",
                old: self.params.ts,
                new: p.ts,
            });
        }
        p.prepare()
    }

    /// The applying half of [`Controller::retune`]: take over the prepared filters, re-seating
    /// those whose coefficients changed. Cannot fail and does not allocate.
    pub fn apply_retune(&mut self, prepared: Prepared) {
        let Prepared {
            params: p,
            filters: mut new,
        } = prepared;
        if self.started {
            let old = &self.filters;
            let pairs: [(&mut DiscreteFilter, &DiscreteFilter); N_FILTERS] = [
                (&mut new.velocity, &old.velocity),
                (&mut new.g_y, &old.g_y),
                (&mut new.q, &old.q),
                (&mut new.f, &old.f),
            ];
            for ((n, o), history) in pairs.into_iter().zip(&self.history) {
                if n.same_coefficients(o) {
                    n.set_state(o.state());
                } else {
                    n.reseat_from(o, history);
                }
            }
        }
        self.filters = new;
        self.params = p;
    }

    /// One tick of the law at the samples `theta_ref_k`, `theta_k`; returns (and keeps) the
    /// outputs. Non-finite inputs propagate into the outputs and the state.
    pub fn step(&mut self, theta_ref: f64, theta: f64) -> ControllerOutput {
        let p = &self.params;
        let f = &mut self.filters;
        let e = theta_ref - theta;
        if !self.started {
            self.theta_prev = theta;
            self.e_prev = e;
        }
        let omega_raw = (theta - self.theta_prev) / p.ts;
        if !self.started {
            // Bumpless start: each filter in the steady state of its first input (a constant
            // history); Q in that of the torque applied before the first tick, tau = 0.
            let omega_hat = f.velocity.output(omega_raw);
            self.history = [[omega_raw; 3], [omega_hat; 3], [0.0; 3], [theta_ref; 3]];
            f.velocity.seat_steady(omega_raw);
            f.g_y.seat_steady(omega_hat);
            f.f.seat_steady(theta_ref);
            f.q.seat_steady(0.0);
            self.started = true;
        }
        let omega_hat = f.velocity.step(omega_raw);
        // Q is strictly proper: its output is C x_k, made of u_sat up to k-1.
        let d_hat = f.g_y.step(omega_hat) - f.q.output(0.0);
        let u_fb = p.kp * e + p.kd * (e - self.e_prev) / p.ts;
        let ff = f.f.step(theta_ref);
        let u_ff = if p.feedforward { ff } else { 0.0 };
        let u = u_fb + u_ff - d_hat;
        // f64::clamp written out (the same comparisons, so the same result, NaN included):
        // clamp's check of its bounds panics with the bounds formatted, which would bring float
        // formatting into the step of a firmware build; tau_max > 0 is validated already.
        let tau = if u < -p.tau_max {
            -p.tau_max
        } else if u > p.tau_max {
            p.tau_max
        } else {
            u
        };
        f.q.advance(tau);
        self.theta_prev = theta;
        self.e_prev = e;
        let h = &mut self.history;
        push(&mut h[VELOCITY], omega_raw);
        push(&mut h[G_Y], omega_hat);
        push(&mut h[Q], tau);
        push(&mut h[F], theta_ref);
        self.out = ControllerOutput {
            tau,
            d_hat,
            omega_hat,
            error: e,
            u_fb,
            u_ff,
            saturated: u != tau,
        };
        self.out
    }

    /// The outputs of the last tick (all zero before the first).
    pub fn output(&self) -> ControllerOutput {
        self.out
    }

    /// Back to the state before the first tick (parameters kept).
    pub fn reset(&mut self) {
        for filter in self.filters_mut() {
            filter.set_state(&StateVector::zeros());
        }
        self.started = false;
        self.theta_prev = 0.0;
        self.e_prev = 0.0;
        self.history = [[0.0; 3]; N_FILTERS];
        self.out = ControllerOutput::default();
    }

    fn filters_mut(&mut self) -> [&mut DiscreteFilter; N_FILTERS] {
        let f = &mut self.filters;
        [&mut f.velocity, &mut f.g_y, &mut f.q, &mut f.f]
    }

    fn filter_refs(&self) -> [&DiscreteFilter; N_FILTERS] {
        let f = &self.filters;
        [&f.velocity, &f.g_y, &f.q, &f.f]
    }

    /// Number of words of the saved state, [`Controller::STATE_LEN`].
    pub fn state_len(&self) -> usize {
        Self::STATE_LEN
    }

    /// Writes the complete dynamic state (first-tick flag, previous samples, input histories,
    /// last outputs, filter states) into `out[..STATE_LEN]`; parameters are not included.
    /// Returns the number of words written, or the length error when `out` is too short.
    pub fn save_state(&self, out: &mut [f64]) -> Result<usize, StateError> {
        if out.len() < Self::STATE_LEN {
            return Err(StateError::Length {
                expected: Self::STATE_LEN,
                found: out.len(),
            });
        }
        out[W_STARTED] = f64::from(u8::from(self.started));
        out[W_THETA_PREV] = self.theta_prev;
        out[W_E_PREV] = self.e_prev;
        for (i, h) in self.history.iter().enumerate() {
            out[W_HISTORY + 3 * i..W_HISTORY + 3 * i + 3].copy_from_slice(h);
        }
        let o = &self.out;
        out[W_OUT..W_FILTERS].copy_from_slice(&[
            o.tau,
            o.d_hat,
            o.omega_hat,
            o.error,
            o.u_fb,
            o.u_ff,
            f64::from(u8::from(o.saturated)),
        ]);
        for (i, filter) in self.filter_refs().into_iter().enumerate() {
            let at = W_FILTERS + i * MAX_ORDER;
            out[at..at + MAX_ORDER].copy_from_slice(filter.state().as_slice());
        }
        Ok(Self::STATE_LEN)
    }

    /// Restores a state written by [`Controller::save_state`] for a controller of the same
    /// structure; the controller then continues bit-identically. On error nothing changes.
    pub fn load_state(&mut self, s: &[f64]) -> Result<(), StateError> {
        if s.len() != Self::STATE_LEN {
            return Err(StateError::Length {
                expected: Self::STATE_LEN,
                found: s.len(),
            });
        }
        if let Some((index, &value)) = s.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(StateError::NonFinite { index, value });
        }
        for index in [W_STARTED, W_SATURATED] {
            if s[index] != 0.0 && s[index] != 1.0 {
                return Err(StateError::Flag {
                    index,
                    value: s[index],
                });
            }
        }
        for (i, filter) in self.filter_refs().into_iter().enumerate() {
            let at = W_FILTERS + i * MAX_ORDER;
            let unused = at + filter.order()..at + MAX_ORDER;
            if let Some((index, &value)) = s[unused.clone()]
                .iter()
                .zip(unused)
                .map(|(v, index)| (index, v))
                .find(|(_, &v)| v != 0.0)
            {
                return Err(StateError::UnusedState { index, value });
            }
        }
        self.started = s[W_STARTED] == 1.0;
        self.theta_prev = s[W_THETA_PREV];
        self.e_prev = s[W_E_PREV];
        for (i, h) in self.history.iter_mut().enumerate() {
            h.copy_from_slice(&s[W_HISTORY + 3 * i..W_HISTORY + 3 * i + 3]);
        }
        self.out = ControllerOutput {
            tau: s[W_OUT],
            d_hat: s[W_OUT + 1],
            omega_hat: s[W_OUT + 2],
            error: s[W_OUT + 3],
            u_fb: s[W_OUT + 4],
            u_ff: s[W_OUT + 5],
            saturated: s[W_SATURATED] == 1.0,
        };
        for (i, filter) in self.filters_mut().into_iter().enumerate() {
            let at = W_FILTERS + i * MAX_ORDER;
            filter.set_state(&StateVector::from_column_slice(&s[at..at + MAX_ORDER]));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::{Discretisation, TransferFunction};

    const MODES: [QMode; 4] = QMode::ALL;

    fn params(q_mode: QMode) -> ControllerParams {
        ControllerParams {
            q_mode,
            ..ControllerParams::DEFAULT
        }
    }

    /// The nominal plant, exact ZOH, with an external torque and a moving reference, so that
    /// every filter of the controller is in a transient.
    struct Rig {
        plant: DiscreteFilter,
        k: usize,
    }

    impl Rig {
        fn new(p: &ControllerParams) -> Self {
            let tf = TransferFunction::new(&[1.0], &[0.0, p.bn, p.jn]).unwrap();
            Rig {
                plant: DiscreteFilter::from_tf(&tf, Discretisation::Zoh, p.ts).unwrap(),
                k: 0,
            }
        }

        fn inputs(&self) -> (f64, f64) {
            let t = self.k as f64 * 1e-3;
            (0.4 * (2.0 * PI * 0.8 * t).sin(), self.plant.output(0.0))
        }

        fn tick(&mut self, ctl: &mut Controller) -> ControllerOutput {
            let (r, theta) = self.inputs();
            let out = ctl.step(r, theta);
            let t = self.k as f64 * 1e-3;
            self.plant
                .advance(out.tau + 0.5 * (2.0 * PI * 1.3 * t).sin());
            self.k += 1;
            out
        }
    }

    fn running(p: &ControllerParams, ticks: usize) -> (Controller, Rig) {
        let mut ctl = Controller::new(p).unwrap();
        let mut rig = Rig::new(p);
        for _ in 0..ticks {
            rig.tick(&mut ctl);
        }
        (ctl, rig)
    }

    #[test]
    fn defaults_are_the_papers_and_valid() {
        let p = ControllerParams::default();
        assert_eq!(p, ControllerParams::DEFAULT);
        assert_eq!((p.jn, p.bn, p.kp, p.kd), (0.00892, 0.0625, 3.0, 1.0));
        assert!((1.0 / (2.0 * PI * p.tau_q) - 3.0).abs() < 1e-12);
        assert!((1.0 / (2.0 * PI * p.tau_l) - 0.7).abs() < 1e-12);
        assert!((1.0 / (2.0 * PI * p.tau_u) - 0.5).abs() < 1e-12);
        assert_eq!(
            (p.tau_qi, p.tau_qo, p.fspac_m, p.fspac_d),
            (p.tau_q, p.tau_q, p.jn, p.bn)
        );
        assert_eq!(p.fspac_a, 2.0 * p.bn);
        assert!((1.0 / (2.0 * PI * p.tau_f) - 50.0).abs() < 1e-9);
        assert_eq!((p.tau_v, p.tau_max, p.ts), (0.0, 44.6, 1e-3));
        assert_eq!(p.q_mode, QMode::ImpedanceShaping);
        assert!(p.feedforward);
        for m in MODES {
            assert!(params(m).validate().is_ok());
            // FSPAC's default Q(0) = 1 - A/D = -1.
            let q = params(m).design().unwrap().q;
            let want = [0.0, 1.0, 1.0, -1.0][m as usize];
            assert!((q.dc_gain() - want).abs() < 1e-12, "{m:?}");
        }
    }

    #[test]
    fn every_bad_value_is_refused_by_its_fmi_name() {
        type Set = fn(&mut ControllerParams, f64);
        let table: [(&str, Set, &[f64], &[f64]); 16] = [
            ("Jn", |p, v| p.jn = v, &[0.0, -1.0], &[]),
            ("Bn", |p, v| p.bn = v, &[], &[-0.1]),
            ("Kp", |p, v| p.kp = v, &[], &[-3.0]),
            ("Kd", |p, v| p.kd = v, &[], &[-1.0]),
            ("tau_q", |p, v| p.tau_q = v, &[0.0, -0.1], &[]),
            ("tau_u", |p, v| p.tau_u = v, &[0.0, -0.1], &[]),
            ("tau_l", |p, v| p.tau_l = v, &[0.0, -0.1], &[]),
            ("tau_qi", |p, v| p.tau_qi = v, &[0.0, -0.1], &[]),
            ("tau_qo", |p, v| p.tau_qo = v, &[0.0, -0.1], &[]),
            ("fspac_A", |p, v| p.fspac_a = v, &[], &[]),
            ("fspac_M", |p, v| p.fspac_m = v, &[0.0, -0.1], &[]),
            ("fspac_D", |p, v| p.fspac_d = v, &[0.0, -0.1], &[]),
            ("tau_f", |p, v| p.tau_f = v, &[0.0, -0.1], &[]),
            ("tau_v", |p, v| p.tau_v = v, &[], &[-1e-3]),
            ("tau_max", |p, v| p.tau_max = v, &[0.0, -1.0], &[]),
            ("Ts", |p, v| p.ts = v, &[0.0, -1e-3], &[]),
        ];
        for (name, set, not_positive, negative) in table {
            for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut p = ControllerParams::DEFAULT;
                set(&mut p, v);
                let e = p.validate().unwrap_err();
                assert!(
                    matches!(&e, ParamError::Range(r) if r.rule == param_table::Rule::Finite),
                    "{name}: {e}"
                );
                assert_eq!(e.parameter(), Some(name));
                assert!(e.to_string().contains(name));
                assert!(Controller::new(&p).is_err());
            }
            for &v in not_positive {
                let mut p = ControllerParams::DEFAULT;
                set(&mut p, v);
                let e = p.validate().unwrap_err();
                assert_eq!(e.parameter(), Some(name));
                assert_eq!(
                    e.to_string(),
                    format!("parameter {name} = {v} is out of range: it must be > 0")
                );
            }
            for &v in negative {
                let mut p = ControllerParams::DEFAULT;
                set(&mut p, v);
                let e = p.validate().unwrap_err();
                assert_eq!(
                    e.to_string(),
                    format!("parameter {name} = {v} is out of range: it must be >= 0")
                );
            }
        }
        // Zero is fine where only negative values are refused; any finite A is.
        let p = ControllerParams {
            bn: 0.0,
            kp: 0.0,
            kd: 0.0,
            tau_v: 0.0,
            fspac_a: -5.0,
            ..ControllerParams::DEFAULT
        };
        assert!(p.validate().is_ok());
        // Valid one by one, unusable together: the ZOH exponent overflows.
        let p = ControllerParams {
            tau_q: 1e-320,
            q_mode: QMode::Conventional,
            ..ControllerParams::DEFAULT
        };
        assert!(matches!(
            Controller::new(&p),
            Err(ParamError::Filter { filter: "G_y", .. } | ParamError::Filter { filter: "Q", .. })
        ));
    }

    #[test]
    fn filter_structure_per_mode() {
        for (m, order) in MODES.into_iter().zip([0, 1, 2, 3]) {
            for tau_v in [0.0, 1e-3] {
                let f = ControllerParams { tau_v, ..params(m) }
                    .discrete_filters()
                    .unwrap();
                assert_eq!(f.q.order(), order);
                assert_eq!(f.g_y.order(), order);
                assert_eq!(f.f.order(), 2);
                assert_eq!(f.velocity.order(), usize::from(tau_v > 0.0));
                // Q has no direct feedthrough: no algebraic loop through the observer.
                assert_eq!(f.q.d(), 0.0);
                if m != QMode::None {
                    assert!(
                        (f.q.dc_gain() - params(m).design().unwrap().q.dc_gain()).abs() < 1e-12
                    );
                    assert!((f.g_y.dc_gain() - params(m).bn * f.q.dc_gain()).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn output_is_zero_before_the_first_step_and_after_reset() {
        let mut ctl = Controller::new(&ControllerParams::DEFAULT).unwrap();
        assert_eq!(ctl.output(), ControllerOutput::default());
        assert!(!ctl.started());
        let first = ctl.step(0.3, 0.1);
        assert_eq!(ctl.output(), first);
        for _ in 0..100 {
            ctl.step(0.3, 0.05);
        }
        ctl.reset();
        assert_eq!(ctl.output(), ControllerOutput::default());
        assert!(!ctl.started());
        // After a reset it starts exactly as a fresh controller.
        let mut fresh = Controller::new(&ControllerParams::DEFAULT).unwrap();
        for k in 0..50 {
            let theta = 0.01 * k as f64;
            assert_eq!(ctl.step(0.3, theta), fresh.step(0.3, theta));
        }
    }

    #[test]
    fn first_tick_is_bumpless() {
        for m in MODES {
            let p = params(m);
            let mut ctl = Controller::new(&p).unwrap();
            // theta_ref_0 = 0.5: F's Tustin direct gain of about 660 N m/rad would command
            // 330 N m from a zero state.
            assert!(ctl.filters().f.d() > 600.0);
            let out = ctl.step(0.5, 0.1);
            assert_eq!(out.omega_hat, 0.0);
            assert_eq!(out.d_hat, 0.0);
            assert_eq!(out.error, 0.5 - 0.1);
            assert_eq!(out.u_fb, p.kp * (0.5 - 0.1));
            assert!(out.u_ff.abs() < 1e-9, "{m:?}: {}", out.u_ff);
            assert!((out.tau - p.kp * 0.4).abs() < 1e-9);
            assert!(!out.saturated);
            // Held inputs: velocity, feedforward and derivative stay at rest.
            let again = ctl.step(0.5, 0.1);
            assert_eq!(again.omega_hat, 0.0);
            assert!(again.u_ff.abs() < 1e-9);
            assert_eq!(again.u_fb, out.u_fb);
        }
    }

    #[test]
    fn velocity_estimate_with_and_without_low_pass() {
        // theta = v t + alpha t^2/2: the raw estimate is the exact backward difference, and the
        // low-passed one lags it by tau_v alpha once settled (the lag of 1/(tau_v s + 1) on a
        // ramp, which Tustin keeps).
        let (v, alpha, tau_v) = (0.7, 4.0, 5e-3);
        let theta = |k: usize| {
            let t = k as f64 * 1e-3;
            v * t + 0.5 * alpha * t * t
        };
        let mut raw = Controller::new(&ControllerParams::DEFAULT).unwrap();
        let mut filtered = Controller::new(&ControllerParams {
            tau_v,
            ..ControllerParams::DEFAULT
        })
        .unwrap();
        for k in 0..500usize {
            let prev = theta(k.saturating_sub(1));
            let w_raw = raw.step(0.0, theta(k)).omega_hat;
            assert_eq!(w_raw, (theta(k) - prev) / 1e-3);
            let w = filtered.step(0.0, theta(k)).omega_hat;
            if k == 0 {
                assert_eq!(w, 0.0);
            }
            if k == 499 {
                assert!((w_raw - w - tau_v * alpha).abs() < 1e-9, "{w_raw} {w}");
            }
        }
    }

    #[test]
    fn no_observer_means_zero_estimate() {
        let (mut ctl, mut rig) = running(&params(QMode::None), 0);
        for _ in 0..2000 {
            assert_eq!(rig.tick(&mut ctl).d_hat, 0.0);
        }
    }

    #[test]
    fn saturation_feeds_the_observer_the_applied_torque() {
        for m in [QMode::Conventional, QMode::ImpedanceShaping, QMode::Fspac] {
            let p = ControllerParams {
                tau_max: 0.8,
                ..params(m)
            };
            let mut ctl = Controller::new(&p).unwrap();
            // Independent copies of the filters, driven from the controller's outputs.
            let mut f = p.discrete_filters().unwrap();
            let mut saturated = 0;
            for k in 0..3000 {
                let theta = 0.3 * (k as f64 * 4e-3).sin();
                let r = if k < 1500 { 1.0 } else { -1.0 };
                let out = ctl.step(r, theta);
                let d_hat = f.g_y.step(out.omega_hat) - f.q.output(0.0);
                assert!(
                    (out.d_hat - d_hat).abs() <= 1e-12 * d_hat.abs().max(1.0),
                    "{m:?} {k}"
                );
                f.q.advance(out.tau);
                assert!(out.tau.abs() <= p.tau_max);
                let u = out.u_fb + out.u_ff - out.d_hat;
                assert_eq!(out.saturated, u != out.tau);
                saturated += usize::from(out.saturated);
            }
            assert!(saturated > 100 && saturated < 3000, "{m:?}: {saturated}");
        }
    }

    #[test]
    fn feedforward_toggle_is_tunable() {
        let on = ControllerParams::DEFAULT;
        let off = ControllerParams {
            feedforward: false,
            ..on
        };
        let mut a = Controller::new(&on).unwrap();
        let mut b = Controller::new(&off).unwrap();
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            let (r, theta) = ((3.0 * t).sin(), 0.9 * (3.0 * t - 0.05).sin());
            let (oa, ob) = (a.step(r, theta), b.step(r, theta));
            assert_eq!(ob.u_ff, 0.0);
            assert_eq!(oa.u_fb, ob.u_fb);
            if k == 500 {
                assert!(oa.u_ff.abs() > 1e-3);
            }
        }
        // The feedforward filter ran all along, so switching it on gives the same u_ff.
        b.retune(&on).unwrap();
        let (ra, rb) = (a.step(0.2, 0.1), b.step(0.2, 0.1));
        assert_eq!(ra.u_ff, rb.u_ff);
        assert!(ra.u_ff != 0.0);
    }

    #[test]
    fn retuning_kp_moves_the_command_by_delta_kp_times_e() {
        for m in MODES {
            for tau_v in [0.0, 2e-3] {
                let p = ControllerParams { tau_v, ..params(m) };
                let (mut a, rig) = running(&p, 1500);
                let mut b = a.clone();
                let delta = 0.7;
                b.retune(&ControllerParams {
                    kp: p.kp + delta,
                    ..p
                })
                .unwrap();
                let (r, theta) = rig.inputs();
                let (oa, ob) = (a.step(r, theta), b.step(r, theta));
                assert!(!oa.saturated && !ob.saturated);
                assert!(oa.error.abs() > 1e-3);
                let moved = ob.tau - oa.tau;
                assert!(
                    (moved - delta * oa.error).abs() < 1e-12,
                    "{m:?}: {moved} vs {}",
                    delta * oa.error
                );
                assert_eq!(oa.d_hat, ob.d_hat);
                assert_eq!(oa.u_ff, ob.u_ff);
                assert_eq!(oa.omega_hat, ob.omega_hat);
            }
        }
    }

    /// Four closed loops driven by the same reference and external torque: `p` unchanged; `p`
    /// retuned to `changed` after 1500 ticks; `changed` with the raw filter states of `p` kept at
    /// that point (no re-seating; `None` when the filter orders differ); and `changed` from the
    /// start. Returns the outputs from tick 1499 on.
    fn retuned_runs(
        p: &ControllerParams,
        changed: &ControllerParams,
        ticks: usize,
    ) -> [Option<Vec<ControllerOutput>>; 4] {
        let (a, rig) = running(p, 1500);
        let (c, rig_c) = running(changed, 1500);
        let mut b = a.clone();
        b.retune(changed).unwrap();
        let mut raw = Controller::new(changed).unwrap();
        let mut words = [0.0; Controller::STATE_LEN];
        a.save_state(&mut words).unwrap();
        let raw = raw.load_state(&words).ok().map(|()| raw);
        let loops = [
            Some((a, rig.plant)),
            Some((b, rig.plant)),
            raw.map(|r| (r, rig.plant)),
            Some((c, rig_c.plant)),
        ];
        loops.map(|l| {
            l.map(|(mut ctl, plant)| {
                let mut rig = Rig { plant, k: 1500 };
                let mut run = vec![ctl.output()];
                for _ in 0..ticks {
                    run.push(rig.tick(&mut ctl));
                }
                run
            })
        })
    }

    /// Checks the hand-over of the output `get` after a retune: no jump at the next tick
    /// (`jump_limit` times one tick's own change), keeping the raw states would jump, and the
    /// retuned run converges to the run that had the new parameters all along.
    fn check_hand_over(
        p: &ControllerParams,
        changed: &ControllerParams,
        get: fn(&ControllerOutput) -> f64,
        jump_limit: f64,
    ) {
        let [a, b, raw, c] = retuned_runs(p, changed, 4000);
        let v =
            |run: Option<Vec<ControllerOutput>>| run.unwrap().iter().map(get).collect::<Vec<_>>();
        let (a, b, raw, c) = (v(a), v(b), v(raw), v(c));
        let per_tick = (a[1] - a[0]).abs();
        let jump = (b[1] - a[1]).abs();
        let raw_jump = (raw[1] - a[1]).abs();
        assert!(
            jump <= jump_limit * per_tick,
            "{changed:?}: jump {jump}, one tick {per_tick}"
        );
        assert!(
            raw_jump > 100.0 * jump.max(1e-12),
            "{changed:?}: raw {raw_jump} vs {jump}"
        );
        // The old and the new filters differ by `spread`; the retuned run ends on the new one.
        let spread = a
            .iter()
            .zip(&c)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        let end = (b[b.len() - 1] - c[c.len() - 1]).abs();
        assert!(
            spread > 1e-6 && end < 1e-3 * spread,
            "{changed:?}: end {end}, spread {spread}"
        );
    }

    #[test]
    fn retuning_a_q_time_constant_keeps_d_hat_continuous() {
        type Change = fn(&mut ControllerParams);
        let cases: [(QMode, Change); 6] = [
            (QMode::Conventional, |p| p.tau_q *= 1.5),
            (QMode::ImpedanceShaping, |p| p.tau_q *= 1.5),
            (QMode::ImpedanceShaping, |p| p.tau_l *= 0.7),
            (QMode::ImpedanceShaping, |p| p.tau_u *= 1.4),
            (QMode::Fspac, |p| p.tau_qi *= 1.5),
            (QMode::Fspac, |p| p.fspac_m *= 2.0),
        ];
        for (m, change) in cases {
            let p = params(m);
            let mut changed = p;
            change(&mut changed);
            check_hand_over(&p, &changed, |o| o.d_hat, 1e-3);
        }
    }

    #[test]
    fn retuning_tau_f_and_tau_v_keeps_their_outputs_continuous() {
        let p = ControllerParams {
            tau_v: 2e-3,
            ..ControllerParams::DEFAULT
        };
        for tau_f in [p.tau_f * 2.0, p.tau_f * 0.5] {
            check_hand_over(&p, &ControllerParams { tau_f, ..p }, |o| o.u_ff, 0.1);
        }
        check_hand_over(
            &p,
            &ControllerParams { tau_v: 4e-3, ..p },
            |o| o.omega_hat,
            0.1,
        );
        // Switching the low-pass off: omega_hat is the raw difference from the next tick on.
        let (mut ctl, mut rig) = running(&p, 1499);
        let th_prev = rig.inputs().1;
        let filtered = rig.tick(&mut ctl).omega_hat;
        ctl.retune(&ControllerParams { tau_v: 0.0, ..p }).unwrap();
        let th_now = rig.inputs().1;
        let out = rig.tick(&mut ctl);
        assert_eq!(out.omega_hat, (th_now - th_prev) / p.ts);
        assert!(filtered != out.omega_hat);
    }

    #[test]
    fn retune_refuses_structure_changes_and_changes_nothing_on_error() {
        let p = ControllerParams::DEFAULT;
        let (mut ctl, rig) = running(&p, 700);
        let mut before = [0.0; Controller::STATE_LEN];
        ctl.save_state(&mut before).unwrap();
        let bad = [
            (
                ControllerParams {
                    q_mode: QMode::Conventional,
                    ..p
                },
                Some("q_mode"),
            ),
            (ControllerParams { ts: 2e-3, ..p }, Some("Ts")),
            (
                ControllerParams {
                    tau_q: -1.0,
                    kp: 5.0,
                    ..p
                },
                Some("tau_q"),
            ),
            (
                ControllerParams {
                    tau_v: f64::NAN,
                    ..p
                },
                Some("tau_v"),
            ),
        ];
        for (q, name) in bad {
            let e = ctl.retune(&q).unwrap_err();
            assert_eq!(e.parameter(), name, "{e}");
            let mut after = [0.0; Controller::STATE_LEN];
            ctl.save_state(&mut after).unwrap();
            assert_eq!(before.map(f64::to_bits), after.map(f64::to_bits));
            assert_eq!(ctl.params(), &p);
        }
        assert!(matches!(
            ctl.retune(&ControllerParams { q_mode: QMode::Fspac, ..p }),
            Err(ParamError::Fixed { name: "q_mode", old, new }) if old == 2.0 && new == 3.0
        ));
        let _ = rig;
    }

    #[test]
    fn retune_before_the_first_step_only_swaps_the_parameters() {
        let p = ControllerParams::DEFAULT;
        let q = ControllerParams {
            kp: 5.0,
            tau_q: p.tau_q * 2.0,
            ..p
        };
        let mut a = Controller::new(&p).unwrap();
        a.retune(&q).unwrap();
        let mut b = Controller::new(&q).unwrap();
        for k in 0..300 {
            let theta = 0.001 * k as f64;
            assert_eq!(a.step(0.5, theta), b.step(0.5, theta));
        }
    }

    #[test]
    fn saved_state_continues_bit_identically() {
        for m in MODES {
            let p = ControllerParams {
                tau_v: 1e-3,
                ..params(m)
            };
            let (a, rig) = running(&p, 1234);
            let mut words = vec![0.0; a.state_len()];
            assert_eq!(a.save_state(&mut words), Ok(Controller::STATE_LEN));
            let mut b = Controller::new(&p).unwrap();
            b.load_state(&words).unwrap();
            assert_eq!(a.output(), b.output());
            let (mut a, mut b) = (a, b);
            let (mut rig_a, mut rig_b) = (
                rig,
                Rig {
                    plant: DiscreteFilter::clone(&running(&p, 0).1.plant),
                    k: 0,
                },
            );
            rig_b.plant = rig_a.plant;
            rig_b.k = rig_a.k;
            for _ in 0..500 {
                let (oa, ob) = (rig_a.tick(&mut a), rig_b.tick(&mut b));
                assert_eq!(oa, ob);
            }
            // A state saved before the first step restores a fresh controller.
            let fresh = Controller::new(&p).unwrap();
            fresh.save_state(&mut words).unwrap();
            b.load_state(&words).unwrap();
            assert!(!b.started());
            assert_eq!(b.output(), ControllerOutput::default());
        }
    }

    #[test]
    fn bad_saved_states_are_refused() {
        let p = params(QMode::ImpedanceShaping);
        let (ctl, _) = running(&p, 100);
        let mut words = [0.0; Controller::STATE_LEN];
        ctl.save_state(&mut words).unwrap();
        let mut target = Controller::new(&p).unwrap();
        let mut short = [0.0; 3];
        assert_eq!(
            ctl.save_state(&mut short),
            Err(StateError::Length {
                expected: Controller::STATE_LEN,
                found: 3
            })
        );
        assert_eq!(
            target.load_state(&words[..10]),
            Err(StateError::Length {
                expected: Controller::STATE_LEN,
                found: 10
            })
        );
        let mut w = words;
        w[7] = f64::NAN;
        assert!(matches!(
            target.load_state(&w),
            Err(StateError::NonFinite { index: 7, .. })
        ));
        let mut w = words;
        w[W_STARTED] = 0.5;
        assert_eq!(
            target.load_state(&w),
            Err(StateError::Flag {
                index: W_STARTED,
                value: 0.5
            })
        );
        let mut w = words;
        w[W_SATURATED] = 2.0;
        assert_eq!(
            target.load_state(&w),
            Err(StateError::Flag {
                index: W_SATURATED,
                value: 2.0
            })
        );
        // An FSIC state (second-order Q) does not fit a conventional DOB (first-order Q).
        let mut conv = Controller::new(&params(QMode::Conventional)).unwrap();
        assert!(matches!(
            conv.load_state(&words),
            Err(StateError::UnusedState { .. })
        ));
        // Nothing changed on error.
        assert!(!target.started());
        assert_eq!(target.output(), ControllerOutput::default());
    }
}
