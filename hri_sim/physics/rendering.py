"""Offscreen rendering of the scene's cameras (MuJoCo, EGL by default), JPEG-encoded.

``MUJOCO_GL`` must be chosen before MuJoCo is first imported; ``hri_sim`` sets it
to ``egl`` (Mesa's software EGL works on a machine with no screen) unless the user
has chosen already.
"""

from __future__ import annotations

import os

import cv2
import numpy as np

from controllers.errors import InvalidInput
from hri_sim.infra.errors import SetupError
from hri_sim.physics import gl

#: What a session records: what the robot sees, what the participant sees, and both.
CAMERAS = ("left_eye", "human_view", "scene")
JPEG_QUALITY = 80    # about 5-8 KiB a 320x240 frame; raw RGB would be 225 KiB


class CameraRenderer:
    """One offscreen context for a model; renders named cameras to JPEG bytes."""

    def __init__(self, model, width: int = 320, height: int = 240,
                 cameras: tuple[str, ...] = CAMERAS):
        import mujoco
        if width <= 0 or height <= 0:
            raise InvalidInput(f"frame size: expected positive width and height, got {width}x{height}")
        # The offscreen buffer is part of the model (the MJCF's <global offwidth ...>):
        # make it the frame's size, no larger (a 640x480 buffer for 320x240 frames
        # costs the rasteriser for pixels never read; the frames are the same).
        model.vis.global_.offwidth = width
        model.vis.global_.offheight = height
        for name in cameras:
            if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name) < 0:
                raise InvalidInput(f"camera {name!r}: not in the scene")
        gl.check_not_forked()
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width)
            gl.note_context()
        except Exception as exc:  # noqa: BLE001 - GL errors come in many types
            backend = os.environ.get("MUJOCO_GL", "(unset)")
            raise SetupError(f"offscreen rendering: cannot create a GL context with "
                            f"MUJOCO_GL={backend} (set MUJOCO_GL=egl before MuJoCo is imported, "
                            f"or use --no-render): {str(exc).splitlines()[0] if str(exc) else exc}") from None
        self.cameras = cameras
        self.width, self.height = width, height
        self._warm_up(model)

    def _warm_up(self, model) -> None:
        """Render each camera once, at the model's reference pose, and throw it away.
        A fresh context's first frame can differ from the same scene rendered later:
        measured, one pixel of the left eye off by 1 in the first frame a second render
        worker drew, so that its GOP's H.264 samples differed (decoded ~60 dB from the
        session's own process's). After one render every context draws alike, so the
        frames, and the samples, are the same whichever process renders them."""
        import mujoco
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        mujoco.mj_camlight(model, data)
        for name in self.cameras:
            self.render(data, name)

    def render(self, data, camera: str) -> np.ndarray:
        """An RGB frame (height, width, 3) of the camera."""
        self._renderer.update_scene(data, camera=camera)
        return self._renderer.render()

    def jpeg(self, data, camera: str, quality: int = JPEG_QUALITY) -> bytes:
        return encode_jpeg(self.render(data, camera), quality, f"camera {camera}")

    def close(self) -> None:
        self._renderer.close()


def encode_jpeg(rgb: np.ndarray, quality: int = JPEG_QUALITY, what: str = "a frame") -> bytes:
    """An RGB frame as JPEG bytes. OpenCV encodes BGR: the channels are swapped by
    cvtColor, not by a reversed view (which OpenCV would first copy element by element:
    0.6 ms against 0.2 ms a 320x240 frame); the bytes are the same."""
    ok, buffer = cv2.imencode(".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR),
                              [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise RuntimeError(f"JPEG encoding failed for {what}")
    return buffer.tobytes()
