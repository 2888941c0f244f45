"""Benchmark of sweeps on Dask: ``python -m fsic_cosim.bench --system scenarios/compliance.toml``
(``cargo xtask bench-python``).

The same sweep of ``--cases`` cases (the 0.4 Hz compliance run of the system file on the
two-inertia plant, ``plant.model = 1``, the link inertia varied by +-20 %) runs through Dask on a
LocalCluster of 1 worker and of 2 (:func:`fsic_cosim.sweeps.local_cluster`: one thread and one
case at a time each, as ``sweep`` starts it), the cluster started before the clock
starts; each is timed ``--repeats`` times and the median kept. Printed: T1, T2, the parallel
efficiency T1 / (2 T2), the time per case of a plain loop over ``System.run`` (plus the metric)
and the per-case overhead of the Dask path against it (T1 / cases minus that), the latency of
Ctrl-C during a run, and the load average before and after.
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import threading
import time
from typing import Any, Dict, List

import fsic_cosim as fc


def _cases(n: int) -> List[Dict[str, Any]]:
    return [{"plant.model": fc.PLANT_MODELS["two_inertia"], "plant.J_l": 0.00406 * (0.8 + 0.4 * i / max(n - 1, 1))} for i in range(n)]


def _sweep_time(system: fc.System, cases: List[Dict[str, Any]], metrics: List[Any], workers: int, repeats: int) -> List[float]:
    from dask.distributed import Client

    from .sweeps import local_cluster

    times = []
    with local_cluster(workers) as cluster:
        with Client(cluster) as client:
            client.wait_for_workers(workers)
            for _ in range(repeats):
                start = time.perf_counter()
                df = fc.sweep(system, cases, metrics, client)
                times.append(time.perf_counter() - start)
                errors = [e for e in df["error"] if e]
                if errors:
                    raise SystemExit(f"the sweep had {len(errors)} failed cases: {errors[0]}")
    return times


def _interrupt_latency(system: fc.System, repeats: int = 5) -> List[float]:
    latencies = []
    for _ in range(repeats):
        timer = threading.Timer(0.2, lambda: os.kill(os.getpid(), signal.SIGINT))
        start = time.perf_counter()
        timer.start()
        try:
            system.run(set={"plant.model": fc.PLANT_MODELS["two_inertia"]}, stop=1000.0, record=["plant.theta"], record_every=1000)
        except KeyboardInterrupt:
            latencies.append(time.perf_counter() - start - 0.2)
        timer.join()
    return latencies


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--system", required=True, help="the compliance system file (scenarios/compliance.toml)")
    p.add_argument("--cases", type=int, default=200)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--serial-cases", type=int, default=20, help="cases of the plain loop over run")
    a = p.parse_args()
    system = fc.load(a.system)
    metrics = [fc.Compliance("plant.theta", "plant.tau_ext", 0.4, 5.0)]
    cases = _cases(a.cases)
    load_before = os.getloadavg()
    print(f"cases: {a.cases} x {system.experiment['stop']} s at {system.experiment['step']} s, two-inertia plant, {os.cpu_count()} cores")
    print(f"load average before: {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}")
    start = time.perf_counter()
    for case in cases[: a.serial_cases]:
        metrics[0].evaluate(system.run(set=case))
    loop = (time.perf_counter() - start) / a.serial_cases
    print(f"plain loop over run: {loop * 1e3:.1f} ms per case ({a.serial_cases} cases)")
    t1 = _sweep_time(system, cases, metrics, 1, a.repeats)
    print("T1 runs [s]: " + " ".join(f"{t:.2f}" for t in t1))
    t2 = _sweep_time(system, cases, metrics, 2, a.repeats)
    print("T2 runs [s]: " + " ".join(f"{t:.2f}" for t in t2))
    m1, m2 = statistics.median(t1), statistics.median(t2)
    print(f"T1 = {m1:.2f} s, T2 = {m2:.2f} s (medians of {a.repeats})")
    print(f"parallel efficiency T1 / (2 T2) = {100 * m1 / (2 * m2):.1f} %")
    print(f"per-case overhead of the Dask path (1 worker) against the loop: {(m1 / a.cases - loop) * 1e3:+.1f} ms ({100 * (m1 / a.cases / loop - 1):+.1f} %)")
    lat = _interrupt_latency(system)
    print(f"Ctrl-C latency during a run: median {statistics.median(lat) * 1e3:.1f} ms, max {max(lat) * 1e3:.1f} ms ({len(lat)} runs)")
    load_after = os.getloadavg()
    print(f"load average after: {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f}")


if __name__ == "__main__":
    main()
