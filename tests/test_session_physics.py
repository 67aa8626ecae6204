"""The closed loop in MuJoCo: the decision becomes a head that really looks."""

import json
import unittest

import numpy as np
import pytest
from dm_env import test_utils

from hri_sim.envs.dm import EyeContactEnv, named_physics
from hri_sim.session import SessionConfig, run_session
from hri_sim.session.statistics import TIMING_FIELDS
from tests.cli import run_cli

#: Real processes, physics or long solves: left out by `make test-fast`.
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def connection_90s():
    return run_session(SessionConfig(goal="connection", seconds=90, seed=0))


def test_realised_eye_contact_tracks_the_commanded(connection_90s):
    s = connection_90s.summary()
    commanded, realised = s["robot_gaze_commanded"], s["robot_eye_contact_realised"]
    # The head's lag costs a little contact at each switch, never adds any.
    assert realised <= commanded
    assert commanded - realised < 0.03
    # Step by step: looking steps are mostly in contact; a look-away step keeps contact
    # only while the eyes leave (its first few physics steps, a saccade's onset).
    sig = connection_90s.signals
    assert np.max(sig.eye_contact[sig.robot_gaze == 0]) < 0.1
    assert np.mean(sig.eye_contact[sig.robot_gaze == 1]) > 0.95


def test_physics_session_is_deterministic_for_a_seed(connection_90s):
    again = run_session(SessionConfig(goal="connection", seconds=90, seed=0))
    strip = lambda s: {k: v for k, v in s.items() if k not in TIMING_FIELDS}  # noqa: E731
    assert strip(again.summary()) == strip(connection_90s.summary())
    np.testing.assert_array_equal(again.signals.eye_contact, connection_90s.signals.eye_contact)


def test_blinks_play_and_can_be_switched_off(connection_90s):
    assert 10 <= connection_90s.summary()["blinks_per_min"] <= 30
    lidless = run_session(SessionConfig(goal="connection", seconds=30, seed=0, eyelids=False))
    assert lidless.summary()["blinks_per_min"] == 0


def test_eye_contact_needs_the_eyes_on_the_face():
    # A tolerance far tighter than the gaze settles to in a fixation (0.001 deg) is
    # met for much less of the session than the default 5 deg.
    def realised(tolerance_deg):
        return run_session(SessionConfig(goal="connection", seconds=20, seed=1,
                                         eye_contact_tolerance_deg=tolerance_deg)
                           ).summary()["robot_eye_contact_realised"]
    assert realised(0.001) < 0.75 * realised(5.0)


class TestEyeContactEnvConformsToDmEnv(test_utils.EnvironmentTestMixin, unittest.TestCase):
    """dm_env's own conformance checks (specs, reset/step/termination)."""

    def make_object_under_test(self):
        return EyeContactEnv(SessionConfig(seconds=4, seed=3))


def test_env_reward_is_minus_the_goal_stage_cost_and_episodes_end():
    env = EyeContactEnv(SessionConfig(seconds=3, seed=2, kinematic=True))
    ts = env.reset()
    rewards = []
    while not ts.last():
        ts = env.step(1)
        rewards.append(ts.reward)
        x = ts.observation[:2]
        assert ts.reward == pytest.approx(-((x[0] - 80) ** 2 + x[1] ** 2))
    assert len(rewards) == 9


def test_named_physics_reads_the_same_memory():
    env = EyeContactEnv(SessionConfig(seconds=2, seed=0))
    env.reset()
    env.step(0)
    physics = named_physics(env.body.world)
    assert physics.named.data.qpos["neck_pan"] == env.body.world.q()[0]


@pytest.mark.parametrize("scene_text, message", [(None, "no such file"),
                                                 ("<mujoco><worldbody><bad", "cannot be loaded")])
def test_a_missing_or_broken_scene_is_one_line_and_writes_nothing(tmp_path, scene_text, message):
    scene = tmp_path / "scene.xml"
    if scene_text is not None:
        scene.write_text(scene_text)
    out = tmp_path / "out"
    run = run_cli("session", "--scene", str(scene),
                          "--out", str(out))
    assert run.returncode == 2
    assert len(run.stderr.strip().splitlines()) == 1 and message in run.stderr
    assert not out.exists()


def test_session_command_with_physics(tmp_path):
    run = run_cli("session", "--seconds", "2",
                          "--out", str(tmp_path))
    assert run.returncode == 0, run.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["physics_hz"] == 600 and summary["kinematic"] is False


def test_the_gaze_sensors_agree_with_the_worlds_read_outs():
    import mujoco

    from hri_sim.physics.world import World

    def moving_world():
        world = World(physics_dt=1 / 600)
        world.set_targets(neck_pan=0.3, left_eye_tilt=0.2)
        return world

    recorded = moving_world()
    rows = np.zeros((50, recorded.model.nsensordata))
    recorded.step(50, record=rows)
    # Row k holds the sensors of the positions step k started from: after 49 steps.
    reference = moving_world()
    reference.step(49)
    mujoco.mj_forward(reference.model, reference.data)
    sensors = recorded.sensor_slices()
    np.testing.assert_allclose(-rows[49][sensors["left_eye_zaxis"]],
                               reference.gaze_direction("left"), atol=1e-9)
    np.testing.assert_allclose(rows[49][sensors["human_eyes_pos"]],
                               reference.human_eye_position(), atol=1e-9)
