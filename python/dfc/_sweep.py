"""Sweeps from Python: :func:`sweep` runs a study file on local worker
threads, or as Dask tasks on a ``distributed.Client``'s workers.

Both paths run the same cases with the same Rust code, and every case is
a function of the study and its index alone, so the rows are the same bit
for bit. On Dask the cases go out in chunks; each worker process keeps its
opened system between chunks (each FMU unpacked once per process), and a
chunk lost with a dying worker is rerun by the scheduler. Finished rows
are appended to the study's results file as they come back, so an
interrupted study resumes where it stopped.
"""

from __future__ import annotations

import csv
import math
import os
import sys
from typing import Any, Dict, List, Optional

import numpy as np

from . import _native
from .errors import ArgumentError


def _run_chunk(path: str, text: str, indices: List[int]) -> List[str]:
    """A Dask task: runs cases ``indices`` in this worker process."""
    from dfc import _native as native  # imported in the worker

    return native.sweep_run_cases(path, text, indices)


class SweepResult:
    """What a sweep holds: counts, the results file, the summary and
    plots, and the rows as arrays or a DataFrame."""

    def __init__(self, report: Dict[str, Any], parquet: Optional[str] = None):
        #: Cases in the study.
        self.cases: int = report["cases"]
        #: Cases that ran to the stop time.
        self.ok: int = report["ok"]
        #: Cases a divergence metric stopped.
        self.diverged: int = report["diverged"]
        #: Cases that failed.
        self.failed: int = report["failed"]
        #: ``(error, count)`` for each distinct failure, most frequent first.
        self.failures: List[tuple] = list(report["failures"])
        #: The results file (CSV).
        self.results: str = os.fspath(report["results"])
        #: The summary file (markdown).
        self.summary_path: str = os.fspath(report["summary"])
        #: The summary's text.
        self.summary: str = report["text"]
        #: The SVG plots written.
        self.plots: List[str] = [os.fspath(p) for p in report["plots"]]
        #: The Parquet file, when one was asked for.
        self.parquet: Optional[str] = parquet

    def rows(self) -> List[Dict[str, str]]:
        """The results file's rows, as texts, in case order."""
        with open(self.results, newline="") as f:
            rows = list(csv.DictReader(f))
        rows.sort(key=lambda r: int(r["case"]))
        return rows

    def arrays(self) -> Dict[str, np.ndarray]:
        """One numpy array per column, in case order: numbers as float64
        (case and seed as uint64), status and error as str arrays, a
        factor that is not numeric as a str array."""
        rows = self.rows()
        out: Dict[str, np.ndarray] = {}
        if not rows:
            return out
        for name in rows[0].keys():
            texts = [r[name] for r in rows]
            if name in ("case", "seed"):
                out[name] = np.array([int(t) for t in texts], dtype=np.uint64)
                continue
            try:
                out[name] = np.array([float(t) for t in texts])
            except ValueError:
                out[name] = np.array(texts, dtype=str)
        return out

    def to_pandas(self):
        """The rows as a DataFrame (needs pandas)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("SweepResult.to_pandas needs pandas: pip install pandas") from None
        return pd.DataFrame(self.arrays())

    def __repr__(self) -> str:
        return (
            f"<dfc.SweepResult: {self.cases} cases, {self.ok} ran, "
            f"{self.diverged} diverged, {self.failed} failed>"
        )


def sweep(
    study: Any,
    client: Any = None,
    *,
    workers: Optional[int] = None,
    chunk_size: Optional[int] = None,
    progress: Optional[bool] = None,
    parquet: bool = False,
) -> SweepResult:
    """Runs the cases of a study file (see ``dfc sweep --help``) not yet in
    its results file, then writes the summary and plots.

    Without ``client``, on ``workers`` local threads (default: the study's,
    else one per core), the GIL released; Ctrl-C stops handing out cases
    and raises ``KeyboardInterrupt`` (the finished cases are kept). With a
    ``distributed.Client``, as Dask tasks of ``chunk_size`` cases (default:
    about four chunks per worker, at most 200 cases each).

    ``parquet=True`` also writes the results as ``results.parquet`` beside
    ``results.csv`` (needs pandas and pyarrow).
    """
    path = os.path.abspath(os.fspath(study))
    if progress is None:
        progress = sys.stderr.isatty()
    if client is None:
        report = _native.sweep_local(path, workers, progress)
    else:
        report = _sweep_dask(path, client, chunk_size)
    result = SweepResult(report)
    if parquet:
        out = os.path.join(os.path.dirname(result.results), "results.parquet")
        result.to_pandas().to_parquet(out)
        result.parquet = out
    return result


def _sweep_dask(path: str, client: Any, chunk_size: Optional[int]) -> Dict[str, Any]:
    try:
        from distributed import as_completed
    except ImportError:
        raise ImportError("dfc.sweep with a client needs Dask: pip install distributed") from None
    if chunk_size is not None and (not isinstance(chunk_size, int) or chunk_size < 1):
        raise ArgumentError(f"chunk_size must be a whole number of at least 1, got {chunk_size!r}")
    with open(path, encoding="utf-8") as f:
        text = f.read()
    # Checks every name against the system before any case runs.
    pending = _native.sweep_pending(path)
    if pending:
        n_workers = max(1, len(client.scheduler_info().get("workers", {})))
        size = chunk_size or max(1, min(200, math.ceil(len(pending) / (4 * n_workers))))
        chunks = [pending[i : i + size] for i in range(0, len(pending), size)]
        futures = client.map(
            _run_chunk,
            [path] * len(chunks),
            [text] * len(chunks),
            chunks,
            pure=False,
            retries=3,
        )
        try:
            for future in as_completed(futures):
                _native.sweep_append(path, future.result())
        except BaseException:
            client.cancel(futures)
            raise
    return _native.sweep_finish(path)
