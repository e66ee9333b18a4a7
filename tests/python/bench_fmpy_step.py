"""fmpy's raw ctypes doStep loop on Aircraft.fmu: the Python peer of
tests/benches/plant_step.rs. Prints nanoseconds per fmi2DoStep (best of 7).

    .venv/bin/python tests/python/bench_fmpy_step.py target/fmu/Aircraft.fmu
"""

import shutil
import sys
import time

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def main(path, n=200_000):
    md = read_model_description(path)
    where = extract(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=where, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    h = 0.0005
    best = float("inf")
    t = 0.0
    step = fmu.doStep
    for _ in range(7):
        start = time.perf_counter()
        for _ in range(n):
            step(t, h)
            t += h
        best = min(best, (time.perf_counter() - start) / n)
    fmu.terminate()
    fmu.freeInstance()
    shutil.rmtree(where, ignore_errors=True)
    print(f"fmpy FMU2Slave.doStep: {best * 1e9:.0f} ns per step")


if __name__ == "__main__":
    main(sys.argv[1])
