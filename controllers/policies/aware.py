"""The MPC that knows how the person's gaze moves ("mpc-aware").

The paper's MPC holds the person's last perceived gaze over the horizon. This one
minimises the **expected** cost over the horizon: every sequence of the person's
gaze h_0 .. h_{P-2} is enumerated with its probability under the person's model
(from the last perceived gaze, each step a switch or not), and every robot plan
g_0 .. g_{P-2} is evaluated against every one of them, vectorised over the (plan,
person) grid. The plan is open loop, as the paper's: the lowest expected cost, ties
to the plan that looks away earliest (the exact solver's order).

Otherwise the horizon model is the paper's (controllers.eye_contact.mpc.rollout):
staring is d_p >= z_p (a tie d == z stares, the plant's rule), the switch flag at
p = 0 is the carried one. With p = 0 (a person who never switches) the plans are
the exact MPC's wherever it has no tie.

The person's model is either a two-state chain, ``p_stop`` (looking -> away) and
``p_start`` (away -> looking) a step (rate * dt, the synthetic Markov person's own),
or any ``PersonModel``: switch probabilities by the person's state, whether they saw
the robot looking in the step before, and how long their gaze has held. Then the
probability of a sequence follows the plan (h_0 reacts to the robot's last gaze,
h_{p+1} to g_p, which the person is taken to see as planned) and the perceived
gaze's dwell (Belief.human_dwell): the expected cost of a plan is its cost under each
sequence weighted by that sequence's probability given the plan.
"""

from __future__ import annotations

import time

import numpy as np

from controllers.errors import InvalidInput
from controllers.eye_contact.model import EyeContactModel
from controllers.eye_contact.mpc import Plan, SolveInput
from typing import Protocol

from controllers.policies.base import Belief

#: 2^(P-1) plans x 2^(P-1) person sequences: P = 10 is already 262 144 pairs a step.
MAX_AWARE_HORIZON = 10


class PersonModel(Protocol):
    """A person's gaze model as switch probabilities (hri_sim.participants.hazard
    .SwitchHazard is one): ``probability(state, robot, dwell)`` for arrays of the
    person's state (1: looking), whether they saw the robot looking in the step before,
    and the steps their gaze has held (>= 1); ``reacts``, ``dwells``: whether it
    depends on the robot, on the dwell."""

    reacts: bool
    dwells: bool

    def probability(self, state, robot, dwell) -> np.ndarray: ...


def _bits(n_bits: int) -> np.ndarray:
    """Row k: the bits of k, most significant first (plan order)."""
    k = np.arange(1 << n_bits)
    return ((k[:, None] >> np.arange(n_bits - 1, -1, -1)[None, :]) & 1).astype(np.int8)


class AwareMPC:
    """Expected-cost MPC over the person's Markov-chain gaze; a GazePolicy."""

    name = "mpc-aware"

    def __init__(self, model: EyeContactModel, p_stop: float = 0.0, p_start: float | None = None,
                 *, person: PersonModel | None = None):
        P = model.horizon
        if not 2 <= P <= MAX_AWARE_HORIZON:
            raise InvalidInput(f"horizon: mpc-aware takes 2..{MAX_AWARE_HORIZON}, got {P}")
        self.person = person
        p_start = p_stop if p_start is None else p_start
        for name, p in (("p_stop", p_stop), ("p_start", p_start)):
            if not (np.isfinite(p) and 0.0 <= p <= 1.0):
                raise InvalidInput(f"{name}: expected a probability 0..1, got {p!r}")
        self.model, self.p_stop, self.p_start = model, float(p_stop), float(p_start)
        T, dt, B = P - 1, model.dt, model.B
        self.decay_c, self.decay_a = 1.0 + dt * np.diag(model.A)
        G = _bits(T).astype(float)                     # (n, T) plans
        H = _bits(T).astype(float)                     # (m, T) person sequences
        self._gaze = _bits(T)
        # Probability of each person sequence given the last perceived gaze h_{-1}.
        self._weights = {}
        for last in (0, 1):
            prev = np.full(H.shape[0], float(last))
            w = np.ones(H.shape[0])
            for p in range(T):
                h = H[:, p]
                p_switch = np.where(prev == 1.0, self.p_stop, self.p_start)
                w *= np.where(h != prev, p_switch, 1.0 - p_switch)
                prev = h
            self._weights[last] = w
        keep = {last: np.flatnonzero(w > 0) for last, w in self._weights.items()}
        self._keep = keep                              # sequences of zero probability skipped
        # Per step, what does not depend on the start state or on staring: (T, n, m).
        self._inc_c = dt * (B[0, 0] * G.T[:, :, None] + B[0, 1] * H.T[:, None, :])
        not_reciprocated = (G.T[:, :, None] != H.T[:, None, :]).astype(float)
        switch_later = np.vstack([np.zeros((1, G.shape[0])), (G[:, 1:] != G[:, :-1]).T])  # (T, n)
        self._inc_a = {}
        for s in (0, 1):
            switches = switch_later.copy()
            switches[0] = float(s)
            self._inc_a[s] = dt * (B[1, 2] * not_reciprocated + B[1, 4] * switches[:, :, None])
        # Robot gaze durations d_p: run of ones so far (times dt), plus d_0 while unbroken.
        run = np.zeros((G.shape[0], P))
        unbroken = np.ones((G.shape[0], P))
        for p in range(1, P):
            run[:, p] = G[:, p - 1] * (run[:, p - 1] + 1)
            unbroken[:, p] = unbroken[:, p - 1] * G[:, p - 1]
        self._run_dt, self._unbroken = run * dt, unbroken
        self._stare_c, self._stare_a = dt * B[0, 3], dt * B[1, 3]
        # Sliced once per last perceived gaze: only the sequences it makes possible.
        self._weights_by = {last: self._weights[last][keep[last]] for last in (0, 1)}
        self._inc_c_by = {last: np.ascontiguousarray(self._inc_c[:, :, keep[last]]) for last in (0, 1)}
        self._inc_a_by = {(last, s): np.ascontiguousarray(self._inc_a[s][:, :, keep[last]])
                          for last in (0, 1) for s in (0, 1)}
        self._person_sequences = H.astype(np.int64)
        self._plans = G.astype(np.int64)
        self._by_dwell: dict = {}

    def sequence_weights(self, last: int, robot_last: int = 0, dwell: int = 1) -> np.ndarray:
        """The probability of each person sequence, (m,), or by plan, (n, m) when the
        person reacts to the robot: from the last perceived gaze, the robot's last gaze
        and the perceived gaze's dwell (the two-state chain's ignore the last two)."""
        if self.person is None:
            return self._weights[last]
        key = (last, robot_last, dwell if self.person.dwells else 1)
        if key in self._by_dwell:
            return self._by_dwell[key]
        H, G = self._person_sequences, self._plans
        m, T = H.shape
        prev = np.full(m, last)
        tau = np.full(m, key[2])
        weights = np.ones((G.shape[0], m) if self.person.reacts else m)
        for p in range(T):
            moved = H[:, p] != prev
            # Each sequence's chance of this step, for either robot gaze the person saw.
            step = [np.where(moved, q, 1.0 - q) for q in
                    (self.person.probability(prev, np.full(m, r), tau) for r in (0, 1))]
            if not self.person.reacts:
                weights = weights * step[0]
            elif p == 0:
                weights = weights * step[robot_last][None, :]
            else:                   # the robot's planned gaze of the step before, by plan
                weights = weights * np.stack(step)[G[:, p - 1]]
            tau = np.where(moved, 1, tau + 1)
            prev = H[:, p]
        if len(self._by_dwell) < 4096:      # the dwells a session meets are few
            self._by_dwell[key] = weights
        return weights

    def expected_costs(self, start: SolveInput, robot_last: int = 0, dwell: int = 1) -> np.ndarray:
        """The expected cost of every plan, in plan order (g_0 the most significant);
        robot_last, dwell: the robot's last gaze and the perceived gaze's dwell (read by
        a PersonModel that depends on them)."""
        last = start.human_gaze
        if self.person is None:
            inc_c, inc_a = self._inc_c_by[last], self._inc_a_by[last, start.switched]
            return self._costs(start, inc_c, inc_a) @ self._weights_by[last]
        weights = self.sequence_weights(last, robot_last, dwell)
        cost = self._costs(start, self._inc_c, self._inc_a[start.switched])
        return cost @ weights if weights.ndim == 1 else np.einsum("ij,ij->i", cost, weights)

    def _costs(self, start: SolveInput, inc_c: np.ndarray, inc_a: np.ndarray) -> np.ndarray:
        """(n, m') the cost of every plan under every person sequence of the increments given."""
        m = self.model
        T = m.horizon - 1
        # Staring at p >= 1: d_p >= m_z * conn_{p-1} + b_z, i.e. conn_{p-1} <= (d_p - b_z) / m_z.
        limit = ((self._run_dt + self._unbroken * start.duration - m.b_z) / m.m_z)[:, :, None]
        shape = (self._gaze.shape[0], inc_c.shape[2])
        conn = np.full(shape, float(start.connection))
        awk = np.full(shape, float(start.awkwardness))
        cost = np.zeros(shape)
        err = np.empty(shape)
        ref_c, ref_a = m.y_ref
        q_c, q_a = m.goal.q
        following = float(start.duration >= start.threshold)
        for p in range(T):
            stare = following
            if p + 1 < T:
                following = conn <= limit[:, p + 1]   # z_{p+1} uses conn_p: this step's start
            conn *= self.decay_c
            conn += inc_c[p]
            awk *= self.decay_a
            awk += inc_a[p]
            if p == 0:
                if stare:
                    conn += self._stare_c
                    awk += self._stare_a
            elif stare.any():
                conn += self._stare_c * stare
                awk += self._stare_a * stare
            if q_c:
                np.subtract(conn, ref_c, out=err)
                err *= err
                cost += q_c * err if q_c != 1.0 else err
            if q_a:
                np.subtract(awk, ref_a, out=err)
                err *= err
                cost += q_a * err if q_a != 1.0 else err
        return cost

    def solve(self, start: SolveInput, robot_last: int = 0, dwell: int = 1) -> Plan:
        t0 = time.perf_counter()
        expected = self.expected_costs(start, robot_last, dwell)
        best = int(np.argmin(expected))
        gaze = tuple(int(v) for v in self._gaze[best])
        return Plan(robot_gaze=gaze, cost=float(expected[best]),
                    solve_ms=(time.perf_counter() - t0) * 1e3, backend=self.name)

    def decide(self, belief: Belief, steps: int) -> tuple[int, ...]:
        start = SolveInput(connection=belief.connection, awkwardness=belief.awkwardness,
                           duration=belief.duration, threshold=belief.threshold,
                           human_gaze=belief.human_gaze, switched=belief.switched)
        plan = self.solve(start, belief.robot_gaze, belief.human_dwell)
        if steps > len(plan.robot_gaze):
            raise InvalidInput(f"steps: mpc-aware plans {len(plan.robot_gaze)} steps ahead, "
                               f"asked for {steps}")
        return plan.robot_gaze[:steps]
