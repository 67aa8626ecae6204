"""What the person sees of the robot in a physics session: the realised eye contact with
the pupils uncovered for most of the step, not the command; and ``robot_gaze_input``."""

import numpy as np
import pytest

from controllers.eye_contact import initial_state, plant_step
from hri_sim.infra.randomness import SESSION_STREAMS, independent_streams
from hri_sim.session import SessionConfig
from hri_sim.session.builder import build_session

pytestmark = pytest.mark.slow

STEPS = 90
#: Four steps looking, four away: every switch a head turn (seed 3 also has a blink
#: during a turn, so a step commanded to look that the person does not see as a look).
SCRIPT = [1 if (k // 4) % 2 == 0 else 0 for k in range(STEPS)]


class Recording:
    """A Markov-like person who never switches and notes what they are told they saw."""

    def __init__(self):
        self.told = []

    def step(self, robot_looked=0):
        self.told.append(int(robot_looked))
        return 1


def run(config, people=None):
    parts = build_session(config, independent_streams(config.seed, SESSION_STREAMS), with_policy=False)
    if people is not None:
        parts.human = people
    interaction = parts.interaction()
    return [interaction.step(g) for g in SCRIPT]


def test_the_person_sees_the_realised_eye_contact_of_the_step_before():
    person = Recording()
    records = run(SessionConfig(goal="connection", seconds=STEPS / 3, seed=3), person)
    seen = [r.robot_seen for r in records]
    for r in records:
        assert r.robot_seen == int(r.outcome.seen_looking > 0.5)
        assert r.outcome.seen_looking <= r.outcome.eye_contact
    assert person.told == [0] + seen[:-1]                # told the step before's
    missed = [k for k, r in enumerate(records) if r.robot_seen != r.robot_gaze]
    assert missed, "no step where what the person saw differs from the command"
    # Each such step: commanded to look, the pupils covered for part of it (a blink).
    for k in missed:
        assert records[k].robot_gaze == 1
        assert records[k].outcome.seen_looking < records[k].outcome.eye_contact


def test_without_lids_what_is_seen_is_the_eye_contact():
    records = run(SessionConfig(goal="connection", seconds=STEPS / 3, seed=3, eyelids=False))
    assert all(r.outcome.seen_looking == r.outcome.eye_contact for r in records)
    assert all(r.robot_seen == r.robot_gaze for r in records)      # the head arrives in time


def test_robot_gaze_input_seen_feeds_the_interaction_what_the_person_saw():
    base = dict(goal="awkward", seconds=STEPS / 3, seed=3)
    commanded = run(SessionConfig(**base))
    seen = run(SessionConfig(robot_gaze_input="seen", **base))
    model = SessionConfig(**base).model()
    assert [r.human_gaze for r in commanded] == [r.human_gaze for r in seen]   # a Markov person
    for records, key in ((commanded, "robot_gaze"), (seen, "robot_seen")):
        state = None
        for r in records:
            state = plant_step(model, state or initial_state(model), getattr(r, key), r.human_gaze)
            assert np.array_equal(state.x, r.truth.x)
    assert any(a.robot_seen != a.robot_gaze for a in commanded)
    assert not np.array_equal(commanded[-1].truth.x, seen[-1].truth.x)
