"""fmpy's view of the hand-written C fixture (Lag.fmu), for the Rust tests.

    fmpy_lag.py FMU CSV           validate, then simulate as Co-Simulation
                                  with signalIn = 1 and write time,signalOut
    fmpy_lag.py --ssp SSP         read and schema-validate a system file
    fmpy_lag.py --default FMU STOP CSV [NAME=VALUE ...]
                                  simulate as Co-Simulation with fmpy's own
                                  default step and output interval and the
                                  given start values; write time,signalOut
    fmpy_lag.py --validate FMU ...
                                  print "PATH N" per FMU: how many problems
                                  fmpy's validate_fmu finds (a description
                                  fmpy cannot read at all counts as 1)

fmpy's validation of the description must find no problem; the CS run
uses a 0.01 s step to 2 s. Both print 'ok' on success.
"""

import sys

from fmpy import simulate_fmu
from fmpy.validation import validate_fmu


def default(path, stop, csv, *sets):
    starts = {k: float(v) for k, v in (s.split("=") for s in sets)}
    result = simulate_fmu(path, fmi_type="CoSimulation", stop_time=float(stop),
                          start_values=starts, output=["signalOut"])
    with open(csv, "w") as f:
        f.write("time,signalOut\n")
        for row in result:
            f.write("%r,%r\n" % (float(row["time"]), float(row["signalOut"])))
    print("ok")


def fmu(path, csv):
    problems = validate_fmu(path)
    if problems:
        sys.exit("fmpy finds problems in %s:\n%s" % (path, "\n".join(problems)))
    result = simulate_fmu(path, fmi_type="CoSimulation", stop_time=2.0, step_size=0.01,
                          output_interval=0.01, start_values={"signalIn": 1.0},
                          output=["signalOut"])
    with open(csv, "w") as f:
        f.write("time,signalOut\n")
        for row in result:
            f.write("%r,%r\n" % (float(row["time"]), float(row["signalOut"])))
    print("ok")


def validate(*paths):
    for p in paths:
        try:
            n = len(validate_fmu(p))
        except Exception:  # noqa: BLE001 - an unreadable description is a problem too
            n = 1
        print("%s %d" % (p, n))


def ssp(path):
    from fmpy.ssp.ssd import read_ssd
    read_ssd(path, validate=True)
    print("ok")


if __name__ == "__main__":
    if sys.argv[1] == "--ssp":
        ssp(sys.argv[2])
    elif sys.argv[1] == "--validate":
        validate(*sys.argv[2:])
    elif sys.argv[1] == "--default":
        default(*sys.argv[2:])
    else:
        fmu(sys.argv[1], sys.argv[2])
