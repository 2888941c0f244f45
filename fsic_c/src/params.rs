//! The C structs of the API: [`FsicParams`], one field per controller parameter under the
//! FMU's name of it, and [`FsicOutputs`], the FMU's outputs; and their conversions to and from
//! the maths crate's types.
//!
//! Why plain `double` and `int32_t` fields: every bit pattern of them is a valid value, so a
//! struct that C filled in any way can be read without undefined behaviour, and the checks
//! (finite, in range, a mode that exists, a flag that is 0 or 1) are made here, each refusal
//! naming its field. The field order is the order of `fsic::ControllerParams::TABLE`, which a
//! test holds the header to; the conversion below lists every field of `ControllerParams`
//! without `..`, so that a parameter added there does not compile until it is added here.

#![forbid(unsafe_code)]
// The fields carry the FMU's parameter names (`Jn`, `Ts`, `fspac_A`), as the C API promises.
#![allow(non_snake_case)]

use fsic::{ControllerOutput, ControllerParams, ParamSet, QMode};

/// Every parameter of the controller, named and ordered as the FMU's parameters (the units are
/// the FMU's). `fsic_params_default` fills in the FMU's start values.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FsicParams {
    /// Nominal inertia J_n of P_n = 1/(J_n s^2 + B_n s) [kg.m2], > 0.
    pub Jn: f64,
    /// Nominal viscous friction B_n [N.m.s/rad], >= 0.
    pub Bn: f64,
    /// Proportional gain of C(s) = Kp + Kd s [N.m/rad], >= 0.
    pub Kp: f64,
    /// Derivative gain of C(s) = Kp + Kd s [N.m.s/rad], >= 0.
    pub Kd: f64,
    /// Q filter of the disturbance observer: 0 = none (PD only), 1 = conventional DOB,
    /// 2 = FSIC impedance shaping, 3 = FSPAC; fixed once initialised.
    pub q_mode: i32,
    /// Cut-off time constant of the conventional and impedance-shaping Q [s], > 0.
    pub tau_q: f64,
    /// Right-half-plane zero 1/tau_u of the impedance-shaping Q [s], > 0.
    pub tau_u: f64,
    /// Lag 1/tau_l of the impedance-shaping Q [s], > 0.
    pub tau_l: f64,
    /// FSPAC inner Q_i = 1/(tau_qi s + 1) [s], > 0.
    pub tau_qi: f64,
    /// FSPAC outer Q_o = 1/(tau_qo s + 1) [s], > 0.
    pub tau_qo: f64,
    /// FSPAC assist gain A in Q = Q_i - A Q_o P_M [N.m.s/rad], any finite value.
    pub fspac_A: f64,
    /// FSPAC model inertia M of P_M = 1/(M s + D) [kg.m2], > 0.
    pub fspac_M: f64,
    /// FSPAC model damping D of P_M = 1/(M s + D) [N.m.s/rad], > 0.
    pub fspac_D: f64,
    /// 1: add the feedforward F[theta_ref] to the command, 0: do not.
    pub feedforward: i32,
    /// Time constant of the feedforward filter [s], > 0.
    pub tau_f: f64,
    /// Time constant of the velocity low-pass [s], >= 0 (0 = off).
    pub tau_v: f64,
    /// Command saturation [N.m], > 0.
    pub tau_max: f64,
    /// Sample period [s], > 0: fsic_step must be called once every Ts; fixed once initialised.
    pub Ts: f64,
}

/// The outputs of one tick, as the FMU's outputs after fmi2DoStep.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FsicOutputs {
    /// Torque command u_sat [N.m], to be applied until the next tick.
    pub tau: f64,
    /// Disturbance-observer estimate of the external torque [N.m].
    pub d_hat: f64,
    /// Velocity estimate [rad/s].
    pub omega_hat: f64,
    /// Tracking error theta_ref - theta [rad].
    pub error: f64,
    /// PD feedback [N.m].
    pub u_fb: f64,
    /// Feedforward [N.m] (0 when feedforward is off).
    pub u_ff: f64,
    /// 1 when the command was clamped to +-tau_max at this tick, else 0.
    pub saturated: i32,
}

/// Position of the parameter `name` in `ControllerParams::TABLE` (and so of its field here);
/// every name the maths crate reports is in the table.
pub(crate) fn index_of(name: &str) -> usize {
    ControllerParams::TABLE
        .iter()
        .position(|p| p.name == name)
        .unwrap_or(0)
}

/// Why a struct from C is not a parameter set yet: the index of the field at fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct BadField(pub(crate) usize);

impl FsicParams {
    /// The parameters of `p` as the C struct.
    pub fn from_params(p: &ControllerParams) -> Self {
        FsicParams {
            Jn: p.jn,
            Bn: p.bn,
            Kp: p.kp,
            Kd: p.kd,
            q_mode: p.q_mode.code(),
            tau_q: p.tau_q,
            tau_u: p.tau_u,
            tau_l: p.tau_l,
            tau_qi: p.tau_qi,
            tau_qo: p.tau_qo,
            fspac_A: p.fspac_a,
            fspac_M: p.fspac_m,
            fspac_D: p.fspac_d,
            feedforward: i32::from(p.feedforward),
            tau_f: p.tau_f,
            tau_v: p.tau_v,
            tau_max: p.tau_max,
            Ts: p.ts,
        }
    }

    /// The parameter set, when `q_mode` is a mode and `feedforward` a flag; the ranges are
    /// checked when the filters are built.
    pub(crate) fn to_params(self) -> Result<ControllerParams, BadField> {
        let q_mode = QMode::try_from(self.q_mode).map_err(|_| BadField(index_of("q_mode")))?;
        let feedforward = match self.feedforward {
            0 => false,
            1 => true,
            _ => return Err(BadField(index_of("feedforward"))),
        };
        Ok(ControllerParams {
            jn: self.Jn,
            bn: self.Bn,
            kp: self.Kp,
            kd: self.Kd,
            q_mode,
            tau_q: self.tau_q,
            tau_u: self.tau_u,
            tau_l: self.tau_l,
            tau_qi: self.tau_qi,
            tau_qo: self.tau_qo,
            fspac_a: self.fspac_A,
            fspac_m: self.fspac_M,
            fspac_d: self.fspac_D,
            feedforward,
            tau_f: self.tau_f,
            tau_v: self.tau_v,
            tau_max: self.tau_max,
            ts: self.Ts,
        })
    }
}

impl From<ControllerOutput> for FsicOutputs {
    fn from(o: ControllerOutput) -> Self {
        FsicOutputs {
            tau: o.tau,
            d_hat: o.d_hat,
            omega_hat: o.omega_hat,
            error: o.error,
            u_fb: o.u_fb,
            u_ff: o.u_ff,
            saturated: i32::from(o.saturated),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_go_both_ways() {
        let c = FsicParams::from_params(&ControllerParams::DEFAULT);
        assert_eq!(c.to_params(), Ok(ControllerParams::DEFAULT));
        assert_eq!(c.q_mode, 2);
        assert_eq!(c.feedforward, 1);
    }

    /// With `to_params` held to the names by the C test `fields.rs`, a round trip with a
    /// distinct value in every parameter holds `from_params` to them too.
    #[test]
    fn distinct_values_go_both_ways() {
        let mut p = ControllerParams::DEFAULT;
        for (i, param) in ControllerParams::TABLE.iter().enumerate() {
            let value = match param.default_value() {
                param_table::Value::Real(_) => param_table::Value::Real(0.001 * (i + 1) as f64),
                v => v,
            };
            param.set(&mut p, value).unwrap();
        }
        p.q_mode = QMode::Conventional;
        p.feedforward = false;
        let c = FsicParams::from_params(&p);
        assert_eq!(
            (c.q_mode, c.feedforward, c.Jn, c.Ts),
            (1, 0, 0.001, 0.001 * 18.0)
        );
        assert_eq!(c.to_params(), Ok(p));
    }

    #[test]
    fn a_mode_or_flag_that_does_not_exist_names_its_field() {
        let c = FsicParams::from_params(&ControllerParams::DEFAULT);
        let bad_mode = FsicParams { q_mode: 4, ..c };
        assert_eq!(bad_mode.to_params(), Err(BadField(4)));
        let bad_flag = FsicParams {
            feedforward: 2,
            ..c
        };
        assert_eq!(bad_flag.to_params(), Err(BadField(13)));
        assert_eq!(ControllerParams::TABLE[13].name, "feedforward");
    }
}
