"""``hri-sim bench validate``: wall time of validate over the 12 regular 2016 logs."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from hri_sim.bench.machine import cpu_seconds, describe_machine

LOG_DIR = Path(__file__).resolve().parents[2] / "tests" / "fixtures" / "mpc_hri_2016"
#: The header-only log and the short tuning run with other settings are not regular.
NOT_REGULAR = ("2016-10-2_12-53-44.txt", "2016-10-2_18-44-59.txt")


def run(sessions: int = 200, runs: int = 3, workers: int | None = None, out=print) -> dict:
    from study.runner import default_workers
    from study.validation import read_logs, validate_logs
    from study.validation_figure import validation_figure
    paths = sorted(p for p in LOG_DIR.glob("2016-*.txt") if p.name not in NOT_REGULAR)
    workers = workers or default_workers()
    out(f"machine: {describe_machine()}")
    out(f"validate: {len(paths)} logs, {sessions} kinematic sessions per log and variant "
        f"({2 * len(paths) * sessions} sessions), {workers} workers, {runs} runs")
    walls, cpus = [], []
    for _ in range(runs):
        t0, c0 = time.perf_counter(), cpu_seconds()
        logs, _ = read_logs(paths, warn=lambda m: None)
        result = validate_logs(logs, sessions, seed=0, workers=workers)
        validation_figure(result["logs"], result["simulated"], sessions)
        walls.append(time.perf_counter() - t0)
        cpus.append(cpu_seconds() - c0)
    median, cpu = float(np.median(walls)), float(np.median(cpus))
    out(f"wall: median {median:.1f} s (runs {', '.join(f'{w:.1f}' for w in walls)}); "
        f"{1e3 * median / (2 * len(paths) * sessions):.2f} ms a session")
    # CPU time does not depend on what else the machine runs: a lower bound of the wall
    # time on `workers` free cores is cpu / workers.
    out(f"cpu: median {cpu:.1f} s, this process and its workers "
        f"({1e3 * cpu / (2 * len(paths) * sessions):.2f} ms a session)")
    return {"wall_s": median, "cpu_s": cpu}

