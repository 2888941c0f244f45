//! The FMI face of the joint plant, for FMI 2.0 and FMI 3.0 alike: the variable table (declared
//! once; value references, XML, start values and documentation all come from it) and the
//! mapping of [`Values`] onto [`PlantParams`] and [`Plant`]. The dynamics know nothing of FMI.
//!
//! Step semantics: inputs `tau` and `tau_ext` are held over each communication step; any step
//! size is accepted (`canHandleVariableCommunicationStepSize="true"`); outputs describe the end
//! of the last step and have no direct feedthrough. When the state stops being finite the step
//! returns Discard at the last good substep and cannot be continued (fmi2Terminated = true;
//! FMI 3.0's terminateSimulation = true).
//!
//! A step within 1e-9 relative of a whole number of nanoseconds is integrated as exactly that
//! many nanoseconds ([`integration_step`]). Masters that keep time in integer nanoseconds
//! (libcosim) pass `t_{k+1} - t_k` of their clock converted to seconds, which differs from `H`
//! in the last bits; without this the two-inertia state would differ in its last bits too, and
//! the quantised encoder angle would eventually land on the other side of a count from the run
//! of a master that passes `H`.

use fmi_export::{
    real, Model, ModelInfo, ParameterError, StepError, StepOutcome, Values, Variable,
};
use joint::{ParamError, Plant, PlantParams, StepOutcome as PlantStep};

fmi_export::declare_variables! {
    /// Value references of the joint plant: the inputs and outputs below, then every
    /// parameter of [`PlantParams`] in its table's order from [`vr::PARAMETERS`] on.
    pub mod vr;
    pub static VARIABLES;
    parameters: PlantParams;
    TAU: f64 = Variable::input("tau", real("N.m", 0.0), "Motor torque command, held over each step"),
    TAU_EXT: f64 = Variable::input("tau_ext", real("N.m", 0.0),
        "External torque on the link (the human push), held over each step"),
    THETA: f64 = Variable::output("theta", real("rad", 0.0),
        "Measured angle: motor encoder in link units, quantised to 2 pi/counts (model 1); the joint angle (model 0)")
        .computed_from(&["theta0", "counts", "model"]),
    OMEGA: f64 = Variable::output("omega", real("rad/s", 0.0), "Motor-side velocity (model 0: joint velocity)")
        .computed_from(&["omega0"]),
    THETA_LINK: f64 = Variable::output("theta_link", real("rad", 0.0), "Link angle (model 0: equal to theta)")
        .computed_from(&["theta0", "delta0", "model"]),
    OMEGA_LINK: f64 = Variable::output("omega_link", real("rad/s", 0.0), "Link velocity (model 0: equal to omega)")
        .computed_from(&["omega0"]),
    TAU_BELT: f64 = Variable::output("tau_belt", real("N.m", 0.0),
        "Belt torque tau_s at the end of the last step (model 0: 0, no belt)")
        .computed_from(&["delta0", "k_belt", "backlash", "model"]),
    TAU_MOTOR: f64 = Variable::output("tau_motor", real("N.m", 0.0),
        "Applied motor torque after current lag, saturation and droop (model 0: the command held over the last step)"),
    TAU_FRICTION: f64 = Variable::output("tau_friction", real("N.m", 0.0),
        "Total friction torque, viscous plus Stribeck, positive when it opposes positive motion (model 0: the viscous torque B omega)")
        .computed_from(&["omega0", "B", "B_m", "B_l", "Fc_m", "Fc_l", "Fs_ratio", "v_s", "eps", "model"]),
}

fn param_error(e: ParamError) -> ParameterError {
    ParameterError {
        variable: e.name(),
        message: e.to_string(),
    }
}

/// The parameter set the values describe.
fn params(v: &Values) -> Result<PlantParams, ParameterError> {
    v.params(vr::PARAMETERS)
        .map_err(|e| param_error(ParamError::Range(e)))
}

/// The step the plant integrates for a communication step `h`: `n` nanoseconds, as the double
/// nearest to `n * 1e-9` (`n / 1e9`, correctly rounded), when `h` is within `1e-9 * n` ns of
/// a whole number `n >= 1` of nanoseconds; `h` itself otherwise. The change is at most 1e-9
/// relative, far inside the integration error, and it makes `H = 1e-3` and libcosim's
/// `0.0010000000000000009` the same step.
pub fn integration_step(h: f64) -> f64 {
    let ns = h * 1e9;
    let whole = ns.round();
    if whole >= 1.0 && (ns - whole).abs() <= 1e-9 * whole {
        whole / 1e9
    } else {
        h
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
        build_id: joint::BUILD_ID,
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
saturation and droop, and an encoder on the motor quantised to 2 pi/counts. The current lag is \
solved exactly; the mechanics are integrated by (integrator = 1, the default) the adaptive \
Dormand-Prince 5(4) pair with error control at tol, its step capped by the stability bound of the \
fastest mode of the parameters and the switches of the belt law located as events, or \
(integrator = 0) n = ceil(H/h_max - 1e-9) equal RK4 substeps, never longer than that stability \
bound. The adaptive integrator's proposed next step is part of the FMU state. A step needing more \
than 10^7 substeps is refused. If the state stops being finite the step returns a Discard status at \
the last good substep and cannot be continued (fmi2Terminated = true; in FMI 3.0 \
terminateSimulation = true).",
    };
    const VARIABLES: &'static [Variable] = &VARIABLES;
    /// Every plant parameter is fixed: nothing can change between steps.
    type Tuning = ();

    fn prepare(values: &Values) -> Result<Self, ParameterError> {
        let plant = Plant::new(&params(values)?).map_err(param_error)?;
        Ok(JointPlantFmu { plant })
    }

    fn write_outputs(&self, values: &mut Values) {
        write_outputs(&self.plant, values);
    }

    fn prepare_retune(&self, _values: &Values) -> Result<(), ParameterError> {
        Ok(())
    }

    fn apply_retune(&mut self, _tuning: ()) {}

    fn do_step(&mut self, values: &mut Values, t: f64, h: f64) -> Result<StepOutcome, StepError> {
        let tau = values.real(vr::TAU);
        let tau_ext = values.real(vr::TAU_EXT);
        match self.plant.step(integration_step(h), tau, tau_ext) {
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

    fn load_state(&mut self, words: &[f64]) -> Result<(), String> {
        self.plant.load_state(words).map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::integration_step;

    #[test]
    fn steps_on_the_nanosecond_grid_are_snapped_to_it() {
        // libcosim's steps: differences of nanosecond times converted to seconds.
        for k in [0u64, 1, 1136, 4999, 1_000_000] {
            let h = (k + 1) as f64 * 1e6 / 1e9 - k as f64 * 1e6 / 1e9;
            assert_eq!(
                integration_step(h).to_bits(),
                1e-3f64.to_bits(),
                "k = {k}: {h:e}"
            );
        }
        assert_eq!(integration_step(1e-3).to_bits(), 1e-3f64.to_bits());
        assert_eq!(integration_step(2.5e-4), 2.5e-4);
        // Off the grid, or below one nanosecond: unchanged.
        for h in [1.0 / 3.0 * 1e-3, 1e-3 * (1.0 + 1e-8), 3e-10, 1e-12] {
            assert_eq!(integration_step(h), h, "{h:e}");
        }
    }
}
