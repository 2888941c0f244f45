//! Which equations the plant integrates, as one vocabulary: the variant the plant matches on,
//! the integer the FMU's `model` parameter carries, the name the SSP archive and the Python
//! package use, and the label of the report's prose.
//!
//! Why here: the FMU's integer comes from this type, and the consumers that name a plant model
//! by its code or name (xtask's SSP export and bench, the Python package) link this crate, so
//! the table below is the only place a model is spelled.

param_table::modes! {
    /// Which equations the plant integrates (the FMU's `model` parameter). Its names are those
    /// of the SSP archive's configurations (`rigid`, `two_inertia`); its labels those of prose
    /// (`rigid`, `two-inertia`).
    #[derive(Default)]
    pub enum PlantModel {
        /// `J theta'' + B theta' = tau + tau_ext`, integrated exactly over each step.
        #[default]
        RigidLinear = 0, "rigid", "rigid";
        /// Motor and link inertias coupled by a belt with backlash, with Stribeck friction on
        /// both sides, a current-loop lag, torque-constant droop and encoder quantisation.
        TwoInertia = 1, "two_inertia", "two-inertia";
    }
    /// An integer that is not a [`PlantModel`].
    pub struct ModelError(i32) = "model {0} is not a plant model (0 rigid linear, 1 two-inertia)";
    /// A name that is not a [`PlantModel`]'s.
    pub struct ModelNameError(String) = "\"{0}\" is not a plant model name (rigid, two_inertia)";
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_names_and_labels() {
        let codes: Vec<i32> = PlantModel::ALL.iter().map(|m| m.code()).collect();
        assert_eq!(codes, [0, 1]);
        let names: Vec<String> = PlantModel::ALL.iter().map(|m| m.to_string()).collect();
        assert_eq!(names, ["rigid", "two_inertia"]);
        let labels: Vec<&str> = PlantModel::ALL.iter().map(|m| m.label()).collect();
        assert_eq!(labels, ["rigid", "two-inertia"]);
        for m in PlantModel::ALL {
            assert_eq!(m.name().parse::<PlantModel>(), Ok(m));
            assert_eq!(PlantModel::try_from(m.code()), Ok(m));
        }
        let e = "two-inertia".parse::<PlantModel>().unwrap_err();
        assert!(e.to_string().contains("\"two-inertia\""), "{e}");
    }
}
