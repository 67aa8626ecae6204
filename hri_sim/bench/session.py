"""``hri-sim bench session``: wall time of whole sessions (median of several runs)."""

from __future__ import annotations

import numpy as np

from hri_sim.bench.machine import describe_machine


def run(seconds: float = 90.0, runs: int = 5, kinematic: bool = False, goal: str = "connection",
        out=print) -> dict:
    from hri_sim.session import SessionConfig, run_session
    out(f"machine: {describe_machine()}")
    mode = "kinematic" if kinematic else "physics"
    out(f"{runs} sessions of {seconds:g} s simulated, goal {goal}, {mode}, seeds 0..{runs - 1}")
    walls = []
    for seed in range(runs):
        result = run_session(SessionConfig(goal=goal, seconds=seconds, seed=seed, kinematic=kinematic))
        walls.append(result.wall_s)
        out(f"  seed {seed}: {result.wall_s:.3f} s wall, {seconds / result.wall_s:.1f}x real time")
    median = float(np.median(walls))
    out(f"median: {median:.3f} s wall for {seconds:g} s simulated = {seconds / median:.1f}x real time")
    return {"median_wall_s": median, "realtime_factor": seconds / median}
