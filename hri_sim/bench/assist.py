"""``hri-sim bench assist``: solve times of the assistive MPC over closed-loop runs.

The MPC must hold its control period (3 steps of 0.1 s): the target is a median
of at most 100 ms and a maximum of at most 300 ms per solve over a 30 s run of
either case. A solve that hits SCIP's time limit is counted, not fatal.
"""

from __future__ import annotations

from controllers.assistive import CASES, PRESETS, AssistiveMPC, case_state, preset
from controllers.assistive.mpc import DEFAULT_TIME_LIMIT_S
from hri_sim.assist.world import run as run_world
from hri_sim.bench.machine import describe_machine
from hri_sim.bench.stats import timing_row


def run(seconds: float = 30.0, presets: tuple[str, ...] = tuple(PRESETS),
        cases: tuple[str, ...] = tuple(CASES), time_limit_s: float | None = DEFAULT_TIME_LIMIT_S,
        objective: str = "norm", out=print) -> dict:
    """Time every solve of a closed-loop run per case and preset; returns the samples."""
    out(f"machine: {describe_machine()}")
    out(f"{seconds:g} s closed-loop runs, objective {objective}, SCIP time limit "
        f"{time_limit_s} s; solve_ms is the wall time of solve()")
    samples = {}
    for name in presets:
        for case in cases:
            params = preset(name)
            mpc = AssistiveMPC(params, time_limit_s=time_limit_s, objective=objective)
            mpc.solve(case_state(case))                 # warm-up (the first solve compiles)
            result = run_world(params, case_state(case), seconds, case=case, preset=name, mpc=mpc)
            ms = [s.solve_ms for s in result.solves]
            hits = sum(s.status == "time_limit" for s in result.solves)
            samples[(case, name)] = ms
            out(timing_row(f"case {case}, {name}", ms) + f"   time limit hit {hits}")
    return samples
