"""fmpy's simulate_ssp on our case-study systems, for the Rust integration tests.

    fmpy_ssp.py SSP STOP STEP CSV [closed]

Runs CaseStudy.ssp with the system input eta_cmd = 0.1 rad (thrust_cmd 0),
or with `closed` a system without inputs (CaseStudyDoublet.ssp), and writes
time and the plant's outputs as fmpy records them: each row's time is the
start of the step, its values those after the step.
"""

import sys

from fmpy.ssp.simulation import simulate_ssp


def main(ssp, stop, step, csv, closed=None):
    inputs = {} if closed else {"eta_cmd": lambda t: 0.1, "thrust_cmd": lambda t: 0.0}
    result = simulate_ssp(ssp, stop_time=float(stop), step_size=float(step), input=inputs)
    names = ["plant.u", "plant.w", "plant.q", "plant.theta"]
    with open(csv, "w") as f:
        f.write("time," + ",".join(names) + "\n")
        for row in result:
            f.write(",".join(repr(float(row[n])) for n in ["time"] + names) + "\n")


if __name__ == "__main__":
    main(*sys.argv[1:6])
