"""Load, instantiate, step, free and unload one FMU many times in this process.

Run as a script by test_load_cycles.py, so that a crash (a thread-local destructor or a static
running after dlclose would take the process down) shows up as that test's failure with this
process's exit status and fault handler output, instead of ending the whole pytest session.

    python load_cycles.py FMU_FILE CYCLES WORK_DIR
"""

import pathlib
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def main() -> int:
    fmu_file, cycles, work = sys.argv[1], int(sys.argv[2]), pathlib.Path(sys.argv[3])
    md = read_model_description(fmu_file)
    shared_dir = extract(fmu_file, unzipdir=str(work / "shared"))
    step = float(md.defaultExperiment.stepSize)
    # The first input (the controller's theta_ref, the plant's tau) gets a changing value.
    first_input = next(v.valueReference for v in md.modelVariables if v.causality == "input")
    done = 0
    for k in range(cycles):
        # Every 50th cycle loads a freshly extracted copy, i.e. a library file at a new path.
        unzipdir = extract(fmu_file, unzipdir=str(work / f"fresh{k}")) if k % 50 == 0 else shared_dir
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName=f"cycle{k}")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        for i in range(5):
            fmu.setReal([first_input], [0.01 * i])
            fmu.doStep(currentCommunicationPoint=i * step, communicationStepSize=step)
        fmu.terminate()
        # fmpy 0.3.32: freeInstance calls fmi2FreeInstance, then dlclose on the library handle.
        fmu.freeInstance()
        done += 1
    print(f"completed {done} cycles")
    return 0


if __name__ == "__main__":
    sys.exit(main())
