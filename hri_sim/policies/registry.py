"""Gaze policies by name: the built-ins, a trained one (``learned:DIR``), and a user's own
``package.module:factory``.

A factory is a callable taking a controllers.policies.PolicyContext and returning
a GazePolicy (an object with ``name`` and ``decide(belief, steps)``).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Callable

from controllers.eye_contact import make_mpc
from controllers.policies import (Always, Aversion, AwareMPC, GazePolicy, Never, PolicyContext,
                                  PolicyError, RandomGaze, Reciprocate)
from controllers.policies.base import POLICY_FAILURES, ended_the_run
from hri_sim.infra.user_code import describe_failure, load_factory
from hri_sim.policies.learned import is_learned, make_learned, read_description
from hri_sim.policies.planning import Planner

DEFAULT_POLICY = "mpc"


def _mpc(context: PolicyContext) -> GazePolicy:
    """The paper's MPC (exact or MIQP backend), with hri_sim.policies.planning's fallbacks."""
    model = context.model
    deadline = context.deadline_s
    if deadline is None and context.backend != "exact":
        deadline = model.dt             # a MIP solve later than the step is replaced
    # The exact solver takes well under a millisecond (P = 8; 2.4 ms at P = 16, README),
    # so it is given no deadline by default: a late plan of its could only come from a
    # machine too loaded to schedule it, and would make same-seed sessions differ.
    return Planner(make_mpc(model, context.backend, context.solver), deadline_s=deadline)


def _mpc_aware(context: PolicyContext) -> GazePolicy:
    """The expected-cost MPC over the person's own gaze model (``context.person``): a
    two-state chain with the person's own two probabilities a step, or, for a person who
    reacts to the robot or whose dwells matter, their switch probabilities themselves.
    Without a model (a user's own participant), the chain of their switch rate both ways."""
    person = context.person
    if person is not None and (person.reacts or person.dwells):
        return AwareMPC(context.model, person=person)
    if person is not None:      # rate * dt looking away, looking back
        p_stop, p_start = (float(v) for v in person.probability([1, 0], [0, 0], [1, 1]))
        return AwareMPC(context.model, p_stop=p_stop, p_start=p_start)
    p = context.human_switch_rate * context.model.dt
    return AwareMPC(context.model, p_stop=p, p_start=p)


BUILTINS: dict[str, Callable[[PolicyContext], GazePolicy]] = {
    "mpc": _mpc,
    "mpc-aware": _mpc_aware,
    "reciprocate": lambda c: Reciprocate(c.model.dt),
    "aversion": lambda c: Aversion(c.model.dt, c.rng),
    "random": lambda c: RandomGaze(c.model.dt, c.rng),
    "always": lambda c: Always(),
    "never": lambda c: Never(),
    "optimal": lambda c: _optimal(c),
}


def _optimal(context: PolicyContext) -> GazePolicy:
    """The best achievable policy for the session's person and goal (dynamic programming)."""
    from hri_sim.policies.optimum import make_optimal
    return make_optimal(context)


#: The built-ins that take the MPC backend and solver (PolicyContext.backend, .solver,
#: .deadline_s): the paper's MPC alone (mpc-aware enumerates its plans itself).
TAKES_BACKEND = frozenset({"mpc"})
#: The built-ins whose decisions are plans, so that their solve times, solver failures
#: and deadline misses are reported; the heuristics plan nothing.
PLANNERS = frozenset({"mpc", "mpc-aware", "optimal"})


def takes_backend(spec: str) -> bool:
    """Whether a policy is one the MPC backend acts on: the paper's MPC, or a user's own
    (its factory is given the backend and solver, and may use them); not a learned one."""
    return spec in TAKES_BACKEND or (spec not in BUILTINS and not is_learned(spec))


def plans(spec: str) -> bool:
    """Whether a policy's decisions are plans whose solve statistics a summary reports:
    the two MPCs, or a user's own (each of its decide() calls is timed as a solve)."""
    return spec in PLANNERS or spec not in BUILTINS


def resolve_factory(spec: str) -> Callable[[PolicyContext], GazePolicy]:
    """A built-in's name or ``package.module:factory``; a PolicyError in one line otherwise."""
    if not isinstance(spec, str) or not spec.strip():
        raise PolicyError("policy: expected a name, got an empty one")
    if spec in BUILTINS:
        return BUILTINS[spec]
    if is_learned(spec):
        read_description(spec)              # a missing or wrong folder fails here, in one line
        return lambda context: make_learned(spec, context)
    if ":" not in spec:
        raise PolicyError(f"policy: unknown policy {spec!r} (built-ins: {', '.join(BUILTINS)}; "
                          f"or learned:DIR, or package.module:factory)")
    return load_factory(spec, "policy", PolicyError, describe=_failure)


def _failure(exc: BaseException) -> str:
    """A failure of user code in a few words: its type and first line (and, for a
    SystemExit, that it does not end the run)."""
    why = ended_the_run(exc)
    return describe_failure(exc) + (f"; {why}" if why else "")


def make_policy(spec: str, context: PolicyContext) -> GazePolicy:
    """Build the named policy for one session; a failing factory is a PolicyError."""
    factory = resolve_factory(spec)
    try:
        policy = factory(context)
    except PolicyError:
        raise
    except POLICY_FAILURES as exc:  # construction runs user code
        raise PolicyError(f"policy {spec}: construction failed ({_failure(exc)})") from None
    if not callable(getattr(policy, "decide", None)):
        raise PolicyError(f"policy {spec}: the factory returned {type(policy).__name__}, "
                          f"which has no decide(belief, steps)")
    return policy


def check_policy_list(text: str) -> tuple[str, ...]:
    """``--policies a,b,c``: no empty item, no repeat, each one resolvable."""
    items = tuple(item.strip() for item in text.split(","))
    if any(not item for item in items):
        raise PolicyError(f"policies: an empty item in {text!r}")
    repeated = sorted({item for item in items if items.count(item) > 1})
    if repeated:
        raise PolicyError(f"policies: {repeated[0]} is listed twice")
    for item in items:
        resolve_factory(item)
    return items


def check_buildable(spec: str, model) -> None:
    """Build a user's policy once, before any output exists, so that a factory that
    fails does so in one line with nothing written (built-ins are known to build)."""
    if spec in BUILTINS:
        return
    import numpy as np
    make_policy(spec, PolicyContext(model=model, rng=np.random.default_rng(0),
                                    human_switch_rate=0.2))


def policy_label(spec: str) -> str:
    """What reports and file names call a policy: a built-in by its name, a learned one
    by the name in its policy.json, a user's own by its ``name`` (built once to read
    it; its spec where it has none)."""
    if spec in BUILTINS:
        return spec
    if is_learned(spec):
        return read_description(spec)["name"]
    return _user_label(spec)


@lru_cache(maxsize=64)
def _user_label(spec: str) -> str:
    import numpy as np
    from controllers.eye_contact import EyeContactModel
    policy = make_policy(spec, PolicyContext(model=EyeContactModel(), rng=np.random.default_rng(0),
                                             human_switch_rate=0.2))
    name = getattr(policy, "name", None)
    return name if isinstance(name, str) and name.strip() else spec


def policy_labels(specs) -> dict[str, str]:
    """Each spec's label; a PolicyError if two policies would be called the same."""
    labels = {spec: policy_label(spec) for spec in specs}
    seen: dict[str, str] = {}
    for spec, label in labels.items():
        if label in seen:
            raise PolicyError(f"policies: {seen[label]} and {spec} are both named {label!r} "
                              f"(a learned policy's name: hri-sim train --name)")
        seen[label] = spec
    return labels
