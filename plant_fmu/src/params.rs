//! Plant parameters, their defaults and the rules that make a parameter set physical.
//!
//! One flat struct holds the parameters of both models, because the FMU exposes all of them as
//! fixed parameters whatever `model` says; each model checks only the parameters it reads (plus
//! the start values, which both read). A refusal names the parameter by its FMU variable name so
//! that the message an importer logs points at the value the user typed.

use thiserror::Error;

/// Which equations the plant integrates (the FMU's Integer parameter `model`, 0 or 1).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlantModel {
    /// `J theta'' + B theta' = tau + tau_ext`, integrated exactly over each step.
    #[default]
    RigidLinear = 0,
    /// Motor and link inertias coupled by a belt with backlash, with Stribeck friction on both
    /// sides, a current-loop lag, torque-constant droop and encoder quantisation.
    TwoInertia = 1,
}

impl TryFrom<i32> for PlantModel {
    type Error = ParamError;

    fn try_from(value: i32) -> Result<Self, Self::Error> {
        match value {
            0 => Ok(Self::RigidLinear),
            1 => Ok(Self::TwoInertia),
            other => Err(ParamError::UnknownModel { value: other }),
        }
    }
}

impl From<PlantModel> for i32 {
    fn from(model: PlantModel) -> Self {
        model as i32
    }
}

/// A parameter set refused by [`PlantParams::validate`]. Every variant carries the FMU name of
/// the offending parameter.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// `model` is neither 0 nor 1.
    #[error("parameter model = {value} is not a plant model (0 rigid linear, 1 two-inertia)")]
    UnknownModel {
        /// The value given.
        value: i32,
    },
    /// A real parameter is NaN or infinite.
    #[error("parameter {name} = {value} is not finite")]
    NotFinite {
        /// FMU variable name.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A parameter lies outside its physical range.
    #[error("parameter {name} = {value} is out of range: it must be {rule}")]
    OutOfRange {
        /// FMU variable name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The rule broken, e.g. "> 0".
        rule: &'static str,
    },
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
            Self::UnknownModel { .. } => "model",
            Self::NotFinite { name, .. }
            | Self::OutOfRange { name, .. }
            | Self::TooStiff { name, .. } => name,
        }
    }
}

/// All plant parameters, in link-side SI units (angles in rad, torques in N m).
///
/// Field names are the FMU variable names in snake case; [`PlantParams::reals`] gives the exact
/// FMU spelling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantParams {
    /// `model`: which equations are integrated.
    pub model: PlantModel,
    /// `J` (kg m^2): total inertia of the rigid model.
    pub j: f64,
    /// `B` (N m s/rad): viscous damping of the rigid model.
    pub b: f64,
    /// `theta0` (rad): start angle (the motor angle in the two-inertia model).
    pub theta0: f64,
    /// `omega0` (rad/s): start velocity (of both inertias in the two-inertia model).
    pub omega0: f64,
    /// `J_m` (kg m^2): motor-side inertia, reflected to the link.
    pub j_m: f64,
    /// `J_l` (kg m^2): link-side inertia.
    pub j_l: f64,
    /// `B_m` (N m s/rad): motor-side viscous damping.
    pub b_m: f64,
    /// `B_l` (N m s/rad): link-side viscous damping.
    pub b_l: f64,
    /// `k_belt` (N m/rad): belt stiffness.
    pub k_belt: f64,
    /// `c_belt` (N m s/rad): belt damping.
    pub c_belt: f64,
    /// `backlash` (rad): total gap of the belt drive.
    pub backlash: f64,
    /// `Fc_m` (N m): motor-side Coulomb friction.
    pub fc_m: f64,
    /// `Fc_l` (N m): link-side Coulomb friction.
    pub fc_l: f64,
    /// `Fs_ratio` (1): static over Coulomb friction, `F_s = Fs_ratio F_c` on both sides.
    pub fs_ratio: f64,
    /// `v_s` (rad/s): Stribeck velocity.
    pub v_s: f64,
    /// `eps` (rad/s): velocity scale of the `tanh` that regularises the friction sign.
    pub eps: f64,
    /// `tau_sat` (N m): saturation of the commanded torque.
    pub tau_sat: f64,
    /// `droop` (1): torque-constant droop `a`, `tau_m = tau_i (1 - a (tau_i/tau_sat)^2)`.
    pub droop: f64,
    /// `tau_cur` (s): time constant of the current loop.
    pub tau_cur: f64,
    /// `counts` (1): encoder counts per link revolution; 0 disables quantisation.
    pub counts: i32,
    /// `delta0` (rad): start value of motor minus link angle.
    pub delta0: f64,
    /// `h_max` (s): largest internal integration substep of the two-inertia model.
    pub h_max: f64,
}

/// Default `h_max`, chosen on the accuracy test (chirp command with a link-side torque pulse,
/// 3 s, repeated backlash contacts under stick-slip; `theta_link` must stay within 1e-6 rad of
/// a converged reference). Largest `theta_link` error of this integrator against a reference of
/// 1/64 the substep: 5 us 5.6e-8 rad, 10 us 3.0e-7, 12.5 us 4.1e-7, 20 us 5.1e-7, 25 us 9.9e-7,
/// 31.25 us 4.5e-6, 40 us 1.5e-5 rad. 25 us passes only by 1 %, and on a harsher chirp 20 us
/// errs by several 1e-6, so the default is 10 us: a margin of 3.3 on this test, 100 substeps
/// per millisecond. The error comes almost entirely from backlash contacts while friction
/// holds the link (without backlash or without friction it is below 6e-9 rad at 10 us).
pub const DEFAULT_H_MAX: f64 = 1e-5;

impl PlantParams {
    /// `J`, `B` of the paper's nominal joint; the two-inertia values of a 400 W servo with a
    /// 10:1 belt (`J_m + J_l = J`, `B_m + B_l = B`, so both models agree at low frequency).
    /// The FMU's start values are taken from here.
    pub const DEFAULT: PlantParams = PlantParams {
        model: PlantModel::RigidLinear,
        j: 0.00892,
        b: 0.0625,
        theta0: 0.0,
        omega0: 0.0,
        j_m: 0.00486,
        j_l: 0.00406,
        b_m: 0.0125,
        b_l: 0.05,
        k_belt: 2000.0,
        c_belt: 0.21,
        backlash: 1e-3,
        fc_m: 0.02,
        fc_l: 0.08,
        fs_ratio: 1.5,
        v_s: 0.05,
        eps: 1e-3,
        tau_sat: 44.6,
        droop: 0.118,
        tau_cur: 2e-4,
        counts: 167_772_160,
        delta0: 0.0,
        h_max: DEFAULT_H_MAX,
    };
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
    /// The real parameters with their FMU names, in declaration order.
    pub fn reals(&self) -> [(&'static str, f64); 22] {
        [
            ("J", self.j),
            ("B", self.b),
            ("theta0", self.theta0),
            ("omega0", self.omega0),
            ("J_m", self.j_m),
            ("J_l", self.j_l),
            ("B_m", self.b_m),
            ("B_l", self.b_l),
            ("k_belt", self.k_belt),
            ("c_belt", self.c_belt),
            ("backlash", self.backlash),
            ("Fc_m", self.fc_m),
            ("Fc_l", self.fc_l),
            ("Fs_ratio", self.fs_ratio),
            ("v_s", self.v_s),
            ("eps", self.eps),
            ("tau_sat", self.tau_sat),
            ("droop", self.droop),
            ("tau_cur", self.tau_cur),
            ("delta0", self.delta0),
            ("h_max", self.h_max),
            ("counts", f64::from(self.counts)),
        ]
    }

    /// Checks that the parameter set describes a physical plant.
    ///
    /// Every real parameter must be finite, whatever the model (a NaN is always a mistake).
    /// `model = 0` then needs `J > 0` and `B >= 0`. `model = 1` needs positive `J_m`, `J_l`,
    /// `v_s`, `eps`, `tau_sat`, `tau_cur` and `h_max`; non-negative `B_m`, `B_l`, `k_belt`,
    /// `c_belt`, `backlash`, `Fc_m`, `Fc_l`, `Fs_ratio` and `counts`; and `droop` in
    /// `[0, 1/3)`: at `a >= 1/3` the torque curve `tau (1 - a (tau/tau_sat)^2)` has zero or
    /// negative slope before saturation, so more current would give less torque. `Fs_ratio`
    /// below 1 (friction rising with speed) is allowed; a negative one would make the static
    /// friction push in the direction of motion and is refused. Finally the fastest rate of the
    /// linearised dynamics must be finite (see [`PlantParams::rate_bound`]).
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, value) in self.reals() {
            if !value.is_finite() {
                return Err(ParamError::NotFinite { name, value });
            }
        }
        match self.model {
            PlantModel::RigidLinear => {
                positive("J", self.j)?;
                non_negative("B", self.b)?;
            }
            PlantModel::TwoInertia => {
                positive("J_m", self.j_m)?;
                positive("J_l", self.j_l)?;
                non_negative("B_m", self.b_m)?;
                non_negative("B_l", self.b_l)?;
                non_negative("k_belt", self.k_belt)?;
                non_negative("c_belt", self.c_belt)?;
                non_negative("backlash", self.backlash)?;
                non_negative("Fc_m", self.fc_m)?;
                non_negative("Fc_l", self.fc_l)?;
                non_negative("Fs_ratio", self.fs_ratio)?;
                positive("v_s", self.v_s)?;
                positive("eps", self.eps)?;
                positive("tau_sat", self.tau_sat)?;
                if !(0.0..1.0 / 3.0).contains(&self.droop) {
                    return Err(ParamError::OutOfRange {
                        name: "droop",
                        value: self.droop,
                        rule: "in [0, 1/3)",
                    });
                }
                positive("tau_cur", self.tau_cur)?;
                if self.counts < 0 {
                    return Err(ParamError::OutOfRange {
                        name: "counts",
                        value: f64::from(self.counts),
                        rule: ">= 0",
                    });
                }
                positive("h_max", self.h_max)?;
                let (rate, name, value) = self.rate_bound();
                if !(rate.is_finite() && RK4_STABLE_RADIUS / rate > 0.0) {
                    return Err(ParamError::TooStiff { name, value, rate });
                }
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

fn positive(name: &'static str, value: f64) -> Result<(), ParamError> {
    if value > 0.0 {
        Ok(())
    } else {
        Err(ParamError::OutOfRange {
            name,
            value,
            rule: "> 0",
        })
    }
}

fn non_negative(name: &'static str, value: f64) -> Result<(), ParamError> {
    if value >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::OutOfRange {
            name,
            value,
            rule: ">= 0",
        })
    }
}
