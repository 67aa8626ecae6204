"""The robot bridge's own behaviour, against a stand-in Reachy Mini daemon (a real HTTP
server: tests/reachy_standin.py) paced by a virtual clock: the same decisions as the
simulated session, targets within the limits and the rate limit, look-aways outside
the cone, a robot that stops answering. The same against the real daemon in its own
MuJoCo simulation: tests/test_robot_reachy.py (``make test-robot``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hri_sim.robots.body import SAMPLES_PER_STEP
from hri_sim.robots.config import RobotSessionConfig
from hri_sim.robots.safety import LOST_AFTER_S, MAX_SPEED_DEG_S, head_direction
from hri_sim.robots.session import robot_session, run_robot_session
from hri_sim.session import SessionConfig, run_session
from tests.reachy_standin import StandIn, VirtualClock

#: The look-away cone's half-angle (controllers.gaze.LookAway's smallest offset, deg).
CONE_DEG = 22.5


@pytest.fixture
def standin():
    server = StandIn()
    yield server
    server.close()


def robot_run(standin: StandIn, **settings):
    """A robot session on the stand-in, paced by a virtual clock: (result, clock)."""
    config = RobotSessionConfig(url=standin.url, **{"seconds": 10.0, **settings})
    clock = VirtualClock()
    with robot_session(config, warn=lambda text: None) as robot:
        result = run_robot_session(config, robot, clock=clock, sleep=clock.sleep)
    return result, clock


def angle_deg(a, b) -> float:
    return math.degrees(math.acos(np.clip(np.dot(a, b) / np.linalg.norm(a) / np.linalg.norm(b),
                                          -1, 1)))


def test_a_robot_session_decides_as_the_simulated_session_of_its_seed(standin):
    """The very same policy: the synthetic person's gaze, the decisions and the
    interaction equal a kinematic simulated session's of the same seed."""
    result, _ = robot_run(standin, seed=3, policy="mpc")
    simulated = run_session(SessionConfig(seconds=10.0, seed=3, kinematic=True))
    assert len(result.signals.robot_gaze) == 30
    np.testing.assert_array_equal(result.signals.robot_gaze, simulated.signals.robot_gaze)
    np.testing.assert_array_equal(result.signals.human_gaze, simulated.signals.human_gaze)
    np.testing.assert_allclose(result.signals.x, simulated.signals.x)
    assert 0 < result.summary()["robot_gaze_commanded"] < 1


def test_the_same_seed_sends_the_same_targets_and_another_seed_does_not():
    runs = []
    for seed in (5, 5, 6):
        server = StandIn()
        try:
            robot_run(server, seed=seed, seconds=5.0)
            runs.append(list(server.targets))
        finally:
            server.close()
    assert runs[0] == runs[1]
    assert runs[0] != runs[2]


def test_the_head_looks_at_the_face_or_outside_the_cone_around_it(standin):
    person = (0.7, 0.1, 0.05)
    result, _ = robot_run(standin, seed=1, person_position=person, seconds=20.0)
    s = result.body_series["values"]
    steps = result.body_series["step"]
    looks = result.signals.robot_gaze[steps]
    off = np.array([angle_deg(head_direction(y, p), person)
                    for y, p in zip(s["robot/head/goal_yaw"], s["robot/head/goal_pitch"])])
    assert looks.any() and not looks.all()
    assert np.all(off[looks == 1] < 1e-6)
    assert np.all(off[looks == 0] >= CONE_DEG - 1e-6)


def test_targets_stay_within_the_limits_and_move_no_faster_than_the_rate_limit(standin):
    """A face near the pitch limit, and a robot that always looks away: look-aways
    beyond the limit are clamped, and no target the robot received is outside the limits
    or moved faster than the rate limit."""
    person = (0.5, 0.0, 0.38)                       # 37 deg up: pitch -37
    result, _ = robot_run(standin, seed=2, person_position=person, seconds=20.0, policy="never")
    targets = np.array(standin.targets)
    assert np.all(np.abs(targets[:, 0]) <= 65.0 + 1e-9)
    assert np.all(np.abs(targets[:, 1]) <= 40.0 + 1e-9)
    summary = result.summary()
    assert summary["robot_clamped_goals"] > 0
    assert summary["robot_rate_limited_samples"] > 0
    # Consecutive targets (one a sample, 1/15 s apart at most once a step's first
    # sample waited for its slot) move at most MAX_SPEED_DEG_S.
    step = np.hypot(*np.diff(targets, axis=0).T)
    interval = (1 / 3) / SAMPLES_PER_STEP
    assert step.max() <= MAX_SPEED_DEG_S * interval + 1e-6


def test_a_robot_that_stops_answering_ends_the_session_with_what_it_has():
    """The stand-in stops listening at its 200th pose read: the session ends at that step,
    keeps the steps before it, and notices within a second of the robot's last answer
    (on the session's own clock: a virtual one here, so the figure is exact)."""
    server = StandIn(after_reads={200: "stop"})
    try:
        result, clock = robot_run(server, seed=4, seconds=30.0)
    finally:
        server.close()
    assert result.ended and "stopped answering" in result.ended
    done = len(result.signals.robot_gaze)
    assert 0 < done < 90
    summary = result.summary()
    assert LOST_AFTER_S <= summary["robot_lost_after_s"] < 1.0
    assert summary["robot_unanswered_calls"] >= 1
    # The samples are those of the steps kept; a step whose every call went unanswered
    # has none (its eye contact counts as none, and the step is counted).
    assert result.body_series["step"].max() < done
    assert result.body_series["step"].max() >= done - 1 - summary["robot_steps_without_a_pose"]


def test_a_session_ends_in_the_neutral_pose(standin):
    robot_run(standin, seed=0, seconds=3.0)
    assert len(standin.gotos) == 2                  # before the session and after it
    assert standin.gotos[-1][:2] == (0.0, 0.0)


def test_a_face_outside_the_heads_range_is_refused_before_the_robot_is_asked(standin):
    from controllers.errors import InvalidInput
    with pytest.raises(InvalidInput, match="outside its limits"):
        RobotSessionConfig(url=standin.url, person_position=(0.3, 0.0, 0.5))
    with pytest.raises(InvalidInput, match="in front of the robot"):
        RobotSessionConfig(url=standin.url, person_position=(-0.5, 0.0, 0.0))
    assert standin.reads == 0 and not standin.targets
