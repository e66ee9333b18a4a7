"""The scipy peer of `benches/core.rs`, and the ratio table.

Times scipy.signal.cont2discrete (zoh), scipy.linalg.solve_continuous_lyapunov
and scipy.linalg.solve_discrete_lyapunov on the same matrices as the
criterion benchmark (the same 64-bit LCG, filled row by row), and, with
--with-cargo, first runs `cargo bench -p sampled-data --bench core` so both
are timed in one run, then prints the Rust/scipy ratios from criterion's
estimates (median) and the log-log growth slope between n = 100 and 200.

    .venv/bin/python sampled-data/benches/scipy_peer.py --with-cargo

The interpreter must have numpy and scipy (`cargo xtask venv` makes one).
"""

import json
import math
import os
import subprocess
import sys
import timeit

import numpy as np
import scipy.linalg as sl
import scipy.signal as ss

SIZES = [4, 20, 100, 200]
H = 0.05
MASK = (1 << 64) - 1


def system(n):
    state = 0x5EED0000 + n

    def nxt():
        nonlocal state
        state = (state * 6364136223846793005 + 1442695040888963407) & MASK
        return ((state >> 11) / float(1 << 53)) * 2.0 - 1.0

    a = np.array([[nxt() / math.sqrt(n) for _ in range(n)] for _ in range(n)])
    a -= 1.5 * np.eye(n)
    b = np.array([[nxt() for _ in range(2)] for _ in range(n)])
    l = np.array([[nxt() for _ in range(n)] for _ in range(n)])
    return a, b, l @ l.T


def best_of(f, budget=1.0):
    """Median-free best-of timing: enough calls for `budget` seconds, in 7
    repeats; the minimum is the least disturbed by the noisy machine."""
    once = timeit.timeit(f, number=1)
    number = max(1, int(budget / 7 / max(once, 1e-7)))
    return min(timeit.repeat(f, number=number, repeat=7)) / number


def scipy_times():
    out = {}
    for n in SIZES:
        a, b, q = system(n)
        c, d = np.eye(n), np.zeros((n, 2))
        out[("c2d", n)] = best_of(lambda: ss.cont2discrete((a, b, c, d), H, method="zoh"))
        out[("lyap_continuous", n)] = best_of(lambda: sl.solve_continuous_lyapunov(a, -q))
        phi = ss.cont2discrete((a, b, c, d), H, method="zoh")[0]
        out[("lyap_discrete", n)] = best_of(lambda: sl.solve_discrete_lyapunov(phi, q))
    return out


def criterion_times(root):
    out = {}
    for group in ("c2d", "lyap_continuous", "lyap_discrete"):
        for n in SIZES:
            path = os.path.join(root, "target", "criterion", group, str(n), "new", "estimates.json")
            with open(path) as f:
                out[(group, n)] = json.load(f)["median"]["point_estimate"] * 1e-9
    return out


def main():
    root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
    if "--with-cargo" in sys.argv:
        subprocess.run(["cargo", "bench", "-p", "sampled-data", "--bench", "core"], cwd=root, check=True)
    py = scipy_times()
    rs = criterion_times(root)
    print(f"{'kernel':<17}{'n':>5}{'Rust':>12}{'scipy':>12}{'Rust/scipy':>12}")
    for group in ("c2d", "lyap_continuous", "lyap_discrete"):
        for n in SIZES:
            r, p = rs[(group, n)], py[(group, n)]
            print(f"{group:<17}{n:>5}{r * 1e6:>10.1f}us{p * 1e6:>10.1f}us{r / p:>12.2f}")
        for name, t in (("Rust", rs), ("scipy", py)):
            slope = math.log(t[(group, 200)] / t[(group, 100)]) / math.log(2.0)
            print(f"  {group} {name} log-log slope 100->200: {slope:.2f}")


if __name__ == "__main__":
    main()
