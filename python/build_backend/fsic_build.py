"""The package's PEP 517 build backend: maturin's, after the FMUs are built.

maturin builds the extension crate alone, and on stable cargo a crate cannot depend on another
crate's cdylib, so the FMUs (two cdylibs, packaged with their generated descriptions) cannot
come from the extension's build. Before maturin builds the wheel, this backend runs the
repository's FMU packager, ``cargo xtask python-data``, which builds and packages both FMUs
(FMI 2.0 and FMI 3.0) and the SSP archive and copies them into the git-ignored
``fsic_cosim/fmus/``; ``[tool.maturin] include`` puts them in the wheel, where
``fsic_cosim.examples`` finds them. So ``pip install ./python`` from a fresh clone gives a
package that runs ``fc.examples.compliance()`` with no other step.

Source distributions are not supported: the FMUs are built from the whole repository (the
workspace's crates), which an sdist of ``python/`` would not hold.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path
from typing import Any, Mapping, Optional

import maturin

#: The repository: ``python/build_backend/`` is two levels below it.
ROOT = Path(__file__).resolve().parents[2]


def _stage_fmus() -> None:
    cargo = os.environ.get("CARGO") or shutil.which("cargo")
    if cargo is None:
        raise RuntimeError("building fsic_cosim needs cargo (the Rust toolchain) on PATH: the wheel carries FMUs built "
                           "from this repository")
    done = subprocess.run([cargo, "xtask", "python-data"], cwd=ROOT)
    if done.returncode != 0:
        raise RuntimeError(f"`cargo xtask python-data` in {ROOT} failed with exit status {done.returncode}; "
                           "its output is above")
    staged = ROOT / "python" / "fsic_cosim" / "fmus"
    missing = [n for n in ("fsic_controller.fmu", "joint_plant.fmu", "fsic_joint.ssp",
                           "fmi3/fsic_controller.fmu", "fmi3/joint_plant.fmu") if not (staged / n).is_file()]
    if missing:
        raise RuntimeError(f"`cargo xtask python-data` left no {', '.join(missing)} in {staged}")


def get_requires_for_build_wheel(config_settings: Optional[Mapping[str, Any]] = None) -> list[str]:
    return list(maturin.get_requires_for_build_wheel(config_settings))


def prepare_metadata_for_build_wheel(metadata_directory: str,
                                     config_settings: Optional[Mapping[str, Any]] = None) -> str:
    return str(maturin.prepare_metadata_for_build_wheel(metadata_directory, config_settings))


def build_wheel(wheel_directory: str, config_settings: Optional[Mapping[str, Any]] = None,
                metadata_directory: Optional[str] = None) -> str:
    _stage_fmus()
    return str(maturin.build_wheel(wheel_directory, config_settings, metadata_directory))


def build_sdist(sdist_directory: str, config_settings: Optional[Mapping[str, Any]] = None) -> str:
    raise RuntimeError("fsic_cosim has no source distribution: its FMUs are built from the whole repository; "
                       "build a wheel from a clone instead (pip install ./python)")


def build_editable(wheel_directory: str, config_settings: Optional[Mapping[str, Any]] = None,
                   metadata_directory: Optional[str] = None) -> str:
    _stage_fmus()
    return str(maturin.build_editable(wheel_directory, config_settings, metadata_directory))


def get_requires_for_build_editable(config_settings: Optional[Mapping[str, Any]] = None) -> list[str]:
    return list(maturin.get_requires_for_build_editable(config_settings))


def prepare_metadata_for_build_editable(metadata_directory: str,
                                        config_settings: Optional[Mapping[str, Any]] = None) -> str:
    return str(maturin.prepare_metadata_for_build_editable(metadata_directory, config_settings))
