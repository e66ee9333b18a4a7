"""The smallest damping ratio of a multirate state-feedback loop's poles,
with numpy and scipy alone, for tests/sweep.rs (the `damping` metric).

    closed_loop_damping.py IN.json

IN holds the plant (a, b), the base period h, the law's groups
([multiple, gain H]) and each input's hold in frames. The loop is built
frame by frame over the program period (each group holds -H x from its
update frames, each input's converter samples the sum at its own frames),
with Phi and Psi from scipy's matrix exponential; its eigenvalues z map to
s = ln(z) / T over the period T, and the smallest -Re(s) / |s| is printed.
"""

import json
import sys

import numpy as np
from scipy.linalg import expm


def main(path):
    with open(path) as f:
        d = json.load(f)
    a = np.array(d["a"], dtype=float)
    b = np.array(d["b"], dtype=float)
    h = float(d["h"])
    n, m = b.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n] = a * h
    big[:n, n:] = b * h
    e = expm(big)
    phi, psi = e[:n, :n], e[:n, n:]
    groups = [(int(g[0]), np.array(g[1], dtype=float)) for g in d["groups"]]
    hold = [int(x) for x in d["hold"]]
    frames = int(np.lcm.reduce([g[0] for g in groups] + hold))
    x = np.eye(n)
    held = [np.zeros((m, n)) for _ in groups]
    dac = np.zeros((m, n))
    for f in range(frames):
        for i, (mult, gain) in enumerate(groups):
            if f % mult == 0:
                held[i] = -gain @ x
        u = sum(held)
        for i in range(m):
            if f % hold[i] == 0:
                dac[i] = u[i]
        x = phi @ x + psi @ dac
    z = np.linalg.eigvals(x)
    s = np.log(z.astype(complex)) / (frames * h)
    print(repr(float(min(-s.real / np.abs(s)))))


if __name__ == "__main__":
    main(sys.argv[1])
