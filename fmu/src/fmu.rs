//! The FMI face of the FSIC controller, for FMI 2.0 and FMI 3.0 alike: the variable table
//! (declared once; value references, XML, start values and documentation come from it) and the
//! mapping of [`Values`] onto [`ControllerParams`] and [`Controller`]. The control law knows
//! nothing of FMI.
//!
//! Step semantics: a communication step that is a whole multiple `n Ts` (`n >= 1`, within 1e-9
//! relative, as [`ticks`] decides) runs `n` controller ticks with the inputs set before the call
//! held, exactly as `n` steps of `Ts` with the same inputs would; any other step is refused with
//! a usage error and changes nothing. With `H = Ts` this is FSIC-MATH section 3's one tick per
//! step: DoStep(t, Ts) takes the inputs as the samples at t, and `tau` then holds the new
//! command `u_sat_k` until the next step; before the first step `tau = 0`. A master that steps
//! the controller before the plant (Gauss-Seidel) gets a zero-delay sampled loop; Jacobi gives
//! a one-sample delay. A longer step is what a fixed-step master whose step the user did not
//! set takes (the FMU Compliance Checker's default 0.02 s): the controller still samples at
//! `Ts`, on inputs held over the whole step.

use fmi_export::{
    boolean, real, Model, ModelInfo, ParameterError, StepError, StepOutcome, Values, Variable,
};
use fsic::{Controller, ControllerOutput, ControllerParams, ParamError, Prepared};

/// Relative tolerance between the communication step and a whole multiple of `Ts`.
pub const STEP_TOLERANCE: f64 = 1e-9;

/// The most ticks one communication step may run (as many as the plant's substeps).
pub const MAX_TICKS: u64 = 10_000_000;

/// How many controller ticks a communication step `h` runs at the sample period `ts`: `n` when
/// `h` is within `STEP_TOLERANCE` (relative) of `n ts` for a whole `n >= 1`, `None` otherwise.
pub fn ticks(h: f64, ts: f64) -> Option<u64> {
    let n = (h / ts).round();
    (n >= 1.0 && (h - n * ts).abs() <= STEP_TOLERANCE * n * ts).then_some(n as u64)
}

fmi_export::declare_variables! {
    /// Value references of the FSIC controller: the inputs and outputs below, then every
    /// parameter of [`ControllerParams`] in its table's order from [`vr::PARAMETERS`] on.
    pub mod vr;
    pub static VARIABLES;
    parameters: ControllerParams;
    THETA_REF: f64 = Variable::input("theta_ref", real("rad", 0.0), "Reference angle r"),
    THETA: f64 = Variable::input("theta", real("rad", 0.0), "Measured joint angle y"),
    TAU: f64 = Variable::output("tau", real("N.m", 0.0),
        "Torque command u_sat (0 before the first step), held until the next step"),
    D_HAT: f64 = Variable::output("d_hat", real("N.m", 0.0),
        "Disturbance-observer estimate of the external torque, G_y[omega_hat] - Q[u_sat]"),
    OMEGA_HAT: f64 = Variable::output("omega_hat", real("rad/s", 0.0),
        "Velocity estimate (theta_k - theta_{k-1})/Ts, low-passed when tau_v > 0"),
    ERROR: f64 = Variable::output("error", real("rad", 0.0), "Tracking error theta_ref - theta"),
    U_FB: f64 = Variable::output("u_fb", real("N.m", 0.0), "PD feedback Kp e + Kd (e_k - e_{k-1})/Ts"),
    U_FF: f64 = Variable::output("u_ff", real("N.m", 0.0),
        "Feedforward F[theta_ref], F(s) = (Jn s^2 + Bn s)/(tau_f s + 1)^2 (0 when off)"),
    SATURATED: bool = Variable::output("saturated", boolean(false),
        "True when the command was clamped to +-tau_max at the last step"),
}

fn param_error(e: ParamError) -> ParameterError {
    ParameterError {
        variable: e.parameter().unwrap_or("filter time constants"),
        message: e.to_string(),
    }
}

/// The parameter set the values describe.
fn params(v: &Values) -> Result<ControllerParams, ParameterError> {
    v.params(vr::PARAMETERS)
        .map_err(|e| param_error(ParamError::Range(e)))
}

fn write_outputs(o: &ControllerOutput, v: &mut Values) {
    v.set_real(vr::TAU, o.tau);
    v.set_real(vr::D_HAT, o.d_hat);
    v.set_real(vr::OMEGA_HAT, o.omega_hat);
    v.set_real(vr::ERROR, o.error);
    v.set_real(vr::U_FB, o.u_fb);
    v.set_real(vr::U_FF, o.u_ff);
    v.set_boolean(vr::SATURATED, o.saturated);
}

/// The FSIC controller as an FMU model.
#[derive(Debug, Clone)]
pub struct FsicControllerFmu {
    controller: Controller,
}

impl Model for FsicControllerFmu {
    const INFO: ModelInfo = ModelInfo {
        model_name: "fsic_controller",
        model_identifier: "fsic_controller",
        description: "Frequency-shaped impedance control: PD feedback, feedforward and a disturbance \
                      observer whose Q filter shapes the joint's impedance",
        version: env!("CARGO_PKG_VERSION"),
        can_handle_variable_communication_step_size: false,
        default_start_time: 0.0,
        default_stop_time: 10.0,
        default_step_size: ControllerParams::DEFAULT.ts,
        build_id: fsic::BUILD_ID,
        documentation: "Two-degree-of-freedom control of a torque-driven joint with a disturbance \
observer (FSIC, paper Fig. 2): u = Kp e + Kd de/dt + F[theta_ref] - d_hat, with d_hat = \
G_y[omega_hat] - Q[u_sat], G_y(s) = Q(s) (Jn s + Bn) discretised by Tustin and Q(s) by ZOH, so the \
observer sees the torque actually applied (after the clamp to +-tau_max). q_mode selects Q: none (PD \
only), conventional 1/(tau_q s + 1), fsic (-tau_u s + 1)/((tau_l s + 1)(tau_q s + 1)) which makes the \
joint stiff at low frequency and compliant to a push in the 0.3 to 3 Hz band, or the FSPAC equivalent \
Q_i - A Q_o P_M.\n\n\
Step semantics: the controller ticks every Ts. A communication step that is a whole multiple n Ts \
(within 1e-9 relative) runs n ticks with the inputs set before the call held, exactly as n steps of \
Ts with the same inputs; any other step is refused with an Error status. \
canHandleVariableCommunicationStepSize=false and DefaultExperiment stepSize = Ts: a master should \
take one constant step, Ts for the controller the paper describes. DoStep(t, Ts) takes the inputs \
set before the call as the samples at t and tau then holds the new command until the next step; \
tau = 0 before the first step. A master that steps the controller before the plant (Gauss-Seidel) \
gets a zero-delay sampled loop; Jacobi gives a one-sample delay.\n\n\
Start: bumpless, every filter starts in the steady state of its first input. Tuning: gains, filter \
time constants, tau_max and feedforward may be changed between steps; the filters are rebuilt \
without allocation and each continues from its current output. q_mode and Ts are fixed. Bad values \
(Ts <= 0, non-positive time constants, negative tau_v, Jn <= 0, NaN or infinite values) are refused \
with a message naming the parameter.",
    };
    const VARIABLES: &'static [Variable] = &VARIABLES;
    type Tuning = Prepared;

    fn prepare(values: &Values) -> Result<Self, ParameterError> {
        let p = params(values)?.prepare().map_err(param_error)?;
        Ok(FsicControllerFmu {
            controller: Controller::from_prepared(p),
        })
    }

    fn write_outputs(&self, values: &mut Values) {
        write_outputs(&self.controller.output(), values);
    }

    fn prepare_retune(&self, values: &Values) -> Result<Prepared, ParameterError> {
        self.controller
            .prepare_retune(&params(values)?)
            .map_err(param_error)
    }

    fn apply_retune(&mut self, tuning: Prepared) {
        self.controller.apply_retune(tuning);
    }

    fn do_step(&mut self, values: &mut Values, _t: f64, h: f64) -> Result<StepOutcome, StepError> {
        let ts = self.controller.params().ts;
        let Some(n) = ticks(h, ts) else {
            return Err(StepError::Usage(format!(
                "the communication step {h} s is not the sample period Ts = {ts} s nor a whole \
                 multiple of it: the controller ticks every Ts, so the master must step it with \
                 H = n Ts"
            )));
        };
        if n > MAX_TICKS {
            return Err(StepError::Usage(format!(
                "the communication step {h} s would run {n} ticks of Ts = {ts} s, more than \
                 {MAX_TICKS}"
            )));
        }
        let (theta_ref, theta) = (values.real(vr::THETA_REF), values.real(vr::THETA));
        for _ in 0..n {
            let out = self.controller.step(theta_ref, theta);
            write_outputs(&out, values);
            if !(out.tau.is_finite() && out.d_hat.is_finite()) {
                return Err(StepError::Model(format!(
                    "the controller state is no longer finite (tau = {}, d_hat = {})",
                    out.tau, out.d_hat
                )));
            }
        }
        Ok(StepOutcome::Complete)
    }

    fn state_len(&self) -> usize {
        self.controller.state_len()
    }

    fn save_state(&self, out: &mut [f64]) {
        // The layer sizes `out` with state_len(), so the length check cannot fail here.
        let _ = self.controller.save_state(out);
    }

    fn load_state(&mut self, words: &[f64]) -> Result<(), String> {
        self.controller.load_state(words).map_err(|e| e.to_string())
    }
}
