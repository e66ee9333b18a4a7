"""An FMI 3.0 FMU of many types driven by fmpy, for the importer's tests.

    fmi3_types.py FMU OUT STEP STEPS NAME=VALUE...

Validates the description (each problem printed as `problem TEXT`), then
with fmpy's FMU3Slave: instantiates, sets each NAME (a variable; VALUE
split at spaces for an array, in row-major order) with the setter of its
type, enters and leaves Initialization Mode, and writes to the CSV file
OUT the time and every output at the start and after each of STEPS steps
of STEP seconds. Columns are named `model.output`, an array's elements
`model.A[i,j]` (1-based, row-major); a number is written as Python's
repr of it as a float, an Int64 or UInt64 as its digits, a Boolean as
1.0 or 0.0, a Binary as lowercase hexadecimal, a String as it is.
"""

import csv
import itertools
import sys

from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

path, out, step, steps = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
for p in validate_fmu(path):
    print("problem", p)
md = read_model_description(path)
by_name = {v.name: v for v in md.modelVariables}


def shape(v):
    return [int(d.start) for d in v.dimensions]


def count(v):
    n = 1
    for d in shape(v):
        n *= d
    return n


def parse(v, text):
    if v.type in ("Float32", "Float64"):
        return float(text)
    if v.type == "Boolean":
        return text in ("true", "1")
    if v.type == "String":
        return text
    if v.type == "Binary":
        return bytes.fromhex(text)
    return int(text)


slave = FMU3Slave(guid=md.guid, unzipDirectory=extract(path),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fixture")
slave.instantiate()
for arg in sys.argv[5:]:
    name, text = arg.split("=", 1)
    v = by_name[name]
    items = text.split(" ") if v.dimensions else [text]
    values = [parse(v, t) for t in items]
    kind = "Int64" if v.type == "Enumeration" else v.type
    getattr(slave, "set" + kind)([v.valueReference], values)
slave.enterInitializationMode()
slave.exitInitializationMode()

outputs = [v for v in md.modelVariables if v.causality == "output"]
columns = ["time"]
for v in outputs:
    if v.dimensions:
        for index in itertools.product(*[range(1, n + 1) for n in shape(v)]):
            columns.append(f"{md.modelName}.{v.name}[{','.join(map(str, index))}]")
    else:
        columns.append(f"{md.modelName}.{v.name}")


def text(v, x):
    if v.type in ("Int64", "UInt64"):
        return str(x)
    if v.type == "Binary":
        return x.hex()
    if v.type == "String":
        return x
    if v.type == "Boolean":
        return "1.0" if x else "0.0"
    return repr(float(x))


def row(t):
    fields = [repr(t)]
    for v in outputs:
        kind = "Int64" if v.type == "Enumeration" else v.type
        values = getattr(slave, "get" + kind)([v.valueReference], nValues=count(v)) \
            if v.type not in ("String", "Binary") else getattr(slave, "get" + kind)([v.valueReference])
        fields.extend(text(v, x) for x in values)
    return fields


with open(out, "w", newline="") as f:
    w = csv.writer(f, lineterminator="\n")
    w.writerow(columns)
    t = 0.0
    w.writerow(row(t))
    for k in range(steps):
        slave.doStep(t, step)
        t = (k + 1) * step
        w.writerow(row(t))
slave.terminate()
slave.freeInstance()
