"""load, run, Result, errors, warnings, pickling, Ctrl-C, metrics on a result."""

from __future__ import annotations

import logging
import os
import pickle
import re
import signal
import sys
import threading
import time
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest

import fsic_cosim as fc
from conftest import fmu_dir, write_system


def test_run_returns_numpy_columns_with_time(system_file: Path) -> None:
    system = fc.load(system_file)
    assert system.instances == ["controller", "plant"]
    assert [f[1] for f in system.files] == ["fmu", "fmu"]
    r = system.run()
    assert r.status == "completed" and r.message == "" and r.end_time is None
    assert r.keys() == ["time", "plant.tau_ext", "plant.theta", "controller.tau", "controller.saturated"]
    assert isinstance(r.time, np.ndarray) and r.time.dtype == np.float64
    assert len(r.time) == 2001 and r.time[0] == 0.0 and r.time[-1] == pytest.approx(2.0)
    theta = r["plant.theta"]
    assert theta.shape == r.time.shape and np.all(np.isfinite(theta))
    assert np.max(np.abs(theta)) > 0.05
    assert set(r.to_dict()) == set(r.keys())
    with pytest.raises(KeyError, match="not recorded"):
        r["plant.omega"]


def test_run_options(system_file: Path) -> None:
    system = fc.load(system_file)
    r = system.run(
        set={"controller.q_mode": 1, "plant.J": 0.01},
        stimuli={"plant.tau_ext": {"kind": "step", "time": 0.1, "after": 0.2}},
        start=0.0,
        stop=0.5,
        algorithm="jacobi",
        record=["plant.theta", "plant.tau_ext"],
        record_every=10,
    )
    assert r.columns == ["plant.theta", "plant.tau_ext"]
    assert len(r.time) == 51 and r.time[-1] == pytest.approx(0.5)
    assert r["plant.tau_ext"][-1] == 0.2
    # The same options give the same values, bit for bit; others differ.
    again = system.run(
        set={"controller.q_mode": 1, "plant.J": 0.01},
        stimuli={"plant.tau_ext": {"kind": "step", "time": 0.1, "after": 0.2}},
        stop=0.5,
        algorithm="jacobi",
        record=["plant.theta", "plant.tau_ext"],
        record_every=10,
    )
    assert np.array_equal(r["plant.theta"], again["plant.theta"])
    other = system.run(stop=0.5, record_every=10, record=["plant.theta"])
    assert not np.array_equal(r["plant.theta"], other["plant.theta"])


def test_to_pandas_and_without_pandas(system_file: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    r = fc.load(system_file).run(stop=0.1)
    df = r.to_pandas()
    assert list(df.columns) == r.keys() and len(df) == 101
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match="needs pandas"):
        r.to_pandas()


def test_errors_are_exceptions_of_the_harness_classes(tmp_path: Path, system_file: Path) -> None:
    system = fc.load(system_file)
    assert issubclass(fc.UsageError, fc.CosimError) and issubclass(fc.FmuFailure, fc.CosimError)
    assert issubclass(fc.FmuLoadError, fc.CosimError) and issubclass(fc.OutputError, fc.CosimError)
    with pytest.raises(fc.UsageError, match='plant has no variable "nope"'):
        system.run(set={"plant.nope": 1.0})
    with pytest.raises(fc.UsageError, match='unknown algorithm "gauss"'):
        system.run(algorithm="gauss")
    with pytest.raises(fc.UsageError, match="unknown kind"):
        system.run(stimuli={"plant.tau_ext": {"kind": "sinus"}})
    with pytest.raises(fc.UsageError, match="No such file"):
        fc.load(tmp_path / "missing.toml")
    # A value the FMU refuses though its model description's range holds it (J > 0 is
    # written min="0"): FmuFailure, with the rows (none), the log, and the FMU's reason.
    with pytest.raises(fc.FmuFailure, match=r"fmi2Error.*the FMU logged: .*J") as e:
        system.run(set={"plant.J": 0.0})
    assert e.value.result.status == "failed" and len(e.value.result.time) == 0
    assert any("J" in line for line in e.value.log)
    # An archive that is no FMU.
    broken = tmp_path / "broken"
    path = write_system(broken)
    (broken / "fmus" / "joint_plant.fmu").write_bytes(b"not a zip archive")
    with pytest.raises(fc.FmuLoadError, match="joint_plant.fmu"):
        fc.load(path)


def test_bad_arguments_are_usage_errors_that_name_them(system_file: Path) -> None:
    system = fc.load(system_file)
    for big in (2**70, 10**400):
        with pytest.raises(fc.UsageError, match=r"controller\.q_mode: .* is beyond the 64-bit integers"):
            system.run(set={"controller.q_mode": big})
    for every in (-1, 0, 2**70, 1.5, True, "2"):
        with pytest.raises(fc.UsageError, match="record_every must be a whole number at least 1"):
            system.run(record_every=every)  # type: ignore[arg-type]
        with pytest.raises(fc.UsageError, match="record_every"):
            system.measure([], record_every=every)  # type: ignore[arg-type]
    with pytest.raises(fc.UsageError, match="record must be a variable name or a list of them"):
        system.run(record=3)  # type: ignore[arg-type]
    with pytest.raises(fc.UsageError, match="record: every entry must be a variable name"):
        system.run(record=["plant.theta", 3])  # type: ignore[list-item]
    # One name is a list of one.
    result = system.run(record="plant.theta", stop=0.01)
    assert result.columns == ["plant.theta"]
    assert len(system.run(record_every=np.int64(5), stop=0.01).time) == 3


def test_a_metric_out_of_its_domain_is_refused_where_it_is_written() -> None:
    for window in (-1.0, 0.0, float("inf"), float("nan")):
        with pytest.raises(fc.UsageError, match="stability: window .* must be positive and finite"):
            fc.Stability("plant.theta", 0.05, window)
    with pytest.raises(fc.UsageError, match="compliance: settle -1(.0)? s must be zero or positive"):
        fc.Compliance("plant.theta", "plant.tau_ext", 1.0, -1.0)


def test_files_that_are_not_regular_files_are_refused_by_name(tmp_path: Path, system_file: Path) -> None:
    system = fc.load(system_file)
    # A table stimulus that never ends is refused before it is read.
    with pytest.raises(fc.UsageError, match="/dev/zero.*character device"):
        system.run(stimuli={"plant.tau_ext": {"kind": "table", "file": "/dev/zero", "column": "u"}})
    # So is a system file on /dev/zero, and an FMU path that is a directory.
    with pytest.raises(fc.UsageError, match="/dev/zero.*character device"):
        fc.load("/dev/zero")
    broken = tmp_path / "broken"
    path = write_system(broken)
    (broken / "fmus" / "joint_plant.fmu").unlink()
    (broken / "fmus" / "joint_plant.fmu").mkdir()
    with pytest.raises(fc.CosimError, match="joint_plant.fmu is a directory, not a regular file") as e:
        fc.load(path)
    assert "os error" not in str(e.value)


def test_crafted_bytes_naming_an_endless_table_are_refused(system_file: Path) -> None:
    """System.from_bytes of a bundle whose system file names a table on /dev/zero that the
    bundle does not carry: refused by name, the interpreter alive, nothing read from the path."""
    import json
    import os
    import struct
    import tempfile

    data = fc.load(system_file).to_bytes()
    (length,) = struct.unpack("<Q", data[8:16])
    header = json.loads(data[16:16 + length])
    header["text"] += '\n[[stimulus]]\ninput = "controller.theta_ref"\nkind = "table"\nfile = "/dev/zero"\n'
    header["text"] = header["text"].replace(
        '[[stimulus]]\ninput = "controller.theta_ref"\nkind = "constant"\nvalue = 0.0\n', "", 1)
    new_header = json.dumps(header).encode()
    crafted = data[:8] + struct.pack("<Q", len(new_header)) + new_header + data[16 + length:]
    before = set(os.listdir(tempfile.gettempdir()))
    with pytest.raises(fc.UsageError, match="controller.theta_ref: /dev/zero is a character device, not a regular file"):
        fc.System.from_bytes(crafted).run()
    assert set(os.listdir(tempfile.gettempdir())) - before == set()


def test_a_value_outside_its_range_is_refused_before_the_fmu_is_called(system_file: Path) -> None:
    system = fc.load(system_file)
    with pytest.raises(fc.UsageError, match=r"controller\.q_mode: 7 is outside its range \[0, 3\]"):
        system.run(set={"controller.q_mode": 7})
    with pytest.raises(fc.UsageError, match=r"controller\.Kp: -1\.0 is outside its range \[0\.0, inf\)"):
        system.run(set={"controller.Kp": -1.0})


def test_the_fmus_log_lines_go_to_logging_after_the_call(
    system_file: Path, caplog: pytest.LogCaptureFixture, capfd: pytest.CaptureFixture[str]
) -> None:
    system = fc.load(system_file)
    seen: list[int] = []

    class Probe(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            # Handed over on the calling thread once the run is over, never from the run's
            # own thread inside the FMU's log callback.
            seen.append(threading.get_ident())

    probe = Probe()
    logger = logging.getLogger("fsic_cosim")
    logger.addHandler(probe)
    try:
        with caplog.at_level(logging.INFO, logger="fsic_cosim"):
            with pytest.raises(fc.FmuFailure):
                system.run(set={"plant.J": 0.0})
    finally:
        logger.removeHandler(probe)
    records = [r for r in caplog.records if r.name == "fsic_cosim"]
    assert records and set(seen) == {threading.get_ident()}, (records, seen)
    assert any(r.levelno == logging.ERROR and "plant" in r.getMessage() and "J" in r.getMessage() for r in records)
    # Nothing of the FMU's went straight to stderr.
    assert "log:" not in capfd.readouterr().err


def test_an_ssp_loads_with_its_parameter_set(tmp_path: Path, system_file: Path) -> None:
    archive = fmu_dir() / "fsic_joint.ssp"
    system = fc.load(archive, parameter_set="fsic-rigid")
    r = system.run(stop=1.0, record=["plant.theta", "controller.tau"])
    theta = r["plant.theta"]
    assert len(theta) == 1001 and theta[0] == 0.05, "theta0 of the set, from t0 on"
    assert abs(theta[-1] - theta[0]) > 1e-3, "the set's tau_ext moves the joint"
    # The SSP travels as bytes like a TOML system and runs to the same bits.
    again = pickle.loads(pickle.dumps(system)).run(stop=1.0, record=["plant.theta", "controller.tau"])
    assert np.array_equal(again["plant.theta"], theta)
    with pytest.raises(fc.UsageError, match="nope"):
        fc.load(archive, parameter_set="nope")
    for name in ("missing.ssp", "SystemStructure.ssd"):
        with pytest.raises(fc.UsageError, match=name):
            fc.load(tmp_path / name)
    with pytest.raises(fc.UsageError, match="parameter set"):
        fc.load(system_file, parameter_set="fsic-rigid")


def test_the_modes_by_name_are_those_of_the_maths_and_of_the_archive() -> None:
    """The controller modes and plant models by name, with their FMU codes and the paper's labels,
    are the maths crates' (fsic::QMode, joint::PlantModel), and name the SSP archive's
    configurations ``<mode>-<model>``, each applying its modes' codes."""
    assert fc.Q_MODES == {"none": 0, "conventional": 1, "fsic": 2, "fspac": 3}
    assert fc.Q_MODE_LABELS == {"none": "PD only", "conventional": "conventional DOB", "fsic": "FSIC", "fspac": "FSPAC"}
    assert fc.PLANT_MODELS == {"rigid": 0, "two_inertia": 1}
    assert fc.PLANT_MODEL_LABELS == {"rigid": "rigid", "two_inertia": "two-inertia"}
    integer = lambda ssd, name: int(re.search(rf'<ssv:Parameter name="{name}">\s*<ssv:Integer value="(-?\d+)"/>', ssd).group(1))  # noqa: E731
    applied = {}
    with zipfile.ZipFile(fmu_dir() / "fsic_joint.ssp") as z:
        for entry in (n for n in z.namelist() if n.endswith(".ssd")):
            ssd = z.read(entry).decode()
            name = re.search(r'<ssd:System name="([^"]+)"', ssd).group(1)
            applied[name] = (integer(ssd, "q_mode"), integer(ssd, "model"))
    assert applied == {f"{q}-{m}": (fc.Q_MODES[q], fc.PLANT_MODELS[m]) for q in fc.Q_MODES for m in fc.PLANT_MODELS}


def test_an_early_end_returns_its_rows_and_warns(system_file: Path) -> None:
    system = fc.load(system_file)
    with pytest.warns(fc.EarlyEndWarning, match="fmi2Discard with fmi2Terminated"):
        r = system.run(stimuli={"plant.tau_ext": {"kind": "step", "time": 0.05, "after": 1e308}}, stop=0.5)
    assert r.status == "discarded" and r.end_time is not None
    assert 0.0 < r.time[-1] < 0.5 and "discarded the step" in r.message
    stability = fc.Stability("plant.theta", 0.05, 0.1).evaluate(r)
    assert stability["verdict"] == "unstable"
    with pytest.raises(fc.MetricError, match="compliance"):
        fc.Compliance("plant.theta", "plant.tau_ext", 1.0, 0.1).evaluate(r)


def test_pickling_carries_the_bytes(tmp_path: Path) -> None:
    path = write_system(tmp_path / "a")
    system = fc.load(path)
    data = pickle.dumps(system)
    for f in (tmp_path / "a" / "fmus").iterdir():
        f.unlink()
    copy = pickle.loads(data)
    assert copy.sha256 == system.sha256 and copy.to_bytes() == system.to_bytes()
    a, b = system.run(stop=0.3), copy.run(stop=0.3)
    assert np.array_equal(a["plant.theta"], b["plant.theta"])
    r = pickle.loads(pickle.dumps(a))
    assert r.keys() == a.keys() and np.array_equal(r["plant.theta"], a["plant.theta"])
    metrics = [
        fc.Compliance("plant.theta", "plant.tau_ext", 1.0, 0.5, name="c"),
        fc.MaxAbs("plant.theta", 0.1, None),
        fc.RmsError("plant.theta", end=0.2),
        fc.Stability("plant.theta", 0.05, 0.1, stable=0.2, saturation="controller.saturated"),
    ]
    assert pickle.loads(pickle.dumps(metrics)) == metrics
    with pytest.raises(fc.UsageError, match="not a fsic_cosim system"):
        fc.System.from_bytes(b"garbage")


def test_each_fmu_is_unpacked_once_per_process(tmp_path: Path) -> None:
    path = write_system(tmp_path)
    system = fc.load(path)
    for _ in range(3):
        system.run(stop=0.01)
        fc.load(path).run(stop=0.01)
        pickle.loads(pickle.dumps(system)).run(stop=0.01)
    counts = fc.unpack_counts()
    for _, role, sha, _ in system.files:
        assert counts[sha] == 1


def test_metrics_on_a_result_equal_measure(system_file: Path) -> None:
    system = fc.load(system_file)
    metrics = [
        fc.Compliance("plant.theta", "plant.tau_ext", 1.0, 0.5),
        fc.MaxAbs("plant.theta"),
        fc.RmsError("plant.theta", start=1.0),
        fc.Stability("plant.theta", 0.05, 0.5),
    ]
    r = system.run(set={"controller.q_mode": 1})
    on_result = {f"{m.name}.{k}": v for m in metrics for k, v in m.evaluate(r).items()}
    measured = system.measure(metrics, set={"controller.q_mode": 1})
    assert measured.pop("error") == ""
    assert on_result.keys() == measured.keys()
    for k, v in on_result.items():  # equal bit for bit; saturated_at is NaN for "never"
        assert v == measured[k] or (v != v and measured[k] != measured[k]), k
    assert on_result["compliance.amplitude"] > 0.0 and -np.pi < on_result["compliance.phase"] <= np.pi
    with pytest.raises(fc.UsageError, match="two metrics are named"):
        system.measure([fc.MaxAbs("plant.theta"), fc.MaxAbs("plant.tau_ext")])
    failed = system.measure(metrics, set={"plant.J": 0.0})
    assert failed["error"].startswith("FmuFailure") and np.isnan(failed["compliance.amplitude"])


def test_the_gil_is_released_during_a_run(system_file: Path) -> None:
    system = fc.load(system_file)
    ticks = 0
    done = threading.Event()

    def count() -> None:
        nonlocal ticks
        while not done.is_set():
            ticks += 1
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    # Long enough (60000 steps of the two-inertia plant under a push, about 0.15 s) that a
    # counter ticking every millisecond gets many turns if and only if the GIL is released.
    push = {"plant.tau_ext": {"kind": "sine", "amplitude": 0.5, "frequency": 0.4}}
    system.run(stop=60.0, set={"plant.model": 1}, stimuli=push, record=["plant.theta"])
    elapsed = time.perf_counter() - start
    done.set()
    t.join()
    assert elapsed > 0.02, f"the run took only {elapsed} s: too short to tell"
    # A thread that held the GIL throughout would not let the counter run at all.
    assert ticks > 5, f"{ticks} ticks in {elapsed} s"


def test_ctrl_c_cancels_a_run(tmp_path: Path) -> None:
    system = fc.load(write_system(tmp_path, stop=1000.0))
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        system.run(set={"plant.model": 1}, record=["plant.theta"], record_every=1000)
    latency = time.perf_counter() - start - 0.3
    timer.join()
    assert latency < 2.0, f"the run stopped {latency:.3f} s after SIGINT"
