"""People who respond to the robot: the participant models, their common random numbers,
the vectorised batch, mpc-aware with the person's own model, and the refusals."""

import csv
import json

import numpy as np
import pytest

from controllers.errors import InvalidInput
from controllers.eye_contact import model_for
from hri_sim.infra.randomness import SESSION_STREAMS, independent_streams
from hri_sim.participants.base import make_participant, model_hazard
from hri_sim.participants.hazard import MODELS, SwitchHazard
from hri_sim.participants.markov import HumanTraits
from hri_sim.participants.responsive import ResponsivePerson
from hri_sim.session import SessionConfig, run_session
from hri_sim.session.builder import build_session
from hri_sim.session.kinematic_batch import PeopleBatch, run_batch
from hri_sim.session.statistics import TIMING_FIELDS
from tests.cli import in_process
from tests.conftest import REPO

#: Many kinematic sessions and in-process studies: left out by `make test-fast`.
pytestmark = pytest.mark.slow

DT = 1 / 3
LOGS = REPO / "tests" / "fixtures" / "mpc_hri_2016"
REACTIVE = dict(away_rate_robot_looking=1.2, away_rate_robot_away=0.2,
                back_rate_robot_looking=0.15, back_rate_robot_away=1.4)
RSM = dict(REACTIVE, look_away_shape=0.6, look_back_shape=1.3)


def human_stream(seed):
    return independent_streams(seed, SESSION_STREAMS)["human"]


def replay(hazard, p_initially_looking, draws, robot_seen):
    """The gaze a person of ``hazard`` shows for these uniform numbers and what they saw
    of the robot, written out from the module's equations."""
    looking, dwell, out = int(draws[0] < p_initially_looking), 1, []
    for k, u in enumerate(draws):
        if k:
            if u < hazard.probability(looking, robot_seen[k - 1], dwell):
                looking, dwell = 1 - looking, 1
            else:
                dwell += 1
        out.append(looking)
    return out


@pytest.mark.parametrize("name, values", [("reactive", REACTIVE), ("reactive-semi-markov", RSM),
                                          ("semi-markov", dict(look_away_rate=0.9, look_back_rate=0.3,
                                                               look_away_shape=0.5, look_back_shape=2.0))])
def test_a_responsive_person_draws_one_uniform_a_step_and_switches_below_the_hazard(name, values):
    hazard = SwitchHazard(MODELS[name], values, DT)
    robot = np.random.default_rng(5).integers(0, 2, 600)
    person = ResponsivePerson(hazard, 0.5, human_stream(11))
    gaze = [person.step(int(robot[k - 1]) if k else 0) for k in range(600)]
    assert gaze == replay(hazard, 0.5, human_stream(11).random(600), robot)
    assert 20 < sum(np.diff(gaze) != 0) < 400        # it does switch, and not every step


def test_a_reactive_person_with_equal_rates_is_the_markov_person_bit_for_bit():
    traits = HumanTraits(look_away_rate=0.45, look_back_rate=0.12)
    markov = run_session(SessionConfig(seconds=60, seed=8, kinematic=True, human=traits))
    same = dict(away_rate_robot_looking=0.45, away_rate_robot_away=0.45,
                back_rate_robot_looking=0.12, back_rate_robot_away=0.12)
    reactive = run_session(SessionConfig(seconds=60, seed=8, kinematic=True, participant="reactive",
                                         participant_parameters=tuple(same.items())))
    assert np.array_equal(markov.signals.u, reactive.signals.u)
    assert np.array_equal(markov.signals.x, reactive.signals.x)


def test_a_reactive_person_meets_every_policy_with_the_same_numbers():
    """Common random numbers: the same person (seed) under two policies draws the same
    uniforms; each session's gaze is the replay of those numbers against what that
    policy's robot did, so the gaze differs only where the robot did."""
    config = dict(goal="awkward", seconds=120, seed=21, kinematic=True, participant="reactive",
                  participant_parameters=tuple(REACTIVE.items()))
    draws = human_stream(21).random(360)
    hazard = SwitchHazard(MODELS["reactive"], REACTIVE, DT)
    gazes = {}
    for policy in ("mpc", "never", "always"):
        u = run_session(SessionConfig(policy=policy, **config)).signals.u
        assert u[:, 1].tolist() == replay(hazard, 0.5, draws, u[:, 0].astype(int))
        gazes[policy] = u[:, 1]
    assert not np.array_equal(gazes["never"], gazes["always"])      # the person reacts
    # Looked at all the time, this person looks away faster than when never looked at.
    assert gazes["always"].mean() < gazes["never"].mean()


def test_a_paired_study_of_reactive_people_is_the_same_study_for_the_same_seed(tmp_path):
    population = tmp_path / "population.json"
    logs = sorted(str(p) for p in LOGS.glob("2016-*.txt") if "12-53-44" not in p.name
                  and "18-44-59" not in p.name)
    fit = in_process("fit-participants", *logs, "--model", "reactive", "--out", str(population))
    assert fit.returncode == 0, fit.stderr
    assert json.loads(population.read_text())["model"] == "reactive"
    rows = []
    for run in ("a", "b"):
        out = tmp_path / run
        study = in_process("study", "--participants", "4", "--seconds", "20", "--seed", "3",
                           "--kinematic", "--policies", "mpc,never", "--population", str(population),
                           "--quiet", "--workers", "1", "--out", str(out))
        assert study.returncode == 0, study.stderr
        with (out / "participants.csv").open() as f:
            rows.append([{k: v for k, v in r.items() if k not in TIMING_FIELDS}
                         for r in csv.DictReader(f)])
    assert rows[0] == rows[1]
    assert {r["participant_model"] for r in rows[0]} == {"reactive"}
    # Paired: each person meets both policies with the same parameters and seed.
    for pid in {r["participant"] for r in rows[0]}:
        mine = [r for r in rows[0] if r["participant"] == pid]
        assert [r["policy"] for r in mine] == ["mpc", "never"]
        assert len({(r["seed"], r["human_away_rate_robot_looking"]) for r in mine}) == 1


@pytest.mark.parametrize("name, values", [("reactive", REACTIVE), ("reactive-semi-markov", RSM),
                                          ("semi-markov", dict(look_away_rate=0.8, look_back_rate=0.5,
                                                               look_away_shape=0.6, look_back_shape=0.8))])
@pytest.mark.parametrize("goal", ["connection", "awkward"])
def test_batched_sessions_of_responsive_people_are_run_sessions_exactly(goal, name, values):
    seeds, steps = list(range(60, 68)), 300
    hazards = [SwitchHazard(MODELS[name], values, DT)] * len(seeds)
    start = [i % 2 for i in range(len(seeds))]
    batch = run_batch(model_for(goal), people=PeopleBatch(hazards, start, seeds, steps))
    for s, seed in enumerate(seeds):
        one = run_session(SessionConfig(goal=goal, seconds=steps / 3, seed=seed, kinematic=True,
                                        human=HumanTraits(p_initially_looking=start[s]),
                                        participant=name, participant_parameters=tuple(values.items())))
        assert np.array_equal(one.signals.u, batch.u[s])
        assert np.array_equal(one.signals.x, batch.x[s])


def test_run_batch_takes_the_gaze_or_the_people_not_both():
    with pytest.raises(InvalidInput, match="one of them"):
        run_batch(model_for("connection"))


# -- mpc-aware plans with the person's model ------------------------------------------------

def test_mpc_aware_plans_with_an_asymmetric_persons_own_chain():
    """Before: built from the symmetric long-run rate (0.05 both ways for 0.3 / 0.1)."""
    config = SessionConfig(seconds=10, seed=0, kinematic=True, policy="mpc-aware",
                           human=HumanTraits(look_away_rate=0.3, look_back_rate=0.1))
    policy = build_session(config, independent_streams(0, SESSION_STREAMS)).policy
    assert (policy.p_stop, policy.p_start) == (0.3 * DT, 0.1 * DT)


def test_mpc_aware_with_a_reactive_person_weighs_the_sequences_by_the_plan():
    from controllers.policies.aware import AwareMPC
    from controllers.eye_contact import SolveInput
    model = model_for("connection")
    equal = SwitchHazard(MODELS["reactive"], dict(away_rate_robot_looking=0.6, away_rate_robot_away=0.6,
                                                  back_rate_robot_looking=0.3, back_rate_robot_away=0.3), DT)
    chain = AwareMPC(model, p_stop=0.6 * DT, p_start=0.3 * DT)
    person = AwareMPC(model, person=type("P", (), dict(reacts=True, dwells=False,
                                                       probability=staticmethod(equal.probability)))())
    start = SolveInput(connection=0.4, awkwardness=0.2, duration=1.0, threshold=2.0, human_gaze=1,
                       switched=0)
    # A reactive person whose rates do not depend on the robot: the chain's expected costs.
    np.testing.assert_allclose(person.expected_costs(start), chain.expected_costs(start), rtol=1e-12)
    # One who looks away when looked at: the plans' weights differ by plan, and sum to 1.
    averse = SwitchHazard(MODELS["reactive"], REACTIVE, DT)
    weights = AwareMPC(model, person=averse).sequence_weights(1, 1)
    assert weights.ndim == 2 and np.allclose(weights.sum(axis=1), 1.0)
    assert not np.allclose(weights[0], weights[-1])


def test_the_session_gives_mpc_aware_the_reactive_persons_switch_probabilities():
    config = SessionConfig(seconds=10, seed=0, kinematic=True, policy="mpc-aware",
                           participant="reactive", participant_parameters=tuple(REACTIVE.items()))
    policy = build_session(config, independent_streams(0, SESSION_STREAMS)).policy
    assert policy.person is not None and policy.person.reacts
    assert policy.person.probability(1, 1, 1) == pytest.approx(REACTIVE["away_rate_robot_looking"] * DT)
    assert model_hazard("markov", HumanTraits(look_away_rate=0.3, look_back_rate=0.1), {}, DT) \
        .probability(0, 0, 1) == pytest.approx(0.1 * DT)


# -- the default is today's ---------------------------------------------------------------

def test_the_default_participant_is_markov_and_commanded_gaze():
    described = SessionConfig().describe()
    assert described["participant_model"] == "markov"
    assert described["robot_gaze_input"] == "commanded"
    kinematic = SessionConfig(kinematic=True).describe()
    assert kinematic["robot_gaze_input"] is None          # no body: the command is what is seen


def test_a_users_own_participant_model_by_module_and_factory():
    person = make_participant("tests.test_responsive_people:always_looking", HumanTraits(), DT,
                              human_stream(0))
    assert [person.step(r) for r in (0, 1, 0)] == [1, 1, 1]
    result = run_session(SessionConfig(seconds=5, seed=1, kinematic=True,
                                       participant="tests.test_responsive_people:always_looking"))
    assert set(result.signals.u[:, 1].tolist()) == {1}


class _AlwaysLooking:
    def step(self, robot_looked=0):
        return 1


def always_looking(traits, parameters, dt, rng):
    return _AlwaysLooking()


# -- refusals: one line, exit 2 -------------------------------------------------------------

@pytest.mark.parametrize("args, message", [
    (("session", "--kinematic", "--robot-gaze-input", "seen"), "robot_gaze_input"),
    (("session", "--kinematic", "--participant", "nobody"), "participant"),
    (("session", "--kinematic", "--participant", "no_such_module:make"),
     "participant no_such_module:make: cannot import no_such_module (ModuleNotFoundError"),
    (("session", "--kinematic", "--participant", "tests.test_responsive_people:absent"),
     "tests.test_responsive_people has no callable absent"),
    (("session", "--kinematic", "--participant", "tests.test_responsive_people:"),
     "expected package.module:factory"),
    (("session", "--kinematic", "--participant", "reactive", "--participant-parameters",
      "away_rate_robot_looking=9"), "away_rate_robot_looking"),
    (("session", "--kinematic", "--participant", "reactive", "--participant-parameters",
      "look_away_shape=0.5"), "look_away_shape"),
    (("validate", "a.txt", "b.txt", "c.txt", "--model", "nobody"), "--model"),
    (("fit-participants", "a.txt", "--model", "nobody"), "--model"),
])
def test_bad_participant_input_is_one_line_exit_2(tmp_path, args, message):
    run = in_process(*args, "--out", str(tmp_path / "out"))
    assert run.returncode == 2
    assert message in run.stderr and "Traceback" not in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_a_population_of_another_model_is_refused(tmp_path):
    logs = sorted(str(p) for p in LOGS.glob("2016-*.txt"))[2:6]
    population = tmp_path / "population.json"
    assert in_process("fit-participants", *logs, "--model", "semi-markov", "--out",
                      str(population)).returncode in (0, 1)
    run = in_process("study", "--participants", "2", "--seconds", "5", "--kinematic", "--population",
                     str(population), "--participant", "reactive", "--quiet", "--out",
                     str(tmp_path / "study"))
    assert run.returncode == 2 and "semi-markov" in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1
    doc = json.loads(population.read_text())
    doc["format"] = "hri-sim population/9"
    population.write_text(json.dumps(doc))
    run = in_process("study", "--participants", "2", "--seconds", "5", "--kinematic", "--population",
                     str(population), "--quiet", "--out", str(tmp_path / "study"))
    assert run.returncode == 2 and "population/9" in run.stderr


def test_a_log_too_short_for_a_models_parameter_is_named(tmp_path):
    from hri_sim.participants.comparison import fit_logs
    from hri_sim.participants.likelihood import transitions
    # The robot never looked away while this person looked at it.
    data = transitions([1, 1, 0, 0, 1, 0, 1, 1], [1, 1, 0, 1, 1, 1, 1, 1], DT, source="short.txt")
    fits = fit_logs([data], [MODELS["markov"], MODELS["reactive"]])
    assert not isinstance(fits[0].fits["markov"], str)
    message = fits[0].fits["reactive"]
    assert "short.txt" in message and "away_rate_robot_away" in message
