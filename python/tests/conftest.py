"""Shared fixtures: where `cargo xtask test` put the FMUs and the dfc
binary, a scratch folder, and the F-4E numbers written out here,
independently of the plant crate's defaults."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _dir(var, default):
    return pathlib.Path(os.environ.get(var, ROOT / default))


FMU_DIR = _dir("DFC_FMU_DIR", "target/fmu")
BINARY_DIR = _dir("DFC_BINARY_DIR", "target/release")

# The F-4E at Mach 1.1, sea level (states u, w, q, theta; inputs eta, thrust).
F4E_A = np.array(
    [
        [-0.068, -0.011, 0.0, -9.81],
        [0.023, -2.1, 375.0, 0.0],
        [0.011, -0.16, -2.2, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ]
)
F4E_B = np.array([[-0.41, 1.0], [-77.0, -0.09], [-61.0, -0.11], [0.0, 0.0]])
# The case-study law: stability augmentation every 12.5 ms frame,
# decoupling (with the commands) every 4 frames.
F4E_H1 = np.array([[0.0, 0.0, -0.12, 0.0], [0.0, 0.0, 0.0, 0.0]])
F4E_H2 = np.array([[0.0, 0.0, -0.034, -1.27], [0.23, 0.0, 0.0, 0.0]])


def delayed_radius(*args):
    """The independent delayed loop of sampled-data/tests/python/
    delayed_loop.py (numpy and scipy only), imported from there so the
    Rust and the Python tests hold the same reference."""
    import importlib.util

    path = ROOT / "sampled-data" / "tests" / "python" / "delayed_loop.py"
    spec = importlib.util.spec_from_file_location("delayed_loop", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.radius(*args)


@pytest.fixture
def fmus():
    return FMU_DIR


@pytest.fixture
def step_ssp():
    return FMU_DIR / "CaseStudyStep.ssp"


def dfc_cli(*args):
    """Runs the dfc binary: (returncode, stdout, stderr)."""
    p = subprocess.run([str(BINARY_DIR / "dfc"), *map(str, args)], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr
