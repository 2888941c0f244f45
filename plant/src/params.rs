//! Plant parameters, their defaults and the rules that make a parameter set physical.
//!
//! One flat struct holds the parameters of both models, because the FMU exposes all of them as
//! fixed parameters whatever `model` says; each model checks only the parameters it reads (plus
//! the start values, which both read). A refusal names the parameter by its FMU variable name so
//! that the message an importer logs points at the value the user typed.

use param_table::{ParamSet, Range, RangeError};
use thiserror::Error;

pub use param_table::vocabulary::{ModelError, PlantModel};

/// How the two-inertia mechanics are integrated (the FMU's `integrator` enumeration
/// parameter; model 0 is always exact).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Classic RK4 in `n = ceil(H/h_max - 1e-9)` equal substeps per communication step: the
    /// reference integrator (at a small `h_max` it converges to the exact solution, and its
    /// work per step is a pure function of `H`).
    FixedRk4 = 0,
    /// Adaptive steps under error control at the tolerance `tol`: the Dormand-Prince 5(4) pair
    /// where the joint moves, its step capped by the stability bound of the belt's oscillation
    /// (706 us with the defaults) and kept stable for the friction's slope near zero velocity,
    /// and the Rosenbrock method RODAS4 where friction holds the joint; the current loop's
    /// torque transient integrated in closed form, every passage of a velocity through zero
    /// resolved in several steps, and the switches of the belt law (gap edges, spring-limited
    /// damping, no pulling) located as events. With the defaults it takes about a seventh of
    /// the work of the fixed-step RK4 at 10 us, and is about seven times more accurate (see
    /// [`DEFAULT_TOL`]).
    #[default]
    Adaptive = 1,
}

/// An integer that is not an [`Integrator`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("integrator {0} is not an integrator (0 fixed-step RK4, 1 adaptive)")]
pub struct IntegratorError(pub i32);

impl TryFrom<i32> for Integrator {
    type Error = IntegratorError;

    fn try_from(value: i32) -> Result<Self, Self::Error> {
        match value {
            0 => Ok(Self::FixedRk4),
            1 => Ok(Self::Adaptive),
            other => Err(IntegratorError(other)),
        }
    }
}

impl From<Integrator> for i32 {
    fn from(integrator: Integrator) -> Self {
        integrator as i32
    }
}

/// A parameter set refused by [`PlantParams::validate`]. Every variant carries the FMU name of
/// the offending parameter.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum ParamError {
    /// Outside its declared range or not finite (the range is in [`PlantParams`]'s table).
    #[error(transparent)]
    Range(#[from] RangeError),
    /// The parameters give a dynamic mode so fast that no positive double-precision substep
    /// integrates it stably (the rate bound overflowed).
    #[error(
        "parameter {name} = {value} makes the plant too stiff to integrate \
         (fastest rate bound {rate} 1/s)"
    )]
    TooStiff {
        /// FMU variable name of the parameter that dominates the fastest mode.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The bound on the fastest eigenvalue magnitude, 1/s.
        rate: f64,
    },
}

impl ParamError {
    /// FMU name of the parameter this error is about.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Range(e) => e.name,
            Self::TooStiff { name, .. } => name,
        }
    }
}

/// Default `h_max` of the fixed-step RK4 (`integrator = 0`), chosen on the accuracy test (chirp command with a link-side torque pulse,
/// 3 s, repeated backlash contacts under stick-slip; `theta_link` must stay within 1e-6 rad of
/// a converged reference). Largest `theta_link` error of this integrator against a reference of
/// 1/64 the substep: 5 us 5.6e-8 rad, 10 us 3.0e-7, 12.5 us 4.1e-7, 20 us 5.1e-7, 25 us 9.9e-7,
/// 31.25 us 4.5e-6, 40 us 1.5e-5 rad. 25 us passes only by 1 %, and on a harsher chirp 20 us
/// errs by several 1e-6, so the default is 10 us: a margin of 3.3 on this test, 100 substeps
/// per millisecond. The error comes almost entirely from backlash contacts while friction
/// holds the link (without backlash or without friction it is below 6e-9 rad at 10 us).
pub const DEFAULT_H_MAX: f64 = 1e-5;

/// Default `tol` of the adaptive integrator (`integrator = 1`): the largest local error of a
/// step, in rad on the angles and rad/s on the velocities. Against the RK4 reference at
/// 625 ns, the largest `theta_link` error on the accuracy test (the chirp of `DEFAULT_H_MAX`
/// above), at its 16 corners (`J_l`, `k_belt`, `Fc_m` and `backlash` at 0.5x and 1.5x) and
/// over 89 parameter sets (those four at 0.5x, 1x and 1.5x in every combination, 81 with the
/// default and the corners among them, and `J_m`, `c_belt`, `eps`, `Fc_l` alone at 0.5x and
/// 1.5x, 8), the worst of those sets, and the steps over the chirp (accepted + rejected + cut
/// at an event: a count, the same on every run), measured 2026-12-22 on the 2-core AMD EPYC
/// build machine with
/// `cargo run --release -p joint --example tol_frontier -- 5e-9 1e-8 1.5e-8 2e-8 3e-8`:
///
/// | `tol` | chirp | 16 corners | 89 sets | worst set | chirp steps |
/// |---|---|---|---|---|---|
/// | 5e-9 | 3.0e-8 | 4.1e-8 | 5.8e-8 | `J_l` 1.5x, `k_belt` 1.5x, `Fc_m` 0.5x | 14 294 |
/// | 1e-8 | 4.1e-8 | 7.7e-8 | 1.7e-7 | `k_belt` 1.5x, `Fc_m` 0.5x | 12 910 |
/// | 1.5e-8 | 6.1e-8 | 1.8e-7 | 3.3e-7 | `J_l` 1.5x, `k_belt` 1.5x, `Fc_m` 0.5x | 12 244 |
/// | 2e-8 | 5.4e-8 | 1.6e-7 | 2.8e-7 | `J_l` 1.5x, `k_belt` 1.5x, `backlash` 1.5x | 11 746 |
/// | 3e-8 | 8.3e-8 | 2.9e-7 | 2.5e-6 | `J_l` 1.5x, `Fc_m` 0.5x, `backlash` 1.5x | 11 185 |
///
/// At 3e-8 one of the sets parts from the reference by 2.5e-6 rad; 2e-8, the loosest of these
/// that holds everywhere, keeps a margin of 3.5 on the 1e-6 rad target, and 1e-8 a margin of
/// 5.75 (its worst set is not a corner). The errors are not monotone in `tol` (1.5e-8 errs more
/// than 2e-8 on every column), so a margin measured at one `tol` says little about its
/// neighbours. The step is set by the error test, not by a cap: each halving of `tol` costs
/// about 10 % more steps, on the chirp and summed over the 89 sets alike.
pub const DEFAULT_TOL: f64 = 1e-8;

param_table::params! {
    /// All plant parameters, in link-side SI units (angles in rad, torques in N m), one line
    /// each: field, kind, default, FMU name, unit, range, tunable or fixed, documentation.
    ///
    /// One flat struct holds the parameters of both models, because the FMU exposes all of them
    /// as fixed parameters whatever `model` says; every range holds whatever the model, as the
    /// FMU's `min`/`max` do. The defaults: `J`, `B` of the paper's nominal joint; the
    /// two-inertia values of a 400 W servo with a 10:1 belt (`J_m + J_l = J`, `B_m + B_l = B`,
    /// so both models agree at low frequency). The FMU's start values are taken from here.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct PlantParams {
        model: mode(PlantModel) = PlantModel::RigidLinear, "model", "", Range::between(0, 1), fixed,
            "Equations integrated: 0 = rigid linear J theta'' + B theta' = tau + tau_ext (the paper's nominal model, integrated exactly), 1 = belt-driven two-inertia joint with backlash, Stribeck friction, current lag, droop and encoder";
        j: real = 0.00892, "J", "kg.m2", Range::POSITIVE, fixed, "Inertia of the rigid model";
        b: real = 0.0625, "B", "N.m.s/rad", Range::NON_NEGATIVE, fixed,
            "Viscous damping of the rigid model";
        theta0: real = 0.0, "theta0", "rad", Range::ANY, fixed,
            "Start angle (of the motor in model 1)";
        omega0: real = 0.0, "omega0", "rad/s", Range::ANY, fixed,
            "Start velocity (of both inertias in model 1)";
        j_m: real = 0.00486, "J_m", "kg.m2", Range::POSITIVE, fixed,
            "Motor-side inertia, reflected to the link";
        j_l: real = 0.00406, "J_l", "kg.m2", Range::POSITIVE, fixed, "Link-side inertia";
        b_m: real = 0.0125, "B_m", "N.m.s/rad", Range::NON_NEGATIVE, fixed,
            "Motor-side viscous damping";
        b_l: real = 0.05, "B_l", "N.m.s/rad", Range::NON_NEGATIVE, fixed,
            "Link-side viscous damping";
        k_belt: real = 2000.0, "k_belt", "N.m/rad", Range::NON_NEGATIVE, fixed, "Belt stiffness";
        c_belt: real = 0.21, "c_belt", "N.m.s/rad", Range::NON_NEGATIVE, fixed, "Belt damping";
        backlash: real = 1e-3, "backlash", "rad", Range::NON_NEGATIVE, fixed,
            "Total backlash gap of the belt drive";
        fc_m: real = 0.02, "Fc_m", "N.m", Range::NON_NEGATIVE, fixed, "Motor-side Coulomb friction";
        fc_l: real = 0.08, "Fc_l", "N.m", Range::NON_NEGATIVE, fixed, "Link-side Coulomb friction";
        // Below 1 (friction rising with speed) is allowed; a negative ratio would make the
        // static friction push in the direction of motion.
        fs_ratio: real = 1.5, "Fs_ratio", "", Range::NON_NEGATIVE, fixed,
            "Static over Coulomb friction (both sides)";
        v_s: real = 0.05, "v_s", "rad/s", Range::POSITIVE, fixed, "Stribeck velocity";
        eps: real = 1e-3, "eps", "rad/s", Range::POSITIVE, fixed,
            "Velocity scale of the tanh friction regularisation";
        tau_sat: real = 44.6, "tau_sat", "N.m", Range::POSITIVE, fixed,
            "Saturation of the commanded torque";
        // At a >= 1/3 the torque curve tau (1 - a (tau/tau_sat)^2) has zero or negative slope
        // before saturation, so more current would give less torque.
        droop: real = 0.118, "droop", "", Range::half_open(0.0, 1.0 / 3.0), fixed,
            "Torque-constant droop a: tau_m = tau_i (1 - a (tau_i/tau_sat)^2), in [0, 1/3)";
        tau_cur: real = 2e-4, "tau_cur", "s", Range::POSITIVE, fixed,
            "Time constant of the current loop";
        counts: integer = 167_772_160, "counts", "", Range::at_least(0), fixed,
            "Encoder counts per link revolution (0: no quantisation)";
        delta0: real = 0.0, "delta0", "rad", Range::ANY, fixed,
            "Start value of motor minus link angle";
        h_max: real = DEFAULT_H_MAX, "h_max", "s", Range::POSITIVE, fixed,
            "Substep of the fixed-step RK4 of model 1 (integrator = 0; the adaptive integrator ignores it)";
        integrator: mode(Integrator) = Integrator::Adaptive, "integrator", "", Range::between(0, 1), fixed,
            "Integrator of model 1: 0 = fixed-step RK4 in substeps of h_max (the reference), 1 = adaptive with error control at tol: Dormand-Prince 5(4) where the joint moves, the step capped by the stability bound of the belt mode, and Rosenbrock RODAS4 where friction holds it, the belt contacts located as events";
        tol: real = DEFAULT_TOL, "tol", "rad", Range::POSITIVE, fixed,
            "Local error tolerance of the adaptive integrator of model 1 (integrator = 1), in rad on the angles and rad/s on the velocities";
    }
}

impl PlantParams {
    /// The defaults (see the type's documentation).
    pub const DEFAULT: PlantParams = <PlantParams as ParamSet>::DEFAULT;
}

impl Default for PlantParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Safety factor on the RK4 stability region: the region contains the left half-disc of radius
/// 2.61 (it reaches -2.785 on the real axis and +-2.828 i on the imaginary axis), so
/// `h |lambda| <= 2.5` is stable for every eigenvalue direction in the left half-plane.
pub const RK4_STABLE_RADIUS: f64 = 2.5;

impl PlantParams {
    /// Checks that the parameter set describes a physical plant: every parameter finite and
    /// inside its declared range ([`ParamSet::TABLE`]), whatever the model; and, for
    /// `model = 1`, the fastest rate of the linearised dynamics finite (see
    /// [`PlantParams::rate_bound`]).
    pub fn validate(&self) -> Result<(), ParamError> {
        param_table::check(self)?;
        if self.model == PlantModel::TwoInertia {
            let (rate, name, value) = self.rate_bound();
            if !(rate.is_finite() && RK4_STABLE_RADIUS / rate > 0.0) {
                return Err(ParamError::TooStiff { name, value, rate });
            }
        }
        Ok(())
    }

    /// Upper bound on `|lambda|` over every eigenvalue of the two-inertia dynamics linearised
    /// anywhere in the state space, with the parameter that dominates it.
    ///
    /// The mechanical part is `M x'' + C x' + K x = 0` with symmetric `M = diag(J_m, J_l)`,
    /// `K = k_eff [(1, -1), (-1, 1)]` and `C = c_eff [(1, -1), (-1, 1)] + diag(B_m + f_m',
    /// B_l + f_l')`. For an eigenpair `(lambda, v)`, `lambda^2 m + lambda c + k = 0` with the
    /// Rayleigh quotients `m = v* M v`, `c = v* C v`, `k = v* K v`, so
    /// `|lambda| <= max(sqrt(k/m), |c|/m)`. The belt law locally acts as `(k_eff, c_eff)` in
    /// `{(0, 0), (k, c), (2k, 0)}` (the last where the damping part is limited by the spring
    /// part), hence `k/m <= 2 k / J_r` with `1/J_r = 1/J_m + 1/J_l`, and
    /// `|c|/m <= c/J_r + max((B_m + f'_m)/J_m, (B_l + f'_l)/J_l)`, where the friction slope is
    /// bounded by `|f'| <= max(F_s, F_c)/eps + |F_s - F_c| sqrt(2/e)/v_s`. The current lag is
    /// integrated exactly and adds no rate.
    pub fn rate_bound(&self) -> (f64, &'static str, f64) {
        let inv_jr = 1.0 / self.j_m + 1.0 / self.j_l;
        let belt_spring = (2.0 * self.k_belt * inv_jr).sqrt();
        let belt_damping = self.c_belt * inv_jr;
        let side = |fc: f64, b: f64, j: f64| {
            let fs = self.fs_ratio * fc;
            let slope = fs.max(fc) / self.eps
                + (fs - fc).abs() * (2.0 / std::f64::consts::E).sqrt() / self.v_s;
            (b + slope) / j
        };
        let motor = side(self.fc_m, self.b_m, self.j_m);
        let link = side(self.fc_l, self.b_l, self.j_l);
        let friction = motor.max(link);
        let damped = belt_damping + friction;
        if belt_spring >= damped || belt_spring.is_nan() {
            (belt_spring, "k_belt", self.k_belt)
        } else if belt_damping >= friction {
            (damped, "c_belt", self.c_belt)
        } else if link >= motor {
            (damped, "Fc_l", self.fc_l)
        } else {
            (damped, "Fc_m", self.fc_m)
        }
    }
}
