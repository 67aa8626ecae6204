"""Simulated participant studies: design, worker counts, resumption, outputs, bad input
(the Ray engine: tests/test_ray_cluster.py)."""

import csv
import json
import os
import shutil
import signal
from dataclasses import asdict

import numpy as np
import pytest

from controllers.errors import InvalidInput
from hri_sim.session.statistics import TIMING_FIELDS
from study.bands import band_failures, small_study
from study.design import RATE_CLIP, StudyDesign, participants
from study.runner import prepare_output, run_study
from tests import processes
from tests.cli import in_process
from tests.cli import run_cli as hri_sim

#: Real processes, physics or long solves: left out by `make test-fast`.
pytestmark = pytest.mark.slow


def deterministic_rows(rows):
    return [{k: v for k, v in r.items() if k not in TIMING_FIELDS} for r in rows]




def test_design_is_balanced_randomised_and_seeded():
    design = StudyDesign(participants=48, seed=3)
    people = participants(design)
    conditions = [p.condition for p in people]
    assert conditions.count("connection") == conditions.count("awkward") == 24
    assert conditions != sorted(conditions)                          # not blocked
    assert [asdict(p) for p in people] == [asdict(p) for p in participants(design)]
    assert people != participants(StudyDesign(participants=48, seed=4))
    assert all(60.0 <= p.seconds <= 90.0 for p in people)
    assert len({p.seed for p in people}) == 48


def test_participant_traits_follow_the_documented_distribution():
    people = participants(StudyDesign(participants=4000, seed=1))
    rates = np.array([p.gaze_switch_rate for p in people])
    assert np.median(rates) == pytest.approx(0.2, rel=0.05)
    assert RATE_CLIP[0] <= rates.min() and rates.max() <= RATE_CLIP[1]
    seconds = np.array([p.seconds for p in people])
    assert seconds.mean() == pytest.approx(75.0, abs=1.0)


@pytest.mark.parametrize("kwargs, field", [
    (dict(participants=1), "participants"), (dict(participants=7), "balanced"),
    (dict(conditions=("connection", "happy")), "unknown condition"),
    (dict(conditions=("connection", "connection")), "twice"),
    (dict(seconds=(90.0, 60.0)), "seconds"), (dict(seconds=(0.0, 60.0)), "seconds"),
])
def test_bad_designs_are_refused(kwargs, field):
    with pytest.raises(InvalidInput, match=field):
        StudyDesign(**kwargs)


def test_results_are_the_same_whatever_the_worker_count(tmp_path):
    design = StudyDesign(participants=8, seed=2, kinematic=True, seconds=(20.0, 30.0))
    one = run_study(design, prepare_output(tmp_path / "one", design, False), workers=1, progress=False)
    two = run_study(design, prepare_output(tmp_path / "two", design, False), workers=2, progress=False)
    assert deterministic_rows(one) == deterministic_rows(two)


def test_a_killed_study_resumes_to_exactly_the_uninterrupted_results(tmp_path):
    args = ["study", "--participants", "160", "--seconds", "60-90", "--seed", "5", "--kinematic",
            "--workers", "1", "--quiet"]
    whole = in_process(*args, "--out", str(tmp_path / "whole"))
    assert whole.returncode == 0, whole.stderr

    out = tmp_path / "killed"
    args = [a for a in args if a != "--quiet"]       # its progress says when to kill it
    proc = processes.start(*args, "--out", str(out), terminal=True)
    processes.read_until(proc, r"(\d+)/160 participants", count=20)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    os.close(proc.terminal)
    finished_before = len(list((out / "participants").glob("P*.json")))
    assert 20 <= finished_before < 160, "the study was not killed midway"
    assert not (out / "participants.csv").exists()

    resumed = in_process(*args, "--out", str(out))
    assert resumed.returncode == 0, resumed.stderr

    def table(folder):
        with open(folder / "participants.csv") as f:
            return deterministic_rows(list(csv.DictReader(f)))
    assert table(out) == table(tmp_path / "whole")


def test_study_writes_its_four_outputs_and_refuses_another_studys_folder(tmp_path):
    out = tmp_path / "study"
    run = in_process("study", "--participants", "6", "--seconds", "20-30", "--kinematic", "--quiet",
                     "--workers", "1", "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert sorted(p.name for p in out.iterdir()) == [
        "gaze.png", "gaze.svg", "manifest.json", "participants", "participants.csv", "report.md",
        "summary.json"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["conditions"]["connection"]["robot_gaze_commanded"]["n"] == 3
    assert "welch_p" in summary["between"]["robot_eye_contact_realised"]
    # Kinematic: the realised eye contact is the commanded gaze, one test for the correction.
    assert summary["between"]["merged"] == {"robot_eye_contact_realised": "robot_gaze_commanded"}
    assert "robot_eye_contact_realised equals robot_gaze_commanded in every row: one test, " \
        "counted once" in (out / "report.md").read_text()
    assert (out / "gaze.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (out / "gaze.svg").read_bytes()[:1000]
    assert "percentage points" in (out / "report.md").read_text()

    other = hri_sim("study", "--participants", "6", "--seconds", "20-30", "--seed", "9",
                    "--kinematic", "--quiet", "--out", str(out))
    assert other.returncode == 2 and "different study" in other.stderr
    assert json.loads((out / "summary.json").read_text()) == summary        # nothing lost
    replaced = in_process("study", "--participants", "6", "--seconds", "20-30", "--seed", "9",
                          "--kinematic", "--quiet", "--workers", "1", "--out", str(out), "--overwrite")
    assert replaced.returncode == 0, replaced.stderr


@pytest.mark.parametrize("args, message", [
    (["--participants", "1"], "expected 2.."), (["--participants", "7"], "balanced"),
    (["--conditions", "connection,happy"], "unknown condition"),
    (["--seconds", "90-60"], "LOW <= HIGH"), (["--seconds", "abc"], "LOW-HIGH"),
    (["--engine", "spark"], "invalid choice"),
    (["--seconds", "0.01-0.04"], "seconds"),
    (["--seed", "-3"], "seed"),
])
def test_study_bad_input_is_one_line(tmp_path, args, message):
    run = hri_sim("study", "--kinematic", "--quiet", "--out", str(tmp_path / "s"), *args)
    assert run.returncode == 2
    assert len(run.stderr.strip().splitlines()) == 1 and message in run.stderr
    assert not (tmp_path / "s").exists()


def test_a_study_of_one_participant_per_condition_reports_undefined_statistics_as_null(tmp_path):
    out = tmp_path / "pilot"
    run = hri_sim("study", "--participants", "2", "--seconds", "5-6", "--kinematic", "--quiet",
                  "--workers", "1", "--out", str(out))
    assert run.returncode == 0, run.stderr
    assert run.stderr.startswith("hri-sim study: wrote ") and run.stderr.count("\n") == 1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["conditions"]["connection"]["staring"]["sd"] is None
    assert summary["conditions"]["connection"]["staring"]["ci95"] == [None, None]
    assert (out / "gaze.png").exists() and "n/a" in (out / "report.md").read_text()
    assert "No interval is shown: fewer than 3 participants" in (out / "report.md").read_text()
    assert b"No interval shown" in (out / "gaze.svg").read_bytes()


def test_kinematic_gaze_statistics_stay_in_their_bands():
    assert band_failures(small_study(seed=0, kinematic=True)) == []


def test_physics_gaze_statistics_stay_in_their_bands():
    assert band_failures(small_study(seed=0, kinematic=False), physics=True) == []


def test_a_flipped_switching_gain_leaves_the_physics_bands():
    broken = small_study(seed=0, kinematic=False, model_changes=(("gamma14_scale", -1.0),))
    assert band_failures(broken, physics=True) != []


@pytest.mark.parametrize("changes", [
    (("gamma14_scale", -1.0),),        # switching rewarded where it should cost, and back
    (("gamma13", 1.0),),               # staring half as awkward
    (("tau_connection", 40.0),),       # connection decays slower
    (("gamma12", 2.0),),               # unreciprocated gaze twice as awkward
], ids=lambda c: f"{c[0][0]}={c[0][1]}")
def test_a_broken_model_leaves_the_bands(changes):
    assert band_failures(small_study(seed=0, kinematic=True, model_changes=changes)) != []


@pytest.mark.parametrize("record, expected", [("none", 0), ("first", 2), ("all", 4)])
def test_study_records_the_sessions_it_is_asked_to(tmp_path, record, expected):
    from hri_sim.commands.inspect import inspect_recording
    design = StudyDesign(participants=4, seed=1, kinematic=True, seconds=(10.0, 12.0))
    out = prepare_output(tmp_path / "s", design, False)
    rows = run_study(design, out, workers=1, progress=False, record=record)
    files = sorted((out / "recordings").glob("*.rrd")) if (out / "recordings").exists() else []
    assert len(files) == expected
    if record == "first":
        assert {f.stem.split("-")[1] for f in files} == {"connection", "awkward"}
    for f in files:
        participant = f.stem.split("-")[0]
        row = next(r for r in rows if r["participant"] == participant)
        assert inspect_recording(f)["summary"]["robot_gaze_commanded"] == row["robot_gaze_commanded"]


def test_recorded_physics_sessions_render_inside_study_workers(tmp_path):
    from hri_sim.commands.inspect import inspect_recording
    design = StudyDesign(participants=2, seed=4, seconds=(3.0, 4.0))
    out = prepare_output(tmp_path / "s", design, False)
    run_study(design, out, workers=2, progress=False, record="first")
    files = sorted((out / "recordings").glob("*.rrd"))
    assert len(files) == 2
    for f in files:
        frames = inspect_recording(f)["contents"]["frames"]
        assert set(frames) == {"left_eye", "human_view", "scene"} and min(frames.values()) >= 29


def test_record_all_on_a_finished_study_records_the_missing_recordings(tmp_path):
    out = tmp_path / "study"
    args = ("study", "--participants", "4", "--seconds", "5", "--kinematic", "--quiet",
            "--workers", "1", "--out", str(out))
    assert in_process(*args).returncode == 0
    assert not (out / "recordings").exists()
    table = (out / "participants.csv").read_text()
    again = in_process(*args, "--record", "all")
    assert again.returncode == 0, again.stderr
    assert len(list((out / "recordings").glob("P*.rrd"))) == 4

    def without_timing(text):
        return deterministic_rows(list(csv.DictReader(text.splitlines())))
    assert without_timing((out / "participants.csv").read_text()) == without_timing(table)


SMALL = ("study", "--participants", "4", "--seconds", "5-6", "--kinematic", "--quiet",
         "--workers", "1")


def table(folder):
    with open(folder / "participants.csv") as f:
        return deterministic_rows(list(csv.DictReader(f)))


def files(folder):
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


@pytest.fixture(scope="module")
def whole_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole") / "study"
    run = hri_sim(*SMALL, "--out", str(out))
    assert run.returncode == 0, run.stderr
    return out


def test_participant_files_that_are_not_rows_are_run_again_with_a_warning(tmp_path, whole_study):
    out = tmp_path / "study"
    shutil.copytree(whole_study, out)
    row = json.loads((out / "participants" / "P003.json").read_text())
    (out / "participants" / "P001.json").write_text("[]\n")
    (out / "participants" / "P002.json").write_text("NaN\n")
    (out / "participants" / "P003.json").write_text(json.dumps({**row, "staring": float("nan")}))
    (out / "participants" / "P004.json").write_text(json.dumps({**row, "participant": "P004"}))
    resumed = hri_sim(*SMALL, "--out", str(out))
    assert resumed.returncode == 0, resumed.stderr
    warnings_ = [line for line in resumed.stderr.splitlines() if "warning" in line]
    assert len(warnings_) == 4 and "Traceback" not in resumed.stderr
    for i, line in enumerate(warnings_, start=1):
        assert f"participants/P00{i}.json" in line and "running that session again" in line
    assert table(out) == table(whole_study)
    for name in ("P001.json", "P002.json", "P003.json", "P004.json"):
        rerun = json.loads((out / "participants" / name).read_text())
        assert deterministic_rows([rerun]) == deterministic_rows(
            [json.loads((whole_study / "participants" / name).read_text())])


@pytest.mark.parametrize("lost", ["missing", "corrupt"])
def test_a_study_whose_manifest_is_lost_resumes_its_own_finished_sessions(tmp_path, whole_study,
                                                                           lost):
    out = tmp_path / "study"
    shutil.copytree(whole_study, out)
    if lost == "missing":
        (out / "manifest.json").unlink()
    else:
        (out / "manifest.json").write_text("{\x00\x00")
    (out / "participants" / "P004.json").unlink()            # one session still to run
    kept = (out / "participants" / "P001.json").read_bytes()
    resumed = hri_sim(*SMALL, "--out", str(out))
    assert resumed.returncode == 0, resumed.stderr
    warning = [line for line in resumed.stderr.splitlines() if "warning" in line]
    assert len(warning) == 1 and f"manifest.json is {lost}" in warning[0] and "resum" in warning[0]
    assert json.loads((out / "manifest.json").read_text())["config"] == \
        json.loads((whole_study / "manifest.json").read_text())["config"]
    assert (out / "participants" / "P001.json").read_bytes() == kept      # not run again
    assert table(out) == table(whole_study)


@pytest.mark.parametrize("change, why", [
    (("--seed", "9"), "is not this study's session of P001 (seed"),
    (("--participants", "6"), "is not this study's session of P001"),
], ids=["another-seed", "another-size"])
def test_a_study_folder_without_manifest_holding_another_designs_sessions_is_refused(
        tmp_path, whole_study, change, why):
    out = tmp_path / "study"
    shutil.copytree(whole_study, out)
    (out / "manifest.json").unlink()
    before = files(out)
    refused = hri_sim(*SMALL, *change, "--out", str(out))
    assert refused.returncode == 2 and refused.stderr.count("\n") == 1, refused.stderr
    assert "manifest.json is missing" in refused.stderr and why in refused.stderr
    assert "--overwrite" in refused.stderr
    assert files(out) == before
    again = hri_sim(*SMALL, *change, "--out", str(out), "--overwrite")
    assert again.returncode == 0, again.stderr
    expected = int(change[1]) if change[0] == "--participants" else 4
    assert len(list((out / "participants").glob("*.json"))) == expected


def test_a_study_without_manifest_and_with_a_broken_session_file_names_the_file_to_remove(
        tmp_path, whole_study):
    out = tmp_path / "study"
    shutil.copytree(whole_study, out)
    (out / "manifest.json").unlink()
    (out / "participants" / "P002.json").write_text("[]\n")
    refused = hri_sim(*SMALL, "--out", str(out))
    assert refused.returncode == 2 and refused.stderr.count("\n") == 1, refused.stderr
    assert "participants/P002.json" in refused.stderr and "remove it" in refused.stderr
    (out / "participants" / "P002.json").unlink()
    resumed = hri_sim(*SMALL, "--out", str(out))
    assert resumed.returncode == 0, resumed.stderr
    assert table(out) == table(whole_study)
