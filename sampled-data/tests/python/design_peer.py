"""scipy's side of sampled-data/tests/design.rs.

    design_peer.py covariance    exact open-loop covariance of the F-4E with
                                 Qc = 0.1 I through B (Van Loan), printed at
                                 t = 0.0125 and 0.05 s: one line per time,
                                 the four state variances
    design_peer.py place         scipy.signal.place_poles on the F-4E: the
                                 elevator alone to poles -3 +- 2j, -0.5, -0.6
                                 (unique gain, printed row by row), then both
                                 inputs to -4 +- 3j, -0.8, -1.1 (its default YT method; its
                                 closed-loop poles, re im ..., then its gain)
    design_peer.py factors H     the zero-order-hold discretisation of
                                 (s + 10) / (s (s^2 + 4 s + 25)) at period H
                                 (scipy.signal.cont2discrete): the gain, then
                                 'zeros' re im ..., then 'poles' re im ...
"""

import sys

import numpy as np
from scipy.linalg import expm
from scipy.signal import cont2discrete

A = np.array([[-0.068, -0.011, 0, -9.81], [0.023, -2.1, 375, 0],
              [0.011, -0.16, -2.2, 0], [0, 0, 1, 0]])
B = np.array([[-0.41, 1], [-77, -0.09], [-61, -0.11], [0, 0]])


def covariance():
    q = B @ (0.1 * np.eye(2)) @ B.T
    for t in (0.0125, 0.05):
        m = np.zeros((8, 8))
        m[:4, :4] = -A
        m[:4, 4:] = q
        m[4:, 4:] = A.T
        e = expm(m * t)
        phi = e[4:, 4:].T
        g = phi @ e[:4, 4:]
        print(" ".join(repr(float(v)) for v in np.diag(g)))


def factors(h):
    num, den, _ = cont2discrete(([1.0, 10.0], [1.0, 4.0, 25.0, 0.0]), h, method="zoh")
    num = np.trim_zeros(np.atleast_1d(np.squeeze(num)), "f")
    # cont2discrete leaves round-off where a coefficient is zero.
    num = num[np.argmax(np.abs(num) > 1e-12 * np.max(np.abs(num))):]
    den = np.atleast_1d(np.squeeze(den))
    print(repr(float(num[0] / den[0])))
    print("zeros " + " ".join("%r %r" % (float(z.real), float(z.imag)) for z in np.roots(num)))
    print("poles " + " ".join("%r %r" % (float(p.real), float(p.imag)) for p in np.roots(den)))


def place():
    from scipy.signal import place_poles
    r = place_poles(A, B[:, :1], [-3 + 2j, -3 - 2j, -0.5, -0.6])
    print(" ".join(repr(float(v)) for v in r.gain_matrix.ravel()))
    r = place_poles(A, B, [-4 + 3j, -4 - 3j, -0.8, -1.1])
    p = np.linalg.eigvals(A - B @ r.gain_matrix)
    print(" ".join("%r %r" % (float(z.real), float(z.imag)) for z in p))
    print(" ".join(repr(float(v)) for v in r.gain_matrix.ravel()))


if __name__ == "__main__":
    if sys.argv[1] == "covariance":
        covariance()
    elif sys.argv[1] == "place":
        place()
    else:
        factors(float(sys.argv[2]))
