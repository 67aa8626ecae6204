"""Session recordings: what they hold, read back with Rerun's chunk reader."""

import json
import os
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
import rerun.chunk as rrc

from controllers.errors import InvalidInput
from hri_sim.commands.inspect import inspect_recording
from hri_sim.recording.frames import read_camera_frames
from hri_sim.recording.reader import read_recording, recording_ids
from hri_sim.recording.recorder import (
    RecordingOptions,
    SessionRecorder,
    quat_wxyz_to_xyzw,
)
from hri_sim.session import SessionConfig, run_session
from tests.cli import in_process, run_cli
from tests.stored_layout import stored_blueprint

#: Real processes, physics or long solves: left out by `make test-fast`.
pytestmark = pytest.mark.slow

SECONDS, FPS = 12, 5


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    out = tmp_path_factory.mktemp("session")
    run = in_process("session", "--seconds", str(SECONDS), "--seed", "4", "--fps", str(FPS),
                     "--out", str(out))
    assert run.returncode == 0, run.stderr
    return out


def test_inspect_recomputes_the_summary_from_the_recording(recorded):
    summary = json.loads((recorded / "summary.json").read_text())
    report = inspect_recording(recorded / "session.rrd")
    assert report["kind"] == "session"
    inspected = report["summary"]
    shared = set(summary) & set(inspected)
    assert len(shared) >= 20
    for key in shared:
        if isinstance(summary[key], float):
            assert inspected[key] == pytest.approx(summary[key], rel=1e-9, abs=1e-9), key
        else:
            assert inspected[key] == summary[key], key


def test_the_recording_holds_frames_scene_signals_and_properties(recorded):
    contents = read_recording(recorded / "session.rrd")
    assert contents.images == {"left_eye": SECONDS * FPS, "human_view": SECONDS * FPS,
                               "scene": SECONDS * FPS}
    for entity in ("world/neck_pan_link", "world/neck_tilt_link/head", "world/left_eye_tilt_link/left_eye",
                   "interaction/connection", "interaction/u3", "human/perceived_gaze",
                   "robot/joints/neck_pan/torque", "robot/joints/left_upper_lid/target",
                   "mpc/prediction/connection", "mpc/solve_ms"):
        assert entity in contents.entities, entity
    session = contents.properties["session"]
    assert session["goal"] == "connection" and session["seed"] == 4 and session["fps"] == FPS
    assert set(contents.properties["versions"]) >= {"mujoco", "cvxpy", "rerun_sdk", "hri_sim"}
    # The prediction at each solve spans the horizon.
    _, predictions = contents.series["mpc/prediction/connection"].ordered()
    assert {len(p) for p in predictions} == {8}
    views = stored_blueprint(recorded / "session.rrd")["views"]
    for camera in ("left_eye", "human_view", "scene"):
        assert views[camera] == ("2D", f"cameras/{camera}")
    assert views["3D scene"] == ("3D", "world") and views["session"][0] == "TextDocument"


def test_frames_are_an_h264_stream_at_the_requested_size(recorded):
    from hri_sim.physics.video import SampleDecoder
    frames = read_camera_frames(recorded / "session.rrd")["left_eye"]
    assert frames.video and len(frames) == SECONDS * FPS
    codec = [c.to_record_batch() for c in rrc.RrdReader(recorded / "session.rrd").stream()
             if c.entity_path == "/cameras/left_eye/video"
             and "VideoStream:codec" in c.to_record_batch().schema.names]
    assert codec and codec[0].column("VideoStream:codec").to_pylist()[0] is not None
    assert frames.keyframes[0] and frames.keyframes.sum() == SECONDS   # one a second at 5 fps
    frame = SampleDecoder().decode(frames.payloads[0])
    assert frame.shape == (240, 320, 3)
    assert frame.std() > 5            # a picture, not a blank


def test_frames_are_jpeg_images_with_no_video(tmp_path):
    path = tmp_path / "images.rrd"
    run_session(SessionConfig(seconds=1, seed=4),
                recorder=SessionRecorder(path, RecordingOptions(fps=5, video=False)))
    reader = rrc.RrdReader(path)
    for chunk in reader.stream():
        if chunk.entity_path == "/cameras/left_eye/image":
            batch = chunk.to_record_batch()
            blob = bytes(batch.column("EncodedImage:blob").to_pylist()[0][0])
            assert batch.column("EncodedImage:media_type").to_pylist()[0] == ["image/jpeg"]
            frame = cv2.imdecode(np.frombuffer(blob, np.uint8), cv2.IMREAD_COLOR)
            assert frame.shape == (240, 320, 3)
            assert frame.std() > 5            # an image, not a blank
            assert read_recording(path).images == {c: 5 for c in ("left_eye", "human_view",
                                                                    "scene")}
            return
    pytest.fail("no left_eye frame")


def test_quaternions_go_from_wxyz_to_xyzw():
    half = np.sqrt(0.5)
    np.testing.assert_allclose(quat_wxyz_to_xyzw([half, 0, 0, half]), [0, 0, half, half])
    np.testing.assert_allclose(quat_wxyz_to_xyzw(np.array([[1, 2, 3, 4]] * 2)), [[2, 3, 4, 1]] * 2)


def test_an_interrupted_session_leaves_no_recording(tmp_path):
    from hri_sim.physics.embodiment import KinematicBody

    class Failing(KinematicBody):
        def __init__(self):
            self.steps = 0

        def advance(self, robot_looks, human_looks):
            self.steps += 1
            if self.steps == 5:
                raise KeyboardInterrupt
            from hri_sim.physics.embodiment import StepOutcome
            return StepOutcome(eye_contact=1.0, mutual_gaze=0.0, blinks_started=0)

    with pytest.raises(KeyboardInterrupt):
        run_session(SessionConfig(seconds=10, kinematic=True), body=Failing(),
                    recorder=SessionRecorder(tmp_path / "session.rrd"))
    assert list(tmp_path.iterdir()) == []


def test_kinematic_sessions_record_signals_without_images(tmp_path):
    result = run_session(SessionConfig(seconds=10, seed=1, kinematic=True),
                         recorder=SessionRecorder(tmp_path / "k.rrd", RecordingOptions(render=False)))
    report = inspect_recording(tmp_path / "k.rrd")
    assert report["contents"]["frames"] == {}
    assert report["summary"]["robot_gaze_commanded"] == result.summary()["robot_gaze_commanded"]


def truncated(tmp_path, source):
    data = source.read_bytes()
    path = tmp_path / "truncated.rrd"
    path.write_bytes(data[: len(data) // 2])
    return path


@pytest.mark.parametrize("make, message", [
    (lambda tmp, src: tmp / "missing.rrd", "no such file"),
    (lambda tmp, src: (tmp / "text.rrd").write_text("not a recording") and tmp / "text.rrd",
     "not a readable recording"),
    (lambda tmp, src: (tmp / "empty.rrd").write_bytes(b"") or tmp / "empty.rrd", "recording"),
    (truncated, "recording"),
])
def test_inspect_rejects_what_is_not_a_whole_recording(tmp_path, recorded, make, message):
    path = make(tmp_path, recorded / "session.rrd")
    with pytest.raises(InvalidInput, match=message):
        inspect_recording(path)
    run = run_cli("inspect", str(path))
    assert run.returncode == 2
    assert len(run.stderr.strip().splitlines()) == 1 and "Traceback" not in run.stderr


def inspect_cli(*args):
    return run_cli("inspect", *map(str, args))


def write_rrd(path, application_id, recording_id=None, complete=False):
    """A small valid recording written by rerun-sdk as any program would write one."""
    import rerun as rr
    rec = rr.RecordingStream(application_id, recording_id=recording_id)
    rec.save(path)
    rec.set_time("step", sequence=0)
    rec.log("signal", rr.Scalars(1.0))
    if complete:
        rec.send_property("complete", rr.AnyValues(steps=1))
    rec.flush()
    rec.disconnect()
    return path


@pytest.mark.parametrize("complete", [False, True])
def test_inspect_names_another_applications_recording_as_such(tmp_path, complete):
    path = write_rrd(tmp_path / "other.rrd", "other-app", complete=complete)
    run = inspect_cli(path)
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr.splitlines() == [
        f"hri-sim inspect: error: {path}: a recording by another application (application id "
        "'other-app'), not an hri-sim session or assist recording"]


@pytest.mark.parametrize("make, kind", [
    (lambda tmp: Path("/dev/zero"), "a character device"),
    (lambda tmp: os.mkfifo(tmp / "fifo.rrd") or tmp / "fifo.rrd", "a FIFO"),
])
def test_inspect_refuses_what_is_not_a_regular_file_without_reading_it(tmp_path, make, kind):
    # Read, /dev/zero would never end and a FIFO without a writer would block.
    path = make(tmp_path)
    with pytest.raises(InvalidInput, match="not a regular file"):
        read_recording(path)
    run = inspect_cli(path)
    assert run.returncode == 2
    assert run.stderr.splitlines() == [
        f"hri-sim inspect: error: {path}: not a regular file ({kind}), not a recording"]


def test_inspect_lists_every_recording_of_a_file_that_holds_several(tmp_path):
    import shutil
    ids = ["session-connection-seed1-a", "session-connection-seed2-b", "session-awkward-seed3-c"]
    parts = [write_rrd(tmp_path / f"{i}.rrd", "hri-sim", recording_id=i) for i in ids]
    rerun = shutil.which("rerun") or str(Path(sys.executable).parent / "rerun")
    merged = tmp_path / "merged.rrd"
    subprocess.run([rerun, "rrd", "merge", *map(str, parts), "-o", str(merged)], check=True,
                   capture_output=True, timeout=120)
    in_file = recording_ids(merged)                 # the merge's order, not the arguments'
    assert sorted(in_file) == sorted(ids)
    ambiguous = inspect_cli(merged)
    assert ambiguous.returncode == 2
    assert ambiguous.stderr.splitlines() == [
        f"hri-sim inspect: error: {merged}: holds 3 recordings (a study's --save, or merged "
        f"files); name one with --recording ID: {', '.join(in_file)}"]
    unknown = inspect_cli(merged, "--recording", "session-nobody")
    assert unknown.returncode == 2
    assert unknown.stderr.splitlines() == [
        f"hri-sim inspect: error: {merged}: holds no recording session-nobody (it holds 3: "
        f"{', '.join(in_file)})"]


def test_inspect_prints_json(recorded):
    run = run_cli("inspect", "--json",
                          str(recorded / "session.rrd"))
    assert run.returncode == 0
    report = json.loads(run.stdout)
    assert report["contents"]["control_steps"] == SECONDS * 3


def test_recording_does_not_change_the_session(tmp_path):
    from hri_sim.session.statistics import TIMING_FIELDS
    config = SessionConfig(seconds=8, seed=8)
    plain = run_session(config).summary()
    recorded = run_session(config, recorder=SessionRecorder(tmp_path / "r.rrd",
                                                            RecordingOptions(fps=2))).summary()
    strip = lambda d: {k: v for k, v in d.items() if k not in TIMING_FIELDS}  # noqa: E731
    assert strip(plain) == strip(recorded)


@pytest.mark.parametrize("video", [True, False], ids=["video", "images"])
def test_frames_rendered_by_workers_equal_frames_rendered_in_process(tmp_path, video):
    """Images and video samples are the same bytes whichever process renders and
    encodes them. (A second worker's first frame once had one pixel off by one, which
    made its GOP's samples differ: hri_sim.physics.rendering.CameraRenderer._warm_up.)"""
    def left_eye_frames(workers):
        path = tmp_path / f"w{workers}.rrd"
        run_session(SessionConfig(seconds=3, seed=6),
                    recorder=SessionRecorder(path, RecordingOptions(fps=5, render_workers=workers,
                                                                    video=video)))
        frames = read_camera_frames(path)["left_eye"]
        assert frames.video == video and len(frames) == 15
        return frames

    in_process, pooled = left_eye_frames(0), left_eye_frames(2)
    assert in_process.times.tolist() == pooled.times.tolist()
    # Video: three GOPs of 5 frames, the second encoded by the second worker.
    assert in_process.payloads == pooled.payloads


def test_a_recording_file_that_cannot_be_created_is_an_os_error_naming_it(tmp_path):
    # Rerun reports a file it cannot create (a full disk, a folder that went away) as a
    # RuntimeError "... (os error N)"; the CLI's one-line handling needs an OSError.
    import errno

    import rerun as rr

    from hri_sim.recording.recorder import save_to
    path = tmp_path / "gone" / "session.rrd"
    rec = rr.RecordingStream("hri_sim_test", recording_id="cannot-create")
    with pytest.raises(OSError) as caught:
        save_to(rec, path)
    assert caught.value.errno == errno.ENOENT and caught.value.filename == str(path)
