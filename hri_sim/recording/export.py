"""A session recording's camera frames as a clip and a contact sheet (``hri-sim export``):
one camera or the three side by side, from image and video recordings alike, with an
optional overlay of the time, the robot's decision, the person's gaze and the
interaction's state; the clip an MP4 (H.264, yuv420p, ``faststart``: it plays in a
browser and in a slide deck), the sheet a PNG of evenly spaced frames. Each file is
written under a temporary name and renamed when whole."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import numpy as np

from controllers.errors import InvalidInput
from hri_sim.infra.atomic import atomic_path
from hri_sim.infra.errors import InputFileError, OutputError
from hri_sim.physics.rendering import CAMERAS
from hri_sim.recording.frames import CameraFrames, read_camera_frames
from hri_sim.recording.reader import RecordingContents, check_complete, read_recording
from hri_sim.recording.recorder import APPLICATION_ID

#: The clip's rate at most: faster playback keeps this rate and shows every k-th frame.
MAX_CLIP_FPS = 30.0
#: The clip's quality: x264's CRF 18 (about visually lossless), at its medium preset (a
#: clip is made once and watched many times).
CLIP_CRF, CLIP_PRESET = 18, "medium"
#: The overlay's band under the frames, and its text (OpenCV's Hershey simplex).
BAND_HEIGHT, FONT_SCALE, LINE = 44, 0.45, 18
WHITE, GREY, BLACK = (255, 255, 255), (170, 170, 170), (0, 0, 0)
#: The contact sheet: the margin around each cell and under it (for its time), white.
SHEET_MARGIN, SHEET_LABEL = 8, 22


@dataclass(frozen=True)
class Clip:
    """What ``export`` makes from a recording: the frames of ``cameras`` (side by side)
    from ``start`` to ``end`` (simulated s) at ``speed`` times real time."""
    cameras: tuple[str, ...]
    overlay: bool = False
    start: float | None = None
    end: float | None = None
    speed: float = 1.0


@dataclass
class Source:
    """A session recording's frames and the signals the overlay reads."""
    contents: RecordingContents
    frames: dict[str, CameraFrames]

    def signal_at(self, path: str, step: int) -> float | None:
        """A per-step signal's value at control step ``step`` (None where not recorded)."""
        if path not in self.contents.series:
            return None
        steps, values = self.contents.steps_and_values(path)
        at = np.searchsorted(steps, step, side="right") - 1
        return float(values[at]) if at >= 0 else None


def open_source(path: str | Path, recording_id: str | None = None) -> Source:
    """A finished hri-sim session recording and its camera frames; an InputFileError for
    one that is not, or that holds no frames."""
    contents = read_recording(path, require_complete=False, recording_id=recording_id)
    if contents.application_id != APPLICATION_ID:
        raise InputFileError(f"{contents.path}: not an hri-sim session recording (application "
                             f"id {contents.application_id!r})")
    check_complete(contents)
    frames = read_camera_frames(path, contents.recording_id)
    if not frames:
        raise InputFileError(f"{contents.path}: holds no camera frames (recorded with "
                             f"--no-render or --kinematic): nothing to export")
    return Source(contents, frames)


def frame_times(source: Source, clip: Clip) -> tuple[CameraFrames, np.ndarray]:
    """The first camera's frames and the positions of those from clip.start to clip.end;
    an InvalidInput for a camera the recording lacks or a range it does not reach."""
    missing = [c for c in clip.cameras if c not in source.frames]
    if missing:
        raise InputFileError(f"{source.contents.path}: holds no frames of camera "
                             f"{', '.join(missing)} (it holds {', '.join(sorted(source.frames))})")
    lead = source.frames[clip.cameras[0]]
    first, last = float(lead.times[0]), float(lead.times[-1])
    start = first if clip.start is None else clip.start
    end = last if clip.end is None else min(clip.end, last)
    if start > last:
        raise InvalidInput(f"--from {start:g}: past the recording's end (its last frame is at "
                           f"{last:g} s)")
    if clip.end is not None and clip.end < first:
        raise InvalidInput(f"--to {clip.end:g}: before the recording's first frame "
                           f"({first:g} s)")
    if end < start:
        raise InvalidInput(f"--to {clip.end:g}: before --from {start:g}")
    eps = 1e-9
    chosen = np.flatnonzero((lead.times >= start - eps) & (lead.times <= end + eps))
    if len(chosen) == 0:                        # a range between two frames
        chosen = np.array([int(np.searchsorted(lead.times, start))]).clip(0, len(lead) - 1)
    return lead, chosen


def clip_schedule(lead: CameraFrames, chosen: np.ndarray, speed: float) -> tuple[Fraction, list[int]]:
    """The clip's frame rate and, for each of its frames, which recorded frame it shows:
    the recording's rate times ``speed``, capped at MAX_CLIP_FPS (then frames are
    skipped by time, so the clip still plays ``speed`` times real time)."""
    times = lead.times[chosen]
    recorded_fps = 1.0 / float(np.median(np.diff(lead.times))) if len(lead) > 1 else 1.0
    rate = min(recorded_fps * speed, MAX_CLIP_FPS)
    rate = Fraction(rate).limit_denominator(1001)
    duration = (times[-1] - times[0]) / speed + 1.0 / float(rate) if len(times) > 1 else \
        1.0 / float(rate)
    count = max(1, int(round(duration * float(rate))))
    shown = []
    for j in range(count):
        t = times[0] + j * speed / float(rate)
        shown.append(int(chosen[max(0, np.searchsorted(times, t + 1e-9, side="right") - 1)]))
    return rate, shown


def compose(source: Source, clip: Clip, decoded: dict[str, dict[int, np.ndarray]],
            index: int) -> np.ndarray:
    """The picture of recorded frame ``index``: the cameras side by side (each padded to
    even sides), with the overlay's band under them if asked."""
    panels = [decoded[camera][index] for camera in clip.cameras]
    height = max(p.shape[0] for p in panels)
    panels = [np.pad(p, ((0, height - p.shape[0]), (0, 0), (0, 0))) for p in panels]
    picture = np.concatenate(panels, axis=1)
    if clip.overlay:
        picture = _with_overlay(source, clip, picture, panels, index)
    return _even(picture)


def _even(picture: np.ndarray) -> np.ndarray:
    """Padded to an even width and height (H.264's 4:2:0 needs both)."""
    h, w = picture.shape[:2]
    return np.pad(picture, ((0, h % 2), (0, w % 2), (0, 0))) if h % 2 or w % 2 else picture


def overlay_lines(source: Source, lead: CameraFrames, index: int) -> list[str]:
    """The overlay's two lines at recorded frame ``index``: the time and the robot's
    decision; the person's gaze and the interaction's state, at that frame's control
    step."""
    step, t = int(lead.steps[index]), float(lead.times[index])
    robot = source.signal_at("robot/gaze_commanded", step)
    person = source.signal_at("human/gaze", step)
    connection = source.signal_at("interaction/connection", step)
    awkwardness = source.signal_at("interaction/awkwardness", step)
    looks = {None: "-", 1.0: "looks at the person", 0.0: "looks away"}
    gaze = {None: "-", 1.0: "looks at the robot", 0.0: "looks away"}
    state = ("-" if connection is None else
             f"connection {connection:.1f}   awkwardness {awkwardness:.1f}")
    return [f"t = {t:6.1f} s   robot: {looks.get(robot, f'{robot:g}')}",
            f"person: {gaze.get(person, f'{person:g}')}   {state}"]


def _with_overlay(source: Source, clip: Clip, picture: np.ndarray, panels, index: int) -> np.ndarray:
    import cv2
    lead = source.frames[clip.cameras[0]]
    band = np.zeros((BAND_HEIGHT, picture.shape[1], 3), np.uint8)
    for row, text in enumerate(overlay_lines(source, lead, index)):
        cv2.putText(band, text, (8, 16 + row * LINE), cv2.FONT_HERSHEY_SIMPLEX, FONT_SCALE,
                    WHITE, 1, cv2.LINE_AA)
    picture = picture.copy()
    x = 0
    for camera, panel in zip(clip.cameras, panels):     # each panel's camera, top left
        _label(picture, camera, (x + 6, 16))
        x += panel.shape[1]
    return np.concatenate([picture, band], axis=0)


def _label(picture: np.ndarray, text: str, origin: tuple[int, int]) -> None:
    """Text on a picture, legible on any background (dark outline under light text)."""
    import cv2
    for colour, thickness in ((BLACK, 3), (WHITE, 1)):
        cv2.putText(picture, text, origin, cv2.FONT_HERSHEY_SIMPLEX, FONT_SCALE, colour,
                    thickness, cv2.LINE_AA)


def check_output(path: Path, suffix: str, flag: str) -> Path:
    """An output file's name and folder, before any work: the suffix its format needs,
    a folder that exists and can be written, and not a folder itself."""
    path = Path(path)
    if path.suffix.lower() != suffix:
        raise OutputError(f"{flag} {path}: expected a {suffix} file name")
    if path.is_dir():
        raise OutputError(f"{flag} {path}: a folder; give a file name")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise OutputError(f"{flag} {path}: the folder {folder} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{flag} {path}: the folder {folder} is not writable")
    return path


def write_clip(source: Source, clip: Clip, target: Path) -> dict:
    """The clip as an MP4 at ``target`` (written whole or not at all); what it holds."""
    import av
    lead, chosen = frame_times(source, clip)
    rate, shown = clip_schedule(lead, chosen, clip.speed)
    decoded = {camera: source.frames[camera].decoded(sorted(set(shown)))
               for camera in clip.cameras}
    first = compose(source, clip, decoded, shown[0])
    height, width = first.shape[:2]
    with atomic_path(target) as tmp:
        container = av.open(str(tmp), mode="w", format="mp4",
                            options={"movflags": "+faststart"})
        try:
            stream = container.add_stream("libx264", rate=rate)
            stream.width, stream.height, stream.pix_fmt = width, height, "yuv420p"
            stream.codec_context.colorspace = 6         # BT.601, as the frames are converted
            stream.codec_context.color_range = 1
            stream.options = {"crf": str(CLIP_CRF), "preset": CLIP_PRESET}
            for index in shown:
                frame = av.VideoFrame.from_ndarray(compose(source, clip, decoded, index),
                                                   format="rgb24")
                for packet in stream.encode(frame):
                    container.mux(packet)
            for packet in stream.encode(None):
                container.mux(packet)
        finally:
            container.close()
    return {"file": str(target), "frames": len(shown), "fps": float(rate),
            "width": width, "height": height, "seconds": len(shown) / float(rate),
            "from_s": float(lead.times[chosen[0]]), "to_s": float(lead.times[chosen[-1]])}


def write_sheet(source: Source, clip: Clip, target: Path, count: int,
                columns: int | None = None) -> dict:
    """A contact sheet of ``count`` evenly spaced frames from clip.start to clip.end, as
    a PNG at ``target`` (written whole or not at all), each frame's time under it; what it
    holds. columns: frames a row (default: 4 of one camera, 1 of several side by side)."""
    import cv2
    lead, chosen = frame_times(source, clip)
    picks = [int(chosen[round(k)]) for k in np.linspace(0, len(chosen) - 1, min(count, len(chosen)))]
    decoded = {camera: source.frames[camera].decoded(picks) for camera in clip.cameras}
    cells = [compose(source, clip, decoded, i) for i in picks]
    columns = columns or (4 if len(clip.cameras) == 1 else 1)
    columns = min(columns, len(cells))
    cell_h, cell_w = max(c.shape[0] for c in cells), max(c.shape[1] for c in cells)
    rows = math.ceil(len(cells) / columns)
    step_w, step_h = cell_w + SHEET_MARGIN, cell_h + SHEET_LABEL + SHEET_MARGIN
    sheet = np.full((SHEET_MARGIN + rows * step_h, SHEET_MARGIN + columns * step_w, 3), 255,
                    np.uint8)
    for k, (cell, index) in enumerate(zip(cells, picks)):
        y, x = SHEET_MARGIN + (k // columns) * step_h, SHEET_MARGIN + (k % columns) * step_w
        sheet[y:y + cell.shape[0], x:x + cell.shape[1]] = cell
        cv2.putText(sheet, f"t = {lead.times[index]:.1f} s", (x, y + cell_h + 16),
                    cv2.FONT_HERSHEY_SIMPLEX, FONT_SCALE, BLACK, 1, cv2.LINE_AA)
    ok, png = cv2.imencode(".png", cv2.cvtColor(sheet, cv2.COLOR_RGB2BGR))
    if not ok:
        raise RuntimeError("PNG encoding failed for the contact sheet")
    with atomic_path(target) as tmp:
        tmp.write_bytes(png.tobytes())
    return {"file": str(target), "frames": len(picks), "width": int(sheet.shape[1]),
            "height": int(sheet.shape[0]),
            "times_s": [round(float(lead.times[i]), 6) for i in picks]}


def cameras_of(choice: str) -> tuple[str, ...]:
    """--camera's cameras: one by name, or ``all`` of them in the recording's order."""
    return CAMERAS if choice == "all" else (choice,)
