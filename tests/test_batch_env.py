"""The batched kinematic environment (hri_sim.envs.batch): N sessions as arrays give, bit
for bit, the observations and rewards of N EyeContact-v1 environments fed the same
actions, episode after episode; the same seed the same batch; bad input one line."""

import gymnasium
import numpy as np
import pytest

from controllers.errors import InvalidInput
from hri_sim.envs.batch import EyeContactBatchEnv
from hri_sim.envs.gym import EyeContactGymEnv
from hri_sim.participants.markov import HumanTraits


def lockstep(batch, singles, seed, steps, actions, people=None):
    """Step the batch and the single environments side by side; assert every observation,
    reward and end is the same to the bit; return how many episodes ended."""
    obs, _ = batch.reset(seed=seed, options=None if people is None else {"human": people})
    firsts = [env.reset(seed=seed + i, options=None if people is None else {"human": people[i]})[0]
              for i, env in enumerate(singles)]
    assert np.array_equal(obs, np.stack(firsts))
    ended = 0
    for t in range(steps):
        a = actions[t]
        obs, reward, terminated, truncated, infos = batch.step(a)
        outs = [env.step(int(a[i])) for i, env in enumerate(singles)]
        one_obs = np.stack([o[0] for o in outs])
        assert np.array_equal(reward, np.array([o[1] for o in outs])), t
        assert not terminated.any() and not any(o[2] for o in outs)
        assert truncated.tolist() == [o[3] for o in outs], t
        assert infos["human_gaze"].tolist() == [o[4]["human_gaze"] for o in outs]
        if truncated.any():
            ended += 1
            assert np.array_equal(infos["final_obs"], one_obs), t
            one_obs = np.stack([env.reset()[0] for env in singles])   # seeds from np_random
        assert np.array_equal(obs, one_obs), t
    return ended


@pytest.mark.parametrize("goal", ["connection", "awkward"])
@pytest.mark.parametrize("observation", ["raw", "normalised"])
def test_the_batch_is_single_environments_to_the_bit_over_several_episodes(goal, observation):
    n, seconds = 5, 8                       # 24 steps a session: 4 episodes in 100 steps
    kwargs = dict(goal=goal, seconds=seconds, observation=observation,
                  human=HumanTraits(look_away_rate=0.6, look_back_rate=0.9))
    batch = EyeContactBatchEnv(n, **kwargs)
    singles = [EyeContactGymEnv(kinematic=True, **kwargs) for _ in range(n)]
    actions = np.random.default_rng(11).integers(0, 2, (100, n))
    assert lockstep(batch, singles, 40, 100, actions) == 4


def test_a_person_who_responds_to_the_robot_is_the_same_in_the_batch():
    kwargs = dict(goal="connection", seconds=10, participant="reactive",
                  participant_parameters=(("away_rate_robot_looking", 1.2),
                                          ("back_rate_robot_looking", 0.3)))
    batch = EyeContactBatchEnv(4, **kwargs)
    singles = [EyeContactGymEnv(kinematic=True, **kwargs) for _ in range(4)]
    # Look at the person in long runs, so that what they see changes their switching.
    actions = np.repeat(np.random.default_rng(2).integers(0, 2, (20, 4)), 4, axis=0)
    assert lockstep(batch, singles, 7, 80, actions) == 2


def test_each_environment_meets_its_own_person_given_at_reset():
    people = [HumanTraits(look_away_rate=a, look_back_rate=b)
              for a, b in ((0.05, 2.0), (2.0, 0.05), (0.2, 0.2))]
    batch = EyeContactBatchEnv(3, seconds=6)
    singles = [EyeContactGymEnv(kinematic=True, seconds=6) for _ in range(3)]
    actions = np.ones((17, 3), dtype=int)
    lockstep(batch, singles, 0, 17, actions, people=people)


def test_a_drawn_person_each_episode_and_the_same_seed_gives_the_same_batch():
    def run(seed):
        rngs = [np.random.default_rng([5, i]) for i in range(3)]
        batch = EyeContactBatchEnv(3, seconds=4, draw_person=lambda i: HumanTraits(
            gaze_switch_rate=float(rngs[i].uniform(0.1, 2.5))))
        out = [batch.reset(seed=seed)[0]]
        for a in np.random.default_rng(0).integers(0, 2, (36, 3)):
            out.append(batch.step(a)[0])
        return np.stack(out)
    first, again, other = run(1), run(1), run(2)
    assert np.array_equal(first, again)
    assert not np.array_equal(first, other)
    # The person's gaze (entry 4) differs between the environments of one batch.
    assert not np.array_equal(first[:, 0, 4], first[:, 1, 4])


def test_it_is_a_gymnasium_vector_env_with_same_step_autoreset():
    batch = EyeContactBatchEnv(3, seconds=2, observation="normalised")
    assert isinstance(batch, gymnasium.vector.VectorEnv)
    assert batch.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.SAME_STEP
    obs, info = batch.reset(seed=0)
    assert batch.observation_space.contains(obs) and obs.shape == (3, 9)
    assert info["session_seed"].tolist() == [0, 1, 2]
    for _ in range(6):
        obs, *_ = batch.step(batch.action_space.sample())
        assert batch.single_observation_space.contains(obs[0])
    assert obs[:, 8].tolist() == [2 / 90] * 3       # a new episode: its whole time left


@pytest.mark.parametrize("kwargs, message", [
    (dict(num_envs=0), "num_envs: expected 1..4096"),
    (dict(num_envs=2, kinematic=False), "kinematic only"),
    (dict(num_envs=2, perception="wizard"), "perception 'truth' only"),
    (dict(num_envs=2, observation="scaled"), "observation: expected one of raw, normalised"),
    (dict(num_envs=2, camera="eye"), "unknown argument 'camera'"),
    (dict(num_envs=2, seconds=float("nan")), "seconds: expected a positive number"),
])
def test_bad_arguments_are_one_line(kwargs, message):
    with pytest.raises(InvalidInput, match=message) as caught:
        EyeContactBatchEnv(**kwargs)
    assert "\n" not in str(caught.value)


def test_bad_actions_and_a_step_before_reset_are_refused():
    batch = EyeContactBatchEnv(2, seconds=2)
    with pytest.raises(gymnasium.error.ResetNeeded):
        batch.step(np.array([0, 1]))
    batch.reset(seed=0)
    for bad in (np.array([0, 2]), np.array([1]), np.array([0.5, 1.0])):
        with pytest.raises(InvalidInput, match="actions: expected 2 decisions 0 or 1"):
            batch.step(bad)
    with pytest.raises(InvalidInput, match="expected 2 seeds"):
        batch.reset(seed=[1, 2, 3])
