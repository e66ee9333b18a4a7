"""An FMI 3.0 FMU against its FMI 2.0 twin, through fmpy.

    fmi3_twins.py FMU2 FMU3 [ME]

Validates the FMI 3.0 archive (fmpy's validate_fmu: the FMI 3.0 schema and
rules), then simulates both archives with fmpy (FMU2Slave and FMU3Slave;
with ME, FMU2Model and FMU3Model under CVode) on the same inputs: the
case-study pilot's doublet on every Float64 input, amplitude 0.1 for the
first input, 0.2 for the second and so on (+a on [0.5, 1), -a on [1, 1.5),
0 elsewhere), over the description's step (0.01 s without one) for the
default experiment's stop time, at most 3 s. Every output and local
variable is recorded at every communication point (ME: every 0.01 s).

Prints a line per validation problem (`problem TEXT`) and per line
fmpy printed while simulating (but its warning that an input clock has
no signal), then `rows N
columns M nonzero K` (M the recorded variables but time, K of them not
zero throughout), then `differ NAME ROW V2
V3` for each recorded value whose bits differ between the twins (at most
20 such lines).
"""

import contextlib
import io
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu


def signal(md):
    names = [v.name for v in md.modelVariables
             if v.causality == "input" and v.type in ("Real", "Float64")]
    times = [0.0, 0.5, 0.5, 1.0, 1.0, 1.5, 1.5, 100.0]
    shape = [0.0, 0.0, 1.0, 1.0, -1.0, -1.0, 0.0, 0.0]
    if not names:
        return None
    rows = [tuple([t] + [0.1 * (k + 1) * s for k in range(len(names))]) for t, s in zip(times, shape)]
    return np.array(rows, dtype=[("time", np.float64)] + [(n, np.float64) for n in names])


def run(path, me):
    md = read_model_description(path)
    de = md.defaultExperiment
    step = float(de.stepSize) if de and de.stepSize else 0.01
    stop = min(3.0, float(de.stopTime) if de and de.stopTime else 3.0)
    output = [v.name for v in md.modelVariables if v.causality in ("output", "local")]
    kwargs = dict(stop_time=stop, output=output, input=signal(md))
    if me:
        kwargs.update(fmi_type="ModelExchange", solver="CVode", output_interval=0.01)
    else:
        kwargs.update(fmi_type="CoSimulation", step_size=step, output_interval=step)
    # fmpy's simulate_fmu warns that an input clock has no signal (it
    # takes clocks for inputs, and without event mode ignores them): those
    # warnings are dropped, any other is printed as a problem.
    clocks = {v.name for v in md.modelVariables if v.type == "Clock"}
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        result = simulate_fmu(path, **kwargs)
    for line in printed.getvalue().splitlines():
        words = line.split('"')
        if len(words) == 3 and words[0] == "Warning: missing input for variable " and words[1] in clocks:
            continue
        print("problem fmpy printed:", line)
    return result, output


def main(fmu2, fmu3, me):
    for p in validate_fmu(fmu3):
        print("problem", " ".join(str(p).split()))
    r2, names = run(fmu2, me)
    r3, names3 = run(fmu3, me)
    if names3 != names:
        print("problem the twins record different variables:", names, names3)
        return
    nonzero = sum(1 for n in names if np.any(np.asarray(r2[n], dtype=np.float64) != 0))
    print("rows", len(r2), "columns", len(names), "nonzero", nonzero)
    if len(r3) != len(r2):
        print("problem", len(r2), "rows against", len(r3))
        return
    shown = 0
    for name in ["time"] + names:
        for i, (a, b) in enumerate(zip(r2[name], r3[name])):
            if np.asarray(a).tobytes() != np.asarray(b).tobytes() and shown < 20:
                print("differ", name, i, repr(a), repr(b))
                shown += 1


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], len(sys.argv) > 3 and sys.argv[3] == "ME")
