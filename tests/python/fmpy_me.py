"""fmpy's Model Exchange simulation of a plant FMU, for the Rust tests.

    fmpy_me.py FMU SOLVER STEP STOP CSV

runs simulate_fmu(fmi_type='ModelExchange') with SOLVER ('CVode', relative
tolerance 1e-10, or 'Euler' at STEP: fmpy's Euler takes one step per output
interval, so its output interval is STEP), the 0.1 rad elevator doublet (+0.1
on [0.5, 1), -0.1 on [1, 1.5)) until STOP, output every 0.01 s, and writes
time,u,w,q,theta to CSV (repr floats).
"""

import sys

import numpy as np
from fmpy import simulate_fmu


def main(path, solver, step, stop, csv):
    rows = [(0.0, 0.0, 0.0), (0.5, 0.0, 0.0), (0.5, 0.1, 0.0), (1.0, 0.1, 0.0), (1.0, -0.1, 0.0),
            (1.5, -0.1, 0.0), (1.5, 0.0, 0.0), (stop, 0.0, 0.0)]
    signal = np.array(rows, dtype=[("time", np.float64), ("eta", np.float64), ("thrust", np.float64)])
    result = simulate_fmu(path, fmi_type="ModelExchange", solver=solver, step_size=step,
                          relative_tolerance=1e-10, stop_time=stop,
                          output_interval=step if solver == "Euler" else 0.01,
                          input=signal, output=["u", "w", "q", "theta"])
    with open(csv, "w") as f:
        f.write("time,u,w,q,theta\n")
        for r in result:
            f.write(",".join(repr(float(v)) for v in r) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]))
