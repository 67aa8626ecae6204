"""`--engine ray` on a real two-node Ray cluster on this machine: a head and a worker node,
each its own `ray start` with one CPU, the worker node with a private (empty tmpfs)
view of the driver's output folder, so that a task writing there directly is caught.
Studies, power analyses and validation give what the local engine gives; a worker node
killed mid-study changes nothing; a cluster of another hri-sim version is refused;
every Ray process is stopped by PID at the end."""

import csv
import os
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hri_sim.bench.local_cluster import LocalCluster
from hri_sim.recording.reader import read_recording
from hri_sim.session.statistics import TIMING_FIELDS
from tests import processes
from tests.cli import in_process
from tests.conftest import REGULAR_LOGS, REPO

#: One cluster for the module: `make test` runs with `--dist loadgroup`, so xdist keeps
#: the module's tests on one worker rather than starting a second cluster on the other.
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("ray_cluster")]

STUDY = ["study", "--participants", "8", "--seconds", "20-30", "--seed", "3", "--kinematic",
         "--quiet"]
POWER = ["power", "--n", "4,6", "--replicates", "40", "--pool", "24", "--seconds", "20-30",
         "--kinematic", "--seed", "9", "--quiet"]
VALIDATE = ["validate", *(str(p) for p in REGULAR_LOGS[:3]),
            "--sessions", "20", "--seed", "1", "--json"]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """The two-node cluster and the driver's output folder (``cluster.out``), of which
    the worker node sees only an empty tmpfs of its own."""
    out = tmp_path_factory.mktemp("driver")
    with LocalCluster(nodes=2, cpus=1, private=(out,)) as running:
        running.out = out
        yield running
    assert not running.processes(), "Ray processes of the cluster are still running"


@pytest.fixture(scope="module")
def connected(cluster):
    """This process a driver of the cluster: the CLI run in it (in_process) uses that
    connection, and the cluster's Ray workers stay up from one run to the next (a new
    driver process would start and import its own)."""
    import ray
    ray.init(address=cluster.address, log_to_driver=False, include_dashboard=False)
    yield cluster
    ray.shutdown()


def test_the_worker_node_does_not_see_the_drivers_output_folder(cluster):
    """The private view works: a task pinned to the worker node writes into the driver's
    folder's path, and nothing appears on the driver's side."""
    script = f"""
import ray
from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy as Pin
ray.init(address={cluster.address!r}, log_to_driver=False)
head = ray.get_runtime_context().get_node_id()
worker = next(n["NodeID"] for n in ray.nodes() if n["Alive"] and n["NodeID"] != head)
def write(path):
    import os
    open(path, "w").write("x")
    return os.path.exists(path)
task = ray.remote(num_cpus=0)(write).options(scheduling_strategy=Pin(worker, soft=False))
print(ray.get(task.remote({str(cluster.out / "direct.txt")!r})))
"""
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         env={**os.environ, "RAY_ADDRESS": ""}, timeout=300)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "True"             # it wrote, on its own side
    assert not (cluster.out / "direct.txt").exists()


def study_folder_equal(one: Path, other: Path) -> None:
    """participants.csv and summary.json the same, but for the times of the run."""
    assert _table(one) == _table(other)
    assert (one / "summary.json").read_bytes() == (other / "summary.json").read_bytes()


def _table(folder: Path) -> list[dict]:
    with open(folder / "participants.csv", newline="") as f:
        return [{k: v for k, v in row.items() if k not in TIMING_FIELDS}
                for row in csv.DictReader(f)]


def test_a_recorded_study_on_the_cluster_equals_the_local_engines(connected, tmp_path):
    """Every recording reaches the driver's folder (the worker node could not have
    written there) with the same content as the local engine's; the files' bytes differ
    only in what Rerun stamps on a write (its chunk and row ids, the log time)."""
    cluster = connected
    local = in_process(*STUDY, "--record", "all", "--workers", "1", "--out", str(tmp_path / "local"))
    assert local.returncode == 0, local.stderr
    ray = in_process(*STUDY, "--record", "all", "--engine", "ray", "--out",
                     str(cluster.out / "study"))
    assert ray.returncode == 0, ray.stderr
    study_folder_equal(tmp_path / "local", cluster.out / "study")
    names = sorted(p.name for p in (tmp_path / "local" / "recordings").iterdir())
    assert len(names) == 8 and names == sorted(
        p.name for p in (cluster.out / "study" / "recordings").iterdir())
    for name in names:
        here = read_recording(tmp_path / "local" / "recordings" / name)
        there = read_recording(cluster.out / "study" / "recordings" / name)
        assert there.properties["session"] == here.properties["session"]
        assert set(there.series) == set(here.series) and there.entities == here.entities
        for entity, series in here.series.items():
            if entity.endswith("solve_ms"):        # a time of this run
                continue
            (t1, v1), (t2, v2) = series.ordered(), there.series[entity].ordered()
            assert np.array_equal(t1, t2) and len(v1) == len(v2), entity
            assert all(np.array_equal(a, b) for a, b in zip(v1, v2)), entity
        assert there.images == here.images


def test_power_and_validate_on_the_cluster_equal_the_local_engines(connected, tmp_path):
    cluster = connected
    local = in_process(*POWER, "--workers", "1", "--out", str(tmp_path / "power"))
    assert local.returncode == 0, local.stderr
    ray = in_process(*POWER, "--engine", "ray", "--out", str(cluster.out / "power"))
    assert ray.returncode == 0, ray.stderr
    assert (cluster.out / "power" / "power.json").read_bytes() == \
        (tmp_path / "power" / "power.json").read_bytes()

    local = in_process(*VALIDATE, "--workers", "1", "--out", str(tmp_path / "validate"))
    ray = in_process(*VALIDATE, "--engine", "ray", "--out", str(cluster.out / "validate"))
    assert ray.returncode == local.returncode == 0, ray.stderr
    assert ray.stdout == local.stdout


def test_a_cluster_of_another_hri_sim_version_is_refused(cluster, tmp_path):
    """The driver runs a copy of hri-sim that says it is another version, in the folder
    the worker node does not see (Ray puts the driver's import path first on every
    worker's, where the node has it): the worker node runs this checkout's. One line
    naming both, and no output."""
    copy = cluster.out / "other"
    for package in ("hri_sim", "controllers", "study", "mjcf"):
        shutil.copytree(REPO / package, copy / package, symlinks=True,
                        ignore=shutil.ignore_patterns("__pycache__"))
    init = copy / "hri_sim" / "__init__.py"
    init.write_text(init.read_text().replace('__version__ = "0.1.0"', '__version__ = "9.9.9"'))
    run = subprocess.run([sys.executable, "-m", "hri_sim.cli", *STUDY, "--engine", "ray",
                          "--ray-address", cluster.address, "--out", str(tmp_path / "out")],
                         capture_output=True, text=True, cwd=copy, timeout=300,
                         env={**os.environ, "PYTHONPATH": str(copy)})
    assert run.returncode == 2
    [line] = run.stderr.strip().splitlines()
    assert re.fullmatch(r"hri-sim study: error: --engine ray: a node of the cluster at \S+ runs "
                        r"hri-sim 0\.1\.0, this driver hri-sim 9\.9\.9: install the same "
                        r"hri-sim wheel on every node", line), run.stderr
    assert not (tmp_path / "out" / "participants.csv").exists()


@pytest.mark.parametrize("how", ["flag", "RAY_ADDRESS"])
def test_an_address_nothing_answers_at_is_one_line_before_any_output(tmp_path, how, monkeypatch):
    """A port nothing listens on refuses the connection at once (no clock involved)."""
    from hri_sim.bench.local_cluster import free_port
    address = f"127.0.0.1:{free_port()}"
    given = ["--ray-address", address] if how == "flag" else []
    if how == "RAY_ADDRESS":
        monkeypatch.setenv("RAY_ADDRESS", address)
    run = in_process(*STUDY, "--engine", "ray", *given, "--out", str(tmp_path / "out"))
    assert run.returncode == 2
    assert run.stderr.strip().splitlines() == [
        f"hri-sim study: error: --engine ray: no Ray cluster answers at {address} "
        f"(Connection refused)"], run.stderr
    assert not (tmp_path / "out").exists()


def test_the_ray_engine_without_ray_installed_is_one_line(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)         # `import ray` fails as if absent
    run = in_process(*STUDY, "--engine", "ray", "--out", str(tmp_path / "out"))
    assert run.returncode == 2
    assert run.stderr.strip().splitlines() == [
        "hri-sim study: error: --engine ray: Ray is not installed (pip install "
        "'hri-sim[ray]')"], run.stderr
    assert not (tmp_path / "out").exists()


def test_a_ray_address_without_the_ray_engine_is_refused(tmp_path):
    run = in_process(*STUDY, "--ray-address", "127.0.0.1:1", "--out", str(tmp_path / "out"))
    assert run.returncode == 2
    assert run.stderr.strip().splitlines() == [
        "hri-sim study: error: --ray-address: acts on --engine ray only; add --engine ray"]
    assert not (tmp_path / "out").exists()


def test_the_ports_a_node_is_given_are_all_different_and_not_the_clusters():
    # Each chosen alone and released, two of a node's six ports once came out equal and
    # the node refused to start ("a port number ... used by other components").
    from hri_sim.bench.local_cluster import free_ports
    taken = free_ports(1)
    ports = free_ports(200, taken=tuple(taken))
    assert len(set(ports)) == 200 and taken[0] not in ports


def test_a_worker_node_killed_mid_study_changes_nothing(cluster, tmp_path):
    """The raylet of the worker node is killed by PID once the study's first results
    are in (its other tasks are running or queued); Ray runs them again on the head and
    the study equals an undisturbed one. The cluster's worker node is gone afterwards:
    this test is the module's last."""
    args = [STUDY[0], "--participants", "24", *STUDY[3:]]
    whole = in_process(*args, "--workers", "1", "--out", str(tmp_path / "whole"))
    assert whole.returncode == 0, whole.stderr
    study = processes.start(*[a for a in args if a != "--quiet"], "--engine", "ray",
                            "--ray-address", cluster.address, "--out",
                            str(cluster.out / "killed"), terminal=True)
    try:
        processes.read_until(study, r"(\d+)/24 participants", count=1)
        raylet = cluster.raylet_pid(1)
        os.kill(raylet, signal.SIGKILL)
        assert processes.wait_gone({raylet}, 60.0) == set()
        assert study.wait() == 0
    finally:
        if study.poll() is None:
            study.kill()
            study.wait()
        os.close(study.terminal)
    study_folder_equal(tmp_path / "whole", cluster.out / "killed")

