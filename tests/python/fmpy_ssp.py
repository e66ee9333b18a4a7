"""fmpy's simulate_ssp on our CaseStudy.ssp, for the Rust integration test.

    fmpy_ssp.py SSP STOP STEP CSV

Runs with the system input eta_cmd = 0.1 rad (thrust_cmd 0) and writes
time and the plant's outputs as fmpy records them: each row's time is the
start of the step, its values those after the step.
"""

import sys

from fmpy.ssp.simulation import simulate_ssp


def main(ssp, stop, step, csv):
    result = simulate_ssp(ssp, stop_time=float(stop), step_size=float(step),
                          input={"eta_cmd": lambda t: 0.1, "thrust_cmd": lambda t: 0.0})
    names = ["plant.u", "plant.w", "plant.q", "plant.theta"]
    with open(csv, "w") as f:
        f.write("time," + ",".join(names) + "\n")
        for row in result:
            f.write(",".join(repr(float(row[n])) for n in ["time"] + names) + "\n")


if __name__ == "__main__":
    main(*sys.argv[1:5])
