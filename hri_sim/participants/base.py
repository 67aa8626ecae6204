"""What a synthetic participant is, and the registry of participant models.

A participant is the person in front of the robot: each control step it is told what
it saw of the robot in the step before (whether the robot was looking at it) and
returns its own gaze at the robot for the coming step (1: looking), drawing from its
own random stream of the session's seed. A model that ignores the robot (the paper's
Markov person) simply does not read what it is told.

Models are registered by name in ``PARTICIPANTS`` with a factory
``factory(traits, parameters, dt, rng) -> Participant``: ``traits`` the session's
HumanTraits (the Markov rates and p_initially_looking), ``parameters`` the model's own
by name. The built-ins are the models of hri_sim.participants.hazard (``markov``, the
default, the paper's; ``semi-markov``, ``reactive``, ``reactive-semi-markov``); a
user's own model is ``package.module:factory``, as a policy is. The session builds its
person through ``make_participant``.
"""

from __future__ import annotations

from typing import Callable, Mapping, Protocol

import numpy as np

from controllers.errors import InvalidInput
from hri_sim.infra.user_code import load_factory
from hri_sim.participants.hazard import MODELS, SwitchHazard, check_values, nested_defaults


class Participant(Protocol):
    """step(robot_looked): the person's gaze during the coming control step, given
    whether the robot was seen looking at them during the step before (0 before the
    first step)."""

    def step(self, robot_looked: int = 0) -> int: ...


def _markov(traits, parameters, dt: float, rng: np.random.Generator) -> Participant:
    from hri_sim.participants.markov import SyntheticHuman
    return SyntheticHuman(traits, dt, rng)


def _responsive(name: str):
    def build(traits, parameters, dt: float, rng: np.random.Generator) -> Participant:
        from hri_sim.participants.responsive import ResponsivePerson
        return ResponsivePerson(SwitchHazard(MODELS[name], parameters, dt),
                                traits.p_initially_looking, rng)
    return build


#: Participant models by name: factory(traits, parameters, dt, rng).
PARTICIPANTS: dict[str, Callable[..., Participant]] = {
    "markov": _markov,
    **{name: _responsive(name) for name in MODELS if name != "markov"},
}
DEFAULT_PARTICIPANT = "markov"


def resolve_participant(spec: str) -> Callable[..., Participant]:
    """A built-in's factory or ``package.module:factory``'s; an InvalidInput in one line
    naming the models otherwise."""
    if not isinstance(spec, str) or not spec.strip():
        raise InvalidInput("participant: expected a model name, got an empty one")
    if spec in PARTICIPANTS:
        return PARTICIPANTS[spec]
    if ":" not in spec:
        raise InvalidInput(f"participant: expected one of {', '.join(PARTICIPANTS)} or "
                           f"package.module:factory, got {spec!r}")
    return load_factory(spec, "participant", InvalidInput)


def resolve_parameters(spec: str, traits, given: Mapping[str, float], dt: float
                       ) -> tuple[tuple[str, float], ...]:
    """The model's parameters in full, in its order: those given, the others the Markov
    person of ``traits`` (each reactive rate the Markov rate of its direction, shapes
    1). ``markov`` takes none (its rates are the traits'); a user's model takes what
    it is given, as given."""
    if spec not in MODELS:
        resolve_participant(spec)
        for name, value in given.items():
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
                    or not np.isfinite(value):
                raise InvalidInput(f"participant {spec} {name}: expected a number, got {value!r}")
        return tuple((str(name), float(value)) for name, value in given.items())
    if spec == "markov":
        if given:
            raise InvalidInput("markov: its rates are the person's look-away and look-back "
                               "rates (--human-away-rate, --human-back-rate), not parameters")
        return ()
    model = MODELS[spec]
    values = nested_defaults(model, traits.look_away_rate, traits.look_back_rate)
    unknown = sorted(set(given) - set(model.parameters))
    if unknown:
        raise InvalidInput(f"{spec}: {unknown[0]} is not one of its parameters "
                           f"({', '.join(model.parameters)})")
    values.update(given)
    values = check_values(model, values, dt)
    return tuple((name, values[name]) for name in model.parameters)


def make_participant(name: str, traits, dt: float, rng: np.random.Generator,
                     parameters: Mapping[str, float] | None = None) -> Participant:
    """The named model's participant with these traits and parameters; an InvalidInput
    listing the models for an unknown name."""
    return resolve_participant(name)(traits, dict(parameters or {}), dt, rng)


def model_hazard(name: str, traits, parameters: Mapping[str, float], dt: float
                 ) -> SwitchHazard | None:
    """The switch probabilities of a built-in model's person (for a policy that plans with
    them); None for a user's own model, whose probabilities are its own."""
    if name not in MODELS:
        return None
    if name == "markov":
        from hri_sim.participants.hazard import markov_values
        parameters = markov_values(traits.look_away_rate, traits.look_back_rate)
    return SwitchHazard(MODELS[name], parameters, dt)
