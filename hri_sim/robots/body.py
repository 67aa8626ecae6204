"""A networked robot head as a session's body (hri_sim.physics.embodiment.Embodiment).

Each control step (1/3 s, on the wall clock) the gaze decision becomes a goal for the
head: the person's face, or, looking away, a point outside the cone around it drawn
as the simulated head draws it (controllers.gaze.LookAway, the original robot's rule).
The goal is clamped to the head's documented limits, and the head's target moves to
it no faster than the rate limit: the target is streamed ``samples_per_step`` times
a step and, each time, the head's pose is read back. Eye contact is measured on the
pose read back, as the simulated head's is on its eye cameras: the fraction of the
step's samples whose forward axis is within the tolerance of the face.

A robot that stops answering ends the session (hri_sim.session.loop.SessionEnded)
with the steps it completed; one that answers with an error raises its RobotError.
"""

from __future__ import annotations

import time

import numpy as np

from controllers.gaze import LookAway
from hri_sim.physics.embodiment import StepOutcome
from hri_sim.robots.reachy_mini import RobotUnreachable
from hri_sim.robots.safety import (LOST_AFTER_S, MAX_SPEED_DEG_S, RateLimiter, Watchdog,
                                   angle_between_deg, head_angles, head_direction)
from hri_sim.session.loop import SessionEnded

#: Target sent and pose read this many times a control step (15 Hz): each pair of calls
#: takes about 30-40 ms on the simulator on a loaded machine (docs/robots.md), within
#: the 67 ms between samples.
SAMPLES_PER_STEP = 5
#: Where the head looks from: the origin of the robot's frame (the neutral head's).
ORIGIN = np.zeros(3)
#: The recording's gaze arrows' length (m).
ARROW_M = 0.3


class RobotBody:
    """The robot's head, paced by ``clock`` (seconds) and ``sleep``.

    face: () -> the person's face position now, in the robot's frame (m).
    """

    world = None

    def __init__(self, robot, face, *, rng: np.random.Generator, dt: float, tolerance_deg: float,
                 samples_per_step: int = SAMPLES_PER_STEP, max_speed_deg_s: float = MAX_SPEED_DEG_S,
                 lost_after_s: float = LOST_AFTER_S, clock=time.monotonic, sleep=time.sleep):
        self.robot, self.face = robot, face
        self.dt, self.samples_per_step = float(dt), int(samples_per_step)
        self.tolerance_deg = float(tolerance_deg)
        self.look_away = LookAway(rng)
        self.limiter = RateLimiter(max_deg_s=max_speed_deg_s)
        self.lost_after_s = lost_after_s
        self.clock, self.sleep = clock, sleep
        self.t0: float | None = None
        self.watchdog: Watchdog | None = None
        self._step = 0
        self._sent: tuple[float, float] | None = None
        self._last_time = 0.0
        self._goal: tuple[float, float] | None = None
        self.counts = {"clamped_goals": 0, "rate_limited_samples": 0, "unanswered_calls": 0,
                       "ignored_targets": 0, "late_steps": 0, "steps_without_a_pose": 0}
        self.lost_after: float | None = None          # silence before the robot was given up
        self.ended: str | None = None
        # Per sample (time since the start, s), per step and per goal change.
        self.samples: dict[str, list] = {k: [] for k in (
            "t", "step", "goal_yaw", "goal_pitch", "target_yaw", "target_pitch",
            "measured_yaw", "measured_pitch", "goal_error_deg", "face_error_deg")}
        self.command_late_ms: list[float] = []
        self.changes: list[tuple[float, int]] = []    # (time, sample index) of each new goal

    def attach_recorder(self, recorder, physics_hz: float) -> None:
        """Nothing to sample for a recorder: the robot's series go in the result."""

    # -- the session's clock ----------------------------------------------------------
    def start(self) -> None:
        """Start the session's clock, from the head's pose now."""
        now = self.clock()
        self.watchdog = Watchdog(now, self.lost_after_s)
        pose = self._answered(self.robot.head_pose)
        self.limiter.target = head_angles(pose[:3, 0])
        self.t0 = self.clock()

    def _wait_until(self, t: float) -> None:
        delay = self.t0 + t - self.clock()
        if delay > 0:
            self.sleep(delay)

    def _now(self) -> float:
        return self.clock() - self.t0

    # -- one control step -------------------------------------------------------------
    def advance(self, robot_looks: int, human_looks: int) -> StepOutcome:
        if self.t0 is None:
            self.start()
        k, dt, n = self._step, self.dt, self.samples_per_step
        slot = k * dt
        self._wait_until(slot)
        late = max(0.0, self._now() - slot)
        self.command_late_ms.append(late * 1e3)
        if late > dt / n:
            self.counts["late_steps"] += 1
        face = np.asarray(self.face(), dtype=float)
        away = self.look_away.step(not robot_looks, ORIGIN, face)
        yaw, pitch = head_angles((face if away is None else away) - ORIGIN)
        yaw, pitch, clamped = self.robot.limits.clamp(yaw, pitch)
        self.counts["clamped_goals"] += int(clamped)
        goal = (yaw, pitch)
        first = len(self.samples["t"])
        if goal != self._goal:
            self.changes.append((self._now(), first))
            self._goal = goal
        in_contact = read = 0
        for j in range(n):
            self._wait_until(slot + j * dt / n)
            now = self._now()
            target, limited = self.limiter.step(goal, now - self._last_time)
            self._last_time = now
            self.counts["rate_limited_samples"] += int(limited)
            if target != self._sent:
                if self._answered(self.robot.set_target, *target) is False:
                    self.counts["ignored_targets"] += 1
                self._sent = target
            pose = self._answered(self.robot.head_pose)
            if pose is None:
                continue
            forward = pose[:3, 0]
            measured = head_angles(forward)
            face_error = angle_between_deg(forward, face - ORIGIN)
            self._record(now, k, goal, target, measured,
                         angle_between_deg(forward, head_direction(*goal)), face_error)
            read += 1
            in_contact += int(face_error <= self.tolerance_deg)
        self._step += 1
        self.counts["steps_without_a_pose"] += int(read == 0)
        contact = in_contact / read if read else 0.0        # unseen: counted as no contact
        return StepOutcome(eye_contact=contact, mutual_gaze=contact * human_looks, blinks_started=0)

    def _record(self, t, k, goal, target, measured, goal_error, face_error) -> None:
        s = self.samples
        for key, value in (("t", t), ("step", k), ("goal_yaw", goal[0]), ("goal_pitch", goal[1]),
                           ("target_yaw", target[0]), ("target_pitch", target[1]),
                           ("measured_yaw", measured[0]), ("measured_pitch", measured[1]),
                           ("goal_error_deg", goal_error), ("face_error_deg", face_error)):
            s[key].append(value)

    def _answered(self, call, *args):
        """The robot's answer to one call; None when it did not answer but may still; the
        session ends (SessionEnded) once it has not answered for ``lost_after_s``."""
        try:
            answer = call(*args)
        except RobotUnreachable as exc:
            self.counts["unanswered_calls"] += 1
            now = self.clock()
            if self.watchdog.failed(now):
                self.lost_after = self.watchdog.silent_for(now)
                self.ended = (f"the robot stopped answering at step {self._step} "
                              f"({exc}; silent for {self.lost_after:.2f} s)")
                raise SessionEnded(self.ended) from None
            return None
        self.watchdog.answered(self.clock())
        return answer

    # -- what the session reports -----------------------------------------------------
    def completed_samples(self) -> dict[str, np.ndarray]:
        """The samples of the completed steps, as arrays (a step cut short is left out)."""
        steps = np.asarray(self.samples["step"], dtype=int)
        keep = steps < self._step
        return {k: np.asarray(v, dtype=float)[keep] if k != "step" else steps[keep]
                for k, v in self.samples.items()}

    def stats(self) -> dict:
        from hri_sim.robots.statistics import robot_statistics
        return robot_statistics(self)

    def series(self) -> dict:
        """The robot's signals for a recording (hri_sim.recording.entities.log_body_series):
        per sample, with their times (s since the start) and steps, the head's angles and
        errors, and its commanded and measured gaze as arrows; the face as a point; per
        step, how late its first command left."""
        s = self.completed_samples()
        values = {f"robot/head/{name}": s[name] for name in (
            "goal_yaw", "goal_pitch", "target_yaw", "target_pitch", "measured_yaw",
            "measured_pitch", "goal_error_deg", "face_error_deg")}
        arrows = {}
        for name, (yaw, pitch), colour in (
                ("commanded", ("target_yaw", "target_pitch"), (240, 228, 66)),
                ("measured", ("measured_yaw", "measured_pitch"), (86, 180, 233))):
            vectors = [ARROW_M * head_direction(y, p) for y, p in zip(s[yaw], s[pitch])]
            arrows[f"world/robot/gaze/{name}"] = (np.reshape(vectors, (-1, 3)), colour)
        face = np.asarray(self.face(), dtype=float)
        return {"t": s["t"], "step": s["step"], "values": values, "arrows": arrows,
                "points": {"world/person": (face, (230, 97, 1))},
                "per_step": {"robot/command_late_ms":
                             np.asarray(self.command_late_ms[:self._step], dtype=float)}}
