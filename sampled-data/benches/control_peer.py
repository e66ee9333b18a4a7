"""python-control's peer of the `root_locus` group of benches/core.rs.

The F-4E channel eta -> q, sampled with a zero-order hold at 100 periods
(1 to 100 ms), and the closed-loop poles of u = v - K q at 200 gains
(0 to 1.99) for each: `control.sample_system` then `control.root_locus_map`,
timed together as the Rust side times discretisation and locus together.
Prints milliseconds per grid (best of 5).

    .venv/bin/pip install -r requirements-bench.txt    # once: python-control
    .venv/bin/python sampled-data/benches/control_peer.py
"""

import time

import control
import numpy as np

A = np.array([[-0.068, -0.011, 0, -9.81], [0.023, -2.1, 375, 0],
              [0.011, -0.16, -2.2, 0], [0, 0, 1, 0]])
B = np.array([[-0.41], [-77.0], [-61.0], [0.0]])
C = np.array([[0.0, 0.0, 1.0, 0.0]])


def grid():
    sys = control.ss(A, B, C, 0)
    gains = np.arange(200) * 0.01
    out = []
    for k in range(1, 101):
        sysd = control.sample_system(sys, k * 0.001, method="zoh")
        out.append(control.root_locus_map(sysd, gains).loci)
    return out


def main():
    grid()
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        grid()
        best = min(best, time.perf_counter() - start)
    print(f"python-control root locus, 100 periods x 200 gains: {best * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
