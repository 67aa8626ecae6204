"""Looking away like a listener: where a listener's gaze goes when it leaves the face,
held there with a slow fixational drift.

``LookAway`` (controllers.gaze) is the original robot's rule: a uniformly random
direction, re-drawn on every switch and with probability 1/9 a control step while
away. ``ListenerAversion`` keeps its cone rule (every target between ``min_angle``
and ``max_angle`` from the face, 22.5-33.75 deg by default) and changes the rest:

- The direction follows the gaze aversions of a listener in conversation, as
  Andrist, Tan, Gleicher & Mutlu (HRI 2014, "Conversational gaze aversion for
  humanlike robots") drew them from their analysis of dyadic conversations: the
  intimacy-regulating aversions of a listener go 70 % to the side, 20 % down (half
  straight down, half down and to the side) and 10 % up (half straight up, half up and
  to the side). Those figures, and the diagonals' angles (31 deg above the
  horizontal up and to the side, 39 deg below it down and to the side: their head
  offsets of 0.2 rad sideways with 0.12 rad up or 0.16 rad down), are read from the
  authors' implementation of that study (github.com/Wisc-HCI/robot-gaze-aversion,
  HRI.Nao.Gaze/GazeMotion.cs). Their robot turned to one side; here left and right
  are equally likely (an assumption). Their amplitudes (7-12 deg head turns of a NAO,
  which has no eyes) lie inside the cone, so the amplitude is the cone rule's.
- One target an aversion, held while away: no re-draws.
- While held, the target drifts slowly, as a fixating eye does (drift of 0.1-0.5
  deg/s: Martinez-Conde, Macknik & Hubel 2004, "The role of fixational eye movements
  in visual perception", Nat Rev Neurosci 5:229): an Ornstein-Uhlenbeck walk of the
  offset, 0.2 deg standard deviation a side with a 2 s time constant, about 0.4 deg/s
  at the 3 Hz control rate, never inside the cone.
"""

from __future__ import annotations

import math

import numpy as np

from controllers.errors import InvalidInput
from controllers.gaze import LookAway

# (direction, probability): direction 0 = to the face direction's left, pi/2 = up.
_UP_SIDE = math.atan2(0.12, 0.20)        # up and to the side, above the horizontal
_DOWN_SIDE = math.atan2(0.16, 0.20)      # down and to the side, below it
LISTENER_DIRECTIONS: tuple[tuple[float, float], ...] = (
    (0.0, 0.35), (math.pi, 0.35),                                   # side: left, right
    (-math.pi / 2, 0.10), (-_DOWN_SIDE, 0.05), (math.pi + _DOWN_SIDE, 0.05),  # down
    (math.pi / 2, 0.05), (_UP_SIDE, 0.025), (math.pi - _UP_SIDE, 0.025),      # up
)
DRIFT_SD_DEG = 0.2
DRIFT_TIME_S = 2.0


class ListenerAversion(LookAway):
    """Look-away targets of a listener: drawn once an aversion, then held with drift."""

    def __init__(self, rng: np.random.Generator, step_s: float,
                 min_angle: float = np.radians(22.5), max_angle: float = np.radians(33.75),
                 drift_sd: float = np.radians(DRIFT_SD_DEG), drift_time_s: float = DRIFT_TIME_S):
        super().__init__(rng, min_angle=min_angle, max_angle=max_angle, redraw_probability=0.0)
        if not step_s > 0.0:
            raise InvalidInput(f"step_s: expected > 0 s, found {step_s!r}")
        if not (drift_sd >= 0.0 and drift_time_s > 0.0):
            raise InvalidInput(f"drift: expected sd >= 0 and time > 0, found {drift_sd!r}, "
                               f"{drift_time_s!r}")
        self._directions = np.array([d for d, _ in LISTENER_DIRECTIONS])
        self._weights = np.array([p for _, p in LISTENER_DIRECTIONS])
        self._keep = math.exp(-step_s / drift_time_s)
        self._kick = drift_sd * math.sqrt(1.0 - self._keep ** 2)
        self._anchor = (0.0, 0.0)        # the drawn offset, as (left, up) angles
        self._drift = np.zeros(2)

    def draw(self) -> None:
        """A new aversion: a listener's direction, the cone's radius, no drift yet."""
        direction = float(self._directions[self.rng.choice(self._directions.size, p=self._weights)])
        radius = float(self.rng.uniform(self.min_angle, self.max_angle))
        self._anchor = (radius * math.cos(direction), radius * math.sin(direction))
        self._drift[:] = 0.0
        self._offset = (direction, radius)

    def step(self, away: bool, origin: np.ndarray, face: np.ndarray) -> np.ndarray | None:
        """Once per control step: the look-away point, or None when looking at the face."""
        if not away:
            self._away = False
            return None
        if not self._away:
            self.draw()
        else:
            self._wander()
        self._away = True
        return self.target(origin, face)

    def _wander(self) -> None:
        """One control step of drift; the offset stays outside the cone."""
        self._drift = self._keep * self._drift + self._kick * self.rng.standard_normal(2)
        x, y = self._anchor[0] + self._drift[0], self._anchor[1] + self._drift[1]
        radius = min(max(math.hypot(x, y), self.min_angle), self.max_angle)
        self._offset = (math.atan2(y, x), radius)
