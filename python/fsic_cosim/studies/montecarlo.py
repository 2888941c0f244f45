"""Monte Carlo robustness: FSIC (``q_mode = 2``) against the conventional DOB (``q_mode = 1``)
on the two-inertia plant (``plant.model = 1``), under Gauss-Seidel and Jacobi, H = 1 ms.

``J_l``, ``k_belt``, ``Fc_m`` and ``backlash`` are drawn independently and uniformly within 0.5x
to 1.5x of the plant FMU's start values, from ``numpy.random.default_rng(seed)``; the same
draws serve every controller and algorithm. Each case runs the paper's stability experiment
(``stability_stop`` s from ``plant.theta0 = 0.05`` rad with the reference and ``tau_ext`` held
at 0; :class:`fsic_cosim.Stability` over the last 5 s with the command's saturation): stable,
unstable or undecided; a run that fails counts as unstable. ``P(unstable)`` has a
Clopper-Pearson 95 % interval (one-sided when no case is unstable). The worst case is the
largest tail envelope among the stable cases. The stable cases are then run again under a
0.5 N m sine of 0.4 Hz on ``plant.tau_ext``, and their compliance (:class:`fsic_cosim.Compliance`
after ``settle`` s) is a histogram.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np

import fsic_cosim as fc

from .. import figures
from .common import Progress, clopper_pearson, fmu_dir, load_system, start_values, table, write_csv

VARIED = ("J_l", "k_belt", "Fc_m", "backlash")
#: The controllers compared, by name; ``fc.Q_MODES`` gives their ``q_mode``.
CONTROLLERS = ("conventional", "fsic")
#: The plant of every run, by name; ``fc.PLANT_MODELS`` gives its ``model``.
PLANT = "two_inertia"
ALGORITHMS = ("gauss-seidel", "jacobi")
OFFSET = 0.05
FREQUENCY = 0.4
AMPLITUDE = 0.5
#: Bins per drawn parameter in the P(unstable) figure: equal widths of the ratio to the
#: default over the draw's range, 0.5 to 1.5 (200 cases a bin at full size).
BINS = 5


@dataclass
class Config:
    cases: int = 1000
    seed: int = 20260
    stability_stop: float = 60.0
    compliance_stop: float = 20.0
    settle: float = 5.0
    fmus: Optional[str] = None
    #: Progress lines on stderr during the sweeps (the command line's default).
    progress: bool = False


def draws(defaults: Dict[str, float], n: int, seed: int) -> List[Dict[str, float]]:
    """``n`` parameter sets, each of ``VARIED`` uniform in [0.5, 1.5] times its default."""
    rng = np.random.default_rng(seed)
    u = rng.uniform(0.5, 1.5, size=(n, len(VARIED)))
    return [{f"plant.{k}": float(defaults[k] * u[i, j]) for j, k in enumerate(VARIED)} for i in range(n)]


def run(config: Config, client: Any) -> Dict[str, Any]:
    """The study: every case's row, the summary per controller and algorithm, the defaults."""
    fmus = fmu_dir(config.fmus)
    defaults = start_values(fmus / "joint_plant.fmu", VARIED)
    params = draws(defaults, config.cases, config.seed)
    stability = fc.Stability("plant.theta", OFFSET, 5.0, saturation="controller.saturated")
    compliance = fc.Compliance("plant.theta", "plant.tau_ext", f=FREQUENCY, settle=config.settle)

    cases: List[Dict[str, Any]] = []
    for name in CONTROLLERS:
        for algorithm in ALGORITHMS:
            for i, p in enumerate(params):
                cases.append({"case": i, "controller.q_mode": fc.Q_MODES[name], "plant.model": fc.PLANT_MODELS[PLANT], "plant.theta0": OFFSET,
                              **p, "algorithm": algorithm})
    held = load_system(fmus, config.stability_stop)
    st = fc.sweep(held, [{k: v for k, v in c.items() if k != "case"} for c in cases], [stability], client, stop=config.stability_stop,
                  progress=Progress.when(config.progress, "montecarlo stability runs"))

    name_of = {code: name for name, code in fc.Q_MODES.items()}
    rows: List[Dict[str, Any]] = []
    for i, c in enumerate(cases):
        error = str(st["error"][i])
        verdict = "unstable" if error else str(st["stability.verdict"][i])
        rows.append({
            "controller": name_of[c["controller.q_mode"]],
            "algorithm": c["algorithm"],
            "case": c["case"],
            **{k: c[f"plant.{k}"] for k in VARIED},
            "verdict": verdict,
            "envelope": float(st["stability.envelope"][i]),
            "max_abs": float(st["stability.max_abs"][i]),
            "reason": str(st["stability.reason"][i]),
            "error": error,
            "compliance": math.nan,
            "compliance_error": "",
        })

    stable = [i for i, r in enumerate(rows) if r["verdict"] == "stable"]
    if stable:
        pushed = load_system(fmus, config.compliance_stop, frequency=FREQUENCY, amplitude=AMPLITUDE)
        cc = [{k: v for k, v in cases[i].items() if k not in ("case", "plant.theta0")} for i in stable]
        ct = fc.sweep(pushed, cc, [compliance], client, stop=config.compliance_stop,
                      progress=Progress.when(config.progress, "montecarlo compliance runs"))
        for j, i in enumerate(stable):
            rows[i]["compliance"] = float(ct["compliance.amplitude"][j])
            rows[i]["compliance_error"] = str(ct["error"][j])

    summary: List[Dict[str, Any]] = []
    for name in CONTROLLERS:
        for algorithm in ALGORITHMS:
            group = [r for r in rows if r["controller"] == name and r["algorithm"] == algorithm]
            n = len(group)
            count = {v: sum(r["verdict"] == v for r in group) for v in ("stable", "unstable", "undecided")}
            failed = sum(bool(r["error"]) for r in group)
            lo, hi = clopper_pearson(count["unstable"], n)
            env = [r["envelope"] for r in group if r["verdict"] == "stable"]
            worst = max(range(len(group)), key=lambda k: group[k]["envelope"] if group[k]["verdict"] == "stable" else -1.0) if env else None
            comp = np.array([r["compliance"] for r in group if r["verdict"] == "stable" and not r["compliance_error"]], dtype=float)
            summary.append({
                "controller": name,
                "algorithm": algorithm,
                "cases": n,
                "stable": count["stable"],
                "unstable": count["unstable"],
                "undecided": count["undecided"],
                "failed": failed,
                "p_unstable": count["unstable"] / n if n else math.nan,
                "ci_low": lo,
                "ci_high": hi,
                "ci": "one-sided" if count["unstable"] == 0 else "two-sided",
                "worst_envelope": max(env) if env else math.nan,
                "worst_case": group[worst]["case"] if worst is not None else "",
                "compliance_cases": len(comp),
                "compliance_excluded": n - len(comp),
                "compliance_min": float(comp.min()) if len(comp) else math.nan,
                "compliance_median": float(np.median(comp)) if len(comp) else math.nan,
                "compliance_max": float(comp.max()) if len(comp) else math.nan,
            })
    return {"rows": rows, "summary": summary, "defaults": defaults}


def binned(rows: List[Dict[str, Any]], defaults: Dict[str, float], bins: int = BINS) -> List[Dict[str, Any]]:
    """P(unstable) against each drawn parameter: per controller, algorithm, parameter and bin of
    the ratio ``value / default`` (``bins`` equal widths over [0.5, 1.5]), the cases, the
    unstable and undecided counts, ``P(unstable)`` with its Clopper-Pearson 95 % interval
    (one-sided when none is unstable) and the largest tail envelope of the stable cases."""
    out: List[Dict[str, Any]] = []
    groups = list(dict.fromkeys((r["controller"], r["algorithm"]) for r in rows))
    for controller, algorithm in groups:
        group = [r for r in rows if r["controller"] == controller and r["algorithm"] == algorithm]
        for k in VARIED:
            members: List[List[Dict[str, Any]]] = [[] for _ in range(bins)]
            for r in group:
                t = (r[k] / defaults[k] - 0.5) * bins
                members[min(bins - 1, max(0, int(math.floor(t))))].append(r)
            for b, m in enumerate(members):
                n = len(m)
                unstable = sum(r["verdict"] == "unstable" for r in m)
                lo, hi = clopper_pearson(unstable, n)
                env = [r["envelope"] for r in m if r["verdict"] == "stable"]
                out.append({
                    "controller": controller,
                    "algorithm": algorithm,
                    "parameter": k,
                    "ratio_low": 0.5 + b / bins,
                    "ratio_high": 0.5 + (b + 1) / bins,
                    "cases": n,
                    "unstable": unstable,
                    "undecided": sum(r["verdict"] == "undecided" for r in m),
                    "p_unstable": unstable / n if n else math.nan,
                    "ci_low": lo,
                    "ci_high": hi,
                    "worst_envelope": max(env) if env else math.nan,
                })
    return out


ROW_COLUMNS = ["controller", "algorithm", "case", *VARIED, "verdict", "envelope", "max_abs", "reason", "error", "compliance", "compliance_error"]
SUMMARY_COLUMNS = [
    "controller", "algorithm", "cases", "stable", "unstable", "undecided", "failed", "p_unstable", "ci_low", "ci_high", "ci",
    "worst_envelope", "worst_case", "compliance_cases", "compliance_excluded", "compliance_min", "compliance_median", "compliance_max",
]
BIN_COLUMNS = ["controller", "algorithm", "parameter", "ratio_low", "ratio_high", "cases", "unstable", "undecided",
               "p_unstable", "ci_low", "ci_high", "worst_envelope"]
PRINTED = ["controller", "algorithm", "cases", "stable", "unstable", "undecided", "failed", "p_unstable", "ci_low", "ci_high",
           "worst_envelope", "compliance_excluded", "compliance_median"]


def write(result: Dict[str, Any], out: Path, config: Config) -> List[Path]:
    """The CSV files and the figures (PNG and SVG, with matplotlib); returns their paths."""
    out.mkdir(parents=True, exist_ok=True)
    files = [out / name for name in ("montecarlo_cases.csv", "montecarlo_summary.csv", "montecarlo_bins.csv")]
    rows = result["rows"]
    write_csv(files[0], rows, ROW_COLUMNS)
    write_csv(files[1], result["summary"], SUMMARY_COLUMNS)
    series: Dict[str, List[float]] = {}
    for s in result["summary"]:
        key = f"{s['controller']} {s['algorithm']}"
        series[f"{key}, {s['compliance_excluded']} of {s['cases']} excluded (not stable, or a run failed)"] = [
            r["compliance"] for r in rows
            if f"{r['controller']} {r['algorithm']}" == key and r["verdict"] == "stable" and not r["compliance_error"]]
    figures.histograms(out / "montecarlo_compliance", f"Compliance at {FREQUENCY} Hz of the stable cases",
                       "|theta / tau_ext| (rad/(N m))", series)
    bins = binned(rows, result["defaults"])
    write_csv(files[2], bins, BIN_COLUMNS)

    groups = list(dict.fromkeys(f"{b['controller']} {b['algorithm']}" for b in bins))

    def panels(value: str, interval: bool) -> List[Any]:
        """Per drawn parameter, per group: (bin centre, value, error bar's ends)."""
        chosen = []
        for k in VARIED:
            series: Dict[str, List[Any]] = {}
            for g in groups:
                pts = []
                for b in bins:
                    if b["parameter"] == k and f"{b['controller']} {b['algorithm']}" == g:
                        v = b[value]
                        lo, hi = (b["ci_low"], b["ci_high"]) if interval else (v, v)
                        pts.append(((b["ratio_low"] + b["ratio_high"]) / 2, v, lo, hi))
                series[g] = pts
            chosen.append((f"{k} / {result['defaults'][k]:g}", series))
        return chosen

    paper = "the paper's plant (ratio 1)"
    figures.panels(out / "montecarlo_unstable", "P(unstable) per bin of each drawn parameter, Clopper-Pearson 95 %",
                   panels("p_unstable", True), "P(unstable)", mark_x=1.0, mark_label=paper)
    figures.panels(out / "montecarlo_envelope", "Worst stable case per bin: largest envelope of the last 5 s",
                   panels("worst_envelope", False), "envelope (rad)", log_y=True, mark_x=1.0, mark_label=paper)
    for stem in ("montecarlo_compliance", "montecarlo_unstable", "montecarlo_envelope"):
        files += [out / f"{stem}.png", out / f"{stem}.svg"]
    return files


def report(result: Dict[str, Any], config: Config) -> str:
    d = ", ".join(f"{k} = {v:g}" for k, v in result["defaults"].items())
    return (
        f"Monte Carlo robustness, two-inertia plant, {config.cases} cases per controller and algorithm, seed {config.seed}\n"
        f"varied uniformly in 0.5x..1.5x of {d}\n"
        f"stability: {config.stability_stop:g} s from theta0 = {OFFSET} rad; compliance: {AMPLITUDE} N m at {FREQUENCY} Hz, "
        f"{config.compliance_stop:g} s, settle {config.settle:g} s; P(unstable) with a Clopper-Pearson 95 % interval "
        f"(one-sided when 0 are unstable); a failed run counts as unstable\n\n"
        + table(result["summary"], PRINTED)
        + _worst_cases(result)
    )


def _worst_cases(result: Dict[str, Any]) -> str:
    """The drawn parameters of each group's worst stable case, as ratios to the defaults."""
    lines = []
    for s in result["summary"]:
        if s["worst_case"] == "":
            continue
        r = next(r for r in result["rows"] if r["controller"] == s["controller"] and r["algorithm"] == s["algorithm"]
                 and r["case"] == s["worst_case"])
        ratios = ", ".join(f"{k} x{r[k] / result['defaults'][k]:.3f}" for k in VARIED)
        lines.append(f"{s['controller']} {s['algorithm']}: case {r['case']}, envelope {r['envelope']:.4g} rad ({ratios})")
    return "\n\nworst stable case per group:\n" + "\n".join(lines) if lines else ""
