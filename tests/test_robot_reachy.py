"""``hri-sim robot`` against the real Reachy Mini daemon in its own MuJoCo simulation
(``reachy-mini-daemon --sim --headless``), started and stopped by PID here.

Run by ``make test-robot`` (which ``.ci/run`` calls): it installs ``reachy-mini[mujoco]``
into a virtual environment of its own (.venv-reachy: it pins MuJoCo 3.3 and an older
websockets than hri-sim's), and runs this file inside a network namespace with only
loopback (``unshare --net``): the daemon announces itself by mDNS, and nothing may
leave the machine. HRI_SIM_REACHY_DAEMON names the daemon's executable; without it
this file is not collected (tests/conftest.py), and with it every test here runs:
none skips.

Real time: a 60 s session, and one whose robot is killed mid-way. The daemon's
readiness and the session's progress are read from the daemon's own log lines (its
access log: one line a call), never from a clock.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import threading

import numpy as np
import pytest

from hri_sim.recording.reader import read_recording
from hri_sim.robots.reachy_mini import ReachyMini
from hri_sim.robots.safety import head_angles
from hri_sim.robots.statistics import SETTLE_S
from tests.cli import run_cli
from tests.processes import start, wait_gone

pytestmark = pytest.mark.slow

DAEMON = os.environ.get("HRI_SIM_REACHY_DAEMON", "")
URL = "http://127.0.0.1:8000"
#: The issue's bar: of the steps at least the stated settling time after their goal,
#: this share ends with the head within the eye-contact tolerance of it.
FOLLOWING_FLOOR = 0.9


class Daemon:
    """One reachy-mini-daemon --sim --headless on 127.0.0.1:8000, its log lines read by
    a thread; ``wait_for(text, count)`` blocks until that many lines contain text."""

    def __init__(self, log_path):
        self.lines: list[str] = []
        self._changed = threading.Condition()
        self.log = open(log_path, "w", encoding="utf-8")
        self.proc = subprocess.Popen(
            [DAEMON, "--sim", "--headless", "--fastapi-host", "127.0.0.1"],
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            start_new_session=True, env={**os.environ, "DO_NOT_TRACK": "1"})
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for raw in self.proc.stdout:
            line = raw.decode("utf-8", "replace")
            self.log.write(line)
            with self._changed:
                self.lines.append(line)
                self._changed.notify_all()
        with self._changed:
            self.lines.append(None)                  # the end of its output
            self._changed.notify_all()

    def count(self, text: str) -> int:
        return sum(1 for line in self.lines if line is not None and text in line)

    def wait_for(self, text: str, count: int = 1, client: subprocess.Popen | None = None) -> None:
        """Until ``count`` lines contain ``text``; fails if the daemon exits first, or the
        ``client`` process does (its exit wakes the wait: a thread waits on it)."""
        if client is not None:
            threading.Thread(target=self._notify_on_exit, args=(client,), daemon=True).start()
        with self._changed:
            while self.count(text) < count:
                assert None not in self.lines, f"the daemon exited:\n{''.join(self.lines[:-1])}"
                assert client is None or client.poll() is None, \
                    f"hri-sim exited first ({client.returncode})"
                self._changed.wait()

    def _notify_on_exit(self, proc: subprocess.Popen) -> None:
        proc.wait()
        with self._changed:
            self._changed.notify_all()

    def stop(self) -> None:
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
        self.proc.wait(timeout=120)                  # a guard against a hang
        self._reader.join(timeout=120)
        self.proc.stdout.close()
        self.log.close()


@pytest.fixture
def daemon(tmp_path):
    assert DAEMON and os.access(DAEMON, os.X_OK), \
        "HRI_SIM_REACHY_DAEMON: the reachy-mini-daemon executable (make test-robot sets it)"
    assert [name for _, name in socket.if_nameindex()] == ["lo"], \
        "run inside a network namespace with only loopback (make test-robot does)"
    d = Daemon(tmp_path / "daemon.log")
    try:
        d.wait_for("Uvicorn running on")
        yield d
    finally:
        d.stop()
        wait_gone({d.proc.pid})


def test_a_minute_on_the_reachy_simulator_follows_the_commanded_gaze(daemon, tmp_path):
    """60 s of the default MPC policy and a synthetic person: every step completed, the
    head read back within the tolerance of its goal on >= 90 % of the steps that end
    the stated settling time after it, and left in the neutral pose."""
    out = tmp_path / "robot"
    run = run_cli("robot", "--url", URL, "--seconds", "60", "--seed", "3", "--out", out,
                  "--json")
    assert run.returncode == 0, run.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["robot_version"] and summary["ended_early"] is None
    assert summary["robot_samples"] == 180 * 5 and summary["robot_steps_without_a_pose"] == 0
    assert summary["robot_settle_s_stated"] == SETTLE_S
    assert summary["robot_settled_steps"] >= 100, summary
    assert summary["robot_following_settled"] >= FOLLOWING_FLOOR, summary
    assert summary["robot_goals"] >= 2                # the policy looked and looked away
    assert 0 < summary["robot_gaze_commanded"] < 1
    assert summary["robot_unanswered_calls"] == 0 and summary["robot_clamped_goals"] == 0
    recording = read_recording(out / "robot.rrd")
    measured = recording.series["robot/head/measured_yaw"]
    assert len(measured.steps) == 900
    assert len(recording.scalar("robot/gaze_commanded")) == 180
    robot = ReachyMini(URL)                           # the head, back in the neutral pose
    try:
        yaw, pitch = head_angles(robot.head_pose()[:3, 0])
    finally:
        robot.close()
    assert np.hypot(yaw, pitch) < 3.0, (yaw, pitch)


def test_the_robot_killed_mid_session_ends_it_with_what_it_has(daemon, tmp_path):
    """The daemon killed (SIGKILL, by PID) once it has taken 60 targets: the session
    notices within a second, writes its files with the steps it completed, says that
    the head could not be sent to the neutral pose, and exits 1 (ended early)."""
    out = tmp_path / "robot"
    proc = start("robot", "--url", URL, "--seconds", "60", "--out", str(out), "--json")
    try:
        daemon.wait_for('"POST /api/move/set_target', 60, client=proc)
        os.killpg(daemon.proc.pid, signal.SIGKILL)
        _, err = proc.communicate(timeout=300)        # a guard against a hang
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    wait_gone({proc.pid})
    err = err.decode()
    assert proc.returncode == 1, err
    assert "Traceback" not in err
    assert "could not be sent to the neutral pose" in err
    summary = json.loads((out / "summary.json").read_text())
    assert "stopped answering" in summary["ended_early"]
    assert summary["robot_lost_after_s"] <= 1.0
    assert 0 < summary["robot_samples"] < 900
    assert summary["robot_unanswered_calls"] >= 1     # the calls before it was given up
    steps = read_recording(out / "robot.rrd").series["robot/head/measured_yaw"].steps
    assert len(steps) == summary["robot_samples"]     # of the steps completed
