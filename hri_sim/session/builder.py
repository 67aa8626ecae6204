"""One place that assembles a session's parts from its configuration and random streams:
the person, the body, the perceiver and the policy.

``run_session``, the ``dm_env`` environment and the Gymnasium environment all build
their sessions here, so a new part (or a new kind of one) is added once. Each part
draws from its own stream of the session's one seed (hri_sim.infra.randomness
.SESSION_STREAMS), so adding draws to one never moves another's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from controllers.eye_contact import EyeContactModel
from controllers.policies import GazePolicy, PolicyContext
from controllers.policies.optimal import PersonChain
from hri_sim.participants.base import DEFAULT_PARTICIPANT, Participant, make_participant
from hri_sim.participants.markov import HumanTraits
from hri_sim.perception.base import GazePerceiver, perception
from hri_sim.physics.embodiment import Embodiment, KinematicBody
from hri_sim.policies.registry import make_policy
from hri_sim.session.config import SessionConfig


@dataclass
class SessionParts:
    """What a session is made of; ``owns_perceiver``: the perceiver was built here (and
    is closed with the session), not handed in."""

    model: EyeContactModel
    human: Participant
    body: Embodiment
    perceiver: GazePerceiver
    policy: GazePolicy | None
    owns_perceiver: bool


def build_session(config: SessionConfig, streams: dict[str, np.random.Generator], *,
                  body: Embodiment | None = None, perceiver: GazePerceiver | None = None,
                  with_policy: bool = True, keep_frames: bool = False) -> SessionParts:
    """The parts of the session ``config`` describes, from ``streams``
    (``independent_streams(seed, SESSION_STREAMS)``).

    body, perceiver: given parts used instead of the configured ones; with_policy:
    False for an environment, where the caller decides; keep_frames: a camera
    perceiver keeps the frames it decided from (for a recording).
    """
    model = config.model()
    human = make_participant(DEFAULT_PARTICIPANT, config.human, model.dt, streams["human"])
    policy = None
    if with_policy:
        policy = make_policy(config.policy, policy_context(config, model, streams["policy"]))
    body = body if body is not None else make_body(config, streams["body"])
    world = getattr(body, "world", None)
    if config.appearance != "default" and world is not None:
        from hri_sim.physics import appearance
        appearance.apply(world.model, appearance.choose(config.appearance, streams["appearance"]))
    owns_perceiver = perceiver is None
    if perceiver is None:
        perceiver = make_configured_perceiver(config, streams["perception"], world, keep_frames)
    return SessionParts(model=model, human=human, body=body, perceiver=perceiver,
                        policy=policy, owns_perceiver=owns_perceiver)


def policy_context(config: SessionConfig, model: EyeContactModel,
                   rng: np.random.Generator) -> PolicyContext:
    """What the session's policy factory is given: the model, its stream, the person's
    switch rate and per-step chain, the MPC backend, the session's length."""
    return PolicyContext(model=model, rng=rng, human_switch_rate=config.human.gaze_switch_rate,
                         backend=config.backend, solver=config.solver,
                         deadline_s=config.deadline_s, session_steps=config.control_steps,
                         person=person_chain(config.human, model.dt))


def person_chain(traits: HumanTraits, dt: float) -> PersonChain:
    """The participant's gaze as the per-step chain a planning policy sees: the Markov
    person looks away with look_away_rate x dt a step and back with look_back_rate x dt,
    whatever the robot does (a person who responds to the robot has a pair for each)."""
    return PersonChain.ignoring_robot(traits.look_away_rate * dt, traits.look_back_rate * dt,
                                      traits.p_initially_looking)


def make_body(config: SessionConfig, rng: np.random.Generator) -> Embodiment:
    """The body a config asks for: kinematic, or the MuJoCo scene."""
    if config.kinematic:
        return KinematicBody()
    from hri_sim.physics.embodiment import PhysicalBody
    return PhysicalBody.from_config(config, rng)


def make_configured_perceiver(config: SessionConfig, rng: np.random.Generator, world,
                              keep_frames: bool = False) -> GazePerceiver:
    """The perceiver the config names (hri_sim.perception.base.PERCEPTIONS); one that
    sees frames sees ``world``'s."""
    return perception(config.perception).build(config, rng, world, keep_frames)
