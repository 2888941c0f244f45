"""Shared fixtures and helpers for the importer tests of the packaged FMUs.

These tests check the FMUs from the outside, the way third-party importers see them: fmpy (the
reference Python importer), libcosim and ecos, the last two also against the Rust master's binary
(`harness_bin`). They never link the Rust code; they load the `.fmu` files that `cargo xtask
package` wrote into the directory named by `FSIC_FMU_DIR`. A missing variable or file fails every
test that needs it (a skipped importer test would hide a broken package).

Value references are always looked up by name in the FMU's own modelDescription.xml, so the
tests keep working when the variable table is reordered and fail loudly when a name disappears.

`Slave` wraps fmpy's `FMU2Slave` with a logger callback that records every message (fmpy's native
proxy formats the printf-style message first), typed setters and getters by variable name, and
pre-built ctypes buffers for the hot loop of the closed-loop tests: a Python step costs tens of
microseconds, so the frequency-response runs of tens of thousands of steps stay within seconds.
"""

from __future__ import annotations

import ctypes
import itertools
import math
import os
import pathlib
import struct
import tomllib

import numpy as np
import pytest
import tomli_w
from fmpy import calloc, extract, free, read_model_description, simulate_fmu
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2True,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Real,
    fmi2ValueReference,
)
from fmpy.logging import addLoggerProxy

CONTROLLER = "fsic_controller"
PLANT = "joint_plant"
STATUS_LABELS = ["OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING"]


def fmu_file(identifier: str, fmi: str = "") -> pathlib.Path:
    """Path of `<identifier>.fmu` in `FSIC_FMU_DIR` (`fmi="fmi3"`: of its FMI 3.0 twin in the
    `fmi3` directory below); fails the test when either is missing."""
    directory = os.environ.get("FSIC_FMU_DIR")
    if not directory:
        pytest.fail(
            "FSIC_FMU_DIR is not set: it must name the directory with the packaged .fmu files "
            "(`cargo xtask test` sets it; by hand: `cargo xtask package`, then "
            "FSIC_FMU_DIR=target/fmu)",
            pytrace=False,
        )
    path = pathlib.Path(directory) / fmi / f"{identifier}.fmu"
    if not path.is_file():
        pytest.fail(
            f"FSIC_FMU_DIR={directory} has no {identifier}.fmu (run `cargo xtask package`)",
            pytrace=False,
        )
    return path.resolve()


@pytest.fixture(scope="session")
def plant_fmu() -> pathlib.Path:
    return fmu_file(PLANT)


@pytest.fixture(scope="session")
def controller_fmu() -> pathlib.Path:
    return fmu_file(CONTROLLER)


@pytest.fixture(scope="session")
def harness_bin() -> pathlib.Path:
    """The Rust master's binary: `FSIC_HARNESS` (set by `cargo xtask test`), else the release
    build in the repository's target directory; fails the test when it is missing."""
    configured = os.environ.get("FSIC_HARNESS")
    path = pathlib.Path(configured) if configured else (
        pathlib.Path(__file__).resolve().parents[2] / "target" / "release" / "harness")
    if not path.is_file():
        pytest.fail(
            f"the harness binary {path} is missing (`cargo xtask test` builds it; by hand: "
            "`cargo build --release -p harness`, or set FSIC_HARNESS)",
            pytrace=False,
        )
    return path.resolve()


@pytest.fixture(scope="session")
def plant_md(plant_fmu):
    return read_model_description(str(plant_fmu))


@pytest.fixture(scope="session")
def controller_md(controller_fmu):
    return read_model_description(str(controller_fmu))


@pytest.fixture(scope="session")
def plant_dir(plant_fmu, tmp_path_factory) -> str:
    """The plant FMU extracted once per session (fmpy loads the binary from there)."""
    target = tmp_path_factory.mktemp("joint_plant")
    return extract(str(plant_fmu), unzipdir=str(target))


@pytest.fixture(scope="session")
def controller_dir(controller_fmu, tmp_path_factory) -> str:
    target = tmp_path_factory.mktemp("fsic_controller")
    return extract(str(controller_fmu), unzipdir=str(target))


#: The committed scenario of the compliance experiment: the paper's closed loop as the Rust crate
#: `closed_loop` writes it (`cargo xtask scenarios`; a test of that crate holds the file to it).
#: These tests never link the Rust code and run before the Python package is built, so the loop
#: is read from this file, and a test changes the fields it needs.
LOOP_SCENARIO = pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "compliance.toml"


def loop_system(controller_fmu: pathlib.Path, plant_fmu: pathlib.Path) -> dict:
    """The paper's closed loop as a system-file table: `LOOP_SCENARIO` read with tomllib, its FMU
    paths pointed at the FMUs under test."""
    with LOOP_SCENARIO.open("rb") as f:
        system = tomllib.load(f)
    controller, plant = system["fmu"]
    assert (controller["name"], plant["name"]) == ("controller", "plant"), LOOP_SCENARIO
    controller["path"], plant["path"] = str(controller_fmu), str(plant_fmu)
    return system


def set_stimulus(system: dict, variable: str, signal: dict) -> None:
    """Drives the input `variable` of the loop `system` with `signal` (`{"kind": ..., ...}`)."""
    (entry,) = [s for s in system["stimulus"] if s["input"] == variable]
    entry.clear()
    entry.update(input=variable, **signal)


def write_system(path: pathlib.Path, system: dict) -> pathlib.Path:
    """Writes the system-file table `system` to `path` (tomli_w, of the package's pinned
    requirements installed in the same environment)."""
    path.write_text(tomli_w.dumps(system))
    return path


def variables(md) -> dict:
    """Name -> ScalarVariable of a model description."""
    return {v.name: v for v in md.modelVariables}


def float_bits(values) -> list[int]:
    """IEEE-754 bit patterns, so that "bit-identical" means exactly that (NaN == NaN, -0 != 0)."""
    return [struct.unpack("<Q", struct.pack("<d", float(v)))[0] for v in values]


def _dispatch_log(env, _instance, status, category, message):
    label = STATUS_LABELS[status] if 0 <= status < len(STATUS_LABELS) else str(status)
    record = (label, (category or b"").decode(), (message or b"").decode())
    _LOG_SINKS.setdefault(env or 0, []).append(record)


_LOG_SINKS: dict[int, list] = {}
_ENV_IDS = itertools.count(1)
_DISPATCH = fmi2CallbackLoggerTYPE(_dispatch_log)
_ALLOCATE = fmi2CallbackAllocateMemoryTYPE(calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(free)


# Route fmpy's default callbacks (used by simulate_fmu without a logger) to the dispatcher too.
_DEFAULT_ROUTE = fmi2CallbackFunctions()
_DEFAULT_ROUTE.logger = _DISPATCH
addLoggerProxy(ctypes.byref(_DEFAULT_ROUTE))


def simulate_logged(filename, **kwargs):
    """fmpy.simulate_fmu with the FMU's log messages collected; returns (result or exception,
    messages). fmpy's proxy keeps a raw pointer to the last logger it was given, and the one
    simulate_fmu builds dies with the call, so the persistent dispatcher is put back afterwards."""
    messages: list[tuple[str, str, str]] = []

    def logger(_env, _instance, status, category, message):
        label = STATUS_LABELS[status] if 0 <= status < len(STATUS_LABELS) else str(status)
        messages.append((label, (category or b"").decode(), (message or b"").decode()))

    try:
        return simulate_fmu(str(filename), logger=logger, **kwargs), messages
    except Exception as error:  # the caller asserts on the kind of failure
        return error, messages
    finally:
        addLoggerProxy(ctypes.byref(_DEFAULT_ROUTE))


class Slave:
    """One FMI 2.0 co-simulation instance driven through fmpy's FMU2Slave.

    `log` collects (status label, category, message) of every logger call of the FMU.
    """

    def __init__(self, unzipdir: str, md, instance_name: str = "instance", guid: str | None = None,
                 logging_on: bool = False, log: list | None = None):
        self.md = md
        self.vars = variables(md)
        # Pass `log` to keep the messages of an instantiation that fails.
        self.log: list[tuple[str, str, str]] = [] if log is None else log
        self.time = 0.0
        self.start_time = 0.0
        self.step_count = 0
        # fmpy's native logger proxy (it formats the printf-style message) forwards to one global
        # Python callback, the one of the last struct it was given; so every instance shares one
        # dispatcher and is told apart by its componentEnvironment.
        self._env = next(_ENV_IDS)
        _LOG_SINKS[self._env] = self.log
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = _DISPATCH
        self._callbacks.allocateMemory = _ALLOCATE
        self._callbacks.freeMemory = _FREE
        self._callbacks.componentEnvironment = self._env
        addLoggerProxy(ctypes.byref(self._callbacks))
        self.fmu = FMU2Slave(
            guid=md.guid if guid is None else guid,
            unzipDirectory=unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.alive = False
        try:
            self.fmu.instantiate(callbacks=self._callbacks, loggingOn=logging_on)
        except Exception:
            self.fmu.freeLibrary()
            _LOG_SINKS.pop(self._env, None)
            raise
        self.alive = True

    def messages(self) -> str:
        return "\n".join(f"[{s}] {c}: {m}" for s, c, m in self.log)

    def vr(self, name: str) -> int:
        if name not in self.vars:
            raise KeyError(f"{self.md.modelName} has no variable {name!r}")
        return self.vars[name].valueReference

    def set(self, **values) -> None:
        """Set variables by name with the setter of their declared type."""
        for name, value in values.items():
            kind = self.vars[name].type if name in self.vars else None
            vr = [self.vr(name)]
            if kind == "Real":
                self.fmu.setReal(vr, [float(value)])
            elif kind in ("Integer", "Enumeration"):
                self.fmu.setInteger(vr, [int(value)])
            elif kind == "Boolean":
                self.fmu.setBoolean(vr, [bool(value)])
            else:
                raise TypeError(f"variable {name!r} has unsupported type {kind!r}")

    def get(self, *names: str) -> list:
        out = []
        for name in names:
            kind = self.vars[name].type if name in self.vars else None
            vr = [self.vr(name)]
            if kind == "Real":
                out.append(self.fmu.getReal(vr)[0])
            elif kind in ("Integer", "Enumeration"):
                out.append(self.fmu.getInteger(vr)[0])
            elif kind == "Boolean":
                out.append(bool(self.fmu.getBoolean(vr)[0]))
            else:
                raise TypeError(f"variable {name!r} has unsupported type {kind!r}")
        return out

    def initialize(self, start_time: float = 0.0, stop_time: float | None = None, **start_values):
        """setupExperiment, start values (parameters and inputs), enter and exit initialisation."""
        self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        self.fmu.enterInitializationMode()
        self.set(**start_values)
        self.fmu.exitInitializationMode()
        self.time = start_time
        self.start_time = start_time
        self.step_count = 0

    def step(self, h: float) -> None:
        """One doStep from the current communication point t_k = t_0 + k h."""
        self.fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        self.step_count += 1
        self.time = self.start_time + self.step_count * h

    def free(self) -> None:
        """Free the instance; fmpy's freeInstance then unloads the library (dlclose)."""
        if self.alive:
            self.alive = False
            self.fmu.freeInstance()
        _LOG_SINKS.pop(self._env, None)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.free()
        return False


class RealPort:
    """Pre-built ctypes buffers to get or set a fixed list of Real variables, so that a call does
    not rebuild its arrays (the closed-loop tests run tens of thousands of steps)."""

    def __init__(self, slave: Slave, *names: str):
        self.slave = slave
        self.n = len(names)
        self.vrs = (fmi2ValueReference * self.n)(*[slave.vr(n) for n in names])
        self.values = (fmi2Real * self.n)()

    def set(self, *values: float) -> None:
        self.values[:] = values
        self.slave.fmu.fmi2SetReal(self.slave.fmu.component, self.vrs, self.n, self.values)

    def get(self) -> list[float]:
        self.slave.fmu.fmi2GetReal(self.slave.fmu.component, self.vrs, self.n, self.values)
        return self.values[:]


def closed_loop(controller: Slave, plant: Slave, n_steps: int, h: float, tau_ext, theta_ref=None) -> np.ndarray:
    """Gauss-Seidel loop, controller first: at t_k set the controller's theta from the plant's
    theta, step the controller, set the plant's tau from the controller's tau (and tau_ext(t_k),
    held over the step), step the plant. Returns the plant's theta after each step (element k
    is theta(t_{k+1}))."""
    ctrl_in = RealPort(controller, "theta_ref", "theta")
    ctrl_out = RealPort(controller, "tau")
    plant_in = RealPort(plant, "tau", "tau_ext")
    plant_out = RealPort(plant, "theta")
    if controller.step_count != plant.step_count:
        raise ValueError("controller and plant must stand at the same communication point")
    out = np.empty(n_steps)
    k0 = controller.step_count
    c_step, c_comp = controller.fmu.fmi2DoStep, controller.fmu.component
    p_step, p_comp = plant.fmu.fmi2DoStep, plant.fmu.component
    theta = plant_out.get()[0]
    for i in range(n_steps):
        t = controller.start_time + (k0 + i) * h
        ctrl_in.set(0.0 if theta_ref is None else theta_ref(t), theta)
        c_step(c_comp, t, h, fmi2True)
        plant_in.set(ctrl_out.get()[0], tau_ext(t))
        p_step(p_comp, t, h, fmi2True)
        theta = out[i] = plant_out.get()[0]
    for s in (controller, plant):
        s.step_count = k0 + n_steps
        s.time = s.start_time + s.step_count * h
    return out


def sine_amplitude(t: np.ndarray, y: np.ndarray, f: float) -> float:
    """Least-squares fit y = a sin(2 pi f t) + b cos(2 pi f t) + c; returns sqrt(a^2 + b^2)."""
    w = 2 * math.pi * f
    basis = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    return float(math.hypot(coef[0], coef[1]))
