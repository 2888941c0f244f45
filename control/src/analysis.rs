//! Frequency responses, H-infinity norms and robust stability of the FSIC loop, continuous and
//! sampled.
//!
//! This is the design-time side of the controller (not real-time: it allocates freely). Two
//! models of the same loop are built from one [`ControllerParams`]:
//!
//! - [`ContinuousLoop`]: the law of the specification in `s`, with the real plant
//!   `P = 1/(J s^2 + B s)` and the nominal model `P_n = 1/(J_n s^2 + B_n s)`. From
//!   `u = C (r - y) + F r - d_hat`, `d_hat = Q (V P_n^-1 y - u)`, `y = P (u + d)`:
//!
//!   ```text
//!   den = D_p (1 - Q) + C + Q V D_pn               (D_p = 1/P, D_pn = 1/P_n, V the velocity filter)
//!   S = D_p (1 - Q)/den,  T = 1 - S,  Y/D = (1 - Q)/den,  Y/R = (C + F)/den
//!   ```
//!
//!   which with `P = P_n` and `V = 1` are the closed forms `S_tdof = (1 - Q)/(1 + C P_n)`,
//!   `Y/D = P_n (1 - Q)/(1 + C P_n)` etc.; the feedback-only `S_fb`, `T_fb` are the same with
//!   `Q = 0`. The characteristic polynomial is `den D_q D_v =
//!   D_p (D_q - N_q) D_v + C D_q D_v + N_q N_v D_pn`, the specification's one for `V = 1`;
//!   its roots are the eigenvalues of its companion matrix.
//!
//! - [`DiscreteLoop`]: the sampled-data loop exactly as it runs: the plant discretised by ZOH at
//!   `Ts` (exact for a held input), the controller made of the very [`crate::lti`] filters that
//!   [`crate::controller::Controller`] steps (from [`ControllerParams::discrete_filters`]), with
//!   a zero-delay loop (Gauss-Seidel: the controller ticks at `t_k` on `theta_k`, the plant then
//!   integrates over `[t_k, t_k + Ts]` with `u_k` held) or a one-sample delay (Jacobi: the
//!   plant holds `u_{k-1}`). The external torque `d` is the plant's own input, sampled at `t_k`
//!   and held over the step in both cases, which is what a co-simulation with a ZOH-held
//!   `tau_ext` at `H = Ts` does, so [`Response::Compliance`] here is what such a run measures
//!   at the sample instants. Stability uses the eigenvalues of the closed-loop state matrix:
//!   the roots of the characteristic polynomial in `z` are ill-conditioned at 1 kHz (all poles
//!   crowd around `z = 1`) and give false stable islands.
//!
//! The sampled frequency responses come from the discrete components
//! (`P_d`, `V_d`, `G_d`, `Q_d`, `F_d`, `C_d = K_p + K_d (1 - z^-1)/Ts`) at `z = e^{j w Ts}` by
//! the same algebra as the continuous ones, with `P_eff = P_d` (Gauss-Seidel) or `z^-1 P_d`
//! (Jacobi) for the controller's torque:
//!
//! ```text
//! den_d = (1 - Q_d) + P_eff (C_d + G_d V_d (1 - z^-1)/Ts)
//! S = (1 - Q_d)/den_d,  T = 1 - S,  Y/D = P_d (1 - Q_d)/den_d,  Y/R = P_eff (C_d + F_d)/den_d
//! ```
//!
//! and [`ClosedLoop::freq_response`] gives the same numbers from the state matrices (a test
//! holds the two to each other).

use crate::controller::{ControllerParams, DiscreteFilters, ParamError};
use crate::lti::{DiscreteFilter, Discretisation, LtiError, TransferFunction};
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;
use thiserror::Error;

type C64 = Complex<f64>;

/// Smallest and largest `J/J_n` the stability-boundary searches look at.
pub const RATIO_MIN: f64 = 1e-4;
/// See [`RATIO_MIN`].
pub const RATIO_MAX: f64 = 1e4;

/// Why an analysis could not be made.
#[derive(Debug, Error, Clone, Copy, PartialEq)]
pub enum AnalysisError {
    /// The controller parameters are refused.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// A plant parameter is out of range.
    #[error("plant parameter {name} = {value} must be {must}")]
    Plant {
        /// `"J"` or `"B"`.
        name: &'static str,
        /// The value.
        value: f64,
        /// The requirement.
        must: &'static str,
    },
    /// The plant cannot be discretised at `Ts`.
    #[error("the plant cannot be discretised: {0}")]
    Lti(#[from] LtiError),
    /// A frequency or frequency range is unusable.
    #[error("frequency {0} Hz must be positive, finite and (sampled loop) below Nyquist")]
    Frequency(f64),
    /// A band whose lower end is not below its upper end.
    #[error("f_min = {f_min} Hz must be below f_max = {f_max} Hz")]
    Band {
        /// The lower end.
        f_min: f64,
        /// The upper end.
        f_max: f64,
    },
    /// The loop is unstable at the starting point of a boundary search (`J = J_n`).
    #[error("the loop is unstable at J = J_n, so there is no stability range around it")]
    NominalUnstable,
}

/// The real plant `P = 1/(J s^2 + B s)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plant {
    /// Inertia, kg m^2, positive.
    pub j: f64,
    /// Viscous friction, N m s/rad, not negative.
    pub b: f64,
}

impl Plant {
    /// A plant, checked: `J > 0`, `B >= 0`, both finite.
    pub fn new(j: f64, b: f64) -> Result<Self, AnalysisError> {
        if !(j.is_finite() && j > 0.0) {
            return Err(AnalysisError::Plant {
                name: "J",
                value: j,
                must: "positive and finite",
            });
        }
        if !(b.is_finite() && b >= 0.0) {
            return Err(AnalysisError::Plant {
                name: "B",
                value: b,
                must: "non-negative and finite",
            });
        }
        Ok(Plant { j, b })
    }

    /// The controller's nominal model `J = J_n`, `B = B_n`.
    pub fn nominal(p: &ControllerParams) -> Self {
        Plant { j: p.jn, b: p.bn }
    }

    fn check(&self) -> Result<(), AnalysisError> {
        Plant::new(self.j, self.b).map(|_| ())
    }
}

/// Which closed-loop transfer function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Response {
    /// The Q filter itself.
    Q,
    /// Sensitivity of the feedback loop alone (no observer), `1/(1 + C P)`.
    SensitivityFb,
    /// Sensitivity with the observer, `(1 - Q)/(1 + C P_n)` for `P = P_n`.
    SensitivityTdof,
    /// Complementary sensitivity without observer, `C P/(1 + C P)`.
    ComplementaryFb,
    /// Complementary sensitivity with the observer, `(C P_n + Q)/(1 + C P_n)` for `P = P_n`.
    ComplementaryTdof,
    /// Compliance: external torque to angle, rad/(N m).
    Compliance,
    /// Tracking: reference to angle.
    Tracking,
    /// Tracking error over reference, `1 - Y/R`.
    TrackingError,
}

/// Which master algorithm closes the sampled loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopDelay {
    /// Controller first, then the plant with `u_k`: no delay.
    GaussSeidel,
    /// Both at once: the plant holds `u_{k-1}`.
    Jacobi,
}

/// A stability verdict with its margin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stability {
    /// Asymptotically stable.
    pub stable: bool,
    /// Largest real part of the poles (continuous) or spectral radius (sampled).
    pub margin: f64,
}

/// The peak of a frequency response magnitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// The H-infinity norm (the peak magnitude).
    pub value: f64,
    /// Where, Hz.
    pub freq_hz: f64,
}

/// Polynomial in ascending powers, dynamic size (the closed loop exceeds the filters' order).
#[derive(Debug, Clone, PartialEq)]
pub struct Poly(pub Vec<f64>);

impl Poly {
    fn from_slice(c: &[f64]) -> Self {
        Poly(c.to_vec())
    }

    /// Product.
    pub fn mul(&self, o: &Poly) -> Poly {
        if self.0.is_empty() || o.0.is_empty() {
            return Poly(Vec::new());
        }
        let mut out = vec![0.0; self.0.len() + o.0.len() - 1];
        for (i, a) in self.0.iter().enumerate() {
            for (j, b) in o.0.iter().enumerate() {
                out[i + j] += a * b;
            }
        }
        Poly(out)
    }

    /// Sum.
    pub fn add(&self, o: &Poly) -> Poly {
        let n = self.0.len().max(o.0.len());
        Poly(
            (0..n)
                .map(|i| self.0.get(i).unwrap_or(&0.0) + o.0.get(i).unwrap_or(&0.0))
                .collect(),
        )
    }

    /// Difference.
    pub fn sub(&self, o: &Poly) -> Poly {
        self.add(&Poly(o.0.iter().map(|c| -c).collect()))
    }

    /// Value at a complex point.
    pub fn eval(&self, x: C64) -> C64 {
        self.0
            .iter()
            .rev()
            .fold(C64::new(0.0, 0.0), |acc, &c| acc * x + c)
    }

    /// Degree (exact zeros at the top ignored); `None` for the zero polynomial.
    pub fn degree(&self) -> Option<usize> {
        self.0.iter().rposition(|&c| c != 0.0)
    }

    /// All roots: exact zero roots from the vanishing low coefficients, the rest as the
    /// eigenvalues of the companion matrix of the polynomial in the scaled variable
    /// `t = s/sigma`, `sigma = |c_0/c_n|^(1/n)`, which evens out the coefficient magnitudes.
    /// Empty for a constant or zero polynomial or when a coefficient is not finite.
    pub fn roots(&self) -> Vec<C64> {
        let Some(n) = self.degree() else {
            return Vec::new();
        };
        if self.0.iter().any(|c| !c.is_finite()) {
            return Vec::new();
        }
        let zeros = self.0.iter().position(|&c| c != 0.0).unwrap_or(0);
        let mut roots = vec![C64::new(0.0, 0.0); zeros];
        let c = &self.0[zeros..=n];
        let m = n - zeros;
        if m == 0 {
            return roots;
        }
        let sigma = (c[0] / c[m]).abs().powf(1.0 / m as f64);
        let sigma = if sigma.is_finite() && sigma > 0.0 {
            sigma
        } else {
            1.0
        };
        // p(sigma t)/(c_m sigma^m) = t^m + sum_i (c_i sigma^(i - m)/c_m) t^i
        let mut comp = DMatrix::<f64>::zeros(m, m);
        for i in 0..m - 1 {
            comp[(i, i + 1)] = 1.0;
        }
        for i in 0..m {
            comp[(m - 1, i)] = -c[i] / c[m] * sigma.powi(i as i32 - m as i32);
        }
        roots.extend(comp.complex_eigenvalues().iter().map(|r| r * sigma));
        roots
    }
}

fn tf_num(tf: &TransferFunction) -> Poly {
    Poly::from_slice(tf.num())
}

fn tf_den(tf: &TransferFunction) -> Poly {
    Poly::from_slice(tf.den())
}

fn check_freq(f_hz: f64) -> Result<(), AnalysisError> {
    if f_hz.is_finite() && f_hz > 0.0 {
        Ok(())
    } else {
        Err(AnalysisError::Frequency(f_hz))
    }
}

/// The continuous-time loop (module documentation).
#[derive(Debug, Clone)]
pub struct ContinuousLoop {
    params: ControllerParams,
    plant: Plant,
    q: TransferFunction,
    v: TransferFunction,
    f: TransferFunction,
}

impl ContinuousLoop {
    /// The loop of `p` around `plant`.
    pub fn new(p: &ControllerParams, plant: Plant) -> Result<Self, AnalysisError> {
        plant.check()?;
        let design = p.design()?;
        Ok(ContinuousLoop {
            params: *p,
            plant,
            q: design.q,
            v: design.velocity,
            f: design.f,
        })
    }

    fn parts(&self, s: C64) -> (C64, C64, C64, C64, C64, C64) {
        let p = &self.params;
        let d_p = s * (s * self.plant.j + self.plant.b);
        let d_pn = s * (s * p.jn + p.bn);
        let c = s * p.kd + p.kp;
        let f = if p.feedforward {
            self.f.eval(s)
        } else {
            C64::new(0.0, 0.0)
        };
        (d_p, d_pn, c, self.q.eval(s), self.v.eval(s), f)
    }

    /// The response at `s` (any complex point off the poles).
    pub fn eval(&self, r: Response, s: C64) -> C64 {
        let (d_p, d_pn, c, q, v, f) = self.parts(s);
        let one = C64::new(1.0, 0.0);
        let den = d_p * (one - q) + c + q * v * d_pn;
        let den_fb = d_p + c;
        match r {
            Response::Q => q,
            Response::SensitivityFb => d_p / den_fb,
            Response::ComplementaryFb => c / den_fb,
            Response::SensitivityTdof => d_p * (one - q) / den,
            Response::ComplementaryTdof => (c + q * v * d_pn) / den,
            Response::Compliance => (one - q) / den,
            Response::Tracking => (c + f) / den,
            Response::TrackingError => (d_p * (one - q) + q * v * d_pn - f) / den,
        }
    }

    /// The response at `f_hz` (at `s = j 2 pi f`).
    pub fn response(&self, r: Response, f_hz: f64) -> Result<C64, AnalysisError> {
        check_freq(f_hz)?;
        Ok(self.eval(r, C64::new(0.0, 2.0 * PI * f_hz)))
    }

    /// `D_p (D_q - N_q) D_v + C D_q D_v + N_q N_v D_pn`.
    pub fn characteristic_polynomial(&self) -> Poly {
        let p = &self.params;
        let d_p = Poly(vec![0.0, self.plant.b, self.plant.j]);
        let d_pn = Poly(vec![0.0, p.bn, p.jn]);
        let c = Poly(vec![p.kp, p.kd]);
        let (nq, dq) = (tf_num(&self.q), tf_den(&self.q));
        let (nv, dv) = (tf_num(&self.v), tf_den(&self.v));
        d_p.mul(&dq.sub(&nq))
            .mul(&dv)
            .add(&c.mul(&dq).mul(&dv))
            .add(&nq.mul(&nv).mul(&d_pn))
    }

    /// Closed-loop poles.
    pub fn poles(&self) -> Vec<C64> {
        self.characteristic_polynomial().roots()
    }

    /// Stable when every pole has a negative real part.
    pub fn stability(&self) -> Stability {
        let poles = self.poles();
        let margin = poles.iter().map(|r| r.re).fold(f64::NEG_INFINITY, f64::max);
        Stability {
            stable: !poles.is_empty() && margin < 0.0,
            margin,
        }
    }
}

/// The sampled loop as state-space matrices: inputs `[r, d]`, outputs `[theta, u]`, where `u`
/// is the controller's command at the same tick.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoop {
    /// State matrix.
    pub a: DMatrix<f64>,
    /// Input matrix, columns `r`, `d`.
    pub b: DMatrix<f64>,
    /// Output matrix, rows `theta`, `u`.
    pub c: DMatrix<f64>,
    /// Feedthrough.
    pub d: DMatrix<f64>,
    /// Sample period.
    pub ts: f64,
}

impl ClosedLoop {
    /// Spectral radius of `A`.
    pub fn spectral_radius(&self) -> f64 {
        if self.a.iter().any(|v| !v.is_finite()) {
            return f64::INFINITY;
        }
        self.a
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    }

    /// Response from input `input` (0 = `r`, 1 = `d`) to output `output` (0 = `theta`,
    /// 1 = `u`) at `z = e^{j 2 pi f Ts}`; `None` at a pole.
    pub fn freq_response(&self, input: usize, output: usize, f_hz: f64) -> Option<C64> {
        let n = self.a.nrows();
        let z = C64::from_polar(1.0, 2.0 * PI * f_hz * self.ts);
        let m = DMatrix::<C64>::from_fn(n, n, |i, j| {
            let diag = if i == j { z } else { C64::new(0.0, 0.0) };
            diag - self.a[(i, j)]
        });
        let b = DVector::<C64>::from_fn(n, |i, _| C64::new(self.b[(i, input)], 0.0));
        let x = m.lu().solve(&b)?;
        let y = (0..n).fold(C64::new(self.d[(output, input)], 0.0), |acc, i| {
            acc + x[i] * self.c[(output, i)]
        });
        Some(y)
    }

    /// Simulates from the zero state with inputs `r[k]`, `d[k]`; returns `(theta_k, u_k)`.
    pub fn simulate(&self, r: &[f64], d: &[f64]) -> Vec<(f64, f64)> {
        let n = self.a.nrows();
        let mut x = DVector::<f64>::zeros(n);
        r.iter()
            .zip(d)
            .map(|(&rk, &dk)| {
                let w = DVector::from_vec(vec![rk, dk]);
                let y = &self.c * &x + &self.d * &w;
                x = &self.a * &x + &self.b * &w;
                (y[0], y[1])
            })
            .collect()
    }
}

/// The sampled-data loop (module documentation).
#[derive(Debug, Clone)]
pub struct DiscreteLoop {
    params: ControllerParams,
    delay: LoopDelay,
    filters: DiscreteFilters,
    plant: DiscreteFilter,
}

impl DiscreteLoop {
    /// The loop of `p` around `plant`, closed with `delay`.
    pub fn new(
        p: &ControllerParams,
        plant: Plant,
        delay: LoopDelay,
    ) -> Result<Self, AnalysisError> {
        plant.check()?;
        let filters = p.discrete_filters()?;
        let tf = TransferFunction::new(&[1.0], &[0.0, plant.b, plant.j])?;
        let plant = DiscreteFilter::from_tf(&tf, Discretisation::Zoh, p.ts)?;
        Ok(DiscreteLoop {
            params: *p,
            delay,
            filters,
            plant,
        })
    }

    /// The controller's filters this loop is made of.
    pub fn filters(&self) -> &DiscreteFilters {
        &self.filters
    }

    /// The plant discretised by ZOH (`theta` as output).
    pub fn plant(&self) -> &DiscreteFilter {
        &self.plant
    }

    /// The response at `z` on the unit circle or anywhere else off the poles.
    pub fn eval(&self, r: Response, z: C64) -> Option<C64> {
        let p = &self.params;
        let fl = &self.filters;
        let one = C64::new(1.0, 0.0);
        let p_d = self.plant.eval_z(z)?;
        let p_eff = match self.delay {
            LoopDelay::GaussSeidel => p_d,
            LoopDelay::Jacobi => p_d / z,
        };
        let diff = (one - one / z) / p.ts;
        let c = diff * p.kd + p.kp;
        let q = fl.q.eval_z(z)?;
        let obs = fl.g_y.eval_z(z)? * fl.velocity.eval_z(z)? * diff;
        let f = if p.feedforward {
            fl.f.eval_z(z)?
        } else {
            C64::new(0.0, 0.0)
        };
        let den = (one - q) + p_eff * (c + obs);
        let den_fb = one + p_eff * c;
        Some(match r {
            Response::Q => q,
            Response::SensitivityFb => one / den_fb,
            Response::ComplementaryFb => p_eff * c / den_fb,
            Response::SensitivityTdof => (one - q) / den,
            Response::ComplementaryTdof => one - (one - q) / den,
            Response::Compliance => p_d * (one - q) / den,
            Response::Tracking => p_eff * (c + f) / den,
            Response::TrackingError => one - p_eff * (c + f) / den,
        })
    }

    /// The response at `f_hz`, below the Nyquist frequency `1/(2 Ts)`.
    pub fn response(&self, r: Response, f_hz: f64) -> Result<C64, AnalysisError> {
        check_freq(f_hz)?;
        if f_hz >= 0.5 / self.params.ts {
            return Err(AnalysisError::Frequency(f_hz));
        }
        self.eval(r, C64::from_polar(1.0, 2.0 * PI * f_hz * self.params.ts))
            .ok_or(AnalysisError::Frequency(f_hz))
    }

    /// The closed-loop state-space model. States: plant (2), `theta_{k-1}`, `e_{k-1}`, the
    /// velocity, `G_y`, `F` and `Q` filter states, and `u_{k-1}` for Jacobi. Saturation is
    /// left out (the linear loop).
    pub fn state_space(&self) -> ClosedLoop {
        let p = &self.params;
        let fl = &self.filters;
        let ts = p.ts;
        let np = self.plant.order();
        let (nv, ng, nf, nq) = (
            fl.velocity.order(),
            fl.g_y.order(),
            fl.f.order(),
            fl.q.order(),
        );
        let i_th = np;
        let i_e = i_th + 1;
        let i_v = i_e + 1;
        let i_g = i_v + nv;
        let i_f = i_g + ng;
        let i_q = i_f + nf;
        let i_u = i_q + nq;
        let n = i_u + usize::from(self.delay == LoopDelay::Jacobi);
        let (i_r, i_d) = (n, n + 1);
        let zero = || DVector::<f64>::zeros(n + 2);
        let unit = |i: usize| {
            let mut v = zero();
            v[i] = 1.0;
            v
        };
        // Output C x of a filter whose states start at `at`.
        let c_part = |filter: &DiscreteFilter, at: usize| {
            let mut v = zero();
            for i in 0..filter.order() {
                v[at + i] = filter.c()[i];
            }
            v
        };
        let theta = c_part(&self.plant, 0);
        let omega_raw = (&theta - unit(i_th)) / ts;
        let omega = c_part(&fl.velocity, i_v) + &omega_raw * fl.velocity.d();
        let gy = c_part(&fl.g_y, i_g) + &omega * fl.g_y.d();
        let q = c_part(&fl.q, i_q);
        let e = unit(i_r) - &theta;
        let u_fb = &e * (p.kp + p.kd / ts) - unit(i_e) * (p.kd / ts);
        let ff = if p.feedforward {
            c_part(&fl.f, i_f) + unit(i_r) * fl.f.d()
        } else {
            zero()
        };
        let u = &u_fb + &ff - &gy + &q;
        let mut next = DMatrix::<f64>::zeros(n, n + 2);
        // x_next = A_f x + B_f input, for a filter at `at` driven by the linear form `input`.
        let mut filter_rows = |filter: &DiscreteFilter, at: usize, input: &DVector<f64>| {
            for i in 0..filter.order() {
                let mut row = input * filter.b()[i];
                for j in 0..filter.order() {
                    row[at + j] += filter.a()[(i, j)];
                }
                next.row_mut(at + i).copy_from(&row.transpose());
            }
        };
        let applied = match self.delay {
            LoopDelay::GaussSeidel => u.clone(),
            LoopDelay::Jacobi => unit(i_u),
        };
        filter_rows(&self.plant, 0, &(applied + unit(i_d)));
        filter_rows(&fl.velocity, i_v, &omega_raw);
        filter_rows(&fl.g_y, i_g, &omega);
        filter_rows(&fl.f, i_f, &unit(i_r));
        filter_rows(&fl.q, i_q, &u);
        next.row_mut(i_th).copy_from(&theta.transpose());
        next.row_mut(i_e).copy_from(&e.transpose());
        if self.delay == LoopDelay::Jacobi {
            next.row_mut(i_u).copy_from(&u.transpose());
        }
        let mut outputs = DMatrix::<f64>::zeros(2, n + 2);
        outputs.row_mut(0).copy_from(&theta.transpose());
        outputs.row_mut(1).copy_from(&u.transpose());
        ClosedLoop {
            a: next.columns(0, n).into_owned(),
            b: next.columns(n, 2).into_owned(),
            c: outputs.columns(0, n).into_owned(),
            d: outputs.columns(n, 2).into_owned(),
            ts,
        }
    }

    /// Stable when the spectral radius of the closed-loop state matrix is below 1.
    pub fn stability(&self) -> Stability {
        let rho = self.state_space().spectral_radius();
        Stability {
            stable: rho < 1.0,
            margin: rho,
        }
    }
}

/// The H-infinity norm of a magnitude function of frequency between `f_min` and `f_max` Hz:
/// the largest value on a log grid of 100 points per decade, refined by golden-section search
/// over the grid interval on either side of it (so a peak is found to better than 1e-9 relative
/// in frequency when the grid brackets it).
pub fn hinf_norm(mag: impl Fn(f64) -> f64, f_min: f64, f_max: f64) -> Result<Peak, AnalysisError> {
    check_freq(f_min)?;
    check_freq(f_max)?;
    if f_max <= f_min {
        return Err(AnalysisError::Band { f_min, f_max });
    }
    let decades = (f_max / f_min).log10();
    let n = ((decades * 100.0).ceil() as usize).max(2);
    let grid = |i: usize| f_min * (f_max / f_min).powf(i as f64 / n as f64);
    let (mut best, mut best_i) = (f64::NEG_INFINITY, 0);
    for i in 0..=n {
        let v = mag(grid(i));
        if v > best {
            best = v;
            best_i = i;
        }
    }
    let (mut lo, mut hi) = (
        grid(best_i.saturating_sub(1)).ln(),
        grid((best_i + 1).min(n)).ln(),
    );
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let at = |x: f64| mag(x.exp());
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut v1, mut v2) = (at(x1), at(x2));
    for _ in 0..80 {
        if v1 > v2 {
            hi = x2;
            x2 = x1;
            v2 = v1;
            x1 = hi - g * (hi - lo);
            v1 = at(x1);
        } else {
            lo = x1;
            x1 = x2;
            v1 = v2;
            x2 = lo + g * (hi - lo);
            v2 = at(x2);
        }
    }
    let (x, v) = if v1 > v2 { (x1, v1) } else { (x2, v2) };
    Ok(if v > best {
        Peak {
            value: v,
            freq_hz: x.exp(),
        }
    } else {
        Peak {
            value: best,
            freq_hz: grid(best_i),
        }
    })
}

/// `||T Delta||_inf` for the multiplicative uncertainty `P = P_n (1 + Delta)` of `plant`,
/// `Delta = (D_pn - D_p)/D_p` (for `B = B_n`, `Delta = (J_n - J) s/(J s + B_n)`), with the
/// nominal complementary sensitivity `T` of `p` (`T_tdof`, which is `T_fb` without observer),
/// over 1e-3 .. 1e4 Hz.
pub fn small_gain_norm(p: &ControllerParams, plant: Plant) -> Result<Peak, AnalysisError> {
    plant.check()?;
    let nominal = ContinuousLoop::new(p, Plant::nominal(p))?;
    let mag = |f: f64| {
        let s = C64::new(0.0, 2.0 * PI * f);
        let d_p = s * (s * plant.j + plant.b);
        let d_pn = s * (s * p.jn + p.bn);
        (nominal.eval(Response::ComplementaryTdof, s) * (d_pn - d_p) / d_p).norm()
    };
    hinf_norm(mag, 1e-3, 1e4)
}

/// What a stability-boundary search tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Criterion {
    /// The continuous loop's poles.
    Continuous,
    /// The sampled loop's eigenvalues with this master algorithm.
    Discrete(LoopDelay),
    /// The sufficient small-gain condition `||T Delta||_inf < 1`.
    SmallGain,
}

/// The range of `J/J_n` around 1 for which a criterion holds; a missing bound means none was
/// found between [`RATIO_MIN`] and [`RATIO_MAX`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityRange {
    /// Smallest stable `J/J_n` (the criterion fails just below it).
    pub lower: Option<f64>,
    /// Largest stable `J/J_n` (the criterion fails just above it).
    pub upper: Option<f64>,
}

/// Whether `criterion` holds for the plant `J = ratio J_n`, `B = b`.
pub fn holds(
    p: &ControllerParams,
    ratio: f64,
    b: f64,
    criterion: Criterion,
) -> Result<bool, AnalysisError> {
    let plant = Plant::new(ratio * p.jn, b)?;
    Ok(match criterion {
        Criterion::Continuous => ContinuousLoop::new(p, plant)?.stability().stable,
        Criterion::Discrete(delay) => DiscreteLoop::new(p, plant, delay)?.stability().stable,
        Criterion::SmallGain => small_gain_norm(p, plant)?.value < 1.0,
    })
}

/// The stability boundaries in `J/J_n` (plant friction `b`) nearest to the nominal plant: a
/// scan from 1 outwards in steps of a factor 1.2 finds the first failing ratio on each side,
/// and bisection in `ln(J/J_n)` between it and the last good one narrows the boundary to 1e-9
/// relative.
pub fn inertia_stability_range(
    p: &ControllerParams,
    b: f64,
    criterion: Criterion,
) -> Result<StabilityRange, AnalysisError> {
    if !holds(p, 1.0, b, criterion)? {
        return Err(AnalysisError::NominalUnstable);
    }
    let boundary = |factor: f64, limit: f64| -> Result<Option<f64>, AnalysisError> {
        let mut good = 1.0f64;
        loop {
            let next = good * factor;
            let beyond = if factor > 1.0 {
                next >= limit
            } else {
                next <= limit
            };
            let candidate = if beyond { limit } else { next };
            if !holds(p, candidate, b, criterion)? {
                let (mut lo, mut hi) = (good.ln(), candidate.ln());
                while (hi - lo).abs() > 1e-9 {
                    let mid = 0.5 * (lo + hi);
                    if holds(p, mid.exp(), b, criterion)? {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                return Ok(Some(lo.exp()));
            }
            if beyond {
                return Ok(None);
            }
            good = candidate;
        }
    };
    Ok(StabilityRange {
        lower: boundary(1.0 / 1.2, RATIO_MIN)?,
        upper: boundary(1.2, RATIO_MAX)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{Controller, QMode};

    fn params(mode: QMode) -> ControllerParams {
        ControllerParams {
            q_mode: mode,
            ..ControllerParams::default()
        }
    }

    #[test]
    fn polynomial_roots_with_zero_roots_and_scaling() {
        // (s + 1)(s + 1000)(s^2 + 2 s + 5) s
        let p = Poly(vec![1.0, 1.0])
            .mul(&Poly(vec![1000.0, 1.0]))
            .mul(&Poly(vec![5.0, 2.0, 1.0]))
            .mul(&Poly(vec![0.0, 1.0]));
        let roots = p.roots();
        let want = [
            C64::new(-1000.0, 0.0),
            C64::new(-1.0, -2.0),
            C64::new(-1.0, 0.0),
            C64::new(-1.0, 2.0),
            C64::new(0.0, 0.0),
        ];
        assert_eq!(roots.len(), 5);
        for w in want {
            let nearest = roots
                .iter()
                .map(|r| (r - w).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-9 * w.norm().max(1.0), "{w} not in {roots:?}");
        }
        assert!(Poly(vec![3.0]).roots().is_empty());
        assert!(Poly(vec![1.0, f64::NAN]).roots().is_empty());
    }

    #[test]
    fn hinf_of_a_resonance() {
        // 1/(s^2 + 2 zeta w s + w^2) peaks at w sqrt(1 - 2 zeta^2) with 1/(2 zeta sqrt(1 - zeta^2)) / w^2.
        let (w, zeta) = (2.0 * PI * 3.0, 0.05);
        let mag = |f: f64| {
            let s = C64::new(0.0, 2.0 * PI * f);
            (1.0 / (s * s + s * 2.0 * zeta * w + w * w)).norm()
        };
        let peak = hinf_norm(mag, 0.01, 100.0).unwrap();
        let f_peak = w * (1.0 - 2.0 * zeta * zeta).sqrt() / (2.0 * PI);
        let v_peak = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt()) / (w * w);
        assert!((peak.freq_hz / f_peak - 1.0).abs() < 1e-6, "{peak:?}");
        assert!((peak.value / v_peak - 1.0).abs() < 1e-12, "{peak:?}");
        assert_eq!(
            hinf_norm(mag, 1.0, 0.5).unwrap_err().to_string(),
            "f_min = 1 Hz must be below f_max = 0.5 Hz"
        );
        assert_eq!(
            hinf_norm(mag, 0.0, 0.5).unwrap_err(),
            AnalysisError::Frequency(0.0)
        );
    }

    #[test]
    fn state_space_and_component_responses_agree() {
        for mode in [
            QMode::None,
            QMode::Conventional,
            QMode::ImpedanceShaping,
            QMode::Fspac,
        ] {
            for tau_v in [0.0, 2e-3] {
                let p = ControllerParams {
                    tau_v,
                    ..params(mode)
                };
                for delay in [LoopDelay::GaussSeidel, LoopDelay::Jacobi] {
                    let plant = Plant::new(1.7 * p.jn, 0.5 * p.bn).unwrap();
                    let dl = DiscreteLoop::new(&p, plant, delay).unwrap();
                    let ss = dl.state_space();
                    for f in [0.1, 1.0, 7.0, 90.0] {
                        for (resp, input) in [(Response::Compliance, 1), (Response::Tracking, 0)] {
                            let a = dl.response(resp, f).unwrap();
                            let b = ss.freq_response(input, 0, f).unwrap();
                            assert!(
                                (a - b).norm() < 1e-9 * a.norm(),
                                "{mode:?} {delay:?} {f}: {a} {b}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_state_space_loop_is_the_controller_running() {
        // Gauss-Seidel: the controller ticks on theta_k, then the ZOH plant takes u_k + d_k.
        for mode in [QMode::Conventional, QMode::ImpedanceShaping, QMode::Fspac] {
            let p = ControllerParams {
                tau_v: 1e-3,
                ..params(mode)
            };
            let dl = DiscreteLoop::new(&p, Plant::nominal(&p), LoopDelay::GaussSeidel).unwrap();
            let ss = dl.state_space();
            let n = 3000;
            let r: Vec<f64> = (0..n).map(|k| 0.3 * (k as f64 * 2e-3).sin()).collect();
            let d: Vec<f64> = (0..n).map(|k| 0.5 * (k as f64 * 5e-3).cos()).collect();
            let sim = ss.simulate(&r, &d);
            let mut ctl = Controller::new(&p).unwrap();
            let mut plant = *dl.plant();
            let mut worst = 0.0f64;
            for k in 0..n {
                let theta = plant.output(0.0);
                let out = ctl.step(r[k], theta);
                plant.advance(out.tau + d[k]);
                worst = worst
                    .max((theta - sim[k].0).abs())
                    .max((out.tau - sim[k].1).abs());
            }
            assert!(worst < 1e-11, "{mode:?}: {worst}");
        }
    }

    #[test]
    fn plant_and_frequency_refusals() {
        let p = ControllerParams::default();
        assert!(matches!(
            Plant::new(0.0, 1.0),
            Err(AnalysisError::Plant { name: "J", .. })
        ));
        assert!(matches!(
            Plant::new(1.0, -1.0),
            Err(AnalysisError::Plant { name: "B", .. })
        ));
        let dl = DiscreteLoop::new(&p, Plant::nominal(&p), LoopDelay::Jacobi).unwrap();
        assert!(dl.response(Response::Q, 500.0).is_err());
        assert!(dl.response(Response::Q, -1.0).is_err());
        let cl = ContinuousLoop::new(&p, Plant::nominal(&p)).unwrap();
        assert!(cl.response(Response::Q, f64::NAN).is_err());
        let bad = ControllerParams { ts: 0.0, ..p };
        assert!(matches!(
            ContinuousLoop::new(&bad, Plant::nominal(&p)),
            Err(AnalysisError::Params(ParamError::Range(r))) if r.name == "Ts"
        ));
        // A controller that cannot stabilise the nominal plant has no range.
        let unstable = ControllerParams {
            kp: 0.0,
            kd: 0.0,
            q_mode: QMode::None,
            ..p
        };
        assert_eq!(
            inertia_stability_range(&unstable, p.bn, Criterion::Continuous),
            Err(AnalysisError::NominalUnstable)
        );
    }

    #[test]
    fn continuous_closed_forms_hold_for_the_nominal_plant() {
        let p = params(QMode::ImpedanceShaping);
        let cl = ContinuousLoop::new(&p, Plant::nominal(&p)).unwrap();
        for f in [0.1, 1.0, 10.0] {
            let s = C64::new(0.0, 2.0 * PI * f);
            let q = cl.eval(Response::Q, s);
            let pn = 1.0 / (s * (s * p.jn + p.bn));
            let c = s * p.kd + p.kp;
            let one = C64::new(1.0, 0.0);
            let checks = [
                (Response::SensitivityFb, one / (one + c * pn)),
                (Response::SensitivityTdof, (one - q) / (one + c * pn)),
                (Response::ComplementaryFb, c * pn / (one + c * pn)),
                (Response::ComplementaryTdof, (c * pn + q) / (one + c * pn)),
                (Response::Compliance, pn * (one - q) / (one + c * pn)),
            ];
            for (r, want) in checks {
                let got = cl.eval(r, s);
                assert!((got - want).norm() < 1e-12 * want.norm(), "{r:?} at {f}");
            }
            let t = cl.eval(Response::Tracking, s);
            assert!((cl.eval(Response::TrackingError, s) - (one - t)).norm() < 1e-12);
        }
        // The poles of the nominal loop are those of Q and of the PD loop: D_q (D_pn + C).
        let poles = cl.poles();
        let mut want = vec![C64::new(-1.0 / p.tau_q, 0.0), C64::new(-1.0 / p.tau_l, 0.0)];
        want.extend(Poly(vec![p.kp, p.bn + p.kd, p.jn]).roots());
        assert_eq!(poles.len(), want.len());
        for w in want {
            let nearest = poles
                .iter()
                .map(|r| (r - w).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-8 * w.norm(), "{w} not in {poles:?}");
        }
    }
}
