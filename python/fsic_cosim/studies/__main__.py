"""``python -m fsic_cosim.studies montecarlo|tuning [--cases N] [--grid N] [--scheduler ADDRESS]
[--out DIR]``: the full-size study by default; ``--cases``, ``--grid`` and the ``--*-stop``
options make it smaller."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import List, Optional

from . import montecarlo, tuning
from .common import Client


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m fsic_cosim.studies", description=__doc__)
    ap.add_argument("study", choices=["montecarlo", "tuning"])
    ap.add_argument("--cases", type=int, default=montecarlo.Config.cases, help="Monte Carlo cases per controller and algorithm (1000)")
    ap.add_argument("--seed", type=int, default=montecarlo.Config.seed, help="seed of numpy's default_rng")
    ap.add_argument("--grid", type=int, default=tuning.Config.grid, help="points per axis of the tuning map (15)")
    ap.add_argument("--stability-stop", type=float, default=60.0, help="length of a stability run, s (60; more than 5)")
    ap.add_argument("--compliance-stop", type=float, default=None,
                    help="length of a compliance run, s (montecarlo 20, tuning 21: whole periods after --settle)")
    ap.add_argument("--settle", type=float, default=5.0, help="time before the compliance fit, s")
    ap.add_argument("--scheduler", default=None, help="a Dask scheduler's address (default: a LocalCluster of one worker per core)")
    ap.add_argument("--workers", type=int, default=None, help="LocalCluster worker processes (default: one per core)")
    ap.add_argument("--fmu-dir", default=None, help="the packaged FMUs (default: FSIC_FMU_DIR, else target/fmu)")
    ap.add_argument("--out", default="target/studies", help="output directory (target/studies)")
    ap.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    a = ap.parse_args(argv)

    module = montecarlo if a.study == "montecarlo" else tuning
    if a.study == "montecarlo":
        config: object = montecarlo.Config(
            cases=a.cases, seed=a.seed, stability_stop=a.stability_stop,
            compliance_stop=a.compliance_stop if a.compliance_stop is not None else montecarlo.Config.compliance_stop,
            settle=a.settle, fmus=a.fmu_dir, progress=not a.quiet,
        )
    else:
        config = tuning.Config(
            grid=a.grid, stability_stop=a.stability_stop,
            compliance_stop=a.compliance_stop if a.compliance_stop is not None else tuning.Config.compliance_stop,
            settle=a.settle, fmus=a.fmu_dir, progress=not a.quiet,
        )
    start = time.perf_counter()
    with Client(a.scheduler, a.workers) as client:
        result = module.run(config, client)  # type: ignore[arg-type]
    elapsed = time.perf_counter() - start
    files = module.write(result, Path(a.out), config)  # type: ignore[arg-type]
    print(module.report(result, config))  # type: ignore[arg-type]
    print()
    for f in files:
        print(f"wrote {f}")
    print(f"{elapsed:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
