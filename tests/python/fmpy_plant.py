"""fmpy's view of our FMUs, for the Rust integration tests.

    fmpy_plant.py validate FMU...      prints each problem fmpy finds; exit 1 if any
    fmpy_plant.py simulate FMU H CSV   runs simulate_fmu with a 0.1 rad elevator
                                       doublet (+0.1 on [0.5, 1), -0.1 on [1, 1.5))
                                       at communication step H for 3 s and writes
                                       time,u,w,q,theta to CSV (repr floats)
"""

import sys

import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu


def validate(paths):
    bad = 0
    for p in paths:
        problems = validate_fmu(p)
        for problem in problems:
            print(f"{p}: {problem}")
        bad += len(problems)
    return 1 if bad else 0


def simulate(path, h, csv):
    rows = [(0.0, 0.0, 0.0), (0.5, 0.0, 0.0), (0.5, 0.1, 0.0), (1.0, 0.1, 0.0), (1.0, -0.1, 0.0),
            (1.5, -0.1, 0.0), (1.5, 0.0, 0.0), (3.0, 0.0, 0.0)]
    signal = np.array(rows, dtype=[("time", np.float64), ("eta", np.float64), ("thrust", np.float64)])
    result = simulate_fmu(path, stop_time=3.0, step_size=h, output_interval=h, input=signal,
                          output=["u", "w", "q", "theta"])
    with open(csv, "w") as f:
        f.write("time,u,w,q,theta\n")
        for r in result:
            f.write(",".join(repr(float(v)) for v in r) + "\n")
    return 0


if __name__ == "__main__":
    if sys.argv[1] == "validate":
        sys.exit(validate(sys.argv[2:]))
    sys.exit(simulate(sys.argv[2], float(sys.argv[3]), sys.argv[4]))
