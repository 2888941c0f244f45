//! Typed get and set between the master's [`Value`]s and the slave trait's typed functions:
//! one port's value, a connection's transfer, a stimulus's value in its port's type, and the
//! grouped reads of a recorded row.
//!
//! Nothing here allocates for scalars: a value is read into a [`Value`] of the port's type
//! that the master made before the run ([`Value::zero_of`]), an array into its vector in
//! place, and a row's columns of one instance and one type come from one call into a buffer
//! of their own. Strings and binaries allocate, as the FMU's text or bytes must be copied.

use fmi_import::{Slave, SlaveResult};

use crate::system::{Array, Connection, Port, Value, ValueType};
use crate::value::copy_types;

macro_rules! exchange_functions {
    ($($v:ident $t:ty, $get:ident $set:ident;)*) => {
        /// Reads the variable `vr` into `into`, which holds a value of its type and shape.
        #[inline]
        pub(super) fn get(slave: &mut dyn Slave, vr: u32, into: &mut Value) -> SlaveResult {
            let vrs = [vr];
            match into {
                $(Value::$v(x) => slave.$get(&vrs, std::slice::from_mut(x)),)*
                Value::String(s) => {
                    let mut v = [std::mem::take(s)];
                    let r = slave.get_string(&vrs, &mut v);
                    let [text] = v;
                    *s = text;
                    r
                }
                Value::Binary(b) => {
                    let mut v = [std::mem::take(b)];
                    let r = slave.get_binary(&vrs, &mut v);
                    let [bytes] = v;
                    *b = bytes;
                    r
                }
                Value::Array(a) => get_array(slave, &vrs, a),
            }
        }

        /// Reads `vrs` into `into`, one element per value (FMI 3.0's `nValues` is its length).
        pub(super) fn get_array(slave: &mut dyn Slave, vrs: &[u32], into: &mut Array) -> SlaveResult {
            match into {
                $(Array::$v(v) => slave.$get(vrs, v),)*
                Array::String(v) => slave.get_string(vrs, v),
                Array::Binary(v) => slave.get_binary(vrs, v),
            }
        }

        /// Writes `value` to the variable `vr`.
        #[inline]
        pub(super) fn set(slave: &mut dyn Slave, vr: u32, value: &Value) -> SlaveResult {
            let vrs = [vr];
            match value {
                $(Value::$v(x) => slave.$set(&vrs, std::slice::from_ref(x)),)*
                Value::String(s) => slave.set_string(&vrs, &[s.as_str()]),
                Value::Binary(b) => slave.set_binary(&vrs, &[b.as_slice()]),
                Value::Array(a) => match a {
                    $(Array::$v(v) => slave.$set(&vrs, v),)*
                    Array::String(v) => {
                        let texts: Vec<&str> = v.iter().map(String::as_str).collect();
                        slave.set_string(&vrs, &texts)
                    }
                    Array::Binary(v) => {
                        let bytes: Vec<&[u8]> = v.iter().map(Vec::as_slice).collect();
                        slave.set_binary(&vrs, &bytes)
                    }
                },
            }
        }

        /// Puts element `k` of `buffer` into `values[slot]` for every `(k, slot)`.
        fn scatter(buffer: &Array, slots: &[usize], values: &mut [Value]) {
            match buffer {
                $(Array::$v(v) => {
                    // In place when the slot holds the type already (every row but the
                    // first): no drop of the old value, no move of a whole `Value`.
                    for (x, &slot) in v.iter().zip(slots) {
                        match &mut values[slot] {
                            Value::$v(y) => *y = *x,
                            other => *other = Value::$v(*x),
                        }
                    }
                })*
                Array::String(_) | Array::Binary(_) => {}
            }
        }
    };
}

copy_types!(exchange_functions);

/// A signal's value as a scalar of type `T`: numbers converted with `as`, which truncates
/// toward zero, as numpy's cast of fmpy's input tables does, and saturates at the type's
/// range (NaN gives 0), where numpy's wraps (an input file's values are checked against the
/// range before the run, [`crate::input_file`]); a Boolean is `v != 0`.
pub(super) trait FromSignal {
    fn from_signal(v: f64) -> Self;
}

macro_rules! from_signal_as {
    ($($t:ty)*) => {$(
        impl FromSignal for $t {
            #[inline]
            fn from_signal(v: f64) -> $t {
                v as $t
            }
        }
    )*};
}

from_signal_as!(f32 f64 i8 u8 i16 u16 i32 u32 i64 u64);

impl FromSignal for bool {
    #[inline]
    fn from_signal(v: f64) -> bool {
        v != 0.0
    }
}

/// A signal's value in a scalar port's type ([`FromSignal`]).
#[inline]
pub(super) fn signal_value(ty: ValueType, v: f64) -> Value {
    match ty {
        ValueType::Float32 => Value::Float32(f32::from_signal(v)),
        ValueType::Float64 => Value::Float64(v),
        ValueType::Int8 => Value::Int8(i8::from_signal(v)),
        ValueType::UInt8 => Value::UInt8(u8::from_signal(v)),
        ValueType::Int16 => Value::Int16(i16::from_signal(v)),
        ValueType::UInt16 => Value::UInt16(u16::from_signal(v)),
        ValueType::Int32 => Value::Int32(i32::from_signal(v)),
        ValueType::UInt32 => Value::UInt32(u32::from_signal(v)),
        ValueType::Int64 => Value::Int64(i64::from_signal(v)),
        ValueType::UInt64 => Value::UInt64(u64::from_signal(v)),
        ValueType::Boolean => Value::Boolean(bool::from_signal(v)),
        // Refused as stimulus targets by `System::validate`.
        ValueType::String => Value::String(String::new()),
        ValueType::Binary => Value::Binary(Vec::new()),
    }
}

/// Sets the input of `c` from `value`, its output's value as last read: transformed when the
/// connection says so, converted when its ends are Float64 and Float32.
pub(super) fn set_carried(slave: &mut dyn Slave, c: &Connection, value: &Value) -> SlaveResult {
    if c.passes_unchanged() {
        return set(slave, c.to.vr, value);
    }
    match c.transformed(value) {
        Some(v) => set(slave, c.to.vr, &v),
        None => set(slave, c.to.vr, value),
    }
}

/// The reads of the recorded columns: one call per instance and scalar type (a String, a
/// Binary or an array column alone), so that a row costs a few calls however many columns it
/// has.
pub(super) struct RecordReads {
    pub(super) groups: Vec<ReadGroup>,
}

/// Columns of one instance and one type, read in one call.
pub(super) struct ReadGroup {
    pub(super) instance: usize,
    vrs: Vec<u32>,
    /// The column of each value reference.
    slots: Vec<usize>,
    /// Where a group of scalars is read to; `None` for a column read into its slot itself.
    buffer: Option<Array>,
}

impl RecordReads {
    pub(super) fn new(records: &[Port]) -> RecordReads {
        // Per group: the instance, the type of a batched group, the value references and the
        // columns.
        type Columns = (usize, Option<ValueType>, Vec<u32>, Vec<usize>);
        let mut groups: Vec<Columns> = Vec::new();
        for (slot, p) in records.iter().enumerate() {
            let batched = (p.elements().is_none()
                && !matches!(p.ty, ValueType::String | ValueType::Binary))
            .then_some(p.ty);
            let existing = groups
                .iter_mut()
                .find(|g| batched.is_some() && g.0 == p.instance && g.1 == batched);
            match existing {
                Some(g) => {
                    g.2.push(p.vr);
                    g.3.push(slot);
                }
                None => groups.push((p.instance, batched, vec![p.vr], vec![slot])),
            }
        }
        let groups = groups
            .into_iter()
            .map(|(instance, ty, vrs, slots)| ReadGroup {
                instance,
                buffer: ty.map(|ty| Array::zeros(ty, vrs.len())),
                vrs,
                slots,
            })
            .collect();
        RecordReads { groups }
    }
}

impl ReadGroup {
    /// Reads the group's columns of one row into `values`.
    pub(super) fn read(&mut self, slave: &mut dyn Slave, values: &mut [Value]) -> SlaveResult {
        match &mut self.buffer {
            Some(buffer) => {
                get_array(slave, &self.vrs, buffer)?;
                scatter(buffer, &self.slots, values);
                Ok(())
            }
            None => get(slave, self.vrs[0], &mut values[self.slots[0]]),
        }
    }
}
