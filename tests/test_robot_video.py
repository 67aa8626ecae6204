"""``hri-sim robot --perception file:VIDEO``: the camera perceiver on a video file's
frames at the session's pace, against the stand-in daemon (tests/reachy_standin.py).
The video is made here: a real photograph of a face looking at the camera
(scikit-image's astronaut, public domain), then frames with nobody in them, where the
perceiver keeps its last answer."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hri_sim.perception.camera.real_images import astronaut_variants
from hri_sim.recording.reader import read_recording
from tests.cli import run_cli
from tests.reachy_standin import StandIn

pytestmark = pytest.mark.slow

#: Frames a second: one a control step (3 Hz), so frame k is step k's.
FPS = 3
FACE_FRAMES, EMPTY_FRAMES = 6, 6


@pytest.fixture
def standin():
    server = StandIn()
    yield server
    server.close()


def write_video(path, frames) -> None:
    import cv2
    h, w = frames[0].shape[:2]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), FPS, (w, h))
    assert writer.isOpened()
    for rgb in frames:
        writer.write(cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    writer.release()


def test_a_video_tells_the_robot_the_persons_gaze_and_its_end_ends_the_session(standin,
                                                                              tmp_path):
    face = astronaut_variants()["as photographed"]
    video = tmp_path / "person.avi"
    write_video(video, [face] * FACE_FRAMES + [np.zeros_like(face)] * EMPTY_FRAMES)
    out = tmp_path / "o"
    run = run_cli("robot", "--url", standin.url, "--seconds", "10", "--perception",
                  f"file:{video}", "--out", out, "--json")
    assert run.returncode == 1, run.stderr                   # ended early: the video did
    assert "the video" in run.stderr and "ended" in run.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert "ended" in summary["ended_early"]
    assert summary["perception_accuracy_same_step"] is None  # no truth to score against
    assert summary["robot_samples"] == (FACE_FRAMES + EMPTY_FRAMES) * 5
    assert EMPTY_FRAMES <= summary["perception_no_face_steps"] < FACE_FRAMES + EMPTY_FRAMES
    gaze = read_recording(out / "robot.rrd").scalar("human/gaze")
    assert len(gaze) == FACE_FRAMES + EMPTY_FRAMES
    assert gaze[:FACE_FRAMES].any()                          # she looks at the camera
    # Nobody in view: the perceiver keeps its last answer (and counts the steps).
    assert (gaze[FACE_FRAMES:] == gaze[FACE_FRAMES - 1]).all()
    assert standin.gotos[-1][:2] == (0.0, 0.0)               # and the head back to neutral


def test_a_video_that_is_not_there_is_one_line_and_exit_2_before_the_robot_moves(standin,
                                                                                 tmp_path):
    run = run_cli("robot", "--url", standin.url, "--perception",
                  f"file:{tmp_path / 'nothing.avi'}", "--out", tmp_path / "o")
    assert run.returncode == 2
    errors = [line for line in run.stderr.splitlines() if ": error:" in line]
    assert len(errors) == 1 and "cannot be opened" in errors[0], run.stderr
    assert "Traceback" not in run.stderr
    assert not standin.targets and not (tmp_path / "o").exists()
