"""Camera frames as H.264 video: each camera's frames, in order, encoded by FFmpeg's
libx264 (PyAV's wheels carry it) into one sample a frame, the form Rerun's
``VideoStream`` takes (Annex B, no B-frames); and samples decoded back to frames.

Each group of pictures (GOP, one second of frames at most, so that a viewer that joins
late gets a keyframe within a second) is encoded on its own, by a fresh encoder that
starts it with a keyframe: its bytes depend on its frames alone, so any render worker
can encode any GOP (hri_sim.physics.render_pool), and the samples are the same bytes
whichever does (tests/test_recording.py; the encoder is deterministic, and each
renderer draws one throw-away frame first: hri_sim.physics.rendering).

Why H.264 and these settings (measured on 60 s of a session's real frames; see
docs/recordings.md): libx264 at ``superfast`` with ``zerolatency`` cost about 0.9 ms
of CPU a 320x240 frame with the colour conversion, against about 1.7 ms for SVT-AV1,
the wheel's AV1 encoder, whose low-delay mode also drops the eye camera's blink frames
to about 22 dB. H.264 plays in every browser's web viewer; Rerun's native viewer decodes
it with an FFmpeg (5.1 or later) it finds on PATH.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from controllers.errors import InvalidInput
from hri_sim.infra.errors import SetupError

#: The constant rate factor by default: about 0.4 MB a simulated minute for each
#: 320x240 camera at 10 fps, every frame at 36 dB PSNR or more (docs/recordings.md).
DEFAULT_CRF = 28
#: x264's speed preset: veryfast, measured on 30 s of two sessions' real frames
#: (docs/recordings.md): 10 % smaller than superfast at the same CRF for 0.3 ms more
#: CPU a frame; medium and slower save only 3-5 % more at 2-4 times veryfast's CPU.
#: (ultrafast turns off CABAC and inter prediction tools: a third larger.)
PRESET = "veryfast"
#: x264's own parameters. ipratio 1.7 (x264's default 1.4): each GOP's keyframe at a
#: lower quantiser than its P-frames, which then predict from a better picture and
#: spend less; scenecut=0: no extra I-frame at an abrupt change (a blink filling the eye
#: camera) within a GOP that is at most a second long anyway. Together 6 % smaller
#: at the same CRF, every frame's PSNR within 0.3 dB of before (docs/recordings.md).
X264_PARAMS = "ipratio=1.7:scenecut=0"
#: At most this long between keyframes, in simulated seconds.
KEYFRAME_EVERY_S = 1.0
#: H.264's 4:2:0 colour and BT.601's matrix at limited range, as OpenCV converts RGB to
#: I420 (and as the stream says of itself, so that a decoder converts back the same way).
COLORSPACE_BT601, RANGE_LIMITED = 6, 1
NAL_SEI = 6


def gop_frames(fps: float) -> int:
    """Frames in a group of pictures: as many as fit in KEYFRAME_EVERY_S, at least one."""
    return max(1, math.floor(fps * KEYFRAME_EVERY_S + 1e-9))


def check_video_size(width: int, height: int) -> None:
    """H.264's 4:2:0 frames have an even width and height."""
    if width % 2 or height % 2:
        raise InvalidInput(f"--size {width}x{height}: video frames need an even width and "
                           f"height (H.264's 4:2:0 colour); give one, or record images with "
                           f"--no-video")


def check_crf(crf: int) -> None:
    if not (isinstance(crf, int) and 0 <= crf <= 51):
        raise InvalidInput(f"video_crf: expected a whole number 0..51 (x264's range), got {crf!r}")


def _av():
    try:
        import av
    except ImportError:
        raise SetupError("video frames need PyAV (pip install av), or record images with "
                         "--no-video") from None
    return av


class FrameEncoder:
    """One camera's frames as H.264 samples, a fresh encoder every GOP.

    ``encode(index, rgb)`` takes the session's frame ``index`` (0, 1, ...): a GOP
    starts at every multiple of ``gop``, and the frames within a GOP must come in
    order (those of other GOPs may go to other encoders)."""

    def __init__(self, width: int, height: int, fps: float, crf: int = DEFAULT_CRF):
        check_video_size(width, height)
        check_crf(crf)
        self.width, self.height, self.crf = width, height, crf
        self.rate = Fraction(fps).limit_denominator(1001)
        self.gop = gop_frames(fps)
        self._context = None
        self._next = None

    def _start(self):
        av = _av()
        context = av.CodecContext.create("libx264", "w")
        context.width, context.height, context.pix_fmt = self.width, self.height, "yuv420p"
        context.time_base, context.framerate = 1 / self.rate, self.rate
        context.gop_size, context.max_b_frames = self.gop, 0
        # One thread: the render workers already fill the cores.
        context.thread_count = 1
        context.colorspace, context.color_range = COLORSPACE_BT601, RANGE_LIMITED
        # zerolatency: no lookahead and no frame threads, so each frame's sample comes
        # out as it goes in (a live viewer sees it at once).
        context.options = {"preset": PRESET, "tune": "zerolatency", "crf": str(self.crf),
                           "x264-params": X264_PARAMS}
        return context

    def encode(self, index: int, rgb: np.ndarray) -> bytes:
        """Frame ``index`` (RGB, height x width x 3) as one H.264 sample; a keyframe
        (with the stream's parameter sets) at every GOP's start."""
        import cv2
        av = _av()
        if index % self.gop == 0:
            self._context = self._start()
        elif self._context is None or index != self._next:
            raise RuntimeError(f"video frame {index} out of order (expected {self._next})")
        frame = av.VideoFrame.from_ndarray(cv2.cvtColor(rgb, cv2.COLOR_RGB2YUV_I420),
                                           format="yuv420p")
        frame.pts = index % self.gop
        packets = self._context.encode(frame)
        if (index + 1) % self.gop == 0:        # the GOP's last frame: nothing may stay behind
            packets += self._context.encode(None)
            self._context = None
        if len(packets) != 1:
            raise RuntimeError(f"the H.264 encoder gave {len(packets)} samples for frame {index}")
        self._next = index + 1
        return drop_sei(bytes(packets[0]))


def is_keyframe(index: int, gop: int) -> bool:
    return index % gop == 0


def drop_sei(sample: bytes) -> bytes:
    """An Annex B sample without its SEI units: x264 writes its version and options (about
    600 bytes) into every keyframe, 8 % of a stream of one-second GOPs; decoders ignore
    them."""
    starts = _unit_starts(sample)
    units = [sample[begin:end] for begin, end in zip(starts, starts[1:] + [len(sample)])]
    kept = [unit for unit in units if unit[unit.index(b"\x00\x00\x01") + 3] & 0x1F != NAL_SEI]
    return sample if len(kept) == len(units) else b"".join(kept)


def _unit_starts(sample: bytes) -> list[int]:
    """Where each NAL unit's start code begins (a 4-byte 00 00 00 01 or a 3-byte 00 00 01)."""
    starts, at = [], sample.find(b"\x00\x00\x01")
    while at >= 0:
        starts.append(at - 1 if at > 0 and sample[at - 1] == 0 else at)
        at = sample.find(b"\x00\x00\x01", at + 3)
    return starts


class SampleDecoder:
    """H.264 samples back to RGB frames, in order (one frame a sample: no B-frames)."""

    def __init__(self):
        self._context = _av().CodecContext.create("h264", "r")
        self._context.thread_count = 1      # frame threads would hold frames back

    def decode(self, sample: bytes) -> np.ndarray | None:
        """The frame of ``sample`` (RGB, height x width x 3), or None while the decoder
        waits for a keyframe (or for a sample it cannot read)."""
        av = _av()
        try:
            frames = self._context.decode(av.Packet(sample))
        except av.error.InvalidDataError:   # a sample that needs frames this decoder lacks
            return None
        return frames[-1].to_ndarray(format="rgb24") if frames else None


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    """Peak signal-to-noise ratio of two 8-bit frames, in dB (inf when equal)."""
    mse = float(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2))
    return math.inf if mse == 0 else 10 * math.log10(255.0 ** 2 / mse)


class FrameEncoding:
    """What each camera's rendered frames become: JPEG images (``fps`` None), or the
    frames of one H.264 stream a camera (FrameEncoder). The render workers and a session
    that renders in its own process encode through it alike."""

    def __init__(self, cameras: tuple[str, ...], width: int, height: int,
                 fps: float | None = None, crf: int = DEFAULT_CRF):
        self.video = fps is not None
        self._encoders = {name: FrameEncoder(width, height, fps, crf) for name in cameras} \
            if self.video else {}
        #: Frames a worker encodes in a row (a GOP; 1 for images, which stand alone).
        self.gop = gop_frames(fps) if self.video else 1

    def encode(self, index: int, frames: dict[str, np.ndarray]) -> dict[str, bytes]:
        """Frame ``index`` of each camera: its JPEG bytes, or its H.264 sample."""
        if not self.video:
            from hri_sim.physics.rendering import encode_jpeg
            return {name: encode_jpeg(rgb, what=f"camera {name}") for name, rgb in frames.items()}
        return {name: self._encoders[name].encode(index, rgb) for name, rgb in frames.items()}
