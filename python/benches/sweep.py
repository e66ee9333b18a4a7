"""Sweep throughput, in one run: dfc's sweep (local threads, 1 and 2
workers; Dask LocalCluster, 2 workers of 1 thread) against fmpy's
parameter-variation pattern (a Dask task per case driving FMU2Slave from
a Python loop) on the same ten-second case-study cases, and the Dask
path's overhead per case.

    .venv/bin/python python/benches/sweep.py target/fmu [--cases N] [--fmpy-cases M]

Prints runs per second per core for each path and the ratios. Needs the
dfc package installed (cargo xtask test does it) and distributed.
"""

import argparse
import os
import shutil
import tempfile
import time

import dfc


def study(folder, out, amplitudes, scales, stop=10.0):
    return f"""system = "{os.path.join(folder, 'CaseStudyStep.ssp')}"
stop = {stop}
seed = 1
out = "{out}"

[design]
kind = "grid"

[[factors]]
name = "pilot.eta_cmd.amplitude"
values = {amplitudes}

[[factors]]
scale = "plant.A[3,3]"
values = {scales}

[[metrics]]
name = "q_peak"
kind = "peak"
variable = "plant.q"
"""


def grid(n):
    """n cases as amplitudes x scales (10 scales)."""
    scales = [0.8 + 0.04 * k for k in range(10)]
    amps = [round(0.01 * (k + 1), 4) for k in range(max(1, n // 10))]
    return amps, scales


# fmpy's pattern: each worker extracts every FMU once; each task
# instantiates, sets the case's parameters, steps the loop in Python at
# 0.5 ms for 10 s, reads the plant's q at every step, and frees.
_EXTRACTED = {}


def _fmpy_case(folder, amplitude, scale):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    names = ["Aircraft", "ADC", "MultirateController", "DAC", "PilotStep"]
    if folder not in _EXTRACTED:
        loaded = {}
        for n in names:
            path = os.path.join(folder, n + ".fmu")
            md = read_model_description(path)
            loaded[n] = (md, extract(path))
        _EXTRACTED[folder] = loaded
    loaded = _EXTRACTED[folder]
    fmus, vrs = {}, {}
    for n in names:
        md, where = loaded[n]
        f = FMU2Slave(guid=md.guid, unzipDirectory=where,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=n)
        f.instantiate()
        f.setupExperiment(startTime=0.0)
        fmus[n] = f
        vrs[n] = {v.name: v.valueReference for v in md.modelVariables}
        if n == "Aircraft":
            a33 = next(float(v.start) for v in md.modelVariables if v.name == "A[3,3]")
    plant, adc, ctrl, dac, pilot = (fmus[n] for n in names)
    pv, av, cv, dv, sv = (vrs[n] for n in names)
    plant.setReal([pv["A[3,3]"]], [a33 * scale])
    pilot.setReal([sv["eta_cmd.amplitude"]], [amplitude])
    for f in fmus.values():
        f.enterInitializationMode()
        f.exitInitializationMode()
    states = ["u", "w", "q", "theta"]
    p_out = [pv[s] for s in states]
    a_in = [av[s] for s in states]
    a_out = [av[s + "_out"] for s in states]
    c_in = [cv[s] for s in states] + [cv["eta_cmd"], cv["thrust_cmd"]]
    c_out = [cv["eta"], cv["thrust"]]
    d_in = [dv["eta"], dv["thrust"]]
    d_out = [dv["eta_out"], dv["thrust_out"]]
    p_in = [pv["eta"], pv["thrust"]]
    s_out = [sv["eta_cmd"], sv["thrust_cmd"]]
    h, steps = 0.0005, 20_000
    peak = 0.0
    for k in range(steps + 1):
        t = k * h
        cmd = pilot.getReal(s_out)
        x = plant.getReal(p_out)
        adc.setReal(a_in, x)
        a = adc.getReal(a_out)
        ctrl.setReal(c_in, a + cmd)
        c = ctrl.getReal(c_out)
        dac.setReal(d_in, c)
        d = dac.getReal(d_out)
        plant.setReal(p_in, d)
        peak = max(peak, abs(x[2]))
        if k < steps:
            for f in fmus.values():
                f.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    for f in fmus.values():
        f.terminate()
        f.freeInstance()
    return peak


def timed(f):
    t0 = time.perf_counter()
    r = f()
    return time.perf_counter() - t0, r


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("folder")
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--fmpy-cases", type=int, default=20)
    args = ap.parse_args()
    folder = os.path.abspath(args.folder)
    from distributed import Client, LocalCluster

    tmp = tempfile.mkdtemp(prefix="dfc-sweep-bench-")
    try:
        amps, scales = grid(args.cases)
        n = len(amps) * len(scales)

        def path(name):
            p = os.path.join(tmp, name + ".toml")
            with open(p, "w") as f:
                f.write(study(folder, os.path.join(tmp, name), amps, scales))
            return p

        # Warm up the page cache and the extension.
        dfc.sweep(path("warm"), workers=1)
        t1, _ = timed(lambda: dfc.sweep(path("local1"), workers=1))
        t2, _ = timed(lambda: dfc.sweep(path("local2"), workers=2))
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=40)
        client = Client(cluster)
        try:
            dfc.sweep(path("dask-warm"), client=client)  # workers import and open once
            td, _ = timed(lambda: dfc.sweep(path("dask"), client=client))
            # fmpy's pattern, same cases (the first fmpy_cases of the grid),
            # one Dask task per case.
            cases = [(a, s) for a in amps for s in scales][: args.fmpy_cases]
            client.gather(client.map(_fmpy_case, [folder], [0.05], [1.0], pure=False))  # warm
            tf, peaks = timed(lambda: client.gather(client.map(
                _fmpy_case, [folder] * len(cases), [a for a, _ in cases], [s for _, s in cases],
                pure=False)))
        finally:
            client.close()
            cluster.close()
        # The same cases' q peaks from the dfc sweep, to show the two
        # patterns compute the same thing.
        res = dfc.sweep(path("local1"), workers=1).rows()[: len(cases)]
        worst = max(abs(float(r["q_peak"]) - p) / p for r, p in zip(res, peaks))
        rate1 = n / t1
        rate2 = n / t2 / 2
        rated = n / td / 2
        ratef = len(cases) / tf / 2
        print(f"cases: {n} dfc, {len(cases)} fmpy; ten-second case-study runs (20 000 steps of 0.5 ms)")
        print(f"dfc local, 1 worker:          {rate1:8.2f} runs/s per core ({t1:.2f} s)")
        print(f"dfc local, 2 workers:         {rate2:8.2f} runs/s per core ({t2:.2f} s); scaling 1 -> 2: {t1 / t2:.2f}x")
        print(f"dfc on Dask, 2 workers:       {rated:8.2f} runs/s per core ({td:.2f} s)")
        print(f"fmpy FMU2Slave on Dask, 2 w.: {ratef:8.3f} runs/s per core ({tf:.2f} s)")
        print(f"dfc / fmpy per core (both on Dask): {rated / ratef:.0f}x")
        print(f"Dask overhead per case (vs local, 2 workers): {(td - t2) / n * 1e3:.2f} ms")
        print(f"q peak, dfc vs fmpy pattern, worst relative difference: {worst:.1e}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
