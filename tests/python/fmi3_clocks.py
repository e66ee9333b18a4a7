"""fmpy's FMU3Slave driving the clocked C fixture (fixtures/clocks3) by
hand, as an importer that handles clocks must, for the tests.

    fmi3_clocks.py FMU STOP STEP U...

Validates the FMU (each problem printed as `problem TEXT`). Then runs it
in Event Mode: at each tick of the input clock `tick` (every 0.1 s from
0, which must fall on the step grid) it activates the clock, sets u to
the next of the values U (cycled), updates the discrete states and reads
the output clock `full`; between ticks it only steps. Prints a line per
communication point, fields separated by tabs: `row TIME SUM TICKS FULL
FULL_AT`, FULL 1 when `full` ticked there (numbers as Python's repr).

Then tries what the fixture must refuse, each on a fresh instance, and
prints `refused CASE MESSAGE` with the fixture's last log message:
`set_u_between_ticks`, `step_past_a_tick`, `clock_off_its_tick`,
`no_event_mode` (instantiation without event mode).
"""

import sys

from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

VR_TICK, VR_U, VR_SUM, VR_TICKS, VR_FULL, VR_FULL_AT = 1, 2, 3, 4, 5, 7
INTERVAL = 0.1

path, stop, step = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
inputs = [float(u) for u in sys.argv[4:]] or [0.0]
for p in validate_fmu(path):
    print("problem", " ".join(str(p).split()))
md = read_model_description(path)
unzipped = extract(path)
messages = []


def log(env, status, category, message):
    messages.append(message.decode())


def slave(event_mode=True):
    fmu = FMU3Slave(guid=md.instantiationToken, unzipDirectory=unzipped,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="clocks3")
    fmu.instantiate(eventModeUsed=event_mode, logMessage=log)
    fmu.enterInitializationMode(startTime=0.0)
    fmu.exitInitializationMode()
    return fmu


def is_tick(t):
    k = t / INTERVAL
    return abs(k - round(k)) < 1e-9


def event(fmu, t, k):
    """The calls of one event at time t (in Event Mode); the tick's index
    k goes up when t is a tick. Returns (k, full)."""
    if is_tick(t):
        fmu.setClock([VR_TICK], [True])
        fmu.setFloat64([VR_U], [inputs[k % len(inputs)]])
        k += 1
    while fmu.updateDiscreteStates()[0]:
        pass
    full = fmu.getClock([VR_FULL])[0]
    fmu.enterStepMode()
    return k, full


def row(fmu, t, full):
    s, at = fmu.getFloat64([VR_SUM, VR_FULL_AT])
    n = fmu.getInt32([VR_TICKS])[0]
    print("\t".join(["row", repr(t), repr(s), str(n), "1" if full else "0", repr(at)]))


fmu = slave()
n = round(stop / step)
k, full = event(fmu, 0.0, 0)
row(fmu, 0.0, full)
for i in range(n):
    t = i * step
    needed = fmu.doStep(t, step)[0]
    t = (i + 1) * step
    full = False
    if needed or is_tick(t):
        fmu.enterEventMode()
        k, full = event(fmu, t, k)
    row(fmu, t, full)
fmu.terminate()
fmu.freeInstance()


def refused(case, calls):
    messages.clear()
    try:
        calls()
    except Exception:
        print("\t".join(["refused", case, messages[-1] if messages else "-"]))
        return
    print("\t".join(["accepted", case]))


def set_u_between_ticks():
    fmu = slave()
    event(fmu, 0.0, 0)
    fmu.doStep(0.0, 0.05)
    fmu.setFloat64([VR_U], [1.0])


def step_past_a_tick():
    fmu = slave()
    event(fmu, 0.0, 0)
    fmu.doStep(0.0, 0.15)


def clock_off_its_tick():
    fmu = slave()
    event(fmu, 0.0, 0)
    fmu.doStep(0.0, 0.05)
    fmu.enterEventMode()
    fmu.setClock([VR_TICK], [True])


refused("set_u_between_ticks", set_u_between_ticks)
refused("step_past_a_tick", step_past_a_tick)
refused("clock_off_its_tick", clock_off_its_tick)
refused("no_event_mode", lambda: slave(event_mode=False))
