//! The variables a system names, of an FMU of either FMI version: what the front-ends (the
//! TOML system file, SSP in and out) resolve a name to.
//!
//! Why a type of its own. An FMI 2.0 FMU is described by its [`ModelDescription`]: four types,
//! scalars only, Enumerations by declared type. An FMI 3.0 FMU has ten number types, arrays
//! whose sizes may be structural parameters, and Enumerations passed as Int64; its
//! [`Description`] says so. A [`Var`] is either, and answers what resolution asks (name, value
//! reference, causality, the port's type and shape, when it can be set, how values given for
//! it are read) from its own description, so that FMI 2.0 resolves exactly as it always did
//! and FMI 3.0 by its own types. The connection rules between the two are [`connect`].

use model_description::fmi3::read::{self as fmi3, Description, Type};
use model_description::{Causality, ModelDescription, ScalarVariable, Variability, VariableType};

use crate::signal::Interpolation;
use crate::system::{Phase, Port, Value, ValueType};

use super::values::{self, causality_text, type_text, Given};
use super::values3;

/// The description of one instance's FMU.
#[derive(Debug, Clone, Copy)]
pub enum Described<'a> {
    Fmi2(&'a ModelDescription),
    Fmi3(&'a Description),
}

impl<'a> From<&'a ModelDescription> for Described<'a> {
    fn from(md: &'a ModelDescription) -> Self {
        Described::Fmi2(md)
    }
}

impl<'a> From<&'a Description> for Described<'a> {
    fn from(d: &'a Description) -> Self {
        Described::Fmi3(d)
    }
}

/// Why two variables cannot be connected.
#[derive(Debug, Clone, PartialEq)]
pub enum Refusal {
    /// Their types do not meet.
    Types,
    /// This variable (of either end) is a Binary one.
    Binary(String),
}

/// One variable, under the name it was found by (an FMI 3.0 alias keeps its own name).
#[derive(Debug, Clone, Copy)]
pub enum Var<'a> {
    Fmi2 {
        md: &'a ModelDescription,
        sv: &'a ScalarVariable,
    },
    Fmi3 {
        d: &'a Description,
        v: &'a fmi3::Variable,
        name: &'a str,
    },
}

/// An output and the knowns ModelStructure says it depends on (`None`: the attribute is
/// absent), with the attribute as written, for messages.
pub struct DeclaredOutput<'a> {
    pub output: Var<'a>,
    pub dependencies: Option<(Vec<Var<'a>>, String)>,
}

impl<'a> Described<'a> {
    /// The description of a loaded FMU: its FMI 3.0 one for an FMI 3.0 FMU.
    pub fn of(fmu: &'a fmi_import::Fmu) -> Described<'a> {
        match fmu.fmi3() {
            Some(f) => Described::Fmi3(f.description()),
            None => Described::Fmi2(fmu.model_description()),
        }
    }

    /// Whether the FMU is an FMI 3.0 one.
    pub fn is_fmi3(&self) -> bool {
        matches!(self, Described::Fmi3(_))
    }

    /// The variable of this name (an FMI 3.0 variable also by one of its aliases).
    pub fn variable(&self, name: &str) -> Option<Var<'a>> {
        match *self {
            Described::Fmi2(md) => md.variable(name).map(|sv| Var::Fmi2 { md, sv }),
            Described::Fmi3(d) => d.model_variables.iter().find_map(|v| {
                std::iter::once(&v.name)
                    .chain(&v.aliases)
                    .find(|n| *n == name)
                    .map(|n| Var::Fmi3 {
                        d,
                        v,
                        name: n.as_str(),
                    })
            }),
        }
    }

    /// Every variable name, for "did you mean".
    pub fn names(&self) -> Vec<&'a str> {
        match *self {
            Described::Fmi2(md) => md.model_variables.iter().map(|v| v.name.as_str()).collect(),
            Described::Fmi3(d) => d
                .model_variables
                .iter()
                .flat_map(|v| std::iter::once(&v.name).chain(&v.aliases))
                .map(String::as_str)
                .collect(),
        }
    }

    /// The outputs a run records when it is not told which: every output, in the order of
    /// ModelVariables; of an FMI 3.0 FMU those of a type a result holds (not Binary).
    pub fn outputs(&self) -> Vec<Var<'a>> {
        match *self {
            Described::Fmi2(md) => md
                .model_variables
                .iter()
                .filter(|v| v.causality == Causality::Output)
                .map(|sv| Var::Fmi2 { md, sv })
                .collect(),
            Described::Fmi3(d) => d
                .model_variables
                .iter()
                .filter(|v| v.causality == fmi3::Causality::Output && v.ty != Type::Binary)
                .map(|v| Var::Fmi3 {
                    d,
                    v,
                    name: v.name.as_str(),
                })
                .collect(),
        }
    }

    /// ModelStructure's outputs with their dependencies (FMI 2.0 by 1-based indices, FMI 3.0
    /// by value references).
    pub fn declared_outputs(&self) -> Vec<DeclaredOutput<'a>> {
        let text = |list: &[u32]| {
            list.iter()
                .map(|i| i.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        };
        match *self {
            Described::Fmi2(md) => md
                .model_structure
                .outputs
                .iter()
                .filter_map(|u| {
                    let sv = md.variable_at(u.index)?;
                    Some(DeclaredOutput {
                        output: Var::Fmi2 { md, sv },
                        dependencies: u.dependencies.as_ref().map(|list| {
                            (
                                list.iter()
                                    .filter_map(|&i| md.variable_at(i))
                                    .map(|sv| Var::Fmi2 { md, sv })
                                    .collect(),
                                text(list),
                            )
                        }),
                    })
                })
                .collect(),
            Described::Fmi3(d) => {
                let var = |vr: u32| {
                    d.by_value_reference(vr).map(|v| Var::Fmi3 {
                        d,
                        v,
                        name: v.name.as_str(),
                    })
                };
                d.model_structure
                    .outputs
                    .iter()
                    .filter_map(|u| {
                        Some(DeclaredOutput {
                            output: var(u.value_reference)?,
                            dependencies: u.dependencies.as_ref().map(|list| {
                                (list.iter().filter_map(|&vr| var(vr)).collect(), text(list))
                            }),
                        })
                    })
                    .collect()
            }
        }
    }
}

impl<'a> Var<'a> {
    /// The name it was found by.
    pub fn name(&self) -> &'a str {
        match *self {
            Var::Fmi2 { sv, .. } => sv.name.as_str(),
            Var::Fmi3 { name, .. } => name,
        }
    }

    pub fn vr(&self) -> u32 {
        match self {
            Var::Fmi2 { sv, .. } => sv.value_reference,
            Var::Fmi3 { v, .. } => v.value_reference,
        }
    }

    pub fn is_input(&self) -> bool {
        match self {
            Var::Fmi2 { sv, .. } => sv.causality == Causality::Input,
            Var::Fmi3 { v, .. } => v.causality == fmi3::Causality::Input,
        }
    }

    pub fn is_output(&self) -> bool {
        match self {
            Var::Fmi2 { sv, .. } => sv.causality == Causality::Output,
            Var::Fmi3 { v, .. } => v.causality == fmi3::Causality::Output,
        }
    }

    /// The causality as messages say it: `an output`, `a structural parameter`.
    pub fn causality_text(&self) -> &'static str {
        match self {
            Var::Fmi2 { sv, .. } => causality_text(sv.causality),
            Var::Fmi3 { v, .. } => match fmi2_causality(v.causality) {
                Some(c) => causality_text(c),
                None => "a structural parameter",
            },
        }
    }

    /// The FMI 2.0 causality, `None` for an FMI 3.0 structural parameter.
    pub fn causality(&self) -> Option<Causality> {
        match self {
            Var::Fmi2 { sv, .. } => Some(sv.causality),
            Var::Fmi3 { v, .. } => fmi2_causality(v.causality),
        }
    }

    /// The type the slave's get and set use.
    pub fn value_type(&self) -> ValueType {
        match self {
            Var::Fmi2 { sv, .. } => values::value_type(sv),
            Var::Fmi3 { v, .. } => crate::simulate3::value_type(v.ty),
        }
    }

    /// The sizes of an array's dimensions, structural parameters at their start values;
    /// empty for a scalar.
    pub fn dimensions(&self) -> Vec<usize> {
        match self {
            Var::Fmi2 { .. } => Vec::new(),
            Var::Fmi3 { d, v, .. } => d.shape(v).unwrap_or_default(),
        }
    }

    /// The port of this variable of instance `instance`, named `instance_name.name`.
    pub fn port(&self, instance: usize, instance_name: &str) -> Port {
        Port {
            instance,
            vr: self.vr(),
            ty: self.value_type(),
            dimensions: self.dimensions(),
            name: format!("{instance_name}.{}", self.name()),
        }
    }

    /// The type as messages write it, in the words of its FMI version: `Real`,
    /// `Enumeration Mode`, `Float32`, `Int8[3]`, `Float64[2,2]`.
    pub fn type_text(&self) -> String {
        match self {
            Var::Fmi2 { sv, .. } => type_text(&sv.ty),
            Var::Fmi3 { d, v, .. } => values3::type_text(d, v),
        }
    }

    /// Whether the variable is an FMI 2.0 Real or an FMI 3.0 Float32 or Float64 scalar: what a
    /// linear transformation of a connection applies to.
    pub fn is_float_scalar(&self) -> bool {
        matches!(self.value_type(), ValueType::Float32 | ValueType::Float64)
            && self.dimensions().is_empty()
    }

    /// When it can be given a value before the first step ([`values::settable`]'s rules; an
    /// FMI 3.0 structural parameter is refused: array sizes are taken at their start values).
    pub fn settable(&self) -> Result<Phase, String> {
        match self {
            Var::Fmi2 { sv, .. } => values::settable(sv),
            Var::Fmi3 { v, .. } => match fmi2_causality(v.causality) {
                None => Err(
                    "cannot be set: it is a structural parameter (the sizes of arrays \
                     are taken at the start values of their structural parameters)"
                        .into(),
                ),
                Some(c) => values::settable_by(c, v.variability, fmi3::effective_initial(v)),
            },
        }
    }

    /// The interpolation of a table that drives it, when the table does not say.
    pub fn default_interpolation(&self) -> Interpolation {
        match self {
            Var::Fmi2 { sv, .. } => values::default_interpolation(sv),
            Var::Fmi3 { v, .. } if v.ty.is_float() && v.variability == Variability::Continuous => {
                Interpolation::Linear
            }
            Var::Fmi3 { .. } => Interpolation::Hold,
        }
    }

    /// Whether it is an Enumeration (of either version).
    pub fn is_enumeration(&self) -> bool {
        match self {
            Var::Fmi2 { sv, .. } => matches!(sv.ty, VariableType::Enumeration { .. }),
            Var::Fmi3 { v, .. } => v.ty == Type::Enumeration,
        }
    }

    /// Whether it is a String variable.
    pub fn is_string(&self) -> bool {
        match self {
            Var::Fmi2 { sv, .. } => matches!(sv.ty, VariableType::String { .. }),
            Var::Fmi3 { v, .. } => v.ty == Type::String,
        }
    }

    /// A value in the system file, checked against the type, shape and range.
    pub fn toml_value(&self, value: &toml::Value) -> Result<Value, String> {
        match *self {
            Var::Fmi2 { md, sv } => values::toml_value(md, sv, value),
            Var::Fmi3 { d, v, .. } => values3::toml_value(d, v, value),
        }
    }

    /// A value given from outside a file (the command line's text, or a library's typed
    /// value), checked as [`Var::toml_value`] checks.
    pub fn given_value(&self, given: Given<'_>) -> Result<Value, String> {
        match (*self, given) {
            (Var::Fmi2 { md, sv }, Given::Text(text)) => values::text_value(md, sv, text),
            (Var::Fmi2 { md, sv }, Given::Value(value)) => values::typed_value(md, sv, value),
            (Var::Fmi3 { d, v, .. }, Given::Text(text)) => values3::text_value(d, v, text),
            (Var::Fmi3 { d, v, .. }, Given::Value(value)) => values3::typed_value(d, v, value),
        }
    }
}

fn fmi2_causality(c: fmi3::Causality) -> Option<Causality> {
    Some(match c {
        fmi3::Causality::StructuralParameter => return None,
        fmi3::Causality::Parameter => Causality::Parameter,
        fmi3::Causality::CalculatedParameter => Causality::CalculatedParameter,
        fmi3::Causality::Input => Causality::Input,
        fmi3::Causality::Output => Causality::Output,
        fmi3::Causality::Local => Causality::Local,
        fmi3::Causality::Independent => Causality::Independent,
    })
}

/// Whether the output `from` may drive the input `to`, and what the user is told when it may
/// with a loss: `Ok(None)` for the same type, `Ok(Some(note))` for an FMI 2.0 Real meeting an
/// FMI 3.0 Float32 (the values are converted at each exchange, and a Real rounds to Float32),
/// a [`Refusal`] otherwise (the caller names both ends and their types).
///
/// - Two FMI 2.0 variables: the same base type; Integer and Enumeration mix, two
///   Enumerations only of the same declared type ([`values::compatible`]).
/// - Two FMI 3.0 variables: the same type and the same dimensions; two Enumerations of the
///   same declared type. A Binary variable is never connected (the master passes numbers,
///   Booleans and Strings).
/// - An FMI 2.0 and an FMI 3.0 variable: Real meets Float64, Integer meets Int32, Boolean
///   meets Boolean, each a scalar; Real and Float32 meet with the note. Nothing else.
pub fn connect(from: &Var<'_>, to: &Var<'_>) -> Result<Option<String>, Refusal> {
    for end in [from, to] {
        if let Var::Fmi3 { v, .. } = end {
            if v.ty == Type::Binary {
                return Err(Refusal::Binary(end.name().to_string()));
            }
        }
    }
    let refused = || Err(Refusal::Types);
    match (from, to) {
        (Var::Fmi2 { sv: a, .. }, Var::Fmi2 { sv: b, .. }) => {
            if values::compatible(&a.ty, &b.ty) {
                Ok(None)
            } else {
                refused()
            }
        }
        (Var::Fmi3 { d: da, v: a, .. }, Var::Fmi3 { d: db, v: b, .. }) => {
            let same_enumeration = match (a.ty, b.ty) {
                (Type::Enumeration, Type::Enumeration) => a.declared_type == b.declared_type,
                _ => true,
            };
            if a.ty == b.ty && same_enumeration && da.shape(a) == db.shape(b) {
                Ok(None)
            } else {
                refused()
            }
        }
        (Var::Fmi2 { sv, .. }, Var::Fmi3 { v, .. })
        | (Var::Fmi3 { v, .. }, Var::Fmi2 { sv, .. }) => {
            if v.is_array() {
                return refused();
            }
            match (&sv.ty, v.ty) {
                (VariableType::Real { .. }, Type::Float64)
                | (VariableType::Integer { .. }, Type::Int32)
                | (VariableType::Boolean { .. }, Type::Boolean) => Ok(None),
                (VariableType::Real { .. }, Type::Float32) => {
                    Ok(Some(if from.value_type() == ValueType::Float64 {
                        "the Real values are rounded to Float32 at each exchange".to_string()
                    } else {
                        "the Float32 values are widened to Real at each exchange (Float32 \
                         holds about 7 significant digits)"
                            .to_string()
                    }))
                }
                _ => refused(),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FMI2: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="m" guid="{g}">
  <CoSimulation modelIdentifier="m"/>
  <ModelVariables>
    <ScalarVariable name="r" valueReference="1" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="i" valueReference="2" causality="output"><Integer/></ScalarVariable>
    <ScalarVariable name="b" valueReference="3" causality="output"><Boolean/></ScalarVariable>
    <ScalarVariable name="s" valueReference="4" causality="output"><String/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/><Unknown index="2"/><Unknown index="3"/><Unknown index="4"/></Outputs></ModelStructure>
</fmiModelDescription>
"#;

    const FMI3: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t">
  <CoSimulation modelIdentifier="m"/>
  <ModelVariables>
    <Float64 name="f64" valueReference="1" causality="input" start="0"/>
    <Float32 name="f32" valueReference="2" causality="input" start="0"/>
    <Int32 name="i32" valueReference="3" causality="input" start="0"/>
    <Int64 name="i64" valueReference="4" causality="input" start="0"/>
    <Boolean name="b" valueReference="5" causality="input" start="false"/>
    <String name="s" valueReference="6" causality="input"><Start value=""/></String>
    <Float64 name="v" valueReference="7" causality="input" start="0 0"><Dimension start="2"/></Float64>
    <Binary name="bin" valueReference="8" causality="input"><Start value="00"/></Binary>
  </ModelVariables>
</fmiModelDescription>
"#;

    #[test]
    fn fmi2_and_fmi3_variables_meet_by_the_rules_of_connect() {
        let md = ModelDescription::from_xml(FMI2).unwrap();
        let d = Description::from_xml(FMI3).unwrap();
        let (two, three) = (Described::Fmi2(&md), Described::Fmi3(&d));
        let meet = |from: &str, to: &str| {
            connect(&two.variable(from).unwrap(), &three.variable(to).unwrap())
        };
        for (from, to) in [("r", "f64"), ("i", "i32"), ("b", "b")] {
            assert_eq!(meet(from, to), Ok(None), "{from} -> {to}");
        }
        assert!(matches!(meet("r", "f32"), Ok(Some(note)) if note.contains("rounded to Float32")));
        for (from, to) in [
            ("r", "i32"),
            ("i", "i64"),
            ("s", "s"),
            ("r", "v"),
            ("b", "f64"),
        ] {
            assert_eq!(meet(from, to), Err(Refusal::Types), "{from} -> {to}");
        }
        assert_eq!(meet("r", "bin"), Err(Refusal::Binary("bin".into())));
        assert_eq!(three.variable("v").unwrap().type_text(), "Float64[2]");
        assert_eq!(three.variable("v").unwrap().dimensions(), [2]);
        assert!(!three.variable("v").unwrap().is_float_scalar());
        assert!(three.variable("f32").unwrap().is_float_scalar());
    }
}
