"""FMU state save/restore and (de)serialisation through fmpy's FMU2Slave API.

A controller-plant closed loop is run to t_s, both FMU states are taken, and the loop goes on for
200 steps with inputs that keep changing. Restoring the states (in the same instances, and, after
serialisation, in fresh instances) and replaying the same inputs must reproduce every output bit
for bit. Damaged serialised states must be refused without touching the instance.
"""

import math

import pytest
from fmpy.fmi1 import FMICallException

from conftest import Slave, float_bits

H = 1e-3
CTRL_OUT = ["tau", "d_hat", "omega_hat", "error", "u_fb", "u_ff"]
PLANT_OUT = ["theta", "omega", "theta_link", "omega_link", "tau_belt", "tau_motor", "tau_friction"]


def theta_ref(t):
    return 0.2 * math.sin(2 * math.pi * 0.7 * t)


def tau_ext(t):
    return 0.5 * math.sin(2 * math.pi * 3.0 * t) + (0.3 if 0.35 <= t < 0.42 else 0.0)


def run(ctrl: Slave, plant: Slave, n: int) -> list[int]:
    """n Gauss-Seidel steps; returns the bit patterns of every output after every step."""
    bits = []
    for _ in range(n):
        t = ctrl.time
        assert plant.time == t
        ctrl.set(theta_ref=theta_ref(t), theta=plant.get("theta")[0])
        ctrl.step(H)
        plant.set(tau=ctrl.get("tau")[0], tau_ext=tau_ext(t))
        plant.step(H)
        bits += float_bits(ctrl.get(*CTRL_OUT) + plant.get(*PLANT_OUT))
        bits.append(int(ctrl.get("saturated")[0]))
    return bits


def make_pair(controller_dir, controller_md, plant_dir, plant_md, model):
    ctrl = Slave(controller_dir, controller_md, "controller")
    plant = Slave(plant_dir, plant_md, "plant")
    ctrl.initialize()
    plant.initialize(model=model)
    return ctrl, plant


@pytest.mark.parametrize("model", [0, 1])
def test_fmu_state_get_set_and_serialise_continue_bit_identically(
    controller_dir, controller_md, plant_dir, plant_md, model
):
    ctrl, plant = make_pair(controller_dir, controller_md, plant_dir, plant_md, model)
    try:
        run(ctrl, plant, 300)
        t_saved, k_saved = ctrl.time, ctrl.step_count
        c_state, p_state = ctrl.fmu.getFMUstate(), plant.fmu.getFMUstate()
        c_bytes = ctrl.fmu.serializeFMUstate(c_state)
        p_bytes = plant.fmu.serializeFMUstate(p_state)
        reference = run(ctrl, plant, 200)
        assert len(set(reference)) > 1000, "the continuation must exercise the outputs"

        # Restore in the same instances.
        ctrl.fmu.setFMUstate(c_state)
        plant.fmu.setFMUstate(p_state)
        for s in (ctrl, plant):
            s.step_count = k_saved
            s.time = t_saved
        assert run(ctrl, plant, 200) == reference
        ctrl.fmu.freeFMUstate(c_state)
        plant.fmu.freeFMUstate(p_state)

        # Restore serialised states into fresh instances, which have never stepped.
        ctrl2, plant2 = make_pair(controller_dir, controller_md, plant_dir, plant_md, model)
        try:
            c2 = ctrl2.fmu.deSerializeFMUstate(c_bytes)
            p2 = plant2.fmu.deSerializeFMUstate(p_bytes)
            ctrl2.fmu.setFMUstate(c2)
            plant2.fmu.setFMUstate(p2)
            for s in (ctrl2, plant2):
                s.step_count = k_saved
                s.time = t_saved
            assert run(ctrl2, plant2, 200) == reference
            ctrl2.fmu.freeFMUstate(c2)
            plant2.fmu.freeFMUstate(p2)
        finally:
            ctrl2.free()
            plant2.free()
    finally:
        ctrl.free()
        plant.free()


def damaged(good: bytes, foreign: bytes) -> dict[str, bytes]:
    flipped = bytearray(good)
    for i in range(min(8, len(flipped))):
        flipped[i] ^= 0xA5
    return {
        "truncated by one byte": good[:-1],
        "cut in half": good[: len(good) // 2],
        "one byte appended": good + b"\0",
        "header bytes flipped": bytes(flipped),
        "zeros of the right length": bytes(len(good)),
        "the other FMU's state": foreign,
    }


@pytest.mark.parametrize("which", ["controller", "plant"])
def test_damaged_serialised_state_is_refused_and_changes_nothing(
    controller_dir, controller_md, plant_dir, plant_md, which
):
    ctrl, plant = make_pair(controller_dir, controller_md, plant_dir, plant_md, 1)
    try:
        run(ctrl, plant, 50)
        c_state, p_state = ctrl.fmu.getFMUstate(), plant.fmu.getFMUstate()
        c_bytes = ctrl.fmu.serializeFMUstate(c_state)
        p_bytes = plant.fmu.serializeFMUstate(p_state)
        target, good, foreign, names = (
            (ctrl, c_bytes, p_bytes, CTRL_OUT) if which == "controller" else (plant, p_bytes, c_bytes, PLANT_OUT)
        )
        assert good != foreign
        before = float_bits(target.get(*names))
        for label, bad in damaged(good, foreign).items():
            n_log = len(target.log)
            with pytest.raises(FMICallException) as refused:
                target.fmu.deSerializeFMUstate(bad)
            assert refused.value.function == "fmi2DeSerializeFMUstate", label
            assert refused.value.status == 3, f"{label}: expected fmi2Error"
            assert len(target.log) > n_log, f"{label}: refused without a logged reason"
            assert float_bits(target.get(*names)) == before, label
        # The instance is unharmed: the genuine bytes still deserialise, and stepping goes on.
        restored = target.fmu.deSerializeFMUstate(good)
        target.fmu.setFMUstate(restored)
        target.fmu.freeFMUstate(restored)
        run(ctrl, plant, 5)
        ctrl.fmu.freeFMUstate(c_state)
        plant.fmu.freeFMUstate(p_state)
    finally:
        ctrl.free()
        plant.free()
