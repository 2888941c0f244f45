//! The elementary functions of the friction law, inlined: `e^x` for `x <= 0` and `tanh` (the
//! exponential also gives the current loop's decays at the stage times).
//!
//! Each evaluation of the two-inertia right-hand side takes up to two exponentials per side
//! (the Stribeck term's `e^{-(v/v_s)^2}` and, through `tanh(v/eps)`, `e^{-2|v|/eps}`), and
//! with the joint near rest these were a third of the instructions of a step: the C
//! library's `exp` spends a third of its 50 instructions on its call and on the overflow and
//! `errno` handling that arguments at most 0 never need, and its `tanh` adds a call of its own
//! to an `expm1`. Here both are a few dozen instructions in line, within 2 ulps of the
//! library's `exp` and 3e-16 of its `tanh` (the tests below), the same on every platform.

/// `2^(j/32)`, `j = 0..32`, each the double nearest the exact value.
const EXP2_32: [f64; 32] = [
    1.0,
    1.0218971486541166,
    1.0442737824274138,
    1.0671404006768237,
    1.0905077326652577,
    1.1143867425958924,
    1.1387886347566916,
    1.1637248587775775,
    1.189207115002721,
    1.215247359980469,
    1.241857812073484,
    1.2690509571917332,
    1.2968395546510096,
    1.3252366431597413,
    1.3542555469368927,
    1.383909881963832,
    std::f64::consts::SQRT_2,
    1.4451808069770467,
    1.4768261459394993,
    1.5091644275934228,
    1.5422108254079407,
    1.5759808451078865,
    1.6104903319492543,
    1.645755478153965,
    1.681792830507429,
    1.718619298122478,
    1.7562521603732995,
    1.7947090750031072,
    1.8340080864093424,
    1.8741676341103,
    1.9152065613971474,
    1.9571441241754002,
];

/// `32/ln 2`.
const INV_LN2_32: f64 = 46.166_241_308_446_83;

/// `ln 2/32` in two parts: the high part has 32 significant bits, so that its product with
/// any `k` of up to 21 bits is exact (Cody and Waite's reduction).
const LN2_32_HI: f64 = 6.931_471_803_691_238e-1 / 32.0;
const LN2_32_LO: f64 = 1.908_214_929_270_587_7e-10 / 32.0;

/// `1.5 2^52`: adding it rounds a double of magnitude below `2^51` to an integer, held in the
/// low bits of the sum (no call to `round`, which the baseline x86-64 has no instruction for).
const ROUND: f64 = 6_755_399_441_055_744.0;

/// Below this the result nears the subnormals, where the scaling by the exponent's bits
/// would not hold; the library's `exp` takes those arguments (the friction's arguments reach
/// there only for a side with no Coulomb friction, far beyond the Stribeck velocity).
const EXP_FLOOR: f64 = -700.0;

/// `e^x` for `x <= 0`, within 2 ulps of the library's `exp` (`exp_neg_is_within_ulps`): with
/// `x = (32 m + j) ln 2/32 + r`, `|r| <= ln 2/64`, `e^x = 2^m 2^(j/32) e^r`, and `e^r` by its
/// Taylor polynomial of degree 6 (the next term is below `3.4e-18`, 0.03 ulp). Positive or NaN
/// arguments, and those below [`EXP_FLOOR`], go to the library.
#[inline(always)]
pub(crate) fn exp_neg(x: f64) -> f64 {
    if !(EXP_FLOOR..=0.0).contains(&x) {
        return x.exp();
    }
    let shifted = x * INV_LN2_32 + ROUND;
    // The low bits of the sum are `k = 32 m + j` in two's complement.
    let k = shifted.to_bits() as i64 as i32;
    let kd = shifted - ROUND;
    let r = (x - kd * LN2_32_HI) - kd * LN2_32_LO;
    let p = 1.0
        + r * (1.0
            + r * (0.5
                + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0 + r * (1.0 / 720.0))))));
    let scale = EXP2_32[(k & 31) as usize];
    // `2^m 2^(j/32)` by adding `m` to the table entry's exponent (no overflow or subnormal:
    // `m` is between -1011 and 0).
    let m = i64::from(k >> 5);
    f64::from_bits((scale.to_bits() as i64 + (m << 52)) as u64) * p
}

/// `2^-55`: below it `tanh z` rounds to `z (1 + z)`.
pub(crate) const TANH_TINY: f64 = 2.775_557_561_562_891_4e-17;

/// `tanh z`, the friction's regularisation, on one exponential: beyond `|z| = 22` it is `+-1`
/// exactly (`2 e^{-44}` is far below half an ulp of 1), which is most evaluations of a
/// sliding joint; below, `(1 - E)/(1 + E)` with `E = e^{-2|z|}` ([`exp_neg`]). Within 3e-16 of
/// the library's `tanh` (absolute: `1 - E` is exact, `E` within 2 ulps of 1) and within 4 ulps
/// (relative) from `|z| = 1/2` on; near 0 the relative error grows as `1e-16/|z|`, an absolute
/// error of the friction torque below `3e-16 F_s`, ten orders of magnitude under what the
/// tolerance resolves. Odd, and exact at 0.
#[inline(always)]
pub(crate) fn tanh(z: f64) -> f64 {
    let a = z.abs();
    let t = if a >= 22.0 {
        1.0
    } else if a < TANH_TINY {
        // Also 0 and -0; NaN goes on to `exp`, which returns it.
        return z * (1.0 + z);
    } else {
        let e = exp_neg(-2.0 * a);
        (1.0 - e) / (1.0 + e)
    };
    t.copysign(z)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every argument's neighbours at the edges of the fast path (0, the floor) and of the
    /// table's intervals near them, and a dense sweep over `[-745, 0]`.
    fn arguments() -> Vec<f64> {
        let mut xs = vec![0.0, -0.0, EXP_FLOOR, -745.0, -1e-300, -1e-17];
        let mut x = -0.0f64;
        for _ in 0..64 {
            x = f64::from_bits(x.to_bits() + 1);
            xs.push(x);
        }
        let mut x = EXP_FLOOR;
        for _ in 0..64 {
            xs.extend([x, f64::from_bits(x.to_bits() - 1)]);
            x = f64::from_bits(x.to_bits() + 1);
        }
        for k in 1..2000 {
            // The edges between the table's intervals, `(k + 1/2) ln 2/32`.
            let edge = -(f64::from(k) + 0.5) * std::f64::consts::LN_2 / 32.0;
            xs.extend([
                edge,
                f64::from_bits(edge.to_bits() + 1),
                f64::from_bits(edge.to_bits() - 1),
            ]);
        }
        for i in 0..400_000 {
            xs.push(-745.0 * f64::from(i) / 400_000.0);
            xs.push(-(10f64.powf(-20.0 + 23.0 * f64::from(i) / 400_000.0)));
        }
        xs
    }

    #[test]
    fn exp_neg_is_within_ulps() {
        let mut worst = 0.0f64;
        for x in arguments() {
            let (ours, libm) = (exp_neg(x), x.exp());
            let ulp = f64::from_bits(libm.to_bits() + 1) - libm;
            let ulps = (ours - libm).abs() / ulp;
            assert!(
                ulps <= 2.0,
                "exp({x:e}): {ours:e} against {libm:e}, {ulps} ulps"
            );
            worst = worst.max(ulps);
        }
        println!("exp_neg: within {worst:.2} ulps of the library");
        assert_eq!(exp_neg(0.0), 1.0);
        assert_eq!(exp_neg(-0.0), 1.0);
        assert!(exp_neg(f64::NAN).is_nan());
        assert_eq!(exp_neg(f64::NEG_INFINITY), 0.0);
        // Positive arguments are the library's.
        assert_eq!(exp_neg(1.5), 1.5f64.exp());
    }

    /// The `tanh` is within 3e-16 of the C library's everywhere, and within 4 ulps of
    /// it from `|z| = 1/2` on, over twenty decades of `|z|` either side of each branch's edge
    /// (2^-55 and 22) and of 1/2, both signs; odd, exact at 0 and at the infinities, NaN for
    /// NaN.
    #[test]
    fn tanh_is_within_ulps_of_the_library() {
        let mut zs = vec![f64::INFINITY, 1.0, 22.0, TANH_TINY];
        for edge in [TANH_TINY, 0.5, 22.0] {
            let mut z = edge;
            for _ in 0..64 {
                zs.extend([
                    z,
                    f64::from_bits(z.to_bits() - 1),
                    f64::from_bits(z.to_bits() + 1),
                ]);
                z = f64::from_bits(z.to_bits() + 1);
            }
        }
        for i in 0..200_000 {
            zs.push(10f64.powf(-20.0 + 22.0 * f64::from(i) / 200_000.0));
        }
        let (mut worst_abs, mut worst_ulps) = (0.0f64, 0.0f64);
        for z in zs {
            let (ours, libm) = (tanh(z), z.tanh());
            assert_eq!(tanh(-z).to_bits(), (-ours).to_bits(), "odd at {z:e}");
            let gap = (ours - libm).abs();
            assert!(gap <= 3e-16, "tanh({z:e}): {ours:e} against {libm:e}");
            worst_abs = worst_abs.max(gap);
            if z >= 0.5 {
                let ulp = f64::from_bits(libm.to_bits() + 1) - libm;
                assert!(gap <= 4.0 * ulp, "tanh({z:e}): {ours:e} against {libm:e}");
                worst_ulps = worst_ulps.max(gap / ulp);
            }
        }
        println!("inlined tanh: within {worst_abs:.1e}, {worst_ulps:.1} ulps from 1/2 on");
        assert_eq!(tanh(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(tanh(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
        assert!(tanh(f64::NAN).is_nan());
    }
}
