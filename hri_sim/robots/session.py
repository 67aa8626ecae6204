"""A session on a robot: the simulated session's loop (hri_sim.session.run_session) with
the robot as its body, in real time, and the robot kept safe around it.

``robot_session`` connects to the robot, waits for its own moves to end and sends it
to the neutral pose; whatever ends the session (its last step, a robot that stopped
answering, an error, Ctrl-C, SIGTERM) the head is sent back to the neutral pose, and
the move waited for, before anything else happens. A robot that stopped answering
cannot be sent anywhere: that is said, and the session ends with the steps it has.
"""

from __future__ import annotations

import time
from contextlib import contextmanager

import numpy as np

from hri_sim.infra.randomness import SESSION_STREAMS, independent_streams
from hri_sim.robots.body import RobotBody
from hri_sim.robots.config import ROBOT_FIELDS, RobotSessionConfig
from hri_sim.robots.perception import build_perception
from hri_sim.robots.reachy_mini import ROBOTS, RobotError, RobotUnreachable
from hri_sim.session.loop import SessionResult, run_session

#: The neutral move's length (s): slow enough for a head that may be at its limits.
NEUTRAL_MOVE_S = 1.0
#: How long to wait for the robot's own moves (its wake-up at start, the neutral move)
#: to end before giving up (s).
MOVES_WAIT_S = 10.0
#: How often to ask whether they have (s).
MOVES_POLL_S = 0.05


def connect(config: RobotSessionConfig):
    """The configured robot, answering and running (a RobotError in one line if not)."""
    robot = ROBOTS[config.robot](config.url)
    try:
        robot.connect()
    except BaseException:
        robot.close()
        raise
    return robot


def wait_for_moves(robot, limit_s: float = MOVES_WAIT_S, clock=time.monotonic,
                   sleep=time.sleep) -> None:
    """Until the robot's own timed moves have ended; a RobotError after ``limit_s``."""
    end = clock() + limit_s
    while robot.moves_running():
        if clock() >= end:
            raise RobotError(f"robot at {robot.url}: still moving after {limit_s:g} s")
        sleep(MOVES_POLL_S)


def go_neutral(robot) -> None:
    """Send the head to its neutral pose and wait until it is there."""
    wait_for_moves(robot)
    robot.goto(*robot.neutral, NEUTRAL_MOVE_S)
    wait_for_moves(robot)


@contextmanager
def robot_session(config: RobotSessionConfig, warn=print):
    """The robot, in the neutral pose, for the session inside; sent back to it however
    the session ends (``warn(text)``: said when that is impossible)."""
    robot = connect(config)
    try:
        go_neutral(robot)
        yield robot
    except RobotUnreachable:
        warn("the robot does not answer: its head could not be sent to the neutral pose")
        raise
    except BaseException:
        try:
            go_neutral(robot)
        except RobotError as exc:
            warn(f"the head could not be sent to the neutral pose ({exc})")
        raise
    else:
        try:
            go_neutral(robot)
        except RobotUnreachable:
            warn("the robot stopped answering: its head could not be sent to the neutral pose")
        except RobotError as exc:
            warn(f"the head could not be sent to the neutral pose ({exc})")
    finally:
        robot.close()


def run_robot_session(config: RobotSessionConfig, robot, recorder=None, progress=None,
                      clock=time.monotonic, sleep=time.sleep) -> SessionResult:
    """One session on ``robot`` (connected, in the neutral pose): the same loop, policy,
    person and statistics as a simulated session, the robot as its body."""
    spec = config.spec
    person, face = build_perception(spec, dt=config.model().dt, width=config.perception_size[0],
                                    fovy_deg=config.camera_fov_deg,
                                    keep_frames=recorder is not None,
                                    person=np.array(config.person_position), limits=robot.limits)
    try:
        # The body's stream is the one a simulated session's body draws from (its
        # look-away points), from the same seed.
        streams = independent_streams(config.seed, SESSION_STREAMS)
        body = RobotBody(robot, face, rng=streams["body"], dt=config.model().dt,
                         tolerance_deg=config.eye_contact_tolerance_deg,
                         samples_per_step=config.samples_per_step,
                         max_speed_deg_s=config.max_speed_deg_s, clock=clock, sleep=sleep)
        result = run_session(config, body=body, perceiver=person, human=person,
                             recorder=recorder, progress=progress)
    finally:
        if person is not None:
            person.close()
    return result


def robot_summary(result: SessionResult, robot) -> dict:
    """summary.json's content: a simulated session's summary (its settings, statistics
    and the robot body's own), the robot's settings, its version, and why the session
    ended early if it did (null otherwise)."""
    described = result.config.describe()
    return {**result.summary(), **{k: described[k] for k in ROBOT_FIELDS},
            "robot_version": robot.version, "ended_early": result.ended}
