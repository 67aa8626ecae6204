"""``hri-sim export``: MP4 clips and contact sheets from real recordings (video and
image ones), read back with PyAV and OpenCV; bad input is one line and exit 2, and
leaves no clip under its final name."""

import json

import cv2
import numpy as np
import pytest

from hri_sim.physics.video import psnr
from hri_sim.recording.export import Clip, open_source, overlay_lines
from hri_sim.recording.frames import read_camera_frames
from hri_sim.recording.reader import read_recording
from tests.cli import in_process, run_cli

#: Real physics, rendering and processes: left out by `make test-fast`.
pytestmark = pytest.mark.slow

SECONDS, FPS = 4, 5


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    """The same session recorded with video frames and with JPEG images, and one without
    frames."""
    made = {}
    for name, extra in (("video", ()), ("images", ("--no-video",)), ("none", ("--no-render",))):
        out = tmp_path_factory.mktemp(name)
        if name == "none":
            run = in_process("session", "--seconds", str(SECONDS), "--seed", "2", "--out",
                             str(out), *extra)
        else:
            run = in_process("session", "--seconds", str(SECONDS), "--seed", "2", "--fps",
                             str(FPS), "--out", str(out), *extra)
        assert run.returncode == 0, run.stderr
        made[name] = out / "session.rrd"
    return made


def _mp4_frames(path):
    import av
    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        info = (stream.codec_context.name, stream.codec_context.pix_fmt, float(stream.average_rate))
        frames = [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]
    return info, frames


@pytest.mark.parametrize("kind", ["video", "images"])
def test_a_clip_of_one_camera_holds_its_frames(recordings, kind, tmp_path):
    clip = tmp_path / "clip.mp4"
    run = in_process("export", recordings[kind], "--camera", "scene", "--out", clip, "--json")
    assert run.returncode == 0, run.stderr
    made = json.loads(run.stdout)["clip"]
    (codec, pix_fmt, rate), frames = _mp4_frames(clip)
    assert (codec, pix_fmt, rate) == ("h264", "yuv420p", FPS)
    assert len(frames) == made["frames"] == SECONDS * FPS
    recorded = read_camera_frames(recordings[kind])["scene"]
    decoded = recorded.decoded(range(len(recorded)))
    assert frames[0].shape == decoded[0].shape == (240, 320, 3)
    assert min(psnr(frames[i], decoded[i]) for i in range(len(frames))) > 30


def test_the_cameras_side_by_side_with_the_overlay(recordings, tmp_path):
    clip = tmp_path / "all.mp4"
    run = in_process("export", recordings["video"], "--camera", "all", "--overlay",
                     "--from", "1", "--to", "3", "--out", clip, "--json")
    assert run.returncode == 0, run.stderr
    made = json.loads(run.stdout)["clip"]
    _, frames = _mp4_frames(clip)
    assert frames[0].shape[1] == 3 * 320 and frames[0].shape[0] > 240       # the band under
    assert made["from_s"] == pytest.approx(1.0) and made["to_s"] == pytest.approx(3.0)
    assert len(frames) == 2 * FPS + 1
    band = frames[0][250:, :, :]
    assert band.max() > 200 and np.median(band) < 30          # white text on black


def test_the_overlay_says_what_the_recording_holds(recordings):
    source = open_source(recordings["video"])
    contents = read_recording(recordings["video"])
    lead = source.frames["left_eye"]
    robot = dict(zip(*contents.steps_and_values("robot/gaze_commanded")))
    person = dict(zip(*contents.steps_and_values("human/gaze")))
    for index in (0, len(lead) // 2, len(lead) - 1):
        first, second = overlay_lines(source, lead, index)
        # A frame shows the latest control step at or before it (the last frame, at the
        # session's end, falls after its last step).
        step = max(k for k in robot if k <= int(lead.steps[index]))
        assert f"{lead.times[index]:.1f} s" in first
        assert ("looks at the person" if robot[step] == 1 else "looks away") in first
        assert ("looks at the robot" if person[step] == 1 else "looks away") in second
        assert "connection" in second and "awkwardness" in second


def test_speed_plays_faster_with_fewer_frames(recordings, tmp_path):
    clip = tmp_path / "fast.mp4"
    run = in_process("export", recordings["video"], "--camera", "left_eye", "--speed", "2",
                     "--out", clip, "--json")
    assert run.returncode == 0, run.stderr
    made = json.loads(run.stdout)["clip"]
    assert made["fps"] == 2 * FPS and made["seconds"] == pytest.approx(SECONDS / 2, abs=0.2)


def test_a_contact_sheet_of_evenly_spaced_frames(recordings, tmp_path):
    sheet = tmp_path / "sheet.png"
    run = in_process("export", recordings["images"], "--camera", "human_view", "--sheet", sheet,
                     "--sheet-frames", "6", "--sheet-columns", "3", "--json")
    assert run.returncode == 0, run.stderr
    made = json.loads(run.stdout)["sheet"]
    picture = cv2.imread(str(sheet))
    assert picture.shape[:2] == (made["height"], made["width"])
    assert made["frames"] == 6 and picture.shape[1] > 3 * 320 and picture.shape[0] > 2 * 240
    times = made["times_s"]
    assert times[0] == pytest.approx(0.2) and times[-1] == pytest.approx(SECONDS)
    assert np.ptp(np.diff(times)) <= 1 / FPS + 1e-9            # evenly spaced, to a frame


def test_clip_options_are_checked():
    with pytest.raises(TypeError):
        Clip()                                                  # the cameras are needed


@pytest.mark.parametrize("case", ["no frames", "unknown camera", "from past the end",
                                  "missing folder", "a folder", "not mp4", "to before from"])
def test_bad_input_is_one_line_and_leaves_no_clip(recordings, tmp_path, case):
    clip = tmp_path / "clip.mp4"
    clip.write_bytes(b"an earlier clip")
    file, args = recordings["video"], ["--out", clip]
    if case == "no frames":
        file = recordings["none"]
    elif case == "unknown camera":
        args += ["--camera", "right_eye"]
    elif case == "from past the end":
        args += ["--from", "99"]
    elif case == "missing folder":
        args = ["--out", tmp_path / "gone" / "clip.mp4"]
    elif case == "a folder":
        (tmp_path / "d.mp4").mkdir()
        args = ["--out", tmp_path / "d.mp4"]
    elif case == "not mp4":
        args = ["--out", tmp_path / "clip.avi"]
    elif case == "to before from":
        args += ["--from", "3", "--to", "1"]
    run = run_cli("export", file, *args)
    assert run.returncode == 2, (run.stdout, run.stderr)
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in run.stderr, run.stderr
    assert clip.read_bytes() == b"an earlier clip"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["clip.mp4"] + (["d.mp4"] if case == "a folder" else []))
