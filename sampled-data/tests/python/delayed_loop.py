"""A multirate state-feedback loop with an extra transport delay on one
plant input, built frame by frame with numpy and scipy alone: the
independent reference for the delay margins (tests/margins.rs, and the
Python package's tests, which import `radius` from here).

    delayed_loop.py IN.json

IN holds the continuous plant (a, b), the base period h, the law's groups
(each [multiple, gain H (inputs x states), mixing]; u = v - sum of the
groups' held -H x), each input's hold (in frames), the input that is
delayed and a list of delays tau (s). Prints the spectral radius of the
program-period map for each tau, one per line.

The loop: every frame k (period h) each group whose multiple divides k
recomputes and holds -H x(k h); each input's converter samples the sum at
its own frames and holds it. Input j reaches the plant tau = m h + r
later (0 <= r < h): over frame k it is the value converted at frame
k - m - 1 for the first r seconds and the one converted at frame k - m
after, so with G(T) = (integral_0^T exp(A s) ds) b_j,

    x(k+1) = exp(A h) x(k) + Psi_others u_others(k)
             + G(h - r) u_j(k - m) + exp(A (h - r)) G(r) u_j(k - m - 1),

the integrals from one matrix exponential of [[A T, b T], [0, 0]]. The
state is x with the m + 1 previous values of u_j; the program period's
map acts on the basis of that state, and the loop is stable when its
spectral radius is below 1.
"""

import json
import sys

import numpy as np
from scipy.linalg import expm


def _integral(a, b, t):
    """(integral_0^t exp(A s) ds) b, and exp(A t)."""
    n, m = b.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n] = a * t
    big[:n, n:] = b * t
    e = expm(big)
    return e[:n, n:], e[:n, :n]


def radius(a, b, h, groups, hold, j, tau):
    """Spectral radius of the program-period map with input j delayed by tau."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    n, m_in = b.shape
    hold = list(hold) if hold else [1] * m_in
    frames = int(np.lcm.reduce([int(g[0]) for g in groups] + hold))
    m = int(np.floor(tau / h + 1e-12))
    r = tau - m * h
    if r < 0:
        r = 0.0
    others = b.copy()
    others[:, j] = 0.0
    psi_others, phi = _integral(a, others, h)
    bj = b[:, [j]]
    g_early, _ = _integral(a, bj, h - r)
    g_r, _ = _integral(a, bj, r)
    _, e_hmr = _integral(a, bj, h - r)
    g_late = e_hmr @ g_r
    line = m + 1
    dim = n + line
    # x and the delay line (line[i] = u_j(k - 1 - i)) as maps of the
    # period's starting state.
    x = np.zeros((n, dim))
    x[:, :n] = np.eye(n)
    delay = np.zeros((line, dim))
    delay[:, n:] = np.eye(line)
    held = [np.zeros((m_in, dim)) for _ in groups]
    dac = np.zeros((m_in, dim))
    for f in range(frames):
        for i, (mult, gain, _mixing) in enumerate(groups):
            if f % int(mult) == 0:
                held[i] = -np.asarray(gain, dtype=float) @ x
        u = sum(held)
        for i in range(m_in):
            if f % hold[i] == 0:
                dac[i] = u[i]
        now = dac[[j]]
        early = now if m == 0 else delay[[m - 1]]
        late = delay[[m]]
        x = phi @ x + psi_others @ dac + g_early @ early + g_late @ late
        delay = np.vstack([now, delay[:-1]])
    monodromy = np.vstack([x, delay])
    return float(np.abs(np.linalg.eigvals(monodromy)).max())


def main(path):
    with open(path) as f:
        d = json.load(f)
    groups = [(g[0], np.array(g[1], dtype=float), np.array(g[2], dtype=float)) for g in d["groups"]]
    for tau in d["taus"]:
        print(repr(radius(d["a"], d["b"], float(d["h"]), groups, d["hold"], int(d["input"]), float(tau))))


if __name__ == "__main__":
    main(sys.argv[1])
