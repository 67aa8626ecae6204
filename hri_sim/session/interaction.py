"""One control step of the world, shared by the session loop and the dm_env environment.

Given the robot's decision for the step: the person's gaze for the step is drawn
and perceived; the interaction advances twice through the model's plant, once
with the true gaze (what really happens: the session's statistics) and once with
the perceived gaze (what the robot believes: the MPC plans from it); and the body
carries out the decision and measures what really happened. With ground-truth
perception the two states are the same.
"""

from __future__ import annotations

from dataclasses import dataclass

from controllers.eye_contact import EyeContactModel, InteractionState, initial_state, plant_step
from controllers.policies import Belief
from hri_sim.physics.embodiment import Embodiment, StepOutcome
from hri_sim.participants.base import Participant
from hri_sim.perception.base import GazePerceiver


@dataclass(frozen=True)
class StepRecord:
    robot_gaze: int
    human_gaze: int
    perceived_gaze: int
    truth: InteractionState
    outcome: StepOutcome


class Interaction:
    """The person, what the robot perceives of them, the interaction state, the body."""

    def __init__(self, model: EyeContactModel, human: Participant, perceiver: GazePerceiver,
                 body: Embodiment, session_steps: int | None = None):
        self.model, self.human, self.perceiver, self.body = model, human, perceiver, body
        self.session_steps = session_steps
        self.truth = initial_state(model)
        self.belief = initial_state(model)
        self.k = 0
        self._robot_seen = 0        # what the person saw of the robot in the step before
        self._eye_contact = 0.0     # what the body measured in the step before

    def policy_belief(self) -> Belief:
        """What a policy is given for the coming step (and what the environments
        observe): the robot's belief, the eye contact its body measured in the last
        step, the step and the session's length."""
        return Belief.from_state(self.belief, self.k, eye_contact=self._eye_contact,
                                 session_steps=self.session_steps)

    def step(self, robot_gaze: int) -> StepRecord:
        h = self.human.step(self._robot_seen)
        perceived = self.perceiver.observe(h, self.k)
        self.truth = plant_step(self.model, self.truth, robot_gaze, h)
        self.belief = plant_step(self.model, self.belief, robot_gaze, perceived)
        outcome = self.body.advance(robot_looks=robot_gaze, human_looks=h)
        self.k += 1
        self._robot_seen = robot_gaze   # the commanded gaze
        self._eye_contact = float(outcome.eye_contact)
        return StepRecord(robot_gaze, h, perceived, self.truth, outcome)
