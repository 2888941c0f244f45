"""Parameter sweeps on Dask: many runs of one system, one row per case.

The system travels as bytes (:meth:`System.to_bytes`: the system file, its FMUs and tables):
workers need no file of the caller's. The bytes are the argument of one task, which the
scheduler keeps and can recompute, so no worker's death loses them (data scattered to a worker
would be lost with it); each case task depends on it. Each worker process keeps the systems it
has rebuilt by SHA-256, and its FMUs are unpacked and loaded once per process
(:func:`fsic_cosim.unpack_counts`, readable with ``client.run``).

A case is a dict of parameter overrides (``{"controller.Kp": 3.0, "plant.model": 1}``) that may
also carry ``stimuli`` (as :meth:`System.run` takes them) and its own ``start``, ``stop``,
``step`` and ``algorithm``. A case's run that fails, or whose metrics cannot be computed,
becomes a row with its ``error``; a case that kills its worker more often than Dask allows
(``distributed.scheduler.allowed-failures``) becomes an error row too. The sweep goes on.
"""

from __future__ import annotations

import os
import uuid
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ._guard import require_main_guard
from ._native import Compliance, MaxAbs, RmsError, Stability, System, UsageError

Metric = Union[Compliance, MaxAbs, Stability, RmsError]
Case = Mapping[str, Any]

#: Keys of a case that are not parameters.
RESERVED = ("stimuli", "start", "stop", "step", "algorithm")

_SYSTEMS: Dict[str, System] = {}


def _payload(sha: str, data: bytes) -> Tuple[str, bytes]:
    """The system as a task's result: its SHA-256 and its bytes."""
    return sha, data


def _system(payload: Tuple[str, bytes]) -> System:
    """This process's System for a payload, rebuilt once per SHA-256."""
    sha, data = payload
    system = _SYSTEMS.get(sha)
    if system is None:
        system = System.from_bytes(data)
        _SYSTEMS[sha] = system
    return system


def _run_options(case: Case, defaults: Mapping[str, Any]) -> Dict[str, Any]:
    options: Dict[str, Any] = {k: v for k, v in defaults.items() if v is not None}
    for k in ("start", "stop", "step", "algorithm"):
        if case.get(k) is not None:
            options[k] = case[k]
    options["set"] = {k: v for k, v in case.items() if k not in RESERVED}
    if case.get("stimuli") is not None:
        options["stimuli"] = dict(case["stimuli"])
    return options


def run_case(
    payload: Tuple[str, bytes],
    case: Case,
    defaults: Mapping[str, Any],
    metrics: Sequence[Metric],
) -> Dict[str, Any]:
    """One case on a worker: its metrics' values and ``error``, never an exception."""
    try:
        return dict(_system(payload).measure(list(metrics), **_run_options(case, defaults)))
    except KeyboardInterrupt:
        raise
    except Exception as e:  # a row, not a failed task
        return {"error": f"{type(e).__name__}: {e}"}


def _columns(cases: Sequence[Case], metrics: Sequence[Metric], rows: List[Mapping[str, Any]]) -> Dict[str, Any]:
    """The sweep's columns: the cases' parameters, each metric's values, ``error``."""
    names: List[str] = []
    for case in cases:
        for k in case:
            if k not in names and k not in RESERVED:
                names.append(k)
    extra = [k for k in RESERVED if any(k in c for c in cases)]
    out: Dict[str, Any] = {}

    def column(values: List[Any]) -> Any:
        if values and all(isinstance(v, (bool, np.bool_)) for v in values):
            return np.array(values, dtype=bool)
        if values and all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in values):
            return np.array(values, dtype=np.int64)
        if values and all(isinstance(v, (int, float, np.number)) and not isinstance(v, bool) for v in values):
            return np.array(values, dtype=np.float64)
        a = np.empty(len(values), dtype=object)
        a[:] = values
        return a

    for k in names + extra:
        out[k] = column([c.get(k) for c in cases])
    for m in metrics:
        for field in m.fields:
            key = f"{m.name}.{field}"
            values = [r.get(key) for r in rows]
            if field in ("verdict", "reason"):
                out[key] = column(["" if v is None else v for v in values])
            else:
                out[key] = np.array([np.nan if v is None else v for v in values], dtype=np.float64)
    out["error"] = column([str(r.get("error", "")) for r in rows])
    return out


def local_cluster(workers: int) -> Any:
    """A LocalCluster of ``workers`` single-threaded worker processes on 127.0.0.1, whose
    scheduler hands each worker one case at a time (``worker-saturation`` 1.0; Dask's default
    of 1.1 gives a one-thread worker two). A case that kills its worker then takes no other
    case down with it: Dask counts a worker's death against every task it was processing, and
    an innocent case that shared a dying worker too often would become a ``KilledWorker`` row."""
    require_main_guard("a sweep on a LocalCluster")
    import dask
    from dask.distributed import LocalCluster

    with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                            dashboard_address="127.0.0.1:0")


def _client(client: Any) -> Tuple[Any, List[Any]]:
    """The client to use and what to close at the end."""
    from dask.distributed import Client

    if client is None:
        cluster = local_cluster(os.cpu_count() or 1)
        c = Client(cluster)
        return c, [c, cluster]
    if isinstance(client, str):
        c = Client(client)
        return c, [c]
    return client, []


def _sweep(
    system: System,
    cases: Sequence[Case],
    metrics: Sequence[Metric],
    client: Any = None,
    *,
    start: Optional[float] = None,
    stop: Optional[float] = None,
    step: Optional[float] = None,
    algorithm: Optional[str] = None,
    record_every: int = 1,
    pandas: Optional[bool] = None,
    progress: Optional[Callable[[int, int], None]] = None,
    task: Callable[..., Dict[str, Any]] = run_case,
) -> Any:
    if not isinstance(system, System):
        raise UsageError(f"sweep: system must be a fsic_cosim.System (from load()), not {type(system).__name__}")
    cases = [dict(c) for c in cases]
    metrics = list(metrics)
    names = [m.name for m in metrics]
    for m in metrics:
        if not isinstance(m, (Compliance, MaxAbs, Stability, RmsError)):
            raise UsageError(f"sweep: a metric must be a Compliance, MaxAbs, Stability or RmsError, not {type(m).__name__}")
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise UsageError(f"sweep: two metrics are named {duplicates[0]!r}: give one a name= of its own")
    defaults = {"start": start, "stop": stop, "step": step, "algorithm": algorithm, "record_every": record_every}
    from dask.distributed import as_completed

    c, close = _client(client)
    try:
        sha = system.sha256
        payload = c.submit(_payload, sha, system.to_bytes(), key=f"fsic-system-{sha}", pure=False)
        token = uuid.uuid4().hex[:12]
        futures = [
            c.submit(task, payload, case, defaults, metrics, key=f"fsic-case-{token}-{i}", pure=False)
            for i, case in enumerate(cases)
        ]
        # Results are fetched as they complete, so that a worker that dies later cannot take
        # them with it. `as_completed` waits on the loop of our client `c`: by default it takes
        # Dask's current client's loop, and when that is another client (a `with Client(...)`
        # around the sweep, a sweep given an address) it waits on asyncio events of a loop
        # that is not the one setting them, and wakes late or never.
        index = {f.key: i for i, f in enumerate(futures)}
        found: Dict[int, Mapping[str, Any]] = {}
        for f, value in as_completed(futures, loop=c.loop, with_results=True, raise_errors=False):
            if not isinstance(value, dict):
                # A failed task: (type, exception, traceback), e.g. KilledWorker.
                e = value[1] if isinstance(value, tuple) and len(value) == 3 else value
                value = {"error": f"{type(e).__name__}: {e}"}
            found[index[f.key]] = value
            if progress is not None:
                progress(len(found), len(futures))
        rows: List[Mapping[str, Any]] = [found[i] for i in range(len(futures))]
        for f in futures:
            f.release()
        payload.release()
    finally:
        for x in close:
            x.close()
    columns = _columns(cases, metrics, rows)
    if pandas is False:
        return columns
    try:
        import pandas as pd
    except ImportError:
        if pandas:
            raise ImportError("sweep(pandas=True) needs pandas: pip install pandas") from None
        return columns
    return pd.DataFrame(columns)


def sweep(
    system: System,
    cases: Sequence[Case],
    metrics: Sequence[Metric],
    client: Any = None,
    *,
    start: Optional[float] = None,
    stop: Optional[float] = None,
    step: Optional[float] = None,
    algorithm: Optional[str] = None,
    record_every: int = 1,
    pandas: Optional[bool] = None,
    progress: Optional[Callable[[int, int], None]] = None,
) -> Any:
    """Runs every case of ``cases`` on Dask and measures it with ``metrics``.

    ``client``: None starts a LocalCluster of one worker process per core on 127.0.0.1 and
    closes it at the end; a ``dask.distributed.Client``, or a scheduler address
    (``"tcp://host:8786"``). ``start``, ``stop``, ``step``, ``algorithm`` and
    ``record_every`` apply to every case that does not set its own. ``progress``, when given,
    is called on the caller's side as ``progress(done, total)`` each time a case's row arrives
    (in the order the cases finish, ``done`` counting up to ``total``).

    Returns one row per case, in the order of ``cases``: a pandas DataFrame (a dict of NumPy
    arrays when pandas is not installed, or with ``pandas=False``). Columns: the cases'
    parameters (and ``stimuli``, ``start``, ... when a case sets them), each metric's values
    as ``<name>.<field>`` (``compliance.amplitude``, ``compliance.phase``,
    ``compliance.phase_deg``, ``max_abs.value``, ``rms_error.value``, ``stability.verdict``,
    ``stability.envelope``, ``stability.max_abs``, ``stability.saturated_at``,
    ``stability.end_time``, ``stability.reason``), and ``error``: empty when the case's run
    and metrics succeeded, otherwise the exception's class and the harness's message (its
    metric values are then NaN or empty).
    """
    return _sweep(
        system,
        cases,
        metrics,
        client,
        start=start,
        stop=stop,
        step=step,
        algorithm=algorithm,
        record_every=record_every,
        pandas=pandas,
        progress=progress,
    )


__all__ = ["RESERVED", "local_cluster", "run_case", "sweep"]
