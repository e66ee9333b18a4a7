"""The F-4E's zero-order-hold discretisation by scipy, as an independent
reference for the plant FMU's outputs.

    zoh_scipy.py H

Prints Phi (4x4) then Psi (4x2), row by row, space-separated repr floats on
one line each, from scipy.linalg.expm of [[A H, B H], [0, 0]] (A and B
written out here, independently of the Rust code).
"""

import sys

import numpy as np
from scipy.linalg import expm

A = np.array([[-0.068, -0.011, 0.0, -9.81],
              [0.023, -2.1, 375.0, 0.0],
              [0.011, -0.16, -2.2, 0.0],
              [0.0, 0.0, 1.0, 0.0]])
B = np.array([[-0.41, 1.0], [-77.0, -0.09], [-61.0, -0.11], [0.0, 0.0]])

h = float(sys.argv[1])
m = np.zeros((6, 6))
m[:4, :4] = A * h
m[:4, 4:] = B * h
e = expm(m)
print(" ".join(repr(float(v)) for v in e[:4, :4].ravel()))
print(" ".join(repr(float(v)) for v in e[:4, 4:].ravel()))
