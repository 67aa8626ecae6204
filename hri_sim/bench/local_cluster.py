"""A Ray cluster of several nodes on this one machine, started and stopped by PID.

``bench study --engine ray`` compares a study on such a cluster with the local engine
on the same cores, and the cluster tests run studies on one. Each node is its own
``ray start --block`` (a head, then workers joining it by address): separate raylets,
each with its own CPUs, on 127.0.0.1 only, every port chosen free (other runs on the
machine may run Ray too). ``--block`` keeps each node's ``ray start`` in the foreground,
so the cluster owns its PID and its process group, and stopping the cluster stops them
by PID, never by ``ray stop`` (which stops every Ray on the machine).

A worker node may be given a private view of some folders: it then runs in a mount
namespace of its own (``unshare --mount``, as root) with an empty tmpfs over each, so
that a task which wrote to one of them directly would write where the driver never
sees it.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
from pathlib import Path

from hri_sim.infra.process_tree import (command_line, cpu_seconds, descendants, name, pids,
                                        running)

#: What ``ray start --block`` prints once its node runs (Ray 2.x).
STARTED = re.compile(rb"Ray runtime started")


def free_port() -> int:
    """A TCP port on 127.0.0.1 nothing listens on now."""
    return free_ports(1)[0]


def free_ports(count: int, taken: tuple[int, ...] = ()) -> list[int]:
    """``count`` different TCP ports on 127.0.0.1 that nothing listens on now, none of
    them in ``taken``. The sockets are held until all are chosen: a port released
    before the next is asked for may be handed out again (two of a node's components
    given one port, and the node refuses to start)."""
    held: list[socket.socket] = []
    ports: list[int] = []
    try:
        while len(ports) < count:
            s = socket.socket()
            held.append(s)
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
            if port not in taken:
                ports.append(port)
    finally:
        for s in held:
            s.close()
    return ports


def ray_executable() -> str:
    """The ``ray`` command of this Python's environment."""
    here = Path(sys.executable).with_name("ray")
    found = str(here) if here.exists() else shutil.which("ray")
    if found is None:
        from hri_sim.infra.errors import SetupError
        raise SetupError("a local Ray cluster needs Ray (pip install 'hri-sim[ray]')")
    return found


class LocalCluster:
    """``nodes`` Ray nodes of ``cpus`` CPUs each on this machine: ``start()``, then
    ``address`` for the driver, ``raylet_pid(i)`` for node i's raylet, ``stop()``.

    private: folders a worker node (not the head) sees as empty tmpfs of its own.
    env: extra environment of every node (what their Ray workers inherit)."""

    def __init__(self, nodes: int = 2, cpus: int = 1, private: tuple[Path, ...] = (),
                 env: dict | None = None):
        self.nodes, self.cpus, self.private = nodes, cpus, tuple(Path(p) for p in private)
        self.env = {**os.environ, **(env or {}), "RAY_USAGE_STATS_ENABLED": "0"}
        self.env.pop("RAY_ADDRESS", None)
        # Short: Ray's socket paths live below it (a Unix socket path is at most 107 bytes).
        self.temp_dir = tempfile.mkdtemp(prefix="ray", dir="/tmp")
        self.port = free_port()
        self.address = f"127.0.0.1:{self.port}"
        self.procs: list[subprocess.Popen] = []

    def __enter__(self) -> "LocalCluster":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def _node_command(self, head: bool) -> list[str]:
        components = ("--node-manager-port", "--object-manager-port", "--metrics-export-port",
                      "--dashboard-agent-listen-port", "--dashboard-agent-grpc-port",
                      "--runtime-env-agent-port")
        chosen = free_ports(len(components), taken=(self.port,))
        ports = [item for pair in zip(components, chosen) for item in pair]
        # 0 and 0: each Ray worker binds a port the system chooses.
        ports += ["--min-worker-port", 0, "--max-worker-port", 0]
        if head:
            role = ["--head", "--port", self.port,
                    "--include-dashboard", "false", "--temp-dir", self.temp_dir]
        else:
            role = ["--address", self.address]
        return [ray_executable(), "start", "--block", "--node-ip-address", "127.0.0.1",
                "--num-cpus", self.cpus, "--disable-usage-stats", *role,
                *map(str, ports)]

    def start(self) -> "LocalCluster":
        try:
            for i in range(self.nodes):
                command = [str(a) for a in self._node_command(head=i == 0)]
                if i > 0 and self.private:
                    mounts = " && ".join(f"mount -t tmpfs none {shlex.quote(str(p))}"
                                         for p in self.private)
                    command = ["unshare", "--mount", "--propagation", "private", "sh", "-c",
                               f"{mounts} && exec {shlex.join(command)}"]
                proc = subprocess.Popen(command, stdout=subprocess.PIPE,
                                        stderr=subprocess.STDOUT, env=self.env,
                                        start_new_session=True)
                self.procs.append(proc)
                self._wait_started(proc, i)
        except BaseException:
            self.stop()
            raise
        return self

    def _wait_started(self, proc: subprocess.Popen, i: int) -> None:
        """Read the node's output until it says it runs (it fails if the node ends)."""
        seen = b""
        while not STARTED.search(seen):
            chunk = os.read(proc.stdout.fileno(), 65536)
            if not chunk:
                from hri_sim.infra.errors import SetupError
                tail = seen.decode(errors="replace").strip().splitlines()[-5:]
                raise SetupError(f"Ray node {i} did not start: {' / '.join(tail)}")
            seen += chunk
        # Its further output is not read: it goes to a file, so the node never blocks on a
        # full pipe.
        log = open(Path(self.temp_dir) / f"node-{i}.out", "wb")
        threading_drain(proc.stdout, log)

    def raylet_pid(self, node: int) -> int:
        """The PID of node ``node``'s raylet (a process below its ``ray start``)."""
        for pid in descendants(self.procs[node].pid):
            if name(pid) == "raylet":
                return pid
        raise LookupError(f"node {node} has no raylet running")

    def processes(self) -> set[int]:
        """Every process of the cluster still running: its nodes' and all below them,
        and any other process whose command line names its temporary folder."""
        found = set()
        for proc in self.procs:
            if proc.poll() is None:
                found.add(proc.pid)
            found |= descendants(proc.pid)
        found |= {pid for pid in pids() if self.temp_dir in command_line(pid)}
        return {pid for pid in found if running(pid)}

    def cpu_seconds(self) -> float:
        """CPU seconds the cluster's running processes have used (with the children they
        waited for): its daemons and its Ray workers."""
        return sum(cpu_seconds(pid) for pid in self.processes())

    def stop(self) -> set[int]:
        """Every process of the cluster stopped by its PID (SIGKILL: a benchmark's or a
        test's cluster keeps nothing worth a clean exit), and its temporary folder
        removed; the processes still running after the guard (a hang, not a timing) are
        returned, none when all went."""
        for pid in self.processes():
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for proc in self.procs:
            proc.wait()
        left = _wait_gone(self.processes(), 60.0)
        shutil.rmtree(self.temp_dir, ignore_errors=True)
        return left


def threading_drain(stream, sink) -> None:
    """Copy ``stream`` to ``sink`` on a daemon thread until it closes."""
    import threading

    def drain() -> None:
        with sink:
            for chunk in iter(lambda: stream.read1(65536), b""):
                sink.write(chunk)
    threading.Thread(target=drain, daemon=True).start()


def _wait_gone(waiting: set[int], limit_s: float) -> set[int]:
    """Block until every pid has exited (pidfd events); returns those still running
    after ``limit_s``."""
    import select
    import time
    deadline = time.monotonic() + limit_s
    fds = []
    for pid in waiting:
        try:
            fds.append(os.pidfd_open(pid))
        except ProcessLookupError:
            pass
    try:
        for fd in fds:
            select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
    finally:
        for fd in fds:
            os.close(fd)
    return {pid for pid in waiting if running(pid)}
