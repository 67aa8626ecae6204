"""A session recording that explains itself: every series named and coloured, the MPC's
prediction drawn in its state's hue, the blueprint stored (on sim_time, with the text
panel holding the configuration), the floor no larger than the scene. Read back from a
real .rrd file."""

from __future__ import annotations

import numpy as np
import pytest
import rerun.chunk as rrc

from hri_sim.recording.layout import (
    ABOUT,
    ABOUT_SHARES,
    EYE_TARGET,
    PLOTS,
    PREDICTED,
    SERIES,
    STACKED,
    about_markdown,
)
from hri_sim.recording.reader import read_recording
from hri_sim.recording.recorder import RecordingOptions, SessionRecorder
from hri_sim.session import SessionConfig, run_session
from tests.stored_layout import rgba, stored_blueprint

SEED = 3


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    """A 2 s physics session (joints sampled), recorded without camera images."""
    path = tmp_path_factory.mktemp("layout") / "session.rrd"
    result = run_session(SessionConfig(seconds=2, seed=SEED),
                         recorder=SessionRecorder(path, RecordingOptions(render=False)))
    return path, result, read_recording(path)


def colour(contents, path: str, i: int = 0) -> tuple[int, int, int, int]:
    return rgba(contents.styles[path]["colors"][i])


def distance(a, b) -> float:
    return float(np.linalg.norm(np.subtract(a[:3], b[:3], dtype=float)))


def test_every_recorded_series_has_a_human_name_and_a_colour(session):
    _, _, contents = session
    assert len(contents.series) > 40
    for path in contents.series:
        style = contents.styles.get(path)
        assert style is not None, f"{path} has no SeriesLines"
        leaf = path.rsplit("/", 1)[1]
        assert all(name and name != leaf for name in style["names"]) or leaf in ("connection",
                                                                               "awkwardness"), path
        assert len(style["colors"]) == len(style["names"]), path


def test_connection_and_awkwardness_are_clearly_distinct(session):
    _, _, contents = session
    connection = colour(contents, "interaction/connection")
    awkwardness = colour(contents, "interaction/awkwardness")
    assert distance(connection, awkwardness) > 150       # opposite hues, not two shades


@pytest.mark.parametrize("view", list(PLOTS))
def test_the_series_of_one_view_have_distinct_colours(session, view):
    _, _, contents = session
    paths = [p for p in PLOTS[view][0] if "*" not in p and p in contents.styles
             and not p.startswith("mpc/prediction/")]
    colours = [colour(contents, p)[:3] for p in paths]
    for i in range(len(colours)):
        for j in range(i + 1, len(colours)):
            assert distance(colours[i], colours[j]) > 60, (view, paths[i], paths[j])


def test_the_named_signals_of_the_issue_are_there(session):
    _, _, contents = session
    names = {path: contents.styles[path]["names"][0] for path in SERIES if path in contents.styles}
    assert names["human/gaze"] == "person's gaze (true)"
    assert names["human/perceived_gaze"] == "person's gaze (perceived)"
    assert names["robot/gaze_commanded"] == "eye contact commanded"
    assert names["robot/eye_contact"] == "eye contact realised"
    assert names["interaction/u3"].startswith("staring")
    assert names["interaction/u4"].startswith("switching")
    assert "blinks" in names["robot/blinks"] and "MPC" in names["mpc/solve_ms"]


def test_each_joint_is_named_with_its_target_lighter(session):
    _, result, contents = session
    joints = sorted({p.split("/")[2] for p in contents.series if p.startswith("robot/joints/")})
    assert len(joints) >= 8
    hues = [colour(contents, f"robot/joints/{j}/q")[:3] for j in joints]
    assert len(set(hues[:10])) == min(10, len(joints))
    for joint in joints:
        q = colour(contents, f"robot/joints/{joint}/q")
        target = colour(contents, f"robot/joints/{joint}/target")
        assert sum(target[:3]) > sum(q[:3])                       # lighter, same joint
        assert contents.styles[f"robot/joints/{joint}/torque"]["names"] == [f"{joint} torque (N m)"]


def test_the_prediction_is_drawn_in_its_states_hue_fading_ahead(session):
    _, result, contents = session
    horizon = len(next(r.plan.predicted for r in result.solves if r.plan.predicted is not None))
    for state in PREDICTED:
        style = contents.styles[f"mpc/prediction/{state}"]
        assert style["names"] == [f"predicted {state}"] * horizon
        actual = colour(contents, f"interaction/{state}")
        predicted = [rgba(c) for c in style["colors"]]
        assert all(p[:3] == actual[:3] for p in predicted)
        alphas = [p[3] for p in predicted]
        assert alphas == sorted(alphas, reverse=True) and alphas[0] < actual[3] == 255
        assert max(style["widths"]) < contents.styles[f"interaction/{state}"]["widths"][0]


def test_the_blueprint_opens_on_sim_time_with_the_scene_the_signals_and_the_text(session):
    path, _, _ = session
    stored = stored_blueprint(path)
    assert stored["time_panel"]["timeline"] == "sim_time"
    views = stored["views"]
    assert views["3D scene"] == ("3D", "world")
    assert views["session"] == ("TextDocument", ABOUT)
    for name in STACKED:
        assert views[name][0] == "TimeSeries"
    assert not any(kind == "2D" for kind, _ in views.values())     # no images: no camera views
    (eye,) = stored["eyes"].values()
    assert eye["look_target"] == pytest.approx(EYE_TARGET, abs=1e-6)
    # A session alone: the recording panel closed (a study's sessions open it:
    # tests/test_study_overview.py), the text panel's share as the screenshot was taken.
    from rerun.blueprint.components import PanelState
    assert stored["panels"]["blueprint_panel"] == PanelState.Collapsed.value
    assert stored["row_shares"][("3D scene", "session")] == pytest.approx(ABOUT_SHARES)


def test_the_text_panel_holds_the_configuration_and_the_headline_statistics(session):
    path, result, _ = session
    (text,) = [chunk.to_record_batch().column("TextDocument:text").to_pylist()[0][0]
               for chunk in rrc.RrdReader(path).stream() if chunk.entity_path == f"/{ABOUT}"]
    summary = result.summary()
    assert f"goal connection, policy mpc, seed {SEED}" in text
    assert "| seconds | 2.0000 |" in text and "| physics_hz | 600 |" in text
    assert "| recording: render | False |" in text
    assert f"{100 * summary['mutual_gaze']:.1f} %" in text
    assert f"{100 * summary['robot_eye_contact_realised']:.1f} %" in text
    assert f"{summary['final_connection']:,.2f}" in text


def test_the_text_panel_says_when_a_number_is_missing():
    text = about_markdown({"goal": "awkward", "seconds": 1.0}, {"mpc_solve_ms_median": float("nan")},
                          {})
    assert "goal awkward" in text and "| MPC solve time, median / p99 | – / – ms |" in text


def test_the_floor_is_the_scenes_extent_not_a_ten_metre_slab(session):
    path, _, _ = session
    for chunk in rrc.RrdReader(path).stream():
        if chunk.entity_path == "/world/floor":
            batch = chunk.to_record_batch()
            if "Boxes3D:half_sizes" in batch.schema.names:
                half = batch.column("Boxes3D:half_sizes").to_pylist()[0][0]
                centre = batch.column("Boxes3D:centers").to_pylist()[0][0]
                assert half[:2] == pytest.approx([1.5, 1.5])       # <statistic extent="1.5"/>
                assert centre[:2] == pytest.approx([0.69, 0.0])    # under <statistic center>
                return
    pytest.fail("no floor box")
