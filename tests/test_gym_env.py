"""The Gymnasium environment hri_sim/EyeContact-v1: the checker accepts it, it runs the
session `hri-sim session` runs, its reward is of order one, it renders a camera frame."""

import subprocess
import sys
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hri_sim.envs.gym  # noqa: F401  (registers hri_sim/EyeContact-v1)
from controllers.errors import InvalidInput
from hri_sim.session import SessionConfig, run_session

ENV_ID = "hri_sim/EyeContact-v1"


def make(**kwargs):
    return gymnasium.make(ENV_ID, **kwargs)


@pytest.mark.parametrize("kwargs", [dict(kinematic=True, seconds=4),
                                    dict(kinematic=False, seconds=2, render_mode="rgb_array")],
                         ids=["kinematic", "physics_rendered"])
def test_gymnasiums_env_checker_accepts_it(kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # unbounded Box warnings are not errors
        check_env(make(**kwargs).unwrapped, skip_render_check=False)


@pytest.mark.parametrize("kinematic", [True, False], ids=["kinematic", "physics"])
def test_same_seed_and_decisions_give_the_session_hri_sim_session_runs(kinematic):
    config = SessionConfig(goal="awkward", seconds=12, seed=4, kinematic=kinematic)
    session = run_session(config)
    env = make(goal="awkward", seconds=12, kinematic=kinematic)
    env.reset(seed=4)
    infos = []
    for decision in session.signals.robot_gaze:
        *_, truncated, info = env.step(int(decision))
        infos.append(info)
    assert truncated
    s = session.signals
    assert [i["human_gaze"] for i in infos] == list(s.human_gaze)
    assert np.array_equal([i["eye_contact"] for i in infos], s.eye_contact)
    assert np.array_equal([i["mutual_gaze"] for i in infos], s.mutual_gaze)
    assert np.array_equal([[i["connection"], i["awkwardness"]] for i in infos], s.x)


def run_episode(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs[:4]]
    for a in actions:
        obs, reward, terminated, truncated, _ = env.step(int(a))
        out.append(np.r_[obs[:4], reward])
        if terminated or truncated:
            break
    return out


def test_reset_with_a_seed_repeats_the_episode_and_other_seeds_differ():
    env = make(seconds=20, kinematic=True)
    actions = np.random.default_rng(0).integers(0, 2, 60)
    first, again, other = (run_episode(env, s, actions) for s in (7, 7, 8))
    assert all(np.array_equal(a, b) for a, b in zip(first, again))
    assert not all(np.array_equal(a, b) for a, b in zip(first, other))


@pytest.mark.parametrize("goal", ["connection", "awkward"])
def test_the_reward_is_of_order_one(goal):
    env = make(goal=goal, seconds=60, kinematic=True)
    env.reset(seed=0)
    rewards = [env.step(int(a))[1] for a in np.random.default_rng(1).integers(0, 2, 180)]
    assert rewards[0] == pytest.approx(-1.0, abs=0.3)      # the session's start
    assert -3.0 < min(rewards) and max(rewards) <= 0.0


def test_rgb_array_render_is_a_camera_frame_of_the_scene():
    env = make(seconds=2, render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    env.step(1)
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert frame.std() > 10          # not a blank image: floor, sky, two bodies
    env.close()


def test_an_unknown_env_argument_is_one_line_naming_it():
    with pytest.raises(InvalidInput) as err:
        make(goall="connection")
    assert "'goall'" in str(err.value) and "\n" not in str(err.value)


def test_an_unknown_env_id_is_gymnasiums_one_line_naming_it():
    with pytest.raises(gymnasium.error.Error) as err:
        gymnasium.make("hri_sim/EyeContac-v0")
    assert "EyeContac" in str(err.value) and "\n" not in str(err.value)


def test_the_env_is_made_by_module_id_in_a_fresh_interpreter():
    code = ("import gymnasium; env = gymnasium.make('hri_sim.envs.gym:hri_sim/EyeContact-v1', "
            "kinematic=True, seconds=2); print(env.reset(seed=1)[1]['session_seed'])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "1"


def test_stepping_past_the_sessions_end_asks_for_a_reset():
    env = make(seconds=1, kinematic=True)
    env.reset(seed=0)
    truncated = [env.step(1)[3] for _ in range(3)]
    assert truncated == [False, False, True]
    with pytest.raises(gymnasium.error.ResetNeeded, match="after the episode was truncated"):
        env.step(1)          # was AttributeError: 'NoneType' object has no attribute 'human_gaze'
    env.reset(seed=0)
    assert env.step(1)[3] is False


@pytest.mark.parametrize("seconds, steps", [(4, 12), (90, 270), (10.1, 31)])
def test_the_spec_names_the_episodes_length(seconds, steps):
    env = make(seconds=seconds, kinematic=True)
    assert env.spec.max_episode_steps == steps              # was None
    assert gymnasium.make(env.spec).spec.max_episode_steps == steps


def test_the_dm_env_ends_a_session_as_a_truncation_as_the_gymnasium_env_does():
    from hri_sim.envs.dm import EyeContactEnv
    env = EyeContactEnv(SessionConfig(seconds=1, seed=0, kinematic=True))
    steps = [env.reset()] + [env.step(1) for _ in range(3)]
    assert [s.discount for s in steps[1:]] == [1.0, 1.0, 1.0]   # the last was 0 (termination)
    assert steps[-1].last()
    assert env.step(1).first()                           # dm_env: the next step restarts


def test_an_unknown_camera_or_frame_size_is_refused_when_the_env_is_made():
    with pytest.raises(InvalidInput) as err:                # was MuJoCo's error at render()
        make(seconds=2, render_mode="rgb_array", camera="ceiling")
    assert "'ceiling'" in str(err.value) and "left_eye" in str(err.value)
    assert "\n" not in str(err.value)
    with pytest.raises(InvalidInput, match="width: expected a whole number of pixels"):
        make(seconds=2, render_mode="rgb_array", width=0)


def test_a_frame_larger_than_the_scenes_offscreen_buffer_renders():
    env = make(seconds=2, render_mode="rgb_array", camera="left_eye", width=800, height=700)
    env.reset(seed=0)
    env.step(1)
    frame = env.render()         # was a MuJoCo error: the scene's buffer is 640 x 480
    assert frame.shape == (700, 800, 3) and frame.std() > 5
    env.close()


def test_reset_options_meet_another_person_from_that_episode_on():
    from hri_sim.participants.markov import HumanTraits
    env = make(seconds=30, kinematic=True)
    gaze = []
    for rate in (0.2, 2.5):
        env.reset(seed=1, options={"human": HumanTraits(gaze_switch_rate=rate)})
        gaze.append([env.step(1)[4]["human_gaze"] for _ in range(90)])
    switches = [int(np.sum(np.diff(g) != 0)) for g in gaze]
    assert switches[1] > 3 * switches[0]
    with pytest.raises(InvalidInput, match="unknown 'person'"):
        env.reset(options={"person": None})
