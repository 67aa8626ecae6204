"""The processes of this machine, from Linux's /proc: which run below a process, which
still run, what they are. Used to stop what a run started by PID (a local Ray
cluster's daemons, hri_sim.bench.local_cluster) and to check that nothing is left."""

from __future__ import annotations

from pathlib import Path


def _stat(pid: int) -> list[str] | None:
    """/proc/PID/stat's fields after the command name (state, parent, ...), or None."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return text.rsplit(")", 1)[1].split()


def running(pid: int) -> bool:
    """True while ``pid`` runs (a zombie, dead but not yet reaped, counts as gone)."""
    stat = _stat(pid)
    return stat is not None and stat[0] != "Z"


def name(pid: int) -> str:
    """The process's command name (/proc/PID/comm), "" if it is gone."""
    try:
        return Path(f"/proc/{pid}/comm").read_text().strip()
    except OSError:
        return ""


def command_line(pid: int) -> str:
    """The process's arguments joined by spaces, "" if it is gone."""
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(
            errors="replace")
    except OSError:
        return ""


def pids() -> list[int]:
    """Every process of the machine (this PID namespace)."""
    return [int(entry.name) for entry in Path("/proc").iterdir() if entry.name.isdigit()]


def descendants(pid: int) -> set[int]:
    """Every process below ``pid`` (children, theirs, ...)."""
    children: dict[int, list[int]] = {}
    for child in pids():
        if (stat := _stat(child)) is not None:
            children.setdefault(int(stat[1]), []).append(child)
    found, todo = set(), [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


def cpu_seconds(pid: int) -> float:
    """CPU seconds (user + sys) of the process and of its children it has waited for;
    0 if it is gone."""
    import os
    stat = _stat(pid)
    if stat is None:
        return 0.0
    # utime, stime, cutime, cstime: /proc/PID/stat's fields 14-17 (proc(5)), here 11-14.
    return sum(int(v) for v in stat[11:15]) / os.sysconf("SC_CLK_TCK")
