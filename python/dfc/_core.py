"""The sampled-data core: the same functions the ``dfc design`` commands
and the FMUs use, with numpy arrays in and out. Matrices may be given as
nested lists; complex results are complex128 arrays."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from . import _native

c2d = _native.c2d
w_model = _native.w_model
warp = _native.warp
unwarp = _native.unwarp
program_model = _native.program_model
closed_loop = _native.closed_loop
margins = _native.margins
pole_parameters = _native.pole_parameters
damping = _native.damping
sampling_policy = _native.sampling_policy
period_boundaries = _native.period_boundaries
place = _native.place
decouple = _native.decouple
eig = _native.eig


def w_prime_model(phi: Any, psi: Any, h: float, c: Any = None, d: Any = None):
    """The w'-plane model ``(A_w', B_w', C, D_w)`` of a discrete model:
    ``w_model`` scaled by ``2/h``."""
    return _native.w_model(phi, psi, h, c, d, True)


def _points(x: Any, inverse: bool) -> Any:
    arr = np.asarray(x, dtype=complex)
    out = _native.bilinear(arr.reshape(-1).tolist(), inverse)
    return complex(out[0]) if arr.ndim == 0 else out.reshape(arr.shape)


def z_to_w(z: Any) -> Any:
    """``w = (z - 1) / (z + 1)``, for one point or an array of them."""
    return _points(z, False)


def w_to_z(w: Any) -> Any:
    """``z = (1 + w) / (1 - w)``, for one point or an array of them."""
    return _points(w, True)


def root_locus(
    a: Any,
    b: Any,
    input: int,
    output: int,
    periods: Sequence[float],
    gains: Sequence[float],
    c: Any = None,
    d: Any = None,
) -> np.ndarray:
    """The two-parameter root locus of channel ``input -> output`` (from 0):
    the z poles of ``u = v - K y`` for each period and gain, a complex
    array of shape ``(len(periods), len(gains), states)``."""
    return _native.root_locus_z(a, b, input, output, periods, gains, c, d)


__all__ = [
    "c2d",
    "w_model",
    "w_prime_model",
    "z_to_w",
    "w_to_z",
    "warp",
    "unwarp",
    "program_model",
    "closed_loop",
    "margins",
    "pole_parameters",
    "damping",
    "sampling_policy",
    "period_boundaries",
    "root_locus",
    "place",
    "decouple",
    "eig",
]
