//! Test support: the test input signals and an independent reference integrator of the
//! two-inertia equations.
//!
//! The reference is written from the equations, not from the plant's code: it integrates all
//! five states (`theta_m, omega_m, theta_l, omega_l, tau_i`, the current lag included) with one
//! plain RK4 at a fixed substep chosen by the caller, typically 1/16 of the plant's.
//! [`accuracy`] runs the plant against it.

#![allow(dead_code)]

pub mod accuracy;

use std::f64::consts::PI;

use joint::PlantParams;

/// Communication step of the tests [s].
pub const H: f64 = 1e-3;

/// Chirp command `0.5 sin(2 pi (0.2 t + 0.8 t^2))` [N m].
pub fn chirp(t: f64) -> f64 {
    0.5 * (2.0 * PI * (0.2 * t + 0.8 * t * t)).sin()
}

/// Link-side torque pulse: 0.3 N m on steps starting in `[1.0 s, 1.3 s)`, given by step index
/// so that no rounding of `k H` moves an edge.
pub fn pulse(k: u64) -> f64 {
    if (1000..1300).contains(&k) {
        0.3
    } else {
        0.0
    }
}

/// Reference integrator of the two-inertia equations.
pub struct Reference {
    p: PlantParams,
    /// `[theta_m, omega_m, theta_l, omega_l, tau_i]`.
    pub x: [f64; 5],
}

impl Reference {
    pub fn new(p: &PlantParams) -> Self {
        Self {
            p: *p,
            x: [p.theta0, p.omega0, p.theta0 - p.delta0, p.omega0, 0.0],
        }
    }

    fn friction(&self, fc: f64, b: f64, v: f64) -> f64 {
        let fs = self.p.fs_ratio * fc;
        b * v + (fc + (fs - fc) * (-(v / self.p.v_s).powi(2)).exp()) * (v / self.p.eps).tanh()
    }

    fn belt(&self, delta: f64, ddelta: f64) -> f64 {
        let half = self.p.backlash / 2.0;
        let (k, c) = (self.p.k_belt, self.p.c_belt);
        if delta > half {
            let tc = k * (delta - half);
            let td = c * ddelta;
            if tc + td <= 0.0 {
                0.0
            } else {
                tc + tc.min(td)
            }
        } else if delta < -half {
            let tc = k * (delta + half);
            let td = c * ddelta;
            if tc + td >= 0.0 {
                0.0
            } else {
                tc + tc.max(td)
            }
        } else {
            0.0
        }
    }

    fn f(&self, x: &[f64; 5], tau: f64, tau_ext: f64) -> [f64; 5] {
        let p = &self.p;
        let ts = self.belt(x[0] - x[2], x[1] - x[3]);
        let tm = x[4] * (1.0 - p.droop * (x[4] / p.tau_sat).powi(2));
        let cmd = tau.max(-p.tau_sat).min(p.tau_sat);
        [
            x[1],
            (tm - ts - self.friction(p.fc_m, p.b_m, x[1])) / p.j_m,
            x[3],
            (ts - self.friction(p.fc_l, p.b_l, x[3]) + tau_ext) / p.j_l,
            (cmd - x[4]) / p.tau_cur,
        ]
    }

    /// `n` RK4 substeps of `h/n` with the inputs held.
    pub fn step(&mut self, h: f64, n: u32, tau: f64, tau_ext: f64) {
        let dt = h / f64::from(n);
        for _ in 0..n {
            let x = self.x;
            let add = |a: &[f64; 5], k: &[f64; 5], s: f64| {
                let mut o = *a;
                for i in 0..5 {
                    o[i] += s * k[i];
                }
                o
            };
            let k1 = self.f(&x, tau, tau_ext);
            let k2 = self.f(&add(&x, &k1, dt / 2.0), tau, tau_ext);
            let k3 = self.f(&add(&x, &k2, dt / 2.0), tau, tau_ext);
            let k4 = self.f(&add(&x, &k3, dt), tau, tau_ext);
            for i in 0..5 {
                self.x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }

    /// Encoder reading of the reference motor angle.
    pub fn theta_measured(&self) -> f64 {
        if self.p.counts == 0 {
            self.x[0]
        } else {
            let q = 2.0 * PI / f64::from(self.p.counts);
            q * (self.x[0] / q + 0.5).floor()
        }
    }
}
