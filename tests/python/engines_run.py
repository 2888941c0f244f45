"""Run the closed loop of the two FMUs in a third-party co-simulation engine, libcosim
(libcosimpy) or ecos (ecospy), through its programmatic API, and write the samples to a JSON file.

Run as a script by test_engines.py, so that the engine's log, which both write to this process's
stdout (libcosim through Boost.Log, with its FMI Library's messages and the FMUs' own; ecos through
spdlog), is captured whole by the test. The samples therefore go to a file, not to stdout.

    python engines_run.py libcosim|ecos SPEC_JSON RESULT_JSON

SPEC: {"controller": path, "plant": path, "step": H in s, "steps": n,
       "parameters": {"controller": {name: value}, "plant": {name: value}}}
Integers (ints in the JSON) and Reals (floats) are start values set through the engine: libcosim's
`integer_initial_value`/`real_initial_value`, entries of one ecos parameter set applied by
`init(parameter_set=...)`. The loop is controller.tau -> plant.tau, plant.theta -> controller.theta;
both engines run it as a Jacobi iteration (every instance steps on the outputs of the previous
communication point).

RESULT: {"steps": [k], "times": [t_k], "theta": [plant.theta(t_k)], "tau": [controller.tau(t_k)],
         "modes": {"controller.q_mode": int, "plant.model": int}} for k = 1..n; ecos adds k = 0,
the values after its initialisation. "modes" are the integer values read back from the running
FMUs, proof that the engine really set them.
"""

from __future__ import annotations

import ctypes
import json
import pathlib
import sys

CONNECTIONS = [("controller", "tau", "plant", "tau"), ("plant", "theta", "controller", "theta")]
MODES = [("controller", "q_mode"), ("plant", "model")]


def run_libcosim(spec: dict) -> dict:
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    # Everything down to trace, so that the test sees the FMI Library's and the FMUs' messages
    # and can tell a clean log from a silent one.
    log_output_level(CosimLogLevel.TRACE)
    step_ns = round(spec["step"] * 1e9)
    execution = CosimExecution.from_step_size(step_size=step_ns)
    index, refs = {}, {}
    for name in ("controller", "plant"):
        index[name] = execution.add_local_slave(CosimLocalSlave(fmu_path=spec[name], instance_name=name))
        if index[name] < 0:
            raise SystemExit(f"libcosim could not add {spec[name]}")
        refs[name] = {v.name.decode(): v.reference for v in execution.slave_variables(index[name])}
    for src, out, dst, inp in CONNECTIONS:
        if execution.connect_real_variables(index[src], refs[src][out], index[dst], refs[dst][inp]) != 0:
            raise SystemExit(f"libcosim refused the connection {src}.{out} -> {dst}.{inp}")
    for name, values in spec["parameters"].items():
        for variable, value in values.items():
            setter = execution.integer_initial_value if isinstance(value, int) else execution.real_initial_value
            if not setter(index[name], refs[name][variable], value):
                raise SystemExit(f"libcosim refused the initial value {name}.{variable} = {value}")
    observer = CosimObserver.create_time_series()
    if not execution.add_observer(observer):
        raise SystemExit("libcosim refused the observer")
    observed = [("plant", "theta", CosimVariableType.REAL), ("controller", "tau", CosimVariableType.REAL)]
    observed += [(name, variable, CosimVariableType.INTEGER) for name, variable in MODES]
    for name, variable, kind in observed:
        if not observer.start_time_series(index[name], refs[name][variable], kind):
            raise SystemExit(f"libcosim cannot observe {name}.{variable}")
    n = spec["steps"]
    if not execution.step(n):
        raise SystemExit(f"libcosim failed to step: {execution.status()}")
    # Samples of steps 1..n (the libcosimpy helper trims its arrays at zero step numbers, so the
    # initial sample of step 0 is not asked for).
    times, steps, theta = observer.time_series_real_samples(index["plant"], refs["plant"]["theta"], 1, n)
    tau_times, tau_steps, tau = observer.time_series_real_samples(index["controller"], refs["controller"]["tau"], 1, n)
    if list(tau_steps) != list(steps) or list(tau_times) != list(times):
        raise SystemExit("libcosim sampled theta and tau at different steps")
    modes = {}
    for name, variable in MODES:
        _, _, values = observer.time_series_integer_samples(index[name], refs[name][variable], 1, 1)
        modes[f"{name}.{variable}"] = int(values[0])
    status = execution.status()
    return {"steps": [int(k) for k in steps], "times": [t * 1e-9 for t in times], "theta": list(theta),
            "tau": list(tau), "modes": modes, "error_code": int(status.error_code),
            "current_time": status.current_time * 1e-9}


def load_ecospy():
    """ecospy's libecosc.so needs libtbb.so.12, which the tbb wheel puts into the environment's
    lib/ directory, outside the loader's search path: load it globally first."""
    tbb = pathlib.Path(sys.prefix) / "lib" / "libtbb.so.12"
    if tbb.is_file():
        ctypes.CDLL(str(tbb), mode=ctypes.RTLD_GLOBAL)
    import ecospy

    return ecospy


def run_ecos(spec: dict) -> dict:
    ecospy = load_ecospy()
    ecospy.EcosLib.set_log_level("debug")
    structure = ecospy.EcosSimulationStructure()
    for name in ("controller", "plant"):
        structure.add_model(name, spec[name])
    for src, out, dst, inp in CONNECTIONS:
        structure.make_real_connection(f"{src}::{out}", f"{dst}::{inp}")
    parameters = {f"{name}::{variable}": value
                  for name, values in spec["parameters"].items() for variable, value in values.items()}
    if not structure.add_parameter_set("start", parameters):
        raise SystemExit("ecos refused the parameter set")
    sim = ecospy.EcosSimulation(structure=structure, step_size=spec["step"])
    rows = {"steps": [], "times": [], "theta": [], "tau": []}

    def sample(k: int, t: float) -> None:
        rows["steps"].append(k)
        rows["times"].append(t)
        rows["theta"].append(sim.get_real("plant::theta"))
        rows["tau"].append(sim.get_real("controller::tau"))

    class Recorder(ecospy.SimulationListener):
        def post(self, info):
            sample(int(info.iterations), float(info.time))

    sim.add_listener("recorder", Recorder())
    if not sim.init(parameter_set="start"):
        raise SystemExit("ecos failed to initialise")
    sample(0, sim.get_time())
    modes = {f"{name}.{variable}": sim.get_integer(f"{name}::{variable}") for name, variable in MODES}
    # One call for all steps: ecos sums the step into its time (t_k is a running sum), so the
    # samples are compared by step index, not by time.
    sim.step(spec["steps"])
    current_time = sim.get_time()
    sim.terminate()
    sim.free()
    return {**rows, "modes": modes, "error_code": 0, "current_time": current_time}


def main() -> int:
    engine, spec_file, result_file = sys.argv[1:4]
    spec = json.loads(pathlib.Path(spec_file).read_text())
    result = {"libcosim": run_libcosim, "ecos": run_ecos}[engine](spec)
    pathlib.Path(result_file).write_text(json.dumps(result))
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
