"""``hri-sim inspect``: a recording's statistics, recomputed from the file alone: a
session's (session.rrd) or an assistive run's (assist.rrd)."""

from __future__ import annotations

import json
from pathlib import Path

from hri_sim.assist.inspect import inspect_assist
from hri_sim.assist.recording import APPLICATION_ID as ASSIST_APPLICATION_ID
from hri_sim.commands import command_parser, flags
from hri_sim.commands.errors import UserError
from hri_sim.recording.reader import check_complete, read_recording
from hri_sim.recording.recorder import APPLICATION_ID as SESSION_APPLICATION_ID
from hri_sim.recording.session_inspect import inspect_session

#: What reads each application's recordings back: a session's, an assistive run's.
INSPECTORS = {SESSION_APPLICATION_ID: inspect_session, ASSIST_APPLICATION_ID: inspect_assist}


def add_parser(sub) -> None:
    p = command_parser(sub, "inspect", __doc__)
    p.add_argument("file", metavar="FILE.rrd",
                   help="a session recording (session.rrd) or an assist recording (assist.rrd)")
    flags.add(p, "recording")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run)


def inspect_recording(path: str | Path, recording_id: str | None = None) -> dict:
    """The statistics recomputed from a recording, and what the file holds: a session's
    (``kind`` "session"), or an assistive run's (``kind`` "assist", from ``assist.rrd``),
    told apart by the recording's application id. recording_id: which of the file's
    recordings, when it holds several."""
    contents = read_recording(path, require_complete=False, recording_id=recording_id)
    inspect = INSPECTORS.get(contents.application_id)
    if inspect is None:
        raise UserError(f"{contents.path}: a recording by another application (application id "
                        f"{contents.application_id!r}), not an hri-sim session or assist "
                        "recording")
    check_complete(contents)
    return inspect(contents)


def run(args) -> int:
    report = inspect_recording(args.file, recording_id=args.recording)
    if args.json:
        print(json.dumps(report))
        return 0
    c = report["contents"]
    if report["kind"] == "assist":
        _print_assist(report)
        return 0
    frames = ", ".join(f"{name} {n}" for name, n in sorted(c["frames"].items())) or "none"
    print(f"{c['file']}: {c['size_mb']:.1f} MB, {c['simulated_s']:.1f} s simulated, "
          f"{c['control_steps']} control steps, {c['entities']} entities")
    print(f"frames: {frames}")
    for key, value in report["summary"].items():
        shown = f"{value:.4f}" if isinstance(value, float) else value
        print(f"  {key:<28} {shown}")
    return 0


def _print_assist(report: dict) -> None:
    c, s = report["contents"], report["summary"]
    print(f"{c['file']}: assist recording, {c['size_mb']:.1f} MB, case ({s['case']}), preset "
          f"{s['preset']}, {c['simulated_s']:g} s simulated, {c['steps']} steps, "
          f"{c['entities']} entities")
    for key, value in _flat(s):
        shown = f"{value:.4f}" if isinstance(value, float) else value
        print(f"  {key:<34} {shown}")


def _flat(summary: dict, prefix: str = ""):
    """(dotted key, value) for every number and word of the summary; the list of station
    visits as its length (their counts are printed too)."""
    for key, value in summary.items():
        if key in ("case", "preset") and not prefix:
            continue
        if isinstance(value, dict):
            yield from _flat(value, f"{prefix}{key}.")
        elif key == "visits":
            yield f"{prefix}{key}", len(value)
        elif isinstance(value, list):
            yield f"{prefix}{key}", ", ".join(f"{v:g}" for v in value)
        else:
            yield f"{prefix}{key}", value
