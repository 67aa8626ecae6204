"""The head's motion at the physics rate, as the scene's sensors measured it: each eye's
line of sight in space, and the robot's joint angles, every physics step.

A recording samples the joints at 30 Hz, too coarse for a 30 ms saccade; a body
with a ``GazeTrace`` attached (``PhysicalBody.attach_trace``) hands it the sensor
rows it measures eye contact from, every control step, and the trace keeps what an
analysis of the gaze shifts needs (hri_sim.physics.gaze_shifts): the times, the eye
cameras' forward axes (a camera looks along its -z) and the neck, eye and lid angles
(mjcf/scene.xml's ``*_q`` joint sensors).
"""

from __future__ import annotations

import numpy as np

from hri_sim.infra.errors import InputFileError
from hri_sim.physics.world import JOINT_SENSORS



class GazeTrace:
    """Times, gaze directions and joint angles, appended a control step at a time."""

    def __init__(self, world):
        slices = world.sensor_slices()
        missing = [f"{j}_q" for j in JOINT_SENSORS if f"{j}_q" not in slices]
        if missing:
            raise InputFileError(f"MJCF scene {world.scene_path}: a motion trace needs the "
                                 f"joint sensors {', '.join(missing)} (see mjcf/scene.xml)")
        self._gaze = [slices["left_eye_zaxis"], slices["right_eye_zaxis"]]
        self._joints = np.array([slices[f"{j}_q"].start for j in JOINT_SENSORS])
        self.physics_dt = world.physics_dt
        self._times: list[np.ndarray] = []
        self._directions: list[np.ndarray] = []
        self._angles: list[np.ndarray] = []

    def add(self, times: np.ndarray, rows: np.ndarray) -> None:
        """One control step: its physics steps' times and sensor rows."""
        self._times.append(np.array(times, dtype=float))
        self._directions.append(np.stack([-rows[:, s] for s in self._gaze], axis=1))
        self._angles.append(rows[:, self._joints].copy())

    def arrays(self) -> dict[str, np.ndarray]:
        """``t`` (n,), ``gaze`` (n, 2, 3) unit lines of sight of the left and right eye
        in the world, and ``joints`` (n, 8) in JOINT_SENSORS order (rad)."""
        if not self._times:
            return {"t": np.zeros(0), "gaze": np.zeros((0, 2, 3)), "joints": np.zeros((0, 8))}
        return {"t": np.concatenate(self._times), "gaze": np.concatenate(self._directions),
                "joints": np.concatenate(self._angles)}
