"""The camera gaze perceiver: from a rendered frame alone, is the person looking?

Every control step it asks its frame source for a frame (the world as it is at the
start of the step, so the person as they were during the previous step), finds the
face and its landmarks, fits the head's pose, and reports 1 when the face points
at the robot's eyes. It is given nothing but frames and its camera's calibration;
when it sees no face, or only one cut off by the frame's edge, it keeps its last
answer and counts the step. A face whose landmark mesh has collapsed to a frontal
one while the detector sees it turned away is read as away
(hri_sim.perception.camera.plausibility).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from hri_sim.perception.camera.camera import CameraCalibration
from hri_sim.perception.camera.face import Face, FaceFinder, check_frame
from hri_sim.perception.camera.head_pose import LOOKING_THRESHOLD_DEG, HeadPose, ReferenceFace, estimate
from hri_sim.perception.camera.plausibility import collapsed_turn, cut_off


@dataclass(frozen=True)
class Sighting:
    """What the perceiver made of one frame."""

    frame: np.ndarray
    face: Face | None
    pose: HeadPose | None
    looking: int                    # the answer given (the last one when no face)
    ms: float                       # face finding and pose, this frame
    doubt: str = ""                 # why the face or its pose was not believed, if so


class CameraPerceiver:
    """``observe(true_gaze, step)`` ignores the truth: the answer comes from the frame."""

    name = "camera"

    def __init__(self, frames: Callable[[], np.ndarray], calibration: CameraCalibration,
                 finder: FaceFinder | None = None, reference: ReferenceFace | None = None,
                 threshold_deg: float = LOOKING_THRESHOLD_DEG, initial: int = 0,
                 keep_frames: bool = False):
        self.frames = frames
        self.calibration = calibration
        self.finder = finder or FaceFinder()
        self.reference = reference or ReferenceFace.load()
        self.threshold_deg = float(threshold_deg)
        self._matrix = calibration.matrix
        self._answer = int(initial)
        self.no_face_steps = 0
        self.frame_ms: list[float] = []
        self.last: Sighting | None = None
        self.keep_frames = keep_frames
        self.frames_kept: list[tuple[int, bytes]] = []   # (step, JPEG with the detection drawn)
        self.face_found: list[int] = []      # per frame: 1 when a face (and its pose) was found
        self.facing_deg: list[float] = []    # per frame: the facing angle to the robot's eyes (NaN: none)

    def see(self, frame: np.ndarray) -> Sighting:
        """Decide from one RGB frame (uint8, height x width x 3) of the calibrated size;
        any other frame is refused in one line (InvalidInput, face.check_frame) before
        anything is counted."""
        check_frame(frame, (self.calibration.width, self.calibration.height))
        t0 = time.perf_counter()
        last = self.last.face if self.last is not None else None
        face = self.finder.find(frame, near=None if last is None else last.box)
        pose, doubt = None, ""
        if face is not None and cut_off(face, frame.shape):
            doubt = "cut off"               # not seen; its box still guides the next look
        elif face is not None:
            pose = estimate(face, self.reference, self._matrix, self.calibration.robot_eyes)
        if pose is None:
            self.no_face_steps += 1
        elif collapsed_turn(face):
            doubt = "turned"
            self._answer = 0
        else:
            self._answer = int(pose.angle_deg <= self.threshold_deg)
        ms = (time.perf_counter() - t0) * 1e3
        self.frame_ms.append(ms)
        self.face_found.append(int(pose is not None))
        self.facing_deg.append(float("nan") if pose is None else pose.angle_deg)
        self.last = Sighting(frame=frame, face=face, pose=pose, looking=self._answer, ms=ms,
                             doubt=doubt)
        return self.last

    def observe(self, true_gaze: int, step: int) -> int:
        sighting = self.see(self.frames())
        if self.keep_frames:
            from hri_sim.physics.rendering import encode_jpeg
            from hri_sim.perception.camera.drawing import draw
            self.frames_kept.append((step, encode_jpeg(draw(sighting), what="the perception frame")))
        return sighting.looking

    def close(self) -> None:
        """Release the frame source (its offscreen context), when it has one."""
        close = getattr(self.frames, "close", None)
        if close is not None:
            close()

    def series(self) -> dict[str, np.ndarray]:
        """Per-frame signals for a recording (entity path under perception/)."""
        return {"perception/face_found": np.array(self.face_found, dtype=float),
                "perception/facing_deg": np.array(self.facing_deg, dtype=float)}

    def stats(self) -> dict:
        """The perceiver's own counts for a summary."""
        ms = np.asarray(self.frame_ms)
        return {"perception_no_face_steps": int(self.no_face_steps),
                "perception_frame_ms_median": float(np.median(ms)) if ms.size else 0.0}


def camera_perceiver(world, camera: str, width: int, height: int,
                     keep_frames: bool = False) -> CameraPerceiver:
    """A camera perceiver on a running world's ``camera`` ("eye" or "shoulder"): it
    receives the camera's frames and calibration, never the world."""
    from hri_sim.perception.camera.camera import WorldCamera, camera_name
    frames = WorldCamera(world, camera_name(camera), width, height)
    return CameraPerceiver(frames, frames.calibration, keep_frames=keep_frames)


def check_camera_perception(scene, camera: str, width: int, height: int) -> None:
    """Fail before any work when the models, the camera or the frame size are wrong."""
    from hri_sim.perception.camera.camera import calibrate, camera_name
    from hri_sim.perception.camera.face import FaceFinder
    from hri_sim.physics.world import load_model
    calibrate(load_model(scene), camera_name(camera), width, height)
    FaceFinder()
    ReferenceFace.load()


def build(config, rng=None, world=None, keep_frames: bool = False) -> CameraPerceiver:
    """The camera perceiver of a session's configuration, on its running world."""
    if world is None:
        from controllers.errors import InvalidInput
        raise InvalidInput("perception camera: needs the physics world's frames")
    return camera_perceiver(world, config.perception_camera, *config.perception_size,
                            keep_frames=keep_frames)


def check(config) -> None:
    """The camera's settings, before any work: a known camera, a frame the detector takes."""
    from hri_sim.perception.camera.camera import camera_name, check_frame_size
    camera_name(config.perception_camera)
    check_frame_size(*config.perception_size)


def check_resources(config) -> None:
    """The models, the scene's camera and the frame size of a session's configuration."""
    check_camera_perception(config.scene, config.perception_camera, *config.perception_size)
