//! Finding a get that wrote fewer values than it was asked for, FMI 2.0 and FMI 3.0 alike,
//! without allocating.
//!
//! The output buffer is filled with a canary bit pattern `A` before the call. A slot that no
//! longer holds `A` was written. A slot that still holds it was either not written or written
//! with `A`, which is a legal value of every numeric type (and a possible bit pattern of a
//! non-compliant Boolean): the importer cannot tell from one call. Only then is the FMU asked
//! again, with those slots filled with a second pattern `B` that no written slot holds: a
//! slot written with `A` holds `A` again, one not written holds `B`. This assumes what the
//! standard's getters promise, that two gets with nothing in between give the same values.
//! When every candidate `B` is among the written values (an 8-bit buffer of many values may
//! hold them all), nothing is claimed: the check never reports a slot the FMU wrote.
//!
//! The common path costs a fill and a scan of the buffer; the second call happens only when
//! a written value equals `A`.
//!
//! Strings and binaries are pointers: the buffer is filled with the address of a private
//! static, which no FMU can return as its own value, so one call tells.

#![forbid(unsafe_code)]

/// A bit pattern to fill a buffer with, and the second patterns to tell a written `A` apart.
pub(crate) trait Canary: Copy {
    const A: Self;
    const B: [Self; 3];
    /// Bit-for-bit equality (a NaN canary equals itself).
    fn same(self, other: Self) -> bool;
}

macro_rules! integer_canary {
    ($($t:ty),+) => {
        $(impl Canary for $t {
            const A: $t = 0x5A5A_5A5A_5A5A_5A5A_u64 as $t;
            const B: [$t; 3] = [
                0x3C3C_3C3C_3C3C_3C3C_u64 as $t,
                0x6969_6969_6969_6969_u64 as $t,
                0x1E1E_1E1E_1E1E_1E1E_u64 as $t,
            ];
            fn same(self, other: $t) -> bool {
                self == other
            }
        })+
    };
}

integer_canary!(i8, u8, i16, u16, i32, u32, i64, u64);

impl Canary for f64 {
    // Quiet NaNs with payloads no arithmetic produces.
    const A: f64 = f64::from_bits(0x7FF8_5A5A_5A5A_5A5A);
    const B: [f64; 3] = [
        f64::from_bits(0x7FF8_3C3C_3C3C_3C3C),
        f64::from_bits(0x7FF8_6969_6969_6969),
        f64::from_bits(0x7FF8_1E1E_1E1E_1E1E),
    ];
    fn same(self, other: f64) -> bool {
        self.to_bits() == other.to_bits()
    }
}

impl Canary for f32 {
    const A: f32 = f32::from_bits(0x7FDA_5A5A);
    const B: [f32; 3] = [
        f32::from_bits(0x7FBC_3C3C),
        f32::from_bits(0x7FE9_6969),
        f32::from_bits(0x7F9E_1E1E),
    ];
    fn same(self, other: f32) -> bool {
        self.to_bits() == other.to_bits()
    }
}

/// The values a get left as they were: how many, and the first one's index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Unwritten {
    pub count: usize,
    pub first: usize,
}

/// The last call's status of a get, and what it left unwritten.
pub(crate) type Checked<S> = (S, Option<Unwritten>);

/// Runs `get`, one FMI get into `values`, and finds the values it did not write (see the
/// module's description), with the last call's status. An error of either call is returned
/// as it is.
#[inline]
pub(crate) fn checked_get<T: Canary, S, E>(
    values: &mut [T],
    mut get: impl FnMut(&mut [T]) -> Result<S, E>,
) -> Result<Checked<S>, E> {
    // One value (a connection's) is the common get: no loop for it.
    match values {
        [one] => *one = T::A,
        _ => values.fill(T::A),
    }
    let status = get(values)?;
    let left = match values {
        [one] => one.same(T::A),
        _ => values.iter().any(|v| v.same(T::A)),
    };
    if !left {
        return Ok((status, None));
    }
    confirm(values, status, &mut get)
}

/// The second call of [`checked_get`], out of the common path: some slot still holds `A`.
#[cold]
#[inline(never)]
fn confirm<T: Canary, S, E>(
    values: &mut [T],
    status: S,
    get: &mut dyn FnMut(&mut [T]) -> Result<S, E>,
) -> Result<Checked<S>, E> {
    let written = |b: T| values.iter().any(|v| !v.same(T::A) && v.same(b));
    let Some(b) = T::B.into_iter().find(|&b| !written(b)) else {
        return Ok((status, None));
    };
    for v in values.iter_mut().filter(|v| v.same(T::A)) {
        *v = b;
    }
    let status = get(values)?;
    Ok((status, unwritten(values, |v| v.same(b))))
}

/// The slots of `values` that `left` says were left as they were.
pub(crate) fn unwritten<T: Copy>(values: &[T], left: impl Fn(T) -> bool) -> Option<Unwritten> {
    let first = values.iter().position(|&v| left(v))?;
    let count = values[first..].iter().filter(|&&v| left(v)).count();
    Some(Unwritten { count, first })
}

/// What a pointer buffer (strings, binaries) is filled with: the address of a private static,
/// which no FMU's value can have.
pub(crate) fn pointer_canary() -> *const u8 {
    static CANARY: u8 = 0;
    &CANARY
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fake FMU get that writes `value(i)` into the first `n` slots; its status counts the
    /// calls.
    fn writes<T: Copy>(
        n: usize,
        value: impl Fn(usize) -> T,
    ) -> impl FnMut(&mut [T]) -> Result<u32, Unwritten> {
        let mut calls = 0;
        move |v: &mut [T]| {
            calls += 1;
            for (i, x) in v.iter_mut().take(n).enumerate() {
                *x = value(i);
            }
            Ok(calls)
        }
    }

    /// The calls made, or what was left unwritten.
    fn check<T: Canary>(
        values: &mut [T],
        n: usize,
        value: impl Fn(usize) -> T,
    ) -> Result<u32, Unwritten> {
        match checked_get(values, writes(n, value)).unwrap() {
            (calls, None) => Ok(calls),
            (_, Some(left)) => Err(left),
        }
    }

    #[test]
    fn a_full_write_is_one_call_and_a_short_one_is_found() {
        let mut v = [0.0f64; 4];
        assert_eq!(check(&mut v, 4, |i| i as f64), Ok(1));
        assert_eq!(v, [0.0, 1.0, 2.0, 3.0]);
        assert_eq!(
            check(&mut v, 1, |_| 7.0),
            Err(Unwritten { count: 3, first: 1 })
        );
        let mut v = [0u8; 3];
        assert_eq!(
            check(&mut v, 0, |_| 0),
            Err(Unwritten { count: 3, first: 0 })
        );
        // One value, the path without a loop: written, left, written as the canary.
        let mut v = [0i32];
        assert_eq!(check(&mut v, 1, |_| 5), Ok(1));
        assert_eq!(v, [5]);
        assert_eq!(
            check(&mut v, 0, |_| 5),
            Err(Unwritten { count: 1, first: 0 })
        );
        assert_eq!(check(&mut v, 1, |_| i32::A), Ok(2));
    }

    #[test]
    fn a_written_value_equal_to_the_canary_is_not_taken_for_a_short_write() {
        // Every value is A: the second call tells they were written.
        let mut v = [0i8; 5];
        assert_eq!(check(&mut v, 5, |_| i8::A), Ok(2));
        assert_eq!(v, [i8::A; 5]);
        // A and the first B among the written values: the next B is taken.
        let written = [u16::A, u16::B[0], 1];
        let mut v = [0u16; 3];
        assert_eq!(check(&mut v, 3, |i| written[i]), Ok(2));
        assert_eq!(v, written);
        let mut v = [0u16; 4];
        assert_eq!(
            check(&mut v, 3, |i| written[i]),
            Err(Unwritten { count: 1, first: 3 })
        );
        // Every B among the written values: nothing is claimed, though a slot was left.
        let all = [u8::A, u8::B[0], u8::B[1], u8::B[2]];
        let mut v = [0u8; 5];
        assert_eq!(check(&mut v, 4, |i| all[i]), Ok(1));
        // A NaN of the canary's bits, written, is a value like another.
        let mut v = [0.0f32; 2];
        assert_eq!(check(&mut v, 2, |_| f32::A), Ok(2));
    }

    #[test]
    fn an_error_of_the_call_is_returned() {
        let mut v = [0i32; 2];
        let r: Result<Checked<()>, &str> = checked_get(&mut v, |_| Err("failed"));
        assert_eq!(r.unwrap_err(), "failed");
    }
}
