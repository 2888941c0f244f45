"""The controller-plant closed loop written with fmpy's FMU2Slave, step for step as the Rust
master runs it, so that the two can be compared to 1e-12.

Usage: closed_loop.py CONTROLLER_FMU PLANT_FMU ALGORITHM STEP STEPS Q_MODE MODEL
                      REF_AMPLITUDE REF_FREQUENCY EXT_AMPLITUDE EXT_FREQUENCY OUT_CSV

ALGORITHM is gauss-seidel (controller first) or jacobi; Q_MODE and MODEL are the values of the
Integer mode parameters (controller.q_mode 0..3, plant.model 0..1). The stimuli are theta_ref = A_r sin(2 pi f_r t) and
tau_ext = A_e sin(2 pi f_e t), evaluated with the same floating-point operations as the
harness (offset + amplitude * sin(2 pi f (t - start) + phase) with zero offset, start, phase).
The CSV has the header "time", then the recorded variables, written with repr().
"""

import math
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

RECORDS = [
    ("plant", "theta"),
    ("plant", "theta_link"),
    ("plant", "omega"),
    ("controller", "tau"),
    ("controller", "d_hat"),
    ("controller", "u_fb"),
    ("controller", "saturated"),
]


def sine(amplitude, frequency, t):
    return 0.0 + amplitude * math.sin(2.0 * math.pi * frequency * (t - 0.0) + 0.0)


class Unit:
    def __init__(self, path, name):
        self.md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.type = {v.name: v.type for v in self.md.modelVariables}
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=extract(path),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate()

    def get(self, name):
        vr = [self.vr[name]]
        kind = self.type[name]
        if kind == "Real":
            return self.slave.getReal(vr)[0]
        if kind == "Boolean":
            return self.slave.getBoolean(vr)[0]
        return self.slave.getInteger(vr)[0]

    def set_real(self, name, value):
        self.slave.setReal([self.vr[name]], [value])

    def set_integer(self, name, value):
        self.slave.setInteger([self.vr[name]], [value])


def main():
    (controller_fmu, plant_fmu, algorithm, step, steps, q_mode, model,
     ref_amplitude, ref_frequency, ext_amplitude, ext_frequency, out) = sys.argv[1:]
    step, steps = float(step), int(steps)
    ref = (float(ref_amplitude), float(ref_frequency))
    ext = (float(ext_amplitude), float(ext_frequency))
    units = {"controller": Unit(controller_fmu, "controller"), "plant": Unit(plant_fmu, "plant")}
    c, p = units["controller"], units["plant"]
    stop = 0.0 + steps * step
    # Connections in scenario order: controller.tau -> plant.tau, plant.theta -> controller.theta.
    connections = [(c, "tau", p, "tau"), (p, "theta", c, "theta")]

    for u in (c, p):
        u.slave.setupExperiment(startTime=0.0, stopTime=stop)
    c.set_integer("q_mode", int(q_mode))
    c.set_real("Ts", step)
    p.set_integer("model", int(model))
    for u in (c, p):
        u.slave.enterInitializationMode()
    c.set_real("theta_ref", sine(*ref, 0.0))
    p.set_real("tau_ext", sine(*ext, 0.0))
    last = [None] * len(connections)
    for _ in range(3):
        changed = False
        for i, (src, out_name, dst, in_name) in enumerate(connections):
            v = src.get(out_name)
            if last[i] != v:
                dst.set_real(in_name, v)
                last[i] = v
                changed = True
        if not changed:
            break
    for u in (c, p):
        u.slave.exitInitializationMode()

    with open(out, "w") as f:
        f.write(",".join('"%s"' % n for n in ["time"] + ["%s.%s" % r for r in RECORDS]) + "\n")

        def record(t):
            values = []
            for unit, name in RECORDS:
                v = units[unit].get(name)
                values.append(("1" if v else "0") if isinstance(v, bool) else repr(v))
            f.write(",".join([repr(t)] + values) + "\n")

        record(0.0)
        for k in range(steps):
            t = 0.0 + k * step
            if algorithm == "jacobi":
                values = [src.get(o) for src, o, _, _ in connections]
                for (_, _, dst, i), v in zip(connections, values):
                    dst.set_real(i, v)
                c.set_real("theta_ref", sine(*ref, t))
                c.slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
                p.set_real("tau_ext", sine(*ext, t))
                p.slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            else:
                p_theta = p.get("theta")
                c.set_real("theta", p_theta)
                c.set_real("theta_ref", sine(*ref, t))
                c.slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
                p.set_real("tau", c.get("tau"))
                p.set_real("tau_ext", sine(*ext, t))
                p.slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            record(0.0 + (k + 1) * step)
    for u in (c, p):
        u.slave.terminate()
        u.slave.freeInstance()


if __name__ == "__main__":
    main()
