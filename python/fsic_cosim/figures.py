"""Figures with matplotlib (the ``plot`` extra): a run's columns against time
(:meth:`fsic_cosim.Result.plot`), and the studies' histograms, small multiples and heat maps,
each written as PNG and SVG.

Figures are made with :class:`matplotlib.figure.Figure` and the Agg canvas, never pyplot, so
nothing depends on a display or on pyplot's global state, and two threads can draw at once.
The SVG files are reproducible: a fixed ``svg.hashsalt`` for the element ids and no date in
the metadata, so that the same data give the same bytes.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, List, Mapping, Optional, Sequence, Tuple

#: The series' colours, kept across panels.
PALETTE = ["#3b6fb6", "#d9822b", "#2a9d5c", "#b23a48"]

#: A point of :func:`panels`: x, y and the ends of its error bar (``y`` both when none).
Point = Tuple[float, float, float, float]

_SVG = {"svg.hashsalt": "fsic_cosim", "svg.fonttype": "none"}


def _mpl() -> Any:
    try:
        import matplotlib
    except ImportError as e:
        raise ImportError("figures need matplotlib: install the plot extra, pip install 'fsic_cosim[plot]'") from e
    return matplotlib


def figure(width: float, height: float) -> Any:
    """A figure on the Agg canvas, size in inches."""
    _mpl()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save(fig: Any, stem: Path) -> List[Path]:
    """``stem``.png and ``stem``.svg, the SVG without a date and with fixed ids."""
    mpl = _mpl()
    stem.parent.mkdir(parents=True, exist_ok=True)
    png, svg = stem.with_suffix(".png"), stem.with_suffix(".svg")
    with mpl.rc_context(_SVG):
        fig.savefig(png, dpi=110, metadata={"Software": None})
        fig.savefig(svg, metadata={"Date": None, "Creator": None})
    return [png, svg]


def histograms(stem: Path, title: str, xlabel: str, series: Mapping[str, Sequence[float]], bins: int = 30) -> Any:
    """One histogram per series, stacked, each over its own range (FSIC's compliance and the
    conventional DOB's differ by an order of magnitude). NaNs are left out; a series with no
    value gets an empty panel that says so. Returns the figure."""
    fig = figure(7.0, 1.6 * max(len(series), 1) + 0.8)
    axes = fig.subplots(max(len(series), 1), 1, squeeze=False)[:, 0]
    for j, ((name, s), ax) in enumerate(zip(series.items(), axes)):
        values = [v for v in s if v == v]
        ax.set_title(f"{name}: {len(values)} cases", loc="left", fontsize=9, color=PALETTE[j % 4])
        if values:
            ax.hist(values, bins=bins, color=PALETTE[j % 4])
        else:
            ax.text(0.5, 0.5, "no case", transform=ax.transAxes, ha="center", va="center")
        ax.set_ylabel("cases")
    axes[-1].set_xlabel(xlabel)
    fig.suptitle(title)
    save(fig, stem)
    return fig


def panels(stem: Path, title: str, data: Sequence[Tuple[str, Mapping[str, Sequence[Point]]]], ylabel: str,
           log_y: bool = False, columns: int = 2, mark_x: Optional[float] = None, mark_label: str = "") -> Any:
    """Small multiples: one panel per ``(title, {series: points})`` on a shared y axis (linear
    from 0, or logarithmic), markers joined by lines with vertical error bars. Non-finite and,
    on a log axis, non-positive values are left out; the series keep their colours and are
    shifted a little apart so that coinciding points stay visible. ``mark_x`` draws a dashed
    vertical line in every panel (the paper's parameters). Returns the figure."""
    rows = max((len(data) + columns - 1) // columns, 1)
    fig = figure(3.4 * columns, 2.4 * rows + 0.9)
    axes = fig.subplots(rows, columns, squeeze=False, sharey=True)
    names = list(dict.fromkeys(n for _, series in data for n in series))
    for k, (sub, series) in enumerate(data):
        ax = axes[k // columns][k % columns]
        xs = [p[0] for pts in series.values() for p in pts if math.isfinite(p[0])]
        span = (max(xs) - min(xs)) if xs else 1.0
        for name, pts in series.items():
            j = names.index(name)
            shift = (j - (len(names) - 1) / 2) * 0.012 * (span or 1.0)
            keep = [p for p in pts if all(math.isfinite(v) for v in p) and (not log_y or p[1] > 0)]
            if not keep:
                continue
            x = [p[0] + shift for p in keep]
            y = [p[1] for p in keep]
            lo = [p[1] - p[2] if (not log_y or p[2] > 0) else 0.0 for p in keep]
            hi = [p[3] - p[1] for p in keep]
            ax.errorbar(x, y, yerr=[lo, hi], color=PALETTE[j % 4], marker="o", markersize=3, linewidth=1.2,
                        capsize=0, label=name if k == 0 else None)
        if mark_x is not None:
            ax.axvline(mark_x, color="red", linestyle="--", linewidth=1.0, label=mark_label if k == 0 and mark_label else None)
        ax.set_title(sub, fontsize=9)
        if log_y:
            ax.set_yscale("log")
        else:
            ax.set_ylim(bottom=0.0)
        if k % columns == 0:
            ax.set_ylabel(ylabel)
    for k in range(len(data), rows * columns):
        axes[k // columns][k % columns].set_visible(False)
    fig.suptitle(title)
    handles, labels = axes[0][0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 3), fontsize=8)
    save(fig, stem)
    return fig


def heatmap(stem: Path, title: str, xs: Sequence[float], ys: Sequence[float], z: Sequence[Sequence[float]],
            xlabel: str, ylabel: str, mark: Tuple[float, float], log: bool = False,
            labels: Optional[Mapping[float, str]] = None) -> Any:
    """A heat map of ``z[i][j]`` at ``(xs[i], ys[j])`` (x on a log axis) with ``mark``, the
    paper's tuning, circled. ``labels``: a categorical map (value to name) instead of a colour
    scale. Returns the figure."""
    mpl = _mpl()
    import numpy as np

    fig = figure(6.4, 5.0)
    ax = fig.subplots()
    values = np.array(z, dtype=float).T  # rows along y
    x_edges = _edges(np.log10(np.asarray(xs, dtype=float)))
    y_edges = _edges(np.asarray(ys, dtype=float))
    if labels:
        cats = sorted(labels)
        index = np.full(values.shape, np.nan)
        for k, v in enumerate(cats):
            index[values == v] = k
        cmap = mpl.colormaps["viridis"].resampled(max(len(cats), 1))
        mesh = ax.pcolormesh(10 ** x_edges, y_edges, np.ma.masked_invalid(index), cmap=cmap,
                             vmin=-0.5, vmax=len(cats) - 0.5)
        bar = fig.colorbar(mesh, ax=ax, ticks=range(len(cats)))
        bar.ax.set_yticklabels([labels[v] for v in cats])
    else:
        finite = values[np.isfinite(values) & ((values > 0) if log else True)]
        norm = None
        if log and finite.size:
            norm = mpl.colors.LogNorm(vmin=float(finite.min()), vmax=float(finite.max()))
        masked = np.ma.masked_where(~np.isfinite(values) | ((values <= 0) if log else False), values)
        mesh = ax.pcolormesh(10 ** x_edges, y_edges, masked, cmap="viridis", norm=norm)
        fig.colorbar(mesh, ax=ax)
    ax.set_xscale("log")
    # The grid's own values as ticks, plainly written, and no minor labels to crowd them.
    every = 1 if len(xs) <= 8 else 2
    ax.set_xticks(list(xs)[::every], [f"{x:.3g}" for x in list(xs)[::every]])
    ax.xaxis.set_minor_formatter(mpl.ticker.NullFormatter())
    ax.plot([mark[0]], [mark[1]], marker="o", markersize=14, markerfacecolor="none", markeredgecolor="red",
            markeredgewidth=2.0, linestyle="none", label=f"paper ({mark[0]:g} Hz, {mark[1]:g})")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    save(fig, stem)
    return fig


def _edges(centres: Any) -> Any:
    """Cell edges around sorted centres (half way between neighbours, mirrored at the ends)."""
    import numpy as np

    c = np.asarray(centres, dtype=float)
    if c.size == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    mid = (c[1:] + c[:-1]) / 2
    return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])


def plot_result(result: Any, columns: Optional[Sequence[str]] = None, path: Optional[Path] = None) -> Any:
    """The recorded columns of a run against time, one panel per column (Booleans as 0/1), as
    :meth:`fsic_cosim.Result.plot` draws them; written as PNG and SVG when ``path`` (a stem) is
    given. Returns the figure."""
    import numpy as np

    names = list(columns) if columns is not None else [c for c in result.columns if c != "time"]
    fig = figure(7.0, 1.5 * max(len(names), 1) + 0.6)
    axes = fig.subplots(max(len(names), 1), 1, squeeze=False, sharex=True)[:, 0]
    t = np.asarray(result.time)
    for ax, name in zip(axes, names):
        ax.plot(t, np.asarray(result[name], dtype=float), linewidth=1.0)
        ax.set_ylabel(name, fontsize=8)
    axes[-1].set_xlabel("time (s)")
    if path is not None:
        save(fig, Path(path))
    return fig


__all__ = ["PALETTE", "Point", "figure", "heatmap", "histograms", "panels", "plot_result", "save"]
