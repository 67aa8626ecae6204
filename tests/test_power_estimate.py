"""The power estimate and its interval, against powers known analytically: the pool's
draws are unbiased, the interval covers the power as often as it says, and the tests
are the study's (synthetic normal measures: no sessions, so these run in a moment)."""

import math

import numpy as np
import pytest
from scipy import stats

from study.mixed_model import arm_effect_test, mixed_p_values
from study.power_estimate import power_interval, replicate_draws, run_replicates
from study.power_plan import PowerPlan, parse_arms

ALPHA = 0.05


def welch_power(n: int, delta: float, alpha: float = ALPHA, grid: int = 400) -> float:
    """Welch's t-test's power for two normal groups of n with SD 1 and means delta apart:
    the rejection probability given both sample variances, integrated over their chi-square
    distributions on an equal-probability grid (the test's df depends on them)."""
    q = (np.arange(grid) + 0.5) / grid
    var = stats.chi2.ppf(q, n - 1) / (n - 1)
    v1, v2 = np.meshgrid(var, var)
    se = np.sqrt((v1 + v2) / n)
    df = (v1 + v2) ** 2 * (n - 1) / (v1 ** 2 + v2 ** 2)
    c = stats.t.ppf(1 - alpha / 2, df) * se
    sd = math.sqrt(2 / n)
    return float(np.mean(stats.norm.cdf((-c - delta) / sd) + stats.norm.sf((c - delta) / sd)))


def paired_t_power(n: int, d_z: float, alpha: float = ALPHA) -> float:
    """The paired t-test's power: the noncentral t with n - 1 df and ncp d_z sqrt(n)."""
    c, ncp = stats.t.ppf(1 - alpha / 2, n - 1), d_z * math.sqrt(n)
    return float(stats.nct.sf(c, n - 1, ncp) + stats.nct.cdf(-c, n - 1, ncp))


def synthetic_pool(plan: PowerPlan, shift: float, seed: int) -> np.ndarray:
    """(2, pool) values of a measure with a known normal shift: between, N(0, 1) against
    N(-shift, 1); within, a participant's level N(0, 1) plus N(0, 1/2) noise per arm, so
    that the paired difference is N(shift, 1)."""
    rng = np.random.default_rng([seed, 7])
    if plan.design == "between":
        return np.stack([rng.normal(0, 1, plan.pool), rng.normal(-shift, 1, plan.pool)])
    person = rng.normal(0, 1, plan.pool)
    noise = math.sqrt(0.5)
    return np.stack([person + rng.normal(0, noise, plan.pool),
                     person - shift + rng.normal(0, noise, plan.pool)])


CASES = [("between", "welch", 0.6, welch_power), ("within", "paired-t", 0.45, paired_t_power)]


def check_the_default_scheme(design, test, shift, analytic, replicates, analyses=120):
    """Many analyses (one pool and its replicate studies each, the default scheme) of a
    measure whose power is known: their mean is the power, and their 95 % intervals
    cover it about 95 % of the time. Returns how often the binomial interval, which
    forgets that replicate studies of one block share sessions, covered it."""
    sizes = (8, 32)
    truth = {n: analytic(n, shift) for n in sizes}
    assert 0.15 < truth[8] < truth[32] < 0.85          # where a pool's luck matters most
    estimates, covered, covered_binomial = {n: [] for n in sizes}, dict.fromkeys(sizes, 0), \
        dict.fromkeys(sizes, 0)
    for seed in range(analyses):
        plan = PowerPlan(arms=parse_arms("a=mpc,b=mpc", "connection"), design=design, test=test,
                         sizes=sizes, replicates=replicates, seed=seed, kinematic=True)
        values = synthetic_pool(plan, shift, seed)
        draws = replicate_draws(plan)
        for n in sizes:
            result = run_replicates(test, design, plan.contrasts(), n, 0, values, draws[:, :, :n])
            rejected = np.array([p is not None and p < ALPHA for p in result["p"]])
            kg = power_interval(rejected, np.arange(replicates) % plan.blocks)
            binomial = power_interval(rejected, np.arange(replicates))
            estimates[n].append(kg["power"])
            covered[n] += kg["ci"][0] <= truth[n] <= kg["ci"][1]
            covered_binomial[n] += binomial["ci"][0] <= truth[n] <= binomial["ci"][1]
    for n in sizes:
        mean, se = np.mean(estimates[n]), np.std(estimates[n], ddof=1) / math.sqrt(analyses)
        assert abs(mean - truth[n]) < 4 * se, (n, mean, truth[n], se)
        # 95 % expected; 0.88 is 3.5 binomial SDs below it at 120 analyses.
        assert covered[n] / analyses >= 0.88, (n, covered[n] / analyses)
    return {n: covered_binomial[n] / analyses for n in sizes}


@pytest.mark.parametrize("design, test, shift, analytic", CASES)
def test_the_default_pool_gives_the_analytic_power_unbiased_with_an_interval_that_covers_it(
        design, test, shift, analytic):
    check_the_default_scheme(design, test, shift, analytic, replicates=200)


@pytest.mark.slow
@pytest.mark.parametrize("design, test, shift, analytic", CASES)
def test_at_1000_replicates_the_interval_still_covers_where_the_binomial_one_would_not(
        design, test, shift, analytic):
    """The default replicate count: the pool's own luck, not the replicates, limits the
    precision at the largest N, and the interval says so; the binomial interval would
    cover the power little more than half the time there (the check can fail)."""
    binomial = check_the_default_scheme(design, test, shift, analytic, replicates=1000)
    assert binomial[32] < 0.8, binomial


def test_independent_replicates_get_the_clopper_pearson_interval():
    rejected = np.zeros(200, dtype=bool)
    rejected[:37] = True
    got = power_interval(rejected, np.arange(200))
    exact = stats.binomtest(37, 200).proportion_ci(0.95, method="exact")
    assert got["ci"] == pytest.approx([exact.low, exact.high], rel=1e-9)
    assert got["power"] == 37 / 200 and got["effective_replicates"] == 200


@pytest.mark.parametrize("hits, bound", [(0, 0), (120, 1)])
def test_no_rejection_or_all_give_an_interval_that_reaches_the_bound(hits, bound):
    rejected = np.arange(120) < hits
    got = power_interval(rejected, np.arange(120) % 24)
    assert got["power"] == bound and got["ci"][bound] == bound
    assert 0 < got["ci"][1 - bound] < 1 and abs(got["ci"][1 - bound] - bound) < 0.05


def test_blocks_that_disagree_widen_the_interval_beyond_the_binomial():
    blocks = np.arange(400) % 20
    rejected = blocks < 10                      # half the blocks reject every time
    clustered = power_interval(rejected, blocks)
    binomial = power_interval(rejected, np.arange(400))
    assert clustered["power"] == binomial["power"] == 0.5
    assert clustered["effective_replicates"] < 25
    assert clustered["ci"][1] - clustered["ci"][0] > 3 * (binomial["ci"][1] - binomial["ci"][0])


@pytest.mark.parametrize("design", ["between", "within"])
def test_a_replicate_study_draws_from_its_own_block_and_never_a_session_twice(design):
    plan = PowerPlan(arms=parse_arms("mpc", "connection,awkward"), design=design,
                     test="welch" if design == "between" else "paired-t", sizes=(4, 10),
                     replicates=60, pool=95, seed=3, kinematic=True)
    draws = replicate_draws(plan)
    assert draws.shape == (60, 2 if design == "between" else 1, 10)
    bounds = plan.block_bounds()
    assert plan.blocks == 2 and bounds == [(0, 48), (48, 95)]
    for r, rows in enumerate(draws):
        start, stop = bounds[r % plan.blocks]
        for row in rows:
            assert len(set(row.tolist())) == row.size and start <= row.min() and row.max() < stop
    assert np.array_equal(draws, replicate_draws(plan))              # same seed, same draws
    from dataclasses import replace
    assert not np.array_equal(draws, replicate_draws(replace(plan, seed=4)))


def test_the_default_pool_is_100_times_the_largest_n_in_blocks_of_4_times_it():
    plan = PowerPlan(arms=parse_arms("mpc", "connection,awkward"), kinematic=True)
    assert plan.sizes == (8, 12, 16, 24, 32, 48, 64, 96)
    assert plan.pool == 9600 and plan.blocks == 25
    assert {b - a for a, b in plan.block_bounds()} == {384}


def test_the_mixed_model_of_two_arms_is_the_paired_t_test():
    rng = np.random.default_rng(2)
    person = rng.normal(0, 1, 12)
    values = np.stack([person + rng.normal(0, 0.5, 12), person + 0.4 + rng.normal(0, 0.5, 12)])
    got = arm_effect_test(values)
    paired = stats.ttest_rel(values[1], values[0])
    assert got["df"] == [1, 11]
    assert got["f"] == pytest.approx(paired.statistic ** 2, rel=1e-4)
    assert got["p"] == pytest.approx(paired.pvalue, rel=1e-3)
    assert got["coefficients"][0] == pytest.approx(np.mean(values[1] - values[0]), rel=1e-6)


def test_a_mixed_model_that_cannot_be_fitted_is_undefined_not_significant():
    assert arm_effect_test(np.ones((3, 6)))["p"] is None
    assert np.isnan(mixed_p_values(np.ones((2, 1, 5)))[0])


@pytest.mark.slow
def test_the_mixed_models_type_one_error_is_alpha_with_three_arms_at_n_8():
    """statsmodels' own z p values reject a true null about 9 % of the time here; the
    F test with between-within degrees of freedom, 5 %."""
    rng = np.random.default_rng(5)
    studies = 400
    person = rng.normal(0, 1, (studies, 8))
    values = person[None] + rng.normal(0, 1, (3, studies, 8))
    p = mixed_p_values(values)
    rate = np.mean(p < ALPHA)
    low, high = stats.binomtest(int(np.sum(p < ALPHA)), studies).proportion_ci(0.999, "exact")
    assert low <= ALPHA <= high, rate
