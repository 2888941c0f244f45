"""Tuning map of the impedance-shaping Q filter ``Q = (-tau_u s + 1)/((tau_l s + 1)(tau_q s + 1))``
(FSIC, ``q_mode = 2``), ``tau_q`` at its default.

The grid (``grid`` x ``grid``, 15 x 15 by default): the compliance onset ``1/(2 pi tau_u)`` at
``0.5 * 2.5^((i - c)/c)`` Hz, ``c = (grid - 1)/2`` (7 for 15 points: 0.2 to 1.25 Hz, 0.5 Hz at
the middle), and the gain increase ``tau_u/tau_l`` from 1.0 to 3.8 in ``grid`` even steps (0.2
for 15 points, 1.4 at index 2). Per point, from fsic's analysis (:mod:`fsic_cosim.analysis`, the
nominal rigid plant): ``|compliance|`` at 0.1 Hz and 0.5 Hz of the loop sampled at Ts under
Gauss-Seidel, and that loop's stability range in ``J/J_n``. Per point, co-simulated on the
two-inertia plant under Gauss-Seidel: the compliance at 0.5 Hz (a 0.5 N m sine on
``plant.tau_ext``) and the stability verdict with ``J_l`` doubled (the paper's stability
experiment, ``theta0 = 0.05`` rad; a failed run counts as unstable). The paper's point
(0.5 Hz, 1.4) is marked on every map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Optional

import fsic_cosim as fc

from .. import figures
from .common import Progress, fmu_dir, load_system, start_values, table, write_csv

PAPER = (0.5, 1.4)
OFFSET = 0.05
FREQUENCY = 0.5
AMPLITUDE = 0.5
VERDICTS = {0.0: "stable", 1.0: "undecided", 2.0: "unstable"}


@dataclass
class Config:
    grid: int = 15
    stability_stop: float = 60.0
    compliance_stop: float = 21.0
    settle: float = 5.0
    fmus: Optional[str] = None
    #: Progress lines on stderr during the sweeps (the command line's default).
    progress: bool = False


def axes(n: int) -> tuple[List[float], List[float]]:
    """The onsets (Hz) and the gain increases of an ``n`` x ``n`` grid."""
    c = (n - 1) / 2
    onsets = [0.5 * 2.5 ** ((i - c) / c) if c else 0.5 for i in range(n)]
    gains = [round(1.0 + 2.8 * j / (n - 1), 12) if n > 1 else 1.4 for j in range(n)]
    return onsets, gains


def _analytic(params: Dict[str, float]) -> Dict[str, Any]:
    out: Dict[str, Any] = {}
    c = fc.analysis.compliance([0.1, 0.5], params, loop="gauss-seidel")
    out["analytic_c01"] = float(abs(c[0]))
    out["analytic_c05"] = float(abs(c[1]))
    try:
        lo, hi = fc.analysis.stability_range(params, criterion="gauss-seidel")
        out["j_low"] = math.nan if lo is None else float(lo)
        out["j_high"] = math.nan if hi is None else float(hi)
        out["analytic_error"] = ""
    except Exception as e:  # unstable at J = J_n
        out["j_low"] = out["j_high"] = math.nan
        out["analytic_error"] = f"{type(e).__name__}: {e}"
    return out


def run(config: Config, client: Any) -> Dict[str, Any]:
    fmus = fmu_dir(config.fmus)
    j_l = start_values(fmus / "joint_plant.fmu", ["J_l"])["J_l"]
    onsets, gains = axes(config.grid)
    points: List[Dict[str, Any]] = []
    for i, f in enumerate(onsets):
        for j, g in enumerate(gains):
            tau_u = 1.0 / (2.0 * math.pi * f)
            tau_l = tau_u / g
            p = {"i": i, "j": j, "onset_hz": f, "gain": g, "tau_u": tau_u, "tau_l": tau_l}
            p.update(_analytic({"q_mode": fc.Q_MODES["fsic"], "tau_u": tau_u, "tau_l": tau_l}))
            points.append(p)

    base = lambda p: {"controller.q_mode": fc.Q_MODES["fsic"], "controller.tau_u": p["tau_u"], "controller.tau_l": p["tau_l"],
                      "plant.model": fc.PLANT_MODELS["two_inertia"]}
    pushed = load_system(fmus, config.compliance_stop, frequency=FREQUENCY, amplitude=AMPLITUDE)
    ct = fc.sweep(pushed, [base(p) for p in points],
                  [fc.Compliance("plant.theta", "plant.tau_ext", f=FREQUENCY, settle=config.settle)],
                  client, stop=config.compliance_stop, algorithm="gauss-seidel", progress=Progress.when(config.progress, "tuning compliance runs"))
    held = load_system(fmus, config.stability_stop)
    st = fc.sweep(held, [{**base(p), "plant.J_l": 2.0 * j_l, "plant.theta0": OFFSET} for p in points],
                  [fc.Stability("plant.theta", OFFSET, 5.0, saturation="controller.saturated")],
                  client, stop=config.stability_stop, algorithm="gauss-seidel", progress=Progress.when(config.progress, "tuning stability runs"))
    for k, p in enumerate(points):
        p["cosim_c05"] = float(ct["compliance.amplitude"][k])
        p["cosim_c05_error"] = str(ct["error"][k])
        e = str(st["error"][k])
        p["verdict_2jl"] = "unstable" if e else str(st["stability.verdict"][k])
        p["envelope_2jl"] = float(st["stability.envelope"][k])
        p["stability_error"] = e
    return {"points": points, "onsets": onsets, "gains": gains, "J_l": j_l}


COLUMNS = ["i", "j", "onset_hz", "gain", "tau_u", "tau_l", "analytic_c01", "analytic_c05", "j_low", "j_high", "analytic_error",
           "cosim_c05", "cosim_c05_error", "verdict_2jl", "envelope_2jl", "stability_error"]
PRINTED = ["onset_hz", "gain", "analytic_c01", "analytic_c05", "j_low", "j_high", "cosim_c05", "verdict_2jl"]


def write(result: Dict[str, Any], out: Path, config: Config) -> List[Path]:
    out.mkdir(parents=True, exist_ok=True)
    files = [out / "tuning.csv"]
    write_csv(files[0], result["points"], COLUMNS)
    onsets, gains = result["onsets"], result["gains"]
    grid = {(p["i"], p["j"]): p for p in result["points"]}

    def z(key: str) -> List[List[float]]:
        return [[grid[(i, j)][key] for j in range(len(gains))] for i in range(len(onsets))]

    code = {v: k for k, v in VERDICTS.items()}
    maps = [
        ("tuning_analytic_c01", "|compliance| at 0.1 Hz, analysis (rad/(N m))", z("analytic_c01"), True, None),
        ("tuning_analytic_c05", "|compliance| at 0.5 Hz, analysis (rad/(N m))", z("analytic_c05"), True, None),
        ("tuning_j_high", "Stability limit J/J_n, sampled loop under Gauss-Seidel", z("j_high"), True, None),
        ("tuning_cosim_c05", "|compliance| at 0.5 Hz, two-inertia co-simulation (rad/(N m))", z("cosim_c05"), True, None),
        ("tuning_verdict_2jl", "Stability with J_l doubled, two-inertia co-simulation",
         [[code.get(grid[(i, j)]["verdict_2jl"], math.nan) for j in range(len(gains))] for i in range(len(onsets))], False, VERDICTS),
    ]
    for name, title, values, log, labels in maps:
        figures.heatmap(out / name, title, onsets, gains, values, "compliance onset 1/(2 pi tau_u) (Hz)",
                        "gain increase tau_u/tau_l", PAPER, log=log, labels=labels)
        files += [out / f"{name}.png", out / f"{name}.svg"]
    return files


def report(result: Dict[str, Any], config: Config) -> str:
    return (
        f"Tuning map of the impedance-shaping Q, {config.grid} x {config.grid}, tau_q at its default\n"
        f"analysis: nominal rigid plant, loop sampled at Ts under Gauss-Seidel; co-simulation: two-inertia plant, "
        f"Gauss-Seidel, compliance {AMPLITUDE} N m at {FREQUENCY} Hz over {config.compliance_stop:g} s (settle "
        f"{config.settle:g} s), stability {config.stability_stop:g} s from theta0 = {OFFSET} rad with J_l = 2 x "
        f"{result['J_l']:g}\n\n" + table(result["points"], PRINTED)
    )
