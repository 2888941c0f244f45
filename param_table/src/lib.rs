//! Parameter tables: one declaration per parameter of a maths crate, with no FMI in sight.
//!
//! A maths crate (the controller `fsic`, the joint `joint`) declares its parameter struct with
//! [`params!`]. Each line gives the field, its type, its default, its external name, unit,
//! range, whether it is tunable, and its documentation; the macro writes the struct, its
//! `DEFAULT` and a const [`Param`] table with typed accessors. Everything else is derived from
//! that table: range and finiteness checks ([`check`]), the FMU's variable table (value
//! references, XML entries, `min`/`max`, start values; built by the `fmi_export` layer), and
//! the mapping from stored values back onto the struct. So adding a tunable parameter is one
//! line here plus its use in the maths. The value type of a mode parameter is declared with
//! [`modes!`], one line per mode with its code, name and label.
//!
//! Why a crate of its own: both maths crates and the export layer need the same vocabulary,
//! and the maths crates must not depend on FMI (nor on each other). Part of that vocabulary
//! is [`Value`], the one Real/Integer/Boolean value: a parameter's value here, and the
//! stored value of every FMU variable in the export layer.
//!
//! Ranges say which bounds are strict. FMI's `min`/`max` are inclusive, so a strict bound such
//! as `J > 0` is written to the model description as `min="0"`, and the strictness is kept by
//! [`check`] (and stated in the variable's description by the export layer).
//!
//! `no_std` without an allocator: the controller's core is built from these tables for
//! firmware too (crate `fsic` without its `std` feature), so declaring, checking and storing a
//! parameter needs nothing but `core`, and a refusal is plain data. The default feature `std`
//! adds what needs an allocator: [`Param::rule`] in words and, in [`modes!`], the parse of a
//! mode from its name with its error, which holds the name.

#![no_std]
#![forbid(unsafe_code)]

// The tests use std whatever the features.
#[cfg(any(feature = "std", test))]
extern crate std;

mod modes;
pub mod vocabulary;

use core::fmt;

/// What the exported macros need from `std`, reached through `$crate` so that a `no_std`
/// crate that invokes them compiles whichever features are on.
#[cfg(feature = "std")]
#[doc(hidden)]
pub mod __std {
    pub use std::string::{String, ToString};
}

/// One end of a range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound<T> {
    /// No bound on this side.
    None,
    /// The bound itself is allowed (`>=` or `<=`).
    Inclusive(T),
    /// The bound itself is refused (`>` or `<`).
    Exclusive(T),
}

impl<T: Copy> Bound<T> {
    /// The bound's value, strict or not.
    pub const fn value(&self) -> Option<T> {
        match *self {
            Bound::None => None,
            Bound::Inclusive(v) | Bound::Exclusive(v) => Some(v),
        }
    }

    /// True for a strict bound.
    pub const fn is_strict(&self) -> bool {
        matches!(self, Bound::Exclusive(_))
    }
}

/// The allowed values of a parameter: `min` and `max`, each inclusive, exclusive or absent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range<T> {
    pub min: Bound<T>,
    pub max: Bound<T>,
}

impl Range<f64> {
    /// Any finite value.
    pub const ANY: Range<f64> = Range {
        min: Bound::None,
        max: Bound::None,
    };
    /// `> 0`.
    pub const POSITIVE: Range<f64> = Range {
        min: Bound::Exclusive(0.0),
        max: Bound::None,
    };
    /// `>= 0`.
    pub const NON_NEGATIVE: Range<f64> = Range {
        min: Bound::Inclusive(0.0),
        max: Bound::None,
    };

    /// `[min, max]`.
    pub const fn closed(min: f64, max: f64) -> Self {
        Range {
            min: Bound::Inclusive(min),
            max: Bound::Inclusive(max),
        }
    }

    /// `[min, max)`.
    pub const fn half_open(min: f64, max: f64) -> Self {
        Range {
            min: Bound::Inclusive(min),
            max: Bound::Exclusive(max),
        }
    }

    /// True when `x` lies in the range (NaN never does).
    pub fn contains(&self, x: f64) -> bool {
        let lo = match self.min {
            Bound::None => !x.is_nan(),
            Bound::Inclusive(m) => x >= m,
            Bound::Exclusive(m) => x > m,
        };
        let hi = match self.max {
            Bound::None => !x.is_nan(),
            Bound::Inclusive(m) => x <= m,
            Bound::Exclusive(m) => x < m,
        };
        lo && hi
    }
}

impl Range<i32> {
    /// Any integer.
    pub const ANY_INTEGER: Range<i32> = Range {
        min: Bound::None,
        max: Bound::None,
    };

    /// `[min, max]`.
    pub const fn between(min: i32, max: i32) -> Self {
        Range {
            min: Bound::Inclusive(min),
            max: Bound::Inclusive(max),
        }
    }

    /// `>= min`.
    pub const fn at_least(min: i32) -> Self {
        Range {
            min: Bound::Inclusive(min),
            max: Bound::None,
        }
    }

    /// True when `x` lies in the range.
    pub fn contains(&self, x: i32) -> bool {
        let lo = match self.min {
            Bound::None => true,
            Bound::Inclusive(m) => x >= m,
            Bound::Exclusive(m) => x > m,
        };
        let hi = match self.max {
            Bound::None => true,
            Bound::Inclusive(m) => x <= m,
            Bound::Exclusive(m) => x < m,
        };
        lo && hi
    }
}

impl<T: Copy + fmt::Display> fmt::Display for Range<T> {
    /// The rule in words, e.g. `> 0`, `in [0, 0.333)`, `in [0, 3]`, `any value`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Each side as (bracket, value), the bracket telling strict from inclusive.
        let side = |b: Bound<T>, strict: char, inclusive: char| match b {
            Bound::None => None,
            Bound::Exclusive(v) => Some((strict, v)),
            Bound::Inclusive(v) => Some((inclusive, v)),
        };
        match (side(self.min, '(', '['), side(self.max, ')', ']')) {
            (None, None) => write!(f, "any value"),
            (Some((l, a)), Some((r, b))) => write!(f, "in {l}{a}, {b}{r}"),
            (Some(('(', a)), None) => write!(f, "> {a}"),
            (Some((_, a)), None) => write!(f, ">= {a}"),
            (None, Some((')', b))) => write!(f, "< {b}"),
            (None, Some((_, b))) => write!(f, "<= {b}"),
        }
    }
}

/// How a parameter's value is stored in the struct, with its default and range.
///
/// `get` and `set` are the typed accessors of the struct field; an integer `set` returns false
/// when the value is not one the field can hold (a mode outside its list), which [`check`]
/// has refused already when the range says so.
pub enum Field<P> {
    Real {
        default: f64,
        range: Range<f64>,
        get: fn(&P) -> f64,
        set: fn(&mut P, f64),
    },
    Integer {
        default: i32,
        range: Range<i32>,
        get: fn(&P) -> i32,
        set: fn(&mut P, i32) -> bool,
    },
    Boolean {
        default: bool,
        get: fn(&P) -> bool,
        set: fn(&mut P, bool),
    },
}

// Copy for every `P`: the variants hold only values and fn pointers (a derive would ask
// `P: Copy`).
impl<P> Clone for Field<P> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<P> Copy for Field<P> {}

impl<P> Field<P> {
    /// `"Real"`, `"Integer"` or `"Boolean"`.
    pub const fn type_name(&self) -> &'static str {
        match self {
            Field::Real { .. } => "Real",
            Field::Integer { .. } => "Integer",
            Field::Boolean { .. } => "Boolean",
        }
    }
}

impl<P> fmt::Debug for Field<P> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Field::Real { default, range, .. } => write!(f, "Real({default}, {range})"),
            Field::Integer { default, range, .. } => write!(f, "Integer({default}, {range})"),
            Field::Boolean { default, .. } => write!(f, "Boolean({default})"),
        }
    }
}

/// One declared parameter.
#[derive(Debug)]
pub struct Param<P> {
    /// External name (the FMU variable name).
    pub name: &'static str,
    /// SI unit in FMI spelling (`N.m`, `kg.m2`), `""` for a dimensionless value.
    pub unit: &'static str,
    /// One-line documentation.
    pub description: &'static str,
    /// Tunable parameters may change while the model runs; the others are fixed once built.
    pub tunable: bool,
    pub field: Field<P>,
}

impl<P> Clone for Param<P> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<P> Copy for Param<P> {}

/// A value of one of the three base types, whatever the type: a parameter's value here, and
/// the stored value of every variable in the export layer (`fmi_export::Values`), so that a
/// stored value goes onto a parameter field as it is. Defined here because the export layer
/// depends on this crate, not the other way round.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x}"),
            Value::Integer(x) => write!(f, "{x}"),
            Value::Boolean(x) => write!(f, "{x}"),
        }
    }
}

impl<P> Param<P> {
    /// The parameter's value in `p`.
    pub fn get(&self, p: &P) -> Value {
        match self.field {
            Field::Real { get, .. } => Value::Real(get(p)),
            Field::Integer { get, .. } => Value::Integer(get(p)),
            Field::Boolean { get, .. } => Value::Boolean(get(p)),
        }
    }

    /// Store `v` into `p`. A value of the wrong type, or an integer the field cannot hold, is
    /// refused and changes nothing.
    pub fn set(&self, p: &mut P, v: Value) -> Result<(), RangeError> {
        let refused = |rule: Rule| RangeError {
            name: self.name,
            value: v,
            rule,
        };
        match (self.field, v) {
            (Field::Real { set, .. }, Value::Real(x)) => set(p, x),
            (Field::Integer { set, range, .. }, Value::Integer(x)) => {
                if !set(p, x) {
                    return Err(refused(Rule::Integer(range)));
                }
            }
            (Field::Boolean { set, .. }, Value::Boolean(x)) => set(p, x),
            (field, _) => return Err(refused(Rule::Type(field.type_name()))),
        }
        Ok(())
    }

    /// The default value.
    pub const fn default_value(&self) -> Value {
        match self.field {
            Field::Real { default, .. } => Value::Real(default),
            Field::Integer { default, .. } => Value::Integer(default),
            Field::Boolean { default, .. } => Value::Boolean(default),
        }
    }

    /// The rule of the range in words (`> 0`, `in [0, 3]`), `None` for Booleans and unbounded
    /// values.
    #[cfg(feature = "std")]
    pub fn rule(&self) -> Option<std::string::String> {
        use std::string::ToString;
        match self.field {
            Field::Real { range, .. } if range != Range::<f64>::ANY => Some(range.to_string()),
            Field::Integer { range, .. } if range != Range::<i32>::ANY_INTEGER => {
                Some(range.to_string())
            }
            _ => None,
        }
    }

    /// Check `p`'s value of this parameter: finite, and inside the range.
    pub fn check(&self, p: &P) -> Result<(), RangeError> {
        let value = self.get(p);
        let fail = |rule: Rule| {
            Err(RangeError {
                name: self.name,
                value,
                rule,
            })
        };
        match (self.field, value) {
            (Field::Real { .. }, Value::Real(x)) if !x.is_finite() => fail(Rule::Finite),
            (Field::Real { range, .. }, Value::Real(x)) if !range.contains(x) => {
                fail(Rule::Real(range))
            }
            (Field::Integer { range, .. }, Value::Integer(x)) if !range.contains(x) => {
                fail(Rule::Integer(range))
            }
            _ => Ok(()),
        }
    }
}

/// The rule a refused value broke. Kept as data, and put in words only when displayed, so
/// that a refusal allocates nothing (a refused retune happens on a real-time path).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rule {
    /// NaN or infinite.
    Finite,
    /// Outside a real range.
    Real(Range<f64>),
    /// Outside an integer range, or not a value the field can hold.
    Integer(Range<i32>),
    /// A value of another type than the field's (named).
    Type(&'static str),
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rule::Finite => write!(f, "finite"),
            Rule::Real(r) => write!(f, "{r}"),
            Rule::Integer(r) => write!(f, "{r}"),
            Rule::Type(t) => write!(f, "a value of type {t}"),
        }
    }
}

/// A parameter outside its declared range (or not finite).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("parameter {name} = {value} is out of range: it must be {rule}")]
pub struct RangeError {
    /// External name of the parameter.
    pub name: &'static str,
    /// The value given.
    pub value: Value,
    /// The rule broken, e.g. "> 0", "in [0, 3]", "finite".
    pub rule: Rule,
}

/// A parameter struct declared with [`params!`].
pub trait ParamSet: Copy + Sized + 'static {
    /// One entry per parameter, in declaration order.
    const TABLE: &'static [Param<Self>];
    /// Every parameter at its default.
    const DEFAULT: Self;

    /// The entry of the parameter with this external name.
    fn param(name: &str) -> Option<&'static Param<Self>> {
        Self::TABLE.iter().find(|p| p.name == name)
    }
}

/// A model without parameters.
impl ParamSet for () {
    const TABLE: &'static [Param<()>] = &[];
    const DEFAULT: () = ();
}

/// Check every parameter of `p` against its declared range, in declaration order; the first
/// refusal is returned.
pub fn check<P: ParamSet>(p: &P) -> Result<(), RangeError> {
    P::TABLE.iter().try_for_each(|param| param.check(p))
}

/// Declare a parameter struct and its table, one line per parameter:
///
/// ```
/// param_table::params! {
///     /// The gains.
///     #[derive(Debug, Clone, Copy, PartialEq)]
///     pub struct Gains {
///         kp: real = 3.0, "Kp", "N.m/rad", param_table::Range::POSITIVE, tunable,
///             "Proportional gain";
///         counts: integer = 10, "counts", "", param_table::Range::at_least(0), fixed,
///             "Encoder counts";
///         on: boolean = true, "on", "", (), tunable, "Switch";
///     }
/// }
/// use param_table::ParamSet;
/// assert_eq!(Gains::DEFAULT.kp, 3.0);
/// assert_eq!(Gains::TABLE[1].name, "counts");
/// assert!(param_table::check(&Gains { kp: -1.0, ..Gains::DEFAULT }).is_err());
/// ```
///
/// The kinds are `real` (an `f64` field), `integer` (an `i32`), `boolean` (a `bool`) and
/// `mode(T)`: a field of a fieldless enum `T` with `#[repr(i32)]` and `TryFrom<i32>`, stored as
/// an Integer (declared with [`modes!`]). `fixed` or `tunable` says whether the value may change
/// while the model runs. Booleans take `()` as their range.
#[macro_export]
macro_rules! params {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $(
                $field:ident : $kind:ident $(($mode:ty))? = $default:expr,
                $ext:literal, $unit:literal, $range:expr, $tun:ident, $doc:literal;
            )+
        }
    ) => {
        $(#[$meta])*
        $vis struct $name {
            $(
                #[doc = $doc]
                pub $field: $crate::params!(@type $kind $(($mode))?),
            )+
        }

        impl $crate::ParamSet for $name {
            const TABLE: &'static [$crate::Param<Self>] = &[
                $(
                    $crate::Param {
                        name: $ext,
                        unit: $unit,
                        description: $doc,
                        tunable: $crate::params!(@tunable $tun),
                        field: $crate::params!(@field $field $kind $(($mode))?, $default, $range),
                    },
                )+
            ];
            const DEFAULT: Self = $name { $($field: $default,)+ };
        }
    };

    (@type real) => { f64 };
    (@type integer) => { i32 };
    (@type boolean) => { bool };
    (@type mode($mode:ty)) => { $mode };

    (@tunable tunable) => { true };
    (@tunable fixed) => { false };

    (@field $field:ident real, $default:expr, $range:expr) => {
        $crate::Field::Real {
            default: $default,
            range: $range,
            get: |p| p.$field,
            set: |p, v| p.$field = v,
        }
    };
    (@field $field:ident integer, $default:expr, $range:expr) => {
        $crate::Field::Integer {
            default: $default,
            range: $range,
            get: |p| p.$field,
            set: |p, v| {
                p.$field = v;
                true
            },
        }
    };
    (@field $field:ident boolean, $default:expr, $range:expr) => {
        $crate::Field::Boolean {
            default: $default,
            get: |p| p.$field,
            set: |p, v| p.$field = v,
        }
    };
    (@field $field:ident mode($mode:ty), $default:expr, $range:expr) => {
        $crate::Field::Integer {
            default: $default as i32,
            range: $range,
            get: |p| p.$field as i32,
            set: |p, v| match <$mode as ::core::convert::TryFrom<i32>>::try_from(v) {
                Ok(m) => {
                    p.$field = m;
                    true
                }
                Err(_) => false,
            },
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::string::ToString;
    use std::vec::Vec;

    #[repr(i32)]
    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Mode {
        A = 0,
        B = 1,
    }

    impl TryFrom<i32> for Mode {
        type Error = ();
        fn try_from(v: i32) -> Result<Self, ()> {
            match v {
                0 => Ok(Mode::A),
                1 => Ok(Mode::B),
                _ => Err(()),
            }
        }
    }

    params! {
        #[derive(Debug, Clone, Copy, PartialEq)]
        struct Demo {
            j: real = 2.0, "J", "kg.m2", Range::POSITIVE, fixed, "Inertia";
            b: real = 0.0, "B", "N.m.s/rad", Range::NON_NEGATIVE, tunable, "Damping";
            droop: real = 0.1, "droop", "", Range::half_open(0.0, 0.5), fixed, "Droop";
            mode: mode(Mode) = Mode::B, "mode", "", Range::between(0, 1), fixed, "Mode";
            n: integer = 4, "n", "", Range::at_least(0), fixed, "Count";
            on: boolean = false, "on", "", (), tunable, "Switch";
        }
    }

    #[test]
    fn the_table_follows_the_declarations() {
        let names: Vec<_> = Demo::TABLE.iter().map(|p| p.name).collect();
        assert_eq!(names, ["J", "B", "droop", "mode", "n", "on"]);
        assert_eq!(
            Demo::TABLE.iter().map(|p| p.tunable).collect::<Vec<_>>(),
            [false, true, false, false, false, true]
        );
        assert_eq!(Demo::TABLE[3].default_value(), Value::Integer(1));
        assert_eq!(Demo::DEFAULT.mode, Mode::B);
        assert_eq!(Demo::TABLE[0].unit, "kg.m2");
        assert_eq!(Demo::param("droop").map(|p| p.description), Some("Droop"));
    }

    #[test]
    fn accessors_read_and_write_the_field() {
        let mut d = Demo::DEFAULT;
        for (i, v) in [
            Value::Real(3.5),
            Value::Real(0.25),
            Value::Real(0.2),
            Value::Integer(0),
            Value::Integer(9),
            Value::Boolean(true),
        ]
        .into_iter()
        .enumerate()
        {
            Demo::TABLE[i].set(&mut d, v).unwrap();
            assert_eq!(Demo::TABLE[i].get(&d), v);
        }
        assert_eq!(d.mode, Mode::A);
        assert!(d.on);
    }

    #[test]
    fn a_value_the_field_cannot_hold_changes_nothing() {
        let mut d = Demo::DEFAULT;
        let e = Demo::TABLE[3].set(&mut d, Value::Integer(7)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "parameter mode = 7 is out of range: it must be in [0, 1]"
        );
        assert!(Demo::TABLE[0].set(&mut d, Value::Boolean(true)).is_err());
        assert_eq!(d, Demo::DEFAULT);
    }

    #[test]
    fn check_enforces_strict_and_inclusive_bounds() {
        let ok = Demo::DEFAULT;
        assert_eq!(check(&ok), Ok(()));
        let cases = [
            (Demo { j: 0.0, ..ok }, "J", "> 0"),
            (Demo { j: f64::NAN, ..ok }, "J", "finite"),
            (Demo { b: -1e-300, ..ok }, "B", ">= 0"),
            (Demo { droop: 0.5, ..ok }, "droop", "in [0, 0.5)"),
            (Demo { n: -1, ..ok }, "n", ">= 0"),
        ];
        for (d, name, rule) in cases {
            let e = check(&d).unwrap_err();
            assert_eq!((e.name, e.rule.to_string().as_str()), (name, rule), "{d:?}");
        }
        assert_eq!(
            check(&Demo {
                b: 0.0,
                droop: 0.0,
                ..ok
            }),
            Ok(())
        );
        assert_eq!(
            check(&Demo {
                j: f64::MIN_POSITIVE,
                ..ok
            }),
            Ok(())
        );
    }

    // A rule in words comes with the `std` feature.
    #[cfg(feature = "std")]
    #[test]
    fn rules_read_as_words() {
        assert_eq!(Demo::TABLE[0].rule().as_deref(), Some("> 0"));
        assert_eq!(Demo::TABLE[3].rule().as_deref(), Some("in [0, 1]"));
        assert_eq!(Demo::TABLE[5].rule(), None);
        assert_eq!(Range::<f64>::ANY.to_string(), "any value");
    }
}
