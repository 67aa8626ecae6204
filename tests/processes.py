"""Real `hri-sim` processes for the fault tests: started, watched through their own
output (never the clock), signalled, and their descendants found."""

from __future__ import annotations

import fcntl
import os
import re
import struct
import subprocess
import sys
import termios
from pathlib import Path

from hri_sim.infra import process_tree
from tests.conftest import REPO


def start(*args: str, env: dict | None = None, terminal: bool = False,
          **kwargs) -> subprocess.Popen:
    """``hri-sim ARGS`` in its own process group, stderr piped (progress is read from it).

    terminal: stderr is a pseudo-terminal instead (read through ``proc.terminal``), as
    when a person runs it: progress bars are drawn only on a terminal."""
    command = [sys.executable, "-m", "hri_sim.cli", *args]
    env = {**os.environ, **(env or {})}
    if not terminal:
        return subprocess.Popen(command, cwd=REPO, stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, start_new_session=True, env=env, **kwargs)
    main, side = open_terminal()
    proc = subprocess.Popen(command, cwd=REPO, stdout=subprocess.DEVNULL, stderr=side,
                            start_new_session=True, env=env, **kwargs)
    os.close(side)
    proc.terminal = main
    return proc


def open_terminal() -> tuple[int, int]:
    """A pseudo-terminal 100 columns wide: (the side read by the test, the side a
    process writes to)."""
    main, side = os.openpty()
    fcntl.ioctl(side, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    return main, side


def read_until(proc: subprocess.Popen, pattern: str, count: int | None = None,
               guard_s: float | None = None) -> str:
    """Read the process's stderr until ``pattern`` appears (with its first group a
    number >= ``count``, if given); returns what was read. Fails if the process
    closes stderr first (it ended), or, with ``guard_s``, writes nothing for that long
    (a guard against a process that hangs, not a timing)."""
    import select
    seen = b""
    regex = re.compile(pattern.encode())
    fd = getattr(proc, "terminal", None)
    fd = proc.stderr.fileno() if fd is None else fd
    while True:
        if guard_s is not None:
            ready, _, _ = select.select([fd], [], [], guard_s)
            assert ready, (f"the process wrote nothing for {guard_s:g} s before {pattern!r}: "
                           f"{seen.decode(errors='replace')}")
        try:
            chunk = os.read(fd, 4096)
        except OSError:                  # a terminal whose last writer closed it
            chunk = b""
        assert chunk, f"the process ended before {pattern!r}: {seen.decode(errors='replace')}"
        seen += chunk
        matches = regex.findall(seen)
        if matches and (count is None or max(int(m) for m in matches) >= count):
            return seen.decode(errors="replace")


def descendants(pid: int) -> set[int]:
    """Every process below ``pid`` (children, theirs, ...), from /proc."""
    return process_tree.descendants(pid)


def alive(pid: int) -> bool:
    """True while ``pid`` runs (a zombie, dead but not yet reaped, counts as gone)."""
    return process_tree.running(pid)


def wait_gone(pids: set[int], limit_s: float = 300.0) -> set[int]:
    """Block until every pid has exited (pidfd events, no polling); returns those still
    running after ``limit_s``, a guard against a hung test and not a measured time."""
    import select
    fds = {}
    for pid in pids:
        try:
            fds[os.pidfd_open(pid)] = pid
        except ProcessLookupError:
            pass
    poller = select.poll()
    for fd in fds:
        poller.register(fd, select.POLLIN)
    try:
        left = dict(fds)
        while left:
            events = poller.poll(limit_s * 1e3)
            if not events:
                break
            for fd, _ in events:
                poller.unregister(fd)
                left.pop(fd, None)
        return {pid for pid in left.values() if alive(pid)}
    finally:
        for fd in fds:
            os.close(fd)


class FileEvents:
    """Linux inotify on folders (through libc): block until a name in one of them is
    created, written or renamed into it. Tests wait on the files a run writes, not on a clock."""

    IN_MODIFY, IN_CLOSE_WRITE, IN_MOVED_TO, IN_CREATE = 0x2, 0x8, 0x80, 0x100

    def __init__(self):
        import ctypes
        self._libc = ctypes.CDLL(None, use_errno=True)
        self.fd = self._libc.inotify_init()
        assert self.fd >= 0, "inotify is not available"
        self._folders: dict[int, Path] = {}

    def watch(self, folder: Path) -> None:
        mask = self.IN_CREATE | self.IN_MOVED_TO | self.IN_CLOSE_WRITE | self.IN_MODIFY
        wd = self._libc.inotify_add_watch(self.fd, os.fsencode(folder), mask)
        assert wd >= 0, f"cannot watch {folder}"
        self._folders[wd] = Path(folder)

    def wait_for(self, match) -> Path:
        """Block until an event's path satisfies ``match(path)``; returns that path."""
        import struct
        while True:
            data = os.read(self.fd, 65536)
            offset = 0
            while offset < len(data):
                wd, _mask, _cookie, size = struct.unpack_from("iIII", data, offset)
                name = data[offset + 16:offset + 16 + size].rstrip(b"\0")
                offset += 16 + size
                path = self._folders.get(wd, Path("?")) / os.fsdecode(name)
                if match(path):
                    return path

    def close(self) -> None:
        os.close(self.fd)


def await_path(base: Path, *steps) -> Path:
    """Block until a path below ``base`` exists whose successive names satisfy
    ``steps`` (predicates on a name; a folder step is entered when it appears); with
    a last step ``"modified"``, until that file is also written to."""
    events = FileEvents()
    try:
        here = Path(base)
        for i, step in enumerate(steps):
            if step == "modified":
                events.wait_for(lambda p, target=here: p == target)
                break
            events.watch(here)
            found = [p for p in here.iterdir() if step(p.name)]
            here = found[0] if found else events.wait_for(
                lambda p, folder=here, s=step: p.parent == folder and s(p.name))
        return here
    finally:
        events.close()
