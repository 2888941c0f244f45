"""Two instances of the same FMU in one process (one loaded library) are independent: each one,
stepped interleaved with the other under different parameters and inputs, produces exactly the
outputs of a run on its own."""

import math

import pytest

from conftest import CONTROLLER, PLANT, Slave, float_bits

H = 1e-3
N = 400

CASES = {
    PLANT: {
        "outputs": ["theta", "omega", "theta_link", "omega_link", "tau_belt", "tau_motor", "tau_friction"],
        "a": {"start": {"model": 0, "J": 0.02, "B": 0.1, "theta0": 0.3},
              "inputs": lambda t: {"tau": 0.4 * math.sin(9 * t), "tau_ext": 0.0}},
        "b": {"start": {"model": 1, "theta0": -0.1, "k_belt": 1500.0},
              "inputs": lambda t: {"tau": 0.3 if t < 0.2 else -0.2, "tau_ext": 0.1 * math.cos(5 * t)}},
    },
    CONTROLLER: {
        "outputs": ["tau", "d_hat", "omega_hat", "error", "u_fb", "u_ff"],
        "a": {"start": {"q_mode": 1, "Kp": 5.0},
              "inputs": lambda t: {"theta_ref": 0.1 * math.sin(3 * t), "theta": 0.05 * t}},
        "b": {"start": {"q_mode": 2, "feedforward": False},
              "inputs": lambda t: {"theta_ref": 0.2, "theta": 0.01 * math.sin(40 * t)}},
    },
}


def fixture_for(identifier, request):
    if identifier == PLANT:
        return request.getfixturevalue("plant_dir"), request.getfixturevalue("plant_md")
    return request.getfixturevalue("controller_dir"), request.getfixturevalue("controller_md")


def advance(slave, spec, outputs):
    slave.set(**spec["inputs"](slave.time))
    slave.step(H)
    return float_bits(slave.get(*outputs))


@pytest.mark.parametrize("identifier", [PLANT, CONTROLLER])
def test_two_instances_in_one_process_stay_independent(identifier, request):
    unzipdir, md = fixture_for(identifier, request)
    case = CASES[identifier]
    outputs = case["outputs"]

    alone = {}
    for name in ("a", "b"):
        with Slave(unzipdir, md, f"alone_{name}") as s:
            s.initialize(**case[name]["start"])
            alone[name] = [advance(s, case[name], outputs) for _ in range(N)]
    assert alone["a"] != alone["b"]

    a = Slave(unzipdir, md, "together_a")
    b = Slave(unzipdir, md, "together_b")
    try:
        a.initialize(**case["a"]["start"])
        b.initialize(**case["b"]["start"])
        together = {"a": [], "b": []}
        for k in range(N):
            # Uneven interleaving: b sometimes takes two steps in a row, then a catches up.
            order = ("a", "b") if k % 3 else ("b", "a")
            for name in order:
                s = a if name == "a" else b
                together[name].append(advance(s, case[name], outputs))
        assert together["a"] == alone["a"]
        assert together["b"] == alone["b"]
    finally:
        a.free()
        b.free()
