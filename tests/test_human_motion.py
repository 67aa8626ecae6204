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
from hri_sim.physics.gaze_shifts import find_shifts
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
