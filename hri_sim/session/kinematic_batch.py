"""Many kinematic sessions of one length in lockstep, vectorised over the sessions.

What ``run_session`` does for one kinematic session with ground-truth perception
and no deadline (the decision is the gaze), done for S sessions at once: the exact
MPC's tabulated evaluation with a leading session axis, and the plant step on
arrays. The person's gaze is either drawn beforehand (``human_gaze``: the Markov
person, who does not react to the robot) or, for people of any built-in participant
model, step by step beside the robot's (``PeopleBatch``: each reacts to the robot's
decision of the step before, which is what a kinematic session's person sees). The same arithmetic in
the same order as controllers/eye_contact/exact.py and plant.py, so the decisions
are the same (tests/test_kinematic_batch.py checks them against run_session);
a solve with a staring tie (d = z) goes to the exact solver itself, as there.
It reads the exact solver's precomputed tables, so it follows that solver.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controllers.errors import InvalidInput
from controllers.eye_contact import EyeContactModel, SolveInput
from controllers.eye_contact.exact import ExactMPC
from controllers.eye_contact.mpc import TIE_TOLERANCE
from hri_sim.participants.hazard import SwitchHazard
from hri_sim.participants.markov import HumanTraits
from hri_sim.infra.randomness import independent_streams


@dataclass(frozen=True)
class BatchResult:
    """Per session s and control step k, as a session's signals."""

    u: np.ndarray           # (S, K, 5) inputs used in step k (u0 the robot's gaze)
    x: np.ndarray           # (S, K, 2) connection, awkwardness after step k
    dt: float

    def statistics(self) -> dict[str, np.ndarray]:
        """Robot gaze fraction, staring fraction and robot switches per minute, per session."""
        return gaze_statistics(self.u, self.dt)


def gaze_statistics(u: np.ndarray, dt: float) -> dict[str, np.ndarray]:
    """The three statistics from inputs u (..., K, 5), as hri_sim.session.statistics.summarize has them."""
    minutes = u.shape[-2] * dt / 60.0
    return {"robot_gaze": u[..., 0].mean(axis=-1), "staring": u[..., 3].mean(axis=-1),
            "switches_per_min": u[..., 4].sum(axis=-1) / minutes}


def _person_draws(seeds: list[int], steps: int) -> np.ndarray:
    """(S, K) the uniform numbers each session's person draws from its stream of the
    session seed, one a step (a Generator's random(n) is n successive random() draws)."""
    draws = np.empty((len(seeds), steps))
    for s, seed in enumerate(seeds):
        draws[s] = independent_streams(seed, ("human", "body", "perception"))["human"].random(steps)
    return draws


def human_gaze(traits: list[HumanTraits], seeds: list[int], steps: int, dt: float) -> np.ndarray:
    """(S, K) each session's true gaze, as run_session's SyntheticHuman draws it from the
    session seed: one uniform for the initial gaze, then one a step from the second step
    on, vectorised over sessions."""
    S = len(seeds)
    draws = _person_draws(seeds, steps)
    # rate * dt exactly as SyntheticHuman computes it.
    p_away = np.array([t.look_away_rate * dt for t in traits])
    p_back = np.array([t.look_back_rate * dt for t in traits])
    if np.any(p_away > 1.0) or np.any(p_back > 1.0) or np.any(p_away <= 0) or np.any(p_back <= 0):
        raise InvalidInput("human rates: rate * dt must be in (0, 1]")
    out = np.empty((S, steps), dtype=np.int8)
    looking = (draws[:, 0] < np.array([t.p_initially_looking for t in traits])).astype(np.int8)
    out[:, 0] = looking
    for k in range(1, steps):
        flip = draws[:, k] < np.where(looking == 1, p_away, p_back)
        looking = np.where(flip, 1 - looking, looking).astype(np.int8)
        out[:, k] = looking
    return out


class PeopleBatch:
    """S people of built-in participant models (each a hri_sim.participants.hazard
    .SwitchHazard), stepped in lockstep as run_session's people step: one uniform a step
    from the session seed's stream (the first for the initial gaze), a switch where it
    falls below the step's probability, which is read from the same tables."""

    def __init__(self, hazards: list[SwitchHazard], p_initially_looking, seeds: list[int],
                 steps: int):
        self.draws = _person_draws(seeds, steps)
        width = steps if any(h.dwells for h in hazards) else 1
        self.table = np.stack([np.broadcast_to(h.table(width)[:, :, :width], (2, 2, width))
                               for h in hazards])
        self._rows = np.arange(len(seeds))
        self.looking = (self.draws[:, 0] < np.asarray(p_initially_looking, dtype=float)).astype(np.int64)
        self.dwell = np.ones(len(seeds), dtype=np.int64)

    def step(self, k: int, robot_seen: np.ndarray) -> np.ndarray:
        """The gaze of step k >= 1, given what each person saw of the robot in step k - 1."""
        index = np.minimum(self.dwell, self.table.shape[3]) - 1
        p = self.table[self._rows, self.looking, robot_seen, index]
        flip = self.draws[:, k] < p
        self.looking = np.where(flip, 1 - self.looking, self.looking)
        self.dwell = np.where(flip, 1, self.dwell + 1)
        return self.looking


CHUNK = 32         # sessions per vectorised solve: the fastest of 16..200 on the dev machine


class BatchExactMPC:
    """ExactMPC's tabulated evaluation for many start states at once."""

    def __init__(self, model: EyeContactModel):
        self.mpc = ExactMPC(model, method="tables")
        self.model = model
        e = self.mpc
        self._awk_table = np.stack([np.stack([e._awk[h, s] for s in (0, 1)]) for h in (0, 1)])

    def solve(self, conn0, awk0, dur, thr, human, switched) -> np.ndarray:
        """(S, P-1) plans from S carried states (arrays of shape (S,))."""
        # In chunks whose (chunk, 2^(P-1), P) temporaries stay small: large fresh arrays
        # cost more in allocation than in arithmetic.
        parts = [self._solve(*(a[i:i + CHUNK] for a in (conn0, awk0, dur, thr, human, switched)))
                 for i in range(0, conn0.shape[0], CHUNK)]
        return np.concatenate(parts)

    def _solve(self, conn0, awk0, dur, thr, human, switched) -> np.ndarray:
        e, m = self.mpc, self.model
        S, P = conn0.shape[0], m.horizon
        T = P - 1
        n = e._gaze.shape[0]
        # Steps first while staring is resolved, so that each step's (S, n) slice is
        # contiguous; the same values as ExactMPC's (n, P) rows, element by element.
        conn = conn0[None, :, None] * e._pow_c[:, None, None] + e._conn_robot.T[:, None, :]
        looks = human == 1
        conn[:, looks] = conn[:, looks] + e._conn_human[:, None, None]
        # Staring at step p lowers connection from p + 1 on (stare_drop[p, :p + 1] is 0, so
        # adding the whole row, as ExactMPC does, changes nothing before p + 1).
        stare_drop = e._b_stare_c * e._Lc
        staring = np.zeros((T, S, n))
        first = dur >= thr
        staring[0, first] = 1.0
        conn[:, first] = conn[:, first] + stare_drop[0][:, None, None]
        closest = np.full(S, np.inf)         # the smallest |d_p - z_p| over p >= 1
        for p in range(1, T):
            d_p = e._run_dt[:, p] + e._unbroken[:, p] * dur[:, None]    # ExactMPC's d[:, p]
            margin = d_p - (m.m_z * conn[p - 1] + m.b_z)
            closest = np.minimum(closest, np.abs(margin).min(axis=1))
            col = margin >= 0
            if col.any():
                staring[p] = col
                conn[p + 1:] = conn[p + 1:] + col[None] * stare_drop[p, p + 1:, None, None]
        tie = np.abs(dur - thr) <= TIE_TOLERANCE
        if P > 2:
            tie |= closest <= TIE_TOLERANCE
        # Back to ExactMPC's layout for the sums, so each row is summed as there.
        conn = np.ascontiguousarray(conn.transpose(1, 2, 0))
        staring = np.ascontiguousarray(staring.transpose(1, 2, 0))
        awk = awk0[:, None, None] * e._pow_a[None, None, :] + self._awk_table[human, switched]
        # awk + staring @ response and the einsums as ExactMPC computes them per solve, with a
        # leading session axis (each row's sum in the same order: checked against run_session).
        awk = awk + staring @ e._stare_response_a
        err_c = conn[:, :, 1:] - e._ref[0]
        err_a = awk[:, :, 1:] - e._ref[1]
        cost = e._q[0] * np.einsum("sij,sij->si", err_c, err_c) \
            + e._q[1] * np.einsum("sij,sij->si", err_a, err_a)
        plans = e._gaze[np.argmin(cost, axis=1)].copy()
        for s in np.flatnonzero(tie):
            plans[s] = e.solve(SolveInput(connection=float(conn0[s]), awkwardness=float(awk0[s]),
                                          duration=float(dur[s]), threshold=float(thr[s]),
                                          human_gaze=int(human[s]), switched=int(switched[s]))).robot_gaze
        return plans


def batch_plant_step(model: EyeContactModel, x: np.ndarray, prev_u: np.ndarray, d: np.ndarray,
                     g: np.ndarray, h: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """controllers.eye_contact.plant.plant_step for S sessions at once, to the bit: from
    x (S, 2), the inputs of the step before prev_u (S, 5) and the durations d (S,), with
    the robot's gaze g and the person's h (S,) of this step, the new (x, u, d, z)."""
    previous = prev_u[:, 0]
    switched = (previous != g).astype(np.int64)
    d = previous * (d + model.dt)
    z = model.m_z * x[:, 0] + model.b_z
    u = np.column_stack([g, h, (g != h).astype(np.int64), (d >= z).astype(np.int64), switched])
    # plant_step: (A x + B u) dt + x; A is diagonal and B's entries whole numbers, so the
    # products and sums below are the matrix products' to the bit.
    A, dt = model.A, model.dt
    bu = u.astype(float) @ model.B.T
    x = np.column_stack([(A[0, 0] * x[:, 0] + bu[:, 0]) * dt + x[:, 0],
                         (A[1, 1] * x[:, 1] + bu[:, 1]) * dt + x[:, 1]])
    return x, u, d, z


def run_batch(model: EyeContactModel, gaze: np.ndarray | None = None, *,
              people: PeopleBatch | None = None) -> BatchResult:
    """Kinematic sessions of the MPC in the loop, one per row of ``gaze`` (S, K), or one
    per person of ``people`` (their gaze drawn as the sessions run)."""
    if (gaze is None) == (people is None):
        raise InvalidInput("run_batch: give the gaze or the people, one of them")
    S, K = gaze.shape if gaze is not None else people.draws.shape
    M, dt = model.control_horizon, model.dt
    mpc = BatchExactMPC(model)
    x = np.zeros((S, 2))
    prev_u = np.zeros((S, 5), dtype=np.int64)
    d = np.zeros(S)
    z = np.full(S, model.b_z)
    us = np.zeros((S, K, 5), dtype=np.int8)
    xs = np.zeros((S, K, 2))
    plan = np.zeros((S, M), dtype=np.int64)
    for k in range(K):
        if k % M == 0:
            plan = mpc.solve(x[:, 0], x[:, 1], d, z, prev_u[:, 1], prev_u[:, 4])[:, :M]
        previous = prev_u[:, 0]
        if gaze is not None:
            h = gaze[:, k].astype(np.int64)
        else:           # the person saw the decision of the step before
            h = people.looking if k == 0 else people.step(k, previous)
        x, u, d, z = batch_plant_step(model, x, prev_u, d, plan[:, k % M], h)
        prev_u = u
        us[:, k], xs[:, k] = u, x
    return BatchResult(u=us, x=xs, dt=dt)
