"""Frames from outside the simulator for the camera perceiver: a video file, or a
camera device (OpenCV's VideoCapture), with the calibration the perceiver needs.

A video file is read at the session's pace: the frame of control step k is the
video's frame at k * dt (frames between are skipped), so a 30 fps video recorded in
front of a robot is perceived as a live camera would have been, and the session ends
(``VideoEnded``) when the video does. A camera device gives its newest frame.
Frames are scaled to the perceiver's width, keeping their aspect ratio.

The calibration is what the perceiver knows of the camera: its vertical field of view
(given: a camera's data sheet, or the renderer's for a rendered video) and where the
robot's eyes are seen from it, here at the camera itself (a camera in the robot's
head, or beside its eyes).
"""

from __future__ import annotations

import math

import numpy as np

from hri_sim.infra.errors import InputFileError, SetupError
from hri_sim.perception.camera.camera import CameraCalibration, check_frame_size


class VideoEnded(Exception):
    """The video has no frame left for the step asked for."""


class VideoFrames:
    """Frames of ``source`` (a file path, or a device number), RGB, ``width`` wide.

    dt: the control step (s), for a file's frame times; fovy_deg: the camera's
    vertical field of view.
    """

    def __init__(self, source: str | int, width: int, dt: float, fovy_deg: float):
        import cv2
        if not (math.isfinite(fovy_deg) and 1.0 <= fovy_deg <= 170.0):
            raise InputFileError(f"camera field of view: expected 1..170 degrees, got {fovy_deg!r}")
        self.is_device = isinstance(source, int)
        self.source = source
        self._capture = cv2.VideoCapture(source)
        if not self._capture.isOpened():
            what = f"camera device {source}" if self.is_device else f"video {source}"
            raise (SetupError if self.is_device else InputFileError)(
                f"{what}: cannot be opened (not a video OpenCV reads)")
        self.fps = float(self._capture.get(cv2.CAP_PROP_FPS) or 0.0)
        if not self.is_device and not (math.isfinite(self.fps) and self.fps > 0):
            self._capture.release()
            raise InputFileError(f"video {source}: no frame rate")
        if self.is_device:
            self._capture.set(cv2.CAP_PROP_BUFFERSIZE, 1)
        ok, first = self._capture.read()
        if not ok or first is None:
            self._capture.release()
            raise InputFileError(f"video {source}: no frame could be read")
        h, w = first.shape[:2]
        self.size = (int(width), max(1, int(round(width * h / w))))
        check_frame_size(*self.size)
        self.calibration = CameraCalibration(width=self.size[0], height=self.size[1],
                                             fovy_deg=float(fovy_deg), robot_eyes=np.zeros(3))
        self.dt = float(dt)
        self._pending = first
        self._index = 0                 # the video frame _pending is
        self._calls = 0

    def __call__(self) -> np.ndarray:
        """The next step's frame, RGB uint8 (height, width, 3)."""
        import cv2
        frame = self._next()
        self._calls += 1
        rgb = cv2.cvtColor(frame, cv2.COLOR_BGR2RGB)
        if (rgb.shape[1], rgb.shape[0]) != self.size:
            rgb = cv2.resize(rgb, self.size, interpolation=cv2.INTER_AREA)
        return np.ascontiguousarray(rgb)

    def _next(self) -> np.ndarray:
        if self.is_device:
            if self._pending is not None:
                frame, self._pending = self._pending, None
                return frame
            ok, frame = self._capture.read()
            if not ok:
                raise VideoEnded(f"camera device {self.source}: no frame")
            return frame
        wanted = int(round(self._calls * self.dt * self.fps))
        while self._index < wanted or self._pending is None:
            ok, frame = self._capture.read()
            if not ok:
                raise VideoEnded(f"the video {self.source} ended at {self._index / self.fps:.1f} s")
            self._pending, self._index = frame, self._index + 1
        return self._pending

    def close(self) -> None:
        self._capture.release()
