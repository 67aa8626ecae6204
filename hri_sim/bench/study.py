"""``hri-sim bench study``: wall time of a whole study without recordings.

Also reported: the CPU time of the study (this process and its workers), which
on a shared machine varies far less with the other work running than the wall.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from hri_sim.bench.machine import cpu_seconds, describe_machine


def run(participants: int = 48, kinematic: bool = False, workers: int | None = None,
        policies: tuple[str, ...] = ("mpc",), out=print) -> dict:
    from study.design import StudyDesign
    from study.outputs import write_outputs
    from study.runner import default_workers, prepare_output, run_study
    workers = workers or default_workers()
    design = StudyDesign(participants=participants, kinematic=kinematic, policies=policies)
    out(f"machine: {describe_machine()}")
    kind = "policy" if len(policies) == 1 else "policies"
    out(f"study of {participants} participants x {len(policies)} {kind} "
        f"({', '.join(policies)}), 60-90 s sessions, "
        f"{'kinematic' if kinematic else 'physics'}, {workers} local workers, no recordings")
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        c0 = cpu_seconds()
        folder = prepare_output(Path(tmp) / "study", design, overwrite=False)
        rows = run_study(design, folder, workers=workers, progress=False)
        write_outputs(design, rows, folder)
        wall = time.perf_counter() - t0
        cpu = cpu_seconds() - c0
    sessions = np.array([r["wall_s"] for r in rows])
    simulated = sum(r["seconds"] for r in rows)
    out(f"wall: {wall:.1f} s for {simulated:.0f} s simulated; per session median "
        f"{np.median(sessions):.2f} s (max {sessions.max():.2f} s)")
    out(f"CPU: {cpu:.1f} s (this process and its workers; {cpu / workers:.1f} s a worker)")
    return {"wall_s": wall, "session_median_s": float(np.median(sessions)), "cpu_s": cpu}

