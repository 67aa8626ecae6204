"""The Ray engine of study.runner.run_jobs: a run's jobs as Ray tasks on a cluster.

What it guarantees:

- Outputs come home through Ray. A task returns its result and the bytes of every file
  its job writes (a session's recording); the driver writes them into its own output
  folder, atomically (hri_sim.infra.atomic), then hands the result on. A task writes
  only into a temporary folder of the node it runs on, so no folder is assumed shared
  between the nodes and the driver.
- A node that dies takes its running tasks with it; Ray runs them again on the nodes
  left (MAX_RETRIES). A task has no effect but its return value, and the driver writes
  each result once, when it arrives, so a re-run task changes nothing: the run equals
  an undisturbed one. A driver that dies leaves what it wrote; the run resumes from its
  folder as on the local engine.
- Every node runs the driver's hri-sim: before any job, a probe on each node reports its
  hri_sim.__version__, and a cluster with another version anywhere is refused in one
  line naming both (each task reports its version too, for a node that joins later).
- An address nothing answers at is refused in one line within CONNECT_TIMEOUT_S (a TCP
  connection to it first, before Ray, whose own connection can wait much longer).

Batches: where jobs are short (kinematic sessions, a few milliseconds to a fraction of
a second each), a task runs several, so that Ray's per-task cost (scheduling, a round
trip through the object store: milliseconds) is small beside the work: TASKS_PER_CPU
tasks for each CPU of the cluster, enough for the load to even out and for a lost node
to cost little. Long jobs (physics sessions, a power analysis's chunks, validation
batches) are already seconds each: one a task.
"""

from __future__ import annotations

import logging
import math
import os
import socket
import tempfile
from pathlib import Path

from hri_sim.infra.atomic import atomic_path
from hri_sim.infra.errors import SetupError

#: How often Ray runs a task again after its worker or node died (Ray's own default
#: for tasks, said here because the engine's guarantee rests on it).
MAX_RETRIES = 3
#: Tasks per CPU of the cluster for short jobs: four gives the scheduler room to even
#: out unequal batches and bounds what a lost node's batch costs to a quarter of a
#: CPU's share.
TASKS_PER_CPU = 4
#: How long the driver waits for a TCP connection to the cluster's address: a
#: cluster's head answers at once; a firewall that drops packets would otherwise hang.
CONNECT_TIMEOUT_S = 10.0

INSTALL = "pip install 'hri-sim[ray]'"


def run_on_ray(function, jobs: list[tuple], finished, address: str | None = None,
               short: bool = False, files: tuple[int, ...] = ()) -> None:
    """``function(*job)`` for every job as Ray tasks, each result given to ``finished``
    (in the order tasks finish) after the files it wrote are in place.

    address: the cluster (default: RAY_ADDRESS; neither: a Ray started on this machine
    for the run); short: the jobs are short, several run in one task (batch_size);
    files: the positions in a job of output paths (a path or None): the task writes
    them on its node, the driver writes their bytes to the job's path. A process
    already connected to Ray (ray.init) runs on that connection, and keeps it."""
    ray = import_ray()
    started_here = not ray.is_initialized()
    if started_here:
        connect(ray, address)
    try:
        from ray.exceptions import RayError
        try:
            check_versions(ray)
        except RayError as exc:
            raise SetupError(f"--engine ray: a node of the cluster cannot run hri-sim "
                             f"({_one_line(exc)}): install the same hri-sim wheel on "
                             f"every node") from None
        size = batch_size(len(jobs), _cluster_cpus(ray)) if short else 1
        remote = ray.remote(max_retries=MAX_RETRIES)(run_batch)
        batches = {}
        for start in range(0, len(jobs), size):
            chunk = jobs[start:start + size]
            batches[remote.remote(function, chunk, files)] = chunk
        pending = list(batches)
        try:
            while pending:
                ready, pending = ray.wait(pending, num_returns=1)
                version, results = _result(ray, ready[0])
                refuse_other_version([version])
                for job, (result, outputs) in zip(batches.pop(ready[0]), results):
                    for index, data in outputs.items():
                        write_bytes(Path(job[index]), data)
                    finished(result)
        except BaseException:
            for ref in pending:
                ray.cancel(ref, force=True)
            raise
    finally:
        if started_here:
            ray.shutdown()


def _result(ray, ref):
    """A task's return value; a task that raised raises here what it raised (an
    InvalidInput, an OSError naming its file), as a local worker's would."""
    from ray.exceptions import RayTaskError
    try:
        return ray.get(ref)
    except RayTaskError as exc:
        if isinstance(exc.cause, Exception):
            raise exc.cause from None
        raise


def run_batch(function, jobs: list[tuple], files: tuple[int, ...]) -> tuple[str, list]:
    """A task: each job run on this node with its output files in a temporary folder
    here; returns this node's hri-sim version and, per job, (its result, {position:
    the bytes of the file written there})."""
    from hri_sim import __version__
    results = []
    for job in jobs:
        with tempfile.TemporaryDirectory(prefix="hri-sim-task-") as tmp:
            job, local = list(job), {}
            for index in files:
                if job[index] is not None:
                    local[index] = Path(tmp) / Path(job[index]).name
                    job[index] = str(local[index])
            result = function(*job)
            results.append((result, {index: path.read_bytes() for index, path in local.items()}))
    return __version__, results


def write_bytes(target: Path, data: bytes) -> None:
    """A file a task made, written on the driver's side (atomically)."""
    with atomic_path(target) as tmp:
        tmp.write_bytes(data)


def batch_size(jobs: int, cpus: int) -> int:
    """Short jobs per task: TASKS_PER_CPU tasks for each of the cluster's CPUs."""
    return max(1, math.ceil(jobs / (TASKS_PER_CPU * max(1, cpus))))


def _cluster_cpus(ray) -> int:
    return int(ray.cluster_resources().get("CPU", 1))


def import_ray():
    """Ray, or one line on how to install it."""
    try:
        import ray
    except ImportError:
        raise SetupError(f"--engine ray: Ray is not installed ({INSTALL})") from None
    return ray


def connect(ray, address: str | None) -> None:
    """Ray initialised as the driver of the cluster at ``address`` (default:
    RAY_ADDRESS; neither: a Ray of its own on this machine); one line if nothing
    answers there."""
    address = address or os.environ.get("RAY_ADDRESS") or None
    if address is not None:
        check_reachable(address)
    try:
        ray.init(address=address, log_to_driver=False, include_dashboard=False,
                 logging_level=logging.WARNING)
    except (ConnectionError, TimeoutError, RuntimeError) as exc:
        raise SetupError(f"--engine ray: cannot join the Ray cluster at {address}: "
                         f"{_one_line(exc)}") from None


def check_reachable(address: str) -> None:
    """One line, within CONNECT_TIMEOUT_S, if nothing accepts a TCP connection at the
    address's host and port (``auto``, Ray's own way of finding a cluster on this
    machine, is left to Ray)."""
    if address in ("auto", "local"):
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    if not host or not port.isdigit():
        raise SetupError(f"--engine ray: the Ray address {address!r} is not HOST:PORT")
    try:
        socket.create_connection((host, int(port)), timeout=CONNECT_TIMEOUT_S).close()
    except OSError as exc:
        reason = "no answer" if isinstance(exc, TimeoutError) else (exc.strerror or str(exc))
        raise SetupError(f"--engine ray: no Ray cluster answers at {address} ({reason})") from None


def node_version() -> str:
    """The probe: the hri-sim version of the node it runs on."""
    from hri_sim import __version__
    return __version__


def check_versions(ray) -> None:
    """A probe on every live node of the cluster (no CPU taken, pinned to the node);
    refuses a cluster where any node runs another hri-sim than this driver."""
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy
    probe = ray.remote(num_cpus=0, max_retries=MAX_RETRIES)(node_version)
    nodes = [n for n in ray.nodes() if n.get("Alive")]
    refs = [probe.options(scheduling_strategy=NodeAffinitySchedulingStrategy(
        n["NodeID"], soft=False)).remote() for n in nodes]
    refuse_other_version(ray.get(refs), [n.get("NodeManagerAddress", "?") for n in nodes])


def refuse_other_version(versions: list[str], where: list[str] | None = None) -> None:
    """One line naming both versions if a node's hri-sim is not this driver's."""
    from hri_sim import __version__
    for i, version in enumerate(versions):
        if version != __version__:
            node = f" at {where[i]}" if where else ""
            raise SetupError(f"--engine ray: a node of the cluster{node} runs hri-sim "
                             f"{version}, this driver hri-sim {__version__}: install the "
                             f"same hri-sim wheel on every node")


def _one_line(exc: BaseException) -> str:
    from hri_sim.infra.errors import first_line
    return first_line(exc)
