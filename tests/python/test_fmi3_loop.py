"""The closed loop of the two FMI 3.0 FMUs against the loop of their FMI 2.0 twins.

* Driven from Python through fmpy's FMI 3.0 classes (`FMU3Slave`) and through its FMI 2.0 ones
  (`FMU2Slave`), with the same calls in the same order: `theta` and `tau` are bit-identical at
  every step over 10 s, for both plant models, under Gauss-Seidel (controller first) and Jacobi.
  The excitation is that of the in-process closed-loop test (`tests/tests/closed_loop.rs`):
  `theta0 = 0.05` rad on the plant, a `theta_ref` step of 0.1 rad at 1 s, and a 0.5 N m
  `tau_ext` sine at 0.4 Hz, its value at `t_k` held over each step.
* ecos (ecospy 0.7.2, through fmi4c) runs the FMI 3.0 loop (the case of test_engines.py: Jacobi,
  the conventional DOB, the two-inertia plant, 5 s) and agrees with its FMI 2.0 run to 1e-12 rad
  at every step, with no warning or error in its log beyond fmi4c's "fmi3GetVersion is not
  provided" (printed by its placeholder, whatever the FMU exports).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy.fmi2 import fmi2True

from conftest import CONTROLLER, PLANT, RealPort, Slave, float_bits, fmu_file
from fmi3_slave import RealPort3, Slave3
from test_engines import BAD_LEVEL, MODES, STEPS as ENGINE_STEPS, TOLERANCE, run_engine

H = 1e-3
STEPS = 10_000
THETA0 = 0.05
REF_STEP, REF_TIME = 0.1, 1.0
PUSH_AMPLITUDE, PUSH_FREQUENCY = 0.5, 0.4


def theta_ref(t: float) -> float:
    reached = t >= REF_TIME or abs(t - REF_TIME) <= 1e-9 * max(abs(t), REF_TIME)
    return REF_STEP if reached else 0.0


def tau_ext(t: float) -> float:
    return PUSH_AMPLITUDE * math.sin(2 * math.pi * PUSH_FREQUENCY * t)


class Fmi2Loop:
    """The calls of one loop through FMU2Slave."""

    def __init__(self, controller_dir, controller_md, plant_dir, plant_md):
        self.ctl = Slave(controller_dir, controller_md, "controller")
        self.plant = Slave(plant_dir, plant_md, "plant")
        self.port = RealPort

    def initialize(self, model: int) -> None:
        for s in (self.ctl, self.plant):
            s.fmu.setupExperiment(startTime=0.0)
        self.plant.set(model=model, theta0=THETA0)
        for s in (self.ctl, self.plant):
            s.fmu.enterInitializationMode()

    def exit_initialization(self) -> None:
        for s in (self.ctl, self.plant):
            s.fmu.exitInitializationMode()

    def steppers(self):
        return [lambda t, s=s: s.fmu.fmi2DoStep(s.fmu.component, t, H, fmi2True) for s in (self.ctl, self.plant)]

    def free(self) -> None:
        self.ctl.free()
        self.plant.free()


class Fmi3Loop(Fmi2Loop):
    """The same calls through FMU3Slave."""

    def __init__(self, controller_dir, controller_md, plant_dir, plant_md):
        self.ctl = Slave3(controller_dir, controller_md, "controller")
        self.plant = Slave3(plant_dir, plant_md, "plant")
        self.port = RealPort3

    def initialize(self, model: int) -> None:
        self.plant.set(model=model, theta0=THETA0)
        for s in (self.ctl, self.plant):
            s.enter_initialization(0.0)

    def steppers(self):
        return [lambda t, s=s: s.do_step(t, H) for s in (self.ctl, self.plant)]


def run(loop, model: int, algorithm: str) -> tuple[np.ndarray, np.ndarray]:
    """`theta` and `tau` after each of STEPS steps, t_k = k H; the initialisation as the
    harness's: parameters before, the connected inputs inside initialisation mode."""
    try:
        loop.initialize(model)
        loop.ctl.set(theta=loop.plant.get("theta")[0], theta_ref=theta_ref(0.0))
        loop.plant.set(tau=loop.ctl.get("tau")[0], tau_ext=tau_ext(0.0))
        loop.exit_initialization()
        c_in, c_out = loop.port(loop.ctl, "theta_ref", "theta"), loop.port(loop.ctl, "tau")
        p_in, p_out = loop.port(loop.plant, "tau", "tau_ext"), loop.port(loop.plant, "theta")
        step_ctl, step_plant = loop.steppers()
        theta, tau = np.empty(STEPS), np.empty(STEPS)
        for k in range(STEPS):
            t = k * H
            if algorithm == "gauss-seidel":
                c_in.set(theta_ref(t), p_out.get()[0])
                step_ctl(t)
                p_in.set(c_out.get()[0], tau_ext(t))
                step_plant(t)
            else:
                y, u = p_out.get()[0], c_out.get()[0]
                c_in.set(theta_ref(t), y)
                p_in.set(u, tau_ext(t))
                step_ctl(t)
                step_plant(t)
            theta[k], tau[k] = p_out.get()[0], c_out.get()[0]
        return theta, tau
    finally:
        loop.free()


@pytest.fixture(scope="module")
def unpacked(tmp_path_factory):
    """The FMI 2.0 and FMI 3.0 archives of both FMUs, extracted, with their descriptions."""
    from fmpy import extract, read_model_description

    out = {}
    for fmi in ("", "fmi3"):
        for identifier in (CONTROLLER, PLANT):
            path = fmu_file(identifier, fmi)
            target = tmp_path_factory.mktemp(f"{identifier}{fmi}")
            out[fmi, identifier] = (extract(str(path), unzipdir=str(target)), read_model_description(str(path)))
    return out


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
@pytest.mark.parametrize("model", [0, 1], ids=["rigid", "two_inertia"])
def test_the_fmi3_loop_is_bit_identical_to_the_fmi2_loop(unpacked, model, algorithm):
    runs = {}
    for fmi, loop in (("", Fmi2Loop), ("fmi3", Fmi3Loop)):
        (c_dir, c_md), (p_dir, p_md) = unpacked[fmi, CONTROLLER], unpacked[fmi, PLANT]
        runs[fmi] = run(loop(c_dir, c_md, p_dir, p_md), model, algorithm)
    (theta2, tau2), (theta3, tau3) = runs[""], runs["fmi3"]
    for k in range(STEPS):
        if float_bits([theta2[k], tau2[k]]) != float_bits([theta3[k], tau3[k]]):
            pytest.fail(f"step {k} (t = {(k + 1) * H} s): FMI 2.0 ({theta2[k]!r}, {tau2[k]!r}), "
                        f"FMI 3.0 ({theta3[k]!r}, {tau3[k]!r})")
    # The loop was excited: the push and the step moved the joint and the command.
    assert np.max(np.abs(theta2 - THETA0)) > 0.01 and np.max(np.abs(tau2)) > 0.1


@pytest.fixture(scope="module")
def ecos_runs(tmp_path_factory):
    """(result, log) of ecos on the FMI 2.0 and on the FMI 3.0 loop, each in a child process."""
    runs = {}
    for fmi in ("", "fmi3"):
        directory = tmp_path_factory.mktemp(f"ecos{fmi}")
        runs[fmi] = run_engine("ecos", fmu_file(CONTROLLER, fmi), fmu_file(PLANT, fmi), directory, {})
    return runs


def test_ecos_runs_the_fmi3_loop_as_the_fmi2_one(ecos_runs):
    (two, _), (three, log) = ecos_runs[""], ecos_runs["fmi3"]
    assert "Loading FMI version 3" in log, log[:3000]
    assert three["modes"] == MODES, f"ecos did not set the modes: {three['modes']}"
    assert three["steps"] == two["steps"] == list(range(ENGINE_STEPS + 1))
    d_theta = np.abs(np.asarray(three["theta"]) - np.asarray(two["theta"]))
    d_tau = np.abs(np.asarray(three["tau"]) - np.asarray(two["tau"]))
    k = int(d_theta.argmax())
    print(f"ecos FMI 3.0 against FMI 2.0: max |theta| difference {d_theta[k]:.3e} rad (step {k}), "
          f"max |tau| difference {d_tau.max():.3e} N m over {len(d_theta)} samples")
    assert d_theta[k] <= TOLERANCE, f"theta differs by {d_theta[k]:.3e} rad at step {k}"
    assert np.max(np.abs(np.asarray(three["theta"]) - 0.05)) > 0.01, "the loop moved"
    problems = [line for line in log.splitlines()
                if BAD_LEVEL.search(line) or ("not provided" in line and "fmi3GetVersion" not in line)]
    assert problems == [], "ecos reported:\n" + "\n".join(problems)
