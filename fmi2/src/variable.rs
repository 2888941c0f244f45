//! The variable table: the one place where an FMU declares a variable. Its value reference
//! (the position in the table), its XML entry, its start value and its documentation all come
//! from one [`Variable`] entry written with [`declare_variables!`](crate::declare_variables).
//!
//! Values live in one slot per variable ([`Values`]), so value references are unique across
//! base types and a get/set of the wrong type is caught by a tag check instead of aliasing
//! another variable.

#![forbid(unsafe_code)]

pub use model_description::{Causality, Variability};

/// The type of a variable and its start (or pre-initialisation) value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// `unit` is `""` for a dimensionless value.
    Real {
        unit: &'static str,
        start: f64,
    },
    Integer {
        start: i32,
    },
    Boolean {
        start: bool,
    },
    /// An Enumeration whose type is declared in [`crate::ModelInfo::enumerations`].
    Enumeration {
        type_name: &'static str,
        start: i32,
    },
}

/// A Real variable of this unit with this start value.
pub const fn real(unit: &'static str, start: f64) -> Kind {
    Kind::Real { unit, start }
}
/// An Integer variable with this start value.
pub const fn integer(start: i32) -> Kind {
    Kind::Integer { start }
}
/// A Boolean variable with this start value.
pub const fn boolean(start: bool) -> Kind {
    Kind::Boolean { start }
}
/// An Enumeration variable of the named type with this start value.
pub const fn enumeration(type_name: &'static str, start: i32) -> Kind {
    Kind::Enumeration { type_name, start }
}

/// One declared variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub kind: Kind,
    /// For outputs: the parameters (by name) whose start values the initial value of this output
    /// is computed from, written as the InitialUnknowns `dependencies`.
    pub initial_dependencies: &'static [&'static str],
}

impl Variable {
    /// A parameter with variability `fixed`: settable only before fmi2ExitInitializationMode.
    pub const fn parameter(name: &'static str, kind: Kind, description: &'static str) -> Self {
        Variable {
            name,
            description,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            kind,
            initial_dependencies: &[],
        }
    }

    /// An input: settable from instantiation on. Real inputs are continuous, others discrete.
    pub const fn input(name: &'static str, kind: Kind, description: &'static str) -> Self {
        Variable {
            name,
            description,
            causality: Causality::Input,
            variability: match kind {
                Kind::Real { .. } => Variability::Continuous,
                _ => Variability::Discrete,
            },
            kind,
            initial_dependencies: &[],
        }
    }

    /// An output (`initial="calculated"`): never settable; it changes only in fmi2DoStep and at
    /// fmi2ExitInitializationMode, so it has no direct feedthrough (`dependencies=""`). The
    /// start in `kind` is the value reported before the first step.
    pub const fn output(name: &'static str, kind: Kind, description: &'static str) -> Self {
        Variable {
            name,
            description,
            causality: Causality::Output,
            variability: match kind {
                Kind::Real { .. } => Variability::Continuous,
                _ => Variability::Discrete,
            },
            kind,
            initial_dependencies: &[],
        }
    }

    /// Make a parameter tunable: settable between steps as well.
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// Declare the parameters an output's initial value is computed from.
    pub const fn computed_from(mut self, parameters: &'static [&'static str]) -> Self {
        self.initial_dependencies = parameters;
        self
    }
}

/// The stored value of one variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Real(f64),
    /// Integer and Enumeration variables.
    Integer(i32),
    Boolean(bool),
}

impl Value {
    fn start(kind: &Kind) -> Value {
        match *kind {
            Kind::Real { start, .. } => Value::Real(start),
            Kind::Integer { start } | Kind::Enumeration { start, .. } => Value::Integer(start),
            Kind::Boolean { start } => Value::Boolean(start),
        }
    }

    /// A stable one-byte tag, used by the FMU-state serialisation.
    pub(crate) fn tag(&self) -> u8 {
        match self {
            Value::Real(_) => 1,
            Value::Integer(_) => 2,
            Value::Boolean(_) => 3,
        }
    }
}

/// The values of every variable of an instance, indexed by value reference.
///
/// Accessors take the value reference constants generated by
/// [`declare_variables!`](crate::declare_variables); asking for the wrong type is a
/// programming error of the FMU and panics (inside the export layer's panic boundary, so the
/// importer sees fmi2Error, never a crash).
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    slots: Box<[Value]>,
}

impl Values {
    /// The start values of a variable table.
    pub fn start(variables: &[Variable]) -> Values {
        Values {
            slots: variables.iter().map(|v| Value::start(&v.kind)).collect(),
        }
    }

    /// Number of slots.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// True for an empty table.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// The raw slot of a value reference.
    pub fn get(&self, vr: u32) -> Option<Value> {
        self.slots.get(vr as usize).copied()
    }

    /// All slots in value-reference order.
    pub fn slots(&self) -> &[Value] {
        &self.slots
    }

    pub(crate) fn slots_mut(&mut self) -> &mut [Value] {
        &mut self.slots
    }

    /// Copy every slot from `other` (same table) without allocating.
    pub fn copy_from(&mut self, other: &Values) {
        self.slots.copy_from_slice(&other.slots);
    }

    /// A Real value.
    pub fn real(&self, vr: u32) -> f64 {
        match self.slots[vr as usize] {
            Value::Real(x) => x,
            other => panic!("value reference {vr} is not a Real but {other:?}"),
        }
    }

    /// An Integer or Enumeration value.
    pub fn integer(&self, vr: u32) -> i32 {
        match self.slots[vr as usize] {
            Value::Integer(x) => x,
            other => panic!("value reference {vr} is not an Integer but {other:?}"),
        }
    }

    /// A Boolean value.
    pub fn boolean(&self, vr: u32) -> bool {
        match self.slots[vr as usize] {
            Value::Boolean(x) => x,
            other => panic!("value reference {vr} is not a Boolean but {other:?}"),
        }
    }

    /// Store a Real value.
    pub fn set_real(&mut self, vr: u32, x: f64) {
        match &mut self.slots[vr as usize] {
            Value::Real(slot) => *slot = x,
            other => panic!("value reference {vr} is not a Real but {other:?}"),
        }
    }

    /// Store an Integer or Enumeration value.
    pub fn set_integer(&mut self, vr: u32, x: i32) {
        match &mut self.slots[vr as usize] {
            Value::Integer(slot) => *slot = x,
            other => panic!("value reference {vr} is not an Integer but {other:?}"),
        }
    }

    /// Store a Boolean value.
    pub fn set_boolean(&mut self, vr: u32, x: bool) {
        match &mut self.slots[vr as usize] {
            Value::Boolean(slot) => *slot = x,
            other => panic!("value reference {vr} is not a Boolean but {other:?}"),
        }
    }
}

/// Declare an FMU's variable table once.
///
/// ```ignore
/// fmi2::declare_variables! {
///     /// Value references of the joint plant.
///     pub mod vr;
///     pub static VARIABLES;
///     TAU = Variable::input("tau", real("N.m", 0.0), "Motor torque command"),
///     THETA = Variable::output("theta", real("rad", 0.0), "Measured angle"),
/// }
/// ```
/// expands to `pub mod vr { pub const TAU: u32 = 0; pub const THETA: u32 = 1; pub const LEN: usize = 2; }` and
/// `pub static VARIABLES: &[Variable] = &[..]` in the same order, so a value reference is the
/// position of its declaration and cannot drift from the table.
#[macro_export]
macro_rules! declare_variables {
    (
        $(#[$modmeta:meta])* $modvis:vis mod $module:ident;
        $tablevis:vis static $table:ident;
        $($name:ident = $decl:expr),+ $(,)?
    ) => {
        $(#[$modmeta])*
        #[allow(non_upper_case_globals, dead_code)]
        $modvis mod $module {
            #[allow(non_camel_case_types, clippy::upper_case_acronyms, dead_code)]
            #[repr(u32)]
            enum Position { $($name),+ }
            $(pub const $name: u32 = Position::$name as u32;)+
            /// Number of declared variables.
            pub const LEN: usize = [$(stringify!($name)),+].len();
        }
        $tablevis static $table: &[$crate::Variable] = &[$($decl),+];
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    crate::declare_variables! {
        mod vr;
        static TABLE;
        A = Variable::parameter("a", real("s", 1.5), "a").tunable(),
        B = Variable::input("b", integer(3), "b"),
        C = Variable::output("c", boolean(true), "c"),
    }

    #[test]
    fn value_references_are_table_positions() {
        assert_eq!((vr::A, vr::B, vr::C, vr::LEN), (0, 1, 2, 3));
        assert_eq!(TABLE[vr::B as usize].name, "b");
        assert_eq!(TABLE[vr::A as usize].variability, Variability::Tunable);
        assert_eq!(TABLE[vr::B as usize].variability, Variability::Discrete);
    }

    #[test]
    fn values_start_typed_and_store() {
        let mut v = Values::start(TABLE);
        assert_eq!(v.real(vr::A), 1.5);
        assert_eq!(v.integer(vr::B), 3);
        assert!(v.boolean(vr::C));
        v.set_real(vr::A, 2.0);
        assert_eq!(v.get(vr::A), Some(Value::Real(2.0)));
        assert_eq!(v.get(99), None);
    }

    #[test]
    #[should_panic(expected = "not a Real")]
    fn wrong_type_access_panics() {
        Values::start(TABLE).real(vr::B);
    }
}
