//! The cells of array values: a row of the CSV sink laid out a cell per element, and the
//! elements as the memory sink keeps them.

use crate::recorder::Cell;
use crate::system::{Array, Value};

use super::cell;

/// The cells of a row whose values hold arrays: one per scalar, one per element of an array.
pub(super) struct Cells<'a> {
    values: std::slice::Iter<'a, Value>,
    /// The array being laid out and its next element.
    array: Option<(&'a Array, usize)>,
    left: usize,
}

impl<'a> Cells<'a> {
    pub(super) fn new(values: &'a [Value]) -> Cells<'a> {
        Cells {
            left: values.iter().map(|v| v.elements().unwrap_or(1)).sum(),
            values: values.iter(),
            array: None,
        }
    }
}

impl<'a> Iterator for Cells<'a> {
    type Item = Cell<'a>;

    fn next(&mut self) -> Option<Cell<'a>> {
        loop {
            if let Some((a, k)) = &mut self.array {
                if *k < a.len() {
                    let c = element_cell(a, *k);
                    *k += 1;
                    self.left -= 1;
                    return Some(c);
                }
                self.array = None;
            }
            match self.values.next()? {
                Value::Array(a) => self.array = Some((a, 0)),
                v => {
                    self.left -= 1;
                    return Some(cell(v));
                }
            }
        }
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.left, Some(self.left))
    }
}

impl ExactSizeIterator for Cells<'_> {}

/// Element `k` of an array as a cell, as [`super::cell`] makes that of a scalar.
fn element_cell(a: &Array, k: usize) -> Cell<'_> {
    match a {
        Array::Float32(v) => Cell::Real32(v[k]),
        Array::Float64(v) => Cell::Real(v[k]),
        Array::Int8(v) => Cell::Integer(i64::from(v[k])),
        Array::UInt8(v) => Cell::Unsigned(u64::from(v[k])),
        Array::Int16(v) => Cell::Integer(i64::from(v[k])),
        Array::UInt16(v) => Cell::Unsigned(u64::from(v[k])),
        Array::Int32(v) => Cell::Integer(i64::from(v[k])),
        Array::UInt32(v) => Cell::Unsigned(u64::from(v[k])),
        Array::Int64(v) => Cell::Integer(v[k]),
        Array::UInt64(v) => Cell::Unsigned(v[k]),
        Array::Boolean(v) => Cell::Boolean(v[k]),
        Array::String(v) => Cell::Text(&v[k]),
        Array::Binary(_) => Cell::Text(""),
    }
}

/// Element `k` of an array as the memory sink keeps it (`number`).
pub(super) fn element_number(a: &Array, k: usize) -> f64 {
    match element_cell(a, k) {
        Cell::Real32(x) => f64::from(x),
        Cell::Real(x) => x,
        Cell::Integer(x) => x as f64,
        Cell::Unsigned(x) => x as f64,
        Cell::Boolean(x) => f64::from(u8::from(x)),
        Cell::Text(_) => f64::NAN,
    }
}
