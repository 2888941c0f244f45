//! The status codes of the API and their texts: 0 for success, a negative code for every
//! refusal, and a static text for each, so that naming an error formats nothing and allocates
//! nothing (firmware may call `fsic_error_text` from its fault handler).
//!
//! A parameter out of range has a code of its own, `FSIC_E_PARAM - i` for the `i`-th field of
//! `FsicParams` (the order of the FMU's parameters), whose text names the field and its range.
//! The texts are written out below and a test holds each to the parameter table of the maths
//! crate (name and range in words), so that they cannot drift from the ranges `fsic` checks.

#![forbid(unsafe_code)]

use core::ffi::CStr;

use fsic::{ControllerParams, ParamError, ParamSet};

use crate::params::{index_of, BadField};

/// Success.
pub const FSIC_OK: i32 = 0;
/// A pointer argument is NULL.
pub const FSIC_E_NULL: i32 = -1;
/// The memory is not aligned to `fsic_align()`.
pub const FSIC_E_ALIGN: i32 = -2;
/// The memory does not hold a controller set up by `fsic_init`.
pub const FSIC_E_NOT_INITIALISED: i32 = -3;
/// `theta_ref` or `theta` is NaN or infinite; the controller did not tick.
pub const FSIC_E_INPUT: i32 = -4;
/// The controller's state is no longer finite (`tau` or `d_hat`); `fsic_reset` it.
pub const FSIC_E_DIVERGED: i32 = -5;
/// An internal error was caught at the boundary; the memory must be set up again by `fsic_init`.
pub const FSIC_E_INTERNAL: i32 = -6;
/// `fsic_retune` asked for another `q_mode`, which is fixed once the controller exists.
pub const FSIC_E_FIXED_Q_MODE: i32 = -7;
/// `fsic_retune` asked for another `Ts`, which is fixed once the controller exists.
pub const FSIC_E_FIXED_TS: i32 = -8;
/// The velocity low-pass cannot be realised at `Ts` from these parameters.
pub const FSIC_E_FILTER_VELOCITY: i32 = -10;
/// The observer filter G_y cannot be realised at `Ts` from these parameters.
pub const FSIC_E_FILTER_G_Y: i32 = -11;
/// The Q filter cannot be realised at `Ts` from these parameters.
pub const FSIC_E_FILTER_Q: i32 = -12;
/// The feedforward filter F cannot be realised at `Ts` from these parameters.
pub const FSIC_E_FILTER_F: i32 = -13;
/// `FSIC_E_PARAM - i`: field `i` of `FsicParams` (0 = `Jn`, in declaration order) is outside
/// its range or not finite.
pub const FSIC_E_PARAM: i32 = -100;

/// Number of parameters, the fields of `FsicParams`.
const N_PARAMS: usize = <ControllerParams as ParamSet>::TABLE.len();

/// The text of a refused parameter, in the order of the table (held to it by a test).
pub(crate) const PARAM_TEXTS: [&CStr; N_PARAMS] = [
    c"Jn is out of range: it must be finite and > 0",
    c"Bn is out of range: it must be finite and >= 0",
    c"Kp is out of range: it must be finite and >= 0",
    c"Kd is out of range: it must be finite and >= 0",
    c"q_mode is out of range: it must be in [0, 3]",
    c"tau_q is out of range: it must be finite and > 0",
    c"tau_u is out of range: it must be finite and > 0",
    c"tau_l is out of range: it must be finite and > 0",
    c"tau_qi is out of range: it must be finite and > 0",
    c"tau_qo is out of range: it must be finite and > 0",
    c"fspac_A is out of range: it must be finite",
    c"fspac_M is out of range: it must be finite and > 0",
    c"fspac_D is out of range: it must be finite and > 0",
    c"feedforward is out of range: it must be 0 (off) or 1 (on)",
    c"tau_f is out of range: it must be finite and > 0",
    c"tau_v is out of range: it must be finite and >= 0",
    c"tau_max is out of range: it must be finite and > 0",
    c"Ts is out of range: it must be finite and > 0",
];

/// The code of the parameter at `index`.
pub(crate) const fn param_code(index: usize) -> i32 {
    FSIC_E_PARAM - index as i32
}

impl From<BadField> for i32 {
    fn from(BadField(index): BadField) -> i32 {
        param_code(index)
    }
}

/// The code of a refused parameter set.
pub(crate) fn code_of(e: &ParamError) -> i32 {
    match e {
        ParamError::Range(r) => param_code(index_of(r.name)),
        ParamError::Fixed { name: "q_mode", .. } => FSIC_E_FIXED_Q_MODE,
        ParamError::Fixed { .. } => FSIC_E_FIXED_TS,
        ParamError::Filter { filter, .. } | ParamError::Order { filter, .. } => match *filter {
            "velocity" => FSIC_E_FILTER_VELOCITY,
            "G_y" => FSIC_E_FILTER_G_Y,
            "Q" => FSIC_E_FILTER_Q,
            _ => FSIC_E_FILTER_F,
        },
    }
}

/// The text of `code`, for every code (an unknown one says so).
pub(crate) fn text(code: i32) -> &'static CStr {
    match code {
        FSIC_OK => c"success",
        FSIC_E_NULL => c"a pointer argument is NULL",
        FSIC_E_ALIGN => c"the controller memory is not aligned to fsic_align()",
        FSIC_E_NOT_INITIALISED => c"the memory does not hold a controller set up by fsic_init",
        FSIC_E_INPUT => c"theta_ref or theta is NaN or infinite: the controller did not tick",
        FSIC_E_DIVERGED => {
            c"the controller state is no longer finite (tau or d_hat): call fsic_reset"
        }
        FSIC_E_INTERNAL => {
            c"internal error caught at the boundary: set the memory up again with fsic_init"
        }
        FSIC_E_FIXED_Q_MODE => c"q_mode is fixed once the controller exists: fsic_init anew",
        FSIC_E_FIXED_TS => c"Ts is fixed once the controller exists: fsic_init anew",
        FSIC_E_FILTER_VELOCITY => {
            c"the velocity filter cannot be realised at Ts: tau_v is too small or too large"
        }
        FSIC_E_FILTER_G_Y => {
            c"the G_y filter cannot be realised at Ts: a time constant is too small or too large"
        }
        FSIC_E_FILTER_Q => {
            c"the Q filter cannot be realised at Ts: a time constant is too small or too large"
        }
        FSIC_E_FILTER_F => {
            c"the F filter cannot be realised at Ts: tau_f is too small or too large"
        }
        c if c <= FSIC_E_PARAM && c > FSIC_E_PARAM - N_PARAMS as i32 => {
            PARAM_TEXTS[(FSIC_E_PARAM - c) as usize]
        }
        _ => c"unknown fsic status code",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use param_table::Field;

    #[test]
    fn parameter_texts_name_each_field_and_its_range() {
        for (i, p) in ControllerParams::TABLE.iter().enumerate() {
            let rule = match (p.field, p.rule()) {
                (Field::Boolean { .. }, _) => "0 (off) or 1 (on)".to_string(),
                (Field::Integer { .. }, Some(rule)) => rule,
                (Field::Real { .. }, Some(rule)) => format!("finite and {rule}"),
                (_, None) => "finite".to_string(),
            };
            let want = format!("{} is out of range: it must be {rule}", p.name);
            assert_eq!(PARAM_TEXTS[i].to_str(), Ok(want.as_str()), "field {i}");
            assert_eq!(text(param_code(i)), PARAM_TEXTS[i]);
        }
    }

    #[test]
    fn every_code_has_its_own_text() {
        let codes = [
            FSIC_OK,
            FSIC_E_NULL,
            FSIC_E_ALIGN,
            FSIC_E_NOT_INITIALISED,
            FSIC_E_INPUT,
            FSIC_E_DIVERGED,
            FSIC_E_INTERNAL,
            FSIC_E_FIXED_Q_MODE,
            FSIC_E_FIXED_TS,
            FSIC_E_FILTER_VELOCITY,
            FSIC_E_FILTER_G_Y,
            FSIC_E_FILTER_Q,
            FSIC_E_FILTER_F,
        ];
        let unknown = text(1);
        assert_eq!(unknown, c"unknown fsic status code");
        let mut seen: Vec<&CStr> = codes.iter().map(|&c| text(c)).collect();
        seen.extend(PARAM_TEXTS);
        seen.push(unknown);
        let n = seen.len();
        seen.sort();
        seen.dedup();
        assert_eq!(seen.len(), n, "two codes share a text");
        assert_eq!(text(param_code(N_PARAMS)), unknown);
        assert_eq!(text(-9), unknown);
    }
}
