"""``hri-sim study``: a simulated between-subjects study in the paper's conditions."""

from __future__ import annotations

import contextlib
import json
import os
import secrets
from pathlib import Path

from controllers.eye_contact import model_for
from hri_sim.commands import command_parser, flags
from hri_sim.commands.errors import UserError
from hri_sim.commands.viewer_options import (
    add_viewer_options,
    check_save,
    serve_until_interrupted,
    viewer_request,
)
from hri_sim.infra.outputs import check_folder, exclusive
from hri_sim.infra.progress import rerun_command, stdout_kept_for_the_result, tell
from hri_sim.perception.base import perception
from hri_sim.physics.gl import check_rendering
from hri_sim.physics.world import load_model
from hri_sim.policies.registry import BUILTINS, check_buildable, check_policy_list
from hri_sim.recording.live import relay_for_workers, start_viewers
from hri_sim.recording.recorder import APPLICATION_ID
from study.design import SESSION_OPTIONS, StudyDesign, participants
from study.gather import gather_study
from study.outputs import write_outputs
from study.population import load_population
from study.runner import (
    RECORD_CHOICES,
    default_workers,
    finished_sessions_problem,
    folder_config,
    prepare_output,
    recording_paths,
    run_study,
)


def add_parser(sub) -> None:
    p = command_parser(sub, "study", __doc__)
    p.add_argument("--participants", type=flags.int_in(2, 1_000_000), default=48,
                   help="balanced over the conditions (default: %(default)s)")
    flags.add(p, "conditions", "seconds-range", "seed", "workers", "engine", "ray-address",
              seed={"help": "the study's one seed (default: %(default)s)"})
    # The session options a researcher varies, the same for every participant (the
    # flags of `hri-sim session`).
    flags.add(p, "kinematic", "scene", "perception", "wizard-delay-steps", "wizard-error",
              "perception-camera", "no-eyelids", "tolerance-deg", "physics-hz", "backend",
              "robot-gaze-input", "participant", "motion",
              kinematic={"help": "sessions without physics"},
              participant={"default": None,
                           "help": "the participant model the --population must be of (default: "
                                   "the population's own; the paper's people are markov)"},
              perception={"default": None},      # None: truth, unless --perceptions
              perception_camera={"help": "the camera of the camera perception (default: "
                                         "%(default)s)"},
              backend={"help": "the MPC backend (default: %(default)s)"})
    # Paired dimensions: every participant meets every listed level.
    p.add_argument("--policies", default=None, metavar="P1,P2,...",
                   help=f"gaze policies, paired within every participant: built-ins "
                        f"{', '.join(BUILTINS)}, learned:DIR (hri-sim train), or "
                        f"package.module:factory (default: mpc alone)")
    p.add_argument("--perceptions", default=None, metavar="Q1,Q2,...",
                   help=f"perceptions, paired within every participant: "
                        f"{', '.join(flags.PERCEPTION_NAMES)}; the first is the reference "
                        f"(default: --perception alone)")
    p.add_argument("--record", choices=RECORD_CHOICES, default="none",
                   help="session recordings in DIR/recordings: none, the first participant of "
                        "each condition, or all (default: %(default)s)")
    flags.add(p, "population")
    flags.add(p, "out", "overwrite", "json",
              out={"help": "output folder (default: logs/study-SEED)"},
              overwrite={"help": "replace the results of a different study in --out"},
              json={"help": "print summary.json's content as one JSON object instead of the "
                            "lines"})
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_viewer_options(
        p, "DIR/recordings/", paced_with_viewer=False,
        about="With --record first|all, every recorded session is also streamed live as it "
              "runs, from whichever worker runs it, each its own recording named after its "
              "participant, condition, policy and perception. --spawn and --serve start one "
              "viewer or server, in this process, for the whole study. The recordings are "
              "always saved in DIR/recordings/. --connect to an address where nothing listens "
              "says so in one line and the study goes on without that viewer. Without "
              "--record these flags are refused.",
        save_help="also gather every recorded session of the study into FILE, each its own "
                  "recording (`rerun FILE` opens them all), written whole once the study is "
                  "done; DIR/recordings/ is kept (a re-run resumes from it)")
    p.set_defaults(run=run)


#: The viewer flags (hri_sim.commands.viewer_options) and their values when not given.
VIEWER_FLAGS = {"spawn": False, "connect": None, "url": None, "serve": False,
                "headless": False, "save": None, "realtime": None, "port": None,
                "web_port": None, "bind": None}


def check_viewer_flags(args) -> None:
    """The viewer flags act on recorded sessions: without --record, one line (exit 2)."""
    given = [name for name, unset in VIEWER_FLAGS.items() if getattr(args, name) != unset]
    if given and args.record == "none":
        flag = {"realtime": "--realtime" if args.realtime else "--as-fast-as-possible"}.get(
            given[0], f"--{given[0].replace('_', '-')}")
        raise UserError(f"{flag}: acts on the study's recorded sessions; add --record first "
                        f"or --record all")


def gather_target(save: Path, out: Path) -> Path:
    """--save FILE: a .rrd in --out (made by the study), or in a folder that exists,
    takes a new file and is no other run's (viewer_options.check_save); else a
    UserError, before any work."""
    path = Path(os.path.abspath(save))
    if path.suffix != ".rrd":
        raise UserError(f"--save {save}: expected a .rrd file name, e.g. recordings.rrd")
    if path.parent == Path(os.path.abspath(out)):
        if path.is_dir():
            raise UserError(f"--save {save}: a folder; give a file name")
        return path
    return check_save(path, out)


def run(args) -> int:
    """The study, its files written, its result on stdout; what the policies (user code,
    in this process and in the workers) print while it runs goes to stderr."""
    with stdout_kept_for_the_result() as print_result:
        host = _run(args, print_result)
    serve_until_interrupted("study", host, what="the recorded sessions")
    return 0


def _run(args, print_result):
    """Everything but serving the recorded sessions afterwards; returns the stream that
    keeps this process's server up (or None)."""
    check_viewer_flags(args)
    flags.check_engine(args)
    request = viewer_request(args)
    conditions = tuple(c.strip() for c in args.conditions.split(",") if c.strip())
    policies = ("mpc",) if args.policies is None else check_policy_list(args.policies)
    perceptions = _perceptions(args)
    options = {k: v for k, v in flags.session_settings(args).items() if k in SESSION_OPTIONS}
    if options["scene"]:
        options["scene"] = str(Path(options["scene"]).resolve())
    design = StudyDesign(participants=args.participants, conditions=conditions,
                         seconds=args.seconds, seed=args.seed, kinematic=args.kinematic,
                         policies=policies, perceptions=perceptions,
                         population=load_population(args.population, args.participant),
                         **options)
    for policy in policies:                 # a failing factory: before any output
        check_buildable(policy, model_for(design.conditions[0]))
    if not design.kinematic:
        load_model(design.scene)            # a broken scene fails before any output, too
    sees_frames = any(perception(q).needs_world for q in design.perceptions)
    if (args.record != "none" and not args.kinematic) or sees_frames:
        check_rendering()                       # recordings or the camera render: stop before any work
    for q in design.perceptions:            # its models and camera, before any output
        perception(q).check_resources(design.arm_config(design.policies[0], q))
    out = args.out or Path("logs") / f"study-{args.seed}"
    gathered = gather_target(args.save, out) if args.save is not None else None
    elsewhere = gathered is not None and gathered.parent != Path(os.path.abspath(out))
    # --out (and a --save file outside it) are this study's until it ends: a second run
    # into either is refused now, before any work (two runs of one study would race on
    # its participant files).
    with exclusive(out), (exclusive(gathered, "--save") if elsewhere
                          else contextlib.nullcontext()):
        return _write_study(args, design, request, out, gathered, conditions, policies,
                            print_result)


def _write_study(args, design, request, out: Path, gathered: Path | None, conditions,
                 policies, print_result):
    """The study's sessions, its files and what is said of them, with --out held;
    returns the server of this process (or None) for --serve to keep serving."""
    state = check_folder(out, "study", folder_config(design), args.overwrite,
                         same_config_only=True,          # before a viewer starts
                         recognise=lambda folder: finished_sessions_problem(folder, design))
    if state == "adopt":
        finished = sum(1 for p in (out / "participants").iterdir() if not p.name.startswith("."))
        lost = "corrupt" if (out / "manifest.json").exists() else "missing"
        tell("study", f"warning: {out}/manifest.json is {lost}; the {finished} finished "
                      f"sessions in {out}/participants are all of this study: resuming them "
                      f"(and writing manifest.json again)")
    urls, host = _start_viewers(request, args.seed)
    out = prepare_output(out, design, args.overwrite)
    rows = run_study(design, out, workers=args.workers or default_workers(), engine=args.engine,
                     progress=not args.quiet, record=args.record, live=urls,
                     realtime=request.realtime is True, ray_address=args.ray_address)
    summary = write_outputs(design, rows, out)
    if gathered is not None:
        paths = gather_study(design, summary, rows,
                             recording_paths(participants(design), out, args.record, design),
                             out, gathered)
    _print_result(summary, conditions, tuple(summary["design"].get("policies", policies)),
                  args.json, print_result)
    tell("study", f"wrote {out}/participants.csv, summary.json, gaze.png, gaze.svg, "
                  f"{'policies.png, policies.svg, ' if len(policies) > 1 else ''}report.md"
                  + (f" (recordings in {out / 'recordings'})" if args.record != "none" else ""))
    if gathered is not None:
        tell("study", f"gathered the {len(paths)} recorded sessions and an overview naming "
                      f"them into {gathered} (open them all with: {rerun_command()} {gathered})")
    return host


def _start_viewers(request, seed: int):
    """The viewer or server the flags ask for, started once here: (the addresses the
    workers stream the recorded sessions to, the stream that keeps a server of this
    process up or None)."""
    if not request.any:
        return (), None
    viewers = start_viewers(request, warn=lambda text: tell("study", f"warning: {text}"))
    urls, host = relay_for_workers(viewers, APPLICATION_ID,
                                   f"study-seed{seed}-server-{secrets.token_hex(4)}",
                                   name=f"study (seed {seed}): its server; the sessions are "
                                        f"the other recordings")
    where = host.where if host is not None else viewers.where
    if where:
        tell("study", f"streaming the recorded sessions live to {', '.join(where)}")
    return urls, host


def _print_result(summary: dict, conditions, policies, as_json: bool, print_result) -> None:
    """The study's result on stdout: the headline lines, or summary.json as one object
    (``print_result``: progress.stdout_kept_for_the_result's writer)."""
    if as_json:
        print_result(json.dumps(summary, allow_nan=False))
        return
    for c in conditions:
        s = summary["conditions"][c]
        print_result(f"{c:<11} robot eye contact {100 * s['robot_eye_contact_realised']['mean']:5.1f} %   "
                     f"person looks {100 * s['human_gaze']['mean']:5.1f} %   "
                     f"staring {100 * s['staring']['mean']:5.1f} %   n={s['staring']['n']}")
    if len(policies) > 1:
        for c in conditions:
            ranked = sorted(policies, key=lambda pol: summary["policies"][c][pol]["realised_cost"]["mean"])
            print_result(f"{c:<11} realised cost, lowest first: " + ", ".join(
                f"{pol} {summary['policies'][c][pol]['realised_cost']['mean']:.0f}" for pol in ranked))
    for q, e in summary.get("perception", {}).get("perceptions", {}).items():
        print_result(f"{q:<11} perceived right {100 * e['perception_accuracy_previous_step']['mean']:5.1f} %   "
                     f"robot eye contact {100 * e['robot_eye_contact_realised']['mean']:5.1f} %   "
                     f"mutual gaze {100 * e['mutual_gaze']['mean']:5.1f} %")


def _perceptions(args) -> tuple[str, ...]:
    """The perceptions of the study: --perceptions, or --perception alone (default truth)."""
    if args.perceptions is None:
        return (args.perception or "truth",)
    if args.perception is not None:
        raise UserError("--perception and --perceptions: give one or the other")
    items = [q.strip() for q in args.perceptions.split(",")]
    if any(not q for q in items) or len(set(items)) != len(items):
        raise UserError(f"--perceptions: expected distinct names separated by commas, "
                        f"got {args.perceptions!r}")
    return tuple(items)

