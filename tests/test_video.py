"""The cameras' H.264 streams (hri_sim.physics.video): what a session's recording holds
decodes back to the frames that were rendered, a keyframe comes every second, and bad
settings are refused before any work."""

import numpy as np
import pytest

from controllers.errors import InvalidInput
from hri_sim.physics import video
from hri_sim.physics.rendering import CAMERAS
from hri_sim.physics.video import FrameEncoder, SampleDecoder, drop_sei, gop_frames, psnr
from hri_sim.recording import recorder as recorder_module
from hri_sim.recording.frames import read_camera_frames
from hri_sim.recording.recorder import RecordingOptions, SessionRecorder
from hri_sim.session import SessionConfig, run_session

#: Real physics and rendering: left out by `make test-fast`.
pytestmark = pytest.mark.slow

#: The floor the issue sets for the default quality; docs/recordings.md gives what is reached.
PSNR_FLOOR_DB = 35.0


class _KeptFrames(video.FrameEncoding):
    """The real encoding, keeping a copy of each rendered frame it is given."""
    kept: dict[str, list[np.ndarray]] = {}

    def encode(self, index, frames):
        for name, rgb in frames.items():
            _KeptFrames.kept.setdefault(name, []).append(rgb.copy())
        return super().encode(index, frames)


@pytest.fixture(scope="module")
def rendered_and_recorded(tmp_path_factory):
    """A 6 s session recorded at 10 fps in its own process, with the frames as rendered."""
    path = tmp_path_factory.mktemp("video") / "session.rrd"
    _KeptFrames.kept = {}
    patch = pytest.MonkeyPatch()
    patch.setattr(recorder_module, "FrameEncoding", _KeptFrames)
    try:
        run_session(SessionConfig(seconds=6, seed=3),
                    recorder=SessionRecorder(path, RecordingOptions(fps=10, render_workers=0)))
    finally:
        patch.undo()
    return _KeptFrames.kept, read_camera_frames(path)


def test_decoded_frames_match_the_rendered_ones_at_the_default_quality(rendered_and_recorded):
    rendered, recorded = rendered_and_recorded
    for camera in CAMERAS:
        frames = recorded[camera]
        assert frames.video and len(frames) == len(rendered[camera]) == 60
        decoded = frames.decoded(range(len(frames)))
        values = [psnr(rendered[camera][i], decoded[i]) for i in range(len(frames))]
        assert min(values) >= PSNR_FLOOR_DB, (camera, min(values), int(np.argmin(values)))


def test_a_keyframe_comes_every_second_of_simulated_time(rendered_and_recorded):
    _, recorded = rendered_and_recorded
    for frames in recorded.values():
        keys = frames.times[frames.keyframes]
        assert keys[0] == frames.times[0]
        assert np.diff(keys).max() <= 1.0 + 1e-9
        assert frames.times[-1] - keys[-1] < 1.0
        # Only the keyframes decode alone: a decoder that starts anywhere else waits.
        decoder = SampleDecoder()
        assert decoder.decode(frames.payloads[1]) is None


def test_a_decoder_that_joins_at_any_keyframe_decodes_from_there(rendered_and_recorded):
    rendered, recorded = rendered_and_recorded
    frames = recorded["scene"]
    start = int(np.flatnonzero(frames.keyframes)[3])
    decoder = SampleDecoder()
    for i in range(start, start + 5):
        assert psnr(rendered["scene"][i], decoder.decode(frames.payloads[i])) >= PSNR_FLOOR_DB


def test_the_same_frames_give_the_same_samples():
    rng = np.random.default_rng(7)
    frames = rng.integers(0, 256, (12, 48, 64, 3), dtype=np.uint8)
    first = [FrameEncoder(64, 48, 5.0).encode(i, f) if i % 5 == 0 else None
             for i, f in enumerate(frames)]
    a, b = FrameEncoder(64, 48, 5.0), FrameEncoder(64, 48, 5.0)
    one = [a.encode(i, f) for i, f in enumerate(frames)]
    assert one == [b.encode(i, f) for i, f in enumerate(frames)]
    assert [s for s in first if s is not None] == [one[i] for i in (0, 5, 10)]


def test_frames_of_a_group_must_come_in_order():
    frames = np.zeros((3, 48, 64, 3), np.uint8)
    encoder = FrameEncoder(64, 48, 5.0)
    encoder.encode(0, frames[0])
    with pytest.raises(RuntimeError, match="out of order"):
        encoder.encode(2, frames[2])


def test_samples_carry_no_sei_units():
    sample = FrameEncoder(64, 48, 5.0).encode(0, np.full((48, 64, 3), 90, np.uint8))
    assert drop_sei(sample) == sample
    units = [sample[i + 3] & 0x1F for i in range(len(sample) - 3)
             if sample[i:i + 3] == b"\x00\x00\x01"]
    assert 7 in units and 8 in units and 5 in units and 6 not in units   # SPS PPS IDR, no SEI


def test_gop_is_at_most_a_second():
    assert [gop_frames(f) for f in (10, 5, 2.5, 0.5, 29.97)] == [10, 5, 2, 1, 29]


@pytest.mark.parametrize("options, message", [
    (dict(width=321, height=240), "even width and height"),
    (dict(video_crf=52), "0..51"),
    (dict(video=False, video_crf=20), "not with --no-video"),
    (dict(render=False, video=False), "acts only on rendered frames"),
])
def test_bad_video_settings_are_refused(options, message):
    with pytest.raises(InvalidInput, match=message):
        RecordingOptions(**options)


def test_odd_sizes_record_as_images():
    assert RecordingOptions(width=321, height=241, video=False).describe()["video"] is False
