//! The values the engine passes between slaves, sinks and front-ends: a [`Value`] of any FMI
//! 3.0 type, a scalar or an array.
//!
//! Why it is shaped so. An FMI 2.0 run must cost what it always cost, so a scalar is a plain
//! variant (`Float64(f64)`, no box, no vector), and the stepping loop never allocates: the
//! master keeps one value per connection and per recorded column and reads into it in place
//! ([`Value::zero_of`] gives it the port's type and shape once, before the run). An array
//! variable is one [`Value::Array`] holding a typed vector, row-major, so that it goes through
//! one get or set of the slave trait with as many values as it has elements (FMI 3.0's
//! `nValues`). The type tags are the importer's [`ValueType`], which names each type as the
//! FMI version that has it spells it.

use std::fmt;

pub use fmi_import::ValueType;

use crate::recorder::{Num, Num32};

/// Calls `$m!` with every FMI 3.0 type whose values are `Copy`, as
/// `Variant rust_type, get_method set_method;`.
macro_rules! copy_types {
    ($m:ident) => {
        $m! {
            Float32 f32, get_float32 set_float32;
            Float64 f64, get_float64 set_float64;
            Int8 i8, get_int8 set_int8;
            UInt8 u8, get_uint8 set_uint8;
            Int16 i16, get_int16 set_int16;
            UInt16 u16, get_uint16 set_uint16;
            Int32 i32, get_int32 set_int32;
            UInt32 u32, get_uint32 set_uint32;
            Int64 i64, get_int64 set_int64;
            UInt64 u64, get_uint64 set_uint64;
            Boolean bool, get_boolean set_boolean;
        }
    };
}
pub(crate) use copy_types;

macro_rules! define_values {
    ($($v:ident $t:ty, $get:ident $set:ident;)*) => {
        /// A value of one port: a scalar of any FMI 3.0 type, or an array variable's values.
        #[derive(Debug, Clone, PartialEq)]
        pub enum Value {
            $($v($t),)*
            String(String),
            Binary(Vec<u8>),
            /// The values of an array variable, row-major.
            Array(Array),
        }

        /// The values of an array variable, row-major, of one type.
        #[derive(Debug, Clone, PartialEq)]
        pub enum Array {
            $($v(Vec<$t>),)*
            String(Vec<String>),
            Binary(Vec<Vec<u8>>),
        }

        impl Value {
            /// The type of this value (of its elements for an array).
            pub fn value_type(&self) -> ValueType {
                match self {
                    $(Value::$v(_) => ValueType::$v,)*
                    Value::String(_) => ValueType::String,
                    Value::Binary(_) => ValueType::Binary,
                    Value::Array(a) => a.value_type(),
                }
            }

            /// The scalar zero of a type: 0, false, the empty string or no bytes.
            pub fn zero(ty: ValueType) -> Value {
                match ty {
                    $(ValueType::$v => Value::$v(<$t>::default()),)*
                    ValueType::String => Value::String(String::new()),
                    ValueType::Binary => Value::Binary(Vec::new()),
                }
            }

            /// An array of `n` zeros of a type.
            pub fn zeros(ty: ValueType, n: usize) -> Value {
                Value::Array(Array::zeros(ty, n))
            }
        }

        impl Array {
            /// `n` zeros of a type.
            pub fn zeros(ty: ValueType, n: usize) -> Array {
                match ty {
                    $(ValueType::$v => Array::$v(vec![<$t>::default(); n]),)*
                    ValueType::String => Array::String(vec![String::new(); n]),
                    ValueType::Binary => Array::Binary(vec![Vec::new(); n]),
                }
            }

            /// The type of the elements.
            pub fn value_type(&self) -> ValueType {
                match self {
                    $(Array::$v(_) => ValueType::$v,)*
                    Array::String(_) => ValueType::String,
                    Array::Binary(_) => ValueType::Binary,
                }
            }

            /// The number of elements.
            pub fn len(&self) -> usize {
                match self {
                    $(Array::$v(v) => v.len(),)*
                    Array::String(v) => v.len(),
                    Array::Binary(v) => v.len(),
                }
            }

            /// Whether the array has no element.
            pub fn is_empty(&self) -> bool {
                self.len() == 0
            }

            /// Element `k` as a scalar value (`None` past the end).
            pub fn get(&self, k: usize) -> Option<Value> {
                match self {
                    $(Array::$v(v) => v.get(k).map(|x| Value::$v(*x)),)*
                    Array::String(v) => v.get(k).map(|x| Value::String(x.clone())),
                    Array::Binary(v) => v.get(k).map(|x| Value::Binary(x.clone())),
                }
            }
        }
    };
}

copy_types!(define_values);

impl Value {
    /// The zero value of a port's type and shape: a scalar, or an array of as many zeros as
    /// the port has elements.
    pub fn zero_of(port: &crate::system::Port) -> Value {
        match port.elements() {
            None => Value::zero(port.ty),
            Some(n) => Value::zeros(port.ty, n),
        }
    }

    /// The number of elements of an array value (`None` for a scalar).
    pub fn elements(&self) -> Option<usize> {
        match self {
            Value::Array(a) => Some(a.len()),
            _ => None,
        }
    }
}

/// A scalar as messages write it.
fn write_scalar(f: &mut fmt::Formatter<'_>, v: &Value) -> fmt::Result {
    match v {
        Value::Float32(v) => write!(f, "{}", Num32(*v)),
        Value::Float64(v) => write!(f, "{}", Num(*v)),
        Value::Int8(v) => write!(f, "{v}"),
        Value::UInt8(v) => write!(f, "{v}"),
        Value::Int16(v) => write!(f, "{v}"),
        Value::UInt16(v) => write!(f, "{v}"),
        Value::Int32(v) => write!(f, "{v}"),
        Value::UInt32(v) => write!(f, "{v}"),
        Value::Int64(v) => write!(f, "{v}"),
        Value::UInt64(v) => write!(f, "{v}"),
        Value::Boolean(v) => write!(f, "{v}"),
        Value::String(v) => write!(f, "\"{v}\""),
        Value::Binary(v) => {
            f.write_str("0x")?;
            v.iter().try_for_each(|b| write!(f, "{b:02x}"))
        }
        Value::Array(_) => write!(f, "{v}"),
    }
}

/// As messages write a value: Reals as Python's `repr`, Strings in double quotes, Binaries
/// as hexadecimal, arrays in brackets.
impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Array(a) => {
                f.write_str("[")?;
                for k in 0..a.len() {
                    if k > 0 {
                        f.write_str(", ")?;
                    }
                    if let Some(x) = a.get(k) {
                        write_scalar(f, &x)?;
                    }
                }
                f.write_str("]")
            }
            scalar => write_scalar(f, scalar),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::Port;

    #[test]
    fn a_scalar_costs_no_more_than_a_string() {
        // The rows and the exchange buffers hold values: a scalar must not grow them beyond
        // the size the widest payload (a String or a vector) needs anyway.
        assert!(std::mem::size_of::<Value>() <= 32);
    }

    #[test]
    fn zeros_take_the_type_and_shape_of_their_port() {
        let mut port = Port::scalar(0, 1, ValueType::Int16, "a.x");
        assert_eq!(Value::zero_of(&port), Value::Int16(0));
        port.dimensions = vec![2, 3];
        let zeros = Value::zero_of(&port);
        assert_eq!(zeros.elements(), Some(6));
        assert_eq!(zeros.value_type(), ValueType::Int16);
        assert_eq!(Value::zero(ValueType::Binary), Value::Binary(Vec::new()));
    }

    #[test]
    fn values_are_written_as_messages_write_them() {
        assert_eq!(Value::Float64(1e-300).to_string(), "1e-300");
        assert_eq!(Value::Float32(0.1).to_string(), "0.1");
        assert_eq!(Value::UInt64(u64::MAX).to_string(), "18446744073709551615");
        assert_eq!(Value::String("x".into()).to_string(), "\"x\"");
        assert_eq!(Value::Binary(vec![0, 171]).to_string(), "0x00ab");
        assert_eq!(
            Value::Array(Array::Float64(vec![1.0, 0.5])).to_string(),
            "[1.0, 0.5]"
        );
    }
}
