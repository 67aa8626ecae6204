"""The motion layer: how the head moves to the gaze targets the gaze controller plans.

Between the gaze decision (a point to look at, turned into neck and eye targets by
controllers.gaze.GazeController) and the PD (controllers.pd) that drives the joints,
the motion layer says how the joints get there:

- ``step``: the targets jump; the PD moves as fast as it can (about 20 deg in 51 ms
  for the eyes, whatever the amplitude). The original robot, and hri-sim before this
  layer.
- ``human``: a gaze shift with human kinematics (``HumanMotion``). The gaze, each
  eye's line of sight in the head's base frame, follows a saccade of the main
  sequence (controllers.main_sequence: duration and peak velocity from the amplitude,
  a skewed bell-shaped velocity); the head makes its amplitude-dependent share of the
  shift on a slower minimum-jerk trajectory that starts with the saccade; the eyes in
  the head are the gaze minus the head, so that once the saccade has landed they
  counter-rotate while the head finishes (the vestibulo-ocular reflex: the gaze stays
  on the target). A target that moves by less than ``smooth_limit_deg`` (a drifting
  look-away target, a face that moved a little) is followed smoothly over the
  control step instead of by a saccade. Large shifts may come with a blink
  (``GazeShift.blink``).

Angles in the joint space of controllers.gaze: a gaze is (pan, tilt) per eye, the
neck's angle plus the eye's (exact at both ends of a shift, where the gaze
controller's targets are exact; between them, a path of the pan and tilt angles).
``sample`` gives the wanted joint positions, velocities and accelerations, in the
order neck pan, neck tilt, then each eye's pan and tilt (hri_sim.physics.world's
first six joints); controllers.tracking turns them into PD targets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from controllers.errors import InvalidInput
from controllers.main_sequence import (
    Quintic,
    SaccadeProfile,
    gaze_evoked_blink_probability,
    head_duration_s,
)

#: The motions a session can have, with what each is.
MOTIONS: dict[str, str] = {
    "step": "targets jump; the PD moves as fast as it can (the original robot)",
    "human": "saccades on the human main sequence, the head's share on a minimum-jerk "
             "turn, the eyes counter-rotating, gaze-evoked blinks",
}
DEFAULT_MOTION = "step"
#: Target changes below this are followed smoothly, not by a saccade (deg).
SMOOTH_LIMIT_DEG = 1.0
#: Target changes below this are none (rad, 0.006 deg): a face settling by a tenth of a
#: millimetre, far below a fixation's own drift.
UNCHANGED_RAD = 1e-4


def check_motion(name: str) -> str:
    if name not in MOTIONS:
        raise InvalidInput(f"motion: expected one of {', '.join(MOTIONS)}, got {name!r}")
    return name


@dataclass(frozen=True)
class GazeShift:
    """One saccadic gaze shift, as planned."""

    onset: float                # s
    amplitude_deg: float        # of the gaze (the eyes' mean)
    duration_s: float
    peak_velocity_deg_s: float
    head_amplitude_deg: float   # the head's planned turn
    blink_duration_s: float | None   # the blink that comes with it, if one does


class GazePath:
    """The gaze's path from ``start`` to ``end`` ((4,): each eye's pan and tilt, rad):
    a saccade's profile, or a ramp of ``duration`` s."""

    def __init__(self, onset: float, start: np.ndarray, end: np.ndarray,
                 profile: SaccadeProfile | None, duration: float):
        self.onset, self.start, self.end, self.delta = onset, start, end, end - start
        self.profile, self.duration = profile, duration

    @property
    def end_time(self) -> float:
        return self.onset + self.duration

    def progress(self, t: np.ndarray):
        """The path's progress s (0 to 1) and its first two time derivatives at times t
        (ascending), (len(t),) each."""
        tau = (np.asarray(t, dtype=float) - self.onset) / self.duration
        s, ds, dds = np.clip(tau, 0.0, 1.0), np.zeros(tau.shape), np.zeros(tau.shape)
        # Only the samples within the segment move (a saccade is a few of a step's).
        lo, hi = np.searchsorted(tau, 0.0, "right"), np.searchsorted(tau, 1.0, "left")
        if hi > lo:
            if self.profile is not None:
                s[lo:hi], ds[lo:hi], dds[lo:hi] = self.profile.evaluate(tau[lo:hi])
            else:
                ds[lo:hi] = 1.0 / self.duration
        return s, ds, dds

    def at(self, t: float) -> np.ndarray:
        """The gaze (4,) at one time."""
        tau = (t - self.onset) / self.duration
        if tau >= 1.0:
            return self.end
        if tau <= 0.0:
            return self.start
        s = self.profile.evaluate(np.array([tau]))[0][0] if self.profile is not None else tau
        return self.start + s * self.delta


#: The neck's (pan, tilt) under each eye's (pan, tilt), to take the head from the gaze.
_UNDER_EYES = np.array([0, 1, 0, 1])


def _moved(new: np.ndarray, old: np.ndarray) -> bool:
    """Whether a target moved by more than UNCHANGED_RAD in any angle."""
    return any(abs(a - b) > UNCHANGED_RAD for a, b in zip(new.tolist(), old.tolist()))


class HumanMotion:
    """Gaze shifts with human kinematics, as wanted joint trajectories.

    ``retarget`` once a control step with the gaze controller's neck and eye targets;
    ``sample`` at the physics steps that follow. Randomness (whether a blink comes with
    a shift, and its length) from ``rng`` alone.
    """

    def __init__(self, neck: np.ndarray, eyes: np.ndarray, *, rng: np.random.Generator,
                 step_s: float, blink_durations: tuple[float, float] = (0.1, 0.4),
                 smooth_limit_deg: float = SMOOTH_LIMIT_DEG):
        """neck (2,), eyes (2, 2): the pose at rest it starts from (rad); step_s: the
        control step, over which small target changes are followed."""
        neck = np.asarray(neck, dtype=float).reshape(2)
        eyes = np.asarray(eyes, dtype=float).reshape(2, 2)
        if not (np.all(np.isfinite(neck)) and np.all(np.isfinite(eyes))):
            raise InvalidInput("motion: the starting pose must be finite")
        if not (step_s > 0.0 and smooth_limit_deg >= 0.0):
            raise InvalidInput(f"motion: expected step_s > 0 and smooth_limit_deg >= 0, found "
                               f"{step_s!r}, {smooth_limit_deg!r}")
        self.rng = rng
        self.step_s = float(step_s)
        self.blink_durations = blink_durations
        self.smooth_limit = math.radians(smooth_limit_deg)
        gaze = (neck[None] + eyes).ravel()
        self._gaze = GazePath(0.0, gaze, gaze, None, 1e-9)
        self._head = Quintic.between(0.0, 1e-9, neck, np.zeros(2), np.zeros(2), neck)
        self._head_goal = neck.copy()
        self._gaze_goal = gaze.copy()
        self.shifts: list[GazeShift] = []

    def retarget(self, t: float, neck: np.ndarray, eyes: np.ndarray) -> GazeShift | None:
        """New targets at time t (s): the saccade this starts, if it starts one."""
        neck = np.asarray(neck, dtype=float).reshape(2)
        goal = (neck[None] + np.asarray(eyes, dtype=float).reshape(2, 2)).ravel()
        if not all(map(math.isfinite, goal.tolist())):
            raise InvalidInput("motion: the targets must be finite")
        shift = None
        if _moved(goal, self._gaze_goal):
            onset = max(t, self._gaze.end_time if self._gaze.profile is not None else t)
            start = self._gaze.at(onset)
            d = goal - start
            amplitude = 0.5 * (math.hypot(d[0], d[1]) + math.hypot(d[2], d[3]))
            if amplitude >= self.smooth_limit:
                profile = SaccadeProfile.human(math.degrees(amplitude))
                self._gaze = GazePath(onset, start, goal, profile, profile.duration_s)
                shift = self._shift(onset, profile, neck)
            else:
                self._gaze = GazePath(onset, start, goal, None, self.step_s)
            self._gaze_goal = goal
        if _moved(neck, self._head_goal):
            p, v, a = (x[0] for x in self._head.evaluate(np.array([t])))
            turn = math.degrees(math.hypot(*(neck - p)))
            self._head = Quintic.between(t, head_duration_s(turn), p, v, a, neck)
            self._head_goal = neck
        return shift

    def _shift(self, onset: float, profile: SaccadeProfile, neck: np.ndarray) -> GazeShift:
        p = self._head.evaluate(np.array([onset]))[0][0]
        head = math.degrees(math.hypot(*(neck - p)))
        blink = None
        if self.rng.random() < gaze_evoked_blink_probability(profile.amplitude_deg):
            blink = float(self.rng.uniform(*self.blink_durations))
        shift = GazeShift(onset=onset, amplitude_deg=profile.amplitude_deg,
                          duration_s=profile.duration_s,
                          peak_velocity_deg_s=profile.peak_velocity_deg_s,
                          head_amplitude_deg=head, blink_duration_s=blink)
        self.shifts.append(shift)
        return shift

    @property
    def gaze(self) -> GazePath:
        """The gaze's current path (the last one planned)."""
        return self._gaze

    @property
    def head(self) -> Quintic:
        """The head's current trajectory (neck pan, tilt)."""
        return self._head

    def still_from(self, t: float) -> bool:
        """Whether nothing moves from time t on (every trajectory has ended)."""
        return t >= self._gaze.end_time and t >= self._head.end

    def sample(self, times: np.ndarray, out: tuple[np.ndarray, ...] | None = None
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Wanted positions, velocities and accelerations at times (ascending),
        (len(times), 6) each: neck pan, neck tilt, left eye pan, tilt, right eye pan,
        tilt; into ``out`` (three such arrays) if given."""
        times = np.asarray(times, dtype=float)
        q, qd, qdd = out if out is not None else (np.empty((times.size, 6)) for _ in range(3))
        if times[0] >= self._head.end:
            q[:, :2], qd[:, :2], qdd[:, :2] = self._head_goal, 0.0, 0.0
        else:
            q[:, :2], qd[:, :2], qdd[:, :2] = self._head.evaluate(times)
        g = self._gaze
        if times[0] >= g.end_time:
            q[:, 2:], qd[:, 2:], qdd[:, 2:] = g.end, 0.0, 0.0
        else:
            s, ds, dds = g.progress(times)
            np.multiply(s[:, None], g.delta, out=q[:, 2:])
            q[:, 2:] += g.start
            np.multiply(ds[:, None], g.delta, out=qd[:, 2:])
            np.multiply(dds[:, None], g.delta, out=qdd[:, 2:])
        # The eyes in the head: the gaze minus the head (views: (T, eye, axis) - (T, 1, axis)).
        for x in (q, qd, qdd):
            x[:, 2:].reshape(-1, 2, 2)[...] -= x[:, None, :2]
        return q, qd, qdd

    def pose(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The wanted neck (2,) and eyes (2, 2) at time t."""
        if self.still_from(t):
            neck = self._head_goal
            return neck, (self._gaze_goal - neck[_UNDER_EYES]).reshape(2, 2)
        q = self.sample(np.array([t]))[0][0]
        return q[:2], q[2:].reshape(2, 2)
