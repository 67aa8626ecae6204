"""A recording's camera frames read back: each camera's frames with their times and
steps, as the file holds them (H.264 samples of a video stream, or JPEG images), and
decoded to RGB (for ``hri-sim export``, hri_sim.recording.export)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hri_sim.infra.errors import InputFileError, first_line
from hri_sim.physics.video import SampleDecoder
from hri_sim.recording.reader import VIDEO_SAMPLE, refuse_what_is_not_a_file

IMAGE_BLOB = "EncodedImage:blob"
KEYFRAME = "VideoStream:is_keyframe"


@dataclass
class CameraFrames:
    """One camera's frames in time order: ``times`` (sim_time, s), ``steps`` (the
    control step each falls in), ``payloads`` (each frame's bytes), ``keyframes`` (a
    video's samples that decode alone; every image does)."""
    camera: str
    video: bool
    times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    steps: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    payloads: list[bytes] = field(default_factory=list)
    keyframes: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))

    def __len__(self) -> int:
        return len(self.payloads)

    def decoded(self, indices) -> dict[int, np.ndarray]:
        """The frames at ``indices`` (positions in time order) as RGB arrays. A video is
        decoded from the keyframe at or before the first of them (its frames depend on
        those before them back to it)."""
        wanted = sorted(set(int(i) for i in indices))
        if not wanted:
            return {}
        if not self.video:
            return {i: decode_jpeg(self.payloads[i], self.camera) for i in wanted}
        start = int(np.flatnonzero(self.keyframes[:wanted[0] + 1])[-1]) \
            if self.keyframes[:wanted[0] + 1].any() else 0
        decoder, frames, keep = SampleDecoder(), {}, set(wanted)
        for i in range(start, wanted[-1] + 1):
            rgb = decoder.decode(self.payloads[i])
            if i in keep:
                if rgb is None:
                    raise InputFileError(f"camera {self.camera}: its video frame at "
                                         f"{self.times[i]:.3f} s does not decode")
                frames[i] = rgb
        return frames


def decode_jpeg(payload: bytes, camera: str) -> np.ndarray:
    import cv2
    bgr = cv2.imdecode(np.frombuffer(payload, np.uint8), cv2.IMREAD_COLOR)
    if bgr is None:
        raise InputFileError(f"camera {camera}: an image that does not decode")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def read_camera_frames(path: str | Path, recording_id: str | None = None) -> dict[str, CameraFrames]:
    """Every camera's frames in the recording (the one named ``recording_id`` in a file
    that holds several), by camera name; cameras without frames are left out."""
    import rerun.chunk as rrc
    path = Path(path)
    refuse_what_is_not_a_file(path)
    parts: dict[str, list] = {}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            reader = rrc.RrdReader(path)
            stores = reader.recordings()
            store = next((s for s in stores if s.recording_id == recording_id), None) \
                if recording_id is not None else (stores[0] if stores else None)
            if store is None:
                return {}
            for chunk in reader.stream(store=store):
                entity = chunk.entity_path.strip("/").split("/")
                if len(entity) != 3 or entity[0] != "cameras" or entity[2] not in ("video",
                                                                                    "image"):
                    continue
                batch = chunk.to_record_batch()
                column = VIDEO_SAMPLE if entity[2] == "video" else IMAGE_BLOB
                if column not in batch.schema.names or "sim_time" not in batch.schema.names:
                    continue                # a stream's static codec
                parts.setdefault(entity[1], []).append((entity[2] == "video", batch, column))
    except Exception as exc:  # noqa: BLE001 - the reader's errors are not typed
        raise InputFileError(f"{path}: not a readable recording ({first_line(exc)})") from None
    return {camera: _gathered(camera, batches) for camera, batches in parts.items()}


def _gathered(camera: str, batches: list) -> CameraFrames:
    """One camera's rows from its chunks, in time order."""
    video = batches[0][0]
    times, steps, payloads, keys = [], [], [], []
    for _, batch, column in batches:
        blobs = batch.column(column)
        valid = np.asarray(blobs.is_valid())
        t = batch.column("sim_time").cast("int64").to_numpy(zero_copy_only=False)[valid]
        times.append(t / 1e9)
        steps.append(batch.column("step").to_numpy(zero_copy_only=False)[valid]
                     if "step" in batch.schema.names else np.full(len(t), -1))
        payloads += _blobs(blobs.filter(blobs.is_valid()))
        if video and KEYFRAME in batch.schema.names:
            flags = batch.column(KEYFRAME).filter(blobs.is_valid()).to_pylist()
            keys.append(np.array([bool(f and f[0]) for f in flags]))
        else:
            keys.append(np.full(len(t), not video))
    times, steps, keys = np.concatenate(times), np.concatenate(steps), np.concatenate(keys)
    order = np.argsort(times, kind="stable")
    return CameraFrames(camera=camera, video=video, times=times[order],
                        steps=steps[order].astype(int), payloads=[payloads[i] for i in order],
                        keyframes=keys[order])


def _blobs(column) -> list[bytes]:
    """The bytes of each row of a list<list<uint8>> column (one blob a row)."""
    inner = column.flatten()
    values = inner.values.to_numpy(zero_copy_only=False)
    offsets = inner.offsets.to_numpy()
    return [values[a:b].tobytes() for a, b in zip(offsets[:-1], offsets[1:])]
