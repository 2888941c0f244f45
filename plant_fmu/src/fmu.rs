//! The FMI 2.0 face of the joint plant: the variable table (declared once; value references,
//! XML, start values and documentation all come from it) and the mapping of [`Values`] onto
//! [`PlantParams`] and [`Plant`]. The dynamics know nothing of FMI.
//!
//! Step semantics: inputs `tau` and `tau_ext` are held over each communication step; any step
//! size is accepted (`canHandleVariableCommunicationStepSize="true"`); outputs describe the end
//! of the last step and have no direct feedthrough. When the state stops being finite the step
//! returns fmi2Discard at the last good substep with fmi2Terminated = true.

use fmi2::{
    integer, integer_in, real, Model, ModelInfo, ParameterError, StepError, StepOutcome, Values,
    Variable,
};

use crate::{Plant, PlantModel, PlantParams, StepOutcome as PlantStep};

const D: PlantParams = PlantParams::DEFAULT;

fmi2::declare_variables! {
    /// Value references of the joint plant.
    pub mod vr;
    pub static VARIABLES;
    TAU = Variable::input("tau", real("N.m", 0.0), "Motor torque command, held over each step"),
    TAU_EXT = Variable::input("tau_ext", real("N.m", 0.0),
        "External torque on the link (the human push), held over each step"),
    THETA = Variable::output("theta", real("rad", 0.0),
        "Measured angle: motor encoder in link units, quantised to 2 pi/counts (model 1); the joint angle (model 0)")
        .computed_from(&["theta0", "counts", "model"]),
    OMEGA = Variable::output("omega", real("rad/s", 0.0), "Motor-side velocity (model 0: joint velocity)")
        .computed_from(&["omega0"]),
    THETA_LINK = Variable::output("theta_link", real("rad", 0.0), "Link angle (model 0: equal to theta)")
        .computed_from(&["theta0", "delta0", "model"]),
    OMEGA_LINK = Variable::output("omega_link", real("rad/s", 0.0), "Link velocity (model 0: equal to omega)")
        .computed_from(&["omega0"]),
    TAU_BELT = Variable::output("tau_belt", real("N.m", 0.0),
        "Belt torque tau_s at the end of the last step (model 0: 0, no belt)")
        .computed_from(&["delta0", "k_belt", "backlash", "model"]),
    TAU_MOTOR = Variable::output("tau_motor", real("N.m", 0.0),
        "Applied motor torque after current lag, saturation and droop (model 0: the command held over the last step)"),
    TAU_FRICTION = Variable::output("tau_friction", real("N.m", 0.0),
        "Total friction torque, viscous plus Stribeck, positive when it opposes positive motion (model 0: the viscous torque B omega)")
        .computed_from(&["omega0", "B", "B_m", "B_l", "Fc_m", "Fc_l", "Fs_ratio", "v_s", "eps", "model"]),
    MODEL = Variable::parameter("model", integer_in(D.model as i32, 0, 1),
        "Equations integrated: 0 = rigid linear (paper's nominal model), 1 = two-inertia nonlinear"),
    J = Variable::parameter("J", real("kg.m2", D.j), "Inertia of the rigid model"),
    B = Variable::parameter("B", real("N.m.s/rad", D.b), "Viscous damping of the rigid model"),
    THETA0 = Variable::parameter("theta0", real("rad", D.theta0), "Start angle (of the motor in model 1)"),
    OMEGA0 = Variable::parameter("omega0", real("rad/s", D.omega0), "Start velocity (of both inertias in model 1)"),
    J_M = Variable::parameter("J_m", real("kg.m2", D.j_m), "Motor-side inertia, reflected to the link"),
    J_L = Variable::parameter("J_l", real("kg.m2", D.j_l), "Link-side inertia"),
    B_M = Variable::parameter("B_m", real("N.m.s/rad", D.b_m), "Motor-side viscous damping"),
    B_L = Variable::parameter("B_l", real("N.m.s/rad", D.b_l), "Link-side viscous damping"),
    K_BELT = Variable::parameter("k_belt", real("N.m/rad", D.k_belt), "Belt stiffness"),
    C_BELT = Variable::parameter("c_belt", real("N.m.s/rad", D.c_belt), "Belt damping"),
    BACKLASH = Variable::parameter("backlash", real("rad", D.backlash), "Total backlash gap of the belt drive"),
    FC_M = Variable::parameter("Fc_m", real("N.m", D.fc_m), "Motor-side Coulomb friction"),
    FC_L = Variable::parameter("Fc_l", real("N.m", D.fc_l), "Link-side Coulomb friction"),
    FS_RATIO = Variable::parameter("Fs_ratio", real("", D.fs_ratio), "Static over Coulomb friction (both sides)"),
    V_S = Variable::parameter("v_s", real("rad/s", D.v_s), "Stribeck velocity"),
    EPS = Variable::parameter("eps", real("rad/s", D.eps), "Velocity scale of the tanh friction regularisation"),
    TAU_SAT = Variable::parameter("tau_sat", real("N.m", D.tau_sat), "Saturation of the commanded torque"),
    DROOP = Variable::parameter("droop", real("", D.droop),
        "Torque-constant droop a: tau_m = tau_i (1 - a (tau_i/tau_sat)^2), in [0, 1/3)"),
    TAU_CUR = Variable::parameter("tau_cur", real("s", D.tau_cur), "Time constant of the current loop"),
    COUNTS = Variable::parameter("counts", integer(D.counts), "Encoder counts per link revolution (0: no quantisation)"),
    DELTA0 = Variable::parameter("delta0", real("rad", D.delta0), "Start value of motor minus link angle"),
    H_MAX = Variable::parameter("h_max", real("s", D.h_max), "Largest internal integration substep of model 1"),
}

/// The parameter set the values describe (a `model` outside the enumeration stays as given
/// and is refused by [`PlantParams::validate`]).
fn params(v: &Values) -> Result<PlantParams, ParameterError> {
    let model = PlantModel::try_from(v.integer(vr::MODEL)).map_err(param_error)?;
    Ok(PlantParams {
        model,
        j: v.real(vr::J),
        b: v.real(vr::B),
        theta0: v.real(vr::THETA0),
        omega0: v.real(vr::OMEGA0),
        j_m: v.real(vr::J_M),
        j_l: v.real(vr::J_L),
        b_m: v.real(vr::B_M),
        b_l: v.real(vr::B_L),
        k_belt: v.real(vr::K_BELT),
        c_belt: v.real(vr::C_BELT),
        backlash: v.real(vr::BACKLASH),
        fc_m: v.real(vr::FC_M),
        fc_l: v.real(vr::FC_L),
        fs_ratio: v.real(vr::FS_RATIO),
        v_s: v.real(vr::V_S),
        eps: v.real(vr::EPS),
        tau_sat: v.real(vr::TAU_SAT),
        droop: v.real(vr::DROOP),
        tau_cur: v.real(vr::TAU_CUR),
        counts: v.integer(vr::COUNTS),
        delta0: v.real(vr::DELTA0),
        h_max: v.real(vr::H_MAX),
    })
}

fn param_error(e: crate::ParamError) -> ParameterError {
    ParameterError {
        variable: e.name(),
        message: e.to_string(),
    }
}

fn write_outputs(plant: &Plant, v: &mut Values) {
    let o = plant.outputs();
    v.set_real(vr::THETA, o.theta);
    v.set_real(vr::OMEGA, o.omega);
    v.set_real(vr::THETA_LINK, o.theta_link);
    v.set_real(vr::OMEGA_LINK, o.omega_link);
    v.set_real(vr::TAU_BELT, o.tau_belt);
    v.set_real(vr::TAU_MOTOR, o.tau_motor);
    v.set_real(vr::TAU_FRICTION, o.tau_friction);
}

/// The joint plant as an FMU model.
#[derive(Debug, Clone)]
pub struct JointPlantFmu {
    plant: Plant,
}

impl Model for JointPlantFmu {
    const INFO: ModelInfo = ModelInfo {
        model_name: "joint_plant",
        model_identifier: "joint_plant",
        description: "Robot joint: rigid linear J s^2 + B s (model 0) or belt-driven two-inertia \
                      joint with backlash, Stribeck friction, current lag, droop and encoder (model 1)",
        version: env!("CARGO_PKG_VERSION"),
        can_handle_variable_communication_step_size: true,
        default_start_time: 0.0,
        default_stop_time: 10.0,
        default_step_size: 1e-3,
        documentation: "A torque-driven robot joint for the FSIC experiments. All quantities are \
referred to the link side. Inputs tau (command) and tau_ext (external torque on the link) are held \
over each communication step; any step size is accepted. Outputs describe the end of the last step \
and have no direct feedthrough.\n\n\
model = 0 (rigid): J theta'' + B theta' = tau + tau_ext, integrated exactly (the closed form of the matrix exponential of the step) for \
the held inputs; theta = theta_link, omega = omega_link, tau_belt = 0, tau_motor is the command \
held over the last step and tau_friction the viscous torque B omega.\n\n\
model = 1 (two-inertia): motor and link inertias coupled by a belt with backlash (no torque in the \
gap, no pulling, damping limited by the spring part so the belt torque is continuous at contact), \
Stribeck friction with a tanh regularisation on both sides, a first-order current loop, torque \
saturation and droop, and an encoder on the motor quantised to 2 pi/counts. Each step is split into \
n = ceil(H/h_max - 1e-9) equal RK4 substeps, never longer than the stability bound of the fastest \
mode of the parameters; a step needing more than 10^7 substeps is refused. If the state stops \
being finite the step returns fmi2Discard at the last good substep with fmi2Terminated = true.",
    };
    const VARIABLES: &'static [Variable] = VARIABLES;

    fn new() -> Self {
        JointPlantFmu {
            plant: Plant::new(&PlantParams::DEFAULT)
                .expect("the default plant parameters are valid"),
        }
    }

    fn check(values: &Values) -> Result<(), ParameterError> {
        params(values)?.validate().map_err(param_error)
    }

    fn initialize(&mut self, values: &mut Values) -> Result<(), String> {
        let p = params(values).map_err(|e| e.to_string())?;
        self.plant = Plant::new(&p).map_err(|e| e.to_string())?;
        write_outputs(&self.plant, values);
        Ok(())
    }

    fn retune(&mut self, _values: &Values) -> Result<(), String> {
        // Every plant parameter is fixed: nothing can change between steps.
        Ok(())
    }

    fn do_step(&mut self, values: &mut Values, t: f64, h: f64) -> Result<StepOutcome, StepError> {
        let tau = values.real(vr::TAU);
        let tau_ext = values.real(vr::TAU_EXT);
        match self.plant.step(h, tau, tau_ext) {
            Ok(PlantStep::Completed) => {
                write_outputs(&self.plant, values);
                Ok(StepOutcome::Complete)
            }
            Ok(PlantStep::Diverged { advanced }) => {
                write_outputs(&self.plant, values);
                Ok(StepOutcome::Discard {
                    last_successful_time: t + advanced,
                    terminated: true,
                    reason:
                        "the plant state stopped being finite; it stays at the last finite substep",
                })
            }
            Err(e) => Err(StepError::Usage(e.to_string())),
        }
    }

    fn state_len(&self) -> usize {
        self.plant.state_len()
    }

    fn save_state(&self, out: &mut [f64]) {
        // The layer sizes `out` with state_len(), so the length check cannot fail here.
        let _ = self.plant.save_state(out);
    }

    fn load_state(&mut self, values: &Values, words: &[f64]) -> Result<(), String> {
        let p = params(values).map_err(|e| e.to_string())?;
        let mut plant = Plant::new(&p).map_err(|e| e.to_string())?;
        plant.load_state(words).map_err(|e| e.to_string())?;
        self.plant = plant;
        Ok(())
    }
}
