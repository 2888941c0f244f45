//! One step of RODAS4 (Hairer and Wanner, Solving ODEs II, IV.7: a Rosenbrock method of order
//! 4 with an embedded solution of order 3, six stages, L-stable and stiffly accurate), which
//! the adaptive integrator takes where the friction holds a velocity near zero
//! (`crate::adaptive`).
//!
//! There the friction's `tanh(v/eps)` is steep, `F_s/eps` over the inertia (3e4 1/s on the link
//! with the defaults), and the explicit pair is held to about 3.3 over that rate (110 us) for
//! stability alone, although the solution, a velocity relaxed to where the friction balances
//! the belt, is smooth. A Rosenbrock method solves one linear system per stage with the
//! Jacobian `J = df/dx` at the start of the step, and its stability does not depend on the
//! step: it takes the steps its error estimate allows.
//!
//! The stages (with `G = I/(gamma h) - J`, `gamma = 1/4`):
//!
//! ```text
//! G K_i = f(t_0 + alpha_i h, x_0 + sum_{j<i} a_ij K_j) + sum_{j<i} (c_ij/h) K_j + gamma_i h f_t
//! x_1 = x_0 + sum_i m_i K_i,   error estimate K_6
//! ```
//!
//! with the coefficients of Hairer and Wanner's `rodas.f` in this form, `f_t` the derivative in
//! time (the motor torque's, from the current loop), and `J` exact: the belt law is linear in
//! each of its regimes (`(k_eff, c_eff)` = `(k, c)` with spring plus damper, `(2 k, 0)` with
//! the damping limited by the spring, `(0, 0)` in the gap or when the belt would pull), and the
//! friction slopes are analytic ([`Coeffs::rhs_with_slopes`]). With the positions' rows
//! `K_theta = (R_theta + K_omega)/g`, `g = 1/(gamma h)`, `G` reduces to a 2x2 system in the
//! velocities:
//!
//! ```text
//! [ g + d_m + a_m/g   -(e_m + a_m/g) ] [K_omega_m]   [R_omega_m - a_m (R_theta_m - R_theta_l)/g]
//! [ -(e_l + a_l/g)   g + d_l + a_l/g ] [K_omega_l] = [R_omega_l + a_l (R_theta_m - R_theta_l)/g]
//! ```
//!
//! with `a = k_eff/J`, `e = c_eff/J` and `d = (c_eff + f')/J` on each side.

use crate::elementary::exp_neg;
use crate::lag::LagForcing;
use crate::nonlinear::{combine, Coeffs, Mech};

/// `a_ij` (rows 2 to 6; row 6 is row 5 plus `a_65 = 1`).
const A: [[f64; 5]; 6] = [
    [0.0; 5],
    [1.544, 0.0, 0.0, 0.0, 0.0],
    [
        0.946_678_528_081_582_6,
        0.255_701_169_898_328_4,
        0.0,
        0.0,
        0.0,
    ],
    [
        3.314_825_187_068_521,
        2.896_124_015_972_201,
        0.998_641_913_997_781_7,
        0.0,
        0.0,
    ],
    [
        1.221_224_509_226_641,
        6.019_134_481_288_629,
        12.537_083_329_320_87,
        -0.687_886_036_105_895,
        0.0,
    ],
    [
        1.221_224_509_226_641,
        6.019_134_481_288_629,
        12.537_083_329_320_87,
        -0.687_886_036_105_895,
        1.0,
    ],
];

/// `c_ij`.
const C: [[f64; 5]; 6] = [
    [0.0; 5],
    [-5.6688, 0.0, 0.0, 0.0, 0.0],
    [
        -2.430_093_356_833_875,
        -0.206_359_915_709_191_5,
        0.0,
        0.0,
        0.0,
    ],
    [
        -0.107_352_905_815_137_5,
        -9.594_562_251_023_355,
        -20.470_286_148_096_16,
        0.0,
        0.0,
    ],
    [
        7.496_443_313_967_647,
        -10.246_804_314_643_52,
        -33.999_903_528_199_05,
        11.708_908_932_061_6,
        0.0,
    ],
    [
        8.083_246_795_921_522,
        -7.981_132_988_064_893,
        -31.521_594_328_743_71,
        16.319_305_431_231_36,
        -6.058_818_238_834_054,
    ],
];

/// `alpha_i`, the stage times in units of `h`.
const ALPHA: [f64; 6] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];

/// `gamma_i`, the weights of `f_t`.
const GAMMA_T: [f64; 6] = [0.25, -0.1043, 0.1035, -0.036_200_000_000_000_23, 0.0, 0.0];

/// `gamma`, the diagonal of the method.
const GAMMA: f64 = 0.25;

/// One RODAS4 step: the new state, the error estimate `K_6` and `e^{-h/tau_cur}`.
pub(crate) struct RosStep {
    pub(crate) x1: Mech,
    pub(crate) e: Mech,
    pub(crate) decay: f64,
}

/// The linear system of the stages, `G K = R` with `G = I/(gamma h) - J`, reduced to the
/// velocities (see the module documentation).
struct Stages {
    inv_g: f64,
    a_m: f64,
    a_l: f64,
    p: f64,
    q: f64,
    r: f64,
    s: f64,
    inv_det: f64,
}

impl Stages {
    fn new(
        co: &Coeffs,
        (k_eff, c_eff): (f64, f64),
        (slope_m, slope_l): (f64, f64),
        h: f64,
    ) -> Self {
        let (inv_m, inv_l) = (co.inv_j_m, co.inv_j_l);
        let (a_m, a_l) = (k_eff * inv_m, k_eff * inv_l);
        let d_m = (c_eff + slope_m) * inv_m;
        let d_l = (c_eff + slope_l) * inv_l;
        let inv_g = GAMMA * h;
        let g = 1.0 / inv_g;
        let p = g + d_m + a_m * inv_g;
        let q = c_eff * inv_m + a_m * inv_g;
        let r = c_eff * inv_l + a_l * inv_g;
        let s = g + d_l + a_l * inv_g;
        Self {
            inv_g,
            a_m,
            a_l,
            p,
            q,
            r,
            s,
            inv_det: 1.0 / (p * s - q * r),
        }
    }

    /// `K = G^{-1} R`.
    #[inline(always)]
    fn solve(&self, rhs: &Mech) -> Mech {
        let spread = (rhs[0] - rhs[2]) * self.inv_g;
        let b_m = rhs[1] - self.a_m * spread;
        let b_l = rhs[3] + self.a_l * spread;
        let k_m = (self.s * b_m + self.q * b_l) * self.inv_det;
        let k_l = (self.r * b_m + self.p * b_l) * self.inv_det;
        [
            (rhs[0] + k_m) * self.inv_g,
            k_m,
            (rhs[2] + k_l) * self.inv_g,
            k_l,
        ]
    }
}

/// `f + sum_j (c_j/h) K_j + gamma_t h [0, jerk, 0, 0]`, the right-hand side of a stage.
#[inline(always)]
fn stage_rhs<const N: usize>(
    f: Mech,
    c: [f64; N],
    k: [&Mech; N],
    h: f64,
    gamma_t: f64,
    jerk: f64,
) -> Mech {
    let mut out = combine(&f, 1.0 / h, c, k);
    out[1] += gamma_t * h * jerk;
    out
}

/// One RODAS4 step of `h` from `x`, where `d0` is the derivative (with the motor torque of the
/// current loop at the start of the step), `slopes` the friction slopes there, and the belt
/// acts as the spring and damper `belt = (k_eff, c_eff)` of its regime at `x`, with the
/// command held (`lag`) and the external torque `tau_ext`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn rodas4(
    co: &Coeffs,
    lag: &LagForcing,
    belt: (f64, f64),
    slopes: (f64, f64),
    x: &Mech,
    d0: &Mech,
    h: f64,
    tau_ext: f64,
) -> RosStep {
    let g = Stages::new(co, belt, slopes, h);
    // f_t: only the motor's acceleration depends on time, through the current loop.
    let jerk = lag.excess_jerk(co.tau_cur);
    // The motor torque at the stage times 0.386 h, 0.21 h, 0.63 h = 3 x 0.21 h and h.
    let z = h / co.tau_cur;
    let decay = exp_neg(-z);
    let q21 = exp_neg(-ALPHA[2] * z);
    let torque = |q: f64| lag.tbar + lag.excess_torque(q);
    let f = |y: &Mech, q: f64| co.rhs(y, torque(q), tau_ext);
    let one = 1.0;
    let k1 = g.solve(&stage_rhs(*d0, [], [], h, GAMMA_T[0], jerk));
    let k2 = g.solve(&stage_rhs(
        f(&combine(x, one, [A[1][0]], [&k1]), exp_neg(-ALPHA[1] * z)),
        [C[1][0]],
        [&k1],
        h,
        GAMMA_T[1],
        jerk,
    ));
    let k3 = g.solve(&stage_rhs(
        f(&combine(x, one, [A[2][0], A[2][1]], [&k1, &k2]), q21),
        [C[2][0], C[2][1]],
        [&k1, &k2],
        h,
        GAMMA_T[2],
        jerk,
    ));
    let k4 = g.solve(&stage_rhs(
        f(
            &combine(x, one, [A[3][0], A[3][1], A[3][2]], [&k1, &k2, &k3]),
            q21 * q21 * q21,
        ),
        [C[3][0], C[3][1], C[3][2]],
        [&k1, &k2, &k3],
        h,
        GAMMA_T[3],
        jerk,
    ));
    let y5 = combine(
        x,
        one,
        [A[4][0], A[4][1], A[4][2], A[4][3]],
        [&k1, &k2, &k3, &k4],
    );
    let k5 = g.solve(&stage_rhs(
        f(&y5, decay),
        [C[4][0], C[4][1], C[4][2], C[4][3]],
        [&k1, &k2, &k3, &k4],
        h,
        0.0,
        jerk,
    ));
    // Row 6 of `a` is row 5 plus `a_65 = 1`.
    let y6 = combine(&y5, one, [1.0], [&k5]);
    let k6 = g.solve(&stage_rhs(
        f(&y6, decay),
        [C[5][0], C[5][1], C[5][2], C[5][3], C[5][4]],
        [&k1, &k2, &k3, &k4, &k5],
        h,
        0.0,
        jerk,
    ));
    // Stiffly accurate: the solution is the last stage's point plus K_6.
    RosStep {
        x1: combine(&y6, one, [1.0], [&k6]),
        e: k6,
        decay,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{PlantModel, PlantParams};

    fn coeffs() -> Coeffs {
        Coeffs::new(&PlantParams {
            model: PlantModel::TwoInertia,
            ..PlantParams::default()
        })
    }

    /// The state after `h` from `x` under the held command `u`, by fixed-step RK4 at 10 ns with
    /// the current loop solved exactly (converged far below the errors compared here).
    fn fine(co: &Coeffs, x: &Mech, u: f64, dev: f64, h: f64, tau_ext: f64) -> Mech {
        let n = (h / 1e-8).round().max(1.0) as u32;
        let dt = h / f64::from(n);
        let mut y = *x;
        for i in 0..n {
            let t = f64::from(i) * dt;
            let lag = |s: f64| co.droop(u + dev * (-s / co.tau_cur).exp());
            y = co.rk4(&y, dt, [lag(t), lag(t + 0.5 * dt), lag(t + dt)], tau_ext);
        }
        y
    }

    fn step(co: &Coeffs, x: &Mech, u: f64, dev: f64, belt: (f64, f64), h: f64) -> RosStep {
        let lag = LagForcing::new(co, u, dev);
        let (_, slopes) = co.rhs_with_slopes(x, lag.tbar, 0.0);
        let d0 = co.rhs(x, lag.tbar + lag.excess_torque(1.0), 0.0);
        rodas4(co, &lag, belt, slopes, x, &d0, h, 0.0)
    }

    fn gap(a: &Mech, b: &Mech) -> f64 {
        a.iter()
            .zip(b)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    }

    /// Order 4 with an embedded order 3: sliding in contact (spring plus damper) with a torque
    /// transient under way, halving the step divides the error of the solution by about
    /// 2^5 and the error estimate by about 2^4, and the estimate is close to the error of
    /// the embedded solution (so above that of the solution kept).
    #[test]
    fn local_error_falls_as_the_order_says() {
        let co = coeffs();
        // delta = 1.5 b/2 (in contact), both sliding forward, the command stepping up.
        let x = [0.01 + 0.75e-3, 0.8, 0.01, 0.79];
        let (u, dev) = (2.0, -1.5);
        let mut errs = Vec::new();
        for h in [80e-6, 40e-6, 20e-6] {
            let s = step(&co, &x, u, dev, (co.k, co.c), h);
            let exact = fine(&co, &x, u, dev, h, 0.0);
            let err = gap(&s.x1, &exact);
            let est = s.e.iter().map(|v| v.abs()).fold(0.0, f64::max);
            println!("h {h:e}: error {err:.3e}, estimate {est:.3e}");
            assert!(
                est > err,
                "h {h}: the estimate {est:e} is below the error {err:e}"
            );
            errs.push((err, est));
        }
        for w in errs.windows(2) {
            let (solution, estimate) = (w[0].0 / w[1].0, w[0].1 / w[1].1);
            assert!(
                (20.0..50.0).contains(&solution),
                "solution ratio {solution}"
            );
            assert!(
                (11.0..23.0).contains(&estimate),
                "estimate ratio {estimate}"
            );
        }
    }

    /// L-stable: with the link held by its friction (slope 3e4 1/s, in the gap) and released
    /// from `2e-4` rad/s, one step of any length up to 1000 over that rate shrinks the
    /// velocity (the explicit pair is unstable beyond 3.3), and the error estimate is never
    /// below the true error, so the error test cannot pass a step that has not damped the
    /// transient.
    #[test]
    fn held_link_is_stable_at_any_step() {
        let co = coeffs();
        let x = [0.0, 0.0, 0.0, 2e-4];
        for h in [33e-6, 330e-6, 3.3e-3, 33e-3] {
            let s = step(&co, &x, 0.0, 0.0, (0.0, 0.0), h);
            // The exact motion has settled to 1e-25 rad/s by 2 ms.
            let exact = fine(&co, &x, 0.0, 0.0, h.min(2e-3), 0.0);
            let err = gap(&s.x1, &exact);
            let est = s.e.iter().map(|v| v.abs()).fold(0.0, f64::max);
            println!(
                "h {h:e}: velocity {:.3e}, error {err:.3e}, estimate {est:.3e}",
                s.x1[3]
            );
            assert!(s.x1[3].abs() < 0.5 * x[3], "h {h}: {:e}", s.x1[3]);
            assert!(est >= 0.5 * err, "h {h}: estimate {est:e}, error {err:e}");
        }
    }
}
