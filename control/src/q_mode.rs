//! The observer's Q filter as one vocabulary: the variant the maths matches on, the integer the
//! FMU's `q_mode` parameter carries, the name the SSP archive and the Python package use, and the
//! label the paper's report and the scenario comments print.
//!
//! Why here: every consumer that names a controller mode (the paper, xtask's SSP export, the
//! Python package) already links this crate, and the FMU's integer comes from this type, so the
//! table below is the only place a mode is spelled.

param_table::modes! {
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

#[cfg(test)]
mod tests {
    use super::*;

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
    fn codes_names_and_labels() {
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
}
