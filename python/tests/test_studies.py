"""The studies (fsic_cosim.studies) at a reduced size: the shape of their tables and files, and
determinism (two runs give identical tables). Never the full-size studies."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT, fmu_dir
from fsic_cosim.studies import clopper_pearson, montecarlo, tuning
from fsic_cosim.studies.common import Client, start_values

MC = dict(cases=6, stability_stop=6.0, compliance_stop=10.0, settle=5.0)
TUNING = dict(grid=3, stability_stop=6.0, compliance_stop=9.0, settle=5.0)


@pytest.fixture(scope="module")
def client():
    with Client(None, workers=2) as c:
        yield c


def test_clopper_pearson_known_values():
    # One-sided with no events: 1 - 0.05^(1/n); the "rule of three" for large n.
    lo, hi = clopper_pearson(0, 1000)
    assert lo == 0.0 and hi == pytest.approx(1 - 0.05 ** (1 / 1000), rel=1e-12)
    assert hi == pytest.approx(3 / 1000, rel=0.01)
    # Two-sided, k = 1 of 10: (0.002529, 0.445016) (the beta quantiles).
    lo, hi = clopper_pearson(1, 10)
    assert lo == pytest.approx(0.0025286, abs=1e-6) and hi == pytest.approx(0.4450161, abs=1e-6)
    # k = n: the lower bound is (alpha/2)^(1/n).
    lo, hi = clopper_pearson(10, 10)
    assert hi == 1.0 and lo == pytest.approx(0.025 ** 0.1, rel=1e-9)
    # The interval is the one whose binomial tails are alpha/2: check it against the exact
    # binomial sums (math.comb), independently of the beta quantiles it is computed from.
    for k, n in [(3, 50), (17, 1000), (1, 2)]:
        lo, hi = clopper_pearson(k, n)
        upper_tail = sum(math.comb(n, i) * lo ** i * (1 - lo) ** (n - i) for i in range(k, n + 1))
        lower_tail = sum(math.comb(n, i) * hi ** i * (1 - hi) ** (n - i) for i in range(0, k + 1))
        assert upper_tail == pytest.approx(0.025, rel=1e-6) and lower_tail == pytest.approx(0.025, rel=1e-6)


def test_draws_within_bounds_and_seeded():
    defaults = start_values(fmu_dir() / "joint_plant.fmu", montecarlo.VARIED)
    assert defaults["J_l"] == pytest.approx(0.00406) and defaults["k_belt"] == pytest.approx(2000.0)
    a = montecarlo.draws(defaults, 50, 7)
    assert a == montecarlo.draws(defaults, 50, 7) and a != montecarlo.draws(defaults, 50, 8)
    for p in a:
        for k in montecarlo.VARIED:
            assert 0.5 * defaults[k] <= p[f"plant.{k}"] <= 1.5 * defaults[k]


def test_tuning_axes():
    onsets, gains = tuning.axes(15)
    assert onsets[7] == pytest.approx(0.5) and onsets[0] == pytest.approx(0.2) and onsets[14] == pytest.approx(1.25)
    assert gains[0] == 1.0 and gains[2] == pytest.approx(1.4) and gains[14] == pytest.approx(3.8)
    assert all(b - a == pytest.approx(0.2) for a, b in zip(gains, gains[1:]))
    onsets, gains = tuning.axes(3)
    assert onsets == pytest.approx([0.2, 0.5, 1.25]) and gains == pytest.approx([1.0, 2.4, 3.8])


def test_montecarlo_reduced(client, tmp_path: Path):
    config = montecarlo.Config(**MC)
    first = montecarlo.run(config, client)
    second = montecarlo.run(config, client)
    files_a = montecarlo.write(first, tmp_path / "a", config)
    files_b = montecarlo.write(second, tmp_path / "b", config)
    for a, b in zip(files_a, files_b):
        assert a.read_bytes() == b.read_bytes(), a.name
    assert montecarlo.report(first, config) == montecarlo.report(second, config)
    text = montecarlo.report(first, config)
    for s in first["summary"]:
        if s["worst_case"] != "":
            assert f"{s['controller']} {s['algorithm']}: case {s['worst_case']}, envelope " in text

    rows, summary = first["rows"], first["summary"]
    assert len(rows) == 4 * MC["cases"] and len(summary) == 4
    assert {(s["controller"], s["algorithm"]) for s in summary} == {
        (c, a) for c in ("conventional", "fsic") for a in ("gauss-seidel", "jacobi")
    }
    for s in summary:
        assert s["cases"] == MC["cases"]
        assert s["stable"] + s["unstable"] + s["undecided"] == s["cases"]
        assert 0.0 <= s["ci_low"] <= s["p_unstable"] <= s["ci_high"] <= 1.0
        assert s["compliance_cases"] + s["compliance_excluded"] == s["cases"]
    # The same draws serve every controller and algorithm.
    for k in montecarlo.VARIED:
        by_group = {}
        for r in rows:
            by_group.setdefault((r["controller"], r["algorithm"]), []).append(r[k])
        assert len({tuple(v) for v in by_group.values()}) == 1
    for r in rows:
        assert r["verdict"] in ("stable", "unstable", "undecided")
        if r["verdict"] == "stable":
            assert not math.isnan(r["compliance"]) or r["compliance_error"]
        else:
            assert math.isnan(r["compliance"])
    header = files_a[0].read_text().splitlines()[0].split(",")
    assert header == montecarlo.ROW_COLUMNS
    assert [f.name for f in files_a] == [
        "montecarlo_cases.csv", "montecarlo_summary.csv", "montecarlo_bins.csv",
        "montecarlo_compliance.png", "montecarlo_compliance.svg", "montecarlo_unstable.png", "montecarlo_unstable.svg",
        "montecarlo_envelope.png", "montecarlo_envelope.svg"]
    for f in files_a:
        if f.suffix == ".png":
            assert f.read_bytes().startswith(b"\x89PNG"), f.name
    histogram = files_a[4].read_text()
    assert "<svg" in histogram
    for s in summary:
        assert f"{s['controller']} {s['algorithm']}, {s['compliance_excluded']} of {MC['cases']} excluded" in histogram
    bins = files_a[2].read_text().splitlines()
    assert bins[0].split(",") == montecarlo.BIN_COLUMNS
    assert len(bins) == 1 + 4 * len(montecarlo.VARIED) * montecarlo.BINS
    for f in (files_a[6], files_a[8]):
        text = f.read_text()
        assert "<svg" in text and all(f"{k} / " in text for k in montecarlo.VARIED), f.name
        assert "the paper&#39;s plant (ratio 1)" in text or "the paper's plant (ratio 1)" in text, f.name


def test_binned_counts_and_intervals():
    """P(unstable) against a drawn parameter: the bins of the ratio to the default, the counts of
    each verdict, the interval and the worst stable envelope, on rows made by hand."""
    defaults = {k: 2.0 for k in montecarlo.VARIED}

    def row(ratio: float, verdict: str, envelope: float) -> dict:
        return {"controller": "fsic", "algorithm": "jacobi", **{k: 2.0 * ratio for k in montecarlo.VARIED},
                "verdict": verdict, "envelope": envelope}

    rows = [row(0.5, "unstable", 9.0), row(0.69, "stable", 1e-3), row(0.71, "stable", 2e-3), row(0.72, "undecided", 5.0),
            row(1.0, "stable", 4e-4), row(1.5, "unstable", 7.0), row(1.45, "stable", 3e-4)]
    bins = montecarlo.binned(rows, defaults, bins=5)
    assert len(bins) == len(montecarlo.VARIED) * 5
    j_l = [b for b in bins if b["parameter"] == "J_l"]
    assert [b["ratio_low"] for b in j_l] == pytest.approx([0.5, 0.7, 0.9, 1.1, 1.3])
    assert [b["ratio_high"] for b in j_l] == pytest.approx([0.7, 0.9, 1.1, 1.3, 1.5])
    assert [b["cases"] for b in j_l] == [2, 2, 1, 0, 2]
    assert [b["unstable"] for b in j_l] == [1, 0, 0, 0, 1]
    assert [b["undecided"] for b in j_l] == [0, 1, 0, 0, 0]
    assert j_l[0]["p_unstable"] == 0.5 and (j_l[0]["ci_low"], j_l[0]["ci_high"]) == clopper_pearson(1, 2)
    assert j_l[1]["p_unstable"] == 0.0 and (j_l[1]["ci_low"], j_l[1]["ci_high"]) == clopper_pearson(0, 2)
    # The worst case counts only the stable cases: the unstable and undecided envelopes are larger.
    assert [b["worst_envelope"] for b in j_l[:3]] == [1e-3, 2e-3, 4e-4] and math.isnan(j_l[3]["worst_envelope"])
    assert math.isnan(j_l[3]["p_unstable"]) and j_l[4]["worst_envelope"] == 3e-4


def test_panels_leave_out_what_cannot_be_drawn(tmp_path: Path):
    from fsic_cosim import figures

    pts = {"a": [(0.6, 1e-3, 1e-3, 1e-3), (0.8, math.nan, math.nan, math.nan), (1.0, 0.0, 0.0, 0.0)],
           "b": [(0.6, 2e-3, 1e-3, 4e-3)]}

    def drawn(fig):
        ax = fig.axes[0]
        return sorted(len(line.get_xdata()) for line in ax.lines if line.get_marker() == "o")

    # On the log axis the NaN and the zero are left out; on the linear one only the NaN.
    assert drawn(figures.panels(tmp_path / "log", "t", [("x", pts)], "y", log_y=True)) == [1, 1]
    assert drawn(figures.panels(tmp_path / "lin", "t", [("x", pts)], "y")) == [1, 2]
    assert (tmp_path / "log.png").exists() and (tmp_path / "log.svg").exists()


def test_svg_files_are_reproducible(tmp_path: Path):
    from fsic_cosim import figures

    series = {"a": [0.1, 0.2, 0.2, 0.3], "b": []}
    figures.histograms(tmp_path / "one", "t", "x", series)
    figures.histograms(tmp_path / "two", "t", "x", series)
    one, two = (tmp_path / "one.svg").read_bytes(), (tmp_path / "two.svg").read_bytes()
    assert one == two and b"<dc:date>" not in one and b"no case" in one


def test_tuning_reduced(client, tmp_path: Path):
    config = tuning.Config(**TUNING)
    first = tuning.run(config, client)
    second = tuning.run(config, client)
    files_a = tuning.write(first, tmp_path / "a", config)
    files_b = tuning.write(second, tmp_path / "b", config)
    for a, b in zip(files_a, files_b):
        assert a.read_bytes() == b.read_bytes(), a.name
    points = first["points"]
    assert len(points) == 9 and len(files_a) == 11
    assert sorted((p["i"], p["j"]) for p in points) == [(i, j) for i in range(3) for j in range(3)]
    for p in points:
        assert p["tau_u"] / p["tau_l"] == pytest.approx(p["gain"])
        assert 1 / (2 * math.pi * p["tau_u"]) == pytest.approx(p["onset_hz"])
        assert p["analytic_c01"] > 0 and p["analytic_c05"] > 0
        assert p["verdict_2jl"] in ("stable", "unstable", "undecided")
        assert p["cosim_c05_error"] or p["cosim_c05"] > 0
    # The paper's point on the grid (0.5 Hz, gain 1.4 is not on a 3 x 3 grid: check the
    # analysis there against the default controller instead).
    import fsic_cosim as fc

    c = fc.analysis.compliance([0.1, 0.5], {"q_mode": 2}, loop="gauss-seidel")
    mid = tuning._analytic({"q_mode": 2, "tau_u": 1 / (2 * math.pi * 0.5), "tau_l": 1 / (2 * math.pi * 0.5) / 1.4})
    assert mid["analytic_c05"] == pytest.approx(abs(c[1]), rel=1e-12)
    for f in files_a[1:]:
        if f.suffix == ".svg":
            assert "<svg" in f.read_text() and "paper (0.5 Hz, 1.4)" in f.read_text(), f.name
        else:
            assert f.suffix == ".png" and f.read_bytes().startswith(b"\x89PNG"), f.name


def test_command_line(tmp_path: Path):
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "fsic_cosim.studies", "montecarlo", "--cases", "2", "--stability-stop", "6",
           "--compliance-stop", "10", "--workers", "1", "--out", str(out), "--fmu-dir", str(fmu_dir())]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "p_unstable" in p.stdout and "worst_envelope" in p.stdout
    # Progress on stderr, the last line of each sweep at its last run (2 cases x 2 controllers
    # x 2 algorithms; the compliance sweep runs the stable ones).
    assert "montecarlo stability runs: 8 of 8 runs" in p.stderr
    assert (out / "montecarlo_summary.csv").exists() and (out / "montecarlo_compliance.svg").exists()


def test_progress_lines(capsys):
    from fsic_cosim.studies.common import Progress

    assert Progress.when(False, "x") is None
    p = Progress.when(True, "study runs")
    assert p is not None
    p.every = 1e9  # only the first call and the last run print
    for done in range(1, 6):
        p(done, 5)
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and err[0].startswith("study runs: 1 of 5 runs,") and err[1].startswith("study runs: 5 of 5 runs,")
    assert err[1].endswith("about 0 s left")


def _dask(*args: str, cwd: Path) -> "subprocess.Popen[bytes]":
    exe = Path(sys.executable).parent / "dask"
    return subprocess.Popen([str(exe), *args], cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)


def test_command_line_on_a_scheduler(client, tmp_path: Path):
    """`--scheduler ADDRESS` on a `dask scheduler` with a `dask worker` gives the table of a
    LocalCluster, byte for byte."""
    import json
    import os
    import signal
    import time

    config = tuning.Config(**TUNING)
    expected = tuning.write(tuning.run(config, client), tmp_path / "local", config)[0].read_bytes()
    work = tmp_path / "work"
    work.mkdir()
    scheduler_file = tmp_path / "scheduler.json"
    procs = [_dask("scheduler", "--scheduler-file", str(scheduler_file), "--host", "127.0.0.1", "--port", "0", "--no-dashboard", cwd=work)]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        procs.append(_dask("worker", "--scheduler-file", str(scheduler_file), "--host", "127.0.0.1", "--nthreads", "1", "--no-dashboard", cwd=work))
        address = json.loads(scheduler_file.read_text())["address"]
        out = tmp_path / "out"
        cmd = [sys.executable, "-m", "fsic_cosim.studies", "tuning", "--grid", "3", "--stability-stop", "6",
               "--compliance-stop", "9", "--scheduler", address, "--out", str(out), "--fmu-dir", str(fmu_dir())]
        p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr
        assert (out / "tuning.csv").read_bytes() == expected
        assert "verdict_2jl" in p.stdout
    finally:
        for proc in reversed(procs):
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGTERM)
        for proc in procs:
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()


def test_a_case_reruns_from_its_row_exactly(client, tmp_path: Path):
    """The data files hold full precision: the drawn parameters read back from a row of
    montecarlo_cases.csv rerun the case to the row's own envelope and compliance, bit for bit."""
    import csv

    import fsic_cosim as fc
    from fsic_cosim.studies.common import load_system

    config = montecarlo.Config(**dict(MC, cases=2))
    result = montecarlo.run(config, client)
    files = montecarlo.write(result, tmp_path, config)
    with open(files[0], newline="") as f:
        rows = list(csv.DictReader(f))
    row = next(r for r in rows if r["verdict"] == "stable" and not r["compliance_error"])
    drawn = {f"plant.{k}": float(row[k]) for k in montecarlo.VARIED}
    computed = next(r for r in result["rows"] if r["controller"] == row["controller"]
                    and r["algorithm"] == row["algorithm"] and str(r["case"]) == row["case"])
    assert {k: computed[k] for k in montecarlo.VARIED} == {k[len("plant."):]: v for k, v in drawn.items()}

    fmus = fmu_dir()
    case = {"controller.q_mode": fc.Q_MODES[row["controller"]], "plant.model": fc.PLANT_MODELS["two_inertia"],
            **drawn, "algorithm": row["algorithm"]}
    stability = fc.Stability("plant.theta", montecarlo.OFFSET, 5.0, saturation="controller.saturated")
    held = fc.sweep(load_system(fmus, config.stability_stop), [{**case, "plant.theta0": montecarlo.OFFSET}],
                    [stability], client, stop=config.stability_stop)
    assert float(held["stability.envelope"][0]) == float(row["envelope"])
    assert float(held["stability.max_abs"][0]) == float(row["max_abs"])
    compliance = fc.Compliance("plant.theta", "plant.tau_ext", f=montecarlo.FREQUENCY, settle=config.settle)
    pushed = load_system(fmus, config.compliance_stop, frequency=montecarlo.FREQUENCY, amplitude=montecarlo.AMPLITUDE)
    again = fc.sweep(pushed, [case], [compliance], client, stop=config.compliance_stop)
    assert float(again["compliance.amplitude"][0]) == float(row["compliance"])


def test_data_cells_keep_full_precision_and_tables_round():
    from fsic_cosim.studies.common import cell, fmt

    x = 0.1 + 0.2
    assert cell(x) == "0.30000000000000004" and float(cell(x)) == x
    assert fmt(x) == "0.3"
    assert cell(float("nan")) == "nan" and fmt(float("nan")) == "nan"
    assert cell(True) == "true" and cell(None) == "" and cell(3) == "3"
