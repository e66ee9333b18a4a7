"""libcosim (OSP, through libcosimpy) running our FMUs, for the Rust tests.

    libcosim_run.py ssp SSP STEP_NS STOP CSV
        runs the SSP system with a fixed step of STEP_NS nanoseconds until
        STOP seconds and writes, after every step, the time (the step's end,
        libcosim's integer nanoseconds as seconds) and every Real output of
        every component as `component.variable` columns (repr floats).
    libcosim_run.py fmu FMU STEP_NS STOP CSV [VR=VALUE ...]
        the same for one FMU alone, with Real start values by value
        reference (the component is named after the model).

libcosim observes each output right after the step that ends at that time,
before the connections carry it on: the values a Jacobi master reads at
that communication point.
"""

import sys

from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave


def name(x):
    return x.decode() if isinstance(x, bytes) else x


def run(ex, step_ns, stop, csv):
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    columns = []
    for s in sorted(ex.slave_infos(), key=lambda s: s.index):
        for v in ex.slave_variables(s.index):
            if v.causality == CosimVariableCausality.OUTPUT.value and v.type == CosimVariableType.REAL.value:
                columns.append((s.index, v.reference, f"{name(s.name)}.{name(v.name)}"))
    steps = round(stop * 1e9 / step_ns)
    with open(csv, "w") as f:
        f.write("time," + ",".join(c[2] for c in columns) + "\n")
        for _ in range(steps):
            if not ex.step(1):
                raise SystemExit(f"libcosim step failed at {ex.status().current_time} ns")
            row = [repr(ex.status().current_time * 1e-9)]
            for (slave, ref, _) in columns:
                row.append(repr(float(obs.last_real_values(slave, [ref])[0])))
            f.write(",".join(row) + "\n")


def main(argv):
    log_output_level(CosimLogLevel.WARNING)
    kind, path, step_ns, stop, csv = argv[0], argv[1], int(argv[2]), float(argv[3]), argv[4]
    if kind == "ssp":
        ex = CosimExecution.from_ssp_file(path, step_size=step_ns)
    else:
        ex = CosimExecution.from_step_size(step_size=step_ns)
        model = path.rsplit("/", 1)[-1].rsplit(".", 1)[0]
        index = ex.add_local_slave(CosimLocalSlave(fmu_path=path, instance_name=model))
        for kv in argv[5:]:
            vr, value = kv.split("=")
            ex.real_initial_value(index, int(vr), float(value))
    run(ex, step_ns, stop, csv)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
