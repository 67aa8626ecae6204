"""Gaze shifts found in a physics-rate trace (hri_sim.physics.gaze_trace), measured as
the eye-movement literature measures them.

The gaze is the eyes' line of sight in space (the mean of the two eye cameras'
forward axes, normalised); its angular speed is the angle between consecutive
samples over the physics step. A shift starts where the speed rises above
``ONSET_DEG_S`` and ends where it falls below it again (a velocity criterion, as
saccades are marked in eye-tracking data); shifts smaller than ``MIN_AMPLITUDE_DEG``
or slower than ``MIN_PEAK_DEG_S`` are fixational movements, not counted. Of each:

- amplitude: the angle between the gaze at its start and at its end;
- duration, and peak velocity (the largest speed within it);
- the head's part: how far the head's forward direction (from the neck angles) turns
  from the shift's start until it settles (its speed below ``HEAD_SETTLED_DEG_S``, at
  the next shift's start at the latest), as a share of the amplitude
  (``head_share``); ``head_contribution``, the head's turn within the shift itself
  (the saccade's part done by the head); and the head's motor error, the angle
  between the head's direction at the start and the gaze's at the end (what the head
  turn is best predicted by: Goossens & Van Opstal 1997, Exp Brain Res 114:542);
- the eyes' eccentricity in the head at its start (``start_eye_deg``, the mean of the
  two eyes' angle from straight ahead): the human head-share band holds for shifts
  that start with the eyes near centred (controllers.main_sequence);
- blink: whether the lids began to close (crossed half-way from their open angle,
  which follows the eyes' tilt, towards closed) from 100 ms before its start to 150
  ms after it (a gaze-evoked blink starts with the movement: Evinger et al. 1994;
  a lid takes 25-100 ms to reach half-way, controllers.eyelids).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from controllers.eyelids import LID_CLOSED
from controllers.gaze import direction_of

ONSET_DEG_S = 20.0
MIN_AMPLITUDE_DEG = 1.0
MIN_PEAK_DEG_S = 50.0
HEAD_SETTLED_DEG_S = 2.0
BLINK_BEFORE_S, BLINK_AFTER_S = 0.1, 0.15
CLOSED_FRACTION = 0.5


@dataclass(frozen=True)
class MeasuredShift:
    onset_s: float
    amplitude_deg: float
    duration_ms: float
    peak_velocity_deg_s: float
    head_share: float
    head_contribution: float
    head_amplitude_deg: float
    head_motor_error_deg: float
    start_eye_deg: float
    blink: bool

    def as_dict(self) -> dict:
        return asdict(self)


def _angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angles (deg) between unit vectors, row by row."""
    return np.degrees(np.arccos(np.clip(np.sum(a * b, axis=-1), -1.0, 1.0)))


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def head_directions(joints: np.ndarray) -> np.ndarray:
    """(n, 3) the head's forward direction in the base frame from the neck's pan and tilt."""
    return np.stack([direction_of(p, t) for p, t in joints[:, :2]])


def lid_closure(joints: np.ndarray) -> np.ndarray:
    """(n, 2) how far each upper lid is closed, 0 open (its angle follows the eye's tilt)
    to 1 at LID_CLOSED."""
    tilt = joints[:, [3, 5]]
    open_angle = -tilt
    return (joints[:, 6:8] - open_angle) / (LID_CLOSED - open_angle)


def find_shifts(trace: dict) -> list[MeasuredShift]:
    """Every gaze shift in a trace (``GazeTrace.arrays()``), in time order."""
    t, joints = trace["t"], trace["joints"]
    if t.size < 3:
        return []
    gaze = _unit(trace["gaze"].mean(axis=1))
    dt = np.diff(t)
    speed = np.concatenate([[0.0], _angles(gaze[1:], gaze[:-1]) / dt])
    head = head_directions(joints)
    head_speed = np.concatenate([[0.0], _angles(head[1:], head[:-1]) / dt])
    closed = (lid_closure(joints) > CLOSED_FRACTION).any(axis=1)
    closing = t[1:][closed[1:] & ~closed[:-1]]        # when the lids cross half-way
    moving = speed > ONSET_DEG_S
    edges = np.flatnonzero(np.diff(moving.astype(np.int8)))
    starts = [i + 1 for i in edges if moving[i + 1]]
    ends = [i + 1 for i in edges if not moving[i + 1]]
    found: list[tuple[int, int]] = []
    for s in starts:
        e = next((x for x in ends if x > s), None)
        if e is None:
            break                       # still moving when the trace ends
        found.append((s - 1, e))        # from the last sample below the threshold
    shifts = []
    for n, (i, j) in enumerate(found):
        amplitude = float(_angles(gaze[i], gaze[j]))
        peak = float(speed[i:j + 1].max())
        if amplitude < MIN_AMPLITUDE_DEG or peak < MIN_PEAK_DEG_S:
            continue
        limit = found[n + 1][0] if n + 1 < len(found) else t.size - 1
        settled = next((k for k in range(j, limit) if head_speed[k] < HEAD_SETTLED_DEG_S
                        and head_speed[k + 1] < HEAD_SETTLED_DEG_S), limit)
        head_turn = float(_angles(head[i], head[settled]))
        within = float(_angles(head[i], head[j]))
        # The head's direction in the base frame against the gaze's in the world: the
        # base stands upright at the world's orientation in the scene (mjcf/head).
        motor_error = float(_angles(head[i], gaze[j]))
        start_eye = float(np.degrees(np.mean(np.hypot(joints[i, [2, 4]], joints[i, [3, 5]]))))
        blink = np.any((closing >= t[i] - BLINK_BEFORE_S) & (closing <= t[i] + BLINK_AFTER_S))
        shifts.append(MeasuredShift(
            onset_s=float(t[i]), amplitude_deg=amplitude, duration_ms=float((t[j] - t[i]) * 1e3),
            peak_velocity_deg_s=peak, head_share=head_turn / amplitude,
            head_contribution=within / amplitude, head_amplitude_deg=head_turn,
            head_motor_error_deg=motor_error, start_eye_deg=start_eye, blink=bool(blink)))
    return shifts
