"""What both studies share: the system files over the packaged FMUs, the plant's defaults from
its model description, the Dask client, the Clopper-Pearson interval, CSV, printed tables and
figures drawn as plain SVG (no plotting library is needed)."""

from __future__ import annotations

import csv
import math
import os
import tempfile
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import fsic_cosim as fc

#: The system of both studies: FSIC on the two-inertia plant, the controller first under
#: Gauss-Seidel, H = Ts = 1 ms, the reference held at 0 and ``tau_ext`` either held at 0
#: (stability) or a sine (compliance).
SYSTEM = """
[experiment]
start = 0.0
stop = {stop}
step = 0.001
algorithm = "gauss-seidel"
order = ["controller", "plant"]

[[fmu]]
name = "controller"
path = "{controller}"
[fmu.parameters]
q_mode = {q_mode}

[[fmu]]
name = "plant"
path = "{plant}"
[fmu.parameters]
model = {model}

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

{tau_ext}

[record]
variables = ["plant.tau_ext", "plant.theta", "controller.saturated"]
"""

HELD = """[[stimulus]]
input = "plant.tau_ext"
kind = "constant"
value = 0.0"""

SINE = """[[stimulus]]
input = "plant.tau_ext"
kind = "sine"
amplitude = {amplitude}
frequency = {frequency}"""


def fmu_dir(given: Optional[str] = None) -> Path:
    """The packaged FMUs: ``given``, else ``FSIC_FMU_DIR``, else ``target/fmu``."""
    d = Path(given or os.environ.get("FSIC_FMU_DIR", "target/fmu")).resolve()
    if not (d / "fsic_controller.fmu").exists() or not (d / "joint_plant.fmu").exists():
        raise SystemExit(f"no packaged FMUs in {d}: run `cargo xtask package` or set FSIC_FMU_DIR")
    return d


def load_system(fmus: Path, stop: float, frequency: Optional[float] = None, amplitude: float = 0.5) -> fc.System:
    """The two-inertia system, ``tau_ext`` held at 0 or, with ``frequency``, a sine."""
    tau_ext = HELD if frequency is None else SINE.format(amplitude=amplitude, frequency=frequency)
    text = SYSTEM.format(
        stop=stop,
        q_mode=fc.Q_MODES["fsic"],
        model=fc.PLANT_MODELS["two_inertia"],
        controller=(fmus / "fsic_controller.fmu").as_posix(),
        plant=(fmus / "joint_plant.fmu").as_posix(),
        tau_ext=tau_ext,
    )
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "system.toml"
        path.write_text(text)
        return fc.load(str(path))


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


def _binom_cdf(k: int, n: int, p: float) -> float:
    """P(X <= k) for X ~ Binomial(n, p), the exact sum in log space."""
    if k < 0:
        return 0.0
    if k >= n:
        return 1.0
    if p <= 0.0:
        return 1.0
    if p >= 1.0:
        return 0.0
    lp, lq = math.log(p), math.log1p(-p)
    logs = [math.lgamma(n + 1) - math.lgamma(i + 1) - math.lgamma(n - i + 1) + i * lp + (n - i) * lq for i in range(k + 1)]
    m = max(logs)
    return min(1.0, math.exp(m) * sum(math.exp(x - m) for x in logs))


def _solve(f: Callable[[float], float], target: float, increasing: bool) -> float:
    """The p in [0, 1] with f(p) = target, f monotonic, by bisection to 1e-12."""
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if (f(mid) < target) == increasing:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-12:
            break
    return 0.5 * (lo + hi)


def clopper_pearson(k: int, n: int, confidence: float = 0.95) -> Tuple[float, float]:
    """The exact (Clopper-Pearson) interval of a binomial proportion ``k/n``: two-sided at
    ``confidence``, one-sided (``[0, upper]`` at ``confidence``) when ``k == 0``."""
    if n <= 0:
        return (math.nan, math.nan)
    alpha = 1.0 - confidence
    if k == 0:
        # P(X <= 0) = (1 - p)^n = alpha.
        return (0.0, 1.0 - alpha ** (1.0 / n))
    lower = _solve(lambda p: 1.0 - _binom_cdf(k - 1, n, p), alpha / 2, increasing=True)
    upper = 1.0 if k == n else _solve(lambda p: _binom_cdf(k, n, p), alpha / 2, increasing=False)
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


_RAMP = [(0.267, 0.005, 0.329), (0.230, 0.322, 0.546), (0.128, 0.567, 0.551), (0.369, 0.789, 0.383), (0.993, 0.906, 0.144)]


def colour(x: float) -> str:
    """A colour for ``x`` in [0, 1] (a viridis-like ramp), grey for NaN."""
    if x != x:
        return "#bbbbbb"
    x = min(1.0, max(0.0, x)) * (len(_RAMP) - 1)
    i = min(int(x), len(_RAMP) - 2)
    t = x - i
    r, g, b = (a + (b_ - a) * t for a, b_ in zip(_RAMP[i], _RAMP[i + 1]))
    return "#%02x%02x%02x" % (round(255 * r), round(255 * g), round(255 * b))


def _esc(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


PALETTE = ["#3b6fb6", "#d9822b", "#2a9d5c", "#b23a48"]


def _svg_open(w: float, h: float, title: str) -> List[str]:
    return [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
            f'<rect width="{w}" height="{h}" fill="white"/>',
            f'<text x="{w / 2}" y="20" text-anchor="middle" font-size="14">{_esc(title)}</text>']


def svg_histograms(path: Path, title: str, xlabel: str, series: Mapping[str, Sequence[float]], bins: int = 30) -> None:
    """One histogram per series, stacked, each over its own range (the series may differ by an
    order of magnitude, as FSIC's compliance and the conventional DOB's do). NaNs are left out;
    a series with no value gets an empty panel that says so."""
    w, left, right, ph, gap, top = 660, 60, 40, 110, 50, 40
    pw = w - left - right
    h = top + len(series) * (ph + gap)
    parts = _svg_open(w, h, title)
    for j, (name, s) in enumerate(series.items()):
        y0 = top + j * (ph + gap)
        values = [v for v in s if v == v]
        parts.append(f'<text x="{left}" y="{y0 + 4}" fill="{PALETTE[j % 4]}">{_esc(name)}: {len(values)} cases</text>')
        base = y0 + 10 + ph
        parts.append(f'<line x1="{left}" y1="{base}" x2="{left + pw}" y2="{base}" stroke="black"/>')
        parts.append(f'<line x1="{left}" y1="{y0 + 10}" x2="{left}" y2="{base}" stroke="black"/>')
        if not values:
            parts.append(f'<text x="{left + pw / 2}" y="{y0 + 10 + ph / 2}" text-anchor="middle">no case</text>')
            continue
        lo, hi = min(values), max(values)
        if hi <= lo:
            lo, hi = lo - 0.005 * abs(lo or 1), hi + 0.005 * abs(hi or 1)
        counts = [0] * bins
        for v in values:
            counts[min(bins - 1, int((v - lo) / (hi - lo) * bins))] += 1
        most = max(counts)
        for i, n in enumerate(counts):
            bh = ph * n / most
            parts.append(f'<rect x="{left + pw * i / bins:.2f}" y="{base - bh:.2f}" width="{pw / bins - 1:.2f}" height="{bh:.2f}" fill="{PALETTE[j % 4]}"/>')
        for i in range(0, bins + 1, max(1, bins // 5)):
            parts.append(f'<text x="{left + pw * i / bins:.1f}" y="{base + 15}" text-anchor="middle">{lo + (hi - lo) * i / bins:.4g}</text>')
        parts.append(f'<text x="{left - 6}" y="{y0 + 20}" text-anchor="end">{most}</text>')
        parts.append(f'<text x="{left - 6}" y="{base}" text-anchor="end">0</text>')
    parts.append(f'<text x="{w / 2}" y="{h - 10}" text-anchor="middle">{_esc(xlabel)}</text>')
    parts.append("</svg>")
    path.write_text("\n".join(parts) + "\n")


#: A point of :func:`svg_panels`: x, y and the ends of its error bar (``y`` both when none).
Point = Tuple[float, float, float, float]


def svg_panels(path: Path, title: str, panels: Sequence[Tuple[str, Mapping[str, Sequence[Point]]]], ylabel: str,
               log_y: bool = False, columns: int = 2) -> None:
    """Small multiples: one panel per ``(title, {series: points})``, a common y axis (linear
    from 0, or logarithmic), markers joined by lines with vertical error bars. Non-finite and,
    on a log axis, non-positive values are left out; the series keep their colours across the
    panels and are shifted a little apart so that coinciding points stay visible."""
    rows_ = (len(panels) + columns - 1) // columns
    pw, ph, left, gap_x, top, gap_y = 260, 170, 70, 40, 50, 55
    w = left + columns * (pw + gap_x) + 10
    names = list(dict.fromkeys(n for _, series in panels for n in series))
    # The legend below the panels, wrapped to the figure's width: (x, line offset) per name.
    legend: List[Tuple[float, float]] = []
    x, dy = float(left), 0.0
    for name in names:
        width = 14 + 7.2 * len(name) + 20
        if x + width > w and x > left:
            x, dy = float(left), dy + 16
        legend.append((x, dy))
        x += width
    legend_h = dy + 26
    h = top + rows_ * (ph + gap_y) + legend_h
    parts = _svg_open(w, h, title)
    ys = [v for _, series in panels for pts in series.values() for p in pts for v in p[1:]
          if math.isfinite(v) and (v > 0 or not log_y)]
    if log_y:
        lo = math.floor(math.log10(min(ys))) if ys else -1.0
        hi = math.ceil(math.log10(max(ys))) if ys else 0.0
        hi = max(hi, lo + 1)
    else:
        lo, hi = 0.0, (max(ys) if ys else 0.0)
        if hi > 0:
            # The axis ends at the first of 1, 2, 2.5, 5 or 10 times a power of ten above the data.
            e = 10.0 ** math.floor(math.log10(hi))
            hi = next(m * e for m in (1.0, 2.0, 2.5, 5.0, 10.0) if m * e >= hi)
        else:
            hi = 1.0

    def fy(v: float) -> float:
        t = math.log10(v) if log_y else v
        return (t - lo) / (hi - lo)

    for k, (sub, series) in enumerate(panels):
        x0 = left + (k % columns) * (pw + gap_x)
        y0 = top + (k // columns) * (ph + gap_y)
        xs = [p[0] for pts in series.values() for p in pts if math.isfinite(p[0])]
        xlo, xhi = (min(xs), max(xs)) if xs else (0.0, 1.0)
        span = (xhi - xlo) or 1.0
        xlo, xhi = xlo - 0.08 * span, xhi + 0.08 * span
        parts.append(f'<text x="{x0 + pw / 2}" y="{y0 - 8}" text-anchor="middle">{_esc(sub)}</text>')
        parts.append(f'<rect x="{x0}" y="{y0}" width="{pw}" height="{ph}" fill="none" stroke="black"/>')
        for t in sorted({p[0] for pts in series.values() for p in pts}):
            parts.append(f'<text x="{x0 + (t - xlo) / (xhi - xlo) * pw:.1f}" y="{y0 + ph + 15}" text-anchor="middle">{t:.3g}</text>')
        if k % columns == 0:
            ticks = range(int(lo), int(hi) + 1) if log_y else [lo + (hi - lo) * i / 4 for i in range(5)]
            for t in ticks:
                label = f"1e{int(t)}" if log_y else f"{t:.3g}"
                parts.append(f'<text x="{x0 - 5}" y="{y0 + ph * (1 - (t - lo) / (hi - lo)) + 4:.1f}" text-anchor="end">{label}</text>')
        for name, pts in series.items():
            j = names.index(name)
            shift = (j - (len(names) - 1) / 2) * 0.012 * (xhi - xlo)
            keep = [p for p in pts if all(math.isfinite(v) for v in p) and (not log_y or p[1] > 0)]
            xy = [(x0 + (p[0] + shift - xlo) / (xhi - xlo) * pw, y0 + ph * (1 - fy(p[1]))) for p in keep]
            if len(xy) > 1:
                d = " ".join(f"{a:.1f},{b:.1f}" for a, b in xy)
                parts.append(f'<polyline points="{d}" fill="none" stroke="{PALETTE[j % 4]}" stroke-width="1.2"/>')
            for p, (a, b) in zip(keep, xy):
                if p[2] != p[3] and (not log_y or p[2] > 0):
                    parts.append(f'<line x1="{a:.1f}" y1="{y0 + ph * (1 - fy(p[2])):.1f}" x2="{a:.1f}" y2="{y0 + ph * (1 - fy(p[3])):.1f}" stroke="{PALETTE[j % 4]}"/>')
                parts.append(f'<circle cx="{a:.1f}" cy="{b:.1f}" r="2.5" fill="{PALETTE[j % 4]}"/>')
    parts.append(f'<text x="16" y="{top + rows_ * (ph + gap_y) / 2}" text-anchor="middle" transform="rotate(-90 16 {top + rows_ * (ph + gap_y) / 2})">{_esc(ylabel)}</text>')
    for j, ((x, dy), name) in enumerate(zip(legend, names)):
        parts.append(f'<rect x="{x:.0f}" y="{h - legend_h + dy:.0f}" width="10" height="10" fill="{PALETTE[j % 4]}"/>')
        parts.append(f'<text x="{x + 14:.0f}" y="{h - legend_h + dy + 10:.0f}">{_esc(name)}</text>')
    parts.append("</svg>")
    path.write_text("\n".join(parts) + "\n")


def svg_heatmap(
    path: Path,
    title: str,
    xs: Sequence[float],
    ys: Sequence[float],
    z: Sequence[Sequence[float]],
    xlabel: str,
    ylabel: str,
    mark: Tuple[float, float],
    log: bool = False,
    labels: Optional[Mapping[float, str]] = None,
) -> None:
    """A heat map of ``z[i][j]`` at ``(xs[i], ys[j])`` with ``mark`` circled. ``labels``: a
    categorical map (value to name) instead of a colour ramp."""
    w, h, left, top_, right, bottom = 620, 520, 70, 40, 150, 60
    pw, ph = w - left - right, h - top_ - bottom
    nx, ny = len(xs), len(ys)
    finite = [v for row in z for v in row if v == v and (not log or v > 0)]
    lo = min(finite) if finite else 0.0
    hi = max(finite) if finite else 1.0
    if log and finite:
        lo, hi = math.log10(lo), math.log10(hi)

    def norm(v: float) -> float:
        if v != v or (log and v <= 0):
            return math.nan
        v = math.log10(v) if log else v
        return 0.5 if hi <= lo else (v - lo) / (hi - lo)

    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
             f'<rect width="{w}" height="{h}" fill="white"/>',
             f'<text x="{left + pw / 2}" y="22" text-anchor="middle" font-size="14">{_esc(title)}</text>']
    cw, ch = pw / nx, ph / ny
    cats = sorted(labels) if labels else []
    for i in range(nx):
        for j in range(ny):
            v = z[i][j]
            if labels:
                c = colour(cats.index(v) / max(len(cats) - 1, 1)) if v in labels else "#bbbbbb"
            else:
                c = colour(norm(v))
            parts.append(f'<rect x="{left + i * cw:.2f}" y="{top_ + (ny - 1 - j) * ch:.2f}" width="{cw + 0.3:.2f}" height="{ch + 0.3:.2f}" fill="{c}"/>')
    for i in range(nx):
        if nx <= 5 or i % 2 == 0:
            parts.append(f'<text x="{left + (i + 0.5) * cw:.1f}" y="{top_ + ph + 16}" text-anchor="middle">{xs[i]:.3g}</text>')
    for j in range(ny):
        if ny <= 5 or j % 2 == 0:
            parts.append(f'<text x="{left - 6}" y="{top_ + (ny - 1 - j + 0.5) * ch + 4:.1f}" text-anchor="end">{ys[j]:.3g}</text>')
    # The mark, placed by interpolation on the grid's (log x, linear y) axes.
    def place(vals: Sequence[float], v: float, logscale: bool) -> float:
        t = [math.log(a) if logscale else a for a in vals]
        u = math.log(v) if logscale else v
        if len(t) == 1 or t[-1] == t[0]:
            return 0.5
        return (u - t[0]) / (t[-1] - t[0]) * (len(t) - 1) + 0.5

    mx = left + place(xs, mark[0], True) * cw
    my = top_ + ph - place(ys, mark[1], False) * ch
    parts.append(f'<circle cx="{mx:.1f}" cy="{my:.1f}" r="{min(cw, ch) * 0.35 + 3:.1f}" fill="none" stroke="red" stroke-width="2.5"/>')
    parts.append(f'<text x="{left + pw / 2}" y="{h - 18}" text-anchor="middle">{_esc(xlabel)}</text>')
    parts.append(f'<text x="16" y="{top_ + ph / 2}" text-anchor="middle" transform="rotate(-90 16 {top_ + ph / 2})">{_esc(ylabel)}</text>')
    lx = left + pw + 20
    if labels:
        for k, v in enumerate(cats):
            parts.append(f'<rect x="{lx}" y="{top_ + 20 * k}" width="14" height="14" fill="{colour(k / max(len(cats) - 1, 1))}"/>')
            parts.append(f'<text x="{lx + 20}" y="{top_ + 20 * k + 12}">{_esc(labels[v])}</text>')
    else:
        for k in range(11):
            parts.append(f'<rect x="{lx}" y="{top_ + ph * (1 - (k + 1) / 11):.1f}" width="16" height="{ph / 11 + 0.5:.1f}" fill="{colour(k / 10)}"/>')
        fmtv = (lambda a: f"{10 ** a:.3g}") if log else (lambda a: f"{a:.3g}")
        parts.append(f'<text x="{lx + 22}" y="{top_ + 10}">{fmtv(hi)}</text>')
        parts.append(f'<text x="{lx + 22}" y="{top_ + ph}">{fmtv(lo)}</text>')
    parts.append(f'<text x="{lx}" y="{h - 18}" fill="red">o paper ({mark[0]:g} Hz, {mark[1]:g})</text>')
    parts.append("</svg>")
    path.write_text("\n".join(parts) + "\n")
