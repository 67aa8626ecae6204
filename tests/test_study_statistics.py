"""The study's statistics: intervals of fractions within 0-1 and with their stated
coverage, none from too few, the between-condition effect sizes and the
multiple-comparison correction."""

import math

import numpy as np
import pytest
from scipy import stats

from study.analysis import (
    FRACTION_METHOD,
    FRACTIONS,
    MEASURES,
    T_METHOD,
    analyse,
    compare,
    describe,
    mean_interval,
)

# Fractions piled against a bound: a Student t interval of these runs past it.
NEAR_ONE = [1.0, 1.0, 1.0, 0.97, 0.55]
NEAR_ZERO = [0.0, 0.0, 0.02, 0.0, 0.41]


@pytest.mark.parametrize("values", [NEAR_ONE, NEAR_ZERO])
def test_a_fractions_interval_stays_within_0_and_1_where_a_t_interval_would_not(values):
    t_low, t_high = describe(values)["ci95"]
    assert t_low < 0 or t_high > 1                     # the old interval leaves 0-100 %
    d = describe(values, fraction=True)
    low, high = d["ci95"]
    assert 0 <= low <= d["mean"] <= high <= 1
    assert d["ci95_method"] == FRACTION_METHOD


def test_a_fractions_interval_in_the_summary_is_the_clipped_t_interval():
    rng = np.random.default_rng(3)
    for values in [NEAR_ONE, NEAR_ZERO, *rng.beta(3.3, 1.2, (5, 6)), *rng.beta(9, 9, (5, 24))]:
        low, high = mean_interval(values, fraction=True)
        assert describe(values, fraction=True)["ci95"] == pytest.approx([low, high], abs=1e-12)


# Beta distributions fitted (method of moments) to the per-participant fractions of the
# paired policy study (`--policies mpc,mpc-aware,aversion,reciprocate,random --seed 0
# --kinematic`): the person's gaze (9, 9), mutual gaze (12, 14), the MPC's eye contact
# under connection (150, 35), the random policy's (8, 2) and (3.3, 1.2), staring under
# awkward (2.3, 4.3), mutual gaze under awkward (2, 7.7); and the uniform (1, 1).
STUDY_LIKE_BETAS = [(9, 9), (12, 14), (150, 35), (8, 2), (3.3, 1.2), (2.3, 4.3), (2, 7.7), (1, 1)]
COVERAGE_SAMPLES = 20_000        # Monte Carlo SE of a coverage near 0.95: 0.0015


def _coverage(a: float, b: float, n: int, seed: int) -> float:
    """The share of COVERAGE_SAMPLES samples of n Beta(a, b) values whose fraction
    interval holds the true mean a / (a + b)."""
    samples = np.random.default_rng(seed).beta(a, b, (COVERAGE_SAMPLES, n))
    low, high = mean_interval(samples, fraction=True)
    mean = a / (a + b)
    return float(np.mean((low <= mean) & (mean <= high)))


# The stated tolerance: within 3 points of 95 % at n = 6, 2 points at n = 24 (the t
# interval's own shortfall on skewed shapes). The percentile bootstrap that was used
# before covered 85-87 % at n = 6 and 92.6-94.2 % at n = 24 on these shapes (4000
# samples, 1999 resamples), and fails it.
@pytest.mark.parametrize("n, tolerance", [(6, 0.03), (24, 0.02)])
@pytest.mark.parametrize("a, b", STUDY_LIKE_BETAS)
def test_a_fractions_95_percent_interval_covers_the_mean_95_percent_of_the_time(a, b, n, tolerance):
    assert _coverage(a, b, n, seed=n) == pytest.approx(0.95, abs=tolerance)


@pytest.mark.parametrize("n, documented", [(6, 0.89), (24, 0.93)])
def test_for_a_fraction_piled_against_0_the_interval_covers_what_analysis_says(n, documented):
    """Beta(1, 60), like the aversion policy's staring (a quarter of its participants 0):
    the shortfall that study/analysis.py states, at about 89 % and 93 %."""
    assert _coverage(1, 60, n, seed=n) == pytest.approx(documented, abs=0.01)


@pytest.mark.parametrize("n", [1, 2])
@pytest.mark.parametrize("fraction", [True, False])
def test_fewer_than_three_values_give_no_interval(n, fraction):
    d = describe([0.2, 0.4][:n], fraction=fraction)
    assert d["ci95"] == [None, None] and d["ci95_method"].startswith("none")


def test_the_comparison_gives_the_welch_interval_and_hedges_g():
    a, b = np.array([0.9, 0.8, 0.95, 0.7, 0.85]), np.array([0.5, 0.6, 0.4, 0.7])
    c = compare(a, b)
    welch = stats.ttest_ind(a, b, equal_var=False).confidence_interval(0.95)
    assert c["difference_ci95"] == pytest.approx([welch.low, welch.high], abs=1e-12)
    assert c["difference_ci95"][0] < c["difference"] < c["difference_ci95"][1]
    df = a.size + b.size - 2
    # Hedges' approximation J ~ 1 - 3 / (4 df - 1) agrees with the exact factor to 1e-3 here.
    assert c["hedges_g"] == pytest.approx(c["cohens_d"] * (1 - 3 / (4 * df - 1)), rel=1e-3)
    assert abs(c["hedges_g"]) < abs(c["cohens_d"])


def test_the_between_comparison_corrects_every_measures_p_by_benjamini_hochberg():
    rng = np.random.default_rng(5)
    rows = [{"condition": c, **{m: float(rng.uniform(0.1, 0.9) + (0.2 if c == "connection" and
                                                                  m == "staring" else 0))
                                for m in MEASURES}}
            for c in ("connection", "awkward") for _ in range(6)]
    between = analyse(rows, ("connection", "awkward"))["between"]
    tests = [between[m] for m in MEASURES]
    raw = np.array([t["welch_p"] for t in tests])
    # Benjamini-Hochberg by hand: p_(i) m / i, made monotone from the largest down.
    order = np.argsort(raw)
    by_hand = np.minimum.accumulate((raw[order] * len(raw) / np.arange(1, len(raw) + 1))[::-1])[::-1]
    expected = np.empty_like(raw)
    expected[order] = np.minimum(by_hand, 1)
    assert [t["welch_p_bh"] for t in tests] == pytest.approx(expected, abs=1e-12)
    assert all(t["welch_p_bh"] >= t["welch_p"] for t in tests)
    assert all(t["mann_whitney_p_bh"] >= t["mann_whitney_p"] for t in tests)
    summary = analyse(rows, ("connection", "awkward"))["conditions"]["connection"]
    for m in MEASURES:
        assert summary[m]["ci95_method"] == (FRACTION_METHOD if m in FRACTIONS else T_METHOD)
        assert not any(v is None or math.isnan(v) for v in summary[m]["ci95"])


def _bh(p) -> np.ndarray:
    """Benjamini-Hochberg by hand: p_(i) m / i, made monotone from the largest down."""
    raw = np.asarray(p, dtype=float)
    order = np.argsort(raw)
    ranked = np.minimum.accumulate((raw[order] * len(raw) / np.arange(1, len(raw) + 1))[::-1])[::-1]
    out = np.empty_like(raw)
    out[order] = np.minimum(ranked, 1)
    return out


def test_a_measure_identical_to_another_in_every_row_is_counted_once_by_the_correction():
    """As in a kinematic study, where the realised eye contact is the commanded gaze."""
    rng = np.random.default_rng(8)
    rows = [{"condition": c, **{m: float(rng.uniform(0.1, 0.9) + (0.15 if c == "connection" else 0))
                                for m in MEASURES}}
            for c in ("connection", "awkward") for _ in range(6)]
    for r in rows:
        r["robot_eye_contact_realised"] = r["robot_gaze_commanded"]
    between = analyse(rows, ("connection", "awkward"))["between"]
    assert between["merged"] == {"robot_eye_contact_realised": "robot_gaze_commanded"}
    distinct = [m for m in MEASURES if m != "robot_eye_contact_realised"]
    assert between["family"] == distinct
    for key in ("welch_p", "mann_whitney_p"):
        expected = _bh([between[m][key] for m in distinct])
        assert [between[m][key + "_bh"] for m in distinct] == pytest.approx(expected, abs=1e-12)
        assert between["robot_eye_contact_realised"][key + "_bh"] == \
            between["robot_gaze_commanded"][key + "_bh"]
    assert between["robot_eye_contact_realised"]["same_as"] == "robot_gaze_commanded"


def test_measures_that_differ_in_one_row_are_both_in_the_family():
    rng = np.random.default_rng(8)
    rows = [{"condition": c, **{m: float(rng.uniform(0.1, 0.9)) for m in MEASURES}}
            for c in ("connection", "awkward") for _ in range(6)]
    for r in rows:
        r["robot_eye_contact_realised"] = r["robot_gaze_commanded"]
    rows[-1]["robot_eye_contact_realised"] -= 0.01          # one session's lids closed a step
    between = analyse(rows, ("connection", "awkward"))["between"]
    assert between["merged"] == {} and between["family"] == list(MEASURES)


def _stacks():
    """Replicate studies as `hri-sim power` stacks them: continuous, tied, constant and
    separated samples, 9 participants each."""
    rng = np.random.default_rng(11)
    a, b = rng.normal(size=(6, 9)), rng.normal(0.5, 1.3, (6, 9))
    a[1], b[1] = np.round(a[1]), np.round(b[1])           # ties
    a[2] = b[2] = 0.25                                    # constant and equal
    a[3], b[3] = np.ones(9), np.zeros(9)                  # always against never
    b[4] = a[4]                                           # identical pairs
    a[5, :4] = b[5, :4]                                   # some zero differences
    return a, b


@pytest.mark.parametrize("name", ["welch", "mann-whitney", "paired-t", "wilcoxon"])
def test_a_stack_of_studies_gets_each_studys_own_p_value(name):
    """`hri-sim power` tests many replicate studies in one call: each row's p is the one
    that row gets alone, as compare and compare_paired see it."""
    from study.analysis import ARM_TESTS, compare_paired
    a, b = _stacks()
    stacked = ARM_TESTS[name].p_values(a, b)
    key = {"welch": "welch_p", "mann-whitney": "mann_whitney_p", "paired-t": "paired_t_p",
           "wilcoxon": "wilcoxon_p"}[name]
    for row, p in enumerate(stacked):
        alone = (compare if ARM_TESTS[name].design == "between" else compare_paired)(a[row], b[row])
        assert (alone[key] is None and math.isnan(p)) or alone[key] == p, (row, alone[key], p)


def test_the_stacked_effect_sizes_are_the_comparisons():
    from study.analysis import cohens_d, cohens_dz, compare_paired
    a, b = _stacks()
    d, d_z = cohens_d(a, b), cohens_dz(a, b)
    for row in range(a.shape[0]):
        for value, expected in ((d[row], compare(a[row], b[row])["cohens_d"]),
                                (d_z[row], compare_paired(a[row], b[row])["cohens_dz"])):
            assert (expected is None and math.isnan(value)) or value == expected
