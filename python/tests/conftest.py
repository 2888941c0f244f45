"""Fixtures of the fsic_cosim tests: the packaged FMUs (FSIC_FMU_DIR, set by `cargo xtask
test`) and short system files written next to copies of them."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def fmu_dir() -> Path:
    d = Path(os.environ.get("FSIC_FMU_DIR", ROOT / "target" / "fmu"))
    if not (d / "fsic_controller.fmu").exists():
        pytest.fail(f"no packaged FMUs in {d}: run `cargo xtask package` (or `cargo xtask test`)")
    return d


COMPLIANCE = """
[experiment]
stop = {stop}
step = 0.001
algorithm = "gauss-seidel"
order = ["controller", "plant"]

[[fmu]]
name = "controller"
path = "fmus/fsic_controller.fmu"
[fmu.parameters]
q_mode = 2

[[fmu]]
name = "plant"
path = "fmus/joint_plant.fmu"
[fmu.parameters]
model = 0

[[connection]]
from = "controller.tau"
to = "plant.tau"

[[connection]]
from = "plant.theta"
to = "controller.theta"

[[stimulus]]
input = "controller.theta_ref"
kind = "constant"
value = 0.0

[[stimulus]]
input = "plant.tau_ext"
kind = "sine"
amplitude = 0.5
frequency = 1.0

[record]
variables = ["plant.tau_ext", "plant.theta", "controller.tau", "controller.saturated"]
"""


def write_system(directory: Path, stop: float = 2.0) -> Path:
    """A compliance system file (1 Hz push, FSIC, rigid plant) over copies of the FMUs."""
    (directory / "fmus").mkdir(parents=True, exist_ok=True)
    for name in ("fsic_controller.fmu", "joint_plant.fmu"):
        shutil.copy(fmu_dir() / name, directory / "fmus" / name)
    path = directory / "system.toml"
    path.write_text(COMPLIANCE.format(stop=stop))
    return path


@pytest.fixture
def system_file(tmp_path: Path) -> Path:
    return write_system(tmp_path)
