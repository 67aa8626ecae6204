"""The interaction plant: one control step of the eye-contact model, exactly as the
original advanced it (``update_udz`` then ``update_x``)."""

from __future__ import annotations

import math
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


def reachable_range(model: EyeContactModel, steps: int | None = None
                    ) -> tuple[tuple[float, float], tuple[float, float]]:
    """(low, high) of connection and of awkwardness that ``steps`` plant steps from
    x = 0 can reach (None: any number of steps, the limits).

    Each step is x' = a x + dt B u with a = 1 + dt A_ii, so x stays within the
    geometric sum of the smallest and largest increment dt B u over the inputs u. One
    kind of step is rare: staring while looking away (g = 0, u3 = 1: the one-step lag
    of the staring flag, the step that ends a stare), which needs a new run of at least
    b_z / dt looks before it can recur; its excess over the other steps' extreme counts
    once per such gap. For the original's constants: connection -8 .. 125 (a stare's
    end takes 1 off; 125 = 25 s x 5 /s), awkwardness 0 .. 175 (-25 .. 175 when a
    switch lowers it, the awkward goal)."""
    inputs = ((np.arange(32)[:, None] >> np.arange(5)[None, :]) & 1).astype(float)
    lag = (inputs[:, ROBOT_GAZE] == 0) & (inputs[:, 3] == 1)
    gap = int(math.ceil(model.b_z / model.dt - 1e-9)) + 1
    out = []
    for row in (0, 1):
        a = 1.0 + model.dt * model.A[row, row]
        inc = model.dt * inputs @ model.B[row]
        if steps is None:
            reach, lags = 1.0 / (1.0 - a), 1.0 / (1.0 - a ** gap)
        else:
            reach = (1.0 - a ** steps) / (1.0 - a)
            lags = (1.0 - a ** (gap * (steps // gap + 1))) / (1.0 - a ** gap)
        low, high = float(inc[~lag].min()), float(inc[~lag].max())
        low_total = low * reach + min(0.0, float(inc[lag].min()) - low) * lags
        high_total = high * reach + max(0.0, float(inc[lag].max()) - high) * lags
        out.append((min(0.0, low_total), max(0.0, high_total)))
    return out[0], out[1]
