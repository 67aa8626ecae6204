"""The synthetic participant: gaze at the robot that switches geometrically.

Each control step the person switches between looking at the robot and looking
away with probability rate * dt, so dwell times are geometric with mean 1/rate
(the paper's artificial human: 20 % per second at dt = 1/3 s).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controllers.errors import InvalidInput


@dataclass(frozen=True)
class HumanTraits:
    """What distinguishes one synthetic participant from another."""

    gaze_switch_rate: float = 0.2       # switches per second (the paper's 20 %/s)
    p_initially_looking: float = 0.5

    def __post_init__(self) -> None:
        if not (np.isfinite(self.gaze_switch_rate) and self.gaze_switch_rate > 0):
            raise InvalidInput(f"gaze_switch_rate: expected a positive rate, got {self.gaze_switch_rate!r}")
        if not 0.0 <= self.p_initially_looking <= 1.0:
            raise InvalidInput(f"p_initially_looking: expected 0..1, got {self.p_initially_looking!r}")


class SyntheticHuman:
    """The person's true gaze at the robot, one control step at a time."""

    def __init__(self, traits: HumanTraits, dt: float, rng: np.random.Generator):
        p = traits.gaze_switch_rate * dt
        if not 0.0 < p <= 1.0:
            raise InvalidInput(f"gaze_switch_rate: rate * dt must be in (0, 1], got {p:.3f}")
        self._p_switch = p
        self._rng = rng
        self._looking = int(rng.random() < traits.p_initially_looking)
        self._first = True

    def step(self) -> int:
        """The gaze during the coming control step (the first step keeps the initial gaze)."""
        if self._first:
            self._first = False
        elif self._rng.random() < self._p_switch:
            self._looking = 1 - self._looking
        return self._looking
