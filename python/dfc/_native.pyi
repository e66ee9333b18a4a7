"""Type stubs of the extension module (Rust, PyO3). The documented API is
the package's: dfc.simulate, dfc.System, dfc.sweep and the core
functions; these are what they call."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, PathLike[str]]
_Matrix = npt.ArrayLike
_Array = npt.NDArray[np.float64]
_Complex = npt.NDArray[np.complex128]

def simulate(
    path: _Path,
    stop: Optional[float] = None,
    step: Optional[float] = None,
    start: Optional[float] = None,
    interval: Optional[float] = None,
    sets: Sequence[str] = ...,
    input_names: Optional[Sequence[str]] = None,
    input_rows: Optional[_Matrix] = None,
    record: Sequence[str] = ...,
    mode: str = "gauss-seidel",
    initial_inputs: str = "propagated",
    max_steps: int = ...,
    allow_non_finite: bool = False,
    interfaces: Sequence[str] = ...,
    solver: str = "dopri5",
    tolerance: Optional[float] = None,
) -> Dict[str, Any]: ...

class System:
    def __init__(self, path: _Path, sets: Sequence[str] = ..., mode: str = "gauss-seidel") -> None: ...
    @property
    def components(self) -> List[str]: ...
    @property
    def inputs(self) -> List[str]: ...
    @property
    def outputs(self) -> List[str]: ...
    @property
    def connections(self) -> List[Tuple[str, str]]: ...
    @property
    def time(self) -> float: ...
    def set(self, name: str, value: Union[float, int, bool, str, Sequence[Any]]) -> None: ...
    def get(self, name: str) -> Union[float, int, bool, str, List[Any]]: ...
    def initialize(self, start: float = 0.0) -> None: ...
    def step(self, h: float, n: int = 1) -> None: ...
    def terminate(self) -> None: ...
    def reset(self) -> None: ...

def c2d(
    a: _Matrix, b: _Matrix, h: float, c: Optional[_Matrix] = None, d: Optional[_Matrix] = None
) -> Tuple[_Array, _Array, _Array, _Array]: ...
def w_model(
    phi: _Matrix,
    psi: _Matrix,
    h: float,
    c: Optional[_Matrix] = None,
    d: Optional[_Matrix] = None,
    prime: bool = False,
) -> Tuple[_Array, _Array, _Array, _Array]: ...
def bilinear(points: Sequence[complex], inverse: bool = False) -> _Complex: ...
def warp(omega: float, h: float, prime: bool = True) -> float: ...
def unwarp(nu: float, h: float, prime: bool = True) -> float: ...
def program_model(
    a: _Matrix,
    b: _Matrix,
    base_period: float,
    groups: Sequence[Tuple[int, Sequence[int]]],
    c: Optional[_Matrix] = None,
    d: Optional[_Matrix] = None,
) -> Dict[str, Any]: ...
def closed_loop(
    a: _Matrix,
    b: _Matrix,
    base_period: float,
    groups: Sequence[Tuple[int, _Matrix, _Matrix]],
    delay: int = 0,
    hold: Optional[Sequence[int]] = None,
) -> Dict[str, Any]: ...
def margins(
    a: _Matrix,
    b: _Matrix,
    base_period: float,
    groups: Sequence[Tuple[int, _Matrix, _Matrix]],
    input: int,
    delay: int = 0,
    hold: Optional[Sequence[int]] = None,
    omegas: Optional[Sequence[float]] = None,
) -> Dict[str, Any]: ...
def pole_parameters(z: complex) -> Dict[str, Optional[float]]: ...
def damping(s: complex) -> Tuple[float, float]: ...
def sampling_policy(
    a: _Matrix,
    b: _Matrix,
    qc: _Matrix,
    thresholds: npt.ArrayLike,
    resolution: float = 0.001,
    horizon: float = 2.0,
    base: Optional[float] = None,
) -> Dict[str, Any]: ...
def period_boundaries(
    a: _Matrix, min_radius: float = 0.45, max_angle: float = ...
) -> List[Dict[str, Any]]: ...
def root_locus_z(
    a: _Matrix,
    b: _Matrix,
    input: int,
    output: int,
    periods: npt.ArrayLike,
    gains: npt.ArrayLike,
    c: Optional[_Matrix] = None,
    d: Optional[_Matrix] = None,
) -> _Complex: ...
def place(a: _Matrix, b: _Matrix, poles: Sequence[complex]) -> _Array: ...
def decouple(
    a: _Matrix, b: _Matrix, c: _Matrix, poles: Sequence[Sequence[float]], d: Optional[_Matrix] = None
) -> Tuple[_Array, _Array, List[int]]: ...
def eig(m: _Matrix) -> _Complex: ...
def sweep_local(path: _Path, workers: Optional[int] = None, progress: bool = False) -> Dict[str, Any]: ...
def sweep_pending(path: _Path) -> List[int]: ...
def sweep_info(path: _Path) -> Dict[str, Any]: ...
def sweep_run_cases(path: _Path, text: str, indices: Sequence[int]) -> List[str]: ...
def sweep_append(path: _Path, lines: Sequence[str]) -> None: ...
def sweep_finish(path: _Path) -> Dict[str, Any]: ...
def sweep_runners_made() -> int: ...
