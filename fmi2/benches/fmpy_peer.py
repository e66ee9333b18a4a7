"""The fmpy peer of `benches/read.rs`, and the ratio table.

With --with-cargo, first runs `cargo bench -p fmi2 --bench read` (which
writes target/bench-md/md-N.xml and times our reader on them), then times
fmpy's read_model_description(validate=False) on the identical files (best
of 3; schema validation off, so that both sides parse and build the model
and nothing else) and prints the Rust/fmpy ratios from criterion's median.

    .venv/bin/python fmi2/benches/fmpy_peer.py --with-cargo

The interpreter must have fmpy (`cargo xtask venv` makes one).
"""

import json
import os
import subprocess
import sys
import timeit

from fmpy import read_model_description

SIZES = [1000, 10000, 100000]
ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


def fmt(s):
    return "%.1f ms" % (s * 1e3) if s < 1 else "%.2f s" % s


def main():
    if "--with-cargo" in sys.argv:
        subprocess.run(["cargo", "bench", "-p", "fmi2", "--bench", "read"], cwd=ROOT, check=True)
    print("| variables | Rust | fmpy | Rust / fmpy |")
    print("|---:|---:|---:|---:|")
    for n in SIZES:
        path = os.path.join(ROOT, "target", "bench-md", "md-%d.xml" % n)
        theirs = min(timeit.repeat(lambda: read_model_description(path, validate=False), number=1, repeat=3))
        est = os.path.join(ROOT, "target", "criterion", "read_model_description", str(n), "new", "estimates.json")
        with open(est) as f:
            ours = json.load(f)["median"]["point_estimate"] * 1e-9
        print("| %d | %s | %s | %.2f |" % (n, fmt(ours), fmt(theirs), ours / theirs))


if __name__ == "__main__":
    main()
