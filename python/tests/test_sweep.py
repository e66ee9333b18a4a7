"""dfc.sweep: the local sweep equals the command line's; on a Dask
LocalCluster the same study gives the same rows bit for bit, each worker
opens the system once, and a worker killed mid-sweep loses nothing;
Parquet results; study errors raise StudyError with the CLI's message."""

import csv
import os

import numpy as np
import pytest
from conftest import FMU_DIR, dfc_cli

import dfc


def study_text(out, amplitudes, scales, stop=1.0):
    return f"""system = "{FMU_DIR / 'CaseStudyStep.ssp'}"
stop = {stop}
seed = 3
out = "{out}"

[design]
kind = "grid"

[[factors]]
name = "pilot.eta_cmd.amplitude"
values = {list(amplitudes)}

[[factors]]
scale = "plant.A[3,3]"
values = {list(scales)}

[[metrics]]
name = "q_peak"
kind = "peak"
variable = "plant.q"

[[metrics]]
name = "theta_rms"
kind = "rms"
variable = "plant.theta"

[[metrics]]
name = "blowup"
kind = "diverged"
variable = "plant.q"
limit = 5.0
"""


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def rows(path):
    with open(path, newline="") as f:
        return sorted((tuple(r) for r in list(csv.reader(f))[1:]), key=lambda r: int(r[0]))


def test_the_local_sweep_equals_the_command_lines(tmp_path):
    text = study_text("py", [0.05, 0.1, 0.2], [0.5, 1.0, -10.0])
    py = write(tmp_path, "py.toml", text)
    cli = write(tmp_path, "cli.toml", text.replace('out = "py"', 'out = "cli"'))
    code, _, err = dfc_cli("sweep", cli)
    assert code == 0, err
    r = dfc.sweep(py, workers=2)
    assert (r.cases, r.ok, r.diverged, r.failed) == (9, 6, 3, 0)
    assert rows(r.results) == rows(tmp_path / "cli" / "results.csv")
    a = r.arrays()
    assert a["case"].tolist() == list(range(9))
    assert a["status"].tolist().count("diverged") == 3
    # A diverged case reports NaN for what its unfinished run cannot tell.
    assert np.isnan(a["q_peak"][a["status"] == "diverged"]).all()
    assert "9 cases in the study, 9 in the results: 6 ran, 3 diverged, 0 failed." in r.summary
    assert all(os.path.exists(p) for p in r.plots) and r.plots
    import pandas as pd  # pinned in requirements.txt: missing is a failure

    frame = r.to_pandas()
    assert isinstance(frame, pd.DataFrame) and len(frame) == 9


def test_parquet_results_hold_the_csv_rows(tmp_path):
    import pandas as pd
    import pyarrow  # noqa: F401 - pinned in requirements.txt: missing is a failure

    p = write(tmp_path, "pq.toml", study_text("pq", [0.1, 0.2], [1.0]))
    r = dfc.sweep(p, parquet=True)
    back = pd.read_parquet(r.parquet)
    np.testing.assert_array_equal(back["q_peak"].to_numpy(), r.arrays()["q_peak"])
    assert back["status"].tolist() == ["ok", "ok"]


def test_study_errors_raise_with_the_command_lines_message(tmp_path):
    bad = write(tmp_path, "bad.toml", study_text("bad", [0.1], [1.0]).replace(
        'name = "pilot.eta_cmd.amplitude"', 'name = "pilot.eta_cmd.amplitud"'))
    code, _, err = dfc_cli("sweep", bad)
    assert code != 0
    with pytest.raises(dfc.StudyError) as e:
        dfc.sweep(bad)
    assert str(e.value) in err
    assert str(e.value).startswith(f"{bad}: line 10: factor 'pilot.eta_cmd.amplitud': --set pilot.eta_cmd.amplitud=0.1:")
    assert not (tmp_path / "bad" / "results.csv").exists()
    with pytest.raises(dfc.ArgumentError) as e:
        dfc.sweep(bad, workers=0)
    assert str(e.value) == "workers must be at least 1"


@pytest.fixture(scope="module")
def cluster():
    import distributed  # pinned in requirements.txt: missing is a failure

    c = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                 dashboard_address=None, silence_logs=40)
    client = distributed.Client(c)
    yield client
    client.close()
    c.close()


def test_dask_gives_the_local_rows_bit_for_bit_and_opens_the_system_once_per_worker(tmp_path, cluster):
    # 300 short runs.
    amps = [round(0.01 * k, 2) for k in range(1, 31)]
    scales = [0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 3.0, -0.5, -1.0, 0.25]
    local = write(tmp_path, "local.toml", study_text("local", amps, scales, stop=0.25))
    dask = write(tmp_path, "dask.toml", study_text("dask", amps, scales, stop=0.25))
    before = cluster.run(lambda: __import__("dfc")._native.sweep_runners_made())
    r_local = dfc.sweep(local)
    r_dask = dfc.sweep(dask, client=cluster, chunk_size=10)
    assert r_dask.cases == 300 and r_dask.ok + r_dask.diverged == 300
    assert rows(r_dask.results) == rows(r_local.results)
    after = cluster.run(lambda: __import__("dfc")._native.sweep_runners_made())
    # 30 chunks over two single-thread workers: one opened system each.
    made = {w: after[w] - before.get(w, 0) for w in after}
    assert sum(made.values()) <= 2 and all(v <= 1 for v in made.values()), made
    assert sum(made.values()) >= 1


def test_a_worker_killed_mid_sweep_loses_nothing(tmp_path, cluster):
    import signal

    import distributed

    amps = [round(0.01 * k, 2) for k in range(1, 41)]
    scales = [0.5, 1.0, 1.5, 2.0, 2.5]
    local = write(tmp_path, "ref.toml", study_text("ref", amps, scales, stop=0.5))
    dask = write(tmp_path, "kill.toml", study_text("kill", amps, scales, stop=0.5))
    r_local = dfc.sweep(local)
    # Kill one worker process (SIGKILL, as a machine lost) once the third
    # chunk is back; the nanny starts a new one and the scheduler reruns
    # the chunks the dead one held.
    pids = cluster.run(os.getpid)
    victim = pids[sorted(pids)[0]]
    seen = []
    real = distributed.as_completed

    class KillingAsCompleted(real):
        def __next__(self):
            f = super().__next__()
            seen.append(f)
            if len(seen) == 3:
                os.kill(victim, signal.SIGKILL)
            return f

    distributed.as_completed = KillingAsCompleted
    try:
        r_dask = dfc.sweep(dask, client=cluster, chunk_size=5)
    finally:
        distributed.as_completed = real
    assert len(seen) == 40
    assert victim not in cluster.run(os.getpid).values()
    assert r_dask.cases == 200
    assert rows(r_dask.results) == rows(r_local.results)
