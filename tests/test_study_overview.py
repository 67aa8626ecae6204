"""A study's gathered file (``study --record all --save FILE``) read back with Rerun: its
overview recording names every session recording (id, name, participant, condition,
policy) beside the study's table and figure, with the recording panel open; the
sessions' own layout opens the recording panel too."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest
import rerun.chunk as rrc
from rerun.blueprint.components import PanelState

from hri_sim.recording.reader import read_recording, recording_ids
from hri_sim.recording.recorder import APPLICATION_ID
from study.overview import FIGURES, STUDY_APPLICATION_ID, TEXT, overview_markdown
from tests.cli import run_cli as hri_sim
from tests.stored_layout import stored_blueprint

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def gathered(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("study")
    out, target = tmp / "study", tmp / "all.rrd"
    run = hri_sim("study", "--participants", "4", "--seconds", "2-2", "--kinematic", "--quiet",
                  "--record", "all", "--out", str(out), "--save", str(target))
    assert run.returncode == 0, run.stderr
    assert "and an overview naming them" in run.stderr
    return out, target


def _overview(target: Path):
    reader = rrc.RrdReader(target)
    (store,) = [s for s in reader.recordings() if s.application_id == STUDY_APPLICATION_ID]
    text, figures, name = None, {}, None
    for chunk in reader.stream(store=store):
        batch = chunk.to_record_batch()
        if chunk.entity_path == f"/{TEXT}":
            text = batch.column("TextDocument:text").to_pylist()[0][0]
        elif chunk.entity_path.startswith(f"/{FIGURES}/"):
            figures[chunk.entity_path.rsplit("/", 1)[1]] = bytes(
                batch.column("EncodedImage:blob").to_pylist()[0][0])
        elif chunk.entity_path == "/__properties" and "RecordingInfo:name" in batch.schema.names:
            name = batch.column("RecordingInfo:name").to_pylist()[-1][0]
    return store, text, figures, name


def test_the_overview_names_every_recorded_session(gathered):
    out, target = gathered
    sessions = sorted((out / "recordings").glob("*.rrd"))
    assert len(sessions) == 4
    ids = recording_ids(target)
    store, text, figures, name = _overview(target)
    assert len(ids) == 5 and store.recording_id in ids
    assert name == "study (seed 0): overview of 4 recorded sessions"
    rows = {r["participant"]: r for r in csv.DictReader((out / "participants.csv").open())}
    for path in sessions:
        session = read_recording(path)
        assert session.recording_id in ids and f"`{session.recording_id}`" in text
        participant = rows[session.name.split()[0]]
        line = next(line for line in text.splitlines() if session.recording_id in line)
        # The recording's name in the viewer's panel, then participant, condition, policy.
        assert line.startswith(f"| {session.name} | {participant['participant']} | "
                               f"{participant['condition']} | mpc | truth |")
        assert f"{100 * float(participant['robot_eye_contact_realised']):.1f} %" in line
    summary = json.loads((out / "summary.json").read_text())
    for condition, stats in summary["conditions"].items():
        assert f"| {condition} | {stats['staring']['n']} | " \
               f"{100 * stats['robot_eye_contact_realised']['mean']:.1f} % |" in text
    # The study's figure, byte for byte.
    assert figures == {"gaze": (out / "gaze.png").read_bytes()}


def test_the_overview_and_the_sessions_open_with_the_recording_panel(gathered):
    out, target = gathered
    overview = stored_blueprint(target, STUDY_APPLICATION_ID)
    assert overview["views"] == {"study": ("TextDocument", TEXT),
                                 "gaze.png": ("2D", f"{FIGURES}/gaze")}
    assert overview["panels"]["blueprint_panel"] == PanelState.Expanded.value
    for path in (out / "recordings").glob("*.rrd"):
        layout = stored_blueprint(path)
        assert layout["panels"]["blueprint_panel"] == PanelState.Expanded.value
        assert layout["views"]["session"][0] == "TextDocument"
    # In the gathered file: one blueprint a session (Rerun's merge keeps each), all alike.
    reader = rrc.RrdReader(target)
    sessions = [s for s in reader.blueprints() if s.application_id == APPLICATION_ID]
    assert len(sessions) == 4
    for store in sessions:
        (state,) = [chunk.to_record_batch().column("PanelBlueprint:state").to_pylist()[-1][0]
                    for chunk in reader.stream(store=store)
                    if chunk.entity_path == "/blueprint_panel"]
        assert state == PanelState.Expanded.value


def test_the_overview_says_where_a_number_is_missing():
    summary = {"design": {"seed": 3, "participants": 2, "conditions": ["connection"]},
               "conditions": {"connection": {
                   "staring": {"n": 1, "mean": 0.0}, "robot_eye_contact_realised": {"mean": 0.5},
                   "human_gaze": {"mean": None}, "final_connection": {"mean": 1.0}}}}
    text = overview_markdown(summary, [{"name": "P001 connection, policy mpc, perception truth",
                                        "participant": "P001", "condition": "connection",
                                        "policy": "mpc", "perception": "truth", "row": {},
                                        "recording_id": "session-x"}])
    assert "| connection | 1 | 50.0 % | – | 0.0 % | 1.00 |" in text
    assert "| P001 connection, policy mpc, perception truth | P001 | connection | mpc | truth " \
           "| – | – / – | `session-x` |" in text
