"""Systems of FMI 3.0 FMUs (the FMI 3.0 archives of our FMUs, `fmi3/` in FSIC_FMU_DIR), and
of one FMU of each version, load, run and sweep as the FMI 2.0 system does, bit for bit."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Dict

import numpy as np
import pytest
from dask.distributed import Client, LocalCluster

import fsic_cosim as fc
from conftest import fmu_dir, write_system


def with_fmus(directory: Path, controller: str, plant: str) -> Path:
    """The compliance system with the controller and the plant taken from `fmi2` or `fmi3`."""
    path = write_system(directory)
    for name, version in (("fsic_controller.fmu", controller), ("joint_plant.fmu", plant)):
        source = fmu_dir() / name if version == "fmi2" else fmu_dir() / "fmi3" / name
        if not source.exists():
            pytest.fail(f"{source} is missing: run `cargo xtask package`")
        shutil.copy(source, directory / "fmus" / name)
    return path


def columns(path: Path, **options: object) -> Dict[str, np.ndarray]:
    r = fc.load(path).run(**options)
    assert r.status == "completed", r.message
    return {k: r[k] for k in r.keys()}


@pytest.mark.parametrize("controller,plant", [("fmi3", "fmi3"), ("fmi3", "fmi2"), ("fmi2", "fmi3")])
def test_a_system_with_fmi3_fmus_runs_bit_for_bit_as_the_fmi2_one(tmp_path: Path, controller: str, plant: str) -> None:
    for case in ({}, {"set": {"plant.model": 1, "controller.q_mode": 1}}):
        reference = columns(with_fmus(tmp_path / "two", "fmi2", "fmi2"), **case)
        got = columns(with_fmus(tmp_path / f"{controller}_{plant}", controller, plant), **case)
        assert list(got) == list(reference)
        for key in reference:
            assert got[key].dtype == reference[key].dtype, key
            assert np.array_equal(got[key], reference[key]), (key, case)
    assert np.max(np.abs(reference["plant.theta"])) > 0.01


def test_a_sweep_over_fmi3_fmus_equals_the_fmi2_sweep(tmp_path: Path) -> None:
    cases = [{"controller.q_mode": q, "plant.model": m} for q in (0, 2) for m in (0, 1)]
    metrics = [fc.MaxAbs("plant.theta"), fc.Compliance("plant.theta", "plant.tau_ext", 1.0, 0.0)]
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0") as c:
        with Client(c) as client:
            two = fc.sweep(fc.load(with_fmus(tmp_path / "two", "fmi2", "fmi2")), cases, metrics, client, stop=1.0)
            three = fc.sweep(fc.load(with_fmus(tmp_path / "three", "fmi3", "fmi3")), cases, metrics, client, stop=1.0)
    assert list(three.columns) == list(two.columns)
    for key in ("max_abs.value", "compliance.amplitude"):
        assert np.array_equal(three[key].to_numpy(), two[key].to_numpy()), key
    assert all(e == "" for e in three["error"])
