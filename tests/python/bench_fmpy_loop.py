"""The Python peer of tests/benches/master.rs (case_study_10s): the F-4E
loop of target/fmu (Aircraft, ADC, MultirateController, DAC) driven by a
Python loop over fmpy's FMU2Slave, in the Gauss-Seidel order our master
uses, for 10 s at 0.5 ms (20 000 steps), the plant's states read at every
step as the master records them. Prints milliseconds per run (best of 3).

    .venv/bin/python tests/python/bench_fmpy_loop.py target/fmu
"""

import os
import shutil
import sys
import time

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def load(path, name):
    md = read_model_description(path)
    where = extract(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=where,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return fmu, vr, where


def run(folder):
    plant, pv, d1 = load(os.path.join(folder, "Aircraft.fmu"), "plant")
    adc, av, d2 = load(os.path.join(folder, "ADC.fmu"), "adc")
    ctrl, cv, d3 = load(os.path.join(folder, "MultirateController.fmu"), "controller")
    dac, dv, d4 = load(os.path.join(folder, "DAC.fmu"), "dac")
    fmus = [plant, adc, ctrl, dac]
    states = ["u", "w", "q", "theta"]
    p_out = [pv[s] for s in states]
    a_in = [av[s] for s in states]
    a_out = [av[s + "_out"] for s in states]
    c_in = [cv[s] for s in states] + [cv["eta_cmd"], cv["thrust_cmd"]]
    c_out = [cv["eta"], cv["thrust"]]
    d_in = [dv["eta"], dv["thrust"]]
    d_out = [dv["eta_out"], dv["thrust_out"]]
    p_in = [pv["eta"], pv["thrust"]]
    best = float("inf")
    for f in fmus:
        f.instantiate()
    for _ in range(3):
        for f in fmus:
            f.setupExperiment(startTime=0.0)
            f.enterInitializationMode()
            f.exitInitializationMode()
        h, steps = 0.0005, 20_000
        start = time.perf_counter()
        for k in range(steps + 1):
            t = k * h
            cmd = 0.1 if t < 1.0 else 0.0
            x = plant.getReal(p_out)
            adc.setReal(a_in, x)
            a = adc.getReal(a_out)
            ctrl.setReal(c_in, a + [cmd, 0.0])
            c = ctrl.getReal(c_out)
            dac.setReal(d_in, c)
            d = dac.getReal(d_out)
            plant.setReal(p_in, d)
            row = [t] + x  # what the master records
            if k < steps:
                for f in fmus:
                    f.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        best = min(best, time.perf_counter() - start)
        for f in fmus:
            f.terminate()
            f.reset()
    # freeInstance also unloads the library, so it comes once, at the end.
    for f in fmus:
        f.freeInstance()
    for d in (d1, d2, d3, d4):
        shutil.rmtree(d, ignore_errors=True)
    print(f"fmpy FMU2Slave loop, 10 s case study: {best * 1e3:.1f} ms per run")


if __name__ == "__main__":
    run(sys.argv[1])
