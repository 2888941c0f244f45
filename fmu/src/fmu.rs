//! The FMI 2.0 face of the FSIC controller: the variable table (declared once; value
//! references, XML, start values and documentation come from it) and the mapping of
//! [`Values`] onto [`ControllerParams`] and [`Controller`]. The control law knows nothing of FMI.
//!
//! Step semantics (FSIC-MATH section 3, "Sampling"): one controller tick per fmi2DoStep, so the
//! communication step must equal `Ts` (within 1e-9 relative; anything else is refused with
//! fmi2Error and changes nothing). fmi2DoStep(t, Ts) takes the inputs set before the call as the
//! samples at t, and `tau` then holds the new command `u_sat_k` until the next step; before the
//! first step `tau = 0`. A master that steps the controller before the plant (Gauss-Seidel) gets
//! a zero-delay sampled loop; Jacobi gives a one-sample delay.

use fmi2::{
    boolean, integer_in, real, Model, ModelInfo, ParameterError, StepError, StepOutcome, Values,
    Variable,
};

use crate::controller::{Controller, ControllerOutput, ControllerParams, ParamError, QMode};

const D: ControllerParams = ControllerParams::DEFAULT;

/// Relative tolerance between the communication step and `Ts`.
pub const STEP_TOLERANCE: f64 = 1e-9;

fmi2::declare_variables! {
    /// Value references of the FSIC controller.
    pub mod vr;
    pub static VARIABLES;
    THETA_REF = Variable::input("theta_ref", real("rad", 0.0), "Reference angle r"),
    THETA = Variable::input("theta", real("rad", 0.0), "Measured joint angle y"),
    TAU = Variable::output("tau", real("N.m", 0.0),
        "Torque command u_sat (0 before the first step), held until the next step"),
    D_HAT = Variable::output("d_hat", real("N.m", 0.0),
        "Disturbance-observer estimate of the external torque, G_y[omega_hat] - Q[u_sat]"),
    OMEGA_HAT = Variable::output("omega_hat", real("rad/s", 0.0),
        "Velocity estimate (theta_k - theta_{k-1})/Ts, low-passed when tau_v > 0"),
    ERROR = Variable::output("error", real("rad", 0.0), "Tracking error theta_ref - theta"),
    U_FB = Variable::output("u_fb", real("N.m", 0.0), "PD feedback Kp e + Kd (e_k - e_{k-1})/Ts"),
    U_FF = Variable::output("u_ff", real("N.m", 0.0),
        "Feedforward F[theta_ref], F(s) = (Jn s^2 + Bn s)/(tau_f s + 1)^2 (0 when off)"),
    SATURATED = Variable::output("saturated", boolean(false),
        "True when the command was clamped to +-tau_max at the last step"),
    JN = Variable::parameter("Jn", real("kg.m2", D.jn), "Nominal inertia J_n of P_n = 1/(J_n s^2 + B_n s)").tunable(),
    BN = Variable::parameter("Bn", real("N.m.s/rad", D.bn), "Nominal viscous friction B_n").tunable(),
    KP = Variable::parameter("Kp", real("N.m/rad", D.kp), "Proportional gain of C(s) = Kp + Kd s").tunable(),
    KD = Variable::parameter("Kd", real("N.m.s/rad", D.kd), "Derivative gain of C(s) = Kp + Kd s").tunable(),
    Q_MODE = Variable::parameter("q_mode", integer_in(D.q_mode as i32, 0, 3),
        "Q filter of the disturbance observer: 0 = none (PD only), 1 = conventional DOB, 2 = FSIC impedance shaping, 3 = FSPAC"),
    TAU_Q = Variable::parameter("tau_q", real("s", D.tau_q),
        "Cut-off time constant of the conventional and impedance-shaping Q (paper: 1/(2 pi 3))").tunable(),
    TAU_U = Variable::parameter("tau_u", real("s", D.tau_u),
        "Right-half-plane zero 1/tau_u of the impedance-shaping Q (paper: 1/(2 pi 0.5))").tunable(),
    TAU_L = Variable::parameter("tau_l", real("s", D.tau_l),
        "Lag 1/tau_l of the impedance-shaping Q (paper: 1/(2 pi 0.7)); tau_l = tau_u is all-pass").tunable(),
    TAU_QI = Variable::parameter("tau_qi", real("s", D.tau_qi), "FSPAC inner Q_i = 1/(tau_qi s + 1)").tunable(),
    TAU_QO = Variable::parameter("tau_qo", real("s", D.tau_qo), "FSPAC outer Q_o = 1/(tau_qo s + 1)").tunable(),
    FSPAC_A = Variable::parameter("fspac_A", real("N.m.s/rad", D.fspac_a),
        "FSPAC assist gain A in Q = Q_i - A Q_o P_M").tunable(),
    FSPAC_M = Variable::parameter("fspac_M", real("kg.m2", D.fspac_m),
        "FSPAC model inertia M of P_M = 1/(M s + D)").tunable(),
    FSPAC_D = Variable::parameter("fspac_D", real("N.m.s/rad", D.fspac_d),
        "FSPAC model damping D of P_M = 1/(M s + D)").tunable(),
    FEEDFORWARD = Variable::parameter("feedforward", boolean(D.feedforward),
        "Add the feedforward F[theta_ref] to the command").tunable(),
    TAU_F = Variable::parameter("tau_f", real("s", D.tau_f),
        "Time constant of the feedforward filter (1/(2 pi 50) s)").tunable(),
    TAU_V = Variable::parameter("tau_v", real("s", D.tau_v),
        "Time constant of the velocity low-pass (0 = off)").tunable(),
    TAU_MAX = Variable::parameter("tau_max", real("N.m", D.tau_max), "Command saturation").tunable(),
    TS = Variable::parameter("Ts", real("s", D.ts),
        "Sample period; the communication step must equal it"),
}

fn param_error(e: ParamError) -> ParameterError {
    ParameterError {
        variable: e.parameter().unwrap_or("filter time constants"),
        message: e.to_string(),
    }
}

/// The parameter set the values describe.
fn params(v: &Values) -> Result<ControllerParams, ParameterError> {
    let q_mode = QMode::try_from(v.integer(vr::Q_MODE)).map_err(|e| ParameterError {
        variable: "q_mode",
        message: e.to_string(),
    })?;
    Ok(ControllerParams {
        jn: v.real(vr::JN),
        bn: v.real(vr::BN),
        kp: v.real(vr::KP),
        kd: v.real(vr::KD),
        q_mode,
        tau_q: v.real(vr::TAU_Q),
        tau_u: v.real(vr::TAU_U),
        tau_l: v.real(vr::TAU_L),
        tau_qi: v.real(vr::TAU_QI),
        tau_qo: v.real(vr::TAU_QO),
        fspac_a: v.real(vr::FSPAC_A),
        fspac_m: v.real(vr::FSPAC_M),
        fspac_d: v.real(vr::FSPAC_D),
        feedforward: v.boolean(vr::FEEDFORWARD),
        tau_f: v.real(vr::TAU_F),
        tau_v: v.real(vr::TAU_V),
        tau_max: v.real(vr::TAU_MAX),
        ts: v.real(vr::TS),
    })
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
        default_step_size: D.ts,
        documentation: "Two-degree-of-freedom control of a torque-driven joint with a disturbance \
observer (FSIC, paper Fig. 2): u = Kp e + Kd de/dt + F[theta_ref] - d_hat, with d_hat = \
G_y[omega_hat] - Q[u_sat], G_y(s) = Q(s) (Jn s + Bn) discretised by Tustin and Q(s) by ZOH, so the \
observer sees the torque actually applied (after the clamp to +-tau_max). q_mode selects Q: none (PD \
only), conventional 1/(tau_q s + 1), fsic (-tau_u s + 1)/((tau_l s + 1)(tau_q s + 1)) which makes the \
joint stiff at low frequency and compliant to a push in the 0.3 to 3 Hz band, or the FSPAC equivalent \
Q_i - A Q_o P_M.\n\n\
Step semantics: one controller tick per fmi2DoStep. The communication step must equal Ts (within \
1e-9 relative; anything else is refused with fmi2Error), hence \
canHandleVariableCommunicationStepSize=false and DefaultExperiment stepSize = Ts. fmi2DoStep(t, Ts) \
takes the inputs set before the call as the samples at t and tau then holds the new command until \
the next step; tau = 0 before the first step. A master that steps the controller before the plant \
(Gauss-Seidel) gets a zero-delay sampled loop; Jacobi gives a one-sample delay.\n\n\
Start: bumpless, every filter starts in the steady state of its first input. Tuning: gains, filter \
time constants, tau_max and feedforward may be changed between steps; the filters are rebuilt \
without allocation and each continues from its current output. q_mode and Ts are fixed. Bad values \
(Ts <= 0, non-positive time constants, negative tau_v, Jn <= 0, NaN or infinite values) are refused \
with a message naming the parameter.",
    };
    const VARIABLES: &'static [Variable] = VARIABLES;

    fn new() -> Self {
        FsicControllerFmu {
            controller: Controller::new(&ControllerParams::DEFAULT)
                .expect("the default controller parameters are valid"),
        }
    }

    fn check(values: &Values) -> Result<(), ParameterError> {
        let p = params(values)?;
        p.validate().map_err(param_error)?;
        p.discrete_filters().map(|_| ()).map_err(param_error)
    }

    fn initialize(&mut self, values: &mut Values) -> Result<(), String> {
        let p = params(values).map_err(|e| e.to_string())?;
        self.controller = Controller::new(&p).map_err(|e| e.to_string())?;
        write_outputs(&self.controller.output(), values);
        Ok(())
    }

    fn retune(&mut self, values: &Values) -> Result<(), String> {
        let p = params(values).map_err(|e| e.to_string())?;
        self.controller.retune(&p).map_err(|e| e.to_string())
    }

    fn do_step(&mut self, values: &mut Values, _t: f64, h: f64) -> Result<StepOutcome, StepError> {
        let ts = self.controller.params().ts;
        if (h - ts).abs() > STEP_TOLERANCE * ts {
            return Err(StepError::Usage(format!(
                "the communication step {h} s is not the sample period Ts = {ts} s: the \
                 controller ticks once per step, so the master must step it with H = Ts"
            )));
        }
        let out = self
            .controller
            .step(values.real(vr::THETA_REF), values.real(vr::THETA));
        write_outputs(&out, values);
        if !(out.tau.is_finite() && out.d_hat.is_finite()) {
            return Err(StepError::Model(format!(
                "the controller state is no longer finite (tau = {}, d_hat = {})",
                out.tau, out.d_hat
            )));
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

    fn load_state(&mut self, values: &Values, words: &[f64]) -> Result<(), String> {
        let p = params(values).map_err(|e| e.to_string())?;
        let mut c = Controller::new(&p).map_err(|e| e.to_string())?;
        c.load_state(words).map_err(|e| e.to_string())?;
        self.controller = c;
        Ok(())
    }
}
