"""An FMI 3.0 Co-Simulation FMU run by fmpy's simulate_fmu, for the
importer's event-mode tests.

    fmi3_events.py FMU OUT STOP STEP EVENT_MODE EARLY_RETURN [NAME=VALUE...]

Validates the FMU (each problem printed as `problem TEXT`), runs it with
fmpy's own Co-Simulation loop (use_event_mode and early_return_allowed as
given, `1` or `0`; start values as given), and writes to the CSV file
OUT the rows at the communication points (fmpy also records the instants
of events, which are left out), every output as `model.name`, numbers as
Python's repr of a float. Prints `events N` with the number of rows fmpy
recorded that are not communication points.
"""

import csv
import sys

from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

path, out, stop, step = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
event_mode, early = sys.argv[5] == "1", sys.argv[6] == "1"
starts = {}
for arg in sys.argv[7:]:
    name, value = arg.split("=", 1)
    starts[name] = float(value) if "." in value else int(value)
for p in validate_fmu(path):
    print("problem", p)
md = read_model_description(path)
outputs = [v.name for v in md.modelVariables if v.causality == "output"]
result = simulate_fmu(path, stop_time=stop, step_size=step, output_interval=step,
                      use_event_mode=event_mode, early_return_allowed=early,
                      start_values=starts, output=outputs)
grid, extra = [], 0
for row in result:
    k = row["time"] / step
    if abs(k - round(k)) < 1e-9:
        grid.append(row)
    else:
        extra += 1
# An event at a communication point is recorded before and after it:
# the last row of a time is what the point holds.
points = {}
for row in grid:
    points[round(row["time"] / step)] = row
with open(out, "w", newline="") as f:
    w = csv.writer(f, lineterminator="\n")
    w.writerow(["time"] + [f"{md.modelName}.{n}" for n in outputs])
    for k in sorted(points):
        row = points[k]
        w.writerow([repr(float(row["time"]))] + [repr(float(row[n])) for n in outputs])
print("events", extra)
