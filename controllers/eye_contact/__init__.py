"""Scenario II: the eye-contact interaction model, its plant, and its MPC."""

from controllers.eye_contact.model import (AWKWARD, CONNECTION, GOALS, EyeContactModel, Goal,
                                           goal_by_name, model_for)
from controllers.eye_contact.mpc import EyeContactMPC, Plan, SolveInput, rollout
from controllers.eye_contact.plant import InteractionState, initial_state, plant_step
from controllers.errors import InvalidInput

BACKENDS = ("exact", "miqp")


def make_mpc(model: EyeContactModel, backend: str = "exact", solver: str | None = None,
             time_limit_s: float | None = None) -> EyeContactMPC:
    """The MPC for a model with the named backend (``miqp`` takes a CVXPY solver name)."""
    if backend == "exact":
        if solver is not None:
            raise InvalidInput("solver: only the miqp backend takes a solver")
        from controllers.eye_contact.exact import ExactMPC
        return ExactMPC(model)
    if backend == "miqp":
        from controllers.eye_contact import miqp
        kwargs = {} if time_limit_s is None else {"time_limit_s": time_limit_s}
        return miqp.MIQPMPC(model, solver=solver or miqp.DEFAULT_SOLVER, **kwargs)
    raise InvalidInput(f"backend: expected one of {', '.join(BACKENDS)}, got {backend!r}")


__all__ = ["AWKWARD", "BACKENDS", "CONNECTION", "GOALS", "EyeContactModel", "EyeContactMPC", "Goal",
           "InteractionState", "Plan", "SolveInput", "goal_by_name", "initial_state", "make_mpc",
           "model_for", "plant_step", "rollout"]
