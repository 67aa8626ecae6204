"""Shared closed-loop runs for the assistive tests (each run once per test process).

The MPC gets a generous time limit here so that every solve is proven optimal
(within SCIP's gap) and the trajectories do not depend on the machine's load.
"""

from __future__ import annotations

import functools

from controllers.assistive import AssistiveMPC, case_state, preset
from hri_sim.assist.world import AssistResult, run

#: Model variants the behaviour checks must reject.
VARIANTS = {
    "resolved": {},
    "paper-ws-sign": {"ws_pickup_sign": -1.0},          # the paper's B: pick-up lowers R_d
    "original-bounds": {"state_bounds": "original"},    # bounds on x(k) .. x(k+p-1)
}

BEHAVIOUR_SECONDS = 20.0
VARIANT_SECONDS = 12.0
TEST_TIME_LIMIT_S = 5.0


@functools.lru_cache(maxsize=None)
def closed_loop(case: str, preset_name: str, variant: str = "resolved",
                seconds: float = BEHAVIOUR_SECONDS) -> AssistResult:
    params = preset(preset_name, **VARIANTS[variant])
    mpc = AssistiveMPC(params, time_limit_s=TEST_TIME_LIMIT_S)
    return run(params, case_state(case), seconds, case=case, preset=preset_name, mpc=mpc)
