//! The rigid linear joint `J theta'' + B theta' = u`, `u = tau + tau_ext`, integrated exactly.
//!
//! With `u` held over a step of length `h` and `z = -(B/J) h`, the exact solution is
//!
//! ```text
//! omega(h) = omega e^z + (u/J) h phi1(z)
//! theta(h) = theta + omega h phi1(z) + (u/J) h^2 phi2(z)
//! phi1(z) = (e^z - 1)/z,   phi2(z) = (e^z - 1 - z)/z^2 = (phi1(z) - 1)/z
//! ```
//!
//! which is the matrix exponential of the augmented system `(theta, omega, u)` written out. The
//! `phi` functions are evaluated without cancellation (`expm1`, and a Taylor series of `phi2`
//! for `|z| < 2`), so the update is exact to a few ULP for every `h`, including `B = 0`
//! (`phi1(0) = 1`, `phi2(0) = 1/2`: uniform acceleration) and very long steps (`z -> -inf`
//! gives `phi1 -> 0`, `phi2 -> 0` with `h phi1 -> J/B`).

/// `phi1(z) = (e^z - 1)/z` for `z <= 0`, with `phi1(0) = 1`.
pub fn phi1(z: f64) -> f64 {
    if z == 0.0 {
        1.0
    } else {
        z.exp_m1() / z
    }
}

/// Taylor coefficients `1/(k+2)!` of `phi2(z) = sum_k z^k/(k+2)!`.
const PHI2_COEFFS: [f64; 26] = {
    let mut c = [0.0; 26];
    let mut fact = 2.0;
    let mut k = 0;
    while k < 26 {
        c[k] = 1.0 / fact;
        fact *= (k + 3) as f64;
        k += 1;
    }
    c
};

/// `phi2(z) = (e^z - 1 - z)/z^2` for `z <= 0`, with `phi2(0) = 1/2`.
///
/// For `|z| < 2` the series is summed by Horner's rule (26 terms: the first omitted term is below
/// `2^26/28! < 3e-22`); beyond, `(phi1(z) - 1)/z` loses at most a couple of bits because
/// `phi1(z) <= 0.44` there.
pub fn phi2(z: f64) -> f64 {
    if z.abs() < 2.0 {
        PHI2_COEFFS.iter().rev().fold(0.0, |acc, &c| acc * z + c)
    } else {
        (phi1(z) - 1.0) / z
    }
}

/// State and parameters of the rigid model.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Rigid {
    j: f64,
    b: f64,
    /// Angle (rad).
    pub(crate) theta: f64,
    /// Velocity (rad/s).
    pub(crate) omega: f64,
    /// Motor torque applied over the last step (N m) (0 before the first step).
    pub(crate) tau_applied: f64,
}

impl Rigid {
    pub(crate) fn new(j: f64, b: f64, theta0: f64, omega0: f64) -> Self {
        Self {
            j,
            b,
            theta: theta0,
            omega: omega0,
            tau_applied: 0.0,
        }
    }

    /// The state after a step of length `h` with `u = tau + tau_ext` held, without committing
    /// it: `(theta, omega)`.
    pub(crate) fn advance(&self, h: f64, u: f64) -> (f64, f64) {
        let z = -(self.b / self.j) * h;
        let p1 = phi1(z);
        let p2 = phi2(z);
        let acc = u / self.j;
        let omega = self.omega * z.exp() + acc * h * p1;
        let theta = self.theta + self.omega * h * p1 + acc * h * h * p2;
        (theta, omega)
    }

    /// Viscous torque `B omega` at the current state, the rigid model's friction output.
    pub(crate) fn viscous(&self) -> f64 {
        self.b * self.omega
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `phi2` by its definition in a range where the definition has no cancellation.
    #[test]
    fn phi2_matches_definition_where_it_is_well_conditioned() {
        for z in [-2.0f64, -3.5, -10.0, -100.0, -1e4] {
            let direct = (z.exp() - 1.0 - z) / (z * z);
            let got = phi2(z);
            assert!(
                ((got - direct) / direct).abs() < 4.0 * f64::EPSILON,
                "z = {z}: {got} vs {direct}"
            );
        }
    }

    /// Near 0 the series must agree with the quotient form on both sides of the switch at
    /// `|z| = 2`, and tend to 1/2.
    #[test]
    fn phi2_series_is_continuous_at_the_switch_and_tends_to_half() {
        let below = phi2(-2.0 + 1e-15);
        let above = (phi1(-2.0) - 1.0) / -2.0;
        assert!(((below - above) / above).abs() < 8.0 * f64::EPSILON);
        assert_eq!(phi2(0.0), 0.5);
        assert!((phi2(-1e-10) - (0.5 - 1e-10 / 6.0)).abs() < 1e-17);
    }

    #[test]
    fn phi_functions_have_the_right_limits() {
        assert_eq!(phi1(0.0), 1.0);
        assert_eq!(phi1(f64::NEG_INFINITY), 0.0);
        assert_eq!(phi2(f64::NEG_INFINITY), 0.0);
        assert!((phi1(-1e-12) - (1.0 - 0.5e-12)).abs() < 1e-18);
    }
}
