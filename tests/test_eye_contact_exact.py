"""The exact backend is the true optimum of the spec's horizon model."""

import itertools

import numpy as np
import pytest

from controllers.errors import InvalidInput
from controllers.eye_contact import SolveInput, make_mpc, model_for, rollout
from controllers.eye_contact.exact import ExactMPC
from tests.conftest import random_solve_inputs


@pytest.mark.parametrize("goal", ["connection", "awkward"])
@pytest.mark.parametrize("horizon", [3, 5, 8])
@pytest.mark.parametrize("method", ["tables", "prefixes"])
def test_exact_equals_brute_force_over_the_step_by_step_rollout(goal, horizon, method):
    model = model_for(goal, horizon=horizon, control_horizon=min(3, horizon - 1))
    solver = ExactMPC(model, method=method)
    for start in random_solve_inputs(seed=horizon, n=25):
        brute = min(rollout(model, start, g).cost
                    for g in itertools.product((0, 1), repeat=horizon - 1))
        plan = solver.solve(start)
        assert plan.cost == pytest.approx(brute, rel=1e-12, abs=1e-9)
        again = rollout(model, start, plan.robot_gaze)
        assert again.cost == pytest.approx(plan.cost, rel=1e-12, abs=1e-9)
        np.testing.assert_allclose(plan.predicted, again.x, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("horizon", [9, 12, 16])
def test_tables_and_prefixes_give_the_same_plans(horizon):
    model = model_for("awkward", horizon=horizon)
    tables, prefixes = ExactMPC(model, "tables"), ExactMPC(model, "prefixes")
    for start in random_solve_inputs(seed=100 + horizon, n=10):
        a, b = tables.solve(start), prefixes.solve(start)
        assert a.cost == pytest.approx(b.cost, rel=1e-12)
        assert a.robot_gaze == b.robot_gaze
        np.testing.assert_allclose(a.predicted, b.predicted, rtol=1e-12)


def test_all_costs_lists_every_plan_with_its_rollout_cost():
    model = model_for("connection", horizon=6)
    start = random_solve_inputs(seed=7, n=1)[0]
    for method in ("tables", "prefixes"):
        gaze, cost = ExactMPC(model, method).all_costs(start)
        assert gaze.shape == (32, 5) and len({tuple(g) for g in gaze}) == 32
        for g, c in zip(gaze, cost):
            assert c == pytest.approx(rollout(model, start, tuple(g)).cost, rel=1e-12)


def brute_force_with_ties(model, start):
    """The optimum over every plan and every staring choice at ties (slow reference)."""
    T = model.horizon - 1
    return min(rollout(model, start, g, staring=s).cost
               for g in itertools.product((0, 1), repeat=T)
               for s in itertools.product((0, 1), repeat=T))


# d_0 == z_0 at the start; and d_1 = 3 + 1/3 == z_1 = 4/12 + 3 one step in (on the
# 1/3 s grid such ties are exact, up to rounding).
TIE_STATES = [
    SolveInput(connection=36.0, awkwardness=10.0, duration=6.0, threshold=6.0, human_gaze=0, switched=0),
    SolveInput(connection=4.0, awkwardness=10.0, duration=3.0, threshold=10.0, human_gaze=1, switched=0),
]


@pytest.mark.parametrize("start", TIE_STATES, ids=["at_start", "one_step_in"])
@pytest.mark.parametrize("method", ["tables", "prefixes"])
def test_at_a_tie_either_staring_flag_is_allowed(start, method):
    model = model_for("awkward", horizon=6)
    plan = ExactMPC(model, method).solve(start)
    assert plan.cost == pytest.approx(brute_force_with_ties(model, start), rel=1e-12)


def test_ties_are_branched_at_every_step_not_only_the_first():
    model = model_for("connection", horizon=8)
    start = TIE_STATES[1]
    plan = ExactMPC(model).solve(start)
    no_branching = min(rollout(model, start, g).cost for g in itertools.product((0, 1), repeat=7))
    assert plan.cost < no_branching


def test_the_plan_reacts_to_the_goal():
    # The person looks at the robot: connection reciprocates, awkward looks away.
    start = SolveInput(connection=20.0, awkwardness=5.0, duration=0.0, threshold=4.0,
                       human_gaze=1, switched=0)
    assert make_mpc(model_for("connection")).solve(start).robot_gaze[0] == 1
    assert make_mpc(model_for("awkward")).solve(start).robot_gaze[0] == 0


@pytest.mark.parametrize("horizon", [17, 20])
def test_exact_refuses_horizons_beyond_16(horizon):
    with pytest.raises(InvalidInput, match="horizon"):
        make_mpc(model_for("connection", horizon=horizon), "exact")


@pytest.mark.parametrize("field, value", [("connection", float("nan")), ("awkwardness", float("inf")),
                                          ("duration", -1.0), ("human_gaze", 2), ("switched", 0.5),
                                          ("threshold", "3")])
def test_solve_input_names_the_bad_field(field, value):
    fields = dict(connection=1.0, awkwardness=1.0, duration=0.0, threshold=3.0, human_gaze=0,
                  switched=0)
    fields[field] = value
    with pytest.raises(InvalidInput, match=field):
        SolveInput(**fields)
