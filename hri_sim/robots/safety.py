"""Keeping a real head safe: its documented limits, a rate limit on its targets, the
neutral pose it is sent to whenever a session ends, and the watchdog that notices a
robot that stopped answering.

Angles are the head's yaw (left-positive, about z) and pitch (down-positive, about
y), in degrees, as the robot's own API takes them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from controllers.errors import InvalidInput
from controllers.gaze import direction_of, pan_tilt_of

#: A robot is given up on when none of its calls has been answered for this long
#: (seconds): with each call limited to well under it (CONNECT_TIMEOUT_S +
#: ANSWER_TIMEOUT_S in hri_sim.robots.reachy_mini), a robot that went away is noticed
#: within a second.
LOST_AFTER_S = 0.6

#: The fastest the head's target may move (deg/s). The Reachy Mini simulator's head,
#: given a 20 deg step at once, is within 5 deg of it 0.44 s later (median, ``hri-sim
#: bench robot``, docs/robots.md), under 40 deg/s on average; the limit, three times
#: that, costs the head little (0.52 s streamed) and stops a target from jumping on a
#: real head (a step straight to the limits).
MAX_SPEED_DEG_S = 120.0


@dataclass(frozen=True)
class HeadLimits:
    """The head's range: |yaw| <= yaw_deg, |pitch| <= pitch_deg (degrees)."""

    yaw_deg: float
    pitch_deg: float

    def clamp(self, yaw: float, pitch: float) -> tuple[float, float, bool]:
        """The nearest pose within the limits, and whether it had to move."""
        y = min(max(yaw, -self.yaw_deg), self.yaw_deg)
        p = min(max(pitch, -self.pitch_deg), self.pitch_deg)
        return y, p, (y, p) != (yaw, pitch)

    def check(self, yaw: float, pitch: float, what: str) -> None:
        """Refuse, in one line, a pose outside the limits."""
        if not (math.isfinite(yaw) and math.isfinite(pitch)):
            raise InvalidInput(f"{what}: not a finite head pose")
        if abs(yaw) > self.yaw_deg or abs(pitch) > self.pitch_deg:
            raise InvalidInput(
                f"{what}: the head would have to turn to yaw {yaw:.1f} deg, pitch {pitch:.1f} "
                f"deg, outside its limits (yaw within +-{self.yaw_deg:g}, pitch within "
                f"+-{self.pitch_deg:g} deg)")


def head_angles(direction: np.ndarray) -> tuple[float, float]:
    """(yaw, pitch) in degrees that point the head's forward axis along ``direction``."""
    pan, tilt = pan_tilt_of(direction)
    return math.degrees(pan), -math.degrees(tilt)


def head_direction(yaw: float, pitch: float) -> np.ndarray:
    """The unit forward axis of a head at (yaw, pitch) degrees: head_angles' inverse."""
    return direction_of(math.radians(yaw), -math.radians(pitch))


def angle_between_deg(a: np.ndarray, b: np.ndarray) -> float:
    """The angle between two directions, in degrees."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    cos = float(a @ b) / (float(np.linalg.norm(a)) * float(np.linalg.norm(b)))
    return math.degrees(math.acos(min(1.0, max(-1.0, cos))))


class RateLimiter:
    """A head target that moves towards its goal at most ``max_deg_s`` (in the
    yaw-pitch plane), one call per interval of ``dt`` seconds."""

    def __init__(self, max_deg_s: float, start: tuple[float, float] = (0.0, 0.0)):
        if not (math.isfinite(max_deg_s) and max_deg_s > 0):
            raise InvalidInput(f"max speed: expected a positive number of deg/s, got {max_deg_s!r}")
        self.max_deg_s = float(max_deg_s)
        self.target = (float(start[0]), float(start[1]))

    def step(self, goal: tuple[float, float], dt: float) -> tuple[tuple[float, float], bool]:
        """The target after ``dt`` seconds of moving towards ``goal``, and whether the
        limit held it back."""
        (y0, p0), (y1, p1) = self.target, goal
        dy, dp = y1 - y0, p1 - p0
        distance = math.hypot(dy, dp)
        reach = self.max_deg_s * max(dt, 0.0)
        if distance <= reach:
            self.target = (float(y1), float(p1))
            return self.target, False
        share = reach / distance
        self.target = (y0 + dy * share, p0 + dp * share)
        return self.target, True


class Watchdog:
    """Whether the robot still answers: ``answered(now)`` on every answer;
    ``lost(now)`` is True once none came for ``lost_after_s``."""

    def __init__(self, now: float, lost_after_s: float = LOST_AFTER_S):
        self.lost_after_s = float(lost_after_s)
        self.last_answer = float(now)
        self.failures = 0

    def answered(self, now: float) -> None:
        self.last_answer = float(now)

    def failed(self, now: float) -> bool:
        """A call went unanswered at ``now``; True when the robot counts as lost."""
        self.failures += 1
        return self.silent_for(now) >= self.lost_after_s

    def silent_for(self, now: float) -> float:
        return float(now) - self.last_answer
