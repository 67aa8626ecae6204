"""The one observation of the eye-contact task: the robot's belief plus what it measures,
as a vector with finite bounds and a fixed scale per entry.

The Gymnasium environment's observation, the ``dm_env`` environment's and the input of
a learned policy's ``decide()`` are all ``encode(belief, ...)`` of the same
:class:`~controllers.policies.base.Belief`, so a learned policy sees exactly what it
was trained on. ``OBSERVATION_VERSION`` names this layout; a trained policy records
it and is refused under another.

Entries (``ENTRIES``, in order), their bounds for a session of ``seconds`` and model
``model`` (``bounds``), and the normalised variant ``(value - offset) / scale``
(``kind="normalised"``, the scales fixed by the model, not by the session, so the
same state gives the same input in sessions of any length):

=============  ==============================================  =====================  ==============
entry          what                                            bounds                 normalised as
=============  ==============================================  =====================  ==============
connection     x_c, the belief's connection                    0 .. 125 (a)           x_c / 100
awkwardness    x_a, the belief's awkwardness                   0 .. 175 (a, b)        x_a / 100
duration       d: how long the robot has been looking, s        0 .. seconds           d / z_max
threshold      z: the staring threshold of the last step, s    3 .. z_max (c)         (z - 3) / (z_max - 3)
human_gaze     the person's gaze in the last step, perceived   0 .. 1                 as is
switched       the robot switched its gaze in the last step    0 .. 1                 as is
robot_gaze     the robot's own decision in the last step       0 .. 1                 as is
eye_contact    eye contact the body realised in the last step  0 .. 1                 as is
time_left      the session's time still to come, s             0 .. seconds           time_left / 90
=============  ==============================================  =====================  ==============

(a) The limits of x' = (1 - dt/tau) x + dt B u over every input u: 25 s x the
largest increment per second (2 x (1.5 + 1.0) = 5 for connection, 2 x (1 + 2 + 0.5)
= 7 for awkwardness under the connection goal). (b) Under the awkward goal a switch
lowers awkwardness (gamma14 = -0.5), so its lower bound is -25. (c) z = m_z x_c + b_z
with x_c at its bound: 3 + 125 / 12 = 13.4 s. The scale 100 is the original's bound
on x (its big-M constant); 90 s the paper's session length.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controllers.errors import InvalidInput
from controllers.eye_contact.model import EyeContactModel
from controllers.eye_contact.plant import reachable_range
from controllers.policies.base import Belief

#: The layout above; a learned policy trained on another is refused.
OBSERVATION_VERSION = 1
KINDS = ("raw", "normalised")
ENTRIES = ("connection", "awkwardness", "duration", "threshold", "human_gaze", "switched",
           "robot_gaze", "eye_contact", "time_left")
#: The paper's session length, s: the scale of time_left.
TIME_SCALE_S = 90.0


@dataclass(frozen=True)
class ObservationSpace:
    """Bounds, offsets and scales of the observation for one model and session length."""

    low: np.ndarray
    high: np.ndarray
    offset: np.ndarray
    scale: np.ndarray
    kind: str

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The bounds of what ``encode`` returns for this kind."""
        if self.kind == "raw":
            return self.low.copy(), self.high.copy()
        return (self.low - self.offset) / self.scale, (self.high - self.offset) / self.scale


def observation_space(model: EyeContactModel, session_steps: int, kind: str = "raw"
                      ) -> ObservationSpace:
    """The observation's bounds for sessions of ``session_steps`` control steps under
    ``model`` (``seconds`` in the table: session_steps x dt)."""
    if kind not in KINDS:
        raise InvalidInput(f"observation: expected one of {', '.join(KINDS)}, got {kind!r}")
    (c_lo, c_hi), (a_lo, a_hi) = reachable_range(model)
    z_max = model.m_z * c_hi + model.b_z
    seconds = session_steps * model.dt
    low = np.array([c_lo, a_lo, 0.0, model.b_z, 0, 0, 0, 0, 0.0])
    high = np.array([c_hi, a_hi, seconds, z_max, 1, 1, 1, 1, seconds])
    offset = np.array([0.0, 0.0, 0.0, model.b_z, 0, 0, 0, 0, 0.0])
    scale = np.array([model.x_max, model.x_max, z_max, z_max - model.b_z, 1, 1, 1, 1,
                      TIME_SCALE_S])
    return ObservationSpace(low=low, high=high, offset=offset, scale=scale, kind=kind)


def values(belief: Belief, model: EyeContactModel) -> np.ndarray:
    """The raw entries of a belief, in ENTRIES order (float64)."""
    if belief.session_steps is None:
        raise InvalidInput("belief: the observation needs the session's length "
                           "(Belief.session_steps)")
    time_left = (belief.session_steps - belief.step) * model.dt
    return np.array([belief.connection, belief.awkwardness, belief.duration, belief.threshold,
                     belief.human_gaze, belief.switched, belief.robot_gaze, belief.eye_contact,
                     time_left], dtype=np.float64)


def encode(belief: Belief, space: ObservationSpace, model: EyeContactModel) -> np.ndarray:
    """The observation of a belief: raw, or normalised by the space's offsets and
    scales; float64, so that the raw observation is the belief exactly."""
    v = values(belief, model)
    if space.kind == "normalised":
        v = (v - space.offset) / space.scale
    return v
