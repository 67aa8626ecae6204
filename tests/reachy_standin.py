"""A stand-in for a Reachy Mini daemon: a real HTTP server, in a thread of the test's
process, answering the five routes hri-sim uses as the daemon documents them
(reachy_mini 1.13's OpenAPI), for the tests that need a robot to misbehave on cue:
answer with an error, stop answering, or have the process driving it interrupted,
after a given number of targets (a count, never a time). Its head follows each target
halfway on every pose read. The tests against the real daemon, in its own MuJoCo
simulation, are tests/test_robot_reachy.py (``make test-robot``).
"""

from __future__ import annotations

import json
import math
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from urllib.parse import urlsplit

import numpy as np


def pose_matrix(yaw_deg: float, pitch_deg: float) -> list[float]:
    """The daemon's 4x4 head pose (xyz Euler: yaw about z, pitch about y), flattened."""
    y, p = math.radians(yaw_deg), math.radians(pitch_deg)
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    m = np.eye(4)
    m[:3, :3] = rz @ ry
    return m.ravel().tolist()


class StandIn:
    """The stand-in, listening on 127.0.0.1 (``url``) until ``stop()``.

    after_targets: {n: action} run when the n-th target arrives (in the server's
    thread): ``"stop"`` (it stops listening: connection refused from then on),
    ``"error"`` (that target and every target after are answered 500), or a callable;
    after_reads: the same, on the n-th pose read.
    status: the answer to /api/daemon/status (None: 404, as a server that is not a
    Reachy Mini's).
    """

    def __init__(self, after_targets: dict | None = None, after_reads: dict | None = None,
                 status: dict | None | str = "running"):
        self.targets: list[tuple[float, float]] = []      # (yaw, pitch) deg, as received
        self.gotos: list[tuple[float, float, float]] = []  # (yaw, pitch, duration)
        self.pose = (0.0, 0.0)
        self.goal = (0.0, 0.0)
        self.reads = 0
        self.erroring = False
        self.after_targets = dict(after_targets or {})
        self.after_reads = dict(after_reads or {})
        self.status = ({"type": "daemon_status", "robot_name": "reachy_mini", "state": "running",
                        "version": "stand-in", "error": None}
                       if status == "running" else status)
        standin = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"           # connections kept, as uvicorn's
            # An answer in one write, sent at once (headers and body written apart would
            # wait on the client's delayed acknowledgement, 40 ms a call).
            wbufsize = -1
            disable_nagle_algorithm = True

            def log_message(self, *args):
                pass

            def do_GET(self):
                standin._answer(self, "GET")

            def do_POST(self):
                standin._answer(self, "POST")

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.server.daemon_threads = True
        self.url = f"http://127.0.0.1:{self.server.server_address[1]}"
        self._thread = threading.Thread(target=self.server.serve_forever, daemon=True)
        self._thread.start()
        self._stopped = False

    def stop(self) -> None:
        """Stop listening (idempotent): calls are refused from now on."""
        if not self._stopped:
            self._stopped = True
            threading.Thread(target=self.server.shutdown).start()
            self.server.socket.close()

    def close(self) -> None:
        self.stop()
        self._thread.join()
        self.server.server_close()

    # -- the routes -------------------------------------------------------------------
    def _answer(self, handler, method: str) -> None:
        route = urlsplit(handler.path).path
        length = int(handler.headers.get("Content-Length") or 0)
        body = json.loads(handler.rfile.read(length) or b"null") if length else None
        if (method, route) == ("GET", "/api/daemon/status"):
            return self._send(handler, 404 if self.status is None else 200,
                              self.status or {"detail": "Not Found"})
        if (method, route) == ("GET", "/api/state/present_head_pose"):
            self.reads += 1
            if self._act(self.after_reads.get(self.reads), handler):
                return None
            (y0, p0), (y1, p1) = self.pose, self.goal
            self.pose = ((y0 + y1) / 2, (p0 + p1) / 2)
            return self._send(handler, 200, {"m": pose_matrix(*self.pose)})
        if (method, route) == ("POST", "/api/move/set_target"):
            p = body["target_head_pose"]
            self.goal = (math.degrees(p["yaw"]), math.degrees(p["pitch"]))
            self.targets.append(self.goal)
            if self._act(self.after_targets.get(len(self.targets)), handler):
                return None
            if self.erroring:
                return self._send(handler, 500, {"detail": "stand-in: internal error"})
            return self._send(handler, 200, {"status": "ok"})
        if (method, route) == ("POST", "/api/move/goto"):
            p = body["head_pose"]
            self.goal = self.pose = (math.degrees(p["yaw"]), math.degrees(p["pitch"]))
            self.gotos.append((*self.goal, body["duration"]))
            return self._send(handler, 200, {"uuid": "00000000-0000-0000-0000-000000000000"})
        if (method, route) == ("GET", "/api/move/running"):
            return self._send(handler, 200, [])
        return self._send(handler, 404, {"detail": "Not Found"})

    def _act(self, action, handler) -> bool:
        """Run a cue's action; True when the call is to go unanswered."""
        if action == "stop":
            self.stop()
            handler.close_connection = True
            return True                     # the connection is dropped unanswered
        if action == "error":
            self.erroring = True
        elif callable(action):
            action()
        return False

    @staticmethod
    def _send(handler, code: int, payload) -> None:
        data = json.dumps(payload).encode()
        handler.send_response(code)
        handler.send_header("Content-Type", "application/json")
        handler.send_header("Content-Length", str(len(data)))
        handler.end_headers()
        handler.wfile.write(data)


class VirtualClock:
    """A clock that moves only when slept on: a session paced by it runs as fast as its
    calls do, and its times are exact."""

    def __init__(self):
        self.now = 0.0

    def __call__(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += max(0.0, seconds)
