"""fc.examples: the paper's closed loop of the crate closed_loop, loaded and run; the
compliance example runs bit for bit as scenarios/compliance.toml, which the same crate
writes; its options reach the file; a missing FMU directory is named."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import fsic_cosim as fc
from conftest import ROOT, fmu_dir


def test_compliance_runs_as_the_committed_scenario(monkeypatch):
    monkeypatch.setenv("FSIC_FMU_DIR", str(fmu_dir()))
    a = fc.examples.compliance().run(stop=1.0)
    b = fc.load(ROOT / "scenarios" / "compliance.toml").run(stop=1.0)
    assert a.columns == b.columns
    for c in a.columns:
        assert np.array_equal(np.asarray(a[c]), np.asarray(b[c])), c


def test_the_options_reach_the_loop():
    conventional = fc.examples.compliance("conventional", "two_inertia", frequency=2.0, amplitude=0.25, stop=2.0,
                                          fmu_dir=fmu_dir())
    r = conventional.run()
    assert r.time[-1] == pytest.approx(2.0)
    same = fc.examples.compliance(1, 1, frequency=2.0, amplitude=0.25, stop=2.0, fmu_dir=fmu_dir()).run()
    assert np.array_equal(np.asarray(r["plant.theta"]), np.asarray(same["plant.theta"]))
    t = np.asarray(r.time)
    assert np.allclose(np.asarray(r["plant.tau_ext"])[1:], 0.25 * np.sin(2 * np.pi * 2.0 * t[1:]), atol=0.02)
    held = fc.examples.stability("fsic", "rigid", theta0=0.05, stop=1.0, fmu_dir=fmu_dir()).run()
    assert held.columns == ["plant.tau_ext", "plant.theta", "controller.saturated"]
    assert np.asarray(held["plant.theta"])[0] == 0.05
    track = fc.examples.tracking(stop=1.0, fmu_dir=fmu_dir()).run()
    assert "controller.u_ff" in track.columns
    jacobi = fc.examples.tracking(stop=1.0, algorithm="jacobi", fmu_dir=fmu_dir()).run()
    assert not np.array_equal(np.asarray(track["plant.theta"]), np.asarray(jacobi["plant.theta"]))


def test_bad_choices_are_named(tmp_path: Path, monkeypatch):
    with pytest.raises(fc.UsageError, match="'fast' is not one of none, conventional, fsic, fspac"):
        fc.examples.compliance("fast", fmu_dir=fmu_dir())
    with pytest.raises(fc.UsageError, match="q_mode 7"):
        fc.examples.compliance(7, fmu_dir=fmu_dir())
    with pytest.raises(fc.UsageError, match="algorithm"):
        fc.examples.compliance(algorithm="euler", fmu_dir=fmu_dir())
    with pytest.raises(fc.UsageError, match="stop = -1"):
        fc.examples.compliance(stop=-1.0, fmu_dir=fmu_dir())
    with pytest.raises(fc.UsageError, match=f"no fsic_controller.fmu and joint_plant.fmu in {tmp_path}"):
        fc.examples.compliance(fmu_dir=tmp_path)  # given: looked in alone, though FSIC_FMU_DIR is set


def test_fmus_of_another_maths_build_are_refused(tmp_path: Path):
    import zipfile

    fc.examples.check_builds(fmu_dir())  # the packaged ones are the package's own
    assert fc.describe(fmu_dir() / "joint_plant.fmu").build_id == fc.PLANT_BUILD_ID
    for name in ("fsic_controller", "joint_plant"):
        d = tmp_path / name
        d.mkdir()
        for other in ("fsic_controller", "joint_plant"):
            source = fmu_dir() / f"{other}.fmu"
            if other != name:
                (d / f"{other}.fmu").write_bytes(source.read_bytes())
                continue
            with zipfile.ZipFile(source) as z, zipfile.ZipFile(d / f"{other}.fmu", "w") as out:
                for item in z.infolist():
                    data = z.read(item)
                    if item.filename == "modelDescription.xml":
                        data = data.replace(b"; maths build 0.1.0+", b"; maths build 0.0.9+")
                    out.writestr(item, data)
        with pytest.raises(fc.UsageError, match=f"{name}.fmu is of the maths build 0.0.9"):
            fc.examples.compliance(fmu_dir=d)
