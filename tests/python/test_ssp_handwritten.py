"""A hand-written SSD, run by `harness run` and by libcosim (libcosimpy 0.0.6).

Two FMUs built here from the importer's C test FMU (`fmi_import/tests/support/fake_fmu.c`, compiled
with `cc`): per step `x += k u h`, and `y = k u`. The SSD connects `a.x -> b.u` through
`ssc:LinearTransformation factor="2" offset="0.5"` and `b.x -> a.u`; `a.k = 0.5` is bound inline,
`b.k = -1` from `params.ssv`; 10 s with the step 0.01 s of the OSP annotation. So
`a.x' = 0.5 b.x`, `b.x' = -(2 a.x + 0.5)`: an oscillation about `a.x = -0.25`.

Both engines run Jacobi: the harness and libcosim agree to 1e-12 at every step, and the result
differs from the same system without the transformation (which stays at rest, every value 0),
in both.
"""

from __future__ import annotations

import csv
import json
import pathlib
import subprocess
import sys
import zipfile

import numpy as np
import pytest

STEP = 0.01
STEPS = 1000
TOLERANCE = 1e-12
FAKE_C = pathlib.Path(__file__).resolve().parents[2] / "fmi_import" / "tests" / "support" / "fake_fmu.c"
GUID = "{fake-0000-guid}"

MODEL_DESCRIPTION = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="fake" guid="{guid}" generationTool="tests" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="{identifier}" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="k" valueReference="0" causality="parameter" variability="fixed" initial="exact"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
    <ScalarVariable name="y" valueReference="3" causality="output" variability="continuous" initial="calculated"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies="2"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""

SSV = """<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="base">
  <ssv:Parameters>
    <ssv:Parameter name="k"><ssv:Real value="-1"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
"""

SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations"
    version="1.0" name="pair">
  <ssd:System name="pair">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/a.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="x" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="base">
                <ssv:Parameters><ssv:Parameter name="k"><ssv:Real value="0.5"/></ssv:Parameter></ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="b" source="resources/b.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="x" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding source="params.ssv"/>
        </ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="x" endElement="b" endConnector="u">{transformation}</ssd:Connection>
      <ssd:Connection startElement="b" startConnector="x" endElement="a" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="{stop}">
    <ssd:Annotations>
      <ssc:Annotation type="com.opensimulationplatform">
        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{step}"/></osp:Algorithm>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""

TRANSFORMATION = '<ssc:LinearTransformation factor="2" offset="0.5"/>'


def build_fmu(directory: pathlib.Path, identifier: str) -> pathlib.Path:
    """The C test FMU compiled with `cc` and packed as `<identifier>.fmu`."""
    so = directory / f"{identifier}.so"
    subprocess.run(["cc", "-shared", "-fPIC", "-O1", "-fvisibility=hidden", "-o", str(so), str(FAKE_C)],
                   check=True)
    fmu = directory / f"{identifier}.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", MODEL_DESCRIPTION.format(guid=GUID, identifier=identifier))
        z.write(so, f"binaries/linux64/{identifier}.so")
    return fmu


@pytest.fixture(scope="module")
def systems(tmp_path_factory) -> dict:
    """The system with and without the transformation, each a directory with its SSD, its .ssv
    and its FMUs."""
    build = tmp_path_factory.mktemp("fake_fmus")
    fmus = {"a": build_fmu(build, "fake_a"), "b": build_fmu(build, "fake_b")}
    out = {}
    for name, transformation in [("transformed", TRANSFORMATION), ("plain", "")]:
        directory = tmp_path_factory.mktemp(f"pair_{name}")
        (directory / "resources").mkdir()
        for instance, fmu in fmus.items():
            (directory / "resources" / f"{instance}.fmu").write_bytes(fmu.read_bytes())
        (directory / "params.ssv").write_text(SSV)
        (directory / "SystemStructure.ssd").write_text(
            SSD.format(transformation=transformation, stop=STEPS * STEP, step=STEP))
        out[name] = directory
    return out


def harness_run(harness_bin, path: pathlib.Path, output: pathlib.Path) -> dict:
    """`harness run <path>`: the columns a.x and b.x at k = 0..STEPS."""
    run = subprocess.run([str(harness_bin), "run", str(path), "--output", str(output)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, f"harness failed ({run.returncode}):\n{run.stderr}"
    assert "warning" not in run.stderr, run.stderr
    with output.open() as f:
        table = list(csv.reader(f))
    header = table[0]
    data = np.array([[float(x) for x in row] for row in table[1:]])
    assert data.shape[0] == STEPS + 1, data.shape
    return {name: data[:, header.index(name)] for name in ("time", "a.x", "b.x")}


def libcosim_run(path: pathlib.Path, directory: pathlib.Path) -> tuple[dict, str]:
    spec_file, result_file = directory / "spec.json", directory / "result.json"
    spec_file.write_text(json.dumps({"path": str(path), "steps": STEPS, "variables": ["a.x", "b.x"]}))
    script = pathlib.Path(__file__).with_name("ssp_pair_run.py")
    run = subprocess.run([sys.executable, str(script), str(spec_file), str(result_file)],
                         capture_output=True, text=True, timeout=120)
    log = run.stdout + run.stderr
    assert run.returncode == 0, f"libcosim failed ({run.returncode}):\n{log[-4000:]}"
    return json.loads(result_file.read_text()), log


@pytest.fixture(scope="module")
def runs(systems, harness_bin, tmp_path_factory) -> dict:
    out = {}
    for name, directory in systems.items():
        work = tmp_path_factory.mktemp(f"run_{name}")
        out[name] = (harness_run(harness_bin, directory, work / "harness.csv"),
                     libcosim_run(directory, work))
    return out


@pytest.mark.parametrize("system", ["transformed", "plain"])
def test_harness_and_libcosim_agree_at_every_step(system, runs):
    harness, (libcosim, log) = runs[system]
    assert libcosim["steps"] == list(range(1, STEPS + 1))
    assert np.max(np.abs(np.asarray(libcosim["times"]) - harness["time"][1:])) < 1e-9
    for name in ("a.x", "b.x"):
        d = float(np.max(np.abs(np.asarray(libcosim["values"][name]) - harness[name][1:])))
        print(f"{system}: max |{name}| libcosim - harness {d:.3e} over {STEPS} steps")
        assert d <= TOLERANCE, f"{system}: {name} differs by {d}"
    if system == "transformed":
        # The loop moves (without the offset it stays at rest: that is the difference the
        # last test measures).
        assert float(np.max(np.abs(harness["a.x"]))) > 0.1


def test_the_transformation_changes_the_result(runs):
    for engine in (0, 1):
        transformed = runs["transformed"][engine]
        plain = runs["plain"][engine]
        if engine == 1:
            transformed, plain = transformed[0]["values"], plain[0]["values"]
        d = float(np.max(np.abs(np.asarray(transformed["b.x"]) - np.asarray(plain["b.x"]))))
        print(f"{['harness', 'libcosim'][engine]}: with and without the transformation, max |b.x| differs by {d:.3e}")
        assert d > 0.1


def test_the_harness_result_is_the_jacobi_recurrence(runs):
    """The harness's result against the recurrence written out here (the initial exchange and
    every step carry b.u = 2 a.x + 0.5)."""
    harness, _ = runs["transformed"]
    xa, xb = 0.0, 0.0
    for k in range(1, STEPS + 1):
        ua, ub = xb, 2.0 * xa + 0.5
        xa += 0.5 * ua * STEP
        xb += -1.0 * ub * STEP
        assert abs(harness["a.x"][k] - xa) <= TOLERANCE and abs(harness["b.x"][k] - xb) <= TOLERANCE, k
