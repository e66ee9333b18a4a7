"""python-control on a discrete loop, for tests/margins.rs.

    margins_peer.py IN.json

IN holds the loop's state space (a, b, c; d = 0), its period h and a
frequency grid (rad/s). Prints, space-separated: on the first line
python-control 0.10's stability_margins (gm as a ratio, pm in degrees,
their frequencies; inf or nan where it finds none), on the second its
disk_margins (symmetric, skew 0) on the grid (dm, dgm in dB, dpm in
degrees), then frequency_response on the grid, one "re im" line each.
"""

import json
import sys

import control
import numpy as np


def main(path):
    with open(path) as f:
        d = json.load(f)
    a, b, c = (np.array(d[k], dtype=float) for k in ("a", "b", "c"))
    h = float(d["h"])
    w = np.array(d["omegas"], dtype=float)
    sys_ = control.ss(a, b, c, np.zeros((c.shape[0], b.shape[1])), h)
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
