"""Sweeps on Dask: a LocalCluster of 2 workers, a real `dask scheduler` with two `dask worker`
processes and no FMU file on disk, a worker killed mid-sweep, a case that kills every worker it
lands on, and one unpack per FMU per worker. Everything listens on 127.0.0.1 only."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any, Dict, Iterator, List

import dask
import numpy as np
import pytest
from dask.distributed import Client, LocalCluster

import fsic_cosim as fc
from conftest import write_system
from fsic_cosim import sweeps

METRICS = [
    fc.Compliance("plant.theta", "plant.tau_ext", 1.0, 0.0),
    fc.MaxAbs("plant.theta"),
    fc.Stability("plant.theta", 0.05, 0.5, saturation="controller.saturated"),
]


def cases(n: int) -> List[Dict[str, Any]]:
    return [
        {"controller.q_mode": i % 4, "controller.Kp": 2.0 + 0.05 * i, "plant.model": (i // 4) % 2}
        for i in range(n)
    ]


def serial(system: fc.System, cases: List[Dict[str, Any]], **defaults: Any) -> Dict[str, List[Any]]:
    """The same cases in a plain loop over run, measured on the results."""
    out: Dict[str, List[Any]] = {}
    for case in cases:
        case = dict(case)
        opts = {k: case.pop(k) for k in sweeps.RESERVED if k in case}
        r = system.run(set=case, **{**defaults, **opts})
        for m in METRICS:
            for k, v in m.evaluate(r).items():
                out.setdefault(f"{m.name}.{k}", []).append(v)
    return out


def assert_same(table: Any, expected: Dict[str, List[Any]]) -> None:
    for key, values in expected.items():
        got = np.asarray(table[key])
        if isinstance(values[0], str):
            assert list(got) == values, key
        else:
            assert np.array_equal(got.astype(np.float64), np.array(values), equal_nan=True), key
    assert all(e == "" for e in table["error"])


@pytest.fixture(scope="module")
def cluster() -> Iterator[Client]:
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0") as c:
        with Client(c) as client:
            yield client


def test_local_cluster_equals_a_serial_loop(cluster: Client, system_file: Path) -> None:
    system = fc.load(system_file)
    cs = cases(16) + [{"controller.Kp": -1.0}]
    df = fc.sweep(system, cs, METRICS, cluster, stop=1.0)
    assert list(df.columns[:3]) == ["controller.q_mode", "controller.Kp", "plant.model"]
    assert len(df) == 17 and list(df["controller.Kp"][:16]) == [c["controller.Kp"] for c in cs[:16]]
    assert_same(df.iloc[:16], serial(system, cs[:16], stop=1.0))
    # The failing case (Kp outside its range) is a row with its error; the sweep went on.
    assert df["error"].iloc[16].startswith("UsageError") and "Kp" not in df["error"].iloc[:16].str.cat()
    assert np.isnan(df["compliance.amplitude"].iloc[16])
    # One unpack per FMU per worker, however many cases each ran.
    shas = {sha for _, _, sha, _ in system.files}
    for worker, counts in cluster.run(fc.unpack_counts).items():
        assert {s: counts.get(s) for s in shas} == {s: 1 for s in shas}, worker
    # Without pandas, a dict of arrays; a case may carry its own experiment and stimuli.
    more = [{"controller.q_mode": 1, "stop": 0.5}, {"stimuli": {"plant.tau_ext": {"kind": "sine", "amplitude": 0.2, "frequency": 2.0}}}]
    calls: List[Any] = []
    table = fc.sweep(system, more, [fc.MaxAbs("plant.theta")], cluster, stop=1.0, pandas=False,
                     progress=lambda done, total: calls.append((done, total)))
    # The progress callback hears of each row as it arrives.
    assert calls == [(1, 2), (2, 2)]
    assert isinstance(table, dict) and isinstance(table["max_abs.value"], np.ndarray)
    assert list(table["stop"]) == [0.5, None]
    r0 = system.run(set={"controller.q_mode": 1}, stop=0.5)
    r1 = system.run(stimuli=more[1]["stimuli"], stop=1.0)
    assert list(table["max_abs.value"]) == [np.max(np.abs(r0["plant.theta"])), np.max(np.abs(r1["plant.theta"]))]


def test_a_client_other_than_the_current_one(cluster: Client, system_file: Path) -> None:
    """A sweep on a client that is not Dask's current one (here the module's client is current,
    as in `with Client(...)`, and the sweep runs on a second cluster) waits on its own client's
    event loop: Dask's `as_completed` would otherwise take the current client's loop, and wake
    late or never."""
    system = fc.load(system_file)
    cs = cases(8)
    expected = serial(system, cs, stop=1.0)
    done: Dict[str, Any] = {}
    with cluster.as_current(), sweeps.local_cluster(1) as other, Client(other, set_as_default=False) as client:
        worker = threading.Thread(target=lambda: done.update(df=fc.sweep(system, cs, METRICS, client, stop=1.0)), daemon=True)
        worker.start()
        worker.join(timeout=120)
        assert not worker.is_alive(), "the sweep on a second client did not finish in 120 s"
    assert_same(done["df"], expected)


def test_a_killed_worker_loses_no_case(cluster: Client, system_file: Path) -> None:
    system = fc.load(system_file)
    cs = cases(40)
    expected = serial(system, cs, stop=2.0)
    pids = cluster.run(os.getpid)
    base = sum(cluster.run(fc.run_count).values())
    killed: List[int] = []

    def kill_one() -> None:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            counts = cluster.run(fc.run_count)
            if sum(counts.values()) - base >= 6:
                worker = max(counts, key=lambda w: counts[w])
                os.kill(pids[worker], signal.SIGKILL)
                killed.append(pids[worker])
                return
            time.sleep(0.01)

    t = threading.Thread(target=kill_one)
    t.start()
    df = fc.sweep(system, cs, METRICS, cluster, stop=2.0)
    t.join()
    assert killed, "no worker was killed during the sweep"
    assert_same(df, expected)
    cluster.wait_for_workers(2, timeout=60)


def test_a_case_that_kills_its_workers_becomes_an_error_row(system_file: Path) -> None:
    system = fc.load(system_file)

    def task(payload: Any, case: Dict[str, Any], defaults: Any, metrics: Any) -> Dict[str, Any]:
        case = dict(case)
        if case.pop("die", False):
            os._exit(1)
        return sweeps.run_case(payload, case, defaults, metrics)

    cs = [{"controller.Kp": 3.0}, {"controller.Kp": 3.0, "die": True}, {"controller.Kp": 2.5}]
    # Each worker death counts against every case its worker was processing. The sweeps'
    # LocalCluster gives a worker one case at a time, so the innocent cases never share the
    # dying worker: with one death allowed they survive whatever the timing. (Under Dask's
    # default saturation a worker holds two cases and case 0 went down with case 1 under load.)
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        with sweeps.local_cluster(2) as c:
            with Client(c) as client:
                df = sweeps._sweep(system, cs, METRICS, client, stop=1.0, task=task)
    assert df["error"][0] == "" and df["error"][2] == ""
    assert "KilledWorker" in df["error"][1]
    assert_same(df.iloc[[0, 2]], serial(system, [cs[0], cs[2]], stop=1.0))


def _dask(*args: str, cwd: Path) -> subprocess.Popen[bytes]:
    exe = Path(sys.executable).parent / "dask"
    return subprocess.Popen([str(exe), *args], cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)


def test_a_scheduler_and_two_workers_without_the_files(tmp_path: Path) -> None:
    work = tmp_path / "work"
    work.mkdir()
    system = fc.load(write_system(tmp_path / "copy"))
    cs = cases(12)
    expected = serial(system, cs, stop=1.0)
    shutil.rmtree(tmp_path / "copy")
    scheduler_file = tmp_path / "scheduler.json"
    procs = [_dask("scheduler", "--scheduler-file", str(scheduler_file), "--host", "127.0.0.1", "--port", "0", "--no-dashboard", cwd=work)]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        for name in ("w1", "w2"):
            procs.append(_dask("worker", "--scheduler-file", str(scheduler_file), "--host", "127.0.0.1", "--nthreads", "1", "--no-dashboard", "--name", name, cwd=work))
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        with Client(address) as client:
            client.wait_for_workers(2, timeout=60)
            df = fc.sweep(system, cs, METRICS, address, stop=1.0)
            assert_same(df, expected)
            shas = {sha for _, _, sha, _ in system.files}
            counts = client.run(fc.unpack_counts)
            assert len(counts) == 2
            for worker, c in counts.items():
                assert {s: c.get(s, 1) for s in shas} == {s: 1 for s in shas}, worker
            assert sum(client.run(fc.run_count).values()) == len(cs)
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
