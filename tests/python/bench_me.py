"""Whole-process time of the plant's 10 s doublet as Model Exchange: `dfc
simulate --interface me` against fmpy's `simulate_fmu` with CVode, same
tolerance, same output grid, in one session.

    bench_me.py DFC AIRCRAFT_FMU [--runs N] [--tolerance T]

Each command runs N times as a whole process (interpreter start and
imports included for fmpy, as a user pays them); prints the medians and
their ratio as a Markdown table.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

FMPY = """
import sys
import numpy as np
from fmpy import simulate_fmu
rows = [(0.0, 0.0, 0.0), (0.5, 0.0, 0.0), (0.5, 0.1, 0.0), (1.0, 0.1, 0.0), (1.0, -0.1, 0.0),
        (1.5, -0.1, 0.0), (1.5, 0.0, 0.0), (10.0, 0.0, 0.0)]
signal = np.array(rows, dtype=[("time", np.float64), ("eta", np.float64), ("thrust", np.float64)])
result = simulate_fmu(sys.argv[1], fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=float(sys.argv[2]), stop_time=10.0, output_interval=0.01,
                      input=signal, output=["u", "w", "q", "theta"])
np.savetxt(sys.argv[3], np.column_stack([result[n] for n in result.dtype.names]), delimiter=",")
"""

TABLE = "time,eta,thrust\n0,0,0\n0.5,0,0\n0.5,0.1,0\n1,0.1,0\n1,-0.1,0\n1.5,-0.1,0\n1.5,0,0\n10,0,0\n"


def median_ms(cmd, runs):
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("dfc")
    p.add_argument("fmu")
    p.add_argument("--runs", type=int, default=10)
    p.add_argument("--tolerance", default="1e-6")
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as d:
        table = os.path.join(d, "doublet.csv")
        with open(table, "w") as f:
            f.write(TABLE)
        script = os.path.join(d, "fmpy_me.py")
        with open(script, "w") as f:
            f.write(FMPY)
        ours = [a.dfc, "simulate", a.fmu, "--interface", "me", "--tolerance", a.tolerance, "--stop", "10",
                "--step", "0.01", "--input", table, "--record", "u,w,q,theta", "--output",
                os.path.join(d, "dfc.csv")]
        theirs = [sys.executable, script, a.fmu, a.tolerance, os.path.join(d, "fmpy.csv")]
        # One untimed run each: the unpack cache and the page cache warm.
        for cmd in (ours, theirs):
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        t_ours = median_ms(ours, a.runs)
        t_theirs = median_ms(theirs, a.runs)
    print(f"| run (10 s doublet, rtol {a.tolerance}, rows every 10 ms) | median of {a.runs} | ratio |")
    print("|---|---:|---:|")
    print(f"| `dfc simulate Aircraft.fmu --interface me` (dopri5) | {t_ours:.1f} ms | 1.00 |")
    print(f"| fmpy `simulate_fmu(fmi_type='ModelExchange', solver='CVode')` | {t_theirs:.1f} ms | {t_theirs / t_ours:.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
