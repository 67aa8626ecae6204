"""Running a study's sessions: in parallel, resumable, the same results on any engine.

Each session's result is written atomically to ``DIR/participants/<id>.json``
(``<id>-<policy>.json`` with several policies, ``<id>[-<policy>]-<perception>.json``
with several perceptions) as it finishes; a re-run of the same study skips the
sessions already there. ``DIR/manifest.json`` names the
design (hri_sim.infra.outputs), so results of a different study are never mixed in.

A file there counts as finished only if it is a valid row of that session: a JSON
object (no NaN: hri-sim never writes one) whose recorded session configuration is the
one the design gives that participant and arm, and whose measures are finite numbers
(read_row). Any other file is run again, with a warning naming it. Sessions are
deterministic (same seed, same row), so a study folder whose manifest is lost can be
resumed when every file in ``DIR/participants`` is a valid row of this design
(finished_sessions_problem).
"""

from __future__ import annotations

import json
import math
import os
import re
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict
from pathlib import Path

from controllers.errors import InvalidInput
from hri_sim.infra.atomic import write_json
from study.design import Arm, Participant, StudyDesign, participants

ENGINES = ("local", "ray")


RECORD_CHOICES = ("none", "first", "all")
#: Where run_participant's recording path is in a study's job (its fourth argument).
RECORDING_ARG = 3


def run_participant(participant: dict, kinematic: bool,
                    model_changes: tuple[tuple[str, float], ...] = (),
                    recording: str | None = None, session_options: dict | None = None,
                    policy: str = "mpc", perception: str = "truth",
                    live: tuple[str, ...] = (), realtime: bool = False) -> dict:
    """One participant's session; returns its row (traits and every summary statistic).

    recording: a path for the session's .rrd (written atomically), or None;
    session_options: SessionConfig fields from the design, those that act on this arm's
    session (StudyDesign.session_options);
    policy: who decides the robot's gaze (hri_sim.policies.registry);
    perception: what the policy is told of the person's gaze (hri_sim.perception.base);
    live: Rerun gRPC addresses a recorded session also streams to as it runs (its own
    recording, named by recording_name); realtime: a recorded session at wall-clock pace.
    """
    from hri_sim.session import run_session
    config = session_config(participant, kinematic, model_changes, session_options, policy,
                            perception)
    recorder = pacer = stream = None
    try:
        if recording is not None:
            from hri_sim.recording.recorder import (APPLICATION_ID, RecordingOptions, SessionRecorder,
                                           recording_id_for)
            options = RecordingOptions(render=not kinematic)
            recording_id = recording_id_for(config, options)
            name = recording_name(participant, policy, perception)
            if live:
                from hri_sim.recording.live import connect_live
                from hri_sim.infra.progress import tell
                stream = connect_live(live, APPLICATION_ID, recording_id, warn=lambda text: tell(
                    "study", f"warning: {participant['id']}: {text}"))
            recorder = SessionRecorder(recording, options, recording_id=recording_id,
                                       live=stream, name=name)
            if realtime:
                from hri_sim.recording.pacing import Pacer
                pacer = Pacer()
        summary = run_session(config, recorder=recorder, pacer=pacer).summary()
    except BaseException:
        if recording is not None:           # stopped even before the session began
            from hri_sim.recording.recorder import SessionRecorder
            SessionRecorder.partial_path(recording).unlink(missing_ok=True)
        if stream is not None:
            stream.drop()                   # (a no-op once the session's recorder did)
        raise
    # The condition is the session's goal; the traits are in human_look_away_rate and
    # human_look_back_rate (and their long-run switch rate, human_gaze_switch_rate).
    return {"participant": participant["id"], "condition": summary.pop("goal"), **summary}


def session_config(participant: dict, kinematic: bool,
                   model_changes: tuple[tuple[str, float], ...] = (),
                   session_options: dict | None = None, policy: str = "mpc",
                   perception: str = "truth"):
    """The SessionConfig of one participant's session in one arm (run_participant's
    arguments)."""
    from hri_sim.participants.markov import HumanTraits
    from hri_sim.session import SessionConfig
    model = participant.get("model", "markov")
    if model == "markov":
        person = dict(human=HumanTraits(look_away_rate=participant["look_away_rate"],
                                        look_back_rate=participant["look_back_rate"]))
    else:
        person = dict(participant=model,
                      participant_parameters=tuple(tuple(p) for p in participant["parameters"]))
    return SessionConfig(goal=participant["condition"], seconds=participant["seconds"],
                         seed=participant["seed"], kinematic=kinematic,
                         model_changes=model_changes, policy=policy, perception=perception,
                         **person, **(session_options or {}))


def recording_name(participant: dict, policy: str, perception: str) -> str:
    """A recorded session's name in a viewer's list: who, in which condition, decided by
    which policy and perceived how."""
    return f"{participant['id']} {participant['condition']}, policy {policy}, perception {perception}"


def folder_config(design: StudyDesign) -> dict:
    """What a study's manifest.json says of it (a re-run of the same design resumes)."""
    return {"fingerprint": design.fingerprint(), "design": design.as_record()}


def prepare_output(out: Path, design: StudyDesign, overwrite: bool) -> Path:
    """The output folder for this study; refuses one that holds another study's (or
    another command's) results unless ``overwrite``, which replaces them as a whole.
    A study folder whose manifest is missing or corrupt is resumed when its finished
    sessions are all of this design (finished_sessions_problem)."""
    from hri_sim.infra.outputs import claim_folder
    out = claim_folder(out, "study", folder_config(design), overwrite,
                       recognise=lambda folder: finished_sessions_problem(folder, design))
    (out / "participants").mkdir(exist_ok=True)
    return out


def finished_sessions_problem(out: Path, design: StudyDesign) -> str | None:
    """For a study folder without a readable manifest: None if every file in
    DIR/participants is a valid row of one of this design's sessions (resuming then
    mixes nothing in and loses nothing), else what is not, in words."""
    folder = out / "participants"
    names = sorted(p.name for p in folder.iterdir() if not p.name.startswith(".")) \
        if folder.is_dir() else []
    if not names:
        return "it holds no finished session to resume"
    sessions = {f"{run_name(p, arm, design)}.json": (p, arm)
                for p in participants(design) for arm in design.arms()}
    for name in names:
        problem = "is not a session of this study" if name not in sessions else \
            read_row(folder / name, *sessions[name], design)[1]
        if problem is not None:
            return f"participants/{name} {problem} (remove it to resume the others)"
    return None


class _NotANumber(ValueError):
    """NaN or Infinity in a row's file: hri-sim never writes them (allow_nan=False)."""


def _no_constant(name: str):
    raise _NotANumber(name)


def read_row(path: Path, p: Participant, arm: Arm, design: StudyDesign) -> tuple[dict | None,
                                                                                 str | None]:
    """A finished session's row from its file: (the row, None) if it is a valid row of
    participant ``p``'s session in ``arm``, else (None, what is wrong, in words)."""
    try:
        row = json.loads(path.read_text(encoding="utf-8"), parse_constant=_no_constant)
    except OSError as exc:
        return None, f"cannot be read ({exc.strerror})"
    except _NotANumber as exc:
        return None, f"holds {exc}, which hri-sim never writes"
    except ValueError:
        return None, "is not JSON that hri-sim wrote"
    if not isinstance(row, dict):
        kind = {list: "a list", str: "a string", bool: "true or false",
                type(None): "null"}.get(type(row), "a number")
        return None, f"holds {kind}, not a session's row"
    policy, perception = arm
    config = session_config(asdict(p), design.kinematic, (), design.session_options(*arm), policy,
                            perception)
    from hri_sim.session.statistics import session_fields
    expected = {"participant": p.id, **session_fields(config.describe())}
    expected["condition"] = expected.pop("goal")
    if "motion" not in row and expected.get("motion") == "step":
        del expected["motion"]              # a row from before the motion layer: step
    wrong = [k for k, v in expected.items() if k not in row or row[k] != v]
    if wrong:
        return None, (f"is not this study's session of {p.id} ({wrong[0]}: "
                      f"{row.get(wrong[0], 'missing')!r}, expected {expected[wrong[0]]!r})")
    from study.analysis import ROW_MEASURES
    for m in ROW_MEASURES:
        v = row.get(m)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            return None, f"has no number for {m} ({v!r})"
    return row, None


def run_name(p: Participant, arm: Arm, design: StudyDesign) -> str:
    """A session's file name: the participant, then each paired dimension's level when
    the study has several (a study of one policy and one perception: the id alone)."""
    policy, perception = arm
    parts = [p.id]
    if design.policies != ("mpc",):
        parts.append(design.policy_names()[policy])
    if len(design.perceptions) > 1:
        parts.append(perception)
    return "-".join(re.sub(r"[^A-Za-z0-9_.-]+", "_", part) for part in parts)


def _done(out: Path, p: Participant, arm: Arm, design: StudyDesign) -> dict | None:
    """The session's row if it finished (its file is a valid row, read_row); a file that
    is not is run again, with a warning naming it."""
    path = out / "participants" / f"{run_name(p, arm, design)}.json"
    if not path.exists():
        return None
    row, problem = read_row(path, p, arm, design)
    if problem is not None:
        from hri_sim.infra.progress import tell
        tell("study", f"warning: {path} {problem}; running that session again")
    return row


def recording_paths(people: list[Participant], out: Path, record: str,
                    design: StudyDesign) -> dict[tuple[str, Arm], str]:
    """Which sessions are recorded: none, the first participant of each condition, or all
    (in every arm); keyed by (participant, arm)."""
    if record not in RECORD_CHOICES:
        raise InvalidInput(f"record: expected one of {', '.join(RECORD_CHOICES)}, got {record!r}")
    if record == "none":
        return {}
    chosen = people if record == "all" else \
        [next(p for p in people if p.condition == c) for c in dict.fromkeys(p.condition for p in people)]
    (out / "recordings").mkdir(exist_ok=True)
    paths = {}
    for p in chosen:
        for arm in design.arms():
            name = run_name(p, arm, design)
            stem = f"{p.id}-{p.condition}" + name[len(p.id):]
            paths[p.id, arm] = str(out / "recordings" / f"{stem}.rrd")
    return paths


def run_study(design: StudyDesign, out: Path, workers: int | None = None, engine: str = "local",
              progress: bool = True, record: str = "none", live: tuple[str, ...] = (),
              realtime: bool = False, ray_address: str | None = None) -> list[dict]:
    """Run every session not yet finished; returns all rows in participant order, each
    participant's in the design's arm order (StudyDesign.arms).

    live: Rerun gRPC addresses (a viewer, a server) every recorded session also streams
    to from the worker that runs it; realtime: recorded sessions at wall-clock pace;
    ray_address: with engine "ray", the cluster (default: RAY_ADDRESS)."""
    if engine not in ENGINES:
        raise InvalidInput(f"engine: expected one of {', '.join(ENGINES)}, got {engine!r}")
    people = participants(design)
    arms = design.arms()
    recordings = recording_paths(people, out, record, design)
    by_id = {p.id: p for p in people}
    rows = {(p.id, arm): row for p in people for arm in arms
            if (row := _done(out, p, arm, design)) is not None}
    # A finished session whose recording is asked for and missing runs again (the same
    # seed gives the same row) to make it.
    todo = [(p, arm) for p in people for arm in arms
            if (p.id, arm) not in rows
            or ((p.id, arm) in recordings and not Path(recordings[p.id, arm]).exists())]
    total = len(people) * len(arms)
    bar = _Progress(total, total - len(todo), enabled=progress)

    def finished(row: dict) -> None:
        key = (row["participant"], (row["policy"], row["perception"]))
        write_json(out / "participants" / f"{run_name(by_id[key[0]], key[1], design)}.json", row)
        rows[key] = row
        bar.update(1)

    jobs = [(asdict(p), design.kinematic, (), recordings.get((p.id, arm)),
             design.session_options(*arm), *arm, tuple(live), realtime) for p, arm in todo]
    run_jobs(run_participant, jobs, finished, engine=engine, workers=workers or 1,
             preload=_preload_physics if not design.kinematic and not live else None,
             context=_worker_context(live), ray_address=ray_address, short=design.kinematic,
             files=(RECORDING_ARG,))
    bar.close()
    return [rows[p.id, arm] for p in people for arm in arms]


def _worker_context(live: tuple[str, ...]):
    """Workers forked from this process (they inherit its loaded modules), except when
    the sessions stream live: then this process may run a viewer's or a server's
    threads (--spawn, --serve), which a forked child would inherit half-copied (their
    locks held by threads that do not exist there), so the workers start as fresh
    processes instead."""
    import multiprocessing as mp
    return mp.get_context("spawn" if live else "fork")


def _preload_physics() -> None:
    """MuJoCo and the compiled PD loaded before the workers start, so that workers
    forked from this process inherit them instead of each loading them again (and a
    fall-back to the Python PD is told once, here)."""
    from hri_sim.physics.world import World
    World()


def run_jobs(function, jobs: list[tuple], finished, engine: str = "local", workers: int = 1,
             preload=None, context=None, ray_address: str | None = None, short: bool = False,
             files: tuple[int, ...] = ()) -> None:
    """``function(*job)`` for every job, each result given to ``finished`` as it comes (in
    the order they finish): in this process (one worker), on local worker processes, or
    on a Ray cluster. The one place a run's jobs meet an engine (a study's sessions, a
    power analysis's pools and replicate studies), so that another engine is added here.

    preload: called once before local workers are forked (what they should inherit);
    context: the local workers' multiprocessing context (default: forked). A failure or
    an interrupt stops the running jobs; what finished before has been given to
    ``finished``.

    On Ray (study.ray_engine): ray_address is the cluster (default: RAY_ADDRESS);
    short: the jobs are short, several run in one task; files: the positions in a job
    of the output paths it writes, which the task returns and this process writes (no
    folder is shared with the cluster's nodes). Locally, a job writes them itself."""
    if engine not in ENGINES:
        raise InvalidInput(f"engine: expected one of {', '.join(ENGINES)}, got {engine!r}")
    if not jobs:
        return
    if engine == "ray":
        from study.ray_engine import run_on_ray
        run_on_ray(function, jobs, finished, address=ray_address, short=short, files=files)
    elif workers == 1:
        for job in jobs:
            finished(function(*job))
    else:
        import multiprocessing as mp
        from hri_sim.infra.lifecycle import init_worker, run_task, stop_pool
        if preload is not None:
            preload()
        with ProcessPoolExecutor(max_workers=min(workers, len(jobs)), initializer=init_worker,
                                 initargs=(os.getpid(),),
                                 mp_context=context or mp.get_context("fork")) as pool:
            futures = [pool.submit(run_task, function, *job) for job in jobs]
            try:
                for future in as_completed(futures):
                    finished(future.result())
            except BaseException:
                # Keep what finished (already given to finished); start nothing more,
                # and stop the running jobs now (each cleans up after itself).
                stop_pool(pool)
                raise


def default_workers() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


class _Progress:
    """Participants done and time left, on stderr (tqdm)."""

    def __init__(self, total: int, done: int, enabled: bool):
        from hri_sim.infra.progress import progress_bar
        self._bar = progress_bar(total, "participant", enabled=enabled, initial=done,
                                 bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} participants "
                                            "[{elapsed}<{remaining}]")

    def update(self, n: int) -> None:
        self._bar.update(n)

    def close(self) -> None:
        self._bar.close()
