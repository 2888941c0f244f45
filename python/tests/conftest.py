"""Fixtures of the fsic_cosim tests: the packaged FMUs (FSIC_FMU_DIR, set by `cargo xtask
test`) and short system files of the paper's closed loop (``fc.examples``, the crate
``closed_loop``'s) over copies of them."""

from __future__ import annotations

import os
import shutil
import tomllib
from pathlib import Path

import pytest
import tomli_w

import fsic_cosim as fc
from fsic_cosim._native import _example

ROOT = Path(__file__).resolve().parents[2]


def fmu_dir() -> Path:
    d = Path(os.environ.get("FSIC_FMU_DIR", ROOT / "target" / "fmu"))
    if not (d / "fsic_controller.fmu").exists():
        pytest.fail(f"no packaged FMUs in {d}: run `cargo xtask package` (or `cargo xtask test`)")
    return d


#: What the compliance system of these tests records.
RECORD = ["plant.tau_ext", "plant.theta", "controller.tau", "controller.saturated"]


def write_system(directory: Path, stop: float = 2.0) -> Path:
    """A compliance system file over copies of the FMUs in ``directory/fmus``: the loop that
    ``fc.examples.compliance`` loads (FSIC, rigid plant, Gauss-Seidel), with a 0.5 N m push of
    1 Hz, and `RECORD` recorded."""
    fmus = directory / "fmus"
    fmus.mkdir(parents=True, exist_ok=True)
    for name in ("fsic_controller.fmu", "joint_plant.fmu"):
        shutil.copy(fmu_dir() / name, fmus / name)
    text = _example("compliance", str(fmus.resolve() / "fsic_controller.fmu"), str(fmus.resolve() / "joint_plant.fmu"),
                    fc.Q_MODES["fsic"], fc.PLANT_MODELS["rigid"], stop, "gauss-seidel", 1.0, 0.5, 0.0)
    system = tomllib.loads(text)
    system["record"]["variables"] = RECORD
    path = directory / "system.toml"
    path.write_text(tomli_w.dumps(system))
    return path


@pytest.fixture
def system_file(tmp_path: Path) -> Path:
    return write_system(tmp_path)
