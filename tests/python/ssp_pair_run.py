"""Run an SSP (an .ssp, an .ssd or a directory) in libcosim (libcosimpy) with the step of the SSD's
OSP annotation, and write the samples of some Real variables to a JSON file.

Run as a script by test_ssp_handwritten.py, so that libcosim's log (written to this process's
stdout) is captured whole by the test.

    python ssp_pair_run.py SPEC_JSON RESULT_JSON

SPEC: {"path": ..., "steps": n, "variables": ["instance.variable", ...]}
RESULT: {"steps": [k], "times": [t_k], "values": {"instance.variable": [v(t_k)]}}, k = 1..n.
"""

from __future__ import annotations

import json
import pathlib
import sys


def main() -> int:
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    spec = json.loads(pathlib.Path(sys.argv[1]).read_text())
    log_output_level(CosimLogLevel.TRACE)
    execution = CosimExecution.from_ssp_file(ssp_path=spec["path"])
    observer = CosimObserver.create_time_series()
    if not execution.add_observer(observer):
        raise SystemExit("libcosim refused the observer")
    refs = {}
    for full in spec["variables"]:
        instance, variable = full.split(".", 1)
        index = execution.slave_index_from_instance_name(instance)
        if index is None or index < 0:
            raise SystemExit(f"libcosim has no instance {instance}")
        by_name = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
        refs[full] = (index, by_name[variable])
        if not observer.start_time_series(index, by_name[variable], CosimVariableType.REAL):
            raise SystemExit(f"libcosim cannot observe {full}")
    n = spec["steps"]
    if not execution.step(n):
        raise SystemExit(f"libcosim failed to step: {execution.status()}")
    result = {"values": {}}
    for full, (index, ref) in refs.items():
        times, steps, values = observer.time_series_real_samples(index, ref, 1, n)
        result["steps"] = [int(k) for k in steps]
        result["times"] = [t * 1e-9 for t in times]
        result["values"][full] = list(values)
    pathlib.Path(sys.argv[2]).write_text(json.dumps(result))
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
