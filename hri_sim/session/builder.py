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
from hri_sim.participants.base import Participant, make_participant, model_hazard
from hri_sim.perception.base import GazePerceiver, perception
from hri_sim.physics.embodiment import Embodiment, KinematicBody
from hri_sim.policies.registry import make_policy
from hri_sim.session.config import SessionConfig
from hri_sim.session.interaction import Interaction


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
    robot_gaze_input: str = "commanded"

    session_steps: int | None = None

    def interaction(self) -> Interaction:
        """A fresh interaction of these parts (one control step at a time)."""
        return Interaction(self.model, self.human, self.perceiver, self.body,
                           self.robot_gaze_input, session_steps=self.session_steps)


def build_session(config: SessionConfig, streams: dict[str, np.random.Generator], *,
                  body: Embodiment | None = None, perceiver: GazePerceiver | None = None,
                  human: Participant | None = None, with_policy: bool = True,
                  keep_frames: bool = False) -> SessionParts:
    """The parts of the session ``config`` describes, from ``streams``
    (``independent_streams(seed, SESSION_STREAMS)``).

    body, perceiver, human: given parts used instead of the configured ones (a
    robot's body, a real person's perceived gaze: hri_sim.robots); with_policy:
    False for an environment, where the caller decides; keep_frames: a camera
    perceiver keeps the frames it decided from (for a recording).
    """
    model = config.model()
    parameters = dict(config.participant_parameters)
    if human is None:
        human = make_participant(config.participant, config.human, model.dt, streams["human"],
                                 parameters)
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
                        policy=policy, owns_perceiver=owns_perceiver,
                        robot_gaze_input=config.robot_gaze_input,
                        session_steps=config.control_steps)


def policy_context(config: SessionConfig, model: EyeContactModel,
                   rng: np.random.Generator) -> PolicyContext:
    """What the session's policy factory is given: the model, its stream, the person's
    switch rate and per-step chain, the MPC backend, the session's length."""
    return PolicyContext(model=model, rng=rng, human_switch_rate=config.human.gaze_switch_rate,
                         backend=config.backend, solver=config.solver,
                         deadline_s=config.deadline_s, session_steps=config.control_steps,
                         person=person_model(config, model.dt))


def person_model(config: SessionConfig, dt: float):
    """The participant's gaze model as a planning policy sees it (PolicyContext.person):
    for a person whose switching does not depend on how long their gaze has held
    (markov, reactive), the per-step chain of the optimum (four probabilities: away
    and back, after a step the robot looked or not: the model's own); for one whose
    does, the model's switch probabilities (hri_sim.participants.hazard.SwitchHazard);
    None for a user's own model, whose probabilities are its own."""
    hazard = model_hazard(config.participant, config.human, dict(config.participant_parameters), dt)
    if hazard is None or hazard.dwells:
        return hazard
    away, back = ([float(hazard.probability([state], [robot], [1])[0]) for robot in (0, 1)]
                  for state in (1, 0))
    return PersonChain(tuple(away), tuple(back), config.human.p_initially_looking)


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
