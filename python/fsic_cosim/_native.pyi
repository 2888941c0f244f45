"""Type stubs of the extension module fsic_cosim._native (checked with mypy.stubtest)."""

from os import PathLike
from typing import Any, Iterator, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

BUILD_ID: str
PLANT_BUILD_ID: str
#: The controller modes by name (``none``, ``conventional``, ``fsic``, ``fspac``): the value of
#: the controller FMU's ``q_mode``, and the label of the paper's report.
Q_MODES: dict[str, int]
Q_MODE_LABELS: dict[str, str]
#: The plant models by name (``rigid``, ``two_inertia``): the value of the plant FMU's
#: ``model``, and the label of the paper's report.
PLANT_MODELS: dict[str, int]
PLANT_MODEL_LABELS: dict[str, str]
__all__ = [
    "BUILD_ID", "PLANT_BUILD_ID", "Q_MODES", "Q_MODE_LABELS", "PLANT_MODELS", "PLANT_MODEL_LABELS",
    "CosimError", "UsageError", "FmuLoadError", "FmuFailure", "OutputError",
    "CosimWarning", "EarlyEndWarning", "System", "Result", "load", "run_count", "MetricError",
    "Compliance", "MaxAbs", "RmsError", "Stability", "_metric", "_response", "_hinf_norm",
    "_stability_range", "controller_params", "unpack_counts", "_cleanup", "_describe", "_export_ssp", "_example",
]

class CosimError(Exception):
    """Base class of every error of fsic_cosim; the message is the harness's."""

class UsageError(CosimError):
    """A system, option or value the harness refuses (the harness's exit code 2)."""

class FmuLoadError(CosimError):
    """An FMU that cannot be unpacked, read, loaded or instantiated (exit code 3)."""

class FmuFailure(CosimError):
    """An FMU failed during a run (exit code 4); `result` holds the rows recorded before."""

    result: Result
    log: list[str]

class OutputError(CosimError):
    """The results could not be recorded (exit code 5)."""

class MetricError(CosimError):
    """A metric that cannot be computed from a run."""

class CosimWarning(UserWarning):
    """A warning of the harness."""

class EarlyEndWarning(CosimWarning):
    """A run that an FMU ended early with fmi2Discard and fmi2Terminated."""

_Scalar = Union[float, int, bool, str]
# A scalar, or an FMI 3.0 array variable's values as a list (nested lists row by row).
_Value = Union[_Scalar, Sequence[Any]]
_Stimulus = Optional[Mapping[str, Any]]

@final
class Result:
    """The columns of one run: ``result["plant.theta"]``, ``result.time``, ``to_pandas()``."""

    @staticmethod
    def _from_parts(
        time: npt.ArrayLike,
        columns: Sequence[Tuple[str, Any]],
        status: str,
        end_time: Optional[float],
        message: str,
        warnings: Sequence[str],
    ) -> Result: ...
    def __reduce__(self) -> Tuple[Any, ...]: ...
    @property
    def time(self) -> npt.NDArray[np.float64]:
        """Row times, s."""
    @property
    def columns(self) -> list[str]:
        """The recorded variables, in order (without ``time``)."""
    @property
    def status(self) -> str:
        """``completed``, ``discarded``, ``cancelled`` or ``failed``."""
    @property
    def message(self) -> str:
        """Why the run ended early or failed (empty when it completed)."""
    @property
    def end_time(self) -> Optional[float]:
        """Where it ended early or failed, s."""
    @property
    def warnings(self) -> list[str]:
        """The warnings of resolution and of the run."""
    def keys(self) -> list[str]:
        """``time`` and the recorded variables."""
    def __len__(self) -> int: ...
    def __contains__(self, key: str, /) -> bool: ...
    def __iter__(self) -> Iterator[str]: ...
    def __getitem__(self, key: str, /) -> Any:
        """A column: a float64 array, or a list of str for a String variable."""
    def to_dict(self) -> dict[str, Any]:
        """``{"time": array, "plant.theta": array, ...}``."""
    def to_pandas(self) -> Any:
        """A pandas DataFrame (ImportError when pandas is not installed)."""
    def plot(self, columns: Optional[Sequence[str]] = None, path: Optional[Union[str, PathLike[str]]] = None) -> Any:
        """The recorded columns against time with matplotlib (the ``plot`` extra); PNG and SVG
        at ``path`` (without suffix) when given. Returns the figure."""

@final
class System:
    """A system file and its files, loaded."""

    @staticmethod
    def from_bytes(data: bytes) -> System:
        """A system from the bytes of ``to_bytes()``."""
    def to_bytes(self) -> bytes:
        """The system file and every file it names, as bytes."""
    def __reduce__(self) -> Tuple[Any, ...]: ...
    @property
    def name(self) -> str: ...
    @property
    def sha256(self) -> str: ...
    @property
    def parameter_set(self) -> Optional[str]: ...
    @property
    def files(self) -> list[Tuple[str, str, str, int]]:
        """``(path as written, "fmu" or "table", SHA-256, size)`` of each file."""
    @property
    def instances(self) -> list[str]: ...
    @property
    def experiment(self) -> dict[str, Any]: ...
    def run(
        self,
        *,
        set: Optional[Mapping[str, _Value]] = None,
        stimuli: Optional[Mapping[str, _Stimulus]] = None,
        start: Optional[float] = None,
        stop: Optional[float] = None,
        step: Optional[float] = None,
        algorithm: Optional[str] = None,
        record: Union[str, Sequence[str], None] = None,
        record_every: int = 1,
    ) -> Result:
        """Runs once and returns the recorded columns as NumPy arrays."""
    def measure(
        self,
        metrics: Sequence[_Metric],
        *,
        set: Optional[Mapping[str, _Value]] = None,
        stimuli: Optional[Mapping[str, _Stimulus]] = None,
        start: Optional[float] = None,
        stop: Optional[float] = None,
        step: Optional[float] = None,
        algorithm: Optional[str] = None,
        record_every: int = 1,
    ) -> dict[str, Any]:
        """Runs once and evaluates ``metrics``: ``{"<name>.<field>": value, "error": str}``."""

def load(path: Union[str, PathLike[str]], parameter_set: Optional[str] = None) -> System:
    """Reads a system file (TOML) and every file it names, and loads its FMUs. An SSP (``.ssp``,
    ``.ssd`` or its directory) is resolved with ``parameter_set`` applied."""

def _describe(path: Union[str, PathLike[str]]) -> dict[str, Any]:
    """The model description of an FMU as plain data (see :func:`fsic_cosim.describe`)."""

def _export_ssp(system: str, out: str, name: str, drop_stimuli: bool = False) -> list[str]:
    """Writes the system file ``system`` as the SSP archive ``out``; returns the warnings."""

def _example(name: str, controller: str, plant: str, q_mode: int, model: int, stop: float, algorithm: str,
             frequency: float, amplitude: float, theta0: float) -> str:
    """The TOML text of the closed loop ``name`` of the crate closed_loop."""

def run_count() -> int:
    """How many runs this process has made."""

def unpack_counts() -> dict[str, int]:
    """How many times each FMU was unpacked and loaded in this process, by SHA-256."""

def _cleanup() -> None: ...

@final
class Compliance:
    """The compliance output/input at ``f`` Hz over whole periods from ``settle`` s."""

    def __new__(cls, output: str, input: str, f: float, settle: float, *, name: Optional[str] = None) -> Compliance: ...
    @property
    def output(self) -> str: ...
    @property
    def input(self) -> str: ...
    @property
    def f(self) -> float: ...
    @property
    def settle(self) -> float: ...
    @property
    def name(self) -> str: ...
    @property
    def fields(self) -> list[str]: ...
    def evaluate(self, result: Result) -> dict[str, Any]: ...
    def __reduce__(self) -> Tuple[Any, ...]: ...

@final
class MaxAbs:
    """``max |variable|`` over ``[start, end)``."""

    def __new__(cls, variable: str, start: Optional[float] = None, end: Optional[float] = None, *, name: Optional[str] = None) -> MaxAbs: ...
    @property
    def variable(self) -> str: ...
    @property
    def start(self) -> Optional[float]: ...
    @property
    def end(self) -> Optional[float]: ...
    @property
    def name(self) -> str: ...
    @property
    def fields(self) -> list[str]: ...
    def evaluate(self, result: Result) -> dict[str, Any]: ...
    def __reduce__(self) -> Tuple[Any, ...]: ...

@final
class RmsError:
    """RMS of ``variable`` over ``[start, end)`` of a completed run."""

    def __new__(cls, variable: str, start: Optional[float] = None, end: Optional[float] = None, *, name: Optional[str] = None) -> RmsError: ...
    @property
    def variable(self) -> str: ...
    @property
    def start(self) -> Optional[float]: ...
    @property
    def end(self) -> Optional[float]: ...
    @property
    def name(self) -> str: ...
    @property
    def fields(self) -> list[str]: ...
    def evaluate(self, result: Result) -> dict[str, Any]: ...
    def __reduce__(self) -> Tuple[Any, ...]: ...

@final
class Stability:
    """The stability criterion of a run started ``offset`` away from rest."""

    def __new__(
        cls,
        variable: str,
        offset: float,
        window: float,
        *,
        stable: float = 0.1,
        unstable: float = 10.0,
        saturation: Optional[str] = None,
        name: Optional[str] = None,
    ) -> Stability: ...
    @property
    def variable(self) -> str: ...
    @property
    def offset(self) -> float: ...
    @property
    def window(self) -> float: ...
    @property
    def stable(self) -> float: ...
    @property
    def unstable(self) -> float: ...
    @property
    def saturation(self) -> Optional[str]: ...
    @property
    def name(self) -> str: ...
    @property
    def fields(self) -> list[str]: ...
    def evaluate(self, result: Result) -> dict[str, Any]: ...
    def __reduce__(self) -> Tuple[Any, ...]: ...

_Metric = Union[Compliance, MaxAbs, Stability, RmsError]

def _metric(class_name: str, kwargs: Mapping[str, Any]) -> _Metric: ...
def _response(
    kind: str,
    f: Sequence[float],
    params: Optional[Mapping[str, Union[float, int, bool]]] = None,
    *,
    loop: str = "continuous",
    j_ratio: float = 1.0,
    b: Optional[float] = None,
) -> npt.NDArray[np.complex128]: ...
def _hinf_norm(
    kind: str,
    f_min: float,
    f_max: float,
    params: Optional[Mapping[str, Union[float, int, bool]]] = None,
    *,
    loop: str = "continuous",
    j_ratio: float = 1.0,
    b: Optional[float] = None,
) -> Tuple[float, float]: ...
def _stability_range(
    params: Optional[Mapping[str, Union[float, int, bool]]] = None,
    *,
    criterion: str = "continuous",
    b: Optional[float] = None,
) -> Tuple[Optional[float], Optional[float]]: ...
def controller_params(params: Optional[Mapping[str, Union[float, int, bool]]] = None) -> dict[str, Union[float, int, bool]]:
    """Every controller parameter by FMI name: the defaults with ``params`` applied."""
