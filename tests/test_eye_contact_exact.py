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


def test_at_duration_equal_to_threshold_either_staring_flag_is_allowed():
    model = model_for("awkward")
    start = SolveInput(connection=36.0, awkwardness=10.0, duration=6.0, threshold=6.0,
                       human_gaze=0, switched=0)
    plan = ExactMPC(model).solve(start)
    either = min(rollout(model, start, g, staring_at_start=s).cost
                 for g in itertools.product((0, 1), repeat=7) for s in (0, 1))
    assert plan.cost == pytest.approx(either, rel=1e-12)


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
