//! Adaptive integration of the two-inertia mechanics (`integrator = 1`, the default): the
//! Dormand-Prince 5(4) pair with error control, its step capped by the stability bound of the
//! parameters, and the switches of the belt law located as events so that no step straddles
//! one.
//!
//! The mechanical state is advanced with the motor torque from the exact current-lag solution
//! (as in the fixed-step RK4). The error of each step is the difference between the 5th- and
//! the embedded 4th-order solution, in the max norm over the four states (angles in rad,
//! velocities in rad/s); a step is accepted when it is at most `tol`, and the 5th-order
//! solution is kept. The next step is `h min(5, 0.9 err^(-1/5))`, never above the cap.
//!
//! The cap. `min(0.95/spring, 3.2/damped)` with the two halves of
//! [`PlantParams::rate_bound`]: complex eigenvalues of the linearised mechanics have
//! `|lambda| <= spring` and real ones lie in `[-damped, 0]`, and the stability region of the
//! pair holds the half-disc of radius 0.99 and the real interval `[-3.31, 0]`. So every step
//! is stable for the linearisation anywhere in the state space, stick-slip included, and the
//! controller never has to find the stability limit by rejections. With the defaults the cap
//! is 107 us (the friction slope at rest `F_s/eps` over `J_l`), and the error at the cap is far
//! below `tol` except near the switches: the cost of a step is nearly constant.
//!
//! Events. The belt torque is continuous in the state but its slope jumps where the law
//! switches: at the edges of the gap (`delta = +-b/2`), where the damping part starts or stops
//! being limited by the spring part (`tau_d = tau_c`) and where the belt would start pulling
//! (`tau_c + tau_d = 0`). A step across such a switch loses the order of the method (without
//! events the error stalls at 2e-7 to 3e-7 rad on the accuracy chirp whatever `tol`). So after
//! a step passes the error test, the belt regime at its end is compared with the regime at
//! its start; if they differ, the first change along the step is located by bisection on the
//! cubic Hermite interpolant of `delta` and `delta'` (from the state and its derivative at
//! both ends, which the FSAL pair has anyway), and the step is redone to just past the switch.
//! The step after starts in the new regime.
//!
//! State carried from one communication step to the next: only the proposed step size, which
//! is part of the saved state (`h_next`), so that a restored plant continues bit-identically.

use crate::nonlinear::{flush, flushed, Coeffs, Mech};
use crate::params::PlantParams;

/// Half-disc radius kept inside the stability region of the 5th-order Dormand-Prince solution
/// (the region holds the half-disc of radius 0.99 in the left half-plane).
pub(crate) const DP5_STABLE_RADIUS: f64 = 0.95;

/// Real interval kept inside that region (it reaches -3.307 on the real axis).
pub(crate) const DP5_STABLE_INTERVAL: f64 = 3.2;

/// `0.9^5`: the safety factor of the step-size update raised to the power of the update.
const SAFETY_POW: f64 = 0.590_49;

/// Relative part of the error scale, `2^-40`: the tolerance never asks for an accuracy of less
/// than about 4000 ulps of the values, which keeps huge states from forcing endless rejections.
const REL_FLOOR: f64 = 9.094_947_017_729_282e-13;

/// Bisection iterations of the event location: the switch is placed within `2^-12` of the
/// step that crosses it.
const LOCATE_ITERATIONS: u32 = 12;

/// Most attempted steps in one communication step before the plant gives up (reported as a
/// divergence at the time reached); the same number as the limit on fixed substeps.
const MAX_ATTEMPTS: u64 = crate::plant::MAX_SUBSTEPS;

/// One attempted step: the new state, the derivative there (FSAL), the difference of the 5th-
/// and the 4th-order solution, and the current-lag deviation at the end.
struct Trial {
    x1: Mech,
    f1: Mech,
    e: Mech,
    dev1: f64,
}

/// `x + h sum_j w_j k_j`.
fn combine<const N: usize>(x: &Mech, h: f64, w: [f64; N], k: [&Mech; N]) -> Mech {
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

/// One Dormand-Prince 5(4) step of `h` from `x`, where the derivative is `f0`: seven stages,
/// the last evaluated at the new solution and reused as the first of the next step (FSAL), so
/// six evaluations per step. The motor torque at the stage time `s` is
/// `droop(u + dev e^{-s/tau_cur})`.
fn dp54(co: &Coeffs, x: &Mech, f0: &Mech, u: f64, dev: f64, h: f64, tau_ext: f64) -> Trial {
    // Decay of the current-lag deviation to the stage times 0.2 h, 0.3 h, 0.8 h, 8/9 h and h,
    // from powers of e^{-0.1 h/tau_cur} (and one more exponential for 8/9).
    let q = (-0.1 * h / co.tau_cur).exp();
    let q2 = q * q;
    let q3 = q2 * q;
    let q4 = q2 * q2;
    let q8 = q4 * q4;
    let lag = |decay: f64| co.droop(u + dev * decay);
    let f2 = co.rhs(&combine(x, h, [0.2], [f0]), lag(q2), tau_ext);
    let f3 = co.rhs(
        &combine(x, h, [3.0 / 40.0, 9.0 / 40.0], [f0, &f2]),
        lag(q3),
        tau_ext,
    );
    let f4 = co.rhs(
        &combine(
            x,
            h,
            [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
            [f0, &f2, &f3],
        ),
        lag(q8),
        tau_ext,
    );
    let f5 = co.rhs(
        &combine(
            x,
            h,
            [
                19372.0 / 6561.0,
                -25360.0 / 2187.0,
                64448.0 / 6561.0,
                -212.0 / 729.0,
            ],
            [f0, &f2, &f3, &f4],
        ),
        lag((-8.0 / 9.0 * h / co.tau_cur).exp()),
        tau_ext,
    );
    let d_end = dev * (q8 * q2);
    let tau_end = co.droop(u + d_end);
    let f6 = co.rhs(
        &combine(
            x,
            h,
            [
                9017.0 / 3168.0,
                -355.0 / 33.0,
                46732.0 / 5247.0,
                49.0 / 176.0,
                -5103.0 / 18656.0,
            ],
            [f0, &f2, &f3, &f4, &f5],
        ),
        tau_end,
        tau_ext,
    );
    let x1 = combine(
        x,
        h,
        [
            35.0 / 384.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
        [f0, &f3, &f4, &f5, &f6],
    );
    let f1 = co.rhs(&x1, tau_end, tau_ext);
    let e = combine(
        &[0.0; 4],
        h,
        [
            71.0 / 57600.0,
            -71.0 / 16695.0,
            71.0 / 1920.0,
            -17253.0 / 339200.0,
            22.0 / 525.0,
            -1.0 / 40.0,
        ],
        [f0, &f3, &f4, &f5, &f6, &f1],
    );
    Trial {
        x1,
        f1,
        e,
        dev1: d_end,
    }
}

/// Belt regime: which formula of the law applies (`0` in the gap; `+-1` spring plus damper,
/// `+-2` damping limited by the spring, `+-3` no torque because the belt would pull; the sign
/// is the side of the gap).
fn regime(co: &Coeffs, delta: f64, ddelta: f64) -> i8 {
    let half = co.half_gap;
    let (side, tau_c) = if delta > half {
        (1, co.k * (delta - half))
    } else if delta < -half {
        (-1, co.k * (delta + half))
    } else {
        return 0;
    };
    let tau_d = co.c * ddelta;
    let s = f64::from(side);
    if s * (tau_c + tau_d) <= 0.0 {
        3 * side
    } else if s * tau_c <= s * tau_d {
        2 * side
    } else {
        side
    }
}

/// Cubic Hermite interpolation on `[0, 1]` from values `y0, y1` and derivatives `d0, d1`
/// (already multiplied by the step length).
fn hermite(y0: f64, d0: f64, y1: f64, d1: f64, s: f64) -> f64 {
    let s2 = s * s;
    let s3 = s2 * s;
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    h00 * y0 + h10 * d0 + h01 * y1 + h11 * d1
}

/// The adaptive integrator's settings, from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Adaptive {
    /// Error tolerance (rad, rad/s).
    pub(crate) tol: f64,
    /// Largest step (s), the stability cap (see the module documentation).
    pub(crate) h_cap: f64,
}

/// The largest step of the adaptive integrator for the parameters `p`:
/// `min(0.95/spring, 3.2/damped)`, with `spring = sqrt(2 k/J_r)` bounding the complex
/// eigenvalues of the linearised mechanics and `damped = c/J_r + max` of the friction rates
/// `(B + max(F_s, F_c)/eps + |F_s - F_c| sqrt(2/e)/v_s)/J` of the two sides bounding the real
/// ones (the two halves of [`PlantParams::rate_bound`]).
pub(crate) fn stability_cap(p: &PlantParams) -> f64 {
    let inv_jr = 1.0 / p.j_m + 1.0 / p.j_l;
    let spring = (2.0 * p.k_belt * inv_jr).sqrt();
    let side = |fc: f64, b: f64, j: f64| {
        let fs = p.fs_ratio * fc;
        let slope =
            fs.max(fc) / p.eps + (fs - fc).abs() * (2.0 / std::f64::consts::E).sqrt() / p.v_s;
        (b + slope) / j
    };
    let damped = p.c_belt * inv_jr + side(p.fc_m, p.b_m, p.j_m).max(side(p.fc_l, p.b_l, p.j_l));
    (DP5_STABLE_RADIUS / spring)
        .min(DP5_STABLE_INTERVAL / damped)
        .min(MAX_STEP)
}

/// Upper bound on the step (s), for parameter sets with no stiffness at all (no belt, no
/// friction, no damping), so that the proposed step stays finite.
const MAX_STEP: f64 = 1.0;

/// The outcome of one communication step of the adaptive integrator.
pub(crate) enum AdaptiveAdvance {
    /// The whole step was integrated.
    Completed,
    /// The state stopped being finite (or the tolerance could not be met in
    /// [`MAX_ATTEMPTS`] attempts); the state is that at `advanced` seconds into the step.
    Diverged { advanced: f64 },
}

/// Mutable state the adaptive integrator works on during one communication step.
pub(crate) struct Work<'a> {
    pub(crate) co: &'a Coeffs,
    pub(crate) x: &'a mut Mech,
    pub(crate) tau_i: &'a mut f64,
    pub(crate) h_next: &'a mut f64,
}

impl Adaptive {
    pub(crate) fn new(p: &PlantParams) -> Self {
        Self {
            tol: p.tol,
            h_cap: stability_cap(p),
        }
    }

    /// Error norm of the difference `e` between the two solutions, in units of the tolerance:
    /// `max |e_i| / (tol + 2^-40 max |x_i|)` (one scale for all four states, so one division).
    fn error(&self, e: &Mech, x1: &Mech) -> f64 {
        let mut worst = 0.0f64;
        let mut size = 0.0f64;
        for i in 0..4 {
            worst = worst.max(e[i].abs());
            size = size.max(x1[i].abs());
        }
        worst / (self.tol + REL_FLOOR * size)
    }

    /// Integrates one communication step of length `h_total` with the command and the external
    /// torque held.
    pub(crate) fn advance(
        &self,
        w: Work<'_>,
        h_total: f64,
        tau_cmd: f64,
        tau_ext: f64,
    ) -> AdaptiveAdvance {
        let co = w.co;
        let u = co.saturate(tau_cmd);
        // tau_i = u + dev, with dev decaying as e^{-s/tau_cur} (exact).
        let mut dev = *w.tau_i - u;
        let mut x = *w.x;
        let mut t = 0.0;
        let mut h = if *w.h_next > 0.0 {
            *w.h_next
        } else {
            self.h_cap
        }
        .min(self.h_cap);
        let mut f0 = co.rhs(&x, co.droop(u + dev), tau_ext);
        // The proposal as of the last accepted step: what a stop leaves in `h_next`, so that a
        // step that integrates nothing changes nothing.
        let mut h_accepted = *w.h_next;
        // The step length before a cut to an event (0: the current attempt is not such a cut).
        let mut before_cut = 0.0;
        let mut attempts = 0u64;
        let step_end = h_total * (1.0 - 1e-12);
        while t < h_total {
            attempts += 1;
            if attempts > MAX_ATTEMPTS {
                return stop(w, x, u + dev, h_accepted, t);
            }
            let last = t + h >= step_end;
            let hs = if last { h_total - t } else { h };
            let Trial { x1, f1, e, dev1 } = dp54(co, &x, &f0, u, dev, hs, tau_ext);
            let err = self.error(&e, &x1);
            let finite = x1.iter().chain(f1.iter()).all(|v| v.is_finite()) && dev1.is_finite();
            if !finite || err.is_nan() || err > 1.0 {
                // Rejected: shrink (by at most 10, more when the state overflowed).
                let factor = if finite {
                    (0.9 * err.powf(-0.2)).max(0.1)
                } else {
                    0.1
                };
                h = hs * factor;
                before_cut = 0.0;
                if h.is_nan() || h <= h_total * 1e-15 {
                    return stop(w, x, u + dev, h_accepted, t);
                }
                continue;
            }
            if before_cut == 0.0 {
                let r0 = regime(co, x[0] - x[2], x[1] - x[3]);
                let r1 = regime(co, x1[0] - x1[2], x1[1] - x1[3]);
                if r0 != r1 {
                    let s = locate(co, r0, &x, &f0, &x1, &f1, hs);
                    if s < 1.0 {
                        before_cut = h;
                        h = hs * s;
                        continue;
                    }
                }
            }
            // Accepted.
            t = if last { h_total } else { t + hs };
            // Values too small for any quantity to resolve go to 0 before they turn subnormal
            // (see `FLUSH_BELOW`); `f0` keeps the derivative at the unflushed end, which
            // differs from the one at the flushed end by less than 1e-140 of the values.
            x = flushed(x1);
            dev = flush(dev1);
            f0 = f1;
            // `hs min(5, 0.9 err^(-1/(q+1)))`; when that reaches the cap (the usual case, the
            // step being bound by stability), the root is not needed.
            let ratio = self.h_cap / hs;
            let proposal = if ratio <= 5.0 && err * ratio.powi(5) <= SAFETY_POW {
                self.h_cap
            } else if err > 0.0 {
                hs * (0.9 * err.powf(-0.2)).min(5.0)
            } else {
                hs * 5.0
            };
            // A step shortened on purpose (cut to an event, or to the end of the communication
            // step) says nothing against the length it was cut from.
            h = if before_cut > 0.0 {
                before_cut.max(proposal)
            } else if last {
                h.max(proposal)
            } else {
                proposal
            }
            .min(self.h_cap);
            h_accepted = h;
            before_cut = 0.0;
        }
        *w.x = x;
        *w.tau_i = u + dev;
        *w.h_next = h;
        AdaptiveAdvance::Completed
    }
}

/// Ends a communication step early at `t`, with the state, current and step proposal of the
/// last accepted step.
fn stop(w: Work<'_>, x: Mech, tau_i: f64, h_next: f64, t: f64) -> AdaptiveAdvance {
    *w.x = x;
    *w.tau_i = tau_i;
    *w.h_next = h_next;
    AdaptiveAdvance::Diverged { advanced: t }
}

/// Fraction `s` of the step at which the belt regime first leaves `r0`, just past the switch
/// (bisection on the Hermite interpolant of `delta` and `delta'`); 1 when the switch is so close
/// to the start that splitting would gain nothing.
fn locate(co: &Coeffs, r0: i8, x0: &Mech, f0: &Mech, x1: &Mech, f1: &Mech, h: f64) -> f64 {
    let d0 = x0[0] - x0[2];
    let d1 = x1[0] - x1[2];
    let v0 = x0[1] - x0[3];
    let v1 = x1[1] - x1[3];
    let a0 = f0[1] - f0[3];
    let a1 = f1[1] - f1[3];
    let at = |s: f64| {
        regime(
            co,
            hermite(d0, h * v0, d1, h * v1, s),
            hermite(v0, h * a0, v1, h * a1, s),
        )
    };
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..LOCATE_ITERATIONS {
        let mid = 0.5 * (lo + hi);
        if at(mid) == r0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    if lo == 0.0 {
        // The switch is within 2^-12 of the start: the step starts on it.
        1.0
    } else {
        hi
    }
}
