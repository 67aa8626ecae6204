"""One control step of the world, shared by the session loop and the dm_env environment.

Given the robot's decision for the step: the person's gaze for the step is drawn (the
person is told what they saw of the robot in the step before) and perceived; the
body carries out the decision and measures what really happened, what the person saw
among it; and the interaction advances twice through the model's plant, once with
the true gaze (what really happens: the session's statistics) and once with the
perceived gaze (what the robot believes: the MPC plans from it). With ground-truth
perception the two states are the same.

What the person saw of the robot is the body's: with physics, whether the robot's
eyes were on theirs with both pupils in view (no lid over them, as in a blink) for
most of the step (hri_sim.physics.embodiment.StepOutcome.robot_seen), so a blink or
a head still turning is seen; without physics, the decision itself. The robot's gaze
the plant is given (``robot_gaze_input``) is the decision (``commanded``: the
paper's model, the default) or what the person saw (``seen``), so that what the body
costs the interaction can be measured.
"""

from __future__ import annotations

from dataclasses import dataclass

from controllers.eye_contact import EyeContactModel, InteractionState, initial_state, plant_step
from controllers.policies import Belief
from hri_sim.physics.embodiment import Embodiment, StepOutcome
from hri_sim.participants.base import Participant
from hri_sim.perception.base import GazePerceiver

ROBOT_GAZE_INPUTS = ("commanded", "seen")


@dataclass(frozen=True)
class StepRecord:
    robot_gaze: int
    human_gaze: int
    perceived_gaze: int
    truth: InteractionState
    outcome: StepOutcome
    robot_seen: int             # whether the person saw the robot looking during the step


class Interaction:
    """The person, what the robot perceives of them, the interaction state, the body."""

    def __init__(self, model: EyeContactModel, human: Participant, perceiver: GazePerceiver,
                 body: Embodiment, robot_gaze_input: str = "commanded",
                 session_steps: int | None = None):
        self.model, self.human, self.perceiver, self.body = model, human, perceiver, body
        self.session_steps = session_steps
        self.truth = initial_state(model)
        self.belief = initial_state(model)
        self.k = 0
        self._robot_seen = 0        # what the person saw of the robot in the step before
        self._seen_input = robot_gaze_input == "seen"
        self.perceived_dwell = 1    # steps the perceived gaze has held its value
        self._perceived = None
        self._eye_contact = 0.0     # what the body measured in the step before

    def step(self, robot_gaze: int) -> StepRecord:
        h = self.human.step(self._robot_seen)
        perceived = self.perceiver.observe(h, self.k)
        outcome = self.body.advance(robot_looks=robot_gaze, human_looks=h)
        seen = outcome.robot_seen()
        g = seen if self._seen_input else robot_gaze
        self.truth = plant_step(self.model, self.truth, g, h)
        self.belief = plant_step(self.model, self.belief, g, perceived)
        self.k += 1
        self._robot_seen = seen
        self._eye_contact = float(outcome.eye_contact)
        self.perceived_dwell = self.perceived_dwell + 1 if perceived == self._perceived else 1
        self._perceived = perceived
        return StepRecord(robot_gaze, h, perceived, self.truth, outcome, seen)

    def policy_belief(self) -> Belief:
        """What a policy is given for the coming step (and what the environments
        observe): the robot's belief, how long the perceived gaze has held, the eye
        contact its body measured in the last step, the step and the session's length."""
        return Belief.from_state(self.belief, self.k, human_dwell=self.perceived_dwell,
                                 eye_contact=self._eye_contact, session_steps=self.session_steps)
