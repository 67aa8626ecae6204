"""``hri-sim bench study``: wall time of a whole study without recordings.

Also reported: the CPU time of the study (this process and its workers), which
on a shared machine varies far less with the other work running than the wall.

``--engine ray``: the same study on the local engine and on a Ray cluster of the same
cores, the wall times' ratio and Ray's cost per task. Without ``--ray-address`` the
cluster is two nodes on this machine (hri_sim.bench.local_cluster), each with half the
workers' CPUs, so that the comparison is on the same cores. The driver joins the
cluster before the clock starts (joining is paid once a run, not per task), and the
nodes' Ray workers are warmed by a first, untimed study of the same kind.
"""

from __future__ import annotations

import logging
import tempfile
import time
from pathlib import Path

import numpy as np

from hri_sim.bench.machine import cpu_seconds, describe_machine


def run(participants: int = 48, kinematic: bool = False, workers: int | None = None,
        policies: tuple[str, ...] = ("mpc",), out=print, engine: str = "local",
        ray_address: str | None = None) -> dict:
    if engine == "ray":
        return compare_engines(participants, kinematic, workers, policies, out, ray_address)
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



#: Empty tasks timed for Ray's cost per task: enough for their mean to be steady
#: to a fraction of a millisecond on a quiet machine.
EMPTY_TASKS = 500


def _timed_study(design, workers: int, engine: str) -> tuple[float, list[dict]]:
    """Wall seconds of the study's sessions and outputs, in a fresh folder (CPU: the
    caller's to take)."""
    from study.outputs import write_outputs
    from study.runner import prepare_output, run_study
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        folder = prepare_output(Path(tmp) / "study", design, overwrite=False)
        rows = run_study(design, folder, workers=workers, engine=engine, progress=False)
        write_outputs(design, rows, folder)
        return time.perf_counter() - t0, rows


def compare_engines(participants: int, kinematic: bool, workers: int | None,
                    policies: tuple[str, ...], out, ray_address: str | None) -> dict:
    """The study on the local engine, then on Ray: walls, their ratio, and Ray's cost
    per task, measured apart: EMPTY_TASKS tasks that do nothing but report the node's
    version, their wall x the CPUs / their number (what a task costs a CPU: scheduling,
    a worker's round trip, the object store)."""
    import contextlib

    import ray

    from hri_sim.bench.local_cluster import LocalCluster
    from study.design import StudyDesign
    from study.ray_engine import batch_size, check_versions, node_version
    from study.runner import default_workers
    workers = workers or default_workers()
    design = StudyDesign(participants=participants, kinematic=kinematic, policies=policies)
    sessions = participants * len(policies)
    out(f"machine: {describe_machine()}")
    out(f"study of {participants} participants x {len(policies)} policies, 60-90 s sessions, "
        f"{'kinematic' if kinematic else 'physics'}, no recordings")
    c0 = cpu_seconds()
    local, _ = _timed_study(design, workers, "local")
    local_cpu = cpu_seconds() - c0
    out(f"local engine, {workers} workers: wall {local:.2f} s, CPU {local_cpu:.1f} s")
    cluster = None
    with contextlib.ExitStack() as stack:
        if ray_address is None:
            nodes = 2 if workers >= 2 else 1
            cluster = stack.enter_context(LocalCluster(nodes=nodes, cpus=max(1, workers // nodes)))
            ray_address, where = cluster.address, (f"a local cluster of {nodes} nodes x "
                                                   f"{max(1, workers // nodes)} CPUs")
        else:
            where = f"the cluster at {ray_address}"
        t0 = time.perf_counter()
        ray.init(address=ray_address, log_to_driver=False, include_dashboard=False,
                 logging_level=logging.WARNING)
        stack.callback(ray.shutdown)
        check_versions(ray)
        joined = time.perf_counter() - t0
        cpus = int(ray.cluster_resources().get("CPU", 1))
        _timed_study(StudyDesign(participants=2 * cpus, kinematic=kinematic, policies=policies,
                                 seed=1), workers, "ray")         # the workers warmed
        c0 = cpu_seconds() + (cluster.cpu_seconds() if cluster else 0.0)
        wall, _ = _timed_study(design, workers, "ray")
        ray_cpu = cpu_seconds() + (cluster.cpu_seconds() if cluster else 0.0) - c0
        empty = ray.remote(node_version)
        t0 = time.perf_counter()
        ray.get([empty.remote() for _ in range(EMPTY_TASKS)])
        overhead_ms = (time.perf_counter() - t0) * cpus / EMPTY_TASKS * 1e3
    tasks = -(-sessions // batch_size(sessions, cpus)) if kinematic else sessions
    cpu_text = f", CPU {ray_cpu:.1f} s (the driver and the nodes' processes)" if cluster else ""
    out(f"Ray on {where} ({cpus} CPUs): joined in {joined:.2f} s (not timed below); "
        f"wall {wall:.2f} s{cpu_text}, {tasks} tasks")
    if cluster:
        out(f"CPU ratio Ray / local: {ray_cpu / local_cpu:.3f} (on a shared machine the wall "
            f"ratio also holds the scheduler's shares: each node runs in a session of its own)")
    out(f"ratio Ray / local: {wall / local:.3f}; Ray's cost per task: {overhead_ms:.1f} ms "
        f"({EMPTY_TASKS} empty tasks), {overhead_ms * tasks / cpus / 1e3:.2f} s of this "
        f"study's wall")
    return {"local_wall_s": local, "ray_wall_s": wall, "ratio": wall / local,
            "local_cpu_s": local_cpu, "ray_cpu_s": ray_cpu if cluster else None,
            "tasks": tasks, "overhead_ms_per_task": overhead_ms, "joined_s": joined}
