"""The synthetic participant of the semi-Markov and reactive models: a person whose chance
of switching depends on what they saw of the robot and on how long their gaze has held
(the equations: hri_sim.participants.hazard).

Like the Markov person (hri_sim.participants.markov.SyntheticHuman) it draws exactly
one uniform number a control step from its own stream: the first for its initial gaze,
then one a step from the second step on, switching when the number falls below the
step's switch probability. So in a paired study the person meets every policy with the
same numbers (common random numbers), and what differs between the policies' sessions
is what the policies did and the person's reaction to it.
"""

from __future__ import annotations

import numpy as np

from hri_sim.participants.hazard import SwitchHazard


class ResponsivePerson:
    """The person's true gaze at the robot, one control step at a time."""

    def __init__(self, hazard: SwitchHazard, p_initially_looking: float, rng: np.random.Generator):
        self.hazard = hazard
        self._rng = rng
        self._looking = int(rng.random() < p_initially_looking)
        self._dwell = 1                 # steps the current gaze has held
        self._first = True
        self._table = hazard.table(1)

    def step(self, robot_looked: int = 0) -> int:
        """The gaze during the coming control step, given whether the robot was seen
        looking at the person during the step before (the first step keeps the initial
        gaze)."""
        if self._first:
            self._first = False
            return self._looking
        table = self._table
        if self._dwell > table.shape[2] and self.hazard.dwells:
            table = self._table = self.hazard.table(self._dwell)
        p = table[self._looking, int(robot_looked), min(self._dwell, table.shape[2]) - 1]
        if self._rng.random() < p:
            self._looking = 1 - self._looking
            self._dwell = 1
        else:
            self._dwell += 1
        return self._looking
