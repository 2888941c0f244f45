"""500 load/instantiate/step/terminate/free/unload cycles of each FMU in one process run to the
end (fmpy unloads the library after every simulation, so an FMU that cannot be dlclosed and
reloaded crashes ordinary importer use)."""

import pathlib
import subprocess
import sys

import pytest

from conftest import CONTROLLER, PLANT, fmu_file

CYCLES = 500


@pytest.mark.parametrize("identifier", [CONTROLLER, PLANT])
def test_500_load_instantiate_step_free_unload_cycles_do_not_crash(identifier, tmp_path):
    script = pathlib.Path(__file__).with_name("load_cycles.py")
    run = subprocess.run(
        [sys.executable, "-X", "faulthandler", str(script), str(fmu_file(identifier)), str(CYCLES),
         str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, f"exit status {run.returncode}\n{run.stdout}\n{run.stderr}"
    assert f"completed {CYCLES} cycles" in run.stdout
