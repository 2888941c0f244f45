"""fsic's analysis of the closed loop, for given controller parameters and frequencies.

``params`` is a dict of controller parameters by their FMI names (``{"q_mode": 1, "Kp": 3.0}``),
applied to the defaults (the paper's values, :func:`controller_params`). ``loop`` is
``"continuous"`` (the specification's loop in ``s``) or the sampled loop exactly as the FMUs
run it at ``Ts`` under ``"gauss-seidel"`` (no delay) or ``"jacobi"`` (a one-sample delay). The
plant is ``J = j_ratio * J_n`` and ``B = b`` (default ``B_n``). The values are those of the Rust
crate ``fsic`` (``fsic::analysis``), bit for bit.
"""

from __future__ import annotations

from typing import Any, Literal, Mapping, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

from . import _native

Loop = Literal["continuous", "gauss-seidel", "jacobi"]
Kind = Literal[
    "q",
    "sensitivity",
    "sensitivity_fb",
    "complementary",
    "complementary_fb",
    "compliance",
    "tracking",
    "tracking_error",
]
Params = Optional[Mapping[str, Union[float, int, bool]]]
Frequencies = Union[float, Sequence[float], npt.NDArray[np.float64]]


@overload
def response(kind: Kind, f: float, params: Params = ..., *, loop: Loop = ..., j_ratio: float = ..., b: Optional[float] = ...) -> complex: ...
@overload
def response(kind: Kind, f: Union[Sequence[float], npt.NDArray[np.float64]], params: Params = ..., *, loop: Loop = ..., j_ratio: float = ..., b: Optional[float] = ...) -> npt.NDArray[np.complex128]: ...
def response(
    kind: Kind,
    f: Frequencies,
    params: Params = None,
    *,
    loop: Loop = "continuous",
    j_ratio: float = 1.0,
    b: Optional[float] = None,
) -> Any:
    """The closed-loop response ``kind`` at ``f`` Hz (a number or an array), complex.

    ``kind``: ``q`` (the Q filter), ``sensitivity`` (S with the observer), ``sensitivity_fb``
    (S of the feedback alone), ``complementary`` (T with the observer), ``complementary_fb``,
    ``compliance`` (external torque to angle, rad/(N m)), ``tracking`` (Y/R),
    ``tracking_error`` (1 - Y/R).
    """
    scalar = np.ndim(f) == 0
    freqs = np.atleast_1d(np.asarray(f, dtype=np.float64)).tolist()
    values = _native._response(kind, freqs, dict(params) if params else None, loop=loop, j_ratio=j_ratio, b=b)
    return complex(values[0]) if scalar else values


def compliance(f: Frequencies, params: Params = None, *, loop: Loop = "continuous", j_ratio: float = 1.0, b: Optional[float] = None) -> Any:
    """Compliance ``theta/tau_ext`` at ``f`` Hz, rad/(N m), complex."""
    return response("compliance", f, params, loop=loop, j_ratio=j_ratio, b=b)


def S(f: Frequencies, params: Params = None, *, loop: Loop = "continuous", j_ratio: float = 1.0, b: Optional[float] = None, feedback_only: bool = False) -> Any:
    """The sensitivity S at ``f`` Hz: with the observer, or of the feedback alone."""
    return response("sensitivity_fb" if feedback_only else "sensitivity", f, params, loop=loop, j_ratio=j_ratio, b=b)


def T(f: Frequencies, params: Params = None, *, loop: Loop = "continuous", j_ratio: float = 1.0, b: Optional[float] = None, feedback_only: bool = False) -> Any:
    """The complementary sensitivity T at ``f`` Hz: with the observer, or of the feedback alone."""
    return response("complementary_fb" if feedback_only else "complementary", f, params, loop=loop, j_ratio=j_ratio, b=b)


def hinf_norm(kind: Kind, f_min: float = 1e-3, f_max: float = 1e2, params: Params = None, *, loop: Loop = "continuous", j_ratio: float = 1.0, b: Optional[float] = None) -> Tuple[float, float]:
    """The peak of ``|kind|`` between ``f_min`` and ``f_max`` Hz: ``(value, frequency in Hz)``."""
    return _native._hinf_norm(kind, f_min, f_max, dict(params) if params else None, loop=loop, j_ratio=j_ratio, b=b)


def stability_range(
    params: Params = None,
    *,
    criterion: Literal["continuous", "gauss-seidel", "jacobi", "small-gain"] = "continuous",
    b: Optional[float] = None,
) -> Tuple[Optional[float], Optional[float]]:
    """The stability boundaries in ``J/J_n`` around the nominal plant, ``(lower, upper)``:
    the range of the plant's inertia ratio for which the loop is stable (``continuous``, the
    sampled loop under ``gauss-seidel`` or ``jacobi``), or for which the sufficient small-gain
    condition holds (``small-gain``). A bound is None when none lies in [1e-4, 1e4]."""
    return _native._stability_range(dict(params) if params else None, criterion=criterion, b=b)


def controller_params(params: Params = None) -> dict[str, Union[float, int, bool]]:
    """Every controller parameter by FMI name: the defaults with ``params`` applied."""
    return _native.controller_params(dict(params) if params else None)


__all__ = ["S", "T", "compliance", "controller_params", "hinf_norm", "response", "stability_range"]
