"""A session's configuration: every setting that defines it, checked once.

``SessionConfig`` is frozen: the same configuration and seed give the same session.
A setting acts only where it can (``idle_settings``): a kinematic session has no
body, the wizard's settings act only on the wizard, the camera's on the camera, the
MPC backend's on a policy that takes one; a non-default value where it cannot act is
refused (``refuse_idle_settings``), and ``describe()`` records it as None.

The person is a participant model (``participant``: hri_sim.participants.base
.PARTICIPANTS, or a user's ``package.module:factory``) with its parameters
(``participant_parameters``, completed from ``human``'s rates where not given:
hri_sim.participants.base.resolve_parameters); ``robot_gaze_input`` is the robot gaze
the interaction's plant takes, the decision or what the person saw of it (which, a
kinematic session having no body, is the decision: there it is refused).
"""

from __future__ import annotations

import math
from dataclasses import MISSING, dataclass, field, fields, replace

import numpy as np

from controllers.errors import InvalidInput
from controllers.eye_contact import EyeContactModel, goal_by_name
from controllers.eye_contact.mpc import MAX_EXACT_HORIZON
from controllers.motion import DEFAULT_MOTION, check_motion
from hri_sim.participants.base import DEFAULT_PARTICIPANT, resolve_parameters
from hri_sim.participants.hazard import MODELS
from hri_sim.participants.markov import HumanTraits
from hri_sim.perception.base import PERCEPTIONS, perception as perception_kind
from hri_sim.policies.registry import DEFAULT_POLICY, resolve_factory, takes_backend

MIN_PHYSICS_HZ, MAX_PHYSICS_HZ = 300, 6000    # the world's timestep range, 0.17-3.3 ms
MAX_SECONDS = 86_400.0

#: Settings that act only on some sessions, by what they need. A kinematic session has
#: no body: no scene, physics rate, lids, measured eye contact (its eye contact is the
#: decision), PD, motion or mannequin. A perception's own settings act only on it
#: (hri_sim.perception.base.PERCEPTIONS: the wizard's delay and error, the camera's
#: camera and frame size); the MPC backend only on a policy that takes one
#: (hri_sim.policies.registry.takes_backend).
PHYSICS_SETTINGS = ("scene", "physics_hz", "eyelids", "eye_contact_tolerance_deg", "pd",
                    "appearance", "robot_gaze_input", "motion")
BACKEND_SETTINGS = ("backend", "solver", "deadline_s")
#: The command line's flag of a setting (hri-sim session and study).
FLAGS = {"eye_contact_tolerance_deg": "--tolerance-deg", "eyelids": "--no-eyelids",
         "deadline_s": None}


def idle_settings(kinematic: bool, perception: str, policy: str) -> dict[str, str]:
    """The settings that cannot act on a session of this kind, each with what it needs."""
    idle = {}
    if kinematic:
        idle.update(dict.fromkeys(PHYSICS_SETTINGS, "acts only on the physics (not with "
                                                    "--kinematic)"))
        idle["robot_gaze_input"] = ("acts only on the physics (not with --kinematic): without a "
                                    "body what the person sees is the command")
    for other in PERCEPTIONS.values():
        if other.name != perception:
            idle.update(dict.fromkeys(other.settings, f"acts only with --perception "
                                                      f"{other.name}"))
    if not takes_backend(policy):
        idle.update(dict.fromkeys(BACKEND_SETTINGS, "acts only on a policy that takes an MPC "
                                                    "backend: mpc, or a user's own"))
    return idle


def refuse_idle_settings(settings: dict, sessions) -> None:
    """Refuse, in one line, a setting that differs from its default and acts on none of
    ``sessions`` (each a (kinematic, perception, policy)): it would be recorded as if
    it had acted. ``settings``: SessionConfig fields by name."""
    idle = [idle_settings(*session) for session in sessions]
    for f in fields(SessionConfig):
        if f.name not in settings or not all(f.name in i for i in idle):
            continue
        default = f.default if f.default is not MISSING else f.default_factory()
        if settings[f.name] != default:
            flag = FLAGS.get(f.name, "--" + f.name.replace("_", "-"))
            raise InvalidInput(f"{f.name}{f' ({flag})' if flag else ''}: {idle[0][f.name]}")


@dataclass(frozen=True)
class SessionConfig:
    """Everything that defines a session; the same config and seed give the same session."""

    goal: str = "connection"
    seconds: float = 90.0
    seed: int = 0
    physics_hz: int = 600               # a whole multiple of the 3 Hz control rate
    kinematic: bool = False             # no physics: the decision is the gaze
    backend: str = "exact"
    solver: str | None = None
    horizon: int = 8
    control_horizon: int = 3
    human: HumanTraits = field(default_factory=HumanTraits)
    eye_contact_tolerance_deg: float = 5.0
    eyelids: bool = True                # False: the paper's robot, whose lid motors burnt out
    deadline_s: float | None = None     # default: one control step (miqp), none (exact)
    scene: str | None = None            # an MJCF scene file; default mjcf/scene.xml
    perception: str = "truth"           # a name in hri_sim.perception.base.PERCEPTIONS
    wizard_delay_steps: int = 1
    wizard_error: float = 0.05
    perception_camera: str = "shoulder"  # --perception camera: "shoulder" or "eye"
    perception_size: tuple[int, int] = (320, 240)   # the perceiver's frame, width x height
    appearance: str = "default"         # or "varied": one preset per seed (hri_sim.physics.appearance)
    # Named variants of the model for sensitivity checks: constants replaced, e.g.
    # (("gamma13", 1.0),), and "gamma14_scale" multiplying the goal's own switching
    # gain, e.g. (("gamma14_scale", -1.0),) flips its sign.
    model_changes: tuple[tuple[str, float], ...] = ()
    # The physics' PD: "compiled" (MuJoCo's control callback, hri_sim.physics.compiled_pd) or
    # "python" (controllers.pd, the reference); same law, same results to rounding.
    pd: str = "compiled"
    policy: str = DEFAULT_POLICY        # who decides: a built-in or package.module:factory
    # The person: a participant model and its parameters by name (hri_sim.participants).
    participant: str = DEFAULT_PARTICIPANT
    participant_parameters: tuple[tuple[str, float], ...] = ()
    # The robot gaze the interaction's plant takes: "commanded" (the decision, the
    # paper's model) or "seen" (what the person saw of it: physics only).
    robot_gaze_input: str = "commanded"
    # How the head moves to its gaze targets (controllers.motion.MOTIONS): "step", the
    # targets jump (the original robot), or "human", saccades on the human main sequence.
    motion: str = DEFAULT_MOTION

    def __post_init__(self) -> None:
        model = self.model()            # validates goal and horizons
        if not (isinstance(self.seconds, (int, float)) and math.isfinite(self.seconds)
                and self.seconds > 0):
            raise InvalidInput(f"seconds: expected a positive number, got {self.seconds!r}")
        substeps = self.physics_hz * model.dt
        if self.physics_hz <= 0 or abs(substeps - round(substeps)) > 1e-9:
            raise InvalidInput(
                f"physics_hz: expected a whole multiple of the control rate "
                f"{1 / model.dt:g} Hz, got {self.physics_hz}")
        if not MIN_PHYSICS_HZ <= self.physics_hz <= MAX_PHYSICS_HZ:
            raise InvalidInput(f"physics_hz: expected {MIN_PHYSICS_HZ}..{MAX_PHYSICS_HZ} "
                               f"(the PD runs every physics step), got {self.physics_hz}")
        if self.seconds < model.dt - 1e-9:
            raise InvalidInput(f"seconds: expected at least one control step ({model.dt:.4g} s), "
                               f"got {self.seconds:g}")
        if self.seconds > MAX_SECONDS:
            raise InvalidInput(f"seconds: expected at most {MAX_SECONDS:g} (a day), got {self.seconds:g}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise InvalidInput(f"seed: expected a whole number >= 0, got {self.seed!r}")
        if self.backend not in ("exact", "miqp"):
            raise InvalidInput(f"backend: expected exact or miqp, got {self.backend!r}")
        if self.backend == "exact" and self.solver is not None:
            raise InvalidInput("solver: only the miqp backend takes a solver")
        if self.backend == "exact" and self.horizon > MAX_EXACT_HORIZON:
            raise InvalidInput(f"horizon: the exact backend takes up to {MAX_EXACT_HORIZON}, "
                               f"got {self.horizon}")
        if self.human.fastest_rate * model.dt > 1.0:
            raise InvalidInput(f"human gaze_switch_rate: at most {1 / model.dt:g} switches/s "
                               f"(one a control step), got {self.human.fastest_rate:g}")
        perception_kind(self.perception).check(self)    # its own settings, its needs
        from hri_sim.physics.appearance import APPEARANCES
        if self.appearance not in APPEARANCES:
            raise InvalidInput(f"appearance: expected one of {', '.join(APPEARANCES)}, "
                               f"got {self.appearance!r}")
        if self.pd not in ("compiled", "python"):
            raise InvalidInput(f"pd: expected compiled or python, got {self.pd!r}")
        check_motion(self.motion)
        resolve_factory(self.policy)        # an unknown or unimportable policy fails here
        given = self.participant_parameters
        given = dict(given.items() if isinstance(given, dict) else given)
        object.__setattr__(self, "participant_parameters",
                           resolve_parameters(self.participant, self.human, given, model.dt))
        if self.robot_gaze_input not in ("commanded", "seen"):
            raise InvalidInput(f"robot_gaze_input: expected commanded or seen, got "
                               f"{self.robot_gaze_input!r}")
        if not 0 < self.eye_contact_tolerance_deg < 90:
            raise InvalidInput(f"eye_contact_tolerance_deg: expected 0..90, got "
                               f"{self.eye_contact_tolerance_deg!r}")
        self.refuse_idle()

    def refuse_idle(self) -> None:
        """Refuse a setting that differs from its default and cannot act on this session
        (refuse_idle_settings)."""
        refuse_idle_settings({f.name: getattr(self, f.name) for f in fields(self)},
                             [(self.kinematic, self.perception, self.policy)])

    def idle(self) -> dict[str, str]:
        """The settings that do not act on this session (recorded as null), with why."""
        return idle_settings(self.kinematic, self.perception, self.policy)

    def model(self):
        changes = dict(self.model_changes)
        goal = goal_by_name(self.goal)
        if "gamma14_scale" in changes:
            goal = replace(goal, gamma14=goal.gamma14 * changes.pop("gamma14_scale"))
        unknown = sorted(set(changes) - {f.name for f in fields(EyeContactModel)})
        if unknown:
            raise InvalidInput(f"model_changes: {unknown[0]} is not a model constant")
        return EyeContactModel(goal=goal, horizon=self.horizon,
                               control_horizon=self.control_horizon, **changes)

    def describe(self) -> dict:
        """The configuration as plain values (summary.json, recording properties, the
        manifest), one entry a field (the person's traits as ``human_<trait>``), built
        from the dataclass's fields so that none is left out; the settings that did not
        act on the session are None."""
        idle = self.idle()
        described = {}
        for f in fields(self):
            for key, value in _plain_field(self, f.name).items():
                described[key] = None if f.name in idle else value
        return described

    @property
    def control_steps(self) -> int:
        # As the original: ceil(seconds / dt) steps.
        return int(math.ceil(self.seconds / self.model().dt - 1e-9))

    @property
    def substeps(self) -> int:
        return int(round(self.physics_hz * self.model().dt))


def _plain_field(config: SessionConfig, name: str) -> dict:
    """A field of ``config`` as the plain values ``describe()`` records, by key."""
    value = getattr(config, name)
    if name == "human":
        if config.participant in MODELS and config.participant != "markov":
            # The model's parameters hold its rates (human's were only their defaults).
            return {"human_p_initially_looking": float(value.p_initially_looking)}
        return {f"human_{f.name}": float(getattr(value, f.name)) for f in fields(value)}
    if name == "participant_parameters":
        return {f"human_{key}": float(v) for key, v in value}
    if name == "participant":       # "participant" is a study's participant id
        return {"participant_model": value}
    if name == "scene":
        return {name: value or "mjcf/scene.xml"}
    if name == "solver":
        return {name: value or ("SCIP" if config.backend == "miqp" else "none")}
    if name == "model_changes":
        return {name: ",".join(f"{k}={v:g}" for k, v in value) or "none"}
    if name == "perception_size":
        return {name: f"{value[0]}x{value[1]}"}
    kind = {f.name: f.type for f in fields(config)}[name]      # the annotation, as text
    if value is None:
        return {name: None}
    for text, cast in (("bool", bool), ("int", int), ("float", float)):
        if kind.split(" |")[0] == text:
            return {name: cast(value)}
    return {name: value}
