"""The FSIC FMUs and the harness's FMI 2.0 master from Python.

- :func:`load` reads a system file (TOML) and the files it names; :meth:`System.run` runs it
  and returns a :class:`Result` of NumPy arrays (``result["plant.theta"]``, ``result.time``,
  ``result.to_pandas()``).
- :class:`Compliance`, :class:`MaxAbs`, :class:`Stability`, :class:`RmsError`: the harness's
  metrics, evaluated on a result (``spec.evaluate(result)``) or by :meth:`System.measure`.
- :mod:`fsic_cosim.analysis`: fsic's analysis (compliance, S, T, stability boundaries).
- :func:`sweep`: many runs on Dask, one row per case.
- :mod:`fsic_cosim.examples`: the paper's closed loop, ready to run
  (``fc.examples.compliance().run(stop=1.0)``, ``tracking``, ``stability``).
- :class:`SystemBuilder`: a system in code (FMUs by path or bytes, connections, typed
  stimuli :class:`Sine`, :class:`Constant`, :class:`Step`, :class:`Ramp`, :class:`Chirp`,
  :class:`Multisine`, :class:`Table`), built, or written as TOML or SSP.
- :func:`describe`: an FMU's model description (variables, types, start values, ranges,
  units), read by the package's own reader.
- :data:`Q_MODES`, :data:`PLANT_MODELS`: the controller modes and plant models by name, the
  values of ``controller.q_mode`` and ``plant.model`` (``fc.Q_MODES["fsic"]``), with their
  labels in :data:`Q_MODE_LABELS` and :data:`PLANT_MODEL_LABELS`.

Errors are :class:`CosimError` subclasses named after the harness's classes of failure:
:class:`UsageError`, :class:`FmuLoadError`, :class:`FmuFailure`, :class:`OutputError`
(and :class:`MetricError` for a metric that cannot be computed).
"""

from __future__ import annotations

import atexit as _atexit
from typing import Any

from . import analysis, examples
from .build import Chirp, Constant, Multisine, Ramp, Sine, Step, SystemBuilder, Table
from .describe import ModelDescription, Variable, describe
from ._native import (
    BUILD_ID,
    PLANT_BUILD_ID,
    Compliance,
    CosimError,
    CosimWarning,
    EarlyEndWarning,
    FmuFailure,
    FmuLoadError,
    MaxAbs,
    MetricError,
    OutputError,
    PLANT_MODEL_LABELS,
    PLANT_MODELS,
    Q_MODE_LABELS,
    Q_MODES,
    Result,
    RmsError,
    Stability,
    System,
    UsageError,
    load,
    run_count,
    unpack_counts,
)
from ._native import _cleanup

_atexit.register(_cleanup)


def sweep(*args: Any, **kwargs: Any) -> Any:
    """Runs many cases on Dask; see :func:`fsic_cosim.sweeps.sweep` (imported on first use,
    as Dask takes a while to import)."""
    from .sweeps import sweep as _sweep

    return _sweep(*args, **kwargs)


__all__ = [
    "PLANT_BUILD_ID",
    "Chirp",
    "Constant",
    "Multisine",
    "Ramp",
    "Sine",
    "Step",
    "SystemBuilder",
    "Table",
    "BUILD_ID",
    "Compliance",
    "CosimError",
    "CosimWarning",
    "EarlyEndWarning",
    "FmuFailure",
    "FmuLoadError",
    "MaxAbs",
    "ModelDescription",
    "MetricError",
    "OutputError",
    "PLANT_MODEL_LABELS",
    "PLANT_MODELS",
    "Q_MODE_LABELS",
    "Q_MODES",
    "Result",
    "RmsError",
    "Stability",
    "System",
    "UsageError",
    "Variable",
    "analysis",
    "examples",
    "describe",
    "load",
    "run_count",
    "sweep",
    "unpack_counts",
]
