"""What both studies share: the loop of :mod:`fsic_cosim.examples` over the packaged FMUs, the plant's defaults from
its model description, the Dask client, the Clopper-Pearson interval (scipy), CSV at full
precision and printed tables; the figures are :mod:`fsic_cosim.figures` (matplotlib)."""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import fsic_cosim as fc

def fmu_dir(given: Optional[str] = None) -> Path:
    """The packaged FMUs: ``given``, else ``FSIC_FMU_DIR``, else ``target/fmu``."""
    d = Path(given or os.environ.get("FSIC_FMU_DIR", "target/fmu")).resolve()
    if not (d / "fsic_controller.fmu").exists() or not (d / "joint_plant.fmu").exists():
        raise SystemExit(f"no packaged FMUs in {d}: run `cargo xtask package` or set FSIC_FMU_DIR")
    return d


def load_system(fmus: Path, stop: float, frequency: Optional[float] = None, amplitude: float = 0.5) -> fc.System:
    """FSIC on the two-inertia plant, the loop of :mod:`fsic_cosim.examples`: the stability
    experiment (``tau_ext`` held at 0, from ``theta0 = 0.05`` rad, which the cases set too) or,
    with ``frequency``, the compliance experiment under a sine of ``amplitude`` N m."""
    if frequency is None:
        return fc.examples.stability("fsic", "two_inertia", theta0=0.05, stop=stop, fmu_dir=fmus)
    return fc.examples.compliance("fsic", "two_inertia", frequency=frequency, amplitude=amplitude, stop=stop,
                                  fmu_dir=fmus)


def start_values(fmu: Path, names: Iterable[str]) -> Dict[str, float]:
    """The start values of ``names`` in an FMU's model description, from the package's reader."""
    try:
        return {k: float(v) for k, v in fc.describe(fmu).start_values(names).items()}
    except fc.CosimError as e:
        raise SystemExit(str(e)) from None


class Client:
    """A Dask client for a study: the scheduler at ``address``, or the sweeps' LocalCluster
    (:func:`fsic_cosim.sweeps.local_cluster`) of one worker process per core, closed at the end."""

    def __init__(self, address: Optional[str] = None, workers: Optional[int] = None) -> None:
        from dask.distributed import Client as DaskClient

        from fsic_cosim.sweeps import local_cluster

        self._close: List[Any] = []
        if address:
            self.client = DaskClient(address)
        else:
            cluster = local_cluster(workers or os.cpu_count() or 1)
            self._close.append(cluster)
            self.client = DaskClient(cluster)
        self._close.insert(0, self.client)

    def __enter__(self) -> Any:
        return self.client

    def __exit__(self, *exc: Any) -> None:
        for x in self._close:
            x.close()


class Progress:
    """A sweep's ``progress`` callback for a long study: a line on stderr at most every
    ``every`` seconds, and at the last run, with the runs done, the time taken and the time
    left at the rate so far."""

    def __init__(self, label: str, every: float = 10.0) -> None:
        import time

        self._clock = time.monotonic
        self.label, self.every = label, every
        self.start = self._clock()
        self.last = -math.inf

    @classmethod
    def when(cls, on: bool, label: str) -> Optional["Progress"]:
        """A reporter when ``on``, else None (a sweep without progress lines)."""
        return cls(label) if on else None

    def __call__(self, done: int, total: int) -> None:
        import sys

        now = self._clock()
        if done < total and now - self.last < self.every:
            return
        self.last = now
        spent = now - self.start
        left = spent / done * (total - done) if done else math.nan
        print(f"{self.label}: {done} of {total} runs, {spent:.0f} s, about {left:.0f} s left", file=sys.stderr, flush=True)


# --- Clopper-Pearson -------------------------------------------------------------------------


def clopper_pearson(k: int, n: int, confidence: float = 0.95) -> Tuple[float, float]:
    """The exact (Clopper-Pearson) interval of a binomial proportion ``k/n``, from the beta
    quantiles of ``scipy.stats``: two-sided at ``confidence``, one-sided (``[0, upper]`` at
    ``confidence``) when ``k == 0``."""
    from scipy.stats import beta

    if n <= 0:
        return (math.nan, math.nan)
    alpha = 1.0 - confidence
    if k == 0:
        # P(X <= 0) = (1 - p)^n = alpha: the upper quantile of Beta(1, n).
        return (0.0, float(beta.ppf(confidence, 1, n)))
    lower = float(beta.ppf(alpha / 2, k, n - k + 1))
    upper = 1.0 if k == n else float(beta.ppf(1 - alpha / 2, k + 1, n - k))
    return (lower, upper)


# --- Output ----------------------------------------------------------------------------------


def write_csv(path: Path, rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> None:
    """A data file: every float as its shortest round-trip text, so that a row reads back as
    the very numbers that were computed (and a case reruns from its row exactly)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(columns)
        for r in rows:
            w.writerow([cell(r.get(c)) for c in columns])


def _plain(v: Any) -> Any:
    """NumPy scalars as the Python numbers they hold."""
    try:
        import numpy as np

        if isinstance(v, np.floating):
            return float(v)
        if isinstance(v, np.integer):
            return int(v)
    except ImportError:
        pass
    return v


def cell(v: Any) -> str:
    """A value as a data file holds it: floats at full precision (Python's ``repr``)."""
    v = _plain(v)
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return "nan" if math.isnan(v) else repr(v)
    return str(v)


def fmt(v: Any) -> str:
    """A value as a printed table shows it: floats with 6 significant digits."""
    v = _plain(v)
    if isinstance(v, float) and not math.isnan(v):
        return f"{v:.6g}"
    return cell(v)


def table(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """A plain text table."""
    cells = [[fmt(r.get(c)) for c in columns] for r in rows]
    widths = [max([len(c)] + [len(row[i]) for row in cells]) for i, c in enumerate(columns)]
    lines = ["  ".join(c.rjust(w) for c, w in zip(columns, widths))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(x.rjust(w) for x, w in zip(row, widths)) for row in cells]
    return "\n".join(lines)
