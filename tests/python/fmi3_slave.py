"""The FMI 3.0 twin of conftest's `Slave`: one co-simulation instance of an FMI 3.0 FMU driven
through fmpy's `FMU3Slave`, as fmpy's own simulate_fmu instantiates it (a NULL
`intermediateUpdate`, an empty array of required intermediate variables, a NULL
`instanceEnvironment` and a logger), with typed setters and getters by name and pre-built
ctypes buffers for the hot loops.

fmpy hands FMI 3.0 FMUs a NULL environment, so instances cannot be told apart by it as the FMI
2.0 `Slave` does; each instance keeps a logger closure of its own instead (FMI 3.0's logger is not
variadic, so it needs no native proxy).
"""

from __future__ import annotations

from ctypes import byref, c_bool, c_double

from fmpy.fmi3 import FMU3Slave, fmi3Float64, fmi3True, fmi3ValueReference

from conftest import STATUS_LABELS, variables


class Slave3:
    """One FMI 3.0 co-simulation instance; `log` collects (status label, category, message)."""

    def __init__(self, unzipdir: str, md, instance_name: str = "instance", logging_on: bool = False):
        self.md = md
        self.vars = variables(md)
        self.log: list[tuple[str, str, str]] = []
        self.time = 0.0
        self.start_time = 0.0
        self.step_count = 0
        self.fmu = FMU3Slave(
            guid=md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )

        def logger(_env, status, category, message):
            label = STATUS_LABELS[status] if 0 <= status < len(STATUS_LABELS) else str(status)
            self.log.append((label, (category or b"").decode(), (message or b"").decode()))

        # fmi3DoStep's out-arguments, built once for the hot loops.
        self._flags = (c_bool(), c_bool(), c_bool())
        self._last_time = c_double()
        self._out = (*(byref(f) for f in self._flags), byref(self._last_time))
        self.alive = False
        try:
            self.fmu.instantiate(loggingOn=logging_on, logMessage=logger)
        except Exception:
            self.fmu.freeLibrary()
            raise
        self.alive = True

    def vr(self, name: str) -> int:
        if name not in self.vars:
            raise KeyError(f"{self.md.modelName} has no variable {name!r}")
        return self.vars[name].valueReference

    def set(self, **values) -> None:
        """Set variables by name with the setter of their declared type."""
        for name, value in values.items():
            kind = self.vars[name].type
            vr = [self.vr(name)]
            if kind == "Float64":
                self.fmu.setFloat64(vr, [float(value)])
            elif kind == "Int32":
                self.fmu.setInt32(vr, [int(value)])
            elif kind == "Boolean":
                self.fmu.setBoolean(vr, [bool(value)])
            else:
                raise TypeError(f"variable {name!r} has unsupported type {kind!r}")

    def get(self, *names: str) -> list:
        out = []
        for name in names:
            kind = self.vars[name].type
            vr = [self.vr(name)]
            if kind == "Float64":
                out.append(self.fmu.getFloat64(vr)[0])
            elif kind == "Int32":
                out.append(self.fmu.getInt32(vr)[0])
            elif kind == "Boolean":
                out.append(bool(self.fmu.getBoolean(vr)[0]))
            else:
                raise TypeError(f"variable {name!r} has unsupported type {kind!r}")
        return out

    def enter_initialization(self, start_time: float = 0.0, stop_time: float | None = None) -> None:
        """fmi3EnterInitializationMode with the experiment's times."""
        self.fmu.enterInitializationMode(startTime=start_time, stopTime=stop_time)
        self.time = self.start_time = start_time
        self.step_count = 0

    def do_step(self, t: float, h: float) -> float:
        """fmi3DoStep from `t` by `h`; returns its `lastSuccessfulTime` (fmpy raises on an
        error status)."""
        self.fmu.fmi3DoStep(self.fmu.component, t, h, fmi3True, *self._out)
        return self._last_time.value

    def free(self) -> None:
        """Free the instance; fmpy's freeInstance then unloads the library (dlclose)."""
        if self.alive:
            self.alive = False
            self.fmu.freeInstance()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.free()
        return False


class RealPort3:
    """Pre-built ctypes buffers to get or set a fixed list of Float64 variables, the FMI 3.0
    twin of conftest's `RealPort` (with `nValues`)."""

    def __init__(self, slave: Slave3, *names: str):
        self.slave = slave
        self.n = len(names)
        self.vrs = (fmi3ValueReference * self.n)(*[slave.vr(n) for n in names])
        self.values = (fmi3Float64 * self.n)()

    def set(self, *values: float) -> None:
        self.values[:] = values
        self.slave.fmu.fmi3SetFloat64(self.slave.fmu.component, self.vrs, self.n, self.values, self.n)

    def get(self) -> list[float]:
        self.slave.fmu.fmi3GetFloat64(self.slave.fmu.component, self.vrs, self.n, self.values, self.n)
        return self.values[:]
