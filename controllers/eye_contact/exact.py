"""The exact eye-contact MPC: the true optimum without a MIP solver.

Every one of the 2^(P-1) gaze sequences is evaluated, vectorised, in one of two
ways that give the same numbers:

- tables (short horizons): everything that does not depend on the start state is
  tabulated when the solver is built (the sequences, their switch flags, gaze-run
  lengths for the duration d, the linear responses of connection and awkwardness
  to each input). A solve then needs only the staring flags, which are sequential
  (the threshold at step p depends on the connection at p-1, which staring
  lowers): one vectorised pass over p. Few numpy calls, P * 2^(P-1) elements.
- prefixes (long horizons): the sequences are grown one decision at a time, each
  prefix's state and partial cost computed once and shared by all its
  continuations: about 2 * 2^(P-1) element updates instead of P * 2^(P-1).
"""

from __future__ import annotations

import time

import numpy as np

from controllers.errors import InvalidInput
from controllers.eye_contact.model import EyeContactModel
from controllers.eye_contact.mpc import MAX_EXACT_HORIZON, TIE_TOLERANCE, Plan, SolveInput


def _response_matrix(decay: float, dt: float, P: int) -> np.ndarray:
    """L[j, p] = dt * decay^(p-1-j) for j < p: the effect of a unit input at step j on x_p."""
    L = np.zeros((P - 1, P))
    for j in range(P - 1):
        for p in range(j + 1, P):
            L[j, p] = dt * decay ** (p - 1 - j)
    return L


#: Above this horizon the prefix method is faster. Medians on the 2-core dev
#: machine: P=8 tables 0.07 ms / prefixes 0.16 ms; P=12 0.66 / 0.28 ms; P=16 18 / 2 ms.
TABLES_MAX_HORIZON = 9


class ExactMPC:
    """Vectorised enumeration over every gaze sequence of the horizon."""

    name = "exact"

    def __init__(self, model: EyeContactModel, method: str = "auto"):
        P = model.horizon
        if not 2 <= P <= MAX_EXACT_HORIZON:
            raise InvalidInput(f"horizon: the exact backend takes 2..{MAX_EXACT_HORIZON}, got {P}")
        if method == "auto":
            method = "tables" if P <= TABLES_MAX_HORIZON else "prefixes"
        if method not in ("tables", "prefixes"):
            raise InvalidInput(f"method: expected auto, tables or prefixes, got {method!r}")
        self.model = model
        self.method = method
        self._ref = model.y_ref
        self._q = np.asarray(model.goal.q, dtype=float)
        if method == "tables":
            self._build_tables()

    def _build_tables(self) -> None:
        model = self.model
        P = model.horizon
        T = P - 1
        n = 1 << T
        dt = model.dt
        # Row k is plan k: g_p = bit (T-1-p) of k, so rows are in plan (lexicographic)
        # order and equal costs resolve to the plan that looks away earliest.
        bits = (np.arange(n)[:, None] >> np.arange(T - 1, -1, -1)[None, :]) & 1
        G = bits.astype(float)
        self._gaze = bits.astype(np.int8)
        self._margins = np.zeros((n, P - 1))    # d_p - z_p per plan, reused by every solve

        # Duration d_p = (trailing run of ones in g_0..g_{p-1}) * dt, plus d_0 if unbroken.
        run = np.zeros((n, P))
        unbroken = np.ones((n, P))
        for p in range(1, P):
            run[:, p] = G[:, p - 1] * (run[:, p - 1] + 1)
            unbroken[:, p] = unbroken[:, p - 1] * G[:, p - 1]
        self._run_dt = run * dt
        self._unbroken = unbroken

        A, B = model.A, model.B
        decay_c, decay_a = 1.0 + dt * A[0, 0], 1.0 + dt * A[1, 1]
        self._Lc = _response_matrix(decay_c, dt, P)
        La = _response_matrix(decay_a, dt, P)
        self._pow_c = decay_c ** np.arange(P)
        self._pow_a = decay_a ** np.arange(P)
        self._b_robot, self._b_human, self._b_stare_c = B[0, 0], B[0, 1], B[0, 3]
        self._stare_drop = self._b_stare_c * self._Lc   # row j: effect of staring at j (negative)
        self._stare_response_a = B[1, 3] * La          # (T, P)

        # Connection without staring: robot gaze and (held) human gaze.
        self._conn_robot = B[0, 0] * (G @ self._Lc)
        self._conn_human = B[0, 1] * self._Lc.sum(axis=0)
        # Awkwardness without staring, for each held human gaze h and initial switch flag s.
        switch_later = (G[:, 1:] != G[:, :-1]).astype(float)
        self._awk = {}
        for h in (0, 1):
            not_reciprocated = G if h == 0 else 1.0 - G
            for s in (0, 1):
                switches = np.hstack([np.full((n, 1), float(s)), switch_later])
                self._awk[h, s] = (B[1, 2] * not_reciprocated + B[1, 4] * switches) @ La

    def _evaluate_tables(self, start: SolveInput):
        """The tabulated evaluation, or None when a tie d_p == z_p needs branching."""
        m = self.model
        h = start.human_gaze
        if abs(start.duration - start.threshold) <= TIE_TOLERANCE:
            return None
        d = self._run_dt + self._unbroken * start.duration
        conn = start.connection * self._pow_c + self._conn_robot
        if h:
            conn = conn + self._conn_human
        stare_drop = self._stare_drop
        staring = np.zeros((d.shape[0], m.horizon - 1))
        if start.duration >= start.threshold:
            staring[:, 0] = 1.0
            conn = conn + stare_drop[0]
        margins = self._margins
        for p in range(1, m.horizon - 1):
            margin = np.subtract(d[:, p], m.m_z * conn[:, p - 1] + m.b_z, out=margins[:, p])
            col = margin >= 0
            if col.any():
                staring[:, p] = col
                conn = conn + np.outer(col, stare_drop[p])
        if m.horizon > 2 and np.abs(margins[:, 1:]).min() <= TIE_TOLERANCE:
            return None                      # a tie somewhere: the branching method decides
        awk = start.awkwardness * self._pow_a + self._awk[h, start.switched]
        if staring.any():
            awk = awk + staring @ self._stare_response_a
        err_c = conn[:, 1:] - self._ref[0]
        err_a = awk[:, 1:] - self._ref[1]
        cost = self._q[0] * np.einsum("ij,ij->i", err_c, err_c) \
            + self._q[1] * np.einsum("ij,ij->i", err_a, err_a)
        best = int(np.argmin(cost))          # rows are in plan order: the first is the smallest
        return cost, np.arange(cost.size), best, conn[best], awk[best]

    def _evaluate_prefixes(self, start: SolveInput):
        """Grow every gaze sequence one decision at a time, each prefix computed once.

        Candidates are (prefix, staring choices); a tie d_p == z_p, where the big-M
        form allows either staring value, splits a candidate in two. ``plan`` is a
        candidate's plan index: g_p is bit (T-1-p), so index order is plan order.
        """
        m = self.model
        P, dt = m.horizon, m.dt
        T = P - 1
        B = m.B
        decay_c, decay_a = 1.0 + dt * np.diag(m.A)
        h = start.human_gaze
        conn = np.array([start.connection])
        awk = np.array([start.awkwardness])
        d = np.array([start.duration])
        z = np.array([start.threshold])
        prev = np.zeros(1)
        cost = np.zeros(1)
        plan = np.zeros(1, dtype=np.int64)
        history = []     # per level: (parent of each candidate, conn, awk)
        for p in range(T):
            margin = d - z
            staring = (margin >= 0).astype(float)
            parent = np.arange(conn.size)
            tie = np.flatnonzero(np.abs(margin) <= TIE_TOLERANCE)
            if tie.size:
                parent = np.concatenate([parent, tie])
                staring = np.concatenate([staring, 1.0 - staring[tie]])
                conn, awk, d, prev, cost, plan = (a[parent] for a in (conn, awk, d, prev, cost, plan))
            z_next = m.m_z * conn + m.b_z
            base_c = decay_c * conn + dt * (B[0, 1] * h + B[0, 3] * staring)
            base_a = decay_a * awk + dt * (B[1, 3] * staring)
            switch0, switch1 = (float(start.switched),) * 2 if p == 0 else (prev, 1.0 - prev)
            conn = np.concatenate([base_c, base_c + dt * B[0, 0]])
            awk = np.concatenate([base_a + dt * (B[1, 2] * h + B[1, 4] * switch0),
                                  base_a + dt * (B[1, 2] * (1 - h) + B[1, 4] * switch1)])
            n = base_c.size
            d = np.concatenate([np.zeros(n), d + dt])
            z = np.concatenate([z_next, z_next])
            prev = np.repeat([0.0, 1.0], n)
            plan = np.concatenate([plan, plan | (1 << (T - 1 - p))])
            e_c, e_a = conn - self._ref[0], awk - self._ref[1]
            cost = np.concatenate([cost, cost]) + self._q[0] * e_c * e_c + self._q[1] * e_a * e_a
            history.append((np.concatenate([parent, parent]), conn, awk))
        lowest = np.flatnonzero(cost == cost.min())
        best = int(lowest[np.argmin(plan[lowest])])       # ties: the first plan in plan order
        predicted_c, predicted_a = np.empty(P), np.empty(P)
        predicted_c[0], predicted_a[0] = start.connection, start.awkwardness
        k = best
        for p in range(T - 1, -1, -1):
            parents, c, a = history[p]
            predicted_c[p + 1], predicted_a[p + 1] = c[k], a[k]
            k = parents[k]
        return cost, plan, best, predicted_c, predicted_a

    def _evaluate(self, start: SolveInput):
        if self.method == "tables":
            result = self._evaluate_tables(start)
            if result is not None:
                return result
        return self._evaluate_prefixes(start)

    def all_costs(self, start: SolveInput) -> tuple[np.ndarray, np.ndarray]:
        """Every plan and its cost: ``(gaze (2^(P-1), P-1) of 0/1, cost (2^(P-1),))``,
        in plan order (g_0 the most significant). A plan's cost is its cheapest over
        the staring choices that ties allow. For checks (is the optimum unique?)."""
        T = self.model.horizon - 1
        cost, plan, _, _, _ = self._evaluate(start)
        by_plan = np.full(1 << T, np.inf)
        np.minimum.at(by_plan, plan, cost)
        index = np.arange(1 << T)[:, None]
        gaze = (index >> np.arange(T - 1, -1, -1)[None, :]) & 1
        return gaze.astype(np.int8), by_plan

    def solve(self, start: SolveInput) -> Plan:
        t0 = time.perf_counter()
        cost, plan, best, conn, awk = self._evaluate(start)
        T = self.model.horizon - 1
        index = int(plan[best])
        gaze = tuple((index >> (T - 1 - p)) & 1 for p in range(T))
        solve_ms = (time.perf_counter() - t0) * 1e3
        return Plan(robot_gaze=gaze, cost=float(cost[best]), solve_ms=solve_ms, backend=self.name,
                    predicted=np.column_stack([conn, awk]))
