"""The overview recording of a study's gathered file (``study --record ... --save FILE``):
the first recording in FILE, so that the viewer opens on it, naming every session
recording beside it (its name in the viewer's recording panel, participant, condition,
policy, perception, a few of its statistics and its recording id) with the study's
table per condition and its figure (gaze.png; policies.png with several policies).

It is a recording of its own application (STUDY_APPLICATION_ID): Rerun keeps one
blueprint an application, so the overview's layout (the text and the figure, the
recording panel expanded to list the sessions) does not replace the sessions' own.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

#: The overview's application id; the sessions' is hri_sim.recording.recorder.APPLICATION_ID.
STUDY_APPLICATION_ID = "hri-sim-study"
#: Its entities: the markdown document, and each figure under FIGURES/<name>.
TEXT, FIGURES = "study", "figures"


def overview_id(design_fingerprint: str, recording_ids: list[str]) -> str:
    """The overview's recording id: the study's design and the recordings it names."""
    digest = hashlib.sha256(json.dumps([design_fingerprint, recording_ids]).encode()).hexdigest()
    return f"study-overview-{digest[:12]}"


def _percent(value) -> str:
    return "–" if value is None else f"{100 * value:.1f} %"


def _number(value) -> str:
    return "–" if value is None else f"{value:.2f}"


def overview_markdown(summary: dict, sessions: list[dict]) -> str:
    """The overview's text: what the study was, its per-condition table, and one row a
    recorded session (``sessions``: dicts of name, participant, condition, policy,
    perception, recording_id, and the session's row of statistics as ``row``)."""
    d = summary["design"]
    lines = [f"### Study, seed {d['seed']}: {d['participants']} participants, conditions "
             f"{', '.join(d['conditions'])}", "",
             f"This file holds this overview and {len(sessions)} session recordings, one a "
             f"recorded session. Open one in the recording panel on the left, under "
             f"**hri-sim**, by its name (participant, condition, policy, perception); this "
             f"overview is under **{STUDY_APPLICATION_ID}**. "
             f"`hri-sim inspect FILE --recording ID` reads one back.", "",
             "#### Per condition (means)", "",
             "| condition | n | robot eye contact | person looks | staring | final connection |",
             "|---|---|---|---|---|---|"]
    for c in d["conditions"]:
        s = summary["conditions"][c]
        lines.append(f"| {c} | {s['staring']['n']} | {_percent(s['robot_eye_contact_realised']['mean'])} "
                     f"| {_percent(s['human_gaze']['mean'])} | {_percent(s['staring']['mean'])} "
                     f"| {_number(s['final_connection']['mean'])} |")
    lines += ["", f"#### The {len(sessions)} recorded sessions", "",
              "| recording | participant | condition | policy | perception | robot eye contact "
              "| final connection / awkwardness | recording id |",
              "|---|---|---|---|---|---|---|---|"]
    for s in sessions:
        row = s["row"]
        lines.append(f"| {s['name']} | {s['participant']} | {s['condition']} | {s['policy']} "
                     f"| {s['perception']} | {_percent(row.get('robot_eye_contact_realised'))} "
                     f"| {_number(row.get('final_connection'))} / "
                     f"{_number(row.get('final_awkwardness'))} | `{s['recording_id']}` |")
    return "\n".join(lines) + "\n"


def write_overview(target: Path, summary: dict, sessions: list[dict], figures: list[Path],
                   recording_id: str) -> Path:
    """The overview recording in ``target`` (a new file; the caller merges it first into
    the gathered file): the text, the figures that exist, the blueprint. An OSError
    naming ``target`` if it cannot be written whole."""
    import rerun as rr
    import rerun.blueprint as rrb

    from hri_sim.recording.rrd_file import check_file_complete, close_file, flush_file, save_to
    rec = rr.RecordingStream(STUDY_APPLICATION_ID, recording_id=recording_id)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.partial")
    fd = save_to(rec, tmp)
    try:
        try:
            d = summary["design"]
            rec.send_recording_name(f"study (seed {d['seed']}): overview of "
                                    f"{len(sessions)} recorded sessions")
            rec.log(TEXT, rr.TextDocument(overview_markdown(summary, sessions),
                                          media_type=rr.MediaType.MARKDOWN), static=True)
            shown = [f for f in figures if f.is_file()]
            for figure in shown:
                rec.log(f"{FIGURES}/{figure.stem}",
                        rr.EncodedImage(contents=figure.read_bytes(), media_type="image/png"),
                        static=True)
            views = [rrb.Spatial2DView(origin=f"{FIGURES}/{f.stem}", name=f.name) for f in shown]
            text = rrb.TextDocumentView(origin=TEXT, name="study")
            root = rrb.Horizontal(text, rrb.Vertical(*views) if len(views) > 1 else views[0],
                                  column_shares=[2.2, 1]) if views else text
            # The recording panel (the left one) open: it lists every recording in the file.
            rec.send_blueprint(rrb.Blueprint(root, rrb.BlueprintPanel(state="expanded"),
                                             rrb.SelectionPanel(state="collapsed"),
                                             rrb.TimePanel(state="collapsed")))
            flush_file(rec, target, tmp)
        finally:
            close_file(rec, tmp)
            if fd is not None:
                os.close(fd)
        check_file_complete(tmp, target)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target
