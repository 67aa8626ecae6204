"""`hri-sim power` end to end, on real (kinematic) sessions: the pool is the study's
own sessions, identical arms reject at alpha for every test, always against never
always rejects, and the same seed gives the same power.json whatever the worker count
or an interruption (the Ray engine: tests/test_ray_cluster.py)."""

import json
import os
import signal
from dataclasses import replace

import numpy as np
import pytest

from study.power_estimate import replicate_draws, replicate_jobs, run_replicates, summarise
from study.power_plan import PowerPlan, parse_arms
from study.power_pool import chunk_jobs, pool_participants, run_chunk
from study.runner import run_jobs, run_participant
from tests import processes
from tests.cli import in_process

pytestmark = pytest.mark.slow

SHORT = ["--seconds", "20-30", "--kinematic", "--quiet"]


def _pool_values(plan: PowerPlan) -> np.ndarray:
    """The plan's pool, (arms, pool), run in this process by the analysis's own jobs."""
    values = np.empty((len(plan.arms), plan.pool))

    def finished(result):
        k = next(i for i, a in enumerate(plan.arms) if a.name == result["arm"]["name"])
        values[k, result["start"]:result["stop"]] = result["values"]
    run_jobs(run_chunk, chunk_jobs(plan, pool_participants(plan)), finished)
    return values


@pytest.mark.parametrize("design", ["between", "within"])
def test_the_pools_lockstep_sessions_are_the_studys_own_sessions(design):
    """The batch path (kinematic_batch) gives each pool session the measure
    run_participant gives that participant's session, bit for bit."""
    plan = PowerPlan(arms=parse_arms("mpc", "connection,awkward"), design=design,
                     test="welch" if design == "between" else "paired-t", sizes=(3,),
                     replicates=10, pool=6, seconds=(20.0, 30.0), kinematic=True, seed=4,
                     measure="mutual_gaze")
    values = _pool_values(plan)
    people = pool_participants(plan)
    for k, arm in enumerate(plan.arms):
        options = plan.study_design(arm).session_options(arm.policy, "truth")
        alone = [run_participant(p, True, (), None, options, "mpc", "truth")["mutual_gaze"]
                 for p in people[k]]
        assert values[k].tolist() == alone
    if design == "within":      # one person in both arms, two sessions of their own
        assert [p["gaze_switch_rate"] for p in people[0]] == [p["gaze_switch_rate"] for p in people[1]]
        assert [p["seed"] for p in people[0]] != [p["seed"] for p in people[1]]


TYPE_ONE = [("between", "welch", "a=mpc,b=mpc"), ("between", "mann-whitney", "a=mpc,b=mpc"),
            ("within", "paired-t", "a=mpc,b=mpc"), ("within", "wilcoxon", "a=mpc,b=mpc"),
            ("within", "mixed", "a=mpc,b=mpc,c=mpc")]


@pytest.fixture(scope="module")
def identical_pools():
    """One pool of real sessions per design and arm count: the MPC against itself."""
    pools = {}
    for design, test, compare in TYPE_ONE:
        key = (design, compare)
        if key not in pools:
            plan = PowerPlan(arms=parse_arms(compare, "connection"), design=design, test=test,
                             sizes=(8, 16), replicates=200 if test != "mixed" else 100,
                             pool=320, seconds=(20.0, 30.0), kinematic=True, seed=12)
            pools[key] = _pool_values(plan)
    return pools


@pytest.mark.parametrize("design, test, compare", TYPE_ONE)
def test_a_policy_against_itself_rejects_at_alpha(identical_pools, design, test, compare):
    """Type I error: two (or three) arms that differ only in their sessions' seeds; the
    power is alpha, inside the estimate's own 95 % interval, at every N."""
    plan = PowerPlan(arms=parse_arms(compare, "connection"), design=design, test=test,
                     sizes=(8, 16), replicates=200 if test != "mixed" else 100, pool=320,
                     seconds=(20.0, 30.0), kinematic=True, seed=12)
    values = identical_pools[design, compare]
    results = [run_replicates(*job) for job in replicate_jobs(plan, values, replicate_draws(plan))]
    for entry in summarise(plan, results):
        assert entry["ci"][0] <= plan.alpha <= entry["ci"][1], (test, entry)
        assert entry["undefined_p"] == 0


def test_always_against_never_has_power_one_at_every_n(tmp_path):
    out = tmp_path / "power"
    run = in_process("power", "--compare", "always,never", "--conditions", "connection",
                     "--measure", "robot_eye_contact_realised", "--n", "2,3,5",
                     "--replicates", "20", *SHORT, "--workers", "1", "--out", str(out))
    assert run.returncode == 0, run.stderr
    document = json.loads((out / "power.json").read_text())
    assert [s["power"] for s in document["sizes"]] == [1.0, 1.0, 1.0]
    assert document["effect"][0]["difference"] == 1.0
    assert document["n_for_power"] == {"0.8": 2, "0.9": 2}


ARGS = ["power", "--compare", "mpc", "--conditions", "connection,awkward", "--n", "4,8",
        "--replicates", "40", "--seed", "9", *SHORT]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("power") / "one"
    run = in_process(*ARGS, "--workers", "1", "--out", str(out), "--json")
    assert run.returncode == 0, run.stderr
    return out, run


def test_it_writes_its_outputs_and_prints_power_json(reference):
    out, run = reference
    document = json.loads((out / "power.json").read_text())
    assert json.loads(run.stdout) == document
    assert [s["n"] for s in document["sizes"]] == [4, 8]
    for s in document["sizes"]:
        assert s["ci"][0] <= s["power"] <= s["ci"][1] and s["replicates"] == 40
    assert document["test"]["name"] == "welch" and document["plan"]["seed"] == 9
    assert document["effect"][0]["difference_ci95"][0] < document["effect"][0]["difference"]
    assert (out / "power.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (out / "power.svg").read_bytes()[:400]
    report = (out / "report.md").read_text()
    for words in ("seed 9", "Welch's t-test", "robot_eye_contact_realised", "the paper's",
                  "80 % power", "90 % power", f"hri-sim {document['hri_sim']}"):
        assert words in report, words


def test_the_same_seed_gives_the_same_power_json_on_two_workers(reference, tmp_path):
    out, _ = reference
    run = in_process(*ARGS, "--workers", "2", "--out", str(tmp_path / "two"))
    assert run.returncode == 0, run.stderr
    assert (tmp_path / "two" / "power.json").read_bytes() == (out / "power.json").read_bytes()


def test_another_seed_gives_another_result(reference, tmp_path):
    out, _ = reference
    args = [a if a != "9" else "10" for a in ARGS]
    run = in_process(*args, "--workers", "1", "--out", str(tmp_path / "other"))
    assert run.returncode == 0, run.stderr
    one = json.loads((out / "power.json").read_text())
    other = json.loads((tmp_path / "other" / "power.json").read_text())
    assert one["effect"] != other["effect"]


def test_a_rerun_resumes_from_its_files_and_runs_a_damaged_one_again(reference, tmp_path):
    out, _ = reference
    copy = tmp_path / "copy"
    import shutil
    shutil.copytree(out, copy)
    for f in ("power.json", "power.png", "power.svg", "report.md"):
        (copy / f).unlink()
    chunks = sorted((copy / "pool").glob("*.json"))
    (chunks[0]).write_text("{not json")
    chunks[1].unlink()
    replicates = sorted((copy / "replicates").glob("*.json"))
    replicates[0].write_text(json.dumps({"format": "hri-sim power replicates/1"}))
    run = in_process(*ARGS, "--workers", "1", "--out", str(copy))
    assert run.returncode == 0, run.stderr
    warnings = [line for line in run.stderr.splitlines() if "warning" in line]
    assert len(warnings) == 2 and chunks[0].name in warnings[0] and \
        replicates[0].name in warnings[1], run.stderr
    assert (copy / "power.json").read_bytes() == (out / "power.json").read_bytes()


def test_another_analysis_in_the_folder_is_refused_unless_overwrite(reference, tmp_path):
    out, _ = reference
    import shutil
    shutil.copytree(out, tmp_path / "copy")
    args = [a if a != "40" else "50" for a in ARGS]
    refused = in_process(*args, "--workers", "1", "--out", str(tmp_path / "copy"))
    assert refused.returncode == 2 and len(refused.stderr.strip().splitlines()) == 1
    assert (tmp_path / "copy" / "power.json").read_bytes() == (out / "power.json").read_bytes()
    replaced = in_process(*args, "--workers", "1", "--overwrite", "--out", str(tmp_path / "copy"))
    assert replaced.returncode == 0, replaced.stderr
    assert json.loads((tmp_path / "copy" / "power.json").read_text())["plan"]["replicates"] == 50


def test_a_killed_analysis_resumes_to_exactly_the_uninterrupted_result(tmp_path):
    """Killed for real (SIGKILL to its process group) once some of its pool is written."""
    args = ["power", "--compare", "aversion,never", "--conditions", "connection", "--n", "4,8",
            "--replicates", "20", "--pool", "480", "--seconds", "20-30", "--kinematic",
            "--workers", "1", "--seed", "3"]
    whole = in_process(*args, "--quiet", "--out", str(tmp_path / "whole"))
    assert whole.returncode == 0, whole.stderr

    out = tmp_path / "killed"
    proc = processes.start(*args, "--out", str(out), terminal=True)
    processes.read_until(proc, r"(\d+)/960 sessions", count=48)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    os.close(proc.terminal)
    written = len(list((out / "pool").glob("*.json")))
    assert 2 <= written < 40, "the analysis was not killed midway"
    assert not (out / "power.json").exists()

    resumed = in_process(*args, "--quiet", "--out", str(out))
    assert resumed.returncode == 0, resumed.stderr
    assert (out / "power.json").read_bytes() == (tmp_path / "whole" / "power.json").read_bytes()


def test_the_plan_is_the_whole_result_same_plan_same_fingerprint():
    plan = PowerPlan(arms=parse_arms("mpc", "connection,awkward"), kinematic=True, seed=1)
    assert plan.fingerprint() == PowerPlan(arms=parse_arms("mpc", "connection,awkward"),
                                           kinematic=True, seed=1).fingerprint()
    assert plan.fingerprint() != replace(plan, seed=2).fingerprint()


@pytest.mark.parametrize("test, compare", [("wilcoxon", "mpc,aversion"),
                                           ("mixed", "mpc,aversion,never")])
def test_a_test_run_in_chunks_on_the_workers_gives_the_same_result_as_on_one(tmp_path, test,
                                                                            compare):
    """Wilcoxon and the mixed model run their replicate studies in chunks spread over the
    workers (CHUNK a job): the result is that of one worker, and every replicate counts."""
    args = ["power", "--compare", compare, "--conditions", "connection", "--design", "within",
            "--test", test, "--n", "4,8", "--replicates", "60", "--pool", "40", "--seed", "2",
            *SHORT]
    one = in_process(*args, "--workers", "1", "--out", str(tmp_path / "one"))
    two = in_process(*args, "--workers", "2", "--out", str(tmp_path / "two"))
    assert one.returncode == two.returncode == 0, (one.stderr, two.stderr)
    assert (tmp_path / "one" / "power.json").read_bytes() == \
        (tmp_path / "two" / "power.json").read_bytes()
    document = json.loads((tmp_path / "one" / "power.json").read_text())
    assert [s["replicates"] for s in document["sizes"]] == [60, 60]
    assert len(list((tmp_path / "one" / "replicates").glob("*.json"))) == 4   # 2 chunks an N
    assert document["test"]["name"] == test
