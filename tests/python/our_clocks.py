"""One of our clocked FMI 3.0 FMUs (a converter or a law) driven by fmpy
in Event Mode, against its FMI 2.0 twin counting ticks, for the tests.

    our_clocks.py FMU2 FMU3 STEP STOP SEED

Validates the FMI 3.0 archive (`problem TEXT` per problem). Then runs
both on the same inputs, new random values on every Float64 input at
every communication point (seeded, uniform in [-0.2, 0.2]), on the grid
of STEP s to STOP s:

- the FMI 2.0 twin (FMU2Slave) as any FMI 2.0 master: set the inputs,
  read the outputs, step;
- the FMI 3.0 FMU (FMU3Slave, eventModeUsed) as an importer of clocks:
  at a communication point where clocks tick (found by counting steps,
  from each clock's intervalDecimal and shiftDecimal), enter Event Mode
  (after initialisation the FMU is in it), activate them, set the
  unclocked inputs and those clocked by a ticking clock, update the
  discrete states, read the outputs, enter Step Mode; elsewhere set the
  unclocked inputs only and read the outputs; then step.

Prints `rows N columns M ticks K` (K communication points with a tick),
then `differ NAME ROW V2 V3` for each output value whose bits differ (at
most 20 lines).

Then tries what the FMU must refuse, each on a fresh instance, printing
`refused CASE MESSAGE` with the FMU's last log message, or `accepted
CASE`; after each refusal it checks that the instance still takes the
right call (`unusable CASE MESSAGE` if not):
`clock_off_its_tick`, `step_past_a_tick`, `set_between_ticks`,
`unrun_tick`, `unknown_clock`, `no_event_mode`, and for an FMU with two
clocks ticking together at 0, `partial_frame`.
"""

import os
import random
import sys
import xml.etree.ElementTree as ET

import attempts
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

fmu2, fmu3 = sys.argv[1], sys.argv[2]
step, stop, seed = float(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
for p in validate_fmu(fmu3):
    print("problem", " ".join(str(p).split()))
md2, md3 = read_model_description(fmu2), read_model_description(fmu3)
dir2, dir3 = extract(fmu2), extract(fmu3)
clocks = [v for v in md3.modelVariables if v.type == "Clock"]
inputs = [v.name for v in md3.modelVariables if v.causality == "input" and v.type == "Float64"]
outputs = [v.name for v in md3.modelVariables if v.causality == "output" and v.type != "Clock"]
by3 = {v.name: v for v in md3.modelVariables}
by2 = {v.name: v for v in md2.modelVariables}
messages = []


def log(env, status, category, message):
    messages.append(message.decode())


def steps_of(x):
    return round(float(x or 0.0) / step)


# Each clock's interval and first tick, in steps (fmpy does not read a
# clock's intervalDecimal and shiftDecimal: they are read here).
timing = {e.get("name"): (e.get("intervalDecimal"), e.get("shiftDecimal"))
          for e in ET.parse(os.path.join(dir3, "modelDescription.xml")).iter("Clock")}
schedule = [(c, steps_of(timing[c.name][0]), steps_of(timing[c.name][1])) for c in clocks]


def due(i):
    return [c for c, n, first in schedule if i >= first and (i - first) % n == 0]


def clocks_of(name):
    return [c.name for c in (by3[name].clocks or [])]


def slave3(event_mode=True):
    fmu = FMU3Slave(guid=md3.instantiationToken, unzipDirectory=dir3,
                    modelIdentifier=md3.coSimulation.modelIdentifier, instanceName="v3")
    fmu.instantiate(eventModeUsed=event_mode, logMessage=log)
    fmu.enterInitializationMode(startTime=0.0, stopTime=stop)
    fmu.exitInitializationMode()
    return fmu


def set3(fmu, values, ticking):
    names = [n for n in inputs
             if not clocks_of(n) or any(c in ticking for c in clocks_of(n))]
    if names:
        fmu.setFloat64([by3[n].valueReference for n in names], [values[n] for n in names])


def read3(fmu):
    row = []
    for n in outputs:
        v = by3[n]
        if v.type == "Float64":
            row.append(fmu.getFloat64([v.valueReference])[0])
        else:
            row.append(fmu.getInt32([v.valueReference])[0])
    return row


def tick3(fmu, i, values, in_event):
    """Point i's calls before the step; returns the row read."""
    ticking = due(i)
    if ticking:
        if not in_event:
            fmu.enterEventMode()
        fmu.setClock([c.valueReference for c in ticking], [True] * len(ticking))
        set3(fmu, values, {c.name for c in ticking})
        while fmu.updateDiscreteStates()[0]:
            pass
        row = read3(fmu)
        fmu.enterStepMode()
        return row
    if in_event:
        fmu.enterStepMode()
    set3(fmu, values, set())
    return read3(fmu)


rng = random.Random(seed)
n = round(stop / step)
points = [{name: rng.uniform(-0.2, 0.2) for name in inputs} for _ in range(n + 1)]

f2 = FMU2Slave(guid=md2.guid, unzipDirectory=dir2,
               modelIdentifier=md2.coSimulation.modelIdentifier, instanceName="v2")
f2.instantiate()
f2.setupExperiment(startTime=0.0, stopTime=stop)
f2.enterInitializationMode()
f2.exitInitializationMode()
f3 = slave3()
rows2, rows3, ticks = [], [], 0
for i in range(n + 1):
    values = points[i]
    f2.setReal([by2[x].valueReference for x in inputs], [values[x] for x in inputs])
    row = []
    for name in outputs:
        v = by2[name]
        row.append(f2.getReal([v.valueReference])[0] if v.type == "Real"
                   else f2.getInteger([v.valueReference])[0])
    rows2.append(row)
    ticks += 1 if due(i) else 0
    rows3.append(tick3(f3, i, values, in_event=(i == 0)))
    if i < n:
        f2.doStep(i * step, step)
        f3.doStep(i * step, step)
print("rows", len(rows2), "columns", len(outputs), "ticks", ticks)
shown = 0
for k, (a, b) in enumerate(zip(rows2, rows3)):
    for name, x, y in zip(outputs, a, b):
        if repr(float(x)).encode() != repr(float(y)).encode() and shown < 20:
            print("differ", name, k, repr(x), repr(y))
            shown += 1


def attempt(case, calls, then=None):
    attempts.attempt(messages, case, calls, then)


zero = {name: 0.0 for name in inputs}
fastest = min(schedule, key=lambda s: s[1])
fastest_clock, interval = fastest[0], fastest[1]
state = {}


def fresh_past_start():
    """A fresh instance with point 0 handled, in Step Mode at t = 0."""
    fmu = slave3()
    tick3(fmu, 0, zero, in_event=True)
    state["fmu"] = fmu
    return fmu


def clock_off_its_tick():
    fmu = fresh_past_start()
    fmu.doStep(0.0, step)
    fmu.enterEventMode()
    fmu.setClock([fastest_clock.valueReference], [True])


def then_clock_off_its_tick():
    # Still in Event Mode at t = step, no clock active: leave it.
    state["fmu"].enterStepMode()
    state["fmu"].doStep(step, step)


def step_past_a_tick():
    fmu = fresh_past_start()
    fmu.doStep(0.0, (interval + 1) * step)


def then_step_past_a_tick():
    state["fmu"].doStep(0.0, step)


def set_between_ticks():
    fmu = fresh_past_start()
    fmu.doStep(0.0, step)
    clocked = [x for x in inputs if clocks_of(x)][0]
    fmu.setFloat64([by3[clocked].valueReference], [0.1])


def then_set_between_ticks():
    state["fmu"].doStep(step, step)


def unrun_tick():
    fmu = slave3()
    state["fmu"] = fmu
    fmu.enterStepMode()
    fmu.doStep(0.0, step)


def then_unrun_tick():
    fmu = state["fmu"]
    fmu.enterEventMode()
    fmu.setClock([c.valueReference for c in due(0)], [True] * len(due(0)))
    fmu.updateDiscreteStates()
    fmu.enterStepMode()
    fmu.doStep(0.0, step)


def unknown_clock():
    fmu = slave3()
    state["fmu"] = fmu
    fmu.setClock([12345], [True])


def then_unknown_clock():
    tick3(state["fmu"], 0, zero, in_event=True)


def no_event_mode():
    fmu = slave3(event_mode=False)
    fmu.setClock([fastest_clock.valueReference], [True])


attempt("clock_off_its_tick", clock_off_its_tick, then_clock_off_its_tick)
attempt("step_past_a_tick", step_past_a_tick, then_step_past_a_tick)
attempt("set_between_ticks", set_between_ticks, then_set_between_ticks)
attempt("unrun_tick", unrun_tick, then_unrun_tick)
attempt("unknown_clock", unknown_clock, then_unknown_clock)
attempt("no_event_mode", no_event_mode)
if len(due(0)) > 1:
    def partial_frame():
        fmu = slave3()
        state["fmu"] = fmu
        fmu.setClock([fastest_clock.valueReference], [True])
        fmu.updateDiscreteStates()

    def then_partial_frame():
        fmu = state["fmu"]
        fmu.setClock([c.valueReference for c in due(0)], [True] * len(due(0)))
        fmu.updateDiscreteStates()

    attempt("partial_frame", partial_frame, then_partial_frame)
