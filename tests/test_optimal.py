"""The optimal policy: its dynamic programme against an exact search over every
contingent plan, a person who responds to the robot, its place below every other
policy on the same participants, and its bad input."""

import functools

import numpy as np
import pytest

from controllers.errors import InvalidInput
from controllers.eye_contact import InteractionState, initial_state, model_for, plant_step
from controllers.policies import PolicyContext, PolicyError
from controllers.policies.optimal import Grid, PersonChain, solve
from hri_sim.policies.registry import make_policy
from hri_sim.session import SessionConfig, run_session


def exact(model, person, state, h_prev, to_go):
    """The least expected cost over ``to_go`` steps, by enumerating the robot's choice
    and the person's gaze at every step (no grid): (value, best first decision)."""
    if to_go == 0:
        return 0.0, None
    looked = state.u[0]
    p1 = person.p_initially_looking if h_prev is None else person.p_looking(h_prev, looked)
    q = []
    for g in (0, 1):
        value = 0.0
        for h, p in ((1, p1), (0, 1.0 - p1)):
            if p == 0.0:
                continue
            after = plant_step(model, state, g, h)
            err = np.asarray(after.x) - model.y_ref
            value += p * (float(err @ model.Q @ err) + exact(model, person, after, h, to_go - 1)[0])
        q.append(value)
    return min(q), int(q[1] < q[0])


PEOPLE = {"ignores the robot": PersonChain.ignoring_robot(0.07, 0.05, 0.5),
          # looks away less and back more while looked at (issue 21's four probabilities)
          "responds to the robot": PersonChain(p_away=(0.2, 0.04), p_back=(0.05, 0.3),
                                               p_initially_looking=0.3)}
START = {"the session's start": (initial_state(model_for("connection")), None),
         "mid-session, a long look": (InteractionState(x=(46.0, 7.5), u=(1, 1, 0, 0, 0),
                                                       d=8 / 3, z=6.8), 1),
         "mid-session, looking away": (InteractionState(x=(71.0, 22.0), u=(0, 1, 1, 0, 1),
                                                        d=0.0, z=8.9), 0)}


TO_GO = 6


@functools.lru_cache(maxsize=None)
def tables_for(goal, person, spacing=2.5):
    return solve(model_for(goal), person, TO_GO, Grid(spacing, spacing))


@pytest.mark.parametrize("goal", ["connection", "awkward"])
@pytest.mark.parametrize("person", PEOPLE.values(), ids=PEOPLE)
@pytest.mark.parametrize("start", START.values(), ids=START)
def test_the_dynamic_programme_matches_an_exact_search(goal, person, start):
    model = model_for(goal)
    state, h_prev = start
    m = state.u[0] * (round(state.d / model.dt) + 1)
    q = tables_for(goal, person).q_values(TO_GO, state.x[0], state.x[1], m, h_prev)
    value, decision = exact(model, person, state, h_prev, TO_GO)
    # The grid's interpolation is the only error: 0.02 % here at 2.5 units.
    assert q.min() == pytest.approx(value, rel=1e-3)
    assert int(q[1] < q[0]) == decision


def test_the_interpolation_error_shrinks_with_the_grid():
    model = model_for("connection")
    person = PEOPLE["ignores the robot"]
    state, h_prev = START["mid-session, looking away"]
    value, _ = exact(model, person, state, h_prev, TO_GO)
    errors = [abs(tables_for("connection", person, spacing).q_values(
        TO_GO, state.x[0], state.x[1], 0, h_prev).min() - value) for spacing in (10.0, 2.5)]
    assert errors[1] < errors[0] / 4


def test_the_optimum_is_computed_for_the_session_person_goal_and_length():
    config = SessionConfig(goal="awkward", seconds=20, seed=2, kinematic=True, policy="optimal")
    model = config.model()
    from hri_sim.session.builder import policy_context
    policy = make_policy("optimal", policy_context(config, model, np.random.default_rng(0)))
    t = policy.tables
    assert t.steps == config.control_steps == 60
    assert t.model.goal.name == "awkward"
    assert t.person == PersonChain.ignoring_robot(0.2 * model.dt, 0.2 * model.dt, 0.5)


def test_the_same_seed_gives_the_same_optimal_session():
    config = SessionConfig(goal="connection", seconds=30, seed=7, kinematic=True, policy="optimal")
    a, b = run_session(config).summary(), run_session(config).summary()
    assert a["realised_cost"] == b["realised_cost"] and a["switches_per_min"] == b["switches_per_min"]


#: A person who responds to the robot (hri_sim.participants: ``reactive``), per second:
#: looks away more and back less while the robot looks at them.
REACTIVE = (("away_rate_robot_looking", 0.6), ("away_rate_robot_away", 0.15),
            ("back_rate_robot_looking", 0.1), ("back_rate_robot_away", 0.45))


def test_a_reactive_participants_optimum_is_computed_for_their_four_probabilities():
    config = SessionConfig(goal="connection", seconds=10, seed=2, kinematic=True, policy="optimal",
                           participant="reactive", participant_parameters=REACTIVE)
    model = config.model()
    from hri_sim.session.builder import policy_context
    person = make_policy("optimal", policy_context(config, model, np.random.default_rng(0))
                         ).tables.person
    rates = dict(REACTIVE)
    # Indexed by the robot's gaze of the step before: (not looked at, looked at).
    assert person.p_away == pytest.approx((rates["away_rate_robot_away"] * model.dt,
                                           rates["away_rate_robot_looking"] * model.dt), rel=1e-12)
    assert person.p_back == pytest.approx((rates["back_rate_robot_away"] * model.dt,
                                           rates["back_rate_robot_looking"] * model.dt), rel=1e-12)


OTHERS = ("mpc", "mpc-aware", "reciprocate", "aversion", "random", "always", "never")


@pytest.mark.slow
@pytest.mark.parametrize("participant", ["markov", "reactive"])
@pytest.mark.parametrize("goal", ["connection", "awkward"])
def test_on_the_same_participants_no_policy_costs_less_than_the_optimum(goal, participant):
    person = {} if participant == "markov" else dict(participant=participant,
                                                     participant_parameters=REACTIVE)
    costs = {}
    for policy in ("optimal",) + OTHERS:
        costs[policy] = np.mean([run_session(SessionConfig(
            goal=goal, seconds=60, seed=seed, kinematic=True, policy=policy, **person)).summary()
            ["realised_cost"] for seed in range(8)])
    assert all(costs["optimal"] <= costs[p] for p in OTHERS), costs


def test_the_optimum_needs_the_person_and_the_sessions_length():
    model = model_for("connection")
    with pytest.raises(PolicyError, match="needs the person's gaze model"):
        make_policy("optimal", PolicyContext(model=model, rng=np.random.default_rng(0),
                                             human_switch_rate=0.2))


@pytest.mark.parametrize("kwargs, message", [
    (dict(p_away=(0.1, 1.5), p_back=(0.1, 0.1)), "p_away: expected a probability"),
    (dict(p_away=(0.1,), p_back=(0.1, 0.1)), "expected two probabilities"),
    (dict(p_away=(0.1, 0.1), p_back=(0.1, float("nan"))), "p_back: expected a probability")])
def test_a_person_chain_of_no_probabilities_is_refused(kwargs, message):
    with pytest.raises(InvalidInput, match=message):
        PersonChain(**kwargs)


def test_a_session_beyond_the_computed_length_or_of_no_steps_is_refused():
    model = model_for("connection")
    with pytest.raises(InvalidInput, match="steps: expected a whole number"):
        solve(model, PEOPLE["ignores the robot"], 0)
    with pytest.raises(InvalidInput, match="grid connection: expected a positive spacing"):
        Grid(connection=0.0)
