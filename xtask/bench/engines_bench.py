"""One timed run of the closed loop of the two FMUs in a Python-driven engine, for
`cargo xtask bench`:

    python engines_bench.py fmpy|libcosim|ecos SPEC_JSON

SPEC: {"controller": fmu path, "plant": fmu path, "step": H in s, "steps": n, "model": 0|1,
       "q_mode": 2}. Gauss-Seidel where the engine allows it: the fmpy loop makes the calls of
the harness (controller first, with the stimuli theta_ref = 0 and tau_ext = 0.5 sin(2 pi 0.4 t));
libcosim and ecos run their own fixed-step algorithm over the two connections, with the inputs
at their start values (neither has stimuli) and no observer or listener: they record nothing.

Prints one JSON line: {"cpu_s": CPU time of the stepping alone, "maxrss_kb": peak resident
memory of this process, "steps": n}.
"""

from __future__ import annotations

import ctypes
import json
import math
import pathlib
import resource
import sys
import time


def fmpy_loop(spec: dict) -> float:
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    slaves, refs = {}, {}
    for name in ("controller", "plant"):
        md = read_model_description(spec[name])
        refs[name] = {v.name: v.valueReference for v in md.modelVariables}
        slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(spec[name]),
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        slave.instantiate()
        slave.setupExperiment(startTime=0.0, stopTime=spec["steps"] * spec["step"])
        slaves[name] = slave
    c, p = slaves["controller"], slaves["plant"]
    rc, rp = refs["controller"], refs["plant"]
    c.setInteger([rc["q_mode"]], [spec["q_mode"]])
    c.setReal([rc["Ts"]], [spec["step"]])
    p.setInteger([rp["model"]], [spec["model"]])
    for s in (c, p):
        s.enterInitializationMode()
    c.setReal([rc["theta_ref"]], [0.0])
    p.setReal([rp["tau_ext"]], [0.0])
    c.setReal([rc["theta"]], p.getReal([rp["theta"]]))
    p.setReal([rp["tau"]], c.getReal([rc["tau"]]))
    for s in (c, p):
        s.exitInitializationMode()
    h, n = spec["step"], spec["steps"]
    c_theta, c_ref, c_tau = [rc["theta"]], [rc["theta_ref"]], [rc["tau"]]
    p_theta, p_tau, p_ext = [rp["theta"]], [rp["tau"]], [rp["tau_ext"]]
    w = 2.0 * math.pi * 0.4
    start = time.process_time()
    for k in range(n):
        t = k * h
        c.setReal(c_theta, p.getReal(p_theta))
        c.setReal(c_ref, [0.0])
        c.doStep(t, h)
        p.setReal(p_tau, c.getReal(c_tau))
        p.setReal(p_ext, [0.5 * math.sin(w * t)])
        p.doStep(t, h)
    cpu = time.process_time() - start
    for s in (c, p):
        s.terminate()
        s.freeInstance()
    return cpu


def libcosim_loop(spec: dict) -> float:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_step_size(step_size=round(spec["step"] * 1e9))
    index, refs = {}, {}
    for name in ("controller", "plant"):
        index[name] = execution.add_local_slave(CosimLocalSlave(fmu_path=spec[name], instance_name=name))
        refs[name] = {v.name.decode(): v.reference for v in execution.slave_variables(index[name])}
    for src, out, dst, inp in [("controller", "tau", "plant", "tau"), ("plant", "theta", "controller", "theta")]:
        if execution.connect_real_variables(index[src], refs[src][out], index[dst], refs[dst][inp]) != 0:
            raise SystemExit("libcosim refused a connection")
    execution.integer_initial_value(index["controller"], refs["controller"]["q_mode"], spec["q_mode"])
    execution.integer_initial_value(index["plant"], refs["plant"]["model"], spec["model"])
    # The first step initialises; it is not timed.
    if not execution.step(1):
        raise SystemExit("libcosim failed to step")
    start = time.process_time()
    if not execution.step(spec["steps"]):
        raise SystemExit("libcosim failed to step")
    return time.process_time() - start


def ecos_loop(spec: dict) -> float:
    tbb = pathlib.Path(sys.prefix) / "lib" / "libtbb.so.12"
    if tbb.is_file():
        ctypes.CDLL(str(tbb), mode=ctypes.RTLD_GLOBAL)
    import ecospy

    ecospy.EcosLib.set_log_level("warn")
    structure = ecospy.EcosSimulationStructure()
    for name in ("controller", "plant"):
        structure.add_model(name, spec[name])
    structure.make_real_connection("controller::tau", "plant::tau")
    structure.make_real_connection("plant::theta", "controller::theta")
    structure.add_parameter_set("start", {"controller::q_mode": spec["q_mode"], "plant::model": spec["model"]})
    sim = ecospy.EcosSimulation(structure=structure, step_size=spec["step"])
    if not sim.init(parameter_set="start"):
        raise SystemExit("ecos failed to initialise")
    sim.step(1)
    start = time.process_time()
    sim.step(spec["steps"])
    cpu = time.process_time() - start
    sim.terminate()
    sim.free()
    return cpu


def peak_kb() -> int:
    """VmHWM: the peak resident memory of this process image (ru_maxrss would include the
    resident size of the parent that started it)."""
    for line in pathlib.Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1])
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def main() -> int:
    engine, spec_file = sys.argv[1:3]
    spec = json.loads(pathlib.Path(spec_file).read_text())
    cpu = {"fmpy": fmpy_loop, "libcosim": libcosim_loop, "ecos": ecos_loop}[engine](spec)
    rss = peak_kb()
    print(json.dumps({"cpu_s": cpu, "maxrss_kb": rss, "steps": spec["steps"]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
