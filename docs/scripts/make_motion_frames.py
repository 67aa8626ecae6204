"""Make docs/images/motion-frames.png: one look-away of the step and of the human motion,
frame by frame at 30 fps, from real recordings.

    hri-sim session --seconds 20 --seed 2 --fps 30 --motion step --out logs/motion-step
    hri-sim session --seconds 20 --seed 2 --fps 30 --motion human --out logs/motion-human
    python docs/scripts/make_motion_frames.py logs/motion-step/session.rrd \
        logs/motion-human/session.rrd docs/images/motion-frames.png

From each recording alone: the first control step at which the robot looks away
(robot/gaze_commanded falls to 0), and the robot's left-eye view from that step's
start on, every frame for ``FRAMES`` frames (a row per motion, each frame labelled with
its time from the step's start).
"""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np
import rerun.chunk as rrc

sys.path.insert(0, str(Path(__file__).parent))
from make_frames import decode, frames_by_step, label  # noqa: E402

CAMERA = "left_eye"  # the robot's left eye: its view sweeps with the gaze
FRAMES = 8          # 0 to 233 ms: the saccade, the head's turn and the blink
CONTROL_DT_NS = 1e9 / 3


def by_step(path: Path, entity: str) -> np.ndarray:
    """A signal by control step (its chunks on the sim_time timeline; the series' static
    style chunk has none)."""
    times, values = [], []
    for chunk in rrc.RrdReader(path).stream():
        batch = chunk.to_record_batch()
        if chunk.entity_path.strip("/") == entity and "sim_time" in batch.schema.names:
            times += batch.column("sim_time").cast("int64").to_pylist()
            values += [v[0] for v in batch.column("Scalars:scalars").to_pylist()]
    return np.asarray(values)[np.argsort(times)]


def row(path: Path, name: str) -> np.ndarray:
    frames = frames_by_step(path)[CAMERA]
    commanded = by_step(path, "robot/gaze_commanded")
    step = next(k for k in range(1, commanded.size) if commanded[k] == 0 and commanded[k - 1] == 1)
    start = step * CONTROL_DT_NS
    after = [f for f in frames if f[1] >= start - 1e6][:FRAMES]
    tiles = []
    for s, t, blob in after:
        image = cv2.resize(decode(blob), None, fx=0.6, fy=0.6, interpolation=cv2.INTER_AREA)
        tiles.append(label(image, f"{name} +{max(t - start, 0) / 1e6:.0f} ms"))
    return np.hstack(tiles)


def main(step_rrd: str, human_rrd: str, out: str) -> None:
    grid = np.vstack([row(Path(step_rrd), "step"), row(Path(human_rrd), "human")])
    cv2.imwrite(out, grid, [cv2.IMWRITE_PNG_COMPRESSION, 9])


if __name__ == "__main__":
    if len(sys.argv) != 4 or not all(Path(p).is_file() for p in sys.argv[1:3]):
        print("usage: python docs/scripts/make_motion_frames.py STEP.rrd HUMAN.rrd OUT.png",
              file=sys.stderr)
        sys.exit(2)
    main(*sys.argv[1:4])
