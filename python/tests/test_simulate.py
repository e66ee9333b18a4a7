"""dfc.simulate and dfc.System against fmpy, scipy and the dfc command
line, on the cases the Rust tests use; bad arguments with their messages."""

import os
import signal
import threading
import time

import numpy as np
import pytest
from conftest import F4E_A, F4E_B, dfc_cli
from scipy.linalg import expm

import dfc

# A 0.1 rad elevator doublet: +0.1 on [0.5, 1), -0.1 on [1, 1.5), a
# repeated time a jump.
DOUBLET = {
    "time": [0.0, 0.5, 0.5, 1.0, 1.0, 1.5, 1.5, 3.0],
    "eta": [0.0, 0.0, 0.1, 0.1, -0.1, -0.1, 0.0, 0.0],
    "thrust": [0.0] * 8,
}


def zoh(h):
    """scipy's exact zero-order hold of the F-4E."""
    n, m = F4E_B.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n] = F4E_A
    big[:n, n:] = F4E_B
    e = expm(big * h)
    return e[:n, :n], e[:n, n:]


@pytest.mark.parametrize("h", [0.0005, 0.0125])
def test_the_plant_equals_fmpy_and_the_exact_discrete_response(fmus, h):
    from fmpy import simulate_fmu

    fmu = str(fmus / "Aircraft.fmu")
    ours = dfc.simulate(fmu, stop=3.0, step=h, inputs=DOUBLET, record=["u", "w", "q", "theta"])
    rows = np.array(list(zip(*DOUBLET.values())), dtype=[(k, float) for k in DOUBLET])
    theirs = simulate_fmu(fmu, stop_time=3.0, step_size=h, output_interval=h, input=rows,
                          output=["u", "w", "q", "theta"])
    assert ours.columns == ["Aircraft.u", "Aircraft.w", "Aircraft.q", "Aircraft.theta"]
    assert len(ours) == len(theirs) == round(3.0 / h) + 1
    np.testing.assert_allclose(ours.time, theirs["time"], rtol=0, atol=1e-12)
    scale = max(np.abs(theirs[v]).max() for v in ["u", "w", "q", "theta"])
    assert scale > 0.1
    for v in ["u", "w", "q", "theta"]:
        assert np.abs(ours[f"Aircraft.{v}"] - theirs[v]).max() <= 1e-10 * scale, v
    # And the exact discrete response x(k+1) = Phi x(k) + Psi u(t_k).
    phi, psi = zoh(h)
    x = np.zeros(4)
    for k in range(len(ours)):
        got = np.array([ours[f"Aircraft.{v}"][k] for v in ["u", "w", "q", "theta"]])
        assert np.abs(got - x).max() <= 1e-10 * scale, k
        t = k * h
        eta = 0.1 if 0.5 <= t < 1.0 else (-0.1 if 1.0 <= t < 1.5 else 0.0)
        x = phi @ x + psi @ np.array([eta, 0.0])


def test_a_dataframe_and_a_dict_are_the_same_input_and_to_pandas_holds_the_run(fmus):
    import pandas as pd  # pinned in requirements.txt: missing is a failure

    fmu = str(fmus / "Aircraft.fmu")
    a = dfc.simulate(fmu, stop=3.0, step=0.0125, inputs=DOUBLET)
    b = dfc.simulate(fmu, stop=3.0, step=0.0125, inputs=pd.DataFrame(DOUBLET))
    assert a.columns == b.columns
    for c in a.columns:
        np.testing.assert_array_equal(a[c], b[c])
    frame = a.to_pandas()
    assert list(frame.columns) == ["time"] + a.columns
    np.testing.assert_array_equal(frame["Aircraft.q"].to_numpy(), a["Aircraft.q"])


def test_simulate_equals_the_command_line_run(tmp_path, step_ssp):
    csv = tmp_path / "cli.csv"
    code, _, err = dfc_cli("simulate", step_ssp, "--stop", "2", "--set",
                           "pilot.eta_cmd.amplitude=0.2", "--output", csv)
    assert code == 0, err
    import csv as csvmod

    with open(csv) as f:
        rows = list(csvmod.reader(f))
    head, body = rows[0], rows[1:]
    ours = dfc.simulate(step_ssp, stop=2.0, set={"pilot.eta_cmd.amplitude": 0.2})
    assert ["time"] + ours.columns == head
    for k, name in enumerate(head[1:], start=1):
        # The CLI writes the shortest text that reads back to the same
        # float: equal bit for bit.
        np.testing.assert_array_equal(ours[name], [float(r[k]) for r in body])


def test_a_system_stepped_by_hand_equals_simulate(step_ssp):
    whole = dfc.simulate(step_ssp, stop=1.0, set={"pilot.eta_cmd.amplitude": 0.2},
                         record=["plant.q", "plant.theta"])
    s = dfc.System(step_ssp, set={"pilot.eta_cmd.amplitude": 0.2})
    assert "plant" in s.components and "pilot" in s.components
    s.initialize()
    q = [s.get("plant.q")]
    for _ in range(2000):
        s.step(0.0005)
        q.append(s.get("plant.q"))
    assert s.time == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_array_equal(np.array(q), whole["plant.q"])
    s.terminate()
    # Reset runs the same system again, to the same numbers.
    s.reset()
    s.initialize()
    s.step(0.0005, 2000)
    assert s.get("plant.q") == whole["plant.q"][-1]


def test_system_inputs_and_typed_values(fmus):
    s = dfc.System(fmus / "CaseStudy.ssp")
    assert set(s.inputs) == {"eta_cmd", "thrust_cmd"}
    s.set("eta_cmd", 0.1)
    s.initialize()
    s.step(0.0005, 400)
    assert abs(s.get("plant.q")) > 1e-3
    with pytest.raises(dfc.ArgumentError) as e:
        s.set("plant.A[3,3]", "x")
    assert str(e.value) == "plant.A[3,3]: expected a number, got 'x'"
    with pytest.raises(dfc.ArgumentError) as e:
        dfc.System(fmus / "CaseStudy.ssp").get("plant.q")
    assert str(e.value) == "get plant.q: call initialize() first"
    with pytest.raises(dfc.ArgumentError) as e:
        s.step(-1.0)
    assert str(e.value) == "step: h must be a positive number of seconds, got -1"


def test_bad_arguments_raise_with_the_command_lines_messages(fmus, step_ssp):
    code, _, err = dfc_cli("simulate", step_ssp, "--stop", "1", "--set", "pilot.nope=1")
    assert code != 0
    with pytest.raises(dfc.ArgumentError) as e:
        dfc.simulate(step_ssp, stop=1.0, set={"pilot.nope": 1})
    assert str(e.value) in err
    assert str(e.value).startswith("--set pilot.nope=1: component 'pilot' has no variable 'nope'")
    # An argument error is a ValueError too, and every error a DfcError.
    assert isinstance(e.value, ValueError) and isinstance(e.value, dfc.DfcError)
    cases = [
        (dict(mode="sideways"), "mode: 'sideways' is not a mode (gauss-seidel, jacobi)"),
        (dict(set={"pilot.eta_cmd.amplitude": {1: 2}}),
         "set pilot.eta_cmd.amplitude: a value must be a number, a bool, a str or (for an array) "
         "a nested list or numpy array, got dict"),
        # A list is an array's value; a scalar refuses it as the CLI does.
        (dict(set={"plant.A[3,3]": [1]}),
         "--set plant.A[3,3]=[1]: '[1]' is not a number"),
        (dict(set="a=1"), "set: give a dict {name: value} or a list of 'name=value' texts, not one str"),
        (dict(inputs={"eta_cmd": [1.0]}), "inputs: no 'time' column (columns: eta_cmd)"),
        (dict(inputs={"time": [0.0, 1.0], "eta_cmd": [1.0]}),
         "inputs: column 'eta_cmd' has 1 values, 'time' has 2"),
        (dict(inputs={"time": [1.0, 0.0], "eta_cmd": [1.0, 2.0]}), None),
        (dict(inputs=[1, 2]), "inputs: expected a dict of arrays or a DataFrame with a 'time' column, got list"),
        (dict(record=["plant.nothing"]), None),
    ]
    for kwargs, want in cases:
        with pytest.raises(dfc.ArgumentError) as e:
            dfc.simulate(fmus / "CaseStudy.ssp", stop=0.1, **kwargs)
        if want is not None:
            assert str(e.value) == want, kwargs
    # Time going backwards in a table: the CLI's input-table message.
    with pytest.raises(dfc.ArgumentError) as e:
        dfc.simulate(fmus / "CaseStudy.ssp", stop=0.1,
                     inputs={"time": [1.0, 0.0], "eta_cmd": [1.0, 2.0]})
    assert str(e.value).startswith("inputs: ")
    with pytest.raises(dfc.SimulationError) as e:
        dfc.simulate(fmus / "nothing.ssp", stop=1.0)
    assert "nothing.ssp" in str(e.value)


def test_the_gil_is_released_while_a_run_steps(fmus):
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    try:
        t0 = time.perf_counter()
        dfc.simulate(fmus / "CaseStudyStep.ssp", stop=600.0, record=["plant.q"])
        t1 = time.perf_counter()
    finally:
        stop.set()
        t.join()
    inside = [x for x in ticks if t0 < x < t1]
    # Holding the GIL for the run would leave the other thread no tick
    # inside it (at most the one it began before the call). The margin:
    # 1.2 million steps of the five FMUs take 0.7 s or more on this
    # machine, so a thread ticking every millisecond (sleep's floor) gets
    # hundreds of ticks in, over a hundred times the five asked for.
    assert len(inside) >= 5, (len(inside), t1 - t0)


def test_ctrl_c_stops_a_long_run_with_the_rows_so_far(fmus):
    # The margin: the signal comes 0.3 s in, and the run (8 * 10^7 steps
    # of the five FMUs) takes a minute or more here, two hundred times longer; if
    # the signal came before the run's loop began, it would still be seen
    # at the loop's first look, 0.1 s in.
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.warns(RuntimeWarning, match="interrupted at t = "):
        r = dfc.simulate(fmus / "CaseStudyStep.ssp", stop=4e4, record=["plant.q"])
    timer.cancel()
    assert r.interrupted
    assert 0 < len(r) < 4e4 / 0.0005
    assert r.time[-1] > 0 and np.all(np.diff(r.time) > 0)
    assert r.steps is None


@pytest.mark.parametrize("name", ["Aircraft.fmu", "CaseStudyDoublet.ssp"])
def test_an_fmi3_fmu_and_system_give_the_fmi2_numbers_bit_for_bit(fmus, name):
    """The FMI 3.0 archives of target/fmu/fmi3 through the same call: the
    same columns and every value the same double as the FMI 2.0 twin's."""
    kwargs = dict(stop=2.0)
    if name.endswith(".fmu"):
        kwargs.update(inputs=DOUBLET, record=["u", "w", "q", "theta"])
    two = dfc.simulate(str(fmus / name), **kwargs)
    three = dfc.simulate(str(fmus / "fmi3" / name), **kwargs)
    assert two.columns == three.columns
    assert len(two) == len(three) > 100
    for c in two.columns:
        assert np.asarray(two[c]).tobytes() == np.asarray(three[c]).tobytes(), c
    assert any(np.abs(np.asarray(two[c])).max() > 0.01 for c in two.columns)


def test_the_clocked_and_scheduled_fmi3_system_give_the_fmi2_numbers(fmus):
    """The FMI 3.0 doublet system's converters and law are clocked (Event
    Mode at every tick); with interface="se" the law's rate groups run as
    Scheduled Execution partitions. Both are the FMI 2.0 run, bit for
    bit; a system without Scheduled Execution refuses "se"."""
    two = dfc.simulate(fmus / "CaseStudyDoublet.ssp", stop=2.0)
    for interface in (None, "se"):
        three = dfc.simulate(fmus / "fmi3" / "CaseStudyDoublet.ssp", stop=2.0, interface=interface)
        assert two.columns == three.columns
        for c in two.columns:
            assert np.asarray(two[c]).tobytes() == np.asarray(three[c]).tobytes(), (interface, c)
    with pytest.raises(dfc.ArgumentError, match="no component provides Scheduled Execution"):
        dfc.simulate(fmus / "CaseStudyDoublet.ssp", stop=0.1, interface="se")


def test_an_fmi3_array_is_set_and_read_as_nested_lists(fmus):
    """The Aircraft's A is one FMI 3.0 array: read as a 4 x 4 nested list
    equal to the FMI 2.0 twin's entries, set from a numpy array (through
    simulate's set and by hand) to the twin's numbers bit for bit."""
    three = dfc.System(fmus / "fmi3" / "Aircraft.fmu")
    three.initialize()
    a = three.get("A")
    two = dfc.System(fmus / "Aircraft.fmu")
    two.initialize()
    assert a == [[two.get(f"A[{i},{j}]") for j in range(1, 5)] for i in range(1, 5)]
    assert len(a) == 4 and all(len(row) == 4 for row in a)
    faster = np.array(a)
    faster[2, 2] *= 1.5
    kwargs = dict(stop=2.0, record=["q", "theta"])
    runs = [dfc.simulate(fmus / path, set={"A": faster, "eta": 0.01}, **kwargs)
            for path in ("Aircraft.fmu", "fmi3/Aircraft.fmu")]
    for c in runs[0].columns:
        assert np.asarray(runs[0][c]).tobytes() == np.asarray(runs[1][c]).tobytes(), c
    plain = dfc.simulate(fmus / "fmi3" / "Aircraft.fmu", set={"eta": 0.01}, **kwargs)
    q = "Aircraft.q"
    assert np.asarray(plain[q]).tobytes() != np.asarray(runs[1][q]).tobytes()
    by_hand = dfc.System(fmus / "fmi3" / "Aircraft.fmu")
    by_hand.set("A", faster)
    by_hand.initialize()
    assert by_hand.get("A") == faster.tolist()
    with pytest.raises(dfc.ArgumentError) as e:
        dfc.System(fmus / "fmi3" / "Aircraft.fmu").set("A", [[1.0, 2.0]])
    assert str(e.value) == "Aircraft.A: expected a nested sequence of shape 4 x 4, got [[1.0, 2.0]]"


def test_model_exchange_reaches_the_same_runner_as_the_command_line(tmp_path, fmus):
    # The plant, which provides both interfaces, as Model Exchange: by
    # name, by component, and on the command line, all the same run; and
    # within 1e-8 of its Co-Simulation (exact) run at rtol 1e-10.
    fmu = fmus / "Aircraft.fmu"
    record = ["u", "w", "q", "theta"]
    cs = dfc.simulate(fmu, stop=3.0, step=0.01, inputs=DOUBLET, record=record)
    me = dfc.simulate(fmu, stop=3.0, step=0.01, inputs=DOUBLET, record=record, interface="me", tolerance=1e-10)
    by_component = dfc.simulate(fmu, stop=3.0, step=0.01, inputs=DOUBLET, record=record,
                                interface={"Aircraft": "me"}, tolerance=1e-10)
    assert me.events == [] and me.terminated_by is None
    scale = max(np.abs(cs[f"Aircraft.{v}"]).max() for v in record)
    for v in record:
        name = f"Aircraft.{v}"
        assert np.array_equal(me[name], by_component[name]), v
        assert np.abs(me[name] - cs[name]).max() <= 1e-8 * scale, v
    table = tmp_path / "doublet.csv"
    table.write_text("time,eta,thrust\n" + "".join(
        f"{t!r},{e!r},{f!r}\n" for t, e, f in zip(*DOUBLET.values())))
    out = tmp_path / "me.csv"
    code, _, err = dfc_cli("simulate", fmu, "--stop", "3", "--step", "0.01", "--input", table,
                           "--record", ",".join(record), "--interface", "me", "--tolerance", "1e-10",
                           "--output", out)
    assert code == 0, err
    cli = np.genfromtxt(out, delimiter=",", names=True)
    for v in record:
        assert np.array_equal(cli[f"Aircraft{v}"] if f"Aircraft{v}" in cli.dtype.names
                              else cli[f"Aircraft.{v}"], me[f"Aircraft.{v}"]), v
    for kwargs, want in [
        (dict(solver="euler"), "solver: 'euler' is not a solver (dopri5 or rosenbrock23)"),
        (dict(tolerance=0.0), "tolerance: 0: a relative tolerance must be in (0, 1)"),
        (dict(interface="sideways"),
         "--interface sideways: 'sideways' is not an interface (me, cs or se, or component=me|cs|se)"),
        (dict(interface=3), "interface: expected 'me', 'cs', 'se' or a dict of component to 'me'/'cs'/'se', got 3"),
    ]:
        with pytest.raises(dfc.ArgumentError) as e:
            dfc.simulate(fmu, stop=0.1, **kwargs)
        assert str(e.value) == want, kwargs
