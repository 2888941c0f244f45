"""fmpy's validator (schema, causality/variability/initial combinations, ModelStructure) accepts
both FMUs, through the library call and through the `fmpy validate` command line."""

import subprocess
import sys

import pytest
from fmpy.validation import validate_fmu

from conftest import CONTROLLER, PLANT, fmu_file


@pytest.mark.parametrize("identifier", [CONTROLLER, PLANT])
def test_validate_fmu_reports_no_problems(identifier):
    problems = validate_fmu(str(fmu_file(identifier)))
    assert problems == [], "\n".join(problems)


@pytest.mark.parametrize("identifier", [CONTROLLER, PLANT])
def test_fmpy_validate_command_line_finds_no_problems(identifier):
    run = subprocess.run(
        [sys.executable, "-m", "fmpy", "validate", str(fmu_file(identifier))],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert "No problems found." in run.stdout
