"""Systems built in code: FMUs by path or by bytes, instances with their parameters,
connections (with ``factor``/``offset``), typed stimuli, the experiment and the record list,
without writing TOML by hand.

>>> b = SystemBuilder(stop=20.0, step=1e-3, order=["controller", "plant"])
>>> b.fmu("controller", "target/fmu/fsic_controller.fmu", q_mode=2)
>>> b.fmu("plant", "target/fmu/joint_plant.fmu", model=0)
>>> b.connect("controller.tau", "plant.tau").connect("plant.theta", "controller.theta")
>>> b.stimulus("plant.tau_ext", Sine(amplitude=0.5, frequency=0.4))
>>> b.record("plant.theta", "controller.tau")
>>> system = b.build()               # a fsic_cosim.System, as load() gives, resolved
>>> b.to_toml("loop.toml")           # the same system as a system file
>>> b.to_ssp("loop.ssp", drop_stimuli=True)

The builder writes the system file that ``harness run`` reads (with ``tomli_w``) and has the
engine resolve it, so a system built in code is checked exactly as a file is: an unknown
variable, a connection of the wrong direction or a value of the wrong type is a
:class:`UsageError` that names it, raised by :meth:`SystemBuilder.build` (which resolves the
system with a run of one step). FMUs and tables given
as bytes are written beside the file (``build`` uses a temporary directory, whose files the
loaded system keeps in memory).
"""

from __future__ import annotations

import dataclasses
import math
import os
import tempfile
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from ._native import System, UsageError, _export_ssp, load

Source = Union[str, "os.PathLike[str]", bytes]


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise UsageError(f"{name} must be a finite number, not {value!r}")
    return float(value)


def _entry(kind: str, signal: Any) -> Dict[str, Any]:
    """A stimulus entry of ``kind`` from the fields of a signal made only of numbers."""
    name = type(signal).__name__
    return {"kind": kind, **{f.name: _number(f"{name}.{f.name}", getattr(signal, f.name))
                             for f in dataclasses.fields(signal)}}


@dataclasses.dataclass(frozen=True)
class Constant:
    """``value`` throughout."""

    value: float

    def entry(self) -> Dict[str, Any]:
        return _entry("constant", self)


@dataclasses.dataclass(frozen=True)
class Step:
    """``before`` until ``time``, then ``after``."""

    time: float
    after: float
    before: float = 0.0

    def entry(self) -> Dict[str, Any]:
        return _entry("step", self)


@dataclasses.dataclass(frozen=True)
class Ramp:
    """``offset + height * clamp((t - start_time) / duration, 0, 1)``."""

    duration: float
    height: float
    start_time: float = 0.0
    offset: float = 0.0

    def entry(self) -> Dict[str, Any]:
        return _entry("ramp", self)


@dataclasses.dataclass(frozen=True)
class Chirp:
    """A linear sweep from ``f0`` to ``f1`` over ``duration``, then at ``f1`` with continuous
    phase."""

    amplitude: float
    f0: float
    f1: float
    duration: float
    phase: float = 0.0
    offset: float = 0.0
    start_time: float = 0.0

    def entry(self) -> Dict[str, Any]:
        return _entry("chirp", self)


@dataclasses.dataclass(frozen=True)
class Sine:
    """``offset + amplitude sin(2 pi frequency (t - start_time) + phase)`` from ``start_time``."""

    amplitude: float
    frequency: float
    phase: float = 0.0
    offset: float = 0.0
    start_time: float = 0.0

    def entry(self) -> Dict[str, Any]:
        return _entry("sine", self)


@dataclasses.dataclass(frozen=True)
class Multisine:
    """``offset + sum_i amplitudes[i] sin(2 pi frequencies[i] (t - start_time) + phases[i])``."""

    frequencies: Sequence[float]
    amplitudes: Sequence[float]
    phases: Sequence[float]
    offset: float = 0.0
    start_time: float = 0.0

    def entry(self) -> Dict[str, Any]:
        lines = [list(self.frequencies), list(self.amplitudes), list(self.phases)]
        if len({len(x) for x in lines}) != 1:
            raise UsageError("Multisine: frequencies, amplitudes and phases must have one entry per line each")
        return {"kind": "multisine",
                "frequencies": [_number("Multisine.frequencies", x) for x in lines[0]],
                "amplitudes": [_number("Multisine.amplitudes", x) for x in lines[1]],
                "phases": [_number("Multisine.phases", x) for x in lines[2]],
                "offset": _number("Multisine.offset", self.offset),
                "start_time": _number("Multisine.start_time", self.start_time)}


@dataclasses.dataclass(frozen=True)
class Table:
    """Values from a CSV table (first column ``time``): a file by path, or the text or bytes of
    one. ``column`` defaults to the input's name; ``interpolation`` is ``"linear"`` or
    ``"hold"`` (default: linear for a continuous Real)."""

    source: Source
    column: Optional[str] = None
    interpolation: Optional[str] = None

    @staticmethod
    def from_arrays(time: Sequence[float], values: Sequence[float], column: str = "value",
                    interpolation: Optional[str] = None) -> "Table":
        """A table of two columns, ``time`` and ``column``, written at full precision."""
        if len(time) != len(values):
            raise UsageError(f"Table.from_arrays: {len(time)} times but {len(values)} values")
        rows = "".join(f"{_number('Table time', t)!r},{_number('Table value', v)!r}\n" for t, v in zip(time, values))
        return Table(f"time,{column}\n{rows}".encode(), column=column, interpolation=interpolation)


Signal = Union[Constant, Step, Ramp, Sine, Chirp, Multisine, Table]


@dataclasses.dataclass
class _Instance:
    name: str
    source: Source
    parameters: Dict[str, Any]


class SystemBuilder:
    """A system in code; see the module's documentation."""

    def __init__(self, *, stop: float, step: float, start: float = 0.0, algorithm: str = "gauss-seidel",
                 order: Optional[Sequence[str]] = None, tolerance: Optional[float] = None) -> None:
        self._experiment: Dict[str, Any] = {
            "start": _number("start", start), "stop": _number("stop", stop), "step": _number("step", step),
            "algorithm": algorithm}
        if order is not None:
            self._experiment["order"] = list(order)
        if tolerance is not None:
            self._experiment["tolerance"] = _number("tolerance", tolerance)
        self._instances: List[_Instance] = []
        self._connections: List[Dict[str, Any]] = []
        self._stimuli: List[tuple[str, Signal]] = []
        self._record: Optional[List[str]] = None

    def fmu(self, name: str, source: Source, **parameters: Any) -> "SystemBuilder":
        """An instance ``name`` of the FMU at ``source`` (a path, or the bytes of an ``.fmu``),
        with start values for its parameters."""
        if any(i.name == name for i in self._instances):
            raise UsageError(f"an instance named {name!r} is already in the system")
        if not isinstance(source, (bytes, str, os.PathLike)):
            raise UsageError(f"fmu {name!r}: the source must be a path or the bytes of an .fmu, not {type(source).__name__}")
        values: Dict[str, Any] = {}
        for key, value in parameters.items():
            if isinstance(value, (list, tuple)) or getattr(value, "ndim", 0) > 0:
                # An FMI 3.0 array variable's values, row-major (a NumPy array or nested lists).
                items = np.asarray(value, dtype=object).ravel().tolist()
                items = [getattr(x, "item", lambda x=x: x)() for x in items]
                bad = [x for x in items if not isinstance(x, (bool, int, float, str))]
                if bad:
                    raise UsageError(f"{name}.{key}: an array's values are bools, ints, floats or strs, not {type(bad[0]).__name__}")
                values[key] = items
                continue
            value = getattr(value, "item", lambda: value)()  # a NumPy scalar as the number it holds
            if not isinstance(value, (bool, int, float, str)):
                raise UsageError(f"{name}.{key}: a start value is a bool, int, float or str (or a list of them for an array), not {type(value).__name__}")
            values[key] = value
        self._instances.append(_Instance(name, source, values))
        return self

    def connect(self, output: str, input: str, *, factor: Optional[float] = None,
                offset: Optional[float] = None) -> "SystemBuilder":
        """``input = factor * output + offset`` at every exchange (floating-point ends only: Real,
        Float32, Float64)."""
        c: Dict[str, Any] = {"from": output, "to": input}
        if factor is not None:
            c["factor"] = _number("factor", factor)
        if offset is not None:
            c["offset"] = _number("offset", offset)
        self._connections.append(c)
        return self

    def stimulus(self, input: str, signal: Signal) -> "SystemBuilder":
        """Drives ``input`` with ``signal`` (:class:`Constant`, :class:`Step`, :class:`Sine`,
        :class:`Ramp`, :class:`Chirp`, :class:`Multisine`, :class:`Table`)."""
        if not isinstance(signal, (Constant, Step, Ramp, Sine, Chirp, Multisine, Table)):
            raise UsageError(f"stimulus on {input}: {signal!r} is not a fsic_cosim signal (Sine, Constant, ...)")
        self._stimuli.append((input, signal))
        return self

    def record(self, *names: str) -> "SystemBuilder":
        """The variables recorded (default: every output of every instance)."""
        self._record = list(names)
        return self

    def _file(self, directory: Path) -> Dict[str, Any]:
        """The system file's content, with every FMU and table given as bytes written into
        ``directory`` and every path absolute."""
        doc: Dict[str, Any] = {"experiment": dict(self._experiment), "fmu": []}
        for i in self._instances:
            if isinstance(i.source, bytes):
                path = directory / f"{i.name}.fmu"
                path.write_bytes(i.source)
            else:
                path = Path(os.fspath(i.source))
            entry: Dict[str, Any] = {"name": i.name, "path": str(path.resolve())}
            if i.parameters:
                entry["parameters"] = i.parameters
            doc["fmu"].append(entry)
        if self._connections:
            doc["connection"] = [dict(c) for c in self._connections]
        stimuli = []
        for n, (input, signal) in enumerate(self._stimuli):
            if isinstance(signal, Table):
                if isinstance(signal.source, bytes):
                    path = directory / f"table_{n}.csv"
                    path.write_bytes(signal.source)
                else:
                    path = Path(os.fspath(signal.source))
                s: Dict[str, Any] = {"kind": "table", "file": str(path.resolve())}
                if signal.column is not None:
                    s["column"] = signal.column
                if signal.interpolation is not None:
                    s["interpolation"] = signal.interpolation
            else:
                s = signal.entry()
            stimuli.append({"input": input, **s})
        if stimuli:
            doc["stimulus"] = stimuli
        if self._record is not None:
            doc["record"] = {"variables": self._record}
        return doc

    def to_toml(self, path: Union[str, "os.PathLike[str]"]) -> Path:
        """Writes the system file at ``path``; FMUs and tables given as bytes go beside it."""
        import tomli_w

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        text = tomli_w.dumps(self._file(path.parent.resolve()))
        path.write_text(text, encoding="utf-8")
        return path

    def build(self) -> System:
        """The system, loaded as :func:`fsic_cosim.load` loads a file, and resolved: a run of
        one step names here what is wrong with it (a variable, a connection, a value), rather
        than at the first run."""
        with tempfile.TemporaryDirectory(prefix="fsic_system_") as d:
            system = load(self.to_toml(Path(d) / "system.toml"))
        e = self._experiment
        system.run(stop=e["start"] + e["step"])
        return system

    def to_ssp(self, path: Union[str, "os.PathLike[str]"], *, name: Optional[str] = None,
               drop_stimuli: bool = False) -> List[str]:
        """Writes the system as an SSP 1.0 archive (SSP holds no stimuli: they are refused, or
        dropped with ``drop_stimuli``); returns the export's warnings."""
        out = Path(path)
        with tempfile.TemporaryDirectory(prefix="fsic_system_") as d:
            system = self.to_toml(Path(d) / "system.toml")
            return _export_ssp(str(system), str(out), name or out.stem, drop_stimuli)


__all__ = ["Chirp", "Constant", "Multisine", "Ramp", "Signal", "Sine", "Step", "SystemBuilder", "Table"]
