"""A logged gaze sequence as the transitions a participant model explains, and their exact
likelihood under a model.

Step j's transition (j = 0 .. K - 2) is the person's state h_j (1: looking at the robot),
what they saw of the robot during step j (r_j: the logged robot gaze u0, the command,
which is what the 2016 person saw of a head that did as it was told), how long their
state had held (tau_j, 1 on the step it began) and whether they switched at step j + 1.
The first run's dwell is counted from the log's first step (what came before is not
logged), as a simulated person's is from the session's first step. Every model is
judged on the same K - 1 transitions, its first gaze taken as given.

The likelihood is the chain's own, step by step: each transition is a Bernoulli trial
with the model's switch probability h (hri_sim.participants.hazard),

    log L = sum over switches of log h + sum over the other steps at risk of log(1 - h),

exactly, not its Poisson approximation (per-step switch probabilities reach 0.5 in
these logs, where the two differ).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from hri_sim.participants.hazard import GazeModel, SwitchHazard


@dataclass(frozen=True)
class Transitions:
    """One log's (or several logs', pooled) transitions, one entry a step."""

    source: str
    dt: float
    state: np.ndarray           # h_j
    robot: np.ndarray           # r_j
    dwell: np.ndarray           # tau_j
    switched: np.ndarray        # h_{j+1} != h_j
    initially_looking: float    # h_0 (the mean over the logs, pooled)

    @property
    def count(self) -> int:
        return int(self.state.size)

    def cell(self, state: int, robot: int | None = None) -> np.ndarray:
        """Which transitions are at risk in that state (and with that robot gaze)."""
        at = self.state == state
        return at if robot is None else at & (self.robot == robot)


def dwells(gaze: np.ndarray) -> np.ndarray:
    """tau_j: steps the gaze has held its value through step j (1 where it changed)."""
    gaze = np.asarray(gaze)
    out = np.ones(gaze.size, dtype=np.int64)
    for j in range(1, gaze.size):
        if gaze[j] == gaze[j - 1]:
            out[j] = out[j - 1] + 1
    return out


def transitions(gaze, robot, dt: float, source: str = "gaze") -> Transitions:
    """The transitions of a 0/1 gaze sequence and the robot gaze the person saw, step by step."""
    gaze = np.asarray(gaze, dtype=np.int64)
    robot = np.asarray(robot, dtype=np.int64)
    return Transitions(source=source, dt=float(dt), state=gaze[:-1], robot=robot[:-1],
                       dwell=dwells(gaze)[:-1], switched=gaze[1:] != gaze[:-1],
                       initially_looking=float(gaze[0]) if gaze.size else 0.0)


def pooled(parts: list[Transitions], source: str = "pooled") -> Transitions:
    """Several logs' transitions as one person's (each log's dwells its own)."""
    return Transitions(source=source, dt=parts[0].dt,
                       state=np.concatenate([p.state for p in parts]),
                       robot=np.concatenate([p.robot for p in parts]),
                       dwell=np.concatenate([p.dwell for p in parts]),
                       switched=np.concatenate([p.switched for p in parts]),
                       initially_looking=float(np.mean([p.initially_looking for p in parts])))


def log_likelihood(model: GazeModel, values: Mapping[str, float], data: Transitions) -> float:
    """The exact log-likelihood of the transitions under the model with these parameters
    (-inf where the model makes an observed step impossible)."""
    p = SwitchHazard(model, values, data.dt).probability(data.state, data.robot, data.dwell)
    with np.errstate(divide="ignore"):
        return float(np.sum(np.log(p[data.switched])) + np.sum(np.log1p(-p[~data.switched])))
