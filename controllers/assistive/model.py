"""The Scenario I (assistive robot) model as data: constants, matrices, presets, plant.

State x = [R_x, R_b, R_d, R_p, H_l] (position, battery, carried deliverables, the
robot's felt productivity, the person's workload); input u = [u_move, u_charge,
u_ipu, u_ido, u_wpu, u_wdo] (move, charge, pick up / drop off at the inventory,
pick up / drop off at the work station). The paper gives the matrices but no
values; the constants are the original code's.

Where the paper and the original code disagree or are silent:

* picking up at the work station *increases* what the robot carries (+gamma_ws);
  the paper's B has -gamma_w there, a sign slip (``ws_pickup_sign=-1`` keeps it);
* beta_l (workload lowering productivity) is 0: the paper gives no value and the
  code leaves the entry out;
* strict inequalities are non-strict; u_charge = delta_is - 0.04 (delta_mp +
  delta_mn) is an equality;
* the state bounds hold on every predicted state x(k+1) .. x(k+p)
  (``state_bounds="original"`` keeps the code's x(k) .. x(k+p-1)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from controllers.errors import InvalidInput

#: State layout.
POSITION, BATTERY, CARRIED, PRODUCTIVITY, WORKLOAD = range(5)
STATE_NAMES = ("position", "battery", "carried", "productivity", "workload")
#: Input layout.
MOVE, CHARGE, INV_PICKUP, INV_DROPOFF, WS_PICKUP, WS_DROPOFF = range(6)
INPUT_NAMES = ("u_move", "u_charge", "u_ipu", "u_ido", "u_wpu", "u_wdo")
#: Output y = C x: battery, productivity, workload.
OUTPUT_NAMES = ("battery", "productivity", "workload")

STATE_BOUNDS = ("predicted", "original")


@dataclass(frozen=True)
class AssistiveParams:
    """Every constant of the assistive-robot model and its MPC (the original code's)."""

    dt: float = 0.1                  # s
    horizon: int = 5                 # p, predicted steps
    control_horizon: int = 3         # inputs applied before re-solving
    tau_b: float = 20.0              # battery self-discharge
    tau_p: float = 10.0              # productivity decay
    tau_l: float = 20.0              # the person works through their load
    beta_b: float = 0.1              # battery -> productivity
    beta_l: float = 0.0              # workload -> productivity (paper: no value; code: absent)
    gamma_move: float = 3.0
    gamma_charge: float = 0.3
    gamma_inv: float = 0.4           # carried change per unit inventory pick-up/drop-off
    gamma_ws: float = 0.4            # carried change per unit work-station pick-up/drop-off
    gamma_prod: float = 0.3          # productivity change per unit work-station drop-off
    gamma_load: float = 0.2          # workload change per unit work-station drop-off
    ws_pickup_sign: float = 1.0      # +1: picking up at the work station adds to R_d
    move_min: float = -12.0
    move_max: float = 12.0
    battery_threshold: float = 0.2   # b_thresh: below it the robot cannot move
    battery_range: tuple[float, float] = (0.0, 1.0)   # R_b^min, R_b^max (big-M only)
    move_penalty: float = 0.04       # gamma_move_penalty in u_charge
    inventory: float = 1.0           # l_is: at the inventory when R_x <= l_is
    work_station: float = 9.0        # l_ws: at the work station when R_x >= l_ws
    position_range: tuple[float, float] = (0.0, 10.0)
    carried_range: tuple[float, float] = (0.0, 1.0)
    weights: tuple[float, float, float] = (1.0, 1.0, 10.0)   # w_b, w_p, w_l
    y_ref: tuple[float, float, float] = (1.0, 1.0, 0.25)
    state_bounds: str = "predicted"  # which predicted states the bounds apply to

    def __post_init__(self) -> None:
        for name in ("dt", "tau_b", "tau_p", "tau_l"):
            value = getattr(self, name)
            if not math.isfinite(value) or value <= 0:
                raise InvalidInput(f"{name}: expected a positive number, got {value!r}")
        if self.horizon < 1:
            raise InvalidInput(f"horizon: expected at least 1, got {self.horizon}")
        if not 1 <= self.control_horizon <= self.horizon:
            raise InvalidInput(
                f"control_horizon: expected 1..{self.horizon}, got {self.control_horizon}")
        if self.state_bounds not in STATE_BOUNDS:
            raise InvalidInput(f"state_bounds: expected one of {', '.join(STATE_BOUNDS)}, "
                               f"got {self.state_bounds!r}")
        lo, hi = self.position_range
        if not lo < self.inventory < self.work_station < hi:
            raise InvalidInput("stations: expected position_range[0] < inventory < "
                               f"work_station < position_range[1], got {lo}, {self.inventory}, "
                               f"{self.work_station}, {hi}")
        if not self.move_min < 0 < self.move_max:
            raise InvalidInput(f"move range: expected min < 0 < max, got "
                               f"{self.move_min}, {self.move_max}")

    # -- derived matrices -------------------------------------------------
    @property
    def A(self) -> np.ndarray:
        """Continuous-time state matrix (the paper's A)."""
        A = np.zeros((5, 5))
        A[BATTERY, BATTERY] = -1.0 / self.tau_b
        A[PRODUCTIVITY, BATTERY] = self.beta_b / self.tau_p
        A[PRODUCTIVITY, CARRIED] = -self.beta_l / self.tau_p
        A[PRODUCTIVITY, PRODUCTIVITY] = -1.0 / self.tau_p
        A[WORKLOAD, WORKLOAD] = -1.0 / self.tau_l
        return A

    @property
    def B(self) -> np.ndarray:
        """Continuous-time input matrix (the paper's B, work-station pick-up sign resolved)."""
        B = np.zeros((5, 6))
        B[POSITION, MOVE] = self.gamma_move
        B[BATTERY, CHARGE] = self.gamma_charge
        B[CARRIED, INV_PICKUP] = self.gamma_inv
        B[CARRIED, INV_DROPOFF] = -self.gamma_inv
        B[CARRIED, WS_PICKUP] = self.ws_pickup_sign * self.gamma_ws
        B[CARRIED, WS_DROPOFF] = -self.gamma_ws
        B[PRODUCTIVITY, WS_PICKUP] = -self.gamma_prod
        B[PRODUCTIVITY, WS_DROPOFF] = self.gamma_prod
        B[WORKLOAD, WS_PICKUP] = -self.gamma_load
        B[WORKLOAD, WS_DROPOFF] = self.gamma_load
        return B

    @property
    def C(self) -> np.ndarray:
        C = np.zeros((3, 5))
        C[0, BATTERY] = C[1, PRODUCTIVITY] = C[2, WORKLOAD] = 1.0
        return C

    @property
    def Ad(self) -> np.ndarray:
        """Discrete x(k+1) = Ad x(k) + Bd u(k), forward Euler as in the paper."""
        return np.eye(5) + self.A * self.dt

    @property
    def Bd(self) -> np.ndarray:
        return self.B * self.dt


#: Named presets: the paper's workload target, and the one the original code ran.
PRESETS: dict[str, AssistiveParams] = {
    "paper": AssistiveParams(y_ref=(1.0, 1.0, 0.25)),
    "original-code": AssistiveParams(y_ref=(1.0, 1.0, 0.15)),
}


def preset(name: str, **overrides) -> AssistiveParams:
    """The named preset's parameters, with keyword overrides (variants)."""
    try:
        params = PRESETS[name]
    except KeyError:
        raise InvalidInput(f"preset: expected one of {', '.join(PRESETS)}, got {name!r}") from None
    return replace(params, **overrides) if overrides else params


#: The paper's two test cases: initial states.
CASES: dict[str, tuple[float, ...]] = {
    "a": (5.0, 0.5, 0.2, 0.01, 0.0),    # between the stations, the person without work
    "b": (5.0, 0.3, 0.2, 0.01, 0.9),    # the person overworked, the battery low
}


def case_state(name: str) -> np.ndarray:
    try:
        return np.array(CASES[name], dtype=float)
    except KeyError:
        raise InvalidInput(f"case: expected one of {', '.join(CASES)}, got {name!r}") from None


def check_state(params: AssistiveParams, x) -> np.ndarray:
    """A state the MPC can start from, as a float array; names the first bad field."""
    try:
        x = np.asarray(x, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InvalidInput(f"state: expected 5 numbers, got {x!r}") from None
    if x.shape != (5,):
        raise InvalidInput(f"state: expected 5 numbers ({', '.join(STATE_NAMES)}), got {x.size}")
    for name, value in zip(STATE_NAMES, x):
        if not math.isfinite(value):
            raise InvalidInput(f"{name}: expected a finite number, got {value!r}")
    tol = 1e-7
    checks = (
        (POSITION, params.position_range),
        (CARRIED, params.carried_range),
        (BATTERY, params.battery_range),
    )
    for index, (lo, hi) in checks:
        if not lo - tol <= x[index] <= hi + tol:
            raise InvalidInput(f"{STATE_NAMES[index]}: expected {lo:g}..{hi:g}, got {x[index]:g}")
    if x[WORKLOAD] < -tol:
        raise InvalidInput(f"workload: expected >= 0, got {x[WORKLOAD]:g}")
    return x


def plant_step(params: AssistiveParams, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """One step of the world: the same linear dynamics the MPC predicts with."""
    return params.Ad @ np.asarray(x, dtype=float) + params.Bd @ np.asarray(u, dtype=float)
