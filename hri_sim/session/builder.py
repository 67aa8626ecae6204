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

    def interaction(self) -> Interaction:
        """A fresh interaction of these parts (one control step at a time)."""
        return Interaction(self.model, self.human, self.perceiver, self.body, self.robot_gaze_input)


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
        policy = make_policy(config.policy, PolicyContext(
            model=model, rng=streams["policy"], human_switch_rate=config.human.gaze_switch_rate,
            backend=config.backend, solver=config.solver, deadline_s=config.deadline_s,
            person=model_hazard(config.participant, config.human, parameters, model.dt)))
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
                        robot_gaze_input=config.robot_gaze_input)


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
