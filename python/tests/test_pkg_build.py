"""Systems built in code (fc.SystemBuilder): the closed loop built from paths and from bytes
runs bit for bit as the same loop loaded from its system file; the builder's TOML loads to the
same system, its SSP archive runs in the harness as the TOML does; bad input is named."""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np
import pytest

import fsic_cosim as fc
from conftest import fmu_dir, write_system


def closed_loop(controller: fc.build.Source, plant: fc.build.Source, stop: float = 2.0) -> fc.SystemBuilder:
    """The compliance loop of conftest's system file (1 Hz push, FSIC, rigid plant)."""
    b = fc.SystemBuilder(stop=stop, step=0.001, algorithm="gauss-seidel", order=["controller", "plant"])
    b.fmu("controller", controller, q_mode=2)
    b.fmu("plant", plant, model=0)
    b.connect("controller.tau", "plant.tau").connect("plant.theta", "controller.theta")
    b.stimulus("controller.theta_ref", fc.Constant(0.0))
    b.stimulus("plant.tau_ext", fc.Sine(amplitude=0.5, frequency=1.0))
    b.record("plant.tau_ext", "plant.theta", "controller.tau", "controller.saturated")
    return b


def same(a: fc.Result, b: fc.Result) -> None:
    """The columns of ``b`` (all of them recorded in ``a`` too), bit for bit."""
    assert set(b.columns) <= set(a.columns)
    assert np.array_equal(a.time, b.time)
    for c in b.columns:
        assert np.array_equal(np.asarray(a[c]), np.asarray(b[c])), c


def test_built_from_paths_and_bytes_runs_as_the_system_file(tmp_path: Path):
    reference = fc.load(write_system(tmp_path / "file")).run()
    controller, plant = fmu_dir() / "fsic_controller.fmu", fmu_dir() / "joint_plant.fmu"
    same(closed_loop(controller, plant).build().run(), reference)
    same(closed_loop(controller.read_bytes(), plant.read_bytes()).build().run(), reference)


def test_the_toml_loads_to_the_same_system(tmp_path: Path):
    b = closed_loop(fmu_dir() / "fsic_controller.fmu", (fmu_dir() / "joint_plant.fmu").read_bytes())
    path = b.to_toml(tmp_path / "loop" / "system.toml")
    assert (tmp_path / "loop" / "plant.fmu").read_bytes() == (fmu_dir() / "joint_plant.fmu").read_bytes()
    assert 'kind = "sine"' in path.read_text()
    same(fc.load(path).run(), b.build().run())


def test_stimuli_kinds_and_a_table_from_arrays(tmp_path: Path):
    b = closed_loop(fmu_dir() / "fsic_controller.fmu", fmu_dir() / "joint_plant.fmu", stop=0.01)
    b._stimuli.pop()  # the sine on tau_ext
    b.stimulus("plant.tau_ext", fc.Table.from_arrays([0.0, 0.004, 0.01], [0.0, 0.2, 0.2]))
    r = b.build().run()
    tau_ext = np.asarray(r["plant.tau_ext"])
    assert tau_ext[0] == 0.0 and tau_ext[-1] == 0.2 and np.all(np.diff(tau_ext) >= 0) and 0.0 < tau_ext[3] < 0.2
    for signal in (fc.Step(time=0.005, after=0.3), fc.Ramp(duration=0.01, height=1.0), fc.Chirp(0.5, 0.1, 2.0, 0.01),
                   fc.Multisine([1.0, 2.0], [0.1, 0.2], [0.0, 0.5])):
        b._stimuli[-1] = ("plant.tau_ext", signal)
        assert len(b.build().run().time) == 11


def test_ssp_export_runs_as_the_toml(tmp_path: Path):
    b = closed_loop(fmu_dir() / "fsic_controller.fmu", fmu_dir() / "joint_plant.fmu")
    with pytest.raises(fc.UsageError, match="drop_stimuli=True"):
        b.to_ssp(tmp_path / "loop.ssp")
    warnings = b.to_ssp(tmp_path / "loop.ssp", drop_stimuli=True)
    assert any("stimul" in w for w in warnings)
    with zipfile.ZipFile(tmp_path / "loop.ssp") as z:
        assert {"SystemStructure.ssd", "resources/fsic_controller.fmu", "resources/joint_plant.fmu"} <= set(z.namelist())
    b._stimuli.clear()
    b._experiment["algorithm"] = "jacobi"  # SSP input runs Jacobi
    b.record("plant.theta", "controller.tau", "controller.saturated")  # outputs: what an SSP run records
    same(fc.load(tmp_path / "loop.ssp").run(), b.build().run())


def test_bad_input_is_named(tmp_path: Path):
    b = closed_loop(fmu_dir() / "fsic_controller.fmu", fmu_dir() / "joint_plant.fmu")
    b.connect("plant.nope", "controller.theta_ref")
    with pytest.raises(fc.UsageError, match="nope"):
        b.build()
    with pytest.raises(fc.UsageError, match="already in the system"):
        b.fmu("plant", fmu_dir() / "joint_plant.fmu")
    with pytest.raises(fc.UsageError, match="plant.J_l: a start value"):
        fc.SystemBuilder(stop=1.0, step=0.001).fmu("plant", fmu_dir() / "joint_plant.fmu", J_l={"x": 1.0})
    # A list is an array's values, which an FMI 2.0 Real does not take.
    with pytest.raises(fc.UsageError, match=r"plant\.J_l: expected a number for a Real variable, found array"):
        fc.SystemBuilder(stop=1.0, step=0.001).fmu("plant", fmu_dir() / "joint_plant.fmu", J_l=[1.0]).build()
    with pytest.raises(fc.UsageError, match="Sine.frequency must be a finite number"):
        fc.Sine(amplitude=1.0, frequency=float("inf")).entry()
    with pytest.raises(fc.UsageError, match="not a fsic_cosim signal"):
        fc.SystemBuilder(stop=1.0, step=0.001).stimulus("plant.tau_ext", 0.5)  # type: ignore[arg-type]
    with pytest.raises(fc.FmuLoadError):
        fc.SystemBuilder(stop=1.0, step=0.001).fmu("x", b"not an fmu").build()
