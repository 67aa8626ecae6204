"""The study's statistics: per condition, and between the two conditions."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy import stats

#: The measures compared between conditions (columns of participants.csv).
MEASURES = ("robot_gaze_commanded", "robot_eye_contact_realised", "human_gaze", "mutual_gaze",
            "staring", "switches_per_min", "final_connection", "final_awkwardness")


#: Measures that are fractions of a session (0-1): their t intervals are clipped to 0-1.
FRACTIONS = frozenset({"robot_gaze_commanded", "robot_eye_contact_realised", "human_gaze",
                       "mutual_gaze", "staring", "perception_accuracy_same_step",
                       "perception_accuracy_previous_step"})
#: Fewer participants per group than this: no interval is given (or drawn).
MIN_INTERVAL_N = 3
T_METHOD = "Student t interval of the mean"
# A fraction's statistic is the mean over participants of one value each in 0-1 (a
# session's share of steps): a mean of continuous values, the participant the unit.
# Wilson or logit intervals are for counts of independent trials, which a session's
# autocorrelated steps are not. A bootstrap resamples a distribution with (n - 1) / n
# of the sample's variance: in a seeded simulation from Beta distributions like the
# study's and three others (4000 samples each, 1999 resamples), the percentile
# bootstrap covered 81-89 % at n = 6 (91-94 % at n = 24) and BCa 83-91 % (92-95 %),
# the t interval 93-95 % on the study-like shapes. Clipping it to 0-1 removes only
# impossible means, so its coverage is the t interval's. For fractions piled against
# 0 or 1 (Beta(1, 60), like a rare staring) it covers about 89 % at n = 6 and 93 % at
# n = 24, and neither bootstrap does better. tests/test_study_statistics.py.
FRACTION_METHOD = "Student t interval of the mean, clipped to 0-1"


def interval_method(measure: str) -> str:
    """How the 95 % interval of a measure's mean is made."""
    return FRACTION_METHOD if measure in FRACTIONS else T_METHOD


def mean_interval(samples, fraction: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The 95 % Student t interval of the mean along the last axis (n >= 2), clipped to
    0-1 for a fraction; vectorised over the other axes."""
    a = np.asarray(samples, dtype=float)
    n = a.shape[-1]
    mean = a.mean(axis=-1)
    half = stats.t.ppf(0.975, n - 1) * a.std(axis=-1, ddof=1) / math.sqrt(n)
    low, high = mean - half, mean + half
    if fraction:
        low, high = np.clip(low, 0.0, 1.0), np.clip(high, 0.0, 1.0)
    return low, high


def describe(values, fraction: bool = False) -> dict:
    """Mean, SD (n-1), and the 95 % confidence interval of the mean (Student t; for a
    fraction clipped to 0-1, see FRACTION_METHOD); null below MIN_INTERVAL_N."""
    a = np.asarray(values, dtype=float)
    n = a.size
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return _describe(a, n, fraction)


def _describe(a: np.ndarray, n: int, fraction: bool) -> dict:
    mean = float(a.mean()) if n else math.nan
    sd = float(a.std(ddof=1)) if n > 1 else math.nan
    low = high = math.nan
    if n >= MIN_INTERVAL_N:
        low, high = (float(v) for v in mean_interval(a, fraction))
    # Undefined statistics (one participant: no SD; too few: no interval) are null, not NaN.
    return {"n": n, "mean": _finite(mean), "sd": _finite(sd),
            "ci95": [_finite(low), _finite(high)],
            "ci95_method": (FRACTION_METHOD if fraction else T_METHOD)
            if n >= MIN_INTERVAL_N else f"none: fewer than {MIN_INTERVAL_N} values"}


def compare(a, b) -> dict:
    """Welch's t with the difference's 95 % CI, Mann-Whitney U (two-sided), Cohen's d
    (pooled SD) and Hedges' g (d corrected for small samples) of a against b."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        # Tiny or constant samples (a 2-participant pilot, a statistic that is 0 for
        # everyone) make scipy warn; the undefined results are reported as null.
        warnings.simplefilter("ignore", RuntimeWarning)
        welch = welch_test(a, b)
        mwu = mann_whitney_test(a, b)
        ci = welch.confidence_interval(0.95) if min(a.size, b.size) > 1 else None
    d = float(cohens_d(a, b))
    dof = a.size + b.size - 2
    return {"difference": float(a.mean() - b.mean()),
            "difference_ci95": [_finite(ci.low), _finite(ci.high)] if ci else [None, None],
            "welch_t": _finite(welch.statistic), "welch_df": _finite(getattr(welch, "df", math.nan)),
            "welch_p": _finite(welch.pvalue),
            "mann_whitney_u": _finite(mwu.statistic), "mann_whitney_p": _finite(mwu.pvalue),
            "cohens_d": _finite(d), "hedges_g": _finite(d * hedges_correction(dof))}


# -- The tests themselves, vectorised ---------------------------------------------------
# Each takes two arrays whose last axis is the participants, with any leading axes (the
# replicate studies of `hri-sim power`), and returns scipy's result: a study's summary
# and a power analysis apply the very same test (tests/test_study_statistics.py checks
# that a row of a stack gets the p value the row gets alone).

def welch_test(a, b):
    """Welch's unequal-variance t-test of a against b, two-sided (scipy.stats.ttest_ind)."""
    return stats.ttest_ind(a, b, equal_var=False, axis=-1)


def mann_whitney_test(a, b):
    """The Mann-Whitney U test of a against b, two-sided (scipy's method "auto": exact
    for small samples without ties, else the normal approximation with tie correction)."""
    return stats.mannwhitneyu(a, b, alternative="two-sided", axis=-1)


def paired_t_test(a, b):
    """The paired t-test of a against b, two-sided (scipy.stats.ttest_rel)."""
    return stats.ttest_rel(a, b, axis=-1)


def wilcoxon_test(a, b):
    """The Wilcoxon signed-rank test of a against b, two-sided (scipy.stats.wilcoxon:
    exact for small samples, zero differences dropped as scipy does by default)."""
    return stats.wilcoxon(a, b, axis=-1)


def cohens_d(a, b) -> np.ndarray:
    """Cohen's d of a against b along the last axis: the difference of the means over
    the pooled SD (n - 1); NaN where the pooled SD is 0 or undefined."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    dof = a.shape[-1] + b.shape[-1] - 2
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        spread = (a.shape[-1] - 1) * a.var(axis=-1, ddof=1) + (b.shape[-1] - 1) * b.var(axis=-1, ddof=1)
        pooled = np.sqrt(spread / dof) if dof > 0 else np.full(np.shape(spread), math.nan)
        d = (a.mean(axis=-1) - b.mean(axis=-1)) / pooled
    return np.where(pooled > 0, d, math.nan)


def cohens_dz(a, b) -> np.ndarray:
    """The paired effect size d_z = mean(a - b) / SD(a - b) along the last axis; NaN
    where the SD is 0 or undefined (fewer than two pairs)."""
    diff = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        sd = diff.std(axis=-1, ddof=1) if diff.shape[-1] > 1 else \
            np.full(diff.shape[:-1], math.nan)
        d_z = diff.mean(axis=-1) / sd
    return np.where(sd > 0, d_z, math.nan)


@dataclass(frozen=True)
class ArmTest:
    """A test of the difference between two arms of a study, as `hri-sim power` names it."""

    name: str
    design: str         # "between": independent groups; "within": paired by participant
    description: str
    test: Callable      # (a, b) -> scipy's result, vectorised along the last axis

    def p_values(self, a, b) -> np.ndarray:
        """The two-sided p value of each row of a against the same row of b (NaN where
        the test is undefined: constant or too few values)."""
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)
            warnings.simplefilter("ignore", UserWarning)
            try:
                return np.asarray(self.test(a, b).pvalue, dtype=float)
            except ValueError:
                return np.full(np.shape(a)[:-1], math.nan)


#: The two-arm tests a study applies (compare, compare_paired), by name.
ARM_TESTS: dict[str, ArmTest] = {t.name: t for t in (
    ArmTest("welch", "between", "Welch's t-test (unequal variances), two-sided", welch_test),
    ArmTest("mann-whitney", "between", "the Mann-Whitney U test, two-sided", mann_whitney_test),
    ArmTest("paired-t", "within", "the paired t-test, two-sided", paired_t_test),
    ArmTest("wilcoxon", "within", "the Wilcoxon signed-rank test, two-sided", wilcoxon_test),
)}


def hedges_correction(dof: int) -> float:
    """Hedges' exact small-sample factor J(df) = Γ(df/2) / (√(df/2) Γ((df-1)/2)) (Hedges 1981)."""
    if dof < 2:
        return math.nan
    from scipy.special import gammaln
    return math.exp(gammaln(dof / 2) - gammaln((dof - 1) / 2)) / math.sqrt(dof / 2)


#: The multiple-comparison correction over a family of tests.
CORRECTION = "Benjamini-Hochberg (scipy.stats.false_discovery_control)"


def correct(entries: list[dict], key: str) -> None:
    """Add key + "_bh", the Benjamini-Hochberg adjusted p, to every entry of one family
    of tests (undefined p values stay null and are not counted)."""
    tested = [e for e in entries if e.get(key) is not None]
    if not tested:
        for e in entries:
            e[key + "_bh"] = None
        return
    adjusted = stats.false_discovery_control([e[key] for e in tested], method="bh")
    for e in entries:
        e[key + "_bh"] = None
    for e, q in zip(tested, adjusted):
        e[key + "_bh"] = float(q)


def _finite(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def identical_measures(rows: list[dict], measures: tuple[str, ...]) -> dict[str, str]:
    """{measure: an earlier measure whose column it equals in every row}: the same
    numbers test the same hypothesis (in a kinematic study the realised eye contact
    is the commanded gaze)."""
    columns = {m: np.asarray([r[m] for r in rows], dtype=float) for m in measures}
    same: dict[str, str] = {}
    for i, m in enumerate(measures):
        for earlier in measures[:i]:
            if np.array_equal(columns[m], columns[earlier], equal_nan=True):
                same[m] = earlier
                break
    return same


def analyse(rows: list[dict], conditions: tuple[str, ...]) -> dict:
    """summary.json of a study: per condition and, for two conditions, between them."""
    by = {c: [r for r in rows if r["condition"] == c] for c in conditions}
    out = {"participants": len(rows),
           "conditions": {c: {m: describe([r[m] for r in by[c]], m in FRACTIONS)
                              for m in MEASURES} for c in conditions}}
    if len(conditions) == 2:
        first, second = conditions
        tests = {m: compare([r[m] for r in by[first]], [r[m] for r in by[second]])
                 for m in MEASURES}
        # Each test over the measures is one family, corrected together; a measure
        # identical to another in every row is one hypothesis, counted once, and
        # reported with the adjusted p of the one it equals.
        same = identical_measures(by[first] + by[second], MEASURES)
        family = [t for m, t in tests.items() if m not in same]
        correct(family, "welch_p")
        correct(family, "mann_whitney_p")
        for m, kept in same.items():
            tests[m].update(same_as=kept, welch_p_bh=tests[kept]["welch_p_bh"],
                            mann_whitney_p_bh=tests[kept]["mann_whitney_p_bh"])
        out["between"] = {"contrast": f"{first} - {second}", "correction": CORRECTION,
                          "family": [m for m in MEASURES if m not in same],
                          "merged": same, **tests}
    return out


#: The measures compared between policies (the realised cost first: the goal itself).
POLICY_MEASURES = ("realised_cost", "realised_cost_per_min", "robot_gaze_commanded",
                   "robot_eye_contact_realised", "mutual_gaze", "staring", "switches_per_min",
                   "final_connection", "final_awkwardness")
REFERENCE_POLICY = "mpc"


def compare_paired(a, b) -> dict:
    """a against b, paired by participant: Wilcoxon signed-rank and the paired t-test
    (two-sided, scipy.stats), and the effect size d_z = mean(a - b) / SD(a - b)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    diff = a - b
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        # Identical policies (every difference 0) or a pilot of two: undefined, null.
        warnings.simplefilter("ignore", RuntimeWarning)
        warnings.simplefilter("ignore", UserWarning)
        t = paired_t_test(a, b)
        try:
            w = wilcoxon_test(a, b)
            w_stat, w_p = w.statistic, w.pvalue
        except ValueError:
            w_stat = w_p = math.nan
    d_z = float(cohens_dz(a, b))
    return {"n": int(diff.size), "difference": float(diff.mean()),
            "difference_ci95": describe(diff)["ci95"],
            "wilcoxon_w": _finite(w_stat), "wilcoxon_p": _finite(w_p),
            "paired_t": _finite(t.statistic), "paired_t_p": _finite(t.pvalue),
            "cohens_dz": _finite(d_z)}


def analyse_policies(rows: list[dict], conditions: tuple[str, ...],
                     policies: tuple[str, ...]) -> dict:
    """Per condition x policy, and each policy against the paper's MPC, paired."""
    out = {"policies": {}, "against_mpc": {}}
    for c in conditions:
        by = {pol: sorted((r for r in rows if r["condition"] == c and r["policy"] == pol),
                          key=lambda r: r["participant"]) for pol in policies}
        out["policies"][c] = {pol: {m: describe([r[m] for r in by[pol]], m in FRACTIONS)
                                    for m in POLICY_MEASURES} for pol in policies}
        if REFERENCE_POLICY not in policies:
            continue
        ref = by[REFERENCE_POLICY]
        out["against_mpc"][c] = {}
        for pol in policies:
            if pol == REFERENCE_POLICY:
                continue
            assert [r["participant"] for r in by[pol]] == [r["participant"] for r in ref]
            out["against_mpc"][c][pol] = {
                "contrast": f"{pol} - {REFERENCE_POLICY}",
                "realised_cost": compare_paired([r["realised_cost"] for r in by[pol]],
                                                [r["realised_cost"] for r in ref])}
    # Every policy against the MPC, in every condition: one family per test.
    family = [e["realised_cost"] for per in out["against_mpc"].values() for e in per.values()]
    correct(family, "paired_t_p")
    correct(family, "wilcoxon_p")
    if family:
        out["against_mpc_correction"] = CORRECTION
    return out


#: What the perception dimension compares, paired within participant.
PERCEPTION_MEASURES = ("robot_eye_contact_realised", "mutual_gaze", "realised_cost",
                       "perception_accuracy_same_step", "perception_accuracy_previous_step")


#: Every number the analyses read from a row (a finite number in every valid row).
ROW_MEASURES = tuple(dict.fromkeys((*MEASURES, *POLICY_MEASURES, *PERCEPTION_MEASURES)))


def analyse_perceptions(rows: list[dict], perceptions: tuple[str, ...]) -> dict:
    """Each perception against the first, paired by participant: per perception the
    measures' descriptions, and the paired differences from the reference."""
    by = {q: {r["participant"]: r for r in rows if r["perception"] == q} for q in perceptions}
    reference = perceptions[0]
    ids = sorted(set.intersection(*(set(v) for v in by.values())))
    out = {"reference": reference, "pairs": len(ids), "perceptions": {}}
    for q in perceptions:
        entry = {m: describe([by[q][i][m] for i in ids], m in FRACTIONS)
                 for m in PERCEPTION_MEASURES}
        if q != reference:
            entry["against_reference"] = {
                m: compare_paired([by[q][i][m] for i in ids], [by[reference][i][m] for i in ids])
                for m in ("robot_eye_contact_realised", "mutual_gaze", "realised_cost")}
        out["perceptions"][q] = entry
    family = [d for e in out["perceptions"].values()
              for d in e.get("against_reference", {}).values()]
    correct(family, "paired_t_p")
    correct(family, "wilcoxon_p")
    out["correction"] = CORRECTION
    return out
