"""The controller FMU seen through fmpy.

* Closed loop with the rigid plant FMU, both driven by FMU2Slave, controller stepped before the
  plant (Gauss-Seidel), H = Ts = 1 ms, theta_ref = 0 and tau_ext = 0.5 sin(2 pi f t) applied on
  the plant (its value at t_k held over the step): the steady-state compliance |theta/tau_ext|,
  from a least-squares sine fit over whole periods after settling, is within 2 % of the
  continuous-time oracle (FSIC-MATH section 4) for the conventional DOB and for FSIC.
* `fmpy simulate` on the command line with an input file and --output-interval = Ts runs, and
  the recorded outputs follow the control law; a step of 20 Ts (the FMU Compliance Checker's
  default 0.02 s) runs 20 ticks with the inputs held, through FMI 2.0 and FMI 3.0; a step that is
  no whole multiple of Ts is refused.
"""

import csv
import math
import subprocess
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException

from conftest import Slave, closed_loop, float_bits, fmu_file, simulate_logged, sine_amplitude, variables

TS = 1e-3
FREQUENCIES = [0.1, 0.4, 0.7, 1.0, 2.0]
ORACLE = {
    1: [0.01085, 0.03325, 0.04160, 0.04403, 0.04125],  # conventional DOB
    2: [0.1213, 0.3263, 0.3333, 0.2872, 0.1587],  # FSIC
}
AMPLITUDE = 0.5
# The slowest closed-loop pole is about 1/tau_l = 4.4 rad/s (FSIC) or 2.9 rad/s (PD part of the
# conventional loop): 5 s is more than 14 of its time constants. The fit then spans 10 s, a whole
# number of periods at every test frequency (1, 4, 7, 10, 20 periods).
SETTLE = 5.0
WINDOW = 10.0


@pytest.mark.parametrize("q_mode", [1, 2], ids=["conventional", "fsic"])
@pytest.mark.parametrize("f", FREQUENCIES)
def test_closed_loop_compliance_matches_oracle(controller_dir, controller_md, plant_dir, plant_md, q_mode, f):
    oracle = ORACLE[q_mode][FREQUENCIES.index(f)]
    periods = WINDOW * f
    assert abs(periods - round(periods)) < 1e-9
    n = round((SETTLE + WINDOW) / TS)
    with Slave(controller_dir, controller_md, "controller") as ctrl, Slave(plant_dir, plant_md, "plant") as plant:
        ctrl.initialize(q_mode=q_mode)
        plant.initialize(model=0)
        theta = closed_loop(ctrl, plant, n, TS, lambda t: AMPLITUDE * math.sin(2 * math.pi * f * t))
    t = np.arange(1, n + 1) * TS  # row k holds theta(t_{k+1})
    window = slice(round(SETTLE / TS), n)
    compliance = sine_amplitude(t[window], theta[window], f) / AMPLITUDE
    assert abs(compliance / oracle - 1) <= 0.02, f"|theta/tau_ext| = {compliance:.5f}, oracle {oracle}"


def write_input_csv(path, rows):
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["time", "theta_ref", "theta"])
        writer.writerows(rows)


def read_output_csv(path):
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    return {k: np.array([float(r[k]) if r[k] not in ("True", "False") else r[k] == "True" for r in rows])
            for k in rows[0]}


def test_fmpy_simulate_command_line_with_input_file_follows_the_control_law(controller_fmu, controller_md, tmp_path):
    start = {name: float(v.start) for name, v in variables(controller_md).items() if name in ("Kp", "Kd", "tau_max")}
    # Constant error 0.006 rad, then the measurement jumps at t = 0.2 s (two rows at 0.2):
    # error 0.008 rad from there on.
    ref, y0, y1, t_jump = 0.01, 0.004, 0.002, 0.2
    write_input_csv(tmp_path / "in.csv", [(0.0, ref, y0), (t_jump, ref, y0), (t_jump, ref, y1), (0.5, ref, y1)])
    run = subprocess.run(
        [sys.executable, "-m", "fmpy", "simulate", str(controller_fmu), "--input-file", str(tmp_path / "in.csv"),
         "--output-interval", str(TS), "--stop-time", "0.5", "--output-file", str(tmp_path / "out.csv"),
         "--output-variables", "tau", "u_fb", "u_ff", "d_hat", "error", "omega_hat", "saturated"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    out = read_output_csv(tmp_path / "out.csv")
    t = out["time"]
    assert len(t) == 501 and t[0] == 0.0 and math.isclose(t[-1], 0.5)
    # Before the first step every output is 0.
    for name in ("tau", "u_fb", "u_ff", "d_hat", "error"):
        assert out[name][0] == 0.0, name
    k_jump = round(t_jump / TS) + 1  # the step from t = 0.2 s, which samples the new theta
    e = np.where(np.arange(len(t)) < k_jump, ref - y0, ref - y1)
    after = slice(1, None)
    np.testing.assert_allclose(out["error"][after], e[after], rtol=0, atol=1e-15)
    # Bumpless start: e_{-1} = e_0, so u_fb = Kp e from the first step on, except at the jump,
    # where the derivative adds Kd (e_k - e_{k-1})/Ts.
    u_fb = start["Kp"] * e
    u_fb[k_jump] += start["Kd"] * (y0 - y1) / TS
    np.testing.assert_allclose(out["u_fb"][after], u_fb[after], rtol=0, atol=1e-12)
    omega_hat = np.zeros_like(t)
    omega_hat[k_jump] = (y1 - y0) / TS
    np.testing.assert_allclose(out["omega_hat"][after], omega_hat[after], rtol=0, atol=1e-9)
    # A constant reference needs no feedforward; tau = u_fb + u_ff - d_hat, unsaturated.
    np.testing.assert_allclose(out["u_ff"], 0.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(out["tau"][after], (out["u_fb"] + out["u_ff"] - out["d_hat"])[after], rtol=0,
                               atol=1e-12)
    assert not out["saturated"].any()
    # The observer is active (default q_mode FSIC): d_hat moves once the controller runs.
    assert np.ptp(out["d_hat"]) > 1e-3


def test_pd_only_controller_commands_kp_times_error(controller_fmu, controller_md):
    kp = float(variables(controller_md)["Kp"].start)
    signals = np.array([(0.0, 0.03, 0.01), (0.2, 0.03, 0.01)],
                       dtype=[("time", np.float64), ("theta_ref", np.float64), ("theta", np.float64)])
    result, log = simulate_logged(controller_fmu, stop_time=0.2, output_interval=TS, input=signals,
                                  start_values={"q_mode": 0, "feedforward": False}, output=["tau", "d_hat"])
    assert not isinstance(result, Exception), f"{result}\n{log}"
    assert result["tau"][0] == 0.0
    # fmpy interpolates between the two rows, which moves the inputs in their last bit; the
    # derivative term turns that into a few 1e-15 N m, held here to 1e-12 N m.
    np.testing.assert_allclose(result["tau"][1:], kp * 0.02, rtol=0, atol=1e-12)
    assert (result["d_hat"] == 0.0).all()


def test_communication_step_that_is_no_multiple_of_ts_is_refused(controller_fmu):
    result, log = simulate_logged(controller_fmu, stop_time=0.1, output_interval=1.5 * TS)
    assert isinstance(result, FMICallException), f"simulate with H = 1.5 Ts did not fail: {result!r}"
    assert result.function == "fmi2DoStep" and result.status == 3
    errors = [m for s, _, m in log if s == "ERROR"]
    assert any("not the sample period Ts = 0.001 s nor a whole multiple of it" in m and "0.0015" in m
               for m in errors), log


@pytest.mark.parametrize("fmi", ["", "fmi3"], ids=["fmi2", "fmi3"])
def test_a_step_of_20_ts_gives_every_20th_sample_of_steps_of_ts(fmi):
    """The FMU Compliance Checker's default step, 0.02 s: 20 ticks with the inputs held. With
    inputs held by their start values, every output at t = 0.02 k equals, bit for bit, the run
    at H = Ts sampled there."""
    path = str(fmu_file("fsic_controller", fmi))
    start = {"theta_ref": 0.03, "theta": 0.01}
    coarse = simulate_fmu(path, stop_time=0.4, output_interval=20 * TS, start_values=start)
    fine = simulate_fmu(path, stop_time=0.4, output_interval=TS, start_values=start)
    assert len(coarse) == 21 and len(fine) == 401
    for name in coarse.dtype.names[1:]:
        assert float_bits(coarse[name]) == float_bits(fine[name][::20]), name
    assert np.ptp(coarse["d_hat"]) > 1e-4, "the observer moved"
