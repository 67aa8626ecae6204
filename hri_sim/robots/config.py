"""A robot session's configuration: a simulated session's (goal, policy, seed, the
synthetic person, the eye-contact tolerance) and the robot's own settings.

``RobotSessionConfig`` is a ``SessionConfig``, so the session's loop, statistics and
recording take it as they take a simulated one. What only acts on hri-sim's MuJoCo
head (its scene, physics rate, lids, PD, mannequin) is recorded as null; the
eye-contact tolerance acts, on the pose read back from the robot. Its perception is
the robot's (hri_sim.robots.perception): the session's own is ground truth, passed on
from the synthetic person or from the real person's perceiver.
"""

from __future__ import annotations

import math
from dataclasses import MISSING, dataclass, fields

from controllers.errors import InvalidInput
from hri_sim.robots.body import SAMPLES_PER_STEP
from hri_sim.robots.perception import PerceptionSpec
from hri_sim.robots.reachy_mini import ROBOTS, check_url
from hri_sim.robots.safety import MAX_SPEED_DEG_S, head_angles
from hri_sim.session.config import FLAGS, PHYSICS_SETTINGS, SessionConfig

#: Where the person's face is by default, in the robot's frame (m): 0.6 m straight in
#: front of the head, at its height (a person seated across a desk from a Reachy
#: Mini); every look-away point (22.5-33.75 deg off the face) is then within the head's
#: limits.
DEFAULT_PERSON = (0.6, 0.0, 0.0)
#: A camera's vertical field of view by default (deg): a common webcam's.
DEFAULT_CAMERA_FOV_DEG = 45.0
#: What a robot session's summary says of the robot, after the session's own fields.
ROBOT_FIELDS = ("robot", "url", "person_position", "camera_fov_deg", "samples_per_step",
                "max_speed_deg_s")
#: The head settings of hri-sim's own body that act on a robot: the tolerance alone.
ROBOT_IDLE = tuple(s for s in PHYSICS_SETTINGS if s != "eye_contact_tolerance_deg")


@dataclass(frozen=True)
class RobotSessionConfig(SessionConfig):
    """Everything that defines a robot session (the robot's answers aside)."""

    robot: str = "reachy-mini"
    url: str = "http://127.0.0.1:8000"
    robot_perception: str = "synthetic"     # hri_sim.robots.perception.PerceptionSpec
    person_position: tuple[float, float, float] = DEFAULT_PERSON
    camera_fov_deg: float = DEFAULT_CAMERA_FOV_DEG
    samples_per_step: int = SAMPLES_PER_STEP
    max_speed_deg_s: float = MAX_SPEED_DEG_S

    def __post_init__(self) -> None:
        if self.perception != "truth" or self.kinematic:
            raise InvalidInput("a robot session's perception is robot_perception, its body the robot")
        PerceptionSpec.parse(self.robot_perception)         # before idle() reads it
        super().__post_init__()
        if self.robot not in ROBOTS:
            raise InvalidInput(f"robot: expected one of {', '.join(ROBOTS)}, got {self.robot!r}")
        object.__setattr__(self, "url", check_url(self.url))
        PerceptionSpec.parse(self.robot_perception)
        p = self.person_position
        if len(p) != 3 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in p):
            raise InvalidInput(f"person position: expected X,Y,Z in metres, got {p!r}")
        if p[0] <= 0:
            raise InvalidInput(f"person position: the face must be in front of the robot "
                               f"(x > 0), got x = {p[0]:g}")
        ROBOTS[self.robot].limits.check(*head_angles(p), what=f"person position {_text(p)}")
        if not (math.isfinite(self.max_speed_deg_s) and self.max_speed_deg_s > 0):
            raise InvalidInput(f"max speed: expected a positive number of deg/s, got "
                               f"{self.max_speed_deg_s!r}")
        if not 1 <= self.samples_per_step <= 30:
            raise InvalidInput(f"samples per step: expected 1..30, got {self.samples_per_step!r}")

    def refuse_idle(self) -> None:
        """Refuse, in one line, a setting that differs from its default and cannot act on
        this robot session (``idle``)."""
        for f in fields(self):
            why = self.idle().get(f.name)
            default = f.default if f.default is not MISSING else f.default_factory()
            if why is not None and getattr(self, f.name) != default:
                flag = FLAGS.get(f.name, "--" + f.name.replace("_", "-"))
                raise InvalidInput(f"{f.name}{f' ({flag})' if flag else ''}: {why}")

    @property
    def spec(self) -> PerceptionSpec:
        return PerceptionSpec.parse(self.robot_perception)

    def idle(self) -> dict[str, str]:
        """As a simulated session's, and hri-sim's own head's settings (but the
        tolerance) as idle; the camera's field of view acts only with a camera."""
        idle = super().idle()
        idle.update(dict.fromkeys(ROBOT_IDLE, "acts only on hri-sim's MuJoCo head (not on a robot)"))
        if self.spec.sees_frames:
            idle.pop("perception_size", None)
        else:
            idle["camera_fov_deg"] = "acts only with --perception camera or file:VIDEO"
        return idle

    def describe(self) -> dict:
        """SessionConfig.describe's, with the robot's perception as the perception and
        the person's position as text."""
        described = super().describe()
        described["perception"] = str(self.spec)
        described["person_position"] = _text(self.person_position)
        described.pop("robot_perception")
        return described


def _text(p) -> str:
    return ",".join(f"{float(v):g}" for v in p)
