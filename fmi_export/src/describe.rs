//! What every model description says whatever its FMI version: the SI definition of each unit,
//! the checks of a declared range, a variable's description, `generationTool` with the maths
//! build id, `generationDateAndTime`, and the cell that keeps a model's derived token.
//!
//! Each surface writes its own version's XML from these and from the
//! [`crate::declaration::Declaration`] built on them ([`crate::fmi2::describe()`] for FMI 2.0,
//! [`crate::fmi3::describe()`] for FMI 3.0), so two descriptions of one model cannot disagree
//! on a unit, a range or a text.

#![forbid(unsafe_code)]

use std::marker::PhantomData;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

use model_description::{DefaultExperiment, LogCategory};

use crate::logger::CATEGORIES;
use crate::surface::Surface;
use crate::{Model, ModelInfo, Variable};

/// A variable table that cannot be described.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DescribeError {
    #[error("variable \"{variable}\" uses the unit \"{unit}\", which has no SI definition here")]
    UnknownUnit { variable: String, unit: String },
    #[error("variable \"{variable}\": {problem}")]
    BadRange { variable: String, problem: String },
    #[error("variable \"{variable}\" is computed from \"{dependency}\", which is not a variable")]
    UnknownDependency {
        variable: String,
        dependency: String,
    },
    #[error("the variable name \"{0}\" is declared twice")]
    DuplicateName(String),
}

/// The token of the model `M`'s description through the surface `S` (FMI 2.0's GUID, FMI
/// 3.0's instantiation token), derived the first time it is asked for and kept for the life of
/// the process, so that the XML is not built again for every instance. A surface's export
/// macro emits one as a `static` in every FMU crate (a generic function cannot own a `static`
/// per type parameter); its Instantiate compares the importer's token with it.
pub struct ModelToken<M, S> {
    token: OnceLock<Result<String, String>>,
    derivations: AtomicUsize,
    // `fn() -> (M, S)`: the cell holds neither, so it is `Sync` whatever they are.
    marker: PhantomData<fn() -> (M, S)>,
}

impl<M: Model, S: Surface> ModelToken<M, S> {
    /// An empty cell, for a `static`.
    pub const fn new() -> Self {
        ModelToken {
            token: OnceLock::new(),
            derivations: AtomicUsize::new(0),
            marker: PhantomData,
        }
    }

    /// The token, or why the model description cannot be built; derived on the first call
    /// only.
    pub fn get(&self) -> Result<&str, &str> {
        self.token
            .get_or_init(|| {
                self.derivations.fetch_add(1, Ordering::Relaxed);
                S::derive_token::<M>().map_err(|e| e.to_string())
            })
            .as_ref()
            .map(String::as_str)
            .map_err(String::as_str)
    }

    /// How many times the token was derived (0 before the first [`ModelToken::get`], 1 after
    /// it, whatever the number of calls).
    pub fn derivations(&self) -> usize {
        self.derivations.load(Ordering::Relaxed)
    }
}

impl<M: Model, S: Surface> Default for ModelToken<M, S> {
    fn default() -> Self {
        Self::new()
    }
}

/// SI base-unit exponents (kg, m, s, A, K, mol, cd, rad) of the units our FMUs use.
pub fn si(unit: &str) -> Option<[i32; 8]> {
    Some(match unit {
        "rad" => [0, 0, 0, 0, 0, 0, 0, 1],
        "rad/s" => [0, 0, -1, 0, 0, 0, 0, 1],
        "rad/s2" => [0, 0, -2, 0, 0, 0, 0, 1],
        "s" => [0, 0, 1, 0, 0, 0, 0, 0],
        "Hz" | "1/s" => [0, 0, -1, 0, 0, 0, 0, 0],
        "N.m" => [1, 2, -2, 0, 0, 0, 0, 0],
        "kg.m2" => [1, 2, 0, 0, 0, 0, 0, 0],
        "N.m.s/rad" => [1, 2, -1, 0, 0, 0, 0, -1],
        "N.m/rad" => [1, 2, -2, 0, 0, 0, 0, -1],
        "N.m.s2/rad" => [1, 2, 0, 0, 0, 0, 0, -1],
        "N.m/s" => [1, 2, -3, 0, 0, 0, 0, 0],
        _ => return None,
    })
}

/// The SI exponents of a variable's unit, or the error naming the variable.
pub fn si_of(variable: &str, unit: &str) -> Result<[i32; 8], DescribeError> {
    si(unit).ok_or_else(|| DescribeError::UnknownUnit {
        variable: variable.to_string(),
        unit: unit.to_string(),
    })
}

/// A declared range must be finite, ordered and hold the start value (Integers are checked
/// through their exact `f64` values).
pub fn check_range(
    variable: &str,
    start: f64,
    min: Option<f64>,
    max: Option<f64>,
) -> Result<(), DescribeError> {
    let bad = |problem: String| DescribeError::BadRange {
        variable: variable.to_string(),
        problem,
    };
    for (name, bound) in [("min", min), ("max", max)] {
        if let Some(b) = bound.filter(|b| !b.is_finite()) {
            return Err(bad(format!("{name} {b} is not a finite bound")));
        }
    }
    if let (Some(lo), Some(hi)) = (min, max) {
        if lo > hi {
            return Err(bad(format!("min {lo} is greater than max {hi}")));
        }
    }
    if min.is_some_and(|lo| start < lo) || max.is_some_and(|hi| start > hi) {
        return Err(bad(format!(
            "start {start} is outside its range {}",
            crate::variable::range_text(min.map(|b| b.to_string()), max.map(|b| b.to_string()))
        )));
    }
    Ok(())
}

/// No variable name may be declared twice.
pub fn check_names(vars: &[&Variable]) -> Result<(), DescribeError> {
    for (i, v) in vars.iter().enumerate() {
        if vars[..i].iter().any(|w| w.name == v.name) {
            return Err(DescribeError::DuplicateName(v.name.to_string()));
        }
    }
    Ok(())
}

/// Every parameter the initial value of `v` is computed from must be a variable of `vars`.
pub fn check_dependencies(v: &Variable, vars: &[&Variable]) -> Result<(), DescribeError> {
    match v
        .initial_dependencies
        .iter()
        .find(|dep| !vars.iter().any(|w| w.name == **dep))
    {
        Some(dep) => Err(DescribeError::UnknownDependency {
            variable: v.name.to_string(),
            dependency: dep.to_string(),
        }),
        None => Ok(()),
    }
}

/// `generationTool`: the export layer's version and the maths crate's build id, in the format
/// whose reader lives beside it in `build_id` (the paper reads it there without linking this
/// layer), e.g. `fmi2 export layer 0.1.0; maths build 0.1.0+0123456789abcdef`.
pub fn generation_tool(info: &ModelInfo) -> String {
    build_id::generation_tool::format(env!("CARGO_PKG_VERSION"), info.build_id)
}

/// `LogCategories`: every category of [`crate::logger`], described in the words of `S`.
pub fn log_categories<S: Surface>() -> Vec<LogCategory> {
    CATEGORIES
        .iter()
        .map(|(category, name)| LogCategory {
            name: name.to_string(),
            description: Some(category.description::<S>()),
        })
        .collect()
}

/// `DefaultExperiment` of a model: start, stop and step of its [`ModelInfo`], no tolerance.
pub fn default_experiment(info: &ModelInfo) -> DefaultExperiment {
    DefaultExperiment {
        start_time: Some(info.default_start_time),
        stop_time: Some(info.default_stop_time),
        tolerance: None,
        step_size: Some(info.default_step_size),
    }
}

/// A variable's description; a parameter with a strict bound (which FMI's inclusive
/// `min`/`max` cannot express) says so, e.g. `Inertia (must be > 0)`.
pub fn variable_description(v: &Variable) -> Option<String> {
    let rule = v.range.and_then(|r| r.strict_rule());
    match (v.description.is_empty(), rule) {
        (true, None) => None,
        (true, Some(rule)) => Some(format!("must be {rule}")),
        (false, None) => Some(v.description.to_string()),
        (false, Some(rule)) => Some(format!("{} (must be {rule})", v.description)),
    }
}

/// Current UTC time as an xs:dateTime (`YYYY-MM-DDThh:mm:ssZ`), or the time given by the
/// `SOURCE_DATE_EPOCH` environment variable (reproducible builds).
pub fn generation_time_now() -> String {
    let secs = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<i64>().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_secs() as i64)
                .unwrap_or(0)
        });
    xs_date_time(secs)
}

/// Seconds since 1970-01-01T00:00:00Z as an xs:dateTime in UTC.
pub fn xs_date_time(secs: i64) -> String {
    let days = secs.div_euclid(86_400);
    let rem = secs.rem_euclid(86_400);
    // Civil date from days since the epoch (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + (m <= 2) as i64;
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        (rem / 60) % 60,
        rem % 60
    )
}

/// `s` with the characters HTML gives a meaning escaped.
pub fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xs_date_time_of_known_instants() {
        assert_eq!(xs_date_time(0), "1970-01-01T00:00:00Z");
        assert_eq!(xs_date_time(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(xs_date_time(1_796_983_445), "2026-12-11T10:04:05Z");
    }

    #[test]
    fn ranges_must_be_finite_ordered_and_hold_the_start() {
        assert_eq!(check_range("m", 2.0, Some(0.0), Some(3.0)), Ok(()));
        assert_eq!(check_range("m", 0.0, None, None), Ok(()));
        let problem = |r: Result<(), DescribeError>| match r {
            Err(DescribeError::BadRange { variable, problem }) => format!("{variable}: {problem}"),
            other => panic!("{other:?}"),
        };
        assert_eq!(
            problem(check_range("q_mode", 4.0, Some(0.0), Some(3.0))),
            "q_mode: start 4 is outside its range [0, 3]"
        );
        assert_eq!(
            problem(check_range("b", -1.0, Some(0.0), None)),
            "b: start -1 is outside its range [0, inf)"
        );
        assert_eq!(
            problem(check_range("x", 0.0, Some(1.0), Some(-1.0))),
            "x: min 1 is greater than max -1"
        );
        assert_eq!(
            problem(check_range("x", 0.0, None, Some(f64::NAN))),
            "x: max NaN is not a finite bound"
        );
    }

    #[test]
    fn every_unit_has_si_exponents() {
        for u in ["rad", "rad/s", "s", "N.m", "kg.m2", "N.m.s/rad", "N.m/rad"] {
            assert!(si(u).is_some(), "{u}");
        }
        assert!(si("furlong").is_none());
        assert!(matches!(
            si_of("x", "furlong"),
            Err(DescribeError::UnknownUnit { .. })
        ));
    }

    #[test]
    fn the_build_id_reads_back_out_of_generation_tool() {
        let tool = generation_tool(&ModelInfo {
            model_name: "m",
            model_identifier: "m",
            description: "",
            version: "1",
            can_handle_variable_communication_step_size: true,
            default_start_time: 0.0,
            default_stop_time: 1.0,
            default_step_size: 0.1,
            build_id: "0.1.0+0123456789abcdef",
            documentation: "",
        });
        assert_eq!(
            build_id::generation_tool::build_id_of(&tool),
            Some("0.1.0+0123456789abcdef")
        );
        assert_eq!(
            build_id::generation_tool::build_id_of("another tool 1.0"),
            None
        );
    }
}
