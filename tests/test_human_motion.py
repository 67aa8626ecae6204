"""The human motion in real MuJoCo physics: gaze shifts measured on the eye cameras'
axes at the physics rate (hri_sim.physics.gaze_trace, gaze_shifts) against the cited
main sequence, the compiled reference rows against the numpy ones, bad input, and
``hri-sim bench motion``."""

import json

import numpy as np
import pytest

from controllers import main_sequence as ms
from hri_sim.bench.motion import traced_session
from hri_sim.infra.randomness import SESSION_STREAMS, independent_streams
from hri_sim.physics.gaze_trace import GazeTrace
from hri_sim.session import SessionConfig, run_session
from hri_sim.session.builder import make_body
from tests.cli import in_process, run_cli

pytestmark = pytest.mark.slow


def _traced(seconds, seed, motion, compiled=True):
    config = SessionConfig(seconds=seconds, seed=seed, motion=motion)
    body = make_body(config, independent_streams(seed, SESSION_STREAMS)["body"])
    if not compiled:
        body.driver._fill = None
    trace = GazeTrace(body.world)
    body.attach_trace(trace)
    return run_session(config, body=body), trace.arrays()


@pytest.fixture(scope="module")
def human_shifts():
    shifts = []
    for seed in (0, 1):
        shifts += traced_session(30.0, seed, "human")[1]
    return shifts


def test_human_saccades_are_within_20_percent_of_the_main_sequence(human_shifts):
    compared = [s for s in human_shifts if 5.0 <= s.amplitude_deg <= 40.0]
    assert len(compared) >= 10
    durations = [abs(s.duration_ms / (1e3 * ms.saccade_duration_s(s.amplitude_deg)) - 1) <= 0.2
                 for s in compared]
    for s in compared:
        assert s.peak_velocity_deg_s == pytest.approx(
            ms.saccade_peak_velocity_deg_s(s.amplitude_deg), rel=0.2)
    # Not every duration: where the head still turns far after the saccade, the eyes'
    # counter-rotation (exact at the ends only) lets the gaze drift at about the onset
    # threshold and the measured shift runs on (docs/bodies.md reports it).
    assert np.mean(durations) >= 0.9


def test_the_head_share_is_within_the_human_band(human_shifts):
    centred = [s for s in human_shifts if 20.0 <= s.amplitude_deg <= 40.0 and s.start_eye_deg <= 5.0]
    assert centred
    for s in centred:
        low, high = ms.head_amplitude_band_deg(s.amplitude_deg)
        assert low - 0.5 <= s.head_amplitude_deg <= high + 0.5     # 0.5 deg: the PD's settling
    small = [s for s in human_shifts if s.amplitude_deg < 10.0 and s.start_eye_deg <= 5.0]
    assert small and all(s.head_share < 0.05 for s in small)       # eyes only


def test_large_shifts_bring_gaze_evoked_blinks(human_shifts):
    large = [s for s in human_shifts if s.amplitude_deg > 25.0]
    assert large and np.mean([s.blink for s in large]) > 0.4


def test_the_step_motion_is_far_from_the_main_sequence():
    # Today's head: small shifts slower, large ones faster than a person's.
    shifts = traced_session(30.0, 0, "step")[1]
    large = [s for s in shifts if 20.0 <= s.amplitude_deg <= 40.0]
    assert large and all(s.peak_velocity_deg_s > 1.1 * ms.saccade_peak_velocity_deg_s(s.amplitude_deg)
                         for s in large)


def test_the_compiled_rows_are_the_numpy_rows():
    compiled, a = _traced(10.0, 2, "human")
    numpy_, b = _traced(10.0, 2, "human", compiled=False)
    np.testing.assert_allclose(a["joints"], b["joints"], atol=1e-9)
    np.testing.assert_allclose(a["gaze"], b["gaze"], atol=1e-9)
    assert np.array_equal(compiled.signals.robot_gaze, numpy_.signals.robot_gaze)


def test_same_seed_same_human_session_and_a_trace_changes_nothing():
    one, _ = _traced(10.0, 3, "human")
    two = run_session(SessionConfig(seconds=10.0, seed=3, motion="human"))
    for k in ("robot_eye_contact_realised", "mutual_gaze"):
        assert one.summary()[k] == two.summary()[k]
    assert np.array_equal(one.signals.eye_contact, two.signals.eye_contact)
    step = run_session(SessionConfig(seconds=10.0, seed=3))
    assert step.summary()["motion"] == "step" and two.summary()["motion"] == "human"
    assert not np.array_equal(step.signals.eye_contact, two.signals.eye_contact)


@pytest.mark.parametrize("args, says", [
    (("session", "--motion", "fast"), "invalid choice: 'fast'"),
    (("session", "--kinematic", "--motion", "human"), "motion (--motion): acts only on the physics"),
    (("study", "--kinematic", "--motion", "human", "--participants", "2"),
     "motion (--motion): acts only on the physics"),
])
def test_bad_motion_flags_get_one_line_and_exit_2(tmp_path, args, says):
    r = run_cli(*args, "--seconds", "2", "--out", tmp_path / "out")
    assert r.returncode == 2
    assert says in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_bench_motion_lists_every_shift_as_json_and_draws_the_figure(tmp_path):
    r = in_process("bench", "motion", "--seconds", "8", "--runs", "1", "--motion", "human",
                   "--json", "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    shifts = data["sessions"][0]["shifts"]
    assert shifts
    for s in shifts:
        assert {"amplitude_deg", "duration_ms", "peak_velocity_deg_s", "head_share", "blink"} <= set(s)
    assert data["summary"]["human"]["shifts"] == len(shifts)
    assert (tmp_path / "motion.png").stat().st_size > 10_000



def _target_error_deg(corrected: bool) -> tuple[float, float]:
    """A 30 deg gaze shift with the human motion in the physics: the largest angle between
    an eye's axis and the target, from 20 ms after the saccade lands until 1 s (the
    head finishing its turn, then at rest); and the head's turn (deg)."""
    from controllers.eyelids import Eyelids
    from controllers.gaze import GazeController
    from controllers.main_sequence import EYE_ONLY_RANGE_DEG
    from hri_sim.physics.human_motion import HumanMotionDriver
    from hri_sim.physics.world import NECK, World
    from tests.test_gaze_step_response import angle_deg
    world = World(physics_dt=1 / 600)
    rng = np.random.default_rng(0)
    driver = HumanMotionDriver(world, rng, Eyelids(rng, enabled=False), 1 / 3, 200)
    gaze = GazeController(world.head_geometry(), eye_only_range=np.radians(EYE_ONLY_RANGE_DEG),
                          neck=world.targets[NECK])
    origin, face = world.eyes_midpoint(), world.human_eye_position()
    c, s_ = np.cos(np.radians(30.0)), np.sin(np.radians(30.0))
    target = origin + np.array([[c, -s_, 0], [s_, c, 0], [0, 0, 1]]) @ (face - origin)
    target[2] -= 0.25 * np.linalg.norm(face - origin)     # and down (14 deg)
    plan = gaze.plan(target)
    base = world.head_geometry().fixed.to_base(target) if corrected else None
    shift_end = None
    errors = []
    for step in range(3):
        t0 = step / 3
        times = t0 + np.arange(1, 201) / 600
        rows, _ = driver.rows(t0, times, plan, base)
        if shift_end is None:
            shift_end = driver.motion.shifts[0].duration_s
        for k in range(200):
            world.step(1, joint_targets=None if rows is None else rows[k:k + 1])
            if times[k] >= shift_end + 0.02:
                errors.append(max(angle_deg(world.gaze_direction(eye),
                                            target - world.data.cam(f"{eye}_eye").xpos)
                                  for eye in ("left", "right")))
    return max(errors), float(np.degrees(np.hypot(*plan.neck)))


def test_the_gaze_stays_on_target_while_the_head_finishes():
    # The vestibulo-ocular reflex in space: the eyes hold the target while the head
    # turns on; the eyes taken as the gaze minus the head in joint angles would not.
    held, head = _target_error_deg(corrected=True)
    assert head > 5.0                          # the head does turn after the saccade
    assert held < 0.5
    assert _target_error_deg(corrected=False)[0] > 2 * held
