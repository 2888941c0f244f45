//! The variable table: the one place where an FMU declares a variable. Its value reference
//! (the position in the table), its XML entry, its start value and its documentation all come
//! from one [`Variable`] entry written with [`declare_variables!`](crate::declare_variables).
//! Parameters are not declared here at all: they come from the maths crate's
//! [`param_table::ParamSet`] table and are appended after the inputs and outputs by
//! [`table`], with causality `parameter`, `fixed` or `tunable`, `min`/`max` from their range.
//!
//! Values live in one slot per variable ([`Values`]), so value references are unique across
//! base types and a get/set of the wrong type through the C interface is caught by a tag check
//! instead of aliasing another variable. Inside the FMU, value references are typed
//! ([`Vr<f64>`], [`Vr<i32>`], [`Vr<bool>`]) and checked against the table at compile time, so
//! using a variable as the wrong type is a compile error.

#![forbid(unsafe_code)]

use std::marker::PhantomData;

pub use model_description::{Causality, Variability};
pub use param_table::Value;
use param_table::{Field, Param, ParamSet, Range};

/// The type of a variable, its start (or pre-initialisation) value and, for Reals and
/// Integers, an optional range.
///
/// A declared `min`/`max` is written into the model description and enforced by the export
/// layer: a set outside it is refused with an Error status and stores nothing. Modes are Integers
/// with a range, never Enumerations: several importers ignore FMI 2.0 Enumeration variables
/// (libcosim, ecos) or fail on them (INTO-CPS, FMI.jl).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// `unit` is `""` for a dimensionless value.
    Real {
        unit: &'static str,
        start: f64,
        /// FMI `min` (inclusive).
        min: Option<f64>,
        /// FMI `max` (inclusive).
        max: Option<f64>,
    },
    Integer {
        start: i32,
        /// FMI `min` (inclusive).
        min: Option<i32>,
        /// FMI `max` (inclusive).
        max: Option<i32>,
    },
    Boolean {
        start: bool,
    },
}

impl Kind {
    /// Why `x` is outside the declared range of this Real kind, if it is.
    pub fn real_out_of_range(&self, x: f64) -> Option<String> {
        match *self {
            Kind::Real { min, max, .. } => out_of_range(x, min, max),
            _ => None,
        }
    }

    /// Why `x` is outside the declared range of this Integer kind, if it is.
    pub fn integer_out_of_range(&self, x: i32) -> Option<String> {
        match *self {
            Kind::Integer { min, max, .. } => out_of_range(x, min, max),
            _ => None,
        }
    }

    /// The start (or pre-initialisation) value.
    pub fn start_value(&self) -> Value {
        match *self {
            Kind::Real { start, .. } => Value::Real(start),
            Kind::Integer { start, .. } => Value::Integer(start),
            Kind::Boolean { start } => Value::Boolean(start),
        }
    }

    /// The type's name: `Real`, `Integer` or `Boolean`.
    pub fn type_name(&self) -> &'static str {
        match self {
            Kind::Real { .. } => "Real",
            Kind::Integer { .. } => "Integer",
            Kind::Boolean { .. } => "Boolean",
        }
    }
}

fn out_of_range<T: PartialOrd + std::fmt::Display + Copy>(
    x: T,
    min: Option<T>,
    max: Option<T>,
) -> Option<String> {
    let below = min.is_some_and(|lo| x < lo);
    let above = max.is_some_and(|hi| x > hi);
    (below || above).then(|| {
        format!(
            "{x} is outside its range {}",
            range_text(min.map(|b| b.to_string()), max.map(|b| b.to_string()))
        )
    })
}

/// `[min, max]`, an open side as infinity: `[0, inf)`, `(-inf, 3]`.
pub(crate) fn range_text(min: Option<String>, max: Option<String>) -> String {
    format!(
        "{}, {}",
        min.map_or_else(|| "(-inf".to_string(), |m| format!("[{m}")),
        max.map_or_else(|| "inf)".to_string(), |m| format!("{m}]"))
    )
}

/// A Real variable of this unit with this start value and no declared range.
pub const fn real(unit: &'static str, start: f64) -> Kind {
    Kind::Real {
        unit,
        start,
        min: None,
        max: None,
    }
}
/// A Real variable of this unit with this start value, limited to `[min, max]`.
pub const fn real_in(unit: &'static str, start: f64, min: f64, max: f64) -> Kind {
    Kind::Real {
        unit,
        start,
        min: Some(min),
        max: Some(max),
    }
}
/// An Integer variable with this start value and no declared range.
pub const fn integer(start: i32) -> Kind {
    Kind::Integer {
        start,
        min: None,
        max: None,
    }
}
/// An Integer variable with this start value and inclusive `min`/`max`.
pub const fn integer_in(start: i32, min: i32, max: i32) -> Kind {
    Kind::Integer {
        start,
        min: Some(min),
        max: Some(max),
    }
}
/// A Boolean variable with this start value.
pub const fn boolean(start: bool) -> Kind {
    Kind::Boolean { start }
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
    /// For parameters: the range as the maths crate declares it. FMI's `min`/`max` (in
    /// [`Kind`]) are inclusive; a strict bound is checked when the model is prepared, and the
    /// model description states it in the variable's description.
    pub range: Option<DeclaredRange>,
}

/// A parameter's range with its strictness, as declared in the maths crate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DeclaredRange {
    Real(Range<f64>),
    Integer(Range<i32>),
}

impl DeclaredRange {
    /// The rule in words when a bound is strict (`> 0`, `in [0, 0.333)`), which FMI's
    /// inclusive `min`/`max` cannot say.
    pub fn strict_rule(&self) -> Option<String> {
        match self {
            DeclaredRange::Real(r) if r.min.is_strict() || r.max.is_strict() => Some(r.to_string()),
            DeclaredRange::Integer(r) if r.min.is_strict() || r.max.is_strict() => {
                Some(r.to_string())
            }
            _ => None,
        }
    }
}

impl Variable {
    /// A parameter with variability `fixed`: settable only before ExitInitializationMode.
    pub const fn parameter(name: &'static str, kind: Kind, description: &'static str) -> Self {
        Variable {
            name,
            description,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            kind,
            initial_dependencies: &[],
            range: None,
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
            range: None,
        }
    }

    /// An output (`initial="calculated"`): never settable; it changes only in DoStep and at
    /// ExitInitializationMode, so it has no direct feedthrough (`dependencies=""`). The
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
            range: None,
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

/// The values of every variable of an instance, indexed by value reference.
///
/// Accessors take the value reference constants generated by
/// [`declare_variables!`](crate::declare_variables); asking for the wrong type is a
/// programming error of the FMU and panics (inside the export layer's panic boundary, so the
/// importer sees an Error status, never a crash).
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    slots: Box<[Value]>,
}

impl Values {
    /// The start values of a variable table.
    pub fn start(variables: &[Variable]) -> Values {
        Values {
            slots: variables.iter().map(|v| v.kind.start_value()).collect(),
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

    /// The value of a typed value reference.
    pub fn get_typed<T: SlotType>(&self, vr: Vr<T>) -> T {
        T::read(self.slots[vr.index()])
    }

    /// Store the value of a typed value reference.
    pub fn set_typed<T: SlotType>(&mut self, vr: Vr<T>, x: T) {
        self.slots[vr.index()] = T::write(x);
    }

    /// A Real value.
    pub fn real(&self, vr: Vr<f64>) -> f64 {
        self.get_typed(vr)
    }

    /// An Integer value.
    pub fn integer(&self, vr: Vr<i32>) -> i32 {
        self.get_typed(vr)
    }

    /// A Boolean value.
    pub fn boolean(&self, vr: Vr<bool>) -> bool {
        self.get_typed(vr)
    }

    /// Store a Real value.
    pub fn set_real(&mut self, vr: Vr<f64>, x: f64) {
        self.set_typed(vr, x)
    }

    /// Store an Integer value.
    pub fn set_integer(&mut self, vr: Vr<i32>, x: i32) {
        self.set_typed(vr, x)
    }

    /// Store a Boolean value.
    pub fn set_boolean(&mut self, vr: Vr<bool>, x: bool) {
        self.set_typed(vr, x)
    }

    /// The parameter set `P` held in the slots from value reference `first` on, in the order
    /// of `P::TABLE` (as [`table`] laid them out). A value the field cannot hold (a mode
    /// outside its list) is refused with the parameter's name.
    pub fn params<P: ParamSet>(&self, first: u32) -> Result<P, param_table::RangeError> {
        let mut p = P::DEFAULT;
        for (i, param) in P::TABLE.iter().enumerate() {
            param.set(&mut p, self.slots[first as usize + i])?;
        }
        Ok(p)
    }
}

/// The Rust type of a slot: `f64` (Real), `i32` (Integer), `bool` (Boolean).
pub trait SlotType: Copy + Default + sealed::Sealed {
    /// Read a slot. A [`Vr`] of this type can only be made for a slot of this type (checked
    /// when the table is compiled), so a slot of another type is never read; it reads as zero.
    fn read(v: Value) -> Self {
        Self::of(v).unwrap_or_default()
    }
    /// The slot holding `x`.
    fn write(x: Self) -> Value;
    /// The value of a slot of this type, `None` for a slot of another type.
    fn of(v: Value) -> Option<Self>;
    /// The slot a Set call stores for `x` into a variable of `kind`, or why it is refused: a
    /// variable of another type, a NaN or infinite Real, a value outside a declared range.
    /// The implementations are `#[inline]`: a Set call runs this twice per element (to check
    /// all, then to store), on the real-time path.
    fn accept(kind: &Kind, x: Self) -> Result<Value, String>;
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for f64 {}
    impl Sealed for i32 {}
    impl Sealed for bool {}
}

/// `write` and `of` of a slot type: the [`Value`] variant that holds it.
macro_rules! slot_variant {
    ($variant:ident) => {
        fn write(x: Self) -> Value {
            Value::$variant(x)
        }
        #[inline]
        fn of(v: Value) -> Option<Self> {
            match v {
                Value::$variant(x) => Some(x),
                _ => None,
            }
        }
    };
}

impl SlotType for f64 {
    slot_variant!(Real);
    #[inline]
    fn accept(kind: &Kind, x: f64) -> Result<Value, String> {
        match kind {
            Kind::Real { .. } if !x.is_finite() => Err(format!("{x} is not a finite value")),
            Kind::Real { .. } => match kind.real_out_of_range(x) {
                Some(why) => Err(why),
                None => Ok(Value::Real(x)),
            },
            _ => Err(format!("is not a Real ({kind:?})")),
        }
    }
}

impl SlotType for i32 {
    slot_variant!(Integer);
    #[inline]
    fn accept(kind: &Kind, x: i32) -> Result<Value, String> {
        match kind {
            Kind::Integer { .. } => match kind.integer_out_of_range(x) {
                Some(why) => Err(why),
                None => Ok(Value::Integer(x)),
            },
            _ => Err(format!("is not an Integer ({kind:?})")),
        }
    }
}

impl SlotType for bool {
    slot_variant!(Boolean);
    #[inline]
    fn accept(kind: &Kind, x: bool) -> Result<Value, String> {
        match kind {
            Kind::Boolean { .. } => Ok(Value::Boolean(x)),
            _ => Err(format!("is not a Boolean ({kind:?})")),
        }
    }
}

/// A value reference of a variable of Rust type `T`, made only by
/// [`declare_variables!`](crate::declare_variables) through `Vr::<T>::checked`, which fails
/// to compile when the table's variable at that position is of another type.
#[derive(Debug, PartialEq, Eq)]
pub struct Vr<T>(u32, PhantomData<T>);

impl<T> Clone for Vr<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Vr<T> {}

impl<T> Vr<T> {
    /// The value reference.
    pub const fn get(self) -> u32 {
        self.0
    }

    fn index(self) -> usize {
        self.0 as usize
    }
}

impl Vr<f64> {
    /// The Real at `pos` of `table`; a compile error (const panic) when it is not a Real.
    pub const fn checked(table: &[Variable], pos: usize) -> Self {
        assert!(
            matches!(table[pos].kind, Kind::Real { .. }),
            "declared f64 but the variable is not a Real"
        );
        Vr(pos as u32, PhantomData)
    }
}

impl Vr<i32> {
    /// The Integer at `pos` of `table`; a compile error (const panic) when it is not an
    /// Integer.
    pub const fn checked(table: &[Variable], pos: usize) -> Self {
        assert!(
            matches!(table[pos].kind, Kind::Integer { .. }),
            "declared i32 but the variable is not an Integer"
        );
        Vr(pos as u32, PhantomData)
    }
}

impl Vr<bool> {
    /// The Boolean at `pos` of `table`; a compile error (const panic) when it is not a
    /// Boolean.
    pub const fn checked(table: &[Variable], pos: usize) -> Self {
        assert!(
            matches!(table[pos].kind, Kind::Boolean { .. }),
            "declared bool but the variable is not a Boolean"
        );
        Vr(pos as u32, PhantomData)
    }
}

impl Variable {
    /// The FMI parameter of a maths crate's parameter declaration: causality `parameter`,
    /// variability `tunable` or `fixed`, start at the default, `min`/`max` from the range.
    pub const fn from_param<P>(p: &Param<P>) -> Variable {
        let (kind, range) = match p.field {
            Field::Real { default, range, .. } => (
                Kind::Real {
                    unit: p.unit,
                    start: default,
                    min: range.min.value(),
                    max: range.max.value(),
                },
                Some(DeclaredRange::Real(range)),
            ),
            Field::Integer { default, range, .. } => (
                Kind::Integer {
                    start: default,
                    min: range.min.value(),
                    max: range.max.value(),
                },
                Some(DeclaredRange::Integer(range)),
            ),
            Field::Boolean { default, .. } => (Kind::Boolean { start: default }, None),
        };
        Variable {
            name: p.name,
            description: p.description,
            causality: Causality::Parameter,
            variability: if p.tunable {
                Variability::Tunable
            } else {
                Variability::Fixed
            },
            kind,
            initial_dependencies: &[],
            range,
        }
    }
}

/// The value reference of the variable called `name` in `table` (for tests and tools; the
/// model itself uses the typed references of [`declare_variables!`](crate::declare_variables)).
pub fn value_reference(table: &[Variable], name: &str) -> Option<u32> {
    table.iter().position(|v| v.name == name).map(|i| i as u32)
}

/// The independent variable of a surface that declares one ([`crate::Surface::DECLARES_TIME`]):
/// not part of any table, so that FMI 2.0 descriptions and value references are as they were;
/// its value is the instance's time, and it cannot be set.
pub const TIME: Variable = Variable {
    name: "time",
    description: "Simulation time",
    causality: Causality::Independent,
    variability: Variability::Continuous,
    kind: real("s", 0.0),
    initial_dependencies: &[],
    range: None,
};

/// The value reference of [`TIME`] beside `table`: the one after the table's last, so that the
/// value references stay dense (0 is the first input's in both FMUs, and a parameter added to
/// a maths crate moves `time` along with the table).
#[inline]
pub const fn time_value_reference(table: &[Variable]) -> u32 {
    table.len() as u32
}

/// The whole variable table of an FMU: its inputs and outputs `io`, then one parameter per
/// entry of `P::TABLE`, in that order. `N` must be `io.len() + P::TABLE.len()` (a compile
/// error otherwise, when used in a `static`).
pub const fn table<const N: usize, P>(io: &[Variable], params: &[Param<P>]) -> [Variable; N] {
    assert!(
        N == io.len() + params.len(),
        "table length is not inputs/outputs plus parameters"
    );
    let mut out = [Variable::input("", boolean(false), ""); N];
    let mut i = 0;
    while i < io.len() {
        out[i] = io[i];
        i += 1;
    }
    let mut j = 0;
    while j < params.len() {
        out[i + j] = Variable::from_param(&params[j]);
        j += 1;
    }
    out
}

/// Declare an FMU's variable table once: its inputs and outputs here, its parameters from
/// the maths crate's parameter struct.
///
/// ```ignore
/// fmi_export::declare_variables! {
///     /// Value references of the joint plant.
///     pub mod vr;
///     pub static VARIABLES;
///     parameters: joint::PlantParams;
///     TAU: f64 = Variable::input("tau", real("N.m", 0.0), "Motor torque command"),
///     THETA: f64 = Variable::output("theta", real("rad", 0.0), "Measured angle"),
/// }
/// ```
/// expands to `pub mod vr { pub const TAU: Vr<f64> = ..; pub const THETA: Vr<f64> = ..;
/// pub const PARAMETERS: u32 = 2; pub const LEN: usize = 2 + parameters; }` and
/// `pub static VARIABLES: [Variable; LEN]`, the inputs and outputs in order, then the
/// parameters in the order of their table. A value reference is the position of its
/// declaration and cannot drift from the table, and a typed value reference whose type is
/// not the variable's is a compile error.
#[macro_export]
macro_rules! declare_variables {
    (
        $(#[$modmeta:meta])* $modvis:vis mod $module:ident;
        $tablevis:vis static $table:ident;
        parameters: $params:ty;
        $($name:ident : $ty:ty = $decl:expr),+ $(,)?
    ) => {
        $(#[$modmeta])*
        #[allow(non_upper_case_globals, dead_code)]
        $modvis mod $module {
            #[allow(unused_imports)]
            use super::*;
            #[allow(non_camel_case_types, clippy::upper_case_acronyms, dead_code)]
            #[repr(u32)]
            enum Position { $($name),+ }
            /// The inputs and outputs, in declaration order.
            pub(super) const IO: &[$crate::Variable] = &[$($decl),+];
            $(pub const $name: $crate::Vr<$ty> =
                $crate::Vr::<$ty>::checked(IO, Position::$name as usize);)+
            /// Value reference of the first parameter; the parameters follow in table order.
            pub const PARAMETERS: u32 = IO.len() as u32;
            /// Number of variables.
            pub const LEN: usize =
                IO.len() + <$params as $crate::param_table::ParamSet>::TABLE.len();
        }
        $tablevis static $table: [$crate::Variable; $module::LEN] = $crate::variable::table(
            $module::IO,
            <$params as $crate::param_table::ParamSet>::TABLE,
        );
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    param_table::params! {
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Demo {
            a: real = 1.5, "a", "s", Range::POSITIVE, tunable, "a";
            n: integer = 2, "n", "", Range::between(0, 3), fixed, "n";
        }
    }

    crate::declare_variables! {
        mod vr;
        static TABLE;
        parameters: Demo;
        B: i32 = Variable::input("b", integer(3), "b"),
        C: bool = Variable::output("c", boolean(true), "c"),
        D: f64 = Variable::output("d", real("m", 0.5), "d"),
    }

    #[test]
    fn a_value_outside_a_range_names_it_with_an_open_side_as_infinity() {
        let half_open = Kind::Real {
            unit: "N.m.s/rad",
            start: 0.0,
            min: Some(0.0),
            max: None,
        };
        assert_eq!(
            half_open.real_out_of_range(-1.5).as_deref(),
            Some("-1.5 is outside its range [0, inf)")
        );
        assert_eq!(half_open.real_out_of_range(0.0), None);
        let below = Kind::Integer {
            start: 0,
            min: None,
            max: Some(3),
        };
        assert_eq!(
            below.integer_out_of_range(7).as_deref(),
            Some("7 is outside its range (-inf, 3]")
        );
        assert_eq!(
            real_in("", 0.0, 0.0, 3.0).real_out_of_range(4.0).as_deref(),
            Some("4 is outside its range [0, 3]")
        );
    }

    #[test]
    fn value_references_are_table_positions() {
        assert_eq!(
            (
                vr::B.get(),
                vr::C.get(),
                vr::D.get(),
                vr::PARAMETERS,
                vr::LEN
            ),
            (0, 1, 2, 3, 5)
        );
        assert_eq!(TABLE[vr::B.get() as usize].name, "b");
        assert_eq!(
            TABLE[vr::B.get() as usize].variability,
            Variability::Discrete
        );
    }

    #[test]
    fn parameters_come_from_the_parameter_table() {
        let a = &TABLE[3];
        assert_eq!(
            (a.name, a.causality, a.variability),
            ("a", Causality::Parameter, Variability::Tunable)
        );
        assert_eq!(
            a.kind,
            Kind::Real {
                unit: "s",
                start: 1.5,
                min: Some(0.0),
                max: None
            }
        );
        assert_eq!(
            a.range.and_then(|r| r.strict_rule()).as_deref(),
            Some("> 0")
        );
        let n = &TABLE[4];
        assert_eq!(n.variability, Variability::Fixed);
        assert_eq!(
            n.kind,
            Kind::Integer {
                start: 2,
                min: Some(0),
                max: Some(3)
            }
        );
        assert_eq!(n.range.and_then(|r| r.strict_rule()), None);
    }

    #[test]
    fn values_start_typed_and_store() {
        let mut v = Values::start(&TABLE);
        assert_eq!(v.integer(vr::B), 3);
        assert!(v.boolean(vr::C));
        assert_eq!(v.real(vr::D), 0.5);
        v.set_real(vr::D, 2.0);
        assert_eq!(v.get(vr::D.get()), Some(Value::Real(2.0)));
        assert_eq!(v.get(99), None);
    }

    #[test]
    fn parameters_read_back_from_the_slots() {
        let mut v = Values::start(&TABLE);
        assert_eq!(v.params::<Demo>(vr::PARAMETERS).unwrap(), Demo::DEFAULT);
        v.slots_mut()[3] = Value::Real(7.0);
        v.slots_mut()[4] = Value::Integer(1);
        assert_eq!(
            v.params::<Demo>(vr::PARAMETERS).unwrap(),
            Demo { a: 7.0, n: 1 }
        );
    }
}
