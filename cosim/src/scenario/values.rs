//! Values of variables: the FMI 2.0 rules for what can be set and when, TOML and command-line
//! values checked against a variable's type (Enumerations by item name or integer), type
//! compatibility of connections, and the "did you mean" suggestions of every message.

use model_description::{
    BaseType, Causality, Initial, ModelDescription, ScalarVariable, SimpleTypeKind, Variability,
    VariableType,
};

use crate::signal::Interpolation;
use crate::system::{Phase, Value, ValueType};

pub fn default_interpolation(sv: &ScalarVariable) -> Interpolation {
    match (&sv.ty, sv.variability) {
        (VariableType::Real { .. }, Variability::Continuous) => Interpolation::Linear,
        _ => Interpolation::Hold,
    }
}

/// When a variable can be given a value before the first step (the rules fmpy applies:
/// settable in the instantiated state, else in initialisation mode, else not at all).
pub fn settable(sv: &ScalarVariable) -> Result<Phase, String> {
    settable_by(sv.causality, sv.variability, sv.effective_initial())
}

/// [`settable`] by a variable's causality, variability and `initial` in effect (FMI 3.0
/// keeps FMI 2.0's rules).
pub fn settable_by(
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
) -> Result<Phase, String> {
    let non_constant = variability != Variability::Constant;
    if causality == Causality::Input
        || (non_constant && matches!(initial, Some(Initial::Exact | Initial::Approx)))
    {
        return Ok(Phase::Instantiated);
    }
    if (causality != Causality::Parameter && variability == Variability::Tunable)
        || (non_constant && initial == Some(Initial::Exact))
    {
        return Ok(Phase::Initialization);
    }
    Err(format!(
        "cannot be set: it is {} with variability {}{}",
        causality_text(causality),
        variability_text(variability),
        match initial {
            Some(Initial::Calculated) => " and initial=\"calculated\"",
            _ => "",
        }
    ))
}

pub fn causality_text(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "a parameter",
        Causality::CalculatedParameter => "a calculated parameter",
        Causality::Input => "an input",
        Causality::Output => "an output",
        Causality::Local => "a local variable",
        Causality::Independent => "the independent variable",
    }
}

fn variability_text(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

pub fn type_text(ty: &VariableType) -> String {
    match ty {
        VariableType::Real { .. } => "Real".into(),
        VariableType::Integer { .. } => "Integer".into(),
        VariableType::Boolean { .. } => "Boolean".into(),
        VariableType::String { .. } => "String".into(),
        VariableType::Enumeration { declared_type, .. } => {
            format!("Enumeration {declared_type}")
        }
    }
}

/// Whether an output of type `from` may drive an input of type `to`: the same base type;
/// Integer and Enumeration mix (both go through fmi2Get/SetInteger), two Enumerations only
/// of the same declared type.
pub fn compatible(from: &VariableType, to: &VariableType) -> bool {
    use VariableType as T;
    match (from, to) {
        (T::Real { .. }, T::Real { .. })
        | (T::Boolean { .. }, T::Boolean { .. })
        | (T::String { .. }, T::String { .. })
        | (T::Integer { .. }, T::Integer { .. })
        | (T::Integer { .. }, T::Enumeration { .. })
        | (T::Enumeration { .. }, T::Integer { .. }) => true,
        (
            T::Enumeration {
                declared_type: a, ..
            },
            T::Enumeration {
                declared_type: b, ..
            },
        ) => a == b,
        _ => false,
    }
}

/// The type the fmi2Get/Set functions use for a variable (Enumeration is Integer).
pub fn value_type(sv: &ScalarVariable) -> ValueType {
    match sv.ty.base_type() {
        BaseType::Real => ValueType::Float64,
        BaseType::Integer | BaseType::Enumeration => ValueType::Int32,
        BaseType::Boolean => ValueType::Boolean,
        BaseType::String => ValueType::String,
    }
}

pub fn suggest<'c>(name: &str, candidates: impl IntoIterator<Item = &'c str>) -> String {
    let limit = (name.chars().count() / 3).max(2);
    candidates
        .into_iter()
        .map(|c| (edit_distance(name, c), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| format!("; did you mean \"{c}\"?"))
        .unwrap_or_default()
}

/// Levenshtein distance over characters.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    let mut current = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        current[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let substitution = previous[j] + usize::from(ca != *cb);
            current[j + 1] = substitution.min(previous[j + 1] + 1).min(current[j] + 1);
        }
        std::mem::swap(&mut previous, &mut current);
    }
    previous[b.len()]
}

/// The items of the Enumeration type of `sv`, if it is one.
fn enumeration_items<'m>(
    md: &'m ModelDescription,
    sv: &ScalarVariable,
) -> Option<&'m [model_description::EnumerationItem]> {
    let VariableType::Enumeration { declared_type, .. } = &sv.ty else {
        return None;
    };
    match md.simple_type(declared_type).map(|t| &t.kind) {
        Some(SimpleTypeKind::Enumeration { items, .. }) => Some(items),
        _ => None,
    }
}

fn enumeration_value(
    md: &ModelDescription,
    sv: &ScalarVariable,
    item: &str,
) -> Result<Value, String> {
    let items = enumeration_items(md, sv).unwrap_or(&[]);
    items
        .iter()
        .find(|i| i.name == item)
        .map(|i| Value::Int32(i.value))
        .ok_or_else(|| {
            format!(
                "\"{item}\" is not an item of {}{}{}",
                type_text(&sv.ty),
                suggest(item, items.iter().map(|i| i.name.as_str())),
                if items.is_empty() {
                    String::new()
                } else {
                    format!(
                        " (items: {})",
                        items
                            .iter()
                            .map(|i| format!("{}={}", i.name, i.value))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                }
            )
        })
}

/// Checks an Enumeration integer against the items of its type.
fn enumeration_integer(
    md: &ModelDescription,
    sv: &ScalarVariable,
    v: i64,
) -> Result<Value, String> {
    let items = enumeration_items(md, sv).unwrap_or(&[]);
    let v = i32::try_from(v).map_err(|_| format!("{v} is out of the Integer range"))?;
    if !items.is_empty() && !items.iter().any(|i| i.value == v) {
        return Err(format!(
            "{v} is not a value of {} (items: {})",
            type_text(&sv.ty),
            items
                .iter()
                .map(|i| format!("{}={}", i.name, i.value))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(Value::Int32(v))
}

/// A TOML value for a variable, checked against its type and its range ([`within_range`]).
pub fn toml_value(
    md: &ModelDescription,
    sv: &ScalarVariable,
    value: &toml::Value,
) -> Result<Value, String> {
    within_range(md, sv, from_toml(md, sv, value)?)
}

fn from_toml(
    md: &ModelDescription,
    sv: &ScalarVariable,
    value: &toml::Value,
) -> Result<Value, String> {
    use toml::Value as T;
    let wrong = |expected: &str| {
        Err(format!(
            "expected {expected} for a {} variable, found {}",
            type_text(&sv.ty),
            value.type_str()
        ))
    };
    match (&sv.ty, value) {
        (VariableType::Real { .. }, T::Float(f)) => finite(*f),
        (VariableType::Real { .. }, T::Integer(i)) => finite(*i as f64),
        (VariableType::Real { .. }, _) => wrong("a number"),
        (VariableType::Integer { .. }, T::Integer(i)) => i32::try_from(*i)
            .map(Value::Int32)
            .map_err(|_| format!("{i} is out of the Integer range")),
        (VariableType::Integer { .. }, _) => wrong("an integer"),
        (VariableType::Enumeration { .. }, T::Integer(i)) => enumeration_integer(md, sv, *i),
        (VariableType::Enumeration { .. }, T::String(s)) => enumeration_value(md, sv, s),
        (VariableType::Enumeration { .. }, _) => wrong("an item name or an integer"),
        (VariableType::Boolean { .. }, T::Boolean(b)) => Ok(Value::Boolean(*b)),
        (VariableType::Boolean { .. }, _) => wrong("true or false"),
        (VariableType::String { .. }, T::String(s)) => Ok(Value::String(s.clone())),
        (VariableType::String { .. }, _) => wrong("a string"),
    }
}

fn finite(v: f64) -> Result<Value, String> {
    if v.is_finite() {
        Ok(Value::Float64(v))
    } else {
        Err(format!("{} is not finite", crate::recorder::Num(v)))
    }
}

/// A command-line value for a variable (`--set`, `--start-values`), checked against its type
/// and its range ([`within_range`]).
pub fn text_value(md: &ModelDescription, sv: &ScalarVariable, text: &str) -> Result<Value, String> {
    within_range(md, sv, from_text(md, sv, text)?)
}

fn from_text(md: &ModelDescription, sv: &ScalarVariable, text: &str) -> Result<Value, String> {
    match &sv.ty {
        VariableType::Real { .. } => text
            .parse::<f64>()
            .map_err(|_| format!("\"{text}\" is not a number"))
            .and_then(finite),
        VariableType::Integer { .. } => text
            .parse::<i32>()
            .map(Value::Int32)
            .map_err(|_| format!("\"{text}\" is not an Integer")),
        VariableType::Enumeration { .. } => match text.parse::<i64>() {
            Ok(i) => enumeration_integer(md, sv, i),
            Err(_) => enumeration_value(md, sv, text),
        },
        VariableType::Boolean { .. } => match text {
            "true" | "True" | "1" => Ok(Value::Boolean(true)),
            "false" | "False" | "0" => Ok(Value::Boolean(false)),
            _ => Err(format!("\"{text}\" is not a Boolean (true/false)")),
        },
        VariableType::String { .. } => Ok(Value::String(text.to_string())),
    }
}

/// A value given for a variable from outside a file: as the command line wrote it, or typed.
pub enum Given<'a> {
    Text(&'a str),
    Value(&'a Value),
}

/// A typed value for a variable (a library caller's [`super::Set::Typed`]), checked against
/// its type with the rules of a value in the system file: any number sets a Real, an integer
/// of any width an Integer whose range holds it, an integer or an item name an Enumeration;
/// then against the variable's range ([`within_range`]).
pub fn typed_value(
    md: &ModelDescription,
    sv: &ScalarVariable,
    value: &Value,
) -> Result<Value, String> {
    within_range(md, sv, from_typed(md, sv, value)?)
}

fn from_typed(md: &ModelDescription, sv: &ScalarVariable, value: &Value) -> Result<Value, String> {
    let wrong = |expected: &str| {
        Err(format!(
            "expected {expected} for a {} variable, found {}",
            type_text(&sv.ty),
            found(value)
        ))
    };
    match (&sv.ty, value) {
        (VariableType::Real { .. }, Value::Float64(v)) => finite(*v),
        (VariableType::Real { .. }, Value::Float32(v)) => finite(f64::from(*v)),
        (VariableType::Real { .. }, v) => match integer(v) {
            Some(i) => finite(i as f64),
            None => wrong("a number"),
        },
        (VariableType::Integer { .. }, v) => match integer(v) {
            Some(i) => i32::try_from(i)
                .map(Value::Int32)
                .map_err(|_| format!("{i} is out of the Integer range")),
            None => wrong("an integer"),
        },
        (VariableType::Enumeration { .. }, Value::String(s)) => enumeration_value(md, sv, s),
        (VariableType::Enumeration { .. }, v) => match integer(v) {
            Some(i) => match i64::try_from(i) {
                Ok(i) => enumeration_integer(md, sv, i),
                Err(_) => Err(format!("{i} is out of the Integer range")),
            },
            None => wrong("an item name or an integer"),
        },
        (VariableType::Boolean { .. }, Value::Boolean(b)) => Ok(Value::Boolean(*b)),
        (VariableType::Boolean { .. }, _) => wrong("true or false"),
        (VariableType::String { .. }, Value::String(s)) => Ok(Value::String(s.clone())),
        (VariableType::String { .. }, _) => wrong("a string"),
    }
}

/// The `min` and `max` of a Real, Integer or Enumeration variable: its own, else those of its
/// declared type (FMI 2.0: a variable's attributes override its type's).
fn range(md: &ModelDescription, sv: &ScalarVariable) -> (Option<f64>, Option<f64>) {
    let declared = sv
        .ty
        .declared_type()
        .and_then(|name| md.simple_type(name))
        .map(|t| &t.kind);
    let (type_min, type_max) = match declared {
        Some(SimpleTypeKind::Real { min, max, .. }) => (*min, *max),
        Some(SimpleTypeKind::Integer { min, max, .. }) => (min.map(f64::from), max.map(f64::from)),
        _ => (None, None),
    };
    let (min, max) = match &sv.ty {
        VariableType::Real { min, max, .. } => (*min, *max),
        VariableType::Integer { min, max, .. } | VariableType::Enumeration { min, max, .. } => {
            (min.map(f64::from), max.map(f64::from))
        }
        _ => (None, None),
    };
    (min.or(type_min), max.or(type_max))
}

/// Refuses a start value or an override outside the `min`/`max` of its variable, before any
/// FMU is called: the FMU would refuse it with fmi2Error, and say why only in its log. The
/// values passed over connections are not checked (they change at every step).
pub fn within_range(
    md: &ModelDescription,
    sv: &ScalarVariable,
    value: Value,
) -> Result<Value, String> {
    let integer = matches!(
        sv.ty,
        VariableType::Integer { .. } | VariableType::Enumeration { .. }
    );
    let x = match &value {
        Value::Float64(x) => *x,
        Value::Int32(i) => f64::from(*i),
        _ => return Ok(value),
    };
    let (min, max) = range(md, sv);
    if min.is_some_and(|lo| x < lo) || max.is_some_and(|hi| x > hi) {
        let text = |v: f64| {
            if integer {
                format!("{}", v as i64)
            } else {
                crate::recorder::Num(v).to_string()
            }
        };
        return Err(format!(
            "{} is outside its range {}",
            text(x),
            range_text(min.map(text), max.map(text))
        ));
    }
    Ok(value)
}

/// `[min, max]`, with an open end as infinity: `[0, inf)`, `(-inf, 3]`.
pub fn range_text(min: Option<String>, max: Option<String>) -> String {
    format!(
        "{}, {}",
        min.map_or_else(|| "(-inf".to_string(), |m| format!("[{m}")),
        max.map_or_else(|| "inf)".to_string(), |m| format!("{m}]"))
    )
}

/// The integer an integer value of any width holds.
fn integer(v: &Value) -> Option<i128> {
    Some(match v {
        Value::Int8(x) => i128::from(*x),
        Value::UInt8(x) => i128::from(*x),
        Value::Int16(x) => i128::from(*x),
        Value::UInt16(x) => i128::from(*x),
        Value::Int32(x) => i128::from(*x),
        Value::UInt32(x) => i128::from(*x),
        Value::Int64(x) => i128::from(*x),
        Value::UInt64(x) => i128::from(*x),
        _ => return None,
    })
}

/// What a typed value is, for messages: `Float64`, `Int64 array`.
fn found(v: &Value) -> String {
    match v {
        Value::Array(a) => format!("{} array", a.value_type().fmi3_name()),
        other => other.value_type().fmi3_name().to_string(),
    }
}

/// A value as the system file writes it (an Enumeration as its integer, a Binary as its
/// bytes, an array as a TOML array); an unsigned 64-bit integer beyond TOML's range has no
/// form there.
pub fn to_toml(value: &Value) -> Result<toml::Value, String> {
    use toml::Value as T;
    Ok(match value {
        Value::Float32(v) => T::Float(f64::from(*v)),
        Value::Float64(v) => T::Float(*v),
        Value::Int8(v) => T::Integer(i64::from(*v)),
        Value::UInt8(v) => T::Integer(i64::from(*v)),
        Value::Int16(v) => T::Integer(i64::from(*v)),
        Value::UInt16(v) => T::Integer(i64::from(*v)),
        Value::Int32(v) => T::Integer(i64::from(*v)),
        Value::UInt32(v) => T::Integer(i64::from(*v)),
        Value::Int64(v) => T::Integer(*v),
        Value::UInt64(v) => T::Integer(
            i64::try_from(*v)
                .map_err(|_| format!("the UInt64 value {v} is beyond the integers of TOML"))?,
        ),
        Value::Boolean(v) => T::Boolean(*v),
        Value::String(v) => T::String(v.clone()),
        Value::Binary(v) => T::Array(v.iter().map(|b| T::Integer(i64::from(*b))).collect()),
        Value::Array(a) => T::Array(
            (0..a.len())
                .filter_map(|k| a.get(k))
                .map(|x| to_toml(&x))
                .collect::<Result<_, _>>()?,
        ),
    })
}
