"""The command line's flags, each defined once: its spelling, type, default and help.

A command adds the flags it takes by name (``add(parser, "seed", "kinematic", ...)``),
a flag's default or help changed for it where it must be (``add(p, "seed",
seed={"help": ...})``); the argument types reject bad values in one line (exit 2).
``session_settings(args)`` turns the session flags a command was given into
``hri_sim.session.SessionConfig`` fields, so ``session``, ``study`` and ``bench`` read
the same flag the same way.
"""

from __future__ import annotations

import argparse
import math
import re
from pathlib import Path

from controllers.eye_contact.model import GOALS
from hri_sim.participants.hazard import MODELS
from controllers.motion import DEFAULT_MOTION, MOTIONS
from hri_sim.perception.base import PERCEPTIONS
from hri_sim.perception.camera import PERCEPTION_CAMERAS
from hri_sim.robots.reachy_mini import ROBOTS
from study.runner import ENGINES
from hri_sim.physics.video import DEFAULT_CRF

#: The largest seed taken: NumPy's SeedSequence takes any non-negative integer; a
#: seed is kept exactly (recorded as text where a format's integers are 64-bit).
MAX_SEED = 2 ** 128 - 1
GOAL_NAMES = tuple(GOALS)
PERCEPTION_NAMES = tuple(PERCEPTIONS)


# -- argument types --------------------------------------------------------------------
def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def int_in(low: int, high: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"expected {low}..{high}, got {value}")
        return value
    parse.__name__ = f"integer {low}..{high}"
    return parse


#: The one type of every --seed: a whole number 0 .. MAX_SEED.
seed = int_in(0, MAX_SEED)
seed.__name__ = "seed"


def probability(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a probability, got {text!r}") from None
    if not (math.isfinite(value) and 0.0 <= value <= 1.0):
        raise argparse.ArgumentTypeError(f"expected a probability 0..1, got {text!r}")
    return value


def frame_size(text: str) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, e.g. 320x240, got {text!r}") from None
    if not (16 <= width <= 4096 and 16 <= height <= 4096):
        raise argparse.ArgumentTypeError(f"expected 16..4096 pixels a side, got {text!r}")
    return width, height


def position(text: str) -> tuple[float, float, float]:
    """X,Y,Z in metres, e.g. 0.6,0,0.1."""
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected X,Y,Z in metres, e.g. 0.6,0,0.1, got {text!r}")
    return values


def named_values(text: str) -> tuple[tuple[str, float], ...]:
    """NAME=VALUE,NAME=VALUE,... as (name, number) pairs, each name once."""
    pairs = []
    for item in text.split(","):
        name, equals, value = (part.strip() for part in item.partition("="))
        if not name or not equals:
            raise argparse.ArgumentTypeError(f"expected NAME=VALUE,..., got {text!r}")
        try:
            number = float(value)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name}: expected a number, got {value!r}") from None
        if not math.isfinite(number):
            raise argparse.ArgumentTypeError(f"{name}: expected a finite number, got {value!r}")
        if any(name == other for other, _ in pairs):
            raise argparse.ArgumentTypeError(f"{name} is given twice")
        pairs.append((name, number))
    return tuple(pairs)


def seconds_range(text: str) -> tuple[float, float]:
    m = re.fullmatch(r"\s*([0-9.]+)\s*(?:-\s*([0-9.]+)\s*)?", text)
    try:
        low = float(m[1])
        high = float(m[2]) if m[2] else low
    except (TypeError, ValueError):
        raise argparse.ArgumentTypeError(f"expected LOW-HIGH in seconds, e.g. 60-90, got {text!r}") from None
    if not 0 < low <= high:
        raise argparse.ArgumentTypeError(f"expected 0 < LOW <= HIGH, got {text!r}")
    return low, high


# -- the flags -------------------------------------------------------------------------
def _flags() -> dict[str, tuple[tuple[str, ...], dict]]:
    perceptions = ", ".join(f"{p.name} ({p.summary})" for p in PERCEPTIONS.values())
    participants = ", ".join(f"{m.name} ({m.summary})" for m in MODELS.values()) \
        + ", or package.module:factory"
    return {
        # what a session is
        "goal": (("--goal",), dict(choices=GOAL_NAMES, default="connection",
                                   help="what the MPC maximises, and the cost a session is "
                                        "scored on (default: %(default)s)")),
        "seconds": (("--seconds",), dict(type=positive_float, default=90.0,
                                         help="simulated session length (default: %(default)s)")),
        "seed": (("--seed",), dict(type=seed, default=0,
                                   help="the one seed of the run (default: %(default)s)")),
        "policy": (("--policy",), dict(default="mpc", metavar="NAME",
                                       help="who decides the robot's gaze: mpc (the paper's), "
                                            "mpc-aware, reciprocate, aversion, random, always, "
                                            "never, optimal (the best achievable for the "
                                            "person), learned:DIR (hri-sim train), or "
                                            "package.module:factory (default: %(default)s); "
                                            "--goal still names the cost it is scored on")),
        # the body
        "kinematic": (("--kinematic",), dict(action="store_true",
                                             help="no physics: the decision is the gaze")),
        "physics-hz": (("--physics-hz",), dict(type=int, default=600,
                                               help="physics rate, a whole multiple of the 3 Hz "
                                                    "control rate (default: %(default)s)")),
        "no-eyelids": (("--no-eyelids",), dict(action="store_true",
                                               help="lids fixed open, as the paper's robot "
                                                    "after its lid motors burnt out")),
        "tolerance-deg": (("--tolerance-deg",), dict(type=positive_float, default=5.0,
                                                     help="eye contact: eye axes within this "
                                                          "angle of the person's eyes (default: "
                                                          "%(default)s)")),
        "scene": (("--scene",), dict(default=None, metavar="MJCF",
                                     help="the MuJoCo scene (default: the installed "
                                          "mjcf/scene.xml)")),
        "pd": (("--pd",), dict(choices=("compiled", "python"), default="compiled",
                               help="the joints' PD: compiled, run inside MuJoCo's stepping, or "
                                    "python, the reference (same results, slower) (default: "
                                    "%(default)s)")),
        "motion": (("--motion",), dict(
            choices=tuple(MOTIONS), default=DEFAULT_MOTION,
            help="how the head moves to its gaze targets: "
                 + "; ".join(f"{name}, {what}" for name, what in MOTIONS.items())
                 + " (default: %(default)s)")),
        "appearance": (("--appearance",), dict(choices=("default", "varied"), default="default",
                                               help="the mannequin's colours and the light: the "
                                                    "scene's, or a preset drawn with the seed "
                                                    "(default: %(default)s)")),
        # the MPC
        "backend": (("--backend",), dict(choices=("exact", "miqp"), default="exact",
                                         help="exact: enumeration, no MIP solver; miqp: the "
                                              "paper's MIQP in CVXPY (default: %(default)s)")),
        "solver": (("--solver",), dict(default=None,
                                       help="CVXPY solver for --backend miqp (default: SCIP; "
                                            "GUROBI if licensed)")),
        # the person
        "human-rate": (("--human-rate",), dict(type=positive_float, default=0.2,
                                               help="the person's gaze switches per second, both "
                                                    "ways (default: %(default)s)")),
        "human-away-rate": (("--human-away-rate",), dict(
            type=positive_float, default=None, metavar="R",
            help="the person's looks away per second while looking at the robot (default: "
                 "--human-rate)")),
        "human-back-rate": (("--human-back-rate",), dict(
            type=positive_float, default=None, metavar="R",
            help="the person's looks back per second while looking away (default: "
                 "--human-rate)")),
        "participant": (("--participant",), dict(
            default="markov", metavar="MODEL",
            help=f"the person's gaze model: {participants} (default: %(default)s)")),
        "participant-parameters": (("--participant-parameters",), dict(
            type=named_values, default=(), metavar="NAME=VALUE,...",
            help="the model's own parameters (rates per second, shapes), e.g. "
                 "away_rate_robot_looking=0.9 for reactive; those not given are the Markov "
                 "person's of --human-rate (each reactive rate the rate of its direction, "
                 "shapes 1)")),
        "robot-gaze-input": (("--robot-gaze-input",), dict(
            choices=("commanded", "seen"), default="commanded",
            help="the robot gaze the interaction's model is given: the decision (the "
                 "paper's), or what the person saw of the head (eye contact, lids open, for "
                 "most of the step; physics only) (default: %(default)s)")),
        # perception
        "perception": (("--perception",), dict(choices=PERCEPTION_NAMES, default="truth",
                                               help=f"what the robot is told of the person's "
                                                    f"gaze: {perceptions} (default: truth)")),
        "perception-camera": (("--perception-camera",), dict(
            choices=sorted(PERCEPTION_CAMERAS, reverse=True), default="shoulder",
            help="--perception camera: the webcam on the robot's shoulder, or its left eye "
                 "(default: %(default)s)")),
        "perception-size": (("--perception-size",), dict(
            type=frame_size, default=(320, 240), metavar="WxH",
            help="--perception camera: the perceiver's frame size (default: 320x240)")),
        "wizard-delay-steps": (("--wizard-delay-steps",), dict(
            type=int, default=1, metavar="N",
            help="the wizard's delay in 1/3 s control steps (default: %(default)s)")),
        "wizard-error": (("--wizard-error",), dict(
            type=float, default=0.05, metavar="P",
            help="the wizard's chance of a wrong report per step (default: %(default)s)")),
        # a robot (hri-sim robot)
        "robot": (("--robot",), dict(choices=tuple(ROBOTS), default="reachy-mini",
                                     help="the robot to drive (default: %(default)s)")),
        "robot-url": (("--url",), dict(default="http://127.0.0.1:8000", metavar="URL",
                                       help="the robot's API, http://HOST[:PORT] (default: "
                                            "%(default)s, the daemon on this machine)")),
        "person-position": (("--person-position",), dict(
            type=position, default=(0.6, 0.0, 0.0), metavar="X,Y,Z",
            help="where the person's face is, in metres in the robot's frame (x forward, y "
                 "left, z up, from the neutral head's origin) (default: 0.6,0,0)")),
        "camera-fov-deg": (("--camera-fov-deg",), dict(
            type=positive_float, default=45.0, metavar="DEG",
            help="--perception camera or file:VIDEO: the camera's vertical field of view "
                 "(default: %(default)s)")),
        # many sessions (study, power)
        "conditions": (("--conditions",), dict(default="connection,awkward",
                                               help="comma-separated goals (default: "
                                                    "%(default)s)")),
        "seconds-range": (("--seconds",), dict(type=seconds_range, default=(60.0, 90.0),
                                               metavar="LOW-HIGH",
                                               help="session length, uniform in the range "
                                                    "(default: 60-90)")),
        "population": (("--population",), dict(
            default="paper", metavar="paper|FILE",
            help="who the participants are: the paper's symmetric log-normal of Markov "
                 "people, or a population.json from fit-participants, whose model (markov, "
                 "semi-markov, reactive, reactive-semi-markov) they follow (default: "
                 "%(default)s)")),
        "engine": (("--engine",), dict(choices=ENGINES, default="local",
                                       help="local processes, or a Ray cluster (--ray-address "
                                            "or RAY_ADDRESS; docs/cluster.md) (default: "
                                            "%(default)s)")),
        "ray-address": (("--ray-address",), dict(
            default=None, metavar="HOST:PORT",
            help="--engine ray: the Ray cluster's head (default: RAY_ADDRESS; neither: a "
                 "Ray of its own on this machine)")),
        # recordings
        "video": (("--video",), dict(action=argparse.BooleanOptionalAction, default=True,
                                     help="each camera recorded as an H.264 video stream "
                                          "(the default; Rerun's native viewer decodes it "
                                          "with an FFmpeg 5.1+ on PATH), or with --no-video "
                                          "each frame a JPEG image (frames about 9x larger)")),
        "video-crf": (("--video-crf",), dict(type=int_in(0, 51), default=DEFAULT_CRF,
                                             metavar="CRF",
                                             help="the video's quality, x264's constant rate "
                                                  "factor: lower is better and larger "
                                                  "(default: %(default)s)")),
        "recording": (("--recording",), dict(default=None, metavar="ID",
                                             help="which recording, in a file that holds "
                                                  "several (a study's --save)")),
        # outputs
        "out": (("--out",), dict(type=Path, default=None, help="output folder")),
        "overwrite": (("--overwrite",), dict(action="store_true",
                                             help="replace another run's results in --out")),
        "json": (("--json",), dict(action="store_true",
                                   help="print the result as one JSON object")),
        "workers": (("--workers",), dict(type=int_in(1, 1024), default=None,
                                         help="local processes (default: one per core)")),
    }


def add(parser, *names: str, **changes: dict) -> None:
    """Add the named flags to ``parser`` (an ArgumentParser or argument group); a
    keyword argument named after a flag (dashes as underscores) changes its settings,
    e.g. ``seed={"help": "the study's one seed"}``."""
    flags = _flags()
    for name in names:
        spellings, settings = flags[name]
        parser.add_argument(*spellings, **{**settings, **changes.get(name.replace("-", "_"), {})})


#: SessionConfig fields by the attribute of the flag that sets them.
SESSION_FLAGS = {"goal": "goal", "seconds": "seconds", "seed": "seed", "policy": "policy",
                 "kinematic": "kinematic", "physics_hz": "physics_hz", "scene": "scene",
                 "pd": "pd", "appearance": "appearance", "motion": "motion", "backend": "backend",
                 "solver": "solver", "tolerance_deg": "eye_contact_tolerance_deg",
                 "perception": "perception", "perception_camera": "perception_camera",
                 "perception_size": "perception_size",
                 "wizard_delay_steps": "wizard_delay_steps", "wizard_error": "wizard_error",
                 "participant": "participant", "participant_parameters": "participant_parameters",
                 "robot_gaze_input": "robot_gaze_input"}


def session_settings(args) -> dict:
    """The SessionConfig fields the parsed session flags set (those the command took):
    each flag's value, ``--no-eyelids`` as ``eyelids``, and the person's rates as
    ``human`` (``--human-rate`` both ways unless set apart)."""
    settings = {field: getattr(args, attr) for attr, field in SESSION_FLAGS.items()
                if hasattr(args, attr)}
    if hasattr(args, "no_eyelids"):
        settings["eyelids"] = not args.no_eyelids
    if hasattr(args, "human_rate"):
        settings["human"] = human_traits(args)
    return settings


def check_engine(args) -> None:
    """--engine and --ray-address, before any work: --ray-address acts only on the Ray
    engine (one line otherwise), the Ray engine needs Ray installed, and a cluster's
    address (the flag's or RAY_ADDRESS) must answer (study.ray_engine.check_reachable)."""
    from hri_sim.commands.errors import UserError
    if args.ray_address is not None and args.engine != "ray":
        raise UserError("--ray-address: acts on --engine ray only; add --engine ray")
    if args.engine == "ray":
        import os

        from study.ray_engine import check_reachable, import_ray
        import_ray()
        address = args.ray_address or os.environ.get("RAY_ADDRESS")
        if address:
            check_reachable(address)


def human_traits(args):
    """The participant the flags describe: --human-rate both ways unless set apart."""
    from hri_sim.participants.markov import HumanTraits
    if args.human_away_rate is None and args.human_back_rate is None:
        return HumanTraits(gaze_switch_rate=args.human_rate)
    return HumanTraits(look_away_rate=args.human_away_rate or args.human_rate,
                       look_back_rate=args.human_back_rate or args.human_rate)
