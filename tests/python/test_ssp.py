"""The SSP archive `fsic_joint.ssp` that `cargo xtask package` writes beside the FMUs, run as it
stands by libcosim (libcosimpy 0.0.6) and ecos (ecospy 0.7.2), 10 s with H = 1 ms.

The archive holds one SSD per configuration, a controller mode (`q_mode`) and a plant model
(`model`): `SystemStructure.ssd` is FSIC on the rigid plant, the FMUs' defaults, and every other
configuration is `<mode>-<model>.ssd` beside it, with one parameter set per component named after
the configuration. SSP carries no stimuli, so every set starts the plant at `theta0 = 0.05` rad and
gives its unconnected input `tau_ext` the start value -0.1 N m, a constant push it keeps through
the run (the controller's `theta_ref` stays at 0). The push is what tells the controller modes
apart: on the rigid plant, the controllers' nominal model, the observer of every mode has nothing
else to estimate, and the four modes ran within 6e-5 rad of each other from theta0 alone.

- libcosim opens the `.ssp` itself (its `SystemStructure.ssd`) and, from the extracted archive,
  the path of every other `.ssd`; the step comes from the SSD's OSP annotation, not from the
  caller. It applies the first (here the only) parameter set of each component.
- ecos reads only a `SystemStructure.ssd` (of an archive or a directory), and applies a parameter
  set only when it is named: the `.ssp` itself for the default, for every other configuration a
  directory with that SSD as its `SystemStructure.ssd` beside the archive's `resources/`;
  `init(parameter_set=<configuration>)`, then `step(10000)` (`step_until(10)` would run 10001
  steps, since ecos sums the step into its time).

- `harness run` reads the SSP itself: the `.ssp` for the default, every other configuration's
  `.ssd` from the extracted archive, each with `--parameter-set <configuration>`; it runs Jacobi
  (the default for SSP input) with the step of the OSP annotation and the stop time of the SSD.

For every configuration: the engine really set the modes, theta0 and tau_ext (read back from the
running FMUs), the loop moves (`max |theta - theta0| > 0.01` rad after t0) in every engine,
libcosim's log has no warning, libcosim agrees with the harness to 1e-12 rad at every recorded
step, ecos agrees with the harness in theta to 1e-12 rad step index by step index (and with
libcosim), and the configurations differ from each other by more than 1e-3 rad in every engine.
The harness's run of the SSP is also bit for bit its run of the equivalent TOML scenario (the
paper's closed loop as the committed `scenarios/compliance.toml` holds it, without its stimuli,
with the same modes, theta0 and tau_ext, controller first, Jacobi), and `harness export-ssp` of
that scenario runs in libcosim, without a warning, as in the harness.

fmpy 0.3.32 validates every SSD against the SSP 1.0 schema and reads its parameter sets; its
`simulate_ssp` does not run the archive (see the last tests).
"""

from __future__ import annotations

import csv
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from conftest import loop_system, variables, write_system

ARCHIVE = "fsic_joint.ssp"
H = 1e-3
STOP = 10.0
STEPS = 10000
THETA0 = 0.05
TAU_EXT = -0.1
TOLERANCE = 1e-12  # rad, at every step
SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"
#: Stands for every configuration when the archive cannot be read, so that each test fails in
#: its fixtures with the reason (a skipped or uncollected test would hide a broken package).
UNREAD = "unread-archive"


def archive_configurations(archive: pathlib.Path) -> tuple[dict, str]:
    """``({configuration: {"controller.q_mode": q, "plant.model": m}}, default)`` of the archive:
    the system name of every SSD and the Integer modes its parameter sets apply, and the system
    of ``SystemStructure.ssd``."""
    configurations, default = {}, ""
    with zipfile.ZipFile(archive) as z:
        for entry in sorted(n for n in z.namelist() if n.endswith(".ssd")):
            system = ET.fromstring(z.read(entry)).find(f"{SSD}System")
            name = system.get("name")
            modes = {}
            for component in system.iter(f"{SSD}Component"):
                for parameter in component.iter(f"{SSV}Parameter"):
                    integer = parameter.find(f"{SSV}Integer")
                    if integer is not None:
                        modes[f"{component.get('name')}.{parameter.get('name')}"] = int(integer.get("value"))
            configurations[name] = modes
            if entry == "SystemStructure.ssd":
                default = name
    return configurations, default


def read_vocabulary() -> tuple[dict, dict, dict, str]:
    """The names of the controller modes and plant models with their codes, as the archive of
    ``FSIC_FMU_DIR`` carries them. These tests never link the Rust code, and run before the Python
    package is built, so the archive is their source: `cargo xtask package` names each
    configuration ``<mode>-<model>`` from the maths crates' own vocabulary (``fsic::QMode``,
    ``joint::PlantModel``); the package's tests check that the names are the ones fsic_cosim
    exposes, and `test_archive_holds_one_ssd_per_configuration_and_both_fmus` that they cover
    every code of the FMUs."""
    directory = os.environ.get("FSIC_FMU_DIR")
    archive = pathlib.Path(directory) / ARCHIVE if directory else None
    if archive is None or not archive.is_file():
        return {}, {}, {}, ""
    configurations, default = archive_configurations(archive)
    q_modes, models = {}, {}
    for name, modes in configurations.items():
        q, m = name.split("-")
        q_modes.setdefault(q, modes.get("controller.q_mode"))
        models.setdefault(m, modes.get("plant.model"))
    by_code = lambda names: dict(sorted(names.items(), key=lambda item: item[1]))  # noqa: E731
    return by_code(q_modes), by_code(models), configurations, default


Q_MODES, MODELS, ARCHIVED, DEFAULT = read_vocabulary()
CONFIGURATIONS = [f"{q}-{m}" for q in Q_MODES for m in MODELS] or [UNREAD]
BAD_LEVEL = re.compile(r"\[(warning|error|fatal|critical)\]", re.IGNORECASE)

def equivalent_scenario(configuration: str, controller_fmu, plant_fmu) -> dict:
    """The configuration as a TOML scenario: the closed loop (`loop_system`) as the SSP holds it,
    the modes, theta0 and tau_ext as parameters and no stimuli, controller first, Jacobi, STOP."""
    system = loop_system(controller_fmu, plant_fmu)
    assert system["experiment"]["step"] == H, system["experiment"]
    system["experiment"].update(stop=STOP, algorithm="jacobi")
    modes = modes_of(configuration)
    controller, plant = system["fmu"]
    controller["parameters"]["q_mode"] = modes["controller.q_mode"]
    plant["parameters"].update(model=modes["plant.model"], theta0=THETA0, tau_ext=TAU_EXT)
    del system["stimulus"]
    system["record"]["variables"] = ["plant.theta", "controller.tau"]
    return system


def modes_of(configuration: str) -> dict:
    q, m = configuration.split("-")
    return {"controller.q_mode": Q_MODES[q], "plant.model": MODELS[m]}


def ssd_entry(configuration: str) -> str:
    return "SystemStructure.ssd" if configuration == DEFAULT else f"{configuration}.ssd"


@pytest.fixture(scope="session")
def ssp_archive(controller_fmu) -> pathlib.Path:
    """The exported archive, beside the FMUs in FSIC_FMU_DIR."""
    path = controller_fmu.parent / ARCHIVE
    if not path.is_file():
        pytest.fail(f"{controller_fmu.parent} has no {ARCHIVE} (run `cargo xtask package`)", pytrace=False)
    return path


@pytest.fixture(scope="session")
def ssp_dir(ssp_archive, tmp_path_factory) -> pathlib.Path:
    """The archive extracted once."""
    target = tmp_path_factory.mktemp("fsic_joint")
    with zipfile.ZipFile(ssp_archive) as z:
        z.extractall(target)
    return target


def engine_path(engine: str, configuration: str, ssp_archive, ssp_dir, tmp_path_factory) -> str:
    """What each engine is given to load a configuration (see the module documentation)."""
    if configuration == DEFAULT:
        return str(ssp_archive)
    if engine == "libcosim":
        return str(ssp_dir / ssd_entry(configuration))
    directory = tmp_path_factory.mktemp(f"ecos_{configuration}")
    shutil.copy(ssp_dir / ssd_entry(configuration), directory / "SystemStructure.ssd")
    os.symlink(ssp_dir / "resources", directory / "resources")
    return str(directory)


@pytest.fixture(scope="session")
def ssp_runs(ssp_archive, ssp_dir, tmp_path_factory):
    """(result, log) of each engine and configuration, each run once in a child process."""
    runs = {}

    def get(engine: str, configuration: str):
        if (engine, configuration) not in runs:
            directory = tmp_path_factory.mktemp(f"run_{engine}_{configuration}")
            spec = {"path": engine_path(engine, configuration, ssp_archive, ssp_dir, tmp_path_factory),
                    "steps": STEPS, "step": H, "parameter_set": configuration}
            spec_file, result_file = directory / "spec.json", directory / "result.json"
            spec_file.write_text(json.dumps(spec))
            script = pathlib.Path(__file__).with_name("ssp_run.py")
            run = subprocess.run([sys.executable, str(script), engine, str(spec_file), str(result_file)],
                                 capture_output=True, text=True, timeout=300)
            log = run.stdout + run.stderr
            assert run.returncode == 0, f"{engine} on {spec['path']} failed ({run.returncode}):\n{log[-4000:]}"
            runs[engine, configuration] = json.loads(result_file.read_text()), log
        return runs[engine, configuration]

    return get


def read_rows(output: pathlib.Path) -> np.ndarray:
    """Rows k = 0..STEPS of (t, theta, tau) of a harness CSV."""
    with output.open() as f:
        table = list(csv.reader(f))
    header = table[0]
    columns = [header.index(name) for name in ("time", "plant.theta", "controller.tau")]
    data = np.array([[float(row[i]) for i in columns] for row in table[1:]])
    assert data.shape == (STEPS + 1, 3), data.shape
    return data


def harness_input(configuration: str, ssp_archive, ssp_dir) -> pathlib.Path:
    """What `harness run` is given: the archive for the default, else the extracted `.ssd`."""
    return ssp_archive if configuration == DEFAULT else ssp_dir / ssd_entry(configuration)


@pytest.fixture(scope="session")
def harness_runs(harness_bin, ssp_archive, ssp_dir, tmp_path_factory):
    """`harness run <archive or .ssd> --parameter-set <configuration>`: rows k = 0..STEPS of
    (t, theta, tau), and the harness's stderr."""
    directory = tmp_path_factory.mktemp("ssp_harness")
    rows = {}

    def get(configuration: str):
        if configuration not in rows:
            output = directory / f"{configuration}.csv"
            run = subprocess.run([str(harness_bin), "run", str(harness_input(configuration, ssp_archive, ssp_dir)),
                                  "--parameter-set", configuration, "--output", str(output)],
                                 capture_output=True, text=True, timeout=300)
            assert run.returncode == 0, f"harness failed ({run.returncode}):\n{run.stderr}"
            rows[configuration] = read_rows(output), run.stderr
        return rows[configuration]

    return get


def test_archive_holds_one_ssd_per_configuration_and_both_fmus(ssp_archive, controller_fmu, plant_fmu,
                                                                controller_md, plant_md):
    # Every code of the FMUs' mode parameters is named, and the default is their start values.
    for md, variable, names in ((controller_md, "q_mode", Q_MODES), (plant_md, "model", MODELS)):
        v = variables(md)[variable]
        assert list(names.values()) == list(range(int(v.min), int(v.max) + 1)), (variable, names)
    assert modes_of(DEFAULT) == {"controller.q_mode": int(variables(controller_md)["q_mode"].start),
                                 "plant.model": int(variables(plant_md)["model"].start)}, DEFAULT
    # Every SSD applies the codes of the names it is called by.
    assert ARCHIVED == {c: modes_of(c) for c in CONFIGURATIONS}, ARCHIVED
    with zipfile.ZipFile(ssp_archive) as z:
        names = set(z.namelist())
        assert names == {ssd_entry(c) for c in CONFIGURATIONS} | {
            "resources/fsic_controller.fmu", "resources/joint_plant.fmu"}, sorted(names)
        assert z.read("resources/fsic_controller.fmu") == controller_fmu.read_bytes()
        assert z.read("resources/joint_plant.fmu") == plant_fmu.read_bytes()
        for configuration in CONFIGURATIONS:
            ssd = z.read(ssd_entry(configuration)).decode()
            # What libcosim's and ecos's literal-prefix parsers need.
            prefixes = set(re.findall(r"</?([A-Za-z_][\w.-]*):", ssd))
            assert prefixes == {"ssd", "ssc", "ssv", "osp"}, prefixes
            assert f'<ssd:System name="{configuration}"' in ssd
            assert ssd.count('<ssv:ParameterSet version="1.0" name="') == 2
            assert ssd.count("<ssd:ParameterBinding>") == 2
            assert ssd.count(f'<ssv:ParameterSet version="1.0" name="{configuration}">') == 2
            assert '<osp:FixedStepAlgorithm baseStepSize="0.001"/>' in ssd
            assert '<ssd:DefaultExperiment startTime="0.0" stopTime="10.0">' in ssd
            assert "Enumeration" not in ssd


@pytest.mark.parametrize("configuration", CONFIGURATIONS)
@pytest.mark.parametrize("engine", ["libcosim", "ecos"])
def test_engine_runs_the_configuration_from_the_ssp(engine, configuration, ssp_runs):
    result, log = ssp_runs(engine, configuration)
    assert result["error_code"] == 0
    assert result["modes"] == modes_of(configuration), f"{engine} did not apply the set: {result['modes']}"
    assert (result["theta0"], result["tau_ext"]) == (THETA0, TAU_EXT)
    first = 1 if engine == "libcosim" else 0
    assert result["steps"] == list(range(first, STEPS + 1)), f"{engine} missed steps"
    # libcosim's step is the SSD's OSP annotation: its clock stands at k H (in nanoseconds).
    times = np.asarray(result["times"])
    assert np.max(np.abs(times - np.asarray(result["steps"]) * H)) < 1e-9
    assert result["current_time"] == pytest.approx(STOP, abs=1e-9)
    swing = float(np.max(np.abs(np.asarray(result["theta"]) - THETA0)))
    assert swing > 0.01, f"{engine}/{configuration}: max |theta - theta0| = {swing} rad"
    if engine == "libcosim":
        assert log.count("fmi2ExitInitializationMode: initialised") == 2, log[:3000]
        problems = [line for line in log.splitlines()
                    if BAD_LEVEL.search(line) or "FMI status=warning" in line or "FMI status=error" in line]
        assert problems == [], "libcosim reported:\n" + "\n".join(problems)
    else:
        assert f"Parameterset '{configuration}' applied to 2 instances" in log, log[:3000]
        problems = [line for line in log.splitlines() if BAD_LEVEL.search(line)]
        assert problems == [], "ecos reported:\n" + "\n".join(problems)


@pytest.mark.parametrize("configuration", CONFIGURATIONS)
def test_harness_runs_the_configuration_from_the_ssp(configuration, harness_runs):
    rows, stderr = harness_runs(configuration)
    assert "warning" not in stderr, stderr
    times = rows[:, 0]
    assert np.max(np.abs(times - np.arange(STEPS + 1) * H)) < 1e-12
    swing = float(np.max(np.abs(rows[1:, 1] - THETA0)))
    assert swing > 0.01, f"harness/{configuration}: max |theta - theta0| = {swing} rad"


@pytest.mark.parametrize("configuration", CONFIGURATIONS)
def test_harness_runs_the_ssp_as_the_equivalent_scenario(configuration, harness_runs, harness_bin,
                                                          controller_fmu, plant_fmu, tmp_path):
    """`harness run` of the SSP and of the equivalent TOML scenario, bit for bit."""
    scenario = write_system(tmp_path / f"{configuration}.toml",
                            equivalent_scenario(configuration, controller_fmu, plant_fmu))
    output = tmp_path / "toml.csv"
    run = subprocess.run([str(harness_bin), "run", str(scenario), "--output", str(output)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, f"harness failed ({run.returncode}):\n{run.stderr}"
    from_ssp, _ = harness_runs(configuration)
    assert np.array_equal(read_rows(output), from_ssp)


@pytest.mark.parametrize("configuration", CONFIGURATIONS)
def test_libcosim_and_ecos_agree_step_by_step(configuration, ssp_runs, harness_runs):
    lc, _ = ssp_runs("libcosim", configuration)
    ec, _ = ssp_runs("ecos", configuration)
    rows, _ = harness_runs(configuration)
    theta_lc = np.asarray(lc["theta"])
    theta_ec = np.asarray(ec["theta"])[1:]  # ecos adds the sample of step 0
    assert ec["steps"][1:] == lc["steps"]
    d_engines = float(np.max(np.abs(theta_lc - theta_ec)))
    assert lc["steps"] == list(range(1, STEPS + 1))
    assert ec["steps"] == list(range(0, STEPS + 1))
    d_lc = float(np.max(np.abs(theta_lc - rows[1:, 1])))
    d_lc_tau = float(np.max(np.abs(np.asarray(lc["tau"]) - rows[1:, 2])))
    d_ec = float(np.max(np.abs(np.asarray(ec["theta"]) - rows[:, 1])))
    print(f"{configuration}: max |theta| libcosim - ecos {d_engines:.3e}, libcosim - harness {d_lc:.3e}, "
          f"ecos - harness {d_ec:.3e} rad over {STEPS} steps; max |tau| libcosim - harness {d_lc_tau:.3e}")
    assert d_engines <= TOLERANCE
    assert d_lc <= TOLERANCE
    assert d_lc_tau <= TOLERANCE
    assert d_ec <= TOLERANCE


@pytest.mark.parametrize("engine", ["libcosim", "ecos", "harness"])
def test_configurations_differ_from_each_other(engine, ssp_runs, harness_runs):
    if engine == "harness":
        theta = {c: harness_runs(c)[0][:, 1] for c in CONFIGURATIONS}
    else:
        theta = {c: np.asarray(ssp_runs(engine, c)[0]["theta"]) for c in CONFIGURATIONS}
    smallest = min(float(np.max(np.abs(theta[a] - theta[b])))
                   for i, a in enumerate(CONFIGURATIONS) for b in CONFIGURATIONS[i + 1:])
    print(f"{engine}: the closest two configurations differ by {smallest:.3e} rad")
    for i, a in enumerate(CONFIGURATIONS):
        for b in CONFIGURATIONS[i + 1:]:
            d = float(np.max(np.abs(theta[a] - theta[b])))
            assert d > 1e-3, f"{engine}: {a} and {b} differ by only {d:.3e} rad"


def test_fmpy_validates_and_reads_every_ssd(ssp_dir):
    """fmpy's SSP reader validates each SSD against the SSP 1.0 schema (SystemStructureDescription.xsd
    and the schemas it imports) and reads the configuration's parameters."""
    from fmpy.ssp.ssd import read_ssd

    for configuration in CONFIGURATIONS:
        # fmpy reads the SystemStructure.ssd of an archive only: one archive per SSD.
        archive = ssp_dir.parent / f"fmpy_{configuration}.ssp"
        with zipfile.ZipFile(archive, "w") as z:
            z.write(ssp_dir / ssd_entry(configuration), "SystemStructure.ssd")
        ssd = read_ssd(str(archive), validate=True)
        assert ssd.version == "1.0" and ssd.system.name == configuration
        values = {}
        for component in ssd.system.elements:
            (binding,) = component.parameterBindings
            (parameter_set,) = binding.parameterValues
            assert parameter_set.name == configuration
            values.update({f"{component.name}.{p.name}": p.value for p in parameter_set.parameters})
        modes = modes_of(configuration)
        assert values == {"controller.q_mode": str(modes["controller.q_mode"]),
                          "plant.model": str(modes["plant.model"]), "plant.theta0": repr(THETA0),
                          "plant.tau_ext": repr(TAU_EXT)}, values


def test_fmpy_simulate_ssp_stops_at_an_unconnected_input(ssp_archive):
    """fmpy 0.3.32's `simulate_ssp` looks up a connection for every declared input connector and
    fails on the controller's `theta_ref` and the plant's `tau_ext`, which the closed loop leaves
    unconnected on purpose (it also ignores the SSD's parameter bindings, applying only a set its
    caller passes). This pins the failure, so that a fixed fmpy is noticed."""
    from fmpy.ssp.simulation import simulate_ssp

    with pytest.raises(UnboundLocalError, match="start_p"):
        simulate_ssp(str(ssp_archive), stop_time=0.01, step_size=H)


def test_an_exported_scenario_runs_in_libcosim_as_in_the_harness(harness_bin, controller_fmu, plant_fmu,
                                                                 tmp_path):
    """`harness export-ssp` of the equivalent scenario of a configuration, run by libcosim and
    by `harness run`: the same theta at every step, and no warning from libcosim."""
    configuration = "conventional-two_inertia"
    scenario = write_system(tmp_path / f"{configuration}.toml",
                            equivalent_scenario(configuration, controller_fmu, plant_fmu))
    archive = tmp_path / "exported.ssp"
    run = subprocess.run([str(harness_bin), "export-ssp", str(scenario), str(archive)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert "record list is not carried" in run.stderr, run.stderr
    output = tmp_path / "harness.csv"
    run = subprocess.run([str(harness_bin), "run", str(archive), "--output", str(output)],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    rows = read_rows(output)
    spec_file, result_file = tmp_path / "spec.json", tmp_path / "result.json"
    spec_file.write_text(json.dumps({"path": str(archive), "steps": STEPS, "variables": ["plant.theta"]}))
    script = pathlib.Path(__file__).with_name("ssp_pair_run.py")
    run = subprocess.run([sys.executable, str(script), str(spec_file), str(result_file)],
                         capture_output=True, text=True, timeout=300)
    log = run.stdout + run.stderr
    assert run.returncode == 0, log[-4000:]
    problems = [line for line in log.splitlines()
                if BAD_LEVEL.search(line) or "FMI status=warning" in line or "FMI status=error" in line]
    assert problems == [], "libcosim reported:\n" + "\n".join(problems)
    theta = np.asarray(json.loads(result_file.read_text())["values"]["plant.theta"])
    d = float(np.max(np.abs(theta - rows[1:, 1])))
    print(f"exported {configuration}: max |theta| libcosim - harness {d:.3e} rad over {STEPS} steps")
    assert d <= TOLERANCE
    assert float(np.max(np.abs(rows[1:, 1] - THETA0))) > 0.01
