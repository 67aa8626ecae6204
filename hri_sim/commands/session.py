"""``hri-sim session``: one simulated participant session; writes DIR/summary.json,
DIR/session.rrd (the recording: renders, 3D scene, signals; open it with `rerun`) and
DIR/session.png and .svg (the session over time, the paper's Fig. 6)."""

from __future__ import annotations

import json
from pathlib import Path

from hri_sim.commands import command_parser, flags
from hri_sim.commands.viewer_options import RecordedRun, add_viewer_options
from hri_sim.infra.atomic import write_json
from hri_sim.infra.figure_files import write_figure
from hri_sim.infra.outputs import check_folder, staged_run
from hri_sim.infra.progress import (
    progress_bar,
    rerun_command,
    stdout_kept_for_the_result,
    tell,
)
from hri_sim.perception.base import perception
from hri_sim.physics.gl import check_rendering
from hri_sim.physics.world import load_model
from hri_sim.policies.registry import check_buildable
from hri_sim.recording.recorder import (
    APPLICATION_ID,
    RecordingOptions,
    SessionRecorder,
    check_rate,
    recording_id_for,
)
from hri_sim.session import SessionConfig, run_session
from hri_sim.session.figure import session_figure

#: What the command prints by default (--json: the whole summary).
HEADLINE = ("robot_gaze_commanded", "robot_eye_contact_realised", "human_gaze", "mutual_gaze",
            "staring", "switches_per_min", "final_connection", "final_awkwardness",
            "realised_cost", "realised_cost_per_min", "realtime_factor")
CAMERA_HEADLINE = ("perception_accuracy_previous_step", "perception_no_face_steps")


def add_parser(sub) -> None:
    p = command_parser(sub, "session", __doc__)
    flags.add(p, "goal", "seconds", "seed", "policy", "kinematic", "physics-hz",
              "human-rate", "human-away-rate", "human-back-rate", "participant",
              "participant-parameters", "robot-gaze-input", "no-eyelids",
              "tolerance-deg", "perception", "perception-camera", "perception-size",
              "appearance", "motion", "wizard-delay-steps", "wizard-error", "scene", "pd", "backend",
              "solver", seed={"help": "the one seed of the session (default: %(default)s)"})
    r = p.add_argument_group("recording")
    r.add_argument("--no-render", action="store_true",
                   help="record everything but the camera images")
    r.add_argument("--fps", type=flags.positive_float, default=10.0,
                   help="camera frames per simulated second (default: %(default)s)")
    r.add_argument("--size", type=flags.frame_size, default=(320, 240), metavar="WxH",
                   help="camera frame size (default: 320x240)")
    r.add_argument("--render-workers", type=flags.int_in(0, 64), default=None, metavar="N",
                   help="processes that render frames (default: one per core, up to 4; "
                        "0: in the session's own process)")
    flags.add(r, "video", "video-crf")
    flags.add(p, "out", "overwrite", "json",
              out={"help": "output folder (default: logs/session-GOAL-SEED); a re-run "
                           "replaces its previous results as a whole"},
              json={"help": "print summary.json's content as one JSON object instead of the "
                            "headline statistics"})
    add_viewer_options(p, "DIR/session.rrd")
    p.set_defaults(run=run)


def run(args) -> int:
    """The session, its files written, its result on stdout; what the policy (user
    code: imported, built and run here) prints goes to stderr."""
    with stdout_kept_for_the_result() as print_result:
        recorded = _run(args, print_result)
    recorded.serve()
    return 0


def _run(args, print_result) -> RecordedRun:
    """Everything but serving the recording afterwards."""
    config = SessionConfig(**flags.session_settings(args))
    check_buildable(config.policy, config.model())     # a failing factory: before any output
    if not config.kinematic:
        load_model(config.scene)          # a missing or broken scene fails before any output
    perception(config.perception).check_resources(config)   # its models, camera, frame size
    options = RecordingOptions(
        render=not (args.no_render or config.kinematic), width=args.size[0], height=args.size[1],
        fps=args.fps, render_workers=args.render_workers, video=args.video,
        video_crf=args.video_crf)
    if options.render or perception(config.perception).needs_world:
        check_rendering()                                          # before any work
    if options.render:
        check_rate(config.physics_hz, options.fps, "--fps")      # frames at exactly this rate
    out = args.out or Path("logs") / f"session-{args.goal}-{args.seed}"
    with RecordedRun("session", args, out, "session.rrd") as recorded:
        summary = _write_session(args, config, options, out, recorded)
        shown = HEADLINE + (CAMERA_HEADLINE if config.perception == "camera" else ())
        print_result(json.dumps(summary if args.json else {k: summary[k] for k in shown},
                                allow_nan=False))
        tell("session", f"wrote {out}/summary.json, session.png, session.svg, "
                        f"{recorded.saved.name if recorded.save is None else recorded.saved} "
                        f"(open the recording with: {rerun_command()} {recorded.saved})")
    return recorded


def _write_session(args, config: SessionConfig, options: RecordingOptions, out: Path,
                   recorded: RecordedRun) -> dict:
    """The session and its files, with --out held; returns its summary."""
    manifest_config = {"session": config.describe(), "recording": options.describe()}
    check_folder(out, "session", manifest_config, args.overwrite)   # before a viewer starts
    recording_id = recording_id_for(config, options)
    live = recorded.open_live(APPLICATION_ID, recording_id)
    with staged_run(out, "session", manifest_config, args.overwrite) as staging:
        recorder = SessionRecorder(recorded.target(staging), options, recording_id=recording_id,
                                   live=live)
        with progress_bar(config.control_steps, "step", "session") as bar:
            result = run_session(config, recorder=recorder, pacer=recorded.pacer(),
                                 progress=lambda done, total: bar.update(1))
        summary = result.summary()
        if options.render:
            summary.update(render=True, fps=options.fps, width=options.width,
                           height=options.height, video=options.video)
        write_figure(staging, "session", session_figure(result))
        write_json(staging / "summary.json", summary)
    return summary
