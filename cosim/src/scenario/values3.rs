//! Values given for FMI 3.0 variables (a system file's TOML, the command line's text, a
//! library's typed values) checked against the variable's type and shape before any FMU is
//! called: a number that does not fit the type (300 for an Int8, 1.5 for an Int32, 1e39 for
//! a Float32), a list of the wrong length for an array, a list for a scalar, an Enumeration
//! value that is not one of its items. Arrays are given row-major as one list (nested lists
//! are read row by row), as many values as the variable has elements, its structural
//! parameters at their start values.

use model_description::fmi3::read::{Description, Type, Variable};

use crate::recorder::Num;
use crate::system::{Array, Value};

/// One given value before it meets its type.
#[derive(Debug, Clone)]
enum Item {
    Int(i128),
    Float(f64),
    Bool(bool),
    Str(String),
}

impl Item {
    fn text(&self) -> String {
        match self {
            Item::Int(i) => i.to_string(),
            Item::Float(f) => Num(*f).to_string(),
            Item::Bool(b) => b.to_string(),
            Item::Str(s) => format!("\"{s}\""),
        }
    }
}

/// A scalar or the elements of a list, as given.
enum Given {
    One(Item),
    List(Vec<Item>),
}

/// A system file's value for `v`.
pub fn toml_value(d: &Description, v: &Variable, value: &toml::Value) -> Result<Value, String> {
    fn item(value: &toml::Value) -> Result<Item, String> {
        use toml::Value as T;
        Ok(match value {
            T::Integer(i) => Item::Int(i128::from(*i)),
            T::Float(f) => Item::Float(*f),
            T::Boolean(b) => Item::Bool(*b),
            T::String(s) => Item::Str(s.clone()),
            other => return Err(format!("a value cannot be a TOML {}", other.type_str())),
        })
    }
    fn flatten(list: &[toml::Value], out: &mut Vec<Item>) -> Result<(), String> {
        for x in list {
            match x {
                toml::Value::Array(inner) => flatten(inner, out)?,
                other => out.push(item(other)?),
            }
        }
        Ok(())
    }
    let given = match value {
        toml::Value::Array(list) => {
            let mut items = Vec::new();
            flatten(list, &mut items)?;
            Given::List(items)
        }
        other => Given::One(item(other)?),
    };
    fit(d, v, given)
}

/// A library caller's typed value for `v` (a scalar, or an array for an array variable).
pub fn typed_value(d: &Description, v: &Variable, value: &Value) -> Result<Value, String> {
    fn item(value: &Value) -> Result<Item, String> {
        Ok(match value {
            Value::Float32(x) => Item::Float(f64::from(*x)),
            Value::Float64(x) => Item::Float(*x),
            Value::Int8(x) => Item::Int(i128::from(*x)),
            Value::UInt8(x) => Item::Int(i128::from(*x)),
            Value::Int16(x) => Item::Int(i128::from(*x)),
            Value::UInt16(x) => Item::Int(i128::from(*x)),
            Value::Int32(x) => Item::Int(i128::from(*x)),
            Value::UInt32(x) => Item::Int(i128::from(*x)),
            Value::Int64(x) => Item::Int(i128::from(*x)),
            Value::UInt64(x) => Item::Int(i128::from(*x)),
            Value::Boolean(b) => Item::Bool(*b),
            Value::String(s) => Item::Str(s.clone()),
            Value::Binary(_) | Value::Array(_) => {
                return Err(format!(
                    "a value cannot be {}",
                    value.value_type().fmi3_name()
                ))
            }
        })
    }
    let given = match value {
        Value::Array(a) => Given::List(
            (0..a.len())
                .filter_map(|k| a.get(k))
                .map(|x| item(&x))
                .collect::<Result<_, _>>()?,
        ),
        scalar => Given::One(item(scalar)?),
    };
    fit(d, v, given)
}

/// The command line's text for `v`: one value, or an array's values separated by spaces (a
/// String scalar is the whole text).
pub fn text_value(d: &Description, v: &Variable, text: &str) -> Result<Value, String> {
    let item = |token: &str| -> Result<Item, String> {
        Ok(match v.ty {
            Type::String => Item::Str(token.to_string()),
            Type::Boolean => match token {
                "true" | "True" | "1" => Item::Bool(true),
                "false" | "False" | "0" => Item::Bool(false),
                _ => return Err(format!("\"{token}\" is not a Boolean (true/false)")),
            },
            _ => match (token.parse::<i128>(), token.parse::<f64>()) {
                (Ok(i), _) => Item::Int(i),
                (_, Ok(f)) => Item::Float(f),
                _ if v.ty == Type::Enumeration => Item::Str(token.to_string()),
                _ => return Err(format!("\"{token}\" is not a number")),
            },
        })
    };
    let given = if v.ty == Type::String && !v.is_array() {
        Given::One(Item::Str(text.to_string()))
    } else {
        let tokens: Vec<&str> = text.split_whitespace().collect();
        match tokens.as_slice() {
            [one] if !v.is_array() => Given::One(item(one)?),
            _ => Given::List(tokens.into_iter().map(item).collect::<Result<_, _>>()?),
        }
    };
    fit(d, v, given)
}

/// The type as messages write it: `Int8`, `Float64[3]`, `Enumeration Mode`.
pub(crate) fn type_text(d: &Description, v: &Variable) -> String {
    let base = match (&v.ty, &v.declared_type) {
        (Type::Enumeration, Some(t)) => format!("Enumeration {t}"),
        (ty, _) => ty.name().to_string(),
    };
    match d.shape(v) {
        Some(s) if !s.is_empty() => format!(
            "{base}[{}]",
            s.iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(",")
        ),
        _ => base,
    }
}

fn fit(d: &Description, v: &Variable, given: Given) -> Result<Value, String> {
    if v.ty == Type::Binary {
        return Err("a Binary variable is not set by a system".into());
    }
    let ty = type_text(d, v);
    match (v.is_array(), given) {
        (false, Given::One(item)) => element(d, v, &item),
        (false, Given::List(items)) => Err(format!(
            "expected one value for a {ty} variable, found a list of {}",
            items.len()
        )),
        (true, Given::One(item)) => Err(format!(
            "expected a list of {} values for a {ty} variable, found {}",
            d.size(v).unwrap_or(0),
            item.text()
        )),
        (true, Given::List(items)) => {
            let n = d.size(v).unwrap_or(0);
            if items.len() != n {
                return Err(format!(
                    "expected {n} values for a {ty} variable, found {}",
                    items.len()
                ));
            }
            let values = items
                .iter()
                .enumerate()
                .map(|(k, item)| element(d, v, item).map_err(|m| format!("element {}: {m}", k + 1)))
                .collect::<Result<Vec<_>, _>>()?;
            Ok(Value::Array(collect(
                crate::simulate3::value_type(v.ty),
                values,
            )))
        }
    }
}

/// Scalars of one type as an array of that type.
fn collect(ty: crate::system::ValueType, values: Vec<Value>) -> Array {
    macro_rules! arrays {
        ($($v:ident),*) => {
            match ty {
                $(crate::system::ValueType::$v => Array::$v(
                    values.into_iter().filter_map(|x| match x {
                        Value::$v(x) => Some(x),
                        _ => None,
                    }).collect()
                ),)*
                crate::system::ValueType::Binary => Array::Binary(Vec::new()),
            }
        };
    }
    arrays!(
        Float32, Float64, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Boolean, String
    )
}

/// One value of the variable's type.
fn element(d: &Description, v: &Variable, item: &Item) -> Result<Value, String> {
    let name = v.ty.name();
    let wrong = |expected: &str| {
        Err(format!(
            "expected {expected} for a {} variable, found {}",
            type_text(d, v),
            item.text()
        ))
    };
    macro_rules! integer {
        ($variant:ident, $t:ty) => {
            match item {
                Item::Int(i) => <$t>::try_from(*i).map(Value::$variant).map_err(|_| {
                    format!(
                        "{i} is out of the {name} range [{}, {}]",
                        <$t>::MIN,
                        <$t>::MAX
                    )
                }),
                _ => wrong("an integer"),
            }
        };
    }
    match v.ty {
        Type::Float64 => match item {
            Item::Float(f) => finite(*f).map(Value::Float64),
            Item::Int(i) => Ok(Value::Float64(*i as f64)),
            _ => wrong("a number"),
        },
        Type::Float32 => match item {
            Item::Float(f) => {
                let x = finite(*f)? as f32;
                if x.is_finite() {
                    Ok(Value::Float32(x))
                } else {
                    Err(format!(
                        "{} is out of the Float32 range (magnitude at most {:e})",
                        Num(*f),
                        f32::MAX
                    ))
                }
            }
            Item::Int(i) => Ok(Value::Float32(*i as f32)),
            _ => wrong("a number"),
        },
        Type::Int8 => integer!(Int8, i8),
        Type::UInt8 => integer!(UInt8, u8),
        Type::Int16 => integer!(Int16, i16),
        Type::UInt16 => integer!(UInt16, u16),
        Type::Int32 => integer!(Int32, i32),
        Type::UInt32 => integer!(UInt32, u32),
        Type::Int64 => integer!(Int64, i64),
        Type::UInt64 => integer!(UInt64, u64),
        Type::Boolean => match item {
            Item::Bool(b) => Ok(Value::Boolean(*b)),
            _ => wrong("true or false"),
        },
        Type::String => match item {
            Item::Str(s) => Ok(Value::String(s.clone())),
            _ => wrong("a string"),
        },
        Type::Enumeration => enumeration(d, v, item).or_else(|m| match m {
            Some(m) => Err(m),
            None => wrong("an item name or an integer"),
        }),
        Type::Binary => Err("a Binary variable is not set by a system".into()),
    }
}

/// An Enumeration's value (an Int64) by item name or integer, checked against the items of
/// its declared type; `Err(None)` for a value of neither kind.
fn enumeration(d: &Description, v: &Variable, item: &Item) -> Result<Value, Option<String>> {
    let items = v
        .declared_type
        .as_ref()
        .and_then(|t| d.enumeration_types.iter().find(|e| &e.name == t))
        .map_or(&[][..], |e| e.items.as_slice());
    let list = || {
        items
            .iter()
            .map(|i| format!("{}={}", i.name, i.value))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let ty = type_text(d, v);
    match item {
        Item::Int(i) => {
            let i = i64::try_from(*i)
                .map_err(|_| Some(format!("{i} is out of the Int64 range of an Enumeration")))?;
            if !items.is_empty() && !items.iter().any(|x| x.value == i) {
                return Err(Some(format!(
                    "{i} is not a value of {ty} (items: {})",
                    list()
                )));
            }
            Ok(Value::Int64(i))
        }
        Item::Str(s) => items
            .iter()
            .find(|x| &x.name == s)
            .map(|x| Value::Int64(x.value))
            .ok_or_else(|| {
                Some(format!(
                    "\"{s}\" is not an item of {ty}{} (items: {})",
                    super::suggest(s, items.iter().map(|x| x.name.as_str())),
                    list()
                ))
            }),
        _ => Err(None),
    }
}

fn finite(f: f64) -> Result<f64, String> {
    if f.is_finite() {
        Ok(f)
    } else {
        Err(format!("{} is not finite", Num(f)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t">
  <CoSimulation modelIdentifier="m"/>
  <TypeDefinitions>
    <EnumerationType name="Mode"><Item name="off" value="0"/><Item name="on" value="5"/></EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
    <UInt64 name="n" valueReference="1" causality="structuralParameter" variability="fixed" start="2"/>
    <UInt64 name="big" valueReference="2" causality="parameter" variability="fixed" start="0"/>
    <Enumeration name="mode" valueReference="3" declaredType="Mode" causality="parameter" variability="fixed" start="0"/>
    <Int16 name="m" valueReference="4" causality="parameter" variability="fixed" start="0 0 0 0">
      <Dimension valueReference="1"/><Dimension start="2"/>
    </Int16>
    <String name="s" valueReference="5" causality="parameter" variability="fixed"><Start value="a"/></String>
  </ModelVariables>
</fmiModelDescription>
"#;

    fn check(name: &str, f: impl Fn(&Description, &Variable) -> Result<Value, String>) -> String {
        let d = Description::from_xml(XML).unwrap();
        let v = d.variable(name).unwrap();
        match f(&d, v) {
            Ok(v) => v.to_string(),
            Err(e) => format!("error: {e}"),
        }
    }

    #[test]
    fn values_meet_the_type_and_shape_of_their_variable() {
        let typed = |value: Value| move |d: &Description, v: &Variable| typed_value(d, v, &value);
        let text = |t: &'static str| move |d: &Description, v: &Variable| text_value(d, v, t);
        let toml = |t: &'static str| {
            move |d: &Description, v: &Variable| {
                toml_value(d, v, &t.parse::<toml::Table>().unwrap()["x"])
            }
        };
        // The whole UInt64 range, typed; TOML's integers stop at i64::MAX.
        assert_eq!(
            check("big", typed(Value::UInt64(u64::MAX))),
            "18446744073709551615"
        );
        assert_eq!(
            check("big", typed(Value::Int8(-1))),
            "error: -1 is out of the UInt64 range [0, 18446744073709551615]"
        );
        // Enumerations by item name or by a value among the items, as an Int64.
        assert_eq!(check("mode", text("on")), "5");
        assert_eq!(check("mode", toml("x = 5")), "5");
        assert_eq!(
            check("mode", toml("x = 3")),
            "error: 3 is not a value of Enumeration Mode (items: off=0, on=5)"
        );
        assert_eq!(
            check("mode", text("of")),
            "error: \"of\" is not an item of Enumeration Mode; did you mean \"off\"? (items: \
             off=0, on=5)"
        );
        // A 2 x 2 array sized by a structural parameter: four values, row-major, as a flat or
        // a nested list, or as text.
        assert_eq!(check("m", toml("x = [[1, 2], [3, -4]]")), "[1, 2, 3, -4]");
        assert_eq!(check("m", text("1 2 3 4")), "[1, 2, 3, 4]");
        assert_eq!(
            check("m", toml("x = [1, 2, 3]")),
            "error: expected 4 values for a Int16[2,2] variable, found 3"
        );
        assert_eq!(
            check("m", toml("x = [1, 2, 3, 40000]")),
            "error: element 4: 40000 is out of the Int16 range [-32768, 32767]"
        );
        // A String scalar is the whole text; a String is not a number.
        assert_eq!(check("s", text("two words")), "\"two words\"");
        assert_eq!(
            check("s", toml("x = 1")),
            "error: expected a string for a String variable, found 1"
        );
    }
}
