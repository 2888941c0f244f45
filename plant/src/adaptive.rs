//! Adaptive integration of the two-inertia mechanics (`integrator = 1`, the default): the
//! Dormand-Prince 5(4) pair with error control where the joint moves, the Rosenbrock method
//! RODAS4 where friction holds it, the current loop's torque transient integrated in closed
//! form, steps kept short where a velocity passes through zero, and the switches of the belt
//! law located as events so that no step straddles one.
//!
//! Error control. The error of each step is the difference between the solution and the
//! embedded one of lower order (4 for the pair, 3 for RODAS4), in the max norm over the four
//! states (angles in rad, velocities in rad/s); a step is accepted when it is at most `tol`.
//! The next step is `h min(5, 0.9 err^(-1/(q+1)))`, `q` the embedded order, never above the
//! cap.
//!
//! The motor torque. The command is held over a step and the current loop solved exactly, so
//! the motor torque is a known function of time, `droop(u) + phi(s)` with `phi` a sum of
//! `e^{-n s/tau_cur}`. The pair integrates the motor state shifted by the closed-form integrals
//! of `phi` (`crate::lag`): the same equations in other variables, in which the 0.2 ms torque
//! transient that every new command starts no longer bounds the first step (with the defaults
//! the joint then slides through a communication step in two steps instead of three or four).
//!
//! The cap. `0.95/spring`, with `spring = sqrt(2 k/J_r)` the bound on the complex eigenvalues of
//! the linearised mechanics ([`PlantParams::rate_bound`]): the stability region of the pair
//! holds the half-disc of radius 0.99, so the belt's oscillation is stable at every step
//! whatever its damping (706 us with the defaults). The friction's real eigenvalues are not in
//! the cap. They reach `F_s/(eps J)` (3e4 1/s on the link with the defaults), but only while a
//! velocity is within a few `eps` of zero; a cap from that slope (107 us) bound every step,
//! although where the joint slides the slope is that of `B`.
//!
//! Held velocities. Within `|v| <= 3 eps` of zero the friction `tanh(v/eps)` is steep
//! (`tanh 3 = 0.995`). Along the velocity predicted over a step, `v + s v'`, the slope is
//! bounded where that velocity comes nearest to zero ([`Coeffs::real_rate`]), and so is the
//! step the pair can take stably, 3.2 over the rate (the pair's real interval reaches 3.3).
//! When both velocities change by at most `eps` over the step and that bound is below 2/3 of
//! the step, the joint is held by friction and its motion (a velocity relaxed to where the
//! friction balances the belt) is smooth: the step is then a RODAS4 step (`crate::rosenbrock`),
//! stable at any length, with its own error estimate. Otherwise the pair takes the step, no
//! longer than the bound. The two take turns where the joint creeps at the edge of that
//! condition, and the pair's proposal says nothing of what RODAS4's error test (of an
//! embedded order 3, more pessimistic) allows: so within a communication step a RODAS4 step
//! is at most as long as RODAS4's own last proposal (or its last rejected step shortened).
//!
//! Zero crossings. A velocity passing through the zone sees the friction swing from `-F` to
//! `F`. A step that jumps the zone at once hides the swing from the error estimate, which is
//! only asymptotically right, and a velocity that crosses zero a little early or late moves the
//! joint's later path (at `tol` 1e-8 this cost up to 1e-6 rad on the accuracy test's corners).
//! So when the predicted velocity enters the zone, the step ends at most `eps/|v'|` after it
//! reaches it: at least six steps across it.
//!
//! Events. The belt torque is continuous in the state but its slope jumps where the law
//! switches: at the edges of the gap (`delta = +-b/2`), where the damping part starts or stops
//! being limited by the spring part (`tau_d = tau_c`) and where the belt would start pulling
//! (`tau_c + tau_d = 0`). A step across such a switch loses the order of the method (without
//! events the error stalls at 2e-7 to 3e-7 rad on the accuracy chirp whatever `tol`). So after
//! each step the belt regime at its end is compared with the regime at its start, before the
//! error test (whose estimate means nothing across a kink); if they differ, the first change
//! along the step is located by bisection on the cubic Hermite interpolant of `delta` and
//! `delta'` (from the state and its derivative at both ends), and the step is redone to just
//! past the switch. The step after starts in the new regime.
//!
//! State carried from one communication step to the next: the step proposed after the first
//! step of the last communication step, part of the saved state (`h_next`), so that a restored
//! plant continues bit-identically. The first step of a communication step starts where the
//! command changed; the proposal after the last step comes from a short remainder that says
//! nothing about it (taking that proposal, about one communication step in one began with a
//! rejected step).

use crate::elementary::exp_neg;
use crate::lag::LagForcing;
use crate::nonlinear::{combine, flush, flushed, Coeffs, Mech};
use crate::params::PlantParams;
use crate::plant::StepWork;
use crate::rosenbrock::rodas4;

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

/// Half-width of the zone around zero velocity in which the friction's `tanh(v/eps)` is not
/// saturated, in units of `eps` (`tanh 3 = 0.995`).
const ZONE: f64 = 3.0;

/// Longest step inside that zone, in units of `eps/|v'|`: the time the velocity takes to
/// change by `eps`, so that at least six steps cross the zone.
const ZONE_STEP: f64 = 1.0;

/// How far the pair's stability bound must fall short of the step for a held joint to take a
/// Rosenbrock step instead: a RODAS4 step costs more than one of the pair (three more
/// exponentials for its stage times, the friction slopes for its Jacobian), so the pair is
/// kept where the two lengths are close.
const HELD_RATIO: f64 = 1.5;

/// Bisection iterations of the event location: the switch is placed within `2^-12` of the
/// step that crosses it.
const LOCATE_ITERATIONS: u32 = 12;

/// Most attempted steps in one communication step before the plant gives up (reported as a
/// divergence at the time reached); the same number as the limit on fixed substeps.
const MAX_ATTEMPTS: u64 = crate::plant::MAX_SUBSTEPS;

/// One attempted step: the new state, the derivative of the integrated variables there (FSAL:
/// the next step's `f0`, see [`dp54`]), the difference of the 5th- and the 4th-order solution,
/// and `e^{-h/tau_cur}`, the decay of the current-lag deviation over the step.
struct Trial {
    x1: Mech,
    f1: Mech,
    e: Mech,
    decay: f64,
    /// The friction slopes at `x1`, for a Rosenbrock step from there, when they came with `f1`.
    slopes: Option<(f64, f64)>,
}

/// Derivative of the integrated variables `(p, w, theta_l, omega_l)` at time `s` into the step
/// (`q = e^{-s/tau_cur}`): the mechanics at `theta_m = p + Phi2/J_m`, `omega_m = w + Phi1/J_m`
/// with the motor torque `droop(u)`, and `p' = w` (see `crate::lag`).
#[inline(always)]
fn rhs(co: &Coeffs, lag: &LagForcing, y: &Mech, s: f64, q: f64, tau_ext: f64) -> Mech {
    let shift = lag.shift(s, q);
    let x = [y[0] + shift.theta, y[1] + shift.omega, y[2], y[3]];
    let [_, acc_m, omega_l, acc_l] = co.rhs(&x, lag.tbar, tau_ext);
    [y[1], acc_m, omega_l, acc_l]
}

/// One Dormand-Prince 5(4) step of `h` from the state `x`, where the derivative of the
/// integrated variables is `f0`: seven stages, the last evaluated at the new solution and
/// reused as the first of the next step (FSAL), so six evaluations per step. At the start of a
/// step the integrated variables equal the state (the shift is 0), and the derivative there is
/// the mechanics' with the motor torque `droop(u)`; so `f1` carries the new `omega_m` as the
/// rate of `p`, and is the next step's `f0` as long as the command is held.
fn dp54(co: &Coeffs, lag: &LagForcing, x: &Mech, f0: &Mech, h: f64, tau_ext: f64) -> Trial {
    // `e^{-s/tau_cur}` at the stage times 0.2 h, 0.3 h, 0.8 h, 8/9 h and h, that is 18, 27, 72,
    // 80 and 90 times h/90: powers of `b = e^{-h/(90 tau_cur)}`, one exponential per step (the
    // products lose a few ulps, 1e-14 of the deviation, against 1e-8 of tolerance).
    let b = exp_neg(-h / (90.0 * co.tau_cur));
    let b2 = b * b;
    let b4 = b2 * b2;
    let b8 = b4 * b4;
    let b9 = b8 * b;
    let q2 = b9 * b9;
    let q3 = q2 * b9;
    let b36 = q2 * q2;
    let q8 = b36 * b36;
    let q89 = q8 * b8;
    let q10 = q89 * b9 * b;
    let f2 = rhs(co, lag, &combine(x, h, [0.2], [f0]), 0.2 * h, q2, tau_ext);
    let f3 = rhs(
        co,
        lag,
        &combine(x, h, [3.0 / 40.0, 9.0 / 40.0], [f0, &f2]),
        0.3 * h,
        q3,
        tau_ext,
    );
    let f4 = rhs(
        co,
        lag,
        &combine(
            x,
            h,
            [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
            [f0, &f2, &f3],
        ),
        0.8 * h,
        q8,
        tau_ext,
    );
    let f5 = rhs(
        co,
        lag,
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
        8.0 / 9.0 * h,
        q89,
        tau_ext,
    );
    let f6 = rhs(
        co,
        lag,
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
        h,
        q10,
        tau_ext,
    );
    let y1 = combine(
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
    let g1 = rhs(co, lag, &y1, h, q10, tau_ext);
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
        [f0, &f3, &f4, &f5, &f6, &g1],
    );
    let shift = lag.shift(h, q10);
    let x1 = [y1[0] + shift.theta, y1[1] + shift.omega, y1[2], y1[3]];
    Trial {
        x1,
        f1: [x1[1], g1[1], g1[2], g1[3]],
        e,
        decay: q10,
        slopes: None,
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
    /// Largest step (s), the stability cap of the belt's oscillation (see the module
    /// documentation).
    pub(crate) h_cap: f64,
}

/// The largest step of the adaptive integrator for the parameters `p`: `0.95/spring`, with
/// `spring = sqrt(2 k/J_r)`, `1/J_r = 1/J_m + 1/J_l`, bounding the complex eigenvalues of the
/// linearised mechanics (the spring half of [`PlantParams::rate_bound`]); at most
/// [`MAX_STEP`].
pub(crate) fn stability_cap(p: &PlantParams) -> f64 {
    let inv_jr = 1.0 / p.j_m + 1.0 / p.j_l;
    let spring = (2.0 * p.k_belt * inv_jr).sqrt();
    (DP5_STABLE_RADIUS / spring).min(MAX_STEP)
}

/// Upper bound on the step (s), for parameter sets with no belt, so that the proposed step
/// stays finite.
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
    /// The steps taken, counted up (see [`StepWork`]).
    pub(crate) work: &'a mut StepWork,
}

/// What the zone `|v| <= 3 eps` asks of a step of `h` from velocity `v` with acceleration `a`
/// (of the motor, `motor`, or the link), along the predicted velocity `v + s a` (see the
/// module documentation).
#[derive(Debug, Clone, Copy)]
struct ZoneBounds {
    /// The longest step that keeps a passage through the zone resolved.
    resolved: f64,
    /// The longest step of the pair that is stable for the friction's slope where the
    /// predicted velocity comes nearest to zero.
    stable: f64,
    /// Whether the predicted velocity changes by at most `eps` over the step.
    held: bool,
}

#[inline(always)]
fn zone_bounds(co: &Coeffs, motor: bool, v: f64, a: f64, h: f64) -> ZoneBounds {
    let end = v + h * a;
    let held = (h * a).abs() <= co.eps;
    let nearest = if v * end <= 0.0 {
        0.0
    } else {
        v.abs().min(end.abs())
    };
    let edge = ZONE * co.eps;
    if nearest >= edge {
        return ZoneBounds {
            resolved: h,
            stable: h,
            held,
        };
    }
    let stable = DP5_STABLE_INTERVAL / co.real_rate(motor, nearest / co.eps);
    if a == 0.0 {
        return ZoneBounds {
            resolved: h,
            stable,
            held,
        };
    }
    let rate = a.abs();
    // Time to reach the zone when heading for it from outside, 0 from inside: up to there the
    // slope is that of the sliding friction.
    let reach = if v * a < 0.0 {
        (v.abs() - edge).max(0.0) / rate
    } else {
        0.0
    };
    ZoneBounds {
        resolved: h.min(reach + ZONE_STEP * co.eps / rate),
        stable: stable.max(reach),
        held,
    }
}

/// `(k_eff, c_eff)`: the belt law in the regime `r` (see [`regime`]) as a linear spring and
/// damper on `(delta, delta')`, its slopes within the regime.
fn belt_slopes(co: &Coeffs, r: i8) -> (f64, f64) {
    match r.abs() {
        1 => (co.k, co.c),
        2 => (2.0 * co.k, 0.0),
        _ => (0.0, 0.0),
    }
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
        let mut lag = LagForcing::new(co, u, dev);
        let mut x = *w.x;
        let mut t = 0.0;
        let mut h = if *w.h_next > 0.0 {
            *w.h_next
        } else {
            self.h_cap
        }
        .min(self.h_cap);
        // The derivative of the integrated variables at the start (the shift is 0 there).
        let mut f0 = co.rhs(&x, lag.tbar, tau_ext);
        // The friction slopes at `x` when known (after a Rosenbrock step).
        let mut slopes = None;
        // What the state keeps as the proposal: that after the first accepted step, and until
        // then the one it had, so that a step that integrates nothing changes nothing.
        let mut h_first = *w.h_next;
        // The step length before a cut to an event (0: the current attempt is not such a cut).
        let mut before_cut = 0.0;
        let mut h_stiff = f64::INFINITY;
        let mut attempts = 0u64;
        let step_end = h_total * (1.0 - 1e-12);
        while t < h_total {
            attempts += 1;
            if attempts > MAX_ATTEMPTS {
                return stop(w, x, u + dev, h_first, t);
            }
            // The velocities' rates: the motor's has the torque's excess on top of `w'`.
            let acc_m = f0[1] + lag.excess_acceleration(1.0);
            let motor = zone_bounds(co, true, x[1], acc_m, h);
            let link = zone_bounds(co, false, x[3], f0[3], h);
            let resolved = motor.resolved.min(link.resolved);
            // Where friction holds the joint and its slope would bind the pair to less than 2/3
            // of the step, the step is a Rosenbrock step of the full length instead.
            let stable = motor.stable.min(link.stable);
            let stiff = motor.held && link.held && stable * HELD_RATIO < resolved;
            let bound = if stiff {
                resolved
            } else {
                resolved.min(stable)
            };
            if bound < h {
                // A step shortened for the zone is not a cut to an event: what it was cut from
                // is not kept.
                h = bound.max(h_total * 1e-12);
            }
            if stiff && h > h_stiff {
                h = h_stiff;
            }
            let last = t + h >= step_end;
            let hs = if last { h_total - t } else { h };
            let r0 = regime(co, x[0] - x[2], x[1] - x[3]);
            // The physical derivative at the start (the motor torque of the current loop).
            let mut d0 = f0;
            d0[1] = acc_m;
            let trial = if stiff {
                let here = slopes.unwrap_or_else(|| co.friction_slopes(&x));
                let step = rodas4(co, &lag, belt_slopes(co, r0), here, &x, &d0, hs, tau_ext);
                let (f1, next) = co.rhs_with_slopes(&step.x1, lag.tbar, tau_ext);
                slopes = Some(here);
                Trial {
                    x1: step.x1,
                    f1,
                    e: step.e,
                    decay: step.decay,
                    slopes: Some(next),
                }
            } else {
                dp54(co, &lag, &x, &f0, hs, tau_ext)
            };
            let Trial {
                x1, f1, e, decay, ..
            } = trial;
            let finite = x1.iter().chain(f1.iter()).all(|v| v.is_finite());
            if finite && before_cut == 0.0 {
                let r1 = regime(co, x1[0] - x1[2], x1[1] - x1[3]);
                if r0 != r1 {
                    // The interpolant wants the physical rates at both ends.
                    let mut d1 = f1;
                    d1[1] += lag.excess_acceleration(decay);
                    let s = locate(co, r0, &x, &d0, &x1, &d1, hs);
                    if s < 1.0 {
                        before_cut = h;
                        h = hs * s;
                        w.work.cut += 1;
                        continue;
                    }
                }
            }
            let err = self.error(&e, &x1);
            if !finite || err.is_nan() || err > 1.0 {
                // Rejected: shrink (by at most 10, more when the state overflowed).
                let factor = if finite {
                    (0.9 * update_root(err, stiff)).max(0.1)
                } else {
                    0.1
                };
                h = hs * factor;
                w.work.rejected += 1;
                if stiff {
                    h_stiff = h;
                    #[cfg(test)]
                    tests::STIFF_REJECTED.with(|n| n.set(n.get() + 1));
                }
                before_cut = 0.0;
                if h.is_nan() || h <= h_total * 1e-15 {
                    return stop(w, x, u + dev, h_first, t);
                }
                continue;
            }
            // Accepted.
            w.work.accepted += 1;
            let first = t == 0.0;
            t = if last { h_total } else { t + hs };
            // Values too small for any quantity to resolve go to 0 before they turn subnormal
            // (see `FLUSH_BELOW`); `f0` keeps the derivative at the unflushed end, which
            // differs from the one at the flushed end by less than 1e-140 of the values.
            x = flushed(x1);
            dev = flush(dev * decay);
            lag = LagForcing::new(co, u, dev);
            f0 = f1;
            slopes = trial.slopes;
            // `hs min(5, 0.9 err^(-1/(q+1)))`; when that reaches the cap or the factor 5
            // (`err <= 0.9^5/5^5`: the short last step of a communication step), the root is
            // not needed.
            let ratio = self.h_cap / hs;
            let proposal = if stiff {
                h_stiff = hs * (0.9 * update_root(err, stiff)).min(5.0);
                h_stiff
            } else if ratio <= 5.0 && err * ratio.powi(5) <= SAFETY_POW {
                self.h_cap
            } else if err * 3125.0 <= SAFETY_POW {
                hs * 5.0
            } else {
                hs * (0.9 * update_root(err, stiff))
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
            if first {
                h_first = h;
            }
            before_cut = 0.0;
        }
        *w.x = x;
        *w.tau_i = u + dev;
        *w.h_next = h_first;
        AdaptiveAdvance::Completed
    }
}

/// Ends a communication step early at `t`, with the state and current of the last accepted
/// step and the first step's proposal.
fn stop(w: Work<'_>, x: Mech, tau_i: f64, h_next: f64, t: f64) -> AdaptiveAdvance {
    *w.x = x;
    *w.tau_i = tau_i;
    *w.h_next = h_next;
    AdaptiveAdvance::Diverged { advanced: t }
}

/// The root of the step-size update, `err^(-1/(q+1))` with `q` the order of the embedded
/// solution, for an error `err > 0` in units of the tolerance: `1/sqrt(sqrt(err))` for RODAS4
/// (`q = 3`), exact to rounding; `err^(-1/5)` for the pair (`q = 4`) by [`inv_fifth_root`].
/// Both replace `powf`, which cost a twentieth of a step.
#[inline]
fn update_root(err: f64, stiff: bool) -> f64 {
    if stiff {
        1.0 / err.sqrt().sqrt()
    } else {
        inv_fifth_root(err)
    }
}

/// `x^(-1/5)` for `x > 0`, within `1e-8` of it (relative): a first guess from the exponent's
/// bits (the bits of a positive double are, up to scale and shift, a piecewise linear
/// `log2`, so `bits(y) = bits(1) - (bits(x) - bits(1))/5`, lowered by 0.058 in `log2` to
/// centre its error, is within 3.2 % of the root), then three Newton steps on `y^-5 = x`,
/// `y <- y (6 - x y^5)/5`, each about squaring the relative error (times 3). The update
/// multiplies the step by 0.9 of this root, a safety factor far coarser than its error.
#[inline]
fn inv_fifth_root(x: f64) -> f64 {
    const ONE: i64 = 0x3ff0_0000_0000_0000;
    const CENTRE: i64 = 0xed91_6872_b020;
    // A positive double's bits fit in an i64 (the sign bit is clear).
    let bits = x.to_bits() as i64;
    let mut y = f64::from_bits((ONE - (bits - ONE) / 5 - CENTRE) as u64);
    for _ in 0..3 {
        let y2 = y * y;
        y *= 1.2 - 0.2 * x * (y2 * y2 * y);
    }
    y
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::PlantModel;
    use crate::plant::Plant;

    thread_local! {
        /// RODAS4 steps rejected on this thread.
        pub(super) static STIFF_REJECTED: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
    }

    /// RODAS4 attempts rejected over the accuracy chirp (3 s of 1 ms steps, see
    /// `tests/accuracy.rs`).
    fn chirp_stiff_rejections() -> u64 {
        let mut plant = Plant::new(&PlantParams {
            model: PlantModel::TwoInertia,
            ..PlantParams::default()
        })
        .unwrap();
        STIFF_REJECTED.with(|n| n.set(0));
        for k in 0..3000u64 {
            let t = k as f64 * 1e-3;
            let tau = 0.5 * (2.0 * std::f64::consts::PI * (0.2 * t + 0.8 * t * t)).sin();
            let tau_ext = if (1000..1300).contains(&k) { 0.3 } else { 0.0 };
            plant.step(1e-3, tau, tau_ext).unwrap();
        }
        STIFF_REJECTED.with(|n| n.get())
    }

    /// Where friction holds the joint the pair and RODAS4 take turns, and the pair's proposal
    /// says nothing of what RODAS4's error test allows: started from it, RODAS4 was rejected
    /// 386 times over the chirp (0.13 per 1 ms step). Started from its own last length in
    /// the communication step, it is rejected 60 times.
    #[test]
    fn rodas4_starts_from_its_own_step() {
        let rejected = chirp_stiff_rejections();
        println!("RODAS4 rejections over the chirp: {rejected}");
        assert!(rejected < 190, "{rejected} RODAS4 steps rejected");
    }

    /// The update's roots are `powf`'s within 1e-8 (the pair's) and 4 ulps (RODAS4's) over
    /// the errors the update sees, from the smallest that reaches the root (`0.9^5/5^5` when
    /// the step would grow fivefold) to far beyond the largest a finite state gives.
    #[test]
    fn update_roots_match_powf() {
        let mut worst = [0.0f64; 2];
        for i in 0..=100_000 {
            let err = 10f64.powf(-12.0 + 312.0 * f64::from(i) / 100_000.0);
            for (stiff, exponent, bound) in [(false, -0.2, 1e-8), (true, -0.25, 1e-15)] {
                let exact = err.powf(exponent);
                let rel = (update_root(err, stiff) / exact - 1.0).abs();
                assert!(
                    rel <= bound,
                    "err {err:e}, stiff {stiff}: relative error {rel:e}"
                );
                worst[usize::from(stiff)] = worst[usize::from(stiff)].max(rel);
            }
        }
        println!(
            "largest relative error: pair {:.2e}, RODAS4 {:.2e}",
            worst[0], worst[1]
        );
        // A rejected step is never lengthened, and a tiny error lets the step grow.
        assert!(update_root(1.0 + 1e-12, false) < 1.0 && update_root(1.0 + 1e-12, true) <= 1.0);
        assert!(0.9 * update_root(1e-5, false) > 5.0);
    }
}
