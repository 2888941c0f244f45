"""The rigid plant (model 0) under `fmpy.simulate_fmu` with an input file of torque steps matches
the closed-form solution of J theta'' + B theta' = tau + tau_ext.

For a torque u held constant from t_i, with a = B/J and omega_i, theta_i the state at t_i:

    omega(t) = u/B + (omega_i - u/B) exp(-a (t - t_i))
    theta(t) = theta_i + (u/B)(t - t_i) + (omega_i - u/B)(1 - exp(-a (t - t_i)))/a

The FMU integrates each communication step exactly (matrix exponential), so the only difference
is rounding: 1e-9 rad over 2 s leaves room for nothing else.
"""

import math

import numpy as np
from fmpy import simulate_fmu

# Torque steps (time, tau [N m]); tau_ext stays 0.
STEPS = [(0.0, 0.3), (0.25, -0.5), (0.7, 1.2), (1.1, 0.0), (1.5, -0.8)]
STOP = 2.0
H = 1e-3


def torque_input_file():
    """Structured array for fmpy's Input: a step at t needs two rows at t (old value, new value),
    since fmpy interpolates linearly between rows and takes the right value at a repeated time."""
    rows = []
    for i, (t, u) in enumerate(STEPS):
        if i > 0:
            rows.append((t, STEPS[i - 1][1], 0.0))
        rows.append((t, u, 0.0))
    rows.append((STOP, STEPS[-1][1], 0.0))
    return np.array(rows, dtype=[("time", np.float64), ("tau", np.float64), ("tau_ext", np.float64)])


def closed_form(t, J, B, theta0, omega0):
    a = B / J
    theta = np.empty_like(t)
    edges = [s[0] for s in STEPS] + [math.inf]
    th, om = theta0, omega0
    for i, (ti, u) in enumerate(STEPS):
        sel = (t >= ti) & (t < edges[i + 1])
        dt = t[sel] - ti
        theta[sel] = th + (u / B) * dt + (om - u / B) * (1 - np.exp(-a * dt)) / a
        d = edges[i + 1] - ti
        if math.isfinite(d):
            th = th + (u / B) * d + (om - u / B) * (1 - math.exp(-a * d)) / a
            om = u / B + (om - u / B) * math.exp(-a * d)
    return theta


def test_simulate_torque_steps_matches_closed_form(plant_fmu):
    J, B, theta0, omega0 = 0.00892, 0.0625, 0.2, -1.5
    result = simulate_fmu(
        str(plant_fmu),
        stop_time=STOP,
        output_interval=H,
        input=torque_input_file(),
        start_values={"theta0": theta0, "omega0": omega0},
        output=["theta", "omega", "tau_motor"],
    )
    t = result["time"]
    assert len(t) == round(STOP / H) + 1
    assert t[0] == 0.0 and math.isclose(t[-1], STOP)
    expected = closed_form(t, J, B, theta0, omega0)
    error = np.abs(result["theta"] - expected)
    worst = int(np.argmax(error))
    assert error[worst] <= 1e-9, f"theta off by {error[worst]:.3e} rad at t = {t[worst]}"
    # The motion is not trivial: the steps move theta by tens of centiradians.
    assert np.ptp(result["theta"]) > 0.1
    # tau_motor reports the torque applied over the last step (model 0).
    for ti, u in STEPS[1:]:
        k = int(round(ti / H)) + 1
        assert result["tau_motor"][k] == u, (ti, result["tau_motor"][k - 1:k + 2])
