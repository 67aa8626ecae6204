"""``hri-sim bench validate``: wall time of validate over the 12 regular 2016 logs, for the
participant models asked, and CPU time of fitting every model to those logs (what
``fit-participants --model all`` computes: each model per log, pooled, and the
held-out fits)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from hri_sim.bench.machine import cpu_seconds, describe_machine

LOG_DIR = Path(__file__).resolve().parents[2] / "tests" / "fixtures" / "mpc_hri_2016"
#: The header-only log and the short tuning run with other settings are not regular.
NOT_REGULAR = ("2016-10-2_12-53-44.txt", "2016-10-2_18-44-59.txt")


def run(sessions: int = 200, runs: int = 3, workers: int | None = None, out=print,
        models: tuple[str, ...] = ("markov",)) -> dict:
    from study.runner import default_workers
    from study.validation import read_logs, validate_logs
    from study.validation_figure import validation_figure
    paths = sorted(p for p in LOG_DIR.glob("2016-*.txt") if p.name not in NOT_REGULAR)
    workers = workers or default_workers()
    total = 2 * len(models) * len(paths) * sessions
    out(f"machine: {describe_machine()}")
    fit_cpu = _fit_every_model(paths, runs)
    out(f"fit: every model on {len(paths)} logs (per log, pooled, held out): CPU median "
        f"{fit_cpu:.2f} s")
    out(f"validate: {len(paths)} logs, models {', '.join(models)}, {sessions} kinematic "
        f"sessions per log, model and variant ({total} sessions), {workers} workers, {runs} runs")
    walls, cpus = [], []
    for _ in range(runs):
        t0, c0 = time.perf_counter(), cpu_seconds()
        logs, _ = read_logs(paths, warn=lambda m: None, models=list(models))
        result = validate_logs(logs, sessions, seed=0, workers=workers, models=list(models))
        validation_figure(result["logs"], result["simulated"], sessions)
        walls.append(time.perf_counter() - t0)
        cpus.append(cpu_seconds() - c0)
    median, cpu = float(np.median(walls)), float(np.median(cpus))
    out(f"wall: median {median:.1f} s (runs {', '.join(f'{w:.1f}' for w in walls)}); "
        f"{1e3 * median / total:.2f} ms a session")
    # CPU time does not depend on what else the machine runs: a lower bound of the wall
    # time on `workers` free cores is cpu / workers.
    out(f"cpu: median {cpu:.1f} s, this process and its workers "
        f"({1e3 * cpu / total:.2f} ms a session)")
    return {"wall_s": median, "cpu_s": cpu, "fit_cpu_s": fit_cpu}


def _fit_every_model(paths, runs: int) -> float:
    """The median CPU time of reading the logs and fitting and comparing every model."""
    from hri_sim.participants.comparison import compare, fit_logs
    from hri_sim.participants.fitting import log_transitions, read_log
    from hri_sim.participants.hazard import MODELS
    cpus = []
    for _ in range(runs):
        c0 = cpu_seconds()
        logs = [log_transitions(read_log(p)[0], str(p)) for p in paths]
        compare(fit_logs(logs, list(MODELS.values())), list(MODELS.values()))
        cpus.append(cpu_seconds() - c0)
    return float(np.median(cpus))

