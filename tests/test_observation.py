"""The one observation: the Gymnasium environment, the dm_env environment and a policy's
decide() see the same vector of the same belief; its bounds hold; its normalised
variant is the raw one scaled."""

import numpy as np
import pytest

import hri_sim.envs.gym  # noqa: F401  (registers hri_sim/EyeContact-v1)
from controllers.errors import InvalidInput
from controllers.eye_contact import model_for
from controllers.eye_contact.plant import reachable_range
from controllers.policies import Belief
from controllers.policies.observation import ENTRIES, encode, observation_space
from hri_sim.envs.dm import EyeContactEnv
from hri_sim.envs.gym import EyeContactGymEnv
from hri_sim.session import SessionConfig, run_session


class Recorder:
    """A policy that keeps every belief it is given and looks at random (its own seed)."""

    name = "recorder"
    decision_steps = 1

    def __init__(self, seed=0):
        self.beliefs, self.rng = [], np.random.default_rng(seed)

    def decide(self, belief, steps):
        self.beliefs.append(belief)
        return [int(self.rng.random() < 0.7)]


#: The recorders make_recorder built, last one last.
RECORDERS = []


def make_recorder(context):
    RECORDERS.append(Recorder())
    return RECORDERS[-1]


def test_the_session_policy_and_both_environments_see_one_observation():
    config = SessionConfig(goal="awkward", seconds=10, seed=5, kinematic=True,
                           policy="tests.test_observation:make_recorder")
    session = run_session(config)
    recorder = RECORDERS[-1]
    model, steps = config.model(), config.control_steps
    space = observation_space(model, steps)
    seen_by_policy = [encode(b, space, model) for b in recorder.beliefs]
    gym_env = EyeContactGymEnv(goal="awkward", seconds=10, kinematic=True)
    obs, _ = gym_env.reset(seed=5)
    dm_env = EyeContactEnv(config)
    from hri_sim.infra.randomness import SESSION_STREAMS, independent_streams
    timestep = dm_env.reset_with(independent_streams(5, SESSION_STREAMS))
    for k, g in enumerate(session.signals.robot_gaze):
        assert np.array_equal(obs, seen_by_policy[k]), f"step {k}"
        assert np.array_equal(timestep.observation, seen_by_policy[k]), f"step {k}"
        obs, *_ = gym_env.step(int(g))
        timestep = dm_env.step(int(g))
    # What the policy saw: the belief, the eye contact measured, the time left.
    first, later = seen_by_policy[0], seen_by_policy[10]
    assert first[ENTRIES.index("time_left")] == pytest.approx(10.0)
    assert later[ENTRIES.index("time_left")] == pytest.approx(10.0 - 10 * model.dt)
    assert later[ENTRIES.index("eye_contact")] == session.signals.eye_contact[9]
    assert later[ENTRIES.index("robot_gaze")] == session.signals.robot_gaze[9]


@pytest.mark.parametrize("goal", ["connection", "awkward"])
@pytest.mark.parametrize("kind", ["raw", "normalised"])
def test_every_observation_lies_within_the_documented_bounds(goal, kind):
    env = EyeContactGymEnv(goal=goal, seconds=120, kinematic=True, observation=kind)
    rng = np.random.default_rng(3)
    for seed, p_look in ((0, 1.0), (1, 0.0), (2, 0.5), (3, 0.9)):
        obs, _ = env.reset(seed=seed)
        truncated = False
        while not truncated:
            assert env.observation_space.contains(obs), obs
            obs, _, _, truncated, _ = env.step(int(rng.random() < p_look))
    low, high = env.observation_space.low, env.observation_space.high
    assert np.all(np.isfinite(low)) and np.all(np.isfinite(high))


def test_the_normalised_observation_is_the_raw_one_scaled():
    model = model_for("connection")
    belief = Belief(connection=62.0, awkwardness=12.5, duration=4.0, threshold=8.2, human_gaze=1,
                    switched=0, robot_gaze=1, step=30, eye_contact=1.0, session_steps=270)
    raw = encode(belief, observation_space(model, 270), model)
    norm = encode(belief, observation_space(model, 270, "normalised"), model)
    z_max = model.m_z * reachable_range(model)[0][1] + model.b_z
    assert list(raw) == pytest.approx([62.0, 12.5, 4.0, 8.2, 1, 0, 1, 1.0, 80.0])
    assert list(norm) == pytest.approx([0.62, 0.125, 4.0 / z_max, (8.2 - 3) / (z_max - 3),
                                        1, 0, 1, 1.0, 80.0 / 90.0])


def test_the_bounds_are_the_models_and_the_sessions():
    low, high = observation_space(model_for("awkward"), 180).bounds()
    assert low[:4] == pytest.approx([-7.961, -25.0, 0.0, 3.0], abs=1e-3)
    assert high == pytest.approx([125.0, 150.0, 60.0, 3 + 125 / 12, 1, 1, 1, 1, 60.0])


def test_a_belief_without_the_sessions_length_is_refused_in_one_line():
    belief = Belief(connection=0, awkwardness=0, duration=0, threshold=3, human_gaze=0,
                    switched=0, robot_gaze=0, step=0)
    model = model_for("connection")
    with pytest.raises(InvalidInput, match="session's length"):
        encode(belief, observation_space(model, 10), model)
    with pytest.raises(InvalidInput, match="observation: expected one of raw, normalised"):
        observation_space(model, 10, "scaled")
