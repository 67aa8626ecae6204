"""Who tells the robot the person's gaze (``hri-sim robot --perception``).

- ``synthetic``: a synthetic participant (the session's configured model, from the
  participant registry) stands in for the person, for dry runs without anyone in
  front of the robot, and for the tests; its true gaze is what the robot is told.
- ``wizard``: the paper's wizard, a person at this terminal pressing the space bar
  while the participant looks at the robot (hri_sim.perception.keyboard).
- ``camera`` or ``camera:N``: camera device N (default 0), seen by the camera
  perceiver (hri_sim.perception.camera), which decides from frames alone.
- ``file:VIDEO``: the same perceiver on a video file's frames, at the session's pace.

With a real person (all but ``synthetic``) the truth is not known: the person's gaze
is what was perceived, and the summary's perception accuracy is null. With a camera
the robot looks at the face where the camera sees it (``FaceFromCamera``), at the
configured position until it first does.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from controllers.errors import InvalidInput
from hri_sim.perception.camera.video import VideoEnded
from hri_sim.session.loop import SessionEnded
from hri_sim.session.statistics import perception_accuracy

#: The robot's perceptions, each with its one phrase for --help.
ROBOT_PERCEPTIONS = {
    "synthetic": "a synthetic participant stands in for the person (dry runs, tests)",
    "wizard": "a person at this terminal presses the space bar while the person looks",
    "camera": "camera device 0 (camera:N for device N), seen by the camera perceiver",
    "file": "file:VIDEO: the camera perceiver on a video file's frames",
}


@dataclass(frozen=True)
class PerceptionSpec:
    """A parsed --perception: its kind (a ROBOT_PERCEPTIONS name) and, for a camera or
    a file, its device or path."""

    kind: str
    source: str | int | None = None

    @classmethod
    def parse(cls, text: str) -> "PerceptionSpec":
        kind, _, rest = str(text).partition(":")
        if kind in ("synthetic", "wizard") and not rest:
            return cls(kind)
        if kind == "camera":
            if not rest:
                return cls(kind, 0)
            if rest.isdigit():
                return cls(kind, int(rest))
            raise InvalidInput(f"--perception camera:N: expected a device number, got {rest!r}")
        if kind == "file" and rest:
            return cls(kind, rest)
        raise InvalidInput(f"--perception: expected synthetic, wizard, camera[:N] or file:VIDEO, "
                           f"got {text!r}")

    @property
    def real(self) -> bool:
        """A real person: the truth is what is perceived."""
        return self.kind != "synthetic"

    @property
    def sees_frames(self) -> bool:
        return self.kind in ("camera", "file")

    def __str__(self) -> str:
        return self.kind if self.source is None or self.source == 0 and self.kind == "camera" \
            else f"{self.kind}:{self.source}"


class RealPerson:
    """A real person, as a session's participant and its perceiver at once: their gaze
    for a step is what ``perceiver`` reports (``step``), and the session's perceiver
    passes it on (``observe``); the frames, counts and series are the perceiver's.
    A video that ends, ends the session."""

    def __init__(self, perceiver):
        self.perceiver = perceiver
        self.name = perceiver.name
        self.keep_frames = perceiver.keep_frames
        self.k = 0

    @property
    def frames_kept(self):
        return self.perceiver.frames_kept

    def step(self, robot_looked: int = 0) -> int:
        try:
            gaze = self.perceiver.observe(0, self.k)
        except VideoEnded as end:
            raise SessionEnded(str(end)) from None
        self.k += 1
        return int(gaze)

    def observe(self, true_gaze: int, step: int) -> int:
        return true_gaze

    def close(self) -> None:
        self.perceiver.close()

    def stats(self) -> dict:
        """The perceiver's counts; the perception's accuracy null: there is no truth to
        score it against."""
        unscored = dict.fromkeys(perception_accuracy(np.zeros(0), np.zeros(0)))
        return {**unscored, **self.perceiver.stats()}

    def series(self) -> dict[str, np.ndarray]:
        return self.perceiver.series()


#: The OpenCV camera frame (x right, y down, z forward) in the robot's (x forward, y
#: left, z up): a camera at the robot's origin, looking along its forward axis.
OPENCV_TO_ROBOT = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


class FaceFromCamera:
    """The face's position in the robot's frame, where the camera perceiver last saw
    it (the camera fixed at the robot's origin, looking ahead); ``fallback`` before it
    has seen one, or while what it sees is outside ``limits`` (a misdetection)."""

    def __init__(self, perceiver, fallback: np.ndarray, limits):
        self.perceiver, self.position = perceiver, np.asarray(fallback, dtype=float)
        self.limits = limits
        self.seen = 0

    def __call__(self) -> np.ndarray:
        from hri_sim.robots.safety import head_angles
        last = self.perceiver.last
        if last is not None and last.pose is not None:
            position = OPENCV_TO_ROBOT @ np.asarray(last.pose.position, dtype=float)
            yaw, pitch = head_angles(position)
            if position[0] > 0 and not self.limits.clamp(yaw, pitch)[2]:
                self.position = position
                self.seen += 1
        return self.position


def build_perception(spec: PerceptionSpec, *, dt: float, width: int, fovy_deg: float,
                     keep_frames: bool, person: np.ndarray, limits):
    """(the session's person and perceiver, or None for the configured ones; the face
    position source) for a --perception."""
    person = np.asarray(person, dtype=float)
    if spec.kind == "synthetic":
        return None, (lambda: person)
    if spec.kind == "wizard":
        from hri_sim.perception.keyboard import KeyWizard
        wizard = KeyWizard(sys.stdin.fileno())
        wizard.start()
        return RealPerson(wizard), (lambda: person)
    from hri_sim.perception.camera.perceiver import CameraPerceiver
    from hri_sim.perception.camera.video import VideoFrames
    frames = VideoFrames(spec.source, width, dt, fovy_deg)
    try:
        perceiver = CameraPerceiver(frames, frames.calibration, keep_frames=keep_frames)
    except BaseException:
        frames.close()
        raise
    return RealPerson(perceiver), FaceFromCamera(perceiver, person, limits)
