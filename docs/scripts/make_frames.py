"""Make docs/images/frames.png, the front page's picture, from a real session recording.

    hri-sim session --seconds 30 --seed 2 --fps 30 --no-video --out logs/frames
    python docs/scripts/make_frames.py logs/frames/session.rrd docs/images/frames.png

It reads JPEG frames (record with --no-video). It picks, from the recording alone:
the robot's left-eye view in mutual gaze, while it looks away, and in the middle of
a blink (lids closed); the participant's view of the robot; and the scene camera.
"""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np
import rerun.chunk as rrc


def frames_by_step(path: Path) -> dict[str, list[tuple[int, int, bytes]]]:
    out: dict[str, list] = {}
    for chunk in rrc.RrdReader(path).stream():
        entity = chunk.entity_path.strip("/")
        if entity.startswith("cameras/"):
            batch = chunk.to_record_batch()
            steps = batch.column("step").to_pylist()
            times = batch.column("sim_time").cast("int64").to_pylist()
            blobs = batch.column("EncodedImage:blob").to_pylist()
            out.setdefault(entity.split("/")[1], []).extend(
                (s, t, bytes(b[0])) for s, t, b in zip(steps, times, blobs))
    return {k: sorted(v) for k, v in out.items()}


def series(path: Path, entity: str) -> tuple[np.ndarray, np.ndarray]:
    times, values = [], []
    for chunk in rrc.RrdReader(path).stream():
        if chunk.entity_path.strip("/") == entity:
            batch = chunk.to_record_batch()
            times += batch.column("sim_time").cast("int64").to_pylist()
            values += [v[0] for v in batch.column("Scalars:scalars").to_pylist()]
    order = np.argsort(times)
    return np.asarray(times)[order], np.asarray(values)[order]


def decode(blob: bytes) -> np.ndarray:
    return cv2.imdecode(np.frombuffer(blob, np.uint8), cv2.IMREAD_COLOR)


def label(image: np.ndarray, text: str) -> np.ndarray:
    image = image.copy()
    cv2.rectangle(image, (0, 0), (image.shape[1], 22), (255, 255, 255), -1)
    cv2.putText(image, text, (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (30, 30, 30), 1, cv2.LINE_AA)
    return image


def main(recording: str, out: str) -> None:
    path = Path(recording)
    frames = frames_by_step(path)
    _, contact = series(path, "robot/eye_contact")
    _, commanded = series(path, "robot/gaze_commanded")
    _, human_looks = series(path, "human/gaze")
    lid_t, lid_q = series(path, "robot/joints/left_upper_lid/q")
    eye = frames["left_eye"]
    # Mutual gaze, late in the step so that the person's head has turned.
    looking = next(f for f in eye if contact[f[0]] == 1.0 and human_looks[f[0]] == 1
                   and human_looks[f[0] - 1] == 1 and f[0] > 3)
    # Looking away: late in a step of a look-away run, once the eyes have arrived.
    away = next(f for f in eye if commanded[f[0]] == 0 and f[0] > 3
                and (f[1] / 1e9) % (1 / 3) > 0.25)
    closed_t = lid_t[np.argmax(np.abs(lid_q))]
    blink = min(eye, key=lambda f: abs(f[1] - closed_t))
    human = next(f for f in frames["human_view"] if f[0] == looking[0])
    scene = next(f for f in frames["scene"] if f[0] == looking[0])
    tiles = [label(decode(looking[2]), "robot's left eye: mutual gaze"),
             label(decode(away[2]), "robot's left eye: looking away"),
             label(decode(blink[2]), "robot's left eye: blinking"),
             label(decode(human[2]), "participant's view"),
             label(decode(scene[2]), "scene")]
    blank = np.full_like(tiles[0], 255)
    grid = np.vstack([np.hstack(tiles[:3]), np.hstack(tiles[3:] + [blank])])
    cv2.imwrite(out, grid, [cv2.IMWRITE_PNG_COMPRESSION, 9])


if __name__ == "__main__":
    if len(sys.argv) != 3 or not Path(sys.argv[1]).is_file():
        print("usage: python docs/scripts/make_frames.py RECORDING.rrd OUT.png "
              "(RECORDING.rrd: an existing session recording)", file=sys.stderr)
        sys.exit(2)
    main(*sys.argv[1:3])
