"""Refusals reach the importer's logger with a message that names the culprit, and change
nothing: a wrong GUID at instantiation, setting an output, a NaN or infinite Real, a fixed
parameter after initialisation, a mode outside its declared range."""

import math

import pytest
from fmpy.fmi1 import FMICallException

from conftest import Slave, variables

WRONG_GUID = "{00000000-0000-0000-0000-000000000000}"


@pytest.mark.parametrize("which", ["plant", "controller"])
def test_wrong_guid_is_refused_with_a_logged_message(which, request):
    unzipdir = request.getfixturevalue(f"{which}_dir")
    md = request.getfixturevalue(f"{which}_md")
    log = []
    with pytest.raises(Exception, match="Failed to instantiate model"):
        Slave(unzipdir, md, "wrong_guid", guid=WRONG_GUID, log=log)
    errors = [m for s, _, m in log if s == "ERROR"]
    assert any("fmuGUID" in m and WRONG_GUID in m for m in errors), log
    # A right GUID still instantiates afterwards.
    with Slave(unzipdir, md, "right_guid") as s:
        s.initialize()


def test_setting_an_output_is_refused_naming_it(plant_dir, plant_md):
    with Slave(plant_dir, plant_md, "plant") as s:
        s.initialize()
        s.set(tau=0.2)
        s.step(1e-3)
        before = s.get("theta")[0]
        with pytest.raises(FMICallException) as refused:
            s.set(theta=1.0)
        assert refused.value.function == "fmi2SetReal" and refused.value.status == 3
        assert any(st == "ERROR" and '"theta"' in m for st, _, m in s.log), s.messages()
        assert s.get("theta")[0] == before
        s.step(1e-3)  # still usable


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
def test_non_finite_real_is_refused_naming_the_variable(controller_dir, controller_md, plant_dir, plant_md, bad):
    with Slave(plant_dir, plant_md, "plant") as plant, Slave(controller_dir, controller_md, "controller") as ctrl:
        plant.initialize()
        ctrl.initialize()
        for slave, name, good in ((plant, "tau_ext", 0.25), (ctrl, "theta_ref", 0.1), (ctrl, "Kp", 4.0)):
            slave.set(**{name: good})
            n_log = len(slave.log)
            with pytest.raises(FMICallException) as refused:
                slave.set(**{name: bad})
            assert refused.value.function == "fmi2SetReal" and refused.value.status == 3
            new = slave.log[n_log:]
            assert any(st == "ERROR" and f'"{name}"' in m for st, _, m in new), new
            assert slave.get(name)[0] == good, f"{name}: the refused value was stored"
        plant.step(1e-3)
        ctrl.step(1e-3)


def test_fixed_parameter_after_initialisation_is_refused_naming_it(controller_dir, controller_md):
    with Slave(controller_dir, controller_md, "controller") as s:
        s.initialize(q_mode=1)
        with pytest.raises(FMICallException):
            s.set(q_mode=2)
        assert any(st == "ERROR" and '"q_mode"' in m for st, _, m in s.log), s.messages()
        assert s.get("q_mode")[0] == 1


@pytest.mark.parametrize("which, name, low, high", [("controller", "q_mode", 0, 3), ("plant", "model", 0, 1)])
def test_mode_outside_its_declared_range_is_refused_naming_variable_and_value(which, name, low, high, request):
    """The modes are Integers with min/max (not Enumerations, which several importers ignore); a
    value outside the range is refused with fmi2Error before anything is stored."""
    unzipdir = request.getfixturevalue(f"{which}_dir")
    md = request.getfixturevalue(f"{which}_md")
    variable = variables(md)[name]
    assert (variable.type, variable.min, variable.max) == ("Integer", str(low), str(high))
    assert all(f"{value} = " in variable.description for value in range(low, high + 1)), variable.description
    with Slave(unzipdir, md, which) as s:
        for bad in (low - 1, high + 1):
            n_log = len(s.log)
            with pytest.raises(FMICallException) as refused:
                s.set(**{name: bad})
            assert refused.value.function == "fmi2SetInteger" and refused.value.status == 3
            new = s.log[n_log:]
            assert any(st == "ERROR" and f'"{name}"' in m and f"{bad} is outside its range [{low}, {high}]" in m
                       for st, _, m in new), new
        s.initialize()
        assert s.get(name)[0] == int(variable.start), "a refused value was stored"
