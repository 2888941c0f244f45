//! Frequency responses of the filters: transfer functions and state-space models at a complex
//! point, and discrete filters on the unit circle.
//!
//! Why apart, behind the `std` feature: this is the design-time side (the analysis and the
//! tests compare responses), and the unit-circle point `e^{j w Ts}` needs `sin` and `cos`,
//! which the real-time core does not call. Nothing here changes a filter.

use super::{DiscreteFilter, StateSpace, TransferFunction, MAX_ORDER};
use nalgebra::{Complex, SMatrix};

/// Horner evaluation of a polynomial in ascending powers at a complex point.
fn poly_eval(p: &[f64], x: Complex<f64>) -> Complex<f64> {
    p.iter()
        .rev()
        .fold(Complex::new(0.0, 0.0), |acc, &c| acc * x + c)
}

impl TransferFunction {
    /// `H(s)` at a complex point.
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        poly_eval(self.num(), s) / poly_eval(self.den(), s)
    }

    /// `H(j w)`, `w` in rad/s.
    pub fn freq_response(&self, w: f64) -> Complex<f64> {
        self.eval(Complex::new(0.0, w))
    }
}

impl StateSpace {
    /// `C (sI - A)^-1 B + D` at a complex point (`None` at a pole).
    pub fn eval(&self, s: Complex<f64>) -> Option<Complex<f64>> {
        let n = self.order;
        if n == 0 {
            return Some(Complex::new(self.d, 0.0));
        }
        let mut m = SMatrix::<Complex<f64>, MAX_ORDER, MAX_ORDER>::identity();
        for i in 0..n {
            for j in 0..n {
                let delta = if i == j { s } else { Complex::new(0.0, 0.0) };
                m[(i, j)] = delta - self.a[(i, j)];
            }
        }
        let b = self.b.map(|v| Complex::new(v, 0.0));
        let x = m.lu().solve(&b)?;
        let y = (0..n).fold(Complex::new(self.d, 0.0), |acc, i| acc + x[i] * self.c[i]);
        Some(y)
    }
}

impl DiscreteFilter {
    /// `H(z) = C (zI - A)^-1 B + D` at a complex point (`None` at a pole).
    pub fn eval_z(&self, z: Complex<f64>) -> Option<Complex<f64>> {
        let ss = StateSpace {
            a: self.a,
            b: self.b,
            c: self.c,
            d: self.d,
            order: self.order,
        };
        ss.eval(z)
    }

    /// Frequency response `H(e^{j w Ts})`, `w` in rad/s.
    pub fn freq_response(&self, w: f64) -> Option<Complex<f64>> {
        self.eval_z(Complex::from_polar(1.0, w * self.ts))
    }
}
