"""The best achievable gaze policy for a known person: finite-horizon dynamic
programming over the interaction state ("optimal").

The synthetic person is a known Markov chain, so a session is a Markov decision
process: at control step k the robot knows the state its belief carries,

    s = (x_c, x_a, m, h)   connection, awkwardness; m = d_k / dt, the robot's gaze
                           run the plant will count at step k (m = 0: it looked away
                           at k - 1, so m also says g_{k-1}); h the person's gaze at k - 1,

chooses g_k, the person's gaze h_k is drawn from the chain (``PersonChain``: the
switch probabilities may depend on whether the robot looked at k - 1, as a person who
responds to the robot does), and the plant (controllers.eye_contact.plant) moves the
state exactly: u = (g, h_k, [g != h_k], [m dt >= m_z x_c + b_z], [g != g_{k-1}]),
x' = x + dt (A x + B u), m' = g (m + 1). The session's cost is the goal's stage cost
summed over its K steps (the realised cost of hri_sim's statistics), so

    V_0 = 0,   V_T(s) = min_g E_h [ c(x') + V_{T-1}(s') ]       (T steps to go)

is the least expected cost any policy can reach from s, and the policy that takes
the argmin at every step is the optimum.

Only x is continuous. Because x never enters the dynamics except through the staring
threshold, and the cost is quadratic, V_T = alpha_T x_c^2 + beta_T x_a^2 + R_T with
alpha_T = q_c sum_{j=1..T} a_c^(2j) (the same for beta with q_a, a = 1 + dt A_ii): the
quadratic part is the same for every policy and is carried exactly; only the
remainder R_T, whose dependence on x is linear wherever the policy does not change,
is tabulated on a grid of x (``Grid``: spacing in connection and awkwardness units)
and interpolated bilinearly. m and h are exact (m is capped where staring is certain
for every x_c of the grid). The grid covers every state the model can reach
(controllers.eye_contact.plant.reachable_range), so the tables hold from any belief. The policy itself is evaluated at the exact state each step
(one step of look-ahead through the tabulated R). Its error comes from the
interpolation alone and shrinks with the spacing; docs/policies.md reports the
convergence and the realised costs.

Transitions are sparse matrices (two person outcomes x four grid corners per state),
built once; each of the K stages is two sparse matrix-vector products.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy import sparse

from controllers.errors import InvalidInput
from controllers.eye_contact.model import EyeContactModel
from controllers.eye_contact.plant import reachable_range
from controllers.policies.base import Belief

#: The longest session the optimum is computed for, in control steps (1 h at 3 Hz): the
#: tables grow with it (K x states x 4 bytes).
MAX_STEPS = 10_800


def _probability(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
            or not (math.isfinite(value) and 0.0 <= value <= 1.0):
        raise InvalidInput(f"{name}: expected a probability 0..1, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class PersonChain:
    """The person's gaze as the decision process sees it: per control step, the
    probability of looking away while looking (``p_away``) and of looking back while
    away (``p_back``), each given whether the robot looked at the person in the step
    before (index 0: it did not, 1: it did), and of looking at the first step."""

    p_away: tuple[float, float]
    p_back: tuple[float, float]
    p_initially_looking: float = 0.5

    def __post_init__(self) -> None:
        for name in ("p_away", "p_back"):
            values = getattr(self, name)
            if len(values) != 2:
                raise InvalidInput(f"{name}: expected two probabilities (robot not looking, "
                                   f"looking), got {values!r}")
            object.__setattr__(self, name, tuple(_probability(name, v) for v in values))
        object.__setattr__(self, "p_initially_looking",
                           _probability("p_initially_looking", self.p_initially_looking))

    @classmethod
    def ignoring_robot(cls, p_away: float, p_back: float,
                       p_initially_looking: float = 0.5) -> "PersonChain":
        """A person who does not respond to the robot (hri_sim's Markov participant)."""
        return cls((p_away, p_away), (p_back, p_back), p_initially_looking)

    # As a controllers.policies.aware.PersonModel (mpc-aware plans with it too).
    @property
    def reacts(self) -> bool:
        return self.p_away[0] != self.p_away[1] or self.p_back[0] != self.p_back[1]

    dwells = False

    def probability(self, state, robot, dwell) -> np.ndarray:
        """The switch probability for arrays of the person's state (1: looking), whether
        the robot looked in the step before, and the dwell (not used)."""
        state, robot = np.asarray(state), np.asarray(robot, dtype=int)
        return np.where(state == 1, np.asarray(self.p_away)[robot], np.asarray(self.p_back)[robot])

    def p_looking(self, h_prev: int, robot_looked: int) -> float:
        """P(the person looks at step k | their gaze and the robot's at step k - 1)."""
        return 1.0 - self.p_away[robot_looked] if h_prev else self.p_back[robot_looked]


@dataclass(frozen=True)
class Grid:
    """Where the remainder R_T is tabulated: spacing in connection and awkwardness units."""

    connection: float = 2.5
    awkwardness: float = 2.5

    def __post_init__(self) -> None:
        for name in ("connection", "awkwardness"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (
                    math.isfinite(v) and v > 0):
                raise InvalidInput(f"grid {name}: expected a positive spacing, got {v!r}")


def _axis(low: float, high: float, spacing: float) -> np.ndarray:
    n = max(2, int(math.ceil((high - low) / spacing - 1e-9)) + 1)
    return low + spacing * np.arange(n)


@dataclass
class OptimalTables:
    """The dynamic programme's solution for one model, person and session length."""

    model: EyeContactModel
    person: PersonChain
    steps: int
    grid: Grid
    conn_axis: np.ndarray
    awk_axis: np.ndarray
    m_max: int
    alpha: np.ndarray            # (steps + 1,) the x_c^2 coefficient of V_T
    beta: np.ndarray             # (steps + 1,) the x_a^2 coefficient
    remainder: np.ndarray        # (steps + 1, m_max + 1, 2, n_c, n_a) float32: R_T
    solve_s: float               # CPU time of the computation

    # -- the one-step look-ahead, at any exact state ------------------------------------
    def q_values(self, to_go: int, x_c: float, x_a: float, m: int, h: int | None) -> np.ndarray:
        """E[c(x') + V_{to_go - 1}(s')] for g = 0, 1 from an exact state; h None: the
        first step, the person's gaze drawn from p_initially_looking."""
        if not 1 <= to_go <= self.steps:
            raise InvalidInput(f"steps to go: expected 1..{self.steps}, got {to_go}")
        md = self.model
        looked = int(m > 0)
        stare = float(m * md.dt >= md.m_z * x_c + md.b_z)
        p1 = self.person.p_initially_looking if h is None else self.person.p_looking(h, looked)
        q = np.zeros(2)
        for g in (0, 1):
            for h_next, p in ((1, p1), (0, 1.0 - p1)):
                if p == 0.0:
                    continue
                u = np.array([g, h_next, float(g != h_next), stare, float(g != looked)])
                xc = x_c + md.dt * (md.A[0, 0] * x_c + md.B[0] @ u)
                xa = x_a + md.dt * (md.A[1, 1] * x_a + md.B[1] @ u)
                q[g] += p * (self._stage(xc, xa) + self._value(to_go - 1, xc, xa,
                                                               min(g * (m + 1), self.m_max), h_next))
        return q

    def _stage(self, xc: float, xa: float) -> float:
        (rc, ra), (qc, qa) = self.model.goal.y_ref, self.model.goal.q
        return qc * (xc - rc) ** 2 + qa * (xa - ra) ** 2

    def _value(self, to_go: int, xc: float, xa: float, m: int, h: int) -> float:
        if to_go == 0:
            return 0.0
        table = self.remainder[to_go, m, h]
        i, ti = _cell(self.conn_axis, xc)
        j, tj = _cell(self.awk_axis, xa)
        r = ((1 - ti) * ((1 - tj) * table[i, j] + tj * table[i, j + 1])
             + ti * ((1 - tj) * table[i + 1, j] + tj * table[i + 1, j + 1]))
        return float(self.alpha[to_go] * xc * xc + self.beta[to_go] * xa * xa + r)

    def expected_cost(self) -> float:
        """The optimum's expected cost of a whole session from the start (x = 0)."""
        return float(self.q_values(self.steps, 0.0, 0.0, 0, None).min())


def _cell(axis: np.ndarray, x: float) -> tuple[int, float]:
    """The grid cell holding x and x's position in it (outside the grid: the edge cell,
    extrapolated linearly)."""
    h = axis[1] - axis[0]
    i = int(min(max(math.floor((x - axis[0]) / h), 0), len(axis) - 2))
    return i, (x - axis[i]) / h


def solve(model: EyeContactModel, person: PersonChain, steps: int, grid: Grid = Grid()
          ) -> OptimalTables:
    """The dynamic programme for a session of ``steps`` control steps (module docstring)."""
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) \
            or not 1 <= steps <= MAX_STEPS:
        raise InvalidInput(f"steps: expected a whole number 1..{MAX_STEPS}, got {steps!r}")
    t0 = time.process_time()
    steps = int(steps)
    (c_lo, c_hi), (a_lo, a_hi) = reachable_range(model)
    xc_axis = _axis(c_lo, c_hi, grid.connection)
    xa_axis = _axis(a_lo, a_hi, grid.awkwardness)
    nc, na = len(xc_axis), len(xa_axis)
    dt = model.dt
    # Beyond m_max the gaze run stares at every x_c of the grid: m dt >= m_z x_c + b_z.
    m_max = int(math.ceil((model.m_z * xc_axis[-1] + model.b_z) / dt)) + 1
    n_m = m_max + 1
    # Every node, as flat arrays over (m, h, i_c, i_a).
    m, h, ic, ia = (a.ravel() for a in np.meshgrid(np.arange(n_m), (0, 1), np.arange(nc),
                                                   np.arange(na), indexing="ij"))
    xc, xa = xc_axis[ic], xa_axis[ia]
    n = m.size
    looked = (m > 0).astype(float)
    stare = (m * dt >= model.m_z * xc + model.b_z).astype(float)
    p_away = np.array(person.p_away)[looked.astype(int)]
    p_back = np.array(person.p_back)[looked.astype(int)]
    p_look = np.where(h == 1, 1.0 - p_away, p_back)
    a_c, a_a = 1.0 + dt * model.A[0, 0], 1.0 + dt * model.A[1, 1]
    B = model.B
    (rc, ra), (qc, qa) = model.goal.y_ref, model.goal.q
    rows = np.arange(n)
    hc, ha = xc_axis[1] - xc_axis[0], xa_axis[1] - xa_axis[0]
    transitions, constant, xc2, xa2 = [], [], [], []
    for g in (0, 1):
        switched = (looked != g).astype(float)
        m_next = np.minimum(g * (m + 1), m_max)
        entries_r, entries_c, entries_v = [], [], []
        const = np.zeros(n)
        sq_c = np.zeros(n)
        sq_a = np.zeros(n)
        for h_next in (0, 1):
            p = p_look if h_next else 1.0 - p_look
            u = (g, h_next, float(g != h_next))
            inc_c = dt * (B[0, 0] * u[0] + B[0, 1] * u[1] + B[0, 2] * u[2] + B[0, 3] * stare
                          + B[0, 4] * switched)
            inc_a = dt * (B[1, 0] * u[0] + B[1, 1] * u[1] + B[1, 2] * u[2] + B[1, 3] * stare
                          + B[1, 4] * switched)
            nxc = a_c * xc + inc_c
            nxa = a_a * xa + inc_a
            const += p * (qc * (nxc - rc) ** 2 + qa * (nxa - ra) ** 2)
            sq_c += p * nxc * nxc
            sq_a += p * nxa * nxa
            i = np.clip(np.floor((nxc - xc_axis[0]) / hc), 0, nc - 2).astype(np.int64)
            j = np.clip(np.floor((nxa - xa_axis[0]) / ha), 0, na - 2).astype(np.int64)
            ti = (nxc - xc_axis[i]) / hc
            tj = (nxa - xa_axis[j]) / ha
            base = (m_next * 2 + h_next) * nc
            for di, wi in ((0, 1.0 - ti), (1, ti)):
                for dj, wj in ((0, 1.0 - tj), (1, tj)):
                    entries_r.append(rows)
                    entries_c.append((base + i + di) * na + j + dj)
                    entries_v.append(p * wi * wj)
        transitions.append(sparse.csr_matrix(
            (np.concatenate(entries_v), (np.concatenate(entries_r), np.concatenate(entries_c))),
            shape=(n, n)))
        constant.append(const)
        xc2.append(sq_c)
        xa2.append(sq_a)
    alpha = np.zeros(steps + 1)
    beta = np.zeros(steps + 1)
    for T in range(1, steps + 1):
        alpha[T] = a_c * a_c * (alpha[T - 1] + qc)
        beta[T] = a_a * a_a * (beta[T - 1] + qa)
    remainder = np.zeros((steps + 1, n), dtype=np.float32)
    previous = np.zeros(n)
    for T in range(1, steps + 1):
        q0 = constant[0] + alpha[T - 1] * xc2[0] + beta[T - 1] * xa2[0] + transitions[0] @ previous
        q1 = constant[1] + alpha[T - 1] * xc2[1] + beta[T - 1] * xa2[1] + transitions[1] @ previous
        previous = np.minimum(q0, q1) - alpha[T] * xc * xc - beta[T] * xa * xa
        remainder[T] = previous
    return OptimalTables(model=model, person=person, steps=steps, grid=grid, conn_axis=xc_axis,
                         awk_axis=xa_axis, m_max=m_max, alpha=alpha, beta=beta,
                         remainder=remainder.reshape(steps + 1, n_m, 2, nc, na),
                         solve_s=time.process_time() - t0)


class OptimalPolicy:
    """The argmin of the dynamic programme each control step; a GazePolicy.

    It needs the session's length (the steps to go) and is exact for the person and
    goal its tables were computed for, with ground-truth perception (it plans from
    the belief as if it were the truth)."""

    name = "optimal"
    decision_steps = 1

    def __init__(self, tables: OptimalTables):
        self.tables = tables

    def decide(self, belief: Belief, steps: int) -> list[int]:
        t = self.tables
        out = []
        if steps != 1:
            raise InvalidInput(f"steps: the optimal policy decides one step at a time, "
                               f"asked for {steps}")
        to_go = t.steps - belief.step
        if to_go < 1:
            raise InvalidInput(f"step {belief.step}: the optimum was computed for a session of "
                               f"{t.steps} steps")
        dt = t.model.dt
        m = int(belief.robot_gaze) * (int(round(belief.duration / dt)) + 1)
        h = None if belief.step == 0 else int(belief.human_gaze)
        q = t.q_values(to_go, belief.connection, belief.awkwardness, min(m, t.m_max), h)
        out.append(int(q[1] < q[0]))        # a tie looks away
        return out
