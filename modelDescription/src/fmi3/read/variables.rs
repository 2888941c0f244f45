//! The typed pass over FMI 3.0's ModelVariables: one element per variable whose name is its
//! type, `Dimension`s for arrays, start values as lists (`Start` children for String and
//! Binary), and the checks that tie variables together (unique value references, dimensions
//! that name a structural parameter, start values of the array's size).

use xml_base::xs::{parse_boolean, parse_double};
use xml_base::{excerpt, Element};

use super::{Description, MAX_ARRAY_SIZE};
use crate::read::context::{parse_u32, Ctx};
use crate::read::ReadError;
use crate::{Initial, Variability};

/// The value type of a variable: its element's name. An Enumeration is passed as Int64.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Type {
    Float32,
    Float64,
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Int64,
    UInt64,
    Boolean,
    String,
    Binary,
    Enumeration,
}

impl Type {
    const ALL: [(&'static str, Type); 14] = [
        ("Float32", Type::Float32),
        ("Float64", Type::Float64),
        ("Int8", Type::Int8),
        ("UInt8", Type::UInt8),
        ("Int16", Type::Int16),
        ("UInt16", Type::UInt16),
        ("Int32", Type::Int32),
        ("UInt32", Type::UInt32),
        ("Int64", Type::Int64),
        ("UInt64", Type::UInt64),
        ("Boolean", Type::Boolean),
        ("String", Type::String),
        ("Binary", Type::Binary),
        ("Enumeration", Type::Enumeration),
    ];

    /// The element's name, `Float64`.
    pub fn name(self) -> &'static str {
        Type::ALL
            .iter()
            .find(|(_, t)| *t == self)
            .map_or("", |(n, _)| n)
    }

    fn from_element(name: &str) -> Option<Type> {
        Type::ALL.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
    }

    /// Whether values of this type are floating point (their variability defaults to
    /// continuous; every other type's to discrete).
    pub fn is_float(self) -> bool {
        matches!(self, Type::Float32 | Type::Float64)
    }
}

/// FMI 3.0 `causality`: FMI 2.0's and `structuralParameter`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Causality {
    StructuralParameter,
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

impl Causality {
    fn parse(s: &str) -> Option<Causality> {
        Some(match s {
            "structuralParameter" => Causality::StructuralParameter,
            "parameter" => Causality::Parameter,
            "calculatedParameter" => Causality::CalculatedParameter,
            "input" => Causality::Input,
            "output" => Causality::Output,
            "local" => Causality::Local,
            "independent" => Causality::Independent,
            _ => return None,
        })
    }

    /// The attribute's text, `structuralParameter`.
    pub fn name(self) -> &'static str {
        match self {
            Causality::StructuralParameter => "structuralParameter",
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

/// One `Dimension` of an array variable: a fixed size, or the value reference of the
/// structural parameter (or constant) whose value is the size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    Fixed(u64),
    Parameter(u32),
}

/// Values of one type, as a start attribute lists them (row-major for arrays).
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    Float32(Vec<f32>),
    Float64(Vec<f64>),
    Int8(Vec<i8>),
    UInt8(Vec<u8>),
    Int16(Vec<i16>),
    UInt16(Vec<u16>),
    Int32(Vec<i32>),
    UInt32(Vec<u32>),
    /// Int64 and Enumeration.
    Int64(Vec<i64>),
    UInt64(Vec<u64>),
    Boolean(Vec<bool>),
    String(Vec<String>),
    Binary(Vec<Vec<u8>>),
}

impl Values {
    /// How many values there are.
    pub fn len(&self) -> usize {
        match self {
            Values::Float32(v) => v.len(),
            Values::Float64(v) => v.len(),
            Values::Int8(v) => v.len(),
            Values::UInt8(v) => v.len(),
            Values::Int16(v) => v.len(),
            Values::UInt16(v) => v.len(),
            Values::Int32(v) => v.len(),
            Values::UInt32(v) => v.len(),
            Values::Int64(v) => v.len(),
            Values::UInt64(v) => v.len(),
            Values::Boolean(v) => v.len(),
            Values::String(v) => v.len(),
            Values::Binary(v) => v.len(),
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One variable of ModelVariables.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub ty: Type,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub declared_type: Option<String>,
    pub unit: Option<String>,
    pub start: Option<Values>,
    /// Empty for a scalar.
    pub dimensions: Vec<Dimension>,
    /// The value reference of the state this variable is the derivative of.
    pub derivative: Option<u32>,
    /// The names of its `Alias`es: other names of the same variable (fmpy records an output's
    /// aliases as columns of their own).
    pub aliases: Vec<String>,
    /// The line of its element, for messages about the variable.
    pub line: usize,
}

impl Variable {
    /// Whether the variable is an array.
    pub fn is_array(&self) -> bool {
        !self.dimensions.is_empty()
    }
}

pub(super) fn model_variables(list: &Element) -> Result<Vec<Variable>, ReadError> {
    list.children
        .iter()
        .filter(|el| el.name != "Annotations")
        .enumerate()
        .filter_map(|(i, el)| variable(el, i + 1).transpose())
        .collect()
}

/// A variable element, `None` for an element that is not one (warned about by the shape
/// check and skipped).
fn variable(el: &Element, position: usize) -> Result<Option<Variable>, ReadError> {
    let what = match el.attribute("name") {
        Some(name) => format!("{} \"{}\"", el.name, excerpt(name)),
        None => format!("{} #{position}", el.name),
    };
    if el.name == "Clock" || el.attribute("clocks").is_some() {
        return Err(ReadError::Unsupported {
            line: el.line,
            what: format!("{what}: clocks are not supported"),
        });
    }
    let Some(ty) = Type::from_element(&el.name) else {
        return Ok(None);
    };
    let c = Ctx::new(el, what);
    let causality = c
        .opt("causality", Causality::parse, "a causality")?
        .unwrap_or(Causality::Local);
    let default_variability = if ty.is_float() {
        Variability::Continuous
    } else {
        Variability::Discrete
    };
    let variability = c
        .opt("variability", parse_variability, "a variability")?
        .unwrap_or(default_variability);
    let initial = c.opt("initial", parse_initial, "exact, approx or calculated")?;
    let start = match ty {
        Type::String | Type::Binary => {
            let texts: Vec<&Element> = el.children_named("Start").collect();
            if texts.is_empty() {
                None
            } else {
                let mut values = Vec::with_capacity(texts.len());
                for s in &texts {
                    values.push(Ctx::new(s, format!("<Start> of {}", c.what)).req_str("value")?);
                }
                Some(match ty {
                    Type::String => Values::String(values),
                    _ => Values::Binary(
                        values
                            .iter()
                            .map(|v| {
                                parse_hex(v).ok_or_else(|| ReadError::InvalidValue {
                                    element: c.what.clone(),
                                    attribute: "start",
                                    value: excerpt(v),
                                    expected: "hexadecimal bytes (xs:hexBinary)",
                                })
                            })
                            .collect::<Result<_, _>>()?,
                    ),
                })
            }
        }
        _ => match el.attribute("start") {
            None => None,
            Some(text) => Some(
                parse_values(ty, text).ok_or_else(|| ReadError::InvalidValue {
                    element: c.what.clone(),
                    attribute: "start",
                    value: excerpt(text),
                    expected: expected_list(ty),
                })?,
            ),
        },
    };
    let dimensions = el
        .children_named("Dimension")
        .enumerate()
        .map(|(i, d)| {
            let dc = Ctx::new(d, format!("Dimension #{} of {}", i + 1, c.what));
            let fixed = dc.opt(
                "start",
                |s| s.trim().parse::<u64>().ok(),
                "an unsigned 64-bit integer",
            )?;
            let by = dc.opt("valueReference", parse_u32, "an unsigned 32-bit integer")?;
            match (fixed, by) {
                (Some(n), None) => Ok(Dimension::Fixed(n)),
                (None, Some(vr)) => Ok(Dimension::Parameter(vr)),
                _ => Err(ReadError::InvalidValue {
                    element: dc.what.clone(),
                    attribute: "start",
                    value: String::new(),
                    expected: "given exactly once, either start or valueReference",
                }),
            }
        })
        .collect::<Result<Vec<_>, ReadError>>()?;
    Ok(Some(Variable {
        name: c.req_str("name")?,
        value_reference: c.req("valueReference", parse_u32, "an unsigned 32-bit integer")?,
        description: c.opt_str("description"),
        ty,
        causality,
        variability,
        initial,
        declared_type: c.opt_str("declaredType"),
        unit: c.opt_str("unit"),
        start,
        dimensions,
        derivative: c.opt_u32("derivative")?,
        aliases: el
            .children_named("Alias")
            .map(|a| Ctx::new(a, format!("<Alias> of {}", c.what)).req_str("name"))
            .collect::<Result<_, _>>()?,
        line: el.line,
    }))
}

/// What a start list of the type must be, for messages.
fn expected_list(ty: Type) -> &'static str {
    match ty {
        Type::Float32 => "a list of numbers (xs:float)",
        Type::Float64 => "a list of numbers (xs:double)",
        Type::Boolean => "a list of booleans (true, false, 1 or 0)",
        Type::Int8 => "a list of 8-bit integers",
        Type::UInt8 => "a list of unsigned 8-bit integers",
        Type::Int16 => "a list of 16-bit integers",
        Type::UInt16 => "a list of unsigned 16-bit integers",
        Type::Int32 => "a list of 32-bit integers",
        Type::UInt32 => "a list of unsigned 32-bit integers",
        Type::Int64 | Type::Enumeration => "a list of 64-bit integers",
        Type::UInt64 => "a list of unsigned 64-bit integers",
        Type::String | Type::Binary => "a value",
    }
}

/// The whitespace-separated values of a numeric or Boolean start attribute; `None` when one
/// does not parse (String and Binary take `Start` elements and give `None` too).
pub fn parse_values(ty: Type, text: &str) -> Option<Values> {
    fn all<T>(text: &str, f: impl Fn(&str) -> Option<T>) -> Option<Vec<T>> {
        text.split_whitespace().map(f).collect()
    }
    fn int<T: std::str::FromStr>(t: &str) -> Option<T> {
        t.parse().ok()
    }
    Some(match ty {
        Type::Float64 => Values::Float64(all(text, parse_double)?),
        Type::Float32 => Values::Float32(all(text, parse_float)?),
        Type::Int8 => Values::Int8(all(text, int)?),
        Type::UInt8 => Values::UInt8(all(text, int)?),
        Type::Int16 => Values::Int16(all(text, int)?),
        Type::UInt16 => Values::UInt16(all(text, int)?),
        Type::Int32 => Values::Int32(all(text, int)?),
        Type::UInt32 => Values::UInt32(all(text, int)?),
        Type::Int64 | Type::Enumeration => Values::Int64(all(text, int)?),
        Type::UInt64 => Values::UInt64(all(text, int)?),
        Type::Boolean => Values::Boolean(all(text, parse_boolean)?),
        Type::String | Type::Binary => return None,
    })
}

/// An xs:float, rounded once from its text (not through f64): `INF`, `-INF` and `NaN` are
/// its only spellings of the specials, as for xs:double.
fn parse_float(t: &str) -> Option<f32> {
    let x = parse_double(t)?;
    if x.is_finite() {
        t.trim().parse().ok()
    } else {
        Some(x as f32)
    }
}

fn parse_hex(s: &str) -> Option<Vec<u8>> {
    let s = s.trim();
    if s.len() % 2 != 0 || !s.is_ascii() {
        return None;
    }
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).ok())
        .collect()
}

fn parse_variability(s: &str) -> Option<Variability> {
    Some(match s {
        "constant" => Variability::Constant,
        "fixed" => Variability::Fixed,
        "tunable" => Variability::Tunable,
        "discrete" => Variability::Discrete,
        "continuous" => Variability::Continuous,
        _ => return None,
    })
}

fn parse_initial(s: &str) -> Option<Initial> {
    Some(match s {
        "exact" => Initial::Exact,
        "approx" => Initial::Approx,
        "calculated" => Initial::Calculated,
        _ => return None,
    })
}

/// The checks across variables: value references are unique (FMI 3.0 has no aliases by
/// value reference), a dimension names a UInt64 structural parameter or constant with a
/// scalar start, an array is at most [`MAX_ARRAY_SIZE`] elements, and its start value lists
/// all of them.
pub(super) fn check_references(d: &Description) -> Result<(), ReadError> {
    let mut seen = std::collections::HashMap::new();
    for v in &d.model_variables {
        if let Some(first) = seen.insert(v.value_reference, v) {
            return Err(ReadError::Unsupported {
                line: v.line,
                what: format!(
                    "{} \"{}\" has valueReference=\"{}\", as {} \"{}\" on line {} has; FMI 3.0 \
                     value references are unique",
                    v.ty.name(),
                    v.name,
                    v.value_reference,
                    first.ty.name(),
                    first.name,
                    first.line
                ),
            });
        }
    }
    for v in &d.model_variables {
        for dim in &v.dimensions {
            if let Dimension::Parameter(vr) = *dim {
                let ok = seen.get(&vr).is_some_and(|p| {
                    p.ty == Type::UInt64
                        && !p.is_array()
                        && matches!(&p.start, Some(s) if s.len() == 1)
                        && (p.causality == Causality::StructuralParameter
                            || p.variability == Variability::Constant)
                });
                if !ok {
                    return Err(ReadError::Unsupported {
                        line: v.line,
                        what: format!(
                            "{} \"{}\": a Dimension refers to valueReference=\"{vr}\", which is \
                             not a UInt64 structural parameter or constant with a start value",
                            v.ty.name(),
                            v.name
                        ),
                    });
                }
            }
        }
        if !v.is_array() {
            if let Some(start) = &v.start {
                if start.len() != 1 && !matches!(v.ty, Type::String | Type::Binary) {
                    return Err(count_error(v, 1, start.len()));
                }
            }
            continue;
        }
        let size =
            d.size(v)
                .filter(|&n| n <= MAX_ARRAY_SIZE)
                .ok_or_else(|| ReadError::Unsupported {
                    line: v.line,
                    what: format!(
                        "{} \"{}\" has more than {MAX_ARRAY_SIZE} elements",
                        v.ty.name(),
                        v.name
                    ),
                })?;
        if let Some(start) = &v.start {
            if start.len() != size {
                return Err(count_error(v, size, start.len()));
            }
        }
    }
    Ok(())
}

fn count_error(v: &Variable, size: usize, found: usize) -> ReadError {
    ReadError::Unsupported {
        line: v.line,
        what: format!(
            "{} \"{}\" has {size} element{}, its start value {found}",
            v.ty.name(),
            v.name,
            if size == 1 { "" } else { "s" }
        ),
    }
}
