//! Build the model description of a [`Model`] from its variable table and [`crate::ModelInfo`].
//!
//! This is the only way our XML comes into being: the packager asks the freshly built binary
//! for it (through the exported `fmi2rs_model_description`), and fmi2Instantiate compares the
//! importer's fmuGUID with the GUID computed here, so an XML from another build is refused.
//!
//! Choices written into every description:
//! - outputs are `initial="calculated"` and change only in fmi2DoStep, so ModelStructure/Outputs
//!   declares `dependencies=""` (no direct feedthrough) for each of them; in InitialUnknowns
//!   their dependencies are the parameters declared with [`crate::Variable::computed_from`];
//! - UnitDefinitions holds every unit used, with its SI base units;
//! - a declared `min`/`max` is written for Reals and Integers, and refused here unless finite,
//!   ordered and holding the start value; there are no TypeDefinitions (modes are Integers with
//!   a range, never Enumerations: see [`crate::Kind`]);
//! - the GUID is derived from the content ([`ModelDescription::content_guid`]).
//!
//! The GUID fmi2Instantiate compares with is derived once per model and process, the first
//! time it is needed, and kept in a [`ModelGuid`] that `export_fmi2!` emits as a `static` of
//! the FMU crate (a generic function cannot own a `static` per type parameter).

#![forbid(unsafe_code)]

use std::marker::PhantomData;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

use model_description::{
    BaseUnit, CoSimulation, DefaultExperiment, Initial, LogCategory, ModelDescription,
    ModelStructure, ScalarVariable, Unit, VariableType,
};

use crate::variable::{Causality, Kind};
use crate::Model;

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

/// The GUID of the model `M`, derived from its model description the first time it is asked
/// for and kept for the life of the process. `export_fmi2!` emits one as a `static` in every
/// FMU crate; fmi2Instantiate reads it, so the XML is not built again for every instance.
pub struct ModelGuid<M> {
    guid: OnceLock<Result<String, String>>,
    derivations: AtomicUsize,
    // `fn() -> M`: the cell holds no `M`, so it is `Sync` whatever `M` is.
    model: PhantomData<fn() -> M>,
}

impl<M: Model> ModelGuid<M> {
    /// An empty cell, for a `static`.
    pub const fn new() -> Self {
        ModelGuid {
            guid: OnceLock::new(),
            derivations: AtomicUsize::new(0),
            model: PhantomData,
        }
    }

    /// The GUID, or why the model description cannot be built. Derived on the first call only.
    pub fn get(&self) -> Result<&str, &str> {
        self.guid
            .get_or_init(|| {
                self.derivations.fetch_add(1, Ordering::Relaxed);
                describe::<M>(None)
                    .map(|md| md.guid)
                    .map_err(|e| e.to_string())
            })
            .as_ref()
            .map(String::as_str)
            .map_err(String::as_str)
    }

    /// How many times the GUID was derived from the model description (0 before the first
    /// [`ModelGuid::get`], 1 after it, whatever the number of calls).
    pub fn derivations(&self) -> usize {
        self.derivations.load(Ordering::Relaxed)
    }
}

impl<M: Model> Default for ModelGuid<M> {
    fn default() -> Self {
        Self::new()
    }
}

/// SI base-unit exponents (kg, m, s, A, K, mol, cd, rad) of the units our FMUs use.
fn si(unit: &str) -> Option<[i32; 8]> {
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

/// A declared range must be finite, ordered and hold the start value (Integers are checked
/// through their exact `f64` values).
fn check_range(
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
        let bound = |b: Option<f64>| b.map_or_else(|| "-".to_string(), |b| b.to_string());
        return Err(bad(format!(
            "start {start} is outside its range [{}, {}]",
            bound(min),
            bound(max)
        )));
    }
    Ok(())
}

/// The model description of `M`. `generation_time` is the `generationDateAndTime` to write
/// (an xs:dateTime); it does not enter the GUID.
pub fn describe<M: Model>(
    generation_time: Option<&str>,
) -> Result<ModelDescription, DescribeError> {
    let info = M::INFO;
    let vars = M::VARIABLES;
    for (i, v) in vars.iter().enumerate() {
        if vars[..i].iter().any(|w| w.name == v.name) {
            return Err(DescribeError::DuplicateName(v.name.to_string()));
        }
    }

    let mut units: Vec<Unit> = Vec::new();
    let mut model_variables = Vec::with_capacity(vars.len());
    for (vr, v) in vars.iter().enumerate() {
        let has_start = v.causality != Causality::Output;
        let ty = match v.kind {
            Kind::Real {
                unit,
                start,
                min,
                max,
            } => {
                check_range(v.name, start, min, max)?;
                if !unit.is_empty() && !units.iter().any(|u| u.name == unit) {
                    let e = si(unit).ok_or_else(|| DescribeError::UnknownUnit {
                        variable: v.name.to_string(),
                        unit: unit.to_string(),
                    })?;
                    units.push(Unit {
                        name: unit.to_string(),
                        base_unit: Some(BaseUnit {
                            kg: e[0],
                            m: e[1],
                            s: e[2],
                            a: e[3],
                            k: e[4],
                            mol: e[5],
                            cd: e[6],
                            rad: e[7],
                            factor: 1.0,
                            offset: 0.0,
                        }),
                    });
                }
                VariableType::Real {
                    declared_type: None,
                    unit: (!unit.is_empty()).then(|| unit.to_string()),
                    display_unit: None,
                    min,
                    max,
                    nominal: None,
                    start: has_start.then_some(start),
                    derivative: None,
                }
            }
            Kind::Integer { start, min, max } => {
                check_range(v.name, start.into(), min.map(f64::from), max.map(f64::from))?;
                VariableType::Integer {
                    declared_type: None,
                    min,
                    max,
                    start: has_start.then_some(start),
                }
            }
            Kind::Boolean { start } => VariableType::Boolean {
                declared_type: None,
                start: has_start.then_some(start),
            },
        };
        for dep in v.initial_dependencies {
            if !vars.iter().any(|w| w.name == *dep) {
                return Err(DescribeError::UnknownDependency {
                    variable: v.name.to_string(),
                    dependency: dep.to_string(),
                });
            }
        }
        model_variables.push(ScalarVariable {
            name: v.name.to_string(),
            value_reference: vr as u32,
            description: variable_description(v),
            causality: v.causality,
            variability: v.variability,
            initial: (v.causality == Causality::Output).then_some(Initial::Calculated),
            can_handle_multiple_set_per_time_instant: None,
            ty,
        });
    }

    let index_of = |name: &str| {
        vars.iter()
            .position(|w| w.name == name)
            .map(|i| i as u32 + 1)
    };
    let model_structure = ModelStructure::derive(
        &model_variables,
        |_| Some(Vec::new()),
        |sv| {
            let v = vars.iter().find(|w| w.name == sv.name)?;
            Some(
                v.initial_dependencies
                    .iter()
                    .filter_map(|d| index_of(d))
                    .collect(),
            )
        },
    );

    let md = ModelDescription {
        fmi_version: "2.0".into(),
        model_name: info.model_name.into(),
        guid: String::new(),
        description: Some(info.description.into()),
        author: None,
        version: Some(info.version.into()),
        copyright: None,
        license: Some("MIT OR Apache-2.0".into()),
        generation_tool: Some(generation_tool(&info)),
        generation_date_and_time: generation_time.map(str::to_string),
        variable_naming_convention: Some("flat".into()),
        number_of_event_indicators: None,
        model_exchange: None,
        co_simulation: Some(CoSimulation {
            model_identifier: info.model_identifier.into(),
            needs_execution_tool: false,
            can_handle_variable_communication_step_size: info
                .can_handle_variable_communication_step_size,
            can_interpolate_inputs: false,
            max_output_derivative_order: 0,
            can_run_asynchronuously: false,
            can_be_instantiated_only_once_per_process: false,
            can_not_use_memory_management_functions: true,
            can_get_and_set_fmu_state: true,
            can_serialize_fmu_state: true,
            provides_directional_derivative: false,
        }),
        unit_definitions: units,
        type_definitions: Vec::new(),
        log_categories: crate::logger::CATEGORIES
            .iter()
            .map(|(_, name, description)| LogCategory {
                name: name.to_string(),
                description: Some(description.to_string()),
            })
            .collect(),
        default_experiment: Some(DefaultExperiment {
            start_time: Some(info.default_start_time),
            stop_time: Some(info.default_stop_time),
            tolerance: None,
            step_size: Some(info.default_step_size),
        }),
        model_variables,
        model_structure,
    };
    Ok(md.with_content_guid())
}

/// Current UTC time as an xs:dateTime (`YYYY-MM-DDThh:mm:ssZ`), or the time given by the
/// The start of `generationTool`; the maths crate's build id follows it.
const GENERATION_TOOL: &str = "fmi2 export layer";
/// What separates the export layer's version from the build id in `generationTool`.
const BUILD_ID_MARK: &str = "; maths build ";

/// `generationTool`: the export layer's version and the maths crate's build id, e.g.
/// `fmi2 export layer 0.1.0; maths build 0.1.0+0123456789abcdef`.
fn generation_tool(info: &crate::ModelInfo) -> String {
    format!(
        "{GENERATION_TOOL} {}{BUILD_ID_MARK}{}",
        env!("CARGO_PKG_VERSION"),
        info.build_id
    )
}

/// The maths crate's build id in a `generationTool` written by this layer, if it is one.
pub fn build_id_of(generation_tool: &str) -> Option<&str> {
    generation_tool
        .strip_prefix(GENERATION_TOOL)?
        .split_once(BUILD_ID_MARK)
        .map(|(_, id)| id)
}

/// A variable's description; a parameter with a strict bound (which FMI's inclusive
/// `min`/`max` cannot express) says so, e.g. `Inertia (must be > 0)`.
fn variable_description(v: &crate::Variable) -> Option<String> {
    let rule = v.range.and_then(|r| r.strict_rule());
    match (v.description.is_empty(), rule) {
        (true, None) => None,
        (true, Some(rule)) => Some(format!("must be {rule}")),
        (false, None) => Some(v.description.to_string()),
        (false, Some(rule)) => Some(format!("{} (must be {rule})", v.description)),
    }
}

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

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `documentation/index.html`: the model's documentation paragraphs and a table of every
/// variable, generated from the same description as the XML.
pub fn documentation_html<M: Model>(md: &ModelDescription) -> String {
    let mut out = String::new();
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\">");
    out.push_str(&format!("<title>{}</title>", html_escape(&md.model_name)));
    out.push_str(
        "<style>body{font-family:sans-serif;max-width:60em;margin:2em auto}\
         table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px;\
         text-align:left}</style></head>\n<body>\n",
    );
    out.push_str(&format!("<h1>{}</h1>\n", html_escape(&md.model_name)));
    if let Some(d) = &md.description {
        out.push_str(&format!("<p><em>{}</em></p>\n", html_escape(d)));
    }
    for para in M::INFO.documentation.split("\n\n") {
        let para = para.trim();
        if !para.is_empty() {
            out.push_str(&format!("<p>{}</p>\n", html_escape(para)));
        }
    }
    out.push_str(&format!(
        "<p>GUID <code>{}</code>, FMI {} co-simulation, model identifier <code>{}</code>.</p>\n",
        html_escape(&md.guid),
        md.fmi_version,
        html_escape(info_identifier(md))
    ));
    out.push_str(
        "<h2>Variables</h2>\n<table>\n<tr><th>value reference</th><th>name</th>\
         <th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th>\
         <th>range</th><th>description</th></tr>\n",
    );
    for v in &md.model_variables {
        let (ty, unit, start) = match &v.ty {
            VariableType::Real { unit, start, .. } => (
                "Real".to_string(),
                unit.clone().unwrap_or_default(),
                start.map(|s| s.to_string()).unwrap_or_default(),
            ),
            VariableType::Integer { start, .. } => (
                "Integer".into(),
                String::new(),
                start.map(|s| s.to_string()).unwrap_or_default(),
            ),
            VariableType::Boolean { start, .. } => (
                "Boolean".into(),
                String::new(),
                start.map(|s| s.to_string()).unwrap_or_default(),
            ),
            VariableType::String { start, .. } => (
                "String".into(),
                String::new(),
                start.clone().unwrap_or_default(),
            ),
            // Never written by this layer (modes are ranged Integers); kept for completeness.
            VariableType::Enumeration {
                declared_type,
                start,
                ..
            } => (
                format!("Enumeration {declared_type}"),
                String::new(),
                start.map(|s| s.to_string()).unwrap_or_default(),
            ),
        };
        out.push_str(&format!(
            "<tr><td>{}</td><td><code>{}</code></td><td>{:?}</td><td>{:?}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            v.value_reference,
            html_escape(&v.name),
            v.causality,
            v.variability,
            html_escape(&ty),
            html_escape(&unit),
            html_escape(&start),
            html_escape(&range(&v.ty)),
            html_escape(v.description.as_deref().unwrap_or("")),
        ));
    }
    out.push_str("</table>\n");
    out.push_str("</body>\n</html>\n");
    out
}

/// `[min, max]` of a variable with a declared range (`-` for an open side), else empty.
fn range(ty: &VariableType) -> String {
    fn text<T: std::fmt::Display>(min: &Option<T>, max: &Option<T>) -> String {
        if min.is_none() && max.is_none() {
            return String::new();
        }
        let side = |b: &Option<T>| b.as_ref().map_or_else(|| "-".to_string(), T::to_string);
        format!("[{}, {}]", side(min), side(max))
    }
    match ty {
        VariableType::Real { min, max, .. } => text(min, max),
        VariableType::Integer { min, max, .. } | VariableType::Enumeration { min, max, .. } => {
            text(min, max)
        }
        VariableType::Boolean { .. } | VariableType::String { .. } => String::new(),
    }
}

fn info_identifier(md: &ModelDescription) -> &str {
    md.co_simulation
        .as_ref()
        .map(|c| c.model_identifier.as_str())
        .unwrap_or("")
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
    }
}
