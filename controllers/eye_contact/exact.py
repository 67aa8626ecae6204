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
from controllers.eye_contact.mpc import MAX_EXACT_HORIZON, Plan, SolveInput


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
        # Row k is sequence k: g_p = bit (T-1-p) of k, so rows are in lexicographic order
        # and ties resolve to the sequence that looks away earliest.
        bits = (np.arange(n)[:, None] >> np.arange(T - 1, -1, -1)[None, :]) & 1
        G = bits.astype(float)
        self._gaze = bits.astype(np.int8)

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

    def _evaluate_tables(self, start: SolveInput, staring_at_start: int):
        m = self.model
        h = start.human_gaze
        d = self._run_dt + self._unbroken * start.duration
        conn = start.connection * self._pow_c + self._conn_robot
        if h:
            conn = conn + self._conn_human
        stare_drop = self._b_stare_c * self._Lc      # row j: effect of staring at j (negative)
        staring = np.zeros((d.shape[0], m.horizon - 1))
        if staring_at_start:
            staring[:, 0] = 1.0
            conn = conn + stare_drop[0]
        for p in range(1, m.horizon - 1):
            threshold = m.m_z * conn[:, p - 1] + m.b_z
            col = d[:, p] >= threshold
            if col.any():
                staring[:, p] = col
                conn = conn + np.outer(col, stare_drop[p])
        awk = start.awkwardness * self._pow_a + self._awk[h, start.switched]
        if staring.any():
            awk = awk + staring @ self._stare_response_a
        err_c = conn[:, 1:] - self._ref[0]
        err_a = awk[:, 1:] - self._ref[1]
        cost = self._q[0] * np.einsum("ij,ij->i", err_c, err_c) \
            + self._q[1] * np.einsum("ij,ij->i", err_a, err_a)
        best = int(np.argmin(cost))
        return cost, tuple(int(v) for v in self._gaze[best]), conn[best], awk[best]

    def _evaluate_prefixes(self, start: SolveInput, staring_at_start: int):
        m = self.model
        P, dt = m.horizon, m.dt
        A, B = m.A, m.B
        decay = 1.0 + dt * np.diag(A)
        h = start.human_gaze
        n = 1 << (P - 1)
        # Level p holds the 2^p prefixes g_0..g_{p-1} in slots [0, 2^p); the children
        # of slot k are k (g_p = 0) and k + 2^p (g_p = 1), so bit p of a slot is g_p.
        conn, awk, d, prev_gaze, cost = (np.empty(n) for _ in range(5))
        conn[0], awk[0], d[0], cost[0] = start.connection, start.awkwardness, start.duration, 0.0
        z = np.full(1, start.threshold)
        history = []      # per level: (conn, awk) of every prefix, for the prediction
        for p in range(P - 1):
            k = 1 << p
            c, a, dd = conn[:k], awk[:k], d[:k]
            staring = np.full(k, float(staring_at_start)) if p == 0 else (dd >= z).astype(float)
            z = m.m_z * c + m.b_z                                  # threshold of step p + 1
            base_c = decay[0] * c + dt * (B[0, 1] * h + B[0, 3] * staring)
            base_a = decay[1] * a + dt * (B[1, 3] * staring)
            if p == 0:
                switch0 = switch1 = float(start.switched)
            else:
                switch0, switch1 = prev_gaze[:k], 1.0 - prev_gaze[:k]
            new_a0 = base_a + dt * (B[1, 2] * h + B[1, 4] * switch0)
            new_a1 = base_a + dt * (B[1, 2] * (1 - h) + B[1, 4] * switch1)
            conn[k:2 * k] = base_c + dt * B[0, 0]
            conn[:k] = base_c
            awk[:k], awk[k:2 * k] = new_a0, new_a1
            d[k:2 * k] = dd + dt
            d[:k] = 0.0
            cost[k:2 * k] = cost[:k]
            prev_gaze[:k], prev_gaze[k:2 * k] = 0.0, 1.0
            z = np.concatenate([z, z])
            e_c = conn[:2 * k] - self._ref[0]
            e_a = awk[:2 * k] - self._ref[1]
            cost[:2 * k] += self._q[0] * e_c * e_c + self._q[1] * e_a * e_a
            history.append((conn[:2 * k].copy(), awk[:2 * k].copy()))
        best = int(np.argmin(cost))
        gaze = tuple((best >> p) & 1 for p in range(P - 1))
        # Prefix slot of the best sequence at level p: its low p + 1 bits.
        predicted_c = [start.connection] + [history[p][0][best & ((2 << p) - 1)] for p in range(P - 1)]
        predicted_a = [start.awkwardness] + [history[p][1][best & ((2 << p) - 1)] for p in range(P - 1)]
        return cost, gaze, np.array(predicted_c), np.array(predicted_a)

    def _staring_at_start_options(self, start: SolveInput) -> tuple[int, ...]:
        # At d_0 == z_0 the big-M form allows either staring flag: both are candidates.
        if start.duration == start.threshold:
            return (0, 1)
        return (int(start.duration >= start.threshold),)

    def all_costs(self, start: SolveInput) -> tuple[np.ndarray, np.ndarray]:
        """Every plan and its cost: ``(gaze (2^(P-1), P-1) of 0/1, cost (2^(P-1),))``.

        For checks (is the optimum unique?) and for studying the cost landscape.
        """
        T = self.model.horizon - 1
        evaluate = self._evaluate_tables if self.method == "tables" else self._evaluate_prefixes
        cost = np.min([evaluate(start, s)[0] for s in self._staring_at_start_options(start)], axis=0)
        index = np.arange(cost.size)[:, None]
        if self.method == "tables":
            gaze = (index >> np.arange(T - 1, -1, -1)[None, :]) & 1
        else:
            gaze = (index >> np.arange(T)[None, :]) & 1
        return gaze.astype(np.int8), cost

    def solve(self, start: SolveInput) -> Plan:
        t0 = time.perf_counter()
        evaluate = self._evaluate_tables if self.method == "tables" else self._evaluate_prefixes
        options = self._staring_at_start_options(start)
        if len(options) == 1:
            costs, gaze, conn, awk = evaluate(start, options[0])
        else:
            costs, gaze, conn, awk = min((evaluate(start, s) for s in options),
                                         key=lambda r: r[0].min())
        solve_ms = (time.perf_counter() - t0) * 1e3
        return Plan(robot_gaze=gaze, cost=float(costs.min()),
                    solve_ms=solve_ms, backend=self.name,
                    predicted=np.column_stack([conn, awk]))
