"""``hri-sim robot``: the same gaze policy on a real robot head (or its maker's own
simulator), at 3 Hz: the person's gaze perceived, the policy's decision turned into a
head pose (the person's face, or a look-away point outside the cone around it) and
sent over the robot's network API, the pose read back every step. Writes
DIR/summary.json (a simulated session's statistics, and the robot's: the head pose it
reached, how late, round trips), DIR/robot.rrd (the recording: commanded and measured
head pose, decisions, signals) and DIR/session.png and .svg. The head goes to its
neutral pose before the session and after it, however it ends; a robot that stops
answering ends the session with what it has (exit 1)."""

from __future__ import annotations

import json
from pathlib import Path

from hri_sim.commands import command_parser, flags
from hri_sim.infra.atomic import write_json
from hri_sim.infra.figure_files import write_figure
from hri_sim.infra.outputs import check_folder, staged_run
from hri_sim.infra.progress import progress_bar, stdout_kept_for_the_result, tell
from hri_sim.policies.registry import check_buildable
from hri_sim.recording.recorder import RecordingOptions, SessionRecorder
from hri_sim.robots.config import RobotSessionConfig
from hri_sim.robots.perception import ROBOT_PERCEPTIONS, PerceptionSpec
from hri_sim.robots.session import robot_session, robot_summary, run_robot_session
from hri_sim.session.figure import session_figure

#: What the command prints by default (--json: the whole summary).
HEADLINE = ("robot_gaze_commanded", "robot_eye_contact_realised", "human_gaze", "mutual_gaze",
            "final_connection", "final_awkwardness", "realised_cost",
            "robot_settle_s_median", "robot_following_settled", "robot_pose_ms_median",
            "robot_late_steps", "ended_early")
#: A session that ended before its last step because the robot stopped answering (or a
#: video ran out): its files are written, and the exit code says it.
EXIT_ENDED_EARLY = 1


def _perception(text: str) -> str:
    import argparse
    try:
        PerceptionSpec.parse(text)
    except Exception as exc:            # noqa: BLE001 - argparse reports it in one line
        raise argparse.ArgumentTypeError(str(exc).removeprefix("--perception: ")) from None
    return text


def add_parser(sub) -> None:
    p = command_parser(sub, "robot", __doc__)
    choices = "; ".join(f"{name}: {text}" for name, text in ROBOT_PERCEPTIONS.items())
    flags.add(p, "robot", "robot-url", "goal", "seconds", "seed", "policy", "person-position",
              "perception", "camera-fov-deg", "perception-size", "tolerance-deg",
              "human-rate", "human-away-rate", "human-back-rate", "participant",
              "participant-parameters", "backend", "solver",
              seconds={"help": "session length, in real time (default: %(default)s)"},
              perception={"choices": None, "type": _perception, "default": "synthetic",
                          "metavar": "KIND", "help": f"who tells the robot the person's gaze: "
                                                     f"{choices} (default: %(default)s)"},
              tolerance_deg={"help": "eye contact: the head's forward axis, as read back, "
                                     "within this angle of the face (default: %(default)s)"},
              human_rate={"help": "--perception synthetic: the person's gaze switches per "
                                  "second, both ways (default: %(default)s)"})
    flags.add(p, "out", "overwrite", "json",
              out={"help": "output folder (default: logs/robot-GOAL-SEED); a re-run replaces "
                           "its previous results as a whole"},
              json={"help": "print summary.json's content as one JSON object instead of the "
                            "headline statistics"})
    p.set_defaults(run=run)


def config_from(args) -> RobotSessionConfig:
    """The session the flags describe."""
    settings = flags.session_settings(args)
    settings.pop("perception")
    settings.pop("perception_camera", None)
    return RobotSessionConfig(**settings, robot=args.robot, url=args.url,
                              robot_perception=args.perception,
                              person_position=tuple(args.person_position),
                              camera_fov_deg=args.camera_fov_deg)


def run(args) -> int:
    """The session on the robot, its files written, its result on stdout."""
    with stdout_kept_for_the_result() as print_result:
        return _run(args, print_result)


def _run(args, print_result) -> int:
    config = config_from(args)
    check_buildable(config.policy, config.model())      # a failing factory: before the robot
    out = args.out or Path("logs") / f"robot-{args.goal}-{args.seed}"
    options = RecordingOptions(render=False)
    manifest = {"robot_session": config.describe(), "recording": options.describe()}
    check_folder(out, "robot", manifest, args.overwrite)       # before the robot moves
    with robot_session(config, warn=lambda text: tell("robot", f"warning: {text}")) as robot:
        with staged_run(out, "robot", manifest, args.overwrite) as staging:
            recorder = SessionRecorder(staging / "robot.rrd", options)
            with progress_bar(config.control_steps, "step", "robot") as bar:
                result = run_robot_session(config, robot, recorder=recorder,
                                           progress=lambda done, total: bar.update(1))
            summary = robot_summary(result, robot)
            write_figure(staging, "session", session_figure(result))
            write_json(staging / "summary.json", summary)
    print_result(json.dumps(summary if args.json else {k: summary.get(k) for k in HEADLINE},
                            allow_nan=False))
    tell("robot", f"wrote {out}/summary.json, session.png, session.svg, robot.rrd")
    if result.ended:
        tell("robot", f"the session ended early: {result.ended}")
        return EXIT_ENDED_EARLY
    return 0
