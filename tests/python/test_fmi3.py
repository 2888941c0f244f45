"""The FMI 3.0 FMUs (`FSIC_FMU_DIR/fmi3/`) seen from outside, against their FMI 2.0 twins:

* fmpy's validator finds no problem in either, through the library call and the command line;
* each model description validates against the standard's schema, the copy in
  `fmi3_types/fmi-3.0.2/schema/` (with lxml), and a description the schema must refuse is
  refused, so the check can fail;
* `fmpy.simulate_fmu` gives, bit for bit, the same result for each FMI 3.0 FMU as for its FMI 2.0
  twin with the same inputs and start values: the plant with `model = 0` and `model = 1`, the
  controller in every `q_mode`.
"""

from __future__ import annotations

import pathlib
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
from lxml import etree

from conftest import CONTROLLER, PLANT, float_bits, fmu_file

SCHEMA = pathlib.Path(__file__).resolve().parents[2] / "fmi3_types" / "fmi-3.0.2" / "schema"
H = 1e-3


@pytest.mark.parametrize("identifier", [CONTROLLER, PLANT])
def test_fmpy_validate_finds_no_problem(identifier):
    path = fmu_file(identifier, "fmi3")
    problems = validate_fmu(str(path))
    assert problems == [], "\n".join(problems)
    run = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(path)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "No problems found." in run.stdout


def model_description(identifier: str) -> bytes:
    with zipfile.ZipFile(fmu_file(identifier, "fmi3")) as archive:
        return archive.read("modelDescription.xml")


@pytest.fixture(scope="module")
def schema():
    return etree.XMLSchema(file=str(SCHEMA / "fmi3ModelDescription.xsd"))


@pytest.mark.parametrize("identifier", [CONTROLLER, PLANT])
def test_the_description_validates_against_the_fmi3_schema(identifier, schema):
    document = etree.fromstring(model_description(identifier))
    assert schema.validate(document), "\n".join(str(e) for e in schema.error_log)
    assert document.get("fmiVersion") == "3.0"
    # The schema is the standard's: an FMI 2.0 shape, or a missing token, is refused.
    broken = etree.fromstring(model_description(identifier))
    del broken.attrib["instantiationToken"]
    assert not schema.validate(broken)
    broken = etree.fromstring(model_description(identifier))
    first = broken.find("ModelVariables")[0]
    first.tag = "Real"
    assert not schema.validate(broken)


def signals(names: list[str], rows: list[tuple]) -> np.ndarray:
    return np.array(rows, dtype=[("time", np.float64)] + [(n, np.float64) for n in names])


def simulate_both(identifier: str, **kwargs):
    """simulate_fmu of the FMI 2.0 and the FMI 3.0 archive with the same arguments."""
    return [simulate_fmu(str(fmu_file(identifier, fmi)), output_interval=H, **kwargs) for fmi in ("", "fmi3")]


def assert_same_bits(two, three, what):
    assert two.dtype.names == three.dtype.names, (two.dtype.names, three.dtype.names)
    assert len(two) == len(three) > 1
    for name in two.dtype.names:
        assert float_bits(two[name]) == float_bits(three[name]), f"{what}: {name} differs"


@pytest.mark.parametrize("model", [0, 1], ids=["rigid", "two_inertia"])
def test_the_plant_simulates_bit_for_bit_as_its_fmi2_twin(model):
    # Torque steps and a push, as input rows (a step is two rows at one time).
    inputs = signals(["tau", "tau_ext"], [
        (0.0, 0.3, 0.0), (0.2, 0.3, 0.0), (0.2, -0.5, 0.2), (0.5, -0.5, 0.2), (0.5, 1.0, -0.1), (1.0, 1.0, -0.1),
    ])
    two, three = simulate_both(PLANT, stop_time=1.0, input=inputs,
                               start_values={"model": model, "theta0": 0.05, "omega0": -0.2})
    assert_same_bits(two, three, f"model {model}")
    assert np.ptp(two["theta"]) > 0.01, "the joint moved"


@pytest.mark.parametrize("q_mode", [0, 1, 2, 3], ids=["none", "conventional", "fsic", "fspac"])
def test_the_controller_simulates_bit_for_bit_as_its_fmi2_twin(q_mode):
    inputs = signals(["theta_ref", "theta"], [
        (0.0, 0.0, 0.0), (0.1, 0.0, 0.0), (0.1, 0.1, 0.0), (0.3, 0.1, 0.02), (0.6, 0.1, 0.09),
    ])
    two, three = simulate_both(CONTROLLER, stop_time=0.6, input=inputs,
                               start_values={"q_mode": q_mode, "Kp": 4.0})
    assert_same_bits(two, three, f"q_mode {q_mode}")
    assert np.ptp(two["tau"]) > 0.1, "the command moved"
