//! The motor torque over one step of the adaptive integrator, split into its limit and an
//! excess whose integrals are known in closed form, so that the integrator does not have to
//! resolve the current loop's transient (`integrator = 1`, see `crate::adaptive`).
//!
//! Over a step the command is held, so the current loop is solved exactly:
//! `tau_i(s) = u + E(s)`, `E(s) = dev e^{-s/tau_cur}`, with `dev = tau_i(0) - u`. The droop is
//! the cubic `droop(x) = x - a x^3/tau_sat^2`, so the motor torque is
//!
//! ```text
//! tau_m(s) = droop(u + E(s)) = droop(u) + phi(s),   phi = d1 E + d2 E^2 + d3 E^3,
//! d1 = 1 - 3 a u^2/tau_sat^2,   d2 = -3 a u/tau_sat^2,   d3 = -a/tau_sat^2,
//! ```
//!
//! and, with `tau_n = tau_cur/n` and `D_n = d_n dev^n`, its integrals are
//!
//! ```text
//! Phi1(s) = int_0^s phi   = sum_n D_n tau_n (1 - e^{-s/tau_n}),
//! Phi2(s) = int_0^s Phi1  = sum_n D_n tau_n (s - tau_n (1 - e^{-s/tau_n})).
//! ```
//!
//! The integrator advances `p = theta_m - Phi2/J_m` and `w = omega_m - Phi1/J_m` in place of
//! the motor angle and velocity (both start equal to them, `Phi1(0) = Phi2(0) = 0`):
//!
//! ```text
//! p' = w,   J_m w' = droop(u) - tau_s(delta, delta') - B_m omega_m - f_m(omega_m),
//! theta_m = p + Phi2/J_m,   omega_m = w + Phi1/J_m   (inside delta, delta' and f_m),
//! ```
//!
//! the same equations in other variables, with no approximation. Why: each new command starts
//! a transient of time constant `tau_cur` (0.2 ms) in the motor torque. Written in `omega_m` it
//! is the forcing `phi/J_m` itself, and a 5th-order step must resolve `e^{-s/tau_cur}`; written
//! in `w` it enters only through the belt and the friction, as `(k Phi2 + (c + f_m') Phi1)/J_m`,
//! once or twice integrated. With the defaults and the motor sliding (`f_m' = B_m`) that is
//! `k tau_cur^2/J_m + (c + B_m) tau_cur/J_m`, about 1/40 of `phi/J_m`, so the first step after
//! each new command is no longer bound by the transient; with the motor held by friction
//! (`f_m' = F_s/eps`) the transient stays, as it is then in the solution itself.

use crate::nonlinear::Coeffs;

/// The split of the motor torque over one step: `tau_m(s) = tbar + phi(s)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LagForcing {
    /// `droop(u)`, the torque the current loop settles to.
    pub(crate) tbar: f64,
    /// `D_n = d_n dev^n` (N m), the coefficients of `phi` in `q^n`, `q = e^{-s/tau_cur}`.
    d: [f64; 3],
    /// `D_n tau_n/J_m` (rad/s): `Phi1/J_m = sum_n c1_n (1 - q^n)`.
    c1: [f64; 3],
    /// `D_n tau_n^2/J_m` (rad): `Phi2/J_m = s sum_n c1_n - sum_n c2_n (1 - q^n)`.
    c2: [f64; 3],
    /// `sum_n c1_n`.
    c1_sum: f64,
    /// `1/J_m`.
    inv_j_m: f64,
}

/// The forcing's shift of the motor state at one time of the step: `Phi1/J_m` (rad/s) and
/// `Phi2/J_m` (rad).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Shift {
    pub(crate) omega: f64,
    pub(crate) theta: f64,
}

impl LagForcing {
    /// The split for the held saturated command `u` and the deviation `dev = tau_i - u` at the
    /// start of the step.
    pub(crate) fn new(co: &Coeffs, u: f64, dev: f64) -> Self {
        let d = co.droop_excess(u, dev);
        let c1 = [0, 1, 2].map(|n| d[n] * co.lag_tau[n]);
        let c2 = [0, 1, 2].map(|n| d[n] * co.lag_tau2[n]);
        Self {
            tbar: co.droop(u),
            d,
            c1,
            c2,
            c1_sum: c1[0] + c1[1] + c1[2],
            inv_j_m: co.inv_j_m,
        }
    }

    /// The shift at time `s` into the step, where `q = e^{-s/tau_cur}`.
    #[inline(always)]
    pub(crate) fn shift(&self, s: f64, q: f64) -> Shift {
        let q2 = q * q;
        let (o1, o2, o3) = (1.0 - q, 1.0 - q2, 1.0 - q2 * q);
        Shift {
            omega: self.c1[0] * o1 + self.c1[1] * o2 + self.c1[2] * o3,
            theta: self.c1_sum * s - (self.c2[0] * o1 + self.c2[1] * o2 + self.c2[2] * o3),
        }
    }

    /// `phi` (N m) where `q = e^{-s/tau_cur}`: the motor torque less `tbar`.
    pub(crate) fn excess_torque(&self, q: f64) -> f64 {
        let q2 = q * q;
        self.d[0] * q + self.d[1] * q2 + self.d[2] * q2 * q
    }

    /// `phi/J_m` (rad/s^2) where `q = e^{-s/tau_cur}`: what the motor's acceleration has on top
    /// of `w'`.
    pub(crate) fn excess_acceleration(&self, q: f64) -> f64 {
        self.excess_torque(q) * self.inv_j_m
    }

    /// `phi'(0)/J_m` (rad/s^3): the rate of change of the motor's acceleration at the start of
    /// the step through the torque, `-(D_1 + 2 D_2 + 3 D_3)/(tau_cur J_m)`.
    pub(crate) fn excess_jerk(&self, tau_cur: f64) -> f64 {
        -(self.d[0] + 2.0 * self.d[1] + 3.0 * self.d[2]) / tau_cur * self.inv_j_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{PlantModel, PlantParams};

    /// The split is exact: `tbar + phi` is the droop of the current-loop state, and `Phi1`,
    /// `Phi2` are the integrals of `phi/J_m` (checked against a fine trapezoidal quadrature).
    #[test]
    fn split_and_integrals_match_the_current_loop() {
        let p = PlantParams {
            model: PlantModel::TwoInertia,
            ..PlantParams::default()
        };
        let co = Coeffs::new(&p);
        for (u, dev) in [(3.0, -5.0), (-40.0, 80.0), (0.0, 1e-3), (44.6, -89.2)] {
            let lag = LagForcing::new(&co, u, dev);
            let h = 1e-3;
            let n = 200_000;
            let ds = h / f64::from(n);
            let (mut phi_int, mut phi1_int) = (0.0f64, 0.0f64);
            let mut prev = None::<(f64, f64)>;
            for i in 0..=n {
                let s = f64::from(i) * ds;
                let q = (-s / p.tau_cur).exp();
                let tau_m = co.droop(u + dev * q);
                assert!(
                    ((lag.tbar + lag.excess_torque(q)) - tau_m).abs()
                        <= 1e-12 * tau_m.abs().max(1.0),
                    "u {u} dev {dev} s {s}"
                );
                let phi = lag.excess_acceleration(q);
                let shift = lag.shift(s, q);
                if let Some((phi_prev, omega_prev)) = prev {
                    phi_int += 0.5 * ds * (phi + phi_prev);
                    phi1_int += 0.5 * ds * (shift.omega + omega_prev);
                }
                prev = Some((phi, shift.omega));
            }
            let end = lag.shift(h, (-h / p.tau_cur).exp());
            let scale = dev.abs() * p.tau_cur / p.j_m;
            assert!((end.omega - phi_int).abs() <= 1e-9 * scale, "{u} {dev}");
            assert!(
                (end.theta - phi1_int).abs() <= 1e-9 * scale * h,
                "{u} {dev}"
            );
            let start = lag.shift(0.0, 1.0);
            assert_eq!((start.omega, start.theta), (0.0, 0.0));
            // The rate of the excess at the start, against a central difference.
            let ds = 1e-9;
            let slope = (lag.excess_acceleration((-ds / p.tau_cur).exp())
                - lag.excess_acceleration((ds / p.tau_cur).exp()))
                / (2.0 * ds);
            let jerk = lag.excess_jerk(p.tau_cur);
            assert!((slope - jerk).abs() <= 1e-5 * jerk.abs(), "{slope} {jerk}");
        }
    }
}
