//! The two mode parameters as one vocabulary: for each mode, the variant the maths matches on,
//! the integer the FMU's parameter carries (`q_mode`, `model`), the name the SSP archive and the
//! Python package use, and the label the paper's report prints.
//!
//! Why here, and not in the maths crates whose parameters they are: the paper names both the
//! controller's modes and the plant's models, but links only the controller's maths (it runs
//! the plant only as its FMU), so a plant model declared in the plant crate would have to be
//! spelled again there. Both maths crates already depend on this crate for their parameter
//! tables, and each re-exports its own mode (`fsic::QMode`, `joint::PlantModel`), so these
//! tables are the only place a mode is spelled.

crate::modes! {
    /// Which Q filter the disturbance observer uses (the FMU's Integer parameter `q_mode`, 0 to
    /// 3). Its names are those of the SSP archive's configurations (`none`, `conventional`,
    /// `fsic`, `fspac`); its labels those of the report (`PD only`, `conventional DOB`, `FSIC`,
    /// `FSPAC`).
    pub enum QMode {
        /// No observer: PD feedback (and feedforward) only, `d_hat = 0`.
        None = 0, "none", "PD only";
        /// Conventional DOB, `Q = 1/(tau_q s + 1)`.
        Conventional = 1, "conventional", "conventional DOB";
        /// Impedance shaping (FSIC), `Q = (-tau_u s + 1)/((tau_l s + 1)(tau_q s + 1))`.
        ImpedanceShaping = 2, "fsic", "FSIC";
        /// FSPAC equivalent Q, `Q = Q_i - A Q_o P_M`, `Q_i = 1/(tau_qi s + 1)`,
        /// `Q_o = 1/(tau_qo s + 1)`, `P_M = 1/(M s + D)`.
        Fspac = 3, "fspac", "FSPAC";
    }
    /// An integer that is not a [`QMode`].
    pub struct QModeError(i32) =
        "q_mode {0} is not one of 0 (none), 1 (conventional DOB), 2 (impedance shaping), 3 (FSPAC)";
    /// A name that is not a [`QMode`]'s.
    pub struct QModeNameError(String) =
        "\"{0}\" is not a q_mode name (none, conventional, fsic, fspac)";
}

crate::modes! {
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
    use std::string::{String, ToString};
    use std::vec::Vec;

    #[test]
    fn q_mode_from_integer() {
        for m in QMode::ALL {
            assert_eq!(QMode::try_from(i32::from(m)), Ok(m));
        }
        assert_eq!(QMode::try_from(4), Err(QModeError(4)));
        assert_eq!(QMode::try_from(-1), Err(QModeError(-1)));
        assert!(QModeError(7).to_string().contains("q_mode 7"));
    }

    #[test]
    fn q_mode_codes_names_and_labels() {
        let codes: Vec<i32> = QMode::ALL.iter().map(|m| m.code()).collect();
        assert_eq!(codes, [0, 1, 2, 3]);
        let names: Vec<String> = QMode::ALL.iter().map(|m| m.to_string()).collect();
        assert_eq!(names, ["none", "conventional", "fsic", "fspac"]);
        let labels: Vec<&str> = QMode::ALL.iter().map(|m| m.label()).collect();
        assert_eq!(labels, ["PD only", "conventional DOB", "FSIC", "FSPAC"]);
    }

    // The parse from a name comes with the `std` feature.
    #[cfg(feature = "std")]
    #[test]
    fn names_parse_back() {
        for m in QMode::ALL {
            assert_eq!(m.name().parse::<QMode>(), Ok(m));
        }
        let e = "fsci".parse::<QMode>().unwrap_err();
        assert!(e.to_string().contains("\"fsci\""), "{e}");
        assert!("FSIC".parse::<QMode>().is_err(), "the label is not a name");
    }

    #[test]
    fn plant_model_codes_names_and_labels() {
        let codes: Vec<i32> = PlantModel::ALL.iter().map(|m| m.code()).collect();
        assert_eq!(codes, [0, 1]);
        let names: Vec<String> = PlantModel::ALL.iter().map(|m| m.to_string()).collect();
        assert_eq!(names, ["rigid", "two_inertia"]);
        let labels: Vec<&str> = PlantModel::ALL.iter().map(|m| m.label()).collect();
        assert_eq!(labels, ["rigid", "two-inertia"]);
        for m in PlantModel::ALL {
            assert_eq!(PlantModel::try_from(m.code()), Ok(m));
        }
        assert_eq!(PlantModel::try_from(2), Err(ModelError(2)));
    }

    // The parse from a name comes with the `std` feature.
    #[cfg(feature = "std")]
    #[test]
    fn plant_model_names_parse_back() {
        for m in PlantModel::ALL {
            assert_eq!(m.name().parse::<PlantModel>(), Ok(m));
        }
        let e = "two-inertia".parse::<PlantModel>().unwrap_err();
        assert!(e.to_string().contains("\"two-inertia\""), "{e}");
    }
}
