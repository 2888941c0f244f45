"""The FMUs load and run in libcosim (libcosimpy 0.0.6, times in integer nanoseconds) without a
warning or an error from its FMI Library or from the FMU, and give the same outputs as fmpy.

libcosim logs to stdout; the run happens in a child process (cosim_run.py) whose output is
captured whole at trace level. The capture is checked to contain the FMI Library's and the FMU's
own messages, so that a silent capture cannot pass for a clean one. No warning is accepted: the
mode parameters are Integers with min/max, since libcosim ignores FMI 2.0 Enumeration variables
(with a warning). The closed loop of both FMUs under libcosim is in test_engines.py.
"""

import json
import pathlib
import re
import subprocess
import sys

import pytest

from conftest import CONTROLLER, PLANT, Slave, fmu_file

STEP_NS = 1_000_000
H = 1e-3
BAD_LEVEL = re.compile(r"\[(warning|error|fatal)\]")

CASES = {
    # name: (phases as (steps, {input: value}), recorded output, tolerance)
    PLANT: ([(500, {"tau": 0.3, "tau_ext": 0.1}), (700, {"tau": -0.4})], "theta", 1e-12),
    CONTROLLER: ([(500, {"theta_ref": 0.2, "theta": 0.0}), (700, {"theta": 0.05})], "tau", 1e-12),
}


def run_in_libcosim(fmu, md, phases, record, tmp_path):
    vr = {v.name: v.valueReference for v in md.modelVariables}
    spec = {
        "fmu": str(fmu),
        "step_ns": STEP_NS,
        "phases": [{"steps": n, "inputs": {str(vr[k]): v for k, v in inputs.items()}} for n, inputs in phases],
        "record": vr[record],
    }
    spec_file, result_file = tmp_path / "spec.json", tmp_path / "result.json"
    spec_file.write_text(json.dumps(spec))
    script = pathlib.Path(__file__).with_name("cosim_run.py")
    run = subprocess.run([sys.executable, str(script), str(spec_file), str(result_file)],
                         capture_output=True, text=True, timeout=300)
    log = run.stdout + run.stderr
    assert run.returncode == 0, f"libcosim run failed ({run.returncode}):\n{log}"
    return json.loads(result_file.read_text()), log


def run_in_fmpy(unzipdir, md, phases, record):
    with Slave(unzipdir, md, "fmpy") as s:
        s.initialize(**phases[0][1])
        out = []
        for i, (n, inputs) in enumerate(phases):
            if i > 0:
                s.set(**inputs)
            for _ in range(n):
                s.step(H)
                out.append(s.get(record)[0])
        return out


@pytest.mark.parametrize("identifier", [PLANT, CONTROLLER])
def test_libcosim_runs_without_warnings_and_matches_fmpy(identifier, tmp_path, request):
    unzipdir = request.getfixturevalue("plant_dir" if identifier == PLANT else "controller_dir")
    md = request.getfixturevalue("plant_md" if identifier == PLANT else "controller_md")
    phases, record, tolerance = CASES[identifier]
    total = sum(n for n, _ in phases)

    result, log = run_in_libcosim(fmu_file(identifier), md, phases, record, tmp_path)

    # The capture really holds libcosim's log: the FMI Library parsed the XML and the FMU's own
    # logger reached libcosim.
    assert "[FMI Library: FMILIB] Parsing finished successfully" in log, log[:2000]
    assert "fmi2Instantiate" in log and "category=logEvents" in log, log[:2000]
    assert not any(v.type == "Enumeration" for v in md.modelVariables), "libcosim ignores Enumerations"
    problems = [line for line in log.splitlines()
                if BAD_LEVEL.search(line) or "FMI status=warning" in line or "FMI status=error" in line]
    assert problems == [], "libcosim reported:\n" + "\n".join(problems)

    assert result["error_code"] == 0
    assert result["current_time"] == total * STEP_NS
    assert result["steps"] == list(range(1, total + 1))
    assert result["times"] == [k * STEP_NS for k in range(1, total + 1)]

    reference = run_in_fmpy(unzipdir, md, phases, record)
    worst = max(range(total), key=lambda k: abs(result["values"][k] - reference[k]))
    assert abs(result["values"][worst] - reference[worst]) <= tolerance, (
        f"{record} differs by {abs(result['values'][worst] - reference[worst]):.3e} at step {worst + 1}"
    )
    # The inputs did something: the recorded output moves, and changes after the override.
    assert max(result["values"]) - min(result["values"]) > 1e-3
