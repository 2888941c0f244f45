"""The paper's closed loop, ready to run: ``fc.examples.compliance().run(stop=1.0)``.

The loop (the controller FMU and the plant FMU, ``controller.tau -> plant.tau`` and
``plant.theta -> controller.theta``) is defined once, in the Rust crate ``closed_loop``, which
also writes the committed ``scenarios/*.toml``; these functions choose its fields and load it
as :func:`fsic_cosim.load` loads a file. The FMUs are looked up in ``fmu_dir``, else in
``$FSIC_FMU_DIR``, else in the FMUs the package carries (``fsic_cosim/fmus/``, when the wheel
was built with them), and a missing one is a :class:`UsageError` that says where it looked;
FMUs of another maths build than the package's are refused (:func:`check_builds`).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Optional, Union

from ._native import BUILD_ID, PLANT_BUILD_ID, PLANT_MODELS, Q_MODES, System, UsageError, _example, load
from .describe import describe

Mode = Union[str, int]

#: The FMUs the package carries, when its wheel was built with them.
PACKAGED = Path(__file__).resolve().parent / "fmus"


def fmu_dir(given: Optional[Union[str, "os.PathLike[str]"]] = None) -> Path:
    """Where the examples' FMUs are: ``given``, ``$FSIC_FMU_DIR`` or the package's own."""
    tried = []
    # A directory given is the only one looked in: a wrong one is an error, not a fallback.
    candidates = (given,) if given is not None else (os.environ.get("FSIC_FMU_DIR"), PACKAGED)
    for candidate in candidates:
        if candidate is None:
            continue
        d = Path(candidate)
        if (d / "fsic_controller.fmu").is_file() and (d / "joint_plant.fmu").is_file():
            check_builds(d)
            return d
        tried.append(str(d))
    raise UsageError("no fsic_controller.fmu and joint_plant.fmu in " + ", ".join(tried)
                     + " (pass fmu_dir=, set FSIC_FMU_DIR, or run `cargo xtask package`)")


def check_builds(directory: Union[str, "os.PathLike[str]"]) -> None:
    """Refuses FMUs of another maths build than the package's: the controller's build id (in
    its ``generationTool``) must be the one the extension links (:data:`BUILD_ID`, whose
    analysis ``fc.analysis`` computes), and the plant's the plant crate's
    (:data:`PLANT_BUILD_ID`)."""
    d = Path(directory)
    for name, expected in (("fsic_controller", BUILD_ID), ("joint_plant", PLANT_BUILD_ID)):
        found = describe(d / f"{name}.fmu").build_id
        if found != expected:
            raise UsageError(f"{d / (name + '.fmu')} is of the maths build {found}, not this package's {expected}: "
                             "rebuild the FMUs (`cargo xtask package`) or the package from the same sources")


def _code(kind: str, value: Mode, names: dict[str, int]) -> int:
    if isinstance(value, str):
        if value not in names:
            raise UsageError(f"{kind} {value!r} is not one of {', '.join(names)}")
        return names[value]
    if isinstance(value, bool) or not isinstance(value, int):
        raise UsageError(f"{kind} must be a name ({', '.join(names)}) or its integer, not {value!r}")
    return value


def _load(name: str, q_mode: Mode, plant: Mode, stop: float, algorithm: str, frequency: float, amplitude: float,
          theta0: float, fmus: Optional[Union[str, "os.PathLike[str]"]]) -> System:
    d = fmu_dir(fmus).resolve()
    text = _example(name, str(d / "fsic_controller.fmu"), str(d / "joint_plant.fmu"), _code("q_mode", q_mode, Q_MODES),
                    _code("plant", plant, PLANT_MODELS), float(stop), algorithm, float(frequency), float(amplitude),
                    float(theta0))
    with tempfile.TemporaryDirectory(prefix="fsic_example_") as t:
        path = Path(t) / f"{name}.toml"
        path.write_text(text, encoding="utf-8")
        return load(path)


def compliance(q_mode: Mode = "fsic", plant: Mode = "rigid", *, frequency: float = 0.4, amplitude: float = 0.5,
               stop: float = 20.0, algorithm: str = "gauss-seidel",
               fmu_dir: Optional[Union[str, "os.PathLike[str]"]] = None) -> System:
    """The compliance experiment (paper Fig. 9): the joint holds ``theta_ref = 0`` while
    ``tau_ext = amplitude sin(2 pi frequency t)`` N m pushes it; records ``plant.tau_ext``,
    ``plant.theta``, ``plant.theta_link``, ``controller.tau``, ``controller.d_hat`` and
    ``controller.saturated``."""
    return _load("compliance", q_mode, plant, stop, algorithm, frequency, amplitude, 0.0, fmu_dir)


def tracking(q_mode: Mode = "fsic", plant: Mode = "rigid", *, frequency: float = 0.4, amplitude: float = 0.5,
             stop: float = 20.0, algorithm: str = "gauss-seidel",
             fmu_dir: Optional[Union[str, "os.PathLike[str]"]] = None) -> System:
    """The tracking experiment (paper Fig. 10): ``theta_ref = amplitude sin(2 pi frequency t)``
    rad with the feedforward on and no push."""
    return _load("tracking", q_mode, plant, stop, algorithm, frequency, amplitude, 0.0, fmu_dir)


def stability(q_mode: Mode = "fsic", plant: Mode = "rigid", *, theta0: float = 0.05, stop: float = 20.0,
              algorithm: str = "gauss-seidel", fmu_dir: Optional[Union[str, "os.PathLike[str]"]] = None) -> System:
    """The stability experiment: the joint released from ``theta0`` rad, reference and push
    at 0; records ``plant.tau_ext``, ``plant.theta`` and ``controller.saturated`` (for
    :class:`fsic_cosim.Stability`)."""
    return _load("stability", q_mode, plant, stop, algorithm, 0.0, 0.0, theta0, fmu_dir)


__all__ = ["PACKAGED", "check_builds", "compliance", "fmu_dir", "stability", "tracking"]
