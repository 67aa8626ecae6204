"""Regression: both backends reproduce every robot-gaze decision of the 2016 logs."""


import pytest

from controllers.eye_contact import make_mpc, model_for
from controllers.eye_contact.miqp import MIQPMPC
from hri_sim.original_logs.log_format import read_original_log
from hri_sim.original_logs.replay import infer_goal, replay_log
from tests.cli import run_cli
from tests.conftest import REGULAR_LOGS, TUNING_LOG

#: Real processes, physics or long solves: left out by `make test-fast`.
pytestmark = pytest.mark.slow

# Goals inferred by eye in the logs' README (awkward runs stare about 30 % of the time).
DOCUMENTED_GOALS = {
    "2016-10-2_12-56-23": "awkward", "2016-10-2_13-3-37": "connection",
    "2016-10-2_17-36-33": "connection", "2016-10-2_17-52-10": "connection",
    "2016-10-2_18-13-31": "awkward", "2016-10-2_18-16-42": "awkward",
    "2016-10-2_18-21-23": "awkward", "2016-10-2_18-24-48": "awkward",
    "2016-10-2_18-35-19": "awkward", "2016-10-2_18-46-21": "connection",
    "2016-10-2_18-50-33": "connection", "2016-10-2_18-6-33": "awkward",
}


@pytest.mark.parametrize("path", REGULAR_LOGS, ids=lambda p: p.stem)
def test_goal_inference_matches_the_documented_goal(path):
    assert infer_goal(read_original_log(path)) == DOCUMENTED_GOALS[path.stem]


@pytest.mark.parametrize("path", REGULAR_LOGS, ids=lambda p: p.stem)
def test_every_logged_decision_is_reproduced(path):
    log = read_original_log(path)
    goal = DOCUMENTED_GOALS[path.stem]
    result = replay_log(log, make_mpc(model_for(goal), "exact"), goal)
    assert result.decisions == len(log) - 3
    assert result.mismatched_rows == []


#: The MIQP replays every second plan of each log (the odd ones in every other log):
#: SCIP takes 0.2-0.5 s a solve, so all 12 logs in full were 6 CPU minutes of the suite.
#: With the exact backend reproducing every decision above and the backends agreeing
#: on 400 random states (test_eye_contact_miqp), half of each log's plans still tie
#: the MIQP to the 2016 decisions in every session.
MIQP_EVERY = 2


@pytest.mark.parametrize("index, path", list(enumerate(REGULAR_LOGS)),
                         ids=[p.stem for p in REGULAR_LOGS])
def test_the_miqp_reproduces_every_second_logged_plan(index, path):
    log = read_original_log(path)
    goal = DOCUMENTED_GOALS[path.stem]
    # No wall-clock limit for the MIQP: this checks decisions, not speed, so SCIP
    # proves every optimum however loaded the machine is.
    first = index % MIQP_EVERY
    result = replay_log(log, MIQPMPC(model_for(goal), time_limit_s=None), goal,
                        every=MIQP_EVERY, first=first)
    plans = range(3 * (1 + first), len(log), 3 * MIQP_EVERY)
    assert result.decisions == sum(min(3, len(log) - i) for i in plans) > 0
    assert result.mismatched_rows == []


def test_a_sample_of_plans_is_the_same_decisions_as_the_whole_replay():
    log = read_original_log(REGULAR_LOGS[0])
    mpc = make_mpc(model_for("awkward"), "exact")
    whole = replay_log(log, mpc, "awkward")
    halves = [replay_log(log, mpc, "awkward", every=2, first=f) for f in (0, 1)]
    assert sum(h.decisions for h in halves) == whole.decisions
    assert sum(h.agreed for h in halves) == whole.agreed
    with pytest.raises(ValueError, match="0 <= first < every"):
        replay_log(log, mpc, "awkward", every=2, first=2)


def test_the_tuning_log_is_mostly_but_not_fully_reproduced():
    # 18-44-59 ran with other settings (its first row already differs from the plant).
    with pytest.warns(UserWarning):
        log = read_original_log(TUNING_LOG)
    result = replay_log(log, make_mpc(model_for("connection")), "connection")
    assert 0.85 <= result.agreement < 1.0


@pytest.mark.parametrize("repeat", ["the same path", "a copy"])
def test_a_log_given_twice_is_refused_not_counted_twice(tmp_path, repeat):
    log = str(REGULAR_LOGS[0])
    again = log
    if repeat == "a copy":
        again = str(tmp_path / "copy.txt")
        (tmp_path / "copy.txt").write_bytes(REGULAR_LOGS[0].read_bytes())
    run = run_cli("replay", log, again, "--json")
    assert run.returncode == 2
    assert run.stdout == "" and len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert run.stderr.startswith(f"hri-sim replay: error: {again}: the same log as {log}")
    assert "given twice" in run.stderr
