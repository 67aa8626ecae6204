"""Gaze policies: the paper's MPC unchanged behind the interface, mpc-aware against
an independent reference, the heuristics' documented behaviour, the realised cost,
and the dm_env environment driven by a policy."""

import numpy as np
import pytest

from controllers.eye_contact import model_for
from controllers.eye_contact.exact import ExactMPC
from controllers.eye_contact.mpc import SolveInput
from controllers.policies import Aversion, AwareMPC, Belief, PolicyContext, RandomGaze
from hri_sim.envs.dm import EyeContactEnv, run_policy
from hri_sim.infra.randomness import independent_streams
from hri_sim.participants.markov import HumanTraits
from hri_sim.policies.registry import BUILTINS, make_policy
from hri_sim.session import SessionConfig, run_session
from hri_sim.session.statistics import TIMING_FIELDS, realised_cost
from tests.cli import in_process
from tests.conftest import REPO, random_solve_inputs


def session(policy, seconds=600.0, seed=3, goal="connection", rate=0.2):
    return run_session(SessionConfig(goal=goal, seconds=seconds, seed=seed, kinematic=True,
                                     policy=policy, human=HumanTraits(gaze_switch_rate=rate)))


def runs(gaze: np.ndarray, value: int) -> np.ndarray:
    """Lengths of the runs of ``value`` in a 0/1 sequence (runs cut by the ends dropped)."""
    edges = np.flatnonzero(np.diff(np.concatenate([[1 - value], gaze, [1 - value]]) != 0))
    lengths = np.diff(edges)[::2]
    starts = edges[::2]
    inner = (starts > 0) & (starts + lengths < len(gaze))
    return lengths[inner]


# -- the paper's MPC stays exactly as it was ------------------------------------------------

def test_the_default_study_gives_the_participants_of_before_policies_existed(tmp_path):
    """tests/fixtures/study_mpc_kinematic_seed0.csv: participants.csv of
    `hri-sim study --participants 8 --seconds 30 --seed 0 --kinematic`, written by the
    code before the policy interface (its wall-clock columns dropped)."""
    import csv
    out = tmp_path / "study"
    run = in_process("study", "--participants", "8", "--seconds", "30", "--seed", "0",
                     "--kinematic", "--quiet", "--workers", "1", "--out", str(out))
    assert run.returncode == 0, run.stderr
    before = list(csv.DictReader((REPO / "tests/fixtures/study_mpc_kinematic_seed0.csv").open()))
    now = list(csv.DictReader((out / "participants.csv").open()))
    # The lids do not act on a kinematic session: recorded then as the default (True),
    # now as empty. Every other column, every statistic among them, is as it was.
    idle = {"eyelids"}
    assert [{k: r[k] for k in before[0] if k not in idle} for r in now] == [
        {k: v for k, v in r.items() if k not in idle} for r in before]
    assert {r["eyelids"] for r in before} == {"True"} and {r["eyelids"] for r in now} == {""}
    assert {r["policy"] for r in now} == {"mpc"}


def test_a_new_random_stream_leaves_the_existing_streams_unchanged():
    old = independent_streams(7, ("human", "body", "perception"))
    new = independent_streams(7, ("human", "body", "perception", "policy"))
    for name in old:
        assert old[name].random(5).tolist() == new[name].random(5).tolist()


# -- mpc-aware ------------------------------------------------------------------------------

@pytest.mark.parametrize("goal", ["connection", "awkward"])
def test_mpc_aware_for_a_person_who_never_switches_costs_what_the_exact_mpc_costs(goal):
    model = model_for(goal)
    exact, aware = ExactMPC(model), AwareMPC(model, p_stop=0.0)
    for start in random_solve_inputs(4, 200):
        _, cost = exact.all_costs(start)
        np.testing.assert_allclose(aware.expected_costs(start), cost, rtol=1e-12, atol=1e-7)


def _reference_expected_cost(model, start: SolveInput, gaze, p_stop, p_start) -> float:
    """The spec's horizon model, one scalar step at a time, with the person's gaze of
    each step, weighted by the chain's probability of the sequence."""
    T, dt, A, B = model.horizon - 1, model.dt, model.A, model.B
    total = 0.0
    for index in range(1 << T):
        h = [(index >> (T - 1 - p)) & 1 for p in range(T)]
        prob, prev = 1.0, start.human_gaze
        for hp in h:
            q = p_stop if prev == 1 else p_start
            prob *= q if hp != prev else 1 - q
            prev = hp
        x = np.array([start.connection, start.awkwardness])
        d, z, cost = start.duration, start.threshold, 0.0
        for p in range(T):
            stare = int(d >= z)
            switched = start.switched if p == 0 else int(gaze[p] != gaze[p - 1])
            u = np.array([gaze[p], h[p], int(gaze[p] != h[p]), stare, switched], dtype=float)
            d, z = gaze[p] * (d + dt), model.m_z * x[0] + model.b_z
            x = x + dt * (A @ x + B @ u)
            err = x - model.y_ref
            cost += float(err @ model.Q @ err)
        total += prob * cost
    return total


@pytest.mark.parametrize("goal, p_stop, p_start", [("connection", 0.2 / 3, 0.2 / 3),
                                                    ("awkward", 0.3, 0.05)])
def test_mpc_aware_minimises_the_expected_cost_over_the_persons_gaze_sequences(goal, p_stop, p_start):
    model = model_for(goal, horizon=6)
    aware = AwareMPC(model, p_stop=p_stop, p_start=p_start)
    rng = np.random.default_rng(1)
    for start in random_solve_inputs(5, 6):
        expected = aware.expected_costs(start)
        plans = rng.choice(expected.size, 6, replace=False)
        for k in plans:
            gaze = [(k >> (model.horizon - 2 - p)) & 1 for p in range(model.horizon - 1)]
            assert expected[k] == pytest.approx(
                _reference_expected_cost(model, start, gaze, p_stop, p_start), rel=1e-10)
        plan = aware.solve(start)
        assert plan.cost == pytest.approx(expected.min(), rel=1e-12)


# -- the heuristics do what their docstrings say --------------------------------------------

def test_always_and_never_are_the_bounds():
    assert session("always", 60).signals.robot_gaze.min() == 1
    assert session("never", 60).signals.robot_gaze.max() == 0


def test_reciprocate_looks_back_and_glances_away_after_3_3_s_of_mutual_gaze():
    r = session("reciprocate", rate=0.05)         # long dwells: mutual gaze runs out
    g, h = r.signals.robot_gaze, r.perceived_gaze
    mutual = ((g == 1) & (h == 1)).astype(int)
    assert runs(mutual, 1).max() == 10                     # 3.3 s = 10 steps, then a glance
    assert not ((g[1:] == 1) & (h[:-1] == 0)).any()        # only looks at a looking person
    ends = [k for k in range(10, len(g) - 3) if mutual[k - 9:k + 1].all()]
    assert ends and all(g[k + 1:k + 4].tolist() == [0, 0, 0] for k in ends)   # a 1 s glance


def _decisions(policy, n: int) -> np.ndarray:
    belief = Belief(connection=0.0, awkwardness=0.0, duration=0.0, threshold=3.0, human_gaze=1,
                    switched=0, robot_gaze=0, step=0)
    return np.array(policy.decide(belief, n))


def test_aversion_averts_every_5_s_for_about_1_s():
    dt = 1 / 3
    g = _decisions(Aversion(dt, np.random.default_rng(2)), 30_000)
    aversions, gaps = runs(g, 0) * dt, runs(g, 1) * dt
    assert aversions.min() >= 0.5 - 1e-9 and aversions.max() <= 2.5 + 1e-9
    assert np.mean(aversions) == pytest.approx(1.0, abs=0.05)
    assert np.mean(gaps) == pytest.approx(5.0, abs=0.1)
    assert np.std(gaps) == pytest.approx(1.0, abs=0.15)
    # The 5 s is the look between aversions (end to start): it looks 5 / 6 of the time
    # (onset to onset would be 4 / 5).
    assert g.mean() == pytest.approx(5 / 6, abs=0.005)


def test_random_looks_three_quarters_of_the_time_in_look_dwells_of_7_5_s_and_away_dwells_of_2_5_s():
    """A 4 h kinematic session: the robot's gaze is the policy's decisions. Each run
    mean is bounded by 4 standard errors of the mean of a geometric length with the
    documented mean (SD sqrt(1 - q) / q steps, q = dt / mean), the look fraction by
    4 of a two-state chain's (variance p (1 - p) (1 + lam) / ((1 - lam) N), lam = 1 - q_look
    - q_away). The old policy re-drew at each dwell end: look runs of 20 s, away 6.7 s."""
    dt = 1 / 3
    g = session("random", seconds=4 * 3600.0, seed=11).signals.robot_gaze
    looks, aways = runs(g, 1), runs(g, 0)
    for lengths, mean_s in ((looks, 7.5), (aways, 2.5)):
        q = dt / mean_s
        se = np.sqrt(1 - q) / q / np.sqrt(lengths.size)
        assert lengths.size > 500
        assert abs(lengths.mean() - 1 / q) < 4 * se, (lengths.mean() * dt, mean_s)
        # Geometric: a run of exactly one step has probability q.
        assert np.mean(lengths == 1) == pytest.approx(q, abs=4 * np.sqrt(q * (1 - q) / lengths.size))
    # The mean dwell, over dwells, is the documented 5 s: a switch every 5 s.
    assert np.concatenate([looks, aways]).mean() * dt == pytest.approx(5.0, rel=0.05)
    lam = 1 - dt / 7.5 - dt / 2.5
    se_fraction = np.sqrt(0.75 * 0.25 * (1 + lam) / (1 - lam) / g.size)
    assert abs(g.mean() - 0.75) < 4 * se_fraction


@pytest.mark.parametrize("p_look, value", [(0.0, 0), (1.0, 1)])
def test_random_with_a_look_probability_of_0_or_1_never_switches(p_look, value):
    g = _decisions(RandomGaze(1 / 3, np.random.default_rng(2), p_look=p_look), 3000)
    assert set(g.tolist()) == {value}


@pytest.mark.parametrize("policy", sorted(BUILTINS))
def test_every_policy_gives_the_same_session_for_the_same_seed(policy):
    a, b = session(policy, 30, seed=4), session(policy, 30, seed=4)
    assert {k: v for k, v in a.summary().items() if k not in TIMING_FIELDS} == \
        {k: v for k, v in b.summary().items() if k not in TIMING_FIELDS}
    np.testing.assert_array_equal(a.signals.robot_gaze, b.signals.robot_gaze)


def test_every_policy_meets_the_same_persons_gaze_for_the_same_seed():
    gazes = {p: session(p, 60, seed=9).signals.human_gaze for p in sorted(BUILTINS)}
    first = gazes.pop("mpc")
    assert first.tolist() != session("mpc", 60, seed=10).signals.human_gaze.tolist()
    for policy, gaze in gazes.items():
        np.testing.assert_array_equal(gaze, first, err_msg=policy)


# -- the realised cost ----------------------------------------------------------------------

@pytest.mark.parametrize("goal", ["connection", "awkward"])
def test_the_realised_cost_is_the_goals_stage_cost_over_the_true_state(goal):
    r = session("aversion", 30, goal=goal)
    model = model_for(goal)
    by_hand = sum(float((x - model.y_ref) @ model.Q @ (x - model.y_ref)) for x in r.signals.x)
    s = r.summary()
    assert s["realised_cost"] == pytest.approx(by_hand, rel=1e-12)
    assert s["realised_cost_per_min"] == pytest.approx(by_hand / 0.5, rel=1e-12)
    assert s["policy"] == "aversion"


def test_a_policy_driving_the_dm_env_earns_minus_its_realised_cost():
    env = EyeContactEnv(SessionConfig(seconds=20, seed=1, kinematic=True))
    model = env.model
    policy = make_policy("mpc", PolicyContext(model=model, rng=np.random.default_rng(0),
                                              human_switch_rate=0.2))
    steps = run_policy(env, policy)
    assert len(steps) == 61 and steps[-1].last()
    assert [r.step for r in policy.records] == list(range(0, 60, 3))     # every M = 3 steps
    # With ground-truth perception the observed belief is the true state.
    x = np.array([ts.observation[:2] for ts in steps[1:]])
    total = sum(ts.reward for ts in steps[1:])
    assert total < 0
    assert total == pytest.approx(-realised_cost(x, model.y_ref, model.goal.q), rel=1e-12)
