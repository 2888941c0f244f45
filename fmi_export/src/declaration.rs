//! A model's variables as every model description declares them, whatever its FMI version:
//! value reference, description, whether the start value is written, `initial`, the value
//! references of the parameters an output's initial value is computed from, and the units
//! used, each with its SI definition, in the order of first use. Checked once: names unique,
//! ranges finite, ordered and holding the start, units known, dependencies declared.
//!
//! Each surface turns a [`Declaration`] into the XML of its version (FMI 2.0's `ScalarVariable`
//! with a typed child, FMI 3.0's typed element) and into `documentation/index.html`
//! ([`Declaration::documentation_html`]), so the two descriptions of one model cannot disagree
//! on a unit, a range, a start value or a text.

#![forbid(unsafe_code)]

use model_description::{BaseUnit, Initial, Unit};

use crate::describe::{
    check_dependencies, check_names, check_range, html_escape, si_of, variable_description,
    DescribeError,
};
use crate::surface::Surface;
use crate::variable::{time_value_reference, Causality, Kind, Variable, TIME};
use crate::Model;

/// One variable as a model description declares it.
#[derive(Debug, Clone, PartialEq)]
pub struct Declared {
    pub value_reference: u32,
    pub variable: &'static Variable,
    /// The description, with a strict bound said in words ([`variable_description`]).
    pub description: Option<String>,
    /// Whether the start value is written: not for outputs (`initial="calculated"`, computed
    /// by the FMU) and not for the independent variable.
    pub has_start: bool,
    /// `calculated` for outputs; otherwise the attribute is left to its default.
    pub initial: Option<Initial>,
    /// For outputs, the value references of the parameters their initial value is computed
    /// from, in the order declared ([`Variable::computed_from`]).
    pub initial_dependencies: Vec<u32>,
}

impl Declared {
    /// The start value as the documentation shows it (empty when not written).
    fn start_text(&self) -> String {
        if !self.has_start {
            return String::new();
        }
        match self.variable.kind {
            Kind::Real { start, .. } => start.to_string(),
            Kind::Integer { start, .. } => start.to_string(),
            Kind::Boolean { start } => start.to_string(),
        }
    }

    /// `[min, max]` of a variable with a declared range (`[0, inf)` for an open side), else
    /// empty.
    fn range_text(&self) -> String {
        fn text<T: std::fmt::Display>(min: Option<T>, max: Option<T>) -> String {
            if min.is_none() && max.is_none() {
                return String::new();
            }
            crate::variable::range_text(min.map(|b| b.to_string()), max.map(|b| b.to_string()))
        }
        match self.variable.kind {
            Kind::Real { min, max, .. } => text(min, max),
            Kind::Integer { min, max, .. } => text(min, max),
            Kind::Boolean { .. } => String::new(),
        }
    }

    /// The unit of a Real, empty for a dimensionless one and for the other types.
    pub fn unit(&self) -> Option<&'static str> {
        match self.variable.kind {
            Kind::Real { unit, .. } if !unit.is_empty() => Some(unit),
            _ => None,
        }
    }
}

/// Every variable of a model through one surface, and the units they use.
#[derive(Debug, Clone, PartialEq)]
pub struct Declaration {
    pub units: Vec<Unit>,
    pub variables: Vec<Declared>,
}

impl Declaration {
    /// The variable table of `M`, then [`TIME`] when `S` declares it, each at its value
    /// reference.
    pub fn of<M: Model, S: Surface>() -> Result<Declaration, DescribeError> {
        let mut vars: Vec<&'static Variable> = M::VARIABLES.iter().collect();
        if S::DECLARES_TIME {
            debug_assert_eq!(vars.len() as u32, time_value_reference(M::VARIABLES));
            vars.push(&TIME);
        }
        declare(&vars)
    }

    /// `documentation/index.html`: the model's documentation paragraphs and a table of every
    /// variable, in the words of the surface `S`; `token` is the description's GUID or
    /// instantiation token.
    pub fn documentation_html<M: Model, S: Surface>(&self, token: &str) -> String {
        let info = &M::INFO;
        let mut out = String::new();
        out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\">");
        out.push_str(&format!("<title>{}</title>", html_escape(info.model_name)));
        out.push_str(
            "<style>body{font-family:sans-serif;max-width:60em;margin:2em auto}\
             table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px;\
             text-align:left}</style></head>\n<body>\n",
        );
        out.push_str(&format!("<h1>{}</h1>\n", html_escape(info.model_name)));
        out.push_str(&format!(
            "<p><em>{}</em></p>\n",
            html_escape(info.description)
        ));
        for para in info.documentation.split("\n\n") {
            let para = para.trim();
            if !para.is_empty() {
                out.push_str(&format!("<p>{}</p>\n", html_escape(para)));
            }
        }
        let kind = S::NAMES.token_kind;
        let mut label = kind.chars();
        let label = label.next().map_or_else(String::new, |first| {
            first.to_uppercase().chain(label).collect::<String>()
        });
        out.push_str(&format!(
            "<p>{label} <code>{}</code>, {} co-simulation, model identifier <code>{}</code>.</p>\n",
            html_escape(token),
            S::NAMES.standard,
            html_escape(info.model_identifier)
        ));
        out.push_str(
            "<h2>Variables</h2>\n<table>\n<tr><th>value reference</th><th>name</th>\
             <th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th>\
             <th>range</th><th>description</th></tr>\n",
        );
        for d in &self.variables {
            let v = d.variable;
            out.push_str(&format!(
                "<tr><td>{}</td><td><code>{}</code></td><td>{:?}</td><td>{:?}</td><td>{}</td>\
                 <td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                d.value_reference,
                html_escape(v.name),
                v.causality,
                v.variability,
                html_escape(S::type_name(&v.kind)),
                html_escape(d.unit().unwrap_or("")),
                html_escape(&d.start_text()),
                html_escape(&d.range_text()),
                html_escape(d.description.as_deref().unwrap_or("")),
            ));
        }
        out.push_str("</table>\n");
        out.push_str("</body>\n</html>\n");
        out
    }
}

/// Declare `vars`, each at its position as value reference.
fn declare(vars: &[&'static Variable]) -> Result<Declaration, DescribeError> {
    check_names(vars)?;
    let mut units: Vec<Unit> = Vec::new();
    let mut variables = Vec::with_capacity(vars.len());
    for (vr, v) in (0u32..).zip(vars.iter().copied()) {
        match v.kind {
            Kind::Real {
                unit,
                start,
                min,
                max,
            } => {
                check_range(v.name, start, min, max)?;
                if !unit.is_empty() && !units.iter().any(|u| u.name == unit) {
                    let e = si_of(v.name, unit)?;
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
            }
            Kind::Integer { start, min, max } => {
                check_range(v.name, start.into(), min.map(f64::from), max.map(f64::from))?;
            }
            Kind::Boolean { .. } => {}
        }
        check_dependencies(v, vars)?;
        let initial_dependencies = v
            .initial_dependencies
            .iter()
            .filter_map(|d| (0u32..).zip(vars).find(|(_, w)| w.name == *d).map(|p| p.0))
            .collect();
        variables.push(Declared {
            value_reference: vr,
            variable: v,
            description: variable_description(v),
            has_start: !matches!(v.causality, Causality::Output | Causality::Independent),
            initial: (v.causality == Causality::Output).then_some(Initial::Calculated),
            initial_dependencies,
        });
    }
    Ok(Declaration { units, variables })
}
