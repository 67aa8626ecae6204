"""Shared fixtures: the vendored 2016 logs and random MPC start states."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

REPO = Path(__file__).resolve().parents[1]
LOG_DIR = REPO / "tests" / "fixtures" / "mpc_hri_2016"
HEADER_ONLY_LOG = LOG_DIR / "2016-10-2_12-53-44.txt"
TUNING_LOG = LOG_DIR / "2016-10-2_18-44-59.txt"     # other settings, last line truncated
REGULAR_LOGS = sorted(p for p in LOG_DIR.glob("*.txt") if p not in (HEADER_ONLY_LOG, TUNING_LOG))


def random_solve_inputs(seed: int, n: int):
    """Carried states spread over what sessions visit, for backend comparisons."""
    from controllers.eye_contact import SolveInput
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        connection = rng.uniform(0, 100)
        out.append(SolveInput(connection=connection, awkwardness=rng.uniform(0, 100),
                              duration=int(rng.integers(0, 31)) / 3.0,
                              threshold=connection / 12 + 3 + rng.uniform(-0.3, 0.3),
                              human_gaze=int(rng.integers(2)), switched=int(rng.integers(2))))
    return out
