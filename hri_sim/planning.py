"""The MPC in the loop: re-plan every M steps, and never let a solver stop a session.

A solve that raises a SolverError, or returns after its deadline, is counted and
replaced: first by the rest of the previous plan (while it still covers the next
M steps), then by the exact solver. The original, in the same place, flipped the
robot's gaze after three failures.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from controllers.errors import SolverError
from controllers.eye_contact import EyeContactMPC, InteractionState, Plan, SolveInput
from controllers.eye_contact.exact import ExactMPC


@dataclass(frozen=True)
class SolveRecord:
    step: int
    plan: Plan
    source: str              # "mpc", "previous_plan" or "exact_fallback"
    mpc_ms: float | None     # how long the configured MPC took (None if it raised)
    failure: str | None = None


@dataclass
class Planner:
    mpc: EyeContactMPC
    deadline_s: float
    records: list[SolveRecord] = field(default_factory=list)
    solver_failures: int = 0
    deadline_misses: int = 0
    _fallback: ExactMPC | None = None
    _previous: tuple[int, ...] = ()

    def plan(self, step: int, state: InteractionState) -> tuple[int, ...]:
        """The next M decisions from the carried state."""
        M = self.mpc.model.control_horizon
        start = SolveInput.from_state(state)
        failure = None
        mpc_ms = None
        try:
            plan = self.mpc.solve(start)
            mpc_ms = plan.solve_ms
            if plan.solve_ms > self.deadline_s * 1e3:
                self.deadline_misses += 1
                failure = f"deadline: {plan.solve_ms:.1f} ms"
        except SolverError as exc:
            self.solver_failures += 1
            failure = str(exc)
        if failure is None:
            source = "mpc"
        elif len(self._previous) >= 2 * M:
            plan = Plan(robot_gaze=self._previous[M:], cost=float("nan"), solve_ms=0.0,
                        backend="previous", status="fallback")
            source = "previous_plan"
        else:
            if self._fallback is None:
                self._fallback = ExactMPC(self.mpc.model)
            plan = self._fallback.solve(start)
            source = "exact_fallback"
        self.records.append(SolveRecord(step=step, plan=plan, source=source, mpc_ms=mpc_ms,
                                        failure=failure))
        self._previous = plan.robot_gaze
        return plan.robot_gaze[:M]

    @property
    def solve_ms(self) -> np.ndarray:
        """The configured MPC's solve times, late ones included."""
        return np.array([r.mpc_ms for r in self.records if r.mpc_ms is not None])
