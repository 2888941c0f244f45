"""Systems of FMI 3.0 FMUs (the FMI 3.0 archives of our FMUs, `fmi3/` in FSIC_FMU_DIR), and
of one FMU of each version, load, run and sweep as the FMI 2.0 system does, bit for bit."""

from __future__ import annotations

import shutil
import tomllib
from pathlib import Path
from typing import Dict, Tuple

import numpy as np
import pytest
import tomli_w
from dask.distributed import Client, LocalCluster

import fsic_cosim as fc
from conftest import fmu_dir, write_system


def with_fmus(directory: Path, controller: str, plant: str) -> Path:
    """The compliance system with the controller and the plant taken from `fmi2` or `fmi3`."""
    path = write_system(directory)
    for name, version in (("fsic_controller.fmu", controller), ("joint_plant.fmu", plant)):
        source = fmu_dir() / name if version == "fmi2" else fmu_dir() / "fmi3" / name
        if not source.exists():
            pytest.fail(f"{source} is missing: run `cargo xtask package`")
        shutil.copy(source, directory / "fmus" / name)
    return path


def columns(path: Path, **options: object) -> Dict[str, np.ndarray]:
    r = fc.load(path).run(**options)
    assert r.status == "completed", r.message
    return {k: r[k] for k in r.keys()}


@pytest.mark.parametrize("controller,plant", [("fmi3", "fmi3"), ("fmi3", "fmi2"), ("fmi2", "fmi3")])
def test_a_system_with_fmi3_fmus_runs_bit_for_bit_as_the_fmi2_one(tmp_path: Path, controller: str, plant: str) -> None:
    for case in ({}, {"set": {"plant.model": 1, "controller.q_mode": 1}}):
        reference = columns(with_fmus(tmp_path / "two", "fmi2", "fmi2"), **case)
        got = columns(with_fmus(tmp_path / f"{controller}_{plant}", controller, plant), **case)
        assert list(got) == list(reference)
        for key in reference:
            assert got[key].dtype == reference[key].dtype, key
            assert np.array_equal(got[key], reference[key]), (key, case)
    assert np.max(np.abs(reference["plant.theta"])) > 0.01


def test_a_sweep_over_fmi3_fmus_equals_the_fmi2_sweep(tmp_path: Path) -> None:
    cases = [{"controller.q_mode": q, "plant.model": m} for q in (0, 2) for m in (0, 1)]
    metrics = [fc.MaxAbs("plant.theta"), fc.Compliance("plant.theta", "plant.tau_ext", 1.0, 0.0)]
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0") as c:
        with Client(c) as client:
            two = fc.sweep(fc.load(with_fmus(tmp_path / "two", "fmi2", "fmi2")), cases, metrics, client, stop=1.0)
            three = fc.sweep(fc.load(with_fmus(tmp_path / "three", "fmi3", "fmi3")), cases, metrics, client, stop=1.0)
            # A sweep over an FMI 3.0 Int16 input of the Feedthrough Reference FMUs.
            typed = fc.sweep(
                fc.load(feedthrough_pair(tmp_path / "typed")),
                [{"a.Int16_input": v} for v in (-3, 5)],
                [fc.MaxAbs("b.Int16_output")],
                client,
            )
    assert list(typed["max_abs.value"]) == [3.0, 5.0] and all(e == "" for e in typed["error"])
    assert list(three.columns) == list(two.columns)
    for key in ("max_abs.value", "compliance.amplitude"):
        assert np.array_equal(three[key].to_numpy(), two[key].to_numpy()), key
    assert all(e == "" for e in three["error"])


REFERENCE = Path(__file__).resolve().parents[2] / "testdata" / "reference-fmus-3.0"

# Feedthrough's inputs of each type, the value `a` is given, and the dtype of `b`'s output.
TYPES = [
    ("Float32_continuous", 0.25, np.float32),
    ("Float64_continuous", 1.5, np.float64),
    ("Int8", -100, np.int8),
    ("UInt8", 200, np.uint8),
    ("Int16", -30000, np.int16),
    ("UInt16", 60000, np.uint16),
    ("Int32", -2000000000, np.int32),
    ("UInt32", 4000000000, np.uint32),
    ("Int64", -(2**62) - 3, np.int64),  # beyond 2^53: kept exactly, not through a float64
    ("UInt64", 2**62 + 1, np.uint64),
    ("Boolean", True, np.bool_),
]


def ports(kind: str) -> Tuple[str, str]:
    """Feedthrough's output and input of a kind."""
    return f"{kind}_output", f"{kind}_input"


def feedthrough_pair(directory: Path) -> Path:
    """Two Feedthrough Reference FMUs, every output of `a` driving the input of `b`."""
    directory.mkdir(parents=True, exist_ok=True)
    fmu = REFERENCE / "Feedthrough.fmu"
    lines = ["[experiment]", "stop = 0.2", "step = 0.1", ""]
    lines += ["[[fmu]]", 'name = "a"', f'path = "{fmu}"', "", "[[fmu]]", 'name = "b"', f'path = "{fmu}"', ""]
    for kind, _, _ in TYPES + [("String", "", None), ("Enumeration", 0, None)]:
        output, input_ = ports(kind)
        lines += ["[[connection]]", f'from = "a.{output}"', f'to = "b.{input_}"', ""]
    record = [f'"b.{ports(kind)[0]}"' for kind, _, _ in TYPES] + ['"b.String_output"', '"b.Enumeration_output"']
    lines += ["[record]", f"variables = [{', '.join(record)}]"]
    path = directory / "pair.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_fmi3_columns_have_the_dtype_of_their_type(tmp_path: Path) -> None:
    system = fc.load(feedthrough_pair(tmp_path))
    values = {f"a.{ports(kind)[1]}": value for kind, value, _ in TYPES}
    values["a.String_input"] = "two words"
    values["a.Enumeration_input"] = "Option 2"
    r = system.run(set=values)
    assert r.status == "completed", r.message
    for kind, value, dtype in TYPES:
        column = r[f"b.{ports(kind)[0]}"]
        assert column.dtype == dtype, (kind, column.dtype)
        assert column[-1] == dtype(value), (kind, column[-1])
    assert r["b.String_output"][-1] == "two words"
    assert r["b.Enumeration_output"].dtype == np.int64 and r["b.Enumeration_output"][-1] == 2
    # A value beyond its type is refused naming instance, variable and value.
    with pytest.raises(fc.UsageError, match=r"a\.Int8_input: 300 is out of the Int8 range"):
        system.run(set={"a.Int8_input": 300})
    with pytest.raises(fc.UsageError, match=r"a\.Int32_input: expected an integer for a Int32 variable, found 1\.5"):
        system.run(set={"a.Int32_input": 1.5})
    # A metric reads an integer column as float64.
    m = system.measure([fc.MaxAbs("b.Int16_output")], set={"a.Int16_input": -300})
    assert m["max_abs.value"] == 300.0


def test_fmi3_arrays_are_set_as_lists_and_recorded_a_column_per_element(tmp_path: Path) -> None:
    fmu = REFERENCE / "StateSpace.fmu"
    zeros = "[0, 0, 0, 0, 0, 0, 0, 0, 0]"
    path = tmp_path / "ss.toml"
    path.write_text(
        f'[experiment]\nstop = 0.1\nstep = 0.1\n\n[[fmu]]\nname = "a"\npath = "{fmu}"\n'
        f"[fmu.parameters]\nA = {zeros}\nB = {zeros}\nC = {zeros}\n\n"
        f'[[fmu]]\nname = "b"\npath = "{fmu}"\n[fmu.parameters]\nA = {zeros}\nB = {zeros}\nC = {zeros}\n\n'
        '[[connection]]\nfrom = "a.y"\nto = "b.u"\n\n[record]\nvariables = ["b.y"]\n'
    )
    system = fc.load(path)
    r = system.run(set={"a.u": [0.5, -2, 4]})
    assert r.columns == ["b.y[1]", "b.y[2]", "b.y[3]"]
    assert [r[c][-1] for c in r.columns] == [0.5, -2.0, 4.0]
    with pytest.raises(fc.UsageError, match=r"a\.u: expected 3 values for a Float64\[3\] variable, found 2"):
        system.run(set={"a.u": [1.0, 2.0]})


def test_an_fmi2_real_driving_an_fmi3_float32_warns_that_it_rounds(tmp_path: Path) -> None:
    path = write_system(tmp_path)
    system = tomllib.loads(path.read_text())
    system["fmu"].append({"name": "f", "path": str(REFERENCE / "Feedthrough.fmu")})
    system["connection"].append({"from": "plant.theta", "to": "f.Float32_continuous_input"})
    system["experiment"]["order"] = ["controller", "plant", "f"]
    system["record"]["variables"] = ["f.Float32_continuous_output", *system["record"]["variables"]]
    path.write_text(tomli_w.dumps(system))
    with pytest.warns(fc.CosimWarning, match="the Real values are rounded to Float32"):
        r = fc.load(path).run(stop=0.5)
    rounded = r["f.Float32_continuous_output"]
    assert rounded.dtype == np.float32
    assert np.array_equal(rounded, r["plant.theta"].astype(np.float32))
    assert np.max(np.abs(r["plant.theta"])) > 0.0


def test_the_builder_takes_an_array_start_value_as_a_list_or_an_ndarray(tmp_path: Path) -> None:
    fmu = REFERENCE / "StateSpace.fmu"
    b = fc.SystemBuilder(stop=0.1, step=0.1)
    zeros = np.zeros((3, 3))
    b.fmu("a", fmu, u=np.array([0.5, -2.0, 4.0]), A=zeros, B=zeros, C=[[0, 0, 0]] * 3)
    b.record("a.y")
    r = b.build().run()
    assert r.columns == ["a.y[1]", "a.y[2]", "a.y[3]"]
    assert [r[c][-1] for c in r.columns] == [0.5, -2.0, 4.0]
    with pytest.raises(fc.UsageError, match="an array's values are"):
        fc.SystemBuilder(stop=0.1, step=0.1).fmu("a", fmu, u=[1.0, None])


def test_describe_reads_an_fmi3_fmu_by_its_own_description() -> None:
    ft = fc.describe(REFERENCE / "Feedthrough.fmu")
    assert ft.fmi_version == "3.0"
    assert ft["Int8_input"].type == "Int8" and ft["Int8_input"].start == 0
    assert ft["Float32_continuous_output"].type == "Float32"
    assert ft["Enumeration_input"].type == "Enumeration" and ft["Enumeration_input"].declared_type == "Option"
    assert ft["Binary_input"].type == "Binary"
    assert ft["Int8_input"].dimensions == ()
    ss = fc.describe(REFERENCE / "StateSpace.fmu")
    assert ss["m"].causality == "structuralParameter" and ss["m"].start == 3
    assert ss["A"].dimensions == (3, 3) and ss["A"].start == [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    assert ss["u"].causality == "input" and ss["u"].dimensions == (3,)
