//! Rational transfer functions, their canonical state-space realisations and their discretisation.
//!
//! Every filter of the controller is built here, in one way: a transfer function in `s` is
//! realised in controllable (or observable) canonical form and then discretised, by zero-order
//! hold through the matrix exponential of the augmented matrix `[[A, B], [0, 0]]`, or by Tustin's
//! bilinear map with optional prewarping. Because the controller retunes its filters between two
//! sample instants, everything here is fixed-size: polynomials are arrays of `MAX_ORDER + 1`
//! coefficients and matrices are nalgebra `SMatrix` of dimension [`MAX_ORDER`], so that building,
//! rebuilding and stepping a filter never touch the heap. A filter of order `n < MAX_ORDER` uses
//! the leading `n` states; the trailing rows and columns of its matrices are zero and its unused
//! states stay zero forever.
//!
//! A filter whose coefficients change while it runs hands over to its successor through
//! [`DiscreteFilter::reseat_from`], which keeps the output continuous and carries the memory of
//! past inputs over; the controller's retuning is built on it.
//!
//! The core of this module is `no_std` and allocation-free. Its discretisation calls no
//! transcendental function but the prewarped map's `tan`, the `libm` crate's in every build,
//! and takes the matrix exponential from `expm`, written over exact IEEE operations, so that
//! a filter has the same coefficients whichever features the crate is built with. The
//! frequency responses (`eval`, `freq_response`, `eval_z`) are design-time and come with the
//! `std` feature.
//!
//! Polynomials are stored in **ascending** powers: coefficient `i` multiplies `s^i` (or `z^-i` for
//! the discrete coefficients of [`DiscreteFilter::coefficients`], which is the usual signal
//! processing order `b0 + b1 z^-1 + ...`).

mod expm;
#[cfg(feature = "std")]
mod response;

use nalgebra::{RowSVector, SMatrix, SVector};
use thiserror::Error;

/// Largest filter order. The largest filter of the controller is third order (the FSPAC
/// equivalent Q filter `Q_i - A Q_o P_M` and its observer `G_y`); one more leaves room.
pub const MAX_ORDER: usize = 4;

/// Magnitude below which a state value of a [`DiscreteFilter`] is set to 0 after each tick.
///
/// A response dying out decays geometrically through the subnormal numbers and can settle on
/// them (a stable `A` times the smallest subnormals rounds back to subnormals): x86 takes
/// about a hundred times as long for an operation on one, and a rigid loop at rest went 2 to
/// 3 times as slow from about 245 s on. `1e-150` is far below any signal a controller
/// resolves and keeps the products of the update normal (`sqrt(f64::MIN_POSITIVE)` is
/// `1.5e-154`).
pub const FLUSH_BELOW: f64 = 1e-150;

/// Number of coefficients of a polynomial of degree at most [`MAX_ORDER`].
pub const MAX_COEFFS: usize = MAX_ORDER + 1;

/// Dimension of the augmented matrix `[[A, B], [0, 0]]` of the ZOH discretisation.
const AUGMENTED: usize = MAX_ORDER + 1;

/// State matrix of a filter (the leading `order x order` block is used).
pub type StateMatrix = SMatrix<f64, MAX_ORDER, MAX_ORDER>;
/// State or input vector of a filter.
pub type StateVector = SVector<f64, MAX_ORDER>;
/// Output row of a filter.
pub type OutputRow = RowSVector<f64, MAX_ORDER>;

type AugmentedMatrix = SMatrix<f64, AUGMENTED, AUGMENTED>;

/// Why a transfer function or a discretisation was refused.
#[derive(Debug, Error, Clone, Copy, PartialEq)]
pub enum LtiError {
    /// A polynomial of degree above [`MAX_ORDER`] was asked for.
    #[error("order {order} exceeds the maximum filter order {max}", max = MAX_ORDER)]
    OrderTooHigh {
        /// The degree that was asked for.
        order: usize,
    },
    /// Every coefficient of the denominator is zero.
    #[error("the denominator polynomial is zero")]
    ZeroDenominator,
    /// The numerator has a higher degree than the denominator.
    #[error("improper transfer function: numerator degree {num} exceeds denominator degree {den}")]
    Improper {
        /// Numerator degree.
        num: usize,
        /// Denominator degree.
        den: usize,
    },
    /// A coefficient is NaN or infinite.
    #[error("coefficient {index} of the {part} is not finite ({value})")]
    NonFiniteCoefficient {
        /// `"numerator"` or `"denominator"`.
        part: &'static str,
        /// Ascending power of the coefficient.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The sample period is not a positive finite number.
    #[error("sample period {0} s must be positive and finite")]
    BadSamplePeriod(f64),
    /// The prewarping frequency is outside `(0, pi/Ts)`.
    #[error("prewarping frequency {w} rad/s must lie in (0, pi/Ts = {max} rad/s)")]
    BadPrewarp {
        /// The frequency asked for, rad/s.
        w: f64,
        /// The Nyquist frequency `pi/Ts`, rad/s.
        max: f64,
    },
    /// `I - A/k` is singular: a pole sits exactly where Tustin's map sends `z` to infinity.
    #[error("Tustin's map is undefined: the filter has a pole at s = {k}")]
    TustinSingular {
        /// The map constant `k` (`2/Ts` without prewarping).
        k: f64,
    },
    /// The discretisation overflowed (time constants far too small or large for the sample period).
    #[error("the discretised {0} is not finite")]
    NonFiniteResult(&'static str),
}

/// Continuous-time transfer function `N(s)/D(s)` of order at most [`MAX_ORDER`], stored in
/// ascending powers of `s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransferFunction {
    num: [f64; MAX_COEFFS],
    den: [f64; MAX_COEFFS],
    order: usize,
}

/// Degree of a polynomial in ascending powers (exact zeros at the top are not counted);
/// `None` for the zero polynomial.
fn degree(p: &[f64]) -> Option<usize> {
    p.iter().rposition(|&c| c != 0.0)
}

/// Product of two polynomials in ascending powers, refused above [`MAX_ORDER`].
fn poly_mul(a: &[f64; MAX_COEFFS], b: &[f64; MAX_COEFFS]) -> Result<[f64; MAX_COEFFS], LtiError> {
    let (Some(da), Some(db)) = (degree(a), degree(b)) else {
        return Ok([0.0; MAX_COEFFS]);
    };
    if da + db > MAX_ORDER {
        return Err(LtiError::OrderTooHigh { order: da + db });
    }
    let mut out = [0.0; MAX_COEFFS];
    for (i, &ai) in a.iter().enumerate().take(da + 1) {
        for (j, &bj) in b.iter().enumerate().take(db + 1) {
            out[i + j] += ai * bj;
        }
    }
    Ok(out)
}

impl TransferFunction {
    /// `num(s)/den(s)` from coefficients in ascending powers of `s` (`[c0, c1, ...]` is
    /// `c0 + c1 s + ...`). Exact zeros above the leading coefficient are ignored; the order is the
    /// degree of the denominator and the numerator may not exceed it (proper filters only).
    pub fn new(num: &[f64], den: &[f64]) -> Result<Self, LtiError> {
        for (part, p) in [("numerator", num), ("denominator", den)] {
            if let Some((index, &value)) = p.iter().enumerate().find(|(_, c)| !c.is_finite()) {
                return Err(LtiError::NonFiniteCoefficient { part, index, value });
            }
        }
        let dd = degree(den).ok_or(LtiError::ZeroDenominator)?;
        if dd > MAX_ORDER {
            return Err(LtiError::OrderTooHigh { order: dd });
        }
        let dn = degree(num).unwrap_or(0);
        if dn > dd {
            return Err(LtiError::Improper { num: dn, den: dd });
        }
        let mut tf = TransferFunction {
            num: [0.0; MAX_COEFFS],
            den: [0.0; MAX_COEFFS],
            order: dd,
        };
        for (i, &c) in num.iter().enumerate().take(dn + 1) {
            tf.num[i] = c;
        }
        tf.den[..=dd].copy_from_slice(&den[..=dd]);
        Ok(tf)
    }

    /// The constant gain `k` (order 0).
    pub fn gain(k: f64) -> Result<Self, LtiError> {
        Self::new(&[k], &[1.0])
    }

    /// The first-order lag `1/(tau s + 1)`.
    pub fn lag(tau: f64) -> Result<Self, LtiError> {
        Self::new(&[1.0], &[1.0, tau])
    }

    /// Numerator coefficients, ascending powers, `order + 1` of them.
    pub fn num(&self) -> &[f64] {
        &self.num[..=self.order]
    }

    /// Denominator coefficients, ascending powers, `order + 1` of them.
    pub fn den(&self) -> &[f64] {
        &self.den[..=self.order]
    }

    /// Degree of the denominator.
    pub fn order(&self) -> usize {
        self.order
    }

    /// `true` when the numerator degree is below the denominator degree (no direct feedthrough).
    pub fn is_strictly_proper(&self) -> bool {
        self.num[self.order] == 0.0
    }

    /// Series connection `self * other` (no cancellation: the orders add).
    pub fn mul(&self, other: &Self) -> Result<Self, LtiError> {
        let num = poly_mul(&self.num, &other.num)?;
        let den = poly_mul(&self.den, &other.den)?;
        Self::new(&num, &den)
    }

    /// `self * p(s)` for a polynomial `p` in ascending powers (the result must stay proper): how
    /// an observer `Q(s) (J_n s + B_n)` is formed from an improper nominal inverse model.
    pub fn mul_poly(&self, p: &[f64]) -> Result<Self, LtiError> {
        if let Some((index, &value)) = p.iter().enumerate().find(|(_, c)| !c.is_finite()) {
            return Err(LtiError::NonFiniteCoefficient {
                part: "numerator",
                index,
                value,
            });
        }
        let Some(dp) = degree(p) else {
            return Self::new(&[0.0], &self.den);
        };
        if dp > MAX_ORDER {
            return Err(LtiError::OrderTooHigh { order: dp });
        }
        let mut factor = [0.0; MAX_COEFFS];
        factor[..=dp].copy_from_slice(&p[..=dp]);
        let num = poly_mul(&self.num, &factor)?;
        Self::new(&num, &self.den)
    }

    /// Parallel connection `self + other` over the common denominator `D1 D2` (no cancellation:
    /// the orders add, so a retuned filter keeps its order whatever the parameter values).
    pub fn add(&self, other: &Self) -> Result<Self, LtiError> {
        let n1 = poly_mul(&self.num, &other.den)?;
        let n2 = poly_mul(&other.num, &self.den)?;
        let den = poly_mul(&self.den, &other.den)?;
        let mut num = [0.0; MAX_COEFFS];
        for (i, c) in num.iter_mut().enumerate() {
            *c = n1[i] + n2[i];
        }
        Self::new(&num, &den)
    }

    /// `self - other`, see [`TransferFunction::add`].
    pub fn sub(&self, other: &Self) -> Result<Self, LtiError> {
        self.add(&other.scale(-1.0))
    }

    /// `k * self`.
    pub fn scale(&self, k: f64) -> Self {
        let mut out = *self;
        for c in out.num.iter_mut() {
            *c *= k;
        }
        out
    }

    /// `H(0) = N(0)/D(0)` (infinite when the filter integrates).
    pub fn dc_gain(&self) -> f64 {
        self.num[0] / self.den[0]
    }
}

/// Which canonical form [`StateSpace::realise`] builds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CanonicalForm {
    /// Companion `A` with the denominator in its last row, `B = e_n`, the numerator in `C`.
    Controllable,
    /// The transpose (dual) of the controllable form: numerator in `B`, `C = e_n^T`.
    Observable,
}

/// Continuous-time state-space model `x' = A x + B u`, `y = C x + D u` of order at most
/// [`MAX_ORDER`]; only the leading `order` states are used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateSpace {
    /// State matrix.
    pub a: StateMatrix,
    /// Input vector.
    pub b: StateVector,
    /// Output row.
    pub c: OutputRow,
    /// Direct feedthrough.
    pub d: f64,
    /// Number of states used.
    pub order: usize,
}

impl StateSpace {
    /// Canonical realisation of `H(s) = N(s)/D(s)` of order `n`. With the denominator made monic,
    /// `D(s) = s^n + a_{n-1} s^{n-1} + ... + a_0` and `N(s) = b_n s^n + ... + b_0`, the direct
    /// term is `D = b_n` and the strictly proper rest `N(s) - b_n D(s)` has coefficients
    /// `c_i = b_i - b_n a_i`. Controllable form: `A` has ones on its superdiagonal and
    /// `[-a_0 .. -a_{n-1}]` as its last row, `B = e_n`, `C = [c_0 .. c_{n-1}]`, so that
    /// `C (sI - A)^-1 B = (c_0 + ... + c_{n-1} s^{n-1})/D(s)`. The observable form is its
    /// transpose.
    pub fn realise(tf: &TransferFunction, form: CanonicalForm) -> Self {
        let n = tf.order;
        let lead = tf.den[n];
        let d = tf.num[n] / lead;
        let mut ss = StateSpace {
            a: StateMatrix::zeros(),
            b: StateVector::zeros(),
            c: OutputRow::zeros(),
            d,
            order: n,
        };
        if n == 0 {
            return ss;
        }
        for i in 0..n - 1 {
            ss.a[(i, i + 1)] = 1.0;
        }
        for i in 0..n {
            ss.a[(n - 1, i)] = -tf.den[i] / lead;
            ss.c[i] = tf.num[i] / lead - d * tf.den[i] / lead;
        }
        ss.b[n - 1] = 1.0;
        match form {
            CanonicalForm::Controllable => ss,
            CanonicalForm::Observable => StateSpace {
                a: ss.a.transpose(),
                b: ss.c.transpose(),
                c: ss.b.transpose(),
                d,
                order: n,
            },
        }
    }
}

/// How a continuous filter is discretised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Discretisation {
    /// Zero-order hold: exact for an input held constant over each sample period.
    Zoh,
    /// Tustin's bilinear map `s = k (z - 1)/(z + 1)`, `k = 2/Ts`, or with prewarping at
    /// `w0` rad/s `k = w0/tan(w0 Ts/2)`, so that `H_d(e^{j w0 Ts}) = H(j w0)`.
    Tustin {
        /// Prewarping frequency in rad/s, `None` for the plain map.
        prewarp: Option<f64>,
    },
}

/// Discrete transfer function coefficients in ascending powers of `z^-1`:
/// `H(z) = (num[0] + num[1] z^-1 + ...)/(den[0] + den[1] z^-1 + ...)` with `den[0] = 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZCoefficients {
    num: [f64; MAX_COEFFS],
    den: [f64; MAX_COEFFS],
    order: usize,
}

impl ZCoefficients {
    /// Numerator, `order + 1` coefficients of `z^0, z^-1, ...`.
    pub fn num(&self) -> &[f64] {
        &self.num[..=self.order]
    }

    /// Denominator, `order + 1` coefficients of `z^0, z^-1, ...`, the first one 1.
    pub fn den(&self) -> &[f64] {
        &self.den[..=self.order]
    }
}

/// A discrete state-space filter with its state: `y_k = C x_k + D u_k`,
/// `x_{k+1} = A x_k + B u_k`, at sample period `ts`.
///
/// The real-time operations ([`output`](Self::output), [`advance`](Self::advance),
/// [`step`](Self::step), [`seat_steady`](Self::seat_steady), [`reseat_from`](Self::reseat_from)) are
/// plain fixed-size arithmetic and never allocate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteFilter {
    a: StateMatrix,
    b: StateVector,
    c: OutputRow,
    d: f64,
    order: usize,
    ts: f64,
    /// `(I - A)^-1` (on the used block) and `(I - A)^-1 B`, the steady state per unit of
    /// constant input; `None` with a pole at `z = 1`.
    resolvent: Option<(StateMatrix, StateVector)>,
    x: StateVector,
}

fn check_ts(ts: f64) -> Result<(), LtiError> {
    if ts.is_finite() && ts > 0.0 {
        Ok(())
    } else {
        Err(LtiError::BadSamplePeriod(ts))
    }
}

/// `I - A` on the leading `n x n` block and identity elsewhere, so that the unused states (whose
/// rows of `A` are those of the identity) do not make it singular.
fn i_minus_a(a: &StateMatrix, n: usize) -> StateMatrix {
    let mut m = StateMatrix::identity();
    for i in 0..n {
        for j in 0..n {
            m[(i, j)] -= a[(i, j)];
        }
    }
    m
}

/// Characteristic polynomial `det(zI - M) = z^n + p_1 z^{n-1} + ... + p_n` of the leading
/// `n x n` block by the Faddeev-LeVerrier recursion `M_k = M M_{k-1} + p_{k-1} I`,
/// `p_k = -tr(M M_k)/k`; returned as `[1, p_1, .., p_n]` (ascending powers of `z^-1`).
fn charpoly(m: &StateMatrix, n: usize) -> [f64; MAX_COEFFS] {
    let mut p = [0.0; MAX_COEFFS];
    p[0] = 1.0;
    let mut mk = StateMatrix::zeros();
    let mut block = StateMatrix::zeros();
    for i in 0..n {
        for j in 0..n {
            block[(i, j)] = m[(i, j)];
        }
    }
    let mut ident = StateMatrix::zeros();
    for i in 0..n {
        ident[(i, i)] = 1.0;
    }
    for k in 1..=n {
        mk = block * mk + ident * p[k - 1];
        p[k] = -(block * mk).trace() / k as f64;
    }
    p
}

impl DiscreteFilter {
    /// Discretises a state-space model at sample period `ts`.
    ///
    /// ZOH: `exp([[A, B], [0, 0]] Ts) = [[A_d, B_d], [0, 1]]`, `C_d = C`, `D_d = D`.
    /// Tustin with `alpha = 1/k` (`k` see [`Discretisation::Tustin`]) and `M = (I - alpha A)^-1`:
    /// `A_d = M (I + alpha A)`, `B_d = 2 alpha M B`, `C_d = C M`, `D_d = D + alpha C M B`, whose
    /// transfer function is exactly `H(k (z - 1)/(z + 1))`.
    pub fn discretise(ss: &StateSpace, method: Discretisation, ts: f64) -> Result<Self, LtiError> {
        check_ts(ts)?;
        let n = ss.order;
        let (a, b, c, d) = match method {
            Discretisation::Zoh => {
                let mut aug = AugmentedMatrix::zeros();
                for i in 0..n {
                    for j in 0..n {
                        aug[(i, j)] = ss.a[(i, j)] * ts;
                    }
                    aug[(i, MAX_ORDER)] = ss.b[i] * ts;
                }
                if aug.iter().any(|v| !v.is_finite()) {
                    return Err(LtiError::NonFiniteResult("state matrix"));
                }
                let e = expm::expm(&aug).ok_or(LtiError::NonFiniteResult("matrix exponential"))?;
                let mut a = StateMatrix::identity();
                let mut b = StateVector::zeros();
                for i in 0..n {
                    for j in 0..n {
                        a[(i, j)] = e[(i, j)];
                    }
                    b[i] = e[(i, MAX_ORDER)];
                }
                (a, b, ss.c, ss.d)
            }
            Discretisation::Tustin { prewarp } => {
                let k = match prewarp {
                    None => 2.0 / ts,
                    Some(w) => {
                        let max = core::f64::consts::PI / ts;
                        if !(w.is_finite() && w > 0.0 && w < max) {
                            return Err(LtiError::BadPrewarp { w, max });
                        }
                        w / libm::tan(w * ts / 2.0)
                    }
                };
                let alpha = 1.0 / k;
                let mut ima = StateMatrix::identity();
                let mut ipa = StateMatrix::identity();
                for i in 0..n {
                    for j in 0..n {
                        ima[(i, j)] -= alpha * ss.a[(i, j)];
                        ipa[(i, j)] += alpha * ss.a[(i, j)];
                    }
                }
                let m = ima.try_inverse().ok_or(LtiError::TustinSingular { k })?;
                let a = m * ipa;
                let mb = m * ss.b;
                let c = ss.c * m;
                let d = ss.d + alpha * (ss.c * mb)[0];
                (a, mb * (2.0 * alpha), c, d)
            }
        };
        if a.iter()
            .chain(b.iter())
            .chain(c.iter())
            .any(|v| !v.is_finite())
            || !d.is_finite()
        {
            return Err(LtiError::NonFiniteResult("filter"));
        }
        let resolvent = i_minus_a(&a, n)
            .try_inverse()
            .map(|m| (m, m * b))
            .filter(|(m, g)| m.iter().chain(g.iter()).all(|v| v.is_finite()));
        Ok(DiscreteFilter {
            a,
            b,
            c,
            d,
            order: n,
            ts,
            resolvent,
            x: StateVector::zeros(),
        })
    }

    /// Realises `tf` in controllable canonical form and discretises it (the controller's path).
    pub fn from_tf(
        tf: &TransferFunction,
        method: Discretisation,
        ts: f64,
    ) -> Result<Self, LtiError> {
        Self::discretise(
            &StateSpace::realise(tf, CanonicalForm::Controllable),
            method,
            ts,
        )
    }

    /// State matrix `A_d`.
    pub fn a(&self) -> &StateMatrix {
        &self.a
    }

    /// Input vector `B_d`.
    pub fn b(&self) -> &StateVector {
        &self.b
    }

    /// Output row `C_d`.
    pub fn c(&self) -> &OutputRow {
        &self.c
    }

    /// Direct feedthrough `D_d`.
    pub fn d(&self) -> f64 {
        self.d
    }

    /// Number of states used.
    pub fn order(&self) -> usize {
        self.order
    }

    /// Sample period, s.
    pub fn ts(&self) -> f64 {
        self.ts
    }

    /// Current state `x_k`.
    pub fn state(&self) -> &StateVector {
        &self.x
    }

    /// Overwrites the state (the trailing unused entries must be zero for the filter to be
    /// meaningful; they never influence the output).
    pub fn set_state(&mut self, x: &StateVector) {
        self.x = *x;
    }

    /// `y_k = C x_k + D u_k` without moving the state.
    #[inline]
    pub fn output(&self, u: f64) -> f64 {
        (self.c * self.x)[0] + self.d * u
    }

    /// `x_{k+1} = A x_k + B u_k`, each value below [`FLUSH_BELOW`] in magnitude set to 0.
    #[inline]
    pub fn advance(&mut self, u: f64) {
        self.x =
            (self.a * self.x + self.b * u).map(|v| if v.abs() < FLUSH_BELOW { 0.0 } else { v });
    }

    /// One tick: returns `y_k` and advances the state with `u_k`.
    #[inline]
    pub fn step(&mut self, u: f64) -> f64 {
        let y = self.output(u);
        self.advance(u);
        y
    }

    /// `true` when the filter has a steady state for a constant input (no pole at `z = 1`).
    pub fn has_steady_state(&self) -> bool {
        self.resolvent.is_some()
    }

    /// Steady state `(I - A)^-1 B u` for the constant input `u`; `None` with a pole at `z = 1`.
    pub fn steady_state(&self, u: f64) -> Option<StateVector> {
        self.resolvent.map(|(_, g)| g * u)
    }

    /// Puts the filter in the steady state of the constant input `u` (so that its output is
    /// `H(1) u` and stays there while `u` does). A filter without a steady state is zeroed.
    pub fn seat_steady(&mut self, u: f64) {
        self.x = self.steady_state(u).unwrap_or_else(StateVector::zeros);
    }

    /// The quadratic through the last three inputs `[u_k, u_{k-1}, u_{k-2}]`, extrapolated one
    /// tick: `u_{k+1} = 3 u_k - 3 u_{k-1} + u_{k-2}`.
    pub fn extrapolate(history: &[f64; 3]) -> f64 {
        3.0 * history[0] - 3.0 * history[1] + history[2]
    }

    /// The state `x_{k+1}` of the forced response to the quadratic input through the last three
    /// inputs `history = [u_k, u_{k-1}, u_{k-2}]`: with `u_j = a + b j + c j^2` (`j = 0` at
    /// `u_k`) the forced state is `x_j = X0 + X1 j + X2 j^2` with, `M = (I - A)^-1`, `g = M B`,
    /// `X2 = g c`, `X1 = g b - 2 M X2`, `X0 = g a - M (X1 + X2)`, and `x_{k+1} = X0 + X1 + X2`.
    /// For a constant history this is the steady state. `None` with a pole at `z = 1`.
    pub fn forced_state(&self, history: &[f64; 3]) -> Option<StateVector> {
        let (m, g) = self.resolvent?;
        let [u0, u1, u2] = *history;
        let a = u0;
        let b = (3.0 * u0 - 4.0 * u1 + u2) / 2.0;
        let c = (u0 - 2.0 * u1 + u2) / 2.0;
        let x2 = g * c;
        let x1 = g * b - m * x2 * 2.0;
        let x0 = g * a - m * (x1 + x2);
        Some(x0 + x1 + x2)
    }

    /// Re-seats this (new) filter to take over from `old`, a filter with other coefficients that
    /// has been running on the same input, whose last three inputs were
    /// `history = [u_k, u_{k-1}, u_{k-2}]`, so that the output continues from its current value
    /// and the memory of past inputs carries over.
    ///
    /// Each filter's state is split into the forced state of the quadratic input trajectory
    /// through `history` ([`forced_state`](Self::forced_state); it carries the input's level,
    /// slope and curvature, so that a differentiating filter such as the feedforward does not see
    /// the input's next increment as a step) and a transient `t_old = x_old - x_f,old`, whose free
    /// output `C_old A_old^i t_old` is the memory of earlier inputs. The new state is
    /// `x = x_f + t`, where `t` makes the output for the extrapolated next input `u_p`
    /// ([`extrapolate`](Self::extrapolate)) equal to the old filter's exactly, and otherwise
    /// reproduces the old memory as closely as possible over the infinite horizon: it minimises
    /// `sum_i (C A^i t - C_old A_old^i t_old)^2` subject to that constraint. With the Gramian
    /// `W = sum_i (A^i)^T C^T C A^i` and the cross Gramian `X = sum_i (A^i)^T C^T C_old A_old^i`
    /// (both summed by doubling, `S <- S + M^T S N`, `M <- M^2`, `N <- N^2`), the solution is
    /// `t = W^-1 (X t_old + C^T l)` with the multiplier `l` that meets the constraint (`W` is
    /// regularised by `1e-12 tr(W)` for modes the output does not see).
    ///
    /// At the next tick the output then differs from the old filter's only by
    /// `(D - D_old)(u_{k+1} - u_p)`, a third difference of the input (nothing for a strictly
    /// proper filter); afterwards the new dynamics act on the new inputs. Without a steady state
    /// (a pole at `z = 1`) or with a Gramian that does not converge (an unstable filter), the
    /// filter falls back to the smallest state change along `C^T` that keeps the output.
    pub fn reseat_from(&mut self, old: &DiscreteFilter, history: &[f64; 3]) {
        let u_p = Self::extrapolate(history);
        let y_old = old.output(u_p);
        let n = self.order;
        if n == 0 {
            return;
        }
        if let (Some(ss_new), Some(ss_old)) =
            (self.forced_state(history), old.forced_state(history))
        {
            let t_old = old.x - ss_old;
            let q = self.c.transpose() * self.c;
            let cross = self.c.transpose() * old.c;
            let (mut w, mut x) = (q, cross);
            // Powers of the used blocks only (the identity rows of unused states never decay).
            let used = |a: &StateMatrix, n: usize| {
                StateMatrix::from_fn(|i, j| if i < n && j < n { a[(i, j)] } else { 0.0 })
            };
            let (mut m_new, mut m_old) = (used(&self.a, n), used(&old.a, old.order));
            for _ in 0..40 {
                w += m_new.transpose() * w * m_new;
                x += m_new.transpose() * x * m_old;
                m_new = m_new * m_new;
                m_old = m_old * m_old;
                if m_new.amax() < 1e-18 && m_old.amax() < 1e-18 {
                    break;
                }
            }
            let converged = m_new.amax() < 1e-9 && m_old.amax() < 1e-9;
            let mut reg = w;
            let eps = 1e-12 * w.trace();
            for i in 0..MAX_ORDER {
                // Unused states: keep the system regular; their rows are zero anyway.
                reg[(i, i)] += if i < n { eps } else { 1.0 };
            }
            if let (true, Some(w_inv)) = (converged && eps > 0.0, reg.try_inverse()) {
                let free = w_inv * (x * t_old);
                let dir = w_inv * self.c.transpose();
                let c_dir = (self.c * dir)[0];
                let target = y_old - (self.c * ss_new)[0] - self.d * u_p;
                if c_dir > 0.0 && c_dir.is_finite() {
                    let l = (target - (self.c * free)[0]) / c_dir;
                    let t = free + dir * l;
                    if t.iter().all(|v| v.is_finite()) {
                        self.x = ss_new + t;
                        return;
                    }
                }
            }
            self.x = ss_new;
        } else {
            self.x = StateVector::zeros();
        }
        let cc = (self.c * self.c.transpose())[0];
        if cc > 0.0 {
            let miss = y_old - self.output(u_p);
            self.x += self.c.transpose() * (miss / cc);
        }
    }

    /// `true` when both filters have bit-identical coefficients (the state is not compared).
    pub fn same_coefficients(&self, other: &Self) -> bool {
        self.order == other.order
            && self.ts.to_bits() == other.ts.to_bits()
            && self.d.to_bits() == other.d.to_bits()
            && self
                .a
                .iter()
                .chain(self.b.iter())
                .chain(self.c.iter())
                .zip(other.a.iter().chain(other.b.iter()).chain(other.c.iter()))
                .all(|(x, y)| x.to_bits() == y.to_bits())
    }

    /// DC gain `H(z = 1) = C (I - A)^-1 B + D` (infinite with a pole at `z = 1`).
    pub fn dc_gain(&self) -> f64 {
        match self.resolvent {
            Some((_, g)) => (self.c * g)[0] + self.d,
            None => f64::INFINITY,
        }
    }

    /// Transfer function coefficients in `z^-1`. The denominator is `det(zI - A)`; the numerator
    /// follows from `det(zI - A + B C) = det(zI - A) (1 + C (zI - A)^-1 B)`, i.e.
    /// `N(z) = det(zI - A + B C) + (D - 1) det(zI - A)`.
    pub fn coefficients(&self) -> ZCoefficients {
        let n = self.order;
        let den = charpoly(&self.a, n);
        let closed = charpoly(&(self.a - self.b * self.c), n);
        let mut num = [0.0; MAX_COEFFS];
        for i in 0..=n {
            num[i] = closed[i] + (self.d - 1.0) * den[i];
        }
        ZCoefficients { num, den, order: n }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(feature = "std")]
    use nalgebra::Complex;
    use std::f64::consts::PI;

    const TS: f64 = 1e-3;
    const JN: f64 = 0.00892;
    const BN: f64 = 0.0625;

    fn tau_q() -> f64 {
        1.0 / (2.0 * PI * 3.0)
    }
    fn tau_l() -> f64 {
        1.0 / (2.0 * PI * 0.7)
    }
    fn tau_u() -> f64 {
        1.0 / (2.0 * PI * 0.5)
    }

    fn q_imp() -> TransferFunction {
        let lead = TransferFunction::new(&[1.0, -tau_u()], &[1.0, tau_l()]).unwrap();
        lead.mul(&TransferFunction::lag(tau_q()).unwrap()).unwrap()
    }

    fn q_conv() -> TransferFunction {
        TransferFunction::lag(tau_q()).unwrap()
    }

    fn g_y(q: &TransferFunction) -> TransferFunction {
        q.mul_poly(&[BN, JN]).unwrap()
    }

    fn feedforward() -> TransferFunction {
        let tau_f = 1.0 / (2.0 * PI * 50.0);
        TransferFunction::new(&[0.0, BN, JN], &[1.0, 2.0 * tau_f, tau_f * tau_f]).unwrap()
    }

    fn assert_coeffs(got: &[f64], want: &[f64]) {
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-9, "{got:?} vs {want:?}");
        }
    }

    #[test]
    fn test_vectors_of_the_specification() {
        let zoh = Discretisation::Zoh;
        let tustin = Discretisation::Tustin { prewarp: None };
        let q = DiscreteFilter::from_tf(&q_imp(), zoh, TS)
            .unwrap()
            .coefficients();
        assert_coeffs(q.num(), &[0.0, -0.0260435012, 0.0261254490]);
        assert_coeffs(q.den(), &[1.0, -1.9769384143, 0.9770203622]);
        let g = DiscreteFilter::from_tf(&g_y(&q_imp()), tustin, TS)
            .unwrap()
            .coefficients();
        assert_coeffs(g.num(), &[-0.2331321373, 0.4653700426, -0.2322327835]);
        assert_coeffs(g.den(), &[1.0, -1.9769378595, 0.9770198099]);
        let c = DiscreteFilter::from_tf(&q_conv(), zoh, TS)
            .unwrap()
            .coefficients();
        assert_coeffs(c.num(), &[0.0, 0.0186730140]);
        assert_coeffs(c.den(), &[1.0, -0.9813269860]);
    }

    #[test]
    fn observable_form_discretises_to_the_same_coefficients() {
        for method in [
            Discretisation::Zoh,
            Discretisation::Tustin { prewarp: None },
        ] {
            let tf = g_y(&q_imp());
            let ctrb = DiscreteFilter::from_tf(&tf, method, TS)
                .unwrap()
                .coefficients();
            let obsv = DiscreteFilter::discretise(
                &StateSpace::realise(&tf, CanonicalForm::Observable),
                method,
                TS,
            )
            .unwrap()
            .coefficients();
            assert_coeffs(obsv.num(), ctrb.num());
            assert_coeffs(obsv.den(), ctrb.den());
        }
    }

    /// A response dying out never leaves subnormal numbers in the state (x86 takes about a
    /// hundred times as long for an operation on one): from 1e-100 with no input, the filters
    /// of FSIC and of the conventional DOB decay past 1e-308 within 200 s, and without the
    /// flush their states went subnormal and stayed there (in a rigid loop at rest, from about
    /// 245 s on, which made each later tick of the loop 2 to 3 times as costly).
    #[test]
    fn a_dying_response_leaves_no_subnormal_state() {
        for tf in [q_imp(), q_conv(), g_y(&q_imp())] {
            let mut q = DiscreteFilter::from_tf(&tf, Discretisation::Zoh, TS).unwrap();
            let mut x = StateVector::zeros();
            for i in 0..q.order {
                x[i] = 1e-100;
            }
            q.set_state(&x);
            for k in 0..200_000 {
                q.step(0.0);
                assert!(
                    q.state().iter().all(|v| !v.is_subnormal()),
                    "a subnormal state after tick {k}: {:?}",
                    q.state()
                );
            }
            assert!(q.state().iter().all(|v| *v == 0.0), "{:?}", q.state());
        }
    }

    #[test]
    fn q_imp_zoh_step_response_undershoots_then_settles() {
        let mut q = DiscreteFilter::from_tf(&q_imp(), Discretisation::Zoh, TS).unwrap();
        assert_eq!(q.d(), 0.0);
        let want = [
            (1, -0.0260435012),
            (2, -0.0514044501),
            (3, -0.0760964532),
            (100, -0.6929946813),
            (500, 0.6530027058),
            (2000, 0.9995264663),
        ];
        let mut min = (0.0, 0);
        let mut y = 0.0;
        for k in 0..=2000 {
            y = q.step(1.0);
            if y < min.0 {
                min = (y, k);
            }
            if let Some(&(_, v)) = want.iter().find(|(kk, _)| *kk == k) {
                assert!((y - v).abs() < 1e-9, "k = {k}: {y} vs {v}");
            }
        }
        assert!((y - 0.9995264663).abs() < 1e-9);
        // The right-half-plane zero: the undershoot to about -0.73 at 74 ms.
        assert!(
            (min.0 + 0.73).abs() < 0.005 && (min.1 - 74i32).abs() <= 1,
            "{min:?}"
        );
    }

    #[test]
    fn dc_gains() {
        let q = DiscreteFilter::from_tf(&q_imp(), Discretisation::Zoh, TS).unwrap();
        assert!((q.dc_gain() - 1.0).abs() < 1e-12);
        let g =
            DiscreteFilter::from_tf(&g_y(&q_imp()), Discretisation::Tustin { prewarp: None }, TS)
                .unwrap();
        assert!((g.dc_gain() - BN).abs() < 1e-12);
        // The same through the coefficients: sum(num)/sum(den).
        let c = g.coefficients();
        let ratio = c.num().iter().sum::<f64>() / c.den().iter().sum::<f64>();
        assert!((ratio - BN).abs() < 1e-9);
        let f =
            DiscreteFilter::from_tf(&feedforward(), Discretisation::Tustin { prewarp: None }, TS)
                .unwrap();
        assert!(f.dc_gain().abs() < 1e-9);
    }

    // The frequency responses come with the `std` feature.
    #[cfg(feature = "std")]
    /// Largest relative magnitude error and phase error (degrees) of `disc` against `cont` on a
    /// log grid up to `f_max` Hz.
    fn worst_errors(
        disc: &DiscreteFilter,
        cont: &TransferFunction,
        f_max: f64,
        half_sample_delay: bool,
    ) -> (f64, f64) {
        let mut worst = (0.0f64, 0.0f64);
        for i in 0..=400 {
            let f = 0.01 * (f_max / 0.01f64).powf(i as f64 / 400.0);
            let w = 2.0 * PI * f;
            let mut h = cont.freq_response(w);
            if half_sample_delay {
                h *= Complex::from_polar(1.0, -w * TS / 2.0);
            }
            let hd = disc.freq_response(w).unwrap();
            let mag = (hd.norm() / h.norm() - 1.0).abs();
            let phase = (hd / h).arg().to_degrees().abs();
            let complex = ((hd - h) / h).norm();
            worst.0 = worst.0.max(if half_sample_delay { complex } else { mag });
            worst.1 = worst.1.max(phase);
        }
        worst
    }

    // The frequency responses come with the `std` feature.
    #[cfg(feature = "std")]
    #[test]
    fn discrete_responses_match_continuous_below_a_tenth_of_the_sample_rate() {
        let tustin = Discretisation::Tustin { prewarp: None };
        for q in [q_imp(), q_conv()] {
            let gy = g_y(&q);
            let (mag, phase) = worst_errors(
                &DiscreteFilter::from_tf(&gy, tustin, TS).unwrap(),
                &gy,
                100.0,
                false,
            );
            assert!(mag < 0.035 && phase < 0.2, "G_y Tustin: {mag} {phase}");
            // ZOH: the hold is a half-sample delay; the complex error includes phase.
            let (err, _) = worst_errors(
                &DiscreteFilter::from_tf(&q, Discretisation::Zoh, TS).unwrap(),
                &q,
                100.0,
                true,
            );
            assert!(err < 0.02, "Q ZOH: {err}");
        }
        let f = feedforward();
        let (mag, phase) = worst_errors(
            &DiscreteFilter::from_tf(&f, tustin, TS).unwrap(),
            &f,
            10.0,
            false,
        );
        assert!(mag < 0.035 && phase < 0.2, "F Tustin: {mag} {phase}");
    }

    // The frequency responses come with the `std` feature.
    #[cfg(feature = "std")]
    #[test]
    fn prewarping_makes_the_response_exact_at_its_frequency() {
        let w0 = 2.0 * PI * 200.0;
        let tf = feedforward();
        let d =
            DiscreteFilter::from_tf(&tf, Discretisation::Tustin { prewarp: Some(w0) }, TS).unwrap();
        let err = (d.freq_response(w0).unwrap() - tf.freq_response(w0)).norm()
            / tf.freq_response(w0).norm();
        assert!(err < 1e-12, "{err}");
        // The plain map is visibly off there.
        let plain =
            DiscreteFilter::from_tf(&tf, Discretisation::Tustin { prewarp: None }, TS).unwrap();
        let err_plain = (plain.freq_response(w0).unwrap() - tf.freq_response(w0)).norm()
            / tf.freq_response(w0).norm();
        assert!(err_plain > 1e-3, "{err_plain}");
        for bad in [0.0, -1.0, PI / TS, f64::NAN] {
            assert!(matches!(
                DiscreteFilter::from_tf(&tf, Discretisation::Tustin { prewarp: Some(bad) }, TS),
                Err(LtiError::BadPrewarp { .. })
            ));
        }
    }

    #[test]
    fn zoh_is_exact_for_a_held_input() {
        // 1/(s + 2) with a held input 1 from zero: y(t) = (1 - e^{-2t})/2 at t = k Ts.
        let tf = TransferFunction::new(&[1.0], &[2.0, 1.0]).unwrap();
        let mut f = DiscreteFilter::from_tf(&tf, Discretisation::Zoh, 0.1).unwrap();
        for k in 0..50 {
            let y = f.step(1.0);
            let exact = (1.0 - (-2.0 * 0.1 * k as f64).exp()) / 2.0;
            assert!((y - exact).abs() < 1e-14, "k = {k}");
        }
        // A double integrator (pole at z = 1 twice) is handled and has no steady state.
        let p = TransferFunction::new(&[1.0], &[0.0, 0.0, 1.0]).unwrap();
        let mut d = DiscreteFilter::from_tf(&p, Discretisation::Zoh, 0.1).unwrap();
        assert!(!d.has_steady_state());
        assert!(d.dc_gain().is_infinite());
        for k in 0..20 {
            let y = d.step(1.0);
            let t = 0.1 * k as f64;
            assert!((y - t * t / 2.0).abs() < 1e-13, "k = {k}");
        }
    }

    #[test]
    fn steady_state_and_reseat() {
        let tf = g_y(&q_imp());
        let mut f =
            DiscreteFilter::from_tf(&tf, Discretisation::Tustin { prewarp: None }, TS).unwrap();
        f.seat_steady(2.0);
        let y0 = f.output(2.0);
        assert!((y0 - 2.0 * BN).abs() < 1e-12);
        for _ in 0..10 {
            assert!((f.step(2.0) - y0).abs() < 1e-12);
        }
        assert_eq!(DiscreteFilter::extrapolate(&[4.0, 1.0, 0.0]), 9.0);
        // The forced state of a quadratic input is where a long run on that input ends up.
        let u = |j: f64| 0.3 + 0.01 * j - 2e-5 * j * j;
        let mut long = f;
        long.set_state(&StateVector::zeros());
        for j in 0..6000 {
            long.step(u(j as f64));
        }
        let forced = f.forced_state(&[u(5999.0), u(5998.0), u(5997.0)]).unwrap();
        let err = (long.state() - forced).norm() / forced.norm();
        assert!(err < 1e-9, "{err}");
        // A constant history gives the steady state.
        assert_eq!(f.forced_state(&[2.0, 2.0, 2.0]), f.steady_state(2.0));
        // After a transient, a filter with other coefficients takes over: same next output.
        for k in 0..37 {
            f.step((k as f64 * 0.1).sin());
        }
        let history = [3.6f64.sin(), 3.5f64.sin(), 3.4f64.sin()];
        let next = DiscreteFilter::extrapolate(&history);
        let other = g_y(&q_conv());
        let mut g =
            DiscreteFilter::from_tf(&other, Discretisation::Tustin { prewarp: None }, TS).unwrap();
        g.reseat_from(&f, &history);
        assert!((g.output(next) - f.output(next)).abs() < 1e-12);
        // Taking over from an identical filter reproduces its state.
        let mut same = f;
        same.set_state(&StateVector::zeros());
        same.reseat_from(&f, &history);
        assert!(
            (same.state() - f.state()).norm() < 1e-6 * f.state().norm(),
            "{:?} {:?}",
            same.state(),
            f.state()
        );
        // Unused states stay zero.
        assert!(g.state().iter().skip(g.order()).all(|&v| v == 0.0));
        assert!(f.same_coefficients(&f.clone()));
        assert!(!f.same_coefficients(&g));
    }

    // The frequency responses come with the `std` feature.
    #[cfg(feature = "std")]
    #[test]
    fn transfer_function_algebra_and_refusals() {
        let a = TransferFunction::lag(0.5).unwrap();
        let b = TransferFunction::new(&[3.0], &[1.0, 2.0]).unwrap();
        let sum = a.add(&b).unwrap();
        let diff = a.sub(&b).unwrap();
        let prod = a.mul(&b).unwrap();
        let s = Complex::new(0.3, 1.7);
        assert!((sum.eval(s) - (a.eval(s) + b.eval(s))).norm() < 1e-14);
        assert!((diff.eval(s) - (a.eval(s) - b.eval(s))).norm() < 1e-14);
        assert!((prod.eval(s) - a.eval(s) * b.eval(s)).norm() < 1e-14);
        assert_eq!(sum.order(), 2);
        assert!(sum.is_strictly_proper());
        assert!(!g_y(&a).is_strictly_proper());
        assert_eq!(
            a.mul_poly(&[1.0, 1.0, 1.0]),
            Err(LtiError::Improper { num: 2, den: 1 })
        );
        assert_eq!(a.mul_poly(&[0.0]).unwrap().num(), &[0.0, 0.0]);
        // Trailing exact zeros are not counted.
        assert_eq!(
            TransferFunction::new(&[1.0, 0.0, 0.0], &[1.0, 1.0, 0.0])
                .unwrap()
                .order(),
            1
        );
        assert_eq!(
            TransferFunction::new(&[1.0, 1.0], &[1.0]),
            Err(LtiError::Improper { num: 1, den: 0 })
        );
        assert_eq!(
            TransferFunction::new(&[1.0], &[0.0, 0.0]),
            Err(LtiError::ZeroDenominator)
        );
        assert_eq!(
            TransferFunction::new(&[1.0], &[1.0, 1.0, 1.0, 1.0, 1.0, 1.0]),
            Err(LtiError::OrderTooHigh { order: 5 })
        );
        assert!(matches!(
            TransferFunction::new(&[f64::NAN], &[1.0]),
            Err(LtiError::NonFiniteCoefficient {
                part: "numerator",
                index: 0,
                ..
            })
        ));
        let big = TransferFunction::new(&[1.0], &[1.0, 1.0, 1.0]).unwrap();
        assert_eq!(big.mul(&big).unwrap().order(), 4);
        assert_eq!(
            big.mul(&big).unwrap().mul(&a),
            Err(LtiError::OrderTooHigh { order: 5 })
        );
        assert_eq!(
            DiscreteFilter::from_tf(&a, Discretisation::Zoh, 0.0),
            Err(LtiError::BadSamplePeriod(0.0))
        );
        // A pole at s = 2/Ts makes Tustin's map singular.
        let p = TransferFunction::new(&[1.0], &[-2000.0, 1.0]).unwrap();
        assert!(matches!(
            DiscreteFilter::from_tf(&p, Discretisation::Tustin { prewarp: None }, TS),
            Err(LtiError::TustinSingular { .. })
        ));
        // A time constant so short that the ZOH exponent overflows.
        let fast = TransferFunction::lag(1e-320).unwrap();
        assert!(matches!(
            DiscreteFilter::from_tf(&fast, Discretisation::Zoh, TS),
            Err(LtiError::NonFiniteResult(_))
        ));
        // Order 0: a pure gain.
        let mut k = DiscreteFilter::from_tf(
            &TransferFunction::gain(2.5).unwrap(),
            Discretisation::Zoh,
            TS,
        )
        .unwrap();
        assert_eq!(k.step(2.0), 5.0);
        assert_eq!(k.coefficients().num(), &[2.5]);
    }
}
