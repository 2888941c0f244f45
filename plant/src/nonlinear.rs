//! The belt-driven two-inertia joint: motor and link inertias, a belt with backlash of the
//! Modelica ElastoBacklash kind, Stribeck friction on both sides, a current-loop lag, droop of
//! the torque constant and encoder quantisation (all referred to the link side).
//!
//! ```text
//! J_m theta_m'' = tau_m - tau_s - B_m theta_m' - f_m(theta_m')
//! J_l theta_l'' = tau_s - B_l theta_l' - f_l(theta_l') + tau_ext
//! delta = theta_m - theta_l, delta_e = delta -+ b/2 outside the gap |delta| <= b/2, else 0
//! tau_c = k delta_e, tau_d = c delta'
//! tau_s = 0 in the gap
//! tau_s = (tau_c + tau_d <= 0) ? 0 : tau_c + min(tau_c, tau_d)    for delta >  b/2
//! tau_s = (tau_c + tau_d >= 0) ? 0 : tau_c + max(tau_c, tau_d)    for delta < -b/2
//! f(v)  = (F_c + (F_s - F_c) exp(-(v/v_s)^2)) tanh(v/eps),  F_s = Fs_ratio F_c
//! tau_i' = (clamp(tau_cmd, -tau_sat, tau_sat) - tau_i)/tau_cur
//! tau_m  = tau_i (1 - a (tau_i/tau_sat)^2)
//! theta  = q floor(theta_m/q + 1/2),  q = 2 pi/counts  (counts = 0: theta = theta_m)
//! ```
//!
//! Integration. The command is held over the communication step, so the current lag is a
//! linear ODE with a constant input and is solved exactly,
//! `tau_i(s) = u + (tau_i(0) - u) e^{-s/tau_cur}`; the mechanical four-state system sees the
//! motor torque as a known function of time. Solving the lag exactly removes `tau_cur` from
//! the stability limit (a tiny current time constant would otherwise force tiny substeps).
//! Two integrators advance the mechanics (the `integrator` parameter):
//!
//! - adaptive steps under error control, the Dormand-Prince 5(4) pair where the joint moves
//!   and RODAS4 where friction holds it, with the belt switches located as events (the
//!   default, in `crate::adaptive`);
//! - classic RK4 in `n` equal substeps (here), the reference: the substep is the largest `H/n`
//!   not above `min(h_max, 2.5 / rate_bound)`, where `rate_bound` bounds every eigenvalue of
//!   the linearised mechanics ([`crate::PlantParams::rate_bound`]) and 2.5 keeps `h lambda`
//!   inside the RK4 stability region in every direction of the left half-plane. It takes the
//!   same work every step and makes `n` a pure function of `H`, but needs 10 us substeps for
//!   1e-6 rad, because the belt contacts while friction holds the link cost it its order.

use std::f64::consts::TAU;

use crate::adaptive::Adaptive;
use crate::elementary::{exp_neg, tanh};
use crate::params::{Integrator, PlantParams, RK4_STABLE_RADIUS};

/// Mechanical state `(theta_m, omega_m, theta_l, omega_l)`.
pub(crate) type Mech = [f64; 4];

/// Magnitude below which a state value is set to 0 after each step (rad, rad/s, N m).
///
/// A motion dying out under friction decays exponentially, through the subnormal numbers,
/// and can settle on the smallest of them (`5e-324 (1 - a)` rounds back to `5e-324`): x86
/// takes about a hundred times as long for an operation on a subnormal, which made every
/// later step of a joint at rest about 15 times as costly. `1e-150` lies 140 orders of
/// magnitude below the encoder's count and keeps every product the right-hand side forms
/// (the Stribeck `(v/v_s)^2` above all) normal: `sqrt(f64::MIN_POSITIVE)` is `1.5e-154`.
pub(crate) const FLUSH_BELOW: f64 = 1e-150;

/// `v`, or 0 when `|v| < FLUSH_BELOW`.
#[inline]
pub(crate) fn flush(v: f64) -> f64 {
    if v.abs() < FLUSH_BELOW {
        0.0
    } else {
        v
    }
}

/// The state with each value below [`FLUSH_BELOW`] in magnitude set to 0.
#[inline]
pub(crate) fn flushed(x: Mech) -> Mech {
    x.map(flush)
}

/// `x + h sum_j w_j k_j`.
#[inline(always)]
pub(crate) fn combine<const N: usize>(x: &Mech, h: f64, w: [f64; N], k: [&Mech; N]) -> Mech {
    let mut out = *x;
    for i in 0..4 {
        let mut acc = 0.0;
        for j in 0..N {
            acc += w[j] * k[j][i];
        }
        out[i] += h * acc;
    }
    out
}

/// Parameters of the two-inertia model in the form the right-hand side uses.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Coeffs {
    b_m: f64,
    b_l: f64,
    pub(crate) k: f64,
    pub(crate) c: f64,
    pub(crate) half_gap: f64,
    fc_m: f64,
    fs_m: f64,
    /// `(v/v_s)^2` beyond which the Stribeck term `(F_s - F_c) exp(-(v/v_s)^2)` of the motor
    /// side is below half an ulp of `F_c` and so cannot change the friction (see
    /// [`stribeck_cut`]).
    cut_m: f64,
    fc_l: f64,
    fs_l: f64,
    /// The same for the link side.
    cut_l: f64,
    /// `1/v_s` and `1/eps`, so that no division sits on the dependency chain of an evaluation.
    inv_v_s: f64,
    inv_eps: f64,
    /// `1/J_m` and `1/J_l`.
    pub(crate) inv_j_m: f64,
    pub(crate) inv_j_l: f64,
    pub(crate) tau_sat: f64,
    droop: f64,
    /// `1/tau_sat^2`, for the expansion of the droop in [`Coeffs::droop_excess`].
    inv_sat2: f64,
    pub(crate) tau_cur: f64,
    /// The regularisation velocity `eps` of the friction's `tanh`.
    pub(crate) eps: f64,
    /// `tau_n/J_m` and `tau_n^2/J_m` with `tau_n = tau_cur/n`, `n = 1, 2, 3`: the time
    /// constants of the current loop's torque excess `e^{-n s/tau_cur}` (see `crate::lag`).
    pub(crate) lag_tau: [f64; 3],
    pub(crate) lag_tau2: [f64; 3],
    /// The friction's real rates near zero velocity, motor and link side (see
    /// [`Coeffs::real_rate`]).
    rate_m: RealRate,
    rate_l: RealRate,
    /// Quantisation step `2 pi/counts`, 0 for no quantisation.
    q: f64,
    /// `min(h_max, 2.5/rate_bound)`: the largest substep of the fixed-step RK4.
    pub(crate) h_sub: f64,
}

impl Coeffs {
    pub(crate) fn new(p: &PlantParams) -> Self {
        let (rate, _, _) = p.rate_bound();
        Self {
            b_m: p.b_m,
            b_l: p.b_l,
            k: p.k_belt,
            c: p.c_belt,
            half_gap: 0.5 * p.backlash,
            fc_m: p.fc_m,
            fs_m: p.fs_ratio * p.fc_m,
            cut_m: stribeck_cut(p.fc_m, p.fs_ratio * p.fc_m),
            fc_l: p.fc_l,
            fs_l: p.fs_ratio * p.fc_l,
            cut_l: stribeck_cut(p.fc_l, p.fs_ratio * p.fc_l),
            inv_v_s: 1.0 / p.v_s,
            inv_eps: 1.0 / p.eps,
            inv_j_m: 1.0 / p.j_m,
            inv_j_l: 1.0 / p.j_l,
            tau_sat: p.tau_sat,
            droop: p.droop,
            inv_sat2: 1.0 / (p.tau_sat * p.tau_sat),
            tau_cur: p.tau_cur,
            eps: p.eps,
            rate_m: RealRate::new(p, p.fc_m, p.b_m, p.j_m),
            rate_l: RealRate::new(p, p.fc_l, p.b_l, p.j_l),
            lag_tau: [1.0, 2.0, 3.0].map(|n| p.tau_cur / n / p.j_m),
            lag_tau2: [1.0, 2.0, 3.0].map(|n| (p.tau_cur / n) * (p.tau_cur / n) / p.j_m),
            q: if p.counts == 0 {
                0.0
            } else {
                TAU / f64::from(p.counts)
            },
            h_sub: p.h_max.min(RK4_STABLE_RADIUS / rate),
        }
    }

    /// Belt torque `tau_s(delta, delta')` (positive: the motor drives the link forward).
    pub(crate) fn belt(&self, delta: f64, delta_dot: f64) -> f64 {
        if delta > self.half_gap {
            let tau_c = self.k * (delta - self.half_gap);
            let tau_d = self.c * delta_dot;
            if tau_c + tau_d <= 0.0 {
                0.0
            } else {
                tau_c + tau_c.min(tau_d)
            }
        } else if delta < -self.half_gap {
            let tau_c = self.k * (delta + self.half_gap);
            let tau_d = self.c * delta_dot;
            if tau_c + tau_d >= 0.0 {
                0.0
            } else {
                tau_c + tau_c.max(tau_d)
            }
        } else {
            0.0
        }
    }

    /// Stribeck friction `f(v) = (F_c + (F_s - F_c) exp(-(v/v_s)^2)) tanh(v/eps)`.
    ///
    /// Beyond `cut` the exponential is not evaluated: the sum it would enter rounds to `F_c`
    /// anyway, so the value is the same to the bit and the cost of a sliding evaluation drops
    /// by the exponential.
    #[inline(always)]
    fn stribeck(&self, fc: f64, fs: f64, cut: f64, v: f64) -> f64 {
        let r = v * self.inv_v_s;
        let r2 = r * r;
        let level = if r2 > cut {
            fc
        } else {
            fc + (fs - fc) * exp_neg(-r2)
        };
        level * tanh(v * self.inv_eps)
    }

    /// One side's friction `f(v) = B v + L T` (as [`Coeffs::friction_m`] computes it, to the
    /// bit) and its slope: with `L = F_c + (F_s - F_c) e^{-r^2}`, `r = v/v_s`, and
    /// `T = tanh(v/eps)`, `f' = B + L (1 - T^2)/eps - 2 (F_s - F_c) e^{-r^2} r T/v_s`. Beyond
    /// the cut of [`Coeffs::stribeck`] the exponential's terms are dropped, as they are in `f`.
    #[inline(always)]
    fn friction_with_slope(&self, fc: f64, fs: f64, cut: f64, b: f64, v: f64) -> (f64, f64) {
        let r = v * self.inv_v_s;
        let r2 = r * r;
        let (level, level_slope) = if r2 > cut {
            (fc, 0.0)
        } else {
            let g = (fs - fc) * exp_neg(-r2);
            (fc + g, -2.0 * g * r * self.inv_v_s)
        };
        let t = tanh(v * self.inv_eps);
        (
            b * v + level * t,
            b + level * (1.0 - t * t) * self.inv_eps + level_slope * t,
        )
    }

    /// Motor-side friction torque, viscous plus Stribeck.
    #[inline(always)]
    pub(crate) fn friction_m(&self, v: f64) -> f64 {
        self.b_m * v + self.stribeck(self.fc_m, self.fs_m, self.cut_m, v)
    }

    /// Link-side friction torque, viscous plus Stribeck.
    #[inline(always)]
    pub(crate) fn friction_l(&self, v: f64) -> f64 {
        self.b_l * v + self.stribeck(self.fc_l, self.fs_l, self.cut_l, v)
    }

    /// Motor torque from the current-loop state: `tau_i (1 - a (tau_i/tau_sat)^2)`.
    pub(crate) fn droop(&self, tau_i: f64) -> f64 {
        let r = tau_i / self.tau_sat;
        tau_i * (1.0 - self.droop * r * r)
    }

    /// The motor torque in excess of its limit, as a polynomial in the current-loop deviation:
    /// `droop(u + E) - droop(u) = d1 E + d2 E^2 + d3 E^3` with `d1 = 1 - 3 a u^2/tau_sat^2`,
    /// `d2 = -3 a u/tau_sat^2`, `d3 = -a/tau_sat^2` (the droop is the cubic
    /// `x - a x^3/tau_sat^2`). Returns `[d1 dev, d2 dev^2, d3 dev^3]`, the coefficients of
    /// `q, q^2, q^3` when `E = dev q`.
    pub(crate) fn droop_excess(&self, u: f64, dev: f64) -> [f64; 3] {
        let a = self.droop * self.inv_sat2;
        [
            (1.0 - 3.0 * a * u * u) * dev,
            -3.0 * a * u * dev * dev,
            -a * dev * dev * dev,
        ]
    }

    /// Bound on the real eigenvalues of the linearised mechanics (1/s) from the friction of the
    /// motor (`motor`) or the link side, at any velocity at least `z eps` from zero. It uses
    /// `sech^2 z <= 1/(1 + z^2/2 + z^4/24 + z^6/720)^2` (a truncated series of `cosh` is below
    /// it), within 3 % of `sech^2` up to `z = 3`.
    pub(crate) fn real_rate(&self, motor: bool, z: f64) -> f64 {
        let r = if motor { self.rate_m } else { self.rate_l };
        let z2 = z * z;
        let cosh = 1.0 + z2 * (0.5 + z2 * (1.0 / 24.0 + z2 * (1.0 / 720.0)));
        r.base + r.peak / (cosh * cosh)
    }

    /// Saturated command `clamp(tau_cmd, -tau_sat, tau_sat)`.
    pub(crate) fn saturate(&self, tau_cmd: f64) -> f64 {
        tau_cmd.clamp(-self.tau_sat, self.tau_sat)
    }

    /// Encoder reading `q floor(theta_m/q + 1/2)`. Beyond `2^52` counts from zero an `f64`
    /// angle cannot resolve one count any more, and the reading is the angle itself (this also
    /// keeps the reading finite whenever the angle is).
    pub(crate) fn quantise(&self, theta_m: f64) -> f64 {
        if self.q == 0.0 {
            return theta_m;
        }
        let counts = theta_m / self.q;
        if counts.abs() >= 4_503_599_627_370_496.0 {
            theta_m
        } else {
            self.q * (counts + 0.5).floor()
        }
    }

    /// [`Coeffs::rhs`] and, from the same exponentials and `tanh`, the friction slopes
    /// `(f_m'(omega_m), f_l'(omega_l))` there (see [`Coeffs::friction_with_slope`]); the derivative
    /// is the same to the bit.
    #[inline(always)]
    pub(crate) fn rhs_with_slopes(&self, x: &Mech, tau_m: f64, tau_ext: f64) -> (Mech, (f64, f64)) {
        let [theta_m, omega_m, theta_l, omega_l] = *x;
        let tau_s = self.belt(theta_m - theta_l, omega_m - omega_l);
        let (f_m, slope_m) =
            self.friction_with_slope(self.fc_m, self.fs_m, self.cut_m, self.b_m, omega_m);
        let (f_l, slope_l) =
            self.friction_with_slope(self.fc_l, self.fs_l, self.cut_l, self.b_l, omega_l);
        let acc_m = (tau_m - tau_s - f_m) * self.inv_j_m;
        let acc_l = (tau_s - f_l + tau_ext) * self.inv_j_l;
        ([omega_m, acc_m, omega_l, acc_l], (slope_m, slope_l))
    }

    /// The friction slopes `(f_m'(omega_m), f_l'(omega_l))` at the state `x`.
    pub(crate) fn friction_slopes(&self, x: &Mech) -> (f64, f64) {
        (
            self.friction_with_slope(self.fc_m, self.fs_m, self.cut_m, self.b_m, x[1])
                .1,
            self.friction_with_slope(self.fc_l, self.fs_l, self.cut_l, self.b_l, x[3])
                .1,
        )
    }

    /// Time derivative of the mechanical state for motor torque `tau_m`.
    // Inlined into the integrators: a call per evaluation, with the state returned through
    // memory, cost a fifth of the adaptive integrator's time.
    #[inline(always)]
    pub(crate) fn rhs(&self, x: &Mech, tau_m: f64, tau_ext: f64) -> Mech {
        let [theta_m, omega_m, theta_l, omega_l] = *x;
        let tau_s = self.belt(theta_m - theta_l, omega_m - omega_l);
        let acc_m = (tau_m - tau_s - self.friction_m(omega_m)) * self.inv_j_m;
        let acc_l = (tau_s - self.friction_l(omega_l) + tau_ext) * self.inv_j_l;
        [omega_m, acc_m, omega_l, acc_l]
    }

    /// One classic RK4 substep of length `h`; the motor torque is given at the start, the
    /// middle and the end of the substep (from the exact current-lag solution).
    pub(crate) fn rk4(&self, x: &Mech, h: f64, tau_m: [f64; 3], tau_ext: f64) -> Mech {
        let stage = |base: &Mech, k: &Mech, a: f64| -> Mech {
            [
                base[0] + a * k[0],
                base[1] + a * k[1],
                base[2] + a * k[2],
                base[3] + a * k[3],
            ]
        };
        let k1 = self.rhs(x, tau_m[0], tau_ext);
        let k2 = self.rhs(&stage(x, &k1, 0.5 * h), tau_m[1], tau_ext);
        let k3 = self.rhs(&stage(x, &k2, 0.5 * h), tau_m[1], tau_ext);
        let k4 = self.rhs(&stage(x, &k3, h), tau_m[2], tau_ext);
        let w = h / 6.0;
        let mut out = *x;
        for i in 0..4 {
            out[i] += w * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out
    }
}

/// The parts of the bound on the real eigenvalues of the linearised mechanics that one side's
/// friction contributes (see [`PlantParams::rate_bound`]): `|lambda| <= c/J_r + (B + |f'(v)|)/J`
/// with `|f'(v)| <= max(F_s, F_c) sech^2(v/eps)/eps + |F_s - F_c| sqrt(2/e)/v_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct RealRate {
    /// `c/J_r + (B + |F_s - F_c| sqrt(2/e)/v_s)/J` (1/s): the part that does not depend on `v`.
    base: f64,
    /// `max(F_s, F_c)/(eps J)` (1/s): the `tanh` slope at rest.
    peak: f64,
}

impl RealRate {
    fn new(p: &PlantParams, fc: f64, b: f64, j: f64) -> Self {
        let fs = p.fs_ratio * fc;
        let inv_jr = 1.0 / p.j_m + 1.0 / p.j_l;
        Self {
            base: p.c_belt * inv_jr
                + (b + (fs - fc).abs() * (2.0 / std::f64::consts::E).sqrt() / p.v_s) / j,
            peak: fs.max(fc) / (p.eps * j),
        }
    }
}

/// The `(v/v_s)^2` beyond which `F_c + (F_s - F_c) exp(-(v/v_s)^2)` rounds to `F_c`.
///
/// A term below half an ulp of `F_c` leaves the sum at `F_c` (round to nearest), and
/// `ulp(F_c) >= 2^-52 F_c`, so `|F_s - F_c| e^{-r2} < 2^-54 F_c`, that is
/// `r2 > ln(|F_s - F_c|/F_c) + 54 ln 2`, is enough. With `F_c = 0` the term itself must vanish:
/// `exp` is exactly 0 beyond 746. With `F_s = F_c` it is 0 everywhere.
fn stribeck_cut(fc: f64, fs: f64) -> f64 {
    let d = (fs - fc).abs();
    if d == 0.0 {
        0.0
    } else if fc == 0.0 {
        746.0
    } else {
        ((d / fc).ln() + 54.0 * std::f64::consts::LN_2).min(746.0)
    }
}

/// State of the two-inertia model.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TwoInertia {
    pub(crate) co: Coeffs,
    /// `(theta_m, omega_m, theta_l, omega_l)`.
    pub(crate) x: Mech,
    /// Current-loop state `tau_i` (N m) (torque before droop).
    pub(crate) tau_i: f64,
    /// The adaptive integrator, `None` for the fixed-step RK4.
    pub(crate) adaptive: Option<Adaptive>,
    /// Step size proposed for the next step by the adaptive integrator (s); 0 (or any value
    /// not above 0) when there is none yet. Part of the saved state.
    pub(crate) h_next: f64,
}

/// How far a two-inertia step got.
pub(crate) enum Advance {
    /// All substeps done.
    Completed,
    /// The state stopped being finite in substep `good` (0-based); the state is that after
    /// `good` substeps.
    Diverged { good: u64 },
}

impl TwoInertia {
    pub(crate) fn new(p: &PlantParams) -> Self {
        Self {
            co: Coeffs::new(p),
            x: [p.theta0, p.omega0, p.theta0 - p.delta0, p.omega0],
            tau_i: 0.0,
            adaptive: match p.integrator {
                Integrator::FixedRk4 => None,
                Integrator::Adaptive => Some(Adaptive::new(p)),
            },
            h_next: 0.0,
        }
    }

    /// Integrates `n` substeps of length `hs` with the command and the external torque held.
    /// Commits every finite substep and stops at the first one that is not.
    pub(crate) fn advance(&mut self, n: u64, hs: f64, tau_cmd: f64, tau_ext: f64) -> Advance {
        let u = self.co.saturate(tau_cmd);
        // tau_i(s) = u + (tau_i(0) - u) e^{-s/tau_cur}: the decay factors over half and a whole
        // substep are the same for every substep of the step.
        let decay_half = (-0.5 * hs / self.co.tau_cur).exp();
        let decay_full = (-hs / self.co.tau_cur).exp();
        for k in 0..n {
            let dev = self.tau_i - u;
            let tau_i_half = u + dev * decay_half;
            let tau_i_end = u + dev * decay_full;
            let tau_m = [
                self.co.droop(self.tau_i),
                self.co.droop(tau_i_half),
                self.co.droop(tau_i_end),
            ];
            let next = self.co.rk4(&self.x, hs, tau_m, tau_ext);
            if !(next.iter().all(|v| v.is_finite()) && tau_i_end.is_finite()) {
                return Advance::Diverged { good: k };
            }
            self.x = flushed(next);
            self.tau_i = flush(tau_i_end);
        }
        Advance::Completed
    }

    /// Belt torque at the current state.
    pub(crate) fn tau_belt(&self) -> f64 {
        self.co.belt(self.x[0] - self.x[2], self.x[1] - self.x[3])
    }

    /// Total friction torque (viscous and Stribeck, motor and link side) at the current state.
    pub(crate) fn tau_friction(&self) -> f64 {
        self.co.friction_m(self.x[1]) + self.co.friction_l(self.x[3])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn coeffs() -> Coeffs {
        Coeffs::new(&PlantParams {
            backlash: 1e-2,
            ..PlantParams::default()
        })
    }

    /// The belt law: no torque in the gap, spring-limited damping at contact, no pulling.
    #[test]
    fn belt_law_cases() {
        let co = coeffs();
        let (k, c) = (2000.0, 0.21);
        // In the gap, whatever the relative velocity.
        assert_eq!(co.belt(4.9e-3, 100.0), 0.0);
        assert_eq!(co.belt(-4.9e-3, -100.0), 0.0);
        // Just past contact and closing fast: the damping part is limited to the spring part.
        let delta = 5e-3 + 1e-6;
        let de = delta - 5e-3;
        assert_eq!(co.belt(delta, 10.0), 2.0 * k * de);
        assert_eq!(co.belt(-delta, -10.0), -2.0 * k * de);
        // Deep in contact, slow: spring plus damper.
        let got = co.belt(6e-3, 0.1);
        assert!((got - (k * 1e-3 + c * 0.1)).abs() < 1e-12);
        // Opening so fast that spring plus damper would pull: no torque.
        assert_eq!(co.belt(delta, -1.0), 0.0);
        assert_eq!(co.belt(-delta, 1.0), 0.0);
    }

    /// Continuity at contact: the torque tends to 0 as delta_e -> 0 from either side for any
    /// relative velocity, which is what keeps RK4 at full order across contacts.
    #[test]
    fn belt_torque_is_continuous_at_contact() {
        let co = coeffs();
        for &v in &[-5.0, -0.1, 0.0, 0.1, 5.0] {
            for &delta in &[5e-3 + 1e-9, 5e-3 + 1e-12] {
                // |tau_s| <= 2 k delta_e: the torque vanishes with the penetration.
                let bound = 2.0 * 2000.0 * (delta - 5e-3);
                assert!(co.belt(delta, v).abs() <= bound, "v = {v}, delta = {delta}");
                assert!(
                    co.belt(-delta, v).abs() <= bound,
                    "v = {v}, delta = -{delta}"
                );
            }
        }
    }

    /// The cut of the Stribeck exponential changes no friction value, to the bit, whatever the
    /// ratio of static to Coulomb friction.
    #[test]
    fn stribeck_cut_is_exact() {
        for (fc, ratio) in [
            (0.08, 1.5),
            (0.02, 0.3),
            (0.0, 1.0),
            (1e-3, 100.0),
            (0.5, 1.0),
        ] {
            let p = PlantParams {
                fc_l: fc,
                fs_ratio: ratio,
                ..PlantParams::default()
            };
            let co = Coeffs::new(&p);
            let fs = ratio * fc;
            for i in 0..20_000 {
                let v = 1e-4 * f64::from(i) * (1.0 + 1e-3 * f64::from(i % 7));
                // The plant multiplies by the reciprocals of v_s and eps, and takes its own
                // `exp` and `tanh`.
                let r = v * (1.0 / p.v_s);
                let full =
                    p.b_l * v + (fc + (fs - fc) * exp_neg(-(r * r))) * tanh(v * (1.0 / p.eps));
                assert_eq!(
                    co.friction_l(v).to_bits(),
                    full.to_bits(),
                    "fc {fc}, ratio {ratio}, v {v}"
                );
            }
        }
    }

    #[test]
    fn stribeck_friction_values() {
        let co = coeffs();
        // Far above eps and v_s: Coulomb level plus viscous.
        let v = 10.0;
        assert!((co.friction_l(v) - (0.05 * v + 0.08)).abs() < 1e-12);
        // Just above eps, well below v_s: close to the static level 1.5 * 0.08.
        let v = 0.01;
        let expected = 0.05 * v + (0.08 + 0.04 * (-0.04f64).exp()) * 10f64.tanh();
        assert!((co.friction_l(v) - expected).abs() < 1e-15);
        // Odd in v.
        assert_eq!(co.friction_m(-0.3), -co.friction_m(0.3));
        assert_eq!(co.friction_m(0.0), 0.0);
    }

    /// Largest eigenvalue magnitude of the mechanical Jacobian at `x` (central differences).
    fn spectral_radius(co: &Coeffs, x: &Mech) -> f64 {
        let mut jac = nalgebra::Matrix4::<f64>::zeros();
        for j in 0..4 {
            let d = 1e-7 * x[j].abs().max(1e-6);
            let (mut xp, mut xm) = (*x, *x);
            xp[j] += d;
            xm[j] -= d;
            let (fp, fm) = (co.rhs(&xp, 0.0, 0.0), co.rhs(&xm, 0.0, 0.0));
            for i in 0..4 {
                jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * d);
            }
        }
        jac.complex_eigenvalues()
            .iter()
            .map(|l| l.norm())
            .fold(0.0, f64::max)
    }

    /// `rate_bound` bounds every eigenvalue of the linearised mechanics, in every regime of the
    /// belt law (gap, spring plus damper, spring-limited damping) and of the friction (at rest,
    /// around `eps`, around `v_s`, sliding), for soft, stiff and overdamped belts. It is also
    /// not wildly pessimistic: somewhere it is within a factor 2 of the true radius.
    #[test]
    fn rate_bound_bounds_the_linearised_eigenvalues() {
        let base = PlantParams {
            model: crate::PlantModel::TwoInertia,
            ..PlantParams::default()
        };
        // (parameters, whether the bound should be within a factor 2 somewhere). With
        // `Fs_ratio < 1` the bound uses `F_c/eps` while the slope at rest is `F_s/eps`, so it is
        // pessimistic by `1/Fs_ratio` there, which is safe.
        let sets = [
            (base, true),
            (
                PlantParams {
                    k_belt: 1e7,
                    ..base
                },
                true,
            ),
            (
                PlantParams {
                    c_belt: 50.0,
                    ..base
                },
                true,
            ),
            (PlantParams { eps: 1e-5, ..base }, true),
            (
                PlantParams {
                    eps: 1e-5,
                    fs_ratio: 0.3,
                    ..base
                },
                false,
            ),
        ];
        // (delta, delta') beyond the gap of 1e-3: spring + damper, spring-limited, and in the
        // gap.
        let belt_states = [(2e-3, 1e-4), (5.001e-4, 0.5), (1e-4, 0.3)];
        let speeds = [0.0, 3e-4, 1e-3, 0.03, 0.05, 1.0];
        for (p, tight) in sets {
            let co = Coeffs::new(&p);
            let (bound, _, _) = p.rate_bound();
            let mut tightest = 0.0f64;
            for (delta, ddelta) in belt_states {
                for v in speeds {
                    let x = [delta, v + ddelta, 0.0, v];
                    let rho = spectral_radius(&co, &x);
                    assert!(
                        rho <= bound * (1.0 + 1e-6),
                        "{p:?} at {x:?}: {rho} > {bound}"
                    );
                    tightest = tightest.max(rho / bound);
                }
            }
            assert!(
                !tight || tightest > 0.5,
                "bound {bound} is loose: best ratio {tightest}"
            );
        }
    }

    #[test]
    fn encoder_reading_rounds_to_nearest_count() {
        let co = Coeffs::new(&PlantParams {
            counts: 1000,
            ..PlantParams::default()
        });
        let q = TAU / 1000.0;
        assert_eq!(co.quantise(0.49 * q), 0.0);
        assert_eq!(co.quantise(0.51 * q), q);
        assert_eq!(co.quantise(-0.51 * q), -q);
        assert_eq!(co.quantise(1e300), 1e300);
        let none = Coeffs::new(&PlantParams {
            counts: 0,
            ..PlantParams::default()
        });
        assert_eq!(none.quantise(0.123_456_789), 0.123_456_789);
    }
}
