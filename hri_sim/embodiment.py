"""What turns the robot's gaze decision into (measured) behaviour.

``advance(robot_looks, human_looks)`` runs one control step of the body and says
what really happened: the fraction of the step in eye contact (the robot's eyes
on the person's eyes), in mutual gaze, and the blinks that started.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class StepOutcome:
    eye_contact: float          # fraction of the step's physics steps
    mutual_gaze: float          # eye contact while the person looks at the robot
    blinks_started: int
    physics: dict | None = None  # per-physics-frame samples, for recordings


class Embodiment(Protocol):
    def advance(self, robot_looks: int, human_looks: int) -> StepOutcome: ...


class KinematicBody:
    """No physics: the decision is the gaze (for statistics tests and comparison)."""

    def __init__(self, dt: float, rng: np.random.Generator, eyelids: bool = True):
        self.dt = dt
        self.rng = rng
        self.eyelids = eyelids

    def advance(self, robot_looks: int, human_looks: int) -> StepOutcome:
        contact = float(robot_looks)
        return StepOutcome(eye_contact=contact, mutual_gaze=contact * human_looks, blinks_started=0)
