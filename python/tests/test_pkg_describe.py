"""fc.describe: an FMU's model description from the package's own reader, checked against
the XML in the archive (read here with the standard library, independently) and against
the maths' declarations (the modes' ranges)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

import fsic_cosim as fc
from conftest import fmu_dir


def xml_variables(fmu: Path) -> dict[str, ET.Element]:
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    return {v.get("name"): v for v in root.iter("ScalarVariable")}


@pytest.mark.parametrize("name", ["fsic_controller", "joint_plant"])
def test_every_variable_matches_the_xml(name: str):
    fmu = fmu_dir() / f"{name}.fmu"
    md = fc.describe(fmu)
    expected = xml_variables(fmu)
    assert md.fmi_version == "2.0" and md.model_name and md.guid.startswith("{")
    assert list(md.variables) == list(expected)
    assert len(md) == len(expected)
    for v in md:
        x = expected[v.name]
        assert v.value_reference == int(x.get("valueReference"))
        assert v.causality == x.get("causality", "local")
        (child,) = list(x)
        assert v.type == child.tag
        start = child.get("start")
        if start is None:
            assert v.start is None
        elif v.type == "Real":
            assert v.start == float(start)
        elif v.type == "Boolean":
            assert v.start is (start == "true")
        else:
            assert v.start == int(start)
        for key in ("min", "max"):
            if child.get(key) is not None:
                assert getattr(v, key) == (float if v.type == "Real" else int)(child.get(key))
        if v.type == "Real":
            assert v.unit == child.get("unit")


def test_ranges_units_and_start_values():
    plant = fc.describe(fmu_dir() / "joint_plant.fmu")
    assert (plant["model"].type, plant["model"].min, plant["model"].max) == ("Integer", 0, 1)
    assert plant["model"].start == fc.PLANT_MODELS["rigid"]
    controller = fc.describe(fmu_dir() / "fsic_controller.fmu")
    assert (controller["q_mode"].min, controller["q_mode"].max) == (0, 3)
    assert controller["q_mode"].start == fc.Q_MODES["fsic"]
    assert controller["Ts"].unit == "s" and controller["Ts"].start == 0.001
    assert controller["saturated"].type == "Boolean" and controller["saturated"].causality == "output"
    starts = plant.start_values(["J_l", "k_belt"])
    assert set(starts) == {"J_l", "k_belt"} and all(isinstance(x, float) and x > 0 for x in starts.values())


def test_an_unknown_variable_and_a_missing_start_are_usage_errors():
    plant = fc.describe(fmu_dir() / "joint_plant.fmu")
    with pytest.raises(fc.UsageError, match="has no variable 'nope'"):
        plant["nope"]
    no_start = next((v.name for v in plant if v.start is None), None)
    if no_start is not None:
        with pytest.raises(fc.UsageError, match=f"{no_start} has no start value"):
            plant.start_values([no_start])


def test_a_file_that_is_no_fmu_is_named(tmp_path: Path):
    bad = tmp_path / "not_an.fmu"
    bad.write_bytes(b"plain text")
    with pytest.raises(fc.FmuLoadError, match="not_an.fmu"):
        fc.describe(bad)
    with pytest.raises(fc.FmuLoadError, match="missing.fmu"):
        fc.describe(tmp_path / "missing.fmu")
