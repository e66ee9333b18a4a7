"""python-control's peers of the `root_locus` and `margins` groups of
benches/core.rs.

The F-4E channel eta -> q, sampled with a zero-order hold at 100 periods
(1 to 100 ms), and the closed-loop poles of u = v - K q at 200 gains
(0 to 1.99) for each: `control.sample_system` then `control.root_locus_map`,
timed together as the Rust side times discretisation and locus together.
Prints milliseconds per grid (best of 5).

With --margins: the F-4E unirate law (u = v - (H1 + H2) x) broken at the
elevator and at the thrust, the other loop closed, at 100 sampling periods
(5.2 to 25 ms): `control.stability_margins` (gain and phase margins), then
`control.disk_margins` on a 256-point grid up to Nyquist, and the delay
margin as the phase margin over its crossover (the continuous-time
estimate; python-control has no exact sampled delay margin), for each
break and period.

    .venv/bin/pip install -r requirements-bench.txt    # once: python-control
    .venv/bin/python sampled-data/benches/control_peer.py [--margins]
"""

import sys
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


B2 = np.array([[-0.41, 1.0], [-77.0, -0.09], [-61.0, -0.11], [0.0, 0.0]])
H = np.array([[0.0, 0.0, -0.154, -1.27], [0.23, 0.0, 0.0, 0.0]])


def margins_grid():
    sys = control.ss(A, B2, np.eye(4), 0)
    out = []
    for k in range(1, 101):
        h = 0.005 + 0.0002 * k
        sysd = control.sample_system(sys, h, method="zoh")
        phi, psi = sysd.A, sysd.B
        omegas = np.linspace(1e-3, np.pi / h * (1 - 1e-9), 256)
        for j in range(2):
            others = H.copy()
            others[j, :] = 0.0
            loop = control.ss(phi - psi @ others, psi[:, [j]], H[[j], :], 0, h)
            gm, pm, _, _, wgc, _ = control.stability_margins(loop)
            dm = control.disk_margins(loop, omegas)
            delay = np.deg2rad(pm) / wgc if np.isfinite(wgc) and wgc > 0 else np.inf
            out.append((gm, pm, np.min(dm), delay))
    return out


def best_of_5(run):
    """The fastest of five runs after a warm-up, in ms."""
    run()
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        run()
        best = min(best, time.perf_counter() - start)
    return best * 1e3


def main():
    if "--margins" in sys.argv:
        ms = best_of_5(margins_grid)
        print(f"python-control margins, unirate F-4E law, 2 breaks x 100 periods: {ms:.1f} ms")
        return
    ms = best_of_5(grid)
    print(f"python-control root locus, 100 periods x 200 gains: {ms:.1f} ms")


if __name__ == "__main__":
    main()
