//! The matrix exponential of the ZOH discretisation, `exp([[A Ts, B Ts], [0, 0]])`, by scaling
//! and squaring with a diagonal Padé approximant (N. J. Higham, "The scaling and squaring method
//! for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26(4), 2005, algorithm 2.3).
//!
//! Why our own: nalgebra's `exp` picks its Padé degree and its scaling with `powf` and `log2`,
//! which simba takes from the platform's libm with `std` and from the `libm` crate without; one
//! last bit of difference there can pick another degree and so change every coefficient of a
//! filter, and the FMU and the C library would disagree. Here the degree and the scaling are
//! chosen by comparing the 1-norm with constants, the scaling is by exact halvings, and the rest
//! is products, sums and one LU solve with partial pivoting (whose pivot search compares
//! `abs`, exact in either build): IEEE operations, whose results are the same in every build
//! and on every target (Rust does not contract `a * b + c` into a fused multiply-add).
//!
//! The approximant of degree `m` is `r_m(X) = q_m(X)^-1 p_m(X)` with
//! `p_m(X) = sum_j b_j X^j`, `q_m(X) = p_m(-X)`; splitting `p_m` into its odd part `U` and even
//! part `V` gives `p_m = V + U`, `q_m = V - U`. `theta_m` is the largest `||X||_1` for which the
//! backward error of `r_m` is below the unit roundoff `2^-53`; above `theta_13` the matrix is
//! halved `s` times, `r_13` taken, and the result squared `s` times.

use super::AugmentedMatrix;

/// Padé coefficients `b_0 .. b_m` (scaled so that `b_m = 1`; all exact in `f64`).
const PADE_3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const PADE_5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const PADE_7: [f64; 8] = [
    17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
];
const PADE_9: [f64; 10] = [
    17643225600.0,
    8821612800.0,
    2075673600.0,
    302702400.0,
    30270240.0,
    2162160.0,
    110880.0,
    3960.0,
    90.0,
    1.0,
];
const PADE_13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

/// `(theta_m, b)` of the degrees 3, 5, 7 and 9 (Higham 2005, table 2.3).
const LOW_DEGREES: [(f64, &[f64]); 4] = [
    (1.495585217958292e-2, &PADE_3),
    (2.53939833006323e-1, &PADE_5),
    (9.504178996162932e-1, &PADE_7),
    (2.097847961257068e0, &PADE_9),
];
/// `theta_13`.
const THETA_13: f64 = 5.371920351148152;

/// `||X||_1`, the largest column sum of magnitudes (summed in row order).
fn one_norm(x: &AugmentedMatrix) -> f64 {
    x.column_iter()
        .map(|col| col.iter().fold(0.0, |s, v| s + v.abs()))
        .fold(0.0, f64::max)
}

/// `(U, V)` of a degree below 13: `U = X sum_k b_{2k+1} X^{2k}`, `V = sum_k b_{2k} X^{2k}`.
fn pade_low(x: &AugmentedMatrix, b: &[f64]) -> (AugmentedMatrix, AugmentedMatrix) {
    let x2 = x * x;
    let mut power = AugmentedMatrix::identity();
    let mut odd = AugmentedMatrix::zeros();
    let mut even = AugmentedMatrix::zeros();
    let pairs = b.len() / 2;
    for k in 0..pairs {
        even += power * b[2 * k];
        odd += power * b[2 * k + 1];
        if k + 1 < pairs {
            power *= x2;
        }
    }
    (x * odd, even)
}

/// `(U, V)` of degree 13, with the powers `X^2`, `X^4`, `X^6` only (Higham's evaluation).
fn pade_13(x: &AugmentedMatrix) -> (AugmentedMatrix, AugmentedMatrix) {
    let b = &PADE_13;
    let id = AugmentedMatrix::identity();
    let x2 = x * x;
    let x4 = x2 * x2;
    let x6 = x4 * x2;
    let u = x
        * (x6 * (x6 * b[13] + x4 * b[11] + x2 * b[9])
            + x6 * b[7]
            + x4 * b[5]
            + x2 * b[3]
            + id * b[1]);
    let v =
        x6 * (x6 * b[12] + x4 * b[10] + x2 * b[8]) + x6 * b[6] + x4 * b[4] + x2 * b[2] + id * b[0];
    (u, v)
}

/// `r = (V - U)^-1 (V + U)`; `None` when `V - U` is singular (which the degrees' bounds rule
/// out for a finite matrix) .
fn solve((u, v): (AugmentedMatrix, AugmentedMatrix)) -> Option<AugmentedMatrix> {
    (v - u).lu().solve(&(v + u))
}

/// `exp(X)`; `None` when `X` has a non-finite norm or the Padé denominator is singular.
pub(super) fn expm(x: &AugmentedMatrix) -> Option<AugmentedMatrix> {
    let mut norm = one_norm(x);
    if !norm.is_finite() {
        return None;
    }
    if let Some(&(_, b)) = LOW_DEGREES.iter().find(|(theta, _)| norm <= *theta) {
        return solve(pade_low(x, b));
    }
    // The smallest s with ||X||_1 / 2^s <= theta_13, by halvings, which are exact.
    let (mut halvings, mut scale) = (0u32, 1.0);
    while norm > THETA_13 {
        norm *= 0.5;
        scale *= 0.5;
        halvings += 1;
    }
    let mut r = solve(pade_13(&(x * scale)))?;
    for _ in 0..halvings {
        r = r * r;
    }
    Some(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2x2 block with known exponential: `[[a, w], [-w, a]]` gives
    /// `e^a [[cos w, sin w], [-sin w, cos w]]`.
    fn rotation(a: f64, w: f64) -> AugmentedMatrix {
        let mut x = AugmentedMatrix::zeros();
        x[(0, 0)] = a;
        x[(0, 1)] = w;
        x[(1, 0)] = -w;
        x[(1, 1)] = a;
        x
    }

    #[test]
    fn every_degree_and_the_scaling_match_the_closed_form() {
        // Norms |a| + |w| in each degree's band, and far above theta_13 (scaled 2^7 times).
        for (a, w) in [
            (-0.004, 0.007),
            (-0.1, 0.12),
            (-0.3, 0.5),
            (-0.9, 1.1),
            (-2.0, 3.0),
            (-60.0, 700.0),
        ] {
            let e = expm(&rotation(a, w)).unwrap();
            let (c, s, g) = (w.cos(), w.sin(), a.exp());
            let want = [[g * c, g * s], [-g * s, g * c]];
            for i in 0..2 {
                for j in 0..2 {
                    let err = (e[(i, j)] - want[i][j]).abs();
                    assert!(err <= 1e-13 * g.max(1e-300) * 50.0, "{a} {w}: {err}");
                }
            }
            // The untouched dimensions stay the identity.
            for i in 2..5 {
                assert_eq!(e[(i, i)], 1.0);
            }
        }
    }

    #[test]
    fn zoh_of_an_integrator_chain_is_exact() {
        // x' = [[0, 1], [0, 0]] x + [0, 1] u at Ts = 1e-3: A_d = [[1, Ts], [0, 1]],
        // B_d = [Ts^2/2, Ts]; the approximant is exact for a nilpotent matrix.
        let ts = 1e-3;
        let mut x = AugmentedMatrix::zeros();
        x[(0, 1)] = ts;
        x[(1, 4)] = ts;
        let e = expm(&x).unwrap();
        assert_eq!(e[(0, 1)], ts);
        assert!((e[(0, 4)] - ts * ts / 2.0).abs() < 1e-22);
        assert_eq!(e[(1, 4)], ts);
        assert_eq!(e[(0, 0)], 1.0);
    }

    #[test]
    fn refuses_what_has_no_finite_norm() {
        let mut x = AugmentedMatrix::zeros();
        x[(0, 0)] = f64::MAX;
        x[(1, 0)] = f64::MAX;
        assert_eq!(expm(&x), None);
        assert_eq!(
            expm(&AugmentedMatrix::zeros()),
            Some(AugmentedMatrix::identity())
        );
    }
}
