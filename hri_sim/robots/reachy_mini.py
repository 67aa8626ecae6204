"""Pollen Robotics' Reachy Mini, driven over its daemon's HTTP API with ``requests``.

The daemon (``reachy-mini-daemon``, the real robot's or ``--sim``'s MuJoCo one) serves
a REST API on port 8000 (its OpenAPI at ``/openapi.json``). hri-sim uses five routes
of it, and imports nothing of the ``reachy-mini`` package (which pins MuJoCo 3.3 and
an older ``websockets``; the robot side runs in its own environment):

- ``GET /api/daemon/status``: that it is a Reachy Mini daemon, running, its version;
- ``POST /api/move/set_target``: a head pose target, taken at once (``{"status":
  "ok"}``, or ``"ignored"`` while one of the daemon's own moves runs);
- ``GET /api/state/present_head_pose?use_pose_matrix=true``: the head's pose now;
- ``POST /api/move/goto`` and ``GET /api/move/running``: a timed move (the neutral
  pose) and whether moves are still running.

Poses are in the robot's frame at the neutral head origin: x forward, y left, z up;
a pose's forward (+x) axis is where the head, and its camera, point. hri-sim sends
orientations only (yaw about z, pitch about y: positive pitch looks down, as the
daemon's roll/pitch/yaw), the head's origin kept where it is.
"""

from __future__ import annotations

import math
import time
from urllib.parse import urlsplit

import numpy as np

from hri_sim.infra.errors import SetupError
from hri_sim.robots.safety import HeadLimits

#: The limit of each call in the session's loop (a target sent, a pose read): connecting,
#: and waiting for the answer (seconds). A call on the simulator takes 13-21 ms
#: (median; p99 under 40 ms) on a loaded 2-core machine (docs/robots.md); these leave room for a robot on Wi-Fi and a
#: busy machine, and keep a robot that stopped answering noticed within a second
#: (hri_sim.robots.safety.LOST_AFTER_S).
CONNECT_TIMEOUT_S, ANSWER_TIMEOUT_S = 0.3, 0.3
#: The limit of the calls around the session (the status, the neutral move): nothing
#: waits on them but the person starting or ending the session.
SETUP_TIMEOUT_S = 2.0


class RobotError(SetupError):
    """The robot cannot be used: not reachable, not a Reachy Mini, or it answered with
    an error. The message names the robot's address and what went wrong."""


class RobotUnreachable(RobotError):
    """No answer: nothing listens at the address, or it did not answer in time."""


def check_url(url: str) -> str:
    """The daemon's base URL, e.g. http://127.0.0.1:8000 (no trailing slash); an
    InvalidInput for anything else."""
    parts = urlsplit(str(url))
    if parts.scheme not in ("http", "https") or not parts.hostname:
        raise RobotError(f"--url: expected the robot's address as http://HOST[:PORT], got {url!r}")
    try:
        parts.port
    except ValueError:
        raise RobotError(f"--url: not a port number in {url!r}") from None
    return f"{parts.scheme}://{parts.netloc}{parts.path.rstrip('/')}"


class ReachyMini:
    """One Reachy Mini daemon at ``url``; every call timed (``round_trips_ms``).

    Each call raises RobotUnreachable when nothing answers in time, and RobotError when
    the answer is an error or not what the API documents.
    """

    name = "reachy-mini"
    #: The head's documented limits (Reachy Mini SDK, "Core concepts", safety limits):
    #: pitch and roll within +-40 deg, head yaw within 65 deg of the body's (the body is
    #: never turned here, so of straight ahead).
    limits = HeadLimits(yaw_deg=65.0, pitch_deg=40.0)
    #: The neutral pose: head level, straight ahead (the SDK's INIT_HEAD_POSE).
    neutral = (0.0, 0.0)

    def __init__(self, url: str):
        import requests
        self.url = check_url(url)
        self._http = requests.Session()
        self._requests = requests
        self.round_trips_ms: dict[str, list[float]] = {"pose": [], "target": []}
        self.version: str | None = None

    # -- the routes -------------------------------------------------------------------
    def connect(self) -> dict:
        """Check that a running Reachy Mini daemon answers; returns its status."""
        status = self._call("GET", "/api/daemon/status", timeout=SETUP_TIMEOUT_S)
        if not isinstance(status, dict) or "robot_name" not in status or "state" not in status:
            raise RobotError(f"robot at {self.url}: /api/daemon/status is not a Reachy Mini "
                             f"daemon's answer")
        if status.get("state") != "running":
            error = status.get("error") or (status.get("backend_status") or {}).get("error")
            raise RobotError(f"robot at {self.url}: the daemon is {status.get('state')!r}, not "
                             f"running{f' ({error})' if error else ''}")
        self.version = status.get("version")
        return status

    def head_pose(self) -> np.ndarray:
        """The head's present pose, a 4x4 matrix in the robot's frame."""
        t0 = time.perf_counter()
        answer = self._call("GET", "/api/state/present_head_pose",
                            params={"use_pose_matrix": "true"})
        self.round_trips_ms["pose"].append((time.perf_counter() - t0) * 1e3)
        try:
            pose = np.array(answer["m"], dtype=float).reshape(4, 4)
        except (TypeError, KeyError, ValueError):
            raise RobotError(f"robot at {self.url}: the head pose is not a 4x4 matrix") from None
        if not np.all(np.isfinite(pose)):
            raise RobotError(f"robot at {self.url}: the head pose is not finite")
        return pose

    def set_target(self, yaw_deg: float, pitch_deg: float) -> bool:
        """Aim the head now (yaw left-positive, pitch down-positive, degrees); False when
        the daemon ignored it (one of its own moves was running)."""
        t0 = time.perf_counter()
        answer = self._call("POST", "/api/move/set_target",
                            json={"target_head_pose": _pose(yaw_deg, pitch_deg)})
        self.round_trips_ms["target"].append((time.perf_counter() - t0) * 1e3)
        return not (isinstance(answer, dict) and answer.get("status") == "ignored")

    def goto(self, yaw_deg: float, pitch_deg: float, duration_s: float) -> None:
        """A smooth (minimum-jerk) move to the pose, run by the daemon."""
        self._call("POST", "/api/move/goto", timeout=SETUP_TIMEOUT_S,
                   json={"head_pose": _pose(yaw_deg, pitch_deg), "duration": duration_s})

    def moves_running(self) -> int:
        """How many of the daemon's timed moves are running."""
        answer = self._call("GET", "/api/move/running", timeout=SETUP_TIMEOUT_S)
        if not isinstance(answer, list):
            raise RobotError(f"robot at {self.url}: /api/move/running is not a list")
        return len(answer)

    def close(self) -> None:
        self._http.close()

    # -- one call ---------------------------------------------------------------------
    def _call(self, method: str, route: str, timeout: float | None = None, **kwargs):
        requests = self._requests
        limits = (CONNECT_TIMEOUT_S, ANSWER_TIMEOUT_S) if timeout is None else timeout
        try:
            answer = self._http.request(method, self.url + route, timeout=limits, **kwargs)
        except (requests.ConnectionError, requests.Timeout) as exc:
            raise RobotUnreachable(f"robot at {self.url}: no answer to {method} {route} "
                                   f"({_why(exc)})") from None
        except requests.RequestException as exc:
            raise RobotError(f"robot at {self.url}: {method} {route} failed "
                             f"({type(exc).__name__})") from None
        if answer.status_code >= 400:
            raise RobotError(f"robot at {self.url}: {method} {route} answered "
                             f"{answer.status_code} {answer.reason}{_detail(answer)}")
        try:
            return answer.json()
        except ValueError:
            raise RobotError(f"robot at {self.url}: {method} {route} did not answer JSON "
                             f"(is it a Reachy Mini daemon?)") from None


def _pose(yaw_deg: float, pitch_deg: float) -> dict:
    """The daemon's XYZRPYPose (metres, radians) of a head orientation."""
    return {"x": 0.0, "y": 0.0, "z": 0.0, "roll": 0.0,
            "pitch": math.radians(pitch_deg), "yaw": math.radians(yaw_deg)}


def _why(exc: Exception) -> str:
    """A connection failure in a few words."""
    text = str(exc).lower()
    if "timed out" in text or "timeout" in type(exc).__name__.lower():
        return "timed out"
    if "refused" in text:
        return "connection refused"
    if "name or service not known" in text or "nodename" in text or "resolve" in text:
        return "unknown host"
    return "connection failed"


def _detail(answer) -> str:
    """The daemon's own one-line reason for an error, when it gives one (FastAPI's
    ``detail``)."""
    try:
        detail = answer.json().get("detail")
    except (ValueError, AttributeError):
        return ""
    if isinstance(detail, str) and detail.strip():
        return f": {detail.strip().splitlines()[0][:200]}"
    return ""


#: The robots ``hri-sim robot --robot`` drives, by name.
ROBOTS = {ReachyMini.name: ReachyMini}
