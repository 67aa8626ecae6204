"""Replaying the original 2016 logs through our MPC (the spec's "Replaying a log").

For each row i with i mod M = 0 and i >= M, the MPC is given the carried state of
row i-1 (x, d, z, its human gaze and switch flag) and its first M decisions are
compared with the robot gaze logged in rows i .. i+M-1.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from controllers.eye_contact import EyeContactMPC, InteractionState, SolveInput
from controllers.eye_contact.model import STARING
from hri_sim.original_logs.log_format import OriginalLog

#: Awkward-goal runs stare about 30 % of the time, connection runs about 1 %.
AWKWARD_STARING_FRACTION = 0.10


def infer_goal(log: OriginalLog) -> str:
    """The goal of a log, from how often its robot stared (headers do not say)."""
    return "awkward" if log.u[:, STARING].mean() > AWKWARD_STARING_FRACTION else "connection"


def state_at(log: OriginalLog, row: int) -> InteractionState:
    return InteractionState(x=(float(log.x[row, 0]), float(log.x[row, 1])),
                            u=tuple(int(v) for v in log.u[row]),
                            d=float(log.d[row]), z=float(log.z[row]))


@dataclass
class ReplayResult:
    goal: str
    decisions: int = 0
    agreed: int = 0
    mismatched_rows: list[int] = field(default_factory=list)
    solve_ms: list[float] = field(default_factory=list)

    @property
    def agreement(self) -> float:
        return self.agreed / self.decisions if self.decisions else float("nan")


def replay_log(log: OriginalLog, mpc: EyeContactMPC, goal: str, every: int = 1,
               first: int = 0) -> ReplayResult:
    """Compare the MPC's decisions with the logged ones, solve by solve.

    Each solve starts from the logged state before it, so the solves are independent:
    ``every``/``first`` replay the plans first, first + every, … alone (a sample of a
    log, for a slow backend), and every plan by default.
    """
    if every < 1 or not 0 <= first < every:
        raise ValueError(f"replay_log: expected every >= 1 and 0 <= first < every, "
                         f"got every={every}, first={first}")
    M = mpc.model.control_horizon
    result = ReplayResult(goal=goal)
    for i in range(M * (1 + first), len(log), M * every):
        plan = mpc.solve(SolveInput.from_state(state_at(log, i - 1)))
        result.solve_ms.append(plan.solve_ms)
        for k, decided in enumerate(plan.robot_gaze[:M]):
            row = i + k
            if row >= len(log):
                break
            result.decisions += 1
            if decided == log.u[row, 0]:
                result.agreed += 1
            else:
                result.mismatched_rows.append(row)
    return result


def overall_agreement(results: list[ReplayResult]) -> tuple[float, int]:
    decisions = sum(r.decisions for r in results)
    agreed = sum(r.agreed for r in results)
    return (agreed / decisions if decisions else float("nan")), decisions


def median_ms(results: list[ReplayResult]) -> float:
    times = [t for r in results for t in r.solve_ms]
    return float(np.median(times)) if times else float("nan")
