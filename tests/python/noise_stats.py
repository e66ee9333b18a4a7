"""Independent statistics of the plant's process noise, for the Rust test.

    noise_stats.py CSV H

CSV holds the plant's states x(k) at t = k H, one row per step, driven by
white noise of intensity Qc = 0.5 through B_N = e_2 on the F-4E (A below,
written out independently of the Rust code). scipy computes Phi = expm(A H)
and Qd(H) by Van Loan's method; the increments w(k) = x(k+1) - Phi x(k)
should be independent N(0, Qd). Prints one line of JSON: the whitened
sample covariance's largest diagonal and off-diagonal deviations from the
identity, the largest lag-1 correlation of the whitened increments, the
smallest Kolmogorov-Smirnov p-value of their components against N(0, 1),
and the number of increments.
"""

import json
import sys

import numpy as np
from scipy.linalg import cholesky, expm, solve_triangular
from scipy.stats import kstest

A = np.array([[-0.068, -0.011, 0.0, -9.81],
              [0.023, -2.1, 375.0, 0.0],
              [0.011, -0.16, -2.2, 0.0],
              [0.0, 0.0, 1.0, 0.0]])
BN = np.array([[0.0], [1.0], [0.0], [0.0]])
QC = np.array([[0.5]])


def van_loan(h):
    n = A.shape[0]
    m = np.zeros((2 * n, 2 * n))
    m[:n, :n] = -A
    m[:n, n:] = BN @ QC @ BN.T
    m[n:, n:] = A.T
    e = expm(m * h)
    phi = e[n:, n:].T
    qd = phi @ e[:n, n:]
    return phi, (qd + qd.T) / 2


def main(csv, h):
    x = np.loadtxt(csv, delimiter=",", ndmin=2)
    phi, qd = van_loan(float(h))
    w = x[1:] - x[:-1] @ phi.T
    l = cholesky(qd, lower=True)
    z = solve_triangular(l, w.T, lower=True).T
    n = z.shape[0]
    s = z.T @ z / n
    diag = float(np.max(np.abs(np.diag(s) - 1.0)))
    off = float(np.max(np.abs(s - np.diag(np.diag(s)))))
    lag = float(np.max(np.abs((z[1:] * z[:-1]).mean(axis=0))))
    ks = float(min(kstest(z[:, i], "norm").pvalue for i in range(z.shape[1])))
    print(json.dumps({"diag": diag, "off": off, "lag1": lag, "ks_p": ks, "n": n}))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
