"""Shared fixtures: the vendored 2016 logs, random MPC start states, and the check
that no process a test started outlives the test session."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

# A suite started in the background by a shell without job control (`make test &`,
# nohup) inherits SIGINT ignored, and so would every hri-sim process a test starts:
# the tests that press Ctrl-C would then wait for an interruption that cannot come.
# A handler here is reset to the default in each child at exec, as in a terminal.
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

REPO = Path(__file__).resolve().parents[1]
LOG_DIR = REPO / "tests" / "fixtures" / "mpc_hri_2016"
HEADER_ONLY_LOG = LOG_DIR / "2016-10-2_12-53-44.txt"
TUNING_LOG = LOG_DIR / "2016-10-2_18-44-59.txt"     # other settings, last line truncated
REGULAR_LOGS = sorted(p for p in LOG_DIR.glob("*.txt") if p not in (HEADER_ONLY_LOG, TUNING_LOG))

#: The tests against the real Reachy Mini daemon need it installed in its own
#: environment and a network namespace of their own: `make test-robot` (opt-in in
#: .ci/run) sets that up and names the daemon in HRI_SIM_REACHY_DAEMON; elsewhere the
#: file is not collected (never collected and skipped: with the variable, all of it runs).
collect_ignore = [] if os.environ.get("HRI_SIM_REACHY_DAEMON") else ["test_robot_reachy.py"]


def random_solve_inputs(seed: int, n: int):
    """Carried states spread over what sessions visit, for backend comparisons."""
    from controllers.eye_contact import SolveInput
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        connection = rng.uniform(0, 100)
        out.append(SolveInput(connection=connection, awkwardness=rng.uniform(0, 100),
                              duration=int(rng.integers(0, 31)) / 3.0,
                              threshold=connection / 12 + 3 + rng.uniform(-0.3, 0.3),
                              human_gaze=int(rng.integers(2)), switched=int(rng.integers(2))))
    return out


#: PR_SET_CHILD_SUBREAPER (linux/prctl.h): orphans below this process are reparented
#: to it instead of to init.
_PR_SET_CHILD_SUBREAPER = 36
#: How long the session's end waits for processes that are still exiting (a study's
#: workers stopped with it, say) before it calls them left over: a guard against a hang,
#: not a timing; a process that was really left behind never exits by itself.
LEFTOVER_GUARD_S = 60.0


def _become_subreaper() -> None:
    import ctypes
    libc = ctypes.CDLL(None, use_errno=True)
    assert libc.prctl(_PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) == 0, "prctl(PR_SET_CHILD_SUBREAPER)"


def _close_kept_children() -> None:
    """What this process keeps running on purpose until it exits, stopped as its exit
    would: the render pools hri-sim keeps for the next session, and multiprocessing's
    resource tracker."""
    import sys
    render_pool = sys.modules.get("hri_sim.physics.render_pool")
    if render_pool is not None:
        render_pool._close_shared()
    from multiprocessing import resource_tracker
    resource_tracker._resource_tracker._stop()


def _command_line(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(
            errors="replace").strip()[:200]
    except OSError:
        return "?"


def _reap_zombies() -> None:
    """Orphans that ended below this process (it is their subreaper) are reaped here."""
    while True:
        try:
            pid, _ = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return


@pytest.fixture(scope="session", autouse=True)
def no_process_outlives_the_tests():
    """Every process a test starts is stopped by the test: when the session ends (each
    pytest-xdist worker's own session), no descendant of this process is left. This
    process is made a child subreaper first, so that a process whose parent was stopped
    without it (the `rerun` binary below its Python wrapper, say) stays in its tree and
    is found too. Leftovers are listed, killed by their PIDs, and fail the session."""
    from tests.processes import alive, descendants, wait_gone
    _become_subreaper()
    yield
    _close_kept_children()
    left = wait_gone({pid for pid in descendants(os.getpid()) if alive(pid)}, LEFTOVER_GUARD_S)
    described = [f"{pid}: {_command_line(pid)}" for pid in sorted(left)]
    for pid in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    wait_gone(left, LEFTOVER_GUARD_S)
    _reap_zombies()
    assert not left, "processes the tests started are still running: " + "; ".join(described)
