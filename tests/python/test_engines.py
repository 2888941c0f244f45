"""The closed loop of the two FMUs under two third-party co-simulation engines, libcosim
(libcosimpy 0.0.6) and ecos (ecospy 0.7.2), driven through their programmatic APIs, against the
Rust master, `harness run --algorithm jacobi`, to 1e-12 rad at every step.

The case selects the non-default modes through each engine: the conventional DOB
(`controller.q_mode = 1`) and the two-inertia plant (`plant.model = 1`). These are Integer
parameters with min/max; as FMI 2.0 Enumerations libcosim ignored them with a warning and ecos
silently, running the defaults. The loop is excited by the plant's start angle `theta0 = 0.05`
rad and a reference `theta_ref = 0.1` rad set as the input's start value (libcosim's
`real_initial_value`, an entry of the ecos parameter set, a constant stimulus in the harness);
5 s with H = Ts = 1 ms, Jacobi (the fixed-step scheme of both engines: every instance steps on
the outputs of the previous communication point). Samples are compared by step index k: each
engine's sample after its k-th step against the harness row at t_k = k H. The harness runs the
paper's closed loop as the committed `scenarios/compliance.toml` holds it (conftest's
`loop_system`), with these fields changed.

ecos gives the harness's numbers exactly. libcosim does too with the plant's encoder off
(`counts = 0`, to about 1e-14 rad), but not with the default encoder: libcosim counts time in
integer nanoseconds and passes fmi2DoStep the step `t_{k+1} - t_k` of the two times converted to
double, which differs from H by up to 5.5e-16 s, while the harness (and ecos) pass H itself. That
changes the two-inertia integration in its last bits, and once a last bit puts the motor angle on
the other side of an encoder edge (2 pi/counts = 3.7e-8 rad), the controller sees another count,
and from then on (step 1137) samples here and there differ by one or two counts (at most 7.5e-8
rad; 295 of the 5000). The case of the encoder is
therefore an expected failure at 1e-12, and `test_libcosim_difference_is_its_step_arithmetic`
shows the cause: a Jacobi loop driven through fmpy reproduces libcosim to the bit with libcosim's
step sizes and the harness to the bit with H.

libcosim's log (captured at trace level in a child process) must hold no warning or error for
either FMU.
"""

from __future__ import annotations

import csv
import json
import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest
from fmpy.fmi2 import fmi2True

from conftest import RealPort, Slave, loop_system, set_stimulus, variables, write_system

H = 1e-3
STEPS = 5000
THETA0 = 0.05
THETA_REF = 0.1
TOLERANCE = 1e-12  # rad, at every step
MODES = {"controller.q_mode": 1, "plant.model": 1}  # conventional DOB, two-inertia plant
BAD_LEVEL = re.compile(r"\[(warning|error|fatal|critical)\]", re.IGNORECASE)

CASES = {
    # name: extra plant parameters; the default encoder quantises theta to 2 pi/counts rad
    "encoder": {},
    "no_encoder": {"counts": 0},
}


def scenario(controller_fmu, plant_fmu, q_mode, model, plant_extra) -> dict:
    """The closed loop of the case (`loop_system`): Jacobi over STEPS steps of H, the modes, the
    plant's start angle and `plant_extra`, `theta_ref` held at THETA_REF and `tau_ext` at 0."""
    system = loop_system(controller_fmu, plant_fmu)
    assert system["experiment"]["step"] == H, system["experiment"]
    system["experiment"].update(stop=STEPS * H, algorithm="jacobi")
    controller, plant = system["fmu"]
    controller["parameters"]["q_mode"] = q_mode  # 0 = none, 1 = conventional DOB, 2 = FSIC, 3 = FSPAC
    plant["parameters"].update(model=model, theta0=THETA0, **plant_extra)  # model 1 = two-inertia
    set_stimulus(system, "controller.theta_ref", {"kind": "constant", "value": THETA_REF})
    set_stimulus(system, "plant.tau_ext", {"kind": "constant", "value": 0.0})
    system["record"]["variables"] = ["plant.theta", "controller.tau"]
    return system


def run_harness(harness, controller_fmu, plant_fmu, tmp_path, q_mode, model, plant_extra=None):
    """`harness run --algorithm jacobi` of the case; rows k = 0..STEPS of (t, theta, tau)."""
    extra = plant_extra or {}
    name = f"engines_{q_mode}_{model}_{'_'.join(extra)}"
    scenario_file = write_system(tmp_path / f"{name}.toml", scenario(controller_fmu, plant_fmu, q_mode, model, extra))
    output = tmp_path / f"{name}.csv"
    run = subprocess.run([str(harness), "run", str(scenario_file), "--algorithm", "jacobi", "--output", str(output)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, f"harness failed ({run.returncode}):\n{run.stderr}"
    with output.open() as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["time", "plant.theta", "controller.tau"], rows[0]
    data = np.array([[float(x) for x in row] for row in rows[1:]])
    assert data.shape == (STEPS + 1, 3), data.shape
    return data


@pytest.fixture(scope="module")
def harness_rows(harness_bin, controller_fmu, plant_fmu, tmp_path_factory):
    """The harness's rows of each case."""
    directory = tmp_path_factory.mktemp("harness")
    return {case: run_harness(harness_bin, controller_fmu, plant_fmu, directory,
                              MODES["controller.q_mode"], MODES["plant.model"], extra)
            for case, extra in CASES.items()}


def run_engine(engine, controller_fmu, plant_fmu, tmp_path, plant_extra):
    spec = {
        "controller": str(controller_fmu),
        "plant": str(plant_fmu),
        "step": H,
        "steps": STEPS,
        "parameters": {
            "controller": {"q_mode": MODES["controller.q_mode"], "theta_ref": THETA_REF},
            "plant": {"model": MODES["plant.model"], "theta0": THETA0, **plant_extra},
        },
    }
    spec_file, result_file = tmp_path / "spec.json", tmp_path / "result.json"
    spec_file.write_text(json.dumps(spec))
    script = pathlib.Path(__file__).with_name("engines_run.py")
    run = subprocess.run([sys.executable, str(script), engine, str(spec_file), str(result_file)],
                         capture_output=True, text=True, timeout=300)
    log = run.stdout + run.stderr
    assert run.returncode == 0, f"{engine} run failed ({run.returncode}):\n{log[-4000:]}"
    return json.loads(result_file.read_text()), log


@pytest.fixture(scope="module")
def engine_runs(controller_fmu, plant_fmu, tmp_path_factory):
    """(result, log) of each engine and case, each run once in a child process."""
    runs = {}

    def get(engine, case):
        if (engine, case) not in runs:
            directory = tmp_path_factory.mktemp(f"{engine}_{case}")
            runs[engine, case] = run_engine(engine, controller_fmu, plant_fmu, directory, CASES[case])
        return runs[engine, case]

    return get


def assert_excited(theta, tau, what):
    """The loop really moved: the joint leaves its start angle and the controller pushes."""
    swing = float(np.max(np.abs(np.asarray(theta) - THETA0)))
    push = float(np.max(np.abs(tau)))
    assert swing > 0.01, f"{what}: max |theta - theta0| = {swing} rad"
    assert push > 0.1, f"{what}: max |tau| = {push} N m"


def worst_difference(steps, theta, tau, rows):
    """Largest |a - harness| of theta and of tau over every sample, compared by step index."""
    steps = np.asarray(steps)
    d_theta = np.abs(np.asarray(theta) - rows[steps, 1])
    d_tau = np.abs(np.asarray(tau) - rows[steps, 2])
    return float(d_theta.max()), int(steps[d_theta.argmax()]), float(d_tau.max())


def test_harness_closed_loop_is_excited_and_depends_on_the_modes(
        harness_bin, controller_fmu, plant_fmu, harness_rows, tmp_path):
    """The case moves, and the non-default modes change it far beyond the tolerance, so an engine
    that dropped them could not match."""
    for rows in harness_rows.values():
        assert_excited(rows[1:, 1], rows[1:, 2], "harness")
    defaults = run_harness(harness_bin, controller_fmu, plant_fmu, tmp_path, 2, 0)
    assert float(np.max(np.abs(defaults[:, 1] - harness_rows["encoder"][:, 1]))) > 1e-3


def test_libcosim_logs_no_warning_for_either_fmu(engine_runs):
    _, log = engine_runs("libcosim", "encoder")
    # The capture really holds libcosim's log for both FMUs: the FMI Library parsed both model
    # descriptions, loaded both binaries, and each FMU's own logger reached libcosim.
    assert log.count("[FMI Library: FMILIB] Parsing finished successfully") >= 2, log[:3000]
    for binary in ("fsic_controller.so", "joint_plant.so"):
        assert re.search(r"Loaded FMU binary from \S*/" + re.escape(binary), log), log[:3000]
    assert log.count("fmi2ExitInitializationMode: initialised") == 2, log[:3000]
    problems = [line for line in log.splitlines()
                if BAD_LEVEL.search(line) or "FMI status=warning" in line or "FMI status=error" in line]
    assert problems == [], "libcosim reported:\n" + "\n".join(problems)


def test_ecos_logs_no_warning(engine_runs):
    _, log = engine_runs("ecos", "encoder")
    assert "Parameterset 'start' applied to 2 instances" in log, log[:3000]
    problems = [line for line in log.splitlines() if BAD_LEVEL.search(line)]
    assert problems == [], "ecos reported:\n" + "\n".join(problems)


@pytest.mark.parametrize("engine, case", [
    ("libcosim", "encoder"),
    ("libcosim", "no_encoder"),
    ("ecos", "encoder"),
    ("ecos", "no_encoder"),
])
def test_engine_closed_loop_matches_the_harness(engine, case, engine_runs, harness_rows):
    result, _ = engine_runs(engine, case)
    rows = harness_rows[case]
    assert result["error_code"] == 0
    assert result["modes"] == MODES, f"{engine} did not set the modes: {result['modes']}"
    first = 1 if engine == "libcosim" else 0
    assert result["steps"] == list(range(first, STEPS + 1)), f"{engine} missed steps"
    assert result["current_time"] == pytest.approx(STEPS * H, abs=1e-9)
    # The engine's clock agrees with t_k = k H to its own rounding (ecos sums its step).
    assert np.max(np.abs(np.asarray(result["times"]) - rows[result["steps"], 0])) < 1e-9
    assert_excited(result["theta"], result["tau"], engine)
    d_theta, k, d_tau = worst_difference(result["steps"], result["theta"], result["tau"], rows)
    print(f"{engine}/{case}: max |theta - harness| = {d_theta:.3e} rad (step {k}), "
          f"max |tau - harness| = {d_tau:.3e} N m over {len(result['steps'])} samples")
    assert d_theta <= TOLERANCE, f"{engine}: theta differs from the harness by {d_theta:.3e} rad at step {k}"


def jacobi_through_fmpy(controller_dir, controller_md, plant_dir, plant_md, grid):
    """The case as a Jacobi loop through fmpy, with the harness's initialisation (parameters
    before, the reference and the connected inputs inside initialisation mode); `grid(k)` gives
    the (t_k, h_k) passed to fmi2DoStep. Returns theta and tau after each step k = 1..STEPS."""
    controller = Slave(controller_dir, controller_md, "controller")
    plant = Slave(plant_dir, plant_md, "plant")
    try:
        for s in (controller, plant):
            s.fmu.setupExperiment(startTime=0.0)
        controller.set(q_mode=MODES["controller.q_mode"])
        plant.set(model=MODES["plant.model"], theta0=THETA0)
        for s in (controller, plant):
            s.fmu.enterInitializationMode()
        controller.set(theta_ref=THETA_REF, theta=plant.get("theta")[0])
        plant.set(tau=controller.get("tau")[0])
        for s in (controller, plant):
            s.fmu.exitInitializationMode()
        c_in, c_out = RealPort(controller, "theta"), RealPort(controller, "tau")
        p_in, p_out = RealPort(plant, "tau"), RealPort(plant, "theta")
        theta, tau = np.empty(STEPS), np.empty(STEPS)
        for k in range(STEPS):
            t, h = grid(k)
            y, u = p_out.get()[0], c_out.get()[0]
            c_in.set(y)
            p_in.set(u)
            controller.fmu.fmi2DoStep(controller.fmu.component, t, h, fmi2True)
            plant.fmu.fmi2DoStep(plant.fmu.component, t, h, fmi2True)
            theta[k], tau[k] = p_out.get()[0], c_out.get()[0]
        return theta, tau
    finally:
        controller.free()
        plant.free()


def test_libcosim_steps_integrate_as_h(
        engine_runs, harness_rows, controller_dir, controller_md, plant_dir, plant_md):
    """libcosim passes fmi2DoStep the difference of two nanosecond times converted to double,
    which differs from H in the last bits. The plant integrates a step within 1e-9 relative of a
    whole number of nanoseconds as exactly that step, so the same Jacobi loop through fmpy gives
    the same bits with libcosim's communication points and steps as with t_k = k H and H, and
    both equal libcosim's run and the harness's (with the encoder quantising the angle, a
    last-bit difference would otherwise cross an encoder edge within a few thousand steps)."""
    step_ns = round(H * 1e9)

    def libcosim_grid(k):
        t, t_next = k * step_ns / 1e9, (k + 1) * step_ns / 1e9
        return t, t_next - t

    steps = [libcosim_grid(k)[1] for k in range(STEPS)]
    assert max(abs(h - H) for h in steps) > 0, "libcosim's steps would all be H"
    result, _ = engine_runs("libcosim", "encoder")
    rows = harness_rows["encoder"]
    args = (controller_dir, controller_md, plant_dir, plant_md)
    like_libcosim = jacobi_through_fmpy(*args, libcosim_grid)
    like_harness = jacobi_through_fmpy(*args, lambda k: (k * H, H))
    assert np.array_equal(like_libcosim[0], like_harness[0])
    assert np.array_equal(like_libcosim[1], like_harness[1])
    assert np.max(np.abs(like_libcosim[0] - np.asarray(result["theta"]))) <= TOLERANCE
    assert np.max(np.abs(like_harness[0] - rows[1:, 1])) <= TOLERANCE
    assert np.max(np.abs(like_harness[1] - rows[1:, 2])) <= TOLERANCE
