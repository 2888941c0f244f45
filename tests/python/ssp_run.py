"""Run an SSP of the closed loop (the archive `fsic_joint.ssp` or one of its SSDs) in libcosim
(libcosimpy) or ecos (ecospy), as the engine loads it from the file, and write the samples to a
JSON file.

Run as a script by test_ssp.py, so that the engine's log (both write to this process's stdout) is
captured whole by the test; the samples therefore go to a file.

    python ssp_run.py libcosim|ecos SPEC_JSON RESULT_JSON

SPEC: {"path": the .ssp, an .ssd or a directory, "steps": n, "parameter_set": name (ecos),
       "step": H in s (ecos; libcosim reads it from the SSD's OSP annotation)}
RESULT: {"steps": [k], "times": [t_k], "theta": [plant.theta(t_k)], "tau": [controller.tau(t_k)],
         "modes": {"controller.q_mode": int, "plant.model": int}, "theta0": plant.theta0,
         "tau_ext": plant.tau_ext after the last step, "current_time": t_n}, k = 1..n for libcosim, k = 0..n for ecos.
"""

from __future__ import annotations

import json
import pathlib
import sys

from engines_run import MODES, load_ecospy


def run_libcosim(spec: dict) -> dict:
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.TRACE)
    # No step given: libcosim takes the fixed-step algorithm of the SSD's OSP annotation.
    execution = CosimExecution.from_ssp_file(ssp_path=spec["path"])
    index, refs = {}, {}
    for name in ("controller", "plant"):
        index[name] = execution.slave_index_from_instance_name(name)
        if index[name] is None or index[name] < 0:
            raise SystemExit(f"libcosim has no instance {name}")
        refs[name] = {v.name.decode(): v.reference for v in execution.slave_variables(index[name])}
    observer = CosimObserver.create_time_series()
    if not execution.add_observer(observer):
        raise SystemExit("libcosim refused the observer")
    observed = [("plant", "theta", CosimVariableType.REAL), ("controller", "tau", CosimVariableType.REAL),
                ("plant", "theta0", CosimVariableType.REAL), ("plant", "tau_ext", CosimVariableType.REAL)]
    observed += [(name, variable, CosimVariableType.INTEGER) for name, variable in MODES]
    for name, variable, kind in observed:
        if not observer.start_time_series(index[name], refs[name][variable], kind):
            raise SystemExit(f"libcosim cannot observe {name}.{variable}")
    n = spec["steps"]
    if not execution.step(n):
        raise SystemExit(f"libcosim failed to step: {execution.status()}")
    times, steps, theta = observer.time_series_real_samples(index["plant"], refs["plant"]["theta"], 1, n)
    tau_times, tau_steps, tau = observer.time_series_real_samples(index["controller"], refs["controller"]["tau"], 1, n)
    if list(tau_steps) != list(steps) or list(tau_times) != list(times):
        raise SystemExit("libcosim sampled theta and tau at different steps")
    _, _, theta0 = observer.time_series_real_samples(index["plant"], refs["plant"]["theta0"], 1, 1)
    _, _, tau_ext = observer.time_series_real_samples(index["plant"], refs["plant"]["tau_ext"], n, 1)
    modes = {}
    for name, variable in MODES:
        _, _, values = observer.time_series_integer_samples(index[name], refs[name][variable], 1, 1)
        modes[f"{name}.{variable}"] = int(values[0])
    status = execution.status()
    return {"steps": [int(k) for k in steps], "times": [t * 1e-9 for t in times], "theta": list(theta),
            "tau": list(tau), "modes": modes, "theta0": float(theta0[0]),
            "tau_ext": float(tau_ext[0]), "error_code": int(status.error_code),
            "current_time": status.current_time * 1e-9}


def run_ecos(spec: dict) -> dict:
    ecospy = load_ecospy()
    ecospy.EcosLib.set_log_level("debug")
    sim = ecospy.EcosSimulation(ssp_path=spec["path"], step_size=spec["step"])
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
    if not sim.init(parameter_set=spec["parameter_set"]):
        raise SystemExit("ecos failed to initialise")
    sample(0, sim.get_time())
    modes = {f"{name}.{variable}": sim.get_integer(f"{name}::{variable}") for name, variable in MODES}
    theta0 = sim.get_real("plant::theta0")
    # Steps counted, not a stop time: ecos sums the step into its time, so step_until(10) would
    # run 10001 steps.
    sim.step(spec["steps"])
    current_time = sim.get_time()
    tau_ext = sim.get_real("plant::tau_ext")
    sim.terminate()
    sim.free()
    return {**rows, "modes": modes, "theta0": theta0, "tau_ext": tau_ext, "error_code": 0, "current_time": current_time}


def main() -> int:
    engine, spec_file, result_file = sys.argv[1:4]
    spec = json.loads(pathlib.Path(spec_file).read_text())
    result = {"libcosim": run_libcosim, "ecos": run_ecos}[engine](spec)
    pathlib.Path(result_file).write_text(json.dumps(result))
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
