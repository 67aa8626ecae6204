"""The interaction plant: one control step of the eye-contact model, exactly as the
original advanced it (``update_udz`` then ``update_x``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controllers.errors import InvalidInput
from controllers.eye_contact.model import ROBOT_GAZE, EyeContactModel


@dataclass(frozen=True)
class InteractionState:
    """What is carried from one control step to the next.

    ``x`` = (connection, awkwardness); ``u`` = the input vector used in the last
    step; ``d`` the robot's gaze duration and ``z`` the staring threshold used in
    the last step.
    """

    x: tuple[float, float] = (0.0, 0.0)
    u: tuple[int, int, int, int, int] = (0, 0, 0, 0, 0)
    d: float = 0.0
    z: float = 3.0

    @property
    def connection(self) -> float:
        return self.x[0]

    @property
    def awkwardness(self) -> float:
        return self.x[1]


def initial_state(model: EyeContactModel) -> InteractionState:
    """x = 0, u = 0, d = 0, z = b_z: the original's reset."""
    return InteractionState(x=(0.0, 0.0), u=(0, 0, 0, 0, 0), d=0.0, z=model.b_z)


def check_gaze(name: str, value) -> int:
    """Gaze values are exactly 0 or 1 (ints, bools or 0.0/1.0)."""
    if isinstance(value, (bool, np.bool_)):
        return int(value)
    if isinstance(value, (int, float, np.integer, np.floating)) and value in (0, 1):
        return int(value)
    raise InvalidInput(f"{name}: expected 0 or 1, got {value!r}")


def plant_step(model: EyeContactModel, state: InteractionState,
               robot_gaze: int, human_gaze: int) -> InteractionState:
    """Advance the interaction by one control step.

    The switch flag and the duration use the *previous* robot gaze, the
    threshold the connection before this step (the original's convention).
    """
    g = check_gaze("robot_gaze", robot_gaze)
    h = check_gaze("human_gaze", human_gaze)
    previous_gaze = state.u[ROBOT_GAZE]
    switched = int(previous_gaze != g)
    d = previous_gaze * (state.d + model.dt)
    z = model.m_z * state.x[0] + model.b_z
    u = (g, h, int(g != h), int(d >= z), switched)
    x = np.asarray(state.x, dtype=float)
    x_next = (model.A @ x + model.B @ np.asarray(u, dtype=float)) * model.dt + x
    return InteractionState(x=(float(x_next[0]), float(x_next[1])), u=u, d=float(d), z=float(z))
