"""Independent reference values from scipy for the Rust cross-check test.

Reads systems from the file named by argv[1] and writes, to argv[2], for
each system: scipy.linalg.expm(A h), the (Phi, Psi) of
scipy.signal.cont2discrete with method 'zoh', the solution of
solve_continuous_lyapunov (sign adapted to A X + X A^T + Q = 0) and of
solve_discrete_lyapunov on Phi (A X A^T - X + Q = 0).

File format (both ways): whitespace-separated tokens. Input: the number of
systems, then per system `n m h` followed by A (n x n), B (n x m) and Q
(n x n), each row-major. Output: per system, five matrices, each as
`rows cols` and the row-major entries in repr form (exact round trip).
"""

import sys

import numpy as np
import scipy.linalg as sl
import scipy.signal as ss


def read(path):
    tok = open(path).read().split()
    pos = 0

    def take(k):
        nonlocal pos
        out = np.array([float(t) for t in tok[pos:pos + k]])
        pos += k
        return out

    count = int(take(1)[0])
    systems = []
    for _ in range(count):
        n, m, h = take(3)
        n, m = int(n), int(m)
        a = take(n * n).reshape(n, n)
        b = take(n * m).reshape(n, m)
        q = take(n * n).reshape(n, n)
        systems.append((a, b, q, h))
    return systems


def main():
    systems = read(sys.argv[1])
    with open(sys.argv[2], "w") as out:
        for a, b, q, h in systems:
            n, m = b.shape
            e = sl.expm(a * h)
            phi, psi, _, _, _ = ss.cont2discrete((a, b, np.eye(n), np.zeros((n, m))), h, method="zoh")
            xc = sl.solve_continuous_lyapunov(a, -q)
            xd = sl.solve_discrete_lyapunov(phi, q)
            for mat in (e, phi, psi, xc, xd):
                r, c = mat.shape
                out.write(f"{r} {c}\n")
                out.write(" ".join(repr(float(v)) for v in mat.ravel()) + "\n")


if __name__ == "__main__":
    main()
