"""Learned policies end to end: ``hri-sim train`` (a tiny real PPO run) → the folder it
writes → ``--policy learned:DIR`` in a session and in a paired study, named by its own
name; the same seed gives the same model; and the bad input of a policy folder.

Nothing here asserts on learning: a few thousand steps prove the pipeline, not the
policy (the learned-against-MPC comparison is in docs/policies.md, from full runs)."""

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

from tests.cli import in_process, run_cli
from tests.conftest import REPO

pytestmark = pytest.mark.slow

#: A tiny run: one PPO rollout and update (2 environments x 1024 steps) of 20 s sessions.
TINY = ("--kinematic", "--goal", "connection", "--seconds", "20", "--steps", "2048",
        "--envs", "2", "--seed", "3", "--name", "tiny-ppo")


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("learned") / "tiny"
    run = run_cli("train", *TINY, "--out", out)
    assert run.returncode == 0, run.stderr
    assert "learned:" in run.stderr
    return out


def test_train_writes_the_model_what_it_was_trained_on_and_its_learning_curve(trained):
    described = json.loads((trained / "policy.json").read_text())
    assert {k: described[k] for k in ("name", "algorithm", "goal", "seed", "steps", "kinematic",
                                      "seconds", "observation", "observation_version")} == {
        "name": "tiny-ppo", "algorithm": "ppo", "goal": "connection", "seed": 3, "steps": 2048,
        "kinematic": True, "seconds": 20.0, "observation": "normalised",
        "observation_version": 1}
    assert described["participant"]["look_away_rate"] == described["participant"]["look_back_rate"] == 0.2
    assert described["population"] is None
    assert described["versions"]["stable-baselines3"] and described["versions"]["torch"]
    for name in ("model.zip", "curve.csv", "learning_curve.png", "learning_curve.svg"):
        assert (trained / name).stat().st_size > 0, name
    assert list((trained / "checkpoints").glob("model_*_steps.zip"))
    header, *rows = (trained / "curve.csv").read_text().splitlines()
    assert header == "steps,realised_cost,cpu_s,wall_s"
    # 2048 steps of 60-step sessions: about 34 sessions ended, each with a finite cost.
    assert len(rows) >= 30 and all(np.isfinite(float(r.split(",")[1])) for r in rows)


def test_a_learned_policy_drives_a_session_under_its_own_name(trained, tmp_path):
    run = in_process("session", "--kinematic", "--seconds", "20", "--seed", "1", "--policy",
                     f"learned:{trained}", "--out", tmp_path / "s", "--json")
    assert run.returncode == 0, run.stderr
    summary = json.loads(run.stdout)
    assert summary["policy_name"] == "tiny-ppo" and summary["policy"] == f"learned:{trained}"
    assert np.isfinite(summary["realised_cost"])


def test_a_paired_study_names_the_learned_and_the_optimal_policy_by_their_names(trained, tmp_path):
    out = tmp_path / "study"
    run = in_process("study", "--kinematic", "--policies", f"mpc,learned:{trained},optimal",
                     "--conditions", "connection", "--participants", "2", "--seconds", "20-20",
                     "--seed", "0", "--workers", "1", "--out", out, "--json")
    assert run.returncode == 0, run.stderr
    names = sorted(p.name for p in (out / "participants").glob("*.json"))
    assert names == ["P001-mpc.json", "P001-optimal.json", "P001-tiny-ppo.json",
                     "P002-mpc.json", "P002-optimal.json", "P002-tiny-ppo.json"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["design"]["policies"] == ["mpc", "tiny-ppo", "optimal"]
    assert summary["design"]["policy_specs"][1] == f"learned:{trained}"
    assert "tiny-ppo" in (out / "report.md").read_text()


def parameters(folder):
    from stable_baselines3 import PPO
    model = PPO.load(str(folder / "model.zip"), device="cpu")
    return {k: v.numpy() for k, v in model.policy.state_dict().items()}


def test_the_same_seed_gives_the_same_model(tmp_path):
    """In one process on one machine (what PyTorch promises; docs/policies.md)."""
    from hri_sim.learning.training import TrainingPlan, train
    plan = TrainingPlan(steps=256, envs=1, seconds=10.0, seed=5)
    results = []
    for name, p in (("a", plan), ("b", plan), ("c", TrainingPlan(steps=256, envs=1, seconds=10.0,
                                                                 seed=6))):
        (tmp_path / name).mkdir()
        train(p, tmp_path / name)
        results.append(parameters(tmp_path / name))
    a, b, c = results
    assert a.keys() == b.keys()
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert not all(np.array_equal(a[k], c[k]) for k in a)       # the seed matters


@pytest.mark.parametrize("population", [False, True], ids=["one_person", "population"])
def test_the_batched_environment_trains_the_model_separate_environments_train(tmp_path,
                                                                              population):
    """train --kinematic steps one numpy batch (hri_sim.learning.vector.BatchVecEnv); it
    gives Stable-Baselines3 the numbers DummyVecEnv over EyeContact-v1 gives, so the
    same seed trains the same model, bit for bit, and the same learning curve."""
    from hri_sim.learning.training import TrainingPlan, make_vec_env, train
    from hri_sim.learning.vector import BatchVecEnv
    from hri_sim.participants.markov import HumanTraits

    def draw(rng):
        away, back = rng.lognormal(np.log(0.2), 0.35, 2)
        return HumanTraits(look_away_rate=float(away), look_back_rate=float(back))
    draw_person = draw if population else None
    plan = TrainingPlan(steps=1024, envs=2, seconds=10.0, seed=4,
                        population="drawn" if population else None)
    assert isinstance(make_vec_env(plan, draw_person), BatchVecEnv)     # the default
    results = []
    for name, batched in (("batched", True), ("separate", False)):
        (tmp_path / name).mkdir()
        train(plan, tmp_path / name, draw_person, batched=batched)
        results.append((parameters(tmp_path / name),
                        [row.split(",")[:2] for row in
                         (tmp_path / name / "curve.csv").read_text().splitlines()]))
    (a, curve_a), (b, curve_b) = results
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert curve_a == curve_b and len(curve_a) > 30


def one_line_exit_2(run, *fragments):
    assert run.returncode == 2, (run.returncode, run.stderr)
    assert len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert "Traceback" not in run.stderr
    for fragment in fragments:
        assert fragment in run.stderr, run.stderr


def session_with(spec, tmp_path, *extra):
    return in_process("session", "--kinematic", "--seconds", "5", "--policy", spec,
                      "--out", tmp_path / "out", *extra)


def test_a_missing_policy_folder_is_one_line(tmp_path):
    one_line_exit_2(session_with(f"learned:{tmp_path / 'nowhere'}", tmp_path), "no such folder")
    (tmp_path / "empty").mkdir()
    one_line_exit_2(session_with(f"learned:{tmp_path / 'empty'}", tmp_path), "policy.json is missing")
    assert not (tmp_path / "out").exists()


def test_a_policy_of_another_goal_is_one_line(trained, tmp_path):
    one_line_exit_2(session_with(f"learned:{trained}", tmp_path, "--goal", "awkward"),
                    "trained for the connection goal", "awkward")
    assert not (tmp_path / "out").exists()


def copy_of(trained, tmp_path):
    folder = tmp_path / "copy"
    shutil.copytree(trained, folder)
    return folder


def test_a_policy_of_another_observation_version_is_one_line(trained, tmp_path):
    folder = copy_of(trained, tmp_path)
    described = json.loads((folder / "policy.json").read_text())
    (folder / "policy.json").write_text(json.dumps({**described, "observation_version": 0}))
    one_line_exit_2(session_with(f"learned:{folder}", tmp_path), "observation version 0",
                    "train it again")


@pytest.mark.parametrize("damage", ["garbage", "truncated", "missing"])
def test_a_corrupt_or_missing_model_file_is_one_line(trained, tmp_path, damage):
    folder = copy_of(trained, tmp_path)
    model = folder / "model.zip"
    if damage == "garbage":
        model.write_bytes(b"not a zip file at all")
    elif damage == "truncated":
        model.write_bytes(model.read_bytes()[:len(model.read_bytes()) // 2])
    else:
        model.unlink()
    one_line_exit_2(session_with(f"learned:{folder}", tmp_path), "model.zip")
    assert not (tmp_path / "out").exists()


def test_a_policy_json_that_is_not_one_is_one_line(trained, tmp_path):
    folder = copy_of(trained, tmp_path)
    (folder / "policy.json").write_text("{not json")
    one_line_exit_2(session_with(f"learned:{folder}", tmp_path), "is not JSON")
    (folder / "policy.json").write_text(json.dumps({"format": "something else"}))
    one_line_exit_2(session_with(f"learned:{folder}", tmp_path), "not a learned policy")


def test_train_without_the_learn_extra_says_how_to_install_it(tmp_path):
    """A real process in which Stable-Baselines3 cannot be imported (None in
    sys.modules is how Python marks a module as absent)."""
    code = ("import sys; sys.modules['stable_baselines3'] = None; from hri_sim.cli import main; "
            f"sys.exit(main(['train', '--kinematic', '--steps', '64', '--out', {str(tmp_path / 'o')!r}]))")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO,
                         timeout=300)
    one_line_exit_2(run, "pip install 'hri-sim[learn]'")
    assert not (tmp_path / "o").exists()
