"""python-control on a discrete loop it builds itself, for tests/margins.rs.

    margins_peer.py IN.json

IN holds the continuous plant (a, b; every state measured), the period
h, the state-feedback gain H (inputs x states; u = v - H x), the input at
which the loop is broken and a frequency grid (rad/s). The loop is made
here from those numbers alone: python-control's zero-order-hold c2d of
the plant, the other inputs' loops closed, and the return ratio at the
broken input, L(z) = H_j (z I - Phi + Psi H_others)^-1 Psi_j. Prints,
space-separated: on the first line python-control 0.10's
stability_margins (gm as a ratio, pm in degrees, their frequencies; inf
or nan where it finds none), on the second its disk_margins (symmetric,
skew 0) on the grid (dm, dgm in dB, dpm in degrees), then
frequency_response on the grid, one "re im" line each.
"""

import json
import sys

import control
import numpy as np


def main(path):
    with open(path) as f:
        d = json.load(f)
    a, b, gain = (np.array(d[k], dtype=float) for k in ("a", "b", "gain"))
    h = float(d["h"])
    j = int(d["input"])
    w = np.array(d["omegas"], dtype=float)
    n, m = b.shape
    plant = control.c2d(control.ss(a, b, np.eye(n), np.zeros((n, m))), h, method="zoh")
    phi, psi = np.asarray(plant.A), np.asarray(plant.B)
    others = gain.copy()
    others[j, :] = 0.0
    sys_ = control.ss(phi - psi @ others, psi[:, [j]], gain[[j], :], np.zeros((1, 1)), h)
    resp = control.frequency_response(sys_, w)
    fr = np.asarray(resp.complex).reshape(-1)
    gm, pm, _, wpc, wgc = control.stability_margins(sys_)[:5]
    print(repr(float(gm)), repr(float(pm)), repr(float(wpc)), repr(float(wgc)))
    dm, dgm, dpm = control.disk_margins(sys_, w, skew=0.0)
    print(repr(float(dm)), repr(float(dgm)), repr(float(dpm)))
    for z in fr:
        print(repr(float(z.real)), repr(float(z.imag)))



if __name__ == "__main__":
    main(sys.argv[1])
