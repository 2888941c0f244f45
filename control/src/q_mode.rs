//! The observer's Q filter as one vocabulary: the variant the maths matches on, the integer the
//! FMU's `q_mode` parameter carries, the name the SSP archive and the Python package use, and the
//! label the paper's report and the scenario comments print.
//!
//! Why here: every consumer that names a controller mode (the paper, xtask's SSP export, the
//! Python package) already links this crate, and the FMU's integer comes from this type, so one
//! table below is the only place a mode is spelled.

use std::fmt;
use std::str::FromStr;

use thiserror::Error;

/// Which Q filter the disturbance observer uses (the FMU's Integer parameter `q_mode`, 0 to 3).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum QMode {
    /// No observer: PD feedback (and feedforward) only, `d_hat = 0`.
    None = 0,
    /// Conventional DOB, `Q = 1/(tau_q s + 1)`.
    Conventional = 1,
    /// Impedance shaping (FSIC), `Q = (-tau_u s + 1)/((tau_l s + 1)(tau_q s + 1))`.
    ImpedanceShaping = 2,
    /// FSPAC equivalent Q, `Q = Q_i - A Q_o P_M`, `Q_i = 1/(tau_qi s + 1)`,
    /// `Q_o = 1/(tau_qo s + 1)`, `P_M = 1/(M s + D)`.
    Fspac = 3,
}

impl QMode {
    /// Every mode, by increasing `q_mode`.
    pub const ALL: [QMode; 4] = [
        QMode::None,
        QMode::Conventional,
        QMode::ImpedanceShaping,
        QMode::Fspac,
    ];

    /// The mode's name (its [`fmt::Display`] and [`FromStr`] form), as the SSP archive's
    /// configurations spell it: `none`, `conventional`, `fsic`, `fspac`.
    pub const fn name(self) -> &'static str {
        match self {
            QMode::None => "none",
            QMode::Conventional => "conventional",
            QMode::ImpedanceShaping => "fsic",
            QMode::Fspac => "fspac",
        }
    }

    /// The controller's name in the report's tables and legends: `PD only`, `conventional DOB`,
    /// `FSIC`, `FSPAC`.
    pub const fn label(self) -> &'static str {
        match self {
            QMode::None => "PD only",
            QMode::Conventional => "conventional DOB",
            QMode::ImpedanceShaping => "FSIC",
            QMode::Fspac => "FSPAC",
        }
    }

    /// The value of the controller FMU's Integer parameter `q_mode`.
    pub const fn code(self) -> i32 {
        self as i32
    }
}

/// An integer that is not a [`QMode`].
#[derive(Debug, Error, Clone, Copy, PartialEq, Eq)]
#[error(
    "q_mode {0} is not one of 0 (none), 1 (conventional DOB), 2 (impedance shaping), 3 (FSPAC)"
)]
pub struct QModeError(pub i32);

impl TryFrom<i32> for QMode {
    type Error = QModeError;

    fn try_from(v: i32) -> Result<Self, QModeError> {
        QMode::ALL
            .into_iter()
            .find(|m| m.code() == v)
            .ok_or(QModeError(v))
    }
}

impl From<QMode> for i32 {
    fn from(m: QMode) -> i32 {
        m.code()
    }
}

/// A name that is not a [`QMode`]'s.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[error("\"{0}\" is not a q_mode name (none, conventional, fsic, fspac)")]
pub struct QModeNameError(pub String);

impl fmt::Display for QMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for QMode {
    type Err = QModeNameError;

    fn from_str(s: &str) -> Result<Self, QModeNameError> {
        QMode::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| QModeNameError(s.to_string()))
    }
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
        for m in QMode::ALL {
            assert_eq!(m.name().parse::<QMode>(), Ok(m));
        }
        let e = "fsci".parse::<QMode>().unwrap_err();
        assert!(e.to_string().contains("\"fsci\""), "{e}");
        assert!("FSIC".parse::<QMode>().is_err(), "the label is not a name");
    }
}
