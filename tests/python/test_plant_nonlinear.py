"""`fmpy simulate` (library call, input file) runs the plant in both modes, rigid (model 0) and
two-inertia nonlinear (model 1, chosen by a start value of the Integer parameter `model`).

Checks: outputs finite; in model 0 the measured angle is the link angle; in model 1 the two angles
differ, but by no more than the belt can give (backlash and elastic deflection: well under 0.01
rad at 0.5 N m), and the measured angle is quantised to 2 pi/counts.
"""

import math

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import variables

OUTPUTS = ["theta", "omega", "theta_link", "omega_link", "tau_belt", "tau_motor", "tau_friction"]
H = 1e-3
# tau: +0.5 N m, reversed at 0.5 s (the belt crosses its backlash); tau_ext 0.2 N m from 0.3 s.
ROWS = [(0.0, 0.5, 0.0), (0.3, 0.5, 0.0), (0.3, 0.5, 0.2), (0.5, 0.5, 0.2), (0.5, -0.5, 0.2), (1.0, -0.5, 0.2)]


def torque_input():
    return np.array(ROWS, dtype=[("time", np.float64), ("tau", np.float64), ("tau_ext", np.float64)])


def simulate(plant_fmu, **start_values):
    return simulate_fmu(str(plant_fmu), stop_time=1.0, output_interval=H, input=torque_input(),
                        start_values=start_values, output=OUTPUTS)


def test_simulate_rigid_mode_with_input_file(plant_fmu):
    r = simulate(plant_fmu, model=0)
    assert len(r) == 1001
    for name in OUTPUTS:
        assert np.isfinite(r[name]).all(), name
    assert (r["theta"] == r["theta_link"]).all()
    assert (r["omega"] == r["omega_link"]).all()
    assert (r["tau_belt"] == 0.0).all()
    assert np.ptp(r["theta"]) > 1.0


@pytest.mark.parametrize("counts", [None, 1000], ids=["default_counts", "coarse_encoder"])
def test_simulate_two_inertia_mode_with_input_file(plant_fmu, plant_md, counts):
    defaults = {name: v.start for name, v in variables(plant_md).items()}
    start = {"model": 1} if counts is None else {"model": 1, "counts": counts}
    r = simulate(plant_fmu, **start)
    assert len(r) == 1001
    for name in OUTPUTS:
        assert np.isfinite(r[name]).all(), name
    assert np.ptp(r["theta_link"]) > 1.0

    q = 2 * math.pi / int(counts if counts is not None else defaults["counts"])
    deflection = np.abs(r["theta"] - r["theta_link"])
    # A two-inertia model: the belt stretches and crosses its gap, so the angles differ ...
    assert deflection.max() > float(defaults["backlash"]) / 4
    # ... by no more than the backlash and the elastic deflection allow (plus half a count).
    assert deflection.max() < 0.01 + q / 2, deflection.max()
    # The belt carries the motor torque to the link.
    assert 0.1 < np.abs(r["tau_belt"]).max() < 2.0
    # theta is a whole number of encoder counts (the relative error of theta/q is ~1e-16).
    counts_read = r["theta"] / q
    assert np.abs(counts_read - np.round(counts_read)).max() < 1e-6
    if counts is not None:
        assert len(np.unique(np.round(counts_read))) > 100
