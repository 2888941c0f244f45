//! The controller in the caller's memory: what each entry point does once the FFI module has
//! checked its pointers, in safe code.
//!
//! An [`Instance`] is the controller with a tag in front, which `fsic_init` writes last and the
//! other entry points check first, so that memory that was never set up (zeroed, or another
//! object) is refused with `FSIC_E_NOT_INITIALISED` rather than used. The controller is plain
//! data (fixed-size arrays and numbers, no pointer into itself), so the caller may copy the
//! memory of an initialised instance with `memcpy` and use the copy.

#![forbid(unsafe_code)]

use fsic::{Controller, ControllerParams, ParamSet};

use crate::params::{FsicOutputs, FsicParams};
use crate::status::{code_of, FSIC_E_DIVERGED, FSIC_E_INPUT, FSIC_OK};

/// The tag of an initialised instance ("FSIC" and a layout version).
pub(crate) const TAG: u64 = 0x4653_4943_0000_0001;

/// The memory layout behind the C API's `void *ctl`.
#[repr(C)]
#[derive(Debug, Clone)]
pub(crate) struct Instance {
    /// [`TAG`] once initialised; anything else is refused.
    pub(crate) tag: u64,
    controller: Controller,
}

/// `fsic_params_default`.
pub(crate) fn default_params() -> FsicParams {
    FsicParams::from_params(&<ControllerParams as ParamSet>::DEFAULT)
}

impl Instance {
    /// `fsic_init`: a controller before its first tick, or the code of the first refusal.
    pub(crate) fn new(p: &FsicParams) -> Result<Instance, i32> {
        let params = p.to_params()?;
        let prepared = params.prepare().map_err(|e| code_of(&e))?;
        Ok(Instance {
            tag: TAG,
            controller: Controller::from_prepared(prepared),
        })
    }

    /// `fsic_step`: one tick, its code and the outputs to hand over. A non-finite input is
    /// refused, changes nothing and gives no outputs; a state that stopped being finite gives
    /// its outputs with `FSIC_E_DIVERGED`, as the FMU gives its outputs with an error.
    pub(crate) fn step(&mut self, theta_ref: f64, theta: f64) -> (i32, Option<FsicOutputs>) {
        if !(theta_ref.is_finite() && theta.is_finite()) {
            return (FSIC_E_INPUT, None);
        }
        let o = self.controller.step(theta_ref, theta);
        let code = if o.tau.is_finite() && o.d_hat.is_finite() {
            FSIC_OK
        } else {
            FSIC_E_DIVERGED
        };
        (code, Some(FsicOutputs::from(o)))
    }

    /// `fsic_retune`: the FMU's rules for its tunable parameters (`q_mode` and `Ts` fixed);
    /// nothing changes on a refusal.
    pub(crate) fn retune(&mut self, p: &FsicParams) -> i32 {
        let params = match p.to_params() {
            Ok(params) => params,
            Err(bad) => return bad.into(),
        };
        match self.controller.retune(&params) {
            Ok(()) => FSIC_OK,
            Err(e) => code_of(&e),
        }
    }

    /// `fsic_reset`: back to before the first tick, parameters kept.
    pub(crate) fn reset(&mut self) {
        self.controller.reset();
    }
}
