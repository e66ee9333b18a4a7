"""Running systems from Python: :func:`simulate` for a whole run and
:class:`System` for a loop of your own."""

from __future__ import annotations

import os
import warnings
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from .errors import ArgumentError

PathLike = Union[str, "os.PathLike[str]"]
Settings = Union[Mapping[str, Any], Iterable[str], None]


def _value_text(name: str, value: Any) -> str:
    """A value as ``dfc simulate --set`` takes it."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        # repr gives the shortest text that reads back to the same float.
        return repr(float(value))
    if isinstance(value, str):
        return value
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        # An FMI 3.0 array: nested lists, as `--set comp.A=[[1, 2], [3, 4]]`
        # takes them (a str element in double quotes).
        def item(v: Any) -> str:
            if isinstance(v, str):
                return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
            return _value_text(name, v)
        return "[" + ", ".join(item(v) for v in value) + "]"
    raise ArgumentError(
        f"set {name}: a value must be a number, a bool, a str or (for an array) a nested "
        f"list or numpy array, got {type(value).__name__}"
    )


def _sets(settings: Settings) -> List[str]:
    """``{"comp.var": value}`` or ``["comp.var=value"]`` as ``name=value`` texts."""
    if settings is None:
        return []
    if isinstance(settings, Mapping):
        out = []
        for name, value in settings.items():
            if not isinstance(name, str):
                raise ArgumentError(f"set: a name must be a str, got {name!r}")
            out.append(f"{name}={_value_text(name, value)}")
        return out
    if isinstance(settings, str):
        raise ArgumentError("set: give a dict {name: value} or a list of 'name=value' texts, not one str")
    out = []
    for s in settings:
        if not isinstance(s, str):
            raise ArgumentError(f"set: expected 'name=value' texts, got {s!r}")
        out.append(s)
    return out


def _inputs(inputs: Any):
    """A dict of arrays or a DataFrame, with a ``time`` column, as names and
    rows (time first)."""
    if inputs is None:
        return None, None
    columns = getattr(inputs, "columns", None)
    if columns is not None and hasattr(inputs, "to_numpy"):
        # A pandas DataFrame.
        names = [str(c) for c in columns]
        data = {n: inputs[c].to_numpy() for n, c in zip(names, columns)}
    elif isinstance(inputs, Mapping):
        names = [str(k) for k in inputs.keys()]
        data = {str(k): v for k, v in inputs.items()}
    else:
        raise ArgumentError(
            f"inputs: expected a dict of arrays or a DataFrame with a 'time' column, got {type(inputs).__name__}"
        )
    if "time" not in data:
        raise ArgumentError(f"inputs: no 'time' column (columns: {', '.join(names)})")
    try:
        time = np.asarray(data["time"], dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ArgumentError("inputs: 'time' must hold numbers") from None
    others = [n for n in names if n != "time"]
    cols = [time]
    for n in others:
        try:
            v = np.asarray(data[n], dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ArgumentError(f"inputs: column '{n}' must hold numbers") from None
        if v.shape != time.shape:
            raise ArgumentError(
                f"inputs: column '{n}' has {v.size} values, 'time' has {time.size}"
            )
        cols.append(v)
    return others, np.column_stack(cols)


def _record(record: Union[str, Sequence[str], None]) -> List[str]:
    if record is None:
        return []
    if isinstance(record, str):
        return [record]
    out = list(record)
    for r in out:
        if not isinstance(r, str):
            raise ArgumentError(f"record: expected variable names, got {r!r}")
    return out


class Result:
    """A finished (or interrupted) run: ``time``, one numpy array per
    recorded variable (``result["plant.q"]``), and what the run said."""

    def __init__(self, raw: Dict[str, Any]):
        data = raw["data"]
        #: Recorded variables, ``component.variable``, in column order.
        self.columns: List[str] = list(raw["columns"])
        #: The communication points recorded, seconds.
        self.time: np.ndarray = data[:, 0].copy()
        self._arrays: Dict[str, np.ndarray] = {}
        texts = raw["texts"]
        for k, name in enumerate(self.columns):
            if name in texts:
                self._arrays[name] = np.array(texts[name], dtype=object)
            else:
                self._arrays[name] = data[:, k + 1].copy()
        #: True when Ctrl-C stopped the run: the arrays hold the rows so far.
        self.interrupted: bool = bool(raw["interrupted"])
        #: Communication steps taken (None when interrupted).
        self.steps: Optional[int] = raw["steps"]
        #: The communication step used, seconds.
        self.step: Optional[float] = raw["step"]
        #: The component that asked to stop and when, if one did.
        self.terminated_by = raw["terminated_by"]
        #: The events the Model Exchange components handled, in time
        #: order: (component, time, kind), kind "time", "state" or "step".
        self.events: List[Tuple[str, float, str]] = [tuple(e) for e in raw.get("events", [])]
        #: Warnings the FMUs gave.
        self.warnings: List[str] = list(raw["warnings"])
        #: Notes for the user (SSP parameters that matched nothing, the
        #: step rule used).
        self.notes: List[str] = list(raw["notes"])

    def __getitem__(self, name: str) -> np.ndarray:
        """The values of one recorded variable."""
        try:
            return self._arrays[name]
        except KeyError:
            raise KeyError(f"'{name}' was not recorded (recorded: {', '.join(self.columns)})") from None

    def __contains__(self, name: str) -> bool:
        return name in self._arrays

    def __len__(self) -> int:
        return int(self.time.size)

    @property
    def arrays(self) -> Dict[str, np.ndarray]:
        """Every recorded variable by name (a new dict of the same arrays)."""
        return dict(self._arrays)

    def to_pandas(self):
        """A DataFrame with a ``time`` column and one column per recorded
        variable (needs pandas)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("Result.to_pandas needs pandas: pip install pandas") from None
        frame = {"time": self.time}
        frame.update(self._arrays)
        return pd.DataFrame(frame)

    def __repr__(self) -> str:
        state = ", interrupted" if self.interrupted else ""
        return f"<dfc.Result: {len(self)} rows x {len(self.columns)} variables{state}>"


def _interfaces(interface: Union[str, Dict[str, str], None]) -> List[str]:
    """``interface`` as the command line's ``--interface`` choices."""
    if interface is None:
        return []
    if isinstance(interface, str):
        return [interface]
    if isinstance(interface, dict):
        return [f"{component}={choice}" for component, choice in interface.items()]
    raise ArgumentError(f"interface: expected 'me', 'cs', 'se' or a dict of component to 'me'/'cs'/'se', got {interface!r}")


def simulate(
    path: PathLike,
    stop: Optional[float] = None,
    step: Optional[float] = None,
    set: Settings = None,
    inputs: Any = None,
    record: Union[str, Sequence[str], None] = None,
    mode: str = "gauss-seidel",
    *,
    start: Optional[float] = None,
    interval: Optional[float] = None,
    initial_inputs: str = "propagated",
    max_steps: Optional[int] = None,
    allow_non_finite: bool = False,
    interface: Union[str, Dict[str, str], None] = None,
    solver: str = "dopri5",
    tolerance: Optional[float] = None,
) -> Result:
    """Runs a system (``.ssp``, ``.ssd``) or one ``.fmu`` as ``dfc simulate``
    does and returns the recorded variables.

    ``set`` gives parameters, start values or constant system inputs before
    initialisation: ``{"plant.A[3,3]": -2.0}`` or ``["plant.A[3,3]=-2.0"]``.
    ``inputs`` drives system inputs (or unconnected component inputs) from
    a table: a dict of arrays or a DataFrame with a ``time`` column,
    interpolated linearly, a repeated time a jump, the first and last rows
    held outside the table. ``record`` names the variables to keep (default:
    every output). ``mode`` is ``"gauss-seidel"`` or ``"jacobi"``.

    ``interface`` chooses Model Exchange (``"me"``), Co-Simulation
    (``"cs"``) or FMI 3.0 Scheduled Execution (``"se"``, the command
    line's ``--scheduled``: the law's rate groups run as partitions
    activated at their ticks) for an FMU that provides several (in a
    system: every component that provides it), or per component:
    ``{"plant": "me"}``; an FMU that provides only Model Exchange takes
    it. Model Exchange components are
    integrated by ``solver`` (``"dopri5"``, or ``"rosenbrock23"`` for stiff
    models) at relative ``tolerance`` (default: the FMU's, else 1e-6);
    ``result.events`` lists the events they handled as (component, time,
    kind) tuples.

    The run steps with the GIL released. Ctrl-C stops it: the result then
    holds the rows so far and ``result.interrupted`` is true.

    Raises :class:`dfc.ArgumentError` for a bad argument and
    :class:`dfc.SimulationError` when the system cannot be opened or run,
    with the command line's messages.
    """
    names, rows = _inputs(inputs)
    kwargs: Dict[str, Any] = dict(
        stop=stop,
        step=step,
        start=start,
        interval=interval,
        sets=_sets(set),
        input_names=names,
        input_rows=rows,
        record=_record(record),
        mode=mode,
        initial_inputs=initial_inputs,
        allow_non_finite=allow_non_finite,
        interfaces=_interfaces(interface),
        solver=solver,
        tolerance=tolerance,
    )
    if max_steps is not None:
        kwargs["max_steps"] = max_steps
    raw = _native.simulate(os.fspath(path), **kwargs)
    result = Result(raw)
    if result.interrupted:
        last = result.time[-1] if len(result) else float("nan")
        warnings.warn(
            f"dfc.simulate: interrupted at t = {last}; the result holds the {len(result)} rows so far",
            RuntimeWarning,
            stacklevel=2,
        )
    return result


class System:
    """A system to drive by hand: ``set`` values, ``initialize``, ``step``,
    ``get``, ``terminate``; ``reset`` to run again.

    >>> s = dfc.System("CaseStudyStep.ssp", set={"pilot.eta_cmd.amplitude": 0.2})
    >>> s.initialize()
    >>> for _ in range(2000):
    ...     s.step(0.0005)
    >>> s.get("plant.q")
    """

    def __init__(self, path: PathLike, set: Settings = None, mode: str = "gauss-seidel"):
        self._native = _native.System(os.fspath(path), _sets(set), mode)

    @property
    def components(self) -> List[str]:
        """The components' names."""
        return self._native.components

    @property
    def inputs(self) -> List[str]:
        """The system inputs' names."""
        return self._native.inputs

    @property
    def outputs(self) -> List[str]:
        """Every component output, ``comp.var``."""
        return self._native.outputs

    @property
    def connections(self) -> List[tuple]:
        """The connections, ``(from, to)``."""
        return self._native.connections

    @property
    def time(self) -> float:
        """The current time, seconds."""
        return self._native.time

    def set(self, name: str, value: Any) -> None:
        """Sets a system input (at any time) or a variable (before
        :meth:`initialize` a start value of any type, after it a Real input
        or tunable parameter). An FMI 3.0 array takes a nested sequence or
        a numpy array of its shape; every element is checked before any is
        set."""
        self._native.set(name, value)

    def get(self, name: str) -> Any:
        """The value of ``comp.var`` now (after :meth:`initialize`); an FMI
        3.0 array as nested lists of its shape."""
        return self._native.get(name)

    def initialize(self, start: float = 0.0) -> None:
        """Initialises every FMU at ``start``."""
        self._native.initialize(start)

    def step(self, h: float, n: int = 1) -> None:
        """``n`` communication steps of ``h`` seconds (GIL released)."""
        self._native.step(h, n)

    def terminate(self) -> None:
        """Ends the run."""
        self._native.terminate()

    def reset(self) -> None:
        """Puts every FMU back as built, to run again from
        :meth:`initialize`."""
        self._native.reset()

    def __repr__(self) -> str:
        return repr(self._native)
