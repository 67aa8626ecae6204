"""Power from replicate studies drawn from the pool, with an interval that says how
precise the estimate is.

The scheme. Each arm's pool (study/power_pool.py) is cut into B blocks of
consecutive sessions (PowerPlan.block_bounds: 4 x the largest N each by default).
Replicate study r draws from block r mod B alone: a random permutation of the block
per arm (between) or one of its participants (within), whose first N are the study's
participants, so that one replicate's studies of the several N are nested (the curve
is smoother than with independent draws, and each N's estimate is as good). No
session appears twice in one replicate study, and the test is applied to each
replicate exactly as ``study`` applies it (study.analysis.ARM_TESTS, the functions
its summary uses; study.mixed_model for ``mixed``).

Unbiased, whatever the pool's size: the sessions are independent draws of the
population, and a random subset of independent draws is independent draws, so each
replicate study, on its own, is a study of N participants from the population, and
the mean of its rejections is the power.

Honest: replicate studies of one block share sessions, so they are not independent,
and the binomial interval would claim a precision the pool does not have (a pool's
own luck, the spread of its sessions' mean, moves all its replicates together). The
blocks are independent, so the variance of the estimate is measured from the spread
of the blocks' rejection rates (a cluster sample), and the interval is Korn and
Graubard's (1998) for a proportion from a complex sample: the Clopper-Pearson
interval at the effective number of replicates n* = p (1 - p) / V (at most R; R
when p is 0 or 1), shrunk for V's B - 1 degrees of freedom by (z / t_{B-1})^2. With
one replicate per block (B = R) the replicates are independent and the interval is
Clopper-Pearson's, exactly. tests/test_power_estimate.py measures its coverage
against a known power.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy import stats

from study.analysis import ARM_TESTS, cohens_d, cohens_dz, compare, compare_paired
from study.power_plan import PowerPlan

LEVEL = 0.95
INTERVAL_METHOD = ("Korn-Graubard (1998): Clopper-Pearson at the effective number of "
                   "replicates, from the spread of the pool's independent blocks")
EXACT_METHOD = "Clopper-Pearson (independent replicate studies)"
#: The tests whose replicate studies cost tens of ms each and so run in chunks, spread
#: over the workers: a mixed model's fit, and the Wilcoxon test, which scipy computes by
#: its exact permutation distribution when a small sample has ties or zero differences
#: (about 0.1 s a study at N = 8, measured). The other tests take a whole N's
#: replicates in one vectorised call (milliseconds).
CHUNKED_TESTS = frozenset({"mixed", "wilcoxon"})
CHUNK = 50
TARGETS = (0.8, 0.9)


def replicate_draws(plan: PowerPlan) -> np.ndarray:
    """(R, G, largest N) pool indices of every replicate study's participants, G = the
    arms (between) or 1 (within: a participant meets every arm); the first N of each
    row are the study of size N."""
    draws_seq = np.random.SeedSequence(plan.seed).spawn(2)[1]      # [pool, replicate draws]
    rng = np.random.default_rng(draws_seq)
    groups = len(plan.arms) if plan.design == "between" else 1
    out = np.empty((plan.replicates, groups, plan.largest), dtype=np.int64)
    for b, (start, stop) in enumerate(plan.block_bounds()):
        rows = np.arange(b, plan.replicates, plan.blocks)          # the block's replicates
        for g in range(groups):
            order = np.tile(np.arange(start, stop), (rows.size, 1))
            out[rows, g] = rng.permuted(order, axis=1)[:, :plan.largest]
    return out


def replicate_jobs(plan: PowerPlan, values: np.ndarray, draws: np.ndarray) -> list[tuple]:
    """The replicate studies as jobs: (test, design, contrasts, N, first replicate, the
    pool's values, those replicates' draws). One job per N, or CHUNK replicates a job
    for the CHUNKED_TESTS."""
    step = CHUNK if plan.test in CHUNKED_TESTS else plan.replicates
    return [(plan.test, plan.design, plan.contrasts(), n, r0, values, draws[r0:r0 + step, :, :n])
            for n in plan.sizes for r0 in range(0, plan.replicates, step)]


def run_replicates(test: str, design: str, contrasts, n: int, first: int, values: np.ndarray,
                   draws: np.ndarray) -> dict:
    """Each replicate study's p value, and its estimate of each contrast (difference
    of the means, Cohen's d between or d_z within); runs in a worker."""
    if design == "between":
        arms = np.stack([values[k][draws[:, k]] for k in range(values.shape[0])])
    else:
        arms = values[:, draws[:, 0]]              # (K, R', N): each participant in every arm
    if test == "mixed":
        from study.mixed_model import mixed_p_values
        p = mixed_p_values(arms)
    else:
        p = ARM_TESTS[test].p_values(arms[0], arms[1])
    size = cohens_d if design == "between" else cohens_dz
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        differences = [arms[a].mean(axis=-1) - arms[b].mean(axis=-1) for a, b in contrasts]
        sizes = [size(arms[a], arms[b]) for a, b in contrasts]
    return {"n": n, "first": first, "p": _listed(p),
            "difference": [_listed(d) for d in differences],
            "effect_size": [_listed(d) for d in sizes]}


def _listed(a) -> list[float | None]:
    return [float(v) if math.isfinite(v) else None for v in np.asarray(a, dtype=float)]


def power_interval(rejected, blocks, level: float = LEVEL) -> dict:
    """The power estimate (the rejection rate) and its interval at ``level``, from each
    replicate's rejection and its block (see the module docstring)."""
    rejected = np.asarray(rejected, dtype=bool)
    blocks = np.asarray(blocks)
    R = rejected.size
    x = int(rejected.sum())
    p = x / R
    labels, sizes = np.unique(blocks, return_counts=True)
    B = labels.size
    a = 1.0 - level
    if B == R:
        n_eff, method = float(R), EXACT_METHOD
    else:
        hits = np.array([rejected[blocks == b].sum() for b in labels])
        variance = B / (B - 1) * float(np.sum(((hits - p * sizes) / R) ** 2))
        n_eff = min(float(R), p * (1 - p) / variance) if 0 < p < 1 and variance > 0 else float(R)
        n_eff *= (stats.norm.ppf(1 - a / 2) / stats.t.ppf(1 - a / 2, B - 1)) ** 2
        method = INTERVAL_METHOD
    hits_eff = p * n_eff
    low = float(stats.beta.ppf(a / 2, hits_eff, n_eff - hits_eff + 1)) if x > 0 else 0.0
    high = float(stats.beta.ppf(1 - a / 2, hits_eff + 1, n_eff - hits_eff)) if x < R else 1.0
    return {"power": p, "ci": [low, high], "rejections": x, "replicates": R,
            "effective_replicates": n_eff, "method": method}


def _central(values) -> dict:
    """Mean and central 95 % of replicate studies' estimates (those defined)."""
    a = np.array([v for v in values if v is not None], dtype=float)
    if a.size == 0:
        return {"mean": None, "central95": [None, None]}
    low, high = np.percentile(a, [2.5, 97.5])
    return {"mean": float(a.mean()), "central95": [float(low), float(high)]}


def population_effect(plan: PowerPlan, values: np.ndarray) -> list[dict]:
    """Each contrast's effect in the whole pool: what the simulation implies of the
    population (the difference of the means with its 95 % CI, and its standardised
    size), by study.analysis's compare (between) or compare_paired (within)."""
    out = []
    for a, b in plan.contrasts():
        if plan.design == "between":
            c = compare(values[a], values[b])
            out.append({"contrast": plan.contrast_name((a, b)), "difference": c["difference"],
                        "difference_ci95": c["difference_ci95"], "effect_size": c["cohens_d"],
                        "effect_size_kind": "Cohen's d (pooled SD)",
                        "mean": [float(values[a].mean()), float(values[b].mean())]})
        else:
            c = compare_paired(values[a], values[b])
            out.append({"contrast": plan.contrast_name((a, b)), "difference": c["difference"],
                        "difference_ci95": c["difference_ci95"], "effect_size": c["cohens_dz"],
                        "effect_size_kind": "Cohen's d_z (SD of the paired differences)",
                        "mean": [float(values[a].mean()), float(values[b].mean())]})
    return out


def summarise(plan: PowerPlan, results: list[dict]) -> list[dict]:
    """Per N: the power with its interval, how many replicates' tests were undefined,
    and what the replicate studies estimated of each contrast."""
    blocks = np.arange(plan.replicates) % plan.blocks
    out = []
    for n in plan.sizes:
        parts = sorted((r for r in results if r["n"] == n), key=lambda r: r["first"])
        p = [v for r in parts for v in r["p"]]
        rejected = np.array([v is not None and v < plan.alpha for v in p])
        entry = {"n": n, "participants": n * len(plan.arms) if plan.design == "between" else n,
                 **power_interval(rejected, blocks),
                 "undefined_p": sum(v is None for v in p), "effects": []}
        for c, pair in enumerate(plan.contrasts()):
            entry["effects"].append({
                "contrast": plan.contrast_name(pair),
                "difference": _central(v for r in parts for v in r["difference"][c]),
                "effect_size": _central(v for r in parts for v in r["effect_size"][c])})
        out.append(entry)
    return out


def smallest_n(sizes: list[dict], target: float, key: str = "power") -> int | None:
    """The smallest N whose power (or, key "low", the interval's lower end) reaches
    ``target``; None if none of them does."""
    for entry in sizes:
        value = entry["power"] if key == "power" else entry["ci"][0]
        if value >= target:
            return entry["n"]
    return None
