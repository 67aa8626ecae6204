"""What a gaze policy is: given the robot's belief of the interaction, the robot's
gaze decisions for the coming control steps.

Pure: no MuJoCo, no files. The session loop, the ``dm_env`` environment and the
study drive the head only through :class:`GazePolicy`. A random policy owns the
Generator its factory is given (:class:`PolicyContext`), so the session's one seed
decides it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, Sequence, runtime_checkable

import numpy as np

from controllers.errors import InvalidInput
from controllers.eye_contact.model import EyeContactModel
from controllers.eye_contact.plant import InteractionState


@dataclass(frozen=True)
class Belief:
    """What the robot believes after the previous control step (the MPC's start state)."""

    connection: float
    awkwardness: float
    duration: float          # d: how long the robot has been looking, s
    threshold: float         # z: the staring threshold used in the last step, s
    human_gaze: int          # the person's gaze in the last step, as perceived
    switched: int            # whether the robot switched its gaze in the last step
    robot_gaze: int          # the robot's own gaze in the last step
    step: int                # the control step about to be decided (0 = the first)
    human_dwell: int = 1     # steps the perceived gaze has held its value (1: it just changed)
    # What the robot measures: the eye contact its body realised in the last step (the
    # decision itself without a body; 0 before the first step).
    eye_contact: float = 0.0
    session_steps: int | None = None    # the session's length in control steps, if known

    @classmethod
    def from_state(cls, state: InteractionState, step: int, human_dwell: int = 1,
                   eye_contact: float = 0.0, session_steps: int | None = None) -> "Belief":
        return cls(connection=state.x[0], awkwardness=state.x[1], duration=state.d,
                   threshold=state.z, human_gaze=state.u[1], switched=state.u[4],
                   robot_gaze=state.u[0], step=step, human_dwell=human_dwell,
                   eye_contact=float(eye_contact), session_steps=session_steps)


@runtime_checkable
class GazePolicy(Protocol):
    """Decides the robot's gaze (1: look at the person, 0: look away).

    ``decide(belief, steps)`` returns ``steps`` decisions, for control steps
    ``belief.step .. belief.step + steps - 1``. It is called every ``steps`` steps;
    a policy may set ``decision_steps`` to choose that number (default: the
    model's control horizon M, as the paper's MPC).
    """

    name: str

    def decide(self, belief: Belief, steps: int) -> Sequence[int]: ...


@dataclass(frozen=True)
class PolicyContext:
    """What a policy factory is given to build a policy for one session."""

    model: EyeContactModel            # the goal, the model constants, the horizons
    rng: np.random.Generator          # the session's policy stream
    human_switch_rate: float          # the participant's gaze switches per second
    backend: str = "exact"            # for the MPC policies
    solver: str | None = None
    deadline_s: float | None = None   # a solve later than this is replaced (default: dt; exact: none)
    session_steps: int | None = None  # the session's length in control steps
    # The person's gaze model, when the session knows it: their switch probabilities
    # (controllers.policies.aware.PersonModel; a controllers.policies.optimal.PersonChain
    # for a person whose switching does not depend on how long their gaze has held);
    # None: only human_switch_rate is known.
    person: object | None = None


class PolicyError(InvalidInput):
    """A policy raised, or returned something other than 0/1 decisions of the right length."""


#: What a failure of a policy's own code (its module, factory or decide()) is caught as:
#: any exception, and SystemExit (a ``sys.exit()`` in user code must not end the run,
#: least of all as a success). KeyboardInterrupt is not the policy's failure: Ctrl-C
#: and SIGTERM (hri_sim.infra.lifecycle.Terminated) pass through and stop the run as usual.
POLICY_FAILURES = (Exception, SystemExit)


def ended_the_run(exc: BaseException) -> str:
    """Why a policy's SystemExit is reported as a failure, appended to its message."""
    return "a policy cannot end the run" if isinstance(exc, SystemExit) else ""


def decision_steps(policy: GazePolicy, model: EyeContactModel) -> int:
    """How many steps each of the policy's calls decides."""
    n = getattr(policy, "decision_steps", None)
    n = model.control_horizon if n is None else n
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise PolicyError(f"policy {policy_name(policy)}: decision_steps: expected a whole "
                          f"number >= 1, got {n!r}")
    return int(n)


def policy_name(policy) -> str:
    return str(getattr(policy, "name", type(policy).__name__))


def checked_decisions(policy: GazePolicy, belief: Belief, steps: int) -> tuple[int, ...]:
    """The policy's decisions, or a PolicyError naming the policy and the step."""
    where = f"policy {policy_name(policy)} at step {belief.step}"
    try:
        decisions = policy.decide(belief, steps)
    except PolicyError:
        raise
    except POLICY_FAILURES as exc:  # any failure of user code is reported the same way
        detail = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        why = ended_the_run(exc)
        raise PolicyError(f"{where}: raised {type(exc).__name__}"
                          + (f": {detail}" if detail else "")
                          + (f" ({why})" if why else "")) from None
    try:
        values = list(decisions)
    except TypeError:
        raise PolicyError(f"{where}: expected {steps} decisions of 0 or 1, got "
                          f"{type(decisions).__name__}") from None
    if len(values) != steps:
        raise PolicyError(f"{where}: expected {steps} decisions, got {len(values)}")
    out = []
    for v in values:
        if isinstance(v, (bool, np.bool_)) or (isinstance(v, (int, np.integer, float, np.floating))
                                                and v in (0, 1)):
            out.append(int(v))
        else:
            raise PolicyError(f"{where}: expected decisions of 0 or 1, got {v!r}")
    return tuple(out)
