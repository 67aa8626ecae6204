"""What the MPC is told about the person's gaze.

Every perceiver has ``observe(true_gaze, step) -> perceived gaze``; the session
records both, so a perceiver's errors can be studied. Ground truth is the
default; a modelled wizard (the original's experimenter on the space bar, with a
reaction delay and misses) or a camera can replace it behind the same interface.
"""

from __future__ import annotations

from typing import Protocol


class GazePerceiver(Protocol):
    def observe(self, true_gaze: int, step: int) -> int: ...


class GroundTruth:
    """Perfect perception: the MPC is told the true gaze."""

    name = "truth"

    def observe(self, true_gaze: int, step: int) -> int:
        return true_gaze
