"""Our FMI 3.0 multirate law as fmpy's FMU3ScheduledExecution runs it,
for the tests.

    our_partitions.py FMU3 STEP STOP FRAME SEED TABLE [OTHER]

Validates the archive (`problem TEXT` per problem). Draws a value per
base frame (FRAME s) for every Float64 input (seeded, uniform in
[-0.2, 0.2]) and writes them to TABLE as an input table for `dfc
simulate --input` (each value held from a quarter frame before its
frame's tick to a quarter frame before the next; the table jumps there,
between communication points). Then runs the FMU as a scheduler would:
instantiate for Scheduled Execution, initialise, and at each
communication point of the grid of STEP s up to STOP s: at a base-frame
tick, set the frame's inputs and activate the partition of every clock
that ticks there (found by counting frames, from the clocks'
intervalDecimal), in priority order (a lower number first); then read
the outputs. Prints `row TIME OUTPUTS...` per point (repr), tab
separated.

Then tries what the FMU must refuse, each on a fresh instance, printing
`refused CASE MESSAGE` (the FMU's last log message) or `accepted CASE`,
and `unusable CASE MESSAGE` when the right call after the refusal fails:
`off_tick`, `slow_off_tick`, `unknown_clock`, `out_of_order`, `twice`,
`set_clock`; with OTHER (an FMI 3.0 FMU without Scheduled Execution),
`not_scheduled`: instantiating it for Scheduled Execution.
"""

import os
import random
import sys
import xml.etree.ElementTree as ET

import attempts
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3ScheduledExecution
from fmpy.validation import validate_fmu

path = sys.argv[1]
step, stop, frame = float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
seed, table = int(sys.argv[5]), sys.argv[6]
for p in validate_fmu(path):
    print("problem", " ".join(str(p).split()))
md = read_model_description(path)
unzipped = extract(path)
inputs = [v for v in md.modelVariables if v.causality == "input" and v.type == "Float64"]
outputs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Float64"]
timing = {e.get("name"): float(e.get("intervalDecimal"))
          for e in ET.parse(os.path.join(unzipped, "modelDescription.xml")).iter("Clock")}
clocks = sorted((v for v in md.modelVariables if v.type == "Clock"),
                key=lambda c: (c.priority if c.priority is not None else 1 << 32))
every = {c.name: round(timing[c.name] / frame) for c in clocks}
per_frame = round(frame / step)
frames = round(stop / frame) + 1
rng = random.Random(seed)
values = [[rng.uniform(-0.2, 0.2) for _ in inputs] for _ in range(frames)]
messages = []


def log(env, status, category, message):
    messages.append(message.decode())


with open(table, "w") as f:
    f.write(",".join(["time"] + [v.name for v in inputs]) + "\n")
    f.write(",".join([repr(0.0)] + [repr(x) for x in values[0]]) + "\n")
    for j in range(1, frames):
        t = j * frame - frame / 4
        f.write(",".join([repr(t)] + [repr(x) for x in values[j - 1]]) + "\n")
        f.write(",".join([repr(t)] + [repr(x) for x in values[j]]) + "\n")
    f.write(",".join([repr(stop + frame)] + [repr(x) for x in values[-1]]) + "\n")


def scheduler():
    fmu = FMU3ScheduledExecution(guid=md.instantiationToken, unzipDirectory=unzipped,
                                 modelIdentifier=md.scheduledExecution.modelIdentifier,
                                 instanceName="law")
    fmu.instantiate(logMessage=log)
    fmu.enterInitializationMode(startTime=0.0, stopTime=stop)
    fmu.exitInitializationMode()
    return fmu


fmu = scheduler()
n = round(stop / step)
for i in range(n + 1):
    t = i * step
    if i % per_frame == 0:
        j = i // per_frame
        fmu.setFloat64([v.valueReference for v in inputs], values[j])
        for c in clocks:
            if j % every[c.name] == 0:
                fmu.activateModelPartition(c.valueReference, t)
    row = fmu.getFloat64([v.valueReference for v in outputs])
    print("\t".join(["row", repr(t)] + [repr(x) for x in row]))
fmu.terminate()
fmu.freeInstance()

fast, slow = clocks[0], clocks[-1]
state = {}


def attempt(case, calls, then=None):
    attempts.attempt(messages, case, calls, then)


def fresh():
    state["fmu"] = scheduler()
    return state["fmu"]


def right_call():
    state["fmu"].activateModelPartition(fast.valueReference, frame)


attempt("off_tick", lambda: fresh().activateModelPartition(fast.valueReference, step), right_call)
attempt("slow_off_tick", lambda: fresh().activateModelPartition(slow.valueReference, frame),
        right_call)
attempt("unknown_clock", lambda: fresh().activateModelPartition(12345, 0.0), right_call)


def out_of_order():
    f = fresh()
    f.activateModelPartition(fast.valueReference, 2 * frame)
    f.activateModelPartition(fast.valueReference, frame)


def then_later():
    state["fmu"].activateModelPartition(fast.valueReference, 3 * frame)


attempt("out_of_order", out_of_order, then_later)


def twice():
    f = fresh()
    f.activateModelPartition(fast.valueReference, 0.0)
    f.activateModelPartition(fast.valueReference, 0.0)


attempt("twice", twice, right_call)
attempt("set_clock", lambda: fresh().setClock([fast.valueReference], [True]), right_call)

if len(sys.argv) > 7:
    other = sys.argv[7]
    md_other = read_model_description(other)
    dir_other = extract(other)

    def not_scheduled():
        fmu = FMU3ScheduledExecution(guid=md_other.instantiationToken, unzipDirectory=dir_other,
                                     modelIdentifier=md_other.coSimulation.modelIdentifier,
                                     instanceName="other")
        fmu.instantiate(logMessage=log)

    attempt("not_scheduled", not_scheduled)
