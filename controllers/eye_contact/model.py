"""The Scenario II (eye contact) interaction model as data.

Constants are the original 2016 code's (see docs/scenario2-spec in the shared
docs and the paper's "Eye Contact Scenario"): the paper's gains are multiplied by
a speed factor of 2 and its time constants divided by it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from controllers.errors import InvalidInput

#: Input vector layout u = [u0..u4].
ROBOT_GAZE, HUMAN_GAZE, NOT_RECIPROCATED, STARING, SWITCHED = range(5)
INPUT_NAMES = ("robot_gaze", "human_gaze", "not_reciprocated", "staring", "switched")


@dataclass(frozen=True)
class Goal:
    """What the MPC steers the interaction towards.

    ``gamma14`` is the (pre speed factor) gain of a gaze switch on awkwardness:
    positive when switching should be discouraged, negative when awkwardness is
    the aim.
    """

    name: str
    y_ref: tuple[float, float]
    q: tuple[float, float]
    gamma14: float


CONNECTION = Goal("connection", y_ref=(80.0, 0.0), q=(1.0, 1.0), gamma14=0.5)
AWKWARD = Goal("awkward", y_ref=(0.0, 80.0), q=(0.0, 1.0), gamma14=-0.5)
GOALS: dict[str, Goal] = {g.name: g for g in (CONNECTION, AWKWARD)}


def goal_by_name(name: str) -> Goal:
    try:
        return GOALS[name]
    except KeyError:
        raise InvalidInput(f"goal: expected one of {', '.join(GOALS)}, got {name!r}") from None


@dataclass(frozen=True)
class EyeContactModel:
    """Every constant of the eye-contact model, the goal, and the MPC horizons."""

    goal: Goal = CONNECTION
    dt: float = 1.0 / 3.0            # control step, s (3 Hz)
    speed_factor: float = 2.0        # the original's time scaling of gains and decays
    tau_connection: float = 50.0     # before the speed factor: 25 s effective
    tau_awkwardness: float = 50.0
    gamma00: float = 1.5             # robot looks at human -> connection
    gamma01: float = 1.0             # human looks at robot -> connection
    gamma12: float = 1.0             # gaze not reciprocated -> awkwardness
    gamma13: float = 2.0             # robot stares -> awkwardness (and cancels gamma00)
    m_z: float = 1.0 / 12.0          # staring threshold z = m_z * x_c + b_z (s)
    b_z: float = 3.0
    horizon: int = 8                 # P, prediction steps
    control_horizon: int = 3         # M, decisions applied before re-solving
    # Bounds the original MIQP used for its big-M constants (not state constraints).
    x_max: float = 100.0
    d_max_per_step: float = 20.0     # d in [0, 20 * P]

    def __post_init__(self) -> None:
        for name in ("dt", "speed_factor", "tau_connection", "tau_awkwardness"):
            value = getattr(self, name)
            if not np.isfinite(value) or value <= 0:
                raise InvalidInput(f"{name}: expected a positive number, got {value!r}")
        if not 2 <= self.horizon:
            raise InvalidInput(f"horizon: expected at least 2, got {self.horizon}")
        if not 1 <= self.control_horizon <= self.horizon - 1:
            raise InvalidInput(
                f"control_horizon: expected 1..{self.horizon - 1}, got {self.control_horizon}")

    # -- derived matrices -------------------------------------------------
    # Cached (read-only): the plant steps with them twice a control step.
    @cached_property
    def A(self) -> np.ndarray:
        return _read_only(np.diag([-self.speed_factor / self.tau_connection,
                                   -self.speed_factor / self.tau_awkwardness]))

    @cached_property
    def B(self) -> np.ndarray:
        g = self
        return _read_only(self.speed_factor * np.array([
            [g.gamma00, g.gamma01, 0.0, -g.gamma00, 0.0],
            [0.0, 0.0, g.gamma12, g.gamma13, g.goal.gamma14],
        ]))

    @property
    def y_ref(self) -> np.ndarray:
        return np.array(self.goal.y_ref, dtype=float)

    @property
    def Q(self) -> np.ndarray:
        return np.diag(self.goal.q).astype(float)

    @property
    def d_bounds(self) -> tuple[float, float]:
        return 0.0, self.d_max_per_step * self.horizon

    @property
    def z_bounds(self) -> tuple[float, float]:
        return 0.0, 2.0 * (self.x_max * self.m_z + self.b_z)

    def with_horizon(self, horizon: int) -> "EyeContactModel":
        """The same model planning ``horizon`` steps ahead (control horizon kept if it fits)."""
        return replace(self, horizon=horizon,
                       control_horizon=min(self.control_horizon, horizon - 1))


def model_for(goal: str | Goal, **changes) -> EyeContactModel:
    """The original's model for a goal given by name or object."""
    g = goal_by_name(goal) if isinstance(goal, str) else goal
    return EyeContactModel(goal=g, **changes)


def _read_only(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a
