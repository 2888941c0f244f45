"""Run one FMU in libcosim (libcosimpy) and write the recorded samples to a JSON file.

Run as a script by test_libcosim.py: libcosim writes its log (including every message of the FMI
Library it loads FMUs with, and the FMU's own logger messages) to this process's stdout, which the
test captures and inspects. The samples therefore go to a file, not to stdout.

    python cosim_run.py SPEC_JSON RESULT_JSON

SPEC: {"fmu": path, "step_ns": int, "phases": [{"steps": int, "inputs": {vr: value}}, ...],
       "record": vr}. The inputs of the first phase are initial values (set before
initialisation); those of later phases go through an override manipulator before that phase's
steps. All times are integer nanoseconds, as libcosim wants them.
"""

import json
import sys

from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave


def main() -> int:
    spec = json.load(open(sys.argv[1]))
    # Everything, down to trace: the test needs to see the FMI Library's and the FMU's messages.
    log_output_level(CosimLogLevel.TRACE)
    execution = CosimExecution.from_step_size(step_size=spec["step_ns"])
    slave = CosimLocalSlave(fmu_path=spec["fmu"], instance_name="unit")
    index = execution.add_local_slave(local_slave=slave)
    if index < 0:
        raise SystemExit("libcosim could not add the FMU")
    observer = CosimObserver.create_time_series()
    manipulator = CosimManipulator.create_override()
    if not (execution.add_observer(observer) and execution.add_manipulator(manipulator)):
        raise SystemExit("libcosim refused the observer or the manipulator")
    record = spec["record"]
    if not observer.start_time_series(index, record, CosimVariableType.REAL):
        raise SystemExit("libcosim cannot observe the recorded variable")
    phases = spec["phases"]
    for vr, value in phases[0]["inputs"].items():
        if not execution.real_initial_value(index, int(vr), float(value)):
            raise SystemExit(f"libcosim refused the initial value of reference {vr}")
    total = 0
    for i, phase in enumerate(phases):
        if i > 0:
            vrs = [int(vr) for vr in phase["inputs"]]
            values = [float(v) for v in phase["inputs"].values()]
            if not manipulator.slave_real_values(index, vrs, values):
                raise SystemExit("the override manipulator refused the inputs")
        if not execution.step(phase["steps"]):
            raise SystemExit(f"libcosim failed to step: {execution.status()}")
        total += phase["steps"]
    status = execution.status()
    # Samples of steps 1..total (from step 1, so that the libcosimpy helper, which trims its
    # arrays at zero step numbers, keeps all of them).
    times, steps, values = observer.time_series_real_samples(index, record, 1, total)
    json.dump({"current_time": status.current_time, "error_code": int(status.error_code),
               "times": list(times), "steps": list(steps), "values": list(values)},
              open(sys.argv[2], "w"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
