"""The ``optimal`` policy's tables, computed once per model, person and session length
in a process (controllers.policies.optimal: the dynamic programme).

A study's worker runs many sessions; one of the same participant, goal and length
again (the same study with physics, an environment's next episode, a resumed run)
reuses the tables instead of computing them again. Only the last few are kept: at
the default grid a 90 s session's tables take 347 MiB (270 steps x 336 000 nodes
x 4 bytes).
"""

from __future__ import annotations

from functools import lru_cache

from controllers.eye_contact.model import EyeContactModel
from controllers.policies import PolicyContext, PolicyError
from controllers.policies.optimal import Grid, OptimalPolicy, OptimalTables, PersonChain, solve

#: How many computed optima a process keeps (each 347 MiB at 90 s, the default grid).
CACHED = 2


@lru_cache(maxsize=CACHED)
def optimal_tables(model: EyeContactModel, person: PersonChain, steps: int,
                   grid: Grid = Grid()) -> OptimalTables:
    """The dynamic programme's tables (computed on the first call with these arguments)."""
    return solve(model, person, steps, grid)


def make_optimal(context: PolicyContext) -> OptimalPolicy:
    """The optimum for the session's person, goal and length."""
    if not isinstance(context.person, PersonChain) or context.session_steps is None:
        raise PolicyError("policy optimal: needs the person's gaze model and the session's "
                          "length (PolicyContext.person, .session_steps), which a session "
                          "gives it")
    return OptimalPolicy(optimal_tables(context.model, context.person, context.session_steps))
