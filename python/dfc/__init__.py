"""dfc: digital flight control co-simulation from Python.

- :func:`simulate` runs an FMI 2.0 system (``.ssp``, ``.ssd``) or one
  ``.fmu`` and returns numpy arrays (``.to_pandas()`` with pandas);
  :class:`System` drives one by hand.
- :func:`sweep` runs a study file's cases on local threads or on a Dask
  cluster (``client=``).
- The sampled-data core: :func:`c2d`, :func:`w_model`,
  :func:`w_prime_model`, :func:`z_to_w`, :func:`w_to_z`, :func:`warp`,
  :func:`unwarp`, :func:`program_model`, :func:`closed_loop`, :func:`margins`,
  :func:`pole_parameters`, :func:`damping`, :func:`sampling_policy`,
  :func:`period_boundaries`, :func:`root_locus`, :func:`place`,
  :func:`decouple`, :func:`eig`.

Every error is a :class:`DfcError` carrying the command line's message.
"""

from . import _native
from ._core import *  # noqa: F401,F403
from ._core import __all__ as _core_all
from ._run import Result, System, simulate
from ._sweep import SweepResult, sweep
from .errors import ArgumentError, DfcError, NumericsError, SimulationError, StudyError

__version__ = _native.__version__

__all__ = [
    "simulate",
    "Result",
    "System",
    "sweep",
    "SweepResult",
    "DfcError",
    "ArgumentError",
    "SimulationError",
    "StudyError",
    "NumericsError",
    *_core_all,
]
