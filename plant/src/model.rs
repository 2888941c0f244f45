//! Which equations the plant integrates, as one vocabulary: the variant the plant matches on,
//! the integer the FMU's `model` parameter carries, the name the SSP archive and the Python
//! package use, and the label of the report's prose.
//!
//! Why here: the FMU's integer comes from this type, and the consumers that name a plant model
//! by its code or name (xtask's SSP export and bench, the Python package) link this crate, so
//! one table below is the only place a model is spelled.

use std::fmt;
use std::str::FromStr;

use thiserror::Error;

/// Which equations the plant integrates (the FMU's `model` enumeration parameter).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub enum PlantModel {
    /// `J theta'' + B theta' = tau + tau_ext`, integrated exactly over each step.
    #[default]
    RigidLinear = 0,
    /// Motor and link inertias coupled by a belt with backlash, with Stribeck friction on both
    /// sides, a current-loop lag, torque-constant droop and encoder quantisation.
    TwoInertia = 1,
}

impl PlantModel {
    /// Every model, by increasing `model`.
    pub const ALL: [PlantModel; 2] = [PlantModel::RigidLinear, PlantModel::TwoInertia];

    /// The model's name (its [`fmt::Display`] and [`FromStr`] form), as the SSP archive's
    /// configurations spell it: `rigid`, `two_inertia`.
    pub const fn name(self) -> &'static str {
        match self {
            PlantModel::RigidLinear => "rigid",
            PlantModel::TwoInertia => "two_inertia",
        }
    }

    /// The plant's name in prose: `rigid`, `two-inertia`.
    pub const fn label(self) -> &'static str {
        match self {
            PlantModel::RigidLinear => "rigid",
            PlantModel::TwoInertia => "two-inertia",
        }
    }

    /// The value of the plant FMU's Integer parameter `model`.
    pub const fn code(self) -> i32 {
        self as i32
    }
}

/// An integer that is not a [`PlantModel`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("model {0} is not a plant model (0 rigid linear, 1 two-inertia)")]
pub struct ModelError(pub i32);

impl TryFrom<i32> for PlantModel {
    type Error = ModelError;

    fn try_from(value: i32) -> Result<Self, Self::Error> {
        PlantModel::ALL
            .into_iter()
            .find(|m| m.code() == value)
            .ok_or(ModelError(value))
    }
}

impl From<PlantModel> for i32 {
    fn from(model: PlantModel) -> Self {
        model.code()
    }
}

/// A name that is not a [`PlantModel`]'s.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("\"{0}\" is not a plant model name (rigid, two_inertia)")]
pub struct ModelNameError(pub String);

impl fmt::Display for PlantModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for PlantModel {
    type Err = ModelNameError;

    fn from_str(s: &str) -> Result<Self, ModelNameError> {
        PlantModel::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| ModelNameError(s.to_string()))
    }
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
